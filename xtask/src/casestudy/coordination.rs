//! The value function as a coordination function for task allocation
//! (thesis 4.5, Table 4.2, Table 4.1).
//!
//! The LOCAAS munition (393.7 ft/s, turns at 13.269 deg/s, R = 1700 ft,
//! instantaneous switches) must reach a target at (dx, dy) with approach
//! heading dpsi, starting at the origin heading +x (counter-clockwise
//! headings). Three costs per trial:
//!
//! * `kinematic`: the AFRL kinematic planner, which is the shortest
//!   turn-straight-turn Dubins path (`models::dubins::shortest_csc`; it
//!   reproduces the thesis's column to 0.002 s);
//! * `coordination`: the thesis's coordination function, Eq. 4.1: the
//!   planner's cost tabulated off-line on a grid of relative poses and read by
//!   trilinear interpolation;
//! * `coordination-vf`: the guidance value function of the LOCAAS automaton
//!   (dynamic programming, the lateral study's formulation scaled to R) read
//!   at the relative pose; it is the optimum over every path into a 60 ft /
//!   2.5 deg goal set, three-arc ones included, solved with causal reads
//!   (`guidance::Reads::Causal`: a landing cell that straddles a jump of the
//!   value is read on its high side, with the move's cost). Trials 10 and 18
//!   sit beside a path discontinuity: their pose is just out of reach of a
//!   direct path, within a cell of poses with one (docs/CASESTUDIES.md);
//! * `coordination-vf-blend`: the same, solved with blend reads (the thesis's
//!   scheme), for comparison: the blend across that jump is carried along the
//!   paths, and trials 10 and 18 read about 11 s.
//!
//! The exact column is the true Dubins optimum (`models::dubins::min_time`).

use std::path::Path;
use std::time::Instant;

use automaton::Automaton;
use grid::{Axis, Grid, ValueTable};
use guidance::coord::Pilot;
use guidance::{Arrival, CoastRule, Goal, MaProblem, Reads};
use models::dubins::{min_time, shortest_csc, Pose};

use super::coord_queries::{self, Coord, QUERY_HALF_WIDTH_FT};
use super::{load, solve_ma, within, InItem, Results, Row, StudyError};
use crate::bench::poses::{goal_poses, GoalSet, SAMPLING};

const STUDY: &str = "coordination";
const SPEED: f64 = 393.7;
const TURN_RATE: f64 = 13.269;

/// Table of the planner's cost over the vehicle pose relative to the target.
const TAB_XY: (f64, f64, usize) = (-4000.0, 4000.0, 161); // 50 ft
const TAB_PSI: usize = 72; // 5 deg
/// Value-function grid over the vehicle pose relative to the target: the lateral study's
/// formulation (xtask/src/casestudy/lateral.rs: geometric x/y, geometric coasting steps with goal
/// capture, strict reads) scaled to R = 1700 ft. x and y geometric about the target (inner step,
/// ratio, largest step, half width, ft): cells of R/60 at the target, so that the goal disc spans
/// whole cells as in the lateral study (5 ft cells, 10 ft goal), growing by 1.05 per cell up to
/// 50 ft (R/34) out to 2R = 3400 ft from the target ([`VF_OUTER`]), where the last turns of paths
/// into the goal run (a turn of 180 deg ends 2R from where it began), then by 1.08 per cell up
/// to 150 ft out to +-6000 ft: the farthest trial is 2693 ft from the target, and the 10,000
/// random queries (coord_queries.rs) reach 4000 ft in x and y: 49 % of their exact optimal paths
/// leave +-4000 ft (a turn away from the target first), which a grid to +-4000 ft cannot answer,
/// and 15 % still leave +-6000 ft (outward headings in the corners; measured, in the report).
/// With 100 ft cells out there (the seventeenth session's grid), the band of poses a last turn
/// carries into the 60 ft goal, about 120 ft wide, straddled nearly every cell and causal reads
/// lost it (docs/CASESTUDIES.md, trial 29).
const VF_XY: (f64, f64, f64, f64) = (28.0, 1.05, 50.0, 6000.0);
/// The outer zone of the x and y axes: from 3400 ft on, x1.08 per cell up to 150 ft.
const VF_OUTER: grid::OuterZone = grid::OuterZone { from: 3400.0, ratio: 1.08, max_step: 150.0 };
/// Headings every 5 deg.
const VF_PSI_N: usize = 72;
/// Shortest coasting step, s: 1.25 deg of a turn, 37 ft (below the goal radius); 2^2 of it is a
/// 5 deg heading step, so from the third step on a turning step ends on a heading breakpoint.
const VF_COAST_MIN_S: f64 = 1.25 / TURN_RATE;
/// Coasting steps of the DP: VF_COAST_MIN_S x 2^k up to 300 s (a turn stops at one full turn).
const VF_COAST: CoastRule = CoastRule::Geometric { min_s: VF_COAST_MIN_S, max_s: 300.0, ratio: 2.0 };
/// Goal of the DP: the target pose within these tolerances (also the DP's goal capture along a
/// coasting step). Smaller relative to R than the lateral study's 10 ft / 5 deg (0.07 R): a goal
/// set of 120 ft / 5 deg (the lateral goal scaled by R) admits direct paths on trials 10 and 18
/// (exact times to the set 4.64 s and 6.39 s against 31.63 s and 33.27 s to the pose). The
/// heading tolerance sets what the set still saves with the arrival leg ([`VF_ARRIVAL`]): a path
/// may end its last turn that much early. With the leg, the exact optimum of the problem is below
/// the pose time by up to 0.076 s on the planner-optimal trials and 0.92 % on trial 29 at
/// 1.25 deg, against 0.122 s and 1.40 % at 2.5 deg (the seventeenth session's tolerance).
const GOAL_TOL_FT: f64 = 60.0;
const GOAL_TOL_DEG: f64 = 1.25;
const INF: dp::InfinityRule = dp::InfinityRule::Strict;
/// Terminal cost of the DP (guidance::Arrival::Pose): entering the goal set costs the larger of
/// the straight leg from there to the target at 393.7 ft/s and the heading error at 13.269 deg/s
/// (two lower bounds on the flight on to the target pose), so that the value stands for the time to the
/// target pose, as the planner's does. Without it (Arrival::Set) the value is the time to the
/// goal set, which a straight approach enters 60 ft (0.152 s) short of the target: the lookups
/// of the planner-optimal trials were 0.14-0.23 s below the planner.
const VF_ARRIVAL: Arrival = Arrival::Pose;
/// Causal reads (guidance::Reads::Causal): a move's total is never below the largest value it
/// reads. With blend reads, the value behind the edge of the set of poses with a direct path
/// read a blend of both sides of the jump, carried out along the paths: trials 10 and 18 read
/// about 11 s where the exact optimum loops in 31.6 s and 33.3 s (docs/CASESTUDIES.md).
const VF_READS: Reads = Reads::Causal;
/// Convergence tolerance of value iteration, s: no value moves by more than this in the last
/// sweep. 1e-3 s takes 9 sweeps instead of 15 (1e-6 s), and reads the Table 4.2 poses and 3,000
/// random queries of our own the same to 0.001 s and 0.001 % (docs/CASESTUDIES.md).
const SOLVE_TOL: f64 = 1e-3;
/// Trials of Table 4.2 whose optimum is a three-arc path (RLR/LRL) that the planner misses.
const THREE_ARC: [u32; 4] = [4, 7, 13, 29];
/// Tolerance of the value function against the Dubins time on the other trials, s (the
/// issue's criterion; also of the hybrid costs flown by the look-ahead pilot).
const VF_TOL_S: f64 = 0.1;
/// Tolerance of the costs flown by the guidance law (flown and hybrid rows) against the Dubins
/// time on the planner-optimal trials, s: the law's decisions of up to a few seconds end its
/// last turn a little early or late.
const LAW_TOL_S: f64 = 0.3;
/// Trials beside a path discontinuity (docs/CASESTUDIES.md): the target pose is just out of reach
/// of a direct path (the exact optimum loops, 31.6 s and 33.3 s), 75-150 ft from poses with one
/// (5-7 s). Blend reads carry the blend of both sides along the paths (about 12 s); causal reads
/// with the largest-corner floor alone let moves whose blend dips across the jump cost nothing,
/// and read 31.07 s and 32.48 s (the eighteenth session); with the high-side read of straddling
/// cells they are within 0.01 s.
const JUMP_TRIALS: [u32; 2] = [10, 18];
/// How far below the exact optimum of its problem (the goal set with the arrival leg) a value may
/// be, s: trilinear interpolation of a value whose slope is at most 1 s per 393.7 ft can undershoot
/// it by up to half the time to cross a cell: 0.064 s in the 50 ft cells within 3400 ft of the
/// target, 0.19 s in the 150 ft cells beyond.
const SET_SLACK_S: f64 = 0.1;
/// How far a flight may arrive before the sampled exact time to the goal set, s (the sampling of
/// `bench::poses::SAMPLING` is within 0.01 s of a finer one).
const FLOWN_SET_SLACK_S: f64 = 0.02;

/// Thesis Table 4.2: trial, dpsi (deg), dx (ft), dy (ft), kinematic (s), coordination function (s).
/// Trial 27 is flown with dx = +2500: the table prints -2500, from where no path
/// is shorter than 33.97 s; +2500 gives the printed 6.980 s.
const TRIALS: [(u32, f64, f64, f64, f64, f64); 11] = [
    (1, 0.0, 100.0, 200.0, 27.699, 27.699),
    (4, 135.0, 100.0, 200.0, 44.717, 44.717),
    (7, -90.0, 100.0, 200.0, 40.223, 40.223),
    (10, 45.0, 1500.0, 1000.0, 31.628, 31.561),
    (13, 180.0, 1500.0, 1000.0, 47.884, 47.885),
    (16, -45.0, 1500.0, 1000.0, 30.721, 30.720),
    (18, 45.0, 2500.0, 100.0, 33.271, 32.636),
    (19, 90.0, 2500.0, 100.0, 32.080, 32.080),
    (22, -135.0, 2500.0, 100.0, 29.395, 29.400),
    (27, 0.0, 2500.0, 1000.0, 6.980, 6.982),
    (29, 180.0, -2500.0, -1000.0, 49.500, 49.501),
];

/// Pose of a vehicle at the origin heading +x relative to a target at
/// (dx, dy) with heading dpsi, in the target's frame: (x, y) ft, psi deg.
fn relative(dx: f64, dy: f64, dpsi: f64) -> [f64; 3] {
    let (s, c) = dpsi.to_radians().sin_cos();
    let (px, py) = (-dx, -dy);
    [c * px + s * py, -s * px + c * py, (-dpsi).rem_euclid(360.0)]
}

fn radius() -> f64 {
    SPEED / TURN_RATE.to_radians()
}

/// The kinematic planner's time from relative pose `s` to the target pose (origin, heading 0).
fn planner(s: &[f64]) -> f64 {
    shortest_csc(Pose::new(s[0], s[1], s[2]), Pose::new(0.0, 0.0, 0.0), radius()).length() / SPEED
}

fn numeric_row(res: &mut Results, case: &str, strategy: &str, time: f64, thesis: f64, exact: f64, outcome: String) {
    res.rows.push(Row {
        study: STUDY.into(),
        table: "4.2".into(),
        case: case.into(),
        strategy: strategy.into(),
        time_s: time.is_finite().then_some(time),
        reached_goal: time.is_finite(),
        thesis_time_s: Some(thesis),
        exact_time_s: Some(exact),
        outcome,
        tolerance_s: 0.01,
    });
}

pub fn run(res: &mut Results, figures: bool, dir: &Path) -> Result<(), StudyError> {
    let table = planner_table()?;
    // Eq. 4.1 with the guidance value function of the LOCAAS automaton.
    let a = load("locaas.toml")?;
    let vf_grid = vf_grid()?;
    let (values, straight, solve_note, n_axis) = coordination_vf(res, &a, &vf_grid, VF_READS, "locaas")?;
    let set_targets = goal_poses(GoalSet { position_ft: GOAL_TOL_FT, heading_deg: GOAL_TOL_DEG }, SAMPLING);
    let p = problem(&a, &vf_grid, VF_READS)?;
    let mut worst = Worst::default();
    for trial in TRIALS {
        trial_rows(res, trial, &table, (&values, &p), straight, &set_targets, &mut worst);
    }
    let worst_tab = worst.tab;
    res.assert(
        STUDY,
        "Table 4.2: the tabulated coordination function stays within 1 s of the planner (thesis: 0.636 s worst)",
        worst_tab <= 1.0,
        format!("worst difference {worst_tab:.3} s"),
    );
    let summary = format!(
        "largest error {:.3} s (trial {}) on the planner-optimal trials, {:.2} % \
         (trial {}) on the three-arc trials",
        worst.vf.0,
        worst.vf.1,
        worst.vf_3arc.0 * 100.0,
        worst.vf_3arc.1
    );
    eprintln!("[casestudy]   coordination-vf: {summary}");

    // What the coordination function is for: many queries (thesis 4.5.1-4.5.2, Fig. 4-4).
    let c = Coord { values: &values, rule: INF, mode: straight, speed: SPEED, turn_rate: TURN_RATE, problem: Some(&p) };
    let flown_summary = flown_trials(res, &c, &set_targets);
    let hybrid_summary = hybrid_trials(res, &c, &set_targets, Pilot::Law);
    let lookahead_summary = hybrid_trials(res, &c, &set_targets, Pilot::LookAhead(Default::default()));
    let q = coord_queries::random_queries(res, &c);
    let qf = coord_queries::flown_queries(res, &c, &q);
    let (qh, share_flown) = coord_queries::hybrid_queries(res, &c, &q);
    let (qla, _) = coord_queries::hybrid_lookahead_queries(res, &c, &q);
    let blend = blend_comparison(res, &q, &values, &a, &vf_grid, straight)?;
    let alloc = coord_queries::allocation(res, &c)?;
    if figures {
        coord_queries::figures(&c, dir)?;
    }
    let mut text = report_text(&solve_note, n_axis, &summary);
    text.push_str(&queries_text(&q, &alloc));
    text.push_str(&flown_text(&flown_summary, &qf));
    text.push_str(&hybrid_text(&hybrid_summary, &q, &qh, share_flown));
    text.push_str(&lookahead_text(&lookahead_summary, &qh, &qla));
    text.push_str(&blend);
    res.report.push((STUDY.into(), text));
    Ok(())
}

/// The same value function solved with blend reads ([`Reads::Blend`], the thesis's scheme):
/// its Table 4.2 rows (`coordination-vf-blend`), checks that the causal reads of the study's
/// value function (`causal`) do better on trials [`JUMP_TRIALS`] and on the p95 of the random
/// queries (`q`), and the report's paragraph.
fn blend_comparison(
    res: &mut Results,
    q: &coord_queries::QueryStats,
    causal: &ValueTable,
    a: &Automaton,
    vf_grid: &Grid,
    straight: usize,
) -> Result<String, StudyError> {
    let (blend, _, note, _) = coordination_vf(res, a, vf_grid, Reads::Blend, "locaas-blend")?;
    let mut trials = Vec::new();
    for (n, dpsi, dx, dy, _, coord_thesis) in TRIALS {
        let s = relative(dx, dy, dpsi);
        let exact = min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(dx, dy, dpsi), SPEED, TURN_RATE);
        let (b, c) = (guidance::view::read(&blend, INF, straight, &s), guidance::view::read(causal, INF, straight, &s));
        numeric_row(
            res,
            &format!("trial-{n}"),
            "coordination-vf-blend",
            b,
            coord_thesis,
            exact,
            format!("as coordination-vf, with blend reads: {:+.3} s from the Dubins time", b - exact),
        );
        if JUMP_TRIALS.contains(&n) {
            res.assert(
                STUDY,
                &format!("Table 4.2 trial {n}: causal reads nearer the Dubins time than blend reads"),
                (c - exact).abs() < (b - exact).abs(),
                format!("causal {c:.3} s, blend {b:.3} s, exact {exact:.3} s"),
            );
            trials.push(format!("trial {n} {b:.2} s (causal {c:.2} s, Dubins {exact:.2} s)"));
        }
    }
    let cb = Coord { values: &blend, rule: INF, mode: straight, speed: SPEED, turn_rate: TURN_RATE, problem: None };
    let qb = coord_queries::query_stats(&cb);
    eprintln!(
        "[casestudy]   blend reads ({note}): {}; random queries |error| median {:.3} %, p95 {:.3} %",
        trials.join(", "),
        qb.median_abs * 100.0,
        qb.p95_abs * 100.0
    );
    res.assert(
        STUDY,
        &format!("{} random queries: causal reads have a lower p95 error than blend reads", q.n),
        q.p95_abs < qb.p95_abs,
        format!("causal {:.3} %, blend {:.3} %", q.p95_abs * 100.0, qb.p95_abs * 100.0),
    );
    Ok(format!(
        "\n\n**Blend reads, for comparison** (`coordination-vf-blend` rows: the same problem with the thesis's \
         scheme, a move's total not held at the largest value it reads; {note}): {}; the random queries' \
         |relative error| median {:.3} % (signed {:+.3} %), p95 {:.3} %; largest: {}.",
        trials.join(", "),
        qb.median_abs * 100.0,
        qb.median_signed * 100.0,
        qb.p95_abs * 100.0,
        coord_queries::worst_text(&qb.worst[..3]),
    ))
}

/// Eq. 4.1: the kinematic planner's cost, tabulated off-line.
fn planner_table() -> Result<ValueTable, StudyError> {
    // Eq. 4.1: the planner's cost, tabulated off-line.
    let t0 = Instant::now();
    let item = "planner table";
    let tab_grid = Grid::new(vec![
        Axis::uniform(TAB_XY.0, TAB_XY.1, TAB_XY.2).in_item(STUDY, item)?.named("x [ft]"),
        Axis::uniform(TAB_XY.0, TAB_XY.1, TAB_XY.2).in_item(STUDY, item)?.named("y [ft]"),
        Axis::periodic(0.0, 360.0, TAB_PSI).in_item(STUDY, item)?.named("psi [deg]"),
    ])
    .in_item(STUDY, item)?;
    let mut values = vec![0.0; tab_grid.len()];
    let mut c = [0.0; 3];
    for (k, v) in values.iter_mut().enumerate() {
        tab_grid.node_coords(k, &mut c);
        *v = planner(&c);
    }
    let table = ValueTable::new(tab_grid, 1, values).in_item(STUDY, item)?;
    eprintln!(
        "[casestudy]   coordination table: {} poses of the kinematic planner in {:.2} s",
        table.grid().len(),
        t0.elapsed().as_secs_f64()
    );

    Ok(table)
}

/// The largest differences over the trials: tabulated planner against the planner, value
/// function against Dubins (planner-optimal trials: error, trial; three-arc trials: relative
/// error, trial).
#[derive(Default)]
struct Worst {
    tab: f64,
    vf: (f64, u32),
    vf_3arc: (f64, u32),
}

/// The rows and checks of one trial of Table 4.2.
fn trial_rows(
    res: &mut Results,
    (n, dpsi, dx, dy, kin_thesis, coord_thesis): (u32, f64, f64, f64, f64, f64),
    table: &ValueTable,
    (values, p): (&ValueTable, &MaProblem<'_>),
    straight: usize,
    set_targets: &[Pose],
    worst: &mut Worst,
) {
    let case = format!("trial-{n}");
    let s = relative(dx, dy, dpsi);
    let exact = min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(dx, dy, dpsi), SPEED, TURN_RATE);
    let kin = planner(&s);
    let tab = table.interpolate(0, &s);
    worst.tab = worst.tab.max((tab - kin).abs());
    let note = if n == 27 { " (dx = +2500, see docs/CASESTUDIES.md)" } else { "" };
    numeric_row(res, &case, "kinematic", kin, kin_thesis, exact, format!("shortest turn-straight-turn path{note}"));
    numeric_row(
        res,
        &case,
        "coordination",
        tab,
        coord_thesis,
        exact,
        format!("planner cost tabulated on 50 ft x 5 deg, interpolated (Eq. 4.1){note}"),
    );
    res.assert(
        STUDY,
        &format!("Table 4.2 trial {n}: kinematic planner within 0.002 s of the thesis ({kin_thesis} s)"),
        (kin - kin_thesis).abs() <= 0.002,
        format!("{kin:.4} s"),
    );
    let vf = guidance::view::read(values, INF, straight, &s);
    // exact optimum of the problem the DP solves: reach the goal set (the pose within
    // GOAL_TOL_FT and GOAL_TOL_DEG) and fly the arrival leg (VF_ARRIVAL) from there
    let set = set_time(p, &s, set_targets);
    let err = vf - exact;
    numeric_row(
        res,
        &case,
        "coordination-vf",
        vf,
        coord_thesis,
        exact,
        format!(
            "guidance value function of the LOCAAS automaton (Eq. 4.1): {err:+.3} s from the Dubins time, \
             exact time to the {GOAL_TOL_FT} ft / {GOAL_TOL_DEG} deg goal set {set:.3} s{note}"
        ),
    );
    if THREE_ARC.contains(&n) {
        if err.abs() / exact >= worst.vf_3arc.0 {
            worst.vf_3arc = (err.abs() / exact, n);
        }
        within(
            res,
            STUDY,
            &format!("Table 4.2 trial {n} (three-arc optimum, missed by the planner): value function within 1 % of the Dubins time"),
            vf.is_finite().then_some(vf),
            exact,
            0.01,
            true,
        );
    } else {
        if err.abs() >= worst.vf.0 {
            worst.vf = (err.abs(), n);
        }
        res.assert(
            STUDY,
            &format!("Table 4.2 trial {n} (planner optimal): value function within {VF_TOL_S} s of the Dubins time"),
            (vf - exact).abs() <= VF_TOL_S,
            format!("{vf:.4} s vs exact {exact:.4} s: error {err:+.4} s"),
        );
    }
    // the DP's optimum is over the goal set: not (much) below its exact time
    res.assert(
        STUDY,
        &format!(
            "Table 4.2 trial {n}: value function not below the exact time to the goal set by more than \
             {SET_SLACK_S} s"
        ),
        vf >= set - SET_SLACK_S,
        format!("{vf:.4} s vs {set:.4} s"),
    );
}

/// Exact optimum of `p` from relative pose `s`: to the goal set, sampled as `set_targets` (the
/// goal poses of the set, `bench::poses::goal_poses`), with the arrival leg, s.
fn set_time(p: &MaProblem<'_>, s: &[f64; 3], set_targets: &[Pose]) -> f64 {
    coord_queries::exact_to_goal_set(p, s, set_targets, SPEED, TURN_RATE)
}

/// A coordination cost other than the lookup, for Table 4.2 rows ([`cost_trials`]).
struct TrialCost<'c> {
    /// Row strategy, and the checks' name for it (`flown`, `on hybrid costs`).
    strategy: &'static str,
    named: &'static str,
    /// The row's outcome: what the cost is.
    what: &'static str,
    /// The cost at a relative pose, and whether it was a flight (then it is checked not to beat
    /// the exact time to the goal set).
    cost: &'c dyn Fn(&[f64; 3]) -> (f64, bool),
    /// Tolerance against the Dubins time on the planner-optimal trials, s.
    tol_s: f64,
    /// The problem whose exact optimum a flight must not beat.
    problem: &'c MaProblem<'c>,
}

/// Table 4.2 on flown costs (`coordination-vf-flown` rows): the guidance law flown on the value
/// function from each trial's pose to the goal set, with its checks; returns the report's
/// summary.
fn flown_trials(res: &mut Results, c: &Coord<'_>, set_targets: &[Pose]) -> String {
    let how = TrialCost {
        strategy: "coordination-vf-flown",
        named: "flown",
        what: "guidance law flown on the value function to the goal set",
        cost: &|s| (c.flown(s), true),
        tol_s: LAW_TOL_S,
        problem: c.problem.expect("the study's Coord has its problem"),
    };
    cost_trials(res, set_targets, &how)
}

/// Table 4.2 on hybrid costs: the lookup where it is trusted, the flight by `pilot` near a jump
/// of the value (`coordination-vf-hybrid` rows flown by the law, `coordination-vf-hybrid-lookahead`
/// by the look-ahead pilot); returns the report's summary.
fn hybrid_trials(res: &mut Results, c: &Coord<'_>, set_targets: &[Pose], pilot: Pilot) -> String {
    let (strategy, named, what, tol_s) = match pilot {
        Pilot::Law => (
            "coordination-vf-hybrid",
            "on hybrid costs",
            "hybrid: the lookup, or the flight near a jump of the value",
            LAW_TOL_S,
        ),
        Pilot::LookAhead(_) => (
            "coordination-vf-hybrid-lookahead",
            "on hybrid costs flown by the look-ahead pilot",
            "hybrid, the flights by the look-ahead pilot",
            VF_TOL_S,
        ),
    };
    let problem = c.problem.expect("the study's Coord has its problem");
    let how = TrialCost { strategy, named, what, cost: &|s| c.hybrid(s, pilot), tol_s, problem };
    cost_trials(res, set_targets, &how)
}

/// Table 4.2 rows of a cost `how`, with their checks; returns the report's summary.
fn cost_trials(res: &mut Results, set_targets: &[Pose], how: &TrialCost<'_>) -> String {
    let (strategy, named) = (how.strategy, how.named);
    let mut worst = (0.0, 0);
    let mut worst_3arc = (0.0, 0);
    for (n, dpsi, dx, dy, _, coord_thesis) in TRIALS {
        let s = relative(dx, dy, dpsi);
        let exact = min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(dx, dy, dpsi), SPEED, TURN_RATE);
        let set = set_time(how.problem, &s, set_targets);
        let (f, flown) = (how.cost)(&s);
        let err = f - exact;
        numeric_row(
            res,
            &format!("trial-{n}"),
            strategy,
            f,
            coord_thesis,
            exact,
            format!(
                "{}{}: {err:+.3} s from the Dubins time, exact time to the goal set {set:.3} s",
                how.what,
                if flown && strategy != "coordination-vf-flown" { " (flown)" } else { "" }
            ),
        );
        // a flight is a path: not below the exact optimum to the set it stops in
        if flown {
            res.assert(
                STUDY,
                &format!(
                    "Table 4.2 trial {n} {named} (a flight): not below the exact time to the goal set by more than \
                     {FLOWN_SET_SLACK_S} s"
                ),
                f >= set - FLOWN_SET_SLACK_S,
                format!("{f:.4} s vs {set:.4} s"),
            );
        }
        if THREE_ARC.contains(&n) {
            if err.abs() / exact >= worst_3arc.0 {
                worst_3arc = (err.abs() / exact, n);
            }
            within(
                res,
                STUDY,
                &format!("Table 4.2 trial {n} (three-arc optimum) {named}: within 1 % of the Dubins time"),
                f.is_finite().then_some(f),
                exact,
                0.01,
                true,
            );
        } else {
            if err.abs() >= worst.0 {
                worst = (err.abs(), n);
            }
            res.assert(
                STUDY,
                &format!("Table 4.2 trial {n} (planner optimal) {named}: within {} s of the Dubins time", how.tol_s),
                err.abs() <= how.tol_s,
                format!("{f:.4} s vs exact {exact:.4} s: error {err:+.4} s"),
            );
        }
    }
    let summary = format!(
        "largest error {:.3} s (trial {}) on the planner-optimal trials, {:.2} % (trial {}) on the three-arc trials",
        worst.0,
        worst.1,
        worst_3arc.0 * 100.0,
        worst_3arc.1
    );
    eprintln!("[casestudy]   {strategy}: {summary}");
    summary
}

/// The report's paragraph on the hybrid costs: `q` the lookups, `qh` the hybrid costs of the
/// random queries, `share_flown` of them flown.
fn hybrid_text(
    summary: &str,
    q: &coord_queries::QueryStats,
    qh: &coord_queries::QueryStats,
    share_flown: f64,
) -> String {
    format!(
        "\n\n**Hybrid costs** (`coordination-vf-hybrid` rows, `guidance::coord::hybrid_cost` and \
         `best_hybrid_approach`): the lookup where it is trusted, the flight near a jump of the value \
         (`JumpTest`, factor {}: the query's cell has corners more than that many times the least cost of crossing \
         it apart, at the automaton's greatest speed and turn rate, or some unreached; or the lookup differs from \
         the value function's Bellman score at the query, Eq. 2.2, by as much), where a lookup reads a blend of \
         both sides of a path discontinuity. Table 4.2: {summary}. The {} random queries: {:.1} % flown; |relative error| median \
         {:.3} % (lookups {:.3} %), p95 {:.3} % ({:.3} %), p99 {:.3} % ({:.3} %), {:.2} us per query (lookups {:.2} \
         us); largest: {}. The allocation on hybrid costs is in the list above (`coordination-vf-hybrid`).",
        guidance::coord::JumpTest::FACTOR,
        qh.n,
        share_flown * 100.0,
        qh.median_abs * 100.0,
        q.median_abs * 100.0,
        qh.p95_abs * 100.0,
        q.p95_abs * 100.0,
        qh.p99_abs * 100.0,
        q.p99_abs * 100.0,
        qh.wall_s / qh.n as f64 * 1e6,
        q.wall_s / q.n as f64 * 1e6,
        coord_queries::worst_text(&qh.worst[..3]),
    )
}

/// The report's paragraph on the hybrid costs flown by the look-ahead pilot: `qh` the hybrid
/// costs flown by the law, `qla` by the pilot.
fn lookahead_text(summary: &str, qh: &coord_queries::QueryStats, qla: &coord_queries::QueryStats) -> String {
    format!(
        "\n\n**Hybrid costs flown by the look-ahead pilot** (`coordination-vf-hybrid-lookahead` rows, \
         `guidance::coord::Pilot::LookAhead`): the same lookups and the same distrusted candidates, each flown by the \
         look-ahead pilot of thesis 3.5 (a best-first search over the automaton's decisions scored by cost plus the \
         value, to the goal) instead of the guidance law, which near a jump compares successors one step ahead and \
         can take the wrong side. Table 4.2: {summary}. The {} random queries: |relative error| median {:.3} % \
         (flown by the law {:.3} %), p95 {:.3} % ({:.3} %), p99 {:.3} % ({:.3} %), {:.1} us per query ({:.1} us).",
        qla.n,
        qla.median_abs * 100.0,
        qh.median_abs * 100.0,
        qla.p95_abs * 100.0,
        qh.p95_abs * 100.0,
        qla.p99_abs * 100.0,
        qh.p99_abs * 100.0,
        qla.wall_s / qla.n as f64 * 1e6,
        qh.wall_s / qh.n as f64 * 1e6,
    )
}

/// The report's paragraph on the flown costs.
fn flown_text(summary: &str, q: &coord_queries::QueryStats) -> String {
    format!(
        "\n\n**Flown costs** (`coordination-vf-flown` rows, `guidance::coord::flown_cost`): the guidance law (Eq. 2.2) \
         flown on the same value function from the query pose to the goal set, each step integrated exactly and the \
         goal captured where it is entered: the time the vehicle's own guidance takes, where a lookup reads the value \
         function's estimate of it. A flight cannot beat the exact optimum to the goal set (checked on every trial and \
         on the fastest flights), so it has no optimistic error; it flies the path that exists where a lookup within \
         a cell of a jump of the value reads a blend of both sides, or with causal reads the far side. Table 4.2: \
         {summary}. The {} random queries flown: |relative error| median {:.3} % (signed {:+.3} %), p95 {:.3} %, \
         {:.1} % within 1 %, {} not arrived, {:.1} us per flight (a lookup: tens of ns); largest: {}. The allocation \
         on flown costs is in the list above (`coordination-vf-flown`).",
        q.n,
        q.median_abs * 100.0,
        q.median_signed * 100.0,
        q.p95_abs * 100.0,
        q.within_1pct * 100.0,
        q.not_finite,
        q.wall_s / q.n as f64 * 1e6,
        coord_queries::worst_text(&q.worst[..3]),
    )
}

/// The report's paragraphs on the random queries and the allocation example.
fn queries_text(q: &coord_queries::QueryStats, alloc: &coord_queries::AllocationReport) -> String {
    format!(
        "\n\n**{} random queries** (seed fixed; uniform in |x|, |y| <= {QUERY_HALF_WIDTH_FT} ft about the target, \
         farther than 2R = {:.0} ft from it, any heading) read from the value function ({:.2} us per lookup) against \
         the exact Dubins time: |relative error| median {:.3} % (signed {:+.3} %), p95 {:.3} %, {:.1} % of the \
         queries within 1 %, {} not finite. The grid reaches +-6000 ft so that these queries' paths fit: \
         {:.1} % of their exact optimal paths leave +-4000 ft, {:.2} % leave +-6000 ft. The largest 1 % of the differences sit near path discontinuities (the \
         exact time jumps by more than 5 s within 100 ft): {:.0} % of them against {:.1} % of all queries. \
         Largest: {}. Figures `coord-error-psi000`, `coord-error-psi180`: value function minus exact time over the \
         start x-y plane.\n\n**Allocation example** (Fig. 4-4): three vehicles V1-V3 at {:?}, two targets T1, T2 at \
         {:?} (x ft, y ft, heading deg). Tasks: classify each target (approach within 10 deg of one of its four \
         cardinal headings, 5 headings per cone, standoff 500, 1000 or 1500 ft: `guidance::coord::best_approach`) \
         and then attack it (any heading every 10 deg, onto the target). Each vehicle classifies at most one \
         target and attacks at most one; an attack completes on arrival (after the vehicle's own classify leg, if \
         any) but not before the target is classified; the objective is the sum of the four completion times. \
         Exact method: exhaustive search over all 36 assignments (3 x 2 classify pairs times 3 x 2 attack pairs; \
         tiny, exact for the two stages jointly, no dependency). Costs from the coordination function, from the \
         kinematic planner, and from exact Dubins times; each assignment also flown exactly (exact Dubins time \
         to the goal poses its costs chose).\n\n{}",
        q.n,
        2.0 * radius(),
        q.wall_s / q.n as f64 * 1e6,
        q.median_abs * 100.0,
        q.median_signed * 100.0,
        q.p95_abs * 100.0,
        q.within_1pct * 100.0,
        q.not_finite,
        q.leaves[0] * 100.0,
        q.leaves[1] * 100.0,
        q.near_disc_worst * 100.0,
        q.near_disc_all * 100.0,
        coord_queries::worst_text(&q.worst),
        coord_queries::VEHICLES,
        coord_queries::TARGETS,
        alloc.lines.join("\n"),
    )
}

/// The LOCAAS guidance value function, its straight trim, a note on the solve and the number of
/// points per x/y axis.
fn coordination_vf(
    res: &mut Results,
    a: &Automaton,
    vf_grid: &Grid,
    reads: Reads,
    name: &str,
) -> Result<(ValueTable, usize, String, usize), StudyError> {
    let p = problem(a, vf_grid, reads)?;
    let straight = p.goal().trims[0];
    let t0 = Instant::now();
    let sol = solve_ma(res, STUDY, name, &p, true, SOLVE_TOL, INF)?;
    let note =
        format!("{} nodes per trim, {} sweeps, {:.1} s", vf_grid.len(), sol.iterations, t0.elapsed().as_secs_f64());
    Ok((sol.values, straight, note, vf_grid.axes()[0].len()))
}

/// The DP problem of the value function: the straight trim of `a` within the goal tolerances,
/// the study's coasting steps and `reads`.
fn problem<'a>(a: &'a Automaton, vf_grid: &'a Grid, reads: Reads) -> Result<MaProblem<'a>, StudyError> {
    let straight =
        a.trim_index(1).ok_or_else(|| StudyError::item(STUDY, "straight trim", "locaas.toml has no trim 1"))?;
    let goal = Goal { trims: vec![straight], position_tolerance: GOAL_TOL_FT, heading_tolerance_deg: GOAL_TOL_DEG };
    Ok(MaProblem::new(a, vf_grid, goal, VF_COAST, GOAL_TOL_FT).with_reads(reads).with_arrival(VF_ARRIVAL))
}

/// The grid of the value function (examples/locaas-grid.toml describes the same one).
fn vf_grid() -> Result<Grid, StudyError> {
    let (h, r, m, w) = VF_XY;
    let e = |e: grid::GridError| StudyError::item(STUDY, "value-function grid", e);
    Grid::new(vec![
        Axis::geometric_zoned(0.0, h, r, m, Some(VF_OUTER), w).map_err(e)?.named("x [ft]"),
        Axis::geometric_zoned(0.0, h, r, m, Some(VF_OUTER), w).map_err(e)?.named("y [ft]"),
        Axis::periodic(0.0, 360.0, VF_PSI_N).map_err(e)?.named("psi [deg]"),
    ])
    .map_err(e)
}

fn report_text(solve_note: &str, n_axis: usize, summary: &str) -> String {
    let (h, r, m, w) = VF_XY;
    format!(
        "Thesis section 4.5, Table 4.2. LOCAAS automaton (Table 4.1, fixtures/automata/locaas.toml): 393.7 ft/s, \
         13.269 deg/s, R = {:.1} ft, instantaneous switches. Vehicle at the origin heading +x, target at (dx, dy) \
         approached with heading dpsi (counter-clockwise). `kinematic`: the shortest turn-straight-turn path \
         (the AFRL planner; it reproduces the thesis's column to 0.002 s, trial 27 with dx = +2500); \
         `coordination`: the planner's cost tabulated on {} x {} x {TAB_PSI} relative poses (50 ft, 5 deg) and \
         interpolated (Eq. 4.1); `coordination-vf`: the guidance value function of the automaton read at the \
         relative pose (Eq. 4.1 with the value function), solved as the lateral study's problem scaled by R: x and \
         y geometric about the target ({h} ft there, x{r} per cell up to {m} ft out to {} ft, then x{} per cell \
         up to {} ft, out to +-{w} ft: {n_axis} points each), {VF_PSI_N} headings; coasting {VF_COAST_MIN_S:.4} s x 2^k up to 300 s with goal capture; strict \
         reads, causal (a landing cell whose corners straddle a jump read on its high side, any other move's \
         total never below the largest value it reads); goal: the straight trim within \
         {GOAL_TOL_FT} ft and {GOAL_TOL_DEG} deg, entering it costing the larger of the straight leg on to \
         the target at {SPEED} ft/s and the heading error at {TURN_RATE} deg/s (arrival = {arrival}) ({solve_note}). Exact: the true Dubins optimum to the target pose, shorter \
         than the planner where a three-arc path wins (trials 4, 7, 13, 29); the value function's own optimum is \
         the least time to a pose of the goal set plus that leg, a little shorter (in each row's outcome: the \
         tolerances still save that much). \
         Value function: {summary}; trials {JUMP_TRIALS:?} sit beside a path discontinuity (the pose is just \
         out of reach of a direct path, within a cell of poses with one), where causal reads keep the loop's \
         time.",
        radius(),
        TAB_XY.2,
        TAB_XY.2,
        VF_OUTER.from,
        VF_OUTER.ratio,
        VF_OUTER.max_step,
        arrival = VF_ARRIVAL.as_str(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// examples/locaas-grid.toml is the study's problem, for `vfguide solve`: the same grid,
    /// coasting rule, goal (with its terminal cost), convergence tolerance, infinity rule and reads.
    #[test]
    fn the_example_grid_file_is_the_study_formulation() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/locaas-grid.toml");
        let loaded = vfguide_cli::files::load_grid(&path).unwrap();
        assert_eq!(loaded.grid, vf_grid().unwrap());
        let a = load("locaas.toml").unwrap();
        assert_eq!(loaded.spec.coast_rule(&a), Some(VF_COAST));
        assert_eq!(loaded.spec.goal.position_tolerance_ft, GOAL_TOL_FT);
        assert_eq!(loaded.spec.goal.heading_tolerance_deg, GOAL_TOL_DEG);
        assert_eq!(loaded.spec.tolerance_s, Some(SOLVE_TOL));
        assert_eq!(INF, dp::InfinityRule::Strict);
        assert_eq!(loaded.spec.infinity.as_deref(), Some("strict"));
        assert_eq!(loaded.spec.reads_rule(&path).unwrap(), VF_READS);
        assert_eq!(loaded.spec.arrival_rule(&path).unwrap(), VF_ARRIVAL);
    }
}
