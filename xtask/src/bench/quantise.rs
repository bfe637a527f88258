//! `cargo xtask bench quantise`: quantised `u16` value tables against `f32`
//! ones on the case-study tables (docs/PERFORMANCE.md, "Quantised tables").
//!
//! For each table (double-integrator maneuver automaton, continuous double
//! integrator on the fine grid, longitudinal nominal and 15-trim, lateral
//! nominal on the case-study grid), solved as `cargo xtask casestudy` solves
//! it (the studies' own problem constructors and settings): the `.vf` bytes
//! at f32 and at u16 (the table as the case study counts it, no channels),
//! the same with the `policy` and `partition` channels `vfguide solve`
//! adds (stored unquantised, so those files shrink less), the error bound
//! the u16 file states, the largest error measured over the finite values,
//! and the case-study flights that read this table (every
//! strategy that flies the nominal value function: nominal, reconfigured,
//! look-ahead and partition look-ahead, from the studies' start states),
//! flown once with the table decoded from the f32 file and once from the
//! u16 file. The acceptance: u16 at most half the f32 bytes, every
//! flown time within 0.05 s.
//!
//! The flights replicate the studies' set-ups (decision periods, simulation
//! limits, start states; the constants the studies keep private are
//! repeated here and marked as such) with the public guidance API.

use std::path::PathBuf;
use std::time::Instant;

use automaton::Automaton;
use dp::{InfinityRule, Silent, Solution, Solver, SolverSettings};
use grid::storage::{decode_with_bound, encode, ChannelData, NamedChannel, Precision, VfFile};
use grid::{Axis, Grid, ValueTable};
use guidance::law::{Reader, Run, SimSettings};
use guidance::lookahead::{FlownPartition, LookaheadPilot, LookaheadSettings};
use guidance::partition::Validity;
use guidance::{decide, simulate, CoastRule, Goal, MaProblem, ModeMap, Scenario, Strategy, ValueView, COAST};
use serde::Serialize;

use crate::casestudy::{di, lateral, load, longitudinal};
use crate::project_root;

/// Largest difference of a flown time, u16 against f32, s (issue 11).
const FLOWN_TOL_S: f64 = 0.05;

/// `cargo xtask bench quantise` options.
#[derive(clap::Args)]
pub struct QuantiseArgs {
    /// Only the tables whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
    /// Where to write the JSON (default target/bench/quantise.json).
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
}

/// One flight, with the f32 and with the u16 table.
#[derive(Debug, Clone, Serialize)]
pub struct Flight {
    /// The case-study case (table and start).
    pub case: String,
    /// The strategy flown.
    pub strategy: String,
    /// Time to the goal with the f32 table, s (`null`: goal not reached).
    pub time_f32_s: Option<f64>,
    /// Time to the goal with the u16 table, s.
    pub time_u16_s: Option<f64>,
    /// `|time_u16_s - time_f32_s|`, s; 0 when neither reached the goal,
    /// `null` when only one did.
    pub diff_s: Option<f64>,
}

/// One table.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// The case-study table.
    pub table: String,
    /// Modes (trims).
    pub modes: usize,
    /// Grid nodes per mode.
    pub nodes: usize,
    /// `.vf` bytes with f32 values (grid and values, as the case study counts them).
    pub bytes_f32: usize,
    /// `.vf` bytes with u16 values.
    pub bytes_u16: usize,
    /// `bytes_u16 / bytes_f32`.
    pub ratio: f64,
    /// `.vf` bytes with f32 values and the channels `vfguide solve` writes
    /// (`policy`, and `partition` for maneuver automata; not quantised).
    pub bytes_f32_with_channels: usize,
    /// The same with u16 values.
    pub bytes_u16_with_channels: usize,
    /// The worst-case absolute error the u16 file states, s.
    pub stated_bound_s: f64,
    /// Largest `|u16 - solved|` over the finite values, s.
    pub max_error_u16_s: f64,
    /// Largest `|f32 - solved|` over the finite values, s.
    pub max_error_f32_s: f64,
    /// Values whose finiteness differs between the u16 and the solved table (must be 0).
    pub infinity_mismatches: usize,
    /// The flights.
    pub flights: Vec<Flight>,
    /// Largest `diff_s` over the flights (`null` when a flight reached the goal with one table only).
    pub max_flight_diff_s: Option<f64>,
    /// Wall time of the solve, s.
    pub solve_wall_s: f64,
}

#[derive(Serialize)]
struct Record<'a> {
    about: &'static str,
    flown_tolerance_s: f64,
    passed: bool,
    rows: &'a [Row],
}

/// A solved table stored at f32 and at u16 and decoded again.
struct Tables {
    f32: ValueTable,
    u16: ValueTable,
    bytes_f32: usize,
    bytes_u16: usize,
    with_channels: (usize, usize),
    bound: f64,
}

/// The channels `vfguide solve` writes: `partition` (maneuver automata of at most 64 trims) and `policy`.
fn channels(sol: &Solution, problem: Option<&MaProblem<'_>>) -> Vec<NamedChannel> {
    let mut extra = Vec::new();
    if let Some(p) = problem.filter(|p| p.automaton().n_trims() <= 64) {
        let usage = guidance::partition::trim_usage(p, sol);
        extra.push(NamedChannel { name: "partition".into(), data: ChannelData::U64(usage.raw().to_vec()) });
    }
    extra.push(NamedChannel { name: "policy".into(), data: ChannelData::U32(sol.policy.clone()) });
    extra
}

fn store(values: &ValueTable, extra: Vec<NamedChannel>) -> Result<Tables, String> {
    let full = VfFile { extra, ..VfFile::new(values.clone()) };
    let with_channels = (encode(&full, Precision::F32).len(), encode(&full, Precision::U16).len());
    let file = VfFile::new(values.clone());
    let (b32, b16) = (encode(&file, Precision::F32), encode(&file, Precision::U16));
    let (f32, p32) = decode_with_bound(&b32).map_err(|e| e.to_string())?;
    let (u16, p16) = decode_with_bound(&b16).map_err(|e| e.to_string())?;
    if p32.precision != Precision::F32 || p16.precision != Precision::U16 {
        return Err(format!("stored as {:?} and {:?}, not f32 and u16", p32.precision, p16.precision));
    }
    let bound = p16.max_abs_error.ok_or("a u16 file without a stated bound")?;
    Ok(Tables { f32: f32.table, u16: u16.table, bytes_f32: b32.len(), bytes_u16: b16.len(), with_channels, bound })
}

fn max_error(solved: &ValueTable, stored: &ValueTable) -> (f64, usize) {
    let mut worst: f64 = 0.0;
    let mut mismatches = 0;
    for (&a, &b) in solved.values().iter().zip(stored.values()) {
        if a.is_finite() != b.is_finite() {
            mismatches += 1;
        } else if a.is_finite() {
            worst = worst.max((a - b).abs());
        }
    }
    (worst, mismatches)
}

fn flight(case: &str, strategy: &str, r32: &Run, r16: &Run) -> Flight {
    let (a, b) = (r32.time_to_goal(), r16.time_to_goal());
    let diff_s = match (a, b) {
        (Some(a), Some(b)) => Some((a - b).abs()),
        (None, None) => Some(0.0),
        _ => None,
    };
    eprintln!(
        "[bench]   {case:<42} {strategy:<34} f32 {:>10} u16 {:>10} diff {}",
        a.map_or("none".into(), |t| format!("{t:.4} s")),
        b.map_or("none".into(), |t| format!("{t:.4} s")),
        diff_s.map_or("one reached only".into(), |d| format!("{d:.2e} s"))
    );
    Flight { case: case.into(), strategy: strategy.into(), time_f32_s: a, time_u16_s: b, diff_s }
}

fn row(table: &str, solved: &Solution, t: &Tables, flights: Vec<Flight>, solve_wall_s: f64) -> Row {
    let v = &solved.values;
    let (e16, mism) = max_error(v, &t.u16);
    let (e32, _) = max_error(v, &t.f32);
    let max_flight_diff_s = flights.iter().try_fold(0.0f64, |m, f| f.diff_s.map(|d| m.max(d)));
    Row {
        table: table.into(),
        modes: v.modes(),
        nodes: v.grid().len(),
        bytes_f32: t.bytes_f32,
        bytes_u16: t.bytes_u16,
        ratio: t.bytes_u16 as f64 / t.bytes_f32 as f64,
        bytes_f32_with_channels: t.with_channels.0,
        bytes_u16_with_channels: t.with_channels.1,
        stated_bound_s: t.bound,
        max_error_u16_s: e16,
        max_error_f32_s: e32,
        infinity_mismatches: mism,
        flights,
        max_flight_diff_s,
        solve_wall_s,
    }
}

fn solver(tol: f64, infinity: InfinityRule) -> Result<Solver, String> {
    Solver::new(SolverSettings { tolerance: tol, max_iterations: 20_000, parallel: true, infinity })
        .map_err(|e| e.to_string())
}

fn timed(f: impl FnOnce() -> Result<Solution, String>) -> Result<(Solution, f64), String> {
    let t0 = Instant::now();
    let sol = f()?;
    if sol.termination != dp::Termination::Converged {
        return Err(format!("solver stopped with {:?} after {} sweeps", sol.termination, sol.iterations));
    }
    Ok((sol, t0.elapsed().as_secs_f64()))
}

fn trim_id(a: &Automaton, pred: impl Fn(&automaton::Trim) -> bool, what: &str) -> Result<u32, String> {
    a.trims().iter().find(|t| pred(t)).map(|t| t.id).ok_or(format!("{} has no {what}", a.name()))
}

/// A case flown: name, reconfigured automaton and its goal, start trim id, start state.
type Case = (String, Automaton, Goal, u32, Vec<f64>);

/// Fly the strategies of a [`Scenario`] for each case, once with the f32 and once with the u16
/// table `t`: `t` is the nominal table, or with `recalculated_of = Some(nominal)` the
/// recalculated one (and `nominal` the f64 nominal table).
#[allow(clippy::too_many_arguments)]
fn fly_scenarios(
    grid: &Grid,
    nominal: &Automaton,
    nominal_goal: &Goal,
    cases: &[Case],
    strategies: &[Strategy],
    period: f64,
    sim: SimSettings,
    rule: InfinityRule,
    usage: Option<&dp::usage::Usage>,
    t: &Tables,
    recalculated_of: Option<&ValueTable>,
) -> Result<Vec<Flight>, String> {
    let mut out = Vec::new();
    let mut flown_nominal: Vec<Vec<f64>> = Vec::new();
    for (case, rcfg, rgoal, start, s0) in cases {
        // the problems as guidance flies them: decisions every `period` s, the goal as given
        let pn = MaProblem::new(nominal, grid, nominal_goal.clone(), CoastRule::Fixed(period), 0.0);
        let pr = MaProblem::new(rcfg, grid, rgoal.clone(), CoastRule::Fixed(period), 0.0);
        let (pn, pr) = (&pn, &pr);
        let sc = |vf| Scenario {
            nominal: pn,
            nominal_vf: Reader { table: recalculated_of.unwrap_or(vf), rule },
            reconfigured: pr,
            recalculated_vf: recalculated_of.map(|_| Reader { table: vf, rule }),
            sim,
            nominal_usage: usage,
        };
        for &s in strategies {
            // the nominal run depends on the start only: fly it once per start
            if matches!(s, Strategy::Nominal) {
                if flown_nominal.contains(s0) {
                    continue;
                }
                flown_nominal.push(s0.clone());
            }
            let r32 = sc(&t.f32).fly(s, *start, s0).map_err(|e| e.to_string())?.run;
            let r16 = sc(&t.u16).fly(s, *start, s0).map_err(|e| e.to_string())?.run;
            out.push(flight(case, s.name(), &r32, &r16));
        }
    }
    Ok(out)
}

fn di_ma(rows: &mut Vec<Row>) -> Result<(), String> {
    let grid = Grid::new(vec![Axis::uniform(-di::MA_X, di::MA_X, di::MA_NODES).map_err(|e| e.to_string())?])
        .map_err(|e| e.to_string())?;
    let goal_of = |a: &Automaton| -> Result<Goal, String> {
        Ok(Goal { trims: vec![di::zero_trim(a)?], position_tolerance: di::MA_TOL, heading_tolerance_deg: 0.0 })
    };
    let a = load("di-nominal.toml")?;
    let goal = goal_of(&a)?;
    let s = solver(1e-7, di::MA_INF)?;
    let p = di::dp_problem(&a, &grid, &goal);
    let (sol, wall) = timed(|| s.solve(&p, &mut Silent).map_err(|e| e.to_string()))?;
    let t = store(&sol.values, channels(&sol, Some(&p)))?;
    // the studies' starts (xtask/src/casestudy/di.rs: tests, v0 and x0; MA_PERIOD and sim private there)
    let mut cases = Vec::new();
    for (case, file, v0, x0) in [
        ("ma-test1-trim-removal", "di-test1-trim-removal.toml", 3.0, 5.0),
        ("ma-test2-trim-addition", "di-test2-trim-addition.toml", 3.0, 8.0),
        ("ma-test3-accel-limits", "di-test3-accel-limits.toml", 1.0, 1.0),
    ] {
        let rcfg = load(file)?;
        let rg = goal_of(&rcfg)?;
        let start = trim_id(&a, |t| t.velocity == v0, &format!("trim at {v0} ft/s"))?;
        cases.push((case.to_string(), rcfg, rg, start, vec![x0]));
    }
    let sim = SimSettings { max_time: 300.0, max_decisions: 2_000_000, record_all: false };
    let strategies = [Strategy::Nominal, Strategy::Reconfigured, Strategy::Lookahead(LookaheadSettings::default())];
    let flights = fly_scenarios(&grid, &a, &goal, &cases, &strategies, 0.001, sim, di::MA_INF, None, &t, None)?;
    rows.push(row("double-integrator-ma (23 trims)", &sol, &t, flights, wall));
    // the recalculated tables of the three tests
    for case in &cases {
        let (name, rcfg, rg) = (&case.0, &case.1, &case.2);
        let p = di::dp_problem(rcfg, &grid, rg);
        let (rsol, wall) = timed(|| s.solve(&p, &mut Silent).map_err(|e| e.to_string()))?;
        let rt = store(&rsol.values, channels(&rsol, Some(&p)))?;
        let cs = std::slice::from_ref(case);
        let flights = fly_scenarios(
            &grid,
            &a,
            &goal,
            cs,
            &[Strategy::Recalculated],
            0.001,
            sim,
            di::MA_INF,
            None,
            &rt,
            Some(&sol.values),
        )?;
        rows.push(row(&format!("{name}-recalculated ({} trims)", rcfg.n_trims()), &rsol, &rt, flights, wall));
    }
    Ok(())
}

fn di_continuous(rows: &mut Vec<Row>) -> Result<(), String> {
    let nominal = di::ct_problem(&di::CT_FINE, -1.0, 1.0, None);
    let s = solver(1e-6, di::CT_INF)?;
    let (sol, wall) = timed(|| s.solve(&nominal, &mut Silent).map_err(|e| e.to_string()))?;
    let t = store(&sol.values, channels(&sol, None))?;
    // xtask/src/casestudy/di.rs (private there): decision period 0.01 s, start (5, 3), 200 s
    let sim = SimSettings { max_time: 200.0, max_decisions: 100_000, record_all: false };
    let mut flights = Vec::new();
    for (case, strategy, flown) in [
        ("ct-nominal-fine", "nominal", nominal.clone()),
        ("ct-test1-velocity-limit", "reconfigured", di::ct_problem(&di::CT_FINE, -1.0, 1.0, Some(-2.0))),
        ("ct-test2-command-limits", "reconfigured", di::ct_problem(&di::CT_FINE, -0.25, 0.5, None)),
    ] {
        let guide = flown.with_step(0.01);
        let fly = |values: &ValueTable| {
            simulate(
                |m, s, _| decide(&guide, values, m, s),
                |_, s| guide.in_goal(s),
                0,
                &[5.0, 3.0],
                u32::MAX - 1,
                &sim,
            )
        };
        flights.push(flight(case, strategy, &fly(&t.f32), &fly(&t.u16)));
    }
    rows.push(row("double-integrator-continuous (fine grid)", &sol, &t, flights, wall));
    // the recalculated tables of tests 1 and 2
    for (case, flown) in [
        ("ct-test1-velocity-limit", di::ct_problem(&di::CT_FINE, -1.0, 1.0, Some(-2.0))),
        ("ct-test2-command-limits", di::ct_problem(&di::CT_FINE, -0.25, 0.5, None)),
    ] {
        let (rsol, wall) = timed(|| s.solve(&flown, &mut Silent).map_err(|e| e.to_string()))?;
        let rt = store(&rsol.values, channels(&rsol, None))?;
        let guide = flown.with_step(0.01);
        let fly = |values: &ValueTable| {
            simulate(
                |m, s, _| decide(&guide, values, m, s),
                |_, s| guide.in_goal(s),
                0,
                &[5.0, 3.0],
                u32::MAX - 1,
                &sim,
            )
        };
        let flights = vec![flight(case, "recalculated", &fly(&rt.f32), &fly(&rt.u16))];
        rows.push(row(&format!("{case}-recalculated (fine grid)"), &rsol, &rt, flights, wall));
    }
    Ok(())
}

fn longitudinal_tables(rows: &mut Vec<Row>, nine: bool, fifteen: bool) -> Result<(), String> {
    let grid = longitudinal::grid()?;
    let s = solver(1e-6, longitudinal::INF)?;
    // xtask/src/casestudy/longitudinal.rs (private there): guidance period 0.5 s, 200 s
    let sim = SimSettings { max_time: 200.0, max_decisions: 100_000, record_all: false };
    let la = LookaheadSettings::default();
    if nine {
        let a = load("longitudinal-nominal.toml")?;
        let p = longitudinal::problem(&a, &grid)?;
        let (sol, wall) = timed(|| guidance::plane::solve(&p, &s, &mut Silent).map_err(|e| e.to_string()))?;
        let usage = guidance::partition::primitive_usage(&p, &sol);
        let t = store(&sol.values, channels(&sol, Some(&p)))?;
        let goal = p.goal().clone();
        let start = a.trims()[goal.trims[0]].id; // the study starts in its goal trim (4, 300 ft/s level)
        let mut cases = Vec::new();
        for (case, file, wp) in [
            ("long-test1-part1a-core-trim", "longitudinal-test1-part1.toml", [14000.0, 800.0]),
            ("long-test1-part1b-core-trim", "longitudinal-test1-part1.toml", [14000.0, 1000.0]),
            ("long-test1-part2-performance-trim", "longitudinal-test1-part2.toml", [14000.0, 1000.0]),
            ("long-test2-maneuver-removal", "longitudinal-test2.toml", [14000.0, 1000.0]),
        ] {
            let rcfg = load(file)?;
            let rg = longitudinal::problem(&rcfg, &grid)?.goal().clone();
            cases.push((case.to_string(), rcfg, rg, start, vec![-wp[0], -wp[1]]));
        }
        let strategies =
            [Strategy::Nominal, Strategy::Reconfigured, Strategy::Lookahead(la), Strategy::LookaheadPartition(la)];
        let flights =
            fly_scenarios(&grid, &a, &goal, &cases, &strategies, 0.5, sim, longitudinal::INF, Some(&usage), &t, None)?;
        rows.push(row("longitudinal-nominal (9 trims)", &sol, &t, flights, wall));
        // the tables of the reconfigured automata: their recalculated flights, and test 2's
        // table as the nominal one of test 3 (maneuver addition)
        let test3 = load("longitudinal-test3.toml")?;
        let test3_goal = longitudinal::problem(&test3, &grid)?.goal().clone();
        let test3_case: Case =
            ("long-test3-maneuver-addition".into(), test3, test3_goal, start, vec![-14000.0, -1000.0]);
        let mut test2_table = None;
        for file in ["longitudinal-test1-part1.toml", "longitudinal-test1-part2.toml", "longitudinal-test2.toml"] {
            let rcfg = load(file)?;
            let rp = longitudinal::problem(&rcfg, &grid)?;
            let (rsol, wall) = timed(|| guidance::plane::solve(&rp, &s, &mut Silent).map_err(|e| e.to_string()))?;
            let rt = store(&rsol.values, channels(&rsol, Some(&rp)))?;
            let mine: Vec<Case> = cases.iter().filter(|c| c.1.name() == rcfg.name()).cloned().collect();
            let mut flights = fly_scenarios(
                &grid,
                &a,
                &goal,
                &mine,
                &[Strategy::Recalculated],
                0.5,
                sim,
                longitudinal::INF,
                None,
                &rt,
                Some(&sol.values),
            )?;
            if file == "longitudinal-test2.toml" {
                let rusage = guidance::partition::primitive_usage(&rp, &rsol);
                let rgoal = rp.goal().clone();
                flights.extend(fly_scenarios(
                    &grid,
                    &rcfg,
                    &rgoal,
                    std::slice::from_ref(&test3_case),
                    &strategies,
                    0.5,
                    sim,
                    longitudinal::INF,
                    Some(&rusage),
                    &rt,
                    None,
                )?);
            }
            let name = file.trim_end_matches(".toml");
            rows.push(row(&format!("{name} ({} trims)", rcfg.n_trims()), &rsol, &rt, flights, wall));
            if file == "longitudinal-test2.toml" {
                test2_table = Some((rcfg, rsol));
            }
        }
        // test 3's own table: its recalculated flight, with test 2's table as the nominal one
        let (test2, test2_sol) = test2_table.ok_or("no test-2 table")?;
        let rp = longitudinal::problem(&test3_case.1, &grid)?;
        let (rsol, wall) = timed(|| guidance::plane::solve(&rp, &s, &mut Silent).map_err(|e| e.to_string()))?;
        let rt = store(&rsol.values, channels(&rsol, Some(&rp)))?;
        let t2goal = longitudinal::problem(&test2, &grid)?.goal().clone();
        let flights = fly_scenarios(
            &grid,
            &test2,
            &t2goal,
            std::slice::from_ref(&test3_case),
            &[Strategy::Recalculated],
            0.5,
            sim,
            longitudinal::INF,
            None,
            &rt,
            Some(&test2_sol.values),
        )?;
        rows.push(row(&format!("longitudinal-test3 ({} trims)", test3_case.1.n_trims()), &rsol, &rt, flights, wall));
    }
    if fifteen {
        let a = load("longitudinal-15.toml")?;
        let p = longitudinal::problem_15(&a, &grid)?;
        let (sol, wall) = timed(|| guidance::plane::solve(&p, &s, &mut Silent).map_err(|e| e.to_string()))?;
        let t = store(&sol.values, channels(&sol, Some(&p)))?;
        let goal = p.goal().clone();
        let start = a.trims()[goal.trims[0]].id;
        let cases: Vec<_> = [[14000.0, 800.0], [14000.0, 1000.0]]
            .iter()
            .map(|wp| {
                (format!("15-trim-waypoint-{}-{}", wp[0], wp[1]), a.clone(), goal.clone(), start, vec![-wp[0], -wp[1]])
            })
            .collect();
        let flights =
            fly_scenarios(&grid, &a, &goal, &cases, &[Strategy::Nominal], 0.5, sim, longitudinal::INF, None, &t, None)?;
        rows.push(row("longitudinal-15-trim", &sol, &t, flights, wall));
    }
    Ok(())
}

fn lateral_nominal(rows: &mut Vec<Row>) -> Result<(), String> {
    let grid = lateral::fine_grid()?;
    let tol = (lateral::GOAL_TOL_FT, lateral::GOAL_TOL_DEG);
    let a = load("lateral-nominal.toml")?;
    let rcfg = load("lateral-test1.toml")?;
    let pn = lateral::problem(&a, &grid, lateral::FINE_COAST, tol)?;
    let pr = lateral::problem(&rcfg, &grid, lateral::FINE_COAST, tol)?;
    let s = solver(lateral::SOLVE_TOL, lateral::FINE_RULE)?;
    let (sol, wall) = timed(|| guidance::plane::solve(&pn, &s, &mut Silent).map_err(|e| e.to_string()))?;
    let usage = guidance::partition::primitive_usage(&pn, &sol);
    let t = store(&sol.values, channels(&sol, Some(&pn)))?;
    let rule = lateral::FINE_RULE;
    // xtask/src/casestudy/lateral.rs (private there): start in the straight trim (id 2), 600 s
    let sim = SimSettings { max_time: 600.0, max_decisions: 100_000, record_all: false };
    let straight = |p: &MaProblem<'_>| p.automaton().trim_index(2).ok_or("no straight trim 2".to_string());
    let law = |p: &MaProblem<'_>, v: &dyn guidance::ValueSource, s0: &[f64]| -> Result<Run, String> {
        let goal = p.goal().clone();
        let kin = p.automaton().kinematics();
        Ok(simulate(|m, s, _| decide(p, v, m, s), |m, s| goal.contains(kin, m, s), straight(p)?, s0, COAST, &sim))
    };
    let la = LookaheadSettings::default();
    let map = ModeMap::between(&a, &rcfg);
    let fly = |table: &ValueTable, strategy: Strategy, s0: &[f64]| -> Result<Run, String> {
        let view = ValueView::new(table, &map).with_rule(rule);
        let reader = Reader { table, rule };
        let pilot = |valid: Option<&dyn guidance::lookahead::Achievable>| -> Result<Run, String> {
            let mut pilot = LookaheadPilot::new(&pr, &view, la);
            if let Some(v) = valid {
                pilot = pilot.with_validity(v);
            }
            let goal = pr.goal().clone();
            let kin = rcfg.kinematics();
            Ok(simulate(
                |m, s, t| pilot.choose(m, s, t),
                |m, s| goal.contains(kin, m, s),
                straight(&pr)?,
                s0,
                COAST,
                &sim,
            ))
        };
        match strategy {
            Strategy::Nominal => law(&pn, &reader, s0),
            Strategy::Reconfigured => law(&pr, &view, s0),
            Strategy::Lookahead(_) => pilot(None),
            Strategy::LookaheadPartition(_) => {
                let valid = (Validity::new(&a, &rcfg, table, &usage), FlownPartition::new(&pn, &reader, &rcfg));
                pilot(Some(&valid))
            }
            Strategy::Recalculated => Err("no recalculated table here".into()),
        }
    };
    let mut flights = Vec::new();
    // Tables 3.12 and 3.13 (waypoints East, North of the start) and Fig. 3-37 (nominal only)
    for (case, wp, all) in [
        ("lat-test1a-right-turn-lost", [2000.0, -500.0], true),
        ("lat-test1b-right-turn-lost", [-3000.0, 2000.0], true),
        ("fig-3-37-nominal", [-3500.0, -1000.0], false),
    ] {
        let s0 = [-wp[0], -wp[1], 0.0];
        let strategies: &[Strategy] = if all {
            &[Strategy::Nominal, Strategy::Reconfigured, Strategy::Lookahead(la), Strategy::LookaheadPartition(la)]
        } else {
            &[Strategy::Nominal]
        };
        for &st in strategies {
            flights.push(flight(case, st.name(), &fly(&t.f32, st, &s0)?, &fly(&t.u16, st, &s0)?));
        }
    }
    rows.push(row("lateral-nominal (3 trims, case-study grid)", &sol, &t, flights, wall));
    // the reconfigured automaton's table (no right turn): its recalculated flights
    let (rsol, wall) = timed(|| guidance::plane::solve(&pr, &s, &mut Silent).map_err(|e| e.to_string()))?;
    let rt = store(&rsol.values, channels(&rsol, Some(&pr)))?;
    let mut flights = Vec::new();
    for (case, wp) in
        [("lat-test1a-right-turn-lost", [2000.0, -500.0]), ("lat-test1b-right-turn-lost", [-3000.0, 2000.0])]
    {
        let s0 = [-wp[0], -wp[1], 0.0];
        let fly = |table: &ValueTable| law(&pr, &Reader { table, rule }, &s0);
        flights.push(flight(case, "recalculated", &fly(&rt.f32)?, &fly(&rt.u16)?));
    }
    rows.push(row("lateral-test1 (2 trims, case-study grid)", &rsol, &rt, flights, wall));
    Ok(())
}

/// Run the benchmark; `Ok(false)` when a table misses the acceptance
/// (u16 above half the f32 bytes, a flown time off by more than 0.05 s, or
/// a measured error above the stated bound).
pub fn run(args: &QuantiseArgs) -> Result<bool, String> {
    let wanted = |name: &str| args.only.as_deref().is_none_or(|o| name.contains(o));
    let mut rows = Vec::new();
    if wanted("double-integrator-ma") {
        eprintln!("[bench] double-integrator-ma");
        di_ma(&mut rows)?;
    }
    if wanted("double-integrator-continuous") {
        eprintln!("[bench] double-integrator-continuous");
        di_continuous(&mut rows)?;
    }
    let (nine, fifteen) = (wanted("longitudinal-nominal"), wanted("longitudinal-15"));
    if nine || fifteen {
        eprintln!("[bench] longitudinal");
        longitudinal_tables(&mut rows, nine, fifteen)?;
    }
    if wanted("lateral") {
        eprintln!("[bench] lateral-nominal");
        lateral_nominal(&mut rows)?;
    }
    println!(
        "| table | modes x nodes | f32 bytes | u16 bytes | ratio | with channels f32 / u16 | stated bound s | max error s (u16) | flights | max flown diff s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut passed = true;
    for r in &rows {
        let ok = r.ratio <= 0.5
            && r.max_error_u16_s <= r.stated_bound_s
            && r.infinity_mismatches == 0
            && r.max_flight_diff_s.is_some_and(|d| d <= FLOWN_TOL_S);
        passed &= ok;
        println!(
            "| {} | {} x {} | {} | {} | {:.3} | {} / {} ({:.3}) | {:.2e} | {:.2e} | {} | {} |{}",
            r.table,
            r.modes,
            r.nodes,
            r.bytes_f32,
            r.bytes_u16,
            r.ratio,
            r.bytes_f32_with_channels,
            r.bytes_u16_with_channels,
            r.bytes_u16_with_channels as f64 / r.bytes_f32_with_channels as f64,
            r.stated_bound_s,
            r.max_error_u16_s,
            r.flights.len(),
            r.max_flight_diff_s.map_or("one reached only".into(), |d| format!("{d:.2e}")),
            if ok { "" } else { " FAIL" }
        );
    }
    let out = args.json.clone().unwrap_or_else(|| project_root().join("target").join("bench").join("quantise.json"));
    let rec = Record {
        about: "cargo xtask bench quantise: case-study tables stored as f32 and as quantised u16 (docs/PERFORMANCE.md)",
        flown_tolerance_s: FLOWN_TOL_S,
        passed,
        rows: &rows,
    };
    let text = serde_json::to_string_pretty(&rec).map_err(|e| e.to_string())?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    grid::storage::write_bytes_atomic(&out, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", out.display()))?;
    eprintln!("[bench] wrote {}{}", out.display(), if passed { "" } else { " (some table misses the acceptance)" });
    Ok(passed)
}
