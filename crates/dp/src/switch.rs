//! Instantaneous mode switches ([`HybridProblem::switches`]): the switch
//! graph of a problem ([`SwitchedModes`]) and its node-by-node sweep over all
//! modes, with the switches applied as a closure at each node.

use crate::bellman::worth_reading;
use crate::order::for_each_node;
use crate::store::interp;
use crate::{Action, DpError, HybridProblem, InfinityRule, NO_ACTION, TIE};

/// The instantaneous switches of a problem ([`HybridProblem::switches`]),
/// applied as a closure over the modes at each node.
pub(crate) struct SwitchedModes {
    /// Labels of each mode's switches (skipped among its emitted actions).
    labels: Vec<Vec<u32>>,
    /// Switches into each mode: `(from, cost, label)`.
    into: Vec<Vec<(usize, f64, u32)>>,
    /// The other modes each mode reaches by chains of switches, with the
    /// least total cost: `(mode, cost)`.
    reach: Vec<Vec<(usize, f64)>>,
}

impl SwitchedModes {
    /// The problem's switches, `None` if it has none.
    pub(crate) fn new<P: HybridProblem>(problem: &P) -> Result<Option<SwitchedModes>, DpError> {
        let m = problem.n_modes();
        let mut labels = vec![Vec::new(); m];
        let mut into = vec![Vec::new(); m];
        let mut any = false;
        for (mode, own) in labels.iter_mut().enumerate() {
            for sw in problem.switches(mode).iter() {
                if !(sw.cost >= 0.0 && sw.cost.is_finite()) || sw.to_mode >= m {
                    return Err(DpError::BadSwitch { mode, label: sw.label, to_mode: sw.to_mode, cost: sw.cost });
                }
                any = true;
                own.push(sw.label);
                into[sw.to_mode].push((mode, sw.cost, sw.label));
            }
        }
        if !any {
            return Ok(None);
        }
        // least switch cost between modes (Bellman-Ford from every mode; the
        // switch graph is small)
        let mut reach = Vec::with_capacity(m);
        for from in 0..m {
            let mut d = vec![f64::INFINITY; m];
            d[from] = 0.0;
            for _ in 0..m {
                let mut changed = false;
                for (to, ins) in into.iter().enumerate() {
                    for &(q, c, _) in ins {
                        if d[q] + c < d[to] {
                            d[to] = d[q] + c;
                            changed = true;
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
            reach.push((0..m).filter(|&q| q != from && d[q].is_finite()).map(|q| (q, d[q])).collect());
        }
        Ok(Some(SwitchedModes { labels, into, reach }))
    }

    /// One Gauss-Seidel sweep over the nodes in `order` (natural order,
    /// backward when `reverse`, if `None`), all modes of a node at once and
    /// in place: first every mode's minimum over its actions other than
    /// switches, then the switch closure (Dijkstra over the modes, so that
    /// a mode's label points to a mode settled before it and the policy has
    /// no switch cycles). Returns (residual, finite count).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn sweep<P: HybridProblem>(
        &self,
        problem: &P,
        values: &mut [f64],
        policy: &mut [u32],
        fixed: &[Option<f64>],
        order: Option<&[u32]>,
        reverse: bool,
        rule: InfinityRule,
    ) -> Result<(f64, usize), DpError> {
        let grid = problem.grid();
        let n = grid.len();
        let mut coords = vec![0.0; grid.dim()];
        let mut scratch = NodeScratch::new(self.labels.len());
        let mut residual: f64 = 0.0;
        let mut finite = 0;
        for_each_node(order, reverse, n, |node| {
            grid.node_coords(node, &mut coords);
            self.own_minima(problem, values, fixed, rule, node, &coords, &mut scratch)?;
            self.close(fixed, n, node, &mut scratch);
            scratch.store(node, n, fixed, values, policy, &mut residual, &mut finite);
            Ok(())
        })?;
        Ok((residual, finite))
    }

    /// Every mode's minimum at `node` over its actions other than switches
    /// (values read in place), into `scratch.own` and `scratch.own_label`;
    /// a fixed node keeps its fixed value.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn own_minima<P: HybridProblem>(
        &self,
        problem: &P,
        values: &[f64],
        fixed: &[Option<f64>],
        rule: InfinityRule,
        node: usize,
        coords: &[f64],
        scratch: &mut NodeScratch,
    ) -> Result<(), DpError> {
        let n = problem.grid().len();
        let NodeScratch { own, own_label, .. } = scratch;
        for q in 0..self.labels.len() {
            if let Some(c) = fixed[q * n + node] {
                own[q] = c;
                own_label[q] = NO_ACTION;
                continue;
            }
            let mut min = SwitchedMinimiser {
                problem,
                all: values,
                n,
                rule,
                reach: &self.reach,
                best: f64::INFINITY,
                best_label: NO_ACTION,
                bad: None,
            };
            let skip = &self.labels[q];
            problem.actions(q, coords, |a: Action<'_>| {
                if !skip.contains(&a.label) {
                    min.offer(&a)
                }
            });
            if let Some((label, cost)) = min.bad {
                return Err(DpError::BadCost { mode: q, node, label, cost });
            }
            own[q] = min.best;
            own_label[q] = min.best_label;
        }
        Ok(())
    }

    /// The switch closure at `node`: `J(q) = min over q' of d(q, q') +
    /// own(q')`, by Dijkstra over the reversed switches (costs >= 0), into
    /// `scratch.best`, with the first switch of the chain in `scratch.via`.
    #[inline]
    fn close(&self, fixed: &[Option<f64>], n: usize, node: usize, scratch: &mut NodeScratch) {
        let NodeScratch { own, best, via, settled, .. } = scratch;
        let m = self.labels.len();
        best.copy_from_slice(own);
        via.fill(NO_ACTION);
        settled.fill(false);
        loop {
            let mut k = usize::MAX;
            let mut kb = f64::INFINITY;
            for q in 0..m {
                if !settled[q] && best[q] < kb {
                    kb = best[q];
                    k = q;
                }
            }
            if k == usize::MAX {
                break;
            }
            settled[k] = true;
            for &(p, c, label) in &self.into[k] {
                if settled[p] || fixed[p * n + node].is_some() {
                    continue;
                }
                if kb + c < best[p] {
                    best[p] = kb + c;
                    via[p] = label;
                }
            }
        }
    }
}

/// Per-mode scratch of one node in a [`SwitchedModes::sweep`].
struct NodeScratch {
    /// Minimum over each mode's actions other than switches.
    own: Vec<f64>,
    /// The label of `own`.
    own_label: Vec<u32>,
    /// Value after the switch closure.
    best: Vec<f64>,
    /// First switch of the minimising chain, `NO_ACTION`: the mode's own
    /// action.
    via: Vec<u32>,
    /// Modes the closure has settled.
    settled: Vec<bool>,
}

impl NodeScratch {
    /// Scratch for `m` modes.
    fn new(m: usize) -> NodeScratch {
        NodeScratch {
            own: vec![f64::INFINITY; m],
            own_label: vec![NO_ACTION; m],
            best: vec![f64::INFINITY; m],
            via: vec![NO_ACTION; m],
            settled: vec![false; m],
        }
    }

    /// Write the values and labels of `node` after the closure to `values`
    /// and `policy` (fixed nodes are left alone); fold the changes into
    /// `residual` and count the finite values into `finite`.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn store(
        &self,
        node: usize,
        n: usize,
        fixed: &[Option<f64>],
        values: &mut [f64],
        policy: &mut [u32],
        residual: &mut f64,
        finite: &mut usize,
    ) {
        for q in 0..self.own.len() {
            let i = q * n + node;
            if let Some(c) = fixed[i] {
                *finite += c.is_finite() as usize;
                continue;
            }
            let v = self.best[q];
            // the policy keeps the mode's own action on (numerical) ties
            let label = if self.via[q] == NO_ACTION || (self.own_label[q] != NO_ACTION && self.own[q] < v + TIE) {
                self.own_label[q]
            } else {
                self.via[q]
            };
            let prev = values[i];
            if v != prev {
                values[i] = v;
                let d = if prev.is_finite() && v.is_finite() { (prev - v).abs() } else { f64::INFINITY };
                *residual = residual.max(d);
            }
            policy[i] = if v.is_finite() { label } else { NO_ACTION };
            *finite += v.is_finite() as usize;
        }
    }
}

/// The running minimum of one node's actions other than switches in a
/// [`SwitchedModes`] sweep (values read in place). An action that lands where a
/// mode reachable by switches is terminal scores that terminal cost plus the
/// switches' cost: the switch at the end of the action is free of time, so
/// reaching the goal set in any trim that can switch into a goal trim is
/// reaching the goal (the one-step look-up sees the same, one decision later).
struct SwitchedMinimiser<'a, P> {
    /// The problem (for terminal costs and the grid).
    problem: &'a P,
    /// The whole value table, read in place.
    all: &'a [f64],
    /// Nodes per mode.
    n: usize,
    /// How unreached nodes enter interpolation.
    rule: InfinityRule,
    /// [`SwitchedModes::reach`].
    reach: &'a [Vec<(usize, f64)>],
    /// The least total so far.
    best: f64,
    /// Label of the policy's action (the earliest on ties).
    best_label: u32,
    /// The last action with a bad cost.
    bad: Option<(u32, f64)>,
}

impl<P: HybridProblem> SwitchedMinimiser<'_, P> {
    /// Take one action into the minimum.
    #[inline(always)]
    fn offer(&mut self, a: &Action<'_>) {
        if !worth_reading(a, self.best, &mut self.bad) {
            return;
        }
        let to = a.to_mode;
        let mut v = match self.problem.terminal(to, a.to_state) {
            Some(t) => t,
            None => interp(self.problem.grid(), &self.all[to * self.n..(to + 1) * self.n], a.to_state, self.rule),
        };
        for &(q, d) in &self.reach[to] {
            if let Some(t) = self.problem.terminal(q, a.to_state) {
                v = v.min(d + t);
            }
        }
        let total = a.cost + v;
        if total < self.best {
            // as `Minimiser::offer`: exact minimum, earlier label on ties
            if self.best_label == NO_ACTION || total < self.best - TIE {
                self.best_label = a.label;
            }
            self.best = total;
        }
    }
}
