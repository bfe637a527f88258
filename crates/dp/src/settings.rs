//! Solver settings: [`SolverSettings`], the [`InfinityRule`] of
//! interpolation over unreached nodes, and the errors of a solve
//! ([`DpError`]).

use grid::Grid;

/// How the value after an action is read when its interpolation stencil
/// touches unreached (infinite) nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InfinityRule {
    /// Any infinite node with non-zero weight makes the value infinite
    /// (conservative; right when actions move at least a cell, as coasting
    /// node to node does).
    Strict,
    /// Interpolate over the finite nodes only, renormalising their weights,
    /// when they carry at least `min_weight` of the weight
    /// ([`grid::Grid::interpolate_finite`]); needed when one action moves
    /// less than a cell and the goal is smaller than a cell.
    Renormalize {
        /// Least total weight of finite nodes, in (0, 1].
        min_weight: f64,
    },
}

impl InfinityRule {
    /// One mode's `values` on `grid` interpolated at `x` under this rule:
    /// [`Grid::interpolate`] (strict) or [`Grid::interpolate_finite`]
    /// (renormalised). The one place the rule is applied: the solver's
    /// Bellman reads and guidance's reads of a stored table
    /// (`guidance::view::read`) both come here.
    #[inline]
    pub fn interpolate(self, grid: &Grid, values: &[f64], x: &[f64]) -> f64 {
        match self {
            InfinityRule::Strict => grid.interpolate(values, x),
            InfinityRule::Renormalize { min_weight } => grid.interpolate_finite(values, x, min_weight),
        }
    }
}

/// Solver settings, validated by [`SolverSettings::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSettings {
    /// Stop when the largest change of a finite value in one sweep is below
    /// this (units of cost) and no value changed finiteness.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// `true`: block-Jacobi across modes, modes swept in parallel (rayon);
    /// `false`: Gauss-Seidel across modes, sequential and in place (fewer
    /// sweeps, one core). Problems with switches
    /// ([`HybridProblem::switches`](crate::HybridProblem::switches)) are
    /// always swept node by node, in place.
    pub parallel: bool,
    /// How unreached nodes enter interpolation.
    pub infinity: InfinityRule,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self { tolerance: 1e-9, max_iterations: 10_000, parallel: true, infinity: InfinityRule::Strict }
    }
}

/// Invalid solver settings or problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DpError {
    /// Tolerance must be finite and > 0.
    #[error("tolerance must be a finite number > 0, got {0}")]
    BadTolerance(f64),
    /// The iteration cap must be >= 1.
    #[error("max_iterations must be at least 1")]
    NoIterations,
    /// The renormalisation weight must be in (0, 1].
    #[error("InfinityRule::Renormalize needs 0 < min_weight <= 1, got {0}")]
    BadMinWeight(f64),
    /// The problem has no modes.
    #[error("the problem has no modes")]
    NoModes,
    /// A warm-start table does not fit the problem.
    #[error("initial table has {got_modes} modes x {got_nodes} nodes, the problem has {modes} x {nodes}")]
    InitialMismatch {
        /// Modes in the table.
        got_modes: usize,
        /// Nodes in the table.
        got_nodes: usize,
        /// Modes in the problem.
        modes: usize,
        /// Nodes in the problem.
        nodes: usize,
    },
    /// A switch has a negative or non-finite cost, or leads to no mode.
    #[error("mode {mode}: switch {label} to mode {to_mode} has cost {cost}; costs must be finite and >= 0 and the mode must exist")]
    BadSwitch {
        /// Mode the switch leaves.
        mode: usize,
        /// Switch label.
        label: u32,
        /// Mode it leads to.
        to_mode: usize,
        /// Cost reported.
        cost: f64,
    },
    /// The problem asks for something this solver does not do (the message
    /// says what, and what does it).
    #[error("{0}")]
    Unsupported(String),
    /// An action reported a negative or non-finite cost.
    #[error("mode {mode}, node {node}: action {label} has cost {cost}; costs must be finite and >= 0")]
    BadCost {
        /// Mode.
        mode: usize,
        /// Node.
        node: usize,
        /// Action label.
        label: u32,
        /// Cost reported.
        cost: f64,
    },
}

impl SolverSettings {
    /// Check the settings.
    ///
    /// # Errors
    /// [`DpError::BadTolerance`] or [`DpError::NoIterations`].
    pub fn check(self) -> Result<Self, DpError> {
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(DpError::BadTolerance(self.tolerance));
        }
        if self.max_iterations == 0 {
            return Err(DpError::NoIterations);
        }
        if let InfinityRule::Renormalize { min_weight } = self.infinity {
            if !(min_weight > 0.0 && min_weight <= 1.0) {
                return Err(DpError::BadMinWeight(min_weight));
            }
        }
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_decides_how_an_unreached_corner_is_read() {
        let grid = Grid::new(vec![grid::Axis::uniform(0.0, 2.0, 3).unwrap()]).unwrap();
        let values = [1.0, 2.0, f64::INFINITY];
        assert_eq!(InfinityRule::Strict.interpolate(&grid, &values, &[1.5]), f64::INFINITY);
        let renormalise = InfinityRule::Renormalize { min_weight: 1e-6 };
        assert_eq!(renormalise.interpolate(&grid, &values, &[1.5]), 2.0);
        // both agree inside the reached region
        assert_eq!(InfinityRule::Strict.interpolate(&grid, &values, &[0.5]), 1.5);
        assert_eq!(renormalise.interpolate(&grid, &values, &[0.5]), 1.5);
    }
}
