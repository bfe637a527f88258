//! The mission demo (thesis 4.3, Fig. 4-3; issue 8 items 4-5): a nonlinear
//! point-mass aircraft (`models::pointmass`) flies a race-track loiter with a
//! climb and a descent, guided horizontally by the lateral automaton's value
//! function (thesis 3.4, Table A.11; goal = the next waypoint's pose, read
//! through `guidance::coord::relative`) and vertically by altitude feedback;
//! mid-mission it loses the right turn (Table A.12) and every reconfiguration
//! strategy is flown and compared.
//!
//! Guidance runs around the plant as thesis 4.4 suggests (`guidance::tracking`):
//! the plan of Eq. 2.2 from the measured pose is a reference of trim segments,
//! tracked by proportional feedback around the trim, and planned again every
//! [`REPLAN_CLOSED_S`] and when the vehicle is off it by [`REPLAN_ERROR`], but
//! not in the finishing region [`FINAL_REGION`] before a gate ([`CLOSED`]).
//! Open loop, feedback only and replanning only are flown on the nominal
//! mission for comparison (item 4). A waypoint is reached when the vehicle crosses its gate (the
//! line through it perpendicular to its heading, in that direction, within
//! [`GATE_HALF_WIDTH_FT`]); its position error is the distance from the
//! waypoint there. When the value function's time to go is too short for the
//! climb, the vehicle first spirals in the left turn (Fig. 4-3).
//!
//! The failure: at [`FAILURE_S`] the airframe can no longer turn right faster
//! than [`RESIDUAL_RIGHT_DEG_S`] (the -20 deg/s trim is gone; a little authority
//! is left for the feedback); from the failure the safe trim (straight) is
//! held until the health monitor identifies it [`IDENTIFY_S`] later (as
//! `guidance::health::fly_with_health`), then the strategy flies.

use std::path::Path;
use std::time::Instant;

use automaton::Automaton;
use dp::InfinityRule;
use guidance::law::{decide, simulate, Reader, Run, Sample, SimSettings, ValueSource};
use guidance::lookahead::{LookaheadPilot, LookaheadSettings};
use guidance::tracking::{
    altitude_command, fly_leg, orbits_for_climb, LegEnd, LegSettings, Plant, TrackPoint, TrackingGains, TrimCommand,
};
use guidance::{MaProblem, ModeMap, Outcome, ValueView, COAST};
use models::pointmass::{Airframe, Command, Disturbance, PointMass, State};
use plot::{Curve, LineDash, Rgb, Series, TrajectoryStyle};

use super::{load, solve_ma, InItem, Results, Row, StudyError};
use crate::project_root;

const STUDY: &str = "mission";
const TABLE: &str = "Fig. 4-3";
const FAILURE_CASE: &str = "race-track-right-turn-lost";

/// Trim ids of the lateral automata (Table A.11): left turn, straight.
const LEFT: u32 = 1;
const STRAIGHT: u32 = 2;

/// Waypoints: East ft, North ft, heading deg (counter-clockwise from East), altitude ft. A
/// race-track flown clockwise (right turns at both ends), 3000 ft legs 1200 ft apart, a climb of
/// 400 ft on the far turn and the descent back on the near one; the start is the first pose.
const START: [f64; 4] = [0.0, 0.0, 0.0, 1000.0];
const WAYPOINTS: [[f64; 4]; 5] = [
    [3000.0, 0.0, 0.0, 1000.0],
    [3000.0, -1200.0, 180.0, 1400.0],
    [0.0, -1200.0, 180.0, 1400.0],
    [0.0, 0.0, 0.0, 1000.0],
    [3000.0, 0.0, 0.0, 1000.0],
];
const SPEED_FT_S: f64 = 50.0;

/// The disturbances, as in the item-4 test (crates/models/tests/trim_feedback.rs): a 7.8 ft/s
/// wind from the North-West, 0.3 s of command delay, turn rates 10 % high and biased 0.5 deg/s left.
const DISTURBANCE: Disturbance =
    Disturbance { wind_ft_s: (5.0, -6.0), command_delay_s: 0.3, turn_rate_scale_error: 0.1, turn_rate_bias_deg_s: 0.5 };

/// Replanning period without feedback, s (thesis 4.3's remedy).
const REPLAN_S: f64 = 2.0;
/// Replanning period with feedback, s (outside the finishing region).
const REPLAN_CLOSED_S: f64 = 5.0;
/// Replanning threshold with feedback: position ft, heading deg (thesis 4.4).
const REPLAN_ERROR: (f64, f64) = (50.0, 45.0);
/// The finishing region (thesis 4.4) before every gate with feedback: depth ft, half width ft,
/// heading deg. Inside it guidance stops planning and the feedback flies the waypoint's axis,
/// so that a few feet off the axis do not make a one-sided automaton plan a loop.
const FINAL_REGION: (f64, f64, f64) = (400.0, 40.0, 20.0);
/// Integration and command step, s.
const DT_S: f64 = 0.05;
/// Gate half width, ft, and heading tolerance, deg.
const GATE_HALF_WIDTH_FT: f64 = 100.0;
const GATE_HEADING_DEG: f64 = 30.0;
/// Longest leg, s: a leg not done by then ends the mission.
const LEG_BUDGET_S: f64 = 240.0;
/// Altitude feedback, deg of flight-path angle per ft of altitude error.
const ALTITUDE_GAIN: f64 = 0.1;
/// Climb rate the spiral is planned with: 80 % of the steepest (10 deg at 50 ft/s), ft/s.
const PLANNED_CLIMB_FT_S: f64 = 0.8 * 8.682;
/// One full turn of the 20 deg/s trim, s.
const TURN_S: f64 = 18.0;

/// The failure: time, s; residual right-turn authority, deg/s; identification delay, s.
const FAILURE_S: f64 = 140.0;
const RESIDUAL_RIGHT_DEG_S: f64 = 2.0;
const IDENTIFY_S: f64 = 2.0;
/// Background recalculation: the recalculated value function replaces the look-ahead this long
/// after identification, s. A stated latency, not the measured solve time, so that the row is
/// deterministic; the mission-grid solve takes 1-2 s on this 2-core machine (in the report), so
/// 10 s is a flight computer about five times slower.
const RECALC_LATENCY_S: f64 = 10.0;

/// Bounds checked by `--check`: position error at every waypoint of the nominal mission with
/// feedback and replanning, ft (three times the value function's 10 ft goal; the strategies
/// flown after the failure are checked for reaching every waypoint, i.e. within the gate), and
/// altitude error at every waypoint of every mission that arrives, ft.
const POSITION_BOUND_FT: f64 = 30.0;
const ALTITUDE_BOUND_FT: f64 = 50.0;
/// Regression tolerance of the mission times, s.
const TOL_S: f64 = 2.0;
/// Track recording period, s.
const RECORD_S: f64 = 0.5;

/// The guidance a phase flies.
#[derive(Clone, Copy)]
enum Law {
    /// Eq. 2.2.
    Greedy,
    /// The look-ahead pilot (`guidance::lookahead`).
    Lookahead,
    /// The safe trim (straight), between failure and identification.
    Hold,
}

#[derive(Clone, Copy)]
struct Phase<'a> {
    problem: &'a MaProblem<'a>,
    values: &'a dyn ValueSource,
    law: Law,
}

/// How guidance is set up around the plant.
#[derive(Clone, Copy)]
struct Loop {
    /// Feedback around the trim trajectory.
    feedback: bool,
    /// Plan again every [`REPLAN_S`].
    periodic: bool,
    /// Plan again when off the reference by [`REPLAN_ERROR`].
    on_error: bool,
    /// Track the waypoint's axis in the finishing region [`FINAL_REGION`] (with `feedback` and
    /// `on_error`).
    finishing: bool,
}

/// Feedback around the trims, plans again only when the vehicle is off the reference by more
/// than [`REPLAN_ERROR`] (or the plan has ended), and tracks the waypoint's axis in its
/// finishing region [`FINAL_REGION`] (thesis 4.4). Periodic replanning is not used with the
/// feedback: a few feet to the right of the axis, every new plan of the left-only automaton
/// is a loop.
const CLOSED: Loop = Loop { feedback: true, periodic: false, on_error: true, finishing: true };

struct Strategy<'a> {
    name: &'static str,
    case: &'static str,
    /// Phases by start time, the first at 0.
    phases: Vec<(f64, Phase<'a>)>,
    fails: bool,
    setup: Loop,
    /// Expected to fly the whole mission (checked).
    should_arrive: bool,
    /// The position error bound checked at every waypoint of a nominal run with feedback and
    /// replanning, ft: [`POSITION_BOUND_FT`] for the mission grid's 10 ft goal; the finishing
    /// region's half width for the final-region grid, whose goal is that wide.
    position_bound_ft: f64,
}

/// One waypoint reached.
#[derive(Debug, Clone, Copy)]
struct Pass {
    t_s: f64,
    error_ft: f64,
    altitude_error_ft: f64,
}

struct Mission {
    passes: Vec<Pass>,
    track: Vec<TrackPoint>,
    end_t: f64,
    plans: usize,
    wall_s: f64,
}

impl Mission {
    fn complete(&self) -> bool {
        self.passes.len() == WAYPOINTS.len()
    }
    fn time(&self) -> Option<f64> {
        self.complete().then(|| self.passes.last().map_or(0.0, |p| p.t_s))
    }
    fn worst_error(&self) -> f64 {
        self.passes.iter().map(|p| p.error_ft).fold(0.0, f64::max)
    }
    fn worst_altitude(&self) -> f64 {
        self.passes.iter().map(|p| p.altitude_error_ft.abs()).fold(0.0, f64::max)
    }
    fn summary(&self) -> String {
        format!(
            "{}/{} waypoints (at {}), worst position error {:.1} ft, worst altitude error {:.1} ft, {} plans{}",
            self.passes.len(),
            WAYPOINTS.len(),
            self.passes.iter().map(|p| format!("{:.1}", p.t_s)).collect::<Vec<_>>().join(", "),
            self.worst_error(),
            self.worst_altitude(),
            self.plans,
            if self.complete() { String::new() } else { format!(", stopped at {:.1} s", self.end_t) }
        )
    }
}

/// The point mass as guidance flies it: trim commands in, ground pose out; the flight-path
/// angle from the altitude feedback towards `target_h_ft`.
struct Uav {
    pm: PointMass,
    target_h_ft: f64,
}

impl Plant for Uav {
    fn pose(&self) -> [f64; 3] {
        self.pm.ground_pose()
    }
    fn apply(&mut self, c: &TrimCommand, dt: f64) {
        let s = self.pm.state();
        let gamma = altitude_command(s.h_ft, self.target_h_ft, ALTITUDE_GAIN, self.pm.airframe().gamma_max_deg);
        self.pm.command(Command { speed_ft_s: c.speed_ft_s, turn_rate_deg_s: c.turn_rate_deg_s, gamma_deg: gamma });
        self.pm.step(dt);
    }
}

/// A run of one coasting step in `mode` from `s` for `tau` s (the spiral, the safe trim).
fn coast_run(a: &Automaton, mode: usize, s: &[f64; 3], tau: f64) -> Run {
    let mut end = [0.0; 3];
    guidance::ma::coast(a.kinematics(), &a.trims()[mode], s, tau, &mut end);
    Run {
        outcome: Outcome::Reached,
        time: tau,
        cost: tau,
        decisions: 1,
        samples: vec![
            Sample { t: 0.0, mode, state: s.to_vec(), label: COAST },
            Sample { t: tau, mode, state: end.to_vec(), label: dp::NO_ACTION },
        ],
    }
}

/// The plan of `phase` from `(mode, s)`: the law's run over the automaton to the goal.
fn plan(phase: &Phase<'_>, mode: usize, s: &[f64; 3]) -> Run {
    let p = phase.problem;
    let (goal, kin) = (p.goal().clone(), p.automaton().kinematics());
    let sim = SimSettings { max_time: 300.0, max_decisions: 20_000, record_all: true };
    let at_goal = |m: usize, s: &[f64]| goal.contains(kin, m, s);
    match phase.law {
        Law::Greedy => simulate(|m, s, _| decide(p, phase.values, m, s), at_goal, mode, s, COAST, &sim),
        Law::Lookahead => {
            let mut pilot = LookaheadPilot::new(p, phase.values, LookaheadSettings::DEFAULT);
            simulate(|m, s, t| pilot.choose(m, s, t), at_goal, mode, s, COAST, &sim)
        }
        Law::Hold => {
            let q = p.automaton().trim_index(STRAIGHT).expect("every lateral automaton has the straight trim");
            coast_run(p.automaton(), q, s, 300.0)
        }
    }
}

fn pose3(w: &[f64; 4]) -> [f64; 3] {
    [w[0], w[1], w[2]]
}

/// Fly the mission with `st`.
fn fly(st: &Strategy<'_>) -> Result<Mission, StudyError> {
    let t0 = Instant::now();
    let (start, setup) = (START, st.setup);
    let pm = PointMass::new(
        Airframe::SMALL_UAV,
        DISTURBANCE,
        State::level(start[0], start[1], start[3], start[2], SPEED_FT_S),
    );
    let mut uav = Uav { pm, target_h_ft: start[3] };
    let settings = LegSettings {
        dt_s: DT_S,
        replan_s: if setup.periodic {
            Some(REPLAN_S)
        } else if setup.on_error {
            Some(REPLAN_CLOSED_S)
        } else {
            None
        },
        replan_error: setup.on_error.then_some(REPLAN_ERROR),
        final_region: (setup.feedback && setup.on_error && setup.finishing).then_some(FINAL_REGION),
        replan_at_end: true,
        gains: setup.feedback.then_some(TrackingGains::LATERAL_50FT_S),
        gate_half_width_ft: GATE_HALF_WIDTH_FT,
        gate_heading_deg: GATE_HEADING_DEG,
    };
    let mut events: Vec<f64> = st.phases.iter().map(|p| p.0).filter(|&t| t > 0.0).collect();
    if st.fails {
        events.push(FAILURE_S);
    }
    events.sort_by(f64::total_cmp);
    let phase_at = |t: f64| st.phases.iter().rev().find(|p| p.0 <= t + 1e-9).map(|p| p.1).expect("a phase at 0");
    let mut failed = false;
    let mut t = 0.0;
    let mut automaton = phase_at(0.0).problem.automaton();
    let mut mode =
        automaton.trim_index(STRAIGHT).ok_or_else(|| StudyError::item(STUDY, st.name, "no straight trim"))?;
    let (mut passes, mut track, mut plans) = (Vec::new(), Vec::new(), 0);
    'legs: for wp in &WAYPOINTS {
        let goal = pose3(wp);
        uav.target_h_ft = wp[3];
        let deadline = t + LEG_BUDGET_S;
        // the spiral: full left turns first when the time to go is too short for the climb
        let rel0 = guidance::coord::relative(uav.pose(), goal);
        let ph = phase_at(t);
        let j = ph.values.value(mode, &rel0);
        let orbits = orbits_for_climb(wp[3] - uav.pm.state().h_ft, PLANNED_CLIMB_FT_S, j, TURN_S);
        let orbit = (t, t + orbits as f64 * TURN_S);
        loop {
            if st.fails && !failed && t >= FAILURE_S - 1e-9 {
                uav.pm.airframe_mut().turn_rate_range_deg_s = (-RESIDUAL_RIGHT_DEG_S, f64::INFINITY);
                failed = true;
            }
            let phase = phase_at(t);
            let a = phase.problem.automaton();
            if !std::ptr::eq(a, automaton) {
                let straight =
                    a.trim_index(STRAIGHT).ok_or_else(|| StudyError::item(STUDY, st.name, "no straight trim"))?;
                mode = a.matching_trim(&automaton.trims()[mode]).unwrap_or(straight);
                automaton = a;
            }
            let until = events.iter().copied().find(|&e| e > t + 1e-9).unwrap_or(f64::INFINITY).min(deadline);
            let planner = |m: usize, s: &[f64; 3], now: f64| {
                if now < orbit.1 - 1e-9 {
                    // the rest of the spiral, from where the vehicle is
                    let q = a.trim_index(LEFT).expect("every lateral automaton keeps the left turn");
                    return coast_run(a, q, s, orbit.1 - now);
                }
                plan(&phase, m, s)
            };
            let leg =
                fly_leg(a, &goal, &mut uav, mode, planner, &settings, (t, until), RECORD_S).in_item(STUDY, st.name)?;
            plans += leg.plans;
            track.extend_from_slice(&leg.track);
            t = leg.t_end;
            mode = leg.final_mode;
            match leg.end {
                LegEnd::Passed { t_s, error_ft, .. } => {
                    passes.push(Pass { t_s, error_ft, altitude_error_ft: uav.pm.state().h_ft - wp[3] });
                    continue 'legs;
                }
                LegEnd::TimeLimit if t >= deadline - 1e-9 => break 'legs,
                LegEnd::TimeLimit => {}
            }
        }
    }
    Ok(Mission { passes, track, end_t: t, plans, wall_s: t0.elapsed().as_secs_f64() })
}

pub fn run(res: &mut Results, with_figures: bool, fig_dir: &Path) -> Result<(), StudyError> {
    let path = project_root().join("examples").join("lateral-mission-grid.toml");
    let g = vfguide_cli::files::load_grid(&path).map_err(|e| StudyError::file("read", &path, e))?;
    let nominal = load("lateral-nominal.toml")?;
    let rcfg = load("lateral-test1.toml")?;
    let coast = g.spec.coast_rule(&nominal).ok_or_else(|| StudyError::file("read", &path, "no coasting rule"))?;
    let tol = g.spec.tolerance_s.ok_or_else(|| StudyError::file("read", &path, "no tolerance_s"))?;
    let (tol_ft, tol_deg) = (g.spec.goal.position_tolerance_ft, g.spec.goal.heading_tolerance_deg);
    let grid = &g.grid;
    let pn = super::lateral::problem(&nominal, grid, coast, (tol_ft, tol_deg))?;
    let pr = super::lateral::problem(&rcfg, grid, coast, (tol_ft, tol_deg))?;
    let rule = InfinityRule::Strict;
    // one thread: the same values on every run (the flights are a closed loop around them)
    let sol_n = solve_ma(res, STUDY, "lateral-nominal (mission grid)", &pn, false, tol, rule)?;
    let sol_r = solve_ma(res, STUDY, "lateral-test1 (mission grid)", &pr, false, tol, rule)?;
    let recalc_wall = sol_r.wall.as_secs_f64();
    // the coarser grid near the goal that the finishing region allows (thesis 4.4)
    let fr_path = project_root().join("examples").join("lateral-final-region-grid.toml");
    let gf = vfguide_cli::files::load_grid(&fr_path).map_err(|e| StudyError::file("read", &fr_path, e))?;
    let coast_f = gf.spec.coast_rule(&nominal).ok_or_else(|| StudyError::file("read", &fr_path, "no coasting rule"))?;
    let tol_f = gf.spec.tolerance_s.ok_or_else(|| StudyError::file("read", &fr_path, "no tolerance_s"))?;
    let goal_f = (gf.spec.goal.position_tolerance_ft, gf.spec.goal.heading_tolerance_deg);
    if goal_f.0 > FINAL_REGION.1 || goal_f.1 > FINAL_REGION.2 {
        return Err(StudyError::file("read", &fr_path, format!("goal {goal_f:?} wider than the finishing region")));
    }
    let pf = super::lateral::problem(&nominal, &gf.grid, coast_f, goal_f)?;
    let sol_f = solve_ma(res, STUDY, "lateral-nominal (final-region grid)", &pf, false, tol_f, InfinityRule::Strict)?;
    let coarse = Coarse {
        points: gf.grid.len(),
        mission_points: grid.len(),
        wall_s: sol_f.wall.as_secs_f64(),
        mission_wall_s: sol_n.wall.as_secs_f64(),
    };
    let fv = Reader { table: &sol_f.values, rule: InfinityRule::Strict };
    let nv = Reader { table: &sol_n.values, rule };
    let rv = Reader { table: &sol_r.values, rule };
    let map = ModeMap::between(&nominal, &rcfg);
    let view = ValueView::new(&sol_n.values, &map).with_rule(rule);
    let nom = Phase { problem: &pn, values: &nv, law: Law::Greedy };
    let hold = Phase { problem: &pr, values: &view, law: Law::Hold };
    let greedy = Phase { problem: &pr, values: &view, law: Law::Greedy };
    let look = Phase { problem: &pr, values: &view, law: Law::Lookahead };
    let recalc = Phase { problem: &pr, values: &rv, law: Law::Greedy };
    let t_id = FAILURE_S + IDENTIFY_S;
    let nominal_case = "race-track-nominal";
    let plain = |name, setup, should_arrive| Strategy {
        name,
        case: nominal_case,
        phases: vec![(0.0, nom)],
        fails: false,
        setup,
        should_arrive,
        position_bound_ft: POSITION_BOUND_FT,
    };
    let failing = |name, phases, should_arrive| failing(name, [nom, hold], phases, should_arrive);
    let strategies = vec![
        plain("nominal", CLOSED, true),
        Strategy {
            name: "nominal-final-region-grid",
            case: nominal_case,
            phases: vec![(0.0, Phase { problem: &pf, values: &fv, law: Law::Greedy })],
            fails: false,
            setup: CLOSED,
            should_arrive: true,
            position_bound_ft: FINAL_REGION.1,
        },
        Strategy {
            name: "nominal-final-region-grid-without-finishing",
            case: nominal_case,
            phases: vec![(0.0, Phase { problem: &pf, values: &fv, law: Law::Greedy })],
            fails: false,
            setup: Loop { finishing: false, ..CLOSED },
            should_arrive: true,
            position_bound_ft: FINAL_REGION.1,
        },
        plain("nominal-open-loop", Loop { feedback: false, periodic: false, on_error: false, finishing: false }, false),
        plain(
            "nominal-feedback-only",
            Loop { feedback: true, periodic: false, on_error: false, finishing: false },
            true,
        ),
        plain(
            "nominal-replanning-only",
            Loop { feedback: false, periodic: true, on_error: false, finishing: false },
            true,
        ),
        failing("no-reconfiguration", vec![], false),
        failing("reconfigured", vec![(t_id, greedy)], false),
        // does not arrive: loops at the third waypoint (docs/CASESTUDIES.md)
        failing("reconfigured-lookahead", vec![(t_id, look)], false),
        failing("recalculated", vec![(t_id, recalc)], true),
        failing("background-recalculation", vec![(t_id, look), (t_id + RECALC_LATENCY_S, recalc)], true),
    ];
    let mut flown = Vec::new();
    for st in &strategies {
        let m = fly(st)?;
        eprintln!("[casestudy]   mission {} {}: {} ({:.1} s wall)", st.case, st.name, m.summary(), m.wall_s);
        res.rows.push(Row {
            study: STUDY.into(),
            table: TABLE.into(),
            case: st.case.into(),
            strategy: st.name.into(),
            time_s: m.time(),
            reached_goal: m.complete(),
            thesis_time_s: None,
            exact_time_s: None,
            outcome: m.summary(),
            tolerance_s: TOL_S,
        });
        flown.push(m);
    }
    checks(res, &strategies, &flown);
    if with_figures {
        figures(fig_dir, &strategies, &flown)?;
    }
    let text = report_text(&strategies, &flown, recalc_wall, &path, &coarse);
    res.report.push((STUDY.into(), text));
    Ok(())
}

/// A strategy flown through the failure: nominal until the failure, the safe trim until
/// identification (when `phases` is not empty: a health monitor is there), then `phases`.
fn failing<'a>(
    name: &'static str,
    [nom, hold]: [Phase<'a>; 2],
    phases: Vec<(f64, Phase<'a>)>,
    should_arrive: bool,
) -> Strategy<'a> {
    let mut all = vec![(0.0, nom)];
    if !phases.is_empty() {
        all.push((FAILURE_S, hold));
    }
    all.extend(phases);
    Strategy {
        name,
        case: FAILURE_CASE,
        phases: all,
        fails: true,
        setup: CLOSED,
        should_arrive,
        position_bound_ft: POSITION_BOUND_FT,
    }
}

fn checks(res: &mut Results, strategies: &[Strategy<'_>], flown: &[Mission]) {
    for (st, m) in strategies.iter().zip(flown) {
        if st.should_arrive {
            res.assert(STUDY, &format!("{} / {}: every waypoint reached", st.case, st.name), m.complete(), m.summary());
            if st.setup.feedback && st.setup.on_error && !st.fails {
                res.assert(
                    STUDY,
                    &format!(
                        "{} / {}: position error at every waypoint under {} ft",
                        st.case, st.name, st.position_bound_ft
                    ),
                    m.complete() && m.worst_error() < st.position_bound_ft,
                    m.summary(),
                );
            }
            if st.setup.feedback {
                res.assert(
                    STUDY,
                    &format!(
                        "{} / {}: altitude error at every waypoint under {ALTITUDE_BOUND_FT} ft",
                        st.case, st.name
                    ),
                    m.complete() && m.worst_altitude() < ALTITUDE_BOUND_FT,
                    m.summary(),
                );
            }
        }
    }
    let by = |name: &str| strategies.iter().position(|s| s.name == name).map(|k| &flown[k]);
    if let Some(open) = by("nominal-open-loop") {
        res.assert(
            STUDY,
            &format!("open-loop execution exceeds the {POSITION_BOUND_FT} ft bound or misses a waypoint (item 4)"),
            !open.complete() || open.worst_error() > POSITION_BOUND_FT,
            open.summary(),
        );
    }
    if let (Some(n), Some(r)) = (by("nominal"), by("recalculated")) {
        let ok = match (n.time(), r.time()) {
            (Some(a), Some(b)) => b > a,
            _ => false,
        };
        res.assert(
            STUDY,
            "without the right turn the mission takes longer than the nominal one",
            ok,
            format!("nominal {:?} s, recalculated {:?} s", n.time(), r.time()),
        );
    }
    if let Some(n) = by("nominal") {
        let leg = n.passes.iter().position(|p| p.t_s > FAILURE_S);
        res.assert(
            STUDY,
            "the failure happens before the right turns of the second half (nominal waypoint 2 passed, 4 not)",
            leg.is_some_and(|k| (2..=3).contains(&k)),
            format!("first waypoint after {FAILURE_S} s in the nominal run: {leg:?} (0-based)"),
        );
    }
}

fn fmt_opt(t: Option<f64>) -> String {
    t.map_or("-".into(), |t| format!("{t:.1}"))
}

/// The final-region grid against the mission grid: points per trim and nominal solve wall time, s.
struct Coarse {
    points: usize,
    mission_points: usize,
    wall_s: f64,
    mission_wall_s: f64,
}

fn report_text(
    strategies: &[Strategy<'_>],
    flown: &[Mission],
    recalc_wall: f64,
    grid: &Path,
    coarse: &Coarse,
) -> String {
    let mut s = format!(
        "Thesis 4.3-4.4, Fig. 4-3: a point-mass aircraft (models::pointmass, Airframe::SMALL_UAV: 50 ft/s, 35 deg \
         bank, +-10 deg flight-path angle, lags 2 s / 0.5 s / 1 s) flies a race-track (waypoints {WAYPOINTS:?}, \
         East ft, North ft, heading deg, altitude ft) in a {:?} ft/s wind with {} s of command delay and turn rates \
         {} % high and {} deg/s biased. Horizontal guidance: the lateral value function on {} (goal = next \
         waypoint pose), tracked with feedback around the trims and planned again every {REPLAN_CLOSED_S} s, when \
         off the reference by {REPLAN_ERROR:?} (ft, deg) and not in the finishing region {FINAL_REGION:?} (depth ft, \
         half width ft, deg) before the gate (the -only rows: feedback alone, or replanning every {REPLAN_S} s \
         alone; open loop: neither); vertical: altitude feedback ({ALTITUDE_GAIN} deg/ft), spirals in the left turn when the climb does not fit. At \
         {FAILURE_S} s the right turn is lost (residual {RESIDUAL_RIGHT_DEG_S} deg/s), the straight trim is held \
         until identification at {} s; background recalculation switches {RECALC_LATENCY_S} s after \
         identification (the recalculated solve took {recalc_wall:.1} s here). Gate: {GATE_HALF_WIDTH_FT} ft, \
         {GATE_HEADING_DEG} deg. The nominal-final-region-grid row flies the same loop on \
         examples/lateral-final-region-grid.toml, whose goal is the finishing region's width (40 ft, 20 deg) and \
         whose cells are 20 ft and 10 deg at the goal: {} points per trim against {} ({:.2} s solve against {:.2} s, \
         one thread). Figures: target/casestudy/figures/mission-tracks.svg, mission-feedback.svg.\n\n\
         ![flown tracks](figures/mission-tracks.svg)\n\n![feedback and replanning](figures/mission-feedback.svg)\n\n",
        DISTURBANCE.wind_ft_s,
        DISTURBANCE.command_delay_s,
        DISTURBANCE.turn_rate_scale_error * 100.0,
        DISTURBANCE.turn_rate_bias_deg_s,
        grid.file_name().and_then(|n| n.to_str()).unwrap_or("the mission grid"),
        FAILURE_S + IDENTIFY_S,
        coarse.points,
        coarse.mission_points,
        coarse.wall_s,
        coarse.mission_wall_s,
    );
    s.push_str("| case | strategy | mission time (s) | waypoints | worst position error (ft) | worst altitude error (ft) | plans |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for (st, m) in strategies.iter().zip(flown) {
        s.push_str(&format!(
            "| {} | {} | {} | {}/{} | {} | {} | {} |\n",
            st.case,
            st.name,
            fmt_opt(m.time()),
            m.passes.len(),
            WAYPOINTS.len(),
            if m.passes.is_empty() { "-".into() } else { format!("{:.1}", m.worst_error()) },
            if m.passes.is_empty() { "-".into() } else { format!("{:.1}", m.worst_altitude()) },
            m.plans
        ));
    }
    s
}

const COLORS: [Rgb; 6] = [Rgb::BLUE, Rgb::GREY, Rgb::BLACK, Rgb::GREEN, Rgb::RED, Rgb::from_hex(0xE6_7E_22)];

fn figures(dir: &Path, strategies: &[Strategy<'_>], flown: &[Mission]) -> Result<(), StudyError> {
    let save = |name: &str, svg| super::figures::save(dir, name, svg);
    let waypoints = || {
        let mut pts: Vec<(f64, f64)> = vec![(START[0], START[1])];
        pts.extend(WAYPOINTS.iter().map(|w| (w[0], w[1])));
        let mut c = Curve::new("waypoints (race-track)", pts).color(Rgb::GREY).dash(LineDash::Dotted);
        c.width = 1;
        c
    };
    let style = |title: &str| TrajectoryStyle {
        title: title.into(),
        x_label: "East [ft]".into(),
        y_label: "North [ft]".into(),
        equal_aspect: true,
        overlays: vec![waypoints()],
        ..Default::default()
    };
    let series = |pick: &dyn Fn(&Strategy<'_>) -> bool| -> Vec<Series> {
        strategies
            .iter()
            .zip(flown)
            .filter(|(s, _)| pick(s))
            .enumerate()
            .map(|(k, (st, m))| {
                let pts = m.track.iter().map(|p| (p.pose[0], p.pose[1])).collect();
                let mut s = Series::new(format!("{} ({})", st.name, m.summary_short()), pts).color(COLORS[k % 6]);
                if k >= 3 {
                    s = s.dash(LineDash::Dashed);
                }
                s
            })
            .collect()
    };
    let fail = series(&|s| s.case == FAILURE_CASE || s.name == "nominal");
    save(
        "mission-tracks",
        plot::trajectories(
            &fail,
            &style(&format!("Race-track, right turn lost at {FAILURE_S} s: flown tracks (Fig. 4-3)")),
        ),
    )?;
    let fb = series(&|s| s.case == "race-track-nominal");
    save(
        "mission-feedback",
        plot::trajectories(&fb, &style("Race-track with disturbances: feedback and replanning (thesis 4.4)")),
    )
}

impl Mission {
    fn summary_short(&self) -> String {
        match self.time() {
            Some(t) => format!("{t:.1} s, {:.0} ft", self.worst_error()),
            None => format!("{}/{} waypoints", self.passes.len(), WAYPOINTS.len()),
        }
    }
}
