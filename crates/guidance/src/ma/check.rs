//! Whether an automaton, a grid, a goal and a coasting rule pose a problem
//! [`MaProblem::new`] can build and the DP can solve.

use automaton::{Automaton, Kinematics};
use grid::Grid;

#[cfg(doc)]
use super::MaProblem;
use super::{CoastRule, Goal};

/// Why a value-function problem cannot be posed as given (see [`check_problem`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    /// The grid's dimension is not the automaton's state dimension.
    #[error("the grid has {grid} axes, but automaton `{automaton}` ({kinematics} kinematics) has a {state}-dimensional state ({labels}); give one axis per state component")]
    Dimension {
        /// Automaton name.
        automaton: String,
        /// Its kinematics.
        kinematics: Kinematics,
        /// Axes of the grid.
        grid: usize,
        /// State dimension of the kinematics.
        state: usize,
        /// State component labels.
        labels: String,
    },
    /// No goal trim, or a goal trim index that is not a trim.
    #[error("goal trims {trims:?}: give at least one trim index below {n_trims}")]
    GoalTrims {
        /// The goal trim indices given.
        trims: Vec<usize>,
        /// Number of trims.
        n_trims: usize,
    },
    /// The goal tolerances are negative or not finite.
    #[error("goal tolerance: position {position_ft} ft, heading {heading_deg} deg; both must be finite and >= 0")]
    GoalTolerance {
        /// Position tolerance, ft.
        position_ft: f64,
        /// Heading tolerance, deg.
        heading_deg: f64,
    },
    /// The goal (the origin of the goal frame) is outside the grid.
    #[error("the goal is outside the grid: the state is relative to the goal, so every axis must contain 0, but axis `{axis}` spans [{min}, {max}]")]
    GoalOutside {
        /// The axis (name or index) that misses 0.
        axis: String,
        /// Its smallest breakpoint.
        min: f64,
        /// Its largest breakpoint.
        max: f64,
    },
    /// A coasting step of zero (or negative, or not finite) time.
    #[error("coasting rule `{rule}`: a coasting step must last a finite time > 0 s (and for `geometric`, max_s >= min_s and a ratio > 1); a step of 0 s never moves")]
    Coast {
        /// The rule as it would be recorded.
        rule: String,
    },
}

/// Check that `automaton`, `grid`, `goal` and `coast` pose a problem
/// [`MaProblem::new`] can build and the DP can solve: one axis per state
/// component, goal trims that exist with finite tolerances >= 0, a goal
/// inside the grid (every axis contains 0, the goal frame's origin), and
/// coasting steps of positive, finite length. `vfguide solve` calls it
/// before solving.
///
/// # Errors
/// The first [`ProblemError`] found.
pub fn check_problem(automaton: &Automaton, grid: &Grid, goal: &Goal, coast: CoastRule) -> Result<(), ProblemError> {
    let kin = automaton.kinematics();
    if grid.dim() != kin.state_dim() {
        return Err(ProblemError::Dimension {
            automaton: automaton.name().into(),
            kinematics: kin,
            grid: grid.dim(),
            state: kin.state_dim(),
            labels: kin.state_labels().join(", "),
        });
    }
    if goal.trims.is_empty() || goal.trims.iter().any(|&t| t >= automaton.n_trims()) {
        return Err(ProblemError::GoalTrims { trims: goal.trims.clone(), n_trims: automaton.n_trims() });
    }
    let (p, h) = (goal.position_tolerance, goal.heading_tolerance_deg);
    if !(p.is_finite() && p >= 0.0 && h.is_finite() && h >= 0.0) {
        return Err(ProblemError::GoalTolerance { position_ft: p, heading_deg: h });
    }
    for (k, a) in grid.axes().iter().enumerate() {
        if a.locate(0.0).is_none() {
            let axis = if a.name().is_empty() { format!("#{}", k + 1) } else { a.name().to_string() };
            return Err(ProblemError::GoalOutside { axis, min: a.min(), max: a.max() });
        }
    }
    if !coast.is_valid() {
        return Err(ProblemError::Coast { rule: coast.to_metadata() });
    }
    Ok(())
}
