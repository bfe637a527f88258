//! Benchmarks of Case Study I: the nominal MA value function (23 trims,
//! thesis Table A.1) and one guidance decision (thesis Eq. 2.2).
//!
//! `cargo bench -p vfguide-models --bench di`

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use dp::{InfinityRule, Silent, Solver, SolverSettings};

const INF: InfinityRule = InfinityRule::Renormalize { min_weight: 1e-6 };
use grid::{Axis, Grid};
use guidance::{decide, CoastRule, Goal, MaProblem};
use vfguide_models::di::{ma_automaton, TABLE_A1_VELOCITIES};

fn setup(nodes: usize) -> (automaton::Automaton, Grid, Goal) {
    let a = ma_automaton("A.1", &TABLE_A1_VELOCITIES, -1.0, 1.0).unwrap();
    let grid = Grid::new(vec![Axis::uniform(-20.0, 20.0, nodes).unwrap()]).unwrap();
    let goal = Goal { trims: vec![a.trim_index(12).unwrap()], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    (a, grid, goal)
}

fn ma_solve(c: &mut Criterion) {
    let mut g = c.benchmark_group("ma-solve-23-trims");
    g.sample_size(10);
    for nodes in [1001usize, 2001, 4001] {
        let (a, grid, goal) = setup(nodes);
        let p = MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 0.0);
        for parallel in [false, true] {
            let solver =
                Solver::new(SolverSettings { tolerance: 1e-7, parallel, infinity: INF, ..Default::default() }).unwrap();
            let name = format!("{nodes}-nodes-{}", if parallel { "jacobi-rayon" } else { "gauss-seidel" });
            g.bench_function(name, |b| b.iter(|| solver.solve(black_box(&p), &mut Silent).unwrap()));
        }
    }
    let (a, grid, goal) = setup(4001);
    let p = dp::WithoutShifts(MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 0.0));
    let solver =
        Solver::new(SolverSettings { tolerance: 1e-7, parallel: false, infinity: INF, ..Default::default() }).unwrap();
    g.bench_function("4001-nodes-gauss-seidel-generic", |b| {
        b.iter(|| solver.solve(black_box(&p), &mut Silent).unwrap())
    });
    g.finish();
}

fn decision(c: &mut Criterion) {
    let (a, grid, goal) = setup(4001);
    let dp_problem = MaProblem::new(&a, &grid, goal.clone(), CoastRule::ToNextNode, 0.0);
    let sol = Solver::new(SolverSettings { tolerance: 1e-7, parallel: false, infinity: INF, ..Default::default() })
        .unwrap()
        .solve(&dp_problem, &mut Silent)
        .unwrap();
    let guide = MaProblem::new(&a, &grid, goal, CoastRule::Fixed(0.001), 0.0);
    let q = a.trim_index(21).unwrap();
    let mut x = 0.0f64;
    c.bench_function("one-decision-23-trims", |b| {
        b.iter(|| {
            // sweep the state so that the branch predictor sees real variety
            x = if x > 15.0 { -15.0 } else { x + 0.37 };
            decide(black_box(&guide), &sol.values, q, &[x])
        })
    });
}

criterion_group!(benches, ma_solve, decision);
criterion_main!(benches);
