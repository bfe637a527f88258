//! Coordination queries (thesis 4.5, issue 10): one coordination lookup with the sweep over
//! approach headings and standoffs (`guidance::coord::best_approach` on a value table) against
//! the kinematic planner (the shortest turn-straight-turn path, `dubins::shortest_csc`) on the
//! same queries, and one single lookup against one single planner call.
//!
//! The table has the layout of the case study's LOCAAS coordination function
//! (xtask/src/casestudy/coordination.rs: x and y geometric about the target, 28 ft x1.05 up to
//! 50 ft cells out to 3400 ft, then x1.08 up to 150 ft out to +-6000 ft, 72 headings; trilinear
//! reads, strict rule), filled with the
//! exact Dubins time at its nodes instead of being solved (the lookup cost does not depend on
//! the values, and the bench starts in a second instead of a minute). Queries: 256 random
//! vehicle poses within 4000 ft of a target (fixed seed), classify geometry of the case study
//! (four cardinal cones +- 10 deg, 5 headings each, standoffs 500, 1000, 1500 ft: 60
//! candidates). Throughput is in queries per second.
//!
//! Also the sweep on *flown* costs (`guidance::coord::best_flown_approach`: the guidance law
//! flown on the table from each candidate, cheapest lookup first, each flight cut short once it
//! cannot beat the best so far), with the LOCAAS automaton (`fixtures/automata/locaas.toml`)
//! and the study's coasting steps and 60 ft / 1.25 deg goal, on the first 32 queries; and on
//! *hybrid* costs (`guidance::coord::best_hybrid_approach`: each candidate looked up and judged
//! by `JumpTest`, one decision each, the distrusted ones flown), on all 256.
//!
//! `cargo bench -p vfguide-models --bench coord`

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use dp::InfinityRule;
use grid::{Axis, Grid, ValueTable};
use guidance::coord::{best_approach, best_flown_approach, best_hybrid_approach, ApproachSet, JumpTest};
use guidance::law::Reader;
use guidance::{CoastRule, Goal, MaProblem};
use vfguide_models::dubins::{shortest_csc, Pose};

const SPEED: f64 = 393.7;
const TURN_RATE: f64 = 13.269;
const N: usize = 256;

fn radius() -> f64 {
    SPEED / TURN_RATE.to_radians()
}

fn planner(s: &[f64; 3]) -> f64 {
    shortest_csc(Pose::new(s[0], s[1], s[2]), Pose::new(0.0, 0.0, 0.0), radius()).length() / SPEED
}

fn table() -> ValueTable {
    let outer = grid::OuterZone { from: 3400.0, ratio: 1.08, max_step: 150.0 };
    let a = || Axis::geometric_zoned(0.0, 28.0, 1.05, 50.0, Some(outer), 6000.0).unwrap();
    let g = Grid::new(vec![a(), a(), Axis::periodic(0.0, 360.0, 72).unwrap()]).unwrap();
    let mut v = vec![0.0; g.len()];
    let mut c = [0.0; 3];
    for (k, x) in v.iter_mut().enumerate() {
        g.node_coords(k, &mut c);
        *x = vfguide_models::dubins::min_time(Pose::new(c[0], c[1], c[2]), Pose::new(0.0, 0.0, 0.0), SPEED, TURN_RATE);
    }
    ValueTable::new(g, 1, v).unwrap()
}

fn queries() -> Vec<[f64; 3]> {
    let mut s = 0x0000_C00D_5EED_u64;
    let mut u = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..N)
        .map(|_| {
            let (r, b) = (4000.0 * u().sqrt(), 360.0 * u());
            let (sb, cb) = b.to_radians().sin_cos();
            [r * cb, r * sb, 360.0 * u()]
        })
        .collect()
}

fn coord(c: &mut Criterion) {
    let t = table();
    let qs = queries();
    let target = [0.0, 0.0, 0.0];
    let set = ApproachSet::cardinal(10.0, 5, vec![500.0, 1000.0, 1500.0]);
    let vf = |s: &[f64; 3]| guidance::view::read(&t, InfinityRule::Strict, 0, s);
    let mut g = c.benchmark_group("coord-query");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("value-function-sweep-60", |b| {
        b.iter(|| {
            qs.iter().map(|q| best_approach(vf, black_box(*q), target, &set).map_or(0.0, |x| x.cost)).sum::<f64>()
        })
    });
    g.bench_function("planner-sweep-60", |b| {
        b.iter(|| {
            qs.iter().map(|q| best_approach(planner, black_box(*q), target, &set).map_or(0.0, |x| x.cost)).sum::<f64>()
        })
    });
    g.bench_function("value-function-single", |b| b.iter(|| qs.iter().map(|q| vf(black_box(q))).sum::<f64>()));
    g.bench_function("planner-single", |b| b.iter(|| qs.iter().map(|q| planner(black_box(q))).sum::<f64>()));
    g.finish();

    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/automata/locaas.toml");
    let a = automaton::parse_spec(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let straight = a.trim_index(1).unwrap();
    let goal = Goal { trims: vec![straight], position_tolerance: 60.0, heading_tolerance_deg: 1.25 };
    let coast = CoastRule::Geometric { min_s: 1.25 / TURN_RATE, max_s: 300.0, ratio: 2.0 };
    // the table has one mode: every trim reads it (with free switches each trim's value at a pose is
    // the straight trim's), through a three-mode copy
    let three = ValueTable::new(t.grid().clone(), 3, [t.mode(0), t.mode(0), t.mode(0)].concat()).unwrap();
    let p = MaProblem::new(&a, three.grid(), goal, coast, 60.0);
    let reader = Reader { table: &three, rule: InfinityRule::Strict };
    let few = &qs[..32];
    let mut g = c.benchmark_group("coord-query-flown");
    g.sample_size(10);
    g.throughput(Throughput::Elements(few.len() as u64));
    g.bench_function("flown-sweep-60", |b| {
        b.iter(|| {
            few.iter()
                .map(|q| {
                    best_flown_approach(&p, &reader, straight, black_box(*q), target, &set).map_or(0.0, |x| x.cost)
                })
                .sum::<f64>()
        })
    });
    g.finish();
    let jumps = JumpTest::of(&p);
    let mut g = c.benchmark_group("coord-query-hybrid");
    g.sample_size(10);
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("hybrid-sweep-60", |b| {
        b.iter(|| {
            qs.iter()
                .map(|q| {
                    best_hybrid_approach(&p, &reader, &jumps, straight, black_box(*q), target, &set)
                        .map_or(0.0, |x| x.cost)
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, coord);
criterion_main!(benches);
