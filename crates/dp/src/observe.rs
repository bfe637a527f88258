//! Progress reporting: the [`Observer`] a solve reports each sweep to, the
//! [`Progress`] it reports, and the [`Silent`] observer.

use std::ops::ControlFlow;
use std::time::Duration;

/// Progress of one sweep, handed to the [`Observer`].
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Sweeps done.
    pub iteration: usize,
    /// Largest change of a finite value in this sweep (`inf` if some value
    /// became finite).
    pub residual: f64,
    /// Number of finite values.
    pub finite: usize,
    /// Total number of values.
    pub total: usize,
    /// Time since the solve started.
    pub elapsed: Duration,
}

/// Receives progress after every sweep; return `ControlFlow::Break(())` to stop.
///
/// An observer may also take checkpoints: after each full iteration (a
/// Bellman sweep and the policy-evaluation sweeps after it) that does not end
/// the solve, the solver asks [`Observer::checkpoint_due`] and, if so, hands
/// the values to [`Observer::on_checkpoint`]. A solve resumed from them
/// ([`crate::Solver::resume`]) continues exactly as the uninterrupted one
/// would have (bit for bit, when the sweeps themselves are deterministic:
/// one thread, or the generic solver's block-Jacobi modes).
pub trait Observer {
    /// Called after each sweep.
    fn on_sweep(&mut self, progress: &Progress) -> ControlFlow<()>;

    /// Whether to take a checkpoint after iteration `iteration` (default: never).
    fn checkpoint_due(&mut self, _iteration: usize) -> bool {
        false
    }

    /// The state of the solve after an iteration.
    fn on_checkpoint(&mut self, _checkpoint: &Checkpoint) {}
}

/// The state of a solve between two iterations, from which it continues as
/// if it had not stopped ([`crate::Solver::resume`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Checkpoint {
    /// Iterations done (each a Bellman sweep and its policy-evaluation sweeps).
    pub iterations: usize,
    /// The values, mode-major.
    pub values: Vec<f64>,
    /// The policy labels, mode-major (as [`crate::Solution::policy`]).
    pub policy: Vec<u32>,
    /// Per-value state private to the solver that took the checkpoint (the
    /// horizontal-plane kernel's move choices); empty for the generic solver,
    /// whose Bellman sweeps rebuild everything but the values.
    pub aux: Vec<u32>,
}

/// An observer that does nothing.
pub struct Silent;

impl Observer for Silent {
    fn on_sweep(&mut self, _: &Progress) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl<F: FnMut(&Progress) -> ControlFlow<()>> Observer for F {
    fn on_sweep(&mut self, p: &Progress) -> ControlFlow<()> {
        self(p)
    }
}
