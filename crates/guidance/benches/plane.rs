//! Benchmarks of the horizontal-plane kernel on the lateral automaton
//! (thesis Table A.11, a Dubins car of R = 143.24 ft) at a 10 ft / 5 deg
//! goal: one Bellman sweep of the fine grid (1.05 M points per trim, the
//! grid and coasting steps of `examples/lateral-fine-grid.toml`, table
//! set-up included) and one guidance decision (Eq. 2.2) on the value
//! function of `examples/lateral-fast-grid.toml` (its axes, 36 heading
//! slices and coasting steps, written out here: the grid files are read by
//! the CLI crate).
//!
//! `cargo bench -p vfguide-guidance --bench plane`

use automaton::{Automaton, Kinematics, ManeuverModel, Trim};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use dp::{InfinityRule, Silent, Solver, SolverSettings};
use grid::{Axis, Grid};
use vfguide_guidance::law::Reader;
use vfguide_guidance::{decide, plane, CoastRule, Goal, MaProblem};

fn lateral() -> Automaton {
    let trim = |id: u32, w: f64| Trim { turn_rate_deg_s: w, ..Trim::new(id, 50.0) };
    Automaton::fully_connected(
        "lateral",
        Kinematics::HorizontalPlane,
        ManeuverModel::Instantaneous,
        vec![trim(1, 20.0), trim(2, 0.0), trim(3, -20.0)],
    )
    .unwrap()
}

fn grid(ratio: f64, max_step: f64, slices: usize) -> Grid {
    let a = || Axis::geometric_capped(0.0, 5.0, ratio, max_step, 4000.0).unwrap();
    Grid::new(vec![a(), a(), Axis::periodic(0.0, 360.0, slices).unwrap()]).unwrap()
}

/// Geometric coasting steps from `min_s` s (ratio 2, up to 200 s), as the grid files set them.
const fn steps(min_s: f64) -> CoastRule {
    CoastRule::Geometric { min_s, max_s: 200.0, ratio: 2.0 }
}

fn goal() -> Goal {
    Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 5.0 }
}

fn sweep(c: &mut Criterion) {
    let a = lateral();
    let g = grid(1.1, 110.0, 72);
    let p = MaProblem::new(&a, &g, goal(), steps(0.125), 10.0);
    let solver = Solver::new(SolverSettings {
        tolerance: 1e-3,
        max_iterations: 1,
        parallel: true,
        infinity: InfinityRule::Strict,
    })
    .unwrap();
    let mut group = c.benchmark_group("lateral-fine-grid");
    group.sample_size(10);
    group.bench_function("set-up-and-one-sweep", |b| {
        b.iter(|| plane::solve(black_box(&p), &solver, &mut Silent).unwrap())
    });
    group.finish();
}

fn decision(c: &mut Criterion) {
    let a = lateral();
    let g = grid(1.3, 800.0, 36);
    let p = MaProblem::new(&a, &g, goal(), steps(0.25), 10.0);
    let settings =
        SolverSettings { tolerance: 1e-2, max_iterations: 100, parallel: true, infinity: InfinityRule::Strict };
    let vf = plane::solve(&p, &Solver::new(settings).unwrap(), &mut Silent).unwrap();
    let reader = Reader { table: &vf.values, rule: InfinityRule::Strict };
    c.bench_function("lateral-decision-geometric-steps", |b| {
        b.iter(|| decide(&p, &reader, 1, black_box(&[-1234.5, 321.0, 37.0])).unwrap())
    });
    // the reads alone: every successor one decision looks at, in every trim
    let mut succ: Vec<(usize, [f64; 3])> = Vec::new();
    for m in 0..3 {
        dp::HybridProblem::actions(&p, m, &[-1234.5, 321.0, 37.0], |a: dp::Action<'_>| {
            if a.cost < 30.0 {
                succ.push((a.to_mode, [a.to_state[0], a.to_state[1], a.to_state[2]]))
            }
        });
    }
    c.bench_function(&format!("lateral-decision-reads-only-{}", succ.len()), |b| {
        b.iter(|| {
            succ.iter().map(|(m, s)| vfguide_guidance::ValueSource::value(&reader, *m, black_box(s))).sum::<f64>()
        })
    });
    let flown = p.with_coast(CoastRule::Fixed(0.5));
    c.bench_function("lateral-decision-fixed-0.5s", |b| {
        b.iter(|| decide(&flown, &reader, 1, black_box(&[-1234.5, 321.0, 37.0])).unwrap())
    });
}

criterion_group!(benches, sweep, decision);
criterion_main!(benches);
