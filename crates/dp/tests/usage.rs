//! The usage closure (the partition function of thesis 4.2.2) takes in every
//! action tied for the minimum at a node, not only the one its label names.

use grid::{Axis, Grid};
use vfguide_dp::usage::policy_usage;
use vfguide_dp::{Action, HybridProblem, Silent, Solver, SolverSettings, Termination, NO_ACTION};

/// A corridor on [-1, 1] with an exit at each end: from x, step left
/// (label 0) or right (label 1) by 0.1 at cost 0.1. The value is 1 - |x|,
/// and at x = 0 both steps are optimal.
struct Corridor {
    grid: Grid,
}

impl HybridProblem for Corridor {
    fn n_modes(&self) -> usize {
        1
    }
    fn grid(&self) -> &Grid {
        &self.grid
    }
    fn terminal(&self, _: usize, s: &[f64]) -> Option<f64> {
        (s[0].abs() >= 1.0 - 1e-9).then_some(0.0)
    }
    fn actions<F: FnMut(Action<'_>)>(&self, _: usize, s: &[f64], mut emit: F) {
        for (label, dir) in [(0, -1.0), (1, 1.0)] {
            let to = [s[0] + dir * 0.1];
            emit(Action { label, cost: 0.1, duration: 0.1, to_mode: 0, to_state: &to });
        }
    }
}

#[test]
fn tied_actions_are_all_in_the_usage() {
    let p = Corridor { grid: Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap() };
    let settings = SolverSettings { tolerance: 1e-12, parallel: false, ..Default::default() };
    let sol = Solver::new(settings).unwrap().solve(&p, &mut Silent).unwrap();
    assert_eq!(sol.termination, Termination::Converged);
    let mid = 10;
    assert!((sol.values.at(0, mid) - 1.0).abs() < 1e-9, "J(0) = {}", sol.values.at(0, mid));
    // the label names one of the two steps; the usage holds both
    let usage = policy_usage(&p, &sol, 1, |_, label, out: &mut [u64]| {
        if label != NO_ACTION {
            out[0] |= 1 << label;
        }
    });
    assert_eq!(usage.get(0, mid)[0], 0b11, "x = 0: label {}, usage {:b}", sol.policy[mid], usage.get(0, mid)[0]);
    // away from the middle only the way out on that side (and where it leads)
    for node in [3, 7, 13, 17] {
        let side = if node < mid { 0b01 } else { 0b10 };
        assert_eq!(usage.get(0, node)[0], side, "node {node}: usage {:b}", usage.get(0, node)[0]);
    }
}
