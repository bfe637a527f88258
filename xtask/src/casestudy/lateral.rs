//! Case Study III: the lateral/directional maneuver automaton (thesis 3.4,
//! Tables 3.12-3.13, A.11-A.12).
//!
//! The automaton has three trims at 50 ft/s (left turn, straight, right turn
//! at 20 deg/s) and zero-time switches: it is a Dubins car with
//! R = 143.24 ft, so the exact optimum of the nominal automaton to a pose is
//! the Dubins time (`models::dubins`), and without the right turn the left
//! turn - straight - left turn path (LSL). The thesis measures headings from
//! North, clockwise, with the waypoint's Delta-X East and Delta-Y North (this
//! reading puts its nominal times 5.2 % and 7.0 % above Dubins, the other
//! reading 7 % below one of them, which is impossible); vfguide uses x East,
//! y North and counter-clockwise headings, so East is heading 0 and the
//! thesis's right turn (trim 3, +20 deg/s clockwise) is our -20 deg/s.
//!
//! The value functions resolve a 10 ft / 5 deg goal: x and y axes geometric
//! about the goal (5 ft there, growing by 1.2 per cell up to 200 ft), 5 deg
//! headings, coasting time a decision (`CoastRule::Geometric`, 0.125 s to
//! 200 s), goal capture along each coasting step, strict reads of unreached
//! corners. Guidance flies the same problem: the law picks the best (trim,
//! coasting time) and the simulation flies it, ending exactly at the goal
//! when a step passes through it. A coarse uniform grid (50 ft, 10 deg,
//! 1 s steps, 50 ft / 10 deg goal: the set-up before) is solved for the
//! nominal automaton as the coarse-versus-fine comparison (thesis Fig. 4-1).

use std::path::Path;

use automaton::Automaton;
use dp::usage::Usage;
use dp::InfinityRule;
use grid::{Axis, Grid, ValueTable};
use guidance::inflight::{fly_recalculating, InFlightSettings};
use guidance::law::{Reader, Run, SimSettings};
use guidance::lookahead::LookaheadSettings;
use guidance::{CoastRule, Goal, MaProblem, ModeMap, Scenario, Strategy, ValueView};
use models::dubins::{min_time, path, Pose, Word};
use plot::{Curve, DifferenceStyle, Field2, HeatmapStyle, LineDash, Rgb, Series, TrajectoryStyle};

use super::{fly_all, load, row, solve_ma, within, InItem, Results, StudyError};

const STUDY: &str = "lateral";

pub(crate) const STRAIGHT: u32 = 2;
const SPEED: f64 = 50.0;
const TURN_RATE: f64 = 20.0;

/// Fine grid over (x, y, psi) = vehicle pose relative to the goal pose: x and y geometric
/// about 0 (inner step, ratio, largest step, half width, ft), headings every 5 deg.
const FINE_XY: (f64, f64, f64, f64) = (5.0, 1.2, 200.0, 4000.0);
const FINE_PSI_N: usize = 72;
/// Coasting steps of the DP and of guidance: 0.125 s, 0.25 s, 0.5 s, ... up to 200 s (one
/// full turn, 18 s, at most in a turning trim). From 0.25 s on, a step of a 20 deg/s turn
/// (5 deg x 2^k) ends on a heading breakpoint of the 5 deg axis. With 0.1 s steps (2 deg x 2^k)
/// none does, and under the strict rule the left-turn-only value function stalls: about 950
/// of 266,256 values finite on examples/lateral-mission-grid.toml, against all reached with
/// 0.125 s or 0.25 s (the nominal automaton reaches everything either way: its left and right
/// turns fill both heading neighbours).
pub(crate) const FINE_COAST: CoastRule = CoastRule::Geometric { min_s: 0.125, max_s: 200.0, ratio: 2.0 };
/// Goal: the straight trim within this distance and heading of the goal pose (the DP's goal
/// tolerance too).
pub(crate) const GOAL_TOL_FT: f64 = 10.0;
pub(crate) const GOAL_TOL_DEG: f64 = 5.0;
pub(crate) const FINE_RULE: InfinityRule = InfinityRule::Strict;
/// Convergence tolerance of the value function recalculated in flight, s (the example grids' `tolerance_s`).
const INFLIGHT_TOL: f64 = 0.01;
/// Convergence tolerance of value iteration, s.
pub(crate) const SOLVE_TOL: f64 = 1e-3;
/// Simulated-time budget of a run, s.
const MAX_TIME_S: f64 = 600.0;

/// The coarse uniform grid of the first lateral study: 50 ft, 10 deg, 1 s coasting steps, a
/// 50 ft / 10 deg goal, renormalised reads (for the coarse-versus-fine comparison only).
const COARSE_X: (f64, f64, usize) = (-3000.0, 5000.0, 161);
const COARSE_Y: (f64, f64, usize) = (-3000.0, 3000.0, 121);
const COARSE_PSI_N: usize = 36;
const COARSE_COAST_S: f64 = 1.0;
const COARSE_GOAL: (f64, f64) = (50.0, 10.0);
const COARSE_RULE: InfinityRule = InfinityRule::Renormalize { min_weight: 1e-6 };

/// Exact-reference tolerance of the nominal (against Dubins) and recalculated (against LSL)
/// runs, relative.
const EXACT_REL_TOL: f64 = 0.01;

struct Test {
    table: &'static str,
    case: &'static str,
    /// Waypoint (the goal) relative to the start, ft: East, North. Start and goal head East;
    /// the state flown is the start relative to the goal, `-waypoint`.
    waypoint: [f64; 2],
    /// Thesis: nominal, reconfigured, recalculated.
    thesis: [f64; 3],
}

const TESTS: [Test; 2] = [
    Test {
        table: "3.12",
        case: "lat-test1a-right-turn-lost",
        waypoint: [2000.0, -500.0],
        thesis: [43.40, 65.75, 62.25],
    },
    Test {
        table: "3.13",
        case: "lat-test1b-right-turn-lost",
        waypoint: [-3000.0, 2000.0],
        thesis: [90.25, 171.40, 107.40],
    },
];

/// Fig. 3-37: the nominal trajectory to a goal 3500 ft West and 1000 ft South of the start
/// (start 3500 ft East, 1000 ft North of the goal), heading East; Dubins 88.52 s.
const FIG_3_37: [f64; 2] = [-3500.0, -1000.0];

/// The fine grid of the study (geometric in x and y about the goal).
pub(crate) fn fine_grid() -> Result<Grid, StudyError> {
    let (h, r, m, w) = FINE_XY;
    let e = |e: grid::GridError| StudyError::item(STUDY, "fine grid", e);
    Grid::new(vec![
        Axis::geometric_capped(0.0, h, r, m, w).map_err(e)?.named("x [ft]"),
        Axis::geometric_capped(0.0, h, r, m, w).map_err(e)?.named("y [ft]"),
        Axis::periodic(0.0, 360.0, FINE_PSI_N).map_err(e)?.named("psi [deg]"),
    ])
    .map_err(e)
}

fn coarse_grid() -> Result<Grid, StudyError> {
    let e = |e: grid::GridError| StudyError::item(STUDY, "coarse grid", e);
    Grid::new(vec![
        Axis::uniform(COARSE_X.0, COARSE_X.1, COARSE_X.2).map_err(e)?.named("x [ft]"),
        Axis::uniform(COARSE_Y.0, COARSE_Y.1, COARSE_Y.2).map_err(e)?.named("y [ft]"),
        Axis::periodic(0.0, 360.0, COARSE_PSI_N).map_err(e)?.named("psi [deg]"),
    ])
    .map_err(e)
}

/// The straight trim of `a` is missing.
fn no_straight(a: &Automaton) -> StudyError {
    StudyError::item(STUDY, "straight trim", format!("{} has no trim {STRAIGHT}", a.name()))
}

fn goal_of(a: &Automaton, tol_ft: f64, tol_deg: f64) -> Result<Goal, StudyError> {
    let q = a.trim_index(STRAIGHT).ok_or_else(|| no_straight(a))?;
    Ok(Goal { trims: vec![q], position_tolerance: tol_ft, heading_tolerance_deg: tol_deg })
}

pub(crate) fn problem<'a>(
    a: &'a Automaton,
    grid: &'a Grid,
    coast: CoastRule,
    tol: (f64, f64),
) -> Result<MaProblem<'a>, StudyError> {
    Ok(MaProblem::new(a, grid, goal_of(a, tol.0, tol.1)?, coast, tol.0))
}

/// Time of the left turn - straight - left turn path to `waypoint` (heading East at both ends):
/// the optimum without the right turn.
fn lsl_time(waypoint: [f64; 2]) -> Result<f64, StudyError> {
    let r = SPEED / TURN_RATE.to_radians();
    path(Pose::new(0.0, 0.0, 0.0), Pose::new(waypoint[0], waypoint[1], 0.0), r, Word::Lsl)
        .map(|p| p.length() / SPEED)
        .ok_or_else(|| StudyError::item(STUDY, "LSL time", format!("no LSL path to {waypoint:?}")))
}

/// The exact nominal value of the lateral automaton (free switches): the Dubins time from the
/// pose (relative to the goal) to the goal pose, s.
struct ExactNominal;

impl guidance::ValueSource for ExactNominal {
    fn value(&self, _mode: usize, s: &[f64]) -> f64 {
        min_time(Pose::new(s[0], s[1], s[2]), Pose::new(0.0, 0.0, 0.0), SPEED, TURN_RATE)
    }
}

fn dubins_time(waypoint: [f64; 2]) -> f64 {
    min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(waypoint[0], waypoint[1], 0.0), SPEED, TURN_RATE)
}

/// Checks of this study that are known to fail (docs/CASESTUDIES.md, "Open"): recorded as open
/// assertions, so `--check` passes while they fail and fails once they pass.
const OPEN: [&str; 1] = [
    // Eq. 2.2 with the near-exact nominal value: past the point where the lost right turn was
    // needed, coasting straight always scores a little better than turning left, and the run
    // follows the edge of the grid (docs/CASESTUDIES.md)
    "Table 3.13 reconfigured: reaches the goal",
];

fn check(res: &mut Results, name: String, passed: bool, detail: String) {
    let open = OPEN.contains(&name.as_str());
    res.assert_or_open(STUDY, &name, passed, detail, open);
}

/// Exact minimum time of the nominal automaton (a Dubins car) from `s0` to the goal set
/// (10 ft, 5 deg): no run can be faster.
fn set_goal_time(s0: &[f64; 3]) -> f64 {
    let goal = crate::bench::poses::GoalSet { position_ft: GOAL_TOL_FT, heading_deg: GOAL_TOL_DEG };
    crate::bench::poses::set_goal_times(&[Pose::new(s0[0], s0[1], s0[2])], goal)[0]
}

fn fmt_run(r: &Run) -> String {
    match r.time_to_goal() {
        Some(t) => format!("goal at {t:.3} s"),
        None => format!("{:?} at {:.3} s", r.outcome, r.time),
    }
}

/// The runs of every test: [`Strategy::ALL`] in its order (nominal, reconfigured,
/// recalculated, look-ahead, partition look-ahead).
type TestRuns = [Run; 5];

/// The study's problems and value functions: every strategy flies the
/// problem its value function was solved for (the same coasting steps and
/// goal capture in flight as in the DP).
struct Study<'a> {
    nominal: &'a MaProblem<'a>,
    rcfg: &'a MaProblem<'a>,
    coarse: &'a MaProblem<'a>,
    nominal_vf: &'a ValueTable,
    recalculated_vf: &'a ValueTable,
    coarse_vf: &'a ValueTable,
    usage: &'a Usage,
    sim: SimSettings,
}

/// What one test leaves for the figures and the report.
struct TestOutput {
    runs: TestRuns,
    coarse: Option<Run>,
    pilot_note: String,
    inflight_note: String,
}

pub fn run(res: &mut Results, with_figures: bool, fig_dir: &Path) -> Result<(), StudyError> {
    let grid = fine_grid()?;
    let nominal = load("lateral-nominal.toml")?;
    let rcfg = load("lateral-test1.toml")?;
    let tol = (GOAL_TOL_FT, GOAL_TOL_DEG);
    let pn = problem(&nominal, &grid, FINE_COAST, tol)?;
    let pr = problem(&rcfg, &grid, FINE_COAST, tol)?;
    let sol_n = solve_ma(res, STUDY, "lateral-nominal", &pn, true, SOLVE_TOL, FINE_RULE)?;
    let sol_r = solve_ma(res, STUDY, "lateral-test1", &pr, true, SOLVE_TOL, FINE_RULE)?;
    let usage = guidance::partition::primitive_usage(&pn, &sol_n);
    let valid_nodes = valid_nodes(&nominal, &rcfg, &grid, &sol_n.values, &usage);
    // the coarse uniform grid, nominal automaton only (coarse versus fine)
    let cgrid = coarse_grid()?;
    let pc = problem(&nominal, &cgrid, CoastRule::Fixed(COARSE_COAST_S), COARSE_GOAL)?;
    let sol_c = solve_ma(res, STUDY, "lateral-nominal-coarse-50ft", &pc, true, SOLVE_TOL, COARSE_RULE)?;

    let study = Study {
        nominal: &pn,
        rcfg: &pr,
        coarse: &pc,
        nominal_vf: &sol_n.values,
        recalculated_vf: &sol_r.values,
        coarse_vf: &sol_c.values,
        usage: &usage,
        sim: SimSettings { max_time: MAX_TIME_S, max_decisions: 100_000, record_all: true },
    };
    let mut figure_runs = Vec::new();
    let mut coarse_run = None;
    let (mut pilot_notes, mut inflight_notes) = (Vec::new(), Vec::new());
    for t in &TESTS {
        let out = study.test(res, t)?;
        coarse_run = coarse_run.or(out.coarse);
        pilot_notes.push(out.pilot_note);
        inflight_notes.push(out.inflight_note);
        figure_runs.push((t, out.runs));
    }
    let r37 = study.fig_3_37(res)?;
    if with_figures {
        let figs = Figures {
            dir: fig_dir,
            nominal: &nominal,
            rcfg: &rcfg,
            nv: &sol_n.values,
            rv: &sol_r.values,
            runs: &figure_runs,
            coarse: coarse_run.as_ref().ok_or_else(|| StudyError::item(STUDY, "figures", "no coarse run"))?,
            fig_3_37: &r37,
        };
        figs.draw()?;
    }
    let text = report_text(res, &grid, valid_nodes, &pilot_notes, &inflight_notes);
    res.report.push((STUDY.into(), text));
    Ok(())
}

/// Where the nominal value is valid for the reconfigured automaton (Lemma 3.1): nodes of the
/// straight trim where the nominal policy's usage, closed over interpolation, avoids the right
/// turn.
fn valid_nodes(nominal: &Automaton, rcfg: &Automaton, grid: &Grid, values: &ValueTable, usage: &Usage) -> usize {
    let mask = guidance::partition::removed_mask(nominal, rcfg);
    let q = nominal.trim_index(STRAIGHT).expect("checked by goal_of");
    (0..grid.len()).filter(|&k| values.at(q, k).is_finite() && usage.disjoint(q, k, &mask)).count()
}

impl Study<'_> {
    /// The reconfiguration scenario of the tests (fine grid, both automata).
    fn scenario(&self) -> Scenario<'_> {
        Scenario {
            nominal: self.nominal,
            nominal_vf: Reader { table: self.nominal_vf, rule: FINE_RULE },
            reconfigured: self.rcfg,
            recalculated_vf: Some(Reader { table: self.recalculated_vf, rule: FINE_RULE }),
            sim: self.sim,
            nominal_usage: Some(self.usage),
        }
    }

    /// Fly one test: every strategy, the coarse-grid nominal run (Table 3.12) and the
    /// recalculation in flight, with their rows and checks.
    fn test(&self, res: &mut Results, t: &Test) -> Result<TestOutput, StudyError> {
        let s0 = [-t.waypoint[0], -t.waypoint[1], 0.0];
        let flights = fly_all(STUDY, &self.scenario(), Strategy::ALL, STRAIGHT, &s0)?;
        let stats = |k: usize| flights[k].pilot.unwrap_or_default();
        let (f_la, f_lp) = (stats(3), stats(4));
        let pilot_note = format!(
            "Table {}: {} plans, {} expansions, {} fallbacks (look-ahead); {} plans, {} expansions, {} fallbacks \
             (partition look-ahead)",
            t.table, f_la.plans, f_la.expanded, f_la.fallbacks, f_lp.plans, f_lp.expanded, f_lp.fallbacks
        );
        let runs = flights.map(|f| f.run);
        test_checks(res, t, &s0, &runs)?;
        if !runs[1].reached() {
            self.greedy_with_exact_nominal(res, t, &s0);
        }
        let dubins = dubins_time(t.waypoint);
        let coarse = if t.table == "3.12" {
            // coarse versus fine: the nominal run on the coarse grid
            let sc = Scenario::nominal_only(self.coarse, Reader { table: self.coarse_vf, rule: COARSE_RULE }, self.sim);
            let r = sc.fly(Strategy::Nominal, STRAIGHT, &s0).in_item(STUDY, "nominal on the coarse grid")?.run;
            row(res, STUDY, t.table, t.case, "nominal-coarse-50ft-grid", &r, None, Some(dubins), 0.05);
            Some(r)
        } else {
            None
        };
        let inflight_note = self.inflight(res, t, &s0)?;
        Ok(TestOutput { runs, coarse, pilot_note, inflight_note })
    }

    /// The greedy reconfigured law (Eq. 2.2 over the left-turn-only automaton) with the *exact*
    /// nominal value instead of the table: the Dubins time to the goal pose (with free switches
    /// every trim at a pose has that value). If it does not arrive either, the greedy failure is
    /// Eq. 2.2's with this automaton, not the table's.
    fn greedy_with_exact_nominal(&self, res: &mut Results, t: &Test, s0: &[f64; 3]) {
        let goal = self.rcfg.goal().clone();
        let kin = self.rcfg.automaton().kinematics();
        let mode0 = self.rcfg.automaton().trim_index(STRAIGHT).expect("checked by goal_of");
        let run = guidance::law::simulate(
            |m, s, _| guidance::law::decide(self.rcfg, &ExactNominal, m, s),
            |m, s| goal.contains(kin, m, s),
            mode0,
            s0,
            guidance::COAST,
            &self.sim,
        );
        let end = run.samples.last().map(|x| x.state.clone()).unwrap_or_default();
        res.assert(
            STUDY,
            &format!(
                "Table {} greedy reconfigured with the exact nominal value (Dubins time, no table) does not arrive \
                 either: the failure is Eq. 2.2's with this automaton, not the table's",
                t.table
            ),
            !run.reached(),
            format!("{} ending at {end:.0?}", fmt_run(&run)),
        );
    }

    /// Recalculation in flight: the look-ahead flies (in real time) while the left-only value
    /// function is solved on another thread, then Eq. 2.2 with it.
    fn inflight(&self, res: &mut Results, t: &Test, s0: &[f64; 3]) -> Result<String, StudyError> {
        let (nominal, rcfg) = (self.nominal.automaton(), self.rcfg.automaton());
        let map = ModeMap::between(nominal, rcfg);
        let view = ValueView::new(self.nominal_vf, &map).with_rule(FINE_RULE);
        let solver = dp::Solver::new(dp::SolverSettings {
            tolerance: INFLIGHT_TOL,
            max_iterations: 20_000,
            parallel: true,
            infinity: FINE_RULE,
        })
        .in_item(STUDY, "in-flight solver")?;
        let settings = InFlightSettings { lookahead: LookaheadSettings::DEFAULT, time_scale: 1.0, sim: self.sim };
        let mode0 = rcfg.trim_index(STRAIGHT).ok_or_else(|| no_straight(rcfg))?;
        let (goal, kin) = (self.rcfg.goal().clone(), rcfg.kinematics());
        let inflight =
            fly_recalculating(self.rcfg, &view, &solver, |m, s| goal.contains(kin, m, s), mode0, s0, &settings)
                .in_item(STUDY, format!("Table {} recalculation in flight", t.table))?;
        let lsl = lsl_time(t.waypoint)?;
        row(res, STUDY, t.table, t.case, "recalculated-in-flight", &inflight.run, None, Some(lsl), 0.5);
        within(
            res,
            STUDY,
            &format!("Table {} recalculated in flight within {:.0} % of the LSL time", t.table, EXACT_REL_TOL * 100.0),
            inflight.run.time_to_goal(),
            lsl,
            EXACT_REL_TOL,
            true,
        );
        Ok(format!(
            "Table {}: solved in {:.1} s (wall), switched at {} (simulated)",
            t.table,
            inflight.solve_wall_s,
            inflight.switch_time_s.map_or("never: the run ended first".into(), |t| format!("{t:.2} s")),
        ))
    }

    /// Fig. 3-37: a nominal run from further away, with its checks.
    fn fig_3_37(&self, res: &mut Results) -> Result<Run, StudyError> {
        let s37 = [-FIG_3_37[0], -FIG_3_37[1], 0.0];
        let r37 = self.scenario().fly(Strategy::Nominal, STRAIGHT, &s37).in_item(STUDY, "Fig. 3-37")?.run;
        let d37 = dubins_time(FIG_3_37);
        let set37 = set_goal_time(&s37);
        row(res, STUDY, "3-37", "lat-fig3-37-nominal", "nominal", &r37, None, Some(d37), 0.05);
        within(
            res,
            STUDY,
            &format!("Fig. 3-37 nominal within {:.0} % of the Dubins time", EXACT_REL_TOL * 100.0),
            r37.time_to_goal(),
            d37,
            EXACT_REL_TOL,
            true,
        );
        check(
            res,
            "Fig. 3-37 nominal: not faster than the exact time to the goal set".into(),
            r37.time_to_goal().is_some_and(|x| x >= set37 - 1e-6),
            format!("{}; exact to the 10 ft / 5 deg set {set37:.3} s", fmt_run(&r37)),
        );
        Ok(r37)
    }
}

/// The rows of one test's strategies and their checks against Dubins, LSL and the exact time to
/// the goal set.
fn test_checks(res: &mut Results, t: &Test, s0: &[f64; 3], runs: &TestRuns) -> Result<(), StudyError> {
    let [r_nom, r_rcf, r_rec, r_la, r_lp] = runs;
    let dubins = dubins_time(t.waypoint);
    let lsl = lsl_time(t.waypoint)?;
    let set = set_goal_time(s0);
    row(res, STUDY, t.table, t.case, "nominal", r_nom, Some(t.thesis[0]), Some(dubins), 0.05);
    row(res, STUDY, t.table, t.case, "reconfigured", r_rcf, Some(t.thesis[1]), None, 0.1);
    row(res, STUDY, t.table, t.case, "recalculated", r_rec, Some(t.thesis[2]), Some(lsl), 0.05);
    row(res, STUDY, t.table, t.case, "reconfigured-lookahead", r_la, None, None, 0.1);
    row(res, STUDY, t.table, t.case, "reconfigured-lookahead-partition", r_lp, None, None, 0.1);
    let pct = EXACT_REL_TOL * 100.0;
    within(
        res,
        STUDY,
        &format!("Table {} nominal within {pct:.0} % of the Dubins time", t.table),
        r_nom.time_to_goal(),
        dubins,
        EXACT_REL_TOL,
        true,
    );
    within(
        res,
        STUDY,
        &format!("Table {} recalculated (no right turn) within {pct:.0} % of the LSL time", t.table),
        r_rec.time_to_goal(),
        lsl,
        EXACT_REL_TOL,
        true,
    );
    // No run is faster than the nominal automaton's exact optimum to the goal set (the
    // reconfigured automaton is a restriction of it).
    for (name, r) in [("nominal", r_nom), ("recalculated", r_rec)] {
        let ok = r.time_to_goal().is_some_and(|x| x >= set - 1e-6);
        check(
            res,
            format!("Table {} {name}: not faster than the exact time to the goal set", t.table),
            ok,
            format!("{}; exact to the 10 ft / 5 deg set {set:.3} s", fmt_run(r)),
        );
    }
    for (name, r) in [("reconfigured", r_rcf), ("look-ahead", r_la), ("partition look-ahead", r_lp)] {
        let ok = r.reached() && r.time_to_goal().is_some_and(|x| x >= set - 1e-6);
        check(
            res,
            format!("Table {} {name}: reaches the goal", t.table),
            ok,
            format!("{}; not faster than the exact time to the goal set {set:.3} s (LSL {lsl:.3} s)", fmt_run(r)),
        );
    }
    for (name, r) in [("look-ahead", r_la), ("partition look-ahead", r_lp)] {
        within(
            res,
            STUDY,
            &format!("Table {} {name} within {pct:.0} % of the LSL time", t.table),
            r.time_to_goal(),
            lsl,
            EXACT_REL_TOL,
            true,
        );
        // a greedy run that never arrives is slower than any that does
        let ok = match (r.time_to_goal(), r_rcf.time_to_goal()) {
            (Some(a), Some(b)) => a <= b + 1e-9,
            (Some(_), None) => true,
            (None, _) => false,
        };
        check(
            res,
            format!("Table {} {name}: no slower than the greedy reconfigured run", t.table),
            ok,
            format!("{name}: {}; reconfigured: {}", fmt_run(r), fmt_run(r_rcf)),
        );
    }
    Ok(())
}

fn report_text(res: &Results, grid: &Grid, valid_nodes: usize, pilot_notes: &[String], inflight: &[String]) -> String {
    let la = LookaheadSettings::DEFAULT;
    let n_axis = grid.axes()[0].len();
    let solve_note = |name: &str| {
        res.solves
            .iter()
            .find(|s| s.study == STUDY && s.name == name)
            .map_or(String::new(), |s| format!("{} sweeps / {:.1} s", s.iterations, s.wall_s))
    };
    let (sn, sr, sc) =
        (solve_note("lateral-nominal"), solve_note("lateral-test1"), solve_note("lateral-nominal-coarse-50ft"));
    let CoastRule::Geometric { min_s, max_s, ratio } = FINE_COAST else { unreachable!("a geometric rule") };
    let (h, r, m, w) = FINE_XY;
    format!(
        "Thesis Case Study III (section 3.4). Automata: fixtures/automata/lateral-nominal.toml (Table A.11) and \
         lateral-test1.toml (Table A.12, the right turn lost); headings counter-clockwise from East, so the \
         thesis's trim 3 (+20 deg/s, clockwise) is our -20 deg/s. Grid over the pose relative to the goal (x, y, \
         psi): x and y geometric about the goal ({h} ft there, x{r} per cell up to {m} ft, out to +-{w} ft: \
         {n_axis} points each), {FINE_PSI_N} headings ({} deg): {} nodes per trim. Coasting time a decision of \
         the DP and of guidance: {min_s} s x {ratio}^k up to {max_s} s (a turning trim at most one full turn; \
         from 0.25 s on a turning step ends on a heading breakpoint); a coasting step that passes through the \
         goal ends there (capture); unreached corners read as infinite (strict). Goal: straight trim within \
         {GOAL_TOL_FT} ft and {GOAL_TOL_DEG} deg. Solves (`guidance::plane::solve`): nominal {sn}, without the \
         right turn {sr}. Start and goal head East; the waypoint is Delta-X East, Delta-Y North of the start. \
         Exact references: nominal = Dubins time to the goal pose (R = 143.24 ft), recalculated = the \
         left-straight-left (LSL) time; reaching the 10 ft / 5 deg goal set can be up to about 0.4 s faster \
         (the checks use the exact time to the set as the lower bound). Look-aheads: best-first search over \
         the reconfigured automaton's DP decisions scored by cost plus the nominal J (budget {} expansions per \
         plan, {} duplicate cells per grid cell and axis); the partition look-ahead also stops where the nominal \
         policy uses no lost primitive (tabulated partition, or the nominal law flown from the state): {}. \
         Recalculated in flight (guidance::inflight; the look-ahead flies in real time while the left-only \
         value function is solved to {INFLIGHT_TOL} s on another thread): {}. The nominal value is valid for the reconfigured automaton (partition function, straight trim) at \
         {valid_nodes} of {} nodes. The row nominal-coarse-50ft-grid flies the set-up before (uniform 50 ft x 10 \
         deg grid, 1 s steps, 50 ft / 10 deg goal, renormalised reads; {sc}). Figures: \
         target/casestudy/figures/lat-*.svg.",
        360 / FINE_PSI_N,
        grid.len(),
        la.budget,
        la.subdivision,
        pilot_notes.join("; "),
        inflight.join("; "),
        grid.len(),
    )
}

type FigureRun<'a> = (&'a Test, [Run; 5]);

struct Figures<'a> {
    dir: &'a Path,
    nominal: &'a Automaton,
    rcfg: &'a Automaton,
    nv: &'a ValueTable,
    rv: &'a ValueTable,
    runs: &'a [FigureRun<'a>],
    coarse: &'a Run,
    fig_3_37: &'a Run,
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
}

fn field(view: &dyn Fn(f64, f64) -> f64, title: &str) -> Field2 {
    let w = FINE_XY.3;
    Field2::from_fn(linspace(-w, w, 161), linspace(-w, w, 161), view).with_labels(
        title,
        "x = East offset from the goal [ft]",
        "y = North offset [ft]",
        "J [s]",
    )
}

fn circle(label: Option<&str>, r: f64, color: Rgb) -> Curve {
    let pts = (0..=120).map(|i| i as f64 / 120.0 * std::f64::consts::TAU).map(|t| (r * t.cos(), r * t.sin())).collect();
    let mut c = Curve::new(label.unwrap_or(""), pts).color(color).dash(LineDash::Dashed);
    c.width = 1;
    if label.is_none() {
        c.label = None;
    }
    c
}

/// The last part of `pts` inside the square of half side `w` about the origin.
fn tail_inside(pts: &[(f64, f64)], w: f64) -> Vec<(f64, f64)> {
    let inside = |p: &(f64, f64)| p.0.abs() <= w && p.1.abs() <= w;
    let end = pts.len();
    let mut start = end;
    while start > 0 && inside(&pts[start - 1]) {
        start -= 1;
    }
    pts[start..end].to_vec()
}

impl Figures<'_> {
    fn draw(&self) -> Result<(), StudyError> {
        let (nominal, rcfg, nv, rv) = (self.nominal, self.rcfg, self.nv, self.rv);
        let save = |name: &str, svg| super::figures::save(self.dir, name, svg);
        let q = nominal.trim_index(STRAIGHT).expect("straight");
        let f = field(
            &|x, y| guidance::view::read(nv, FINE_RULE, q, &[x, y, 0.0]),
            "Nominal lateral value function, straight trim, heading East (Fig. 3-36)",
        );
        save("lat-vf-nominal", plot::heatmap(&f, &HeatmapStyle::default()))?;
        let qr = rcfg.trim_index(STRAIGHT).expect("straight");
        let map = ModeMap::between(nominal, rcfg);
        let view = ValueView::new(nv, &map).with_rule(FINE_RULE);
        let fr = field(
            &|x, y| guidance::view::read(rv, FINE_RULE, qr, &[x, y, 0.0]),
            "Recalculated value function without the right turn, straight trim, heading East (Fig. 3-38)",
        );
        let fnom = field(&|x, y| view.value(qr, &[x, y, 0.0]), "nominal");
        save("lat-vf-test1", plot::heatmap(&fr, &HeatmapStyle::default()))?;
        save(
            "lat-diff-test1",
            plot::difference_map(
                &fnom,
                &fr,
                &DifferenceStyle {
                    title: "Right turn lost: recalculated minus nominal, straight trim, heading East (Fig. 3-38)"
                        .into(),
                    value_label: "J difference [s]".into(),
                    ..Default::default()
                },
            ),
        )?;
        let start_frame = |t: [f64; 2], title: String| TrajectoryStyle {
            title,
            x_label: "East [ft]".into(),
            y_label: "North [ft]".into(),
            goal: Some((t[0], t[1])),
            tolerance: Some(GOAL_TOL_FT),
            equal_aspect: true,
            ..Default::default()
        };
        for (t, rs) in self.runs {
            let flown: Vec<(&Automaton, &Run)> =
                rs.iter().enumerate().map(|(k, r)| (if k == 0 { nominal } else { rcfg }, r)).collect();
            let series = super::figures::horizontal_series(&flown, t.waypoint);
            let title = format!(
                "Table {} {}: waypoint ({}, {}) ft, heading East",
                t.table, t.case, t.waypoint[0], t.waypoint[1]
            );
            save(&format!("{}-traj", t.case), plot::trajectories(&series, &start_frame(t.waypoint, title)))?;
        }
        // Fig. 3-37
        let s37 = vec![Series::new(
            format!("nominal ({})", self.fig_3_37.time_to_goal().map_or("no solution".into(), |x| format!("{x:.2} s"))),
            super::figures::horizontal_path(nominal, self.fig_3_37, FIG_3_37),
        )
        .color(Rgb::BLUE)];
        let title = format!(
            "Nominal trajectory to a goal {} ft West, {} ft South, heading East (Fig. 3-37)",
            -FIG_3_37[0], -FIG_3_37[1]
        );
        save("lat-fig3-37-traj", plot::trajectories(&s37, &start_frame(FIG_3_37, title)))?;
        // coarse versus fine near the goal (thesis Fig. 4-1), in the goal's frame
        let (t, rs) = &self.runs[0];
        let w = 400.0;
        let label = |what: &str, r: &Run| {
            format!("{what} ({})", r.time_to_goal().map_or("no solution".into(), |x| format!("{x:.2} s")))
        };
        let series = vec![
            Series::new(
                label("coarse: 50 ft x 10 deg, 1 s steps, 50 ft goal", self.coarse),
                tail_inside(&super::figures::horizontal_path(nominal, self.coarse, [0.0, 0.0]), w),
            )
            .color(Rgb::RED),
            Series::new(
                label("fine: 5 ft at the goal, 5 deg, geometric steps, 10 ft goal", &rs[0]),
                tail_inside(&super::figures::horizontal_path(nominal, &rs[0], [0.0, 0.0]), w),
            )
            .color(Rgb::BLUE),
        ];
        let style = TrajectoryStyle {
            title: format!("Table {} nominal, last {w} ft: coarse versus fine grid (Fig. 4-1)", t.table),
            x_label: "x = East offset from the goal [ft]".into(),
            y_label: "y = North offset [ft]".into(),
            goal: Some((0.0, 0.0)),
            tolerance: Some(GOAL_TOL_FT),
            equal_aspect: true,
            markers: false,
            overlays: vec![circle(Some("coarse goal (r = 50)"), COARSE_GOAL.0, Rgb::GREY)],
            ..Default::default()
        };
        save("lat-goal-coarse-fine", plot::trajectories(&series, &style))
    }
}
