//! Policy evaluation between Bellman sweeps (modified policy iteration):
//! the minimising action of each node recorded by a Bellman sweep
//! ([`PolicyStep`], [`PolicyRecords`]) and the cheap sweeps that apply only
//! those actions ([`PolicyEvaluation`]).

use grid::{Grid, MAX_DIMS};
use rayon::prelude::*;

use crate::shift::{value_1d_finite, value_1d_strict, value_2d_strict, CompiledShift, CompiledShifts, NO_SHIFT};
use crate::store::interp;
use crate::{Action, InfinityRule};

/// Memory allowed for the per-node action records of the policy
/// evaluation sweeps, bytes; larger problems run plain value iteration.
const STEP_BUDGET: usize = 256 << 20;

/// Policy evaluation sweeps stop after this many sweeps without reaching
/// their tolerance.
const EVAL_MAX_SWEEPS: usize = 400;

/// The minimising action of a node in the last Bellman sweep.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PolicyStep {
    /// Action cost; the whole value when `to_mode == PolicyStep::TERMINAL`.
    cost: f64,
    /// Mode after the action, [`PolicyStep::TERMINAL`] or [`PolicyStep::NO_STEP`].
    to_mode: u32,
    /// Continuous state after the action (first `dim` entries).
    to_state: [f64; MAX_DIMS],
}

impl PolicyStep {
    /// `to_mode` of "no recorded action".
    const NO_STEP: u32 = u32::MAX;
    /// `to_mode` of an action that ends in the goal (`cost` is the total).
    const TERMINAL: u32 = u32::MAX - 1;
    /// No recorded action.
    pub(crate) const NONE: PolicyStep =
        PolicyStep { cost: 0.0, to_mode: PolicyStep::NO_STEP, to_state: [0.0; MAX_DIMS] };

    /// The record of action `a`; `terminal_total` is its total when it ends
    /// in the goal.
    #[inline]
    pub(crate) fn of(a: &Action<'_>, terminal_total: Option<f64>) -> PolicyStep {
        match terminal_total {
            Some(total) => PolicyStep { cost: total, to_mode: PolicyStep::TERMINAL, ..PolicyStep::NONE },
            None => {
                let mut to_state = [0.0; MAX_DIMS];
                to_state[..a.to_state.len()].copy_from_slice(a.to_state);
                PolicyStep { cost: a.cost, to_mode: a.to_mode as u32, to_state }
            }
        }
    }

    /// Total of the recorded action with `read(to_mode, to_state)`, computed
    /// as the Bellman sweep computes it (`to_mode` must not be `NO_STEP`).
    #[inline]
    fn total(&self, dim: usize, read: impl FnOnce(usize, &[f64]) -> f64) -> f64 {
        if self.to_mode == PolicyStep::TERMINAL {
            self.cost
        } else {
            self.cost + read(self.to_mode as usize, &self.to_state[..dim])
        }
    }
}

/// One mode's action records for the policy evaluation sweeps: generic
/// [`PolicyStep`]s and fast-path shift indices.
pub(crate) type ModeRecords<'a> = (Option<&'a mut [PolicyStep]>, Option<&'a mut [u32]>);

/// The minimising actions the Bellman sweeps record for the policy
/// evaluation sweeps, per `(mode, node)`, mode-major.
pub(crate) struct PolicyRecords {
    /// Actions of the generic path; empty when nothing is recorded.
    pub(crate) steps: Vec<PolicyStep>,
    /// The minimising shift of nodes on the fast path, as an index into
    /// [`CompiledShifts::list`] (compact, so that evaluation sweeps stay in
    /// cache); empty when nothing is recorded or no mode has the fast path.
    pub(crate) shift_steps: Vec<u32>,
}

impl PolicyRecords {
    /// Records of `m x n` nodes when `evaluate` and they fit in
    /// [`STEP_BUDGET`], none otherwise.
    pub(crate) fn new(m: usize, n: usize, evaluate: bool, shifts: &CompiledShifts) -> PolicyRecords {
        let steps: Vec<PolicyStep> = if evaluate && m * n <= STEP_BUDGET / std::mem::size_of::<PolicyStep>() {
            vec![PolicyStep::NONE; m * n]
        } else {
            Vec::new()
        };
        let shift_steps: Vec<u32> = if !steps.is_empty() && shifts.modes.iter().any(Option::is_some) {
            vec![NO_SHIFT; m * n]
        } else {
            Vec::new()
        };
        PolicyRecords { steps, shift_steps }
    }

    /// Whether anything is recorded (and policy evaluation runs).
    pub(crate) fn recording(&self) -> bool {
        !self.steps.is_empty()
    }

    /// The records of every mode (none when nothing is recorded).
    pub(crate) fn per_mode(&mut self, m: usize, n: usize) -> Vec<ModeRecords<'_>> {
        if self.steps.is_empty() {
            return (0..m).map(|_| (None, None)).collect();
        }
        let sh: Vec<Option<&mut [u32]>> = if self.shift_steps.is_empty() {
            (0..m).map(|_| None).collect()
        } else {
            self.shift_steps.chunks_mut(n).map(Some).collect()
        };
        self.steps.chunks_mut(n).map(Some).zip(sh).collect()
    }
}

/// Policy evaluation: Gauss-Seidel sweeps over all modes in place that
/// apply only the recorded minimising action of each node. They are cheap
/// (one interpolation per node) and carry the value around the cycles the
/// interpolation creates, which is what makes plain value iteration's tail
/// geometric; the Bellman sweeps that follow decide convergence.
pub(crate) struct PolicyEvaluation<'a> {
    /// The grid.
    pub(crate) grid: &'a Grid,
    /// [`PolicyRecords::steps`].
    pub(crate) steps: &'a [PolicyStep],
    /// Fixed values per `(mode, node)` (goal and inadmissible nodes).
    pub(crate) fixed: &'a [Option<f64>],
    /// Per mode, the order of its sweep key, if any.
    pub(crate) orders: &'a [Option<Vec<u32>>],
    /// The fast-sweeping orders (empty: natural order).
    pub(crate) fast: &'a [Vec<u32>],
    /// The translation fast path.
    pub(crate) shifts: &'a CompiledShifts,
    /// [`PolicyRecords::shift_steps`].
    pub(crate) shift_steps: &'a [u32],
    /// How unreached nodes enter interpolation.
    pub(crate) rule: InfinityRule,
    /// Nodes per mode.
    pub(crate) n: usize,
    /// Per mode, the row directions of a two-axis keyed mode (visited row by
    /// row in memory order rather than in key order: the same causality for
    /// straight steps, contiguous reads).
    pub(crate) key_rows: &'a [Option<(bool, bool)>],
}

impl PolicyEvaluation<'_> {
    /// Sweep until the change falls well below `tolerance` (or stalls):
    /// Gauss-Seidel over all modes in place, or, with `old` (a copy of
    /// `values`, kept equal to it after every sweep), block-Jacobi across
    /// modes swept in parallel (other modes read from the last sweep, the
    /// swept mode in place).
    pub(crate) fn run(&self, values: &mut [f64], old: Option<&mut [f64]>, bellman_residual: f64, tolerance: f64) {
        let goal = 0.1 * tolerance;
        let mut last = bellman_residual;
        let mut old = old;
        for k in 0..EVAL_MAX_SWEEPS {
            let r = match old.as_deref_mut() {
                Some(o) => {
                    let r = self.sweep_jacobi(values, o, k);
                    o.par_chunks_mut(self.n).zip(values.par_chunks(self.n)).for_each(|(a, b)| a.copy_from_slice(b));
                    r
                }
                None => self.sweep(values, k),
            };
            if r < goal || r > 0.9 * last && k >= 4 {
                break;
            }
            last = r;
        }
    }

    /// One sweep, modes forward on even `k` and backward on odd `k`.
    fn sweep(&self, values: &mut [f64], k: usize) -> f64 {
        let m = self.orders.len();
        let backward = k % 2 == 1;
        let mut residual: f64 = 0.0;
        for j in 0..m {
            let mode = if backward { m - 1 - j } else { j };
            residual = residual.max(self.sweep_mode(&mut Blocks::InPlace(values), mode, k));
        }
        residual
    }

    /// One block-Jacobi sweep, modes in parallel.
    fn sweep_jacobi(&self, values: &mut [f64], old: &[f64], k: usize) -> f64 {
        values
            .par_chunks_mut(self.n)
            .enumerate()
            .map(|(mode, own)| self.sweep_mode(&mut Blocks::Jacobi { own, old, mode }, mode, k))
            .reduce(|| 0.0, f64::max)
    }

    /// One sweep of one mode; returns its largest change.
    fn sweep_mode(&self, blocks: &mut Blocks<'_>, mode: usize, k: usize) -> f64 {
        // one monomorphised sweep per case of the fast-path interpolation
        match (self.shifts.dim, self.rule) {
            (1, InfinityRule::Strict) => self.sweep_with(blocks, mode, k, |sh, v, b| value_1d_strict(sh.t0, v, b)),
            (1, InfinityRule::Renormalize { min_weight }) => {
                self.sweep_with(blocks, mode, k, |sh, v, b| value_1d_finite(sh, v, b, min_weight))
            }
            (2, InfinityRule::Strict) => self.sweep_with(blocks, mode, k, value_2d_strict),
            _ => self.sweep_with(blocks, mode, k, |sh, v, b| self.shifts.value(sh, v, b)),
        }
    }

    /// [`PolicyEvaluation::sweep_mode`] with the fast-path interpolation `value`.
    #[inline(always)]
    fn sweep_with(
        &self,
        blocks: &mut Blocks<'_>,
        mode: usize,
        k: usize,
        value: impl Fn(&CompiledShift, &[f64], usize) -> f64,
    ) -> f64 {
        let mut residual: f64 = 0.0;
        let backward = k % 2 == 1;
        let mut visit = |node: usize| self.visit(blocks, mode, node, &value, &mut residual);
        if let Some((rev0, rev1)) = self.key_rows[mode] {
            let n1 = self.grid.axes()[1].len();
            let n0 = self.n / n1;
            for r in 0..n0 {
                let i0 = if rev0 { n0 - 1 - r } else { r };
                for c in 0..n1 {
                    visit(i0 * n1 + if rev1 { n1 - 1 - c } else { c });
                }
            }
            return residual;
        }
        match &self.orders[mode] {
            Some(o) => o.iter().for_each(|&node| visit(node as usize)),
            None if !self.fast.is_empty() => {
                self.fast[k % self.fast.len()].iter().for_each(|&node| visit(node as usize))
            }
            None if backward => (0..self.n).rev().for_each(&mut visit),
            None => (0..self.n).for_each(&mut visit),
        }
        residual
    }

    /// Evaluate one node of `mode` (in place).
    #[inline(always)]
    fn visit(
        &self,
        blocks: &mut Blocks<'_>,
        mode: usize,
        node: usize,
        value: &impl Fn(&CompiledShift, &[f64], usize) -> f64,
        residual: &mut f64,
    ) {
        let i = mode * self.n + node;
        let n = self.n;
        let v = match self.shift_steps.get(i) {
            // recorded only on nodes that are not fixed
            Some(&k) if k != NO_SHIFT => {
                let sh = &self.shifts.list[k as usize];
                // the node was inside for this shift when it was recorded
                let (vals, at) = blocks.values(sh.to_mode, sh.to_off, n);
                let base = (node as isize + sh.off) as usize + at;
                sh.cost + value(sh, vals, base)
            }
            _ => {
                if self.fixed[i].is_some() {
                    return;
                }
                let st = &self.steps[i];
                if st.to_mode == PolicyStep::NO_STEP {
                    return;
                }
                st.total(self.grid.dim(), |to, x| {
                    let (vals, at) = blocks.values(to, to * n, n);
                    interp(self.grid, &vals[at..at + n], x, self.rule)
                })
            }
        };
        let prev = blocks.get(mode, node, n);
        if v != prev && v.is_finite() {
            *residual = residual.max((prev - v).abs());
            blocks.set(mode, node, n, v);
        }
    }
}

/// Where an evaluation sweep reads and writes: the whole table in place, or
/// the swept mode's block in place and the other modes from the last sweep.
enum Blocks<'a> {
    InPlace(&'a mut [f64]),
    Jacobi { own: &'a mut [f64], old: &'a [f64], mode: usize },
}

impl Blocks<'_> {
    /// The values of `to_mode` (at `to_off = to_mode * n`) as a slice and the
    /// offset of the mode in it.
    #[inline(always)]
    fn values(&self, to_mode: usize, to_off: usize, _n: usize) -> (&[f64], usize) {
        match self {
            Blocks::InPlace(all) => (all, to_off),
            Blocks::Jacobi { own, mode, .. } if *mode == to_mode => (own, 0),
            Blocks::Jacobi { old, .. } => (old, to_off),
        }
    }

    #[inline(always)]
    fn get(&self, mode: usize, node: usize, n: usize) -> f64 {
        match self {
            Blocks::InPlace(all) => all[mode * n + node],
            Blocks::Jacobi { own, .. } => own[node],
        }
    }

    #[inline(always)]
    fn set(&mut self, mode: usize, node: usize, n: usize, v: f64) {
        match self {
            Blocks::InPlace(all) => all[mode * n + node] = v,
            Blocks::Jacobi { own, .. } => own[node] = v,
        }
    }
}
