//! Value tables: one value per (mode, grid node).

use serde::{Deserialize, Serialize};

use crate::{Grid, GridError, RadialBound};

/// Values of a hybrid-state function on a grid: `modes` blocks of
/// `grid.len()` values, mode-major (`values[mode * grid.len() + node]`).
///
/// Infinite entries mean "goal not reachable from here"; `NaN` is rejected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValueTable {
    grid: Grid,
    modes: usize,
    values: Vec<f64>,
    #[serde(skip)]
    bounds: Bounds,
}

/// The [`RadialBound`] of every mode, derived from the values on first use
/// (never serialised, no part in equality, reset when the values change).
#[derive(Debug, Clone, Default)]
struct Bounds(std::sync::OnceLock<Vec<RadialBound>>);

impl PartialEq for Bounds {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl ValueTable {
    /// A table filled with `fill`.
    pub fn filled(grid: Grid, modes: usize, fill: f64) -> Self {
        let values = vec![fill; grid.len() * modes];
        Self { grid, modes, values, bounds: Bounds::default() }
    }

    /// A table from values laid out mode-major.
    ///
    /// # Errors
    /// [`GridError::SizeMismatch`] when `values.len() != modes * grid.len()`,
    /// [`GridError::BadParameter`] when a value is `NaN` or `-inf`.
    pub fn new(grid: Grid, modes: usize, values: Vec<f64>) -> Result<Self, GridError> {
        if modes == 0 || modes.checked_mul(grid.len()) != Some(values.len()) {
            return Err(GridError::SizeMismatch { got: values.len(), expected: grid.len(), modes });
        }
        if let Some(i) = values.iter().position(|v| v.is_nan() || *v == f64::NEG_INFINITY) {
            let n = grid.len();
            return Err(GridError::BadParameter {
                axis: "values".into(),
                what: format!(
                    "entry {i} (mode {}, node {}) is {}, values must be finite or +inf",
                    i / n,
                    i % n,
                    values[i]
                ),
            });
        }
        Ok(Self { grid, modes, values, bounds: Bounds::default() })
    }

    /// The grid shared by all modes.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Number of modes.
    pub fn modes(&self) -> usize {
        self.modes
    }

    /// All values, mode-major.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// All values, mode-major, mutable.
    pub fn values_mut(&mut self) -> &mut [f64] {
        self.bounds = Bounds::default();
        &mut self.values
    }

    /// Consume into the grid and values.
    pub fn into_parts(self) -> (Grid, usize, Vec<f64>) {
        (self.grid, self.modes, self.values)
    }

    /// The values of one mode.
    ///
    /// # Panics
    /// If `mode >= self.modes()`.
    #[inline]
    pub fn mode(&self, mode: usize) -> &[f64] {
        let n = self.grid.len();
        &self.values[mode * n..(mode + 1) * n]
    }

    /// A lower bound of every strict read of `mode` ([`ValueTable::interpolate`])
    /// that costs a square root ([`RadialBound`]); computed from the values on
    /// first use (a pass over the table).
    ///
    /// # Panics
    /// If `mode >= self.modes()`.
    #[inline]
    pub fn radial_bound(&self, mode: usize) -> &RadialBound {
        &self.bounds.0.get_or_init(|| (0..self.modes).map(|m| RadialBound::of(self, m)).collect())[mode]
    }

    /// Value at a node.
    #[inline]
    pub fn at(&self, mode: usize, node: usize) -> f64 {
        self.values[mode * self.grid.len() + node]
    }

    /// Interpolated value of `mode` at continuous state `x`
    /// (infinite outside the domain).
    #[inline]
    pub fn interpolate(&self, mode: usize, x: &[f64]) -> f64 {
        self.grid.interpolate(self.mode(mode), x)
    }

    /// Interpolated value of `mode` at `x` over the finite corners only,
    /// renormalised by their weight, if that weight is at least `min_weight`
    /// (see [`Grid::interpolate_finite`]); infinite otherwise.
    #[inline]
    pub fn interpolate_finite(&self, mode: usize, x: &[f64], min_weight: f64) -> f64 {
        self.grid.interpolate_finite(self.mode(mode), x, min_weight)
    }

    /// Number of finite entries.
    pub fn finite_count(&self) -> usize {
        self.values.iter().filter(|v| v.is_finite()).count()
    }
}
