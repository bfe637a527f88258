//! Discretised double integrator `x = (position, velocity)`, `|u| <= 1`,
//! `dt = 0.1`, rest at 0 to rest at `D = 1`.
//!
//! Exact references (zero-order hold is exact sampling, so every discrete
//! trajectory is a continuous one with piecewise-constant input):
//! * continuous minimum time `T = 2 sqrt(D / u_max) = 2 s`, and the bang-bang
//!   input switching at 1 s is piecewise constant on the 0.1 s grid, so
//!   `N_min = 20` (the brief allows 20 or 21 for solver tolerance); in 1.9 s
//!   the farthest rest-to-rest distance is `(1.9 / 2)^2 = 0.9025 < 1`, so
//!   `N = 19` is infeasible;
//! * fuel lower bound: `2 |v(t)| <= integral |u|` and `D <= T max |v|` give
//!   `dt sum_k |u_k| >= 2 D / T`, i.e. `sum_k |u_k| >= 2 D / (N dt^2)`;
//! * the bang-bang input at `N = 20` costs `sum |u_k| = 20`.

use nalgebra::DMatrix;
use vfguide_synth::{feasible, min_fuel, min_time, synthesize, Problem, ProblemSpec, SynthError, Trajectory};

const DT: f64 = 0.1;
const TOL: f64 = 1e-6;

fn spec() -> ProblemSpec {
    let a = DMatrix::from_row_slice(2, 2, &[1.0, DT, 0.0, 1.0]);
    let b = DMatrix::from_row_slice(2, 1, &[DT * DT / 2.0, DT]);
    let mut s = ProblemSpec::new(a, b, vec![0.0, 0.0], vec![1.0, 0.0], DT);
    s.u_min = vec![-1.0];
    s.u_max = vec![1.0];
    s.u_to = Some(vec![0.0]);
    s
}

fn problem() -> Problem {
    spec().check().expect("valid double integrator")
}

/// Checks dynamics, bounds and end conditions independently of the crate.
fn check_trajectory(s: &ProblemSpec, t: &Trajectory, n: usize) {
    assert_eq!(t.states.len(), n + 1);
    assert_eq!(t.inputs.len(), n);
    for (x, y) in t.states[0].iter().zip(&s.x_from) {
        assert!((x - y).abs() <= TOL, "start {:?}", t.states[0]);
    }
    for (x, y) in t.states[n].iter().zip(&s.x_to) {
        assert!((x - y).abs() <= TOL, "end {:?}", t.states[n]);
    }
    for k in 0..n {
        let (x, u, x1) = (&t.states[k], &t.inputs[k], &t.states[k + 1]);
        for (i, next) in x1.iter().enumerate() {
            let pred: f64 = (0..2).map(|j| s.a[(i, j)] * x[j]).sum::<f64>() + s.b[(i, 0)] * u[0];
            assert!((pred - next).abs() <= TOL, "dynamics at k = {k}, i = {i}");
        }
        assert!(u[0] >= s.u_min[0] - TOL && u[0] <= s.u_max[0] + TOL, "input {k}: {}", u[0]);
    }
    for (k, x) in t.states.iter().enumerate() {
        for ((xi, lo), hi) in x.iter().zip(&s.x_min).zip(&s.x_max) {
            assert!(*xi >= lo - TOL && *xi <= hi + TOL, "state {k}: {x:?}");
        }
    }
}

fn l1(t: &Trajectory) -> f64 {
    t.inputs.iter().map(|u| u[0].abs()).sum()
}

#[test]
fn min_time_matches_continuous_bang_bang() {
    let p = problem();
    let (n, t) = min_time(&p, 32).unwrap().expect("reachable in 3.2 s");
    assert!((20..=21).contains(&n), "N_min = {n}");
    check_trajectory(&spec(), &t, n);
}

#[test]
fn nineteen_steps_are_infeasible() {
    assert!(feasible(&problem(), 19).unwrap().is_none());
}

#[test]
fn feasible_trajectory_is_valid() {
    let t = feasible(&problem(), 25).unwrap().expect("2.5 s > 2 s");
    check_trajectory(&spec(), &t, 25);
}

#[test]
fn target_outside_state_bounds_is_not_achievable() {
    let mut s = spec();
    s.x_max = vec![0.5, f64::INFINITY];
    let p = s.check().unwrap();
    assert!(feasible(&p, 30).unwrap().is_none());
    assert!(min_time(&p, 30).unwrap().is_none());
    assert!(min_fuel(&p, 30).unwrap().is_none());
    assert!(synthesize(&p, 30).unwrap().is_none());
}

#[test]
fn too_few_steps_is_not_achievable() {
    assert!(min_time(&problem(), 15).unwrap().is_none());
}

#[test]
fn min_fuel_is_bounded_by_min_time_cost_and_impulse_bound() {
    let p = problem();
    let (n_min, t_min) = min_time(&p, 32).unwrap().unwrap();
    let fuel_min = min_fuel(&p, n_min).unwrap().expect("same feasible set");
    check_trajectory(&spec(), &fuel_min, n_min);
    let n = 30;
    let fuel = min_fuel(&p, n).unwrap().expect("3 s > 2 s");
    check_trajectory(&spec(), &fuel, n);
    assert!(l1(&fuel) <= l1(&fuel_min) + TOL);
    assert!(l1(&fuel) <= l1(&t_min) + TOL);
    let bound = 2.0 * 1.0 / (n as f64 * DT * DT);
    assert!(l1(&fuel) >= bound - TOL, "{} < {bound}", l1(&fuel));
    // At N = 20 the only feasible input is bang-bang, cost 20.
    if n_min == 20 {
        assert!((l1(&fuel_min) - 20.0).abs() <= 1e-4, "{}", l1(&fuel_min));
    }
}

#[test]
fn synthesize_combines_min_time_and_min_fuel() {
    let p = problem();
    let m = synthesize(&p, 32).unwrap().unwrap();
    assert!((20..=21).contains(&m.steps));
    assert!((m.duration - m.steps as f64 * DT).abs() < 1e-12);
    check_trajectory(&spec(), &m.trajectory, m.steps);
    assert!((m.cost - l1(&m.trajectory)).abs() < 1e-12);
    assert!(m.cost >= 2.0 / (m.steps as f64 * DT * DT) - TOL);
}

#[test]
fn weighted_fuel_with_reference() {
    let mut s = spec();
    s.weights = Some(vec![2.0]);
    s.u_ref = Some(vec![0.0]);
    let p = s.check().unwrap();
    let t = min_fuel(&p, 30).unwrap().unwrap();
    assert!((p.fuel_cost(&t.inputs) - 2.0 * l1(&t)).abs() < 1e-12);
}

fn err(s: ProblemSpec) -> SynthError {
    s.check().expect_err("invalid spec")
}

#[test]
fn bad_inputs_are_errors() {
    let mut s = spec();
    s.dt = 0.0;
    assert!(matches!(err(s), SynthError::TimeStep(_)));
    let mut s = spec();
    s.dt = f64::NAN;
    assert!(matches!(err(s), SynthError::TimeStep(_)));
    let mut s = spec();
    s.x_from = vec![0.0];
    assert!(matches!(err(s), SynthError::Dimension { what: "x_from", .. }));
    let mut s = spec();
    s.b = DMatrix::zeros(3, 1);
    assert!(matches!(err(s), SynthError::Dimension { what: "B", .. }));
    let mut s = spec();
    s.a = DMatrix::zeros(2, 3);
    assert!(matches!(err(s), SynthError::Dimension { what: "A", .. }));
    let mut s = spec();
    s.x_to = vec![f64::NAN, 0.0];
    assert!(matches!(err(s), SynthError::NotFinite { what: "x_to", index: 0, .. }));
    let mut s = spec();
    s.a[(0, 1)] = f64::NAN;
    assert!(matches!(err(s), SynthError::NotFinite { what: "A", index: 1, .. }));
    let mut s = spec();
    s.u_min = vec![2.0];
    assert!(matches!(err(s), SynthError::Bounds { what: "u_min/u_max", index: 0, .. }));
    let mut s = spec();
    s.x_min = vec![f64::NAN, 0.0];
    assert!(matches!(err(s), SynthError::NotFinite { what: "x_min/x_max", .. }));
    let mut s = spec();
    s.weights = Some(vec![-1.0]);
    assert!(matches!(err(s), SynthError::Weight { index: 0, .. }));
    let mut s = spec();
    s.u_to = Some(vec![0.5]);
    assert!(matches!(err(s), SynthError::NotEquilibrium { index: 1, .. }));
    let mut s = spec();
    s.u_max = vec![-0.5];
    s.u_min = vec![-1.0];
    assert!(matches!(err(s), SynthError::TargetInput { index: 0, .. }));
    let p = problem();
    assert!(matches!(feasible(&p, 0), Err(SynthError::Steps { .. })));
    assert!(matches!(min_time(&p, 0), Err(SynthError::Steps { .. })));
    assert!(matches!(min_fuel(&p, 0), Err(SynthError::Steps { .. })));
    // Messages name the item and what is valid.
    let msg = err({
        let mut s = spec();
        s.dt = -1.0;
        s
    })
    .to_string();
    assert!(msg.contains("dt") && msg.contains("> 0"), "{msg}");
}
