//! The translation fast path ([`HybridProblem::shifts`]): each mode's
//! shifts compiled once into index offsets and interpolation weights
//! ([`CompiledShifts`]), and the Bellman update of a node from them by index
//! arithmetic ([`update_node_shifts`]), with the prune, tie rule,
//! [`InfinityRule`] and cost check of the generic path.

use grid::{Grid, MAX_DIMS};

use crate::bellman::finish_node;
use crate::evaluate::PolicyStep;
use crate::store::Store;
use crate::{DpError, HybridProblem, InfinityRule, Shift, NO_ACTION, TIE};

/// "No shift" in the per-node shift records of the fast path.
pub(crate) const NO_SHIFT: u32 = u32::MAX;

/// The shifts of all modes compiled to index offsets and weights
/// ([`HybridProblem::shifts`] on a grid of uniform, non-periodic axes).
pub(crate) struct CompiledShifts {
    /// Every mode's compiled shifts, mode after mode.
    pub(crate) list: Vec<CompiledShift>,
    /// Corners `(flat offset from the lower corner, weight)` with weight > 0,
    /// in the order of the generic interpolation.
    corners: Vec<(usize, f64)>,
    /// Per mode, its shifts (`None`: the generic path).
    pub(crate) modes: Vec<Option<ModeShifts>>,
    /// Grid dimension.
    pub(crate) dim: usize,
    /// How unreached nodes enter interpolation.
    pub(crate) rule: InfinityRule,
}

/// The compiled shifts of one mode.
pub(crate) struct ModeShifts {
    /// Range in [`CompiledShifts::list`].
    range: std::ops::Range<usize>,
    /// The first shift with a bad cost (reported at the first node updated).
    bad: Option<(u32, f64)>,
    /// On one axis, nodes `lo0 <= i <= hi0` have every successor inside.
    lo0: isize,
    /// See `lo0`.
    hi0: isize,
    /// Index boxes `(lo, hi)` of the nodes whose successor under some shift
    /// may fall into its target mode's [`HybridProblem::terminal_box`]
    /// (updated by the generic path), and the box around all of them.
    near_terminal: Vec<([isize; MAX_DIMS], [isize; MAX_DIMS])>,
    near_terminal_hull: ([isize; MAX_DIMS], [isize; MAX_DIMS]),
}

impl ModeShifts {
    /// The mode's shifts in [`CompiledShifts::list`].
    pub(crate) fn range(&self) -> std::ops::Range<usize> {
        self.range.clone()
    }

    /// The first shift with a bad cost, if any.
    pub(crate) fn bad(&self) -> Option<(u32, f64)> {
        self.bad
    }

    /// Index of the mode's first shift in [`CompiledShifts::list`].
    pub(crate) fn start(&self) -> usize {
        self.range.start
    }

    /// Whether some node with axis-0 index `i0` may be [`ModeShifts::near_terminal`].
    #[inline]
    pub(crate) fn row_near_terminal(&self, i0: isize) -> bool {
        let (lo, hi) = &self.near_terminal_hull;
        !self.near_terminal.is_empty() && i0 >= lo[0] && i0 <= hi[0]
    }

    /// Whether the node with multi-index `idx` (of a `dim`-axis grid) must
    /// take the generic path: a successor may be terminal off the nodes.
    #[inline(always)]
    pub(crate) fn near_terminal(&self, idx: &[isize; MAX_DIMS], dim: usize) -> bool {
        let within =
            |(lo, hi): &([isize; MAX_DIMS], [isize; MAX_DIMS])| (0..dim).all(|a| idx[a] >= lo[a] && idx[a] <= hi[a]);
        !self.near_terminal.is_empty() && within(&self.near_terminal_hull) && self.near_terminal.iter().any(within)
    }
}

/// One shift as index arithmetic. `repr(C)` keeps what the evaluation
/// sweeps read in the first cache line.
#[derive(Debug, Clone)]
#[repr(C)]
pub(crate) struct CompiledShift {
    /// Cost of the shift.
    pub(crate) cost: f64,
    /// Flat offset of the lower corner of the successor's cell.
    pub(crate) off: isize,
    /// `to_mode * n`: where the mode's values start in the value table.
    pub(crate) to_off: usize,
    /// Fraction along axis 0 (the one-axis formulas), `1 - t0` and
    /// `(1 - t0) + t0`.
    pub(crate) t0: f64,
    w0: f64,
    wsum: f64,
    /// What `Renormalize` does with two finite corners on one axis.
    both_finite: BothFiniteRule,
    /// Range in [`CompiledShifts::corners`].
    corners: (u32, u32),
    /// On two axes, the same corners inline: `(offset, weight)`, the first
    /// `n_quad` of them used.
    quad: [(u32, f64); 4],
    /// See `quad`.
    n_quad: u32,
    /// Label of the shift.
    pub(crate) label: u32,
    /// Mode after the shift.
    pub(crate) to_mode: usize,
    /// Axis-0 index offsets `(first, last)` of the rows of the
    /// successor's interpolation corners (of weight > 0) from the node's
    /// row: what the causal row schedule ([`crate::causal`]) checks.
    pub(crate) rows0: (isize, isize),
    /// Multi-indices `lo[a] <= i[a] <= hi[a]` land inside the domain.
    pub(crate) lo: [isize; MAX_DIMS],
    /// See `lo`.
    pub(crate) hi: [isize; MAX_DIMS],
}

/// The end of [`Grid::interpolate_finite`] on one axis with both corners
/// finite, decided once per shift from its weight sum.
#[derive(Debug, Clone, Copy)]
enum BothFiniteRule {
    /// The weights sum to exactly one: the weighted sum.
    Whole,
    /// Divide by the weight sum.
    Divide,
    /// The weight sum is below `min_weight`.
    Infinite,
}

impl CompiledShifts {
    /// Compile the problem's shifts; modes without shifts, or every mode
    /// when an axis is not uniform or is periodic, use the generic path.
    pub(crate) fn compile<P: HybridProblem>(problem: &P, grid: &Grid, rule: InfinityRule) -> CompiledShifts {
        let d = grid.dim();
        let m = problem.n_modes();
        let mut out = CompiledShifts {
            list: Vec::new(),
            corners: Vec::new(),
            modes: (0..m).map(|_| None).collect(),
            dim: d,
            rule,
        };
        if grid.axes().iter().any(|a| a.uniform_step().is_none()) {
            return out;
        }
        for mode in 0..m {
            let Some(shifts) = problem.shifts(mode) else { continue };
            let start = out.list.len();
            let mut bad = None;
            for sh in &shifts {
                if bad.is_none() && !(sh.cost >= 0.0 && sh.cost.is_finite()) {
                    bad = Some((sh.label, sh.cost));
                }
                let c = CompiledShift::new(sh, grid, rule, &mut out.corners);
                out.list.push(c);
            }
            let list = &out.list[start..];
            let lo0 = list.iter().map(|c| c.lo[0]).max().unwrap_or(0);
            let hi0 = list.iter().map(|c| c.hi[0]).min().unwrap_or(isize::MAX);
            let near_terminal: Vec<_> = shifts
                .iter()
                .filter_map(|sh| problem.terminal_box(sh.to_mode).and_then(|b| node_box(grid, &sh.delta, &b)))
                .collect();
            let mut hull = ([isize::MAX; MAX_DIMS], [isize::MIN; MAX_DIMS]);
            for (lo, hi) in &near_terminal {
                for a in 0..d {
                    hull.0[a] = hull.0[a].min(lo[a]);
                    hull.1[a] = hull.1[a].max(hi[a]);
                }
            }
            out.modes[mode] = Some(ModeShifts {
                range: start..out.list.len(),
                bad,
                lo0,
                hi0,
                near_terminal,
                near_terminal_hull: hull,
            });
        }
        out
    }

    /// No fast path for any mode.
    pub(crate) fn none(m: usize, dim: usize, rule: InfinityRule) -> CompiledShifts {
        CompiledShifts { list: Vec::new(), corners: Vec::new(), modes: (0..m).map(|_| None).collect(), dim, rule }
    }

    /// The compiled shifts of `mode`, `None` for the generic path.
    pub(crate) fn mode(&self, mode: usize) -> Option<(&CompiledShifts, &ModeShifts)> {
        self.modes[mode].as_ref().map(|f| (self, f))
    }

    /// Whether the node with multi-index `idx` has its successor inside.
    #[inline(always)]
    fn inside(&self, sh: &CompiledShift, idx: &[isize; MAX_DIMS]) -> bool {
        if self.dim == 1 {
            return idx[0] >= sh.lo[0] && idx[0] <= sh.hi[0];
        }
        (0..self.dim).all(|a| idx[a] >= sh.lo[a] && idx[a] <= sh.hi[a])
    }

    /// Interpolated value of the successor whose lower corner is `base`,
    /// with the arithmetic of [`interp`](crate::store::interp) (same bits for the same fraction).
    #[inline(always)]
    pub(crate) fn value(&self, sh: &CompiledShift, vals: &[f64], base: usize) -> f64 {
        if self.dim == 1 {
            return match self.rule {
                InfinityRule::Strict => value_1d_strict(sh.t0, vals, base),
                InfinityRule::Renormalize { min_weight } => value_1d_finite(sh, vals, base, min_weight),
            };
        }
        let corners = &self.corners[sh.corners.0 as usize..sh.corners.1 as usize];
        match self.rule {
            InfinityRule::Strict => {
                let mut acc = 0.0;
                for &(o, w) in corners {
                    let v = vals[base + o];
                    if v == f64::INFINITY {
                        return f64::INFINITY;
                    }
                    acc += w * v;
                }
                acc
            }
            InfinityRule::Renormalize { min_weight } => {
                let mut acc = 0.0;
                let mut wsum = 0.0;
                for &(o, w) in corners {
                    let v = vals[base + o];
                    if v.is_finite() {
                        acc += w * v;
                        wsum += w;
                    }
                }
                if wsum > 0.0 && wsum >= min_weight {
                    acc / wsum
                } else {
                    f64::INFINITY
                }
            }
        }
    }
}

/// The index box of the nodes `s` of a grid of uniform axes with `s + delta`
/// in `bounds` (widened by a thousandth of a cell against rounding), `None`
/// if there are none.
fn node_box(
    grid: &Grid,
    delta: &[f64; MAX_DIMS],
    bounds: &[(f64, f64); MAX_DIMS],
) -> Option<([isize; MAX_DIMS], [isize; MAX_DIMS])> {
    let mut lo = [0isize; MAX_DIMS];
    let mut hi = [0isize; MAX_DIMS];
    for (a, axis) in grid.axes().iter().enumerate() {
        let h = axis.uniform_step()?;
        let (min, n) = (axis.min(), axis.len() as f64);
        let (b0, b1) = bounds[a];
        let first = ((b0 - delta[a] - min) / h - 1e-3).ceil().max(0.0);
        let last = ((b1 - delta[a] - min) / h + 1e-3).floor().min(n - 1.0);
        if first.is_nan() || last.is_nan() || first > last {
            return None;
        }
        (lo[a], hi[a]) = (first as isize, last as isize);
    }
    Some((lo, hi))
}

impl CompiledShift {
    /// Compile one shift; its interpolation corners are appended to
    /// `corners` ([`CompiledShifts::corners`]).
    fn new(sh: &Shift, grid: &Grid, rule: InfinityRule, corners: &mut Vec<(usize, f64)>) -> CompiledShift {
        let d = grid.dim();
        let mut c = CompiledShift {
            label: sh.label,
            cost: sh.cost,
            to_mode: sh.to_mode,
            to_off: sh.to_mode * grid.len(),
            off: 0,
            rows0: (0, 0),
            lo: [0; MAX_DIMS],
            hi: [-1; MAX_DIMS],
            t0: 0.0,
            w0: 1.0,
            wsum: 1.0,
            both_finite: BothFiniteRule::Whole,
            corners: (0, 0),
            quad: [(0, 0.0); 4],
            n_quad: 0,
        };
        let mut t = [0.0; MAX_DIMS];
        let mut valid = true;
        for (a, axis) in grid.axes().iter().enumerate() {
            match axis.uniform_shift(sh.delta[a]) {
                Some((k, f)) if k.unsigned_abs() < axis.len() as u64 => {
                    let k = k as isize;
                    let len = axis.len() as isize;
                    c.lo[a] = (-k).max(0);
                    c.hi[a] = len - 1 - k - isize::from(f > 0.0);
                    c.off += k * grid.strides()[a] as isize;
                    t[a] = f;
                    if a == 0 {
                        c.rows0 = (k, k + isize::from(f > 0.0));
                    }
                }
                _ => valid = false,
            }
        }
        if !valid {
            // never lands inside the domain
            c.lo = [0; MAX_DIMS];
            c.hi = [-1; MAX_DIMS];
            c.off = 0;
        }
        c.t0 = t[0];
        c.w0 = 1.0 - t[0];
        c.wsum = c.w0 + t[0];
        let min_weight = match rule {
            InfinityRule::Strict => 1.0,
            InfinityRule::Renormalize { min_weight } => min_weight,
        };
        c.both_finite = if c.wsum == 1.0 {
            BothFiniteRule::Whole
        } else if c.wsum > 0.0 && c.wsum >= min_weight {
            BothFiniteRule::Divide
        } else {
            BothFiniteRule::Infinite
        };
        // corners with non-zero weight, as the generic loop forms them
        let c0 = corners.len() as u32;
        for mask in 0..(1usize << d) {
            let mut w = 1.0;
            let mut node = 0;
            for (k, (&tk, &stride)) in t[..d].iter().zip(grid.strides()).enumerate() {
                if mask >> k & 1 == 1 {
                    w *= tk;
                    node += stride;
                } else {
                    w *= 1.0 - tk;
                }
            }
            if w > 0.0 {
                corners.push((node, w));
            }
        }
        c.corners = (c0, corners.len() as u32);
        if d == 2 {
            for (q, &(o, w)) in c.quad.iter_mut().zip(&corners[c0 as usize..]) {
                *q = (o as u32, w);
            }
            c.n_quad = corners.len() as u32 - c0;
        }
        c
    }

    /// The corners of a two-axis shift (`quad`, the used ones).
    #[inline(always)]
    pub(crate) fn quad_corners(&self) -> &[(u32, f64)] {
        &self.quad[..self.n_quad as usize]
    }

    /// Whether some node of the grid has its successor inside the domain.
    pub(crate) fn lands(&self, dim: usize) -> bool {
        (0..dim).all(|a| self.lo[a] <= self.hi[a])
    }

    /// [`CompiledShifts::inside`] on two axes.
    #[inline(always)]
    fn inside_2d(&self, idx: &[isize; MAX_DIMS]) -> bool {
        (idx[0] >= self.lo[0]) & (idx[0] <= self.hi[0]) & (idx[1] >= self.lo[1]) & (idx[1] <= self.hi[1])
    }

    /// [`CompiledShifts::inside`] on one axis.
    #[inline(always)]
    fn inside_1d(&self, i: isize) -> bool {
        i >= self.lo[0] && i <= self.hi[0]
    }
}

/// `Grid::interpolate` on one axis (`lerp`) at fraction `t` of the cell
/// whose lower node is `base`.
#[inline(always)]
pub(crate) fn value_1d_strict(t: f64, vals: &[f64], base: usize) -> f64 {
    let a = vals[base];
    if t == 0.0 {
        a
    } else {
        let b = vals[base + 1];
        if a == f64::INFINITY || b == f64::INFINITY {
            f64::INFINITY
        } else {
            a + (b - a) * t
        }
    }
}

/// `Grid::interpolate` on two axes (the corners of [`CompiledShifts::value`],
/// inline) at the shift's fractions of the cell whose lower node is `base`.
#[inline(always)]
pub(crate) fn value_2d_strict(sh: &CompiledShift, vals: &[f64], base: usize) -> f64 {
    let mut acc = 0.0;
    for &(o, w) in &sh.quad[..sh.n_quad as usize] {
        let v = vals[base + o as usize];
        if v == f64::INFINITY {
            return f64::INFINITY;
        }
        acc += w * v;
    }
    acc
}

/// `Grid::interpolate_finite` on one axis (the same arithmetic) at the
/// shift's fraction of the cell whose lower node is `base`.
#[inline(always)]
pub(crate) fn value_1d_finite(sh: &CompiledShift, vals: &[f64], base: usize, min_weight: f64) -> f64 {
    // `min_weight <= 1` (checked by `SolverSettings::check`)
    let t = sh.t0;
    if t == 0.0 {
        let a = vals[base];
        return if a.is_finite() { a } else { f64::INFINITY };
    }
    let &[a, b] = <&[f64; 2]>::try_from(&vals[base..base + 2]).expect("two corners");
    if (a + b).is_finite() {
        // both corners finite (`w0 > 0` as `t < 1`): the general arithmetic
        // below with the shift's weight sum
        let acc = sh.w0 * a + t * b;
        return match sh.both_finite {
            BothFiniteRule::Whole => acc,
            BothFiniteRule::Divide => acc / sh.wsum,
            BothFiniteRule::Infinite => f64::INFINITY,
        };
    }
    grid::lerp_finite(a, b, t, min_weight)
}

/// Bellman update of one node from its mode's shifts (the fast path of
/// [`HybridProblem::shifts`]); the same result as the generic update with
/// the actions the shifts stand for. `rec` receives the index of the
/// minimising shift in [`CompiledShifts::list`] (for the policy evaluation
/// sweeps).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn update_node_shifts<S: Store>(
    shifts: &CompiledShifts,
    fm: &ModeShifts,
    mode: usize,
    node: usize,
    idx: &[isize; MAX_DIMS],
    store: &mut S,
    pol: &mut u32,
    rec: Option<&mut u32>,
) -> Result<(f64, bool), DpError> {
    if let Some((label, cost)) = fm.bad {
        return Err(DpError::BadCost { mode, node, label, cost });
    }
    let list = &shifts.list[fm.range.clone()];
    let i0 = idx[0];
    // one monomorphised loop per case, so that nothing is dispatched per
    // action; on one axis, nodes whose successors are all inside skip the
    // domain checks
    let interior = i0 >= fm.lo0 && i0 <= fm.hi0;
    let (best, best_label, arg) = match (shifts.dim, shifts.rule) {
        (1, InfinityRule::Strict) if interior => {
            best_shift(list, node, &*store, |_| true, |sh, vals, base| value_1d_strict(sh.t0, vals, base))
        }
        (1, InfinityRule::Renormalize { min_weight }) if interior => {
            best_shift(list, node, &*store, |_| true, |sh, vals, base| value_1d_finite(sh, vals, base, min_weight))
        }
        (1, InfinityRule::Strict) => {
            best_shift(list, node, &*store, |sh| sh.inside_1d(i0), |sh, vals, base| value_1d_strict(sh.t0, vals, base))
        }
        (1, InfinityRule::Renormalize { min_weight }) => best_shift(
            list,
            node,
            &*store,
            |sh| sh.inside_1d(i0),
            |sh, vals, base| value_1d_finite(sh, vals, base, min_weight),
        ),
        (2, InfinityRule::Strict) => best_shift(list, node, &*store, |sh| sh.inside_2d(idx), value_2d_strict),
        _ => {
            best_shift(list, node, &*store, |sh| shifts.inside(sh, idx), |sh, vals, base| shifts.value(sh, vals, base))
        }
    };
    if let Some(r) = rec {
        *r = if best.is_finite() { (fm.range.start + arg) as u32 } else { NO_SHIFT };
    }
    Ok(finish_node(node, store, pol, None, best, best_label, PolicyStep::NONE))
}

/// The minimum over a mode's shifts from one node: (best, label, index of
/// the minimising shift in `list`).
#[inline(always)]
fn best_shift<S: Store>(
    list: &[CompiledShift],
    node: usize,
    store: &S,
    inside: impl Fn(&CompiledShift) -> bool,
    value: impl Fn(&CompiledShift, &[f64], usize) -> f64,
) -> (f64, u32, usize) {
    let mut best = f64::INFINITY;
    let mut best_label = NO_ACTION;
    let mut arg = 0;
    for (k, sh) in list.iter().enumerate() {
        if !inside(sh) {
            continue;
        }
        let (vals, at) = store.values(sh.to_mode, sh.to_off);
        let base = (node as isize + sh.off) as usize + at;
        let total = sh.cost + value(sh, vals, base);
        // the prune, update and tie rule of `Minimiser::offer`, as selects
        // (the prune `cost >= best` matters only for negative values, i.e.
        // negative terminal costs; as a branch it mispredicts)
        let better = (total < best) & (sh.cost < best);
        let relabel = better && (best_label == NO_ACTION || total < best - TIE);
        best_label = if relabel { sh.label } else { best_label };
        arg = if better { k } else { arg };
        best = if better { total } else { best };
    }
    (best, best_label, arg)
}
