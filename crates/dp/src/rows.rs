//! The translation fast path on two axes, a row at a time: within one row
//! of the grid (axis 0 fixed) every shift reads its successors at one
//! offset from consecutive nodes, so the Bellman minimum runs action by
//! action over the whole row as straight-line loops over contiguous memory
//! (which the compiler vectorises), instead of node by node with the
//! per-node index arithmetic and domain checks of [`update_node_shifts`].
//!
//! The arithmetic per node and action is that of [`value_2d_strict`] and
//! `best_shift` (the same sums in the same order, the same prune, update and
//! tie rule), so a node's result is the same as on the node-by-node path
//! given the same successor values. The rows are visited in the row-major
//! order of the sweep (axes reversed as the sweep key or the fast-sweeping
//! order asks); within a row all successor values are read before the row is
//! written, which differs from node-by-node Gauss-Seidel only for successors
//! in the same row and mode (a shift shorter than a cell along axis 0 that
//! stays in its mode).
//!
//! [`update_node_shifts`]: crate::shift::update_node_shifts
//! [`value_2d_strict`]: crate::shift::value_2d_strict

use grid::MAX_DIMS;

use crate::bellman::finish_node;
use crate::evaluate::PolicyStep;
use crate::shift::{CompiledShifts, ModeShifts, NO_SHIFT};
use crate::store::{Store, Values};
use crate::{DpError, NO_ACTION, TIE};

/// Per-row scratch: the running minimum of each node of the row.
pub(crate) struct RowScratch {
    best: Vec<f64>,
    label: Vec<u32>,
    arg: Vec<u32>,
    /// Nodes of the row that take the generic path (next to the goal).
    generic: Vec<bool>,
}

impl RowScratch {
    pub(crate) fn new(len: usize) -> Self {
        Self { best: vec![0.0; len], label: vec![0; len], arg: vec![0; len], generic: vec![false; len] }
    }
}

/// What one row sweep needs besides the store.
pub(crate) struct RowSweep<'a> {
    pub(crate) shifts: &'a CompiledShifts,
    pub(crate) fm: &'a ModeShifts,
    /// Nodes along axis 0 and axis 1.
    pub(crate) n0: usize,
    pub(crate) n1: usize,
    /// Visit axis 0 (axis 1) from its last node down.
    pub(crate) rev0: bool,
    pub(crate) rev1: bool,
}

impl RowSweep<'_> {
    /// One Gauss-Seidel sweep of the mode by rows; `generic(node, store,
    /// policy)` updates a node next to the goal on the generic path. Returns
    /// (residual, finite count).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn run<S: Store>(
        &self,
        store: &mut S,
        pol: &mut [u32],
        mut shift_steps: Option<&mut [u32]>,
        fixed: &[Option<f64>],
        scratch: &mut RowScratch,
        mut generic: impl FnMut(usize, &mut S, &mut u32) -> Result<(f64, bool), DpError>,
    ) -> Result<(f64, usize), DpError> {
        let n0 = self.n0;
        let mut residual: f64 = 0.0;
        let mut finite = 0;
        for r in 0..n0 {
            let i0 = if self.rev0 { n0 - 1 - r } else { r };
            self.prepare(&*store, i0, scratch);
            let (d, fin) = self.write_row(i0, store, pol, shift_steps.as_deref_mut(), fixed, scratch, &mut generic)?;
            residual = residual.max(d);
            finite += fin;
        }
        Ok((residual, finite))
    }

    /// The read half of row `i0`: the minimum over the shifts of every node
    /// of the row from the values in `store` (the row itself unwritten),
    /// and which nodes take the generic path.
    pub(crate) fn prepare<V: Values + ?Sized>(&self, store: &V, i0: usize, scratch: &mut RowScratch) {
        self.row_minimum(store, i0, scratch);
        self.mark_generic(i0, scratch);
    }

    /// The write half of row `i0` after [`RowSweep::prepare`]: store each
    /// node's minimum (and its shift record), update the generic nodes.
    /// Returns (residual, finite count) of the row.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn write_row<S: Store>(
        &self,
        i0: usize,
        store: &mut S,
        pol: &mut [u32],
        mut shift_steps: Option<&mut [u32]>,
        fixed: &[Option<f64>],
        scratch: &RowScratch,
        generic: &mut impl FnMut(usize, &mut S, &mut u32) -> Result<(f64, bool), DpError>,
    ) -> Result<(f64, usize), DpError> {
        let n1 = self.n1;
        let row = i0 * n1;
        let mut residual: f64 = 0.0;
        let mut finite = 0;
        for c in 0..n1 {
            let j = if self.rev1 { n1 - 1 - c } else { c };
            let node = row + j;
            if let Some(v) = fixed[node] {
                finite += usize::from(v.is_finite());
                continue;
            }
            let (d, fin) = if scratch.generic[j] {
                if let Some(s) = shift_steps.as_deref_mut() {
                    s[node] = NO_SHIFT;
                }
                generic(node, store, &mut pol[node])?
            } else {
                let best = scratch.best[j];
                if let Some(s) = shift_steps.as_deref_mut() {
                    s[node] =
                        if best.is_finite() { (self.fm.start() + scratch.arg[j] as usize) as u32 } else { NO_SHIFT };
                }
                finish_node(node, store, &mut pol[node], None, best, scratch.label[j], PolicyStep::NONE)
            };
            residual = residual.max(d);
            finite += usize::from(fin);
        }
        Ok((residual, finite))
    }

    /// [`RowSweep::write_row`] split in two, for the causal schedule: the
    /// nodes of row `i0` that do not take the generic path, into the mode's
    /// own values `vals` and policy `pol` (no other mode is touched, so modes
    /// can be written in parallel). Returns (residual, finite count) of
    /// those nodes and of the fixed ones; [`RowSweep::write_generic`] does the rest.
    pub(crate) fn write_shifts(
        &self,
        i0: usize,
        vals: &mut [f64],
        pol: &mut [u32],
        fixed: &[Option<f64>],
        scratch: &RowScratch,
    ) -> (f64, usize) {
        let row = i0 * self.n1;
        let mut residual: f64 = 0.0;
        let mut finite = 0;
        for j in 0..self.n1 {
            let node = row + j;
            if let Some(v) = fixed[node] {
                finite += usize::from(v.is_finite());
                continue;
            }
            if scratch.generic[j] {
                continue;
            }
            // `finish_node` without a store
            let best = scratch.best[j];
            let prev = vals[node];
            if best != prev {
                vals[node] = best;
                let d = if prev.is_finite() && best.is_finite() { (prev - best).abs() } else { f64::INFINITY };
                residual = residual.max(d);
            }
            pol[node] = if best.is_finite() { scratch.label[j] } else { NO_ACTION };
            finite += usize::from(best.is_finite());
        }
        (residual, finite)
    }

    /// The other half of [`RowSweep::write_shifts`]: the nodes of row `i0`
    /// next to the goal, by `generic(node, store, policy)`.
    pub(crate) fn write_generic<S: Store>(
        &self,
        i0: usize,
        store: &mut S,
        pol: &mut [u32],
        fixed: &[Option<f64>],
        scratch: &RowScratch,
        generic: &mut impl FnMut(usize, &mut S, &mut u32) -> Result<(f64, bool), DpError>,
    ) -> Result<(f64, usize), DpError> {
        let row = i0 * self.n1;
        let mut residual: f64 = 0.0;
        let mut finite = 0;
        for (j, _) in scratch.generic.iter().enumerate().filter(|(_, g)| **g) {
            let node = row + j;
            if fixed[node].is_some() {
                continue;
            }
            let (d, fin) = generic(node, store, &mut pol[node])?;
            residual = residual.max(d);
            finite += usize::from(fin);
        }
        Ok((residual, finite))
    }

    /// Whether some node of the row prepared in `scratch` takes the generic path.
    pub(crate) fn has_generic(scratch: &RowScratch) -> bool {
        scratch.generic.iter().any(|g| *g)
    }

    /// The minimum over the mode's shifts of every node of row `i0`, from
    /// the values in `store` (the row itself unwritten).
    fn row_minimum<V: Values + ?Sized>(&self, store: &V, i0: usize, s: &mut RowScratch) {
        let n1 = self.n1;
        s.best.fill(f64::INFINITY);
        s.label.fill(NO_ACTION);
        s.arg.fill(0);
        let i = i0 as isize;
        let row = i0 * n1;
        for (k, sh) in self.shifts.list[self.fm.range()].iter().enumerate() {
            if i < sh.lo[0] || i > sh.hi[0] {
                continue;
            }
            let j0 = sh.lo[1].max(0) as usize;
            let j1 = (sh.hi[1].min(n1 as isize - 1) + 1).max(0) as usize;
            if j0 >= j1 {
                continue;
            }
            let (vals, at) = store.values(sh.to_mode, sh.to_off);
            // the lower corner of the first node's successor cell
            let b0 = ((row + j0) as isize + sh.off) as usize + at;
            let len = j1 - j0;
            let (cost, label) = (sh.cost, sh.label);
            let quad = sh.quad_corners();
            let (best, lab, arg) = (&mut s.best[j0..j1], &mut s.label[j0..j1], &mut s.arg[j0..j1]);
            let take = |best: &mut f64, lab: &mut u32, arg: &mut u32, total: f64| {
                // the prune, update and tie rule of `best_shift`, as selects
                let better = (total < *best) & (cost < *best);
                let relabel = better && (*lab == NO_ACTION || total < *best - TIE);
                *lab = if relabel { label } else { *lab };
                *arg = if better { k as u32 } else { *arg };
                *best = if better { total } else { *best };
            };
            // strict reads: the corners all have weight > 0, so one
            // unreached corner makes the sum infinite, as the early return of
            // `value_2d_strict` does (values are never NaN or -inf)
            match quad {
                [(o0, w0), (o1, w1), (o2, w2), (o3, w3)] => {
                    let (o0, o1, o2, o3) = (*o0 as usize, *o1 as usize, *o2 as usize, *o3 as usize);
                    let v = &vals[b0..b0 + len + o3.max(o2).max(o1).max(o0)];
                    for c in 0..len {
                        let mut acc = 0.0;
                        acc += w0 * v[c + o0];
                        acc += w1 * v[c + o1];
                        acc += w2 * v[c + o2];
                        acc += w3 * v[c + o3];
                        take(&mut best[c], &mut lab[c], &mut arg[c], cost + acc);
                    }
                }
                [(o0, w0), (o1, w1)] => {
                    let (o0, o1) = (*o0 as usize, *o1 as usize);
                    let v = &vals[b0..b0 + len + o1.max(o0)];
                    for c in 0..len {
                        let mut acc = 0.0;
                        acc += w0 * v[c + o0];
                        acc += w1 * v[c + o1];
                        take(&mut best[c], &mut lab[c], &mut arg[c], cost + acc);
                    }
                }
                _ => {
                    let reach = quad.iter().map(|q| q.0 as usize).max().unwrap_or(0);
                    let v = &vals[b0..b0 + len + reach];
                    for c in 0..len {
                        let mut acc = 0.0;
                        for &(o, w) in quad {
                            acc += w * v[c + o as usize];
                        }
                        take(&mut best[c], &mut lab[c], &mut arg[c], cost + acc);
                    }
                }
            }
        }
    }

    /// Mark the nodes of row `i0` whose successor may be terminal off the
    /// nodes ([`ModeShifts::near_terminal`]): they take the generic path.
    fn mark_generic(&self, i0: usize, s: &mut RowScratch) {
        s.generic.fill(false);
        let mut idx = [0isize; MAX_DIMS];
        idx[0] = i0 as isize;
        if !self.fm.row_near_terminal(i0 as isize) {
            return;
        }
        for (j, g) in s.generic.iter_mut().enumerate() {
            idx[1] = j as isize;
            *g = self.fm.near_terminal(&idx, 2);
        }
    }
}
