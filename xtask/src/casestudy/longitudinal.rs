//! Case Study II: the longitudinal maneuver automaton (thesis 3.3,
//! Tables 3.7-3.11, A.5-A.10).
//!
//! The automata are the generated fixtures `fixtures/automata/longitudinal-*.toml`
//! (LP-synthesised from `examples/longitudinal-model.toml`, see
//! `cargo xtask fixtures`). The thesis's model numbers are not printed, so the
//! times here are this model's; the exact column is the enumeration oracle
//! `models::longitudinal::ma_oracle` on the same automaton.

use std::path::Path;

use automaton::Automaton;
use dp::usage::Usage;
use grid::{Axis, Grid, ValueTable};
use guidance::law::{Reader, Run, SimSettings};
use guidance::{CoastRule, Goal, MaProblem, ModeMap, Scenario, Strategy, ValueView};
use models::longitudinal::ma_oracle;
use plot::{DifferenceStyle, Field2, HeatmapStyle, TrajectoryStyle};

use super::{ends_not_faster, fly_all, load, row, solve, within, InItem, Results, StudyError};

pub(crate) const STUDY: &str = "longitudinal";

/// Grid over (dx, dz) = vehicle minus waypoint, ft.
const DX: (f64, f64, usize) = (-16000.0, 1000.0, 681); // 25 ft
const DZ: (f64, f64, usize) = (-1500.0, 1500.0, 301); // 10 ft
/// Coasting time of one DP action, s (150-250 ft, 6-10 dx cells).
const COAST_S: f64 = 0.5;
/// Goal: trim 4 (300 ft/s level) within this distance of the waypoint, ft.
const GOAL_TOL: f64 = 100.0;
pub(crate) const GOAL_TRIM: u32 = 4;
pub(crate) const START_TRIM: u32 = 4;
/// The 15-trim automaton (examples/longitudinal-15-model.toml): its level
/// 300 ft/s trim is the goal and the start.
const LEVEL_300_15: u32 = 6;
/// Depth of the oracle's enumeration for the 15-trim automaton (14
/// maneuvers out of every trim: depth 5 would be 14^5 sequences per start).
const ORACLE_DEPTH_15: usize = 4;
/// Guidance decision period (coasting step of Eq. 2.2), s: the DP's coasting
/// step, so guidance offers the options the DP priced.
pub(crate) const PERIOD: f64 = COAST_S;
/// Unreached corners in the DP, and how guidance reads the tables (the same
/// rule): strict. Time-optimal climbs ride the edge of the reachable set;
/// renormalised reading lets that edge creep outwards by up to a cell, and
/// guidance then flies into states from which the goal cannot be reached.
pub(crate) const INF: dp::InfinityRule = dp::InfinityRule::Strict;
/// Depth of the oracle's sequence enumeration (maneuvers).
const ORACLE_DEPTH: usize = 5;
/// The DP's value at the start may differ from the oracle by this fraction
/// (interpolation on a 25 ft x 10 ft grid, 0.5 s coasting steps).
const VF_REL_TOL: f64 = 0.03;

/// The study's grid (dx, dz).
pub(crate) fn grid() -> Result<Grid, StudyError> {
    Grid::new(vec![
        Axis::uniform(DX.0, DX.1, DX.2).in_item(STUDY, "grid")?.named("dx [ft]"),
        Axis::uniform(DZ.0, DZ.1, DZ.2).in_item(STUDY, "grid")?.named("dz [ft]"),
    ])
    .in_item(STUDY, "grid")
}

/// The goal trim of `a` is missing.
fn no_trim(a: &Automaton, trim: u32) -> StudyError {
    StudyError::item(STUDY, "goal trim", format!("{} has no trim {trim}", a.name()))
}

fn goal_of(a: &Automaton) -> Result<Goal, StudyError> {
    let q = a.trim_index(GOAL_TRIM).ok_or_else(|| no_trim(a, GOAL_TRIM))?;
    Ok(Goal { trims: vec![q], position_tolerance: GOAL_TOL, heading_tolerance_deg: 0.0 })
}

/// The DP problem of `a` on `grid`.
pub(crate) fn problem<'a>(a: &'a Automaton, grid: &'a Grid) -> Result<MaProblem<'a>, StudyError> {
    Ok(MaProblem::new(a, grid, goal_of(a)?, CoastRule::Fixed(COAST_S), GOAL_TOL))
}

struct Test {
    table: &'static str,
    case: &'static str,
    nominal: &'static str,
    reconfigured: &'static str,
    /// Waypoint ahead and above the vehicle, ft.
    waypoint: [f64; 2],
    /// Thesis: nominal, reconfigured (None = "No Solution"), recalculated.
    thesis: [Option<f64>; 3],
}

const TESTS: [Test; 5] = [
    Test {
        table: "3.7",
        case: "long-test1-part1a-core-trim",
        nominal: "longitudinal-nominal.toml",
        reconfigured: "longitudinal-test1-part1.toml",
        waypoint: [14000.0, 800.0],
        thesis: [Some(32.26), Some(33.37), Some(33.37)],
    },
    Test {
        table: "3.8",
        case: "long-test1-part1b-core-trim",
        nominal: "longitudinal-nominal.toml",
        reconfigured: "longitudinal-test1-part1.toml",
        waypoint: [14000.0, 1000.0],
        thesis: [Some(33.47), None, Some(34.71)],
    },
    Test {
        table: "3.9",
        case: "long-test1-part2-performance-trim",
        nominal: "longitudinal-nominal.toml",
        reconfigured: "longitudinal-test1-part2.toml",
        waypoint: [14000.0, 1000.0],
        thesis: [Some(33.47), Some(37.35), Some(36.45)],
    },
    Test {
        table: "3.10",
        case: "long-test2-maneuver-removal",
        nominal: "longitudinal-nominal.toml",
        reconfigured: "longitudinal-test2.toml",
        waypoint: [14000.0, 1000.0],
        thesis: [Some(33.47), Some(37.54), Some(35.83)],
    },
    Test {
        table: "3.11",
        case: "long-test3-maneuver-addition",
        nominal: "longitudinal-test2.toml",
        reconfigured: "longitudinal-test3.toml",
        waypoint: [14000.0, 1000.0],
        thesis: [Some(35.83), Some(34.71), Some(34.71)],
    },
];

/// Developer override for setting studies: `VFG_LONG="min_weight,period_s"`
/// (min_weight 1 = strict; `crate::overrides`).
fn settings() -> (dp::InfinityRule, f64) {
    let Some(v) = crate::overrides::var(crate::overrides::VFG_LONG) else { return (INF, PERIOD) };
    let p: Vec<f64> = v.split(',').filter_map(|x| x.trim().parse().ok()).collect();
    if p.len() != 2 {
        return (INF, PERIOD);
    }
    let rule = if p[0] >= 1.0 { dp::InfinityRule::Strict } else { dp::InfinityRule::Renormalize { min_weight: p[0] } };
    eprintln!("[casestudy]   VFG_LONG: {rule:?}, period {} s", p[1]);
    (rule, p[1])
}

/// The automata of the study, one value function each (Test 3's nominal is Test 2's automaton).
const FILES: [&str; 5] = [
    "longitudinal-nominal.toml",
    "longitudinal-test1-part1.toml",
    "longitudinal-test1-part2.toml",
    "longitudinal-test2.toml",
    "longitudinal-test3.toml",
];

/// The runs of every test: [`Strategy::ALL`] in its order (nominal, reconfigured,
/// recalculated, look-ahead, partition look-ahead).
type TestRuns = [Run; 5];

/// Every automaton of [`FILES`] with its value function, and the primitive
/// usage (partition function) of those flown as nominal.
struct Solved {
    automata: Vec<Automaton>,
    values: Vec<ValueTable>,
    usages: Vec<Option<Usage>>,
}

fn solve_all(res: &mut Results, grid: &Grid, rule: dp::InfinityRule) -> Result<Solved, StudyError> {
    let mut out = Solved { automata: Vec::new(), values: Vec::new(), usages: Vec::new() };
    for f in FILES {
        let a = load(f)?;
        let name = f.trim_end_matches(".toml");
        let sol = solve(res, STUDY, name, &problem(&a, grid)?, true, 1e-6, rule)?;
        let usage = if f == "longitudinal-nominal.toml" || f == "longitudinal-test2.toml" {
            Some(guidance::partition::primitive_usage(&problem(&a, grid)?, &sol))
        } else {
            None
        };
        out.automata.push(a);
        out.values.push(sol.values);
        out.usages.push(usage);
    }
    Ok(out)
}

/// The problem guidance flies on `a`: coasting steps of `period`, the goal of [`goal_of`].
pub(crate) fn flight_problem<'a>(a: &'a Automaton, grid: &'a Grid, period: f64) -> Result<MaProblem<'a>, StudyError> {
    Ok(MaProblem::new(a, grid, goal_of(a)?, CoastRule::Fixed(period), 0.0))
}

pub fn run(res: &mut Results, with_figures: bool, fig_dir: &Path) -> Result<(), StudyError> {
    let grid = grid()?;
    let (rule, period) = settings();
    let solved = solve_all(res, &grid, rule)?;
    let index = |f: &str| FILES.iter().position(|g| *g == f).expect("listed");
    let sim = SimSettings { max_time: 200.0, max_decisions: 100_000, record_all: false };
    let mut figure_runs = Vec::new();
    let mut dead_ends = String::new();
    for t in &TESTS {
        let (ni, ri) = (index(t.nominal), index(t.reconfigured));
        let (nominal, rcfg) = (&solved.automata[ni], &solved.automata[ri]);
        let (pn, pr) = (flight_problem(nominal, &grid, period)?, flight_problem(rcfg, &grid, period)?);
        let sc = Scenario {
            nominal: &pn,
            nominal_vf: Reader { table: &solved.values[ni], rule },
            reconfigured: &pr,
            recalculated_vf: Some(Reader { table: &solved.values[ri], rule }),
            sim,
            nominal_usage: solved.usages[ni].as_ref(),
        };
        let s0 = [-t.waypoint[0], -t.waypoint[1]];
        let runs = fly_all(STUDY, &sc, Strategy::ALL, START_TRIM, &s0)?.map(|f| f.run);
        test_checks(res, t, &sc, rule, &runs);
        if !runs[1].reached() {
            if let Some(d) = super::dead_end::analyse(&sc, START_TRIM, &s0, GOAL_TRIM, GOAL_TOL)? {
                super::dead_end::check(res, STUDY, t.table, &d, &mut dead_ends);
            }
        }
        figure_runs.push((t, ni, ri, runs));
    }
    let random_text = random_states(res, &solved, rule);
    fifteen_trims(res, &grid, rule, period, sim)?;
    if with_figures {
        figures(fig_dir, &solved.automata, &solved.values, &FILES, &figure_runs, rule)?;
        maneuver_figures(fig_dir)?;
    }
    res.report.push((STUDY.into(), report_text() + &random_text + &dead_ends));
    Ok(())
}

/// Random states of [`random_states`]: how many, and the seed of their splitmix64 stream.
const RANDOM_STATES: usize = 200;
const RANDOM_SEED: u64 = 0x4c4f_4e47_0001;
/// Where they are drawn, ft: dx (vehicle minus waypoint) and dz, inside the grid with a margin
/// (the oracle is free space, the grid is not).
const RANDOM_DX: (f64, f64) = (-15000.0, -2000.0);
const RANDOM_DZ: (f64, f64) = (-1200.0, 1200.0);
/// The 95th percentile of the random states' relative error may reach this. Measured
/// 2026-12-24: 3.25 %, above the [`VF_REL_TOL`] the waypoints meet; in a 300-state sample of
/// the same kind every error above 0.8 s was at |dz| of 850 ft or more, where the climb or
/// descent rides the edge of the reachable set and strict reads price a detour around its
/// unreached corners (with renormalised reads that sample reads median 0.51 %, p95 1.62 %, but the edge
/// creeps outwards, see [`INF`]).
const RANDOM_P95_TOL: f64 = 0.05;

/// The nominal value function away from the tables' waypoints: at [`RANDOM_STATES`] states
/// drawn uniformly (trim, dx, dz), its value against the oracle (at most [`ORACLE_DEPTH`]
/// maneuvers, continuous coasting times). Returns the report's paragraph.
///
/// Checked: where both are finite, the median relative error within 1 %, the 95th percentile
/// within [`RANDOM_P95_TOL`], and the table never below the oracle (by 0.01 s: it prices
/// sequences of 0.5 s coasting steps and maneuvers, which the oracle's continuous coasting
/// times include); at most 15 % of the states the oracle reaches read
/// infinite (strict reads keep the value finite only where every corner of every successor
/// is reached, so the table's reachable set is smaller than the true one by about a cell
/// along its edge); and no state the table reaches that the oracle cannot (the oracle's depth
/// is enough for the DP's own paths here).
fn random_states(res: &mut Results, solved: &Solved, rule: dp::InfinityRule) -> String {
    let a = &solved.automata[0];
    let vf = &solved.values[0];
    let goal = a.trim_index(GOAL_TRIM).expect("checked by goal_of");
    let mut rng = crate::bench::poses::SplitMix64::new(RANDOM_SEED);
    let (mut rel, mut signed) = (Vec::new(), Vec::new());
    let (mut both_inf, mut table_inf, mut oracle_none) = (0usize, 0usize, 0usize);
    let t0 = std::time::Instant::now();
    for _ in 0..RANDOM_STATES {
        let q = ((rng.next_f64() * a.n_trims() as f64) as usize).min(a.n_trims() - 1);
        let s0 = [
            RANDOM_DX.0 + (RANDOM_DX.1 - RANDOM_DX.0) * rng.next_f64(),
            RANDOM_DZ.0 + (RANDOM_DZ.1 - RANDOM_DZ.0) * rng.next_f64(),
        ];
        let j = guidance::view::read(vf, rule, q, &s0);
        match (ma_oracle(a, q, s0, goal, GOAL_TOL, ORACLE_DEPTH).map(|o| o.cost), j.is_finite()) {
            (Some(e), true) => {
                rel.push(((j - e) / e).abs());
                signed.push(j - e);
            }
            (Some(_), false) => table_inf += 1,
            (None, true) => oracle_none += 1,
            (None, false) => both_inf += 1,
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    rel.sort_by(f64::total_cmp);
    signed.sort_by(f64::total_cmp);
    let q = |v: &[f64], p: f64| if v.is_empty() { f64::NAN } else { v[((v.len() - 1) as f64 * p).round() as usize] };
    let (median, p95, max) = (q(&rel, 0.5), q(&rel, 0.95), q(&rel, 1.0));
    let (lo, hi) = (q(&signed, 0.0), q(&signed, 1.0));
    let reached = rel.len() + table_inf;
    let inf_share = table_inf as f64 / reached.max(1) as f64;
    let summary = format!(
        "{} of {RANDOM_STATES} states finite in both, {both_inf} infinite in both, {table_inf} infinite in the table \
         only, {oracle_none} finite in the table only; relative error median {:.2} %, p95 {:.2} %, max {:.2} %; \
         J - exact from {lo:+.3} to {hi:+.3} s (oracle {wall:.1} s)",
        rel.len(),
        100.0 * median,
        100.0 * p95,
        100.0 * max
    );
    eprintln!("[casestudy]   random states: {summary}");
    let name = |what: &str| format!("nominal value function at {RANDOM_STATES} random states: {what}");
    res.assert(STUDY, &name("median error within 1 % of the oracle"), median <= 0.01, summary.clone());
    res.assert(STUDY, &name("95th percentile within 5 % of the oracle"), p95 <= RANDOM_P95_TOL, summary.clone());
    res.assert(
        STUDY,
        &name("never below the oracle by more than 0.01 s (the table prices paths the automaton can fly)"),
        lo >= -0.01,
        summary.clone(),
    );
    res.assert(
        STUDY,
        &name("at most 15 % of the states the oracle reaches read infinite"),
        inf_share <= 0.15,
        format!("{table_inf} of {reached} ({:.1} %)", 100.0 * inf_share),
    );
    res.assert(STUDY, &name("finite only where the oracle reaches the goal"), oracle_none == 0, summary.clone());
    format!(
        "\n\nAway from the waypoints: the nominal value function at {RANDOM_STATES} random states (trim uniform, \
         dx in [{}, {}] ft, dz in [{}, {}] ft, splitmix64 seed {RANDOM_SEED:#x}) against the oracle: {summary}.",
        RANDOM_DX.0, RANDOM_DX.1, RANDOM_DZ.0, RANDOM_DZ.1
    )
}

/// The rows and exact-reference checks of one test.
fn test_checks(res: &mut Results, t: &Test, sc: &Scenario<'_>, rule: dp::InfinityRule, runs: &TestRuns) {
    let [r_nom, r_rcf, r_rec, r_la, r_lp] = runs;
    let (nominal, rcfg) = (sc.nominal.automaton(), sc.reconfigured.automaton());
    let s0 = [-t.waypoint[0], -t.waypoint[1]];
    let oracle = |a: &Automaton| {
        let (start, goal) = (a.trim_index(START_TRIM).expect("start"), a.trim_index(GOAL_TRIM).expect("goal"));
        ma_oracle(a, start, s0, goal, GOAL_TOL, ORACLE_DEPTH).map(|o| o.cost)
    };
    let (ex_nom, ex_rec) = (oracle(nominal), oracle(rcfg));
    row(res, STUDY, t.table, t.case, "nominal", r_nom, t.thesis[0], ex_nom, 0.05);
    row(res, STUDY, t.table, t.case, "reconfigured", r_rcf, t.thesis[1], None, 0.1);
    row(res, STUDY, t.table, t.case, "recalculated", r_rec, t.thesis[2], ex_rec, 0.05);
    row(res, STUDY, t.table, t.case, "reconfigured-lookahead", r_la, None, ex_rec, 0.1);
    row(res, STUDY, t.table, t.case, "reconfigured-lookahead-partition", r_lp, None, ex_rec, 0.1);
    if let (true, Some(n), Some(r)) = (t.nominal != "longitudinal-nominal.toml", ex_nom, ex_rec) {
        // Test 3 (Table 3.11) adds maneuvers: what the greedy law could pick up is the exact gain
        res.assert(
            STUDY,
            &format!(
                "Table {}: the added maneuvers do not lower the exact optimum from the start, and the greedy law \
                 arrives within one decision period ({PERIOD} s) of it",
                t.table
            ),
            r >= n - 1e-6 && r_rcf.time_to_goal().is_some_and(|f| f <= r + PERIOD),
            format!("exact optimum {n:.4} s without them, {r:.4} s with them; greedy flown {:?}", r_rcf.time_to_goal()),
        );
    }
    let recalculated_vf = sc.recalculated_vf.expect("set by run").table;
    let exact_checks = [
        ("nominal", nominal, sc.nominal_vf.table, r_nom, ex_nom),
        ("recalculated", rcfg, recalculated_vf, r_rec, ex_rec),
    ];
    for (what, a, vf, run, exact) in exact_checks {
        let Some(exact) = exact else {
            res.assert(STUDY, &format!("Table {} {what}: the oracle finds a path", t.table), false, "none".into());
            continue;
        };
        let q = a.trim_index(START_TRIM).expect("start");
        let j = guidance::view::read(vf, rule, q, &s0);
        start_value_checks(res, &format!("Table {} {what}", t.table), j, run, exact, "the exact optimum", "exact");
    }
    for (name, r) in [("reconfigured", r_rcf), ("look-ahead", r_la), ("partition look-ahead", r_lp)] {
        ends_not_faster(
            res,
            STUDY,
            &format!(
                "Table {} {name}: reaches the goal or reports no solution, never faster than the recalculated optimum",
                t.table
            ),
            r,
            ex_rec,
            0.01,
            format!("{:?} at {:.3} s, recalculated optimum {ex_rec:?}", r.outcome, r.time),
        );
    }
    if let Some(e) = ex_rec {
        within(
            res,
            STUDY,
            &format!(
                "Table {} partition look-ahead (Lemma 3.4): reaches the goal within {:.0} % of the recalculated optimum",
                t.table,
                VF_REL_TOL * 100.0
            ),
            r_lp.time_to_goal(),
            e,
            VF_REL_TOL,
            true,
        );
    }
}

/// The value function at the start (`j`) and the flown time, each within
/// [`VF_REL_TOL`] of `exact`: `what` names the run, `of` the reference in the
/// check's name, `reference` in its detail.
fn start_value_checks(res: &mut Results, what: &str, j: f64, run: &Run, exact: f64, of: &str, reference: &str) {
    let pct = VF_REL_TOL * 100.0;
    res.assert(
        STUDY,
        &format!("{what}: value function at the start within {pct:.0} % of {of}"),
        (j - exact).abs() <= VF_REL_TOL * exact,
        format!("J = {j:.3} s, {reference} {exact:.3} s"),
    );
    within(
        res,
        STUDY,
        &format!("{what}: flown time within {pct:.0} % of {of}"),
        run.time_to_goal(),
        exact,
        VF_REL_TOL,
        true,
    );
}

fn report_text() -> String {
    format!(
        "Thesis Case Study II (section 3.3). Automata: fixtures/automata/longitudinal-*.toml, LP-synthesised \
         (`cargo xtask fixtures`) from examples/longitudinal-model.toml, a closed-loop model whose numbers are \
         ours (the thesis does not print its model), so the times are this model's, not the thesis's. Grid over \
         (dx, dz) = vehicle minus waypoint in [{}, {}] x [{}, {}] ft, {} x {} points (25 ft x 10 ft); DP coasting \
         step {COAST_S} s, strict interpolation (unreached corners make a value infinite) in the DP and in \
         guidance; goal: trim {GOAL_TRIM} (300 ft/s level) within {GOAL_TOL} ft; start in trim \
         {START_TRIM}; guidance period {PERIOD} s. The exact column is the enumeration oracle \
         (models::longitudinal::ma_oracle: every sequence of at most {ORACLE_DEPTH} maneuvers, coasting by \
         second-order cone programme, in free space). Figures: target/casestudy/figures/long-*.svg.",
        DX.0, DX.1, DZ.0, DZ.1, DX.2, DZ.2
    )
}

/// The DP problem of the 15-trim automaton: goal trim 6 (300 ft/s level),
/// otherwise as [`problem`].
pub(crate) fn problem_15<'a>(a: &'a Automaton, grid: &'a Grid) -> Result<MaProblem<'a>, StudyError> {
    let q = a.trim_index(LEVEL_300_15).ok_or_else(|| no_trim(a, LEVEL_300_15))?;
    let goal = Goal { trims: vec![q], position_tolerance: GOAL_TOL, heading_tolerance_deg: 0.0 };
    Ok(MaProblem::new(a, grid, goal, CoastRule::Fixed(COAST_S), GOAL_TOL))
}

/// The 15-trim automaton (thesis section 3.3 mentions one of 15 trims and
/// about 200 maneuvers, without its tables): its value function on the same
/// grid, flown from the waypoints of Tables 3.7-3.11, against the oracle.
fn fifteen_trims(
    res: &mut Results,
    grid: &Grid,
    rule: dp::InfinityRule,
    period: f64,
    sim: SimSettings,
) -> Result<(), StudyError> {
    let a = load("longitudinal-15.toml")?;
    let p = problem_15(&a, grid)?;
    let goal = p.goal().clone();
    let q = goal.trims[0];
    let sol = solve(res, STUDY, "longitudinal-15-trim", &p, true, 1e-6, rule)?;
    let flown = MaProblem::new(&a, grid, goal, CoastRule::Fixed(period), 0.0);
    let sc = Scenario::nominal_only(&flown, Reader { table: &sol.values, rule }, sim);
    for waypoint in [[14000.0, 800.0], [14000.0, 1000.0]] {
        let s0 = [-waypoint[0], -waypoint[1]];
        let case = format!("15-trim-waypoint-{}-{}", waypoint[0], waypoint[1]);
        let run = sc.fly(Strategy::Nominal, LEVEL_300_15, &s0).in_item(STUDY, &case)?.run;
        let exact = ma_oracle(&a, q, s0, q, GOAL_TOL, ORACLE_DEPTH_15).map(|o| o.cost);
        row(res, STUDY, "15-trim", &case, "nominal", &run, None, exact, 0.05);
        let Some(exact) = exact else {
            res.assert(STUDY, &format!("15-trim {case}: the oracle finds a path"), false, "none".into());
            continue;
        };
        let j = guidance::view::read(&sol.values, rule, q, &s0);
        let reference = format!("oracle (at most {ORACLE_DEPTH_15} maneuvers)");
        start_value_checks(res, &format!("15-trim {case}"), j, &run, exact, "the oracle", &reference);
    }
    Ok(())
}

type FigureRun<'a> = (&'a Test, usize, usize, [Run; 5]);

fn field(view: &dyn Fn(f64, f64) -> f64, title: &str) -> Field2 {
    let x: Vec<f64> = (0..=170).map(|i| -16000.0 + 100.0 * i as f64).collect();
    let y: Vec<f64> = (0..=60).map(|i| -1500.0 + 50.0 * i as f64).collect();
    Field2::from_fn(x, y, view).with_labels(title, "dx = vehicle - waypoint [ft]", "dz [ft]", "J [s]")
}

fn figures(
    dir: &Path,
    automata: &[Automaton],
    values: &[ValueTable],
    files: &[&str],
    runs: &[FigureRun<'_>],
    rule: dp::InfinityRule,
) -> Result<(), StudyError> {
    let nominal = &automata[0];
    let q4 = nominal.trim_index(GOAL_TRIM).expect("trim 4");
    let vf = &values[0];
    // every table read with the infinity rule of the DP that computed it
    let read = |t: &ValueTable, q: usize, s: &[f64]| guidance::view::read(t, rule, q, s);
    let f = field(&|x, z| read(vf, q4, &[x, z]), "Nominal longitudinal value function, trim 4 (Fig. 3-25)");
    super::figures::save(dir, "long-vf-nominal", plot::heatmap(&f, &HeatmapStyle::default()))?;
    let figs = ["3-27", "3-30", "3-32", "3-34"];
    for (k, i) in (1..files.len()).enumerate() {
        let a = &automata[i];
        let (base, base_vf) = if i == 4 { (&automata[3], &values[3]) } else { (nominal, vf) };
        let q = a.trim_index(GOAL_TRIM).expect("trim 4");
        let map = ModeMap::between(base, a);
        let view = ValueView::new(base_vf, &map).with_rule(rule);
        let name = files[i].trim_end_matches(".toml");
        let rv = &values[i];
        let fr = field(&|x, z| read(rv, q, &[x, z]), &format!("{name}: recalculated value function, trim 4"));
        let fnom = field(&|x, z| view.value(q, &[x, z]), "nominal");
        super::figures::save(dir, &format!("long-{name}-vf"), plot::heatmap(&fr, &HeatmapStyle::default()))?;
        super::figures::save(
            dir,
            &format!("long-{name}-diff"),
            plot::difference_map(
                &fnom,
                &fr,
                &DifferenceStyle {
                    title: format!("{name}: recalculated minus its nominal, trim 4 (Fig. {})", figs[k]),
                    value_label: "J difference [s]".into(),
                    ..Default::default()
                },
            ),
        )?;
    }
    for (t, _, _, rs) in runs {
        let series = super::figures::plane_series(rs, t.waypoint);
        let style = TrajectoryStyle {
            title: format!("Table {} {}: waypoint ({}, {}) ft", t.table, t.case, t.waypoint[0], t.waypoint[1]),
            x_label: "distance [ft]".into(),
            y_label: "altitude change [ft]".into(),
            goal: Some((t.waypoint[0], t.waypoint[1])),
            tolerance: Some(GOAL_TOL),
            equal_aspect: false,
            ..Default::default()
        };
        super::figures::save(dir, &format!("{}-traj", t.case), plot::trajectories(&series, &style))?;
    }
    Ok(())
}

/// Time histories of the LP-synthesised maneuvers out of trim 4 (300 ft/s level): speed and
/// flight-path angle (the thesis shows none; its maneuvers come from its reference 19).
fn maneuver_figures(dir: &Path) -> Result<(), StudyError> {
    let path = crate::project_root().join("examples/longitudinal-model.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| StudyError::file("read", &path, e))?;
    let item = "maneuver figures: synthesis";
    let model = synth::parse_model(&text, "examples/longitudinal-model.toml").in_item(STUDY, item)?;
    let s = synth::synthesize_automaton(&model, &|| {}).in_item(STUDY, item)?;
    let colors = [plot::Rgb::BLUE, plot::Rgb::RED, plot::Rgb::GREEN, plot::Rgb::BLACK, plot::Rgb::from_hex(0xE6_7E_22)];
    for (state, file, label) in [(0, "long-maneuvers-speed", "v [ft/s]"), (2, "long-maneuvers-gamma", "gamma [deg]")] {
        let series: Vec<plot::Series> = s
            .pairs
            .iter()
            .filter(|p| p.from == 4 && [2, 5, 6, 7, 9].contains(&p.to))
            .filter_map(|p| p.lp.as_ref().map(|lp| (p, lp)))
            .enumerate()
            .map(|(k, (p, lp))| {
                let pts =
                    lp.trajectory.states.iter().enumerate().map(|(i, x)| (i as f64 * model.dt, x[state])).collect();
                plot::Series::new(format!("4 -> {} ({:.1} s)", p.to, lp.duration), pts).color(colors[k % colors.len()])
            })
            .collect();
        let style = plot::TimeSeriesStyle {
            title: format!("LP-synthesised maneuvers out of trim 4 (300 ft/s level): {label}"),
            x_label: "t [s]".into(),
            y_label: label.into(),
            ..Default::default()
        };
        super::figures::save(dir, file, plot::time_series(&series, &style))?;
    }
    Ok(())
}
