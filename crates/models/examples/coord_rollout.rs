//! Coordination lookups against flown guidance and the exact Dubins time (thesis 4.5).
//!
//! Reads a horizontal-plane value function solved for the LOCAAS automaton (goal: the straight
//! trim at the origin heading East) and draws random relative poses the way the coordination
//! study's 10,000 queries are drawn (|x|, |y| <= 4000 ft, farther than 2R from the target, any
//! heading; another seed). For each it compares with the exact Dubins time to the target pose:
//!
//! * the lookup (the value read at the pose, the table's own infinity rule);
//! * the flown time (Eq. 2.2 flown from the pose to the goal set, `guidance::coord::flown_cost`);
//! * the lookup replaced by the flown time where the cell of the pose straddles a jump (its
//!   corner values more than a threshold apart: fixed, or a multiple of the time to cross the
//!   cell at the greatest speed and turn rate, `guidance::coord::JumpTest::cell`);
//! * the library's hybrid (`guidance::coord::hybrid_cost`: the corner test at twice the
//!   crossing time, or the lookup against its Bellman score), its distrusted queries flown by
//!   the law and by the look-ahead pilot (`guidance::coord::Pilot::LookAhead`).
//!
//! ```text
//! vfguide solve examples/locaas.toml --grid examples/locaas-grid.toml --goal 1 -o locaas.vf
//! cargo run --release -p vfguide-models --example coord_rollout -- locaas.vf 2000
//! ```
//!
//! Units: ft, deg, s. docs/CASESTUDIES.md (coordination, trials 10 and 18) quotes its output.

use std::error::Error;
use std::time::Instant;

use guidance::law::{Reader, ValueSource};
use guidance::stored::ValueFile;
use vfguide_models::dubins::{min_time, Pose};

/// LOCAAS speed, ft/s, and turn rate, deg/s (thesis Table 4.1).
const SPEED: f64 = 393.7;
const TURN_RATE: f64 = 13.269;

/// One query: lookup, spread of its cell's corners, the time to cross its cell (the cell's x
/// and y widths at the greatest speed plus its heading width at the greatest turn rate), flown
/// time, exact time (s).
#[derive(Clone, Copy)]
struct Query {
    pose: [f64; 3],
    lookup: f64,
    spread: f64,
    crossing: f64,
    /// Whether `guidance::coord::JumpTest::judge` distrusts the lookup.
    distrusted: bool,
    flown: f64,
    exact: f64,
}

/// A deterministic xorshift generator of uniform numbers in [0, 1).
struct Xorshift(u64);

impl Xorshift {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).ok_or("usage: coord_rollout LOCAAS.vf [QUERIES]")?;
    let n: usize = args.get(2).map_or(Ok(2000), |s| s.parse())?;
    let file = grid::storage::decode(&std::fs::read(path)?)?;
    let vf = ValueFile::new(file, path.clone())?;
    let solved = vf.solved_for()?;
    let grid = vf.table().grid().clone();
    let problem = solved.problem(&grid);
    let reader = Reader { table: vf.table(), rule: vf.rule() };
    let mode = solved.goal_trim;
    let two_r = 2.0 * SPEED / TURN_RATE.to_radians();
    let mut rng = Xorshift(987_654_321);
    let jumps = guidance::coord::JumpTest::of(&problem);
    let (mut queries, mut flying) = (Vec::with_capacity(n), 0.0);
    while queries.len() < n {
        let s = [-4000.0 + 8000.0 * rng.next(), -4000.0 + 8000.0 * rng.next(), 360.0 * rng.next()];
        if s[0].hypot(s[1]) <= two_r {
            continue;
        }
        let cell = jumps.cell(vf.table(), mode, &s).expect("inside the grid, reached");
        let t0 = Instant::now();
        let flown = guidance::coord::flown_cost(&problem, &reader, mode, &s, f64::INFINITY);
        flying += t0.elapsed().as_secs_f64();
        let judged = jumps.judge(&problem, &reader, mode, &s);
        queries.push(Query {
            pose: s,
            lookup: reader.value(mode, &s),
            spread: cell.highest - cell.lowest,
            crossing: cell.crossing,
            distrusted: judged.distrusted,
            flown: flown.unwrap_or(f64::INFINITY),
            exact: min_time(Pose::new(s[0], s[1], s[2]), Pose::new(0.0, 0.0, 0.0), SPEED, TURN_RATE),
        });
    }
    println!("{n} queries; flying them took {:.1} us each", flying / n as f64 * 1e6);
    println!("|relative error| against the exact Dubins time to the target pose:");
    report("lookup", &queries, |q| q.lookup);
    report("flown", &queries, |q| q.flown);
    for threshold in [1.0, 2.0, 3.0] {
        let share = queries.iter().filter(|q| q.spread > threshold).count() as f64 / n as f64 * 100.0;
        let name = format!("flown where spread > {threshold} s ({share:.1} %)");
        report(&name, &queries, |q| if q.spread > threshold { q.flown } else { q.lookup });
    }
    for k in [1.0, 2.0, 3.0, 4.0] {
        let share = queries.iter().filter(|q| q.spread > k * q.crossing).count() as f64 / n as f64 * 100.0;
        let name = format!("flown where spread > {k} x crossing time ({share:.1} %)");
        report(&name, &queries, |q| if q.spread > k * q.crossing { q.flown } else { q.lookup });
    }
    let share = queries.iter().filter(|q| q.distrusted).count() as f64 / n as f64 * 100.0;
    let name = format!("hybrid_cost, JumpTest ({share:.1} %)");
    report(&name, &queries, |q| if q.distrusted { q.flown } else { q.lookup });
    // the distrusted ones flown by the look-ahead pilot (best-first search with J)
    let pilot = guidance::coord::Pilot::LookAhead(Default::default());
    let t0 = Instant::now();
    let ahead: Vec<f64> = queries
        .iter()
        .map(|q| match q.distrusted {
            true => guidance::coord::flown_cost_by(&problem, &reader, mode, &q.pose, f64::INFINITY, pilot)
                .unwrap_or(f64::INFINITY),
            false => q.lookup,
        })
        .collect();
    let n_la = queries.iter().filter(|q| q.distrusted).count();
    println!("look-ahead flights: {n_la}, {:.1} ms each", t0.elapsed().as_secs_f64() / n_la.max(1) as f64 * 1e3);
    let with: Vec<Query> = queries.iter().zip(&ahead).map(|(q, &a)| Query { flown: a, ..*q }).collect();
    report(&format!("hybrid_cost, look-ahead pilot ({share:.1} %)"), &with, |q| {
        if q.distrusted {
            q.flown
        } else {
            q.lookup
        }
    });
    Ok(())
}

/// Median, p95, p99 and largest relative error of `cost`, and how many are over 1 s below exact.
fn report(name: &str, queries: &[Query], cost: impl Fn(&Query) -> f64) {
    let mut e: Vec<f64> = queries.iter().map(|q| ((cost(q) - q.exact) / q.exact).abs()).collect();
    e.sort_by(f64::total_cmp);
    let at = |p: f64| e[((e.len() - 1) as f64 * p) as usize] * 100.0;
    let low = queries.iter().filter(|q| cost(q) < q.exact - 1.0).count();
    println!(
        "  {name:40} median {:.2} %  p95 {:.2} %  p99 {:.2} %  max {:.1} %  {low} more than 1 s below",
        at(0.5),
        at(0.95),
        at(0.99),
        at(1.0)
    );
}
