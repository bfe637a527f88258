//! Case Study III: the lateral/directional maneuver automaton (thesis 3.4,
//! Tables 3.12-3.13, A.11-A.12).
//!
//! The automaton has three trims at 50 ft/s (left turn, straight, right turn
//! at 20 deg/s) and zero-time switches: it is a Dubins car with
//! R = 143.24 ft, so the exact optimum of the nominal automaton to a pose is
//! the Dubins time (`models::dubins`). The thesis measures headings from
//! North, clockwise, with the waypoint's Delta-X East and Delta-Y North (this
//! reading puts its nominal times 5.2 % and 7.0 % above Dubins, the other
//! reading 7 % below one of them, which is impossible); vfguide uses x East,
//! y North and counter-clockwise headings, so East is heading 0 and the
//! thesis's right turn (trim 3, +20 deg/s clockwise) is our -20 deg/s.

use std::path::Path;

use automaton::Automaton;
use grid::{Axis, Grid, ValueTable};
use guidance::law::{Run, SimSettings};
use guidance::lookahead::LookaheadSettings;
use guidance::{CoastRule, Goal, MaProblem, ModeMap, Scenario, Strategy, ValueView};
use models::dubins::{min_time, Pose};
use plot::{DifferenceStyle, Field2, HeatmapStyle, TrajectoryStyle};

use super::{load, row, solve, Results};

const STUDY: &str = "lateral";

/// Grid over (x, y, psi) = vehicle pose relative to the goal pose, ft, ft, deg.
const X: (f64, f64, usize) = (-3000.0, 5000.0, 161); // 50 ft
const Y: (f64, f64, usize) = (-3000.0, 3000.0, 121); // 50 ft
const PSI_N: usize = 36; // 10 deg
/// Coasting time of one DP action and guidance decision period, s (50 ft).
const COAST_S: f64 = 1.0;
/// Goal: the straight trim within this distance and heading of the goal pose.
const GOAL_TOL_FT: f64 = 50.0;
const GOAL_TOL_DEG: f64 = 10.0;
const STRAIGHT: u32 = 2;
const SPEED: f64 = 50.0;
const TURN_RATE: f64 = 20.0;
/// Unreached corners in the DP, and how guidance reads the tables.
const INF: dp::InfinityRule = dp::InfinityRule::Renormalize { min_weight: 1e-6 };
/// The flown nominal time may exceed the exact-pose Dubins time by this
/// fraction (grid of 50 ft and 10 deg, 1 s coasting steps; the thesis's own
/// nominal times sit 5-7 % above it).
const NOMINAL_REL_TOL: f64 = 0.12;

struct Test {
    table: &'static str,
    case: &'static str,
    /// Waypoint relative to the start, ft: East, North. Start and goal head East.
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

fn grid() -> Result<Grid, String> {
    Grid::new(vec![
        Axis::uniform(X.0, X.1, X.2).map_err(|e| e.to_string())?.named("x [ft]"),
        Axis::uniform(Y.0, Y.1, Y.2).map_err(|e| e.to_string())?.named("y [ft]"),
        Axis::periodic(0.0, 360.0, PSI_N).map_err(|e| e.to_string())?.named("psi [deg]"),
    ])
    .map_err(|e| e.to_string())
}

fn goal_of(a: &Automaton) -> Result<Goal, String> {
    let q = a.trim_index(STRAIGHT).ok_or(format!("{} has no trim {STRAIGHT}", a.name()))?;
    Ok(Goal { trims: vec![q], position_tolerance: GOAL_TOL_FT, heading_tolerance_deg: GOAL_TOL_DEG })
}

pub fn run(res: &mut Results, with_figures: bool, fig_dir: &Path) -> Result<(), String> {
    let grid = grid()?;
    let nominal = load("lateral-nominal.toml")?;
    let rcfg = load("lateral-test1.toml")?;
    let mut sols = Vec::new();
    for (name, a) in [("lateral-nominal", &nominal), ("lateral-test1", &rcfg)] {
        let p = MaProblem::new(a, &grid, goal_of(a)?, CoastRule::Fixed(COAST_S), GOAL_TOL_FT);
        sols.push(solve(res, STUDY, name, &p, true, 1e-6, INF)?);
    }
    let nominal_problem = MaProblem::new(&nominal, &grid, goal_of(&nominal)?, CoastRule::Fixed(COAST_S), GOAL_TOL_FT);
    let usage = guidance::partition::primitive_usage(&nominal_problem, &sols[0]);
    let sim = SimSettings { max_time: 400.0, max_decisions: 100_000, record_all: true };
    let sc = Scenario {
        grid: &grid,
        nominal: &nominal,
        nominal_goal: goal_of(&nominal)?,
        nominal_vf: &sols[0].values,
        reconfigured: &rcfg,
        reconfigured_goal: goal_of(&rcfg)?,
        recalculated_vf: Some(&sols[1].values),
        period: COAST_S,
        sim,
        rule: INF,
        nominal_usage: Some(&usage),
    };
    let mut figure_runs = Vec::new();
    for t in &TESTS {
        let s0 = [-t.waypoint[0], -t.waypoint[1], 0.0];
        let fly = |s: Strategy| sc.fly(s, STRAIGHT, &s0).map_err(|e| e.to_string());
        let r_nom = fly(Strategy::Nominal)?;
        let r_rcf = fly(Strategy::Reconfigured)?;
        let r_rec = fly(Strategy::Recalculated)?;
        let r_la = fly(Strategy::Lookahead(LookaheadSettings { sample_period_s: COAST_S, ..Default::default() }))?;
        let r_lp =
            fly(Strategy::LookaheadPartition(LookaheadSettings { sample_period_s: COAST_S, ..Default::default() }))?;
        let dubins = min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(t.waypoint[0], t.waypoint[1], 0.0), SPEED, TURN_RATE);
        row(res, STUDY, t.table, t.case, "nominal", &r_nom, Some(t.thesis[0]), Some(dubins), 0.05);
        row(res, STUDY, t.table, t.case, "reconfigured", &r_rcf, Some(t.thesis[1]), None, 0.1);
        row(res, STUDY, t.table, t.case, "recalculated", &r_rec, Some(t.thesis[2]), None, 0.05);
        row(res, STUDY, t.table, t.case, "reconfigured-lookahead", &r_la, None, None, 0.1);
        row(res, STUDY, t.table, t.case, "reconfigured-lookahead-partition", &r_lp, None, None, 0.1);
        // Exact reference: the Dubins time to the goal pose. Reaching a ball of 50 ft / 10 deg
        // around it saves at most about 50 ft / 50 ft/s = 1 s.
        let ok = r_nom.time_to_goal().is_some_and(|x| x >= dubins - 1.0 && x <= dubins * (1.0 + NOMINAL_REL_TOL));
        res.assert(
            STUDY,
            &format!(
                "Table {} nominal within -1 s / +{:.0} % of the Dubins time {dubins:.2} s",
                t.table,
                NOMINAL_REL_TOL * 100.0
            ),
            ok,
            format!("{:?} at {:.3} s", r_nom.outcome, r_nom.time),
        );
        // Every run ends (goal or "no solution", never the time limit) and none beats the
        // nominal automaton's Dubins optimum (less the goal ball's 1 s). The greedy strategies
        // must reach the goal, as they do in the thesis; the look-aheads may still report no
        // solution (open: plans over free switches, docs/CASESTUDIES.md).
        for (name, r, must_reach) in [
            ("reconfigured", &r_rcf, true),
            ("recalculated", &r_rec, true),
            ("look-ahead", &r_la, false),
            ("partition look-ahead", &r_lp, false),
        ] {
            let ended = !matches!(r.outcome, guidance::Outcome::TimeLimit);
            let ok = ended && (!must_reach || r.reached()) && r.time_to_goal().is_none_or(|x| x >= dubins - 1.0);
            let what = if must_reach { "reaches the goal" } else { "reaches the goal or reports no solution" };
            res.assert(
                STUDY,
                &format!("Table {} {name}: {what}, not faster than the nominal Dubins optimum", t.table),
                ok,
                format!("{:?} at {:.3} s, Dubins {dubins:.3} s", r.outcome, r.time),
            );
        }
        figure_runs.push((t, [r_nom, r_rcf, r_rec, r_la, r_lp]));
    }
    if with_figures {
        figures(fig_dir, &nominal, &rcfg, &sols[0].values, &sols[1].values, &figure_runs)?;
    }
    res.report.push((
        STUDY.into(),
        format!(
            "Thesis Case Study III (section 3.4). Automata: fixtures/automata/lateral-nominal.toml (Table A.11) and \
             lateral-test1.toml (Table A.12, the right turn lost); headings counter-clockwise from East, so the thesis's \
             trim 3 (+20 deg/s, clockwise) is our -20 deg/s. Grid over the pose relative to the goal (x, y, psi) in \
             [{}, {}] x [{}, {}] ft x 360 deg, {} x {} x {PSI_N} points (50 ft, 50 ft, 10 deg); coasting step and \
             guidance period {COAST_S} s; goal: straight trim within {GOAL_TOL_FT} ft and {GOAL_TOL_DEG} deg. Start and \
             goal head East; the waypoint is Delta-X East, Delta-Y North of the start. The exact column is the Dubins \
             time to the goal pose (R = 143.24 ft); reaching the goal ball can be up to about 1 s faster. Figures: \
             target/casestudy/figures/lat-*.svg.",
            X.0, X.1, Y.0, Y.1, X.2, Y.2
        ),
    ));
    Ok(())
}

type FigureRun<'a> = (&'a Test, [Run; 5]);

fn field(view: &dyn Fn(f64, f64) -> f64, title: &str) -> Field2 {
    let x: Vec<f64> = (0..=160).map(|i| X.0 + 50.0 * i as f64).collect();
    let y: Vec<f64> = (0..=120).map(|i| Y.0 + 50.0 * i as f64).collect();
    Field2::from_fn(x, y, view).with_labels(
        title,
        "x = East offset from the goal [ft]",
        "y = North offset [ft]",
        "J [s]",
    )
}

fn figures(
    dir: &Path,
    nominal: &Automaton,
    rcfg: &Automaton,
    nv: &ValueTable,
    rv: &ValueTable,
    runs: &[FigureRun<'_>],
) -> Result<(), String> {
    let q = nominal.trim_index(STRAIGHT).expect("straight");
    let f = field(
        &|x, y| guidance::view::read(nv, INF, q, &[x, y, 0.0]),
        "Nominal lateral value function, straight trim, heading East (Fig. 3-36)",
    );
    super::figures::save(dir, "lat-vf-nominal", plot::heatmap(&f, &HeatmapStyle::default()))?;
    let qr = rcfg.trim_index(STRAIGHT).expect("straight");
    let map = ModeMap::between(nominal, rcfg);
    let view = ValueView::new(nv, &map).with_rule(INF);
    let fr = field(
        &|x, y| guidance::view::read(rv, INF, qr, &[x, y, 0.0]),
        "Recalculated value function without the right turn, straight trim, heading East (Fig. 3-38)",
    );
    let fnom = field(&|x, y| view.value(qr, &[x, y, 0.0]), "nominal");
    super::figures::save(dir, "lat-vf-test1", plot::heatmap(&fr, &HeatmapStyle::default()))?;
    super::figures::save(
        dir,
        "lat-diff-test1",
        plot::difference_map(
            &fnom,
            &fr,
            &DifferenceStyle {
                title: "Right turn lost: recalculated minus nominal, straight trim, heading East (Fig. 3-38)".into(),
                value_label: "J difference [s]".into(),
                ..Default::default()
            },
        ),
    )?;
    for (t, rs) in runs {
        let series = super::figures::plane_series(rs, t.waypoint);
        let style = TrajectoryStyle {
            title: format!(
                "Table {} {}: waypoint ({}, {}) ft, heading East",
                t.table, t.case, t.waypoint[0], t.waypoint[1]
            ),
            x_label: "East [ft]".into(),
            y_label: "North [ft]".into(),
            goal: Some((t.waypoint[0], t.waypoint[1])),
            tolerance: Some(GOAL_TOL_FT),
            equal_aspect: true,
            ..Default::default()
        };
        super::figures::save(dir, &format!("{}-traj", t.case), plot::trajectories(&series, &style))?;
    }
    Ok(())
}
