//! Where a sweep reads and writes values ([`Store`]: [`JacobiStore`] across
//! modes, [`InPlaceStore`] for all modes in place) and how the value after
//! an action is interpolated under an [`InfinityRule`] ([`interp`]).

use grid::Grid;

use crate::InfinityRule;

/// Interpolate `values` (one mode) at `x` under `rule`.
#[inline]
pub(crate) fn interp(grid: &Grid, values: &[f64], x: &[f64], rule: InfinityRule) -> f64 {
    rule.interpolate(grid, values, x)
}

/// Where a sweep reads node values.
pub(crate) trait Values {
    /// The node values of `to_mode`, as [`Store::read`] sees them, as a
    /// slice and the offset of the mode in it (`to_off = to_mode * n`).
    fn values(&self, to_mode: usize, to_off: usize) -> (&[f64], usize);
}

/// Where a sweep reads and writes values.
pub(crate) trait Store: Values {
    /// Interpolated value of `to_mode` at `x`.
    fn read(&self, grid: &Grid, to_mode: usize, x: &[f64]) -> f64;

    /// Current value of a node of the mode being swept.
    fn get(&self, node: usize) -> f64;
    /// Set a node of the mode being swept.
    fn set(&mut self, node: usize, v: f64);
}

/// Block-Jacobi across modes: other modes read from the last sweep, the
/// swept mode in place.
pub(crate) struct JacobiStore<'a> {
    /// The whole table as the last sweep left it.
    pub(crate) old: &'a [f64],
    /// The values of the mode being swept, updated in place.
    pub(crate) block: &'a mut [f64],
    /// The mode being swept.
    pub(crate) mode: usize,
    /// Nodes per mode.
    pub(crate) n: usize,
    /// How unreached nodes enter interpolation.
    pub(crate) rule: InfinityRule,
}

impl Values for JacobiStore<'_> {
    #[inline]
    fn values(&self, to_mode: usize, to_off: usize) -> (&[f64], usize) {
        if to_mode == self.mode {
            (self.block, 0)
        } else {
            (self.old, to_off)
        }
    }
}

impl Store for JacobiStore<'_> {
    #[inline]
    fn read(&self, grid: &Grid, to_mode: usize, x: &[f64]) -> f64 {
        if to_mode == self.mode {
            interp(grid, self.block, x, self.rule)
        } else {
            interp(grid, &self.old[to_mode * self.n..(to_mode + 1) * self.n], x, self.rule)
        }
    }

    #[inline]
    fn get(&self, node: usize) -> f64 {
        self.block[node]
    }
    #[inline]
    fn set(&mut self, node: usize, v: f64) {
        self.block[node] = v;
    }
}

/// Gauss-Seidel across all modes: everything in place.
pub(crate) struct InPlaceStore<'a> {
    /// The whole table, updated in place.
    pub(crate) all: &'a mut [f64],
    /// The mode being swept.
    pub(crate) mode: usize,
    /// Nodes per mode.
    pub(crate) n: usize,
    /// How unreached nodes enter interpolation.
    pub(crate) rule: InfinityRule,
}

impl Values for InPlaceStore<'_> {
    #[inline]
    fn values(&self, _to_mode: usize, to_off: usize) -> (&[f64], usize) {
        (self.all, to_off)
    }
}

impl Store for InPlaceStore<'_> {
    #[inline]
    fn read(&self, grid: &Grid, to_mode: usize, x: &[f64]) -> f64 {
        interp(grid, &self.all[to_mode * self.n..(to_mode + 1) * self.n], x, self.rule)
    }

    #[inline]
    fn get(&self, node: usize) -> f64 {
        self.all[self.mode * self.n + node]
    }
    #[inline]
    fn set(&mut self, node: usize, v: f64) {
        self.all[self.mode * self.n + node] = v;
    }
}

/// The whole table, read only (the read phase of the causal row schedule,
/// shared by the threads).
pub(crate) struct Frozen<'a>(pub(crate) &'a [f64]);

impl Values for Frozen<'_> {
    #[inline]
    fn values(&self, _to_mode: usize, to_off: usize) -> (&[f64], usize) {
        (self.0, to_off)
    }
}
