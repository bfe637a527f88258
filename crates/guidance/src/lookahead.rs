//! The look-ahead strategy (thesis 3.2.5 "Proposed Improvement", Table 3.6,
//! and 3.5): plan over two or more hybrid decisions with the nominal value
//! function, keeping only first moves that lower the nominal cost-to-go and
//! from which the reconfigured automaton can still reach the goal.
//!
//! A hybrid decision is a pair `(tau, p)`: coast `tau` seconds in the current
//! trim, then fly maneuver `p` (thesis 2.3). The planner searches sequences
//! of up to `depth` decisions of the *reconfigured* automaton. Following the
//! thesis ("estimate how long it will take to reach the achievable
//! destination region", Lemma 3.3), a sequence that ends in the goal is
//! scored by its true cost and preferred to every sequence that does not;
//! only when none reaches the goal are sequences scored by true cost plus
//! the nominal `J` at their end. It flies the first decision and plans again. Candidate coasting times are those at which the landing point
//! crosses a grid breakpoint (on a line, where the interpolated `J` is
//! piecewise linear in `tau` and so takes its minimum) or, for other
//! kinematics, multiples of the sampling period, up to a horizon.

use automaton::{Automaton, Kinematics};
use dp::HybridProblem;

use crate::law::{Decision, ValueSource, MAX_STATE};
use crate::ma::{apply_maneuver, coast, maneuver_label, MaProblem, COAST};
use crate::partition::Validity;

/// Settings of the look-ahead planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookaheadSettings {
    /// Decisions scored per plan (>= 1; the thesis uses two).
    pub depth: usize,
    /// Longest coasting time considered in one decision, s.
    pub horizon_s: f64,
    /// Coasting-time sampling period for non-line kinematics, s.
    pub sample_period_s: f64,
    /// Candidates (coasting times) kept per maneuver at each level.
    pub keep: usize,
}

impl Default for LookaheadSettings {
    fn default() -> Self {
        Self { depth: 2, horizon_s: 60.0, sample_period_s: 0.1, keep: 3 }
    }
}

/// One planned hybrid decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Coasting time before the maneuver, s.
    pub coast_s: f64,
    /// Maneuver label ([`COAST`] for a coast-only plan).
    pub label: u32,
    /// Score of the best sequence that starts with this decision.
    pub score: f64,
}

#[derive(Debug, Clone, Copy)]
struct Cand {
    tau: f64,
    label: u32,
    cost: f64,
    mode: usize,
    state: [f64; MAX_STATE],
    leaf: f64,
    /// The sequence's cost is exact from here: the goal (leaf 0) or a state
    /// where the nominal value is valid for the flown automaton (leaf = J).
    goal: bool,
}

/// Trims of `a` from which the goal trims can be reached in the graph.
pub fn goal_reachable(a: &Automaton, goal_trims: &[usize]) -> Vec<bool> {
    let n = a.n_trims();
    let mut ok = vec![false; n];
    for &g in goal_trims {
        ok[g] = true;
    }
    loop {
        let mut changed = false;
        for q in 0..n {
            if !ok[q] && a.maneuvers_from(q).iter().any(|&m| ok[a.target_index(m)]) {
                ok[q] = true;
                changed = true;
            }
        }
        if !changed {
            return ok;
        }
    }
}

fn coast_times(problem: &MaProblem<'_>, mode: usize, s: &[f64], offset: f64, settings: &LookaheadSettings) -> Vec<f64> {
    let a = problem.automaton();
    let trim = &a.trims()[mode];
    let mut out = vec![0.0];
    match a.kinematics() {
        Kinematics::Line => {
            let v = trim.velocity;
            if v != 0.0 {
                for &b in problem.grid().axes()[0].points() {
                    let tau = (b - s[0] - offset) / v;
                    if tau > 0.0 && tau <= settings.horizon_s {
                        out.push(tau);
                    }
                }
            }
        }
        _ => {
            let n = (settings.horizon_s / settings.sample_period_s).floor() as usize;
            out.extend((1..=n).map(|k| k as f64 * settings.sample_period_s));
        }
    }
    out
}

fn candidates<V: ValueSource + ?Sized>(
    problem: &MaProblem<'_>,
    values: &V,
    valid: Option<&Validity<'_>>,
    mode: usize,
    s: &[f64],
    settings: &LookaheadSettings,
    allow_instant: bool,
) -> Vec<Cand> {
    let exact = |m: usize, x: &[f64], leaf: f64| leaf.is_finite() && valid.is_some_and(|v| v.valid(m, x));
    let a = problem.automaton();
    let k = a.kinematics();
    let d = k.state_dim();
    let trim = &a.trims()[mode];
    let mut out = Vec::new();
    let mut c = [0.0; MAX_STATE];
    let mut l = [0.0; MAX_STATE];
    // coast only (the trim itself may carry the vehicle into the goal)
    if trim.velocity != 0.0 {
        for tau in coast_times(problem, mode, s, 0.0, settings) {
            if tau == 0.0 {
                continue;
            }
            coast(k, trim, s, tau, &mut c[..d]);
            let at_goal = problem.terminal(mode, &c[..d]).is_some();
            let leaf = if at_goal { 0.0 } else { values.value(mode, &c[..d]) };
            let goal = at_goal || exact(mode, &c[..d], leaf);
            if leaf.is_finite() {
                out.push(Cand { tau, label: COAST, cost: trim.coast_cost_rate * tau, mode, state: c, leaf, goal });
            }
        }
    }
    for &mi in a.maneuvers_from(mode) {
        let m = &a.maneuvers()[mi];
        let to = a.target_index(mi);
        let offset = if k == Kinematics::Line { m.displacement[0] } else { 0.0 };
        let instant = is_instant(m);
        for tau in coast_times(problem, mode, s, offset, settings) {
            if instant && tau == 0.0 && !allow_instant {
                continue;
            }
            coast(k, trim, s, tau, &mut c[..d]);
            apply_maneuver(k, m, &c[..d], &mut l[..d]);
            let at_goal = problem.terminal(to, &l[..d]).is_some();
            let leaf = if at_goal { 0.0 } else { values.value(to, &l[..d]) };
            let goal = at_goal || exact(to, &l[..d], leaf);
            if leaf.is_finite() {
                out.push(Cand {
                    tau,
                    label: maneuver_label(mi),
                    cost: trim.coast_cost_rate * tau + m.cost,
                    mode: to,
                    state: l,
                    leaf,
                    goal,
                });
            }
        }
    }
    out
}

/// A maneuver that takes no time and moves nothing: a free trim switch.
fn is_instant(m: &automaton::Maneuver) -> bool {
    m.duration_s == 0.0 && m.displacement.iter().all(|&d| d == 0.0) && m.heading_change_deg == 0.0
}

/// The candidate is an instantaneous switch with no coasting: the vehicle is where it was, in
/// another trim. Switching again right away is never needed (switch directly instead) and
/// lets plans that tie switch back and forth, so the next decision must move first.
fn instant_step(problem: &MaProblem<'_>, c: &Cand) -> bool {
    c.tau == 0.0 && crate::ma::label_maneuver(c.label).is_some_and(|k| is_instant(&problem.automaton().maneuvers()[k]))
}

/// Keep the `k` best candidates (by one-step score) of each label.
fn best_per_label(mut cands: Vec<Cand>, k: usize) -> Vec<Cand> {
    cands.sort_by(|a, b| a.label.cmp(&b.label).then((a.cost + a.leaf).total_cmp(&(b.cost + b.leaf))));
    let mut out = Vec::new();
    let mut run = 0;
    for (i, c) in cands.iter().enumerate() {
        run = if i > 0 && cands[i - 1].label == c.label { run + 1 } else { 0 };
        if run < k {
            out.push(*c);
        }
    }
    out
}

/// Score of a candidate sequence: `(reaches_goal, cost)`. Sequences that
/// reach the goal are scored by their true cost alone and preferred to any
/// that does not; the others by true cost plus the nominal `J` at the end.
type Score = (bool, f64);

fn better(a: Score, b: Score) -> bool {
    match (a.0, b.0) {
        (true, false) => true,
        (false, true) => false,
        _ => a.1 < b.1,
    }
}

#[allow(clippy::too_many_arguments)]
fn completion<V: ValueSource + ?Sized>(
    problem: &MaProblem<'_>,
    values: &V,
    valid: Option<&Validity<'_>>,
    reach: &[bool],
    mode: usize,
    s: &[f64],
    depth: usize,
    settings: &LookaheadSettings,
    allow_instant: bool,
) -> Score {
    let cands: Vec<Cand> = candidates(problem, values, valid, mode, s, settings, allow_instant)
        .into_iter()
        .filter(|c| reach[c.mode])
        .collect();
    let d = s.len();
    let mut best: Score = (false, f64::INFINITY);
    if let Some(g) = cands.iter().filter(|c| c.goal).map(|c| c.cost + c.leaf).reduce(f64::min) {
        best = (true, g);
    }
    if depth <= 1 {
        if !best.0 {
            best.1 = cands.iter().map(|c| c.cost + c.leaf).fold(f64::INFINITY, f64::min);
        }
        return best;
    }
    for c in best_per_label(cands.into_iter().filter(|c| !c.goal).collect(), settings.keep) {
        let allow = !instant_step(problem, &c);
        let rest = completion(problem, values, valid, reach, c.mode, &c.state[..d], depth - 1, settings, allow);
        let total = (rest.0, c.cost + rest.1);
        if better(total, best) {
            best = total;
        }
    }
    best
}

/// Plan one hybrid decision from `(mode, s)`; `None` when no first move both
/// lowers the nominal cost-to-go and keeps the goal reachable. With `valid`
/// (the partition function's achievable region, Lemma 3.4), sequences that
/// end where the nominal value is valid are scored exactly, like those that
/// reach the goal. With `allow_instant` false, plans may not start with an
/// instantaneous switch at the current state (the pilot has just switched).
#[allow(clippy::too_many_arguments)]
pub fn plan<V: ValueSource + ?Sized>(
    problem: &MaProblem<'_>,
    values: &V,
    valid: Option<&Validity<'_>>,
    reach: &[bool],
    mode: usize,
    s: &[f64],
    settings: &LookaheadSettings,
    allow_instant: bool,
) -> Option<Plan> {
    let here = values.value(mode, s);
    let d = s.len();
    let cands: Vec<Cand> = candidates(problem, values, valid, mode, s, settings, allow_instant)
        .into_iter()
        .filter(|c| reach[c.mode] && (c.goal || c.leaf < here))
        .collect();
    let mut best: Option<(Score, Plan)> = None;
    for c in best_per_label(cands, settings.keep.max(1)) {
        let score: Score = if c.goal {
            (true, c.cost + c.leaf)
        } else if settings.depth <= 1 {
            (false, c.cost + c.leaf)
        } else {
            let allow = !instant_step(problem, &c);
            let rest =
                completion(problem, values, valid, reach, c.mode, &c.state[..d], settings.depth - 1, settings, allow);
            (rest.0, c.cost + rest.1)
        };
        if score.1.is_finite() && best.is_none_or(|(b, _)| better(score, b)) {
            best = Some((score, Plan { coast_s: c.tau, label: c.label, score: score.1 }));
        }
    }
    best.map(|(_, p)| p)
}

/// A look-ahead pilot: plans, then feeds [`crate::law::simulate`] the
/// coasting steps (at most `period` s each) and the maneuver of the plan.
pub struct LookaheadPilot<'p, 'a, V: ?Sized> {
    problem: &'p MaProblem<'a>,
    values: &'p V,
    valid: Option<&'p Validity<'p>>,
    reach: Vec<bool>,
    settings: LookaheadSettings,
    period: f64,
    pending: Option<(f64, u32)>,
    /// The last decision was an instantaneous switch with no coasting (see [`instant_step`]).
    just_switched: bool,
    /// Decisions for which no look-ahead plan passed the filters and the
    /// one-step law of Eq. 2.2 was used instead.
    pub fallbacks: usize,
}

impl<'p, 'a, V: ValueSource + ?Sized> LookaheadPilot<'p, 'a, V> {
    /// A pilot flying `problem` (the reconfigured automaton, coasting at the
    /// decision `period`) with `values` (the nominal value function).
    pub fn new(problem: &'p MaProblem<'a>, values: &'p V, settings: LookaheadSettings, period: f64) -> Self {
        let reach = goal_reachable(problem.automaton(), &problem.goal().trims);
        Self {
            problem,
            values,
            valid: None,
            reach,
            settings,
            period,
            pending: None,
            just_switched: false,
            fallbacks: 0,
        }
    }

    /// Score plans that reach the nominal value function's valid region
    /// exactly (partition-aware look-ahead, Lemma 3.4).
    pub fn with_validity(mut self, valid: &'p Validity<'p>) -> Self {
        self.valid = Some(valid);
        self
    }

    /// The next decision (the `choose` argument of [`crate::law::simulate`]).
    pub fn choose(&mut self, mode: usize, s: &[f64], _t: f64) -> Option<Decision> {
        if self.pending.is_none() {
            let allow = !self.just_switched;
            match plan(self.problem, self.values, self.valid, &self.reach, mode, s, &self.settings, allow) {
                Some(p) => self.pending = Some((p.coast_s, p.label)),
                None => {
                    self.fallbacks += 1;
                    return crate::law::decide(self.problem, self.values, mode, s);
                }
            }
        }
        let (remaining, label) = self.pending.expect("set above");
        self.just_switched = false;
        let a = self.problem.automaton();
        let k = a.kinematics();
        let d = s.len();
        let mut to_state = [0.0; MAX_STATE];
        if remaining > 1e-12 {
            let tau = remaining.min(self.period);
            let trim = &a.trims()[mode];
            coast(k, trim, s, tau, &mut to_state[..d]);
            self.pending =
                if label == COAST && remaining - tau <= 1e-12 { None } else { Some((remaining - tau, label)) };
            let cost = trim.coast_cost_rate * tau;
            let j =
                self.problem.terminal(mode, &to_state[..d]).unwrap_or_else(|| self.values.value(mode, &to_state[..d]));
            return Some(Decision {
                label: COAST,
                cost,
                duration: tau,
                to_mode: mode,
                to_state,
                dim: d,
                score: cost + j,
            });
        }
        self.pending = None;
        let mi = crate::ma::label_maneuver(label)?;
        let m = &a.maneuvers()[mi];
        self.just_switched = is_instant(m);
        apply_maneuver(k, m, s, &mut to_state[..d]);
        let to = a.target_index(mi);
        let j = self.problem.terminal(to, &to_state[..d]).unwrap_or_else(|| self.values.value(to, &to_state[..d]));
        Some(Decision { label, cost: m.cost, duration: m.duration_s, to_mode: to, to_state, dim: d, score: m.cost + j })
    }
}
