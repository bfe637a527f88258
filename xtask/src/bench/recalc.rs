//! `cargo xtask bench recalc`: recalculation as a flight-time strategy
//! (docs/PERFORMANCE.md). For each case-study automaton, every single trim
//! loss (but the goal trim) and every single maneuver loss is recalculated
//! twice: cold, from `J = inf`, and warm-started from the nominal value
//! function ([`guidance::recalc`]). Both must give the same table to the
//! solver tolerance; the warm wall times are the figures of merit.
//!
//! The `recalculation` list of `target/bench/results.json` gets one entry per
//! automaton (other keys of that file, such as `bench solvers`' rows, are
//! kept).

use std::path::{Path, PathBuf};
use std::time::Instant;

use automaton::{apply_edits, Automaton, Edit};
use dp::{InfinityRule, Silent, Solution, Solver, SolverSettings, Termination};
use grid::{Axis, Grid};
use guidance::catalogue::Losses;
use guidance::MaProblem;
use serde::Serialize;

use super::{quantile, sorted};
use crate::casestudy::{di, load, longitudinal};
use crate::project_root;

/// `cargo xtask bench recalc` options.
#[derive(clap::Args)]
pub struct RecalcArgs {
    /// Only the automata whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
    /// At most this many failures per automaton (spread evenly over the list; default all).
    #[arg(long)]
    pub max_failures: Option<usize>,
    /// Where to merge the `recalculation` list (default target/bench/results.json).
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
}

/// One automaton's recalculations.
#[derive(Debug, Clone, Serialize)]
pub struct Entry {
    /// The automaton (and grid).
    pub automaton: String,
    /// Failures recalculated (single trim and single maneuver losses).
    pub failures: usize,
    /// Median wall time of the warm-started recalculation, s.
    pub median_wall_s: f64,
    /// Largest wall time of the warm-started recalculation, s.
    pub max_wall_s: f64,
    /// Median and largest wall time of the cold solve, s.
    pub cold_median_wall_s: f64,
    /// Largest wall time of the cold solve, s.
    pub cold_max_wall_s: f64,
    /// Median sweeps, warm and cold.
    pub median_sweeps: [f64; 2],
    /// Median share of the values the warm start seeded from the nominal table.
    pub median_seeded_share: f64,
    /// Largest |warm - cold| over values finite in both, s.
    pub max_abs_diff_s: f64,
    /// Values finite in one table and infinite in the other (must be 0).
    pub finiteness_mismatches: usize,
    /// The solver tolerance, s.
    pub tolerance_s: f64,
    /// The slowest warm recalculation: which failure.
    pub slowest: String,
}

/// Every single trim loss except the goal trims', then every single
/// maneuver loss: the single-loss scenarios of the failure catalogue
/// ([`guidance::catalogue::plan`] with [`Losses::All`]: trims in trim order,
/// then maneuvers in spec order), as edits.
fn single_losses(a: &Automaton, goal: &[automaton::TrimId]) -> Result<Vec<Edit>, String> {
    let &first = goal.first().ok_or("no goal trim")?;
    let plan = guidance::catalogue::plan(a, first, Losses::All, &[], "bench recalc").map_err(|e| e.to_string())?;
    Ok(plan
        .scenarios
        .iter()
        .filter(|s| !s.mask.is_nominal() && !s.mask.lost_trims.iter().any(|t| goal.contains(t)))
        .flat_map(|s| s.mask.edits())
        .collect())
}

/// `n` items spread evenly over `items` (all of them when `n >= len`).
fn spread<T: Clone>(items: &[T], n: Option<usize>) -> Vec<T> {
    match n {
        Some(n) if n < items.len() => (0..n).map(|i| items[i * items.len() / n].clone()).collect(),
        _ => items.to_vec(),
    }
}

fn solve(p: &MaProblem<'_>, s: &Solver, initial: Option<&grid::ValueTable>) -> Result<Solution, String> {
    let sol = guidance::plane::solve_from(p, s, initial, &mut Silent).map_err(|e| e.to_string())?;
    if sol.termination != Termination::Converged {
        return Err(format!("{:?} after {} sweeps", sol.termination, sol.iterations));
    }
    Ok(sol)
}

/// Recalculate every single loss of `pn`'s automaton, cold and warm.
fn measure(name: &str, pn: &MaProblem<'_>, s: &Solver, max: Option<usize>) -> Result<Entry, String> {
    let a = pn.automaton();
    let nominal = solve(pn, s, None).map_err(|e| format!("{name}: nominal: {e}"))?;
    let usage = guidance::partition::primitive_usage(pn, &nominal);
    let keep: Vec<_> = pn.goal().trims.iter().map(|&q| a.trims()[q].id).collect();
    let edits = spread(&single_losses(a, &keep).map_err(|e| format!("{name}: {e}"))?, max);
    let (mut warm_t, mut cold_t, mut warm_n, mut cold_n, mut shares) = (vec![], vec![], vec![], vec![], vec![]);
    let (mut max_diff, mut mismatches, mut slowest) = (0.0f64, 0usize, (0.0, String::new()));
    for (i, e) in edits.iter().enumerate() {
        let b = apply_edits(a, std::slice::from_ref(e)).map_err(|err| format!("{name}: {e}: {err}"))?;
        let pr = pn.for_automaton(&b).ok_or(format!("{name}: {e}: the goal trim is gone"))?;
        let t0 = Instant::now();
        let cold = solve(&pr, s, None).map_err(|err| format!("{name}: {e}: cold: {err}"))?;
        let tc = t0.elapsed().as_secs_f64();
        let t0 = Instant::now();
        let (seed, seeded) = guidance::recalc::warm_start(pn, &nominal.values, &usage, &pr)
            .map_err(|err| format!("{name}: {e}: {err}"))?;
        let warm = solve(&pr, s, Some(&seed)).map_err(|err| format!("{name}: {e}: warm: {err}"))?;
        let tw = t0.elapsed().as_secs_f64();
        for (c, w) in cold.values.values().iter().zip(warm.values.values()) {
            match (c.is_finite(), w.is_finite()) {
                (true, true) => max_diff = max_diff.max((c - w).abs()),
                (false, false) => {}
                _ => mismatches += 1,
            }
        }
        let share = seeded as f64 / warm.values.values().len().max(1) as f64;
        eprintln!(
            "[bench] {name} {}/{}: {e}: cold {tc:.3} s ({} sweeps), warm {tw:.3} s ({} sweeps, {:.0} % seeded)",
            i + 1,
            edits.len(),
            cold.iterations,
            warm.iterations,
            100.0 * share
        );
        if tw > slowest.0 {
            slowest = (tw, e.to_string());
        }
        warm_t.push(tw);
        cold_t.push(tc);
        warm_n.push(warm.iterations as f64);
        cold_n.push(cold.iterations as f64);
        shares.push(share);
    }
    let (warm_t, cold_t) = (sorted(warm_t), sorted(cold_t));
    Ok(Entry {
        automaton: name.into(),
        failures: edits.len(),
        median_wall_s: quantile(&warm_t, 0.5),
        max_wall_s: warm_t.last().copied().unwrap_or(f64::NAN),
        cold_median_wall_s: quantile(&cold_t, 0.5),
        cold_max_wall_s: cold_t.last().copied().unwrap_or(f64::NAN),
        median_sweeps: [quantile(&sorted(warm_n), 0.5), quantile(&sorted(cold_n), 0.5)],
        median_seeded_share: quantile(&sorted(shares), 0.5),
        max_abs_diff_s: max_diff,
        finiteness_mismatches: mismatches,
        tolerance_s: s.settings().tolerance,
        slowest: slowest.1,
    })
}

fn solver(tolerance: f64, infinity: InfinityRule) -> Result<Solver, String> {
    Solver::new(SolverSettings { tolerance, max_iterations: 20_000, parallel: true, infinity })
        .map_err(|e| e.to_string())
}

/// The horizontal-plane automaton on `examples/lateral-fast-grid.toml`, as `vfguide solve` sets it up.
fn lateral_fast(a: &Automaton) -> Result<(Grid, guidance::Goal, guidance::CoastRule, Solver), String> {
    let path = project_root().join("examples").join("lateral-fast-grid.toml");
    let g = vfguide_cli::files::load_grid(&path).map_err(|e| e.to_string())?;
    let coast = g.spec.coast_rule(a).ok_or(format!("{}: no coasting rule", path.display()))?;
    let q = a.trim_index(crate::casestudy::lateral::STRAIGHT).ok_or("no straight trim")?;
    let goal = guidance::Goal {
        trims: vec![q],
        position_tolerance: g.spec.goal.position_tolerance_ft,
        heading_tolerance_deg: g.spec.goal.heading_tolerance_deg,
    };
    let tol = g.spec.tolerance_s.ok_or(format!("{}: no tolerance_s", path.display()))?;
    Ok((g.grid, goal, coast, solver(tol, InfinityRule::Strict)?))
}

/// Run the benchmark; `Ok(false)` when a warm table differs from the cold one.
pub fn run(args: &RecalcArgs) -> Result<bool, String> {
    let wanted = |name: &str| args.only.as_deref().is_none_or(|o| name.contains(o));
    let mut entries = Vec::new();
    if wanted("double-integrator-ma") {
        let line = Grid::new(vec![Axis::uniform(-di::MA_X, di::MA_X, di::MA_NODES).map_err(|e| e.to_string())?])
            .map_err(|e| e.to_string())?;
        let a = load("di-nominal.toml")?;
        let goal = guidance::Goal {
            trims: vec![di::zero_trim(&a)?],
            position_tolerance: di::MA_TOL,
            heading_tolerance_deg: 0.0,
        };
        let p = di::dp_problem(&a, &line, &goal);
        entries.push(measure("double-integrator-ma (23 trims)", &p, &solver(1e-7, di::MA_INF)?, args.max_failures)?);
    }
    if wanted("longitudinal-nominal") {
        let g = longitudinal::grid()?;
        let a = load("longitudinal-nominal.toml")?;
        let p = longitudinal::problem(&a, &g)?;
        entries.push(measure(
            "longitudinal-nominal (9 trims)",
            &p,
            &solver(1e-6, longitudinal::INF)?,
            args.max_failures,
        )?);
    }
    if wanted("lateral") {
        let a = load("lateral-nominal.toml")?;
        let (g, goal, coast, s) = lateral_fast(&a)?;
        let p = MaProblem::new(&a, &g, goal.clone(), coast, goal.position_tolerance);
        entries.push(measure("lateral-nominal (3 trims, fast grid)", &p, &s, args.max_failures)?);
    }
    println!("| automaton | failures | warm median / max s | cold median / max s | sweeps warm / cold | seeded | max diff s |");
    println!("|---|---|---|---|---|---|---|");
    for e in &entries {
        println!(
            "| {} | {} | {:.3} / {:.3} | {:.3} / {:.3} | {:.0} / {:.0} | {:.0} % | {:.1e} |",
            e.automaton,
            e.failures,
            e.median_wall_s,
            e.max_wall_s,
            e.cold_median_wall_s,
            e.cold_max_wall_s,
            e.median_sweeps[0],
            e.median_sweeps[1],
            100.0 * e.median_seeded_share,
            e.max_abs_diff_s
        );
    }
    let out = args.json.clone().unwrap_or_else(|| project_root().join("target").join("bench").join("results.json"));
    merge_into(&out, "recalculation", serde_json::to_value(&entries).map_err(|e| e.to_string())?)?;
    eprintln!("[bench] wrote the recalculation list to {}", out.display());
    // same table to the tolerance: the convergence test bounds one sweep's
    // change, not the distance to the fixed point, so allow ten tolerances
    Ok(entries.iter().all(|e| e.finiteness_mismatches == 0 && e.max_abs_diff_s <= 10.0 * e.tolerance_s))
}

/// Set `key` of the JSON object in `path` (created if missing) to `value`, keeping the other keys.
pub fn merge_into(path: &Path, key: &str, value: serde_json::Value) -> Result<(), String> {
    let mut obj = match std::fs::read(path) {
        Ok(bytes) => match serde_json::from_slice::<serde_json::Value>(&bytes) {
            Ok(serde_json::Value::Object(m)) => m,
            _ => serde_json::Map::new(),
        },
        Err(_) => serde_json::Map::new(),
    };
    obj.insert(key.into(), value);
    let text = serde_json::to_string_pretty(&serde_json::Value::Object(obj)).map_err(|e| e.to_string())?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    grid::storage::write_bytes_atomic(path, text.as_bytes())
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}
