//! The solver loop: convergence, unreachable states, settings, the
//! observer, warm starts and cost checks.

use std::ops::ControlFlow;

use grid::{Axis, Grid};
use vfguide_dp::{Action, DpError, HybridProblem, Progress, Silent, Solver, SolverSettings, Termination, NO_ACTION};

/// 1-D shortest time to x = 0 moving at unit speed either way: J = |x|.
struct Walk {
    grid: Grid,
    step: f64,
}

impl HybridProblem for Walk {
    fn n_modes(&self) -> usize {
        1
    }
    fn grid(&self) -> &Grid {
        &self.grid
    }
    fn terminal(&self, _: usize, s: &[f64]) -> Option<f64> {
        (s[0].abs() < 1e-12).then_some(0.0)
    }
    fn actions<F: FnMut(Action<'_>)>(&self, _: usize, s: &[f64], mut emit: F) {
        for (label, dir) in [(0, -1.0), (1, 1.0)] {
            let to = [s[0] + dir * self.step];
            emit(Action { label, cost: self.step, duration: self.step, to_mode: 0, to_state: &to });
        }
    }
}

#[test]
fn walk_converges_to_distance() {
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
    let p = Walk { grid, step: 0.1 };
    let s =
        Solver::new(SolverSettings { parallel: false, ..Default::default() }).unwrap().solve(&p, &mut Silent).unwrap();
    assert_eq!(s.termination, Termination::Converged);
    for node in 0..21 {
        let x = p.grid.coords(node)[0];
        assert!(
            (s.values.at(0, node) - x.abs()).abs() < 1e-9,
            "x = {x} J = {} it {} {:?}",
            s.values.at(0, node),
            s.iterations,
            s.termination
        );
    }
    // left half walks right (label 1), right half walks left (label 0)
    assert_eq!(s.policy[0], 1);
    assert_eq!(s.policy[20], 0);
    assert_eq!(s.policy[10], NO_ACTION);
    // alternating sweeps converge in a handful of iterations
    assert!(s.iterations <= 4, "{} iterations", s.iterations);
}

#[test]
fn unreachable_stays_infinite_and_never_nan() {
    struct OneWay(Grid);
    impl HybridProblem for OneWay {
        fn n_modes(&self) -> usize {
            1
        }
        fn grid(&self) -> &Grid {
            &self.0
        }
        fn terminal(&self, _: usize, s: &[f64]) -> Option<f64> {
            (s[0].abs() < 1e-12).then_some(0.0)
        }
        fn actions<F: FnMut(Action<'_>)>(&self, _: usize, s: &[f64], mut emit: F) {
            emit(Action { label: 0, cost: 0.1, duration: 0.1, to_mode: 0, to_state: &[s[0] + 0.1] });
        }
    }
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
    let p = OneWay(grid);
    let s = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap();
    for node in 0..21 {
        let v = s.values.at(0, node);
        assert!(!v.is_nan());
        if node > 10 {
            assert_eq!(v, f64::INFINITY);
        } else {
            assert!(v.is_finite());
        }
    }
}

#[test]
fn settings_are_checked() {
    assert_eq!(
        Solver::new(SolverSettings { tolerance: 0.0, ..Default::default() }).unwrap_err(),
        DpError::BadTolerance(0.0)
    );
    assert_eq!(
        Solver::new(SolverSettings { max_iterations: 0, ..Default::default() }).unwrap_err(),
        DpError::NoIterations
    );
}

#[test]
fn observer_can_cancel_and_warm_start_resumes() {
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 201).unwrap()]).unwrap();
    let p = Walk { grid, step: 0.01 };
    let solver = Solver::new(SolverSettings { parallel: false, ..Default::default() }).unwrap();
    let mut stop_after_one = |_: &Progress| ControlFlow::Break(());
    let partial = solver.solve(&p, &mut stop_after_one).unwrap();
    assert_eq!(partial.termination, Termination::Cancelled);
    assert_eq!(partial.iterations, 1);
    let full = solver.solve_from(&p, Some(&partial.values), &mut Silent).unwrap();
    assert_eq!(full.termination, Termination::Converged);
    let direct = solver.solve(&p, &mut Silent).unwrap();
    for (a, b) in full.values.values().iter().zip(direct.values.values()) {
        assert!((a - b).abs() < 1e-9);
    }
}

#[test]
fn bad_cost_is_reported() {
    struct Neg(Grid);
    impl HybridProblem for Neg {
        fn n_modes(&self) -> usize {
            1
        }
        fn grid(&self) -> &Grid {
            &self.0
        }
        fn terminal(&self, _: usize, _: &[f64]) -> Option<f64> {
            None
        }
        fn actions<F: FnMut(Action<'_>)>(&self, _: usize, s: &[f64], mut emit: F) {
            emit(Action { label: 7, cost: -1.0, duration: 0.0, to_mode: 0, to_state: s });
        }
    }
    let p = Neg(Grid::new(vec![Axis::uniform(0.0, 1.0, 2).unwrap()]).unwrap());
    let e = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap_err();
    assert!(matches!(e, DpError::BadCost { label: 7, .. }));
}
