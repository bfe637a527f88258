//! The generic Bellman update: one node from the problem's actions
//! ([`update_node`], with the running minimum in [`Minimiser`]), storing its
//! result ([`finish_node`]), and one Gauss-Seidel sweep of a mode
//! ([`sweep_mode`]), which takes the translation fast path of
//! [`crate::shift`] where the mode has one.

use grid::MAX_DIMS;

use crate::evaluate::PolicyStep;
use crate::order::for_each_node;
use crate::rows::{RowScratch, RowSweep};
use crate::shift::{update_node_shifts, CompiledShifts, ModeShifts, NO_SHIFT};
use crate::store::Store;
use crate::{Action, DpError, HybridProblem, NO_ACTION, TIE};

/// The running minimum of one Bellman update. The per-action work lives in
/// an always-inlined method so that it is inlined into the problem's action
/// loop (as a closure body it is too large for the inliner).
struct Minimiser<'a, P, S> {
    /// The problem (for terminal costs and the grid).
    problem: &'a P,
    /// Where successor values are read.
    reader: &'a S,
    /// The least total so far.
    best: f64,
    /// Label of the policy's action (the earliest on ties).
    best_label: u32,
    /// The last action with a bad cost.
    bad: Option<(u32, f64)>,
    /// Whether `arg` is kept.
    recording: bool,
    /// The minimising action, when `recording`.
    arg: PolicyStep,
}

impl<P: HybridProblem, S: Store> Minimiser<'_, P, S> {
    /// Take one action into the minimum.
    #[inline(always)]
    fn offer(&mut self, a: &Action<'_>) {
        if !worth_reading(a, self.best, &mut self.bad) {
            return;
        }
        let terminal = self.problem.terminal(a.to_mode, a.to_state);
        let v = match terminal {
            Some(t) => t,
            None => self.reader.read(self.problem.grid(), a.to_mode, a.to_state),
        };
        let total = a.cost + v;
        if total < self.best {
            // the value is the exact minimum; the policy keeps the earlier
            // action on (numerical) ties so that partition maps are not
            // speckled by rounding
            if self.best_label == NO_ACTION || total < self.best - TIE {
                self.best_label = a.label;
            }
            self.best = total;
            if self.recording {
                self.arg = PolicyStep::of(a, terminal.map(|_| total));
            }
        }
    }
}

/// Whether action `a` can still lower a running minimum `best`: its cost is
/// valid (finite, >= 0; otherwise it is recorded in `bad`) and below `best`
/// (values are >= 0, so a cost at or above `best` cannot win). Shared by the
/// generic and the switched minimisers.
#[inline(always)]
pub(crate) fn worth_reading(a: &Action<'_>, best: f64, bad: &mut Option<(u32, f64)>) -> bool {
    if !(a.cost >= 0.0 && a.cost.is_finite()) {
        *bad = Some((a.label, a.cost));
        return false;
    }
    a.cost < best
}

/// How a sweep visits the nodes of a mode: in `order` (natural order,
/// backward when `reverse`, if `None`), or, on the two-axis fast path, row
/// by row with the axes reversed as `rows` says.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Visit<'a> {
    pub(crate) order: Option<&'a [u32]>,
    pub(crate) reverse: bool,
    pub(crate) rows: Option<(bool, bool)>,
}

/// One Gauss-Seidel sweep of one mode; returns (residual, finite count).
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep_mode<P: HybridProblem, S: Store>(
    problem: &P,
    mode: usize,
    store: &mut S,
    pol: &mut [u32],
    mut steps: Option<&mut [PolicyStep]>,
    mut shift_steps: Option<&mut [u32]>,
    fixed: &[Option<f64>],
    shifts: Option<(&CompiledShifts, &ModeShifts)>,
    visit_order: Visit<'_>,
) -> Result<(f64, usize), DpError> {
    let Visit { order, reverse, rows } = visit_order;
    let grid = problem.grid();
    // two axes, strict reads: the fast path a row at a time
    if let (Some((sh, fm)), Some((rev0, rev1)), 2) = (shifts, rows, grid.dim()) {
        if sh.rule == crate::InfinityRule::Strict && fm.bad().is_none() {
            let (n0, n1) = (grid.axes()[0].len(), grid.axes()[1].len());
            let rs = RowSweep { shifts: sh, fm, n0, n1, rev0, rev1 };
            let mut scratch = RowScratch::new(n1);
            let mut coords = vec![0.0; 2];
            return rs.run(store, pol, shift_steps, fixed, &mut scratch, |node, store: &mut S, pol: &mut u32| {
                let step = steps.as_deref_mut().map(|s| &mut s[node]);
                grid.node_coords(node, &mut coords);
                update_node(problem, mode, node, store, pol, step, &coords)
            });
        }
    }
    let mut idx = [0isize; MAX_DIMS];
    let n = grid.len();
    let line = (grid.dim() == 1).then(|| grid.axes()[0].points());
    let mut coords = vec![0.0; grid.dim()];
    let mut residual: f64 = 0.0;
    let mut finite = 0;
    let mut visit = |node: usize, store: &mut S| -> Result<(), DpError> {
        if let Some(c) = fixed[node] {
            if c.is_finite() {
                finite += 1;
            }
            return Ok(());
        }
        let fast = shifts.filter(|(_, fm)| {
            if line.is_some() {
                idx[0] = node as isize;
            } else {
                let mut rem = node;
                for (a, &stride) in grid.strides().iter().enumerate() {
                    idx[a] = (rem / stride) as isize;
                    rem %= stride;
                }
            }
            !fm.near_terminal(&idx, grid.dim())
        });
        let (d, fin) = if let Some((sh, fm)) = fast {
            let rec = shift_steps.as_deref_mut().map(|s| &mut s[node]);
            update_node_shifts(sh, fm, mode, node, &idx, store, &mut pol[node], rec)?
        } else {
            if shifts.is_some() {
                // a node of the fast path next to the goal: its record is a generic step
                if let Some(s) = shift_steps.as_deref_mut() {
                    s[node] = NO_SHIFT;
                }
            }
            let step = steps.as_deref_mut().map(|s| &mut s[node]);
            match line {
                Some(p) => coords[0] = p[node],
                None => grid.node_coords(node, &mut coords),
            }
            update_node(problem, mode, node, store, &mut pol[node], step, &coords)?
        };
        residual = residual.max(d);
        finite += fin as usize;
        Ok(())
    };
    for_each_node(order, reverse, n, |node| visit(node, store))?;
    Ok((residual, finite))
}

/// Bellman update of one node in place; returns (|change| or inf, finite).
/// When `step` is given it receives the minimising action (for the policy
/// evaluation sweeps).
#[inline]
pub(crate) fn update_node<P: HybridProblem, S: Store>(
    problem: &P,
    mode: usize,
    node: usize,
    store: &mut S,
    pol: &mut u32,
    step: Option<&mut PolicyStep>,
    coords: &[f64],
) -> Result<(f64, bool), DpError> {
    let mut min = Minimiser {
        problem,
        reader: &*store,
        best: f64::INFINITY,
        best_label: NO_ACTION,
        bad: None,
        recording: step.is_some(),
        arg: PolicyStep::NONE,
    };
    problem.actions(mode, coords, |a: Action<'_>| min.offer(&a));
    let Minimiser { best, best_label, bad, arg, .. } = min;
    if let Some((label, cost)) = bad {
        return Err(DpError::BadCost { mode, node, label, cost });
    }
    Ok(finish_node(node, store, pol, step, best, best_label, arg))
}

/// Store the result of one Bellman update; returns (|change| or inf, finite).
#[inline]
pub(crate) fn finish_node<S: Store>(
    node: usize,
    store: &mut S,
    pol: &mut u32,
    step: Option<&mut PolicyStep>,
    best: f64,
    best_label: u32,
    arg: PolicyStep,
) -> (f64, bool) {
    if let Some(st) = step {
        *st = if best.is_finite() { arg } else { PolicyStep::NONE };
    }
    let prev = store.get(node);
    let mut delta = 0.0;
    if best != prev {
        store.set(node, best);
        delta = if prev.is_finite() && best.is_finite() { (prev - best).abs() } else { f64::INFINITY };
    }
    *pol = if best.is_finite() { best_label } else { NO_ACTION };
    (delta, best.is_finite())
}
