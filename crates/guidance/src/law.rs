//! The guidance law (thesis Eq. 2.2) and closed-loop simulation.

use std::collections::HashSet;

use dp::{Action, HybridProblem, NO_ACTION};
use grid::ValueTable;
use serde::Serialize;

use crate::view::ValueView;

/// Anything that gives a cost-to-go `J(mode, s)` for the modes of the
/// problem being flown.
pub trait ValueSource {
    /// Cost-to-go; `inf` where the goal is not reachable or off the grid.
    fn value(&self, mode: usize, s: &[f64]) -> f64;

    /// A number never above [`ValueSource::value`] at the same point,
    /// cheaper to compute: [`decide`] skips an option whose cost plus this
    /// bound cannot beat the best option so far, without reading its value.
    /// The default, `0`, says that values are not negative.
    #[inline]
    fn lower_bound(&self, _mode: usize, _s: &[f64]) -> f64 {
        0.0
    }

    /// Whether [`ValueSource::lower_bound`] at `s` is at least `level`
    /// (what [`decide`] asks; a source may answer without computing the
    /// bound itself, e.g. without a square root).
    #[inline]
    fn bound_reaches(&self, mode: usize, s: &[f64], level: f64) -> bool {
        self.lower_bound(mode, s) >= level
    }

    /// The value [`decide`] falls back on where every option reads
    /// infinite ([`EDGE_RULE`]); the default, `inf`, has no fallback.
    #[inline]
    fn edge_value(&self, _mode: usize, _s: &[f64]) -> f64 {
        f64::INFINITY
    }
}

/// How strict tables are read where every option of a decision reads
/// infinite: over the finite corners, renormalised.
///
/// A strict read is infinite as soon as one interpolation corner is
/// unreached. The DP guarantees every reached *node* an action whose
/// successor reads finite, but a vehicle between nodes at the edge of the
/// reachable set (where time-optimal paths run: the longitudinal climbs
/// that end just inside the altitude window, the last arc into a small
/// goal) can find every successor's stencil touching an unreached node,
/// although the nodes around it are reached. Rather than give up ("no
/// solution") there, the law decides on the reached corners alone; it
/// still never prefers such an option to one that reads finite strictly.
pub const EDGE_RULE: dp::InfinityRule = dp::InfinityRule::Renormalize { min_weight: 1e-3 };

/// A value source read by its [`ValueSource::edge_value`].
struct Edge<'v, V: ?Sized>(&'v V);

impl<V: ValueSource + ?Sized> ValueSource for Edge<'_, V> {
    #[inline]
    fn value(&self, mode: usize, s: &[f64]) -> f64 {
        self.0.edge_value(mode, s)
    }
}

impl ValueSource for ValueTable {
    #[inline]
    fn value(&self, mode: usize, s: &[f64]) -> f64 {
        self.interpolate(mode, s)
    }

    #[inline]
    fn lower_bound(&self, mode: usize, s: &[f64]) -> f64 {
        self.radial_bound(mode).at(s)
    }

    #[inline]
    fn bound_reaches(&self, mode: usize, s: &[f64], level: f64) -> bool {
        self.radial_bound(mode).at_least(s, level)
    }
}

/// A value table read with the infinity rule of the DP that computed it
/// (see [`crate::view::read`]).
#[derive(Debug, Clone, Copy)]
pub struct Reader<'a> {
    /// The table.
    pub table: &'a ValueTable,
    /// How unreached corners are read.
    pub rule: dp::InfinityRule,
}

impl ValueSource for Reader<'_> {
    #[inline]
    fn value(&self, mode: usize, s: &[f64]) -> f64 {
        crate::view::read(self.table, self.rule, mode, s)
    }

    #[inline]
    fn edge_value(&self, mode: usize, s: &[f64]) -> f64 {
        match self.rule {
            dp::InfinityRule::Strict => crate::view::read(self.table, EDGE_RULE, mode, s),
            dp::InfinityRule::Renormalize { .. } => f64::INFINITY,
        }
    }

    #[inline]
    fn lower_bound(&self, mode: usize, s: &[f64]) -> f64 {
        crate::view::read_bound(self.table, self.rule, mode, s)
    }

    #[inline]
    fn bound_reaches(&self, mode: usize, s: &[f64], level: f64) -> bool {
        crate::view::bound_reaches(self.table, self.rule, mode, s, level)
    }
}

impl ValueSource for ValueView<'_> {
    #[inline]
    fn value(&self, mode: usize, s: &[f64]) -> f64 {
        ValueView::value(self, mode, s)
    }

    #[inline]
    fn edge_value(&self, mode: usize, s: &[f64]) -> f64 {
        ValueView::edge_value(self, mode, s)
    }

    #[inline]
    fn lower_bound(&self, mode: usize, s: &[f64]) -> f64 {
        ValueView::lower_bound(self, mode, s)
    }

    #[inline]
    fn bound_reaches(&self, mode: usize, s: &[f64], level: f64) -> bool {
        ValueView::bound_reaches(self, mode, s, level)
    }
}

/// Relative score difference below which two options of [`decide`] are a
/// tie (the one offered first is kept): above the rounding of f32 tables
/// (2^-24) and far below any cost that matters.
pub const DECISION_TIE: f64 = 1e-6;

/// Largest continuous-state dimension the guidance code handles inline.
pub const MAX_STATE: usize = 6;

/// One decision of the guidance law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    /// Label of the chosen action.
    pub label: u32,
    /// Its cost.
    pub cost: f64,
    /// Its duration, s.
    pub duration: f64,
    /// Mode after it.
    pub to_mode: usize,
    /// State after it (first `dim` entries).
    pub to_state: [f64; MAX_STATE],
    /// Dimension of the state.
    pub dim: usize,
    /// `cost + J(next)`, the quantity minimised.
    pub score: f64,
}

impl Decision {
    /// The decision to take action `a` from a state of `dim` components, scored `score`.
    #[inline]
    pub fn from_action(a: &Action<'_>, dim: usize, score: f64) -> Self {
        let mut to_state = [0.0; MAX_STATE];
        to_state[..dim].copy_from_slice(a.to_state);
        Self { label: a.label, cost: a.cost, duration: a.duration, to_mode: a.to_mode, to_state, dim, score }
    }

    /// The state after the decision.
    pub fn next_state(&self) -> &[f64] {
        &self.to_state[..self.dim]
    }
}

/// Thesis Eq. 2.2: `argmin_u g(x, u) + J(f(x, u))` over the actions the
/// problem offers from `(mode, s)`, with whatever value function is given.
/// Goal states score their terminal cost, and a state in the goal region of
/// a goal trim that switches reach scores those switches' cost
/// ([`HybridProblem::terminal_through_switches`], as the DP's switch
/// closure credits it) when that is lower than its read. Where no option is finite, the
/// same minimum over [`ValueSource::edge_value`] (strict tables read on
/// their reached corners, [`EDGE_RULE`]); `None` when that has no finite
/// option either.
///
/// Instantaneous switches ([`HybridProblem::switches`], e.g. the zero-time
/// trim changes of a lateral automaton) do not move the vehicle, so scoring
/// one by `J` at the same state would make every switch look as good as
/// staying and let the law switch back and forth forever. A switch is scored
/// instead by its cost plus the best *move* (non-switch action) of the trim
/// it switches to, and a chain of switches (left turn, straight, right turn)
/// by its total cost plus the best move of the trim it ends in, the chain's
/// first switch being the decision: the law switches only when flying the
/// other trim is better than flying this one.
#[inline]
pub fn decide<P: HybridProblem, V: ValueSource + ?Sized>(
    problem: &P,
    values: &V,
    mode: usize,
    s: &[f64],
) -> Option<Decision> {
    decide_by(problem, values, mode, s).or_else(|| decide_by(problem, &Edge(values), mode, s))
}

/// [`decide`] without the edge fallback.
#[inline]
fn decide_by<P: HybridProblem, V: ValueSource + ?Sized>(
    problem: &P,
    values: &V,
    mode: usize,
    s: &[f64],
) -> Option<Decision> {
    let switches = problem.switches(mode);
    if switches.is_empty() {
        return best_move(problem, values, mode, s, &[], f64::INFINITY);
    }
    let mut best = best_move(problem, values, mode, s, &switches[..], f64::INFINITY);
    let mut best_score = best.map_or(f64::INFINITY, |d| d.score);
    // the direct switches are the closure unless two switches reach a trim no single one does, or
    // reach it for less (then so does a longer chain, by induction); e.g. from the straight trim
    // of a lateral automaton they are
    let direct_cost =
        |t: usize| switches.iter().filter(|x| x.to_mode == t).map(|x| x.cost).fold(f64::INFINITY, f64::min);
    let chained = switches.iter().any(|w| {
        problem.switches(w.to_mode).iter().any(|w2| w2.to_mode != mode && w.cost + w2.cost < direct_cost(w2.to_mode))
    });
    let mut offer = |target: usize, cost: f64, first: usize| {
        let inner = match problem.terminal(target, s) {
            Some(t) => t,
            None => {
                // only a move that makes the switch win matters: it must beat the best so far
                let ceiling = if best_score.is_finite() {
                    best_score - DECISION_TIE * best_score.abs().max(1.0) - cost
                } else {
                    f64::INFINITY
                };
                best_move(problem, values, target, s, &problem.switches(target)[..], ceiling)
                    .map_or(f64::INFINITY, |d| d.score)
            }
        };
        let score = cost + inner;
        if score < best_score - DECISION_TIE * best_score.abs().max(1.0) || (best.is_none() && score < best_score) {
            best_score = score;
            let w = &switches[first];
            let dim = s.len();
            let mut to_state = [0.0; MAX_STATE];
            to_state[..dim].copy_from_slice(s);
            best = Some(Decision {
                label: w.label,
                cost: w.cost,
                duration: 0.0,
                to_mode: w.to_mode,
                to_state,
                dim,
                score,
            });
        }
    };
    if chained {
        for (target, cost, first) in switch_closure(problem, mode, &switches) {
            offer(target, cost, first);
        }
    } else {
        for (i, w) in switches.iter().enumerate() {
            offer(w.to_mode, w.cost, i);
        }
    }
    best
}

/// The trims reachable from `mode` by instantaneous switches (`switches`, its
/// own), each with the least total switch cost and the index of the first
/// switch of that chain: the direct targets first, in the order of
/// `switches`, then those only a chain reaches (a left turn to a right turn
/// through the straight trim), in trim order. Switches take no time, so a
/// chain is flown in consecutive decisions and the law scores its end: the
/// solver's switch closure, which a single switch followed by a move misses
/// (it flew a full turn instead of two switches).
fn switch_closure<P: HybridProblem>(problem: &P, mode: usize, switches: &[dp::Switch]) -> Vec<(usize, f64, usize)> {
    let m = problem.n_modes();
    let mut reach: Vec<Option<(f64, usize)>> = vec![None; m];
    for (i, w) in switches.iter().enumerate() {
        if w.to_mode != mode && reach[w.to_mode].is_none_or(|(c, _)| w.cost < c) {
            reach[w.to_mode] = Some((w.cost, i));
        }
    }
    // Bellman-Ford over the few trims
    for _ in 0..m {
        let mut changed = false;
        for q in 0..m {
            let Some((c, first)) = reach[q] else { continue };
            for w in problem.switches(q).iter() {
                let c2 = c + w.cost;
                if w.to_mode != mode && reach[w.to_mode].is_none_or(|(old, _)| c2 < old) {
                    reach[w.to_mode] = Some((c2, first));
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    let mut out: Vec<(usize, f64, usize)> = Vec::with_capacity(m);
    for w in switches.iter() {
        if let Some((c, first)) = reach[w.to_mode] {
            if !out.iter().any(|o| o.0 == w.to_mode) {
                out.push((w.to_mode, c, first));
            }
        }
    }
    for (q, r) in reach.iter().enumerate() {
        if let Some((c, first)) = *r {
            if !out.iter().any(|o| o.0 == q) {
                out.push((q, c, first));
            }
        }
    }
    out
}

/// Eq. 2.2 over the actions that are not one of the switches `skip`. The
/// caller has no use for a best option scoring `ceiling` or more (`inf`:
/// any), so options that cannot score below it may be left unread (the
/// result is then `None` or an option scoring at least `ceiling`).
#[inline]
fn best_move<P: HybridProblem, V: ValueSource + ?Sized>(
    problem: &P,
    values: &V,
    mode: usize,
    s: &[f64],
    skip: &[dp::Switch],
    ceiling: f64,
) -> Option<Decision> {
    let dim = s.len();
    // the best option so far, field by field: the `Decision` is built once, at the end (building
    // it at every improvement copied the state through memory, a store-forwarding stall each time)
    let mut best: Option<(u32, f64, f64, usize)> = None;
    let mut best_state = [0.0; MAX_STATE];
    let mut best_score = f64::INFINITY;
    // what an option must get under, kept beside the best score and updated with it (not
    // recomputed per option): its cost (`cut`), and its cost plus a lower bound of its value
    // (`limit`, the best score less the tie margin, or the ceiling)
    let mut cut = ceiling;
    let mut limit = ceiling;
    // the switch labels to leave out, as a bit set when they fit (one test per option)
    let skip_bits = skip.iter().try_fold(0u64, |m, w| (w.label < 64).then(|| m | 1 << w.label));
    let skipped = |label: u32| match skip_bits {
        Some(m) => label < 64 && m >> label & 1 == 1,
        None => skip.iter().any(|w| w.label == label),
    };
    // (the closure is inlined into the problem's loop over its actions: a call per action was
    // 3 % of a decision)
    problem.actions(
        mode,
        s,
        #[inline(always)]
        |a: Action<'_>| {
            if a.cost >= cut || skipped(a.label) {
                return;
            }
            // an option that lands where a switch chain into a goal trim ends the run
            // scores that chain's cost, as in the DP's switch closure
            // (`HybridProblem::terminal_through_switches`), or its read if lower
            let arrival = problem.terminal_through_switches(a.to_mode, a.to_state);
            let j = match arrival {
                Some(t) if t <= 0.0 || problem.terminal(a.to_mode, a.to_state).is_some() => t,
                // an option whose cost plus a lower bound of its value cannot beat
                // the best (or the ceiling) is left unread: the same decision, fewer reads
                _ if limit < f64::INFINITY
                    && arrival.is_none_or(|t| a.cost + t >= limit)
                    && values.bound_reaches(a.to_mode, a.to_state, limit - a.cost) =>
                {
                    return
                }
                _ => {
                    let v = values.value(a.to_mode, a.to_state);
                    arrival.map_or(v, |t| v.min(t))
                }
            };
            let score = a.cost + j;
            // near-ties keep the action offered first, as the solver's policy
            // does: differences below DECISION_TIE (relative) are rounding, e.g.
            // of tables stored as f32
            let to_beat = best_score - DECISION_TIE * best_score.abs().max(1.0);
            if score < to_beat || (best.is_none() && score < best_score) {
                best_score = score;
                cut = score.min(ceiling);
                limit = (score - DECISION_TIE * score.abs().max(1.0)).min(ceiling);
                best = Some((a.label, a.cost, a.duration, a.to_mode));
                for (b, &x) in best_state.iter_mut().zip(a.to_state) {
                    *b = x;
                }
            }
        },
    );
    best.map(|(label, cost, duration, to_mode)| Decision {
        label,
        cost,
        duration,
        to_mode,
        to_state: best_state,
        dim,
        score: best_score,
    })
}

/// How a guided run ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "kebab-case")]
pub enum Outcome {
    /// The goal set was reached.
    Reached,
    /// No finite option was left, or the policy cycled without progress.
    NoSolution {
        /// Why.
        reason: String,
    },
    /// The simulated time or decision budget ran out first.
    TimeLimit,
}

/// One recorded point of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sample {
    /// Time, s.
    pub t: f64,
    /// Mode (trim index of the flown automaton).
    pub mode: usize,
    /// Continuous state.
    pub state: Vec<f64>,
    /// Label of the action taken from here ([`NO_ACTION`] at the end).
    pub label: u32,
}

/// A finished guided run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Run {
    /// How it ended.
    pub outcome: Outcome,
    /// Time at the end, s.
    pub time: f64,
    /// Accumulated cost.
    pub cost: f64,
    /// Decisions taken.
    pub decisions: usize,
    /// Recorded points: every decision, plus the final state.
    pub samples: Vec<Sample>,
}

impl Run {
    /// True when the goal was reached.
    pub fn reached(&self) -> bool {
        self.outcome == Outcome::Reached
    }

    /// The terminal cost `problem` charges where the run entered the goal
    /// ([`crate::MaProblem::arrival_cost`], [`crate::Arrival`]); 0 unless it
    /// reached the goal. Added to [`Run::cost`], it is what the value function
    /// counts for the run.
    pub fn arrival_cost(&self, problem: &crate::MaProblem<'_>) -> f64 {
        match self.samples.last() {
            Some(s) if self.reached() => problem.arrival_cost(&s.state),
            _ => 0.0,
        }
    }

    /// Time to the goal, `None` unless it was reached.
    pub fn time_to_goal(&self) -> Option<f64> {
        self.reached().then_some(self.time)
    }

    /// Labels of the non-coasting actions taken, in order, with their start times.
    pub fn primitive_sequence(&self, coast_label: u32) -> Vec<(f64, u32)> {
        self.samples.iter().filter(|s| s.label != coast_label && s.label != NO_ACTION).map(|s| (s.t, s.label)).collect()
    }
}

/// Budgets of a simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Stop with [`Outcome::TimeLimit`] past this simulated time, s.
    pub max_time: f64,
    /// Stop with [`Outcome::TimeLimit`] after this many decisions.
    pub max_decisions: usize,
    /// Record every decision (false: only maneuvers and the end).
    pub record_all: bool,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self { max_time: 600.0, max_decisions: 5_000_000, record_all: true }
    }
}

/// Fly a closed loop: at each step ask `choose` for a decision, apply it,
/// stop at the goal, when no option is finite, when a decision repeats at
/// the same hybrid state (a cycle without progress), or at the budget.
///
/// `choose(mode, s, t)` returns the decision to apply (usually [`decide`]);
/// `goal(mode, s)` says whether the run has arrived; `coast_label` marks
/// actions after which repeated states are expected and not checked.
pub fn simulate<C, G>(mut choose: C, goal: G, mode0: usize, s0: &[f64], coast_label: u32, settings: &SimSettings) -> Run
where
    C: FnMut(usize, &[f64], f64) -> Option<Decision>,
    G: Fn(usize, &[f64]) -> bool,
{
    let mut mode = mode0;
    let mut s = s0.to_vec();
    let mut t = 0.0;
    let mut cost = 0.0;
    let mut samples = Vec::new();
    let mut decisions = 0;
    let mut seen: HashSet<(usize, Vec<i64>)> = HashSet::new();
    let finish =
        |outcome: Outcome, t: f64, cost: f64, decisions: usize, mode: usize, s: &[f64], mut samples: Vec<Sample>| {
            samples.push(Sample { t, mode, state: s.to_vec(), label: NO_ACTION });
            Run { outcome, time: t, cost, decisions, samples }
        };
    loop {
        if goal(mode, &s) {
            return finish(Outcome::Reached, t, cost, decisions, mode, &s, samples);
        }
        if t > settings.max_time || decisions >= settings.max_decisions {
            return finish(Outcome::TimeLimit, t, cost, decisions, mode, &s, samples);
        }
        let Some(d) = choose(mode, &s, t) else {
            return finish(
                Outcome::NoSolution { reason: "no primitive leads to a state with finite cost-to-go".into() },
                t,
                cost,
                decisions,
                mode,
                &s,
                samples,
            );
        };
        if !d.score.is_finite() {
            return finish(
                Outcome::NoSolution { reason: "every option has infinite cost-to-go".into() },
                t,
                cost,
                decisions,
                mode,
                &s,
                samples,
            );
        }
        if d.label != coast_label {
            let key = (mode, s.iter().map(|v| (v * 1e9).round() as i64).collect::<Vec<_>>());
            if !seen.insert(key) {
                return finish(
                    Outcome::NoSolution {
                        reason: format!("cycle: the same maneuver decision repeated at t = {t:.4} s"),
                    },
                    t,
                    cost,
                    decisions,
                    mode,
                    &s,
                    samples,
                );
            }
        }
        if settings.record_all || d.label != coast_label || decisions == 0 {
            samples.push(Sample { t, mode, state: s.clone(), label: d.label });
        }
        decisions += 1;
        t += d.duration;
        cost += d.cost;
        mode = d.to_mode;
        s.copy_from_slice(d.next_state());
    }
}
