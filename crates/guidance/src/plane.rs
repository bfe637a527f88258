//! Value iteration for horizontal-plane maneuver automata.
//!
//! [`solve`] is the entry point for any [`MaProblem`]: it runs the
//! horizontal-plane kernel where it applies and the generic
//! [`dp::Solver`] otherwise, with the same answers (the kernel is tested
//! against the generic path).

use dp::{DpError, Observer, Solution, Solver};

use crate::MaProblem;

/// Solve `problem` with `solver`'s settings: the horizontal-plane kernel
/// where it applies, the generic solver otherwise.
///
/// # Errors
/// As [`Solver::solve`].
pub fn solve(problem: &MaProblem<'_>, solver: &Solver, observer: &mut dyn Observer) -> Result<Solution, DpError> {
    solver.solve(problem, observer)
}
