//! Case Study I: the double integrator (thesis 3.2, Tables 3.1-3.6, A.1-A.4).

use std::path::Path;

use automaton::{Automaton, Trim};
use dp::{InfinityRule, NO_ACTION};
use grid::{Axis, Grid, ValueTable};
use guidance::law::{decide, simulate, Decision, Reader, Run, SimSettings};
use guidance::lookahead::LookaheadSettings;
use guidance::{CoastRule, Goal, MaProblem, Scenario, Strategy};
use models::di::{ma_oracle, min_time, min_time_with_vmin, ContinuousDi};
use nalgebra::DMatrix;

use super::figures;
use super::{ends_not_faster, fly_all, load, row, solve, within, InItem, Results, StudyError};

const STUDY: &str = "double-integrator";

/// Continuous-model settings (documented in docs/CASESTUDIES.md).
/// Axes refined geometrically at the goal: spacing `inner` next to 0,
/// growing by `ratio` per cell up to `max`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CtGrid {
    inner1: f64,
    max1: f64,
    inner2: f64,
    max2: f64,
    ratio: f64,
    /// DP time step, s.
    step: f64,
}

const CT_COARSE: CtGrid = CtGrid { inner1: 0.05, max1: 0.5, inner2: 0.025, max2: 0.25, ratio: 1.15, step: 0.1 };
pub(crate) const CT_FINE: CtGrid =
    CtGrid { inner1: 0.01, max1: 0.1, inner2: 0.005, max2: 0.05, ratio: 1.15, step: 0.05 };

fn ct_grid(default: CtGrid, var: &str) -> CtGrid {
    // developer override for grid studies: VAR="inner1,max1,inner2,max2,ratio,step" (crate::overrides)
    let Some(v) = crate::overrides::var(var) else { return default };
    let p: Vec<f64> = v.split(',').filter_map(|x| x.trim().parse().ok()).collect();
    if p.len() != 6 {
        return default;
    }
    CtGrid { inner1: p[0], max1: p[1], inner2: p[2], max2: p[3], ratio: p[4], step: p[5] }
}
/// Domain of the continuous model: x1 in [-X1, X1] ft, x2 in [-X2, X2] ft/s.
const X1: f64 = 30.0;
const X2: f64 = 6.0;
/// Guidance decision period of the continuous model, s.
const CT_PERIOD: f64 = 0.01;
/// Unreached nodes in the continuous DP: a step moves less than a cell.
pub(crate) const CT_INF: InfinityRule = InfinityRule::Renormalize { min_weight: 1e-6 };
/// Goal ball radius (thesis 3.2.2).
const CT_GOAL: f64 = 0.1;

/// Unreached nodes in the MA DP (robust to grids on which no maneuver lands
/// exactly on a node; identical values where both rules converge).
pub(crate) const MA_INF: InfinityRule = InfinityRule::Renormalize { min_weight: 1e-6 };
/// MA grid: x in [-20, 20] ft, uniform.
pub(crate) const MA_NODES: usize = 4001;
pub(crate) const MA_X: f64 = 20.0;
/// MA guidance decision period (coasting step of Eq. 2.2), s.
const MA_PERIOD: f64 = 0.001;
/// MA goal tolerance in position, ft.
pub(crate) const MA_TOL: f64 = 0.01;

pub(crate) fn ct_problem(g: &CtGrid, amin: f64, amax: f64, vmin: Option<f64>) -> ContinuousDi {
    let grid = Grid::new(vec![
        Axis::geometric_capped(0.0, g.inner1, g.ratio, g.max1, X1).expect("valid").named("x1 [ft]"),
        Axis::geometric_capped(0.0, g.inner2, g.ratio, g.max2, X2).expect("valid").named("x2 [ft/s]"),
    ])
    .expect("valid grid");
    ContinuousDi { grid, accel_min: amin, accel_max: amax, step: g.step, goal_radius: CT_GOAL, v_min: vmin }
}

fn ct_sim_settings() -> SimSettings {
    SimSettings { max_time: 200.0, max_decisions: 100_000, record_all: true }
}

/// Fly the continuous model: guidance sees `guide` (the flown dynamics at
/// the decision period) and `values`.
fn ct_fly(guide: &ContinuousDi, values: &ValueTable) -> Run {
    let g = guide.clone();
    simulate(
        |m, s, _| decide(guide, values, m, s),
        move |_, s| g.in_goal(s),
        0,
        &[5.0, 3.0],
        u32::MAX - 1,
        &ct_sim_settings(),
    )
}

/// Fly with the first change of command delayed by `delay` s (Fig. 3-9).
fn ct_fly_delayed(guide: &ContinuousDi, values: &ValueTable, delay: f64) -> Run {
    let g = guide.clone();
    let mut current: Option<u32> = None;
    let mut switched = false;
    let mut hold_until = f64::NEG_INFINITY;
    simulate(
        |m, s, t| {
            let d = decide(guide, values, m, s)?;
            let label = match current {
                Some(c) if c != d.label && !switched => {
                    switched = true;
                    hold_until = t + delay;
                    c
                }
                Some(c) if t < hold_until => c,
                _ => d.label,
            };
            current = Some(label);
            let u = if label == models::di::U_MIN { guide.accel_min } else { guide.accel_max };
            let to = guide.flow(s, u, guide.step);
            let mut to_state = [0.0; guidance::law::MAX_STATE];
            to_state[..2].copy_from_slice(&to);
            Some(Decision {
                label,
                cost: guide.step,
                duration: guide.step,
                to_mode: 0,
                to_state,
                dim: 2,
                score: d.score,
            })
        },
        move |_, s| g.in_goal(s),
        0,
        &[5.0, 3.0],
        u32::MAX - 1,
        &ct_sim_settings(),
    )
}

/// LQR u = -H x saturated at |u| <= 1, RK4 at 1 ms, to the goal ball.
fn lqr_fly(h: &DMatrix<f64>) -> Run {
    let f = |x: [f64; 2]| -> [f64; 2] {
        let u = (-(h[(0, 0)] * x[0] + h[(0, 1)] * x[1])).clamp(-1.0, 1.0);
        [x[1], u]
    };
    let dt = 0.001;
    let mut x = [5.0, 3.0];
    let mut t = 0.0;
    let mut samples = Vec::new();
    let mut k = 0usize;
    while t < 200.0 {
        if k.is_multiple_of(10) {
            samples.push(guidance::Sample { t, mode: 0, state: x.to_vec(), label: 0 });
        }
        if x[0].hypot(x[1]) <= CT_GOAL {
            samples.push(guidance::Sample { t, mode: 0, state: x.to_vec(), label: NO_ACTION });
            return Run { outcome: guidance::Outcome::Reached, time: t, cost: t, decisions: k, samples };
        }
        let k1 = f(x);
        let k2 = f([x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]]);
        let k3 = f([x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]]);
        let k4 = f([x[0] + dt * k3[0], x[1] + dt * k3[1]]);
        x = [
            x[0] + dt / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            x[1] + dt / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ];
        t += dt;
        k += 1;
    }
    Run { outcome: guidance::Outcome::TimeLimit, time: t, cost: t, decisions: k, samples }
}

pub fn run(res: &mut Results, with_figures: bool, fig_dir: &Path) -> Result<(), StudyError> {
    continuous(res, with_figures, fig_dir)?;
    maneuver_automaton(res, with_figures, fig_dir)?;
    let axes = |g: &CtGrid| {
        let p = ct_problem(g, -1.0, 1.0, None);
        let a = p.grid.axes();
        format!(
            "{} x {} points (spacing {} to {} ft in x1, {} to {} ft/s in x2, DP step {} s)",
            a[0].len(),
            a[1].len(),
            g.inner1,
            g.max1,
            g.inner2,
            g.max2,
            g.step
        )
    };
    res.report.push((
        STUDY.into(),
        format!(
            "Thesis Case Study I (section 3.2). **Continuous model**: grid over (x1 [ft], x2 [ft/s]) in \
             [-{X1}, {X1}] x [-{X2}, {X2}], refined geometrically at the goal: coarse {}, fine {}; bang-bang \
             actions; goal ball of radius {CT_GOAL}; guidance period {CT_PERIOD} s. Tables 3.1 and 3.2 fly the \
             fine grid; section 3.2.3 compares coarse, fine and LQR (\"3.2.3\" is a section, the thesis has no \
             table there). Times are to the goal ball; the exact column is the closed-form time to the origin, \
             which is about 0.1 s longer. **MA model** (Tables A.1-A.4 from fixtures/automata): grid of \
             {MA_NODES} points over [-{MA_X}, {MA_X}] ft, coasting exactly from node to node in the DP, \
             guidance period {MA_PERIOD} s, goal tolerance {MA_TOL} ft; the exact column is the enumeration \
             oracle (coasting in closed form). Figures: target/casestudy/figures/di-*.svg (and .png).",
            axes(&ct_grid(CT_COARSE, crate::overrides::VFG_CT_COARSE)),
            axes(&ct_grid(CT_FINE, crate::overrides::VFG_CT_FINE))
        ),
    ));
    Ok(())
}

fn continuous(res: &mut Results, with_figures: bool, fig_dir: &Path) -> Result<(), StudyError> {
    // LQR gain (thesis 3.2.2): K = [[sqrt3, 1], [1, sqrt3]]
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let (k, h) = models::lqr::care(&a, &b, &DMatrix::identity(2, 2), &DMatrix::identity(1, 1))
        .in_item(STUDY, "LQR Riccati solution")?;
    let s3 = 3f64.sqrt();
    let kerr = (&k - DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3])).norm();
    res.assert(
        STUDY,
        "LQR Riccati solution K = [[sqrt3, 1], [1, sqrt3]]",
        kerr < 1e-9,
        format!("||K - K_exact|| = {kerr:.1e}"),
    );

    let coarse = ct_grid(CT_COARSE, crate::overrides::VFG_CT_COARSE);
    let fine = ct_grid(CT_FINE, crate::overrides::VFG_CT_FINE);
    let nominal_c = ct_problem(&coarse, -1.0, 1.0, None);
    let nominal_f = ct_problem(&fine, -1.0, 1.0, None);
    // the reconfiguration tests fly the fine-grid value functions
    let test1 = ct_problem(&fine, -1.0, 1.0, Some(-2.0));
    let test2 = ct_problem(&fine, -0.25, 0.5, None);
    let vf_c = solve(res, STUDY, "ct-nominal-coarse", &nominal_c, true, 1e-6, CT_INF)?;
    let vf_f = solve(res, STUDY, "ct-nominal-fine", &nominal_f, true, 1e-6, CT_INF)?;
    let vf_1 = solve(res, STUDY, "ct-test1-recalculated", &test1, true, 1e-6, CT_INF)?;
    let vf_2 = solve(res, STUDY, "ct-test2-recalculated", &test2, true, 1e-6, CT_INF)?;

    let exact_nom = min_time(5.0, 3.0, -1.0, 1.0);
    if std::env::var("VFG_DEBUG").is_ok() {
        for (n, v) in [("coarse", &vf_c.values), ("fine", &vf_f.values)] {
            for p in [[5.0, 3.0], [2.0, -2.0], [0.5, -1.0], [0.125, -0.5], [0.0, 0.3], [-3.0, 0.0]] {
                eprintln!("J_{n}({p:?}) = {:.4}  exact {:.4}", v.interpolate(0, &p), min_time(p[0], p[1], -1.0, 1.0));
            }
        }
    }
    let exact_1 = min_time_with_vmin(5.0, 3.0, -1.0, 1.0, -2.0);
    let exact_2 = min_time(5.0, 3.0, -0.25, 0.5);

    // 3.2.2-3.2.3: coarse vs fine vs LQR
    let run_c = ct_fly(&nominal_c.with_step(CT_PERIOD), &vf_c.values);
    let run_f = ct_fly(&nominal_f.with_step(CT_PERIOD), &vf_f.values);
    let run_lqr = lqr_fly(&h);
    let run_delay = ct_fly_delayed(&nominal_f.with_step(CT_PERIOD), &vf_f.values, 0.5);
    row(res, STUDY, "3.2.3", "ct-coarse-vs-fine-vs-lqr", "nominal", &run_c, Some(9.2), Some(exact_nom), 0.02);
    row(res, STUDY, "3.2.3", "ct-coarse-vs-fine-vs-lqr", "nominal-fine", &run_f, Some(9.1), Some(exact_nom), 0.02);
    row(res, STUDY, "3.2.3", "ct-coarse-vs-fine-vs-lqr", "lqr", &run_lqr, Some(9.9), None, 0.005);
    row(res, STUDY, "3.2.3", "ct-delayed-command", "nominal-fine-delayed", &run_delay, None, None, 0.05);
    within(res, STUDY, "continuous nominal (fine) within 2 % of 9.165 s", run_f.time_to_goal(), exact_nom, 0.02, true);
    res.assert(
        STUDY,
        "delayed command still reaches the goal (Fig. 3-9)",
        run_delay.reached(),
        format!("{:?} at {:.3} s", run_delay.outcome, run_delay.time),
    );

    // Table 3.1: velocity restriction v >= -2 ft/s
    let run1_n = run_f.clone();
    let run1_r = ct_fly(&test1.with_step(CT_PERIOD), &vf_f.values);
    let run1_c = ct_fly(&test1.with_step(CT_PERIOD), &vf_1.values);
    row(res, STUDY, "3.1", "ct-test1-velocity-limit", "nominal", &run1_n, Some(9.19), Some(exact_nom), 0.02);
    row(res, STUDY, "3.1", "ct-test1-velocity-limit", "reconfigured", &run1_r, Some(9.93), None, 0.05);
    row(res, STUDY, "3.1", "ct-test1-velocity-limit", "recalculated", &run1_c, Some(9.83), Some(exact_1), 0.02);
    within(
        res,
        STUDY,
        "continuous test 1 recalculated within 3 % of 9.75 s",
        run1_c.time_to_goal(),
        exact_1,
        0.03,
        true,
    );
    // Table 3.2: command limits -0.25 / 0.5 ft/s^2
    let run2_r = ct_fly(&test2.with_step(CT_PERIOD), &vf_f.values);
    let run2_c = ct_fly(&test2.with_step(CT_PERIOD), &vf_2.values);
    row(res, STUDY, "3.2", "ct-test2-command-limits", "nominal", &run_f, Some(9.19), Some(exact_nom), 0.02);
    row(res, STUDY, "3.2", "ct-test2-command-limits", "reconfigured", &run2_r, Some(47.31), None, 0.1);
    row(res, STUDY, "3.2", "ct-test2-command-limits", "recalculated", &run2_c, Some(28.83), Some(exact_2), 0.05);
    within(
        res,
        STUDY,
        "continuous test 2 recalculated within 3 % of the exact optimum",
        run2_c.time_to_goal(),
        exact_2,
        0.03,
        true,
    );
    for (name, r, exact) in [("test 1", &run1_r, exact_1), ("test 2", &run2_r, exact_2)] {
        let ok = r.reached() && r.time >= exact * 0.98;
        res.assert(
            STUDY,
            &format!("continuous {name} reconfigured reaches the goal and is not faster than the exact optimum (grid error 2 %)"),
            ok,
            format!("{:?} at {:.3} s, exact optimum {exact:.3} s", r.outcome, r.time),
        );
    }

    if with_figures {
        figures::ct_figures(
            fig_dir,
            &vf_c.values,
            &vf_f.values,
            &vf_1.values,
            &vf_2.values,
            &[("coarse grid", &run_c), ("fine grid", &run_f), ("LQR", &run_lqr)],
            &[("fine grid", &run_f), ("fine grid, delayed command", &run_delay)],
            &[("nominal", &run1_n), ("reconfigured", &run1_r), ("recalculated", &run1_c)],
            &[("nominal", &run_f), ("reconfigured", &run2_r), ("recalculated", &run2_c)],
            CT_INF,
        )?;
    }
    Ok(())
}

/// The index of `a`'s trim at rest (the goal trim).
pub(crate) fn zero_trim(a: &Automaton) -> Result<usize, StudyError> {
    a.matching_trim(&Trim::new(0, 0.0))
        .ok_or_else(|| StudyError::item(STUDY, "goal trim", format!("{} has no v = 0 trim", a.name())))
}

fn velocity_trim(a: &Automaton, v: f64) -> Result<u32, StudyError> {
    let q = a
        .matching_trim(&Trim::new(0, v))
        .ok_or_else(|| StudyError::item(STUDY, "start trim", format!("{} has no trim at {v} ft/s", a.name())))?;
    Ok(a.trims()[q].id)
}

pub(crate) fn dp_problem<'a>(a: &'a Automaton, grid: &'a Grid, g: &Goal) -> MaProblem<'a> {
    MaProblem::new(a, grid, Goal { position_tolerance: 0.0, ..g.clone() }, CoastRule::ToNextNode, 0.0)
}

/// The problem guidance flies on `a`: coasting steps of the guidance period
/// (the DP coasts from node to node), the goal set of `g`.
fn flight_problem<'a>(a: &'a Automaton, grid: &'a Grid, g: &Goal) -> MaProblem<'a> {
    MaProblem::new(a, grid, g.clone(), CoastRule::Fixed(MA_PERIOD), 0.0)
}

pub(crate) fn ma_goal(a: &Automaton) -> Result<Goal, StudyError> {
    Ok(Goal { trims: vec![zero_trim(a)?], position_tolerance: MA_TOL, heading_tolerance_deg: 0.0 })
}

/// One reconfiguration test of the MA model (Tables 3.3-3.5).
struct MaTest {
    table: &'static str,
    case: &'static str,
    /// The reconfigured automaton (fixtures/automata).
    spec: &'static str,
    /// Start velocity, ft/s, and position, ft.
    v0: f64,
    x0: f64,
    /// Thesis: nominal, reconfigured, recalculated, s.
    thesis: [f64; 3],
}

const MA_TESTS: [MaTest; 3] = [
    MaTest {
        table: "3.3",
        case: "ma-test1-trim-removal",
        spec: "di-test1-trim-removal.toml",
        v0: 3.0,
        x0: 5.0,
        thesis: [9.1667, 15.2228, 13.5],
    },
    MaTest {
        table: "3.4",
        case: "ma-test2-trim-addition",
        spec: "di-test2-trim-addition.toml",
        v0: 3.0,
        x0: 8.0,
        thesis: [10.1667, 10.1667, 10.0732],
    },
    MaTest {
        table: "3.5",
        case: "ma-test3-accel-limits",
        spec: "di-test3-accel-limits.toml",
        v0: 1.0,
        x0: 1.0,
        thesis: [3.5, 83.0845, 5.5],
    },
];

/// The strategies flown in every MA test, in the order of [`MaRuns`].
const MA_STRATEGIES: [Strategy; 4] = [
    Strategy::Nominal,
    Strategy::Reconfigured,
    Strategy::Recalculated,
    Strategy::Lookahead(LookaheadSettings::DEFAULT),
];

/// Nominal, reconfigured, recalculated and look-ahead runs of one test.
type MaRuns = [Run; 4];

fn maneuver_automaton(res: &mut Results, with_figures: bool, fig_dir: &Path) -> Result<(), StudyError> {
    let axis = Axis::uniform(-MA_X, MA_X, MA_NODES).in_item(STUDY, "MA grid")?;
    let grid = Grid::new(vec![axis.named("x [ft]")]).in_item(STUDY, "MA grid")?;
    let nominal = load("di-nominal.toml")?;
    let nominal_goal = ma_goal(&nominal)?;
    let nominal_sol =
        solve(res, STUDY, "ma-nominal", &dp_problem(&nominal, &grid, &nominal_goal), false, 1e-7, MA_INF)?;
    let nominal_flight = flight_problem(&nominal, &grid, &nominal_goal);
    let sim = SimSettings { max_time: 300.0, max_decisions: 2_000_000, record_all: false };
    let mut traj_sets = Vec::new();
    let mut recalcs = Vec::new();
    for t in &MA_TESTS {
        let rcfg = load(t.spec)?;
        let rg = ma_goal(&rcfg)?;
        let rsol = solve(
            res,
            STUDY,
            &format!("{}-recalculated", t.case),
            &dp_problem(&rcfg, &grid, &rg),
            false,
            1e-7,
            MA_INF,
        )?;
        let rflight = flight_problem(&rcfg, &grid, &rg);
        let sc = Scenario {
            nominal: &nominal_flight,
            nominal_vf: Reader { table: &nominal_sol.values, rule: MA_INF },
            reconfigured: &rflight,
            recalculated_vf: Some(Reader { table: &rsol.values, rule: MA_INF }),
            sim,
            nominal_usage: None,
        };
        let start = velocity_trim(&nominal, t.v0)?;
        let runs = fly_all(STUDY, &sc, MA_STRATEGIES, start, &[t.x0])?.map(|f| f.run);
        ma_checks(res, &nominal, &rcfg, t, start, &runs)?;
        traj_sets.push((t.case.to_string(), rcfg.clone(), runs.to_vec()));
        recalcs.push((t.case.to_string(), rcfg.clone(), rsol));
    }
    if with_figures {
        figures::ma_figures(fig_dir, &nominal, &nominal_goal, &nominal_sol, &recalcs, &traj_sets, MA_INF)?;
    }
    Ok(())
}

/// The rows and exact-reference checks of one MA test.
fn ma_checks(
    res: &mut Results,
    nominal: &Automaton,
    rcfg: &Automaton,
    t: &MaTest,
    start: u32,
    runs: &MaRuns,
) -> Result<(), StudyError> {
    let [r_nom, r_rcf, r_rec, r_la] = runs;
    let (table, case, thesis) = (t.table, t.case, &t.thesis);
    let nstart = nominal.trim_index(start).expect("start");
    let exact_nom = ma_oracle(nominal, nstart, t.x0, zero_trim(nominal)?, 3, -MA_X, MA_X).0;
    let rstart = rcfg
        .matching_trim(&nominal.trims()[nstart])
        .ok_or_else(|| StudyError::item(STUDY, case, format!("{} has no start trim", rcfg.name())))?;
    let rgoal = zero_trim(rcfg)?;
    let exact_rec = ma_oracle(rcfg, rstart, t.x0, rgoal, 3, -MA_X, MA_X).0;
    // Exact time to the goal *set* (|x| <= MA_TOL): for a fixed primitive sequence the
    // coasting time is linear in the goal offset, so the minimum over the tolerance interval
    // is at one of its ends (or the centre).
    let exact_rec_set = [-MA_TOL, 0.0, MA_TOL]
        .iter()
        .map(|&off| ma_oracle(rcfg, rstart, t.x0 - off, rgoal, 3, -MA_X, MA_X).0)
        .fold(f64::INFINITY, f64::min);
    row(res, STUDY, table, case, "nominal", r_nom, Some(thesis[0]), Some(exact_nom), 0.002);
    row(res, STUDY, table, case, "reconfigured", r_rcf, Some(thesis[1]), None, 0.01);
    row(res, STUDY, table, case, "recalculated", r_rec, Some(thesis[2]), Some(exact_rec), 0.002);
    let la_table = if table == "3.5" { "3.6" } else { table };
    let la_thesis = if table == "3.5" { Some(5.5) } else { None };
    row(res, STUDY, la_table, case, "reconfigured-lookahead", r_la, la_thesis, Some(exact_rec), 0.01);
    let checks =
        [("nominal", "the exact optimum", r_nom, exact_nom), ("recalculated", "the exact optimum", r_rec, exact_rec)];
    for (what, of, r, exact) in checks {
        within(
            res,
            STUDY,
            &format!("Table {table} {what} within 0.01 s of {of}"),
            r.time_to_goal(),
            exact,
            0.01,
            false,
        );
    }
    let checks = [("nominal", r_nom, thesis[0]), ("recalculated", r_rec, thesis[2])];
    for (what, r, th) in checks {
        let name = format!("Table {table} {what} within 0.01 s of the thesis ({th})");
        within(res, STUDY, &name, r.time_to_goal(), th, 0.01, false);
    }
    if table == "3.5" {
        within(res, STUDY, "Table 3.6 look-ahead within 0.01 s of 5.5 s", r_la.time_to_goal(), 5.5, 0.01, false);
    }
    for (name, r) in [("reconfigured", r_rcf), ("look-ahead", r_la)] {
        ends_not_faster(
            res,
            STUDY,
            &format!("Table {table} {name}: reaches the goal or reports no solution, never faster than the exact time to the goal set"),
            r,
            Some(exact_rec_set),
            1e-9,
            format!(
                "{:?} at {:.4} s; recalculated optimum {exact_rec:.4} s to the goal, {exact_rec_set:.4} s to the \
                 {MA_TOL} ft goal set",
                r.outcome, r.time
            ),
        );
    }
    Ok(())
}
