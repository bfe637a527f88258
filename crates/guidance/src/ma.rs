//! A maneuver automaton as a [`HybridProblem`]: modes are trims, actions are
//! "coast in the trim" and "fly a maneuver" (thesis 2.3, Eq. 2.1).

use automaton::{Automaton, Kinematics};
use dp::{Action, HybridProblem, Shift, Switch};
use grid::{Grid, MAX_DIMS};

use crate::capture::{first_entry_at, GoalSet, CAPTURE_MIN_S};

mod check;
mod rules;
pub use check::{check_problem, ProblemError};
pub(crate) use rules::{crossing_cost, least_cost_rates};
pub use rules::{Arrival, Reads};

/// Action label of coasting; maneuver `k` has label `k + 1`.
pub const COAST: u32 = 0;

/// Label of maneuver index `k`.
pub fn maneuver_label(k: usize) -> u32 {
    k as u32 + 1
}

/// Maneuver index of a label, `None` for [`COAST`] (and `NO_ACTION`).
pub fn label_maneuver(label: u32) -> Option<usize> {
    if label == COAST || label == dp::NO_ACTION {
        None
    } else {
        Some(label as usize - 1)
    }
}

/// How long one coasting action lasts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CoastRule {
    /// Line kinematics: coast exactly to the next breakpoint in the direction
    /// of motion (`tau = cell width / |v|`). Coasting is then exact (no
    /// interpolation), which is what makes the MA double integrator's value
    /// function match its closed form (thesis 4.1.2 on coasting step versus
    /// grid spacing). Other kinematics fall back to `Fixed(0.1)`.
    ToNextNode,
    /// Coast for a fixed time, s (the guidance decision period).
    Fixed(f64),
    /// Coast for each of `min_s, min_s * ratio, min_s * ratio^2, ...` up to
    /// `max_s` (a turning trim in the horizontal plane stops at one full
    /// turn): the coasting time is a decision variable of the hybrid control
    /// `(tau_q, p)` (thesis 2.3), so one action can carry the value along a
    /// whole straight or arc. Semi-Lagrangian reads are then few along an
    /// optimal path (the interpolation error does not pile up step after
    /// step) while the short steps still resolve a small goal.
    Geometric {
        /// Shortest coasting step, s (> 0).
        min_s: f64,
        /// Longest coasting step, s (>= `min_s`).
        max_s: f64,
        /// Ratio of consecutive steps (> 1).
        ratio: f64,
    },
}

impl CoastRule {
    /// The coasting steps, s, of a trim turning at `turn_rate_deg_s` in
    /// `kinematics` (ascending). Empty for `ToNextNode` (computed per state).
    pub fn durations(&self, kinematics: Kinematics, turn_rate_deg_s: f64) -> Vec<f64> {
        match *self {
            CoastRule::ToNextNode => Vec::new(),
            CoastRule::Fixed(t) => vec![t],
            CoastRule::Geometric { min_s, max_s, ratio } => {
                let turn = 360.0 / turn_rate_deg_s.abs();
                let cap =
                    if kinematics == Kinematics::HorizontalPlane && turn.is_finite() { max_s.min(turn) } else { max_s };
                let mut out = Vec::new();
                let mut t = min_s;
                while t < cap * (1.0 - 1e-9) && out.len() < 64 {
                    out.push(t);
                    t *= ratio;
                }
                out.push(cap.max(min_s));
                out
            }
        }
    }

    /// The rule as recorded in a `.vf` file's solver metadata (key `coast`):
    /// `to-next-node`, `fixed:<s>` or `geometric:<min_s>,<max_s>,<ratio>`.
    pub fn to_metadata(&self) -> String {
        match *self {
            CoastRule::ToNextNode => "to-next-node".into(),
            CoastRule::Fixed(t) => format!("fixed:{t}"),
            CoastRule::Geometric { min_s, max_s, ratio } => format!("geometric:{min_s},{max_s},{ratio}"),
        }
    }

    /// Parse [`CoastRule::to_metadata`]; `None` for anything else.
    pub fn from_metadata(text: &str) -> Option<CoastRule> {
        let rule = if text == "to-next-node" {
            CoastRule::ToNextNode
        } else if let Some(t) = text.strip_prefix("fixed:") {
            CoastRule::Fixed(t.parse().ok()?)
        } else {
            let mut it = text.strip_prefix("geometric:")?.split(',').map(|v| v.trim().parse::<f64>());
            let (min_s, max_s, ratio) = (it.next()?.ok()?, it.next()?.ok()?, it.next()?.ok()?);
            if it.next().is_some() {
                return None;
            }
            CoastRule::Geometric { min_s, max_s, ratio }
        };
        rule.is_valid().then_some(rule)
    }

    /// The shortest coasting step, s (`None` for `ToNextNode`): the guidance
    /// decision period that matches the rule.
    pub fn shortest(&self) -> Option<f64> {
        match *self {
            CoastRule::ToNextNode => None,
            CoastRule::Fixed(t) => Some(t),
            CoastRule::Geometric { min_s, .. } => Some(min_s),
        }
    }

    /// Whether the rule's parameters are usable: times finite and > 0,
    /// `max_s >= min_s`, `ratio > 1`.
    pub fn is_valid(&self) -> bool {
        match *self {
            CoastRule::ToNextNode => true,
            CoastRule::Fixed(t) => t.is_finite() && t > 0.0,
            CoastRule::Geometric { min_s, max_s, ratio } => {
                min_s.is_finite()
                    && min_s > 0.0
                    && max_s.is_finite()
                    && max_s >= min_s
                    && ratio.is_finite()
                    && ratio > 1.0
            }
        }
    }
}

/// The goal: a set of trims and a continuous state with tolerances.
#[derive(Debug, Clone, PartialEq)]
pub struct Goal {
    /// Trim indices (in the automaton the problem is built on) that end a run.
    pub trims: Vec<usize>,
    /// Position tolerance, ft (Euclidean over the position components).
    pub position_tolerance: f64,
    /// Heading tolerance, deg (horizontal plane only).
    pub heading_tolerance_deg: f64,
}

impl Goal {
    /// Whether `(trim, state)` is in the goal set (goal at the origin).
    pub fn contains(&self, kinematics: Kinematics, trim: usize, s: &[f64]) -> bool {
        if !self.trims.contains(&trim) {
            return false;
        }
        let pos = match kinematics {
            Kinematics::Line => s[0].abs(),
            // (a square around the disc first: most states are far from the goal)
            _ if s[0].abs() > self.position_tolerance || s[1].abs() > self.position_tolerance => return false,
            Kinematics::VerticalPlane | Kinematics::HorizontalPlane => s[0].hypot(s[1]),
        };
        if pos > self.position_tolerance {
            return false;
        }
        if kinematics == Kinematics::HorizontalPlane {
            let e = (s[2] + 180.0).rem_euclid(360.0) - 180.0;
            return e.abs() <= self.heading_tolerance_deg;
        }
        true
    }
}

/// Continuous motion of the relative state while coasting in a trim.
///
/// `s` is the vehicle state minus the goal, in the goal frame.
pub fn coast(kinematics: Kinematics, trim: &automaton::Trim, s: &[f64], tau: f64, out: &mut [f64]) {
    match kinematics {
        Kinematics::Line => out[0] = s[0] + trim.velocity * tau,
        Kinematics::VerticalPlane => {
            let g = trim.flight_path_deg.to_radians();
            out[0] = s[0] + trim.velocity * g.cos() * tau;
            out[1] = s[1] + trim.velocity * g.sin() * tau;
        }
        Kinematics::HorizontalPlane => {
            let psi = s[2].to_radians();
            let r = trim.turn_rate_deg_s.to_radians();
            if r.abs() < 1e-12 {
                out[0] = s[0] + trim.velocity * psi.cos() * tau;
                out[1] = s[1] + trim.velocity * psi.sin() * tau;
            } else {
                let radius = trim.velocity / r;
                let psi2 = psi + r * tau;
                out[0] = s[0] + radius * (psi2.sin() - psi.sin());
                out[1] = s[1] - radius * (psi2.cos() - psi.cos());
            }
            out[2] = s[2] + trim.turn_rate_deg_s * tau;
        }
    }
}

/// Relative state after a maneuver (body-frame displacement rotated by the
/// current heading in the horizontal plane).
pub fn apply_maneuver(kinematics: Kinematics, m: &automaton::Maneuver, s: &[f64], out: &mut [f64]) {
    match kinematics {
        Kinematics::Line => out[0] = s[0] + m.displacement[0],
        Kinematics::VerticalPlane => {
            out[0] = s[0] + m.displacement[0];
            out[1] = s[1] + m.displacement[1];
        }
        Kinematics::HorizontalPlane => {
            let (sn, cs) = s[2].to_radians().sin_cos();
            let (f, l) = (m.displacement[0], m.displacement[1]);
            out[0] = s[0] + f * cs - l * sn;
            out[1] = s[1] + f * sn + l * cs;
            out[2] = s[2] + m.heading_change_deg;
        }
    }
}

/// A maneuver automaton with a grid, a goal and a coasting rule: the DP
/// problem of thesis Eq. 2.1, and the action set of the guidance law
/// (Eq. 2.2) when built with [`CoastRule::Fixed`] at the decision period.
#[derive(Debug, Clone)]
pub struct MaProblem<'a> {
    automaton: &'a Automaton,
    grid: &'a Grid,
    goal: Goal,
    coast: CoastRule,
    dp_goal: Goal,
    is_goal_trim: Vec<bool>,
    /// Maneuvers out of each trim, flattened in `maneuvers_from` order
    /// (the emission order, which the policy's tie rule depends on).
    edges: Vec<Edge>,
    /// `edges[edge_start[q]..edge_start[q + 1]]` leave trim `q`.
    edge_start: Vec<usize>,
    /// The instantaneous switches out of each trim ([`HybridProblem::switches`]).
    switch_list: Vec<Vec<Switch>>,
    /// Least total cost of a chain of switches from each trim into a goal
    /// trim (0 for a goal trim, `inf` where none leads there).
    to_goal: Vec<f64>,
    /// Whether some maneuver out of trim `q` has a displacement (and so
    /// needs the heading's sine and cosine in the horizontal plane).
    displaces: Vec<bool>,
    /// Coasting steps of each trim, s (ascending; empty for
    /// [`CoastRule::ToNextNode`], which computes one per state).
    taus: Vec<Vec<f64>>,
    /// Horizontal-plane coasting from the grid's headings, precomputed.
    heading_table: Option<HeadingTable>,
    /// Horizontal plane: each trim's coasting steps as body-frame
    /// displacements `[forward, left]`, ft, rotated by the heading from any
    /// other heading (one sine and cosine per state instead of per step).
    body_steps: Vec<Vec<[f64; 2]>>,
    /// Horizontal plane with a goal of positive size: coasting steps that
    /// pass through it end there ([`crate::capture`]).
    capture: Option<GoalSet>,
    /// How a move's total is formed ([`Reads`]).
    reads: Reads,
    /// What entering the goal set costs ([`Arrival`]).
    arrival: Arrival,
    /// [`Arrival::per_ft`] of the automaton: the terminal cost per foot of
    /// distance to the goal position.
    arrival_per_ft: f64,
    /// [`Arrival::per_deg`] of the automaton: the terminal cost per degree
    /// of heading error (horizontal plane).
    arrival_per_deg: f64,
}

/// Horizontal-plane coasting displacements from every heading breakpoint of
/// the grid, for every trim and coasting step: the value-iteration sweeps
/// coast from grid nodes only, and the trigonometry of [`coast`] dominated
/// their cost. Computed by [`coast`] itself, so the successor states are the
/// same bits.
#[derive(Debug, Clone)]
struct HeadingTable {
    /// The heading breakpoints, deg.
    psi: Vec<f64>,
    /// `psi[0]` and the inverse mean spacing, for the index guess.
    p0: f64,
    inv_step: f64,
    /// `[dx, dy]` of each coasting step of each trim from each heading:
    /// trim `q` starts at `start[q]`, then heading-major, step-minor.
    d: Vec<[f64; 2]>,
    start: Vec<usize>,
}

impl HeadingTable {
    fn new(automaton: &Automaton, grid: &Grid, taus: &[Vec<f64>]) -> Option<Self> {
        if automaton.kinematics() != Kinematics::HorizontalPlane || grid.dim() != 3 {
            return None;
        }
        let psi = grid.axes()[2].points().to_vec();
        let n = psi.len();
        let span = psi[n - 1] - psi[0];
        let inv_step = if n >= 2 && span > 0.0 { (n - 1) as f64 / span } else { 0.0 };
        let mut d = Vec::new();
        let mut start = Vec::with_capacity(automaton.n_trims());
        let mut out = [0.0; 3];
        for (trim, steps) in automaton.trims().iter().zip(taus) {
            start.push(d.len());
            for &h in &psi {
                for &tau in steps {
                    coast(Kinematics::HorizontalPlane, trim, &[0.0, 0.0, h], tau, &mut out);
                    d.push([out[0], out[1]]);
                }
            }
        }
        Some(Self { p0: psi[0], psi, inv_step, d, start })
    }

    /// The displacements of the coasting steps of `trim` (`steps` of them)
    /// from heading `h`, when `h` is exactly a breakpoint.
    #[inline]
    fn get(&self, trim: usize, steps: usize, h: f64) -> Option<&[[f64; 2]]> {
        let g = ((h - self.p0) * self.inv_step).round();
        if !(g >= 0.0 && g < self.psi.len() as f64) {
            return None;
        }
        let k = g as usize;
        let at = self.start[trim] + k * steps;
        (self.psi[k] == h).then(|| &self.d[at..at + steps])
    }
}

/// One maneuver as the hot loop of [`MaProblem::actions`] needs it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Edge {
    pub(crate) label: u32,
    pub(crate) cost: f64,
    pub(crate) duration: f64,
    pub(crate) to_mode: usize,
    /// Displacement (`[dx]`, `[dx, dz]` or `[forward, left]`).
    pub(crate) d: [f64; 2],
    pub(crate) heading_change_deg: f64,
}

impl Edge {
    /// An instantaneous trim switch (no duration, displacement or heading change).
    pub(crate) fn is_switch(&self) -> bool {
        self.duration == 0.0 && self.d == [0.0, 0.0] && self.heading_change_deg == 0.0
    }
}

impl<'a> MaProblem<'a> {
    /// Build the problem. In the DP the goal set is `goal.trims` with the
    /// position inside `dp_goal_tolerance` (0 means the grid node at the
    /// origin only, the exact terminal condition).
    pub fn new(automaton: &'a Automaton, grid: &'a Grid, goal: Goal, coast: CoastRule, dp_goal_tolerance: f64) -> Self {
        let dp_goal = Goal { position_tolerance: dp_goal_tolerance.max(1e-9), ..goal.clone() };
        let mut is_goal_trim = vec![false; automaton.n_trims()];
        for &g in &goal.trims {
            if let Some(v) = is_goal_trim.get_mut(g) {
                *v = true;
            }
        }
        let d = automaton.kinematics().state_dim().min(2);
        let mut edges = Vec::new();
        let mut edge_start = Vec::with_capacity(automaton.n_trims() + 1);
        for q in 0..automaton.n_trims() {
            edge_start.push(edges.len());
            for &mi in automaton.maneuvers_from(q) {
                let m = &automaton.maneuvers()[mi];
                let mut disp = [0.0; 2];
                disp[..d].copy_from_slice(&m.displacement[..d]);
                edges.push(Edge {
                    label: maneuver_label(mi),
                    cost: m.cost,
                    duration: m.duration_s,
                    to_mode: automaton.target_index(mi),
                    d: disp,
                    heading_change_deg: m.heading_change_deg,
                });
            }
        }
        edge_start.push(edges.len());
        let displaces = (0..automaton.n_trims())
            .map(|q| edges[edge_start[q]..edge_start[q + 1]].iter().any(|e| e.d != [0.0, 0.0]))
            .collect();
        let switch_list: Vec<Vec<Switch>> = (0..automaton.n_trims())
            .map(|q| {
                edges[edge_start[q]..edge_start[q + 1]]
                    .iter()
                    .filter(|e| e.is_switch())
                    .map(|e| Switch { label: e.label, cost: e.cost, to_mode: e.to_mode })
                    .collect()
            })
            .collect();
        let to_goal = switch_cost_to_goal(&is_goal_trim, &switch_list);
        let taus = coast_steps(automaton, coast);
        let heading_table = HeadingTable::new(automaton, grid, &taus);
        let body_steps = body_steps(automaton, &taus);
        let capture = (automaton.kinematics() == Kinematics::HorizontalPlane
            && dp_goal_tolerance > 0.0
            && goal.heading_tolerance_deg > 0.0)
            .then_some(GoalSet {
                // a hair inside, so that the captured pose is a goal state for `terminal` too
                radius_ft: dp_goal_tolerance * (1.0 - 1e-9),
                heading_deg: goal.heading_tolerance_deg * (1.0 - 1e-9),
            });
        Self {
            automaton,
            grid,
            goal,
            coast,
            dp_goal,
            is_goal_trim,
            edges,
            edge_start,
            switch_list,
            to_goal,
            displaces,
            taus,
            heading_table,
            body_steps,
            capture,
            reads: Reads::Blend,
            arrival: Arrival::Set,
            arrival_per_ft: 0.0,
            arrival_per_deg: 0.0,
        }
    }

    /// The automaton.
    pub fn automaton(&self) -> &'a Automaton {
        self.automaton
    }

    /// The goal.
    pub fn goal(&self) -> &Goal {
        &self.goal
    }

    /// The same problem with another rule for a move's total ([`Reads`]).
    pub fn with_reads(&self, reads: Reads) -> Self {
        Self { reads, ..self.clone() }
    }

    /// How a move's total is formed ([`Reads`]).
    pub fn reads(&self) -> Reads {
        self.reads
    }

    /// The same problem with another terminal cost ([`Arrival`]).
    pub fn with_arrival(&self, arrival: Arrival) -> Self {
        Self {
            arrival,
            arrival_per_ft: arrival.per_ft(self.automaton),
            arrival_per_deg: arrival.per_deg(self.automaton),
            ..self.clone()
        }
    }

    /// What entering the goal set costs ([`Arrival`]).
    pub fn arrival(&self) -> Arrival {
        self.arrival
    }

    /// The terminal cost of [`Arrival`] at a goal state `state`: its distance
    /// to the goal position times [`Arrival::per_ft`], and in the horizontal
    /// plane at least its heading error (`state[2]`, deg, against the goal
    /// heading 0) times [`Arrival::per_deg`] (0 for [`Arrival::Set`]). The
    /// value of a goal state, and what a flight that ends there adds to its
    /// accumulated cost to compare with the value.
    #[inline]
    pub fn arrival_cost(&self, state: &[f64]) -> f64 {
        if self.arrival == Arrival::Set {
            return 0.0;
        }
        self.pose_arrival_cost(state)
    }

    /// [`MaProblem::arrival_cost`] for [`Arrival::Pose`] (out of line: the
    /// decisions of the default rule only test the rule).
    #[inline(never)]
    fn pose_arrival_cost(&self, state: &[f64]) -> f64 {
        match self.automaton.kinematics() {
            Kinematics::Line => self.arrival_per_ft * state[0].abs(),
            Kinematics::VerticalPlane => self.arrival_per_ft * state[0].hypot(state[1]),
            Kinematics::HorizontalPlane => {
                let heading_err = crate::capture::heading_error_deg(state[2]);
                (self.arrival_per_ft * state[0].hypot(state[1])).max(self.arrival_per_deg * heading_err)
            }
        }
    }

    /// The same problem with another coasting rule.
    pub fn with_coast(&self, coast: CoastRule) -> Self {
        let taus = coast_steps(self.automaton, coast);
        let heading_table = HeadingTable::new(self.automaton, self.grid, &taus);
        let body_steps = body_steps(self.automaton, &taus);
        Self { coast, taus, heading_table, body_steps, ..self.clone() }
    }

    /// The same problem (grid, goal set, coasting rule, DP goal tolerance)
    /// for another automaton, such as a reconfigured one: its goal trims are
    /// the trims of `automaton` with the parameters of this problem's goal
    /// trims ([`Automaton::matching_trim`]); `None` when one has no match.
    pub fn for_automaton<'b>(&self, automaton: &'b Automaton) -> Option<MaProblem<'b>>
    where
        'a: 'b,
    {
        let trims = self
            .goal
            .trims
            .iter()
            .map(|&q| automaton.matching_trim(&self.automaton.trims()[q]))
            .collect::<Option<Vec<usize>>>()?;
        let goal = Goal { trims, ..self.goal.clone() };
        Some(
            MaProblem::new(automaton, self.grid, goal, self.coast, self.dp_goal.position_tolerance)
                .with_reads(self.reads)
                .with_arrival(self.arrival),
        )
    }

    /// The coasting rule.
    pub fn coast_rule(&self) -> CoastRule {
        self.coast
    }

    /// Least total cost of a chain of instantaneous switches from each trim
    /// into a goal trim (0 for a goal trim, `inf` where none leads there).
    pub(crate) fn switch_cost_to_goal(&self) -> &[f64] {
        &self.to_goal
    }

    /// The goal set of the DP (the goal with the DP's position tolerance).
    pub(crate) fn dp_goal(&self) -> &Goal {
        &self.dp_goal
    }

    /// The goal set coasting steps are cut at, if any.
    pub(crate) fn capture_set(&self) -> Option<GoalSet> {
        self.capture
    }

    /// The maneuvers out of trim `q`, in emission order.
    pub(crate) fn edges_from(&self, q: usize) -> &[Edge] {
        &self.edges[self.edge_start[q]..self.edge_start[q + 1]]
    }

    /// The coasting steps of trim `trim`, s (empty for [`CoastRule::ToNextNode`]).
    pub fn coast_steps(&self, trim: usize) -> &[f64] {
        &self.taus[trim]
    }

    /// The coasting step of [`CoastRule::ToNextNode`] on a line from `s`.
    fn next_node_time(&self, trim: &automaton::Trim, s: &[f64]) -> Option<f64> {
        match self.coast {
            CoastRule::Fixed(t) => Some(t),
            CoastRule::Geometric { min_s, .. } => Some(min_s),
            CoastRule::ToNextNode => {
                if self.automaton.kinematics() != Kinematics::Line {
                    return Some(0.1);
                }
                let v = trim.velocity;
                if v == 0.0 {
                    return None;
                }
                let axis = &self.grid.axes()[0];
                let (i, j, t) = axis.locate(s[0])?;
                let p = axis.points();
                let target = if v > 0.0 {
                    if t == 1.0 {
                        *p.get(j + 1)?
                    } else {
                        p[j]
                    }
                } else if t == 0.0 {
                    if i == 0 {
                        return None;
                    }
                    p[i - 1]
                } else {
                    p[i]
                };
                Some((target - s[0]) / v)
            }
        }
    }
}

impl MaProblem<'_> {
    /// Emit the coasting actions of `trim` from `state`: one per coasting
    /// step, except that in the horizontal plane a step that passes through
    /// the goal ends where it enters it (and longer steps are left out: they
    /// cost more and end nowhere better).
    #[inline]
    fn coasts<F: FnMut(Action<'_>)>(&self, mode: usize, trim: &automaton::Trim, state: &[f64], emit: &mut F) {
        let k = self.automaton.kinematics();
        let d = k.state_dim();
        let mut to = [0.0; 3];
        let steps: &[f64] = &self.taus[mode];
        if steps.is_empty() {
            // to the next breakpoint
            if let Some(tau) = self.next_node_time(trim, state).filter(|&t| t > 0.0) {
                coast(k, trim, state, tau, &mut to[..d]);
                let cost = trim.coast_cost_rate * tau;
                emit(Action { label: COAST, cost, duration: tau, to_mode: mode, to_state: &to[..d] });
            }
            return;
        }
        let longest = steps[steps.len() - 1];
        let table = self.heading_table.as_ref().and_then(|t| t.get(mode, steps.len(), state[2]));
        // one sin_cos of the heading for the capture test and the rotation of the body-frame steps
        let body_steps = self.body_steps.get(mode).filter(|b| table.is_none() && b.len() == steps.len());
        let sin_cos = (self.capture.is_some() || body_steps.is_some()).then(|| state[2].to_radians().sin_cos());
        // (an entry at 0 is a goal pose: a goal trim is terminal there, another trim switches)
        let entry = self
            .capture
            .zip(sin_cos)
            .and_then(|(g, sc)| first_entry_at(g, state, sc, trim.velocity, trim.turn_rate_deg_s, longest))
            .filter(|&t| t > CAPTURE_MIN_S);
        // the steps that end before the entry (ascending: a prefix)
        let steps = match entry {
            Some(t) => &steps[..steps.partition_point(|&tau| tau < t)],
            None => steps,
        };
        let (rate, w) = (trim.coast_cost_rate, trim.turn_rate_deg_s);
        // (one loop per way of moving, the choice made once and not per step)
        match (table, body_steps.zip(sin_cos)) {
            // horizontal plane from a heading breakpoint: `coast` with its trigonometry precomputed
            (Some(dxy), _) => {
                for (&tau, dxy) in steps.iter().zip(dxy) {
                    let to = [state[0] + dxy[0], state[1] + dxy[1], state[2] + w * tau];
                    emit(Action { label: COAST, cost: rate * tau, duration: tau, to_mode: mode, to_state: &to });
                }
            }
            // elsewhere in the plane: the body-frame steps rotated by the heading
            (None, Some((b, (sn, cs)))) => {
                for (&tau, &[f, l]) in steps.iter().zip(b) {
                    let to = [state[0] + f * cs - l * sn, state[1] + f * sn + l * cs, state[2] + w * tau];
                    emit(Action { label: COAST, cost: rate * tau, duration: tau, to_mode: mode, to_state: &to });
                }
            }
            (None, None) => {
                for &tau in steps {
                    coast(k, trim, state, tau, &mut to[..d]);
                    emit(Action { label: COAST, cost: rate * tau, duration: tau, to_mode: mode, to_state: &to[..d] });
                }
            }
        }
        if let Some(t) = entry {
            coast(k, trim, state, t, &mut to[..d]);
            let cost = trim.coast_cost_rate * t;
            emit(Action { label: COAST, cost, duration: t, to_mode: mode, to_state: &to[..d] });
        }
    }
}

/// Least total cost of a chain of switches from each trim into a goal trim
/// (0 for a goal trim, `inf` where none leads there): Bellman-Ford over the
/// few trims.
fn switch_cost_to_goal(is_goal_trim: &[bool], switches: &[Vec<Switch>]) -> Vec<f64> {
    let m = is_goal_trim.len();
    let mut to_goal: Vec<f64> = is_goal_trim.iter().map(|&g| if g { 0.0 } else { f64::INFINITY }).collect();
    for _ in 0..m {
        let mut changed = false;
        for q in 0..m {
            for w in &switches[q] {
                let c = w.cost + to_goal[w.to_mode];
                if c < to_goal[q] {
                    to_goal[q] = c;
                    changed = true;
                }
            }
        }
        if !changed {
            break;
        }
    }
    to_goal
}

/// Horizontal plane: the coasting steps of each trim as `[forward, left]`
/// displacements from heading 0 (empty otherwise).
fn body_steps(automaton: &Automaton, taus: &[Vec<f64>]) -> Vec<Vec<[f64; 2]>> {
    if automaton.kinematics() != Kinematics::HorizontalPlane {
        return Vec::new();
    }
    automaton
        .trims()
        .iter()
        .zip(taus)
        .map(|(trim, steps)| {
            steps
                .iter()
                .map(|&tau| {
                    let mut out = [0.0; 3];
                    coast(Kinematics::HorizontalPlane, trim, &[0.0, 0.0, 0.0], tau, &mut out);
                    [out[0], out[1]]
                })
                .collect()
        })
        .collect()
}

/// The coasting steps of every trim under `rule`.
fn coast_steps(automaton: &Automaton, rule: CoastRule) -> Vec<Vec<f64>> {
    let k = automaton.kinematics();
    automaton
        .trims()
        .iter()
        .map(|t| match (rule, k) {
            (CoastRule::ToNextNode, Kinematics::Line) => Vec::new(),
            (CoastRule::ToNextNode, _) => vec![0.1],
            _ => rule.durations(k, t.turn_rate_deg_s),
        })
        .collect()
}

impl HybridProblem for MaProblem<'_> {
    fn n_modes(&self) -> usize {
        self.automaton.n_trims()
    }

    fn grid(&self) -> &Grid {
        self.grid
    }

    #[inline]
    fn terminal(&self, mode: usize, state: &[f64]) -> Option<f64> {
        if !self.is_goal_trim[mode] || state[0].abs() > self.dp_goal.position_tolerance {
            return None;
        }
        self.dp_goal.contains(self.automaton.kinematics(), mode, state).then(|| self.arrival_cost(state))
    }

    #[inline]
    fn terminal_through_switches(&self, mode: usize, state: &[f64]) -> Option<f64> {
        // (most states are far from the goal: one comparison rejects them)
        if state[0].abs() > self.dp_goal.position_tolerance {
            return None;
        }
        let d = self.to_goal[mode];
        if !d.is_finite() {
            return None;
        }
        // the goal region is the same for every goal trim
        let g = *self.dp_goal.trims.first()?;
        self.dp_goal.contains(self.automaton.kinematics(), g, state).then(|| d + self.arrival_cost(state))
    }

    fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, state: &[f64], mut emit: F) {
        let k = self.automaton.kinematics();
        let trim = &self.automaton.trims()[mode];
        let moving = trim.velocity != 0.0 || trim.turn_rate_deg_s != 0.0;
        if moving {
            self.coasts(mode, trim, state, &mut emit);
        }
        let edges = &self.edges[self.edge_start[mode]..self.edge_start[mode + 1]];
        // the arithmetic of `apply_maneuver`, with the kinematics matched once
        match k {
            Kinematics::Line => {
                let x = state[0];
                for e in edges {
                    let to = [x + e.d[0]];
                    emit(Action {
                        label: e.label,
                        cost: e.cost,
                        duration: e.duration,
                        to_mode: e.to_mode,
                        to_state: &to,
                    });
                }
            }
            Kinematics::VerticalPlane => {
                for e in edges {
                    let to = [state[0] + e.d[0], state[1] + e.d[1]];
                    emit(Action {
                        label: e.label,
                        cost: e.cost,
                        duration: e.duration,
                        to_mode: e.to_mode,
                        to_state: &to,
                    });
                }
            }
            Kinematics::HorizontalPlane => {
                // no displacement (trim switches): the position is unchanged
                let (sn, cs) = if self.displaces[mode] { state[2].to_radians().sin_cos() } else { (0.0, 1.0) };
                for e in edges {
                    let (f, l) = (e.d[0], e.d[1]);
                    let to = [state[0] + f * cs - l * sn, state[1] + f * sn + l * cs, state[2] + e.heading_change_deg];
                    emit(Action {
                        label: e.label,
                        cost: e.cost,
                        duration: e.duration,
                        to_mode: e.to_mode,
                        to_state: &to,
                    });
                }
            }
        }
    }

    /// Line and vertical-plane kinematics are translation invariant: every
    /// maneuver is a shift by its displacement, and so is coasting for
    /// [`CoastRule::Fixed`] and, on a uniform axis, for
    /// [`CoastRule::ToNextNode`] (one cell in the direction of motion; a
    /// trim at rest has no coasting action). With a DP goal tolerance above
    /// 1e-9 the goal is a region, not a node: [`HybridProblem::terminal_box`]
    /// bounds it, and nodes with a successor there take the solver's generic
    /// path. `None` in the horizontal plane (maneuvers rotate with the
    /// heading).
    fn shifts(&self, mode: usize) -> Option<Vec<Shift>> {
        let k = self.automaton.kinematics();
        if k == Kinematics::HorizontalPlane {
            return None;
        }
        let trim = &self.automaton.trims()[mode];
        let d = k.state_dim();
        let mut out = Vec::with_capacity(self.edge_start[mode + 1] - self.edge_start[mode] + 1);
        let moving = trim.velocity != 0.0 || trim.turn_rate_deg_s != 0.0;
        // the coasting actions of `actions` from a grid node
        if let (CoastRule::ToNextNode, Kinematics::Line) = (self.coast, k) {
            let h = self.grid.axes()[0].uniform_step()?;
            let v = trim.velocity;
            if v != 0.0 {
                let mut delta = [0.0; MAX_DIMS];
                delta[0] = h.copysign(v);
                let tau = h / v.abs();
                out.push(Shift { label: COAST, cost: trim.coast_cost_rate * tau, duration: tau, to_mode: mode, delta });
            }
        } else if moving {
            for &tau in self.taus[mode].iter().filter(|&&t| t > 0.0) {
                let mut delta = [0.0; MAX_DIMS];
                coast(k, trim, &[0.0; 3][..d], tau, &mut delta[..d]);
                out.push(Shift { label: COAST, cost: trim.coast_cost_rate * tau, duration: tau, to_mode: mode, delta });
            }
        }
        for e in &self.edges[self.edge_start[mode]..self.edge_start[mode + 1]] {
            let mut delta = [0.0; MAX_DIMS];
            delta[..d].copy_from_slice(&e.d[..d]);
            out.push(Shift { label: e.label, cost: e.cost, duration: e.duration, to_mode: e.to_mode, delta });
        }
        Some(out)
    }

    /// The DP goal of a goal trim, a disc (or interval) of the goal
    /// tolerance around the origin, when it is more than a point.
    fn terminal_box(&self, mode: usize) -> Option<[(f64, f64); MAX_DIMS]> {
        let r = self.dp_goal.position_tolerance;
        if !self.is_goal_trim[mode] || r <= 1e-9 {
            return None;
        }
        let mut b = [(0.0, 0.0); MAX_DIMS];
        let d = match self.automaton.kinematics() {
            Kinematics::Line => 1,
            _ => 2,
        };
        for a in b.iter_mut().take(d) {
            *a = (-r, r);
        }
        // (a heading axis, if any, is not bounded)
        for a in b.iter_mut().skip(d) {
            *a = (f64::NEG_INFINITY, f64::INFINITY);
        }
        Some(b)
    }

    /// Instantaneous maneuvers (zero duration, displacement and heading
    /// change, e.g. [`automaton::ManeuverModel::Instantaneous`] trim
    /// switches) change the trim and nothing else: the solver applies them
    /// as a closure over the trims at each node instead of iterating them
    /// (a zero-cost cycle such as straight -> turn -> straight would
    /// otherwise cost one sweep per switch along every path). They are
    /// still emitted by [`MaProblem::actions`] for the guidance law.
    fn switches(&self, mode: usize) -> std::borrow::Cow<'_, [Switch]> {
        std::borrow::Cow::Borrowed(&self.switch_list[mode])
    }

    fn sweep_key(&self, mode: usize, state: &[f64]) -> Option<f64> {
        let trim = &self.automaton.trims()[mode];
        match self.automaton.kinematics() {
            Kinematics::Line => Some(state[0] * trim.velocity.signum()),
            Kinematics::VerticalPlane => {
                let g = trim.flight_path_deg.to_radians();
                Some(state[0] * g.cos() + state[1] * g.sin())
            }
            Kinematics::HorizontalPlane => None,
        }
    }
}

#[cfg(test)]
mod tests;
