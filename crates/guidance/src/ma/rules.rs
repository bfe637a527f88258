//! The rules of a horizontal-plane DP that a grid spec and a `.vf` name: how
//! a move's total is formed ([`Reads`]) and what entering the goal set costs
//! ([`Arrival`]).

use automaton::Automaton;

/// How a move's total (its cost plus the value it interpolates where it
/// lands) is formed in the DP of a horizontal-plane automaton.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reads {
    /// The cost plus the multilinear read (the thesis's scheme).
    #[default]
    Blend,
    /// Reads that do not blend across a jump of the value. Where the value
    /// jumps across a cell (at the edge of the states with a direct path to
    /// a small goal, the far side needing a loop), a blend of both sides
    /// reads a path that does not exist; the minimum over moves picks the
    /// most favourable blend and the next nodes read it, so the error is
    /// carried out along the paths and does not shrink with the cells.
    /// Two rules stop it at the cell of the jump:
    ///
    /// * a landing cell whose corners (of non-zero weight) are more than
    ///   [`Reads::JUMP_FACTOR`] times the least cost of crossing the cell
    ///   apart (its x and y widths at the automaton's least cost per ft, its
    ///   heading width at the least cost per degree) straddles a jump: the
    ///   move's total is its cost plus the blend of the *high side* alone
    ///   (the corners within that margin of the highest, their weights
    ///   renormalised);
    /// * any other total is the cost plus the blend, but never below the
    ///   largest value it reads (the corners of non-zero weight other than
    ///   the node itself): a node's value depends only on smaller values,
    ///   the causality of a fast-marching scheme.
    ///
    /// The first rule charges the move its cost where the second would let
    /// the largest corner stand for the total: a move whose blend takes a
    /// small weight of a value far below (a direct path's beside a loop's)
    /// would otherwise cost nothing, and chains of such moves along the
    /// jump read values seconds below the loop they fly (measured in
    /// docs/CASESTUDIES.md, coordination). The price of both: values up to
    /// a cell's worth too high beside the jump, on the low side (a thin set
    /// of direct paths the grid cannot resolve is read as needing the
    /// loop), and more of them on grids whose cells are coarse against the
    /// turn radius. `guidance::plane` only: other solvers refuse it.
    Causal,
}

impl Reads {
    /// Corners of a cell more than this many crossing costs apart straddle a
    /// jump of the value ([`Reads::Causal`]; the same margin as
    /// `coord::JumpTest::FACTOR`). Across a cell where the value is smooth
    /// its corners differ by about the least cost of crossing it.
    pub const JUMP_FACTOR: f64 = 2.0;

    /// The rule as a grid spec and a `.vf` record it: `blend` or `causal`.
    pub fn as_str(self) -> &'static str {
        match self {
            Reads::Blend => "blend",
            Reads::Causal => "causal",
        }
    }

    /// Parse [`Reads::as_str`]; `None` for anything else.
    pub fn parse(text: &str) -> Option<Reads> {
        match text {
            "blend" => Some(Reads::Blend),
            "causal" => Some(Reads::Causal),
            _ => None,
        }
    }
}

/// What entering the goal set costs: the terminal cost of the DP (thesis
/// Eq. 2.1) at a goal state.
///
/// A goal set of positive size is entered short of the goal position: a
/// 60 ft disc is entered 60 ft before the target on a straight approach, so
/// the cost of reaching the set is below the cost of reaching the goal
/// position by that leg (0.15 s at 393.7 ft/s). Where the value stands for
/// the cost of reaching the goal pose itself (a coordination function,
/// thesis 4.5, compared with a planner to the pose), [`Arrival::Pose`]
/// charges the leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Arrival {
    /// Entering the goal set costs nothing: the value is the cost of
    /// reaching the set (the thesis's formulation).
    #[default]
    Set,
    /// Entering the goal set costs the larger of two lower bounds on the
    /// flight on to the goal pose: the straight-line distance to the goal
    /// position at the automaton's least cost per foot, and, in the
    /// horizontal plane, the heading error at its least cost per degree of
    /// turn (`least_cost_rates`: its least cost rate over its greatest speed
    /// and turn rate, trims and timed maneuvers; with time costs, the
    /// distance at the greatest speed and the error at the fastest turn).
    /// Every flight covers both the distance and the heading change, at no
    /// less than these rates, so the terminal cost never exceeds the cost of
    /// any flight to the goal pose; on a straight approach at the goal
    /// heading at the greatest speed it is exactly the cost of the final leg. The value lies
    /// between the cost of reaching the set and (up to what the tolerances
    /// still save) that of reaching the goal pose.
    Pose,
}

impl Arrival {
    /// The rule as a grid spec and a `.vf` record it: `set` or `pose`.
    pub fn as_str(self) -> &'static str {
        match self {
            Arrival::Set => "set",
            Arrival::Pose => "pose",
        }
    }

    /// Parse [`Arrival::as_str`]; `None` for anything else.
    pub fn parse(text: &str) -> Option<Arrival> {
        match text {
            "set" => Some(Arrival::Set),
            "pose" => Some(Arrival::Pose),
            _ => None,
        }
    }

    /// The terminal cost per foot of distance to the goal position on
    /// `automaton`: 0 for [`Arrival::Set`]; for [`Arrival::Pose`] the least
    /// cost per foot of any flight (the least cost per second of its
    /// primitives over its fastest speed).
    pub fn per_ft(self, automaton: &Automaton) -> f64 {
        match self {
            Arrival::Set => 0.0,
            Arrival::Pose => least_cost_rates(automaton).0,
        }
    }

    /// The terminal cost per degree of heading error on `automaton`: 0 for
    /// [`Arrival::Set`]; for [`Arrival::Pose`] the least cost per degree of
    /// turn of any flight (the least cost per second of its primitives over
    /// its fastest turn rate). Read only in the horizontal plane.
    pub fn per_deg(self, automaton: &Automaton) -> f64 {
        match self {
            Arrival::Set => 0.0,
            Arrival::Pose => least_cost_rates(automaton).1,
        }
    }
}

/// The least cost of crossing a cell of widths `widths` (x ft, y ft, heading
/// deg) at `per_ft` and `per_deg` ([`least_cost_rates`]): the scale of a
/// smooth value's change across it, against which [`Reads::JUMP_FACTOR`]
/// judges a jump.
pub(crate) fn crossing_cost(per_ft: f64, per_deg: f64, widths: [f64; 3]) -> f64 {
    per_ft * (widths[0] + widths[1]) + per_deg * widths[2]
}

/// The least cost per foot moved and per degree turned of any flight of
/// `automaton`, from the automaton alone: the vehicle covers at most `v_max`
/// ft and turns at most `w_max` deg per second (over its trims and timed
/// maneuvers), and a second costs at least `rate` (its least coasting cost
/// rate, and cost per second of a timed maneuver), so a flight costs at least
/// `rate / v_max` per ft and `rate / w_max` per degree. A maneuver that moves
/// or turns in no time makes that rate 0; a negative cost makes both 0; so
/// does an automaton that does not move (or turn) at all.
pub(crate) fn least_cost_rates(automaton: &Automaton) -> (f64, f64) {
    let (mut v, mut w) = (0.0_f64, 0.0_f64);
    let mut rate = f64::INFINITY;
    for t in automaton.trims() {
        v = v.max(t.velocity.abs());
        w = w.max(t.turn_rate_deg_s.abs());
        rate = rate.min(t.coast_cost_rate);
    }
    for m in automaton.maneuvers() {
        let d = m.displacement.iter().map(|x| x * x).sum::<f64>().sqrt();
        if m.cost < 0.0 {
            rate = 0.0;
        }
        if m.duration_s > 0.0 {
            v = v.max(d / m.duration_s);
            w = w.max(m.heading_change_deg.abs() / m.duration_s);
            rate = rate.min(m.cost / m.duration_s);
        } else {
            // instantaneous: it may move or turn for nothing
            if d > 0.0 {
                v = f64::INFINITY;
            }
            if m.heading_change_deg != 0.0 {
                w = f64::INFINITY;
            }
        }
    }
    let rate = if rate.is_finite() && rate > 0.0 { rate } else { 0.0 };
    let per = |top: f64| if top > 0.0 && top.is_finite() { rate / top } else { 0.0 };
    (per(v), per(w))
}
