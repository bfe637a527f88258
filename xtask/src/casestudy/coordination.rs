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
//!   (dynamic programming) read at the relative pose; it is the optimum over
//!   every path, three-arc ones included.
//!
//! The exact column is the true Dubins optimum (`models::dubins::min_time`).

use std::time::Instant;

use grid::{Axis, Grid, ValueTable};
use guidance::{CoastRule, Goal, MaProblem};
use models::dubins::{min_time, shortest_csc, Pose};

use super::{load, solve, Results, Row};

const STUDY: &str = "coordination";
const SPEED: f64 = 393.7;
const TURN_RATE: f64 = 13.269;

/// Table of the planner's cost over the vehicle pose relative to the target.
const TAB_XY: (f64, f64, usize) = (-4000.0, 4000.0, 161); // 50 ft
const TAB_PSI: usize = 72; // 5 deg
/// Value-function grid (the DP needs room for 1700 ft turning circles).
const VF_XY: (f64, f64, usize) = (-6000.0, 6000.0, 121); // 100 ft
const VF_PSI: usize = 36; // 10 deg
/// DP coasting step, s (98 ft).
const COAST_S: f64 = 0.75;
/// Goal of the DP: the target pose within these tolerances.
const GOAL_TOL_FT: f64 = 100.0;
const GOAL_TOL_DEG: f64 = 10.0;
const INF: dp::InfinityRule = dp::InfinityRule::Renormalize { min_weight: 1e-6 };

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

pub fn run(res: &mut Results) -> Result<(), String> {
    // Eq. 4.1: the planner's cost, tabulated off-line.
    let t0 = Instant::now();
    let tab_grid = Grid::new(vec![
        Axis::uniform(TAB_XY.0, TAB_XY.1, TAB_XY.2).map_err(|e| e.to_string())?.named("x [ft]"),
        Axis::uniform(TAB_XY.0, TAB_XY.1, TAB_XY.2).map_err(|e| e.to_string())?.named("y [ft]"),
        Axis::periodic(0.0, 360.0, TAB_PSI).map_err(|e| e.to_string())?.named("psi [deg]"),
    ])
    .map_err(|e| e.to_string())?;
    let mut values = vec![0.0; tab_grid.len()];
    let mut c = [0.0; 3];
    for (k, v) in values.iter_mut().enumerate() {
        tab_grid.node_coords(k, &mut c);
        *v = planner(&c);
    }
    let table = ValueTable::new(tab_grid, 1, values).map_err(|e| e.to_string())?;
    eprintln!(
        "[casestudy]   coordination table: {} poses of the kinematic planner in {:.2} s",
        table.grid().len(),
        t0.elapsed().as_secs_f64()
    );

    // The guidance value function of the LOCAAS automaton: in progress (its values are still
    // 10-60 % off the Dubins optimum on affordable grids, docs/CASESTUDIES.md), so it runs only
    // when asked for with VFG_COORD_VF=1 and is not part of the default run or the fixture.
    let with_vf = std::env::var("VFG_COORD_VF").is_ok_and(|v| v == "1");
    let vf_part = if with_vf { Some(coordination_vf(res)?) } else { None };
    let mut worst_tab = 0.0f64;
    for (n, dpsi, dx, dy, kin_thesis, coord_thesis) in TRIALS {
        let case = format!("trial-{n}");
        let s = relative(dx, dy, dpsi);
        let exact = min_time(Pose::new(0.0, 0.0, 0.0), Pose::new(dx, dy, dpsi), SPEED, TURN_RATE);
        let kin = planner(&s);
        let tab = table.interpolate(0, &s);
        worst_tab = worst_tab.max((tab - kin).abs());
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
        if let Some((values, straight)) = &vf_part {
            let vf = guidance::view::read(values, INF, *straight, &s);
            numeric_row(
                res,
                &case,
                "coordination-vf",
                vf,
                coord_thesis,
                exact,
                format!("guidance value function of the LOCAAS automaton{note}"),
            );
            // The value function is the optimum over all paths into the goal ball: not much below
            // the exact-pose optimum, and within the grid's error above it.
            res.assert(
                STUDY,
                &format!(
                    "Table 4.2 trial {n}: value function within -0.3 s / +5 % of the exact Dubins time {exact:.3} s"
                ),
                vf >= exact - 0.3 && vf <= exact * 1.05,
                format!("{vf:.4} s"),
            );
        }
    }
    res.assert(
        STUDY,
        "Table 4.2: the tabulated coordination function stays within 1 s of the planner (thesis: 0.636 s worst)",
        worst_tab <= 1.0,
        format!("worst difference {worst_tab:.3} s"),
    );
    res.report.push((STUDY.into(), report_text(with_vf)));
    Ok(())
}

/// The LOCAAS guidance value function and its straight trim.
fn coordination_vf(res: &mut Results) -> Result<(ValueTable, usize), String> {
    let a = load("locaas.toml")?;
    // developer override for grid studies: VFG_COORD="tol_ft,tol_deg,n_xy,n_psi,coast_s,half_width_ft"
    let o: Vec<f64> = std::env::var("VFG_COORD")
        .map(|v| v.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_default();
    let (tol_ft, tol_deg, n_xy, n_psi, coast_s, half) = if o.len() == 6 {
        (o[0], o[1], o[2] as usize, o[3] as usize, o[4], o[5])
    } else {
        (GOAL_TOL_FT, GOAL_TOL_DEG, VF_XY.2, VF_PSI, COAST_S, VF_XY.1)
    };
    let vf_grid = Grid::new(vec![
        Axis::uniform(-half, half, n_xy).map_err(|e| e.to_string())?.named("x [ft]"),
        Axis::uniform(-half, half, n_xy).map_err(|e| e.to_string())?.named("y [ft]"),
        Axis::periodic(0.0, 360.0, n_psi).map_err(|e| e.to_string())?.named("psi [deg]"),
    ])
    .map_err(|e| e.to_string())?;
    let straight = a.trim_index(1).ok_or("locaas.toml has no trim 1")?;
    let goal = Goal { trims: vec![straight], position_tolerance: tol_ft, heading_tolerance_deg: tol_deg };
    let p = MaProblem::new(&a, &vf_grid, goal, CoastRule::Fixed(coast_s), tol_ft);
    let sol = solve(res, STUDY, "locaas", &p, true, 1e-6, INF)?;
    Ok((sol.values, straight))
}

fn report_text(with_vf: bool) -> String {
    format!(
            "Thesis section 4.5, Table 4.2. LOCAAS automaton (Table 4.1, fixtures/automata/locaas.toml): 393.7 ft/s, \
             13.269 deg/s, R = {:.1} ft, instantaneous switches. Vehicle at the origin heading +x, target at (dx, dy) \
             approached with heading dpsi (counter-clockwise). `kinematic`: the shortest turn-straight-turn path \
             (the AFRL planner; it reproduces the thesis's column to 0.002 s, trial 27 with dx = +2500); \
             `coordination`: the planner's cost tabulated on {} x {} x {TAB_PSI} relative poses (50 ft, 5 deg) and \
             interpolated (Eq. 4.1); `coordination-vf` (only with VFG_COORD_VF=1, {}): the guidance value function of the automaton ({} x {} x \
             {VF_PSI} grid, coasting {COAST_S} s, goal within {GOAL_TOL_FT} ft and {GOAL_TOL_DEG} deg). \
             Exact: the true Dubins optimum, shorter than the planner where a three-arc path wins (trials 4, 7, 13, 29).",
            radius(),
            TAB_XY.2,
            TAB_XY.2,
            if with_vf { "run" } else { "not run" },
            VF_XY.2,
            VF_XY.2
    )
}
