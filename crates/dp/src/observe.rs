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
pub trait Observer {
    /// Called after each sweep.
    fn on_sweep(&mut self, progress: &Progress) -> ControlFlow<()>;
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
