//! The look-ahead strategy (thesis 3.2.5 "Proposed Improvement", Table 3.6,
//! and 3.5): plan over several hybrid decisions of the *reconfigured*
//! automaton with the nominal value function, instead of one (Eq. 2.2).
//!
//! The thesis's recipe is: find the decision sequences that lead to lower
//! nominal cost, estimate from each how long it takes to reach the
//! achievable destination region (where the nominal value is valid for the
//! reconfigured automaton, Lemmas 3.3-3.4), and fly the sequence with the
//! best total. Made precise, that is a best-first (A*) search:
//!
//! * nodes are hybrid states `(trim, x)`, edges the decisions the DP itself
//!   offers ([`MaProblem`]'s coasting steps and maneuvers of the reconfigured
//!   automaton), with their true costs `g`;
//! * a node is scored `f = g + J_nom(node)`. The reconfigured automaton is a
//!   restriction of the nominal one, so `J_nom` never exceeds the true
//!   reconfigured cost-to-go (it is an admissible heuristic), and because
//!   `J_nom` satisfies Bellman's equation over a superset of the edges it is
//!   consistent: nodes leave the queue in order of `f`, and the first goal
//!   node to leave it ends an optimal plan (up to interpolation error and the
//!   duplicate test below);
//! * with an [`Achievable`] region (the partition function, Lemma 3.4), a
//!   node inside it can end the search too: from there the nominal policy
//!   uses only surviving primitives, so the guidance law of Eq. 2.2 flies the
//!   rest. The node goes back into the queue at its exact cost (for
//!   [`FlownPartition`] the flown cost of that tail, which can exceed the
//!   interpolated `J_nom`) and ends the search when it leaves the queue first.
//!
//! A shortest coasting step that stays inside its node's duplicate cell is
//! chained (flown again, decision by decision) until it leaves the cell, so
//! that short steps on coarse cells are not lost to the duplicate test.
//!
//! Two states in the same sub-cell of the grid (each grid cell split
//! `subdivision` times per axis) with the same trim count as one (the
//! duplicate test of hybrid A*, Dolgov et al. 2008): the search is finite.
//! When a plan needs more than [`LookaheadSettings::budget`] expansions, the
//! pilot flies the first decision towards the best open node and plans again
//! (a receding horizon); when the search runs dry it falls back to Eq. 2.2.

use std::cmp::Ordering;
use std::collections::hash_map::Entry;
use std::collections::{BinaryHeap, HashMap, VecDeque};

use automaton::Automaton;
use dp::{Action, HybridProblem};

use crate::law::{decide, Decision, ValueSource, MAX_STATE};
use crate::ma::{label_maneuver, MaProblem, COAST};
use crate::view::ModeMap;

/// Settings of the look-ahead planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LookaheadSettings {
    /// Most nodes expanded per plan. A plan that needs more flies one
    /// decision towards the best open node and plans again.
    pub budget: usize,
    /// Duplicate-test cells per grid cell and axis (>= 1).
    pub subdivision: u32,
}

impl LookaheadSettings {
    /// The default settings as a constant: 200,000 expansions per plan, one
    /// duplicate cell per grid cell and axis.
    pub const DEFAULT: Self = Self { budget: 200_000, subdivision: 1 };
}

impl Default for LookaheadSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// Where the nominal value function is valid for the flown (reconfigured)
/// automaton: from `(mode, s)` the nominal policy reaches the goal with
/// surviving primitives only, so its cost-to-go is the nominal `J`
/// (thesis Lemma 3.4, the achievable destination region).
pub trait Achievable {
    /// The cost of flying the nominal policy to the goal from `(mode, s)`
    /// when it uses only surviving primitives, `None` when that is not
    /// known. `nominal_j` is the nominal value there (what the tabulated
    /// partition function, by Lemma 3.4, takes the cost to be).
    fn valid_cost(&self, mode: usize, s: &[f64], nominal_j: f64) -> Option<f64>;

    /// True when the nominal policy is known to use only surviving primitives from `(mode, s)`.
    fn valid(&self, mode: usize, s: &[f64]) -> bool {
        self.valid_cost(mode, s, 0.0).is_some()
    }
}

impl Achievable for crate::partition::Validity<'_> {
    fn valid_cost(&self, mode: usize, s: &[f64], nominal_j: f64) -> Option<f64> {
        crate::partition::Validity::valid(self, mode, s).then_some(nominal_j)
    }
}

/// Either test proves validity: the tabulated partition function first
/// (cheap), the flown one when it does not decide.
impl<A: Achievable, B: Achievable> Achievable for (A, B) {
    fn valid_cost(&self, mode: usize, s: &[f64], nominal_j: f64) -> Option<f64> {
        self.0.valid_cost(mode, s, nominal_j).or_else(|| self.1.valid_cost(mode, s, nominal_j))
    }
}

/// The partition function evaluated along the flown nominal policy (thesis
/// 4.2.2: "which trim states are used under the optimal policy to direct the
/// vehicle to the goal"), at the exact state instead of at grid points:
/// fly the guidance law of Eq. 2.2 with the nominal value function over the
/// *nominal* automaton from the state, and call it valid when the run
/// reaches the goal and uses no primitive the flown automaton lacks.
///
/// The tabulated [`crate::partition::Validity`] closes the policy over every
/// interpolation corner and so is sound but can be nearly empty (a corner
/// anywhere along the way that uses a lost primitive condemns the node);
/// this test follows the one trajectory the law flies.
pub struct FlownPartition<'p, 'a, V: ?Sized> {
    nominal: &'p MaProblem<'a>,
    values: &'p V,
    /// flown trim -> nominal trim (exact matches only)
    to_nominal: Vec<Option<usize>>,
    /// [`crate::partition::removed_mask`] of nominal vs flown
    lost: Vec<u64>,
    n_trims: usize,
    max_decisions: usize,
}

impl<'p, 'a, V: ValueSource + ?Sized> FlownPartition<'p, 'a, V> {
    /// `nominal` is the problem the nominal value function `values` (read in
    /// the nominal automaton's trims) was solved for; `flown` the automaton
    /// actually flown.
    pub fn new(nominal: &'p MaProblem<'a>, values: &'p V, flown: &Automaton) -> Self {
        let na = nominal.automaton();
        let map = ModeMap::between(na, flown);
        let to_nominal = (0..flown.n_trims())
            .map(|q| match map.entry(q) {
                [(m, w)] if *w == 1.0 => Some(*m),
                _ => None,
            })
            .collect();
        Self {
            nominal,
            values,
            to_nominal,
            lost: crate::partition::removed_mask(na, flown),
            n_trims: na.n_trims(),
            max_decisions: 10_000,
        }
    }

    fn lost_bit(&self, b: usize) -> bool {
        self.lost[b / 64] >> (b % 64) & 1 == 1
    }
}

impl<V: ValueSource + ?Sized> Achievable for FlownPartition<'_, '_, V> {
    /// The flown cost of the nominal policy (not `nominal_j`): exact for the
    /// law that flies the rest.
    fn valid_cost(&self, mode: usize, s: &[f64], _nominal_j: f64) -> Option<f64> {
        let Some(Some(mut m)) = self.to_nominal.get(mode).copied() else { return None };
        let d = s.len();
        let mut x = [0.0; MAX_STATE];
        x[..d].copy_from_slice(s);
        let j0 = self.values.value(m, s);
        if !j0.is_finite() {
            return None;
        }
        // the nominal law descends J (Definition 2.3); a run much longer than J is lost
        let horizon = 2.0 * j0 + 10.0;
        let kin = self.nominal.automaton().kinematics();
        let goal = self.nominal.goal();
        let (mut t, mut cost) = (0.0, 0.0);
        for _ in 0..self.max_decisions {
            if self.nominal.terminal(m, &x[..d]).is_some() || goal.contains(kin, m, &x[..d]) {
                return Some(cost);
            }
            if self.lost_bit(m) || t > horizon {
                return None;
            }
            let dec = decide(self.nominal, self.values, m, &x[..d])?;
            if !dec.score.is_finite() || label_maneuver(dec.label).is_some_and(|k| self.lost_bit(self.n_trims + k)) {
                return None;
            }
            t += dec.duration;
            cost += dec.cost;
            m = dec.to_mode;
            x[..d].copy_from_slice(dec.next_state());
        }
        None
    }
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

/// How a plan ends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanEnd {
    /// In the goal set: the plan is the whole flight.
    Goal,
    /// In the achievable region: Eq. 2.2 with the nominal value flies the rest.
    Achievable,
    /// The expansion budget ran out: the plan leads to the best open node.
    Budget,
}

/// A planned sequence of decisions.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The decisions, in order (empty when the start is already achievable).
    pub steps: Vec<Decision>,
    /// How the plan ends.
    pub end: PlanEnd,
    /// Cost of the steps plus the nominal `J` where they end (exact for
    /// [`PlanEnd::Goal`] and [`PlanEnd::Achievable`]).
    pub estimate: f64,
    /// Nodes expanded to find it.
    pub expanded: usize,
}

#[derive(Debug, Clone, Copy)]
struct Node {
    mode: usize,
    state: [f64; MAX_STATE],
    g: f64,
    /// the decision that led here (unused at the root)
    step: Option<Decision>,
    parent: usize,
    goal: bool,
}

/// Queue entry: smallest `f` first; among equal `f` the deeper node (larger
/// `g`), so that plateaus of the heuristic are crossed, not flooded.
#[derive(Debug, Clone, Copy)]
struct Item {
    f: f64,
    g: f64,
    node: usize,
    /// `f` is exact: the node is in the achievable region and `f - g` the
    /// flown cost of the nominal policy from there
    exact: bool,
}

impl PartialEq for Item {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Item {
    fn cmp(&self, other: &Self) -> Ordering {
        // BinaryHeap is a max-heap: reverse f, prefer exact, then larger g, then the older node
        other
            .f
            .total_cmp(&self.f)
            .then(self.exact.cmp(&other.exact))
            .then(self.g.total_cmp(&other.g))
            .then(other.node.cmp(&self.node))
    }
}

type Key = (usize, [u32; MAX_STATE]);

/// The duplicate-test cell of `(mode, s)`; `None` off the grid.
fn key(problem: &MaProblem<'_>, sub: u32, mode: usize, s: &[f64]) -> Option<Key> {
    let mut k = [0u32; MAX_STATE];
    for (d, axis) in problem.grid().axes().iter().enumerate().take(s.len()) {
        let (i, _, t) = axis.locate(s[d])?;
        k[d] = i as u32 * sub + ((t * sub as f64) as u32).min(sub - 1);
    }
    Some((mode, k))
}

/// Most coasting steps chained into one search edge (see [`plan`]).
const MAX_CHAIN: usize = 10_000;

/// The coasting step of `duration` from `(mode, s)`, or the shorter one the
/// goal capture cuts it to.
fn same_coast(
    problem: &MaProblem<'_>,
    mode: usize,
    s: &[f64],
    duration: f64,
    at_goal: &impl Fn(usize, &[f64]) -> bool,
) -> Option<Decision> {
    let mut out = None;
    problem.actions(mode, s, |a: Action<'_>| {
        if out.is_none()
            && a.label == COAST
            && (a.duration == duration || (a.duration < duration && at_goal(a.to_mode, a.to_state)))
        {
            out = Some(Decision::from_action(&a, s.len(), f64::INFINITY));
        }
    });
    out
}

fn path(nodes: &[Node], mut at: usize) -> Vec<Decision> {
    let mut out = Vec::new();
    while let Some(step) = nodes[at].step {
        out.push(step);
        at = nodes[at].parent;
    }
    out.reverse();
    out
}

/// Plan from `(mode, s)` over the decisions of `problem` (the flown,
/// reconfigured automaton) with the nominal value function `values` (read
/// in the flown automaton's trims, e.g. a [`crate::ValueView`]), stopping at
/// the goal or, with `valid`, in the achievable region. `reach` (from
/// [`goal_reachable`]) prunes trims that cannot reach the goal.
///
/// The duplicate test is an approximation: two states in one cell may not
/// have the same futures (near a small goal set only one of them may hit
/// it). A search that runs dry is therefore repeated with cells split 4, 16
/// and 64 times finer per axis, within the same expansion budget in all;
/// `None` when even the finest search reaches no goal.
pub fn plan<V: ValueSource + ?Sized>(
    problem: &MaProblem<'_>,
    values: &V,
    valid: Option<&dyn Achievable>,
    reach: &[bool],
    mode: usize,
    s: &[f64],
    settings: &LookaheadSettings,
) -> Option<Plan> {
    let mut spent = 0;
    for refine in [1, 4, 16, 64] {
        let sub = settings.subdivision.max(1).saturating_mul(refine);
        let budget = settings.budget.saturating_sub(spent);
        match search(problem, values, valid, reach, mode, s, sub, budget) {
            Ok(mut p) => {
                p.expanded += spent;
                return Some(p);
            }
            Err(expanded) => spent += expanded,
        }
        if spent >= settings.budget {
            break;
        }
    }
    None
}

/// One best-first search with `sub` duplicate cells per grid cell and axis;
/// `Err(expanded)` when it runs dry.
#[allow(clippy::too_many_arguments)]
fn search<V: ValueSource + ?Sized>(
    problem: &MaProblem<'_>,
    values: &V,
    valid: Option<&dyn Achievable>,
    reach: &[bool],
    mode: usize,
    s: &[f64],
    sub: u32,
    budget: usize,
) -> Result<Plan, usize> {
    let d = s.len();
    let mut search = Search {
        problem,
        values,
        kin: problem.automaton().kinematics(),
        sub,
        d,
        nodes: Vec::new(),
        heap: BinaryHeap::new(),
        cells: HashMap::new(),
    };
    let root_goal = search.at_goal(mode, s);
    let h0 = if root_goal { 0.0 } else { values.value(mode, s) };
    if !h0.is_finite() || !reach.get(mode).copied().unwrap_or(false) {
        // nothing a finer search could change
        return Err(budget);
    }
    let mut state = [0.0; MAX_STATE];
    state[..d].copy_from_slice(s);
    search.nodes.push(Node { mode, state, g: 0.0, step: None, parent: 0, goal: root_goal });
    search.heap.push(Item { f: h0, g: 0.0, node: 0, exact: false });
    if let Some(k) = search.key(mode, s) {
        search.cells.insert(k, (0.0, false));
    }
    let mut expanded = 0;
    let mut succ: Vec<Decision> = Vec::new();
    while let Some(item) = search.heap.pop() {
        let plan = |end: PlanEnd, estimate: f64, expanded: usize, nodes: &[Node]| Plan {
            steps: path(nodes, item.node),
            end,
            estimate,
            expanded,
        };
        if item.exact {
            // no open node can do better than this achievable one
            return Ok(plan(PlanEnd::Achievable, item.f, expanded, &search.nodes));
        }
        let n = search.nodes[item.node];
        let Some(parent_key) = search.close(&n) else { continue };
        if n.goal {
            return Ok(plan(PlanEnd::Goal, item.f, expanded, &search.nodes));
        }
        // in the achievable region: queue it again at its exact cost (the flown tail may cost
        // more than the interpolated nominal value said), and expand it like any other node
        if let Some(c) = valid.and_then(|v| v.valid_cost(n.mode, &n.state[..d], item.f - item.g)) {
            let f = item.g + c;
            if f <= item.f + 1e-9 * item.f.abs().max(1.0) {
                return Ok(plan(PlanEnd::Achievable, f, expanded, &search.nodes));
            }
            search.heap.push(Item { f, g: item.g, node: item.node, exact: true });
        }
        if expanded >= budget {
            // receding horizon: head for the best node still open (this one)
            return Ok(plan(PlanEnd::Budget, item.f, expanded, &search.nodes));
        }
        expanded += 1;
        succ.clear();
        problem.actions(n.mode, &n.state[..d], |a: Action<'_>| {
            if reach[a.to_mode] {
                succ.push(Decision::from_action(&a, d, f64::INFINITY));
            }
        });
        for &first in &succ {
            search.push_successor(&n, item.node, parent_key, first);
        }
    }
    Err(expanded)
}

/// The state of one best-first search ([`search`]).
struct Search<'s, 'a, V: ?Sized> {
    problem: &'s MaProblem<'a>,
    values: &'s V,
    kin: automaton::Kinematics,
    sub: u32,
    /// State dimension.
    d: usize,
    nodes: Vec<Node>,
    heap: BinaryHeap<Item>,
    /// Best g seen per cell, and whether the cell has been expanded.
    cells: HashMap<Key, (f64, bool)>,
}

impl<V: ValueSource + ?Sized> Search<'_, '_, V> {
    /// The goal of the flight (the DP's goal set may be a single node).
    fn at_goal(&self, m: usize, x: &[f64]) -> bool {
        self.problem.terminal(m, x).is_some() || self.problem.goal().contains(self.kin, m, x)
    }

    fn key(&self, mode: usize, s: &[f64]) -> Option<Key> {
        key(self.problem, self.sub, mode, s)
    }

    /// Mark the cell of `n` expanded: `None` when it already was (a
    /// duplicate, skipped), else `Some` of its cell (`None` inside off the grid).
    fn close(&mut self, n: &Node) -> Option<Option<Key>> {
        let k = self.key(n.mode, &n.state[..self.d]);
        if let Some(k) = k {
            match self.cells.get_mut(&k) {
                Some((_, closed)) if *closed => return None,
                Some(c) => c.1 = true,
                None => {
                    self.cells.insert(k, (n.g, true));
                }
            }
        }
        Some(k)
    }

    /// Queue the successor of node `n` (index `parent`, cell `parent_key`)
    /// that starts with decision `first`, unless its cell holds a cheaper one.
    fn push_successor(&mut self, n: &Node, parent: usize, parent_key: Option<Key>, first: Decision) {
        let (problem, values) = (self.problem, self.values);
        let shortest = problem.coast_steps(n.mode).first().copied();
        let mut step = first;
        let mut g = n.g + step.cost;
        let mut parent = parent;
        // A shortest coasting step that stays in its node's cell would be dropped by the
        // duplicate test: keep coasting (the same step, flown decision by decision) until it
        // leaves. (Longer steps that come back to the cell, such as one full turn, are
        // dropped: they cost time and lead nowhere new.)
        let mut chained = 0;
        let chain_start = self.nodes.len();
        while step.label == COAST
            && step.to_mode == n.mode
            && shortest == Some(step.duration)
            && chained < MAX_CHAIN
            && !self.at_goal(step.to_mode, step.next_state())
            && parent_key.is_some()
            && self.key(step.to_mode, step.next_state()) == parent_key
        {
            step.score = step.cost + values.value(n.mode, step.next_state());
            self.nodes.push(Node { mode: n.mode, state: step.to_state, g, step: Some(step), parent, goal: false });
            parent = self.nodes.len() - 1;
            let at_goal = |m: usize, x: &[f64]| self.at_goal(m, x);
            let Some(next) = same_coast(problem, n.mode, step.next_state(), step.duration, &at_goal) else {
                break;
            };
            step = next;
            g += step.cost;
            chained += 1;
        }
        let to = step.next_state();
        let goal = self.at_goal(step.to_mode, to);
        let h = if goal { 0.0 } else { values.value(step.to_mode, to) };
        if !h.is_finite() {
            return;
        }
        // a chained step can end where the value reads inf (an unreached corner inside the
        // cell) while the chain ends at a finite one: score each by the chain's cost to its
        // end plus that value, or a pilot flying the plan stops there (law::simulate ends a
        // run at a decision of infinite score)
        for c in &mut self.nodes[chain_start..] {
            if let Some(st) = c.step.as_mut() {
                st.score = st.cost + (g - c.g) + h;
            }
        }
        // (goal states are never duplicates: a cell can hold a goal state and states just
        // outside the goal set, and only the former ends a plan)
        if let Some(k) = self.key(step.to_mode, to).filter(|_| !goal) {
            match self.cells.entry(k) {
                Entry::Occupied(mut e) => {
                    let (best, closed) = e.get_mut();
                    if *closed || *best <= g {
                        return;
                    }
                    *best = g;
                }
                Entry::Vacant(e) => {
                    e.insert((g, false));
                }
            }
        }
        step.score = step.cost + h;
        self.nodes.push(Node { mode: step.to_mode, state: step.to_state, g, step: Some(step), parent, goal });
        self.heap.push(Item { f: g + h, g, node: self.nodes.len() - 1, exact: false });
    }
}

/// What a look-ahead pilot did over a run ([`LookaheadPilot::stats`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PilotStats {
    /// Plans computed.
    pub plans: usize,
    /// Nodes expanded over all plans.
    pub expanded: usize,
    /// Decisions for which the search found nothing and Eq. 2.2 decided.
    pub fallbacks: usize,
}

/// A look-ahead pilot (the `choose` argument of [`crate::law::simulate`]):
/// plans with [`plan`], flies the plan's decisions, and plans again when
/// the plan is used up. In the achievable region it flies Eq. 2.2, and so
/// it does for the rest of the run once a search has found no way to the
/// goal at all.
pub struct LookaheadPilot<'p, 'a, V: ?Sized> {
    problem: &'p MaProblem<'a>,
    values: &'p V,
    valid: Option<&'p dyn Achievable>,
    reach: Vec<bool>,
    settings: LookaheadSettings,
    pending: VecDeque<Decision>,
    /// A search ran dry: no plan reaches the goal, so Eq. 2.2 flies the rest.
    gave_up: bool,
    /// Decisions for which the search found nothing and Eq. 2.2 decided.
    pub fallbacks: usize,
    /// Plans computed.
    pub plans: usize,
    /// Nodes expanded over all plans.
    pub expanded: usize,
}

impl<'p, 'a, V: ValueSource + ?Sized> LookaheadPilot<'p, 'a, V> {
    /// A pilot flying `problem` (the reconfigured automaton) with `values`
    /// (the nominal value function read in its trims).
    pub fn new(problem: &'p MaProblem<'a>, values: &'p V, settings: LookaheadSettings) -> Self {
        let reach = goal_reachable(problem.automaton(), &problem.goal().trims);
        Self {
            problem,
            values,
            valid: None,
            reach,
            settings,
            pending: VecDeque::new(),
            gave_up: false,
            fallbacks: 0,
            plans: 0,
            expanded: 0,
        }
    }

    /// What the pilot has done so far: plans, expansions, fallbacks.
    pub fn stats(&self) -> PilotStats {
        PilotStats { plans: self.plans, expanded: self.expanded, fallbacks: self.fallbacks }
    }

    /// End plans in the achievable region (partition-aware look-ahead, Lemma 3.4).
    pub fn with_validity(mut self, valid: &'p dyn Achievable) -> Self {
        self.valid = Some(valid);
        self
    }

    /// The next decision (the `choose` argument of [`crate::law::simulate`]).
    pub fn choose(&mut self, mode: usize, s: &[f64], _t: f64) -> Option<Decision> {
        if let Some(d) = self.pending.pop_front() {
            return Some(d);
        }
        if self.gave_up {
            self.fallbacks += 1;
            return decide(self.problem, self.values, mode, s);
        }
        let plan = plan(self.problem, self.values, self.valid, &self.reach, mode, s, &self.settings);
        self.plans += 1;
        let Some(plan) = plan else {
            // every reachable cell searched without reaching the goal: searching again from
            // the next state would repeat the work
            self.gave_up = true;
            self.fallbacks += 1;
            return decide(self.problem, self.values, mode, s);
        };
        self.expanded += plan.expanded;

        let mut steps = plan.steps.into_iter();
        let Some(first) = steps.next() else {
            // achievable here: the nominal policy flies the rest
            return decide(self.problem, self.values, mode, s);
        };
        if plan.end != PlanEnd::Budget {
            self.pending.extend(steps);
        }
        Some(first)
    }
}
