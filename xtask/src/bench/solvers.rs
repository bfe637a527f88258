//! `cargo xtask bench solvers`: throughput of the value-function solves of
//! the case studies (docs/PERFORMANCE.md): for each problem kind the work of
//! a sweep (nodes x actions, [`dp::work_per_sweep`]), the sweeps to
//! convergence and the wall time on 1 and 2 threads, as ns per node and
//! action. The problems and solver settings are the case studies' own.

use std::path::PathBuf;
use std::time::Instant;

use dp::{HybridProblem, InfinityRule, Silent, Solution, Solver, SolverSettings};
use grid::{Axis, Grid};
use serde::Serialize;

use crate::casestudy::{di, lateral, load, longitudinal};
use crate::project_root;

/// One measured solve.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// The problem (a case-study solve).
    pub problem: String,
    /// Modes (trims).
    pub modes: usize,
    /// Grid nodes per mode.
    pub nodes: usize,
    /// Actions evaluated per sweep (one interpolated read each), summed over
    /// the updated `(mode, node)` pairs.
    pub actions: u64,
    /// Instantaneous switches per sweep (the switch closure, no reads).
    pub switches: u64,
    /// Bellman sweeps to convergence.
    pub sweeps: usize,
    /// Wall time of the solve, s.
    pub wall_s: f64,
    /// `wall_s / (sweeps * actions)`, ns: the cost of one read and
    /// comparison, policy-evaluation sweeps included in the wall time.
    pub ns_per_node_action: f64,
    /// Worker threads.
    pub threads: usize,
}

/// `cargo xtask bench solvers` options.
#[derive(clap::Args)]
pub struct SolversArgs {
    /// Thread counts to measure (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Only the problems whose name contains this.
    #[arg(long)]
    pub only: Option<String>,
    /// Where to write the JSON (default target/bench/results.json).
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
}

/// The JSON record.
#[derive(Serialize)]
struct Record<'a> {
    /// What this is.
    about: &'static str,
    /// The machine: logical CPUs.
    cpus: usize,
    rows: &'a [Row],
}

fn settings(tol: f64, infinity: InfinityRule) -> Result<Solver, String> {
    Solver::new(SolverSettings { tolerance: tol, max_iterations: 20_000, parallel: true, infinity })
        .map_err(|e| e.to_string())
}

/// Solve `p` on `threads` worker threads and measure it.
fn measure<P: HybridProblem>(
    name: &str,
    p: &P,
    threads: usize,
    solve: impl Fn(&P) -> Result<Solution, String> + Send + Sync,
) -> Result<Row, String> {
    let work = dp::work_per_sweep(p);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| e.to_string())?;
    let t0 = Instant::now();
    let sol = pool.install(|| solve(p))?;
    let wall_s = t0.elapsed().as_secs_f64();
    if sol.termination != dp::Termination::Converged {
        return Err(format!("{name}: {:?} after {} sweeps", sol.termination, sol.iterations));
    }
    let reads = (sol.iterations as u64 * work.node_actions).max(1) as f64;
    Ok(Row {
        problem: name.into(),
        modes: p.n_modes(),
        nodes: p.grid().len(),
        actions: work.node_actions,
        switches: work.node_switches,
        sweeps: sol.iterations,
        wall_s,
        ns_per_node_action: wall_s * 1e9 / reads,
        threads,
    })
}

/// Run the benchmark; `Ok(true)` when every solve converged.
pub fn run(args: &SolversArgs) -> Result<bool, String> {
    let wanted = |name: &str| args.only.as_deref().is_none_or(|o| name.contains(o));
    let mut rows = Vec::new();
    let mut push = |r: Row| {
        eprintln!(
            "[bench] {:<40} {} thread(s): {:>3} sweeps, {:>8.3} s, {:>6.1} ns per node and action",
            r.problem, r.threads, r.sweeps, r.wall_s, r.ns_per_node_action
        );
        rows.push(r);
    };
    // double integrator, maneuver automaton (thesis Table A.1)
    let line = Grid::new(vec![Axis::uniform(-di::MA_X, di::MA_X, di::MA_NODES).map_err(|e| e.to_string())?])
        .map_err(|e| e.to_string())?;
    let di_a = load("di-nominal.toml")?;
    let di_goal = guidance::Goal {
        trims: vec![di::zero_trim(&di_a)?],
        position_tolerance: di::MA_TOL,
        heading_tolerance_deg: 0.0,
    };
    let di_p = di::dp_problem(&di_a, &line, &di_goal);
    // double integrator, continuous (thesis 3.2.2), fine grid
    let ct = di::ct_problem(&di::CT_FINE, -1.0, 1.0, None);
    // longitudinal 9-trim automaton (thesis Table A.5)
    let long_grid = longitudinal::grid()?;
    let long_a = load("longitudinal-nominal.toml")?;
    let long_p = longitudinal::problem(&long_a, &long_grid)?;
    let long15_a = load("longitudinal-15.toml")?;
    let long15_p = longitudinal::problem_15(&long15_a, &long_grid)?;
    // lateral 3-trim automaton (thesis Table A.11) on the case-study grid
    let lat_grid = lateral::fine_grid()?;
    let lat_a = load("lateral-nominal.toml")?;
    let lat_p =
        lateral::problem(&lat_a, &lat_grid, lateral::FINE_COAST, (lateral::GOAL_TOL_FT, lateral::GOAL_TOL_DEG))?;
    for &t in &args.threads {
        if wanted("double-integrator-ma") {
            let s = settings(1e-7, di::MA_INF)?;
            push(measure("double-integrator-ma (23 trims)", &di_p, t, |p| {
                s.solve(p, &mut Silent).map_err(|e| e.to_string())
            })?);
        }
        if wanted("double-integrator-continuous") {
            let s = settings(1e-6, di::CT_INF)?;
            push(measure("double-integrator-continuous (fine grid)", &ct, t, |p| {
                s.solve(p, &mut Silent).map_err(|e| e.to_string())
            })?);
        }
        if wanted("longitudinal-nominal") {
            let s = settings(1e-6, longitudinal::INF)?;
            push(measure("longitudinal-nominal (9 trims)", &long_p, t, |p| {
                guidance::plane::solve(p, &s, &mut Silent).map_err(|e| e.to_string())
            })?);
        }
        if wanted("longitudinal-15") {
            let s = settings(1e-6, longitudinal::INF)?;
            push(measure("longitudinal-15-trim", &long15_p, t, |p| {
                guidance::plane::solve(p, &s, &mut Silent).map_err(|e| e.to_string())
            })?);
        }
        if wanted("lateral") {
            let s = settings(lateral::SOLVE_TOL, lateral::FINE_RULE)?;
            push(measure("lateral-nominal (3 trims, case-study grid)", &lat_p, t, |p| {
                guidance::plane::solve(p, &s, &mut Silent).map_err(|e| e.to_string())
            })?);
        }
    }
    println!("| problem | threads | modes x nodes | actions per sweep | sweeps | wall s | ns per node-action |");
    println!("|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {} x {} | {} | {} | {:.3} | {:.1} |",
            r.problem, r.threads, r.modes, r.nodes, r.actions, r.sweeps, r.wall_s, r.ns_per_node_action
        );
    }
    let out = args.json.clone().unwrap_or_else(|| project_root().join("target").join("bench").join("results.json"));
    let rec = Record {
        about: "cargo xtask bench solvers: case-study value-function solves (docs/PERFORMANCE.md)",
        cpus: std::thread::available_parallelism().map_or(1, |n| n.get()),
        rows: &rows,
    };
    // the keys of this record, beside any others in the file (`bench recalc`'s list)
    let serde_json::Value::Object(fields) = serde_json::to_value(&rec).map_err(|e| e.to_string())? else {
        unreachable!("a struct serialises to an object")
    };
    for (k, v) in fields {
        super::recalc::merge_into(&out, &k, v)?;
    }
    eprintln!("[bench] wrote {}", out.display());
    Ok(true)
}
