//! Rectilinear N-D grids and multilinear interpolation.

use std::ops::ControlFlow;

use serde::{Deserialize, Serialize};

use crate::{Axis, GridError};

/// Largest number of axes a grid may have (2^6 = 64 interpolation corners).
pub const MAX_DIMS: usize = 6;
const MAX_CORNERS: usize = 1 << MAX_DIMS;

/// A rectilinear grid: the tensor product of its axes.
///
/// Nodes are numbered row-major: the last axis varies fastest, so node
/// `(i_0, ..., i_{d-1})` has flat index `sum_k i_k * stride_k`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "GridRepr", into = "GridRepr")]
pub struct Grid {
    axes: Vec<Axis>,
    strides: Vec<usize>,
    len: usize,
}

#[derive(Serialize, Deserialize)]
struct GridRepr {
    axes: Vec<Axis>,
}

impl TryFrom<GridRepr> for Grid {
    type Error = GridError;
    fn try_from(r: GridRepr) -> Result<Self, GridError> {
        Grid::new(r.axes)
    }
}

impl From<Grid> for GridRepr {
    fn from(g: Grid) -> Self {
        GridRepr { axes: g.axes }
    }
}

/// The cell holding a query point: flat offsets of its lower and upper
/// corner along each axis and the fractions in between.
struct Cell {
    d: usize,
    lo: [usize; MAX_DIMS],
    hi: [usize; MAX_DIMS],
    t: [f64; MAX_DIMS],
}

impl Cell {
    /// Visit the corners with non-zero multilinear weight (node, weight), in
    /// mask order; `false` when `f` stopped early.
    #[inline]
    fn for_each_corner(&self, mut f: impl FnMut(usize, f64) -> ControlFlow<()>) -> bool {
        for mask in 0..(1usize << self.d) {
            let mut w = 1.0;
            let mut node = 0;
            for k in 0..self.d {
                if mask >> k & 1 == 1 {
                    w *= self.t[k];
                    node += self.hi[k];
                } else {
                    w *= 1.0 - self.t[k];
                    node += self.lo[k];
                }
            }
            if w > 0.0 && f(node, w).is_break() {
                return false;
            }
        }
        true
    }
}

/// The interpolation stencil of one query point: the grid nodes with
/// non-zero multilinear weight and their weights (which sum to one).
#[derive(Debug, Clone)]
pub struct Stencil {
    len: usize,
    nodes: [usize; MAX_CORNERS],
    weights: [f64; MAX_CORNERS],
}

impl Default for Stencil {
    fn default() -> Self {
        Self { len: 0, nodes: [0; MAX_CORNERS], weights: [0.0; MAX_CORNERS] }
    }
}

impl Stencil {
    /// Flat indices of the contributing nodes.
    pub fn nodes(&self) -> &[usize] {
        &self.nodes[..self.len]
    }

    /// Weights of the contributing nodes, in the order of [`Stencil::nodes`].
    pub fn weights(&self) -> &[f64] {
        &self.weights[..self.len]
    }

    /// Number of contributing nodes.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the query was outside the domain (no node contributes).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Apply the stencil to one mode's values: `sum_k w_k v[n_k]`, or
    /// infinity if any contributing value is infinite or the stencil is empty.
    #[inline]
    pub fn apply(&self, values: &[f64]) -> f64 {
        if self.len == 0 {
            return f64::INFINITY;
        }
        let mut acc = 0.0;
        for k in 0..self.len {
            let v = values[self.nodes[k]];
            if v == f64::INFINITY {
                return f64::INFINITY;
            }
            acc += self.weights[k] * v;
        }
        acc
    }
}

impl Grid {
    /// The cell holding `x`, `None` outside the domain.
    #[inline]
    fn cell(&self, x: &[f64]) -> Option<Cell> {
        let d = self.axes.len();
        let mut c = Cell { d, lo: [0; MAX_DIMS], hi: [0; MAX_DIMS], t: [0.0; MAX_DIMS] };
        for k in 0..d {
            let (i, j, f) = self.axes[k].locate(x[k])?;
            c.lo[k] = i * self.strides[k];
            c.hi[k] = j * self.strides[k];
            c.t[k] = f;
        }
        Some(c)
    }

    /// A grid over the given axes.
    ///
    /// # Errors
    /// No axes, more than [`MAX_DIMS`], or more than `usize::MAX` nodes.
    pub fn new(axes: Vec<Axis>) -> Result<Self, GridError> {
        if axes.is_empty() || axes.len() > MAX_DIMS {
            return Err(GridError::BadDimension { got: axes.len(), max: MAX_DIMS });
        }
        let mut strides = vec![0; axes.len()];
        let mut len: usize = 1;
        for k in (0..axes.len()).rev() {
            strides[k] = len;
            len = len.checked_mul(axes[k].len()).ok_or(GridError::BadDimension { got: axes.len(), max: MAX_DIMS })?;
        }
        Ok(Self { axes, strides, len })
    }

    /// The axes.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Number of axes.
    pub fn dim(&self) -> usize {
        self.axes.len()
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: every axis has at least two points.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Row-major strides.
    pub fn strides(&self) -> &[usize] {
        &self.strides
    }

    /// Multi-index of a flat node index.
    pub fn multi_index(&self, mut node: usize, out: &mut [usize]) {
        for k in 0..self.axes.len() {
            out[k] = node / self.strides[k];
            node %= self.strides[k];
        }
    }

    /// Coordinates of a node, written into `out` (length `dim()`).
    pub fn node_coords(&self, node: usize, out: &mut [f64]) {
        let mut rem = node;
        for k in 0..self.axes.len() {
            let i = rem / self.strides[k];
            rem %= self.strides[k];
            out[k] = self.axes[k].points()[i];
        }
    }

    /// Coordinates of a node as a new vector.
    pub fn coords(&self, node: usize) -> Vec<f64> {
        let mut v = vec![0.0; self.dim()];
        self.node_coords(node, &mut v);
        v
    }

    /// Flat index of a multi-index.
    pub fn flat_index(&self, idx: &[usize]) -> usize {
        idx.iter().zip(&self.strides).map(|(i, s)| i * s).sum()
    }

    /// True when `x` lies in the domain (periodic axes always contain it).
    pub fn contains(&self, x: &[f64]) -> bool {
        x.len() == self.dim() && self.axes.iter().zip(x).all(|(a, &v)| a.locate(v).is_some())
    }

    /// The interpolation stencil of `x`; empty when `x` is outside the domain.
    ///
    /// # Panics
    /// If `x.len() != self.dim()`.
    pub fn stencil(&self, x: &[f64], out: &mut Stencil) {
        assert_eq!(x.len(), self.dim(), "query has {} coordinates, grid has {} axes", x.len(), self.dim());
        out.len = 0;
        let Some(cell) = self.cell(x) else { return };
        cell.for_each_corner(|node, w| {
            out.nodes[out.len] = node;
            out.weights[out.len] = w;
            out.len += 1;
            ControlFlow::Continue(())
        });
    }

    /// Multilinear interpolation of one mode's node values at `x`.
    ///
    /// Returns `f64::INFINITY` outside the domain or when a node with
    /// non-zero weight is infinite; never `NaN` for non-NaN inputs.
    ///
    /// # Panics
    /// If `values.len() != self.len()` or `x.len() != self.dim()`.
    ///
    /// ```
    /// use vfguide_grid::{Axis, Grid};
    /// let g = Grid::new(vec![Axis::uniform(0.0, 1.0, 2).unwrap(), Axis::uniform(0.0, 1.0, 2).unwrap()]).unwrap();
    /// // f(x, y) = x + 2y sampled at the four corners
    /// let v = [0.0, 2.0, 1.0, 3.0];
    /// assert!((g.interpolate(&v, &[0.25, 0.5]) - 1.25).abs() < 1e-12);
    /// assert_eq!(g.interpolate(&v, &[1.5, 0.5]), f64::INFINITY);
    /// ```
    #[inline]
    pub fn interpolate(&self, values: &[f64], x: &[f64]) -> f64 {
        assert_eq!(values.len(), self.len, "value slice does not match the grid");
        if self.axes.len() == 1 {
            return match self.axes[0].locate(x[0]) {
                Some((i, j, t)) => lerp(values[i], values[j], t),
                None => f64::INFINITY,
            };
        }
        if self.axes.len() == 3 {
            return self.interpolate_3d(values, x);
        }
        self.interpolate_nd(values, x)
    }

    /// [`Grid::interpolate`] over the general loop of [`Cell::for_each_corner`].
    fn interpolate_nd(&self, values: &[f64], x: &[f64]) -> f64 {
        let Some(cell) = self.cell(x) else { return f64::INFINITY };
        let mut acc = 0.0;
        let complete = cell.for_each_corner(|node, w| {
            let v = values[node];
            if v == f64::INFINITY {
                return ControlFlow::Break(());
            }
            acc += w * v;
            ControlFlow::Continue(())
        });
        if complete {
            acc
        } else {
            f64::INFINITY
        }
    }

    /// [`Grid::interpolate`] in three dimensions, unrolled: the same corners
    /// in the same order with the same weights (the same bits), without the
    /// general loop over dimensions.
    #[inline(always)]
    fn interpolate_3d(&self, values: &[f64], x: &[f64]) -> f64 {
        let Some((i0, j0, t0)) = self.axes[0].locate(x[0]) else { return f64::INFINITY };
        let Some((i1, j1, t1)) = self.axes[1].locate(x[1]) else { return f64::INFINITY };
        let Some((i2, j2, t2)) = self.axes[2].locate(x[2]) else { return f64::INFINITY };
        let (s0, s1, s2) = (self.strides[0], self.strides[1], self.strides[2]);
        let node = [[i0 * s0, j0 * s0], [i1 * s1, j1 * s1], [i2 * s2, j2 * s2]];
        let f = [[1.0 - t0, t0], [1.0 - t1, t1], [1.0 - t2, t2]];
        // the products of the first two axes' weights, once each: `(f0 * f1) * f2` is the
        // general path's order of multiplication, so the weights keep their bits
        let f01 = [[f[0][0] * f[1][0], f[0][1] * f[1][0]], [f[0][0] * f[1][1], f[0][1] * f[1][1]]];
        let mut acc = 0.0;
        // corner order of `Cell::for_each_corner`: bit k of the mask picks axis k's upper node
        for b2 in 0..2 {
            for b1 in 0..2 {
                for b0 in 0..2 {
                    let w = f01[b1][b0] * f[2][b2];
                    if w > 0.0 {
                        let v = values[node[0][b0] + node[1][b1] + node[2][b2]];
                        if v == f64::INFINITY {
                            return f64::INFINITY;
                        }
                        acc += w * v;
                    }
                }
            }
        }
        acc
    }

    /// Multilinear interpolation over the *finite* corners only: their
    /// weights are renormalised to sum to one, and the result is infinite
    /// only if the finite corners carry less than `min_weight` of the total
    /// weight (or `x` is outside the domain).
    ///
    /// This lets a semi-Lagrangian value iteration grow the reachable set
    /// from a goal smaller than a cell (with [`Grid::interpolate`] a cell
    /// touching one unreached corner would stay infinite for ever), at the
    /// price of optimistic values within one cell of the reachable set's
    /// boundary.
    ///
    /// # Panics
    /// If `values.len() != self.len()` or `x.len() != self.dim()`.
    #[inline(always)]
    pub fn interpolate_finite(&self, values: &[f64], x: &[f64], min_weight: f64) -> f64 {
        assert_eq!(values.len(), self.len, "value slice does not match the grid");
        if self.axes.len() == 1 {
            return interpolate_finite_1d(&self.axes[0], values, x[0], min_weight);
        }
        self.interpolate_finite_nd(values, x, min_weight)
    }

    /// The general case of [`Grid::interpolate_finite`].
    #[inline(never)]
    fn interpolate_finite_nd(&self, values: &[f64], x: &[f64], min_weight: f64) -> f64 {
        let Some(cell) = self.cell(x) else { return f64::INFINITY };
        let mut acc = 0.0;
        let mut wsum = 0.0;
        cell.for_each_corner(|node, w| {
            let v = values[node];
            if v.is_finite() {
                acc += w * v;
                wsum += w;
            }
            ControlFlow::Continue(())
        });
        if wsum > 0.0 && wsum >= min_weight {
            acc / wsum
        } else {
            f64::INFINITY
        }
    }

    /// Interpolated value and gradient at `x` (gradient per unit of each
    /// axis; inside a cell it is the derivative of the multilinear
    /// interpolant, on a breakpoint the one of the cell above it).
    ///
    /// Returns `(INFINITY, [0; d])` where the value is infinite.
    ///
    /// # Panics
    /// If `values.len() != self.len()` or `x.len() != self.dim()`.
    pub fn interpolate_with_gradient(&self, values: &[f64], x: &[f64]) -> (f64, Vec<f64>) {
        assert_eq!(values.len(), self.len, "value slice does not match the grid");
        assert_eq!(x.len(), self.dim());
        let d = self.axes.len();
        let mut grad = vec![0.0; d];
        let mut lo = [0usize; MAX_DIMS];
        let mut hi = [0usize; MAX_DIMS];
        let mut t = [0f64; MAX_DIMS];
        let mut width = [0f64; MAX_DIMS];
        for k in 0..d {
            match self.axes[k].locate(x[k]) {
                Some((i, j, f)) => {
                    lo[k] = i * self.strides[k];
                    hi[k] = j * self.strides[k];
                    t[k] = f;
                    width[k] = self.axes[k].cell_width(i);
                }
                None => return (f64::INFINITY, grad),
            }
        }
        let mut value = 0.0;
        for mask in 0..(1usize << d) {
            let mut node = 0;
            let mut w = 1.0;
            for k in 0..d {
                if mask >> k & 1 == 1 {
                    node += hi[k];
                    w *= t[k];
                } else {
                    node += lo[k];
                    w *= 1.0 - t[k];
                }
            }
            let v = values[node];
            // a corner matters for the value if w > 0, and for the gradient
            // along k if the product of the other weights is > 0
            let mut matters = w > 0.0;
            let mut partial = [0f64; MAX_DIMS];
            for k in 0..d {
                let mut wk = 1.0;
                for j in 0..d {
                    if j != k {
                        wk *= if mask >> j & 1 == 1 { t[j] } else { 1.0 - t[j] };
                    }
                }
                if wk > 0.0 {
                    matters = true;
                    let sign = if mask >> k & 1 == 1 { 1.0 } else { -1.0 };
                    partial[k] = sign * wk / width[k];
                }
            }
            if !matters {
                continue;
            }
            if v == f64::INFINITY {
                return (f64::INFINITY, vec![0.0; d]);
            }
            if w > 0.0 {
                value += w * v;
            }
            for k in 0..d {
                grad[k] += partial[k] * v;
            }
        }
        (value, grad)
    }
}

/// [`Grid::interpolate_finite`] on one axis: the general loop with `d = 1`
/// unrolled, with the same arithmetic (so the same bits).
#[inline(always)]
fn interpolate_finite_1d(axis: &Axis, values: &[f64], x: f64, min_weight: f64) -> f64 {
    let Some((i, j, t)) = axis.locate(x) else {
        return f64::INFINITY;
    };
    let (a, b) = (values[i], values[j]);
    if t == 0.0 && min_weight <= 1.0 {
        // weight 1 on the lower node: acc = 1 * a, wsum = 1
        return if a.is_finite() { a } else { f64::INFINITY };
    }
    lerp_finite(a, b, t, min_weight)
}

/// Two-node interpolation over the finite nodes only, `a` at fraction 0 and
/// `b` at fraction `t`: the arithmetic of [`Grid::interpolate_finite`] on one
/// cell (renormalised weights; infinite when the finite weight is below
/// `min_weight`). Shared so that precomputed-stencil solvers give the same bits.
#[inline(always)]
pub fn lerp_finite(a: f64, b: f64, t: f64, min_weight: f64) -> f64 {
    let w0 = 1.0 - t;
    let mut acc = 0.0;
    let mut wsum = 0.0;
    if w0 > 0.0 && a.is_finite() {
        acc += w0 * a;
        wsum += w0;
    }
    if b.is_finite() {
        acc += t * b;
        wsum += t;
    }
    if wsum == 1.0 && min_weight <= 1.0 {
        acc
    } else if wsum > 0.0 && wsum >= min_weight {
        acc / wsum
    } else {
        f64::INFINITY
    }
}

#[inline]
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    if t == 0.0 {
        a
    } else if t == 1.0 {
        b
    } else if a == f64::INFINITY || b == f64::INFINITY {
        f64::INFINITY
    } else {
        a + (b - a) * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid2() -> Grid {
        Grid::new(vec![Axis::uniform(-1.0, 1.0, 5).unwrap(), Axis::explicit(vec![0.0, 0.5, 2.0]).unwrap()]).unwrap()
    }

    fn sample(g: &Grid, f: impl Fn(&[f64]) -> f64) -> Vec<f64> {
        (0..g.len()).map(|n| f(&g.coords(n))).collect()
    }

    /// The unrolled three-axis read gives the general loop's bits, `inf`
    /// corners and points outside the grid included.
    #[test]
    fn the_three_axis_read_has_the_general_reads_bits() {
        let g = Grid::new(vec![
            Axis::uniform(-3.0, 3.0, 7).unwrap(),
            Axis::explicit(vec![-2.0, -0.5, 0.0, 0.25, 1.0, 4.0]).unwrap(),
            Axis::periodic(0.0, 360.0, 8).unwrap(),
        ])
        .unwrap();
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let values: Vec<f64> = (0..g.len())
            .map(|_| match next() {
                u if u < 0.1 => f64::INFINITY,
                // (no value function holds one, but the unrolled path must agree on it too)
                u if u < 0.13 => f64::NEG_INFINITY,
                _ => 100.0 * next() - 20.0,
            })
            .collect();
        for _ in 0..20_000 {
            // a share of the points on breakpoints (zero weights), some outside
            let mut x = [8.0 * next() - 4.0, 7.0 * next() - 2.5, 400.0 * next() - 20.0];
            if next() < 0.2 {
                x[0] = x[0].round();
            }
            if next() < 0.2 {
                x[2] = (x[2] / 45.0).round() * 45.0;
            }
            let (fast, general) = (g.interpolate(&values, &x), g.interpolate_nd(&values, &x));
            assert_eq!(fast.to_bits(), general.to_bits(), "at {x:?}: {fast} against {general}");
        }
    }

    #[test]
    fn multilinear_functions_are_reproduced_exactly() {
        let g = grid2();
        let f = |x: &[f64]| 1.0 + 2.0 * x[0] - 3.0 * x[1] + 0.5 * x[0] * x[1];
        let v = sample(&g, f);
        for &(a, b) in &[(0.1, 0.2), (-0.9, 1.9), (1.0, 2.0), (-1.0, 0.0), (0.33, 0.77)] {
            let (val, grad) = g.interpolate_with_gradient(&v, &[a, b]);
            assert!((g.interpolate(&v, &[a, b]) - f(&[a, b])).abs() < 1e-12);
            assert!((val - f(&[a, b])).abs() < 1e-12);
            assert!((grad[0] - (2.0 + 0.5 * b)).abs() < 1e-9, "{grad:?}");
            assert!((grad[1] - (-3.0 + 0.5 * a)).abs() < 1e-9, "{grad:?}");
        }
    }

    #[test]
    fn outside_is_infinite() {
        let g = grid2();
        let v = vec![0.0; g.len()];
        assert_eq!(g.interpolate(&v, &[0.0, 2.5]), f64::INFINITY);
        assert_eq!(g.interpolate(&v, &[f64::NAN, 0.0]), f64::INFINITY);
    }

    #[test]
    fn infinity_propagates_only_with_weight() {
        let g = Grid::new(vec![Axis::uniform(0.0, 1.0, 2).unwrap(), Axis::uniform(0.0, 1.0, 2).unwrap()]).unwrap();
        let v = [0.0, 1.0, 2.0, f64::INFINITY];
        assert_eq!(g.interpolate(&v, &[0.5, 0.5]), f64::INFINITY);
        // on the edge x = 0 the infinite corner (1, 1) has zero weight
        let r = g.interpolate(&v, &[0.0, 0.5]);
        assert!((r - 0.5).abs() < 1e-12);
        let (val, grad) = g.interpolate_with_gradient(&v, &[0.0, 0.5]);
        // the gradient along x needs the infinite corner
        assert_eq!(val, f64::INFINITY);
        assert_eq!(grad, vec![0.0, 0.0]);
        let g1 = Grid::new(vec![Axis::uniform(0.0, 1.0, 2).unwrap()]).unwrap();
        assert_eq!(g1.interpolate(&[0.0, f64::INFINITY], &[0.0]), 0.0);
        assert_eq!(g1.interpolate(&[0.0, f64::INFINITY], &[0.5]), f64::INFINITY);
    }

    #[test]
    fn one_axis_finite_interpolation_matches_the_general_case() {
        // a 2-D grid queried on its lower edge runs the general loop with
        // the same weights as the 1-D fast path
        let g1 = Grid::new(vec![Axis::uniform(0.0, 3.0, 4).unwrap()]).unwrap();
        let g2 = Grid::new(vec![Axis::uniform(0.0, 3.0, 4).unwrap(), Axis::uniform(0.0, 1.0, 2).unwrap()]).unwrap();
        let v1 = [1.0, f64::INFINITY, 2.5, 0.3];
        let v2: Vec<f64> = v1.iter().flat_map(|&v| [v, 7.0]).collect();
        for &x in &[0.0, 0.25, 0.5, 1.0, 1.2, 1.999_999, 2.0, 2.7, 3.0, 3.1, -0.1] {
            for &mw in &[1e-6, 0.5, 1.0] {
                let a = g1.interpolate_finite(&v1, &[x], mw);
                let b = g2.interpolate_finite(&v2, &[x, 0.0], mw);
                assert_eq!(a.to_bits(), b.to_bits(), "x = {x}, min_weight = {mw}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn periodic_axis_interpolates_across_the_seam() {
        let g = Grid::new(vec![Axis::periodic(0.0, 360.0, 4).unwrap()]).unwrap();
        let v = [0.0, 1.0, 2.0, 3.0];
        assert!((g.interpolate(&v, &[315.0]) - 1.5).abs() < 1e-12);
        assert!((g.interpolate(&v, &[-45.0]) - 1.5).abs() < 1e-12);
        assert!((g.interpolate(&v, &[405.0]) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn stencil_weights_sum_to_one_and_index_row_major() {
        let g = grid2();
        let mut s = Stencil::default();
        g.stencil(&[0.25, 1.0], &mut s);
        let sum: f64 = s.weights().iter().sum();
        assert!((sum - 1.0).abs() < 1e-12);
        assert_eq!(g.strides(), &[3, 1]);
        let mut idx = [0; 2];
        g.multi_index(7, &mut idx);
        assert_eq!(idx, [2, 1]);
        assert_eq!(g.flat_index(&idx), 7);
    }

    #[test]
    fn dimension_limits() {
        assert!(Grid::new(vec![]).is_err());
        let a = Axis::uniform(0.0, 1.0, 2).unwrap();
        assert!(Grid::new(vec![a.clone(); MAX_DIMS + 1]).is_err());
        assert_eq!(Grid::new(vec![a; MAX_DIMS]).unwrap().len(), 64);
    }
}
