//! The work of one Bellman sweep of a problem, for throughput figures
//! (ns per node and action, docs/PERFORMANCE.md).

use crate::HybridProblem;

/// What one Bellman sweep of a problem evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Work {
    /// `(mode, node)` pairs updated (terminal and inadmissible nodes excluded).
    pub nodes: u64,
    /// Actions evaluated, summed over those pairs (one interpolated read
    /// each; instantaneous switches excluded).
    pub node_actions: u64,
    /// Instantaneous switches, summed over those pairs (applied by the
    /// switch closure without a read).
    pub node_switches: u64,
}

/// Count the work of one sweep: every action [`HybridProblem::actions`]
/// emits from every node that a sweep updates. As costly as a sweep without
/// the reads: for benchmarks, not for solves.
pub fn work_per_sweep<P: HybridProblem>(problem: &P) -> Work {
    let grid = problem.grid();
    let mut x = vec![0.0; grid.dim()];
    let mut w = Work::default();
    for mode in 0..problem.n_modes() {
        let switches = problem.switches(mode);
        for node in 0..grid.len() {
            grid.node_coords(node, &mut x);
            if problem.terminal(mode, &x).is_some() || !problem.admissible(mode, &x) {
                continue;
            }
            w.nodes += 1;
            w.node_switches += switches.len() as u64;
            problem.actions(mode, &x, |a| {
                if !switches.iter().any(|s| s.label == a.label) {
                    w.node_actions += 1;
                }
            });
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Action, Switch};
    use grid::{Axis, Grid};
    use std::borrow::Cow;

    struct Two(Grid);
    impl HybridProblem for Two {
        fn n_modes(&self) -> usize {
            2
        }
        fn grid(&self) -> &Grid {
            &self.0
        }
        fn terminal(&self, mode: usize, s: &[f64]) -> Option<f64> {
            (mode == 0 && s[0] == 0.0).then_some(0.0)
        }
        fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, s: &[f64], mut emit: F) {
            let to = [s[0] - 1.0];
            emit(Action { label: 0, cost: 1.0, duration: 1.0, to_mode: mode, to_state: &to });
            emit(Action { label: 7, cost: 0.0, duration: 0.0, to_mode: 1 - mode, to_state: s });
        }
        fn switches(&self, mode: usize) -> Cow<'_, [Switch]> {
            Cow::Owned(vec![Switch { label: 7, cost: 0.0, to_mode: 1 - mode }])
        }
    }

    #[test]
    fn counts_reads_and_switches_off_the_goal() {
        let p = Two(Grid::new(vec![Axis::uniform(0.0, 4.0, 5).unwrap()]).unwrap());
        // 10 pairs, one terminal; one read and one switch from each of the other 9
        assert_eq!(work_per_sweep(&p), Work { nodes: 9, node_actions: 9, node_switches: 9 });
    }
}
