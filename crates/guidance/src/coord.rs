//! Coordination queries with sensor geometry (thesis 4.5.1-4.5.2).
//!
//! A task allocator asks each vehicle "how long to reach this target, approaching it within a
//! few degrees of one of its cardinal headings, at one of several sensor standoff distances?".
//! With a horizontal-plane value function `J(x, y, psi)` over the vehicle pose relative to a goal
//! pose (in the goal frame) the answer is a minimum of lookups, without planning a path
//! (thesis Advantage 2 of 4.5.2, Fig. 4-6): every candidate approach (heading `h`, standoff `d`)
//! is a goal pose, the point `d` ft short of the target along `h`, with heading `h`; the vehicle
//! pose is transformed into that goal's frame ([`relative`]) and the value read there.
//!
//! [`best_approach`] takes the cost as a closure of the relative pose, so the same sweep runs on
//! a value function (`|s| guidance::view::read(table, rule, mode, s)`), on a planner, or on an
//! exact reference. [`best_flown_approach`] sweeps the same candidates on *flown* costs
//! ([`flown_cost`]: the guidance law flown on the value function to the goal set), the time the
//! vehicle's own guidance takes, at tens of microseconds a candidate instead of one lookup.
//! [`best_hybrid_approach`] looks every candidate up and flies only those near a jump of the
//! value ([`JumpTest`], [`hybrid_cost`]), where a lookup reads a blend of the two sides of a
//! path discontinuity: lookup speed almost everywhere, a path's time where it matters.
//! Units: ft, deg (counter-clockwise from +x), and the cost's (s for minimum-time automata).

use std::fmt;

/// Pose of `vehicle` relative to `goal`, in the goal's frame: `[x ft, y ft, psi deg]` with `x`
/// along the goal heading, `y` to its left, `psi` in `[0, 360)`. This is the state of a
/// horizontal-plane value function (`MaProblem`: the goal is the origin heading 0).
pub fn relative(vehicle: [f64; 3], goal: [f64; 3]) -> [f64; 3] {
    let (s, c) = goal[2].to_radians().sin_cos();
    let (px, py) = (vehicle[0] - goal[0], vehicle[1] - goal[1]);
    [c * px + s * py, -s * px + c * py, (vehicle[2] - goal[2]).rem_euclid(360.0)]
}

/// The goal pose of approaching the point `target` (x, y ft) with heading `heading_deg` at
/// `standoff_ft`: the point `standoff_ft` short of the target along that heading, with that
/// heading (the vehicle is then pointed at the target, `standoff_ft` from it).
pub fn approach_pose(target: [f64; 2], heading_deg: f64, standoff_ft: f64) -> [f64; 3] {
    let (s, c) = heading_deg.to_radians().sin_cos();
    [target[0] - standoff_ft * c, target[1] - standoff_ft * s, heading_deg.rem_euclid(360.0)]
}

/// The sensor geometry of a task: approach headings in cones about `centres_deg` (relative to
/// the target's heading), `half_width_deg` either side, sampled at `headings_per_cone` evenly
/// spaced headings (both edges included; one sample is the centre alone), at each of
/// `standoffs_ft`.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachSet {
    /// Centre of each cone, deg, relative to the target's heading (classify: the four cardinal
    /// headings 0, 90, 180, 270).
    pub centres_deg: Vec<f64>,
    /// Half width of each cone, deg (thesis 4.5.1: 5 to 10 deg).
    pub half_width_deg: f64,
    /// Sampled headings per cone (>= 1).
    pub headings_per_cone: usize,
    /// Standoff distances, ft (>= 0).
    pub standoffs_ft: Vec<f64>,
}

/// Why an [`ApproachSet`] is not usable.
#[derive(Debug, Clone, PartialEq)]
pub struct ApproachError(pub String);

impl fmt::Display for ApproachError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ApproachError {}

impl ApproachSet {
    /// Cones about the four cardinal headings of the target (0, 90, 180, 270 deg): the classify
    /// task of thesis 4.5.1 (Fig. 4-5).
    pub fn cardinal(half_width_deg: f64, headings_per_cone: usize, standoffs_ft: Vec<f64>) -> Self {
        Self { centres_deg: vec![0.0, 90.0, 180.0, 270.0], half_width_deg, headings_per_cone, standoffs_ft }
    }

    /// Any heading: `n` headings every `360 / n` deg (a task that does not fix the approach,
    /// e.g. an attack or BDA), at each of `standoffs_ft`.
    pub fn any_heading(n: usize, standoffs_ft: Vec<f64>) -> Self {
        let step = 360.0 / n.max(1) as f64;
        Self {
            centres_deg: (0..n).map(|k| k as f64 * step).collect(),
            half_width_deg: 0.0,
            headings_per_cone: 1,
            standoffs_ft,
        }
    }

    /// One approach: heading `heading_deg` (relative to the target's heading) at `standoff_ft`.
    pub fn single(heading_deg: f64, standoff_ft: f64) -> Self {
        Self {
            centres_deg: vec![heading_deg],
            half_width_deg: 0.0,
            headings_per_cone: 1,
            standoffs_ft: vec![standoff_ft],
        }
    }

    /// Check the set: at least one cone, heading and standoff; finite values, a half width in
    /// `[0, 90]` deg and standoffs `>= 0` ft.
    ///
    /// # Errors
    /// An [`ApproachError`] naming the offending field.
    pub fn validate(&self) -> Result<(), ApproachError> {
        let err = |m: String| Err(ApproachError(m));
        if self.centres_deg.is_empty() {
            return err("no approach headings (centres_deg is empty)".into());
        }
        if let Some(c) = self.centres_deg.iter().find(|c| !c.is_finite()) {
            return err(format!("approach heading {c} deg is not a finite number"));
        }
        if !(self.half_width_deg.is_finite() && (0.0..=90.0).contains(&self.half_width_deg)) {
            return err(format!("cone half width {} deg must be in [0, 90]", self.half_width_deg));
        }
        if self.headings_per_cone == 0 {
            return err("headings_per_cone must be at least 1".into());
        }
        if self.standoffs_ft.is_empty() {
            return err("no standoff distances (standoffs_ft is empty)".into());
        }
        if let Some(d) = self.standoffs_ft.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
            return err(format!("standoff {d} ft must be a finite number >= 0"));
        }
        Ok(())
    }

    /// The sampled headings of one cone about `centre_deg` (relative to the target).
    fn cone(&self, centre_deg: f64) -> impl Iterator<Item = f64> + '_ {
        let n = self.headings_per_cone;
        let w = self.half_width_deg;
        (0..n).map(move |k| if n == 1 { centre_deg } else { centre_deg - w + 2.0 * w * k as f64 / (n - 1) as f64 })
    }

    /// Every candidate `(heading deg relative to the target, standoff ft)`, cone by cone, in
    /// the order [`best_approach`] tries them.
    pub fn candidates(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.centres_deg
            .iter()
            .flat_map(move |&c| self.cone(c))
            .flat_map(move |h| self.standoffs_ft.iter().map(move |&d| (h, d)))
    }

    /// Number of candidates (lookups per query).
    pub fn len(&self) -> usize {
        self.centres_deg.len() * self.headings_per_cone * self.standoffs_ft.len()
    }

    /// No candidates.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The best candidate approach of a query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Best {
    /// Least cost over the candidates (s for minimum-time automata).
    pub cost: f64,
    /// Its approach heading, deg in `[0, 360)`, in the world frame.
    pub heading_deg: f64,
    /// Its approach heading relative to the target's heading, deg (as sampled).
    pub relative_heading_deg: f64,
    /// Its standoff, ft.
    pub standoff_ft: f64,
    /// Its goal pose in the world frame, `[x ft, y ft, psi deg]` ([`approach_pose`]).
    pub goal: [f64; 3],
    /// The vehicle pose in that goal's frame, where the cost was read ([`relative`]).
    pub relative: [f64; 3],
    /// Candidates tried (lookups).
    pub lookups: usize,
    /// Candidates flown ([`best_flown_approach`], [`best_hybrid_approach`]; 0 for lookups alone).
    pub flights: usize,
}

impl Best {
    /// Candidate `(h_rel, d)` of a set of `n` for `vehicle` and `target`, its cost not yet known
    /// (`inf`).
    fn candidate(vehicle: [f64; 3], target: [f64; 3], (h_rel, d): (f64, f64), n: usize) -> Self {
        let goal = approach_pose([target[0], target[1]], target[2] + h_rel, d);
        Self {
            cost: f64::INFINITY,
            heading_deg: goal[2],
            relative_heading_deg: h_rel,
            standoff_ft: d,
            goal,
            relative: relative(vehicle, goal),
            lookups: n,
            flights: 0,
        }
    }
}

/// The least `cost(relative pose)` over the approaches of `set` to `target`
/// (`[x ft, y ft, psi deg]`: position and the heading the cones are relative to), for a vehicle
/// at `vehicle` (`[x ft, y ft, psi deg]`); `None` when no candidate has a finite cost (e.g. every
/// relative pose outside the value function's grid). On a tie the earlier candidate
/// ([`ApproachSet::candidates`]) wins. No path is planned: one `cost` call per candidate.
pub fn best_approach(
    mut cost: impl FnMut(&[f64; 3]) -> f64,
    vehicle: [f64; 3],
    target: [f64; 3],
    set: &ApproachSet,
) -> Option<Best> {
    let n = set.len();
    let mut best: Option<Best> = None;
    for c in set.candidates() {
        let cand = Best::candidate(vehicle, target, c, n);
        let c = cost(&cand.relative);
        if c.is_finite() && best.is_none_or(|b| c < b.cost) {
            best = Some(Best { cost: c, ..cand });
        }
    }
    best
}

/// Longest flight of [`flown_cost`], s of simulated time, and its decision budget: a run that
/// has not arrived by then answers `None` (the value of such a pose is not worth a flight).
pub const FLOWN_MAX_S: f64 = 600.0;
/// Decision budget of one [`flown_cost`] flight (switches take no time: this ends a run that
/// switches without moving).
pub const FLOWN_MAX_DECISIONS: usize = 100_000;

/// The cost of *flying* the guidance law (thesis Eq. 2.2 on `values`, with `problem`'s
/// coasting steps and goal capture) from `pose` (relative to the goal, in its frame) in trim
/// `mode` until it enters the goal set: the time the vehicle's own guidance takes, where
/// [`best_approach`] on a lookup answers the value function's estimate of it.
///
/// The two differ within about a cell of a jump of the value (the edge of the poses with a
/// direct path): a lookup there reads a blend of both sides, or (causal reads,
/// [`crate::Reads::Causal`]) the far side, while the law flies the path that exists and the
/// flight is exact (each step is integrated in closed form and the goal captured where it is
/// entered). A flown cost is never below the exact optimum to the goal set; it costs one decision
/// per step of the flight (tens of decisions: about 0.1 ms on the coordination study's LOCAAS
/// value function) instead of one lookup.
///
/// `ceiling`: the caller has no use for a cost at or above it (`inf`: any). The flight stops
/// early (`None`) once its cost so far plus a lower bound of the rest reaches the ceiling
/// ([`RestBound`]: the time to cover the distance to the goal disc at the automaton's greatest
/// speed, or to turn onto the goal heading at its greatest turn rate, whichever is longer, at
/// its least cost per second). `None` also when the law finds no finite option, cycles, or has
/// not arrived within [`FLOWN_MAX_S`].
pub fn flown_cost<V: crate::ValueSource + ?Sized>(
    problem: &crate::MaProblem<'_>,
    values: &V,
    mode: usize,
    pose: &[f64; 3],
    ceiling: f64,
) -> Option<f64> {
    flown_cost_by(problem, values, mode, pose, ceiling, Pilot::Law)
}

/// Who flies a coordination flight ([`flown_cost_by`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Pilot {
    /// The guidance law (thesis Eq. 2.2), one decision at a time: [`flown_cost`].
    #[default]
    Law,
    /// The look-ahead pilot (thesis 3.5, [`crate::lookahead::LookaheadPilot`]): a best-first
    /// search over the automaton's decisions, each plan scored by its cost plus the value, to
    /// the goal. Near a jump of the value the law compares successors one step ahead and can
    /// take the wrong side (found: a three-arc path 0.37 s longer than the optimum from Table
    /// 4.2's trial 18); the search plans past it. About 3 ms a flight on the LOCAAS study's
    /// value function, against about 0.1 ms for the law.
    LookAhead(crate::lookahead::LookaheadSettings),
}

/// [`flown_cost`] flown by `pilot`. The ceiling is checked before each decision (a look-ahead
/// plan, once computed, is not cut short).
pub fn flown_cost_by<V: crate::ValueSource + ?Sized>(
    problem: &crate::MaProblem<'_>,
    values: &V,
    mode: usize,
    pose: &[f64; 3],
    ceiling: f64,
    pilot: Pilot,
) -> Option<f64> {
    let goal = problem.goal();
    let kin = problem.automaton().kinematics();
    let rest = RestBound::of(problem);
    let settings = crate::SimSettings { max_time: FLOWN_MAX_S, max_decisions: FLOWN_MAX_DECISIONS, record_all: false };
    let mut cost = 0.0;
    let mut search = match pilot {
        Pilot::Law => None,
        Pilot::LookAhead(la) => Some(crate::lookahead::LookaheadPilot::new(problem, values, la)),
    };
    let run = crate::simulate(
        |m, s, t| {
            if ceiling.is_finite() && cost + rest.at(s) >= ceiling {
                return None;
            }
            let d = match search.as_mut() {
                None => crate::decide(problem, values, m, s)?,
                Some(p) => p.choose(m, s, t)?,
            };
            cost += d.cost;
            Some(d)
        },
        |m, s| goal.contains(kin, m, s),
        mode,
        pose,
        crate::COAST,
        &settings,
    );
    // (with the terminal cost where the flight enters the goal set, as the value counts it)
    run.reached().then(|| run.cost + run.arrival_cost(problem)).filter(|c| *c < ceiling)
}

/// A lower bound of the cost of the rest of any flight of a horizontal-plane problem to its goal
/// set, from the automaton alone: the distance to the goal disc and the turn onto the goal's
/// heading window at the automaton's least cost per ft and per degree (the larger of the two;
/// `ma::least_cost_rates`: the least cost rate over the greatest speed and turn rate of its
/// trims and timed maneuvers).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestBound {
    /// Cost per ft of distance to the goal disc.
    pub per_ft: f64,
    /// Cost per degree of heading to turn onto the goal's heading window.
    pub per_deg: f64,
    /// Goal position tolerance, ft.
    pub tol_ft: f64,
    /// Goal heading tolerance, deg.
    pub tol_deg: f64,
}

impl RestBound {
    /// The bound of `problem`'s automaton and goal.
    pub fn of(problem: &crate::MaProblem<'_>) -> Self {
        let (per_ft, per_deg) = crate::ma::least_cost_rates(problem.automaton());
        let goal = problem.goal();
        Self { per_ft, per_deg, tol_ft: goal.position_tolerance, tol_deg: goal.heading_tolerance_deg }
    }

    /// The bound at relative pose `s` (`[x ft, y ft, psi deg]`, the goal at the origin heading 0).
    pub fn at(&self, s: &[f64]) -> f64 {
        let dist = (s[0].hypot(s[1]) - self.tol_ft).max(0.0);
        let turn = crate::capture::heading_error_deg(s[2]);
        (self.per_ft * dist).max(self.per_deg * (turn - self.tol_deg).max(0.0))
    }
}

/// [`best_approach`] on flown costs ([`flown_cost`]): the least cost of flying the guidance law
/// to any candidate approach of `set`. The candidates are flown in the order of their lookups
/// (cheapest first), each with the best flown cost so far as its ceiling, so a flight that
/// cannot win stops once [`RestBound`] shows it (near ties, e.g. the candidates of one cone,
/// are flown most of the way); on a tie the candidate flown first wins. `lookups` of the result
/// counts the candidates (one lookup and at most one flight each).
pub fn best_flown_approach<V: crate::ValueSource + ?Sized>(
    problem: &crate::MaProblem<'_>,
    values: &V,
    mode: usize,
    vehicle: [f64; 3],
    target: [f64; 3],
    set: &ApproachSet,
) -> Option<Best> {
    let n = set.len();
    // (lookup, the candidate with its geometry)
    let mut cands: Vec<(f64, Best)> = set
        .candidates()
        .map(|c| {
            let b = Best::candidate(vehicle, target, c, n);
            (values.value(mode, &b.relative), b)
        })
        .collect();
    // cheapest lookup first (stable: equal lookups keep the candidate order); unreachable last
    fly_in_order(problem, values, mode, &mut cands, None, Pilot::Law)
}

/// Fly `cands` (each with its sort key) in the order of their keys (stable), each with the best
/// cost so far as its ceiling, starting from `best`; the result counts the flights.
fn fly_in_order<V: crate::ValueSource + ?Sized>(
    problem: &crate::MaProblem<'_>,
    values: &V,
    mode: usize,
    cands: &mut [(f64, Best)],
    mut best: Option<Best>,
    pilot: Pilot,
) -> Option<Best> {
    cands.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut flights = 0;
    for (_, c) in cands.iter() {
        let ceiling = best.map_or(f64::INFINITY, |b| b.cost);
        flights += 1;
        if let Some(cost) = flown_cost_by(problem, values, mode, &c.relative, ceiling, pilot) {
            best = Some(Best { cost, ..*c });
        }
    }
    best.map(|b| Best { flights, ..b })
}

/// The cell of a value table about a pose, as [`JumpTest`] sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellSpread {
    /// Lowest value over the corners that carry weight at the pose.
    pub lowest: f64,
    /// Highest value over those corners (`inf` if one is unreached).
    pub highest: f64,
    /// Least cost of crossing the cell: its x and y widths at [`RestBound::per_ft`] plus its
    /// heading width at [`RestBound::per_deg`].
    pub crossing: f64,
}

impl CellSpread {
    /// Whether the corners are more than `factor` crossing costs apart (or some unreached).
    pub fn straddles(&self, factor: f64) -> bool {
        self.highest - self.lowest > factor * self.crossing
    }
}

/// Where a lookup of a horizontal-plane value function is not trusted as a coordination cost:
/// near a *jump* of the value, which a multilinear read does not resolve.
///
/// A value function of a curvature-limited vehicle jumps at the edge of the poses with a direct
/// path (thesis 4.5: the largest coordination errors sit at such path discontinuities): on one
/// side the vehicle flies straight in, on the other it loops. Two symptoms, either of which
/// distrusts the lookup at pose `s`:
///
/// * the cell *straddles* the jump: its corners are more than `factor` times the least cost of
///   crossing the cell apart, or some are reached and some not (found: 7.11 s beside 28-32 s),
///   and any read there is a blend of both sides that is no path's time;
/// * the lookup disagrees with the value function's own Bellman equation at `s` by more than
///   `factor` crossing costs: `|J(s) - min_u g(s, u) + J(f(s, u))|` (Eq. 2.2's score, the
///   [`crate::decide`] of `s`). The DP makes the two equal at the nodes, and between them they
///   differ by the interpolation error, about a crossing cost where the value is smooth. A
///   band of direct paths narrower than a cell can lie between the nodes with every corner on
///   the loop side (found: 29.5 s read from corners of 28.9-31.4 s where the law flies in
///   7.0 s); the score of the moves out of it, which land in other cells, is then seconds away.
///
/// Across a cell where the value is smooth its corners differ by about the time to fly across
/// it, which the test allows with a margin: `factor` ([`JumpTest::FACTOR`] by default, measured
/// in docs/CASESTUDIES.md: a larger factor flies fewer queries and leaves more large errors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JumpTest {
    /// Least cost per ft and per degree of heading of the automaton ([`RestBound`]).
    pub rest: RestBound,
    /// Corners, or lookup and score, this many crossing costs apart are a jump.
    pub factor: f64,
    /// Who flies a distrusted candidate ([`hybrid_cost`], [`best_hybrid_approach`]).
    pub pilot: Pilot,
}

impl JumpTest {
    /// The default margin: twice the crossing cost (the margin at which causal reads take a
    /// cell to straddle a jump, [`crate::Reads::JUMP_FACTOR`]).
    pub const FACTOR: f64 = crate::Reads::JUMP_FACTOR;

    /// The test for `problem`'s automaton with the default factor.
    pub fn of(problem: &crate::MaProblem<'_>) -> Self {
        Self { rest: RestBound::of(problem), factor: Self::FACTOR, pilot: Pilot::Law }
    }

    /// The same test, its distrusted candidates flown by `pilot`.
    pub fn flown_by(self, pilot: Pilot) -> Self {
        Self { pilot, ..self }
    }

    /// The cell of `table` (mode `mode`) about pose `s` (`[x ft, y ft, psi deg]`, the table's
    /// axes); `None` outside the grid or where every corner is unreached.
    pub fn cell(&self, table: &grid::ValueTable, mode: usize, s: &[f64; 3]) -> Option<CellSpread> {
        let g = table.grid();
        let mut stencil = grid::Stencil::default();
        g.stencil(s, &mut stencil);
        let values = table.mode(mode);
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        for (&k, &w) in stencil.nodes().iter().zip(stencil.weights()) {
            if w > 0.0 {
                lowest = lowest.min(values[k]);
                highest = highest.max(values[k]);
            }
        }
        if !lowest.is_finite() {
            return None;
        }
        let mut widths = [0.0; 3];
        for (k, axis) in g.axes().iter().enumerate().take(3) {
            widths[k] = axis.cell_width(axis.locate(s[k])?.0);
        }
        let crossing = crate::ma::crossing_cost(self.rest.per_ft, self.rest.per_deg, widths);
        Some(CellSpread { lowest, highest, crossing })
    }

    /// Whether the cell of `s` straddles a jump (the first symptom of [`JumpTest`]); `false`
    /// outside the grid or where every corner is unreached (the lookup's `inf` stands).
    pub fn straddles(&self, table: &grid::ValueTable, mode: usize, s: &[f64; 3]) -> bool {
        self.cell(table, mode, s).is_some_and(|c| c.straddles(self.factor))
    }

    /// The lookup at `s` and whether it is distrusted (either symptom of [`JumpTest`]), with
    /// the lower of the cell's lowest corner and the Bellman score (the hybrid sweep's order).
    /// A pose outside the grid, or whose corners are all unreached, is trusted: its `inf`
    /// stands.
    pub fn judge(
        &self,
        problem: &crate::MaProblem<'_>,
        values: &crate::law::Reader<'_>,
        mode: usize,
        s: &[f64; 3],
    ) -> Judged {
        use crate::ValueSource;
        let lookup = values.value(mode, s);
        let Some(cell) = self.cell(values.table, mode, s) else {
            return Judged { lookup, distrusted: false, hint: lookup };
        };
        if cell.straddles(self.factor) {
            return Judged { lookup, distrusted: true, hint: cell.lowest };
        }
        let score = crate::decide(problem, values, mode, s).map_or(f64::INFINITY, |d| d.score);
        let residual = if lookup == score { 0.0 } else { (lookup - score).abs() };
        Judged { lookup, distrusted: residual > self.factor * cell.crossing, hint: cell.lowest.min(score) }
    }
}

/// A lookup as [`JumpTest::judge`] sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Judged {
    /// The value read at the pose.
    pub lookup: f64,
    /// Whether the pose is near a jump, where the lookup is not trusted.
    pub distrusted: bool,
    /// An estimate of the flight's cost, for the order of flights (not a bound).
    pub hint: f64,
}

/// The *hybrid* coordination cost at relative pose `pose`: the lookup (`values`, read by its
/// own infinity rule) where [`JumpTest`] trusts it, the flight of the guidance law
/// ([`flown_cost`]) near a jump of the value. Lookup speed almost everywhere (a lookup and one
/// decision), and near a path discontinuity, where a lookup reads a blend of both sides or
/// misses a band of direct paths between the nodes, the time of the path that exists. `None`
/// where the lookup is infinite or the flight does not arrive (or costs `ceiling` or more).
pub fn hybrid_cost(
    problem: &crate::MaProblem<'_>,
    values: &crate::law::Reader<'_>,
    test: &JumpTest,
    mode: usize,
    pose: &[f64; 3],
    ceiling: f64,
) -> Option<f64> {
    hybrid_cost_judged(problem, values, test, mode, pose, ceiling).0
}

/// [`hybrid_cost`] with the judgement it rests on ([`JumpTest::judge`]: whether the cost is a
/// flight).
pub fn hybrid_cost_judged(
    problem: &crate::MaProblem<'_>,
    values: &crate::law::Reader<'_>,
    test: &JumpTest,
    mode: usize,
    pose: &[f64; 3],
    ceiling: f64,
) -> (Option<f64>, Judged) {
    let j = test.judge(problem, values, mode, pose);
    let cost = if j.distrusted {
        flown_cost_by(problem, values, mode, pose, ceiling, test.pilot)
    } else {
        Some(j.lookup).filter(|v| v.is_finite() && *v < ceiling)
    };
    (cost, j)
}

/// [`best_approach`] on hybrid costs ([`hybrid_cost`]): every candidate is looked up and judged
/// ([`JumpTest::judge`]); the distrusted ones are flown instead, in the order of their
/// estimates, each with the best cost so far as its ceiling (a flight stops once [`RestBound`]
/// shows it cannot win). The result is the least hybrid cost over the candidates. On a tie the
/// candidate met first wins (the trusted ones in candidate order, then the flown ones).
pub fn best_hybrid_approach(
    problem: &crate::MaProblem<'_>,
    values: &crate::law::Reader<'_>,
    test: &JumpTest,
    mode: usize,
    vehicle: [f64; 3],
    target: [f64; 3],
    set: &ApproachSet,
) -> Option<Best> {
    let n = set.len();
    let mut best: Option<Best> = None;
    // (the estimate, the candidate) of the distrusted lookups
    let mut near_jumps: Vec<(f64, Best)> = Vec::new();
    for c in set.candidates() {
        let cand = Best::candidate(vehicle, target, c, n);
        let j = test.judge(problem, values, mode, &cand.relative);
        if j.distrusted {
            near_jumps.push((j.hint, cand));
        } else if j.lookup.is_finite() && best.is_none_or(|b| j.lookup < b.cost) {
            best = Some(Best { cost: j.lookup, ..cand });
        }
    }
    fly_in_order(problem, values, mode, &mut near_jumps, best, test.pilot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_pose_is_in_the_goal_frame() {
        // Goal at (100, 0) heading north: the vehicle at the origin heading east is 100 ft to
        // the goal's left (x = 0, y = 100) and heads -90 = 270 deg in the goal frame.
        let s = relative([0.0, 0.0, 0.0], [100.0, 0.0, 90.0]);
        assert!(s[0].abs() < 1e-12 && (s[1] - 100.0).abs() < 1e-12 && (s[2] - 270.0).abs() < 1e-12, "{s:?}");
        assert_eq!(relative([5.0, 6.0, 30.0], [5.0, 6.0, 30.0]), [0.0, 0.0, 0.0]);
    }

    #[test]
    fn approach_pose_is_short_of_the_target_along_the_heading() {
        let g = approach_pose([1000.0, 0.0], 90.0, 500.0);
        assert!((g[0] - 1000.0).abs() < 1e-9 && (g[1] + 500.0).abs() < 1e-9 && (g[2] - 90.0).abs() < 1e-12, "{g:?}");
        let g = approach_pose([0.0, 0.0], -180.0, 0.0);
        assert_eq!(g, [0.0, 0.0, 180.0]);
    }

    #[test]
    fn cones_are_sampled_edge_to_edge() {
        let set = ApproachSet::cardinal(10.0, 5, vec![0.0, 500.0]);
        assert!(set.validate().is_ok());
        let c: Vec<_> = set.candidates().collect();
        assert_eq!(c.len(), set.len());
        assert_eq!(c.len(), 4 * 5 * 2);
        assert_eq!(c[0], (-10.0, 0.0));
        assert_eq!(c[1], (-10.0, 500.0));
        assert_eq!(c[2], (-5.0, 0.0));
        assert_eq!(c[9], (10.0, 500.0));
        assert_eq!(c[10], (80.0, 0.0));
        let one = ApproachSet::single(45.0, 100.0);
        assert_eq!(one.candidates().collect::<Vec<_>>(), vec![(45.0, 100.0)]);
        let any = ApproachSet::any_heading(8, vec![0.0]);
        assert_eq!(
            any.candidates().map(|c| c.0).collect::<Vec<_>>(),
            vec![0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0]
        );
    }

    #[test]
    fn bad_sets_are_named() {
        let mut s = ApproachSet::cardinal(10.0, 5, vec![0.0]);
        s.half_width_deg = 120.0;
        assert!(s.validate().unwrap_err().0.contains("half width"));
        let s = ApproachSet::cardinal(10.0, 0, vec![0.0]);
        assert!(s.validate().unwrap_err().0.contains("headings_per_cone"));
        let s = ApproachSet::cardinal(10.0, 3, vec![-1.0]);
        assert!(s.validate().unwrap_err().0.contains("standoff"));
        let s = ApproachSet { centres_deg: vec![], ..ApproachSet::single(0.0, 0.0) };
        assert!(s.validate().is_err());
    }

    /// A cost with a known minimiser: the straight-line distance from the vehicle to the goal
    /// (the relative pose's x, y), plus a penalty on the relative heading.
    #[test]
    fn best_is_the_least_candidate_and_reports_its_geometry() {
        let set = ApproachSet::cardinal(10.0, 5, vec![0.0, 300.0, 600.0]);
        let vehicle = [-2000.0, 100.0, 0.0];
        let target = [0.0, 0.0, 0.0];
        let cost = |s: &[f64; 3]| s[0].hypot(s[1]);
        let b = best_approach(cost, vehicle, target, &set).unwrap();
        // brute force in the world frame
        let mut want = f64::INFINITY;
        for (h, d) in set.candidates() {
            let g = approach_pose([0.0, 0.0], h, d);
            want = want.min((vehicle[0] - g[0]).hypot(vehicle[1] - g[1]));
        }
        assert!((b.cost - want).abs() < 1e-9, "{b:?} vs {want}");
        // the nearest goal is 600 ft short of the target on the west side: heading ~0 (east)
        assert_eq!(b.standoff_ft, 600.0);
        assert!(b.relative_heading_deg.abs() <= 10.0, "{b:?}");
        assert_eq!(b.lookups, set.len());
        assert_eq!(b.relative, relative(vehicle, b.goal));
        // no finite candidate: none
        assert!(best_approach(|_| f64::INFINITY, vehicle, target, &set).is_none());
    }

    /// A cell straddles a jump when its weighted corners differ by more than `factor` crossing
    /// costs, or some are unreached; a ramp at the vehicle's own speed does not.
    #[test]
    fn jumps_are_corners_further_apart_than_the_crossing() {
        let g = grid::Grid::new(vec![
            grid::Axis::uniform(-100.0, 100.0, 21).unwrap(),
            grid::Axis::uniform(-100.0, 100.0, 21).unwrap(),
            grid::Axis::periodic(0.0, 360.0, 36).unwrap(),
        ])
        .unwrap();
        // 10 ft cells, 10 deg slices; 50 ft/s and 20 deg/s: crossing 0.2 + 0.2 + 0.5 = 0.9 s
        let rest = RestBound { per_ft: 1.0 / 50.0, per_deg: 1.0 / 20.0, tol_ft: 0.0, tol_deg: 0.0 };
        let test = JumpTest { rest, factor: JumpTest::FACTOR, pilot: Pilot::Law };
        let table = |f: &dyn Fn(f64, f64) -> f64| {
            let mut c = [0.0; 3];
            let v = (0..g.len())
                .map(|n| {
                    g.node_coords(n, &mut c);
                    f(c[0], c[1])
                })
                .collect();
            grid::ValueTable::new(g.clone(), 1, v).unwrap()
        };
        // a ramp of 1/50 s per ft along x and y: corners 0.4 s apart
        let ramp = table(&|x, y| 10.0 + (x + y) / 50.0);
        let cell = test.cell(&ramp, 0, &[3.0, 4.0, 15.0]).unwrap();
        assert!((cell.crossing - 0.9).abs() < 1e-12, "{cell:?}");
        assert!((cell.highest - cell.lowest - 0.4).abs() < 1e-12, "{cell:?}");
        assert!(!test.straddles(&ramp, 0, &[3.0, 4.0, 15.0]));
        // a jump of 20 s at x = 5 ft: the cells across it straddle, the others do not
        let step = table(&|x, _| if x < 5.0 { 7.0 } else { 27.0 });
        assert!(test.straddles(&step, 0, &[2.0, 4.0, 15.0]));
        assert!(!test.straddles(&step, 0, &[12.0, 4.0, 15.0]));
        assert!(!test.straddles(&step, 0, &[-12.0, 4.0, 15.0]));
        // on a breakpoint the corners of zero weight do not count
        assert!(!test.straddles(&step, 0, &[0.0, 4.0, 15.0]));
        // some corners unreached: a jump; none reached, or outside the grid: no cell
        let edge = table(&|x, _| if x < 5.0 { 7.0 } else { f64::INFINITY });
        assert!(test.straddles(&edge, 0, &[2.0, 4.0, 15.0]));
        assert_eq!(test.cell(&edge, 0, &[12.0, 4.0, 15.0]), None);
        assert_eq!(test.cell(&ramp, 0, &[120.0, 4.0, 15.0]), None);
    }

    #[test]
    fn cones_turn_with_the_target() {
        // the same query with the target rotated by 90 deg (and the vehicle about it) costs the same
        let set = ApproachSet::cardinal(7.5, 4, vec![0.0, 250.0]);
        let cost = |s: &[f64; 3]| s[0].abs() + 2.0 * s[1].abs() + s[2];
        let a = best_approach(cost, [-1500.0, 400.0, 20.0], [0.0, 0.0, 0.0], &set).unwrap();
        let b = best_approach(cost, [-400.0, -1500.0, 110.0], [0.0, 0.0, 90.0], &set).unwrap();
        assert!((a.cost - b.cost).abs() < 1e-6, "{a:?} {b:?}");
        assert_eq!(a.relative_heading_deg, b.relative_heading_deg);
        assert!(((b.heading_deg - a.heading_deg).rem_euclid(360.0) - 90.0).abs() < 1e-9);
    }
}
