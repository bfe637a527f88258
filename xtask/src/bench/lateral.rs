//! `cargo xtask bench lateral`: solve, query and (optionally) fly each grid,
//! and compare with the exact Dubins references of the pose set.

use std::path::Path;
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use models::dubins::{heading_error_deg, Pose};
use serde::Serialize;

use super::poses::{self, BenchPose, GoalSet};
use super::process::{self, Flight};
use super::report;
use super::{quantile, sorted, LateralArgs};
use crate::project_root;

/// The automaton every grid is solved for (a Dubins car, R = 143.24 ft).
pub const SPEC: &str = "examples/lateral-nominal.toml";
/// Start and goal trim: straight flight.
pub const TRIM: u32 = 2;
/// Threads flying `vfguide plan` runs.
const FLY_THREADS: usize = 2;

/// One grid's measurements (a record of the JSON output).
#[derive(Debug, Clone, Serialize)]
pub struct GridRecord {
    pub grid: String,
    pub points_per_trim: u64,
    pub modes: u64,
    pub sweeps: u64,
    pub residual: f64,
    pub termination: String,
    /// Wall time of the `vfguide solve` process, s.
    pub wall_s: f64,
    /// The solver's own wall time (`solve_wall_s` of `solve --json`), s.
    pub solve_wall_s: f64,
    pub peak_rss_mib: f64,
    pub file_bytes: u64,
    pub coast_s: Option<f64>,
    pub goal_tolerance_ft: f64,
    pub heading_tolerance_deg: f64,
    pub poses: usize,
    pub finite: usize,
    pub finite_share: f64,
    /// |value / dubins_s - 1| over the finite values (fractions, not %).
    pub median_rel_err: Option<f64>,
    pub p95_rel_err: Option<f64>,
    pub signed_median_rel_err: Option<f64>,
    /// The same against the exact time to the goal set the grid is solved for.
    pub median_rel_err_set_goal: Option<f64>,
    pub p95_rel_err_set_goal: Option<f64>,
    pub signed_median_rel_err_set_goal: Option<f64>,
    /// Where the set-goal reference came from: the CSV column or computed for this grid's tolerances.
    pub set_goal_reference: String,
    pub flown: Option<FlownRecord>,
}

/// The flown runs of one grid.
#[derive(Debug, Clone, Serialize)]
pub struct FlownRecord {
    pub n: usize,
    pub reached: usize,
    pub reached_share: f64,
    /// How many of the n start poses have a finite value (inside the grid and reached by the DP).
    pub finite_value: usize,
    pub reached_share_of_finite: Option<f64>,
    /// Median of time / dubins_s - 1 over the reached runs.
    pub median_rel_excess: Option<f64>,
    /// Median of time / set-goal time - 1 over the reached runs.
    pub median_rel_excess_set_goal: Option<f64>,
    pub no_solution: usize,
    pub time_limit: usize,
    /// Medians over the reached runs of the final distance to the goal (ft) and heading error (deg).
    pub median_final_distance_ft: Option<f64>,
    pub median_final_heading_err_deg: Option<f64>,
}

/// Run the benchmark: `Ok(true)` when every grid was measured.
pub fn run(args: &LateralArgs) -> Result<bool, String> {
    let root = project_root();
    let file = root.join(poses::FILE);
    let set = if args.regen_poses {
        let rows = poses::write(&file)?;
        eprintln!("wrote {} ({} poses)", file.display(), rows.len());
        rows
    } else {
        if args.grids.is_empty() {
            return Err("give at least one --grid GRID.toml (or --regen-poses to rewrite the pose set)".into());
        }
        poses::load_checked(&file)?
    };
    if args.grids.is_empty() {
        return Ok(true);
    }
    for g in &args.grids {
        if !g.is_file() {
            return Err(format!("{}: grid file not found", g.display()));
        }
    }
    if args.fly > set.len() {
        return Err(format!("--fly {}: the pose set has only {} poses", args.fly, set.len()));
    }
    let bin = process::vfguide(args.no_build)?;
    let work = root.join("target/bench/lateral");
    std::fs::create_dir_all(&work).map_err(|e| format!("{}: cannot create: {e}", work.display()))?;
    let mut records = Vec::new();
    for (i, g) in args.grids.iter().enumerate() {
        let stem = g.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "grid".into());
        let vf = work.join(format!("{i}-{stem}.vf"));
        records.push(measure(&bin, g, &vf, &set, args.fly)?);
    }
    println!("{}", report::table(&records));
    let out = args.json.clone().unwrap_or_else(|| root.join("target/bench/lateral.json"));
    report::write_json(&out, &records)?;
    eprintln!("wrote {}", out.display());
    Ok(true)
}

/// What `vfguide solve` reported.
struct Solved {
    points: u64,
    modes: u64,
    sweeps: u64,
    residual: f64,
    termination: String,
    wall_s: f64,
    solve_wall_s: f64,
    peak_rss_mib: f64,
    file_bytes: u64,
}

fn solve(bin: &Path, grid: &Path, vf: &Path) -> Result<Solved, String> {
    let spec = project_root().join(SPEC);
    let mut cmd = Command::new(bin);
    cmd.arg("solve").arg(&spec).arg("--grid").arg(grid).args(["--goal", &TRIM.to_string()]);
    cmd.arg("-o").arg(vf).args(["--quiet", "--json"]);
    eprintln!("solving {} on {} ...", SPEC, grid.display());
    let f = process::run_measured(cmd)?;
    if f.code != Some(0) {
        return Err(f.failure(&format!("vfguide solve on {}", grid.display())));
    }
    let v: serde_json::Value = serde_json::from_str(&f.stdout)
        .map_err(|e| format!("vfguide solve on {}: its --json output is not JSON: {e}", grid.display()))?;
    let num = |k: &str| {
        v[k].as_f64().ok_or_else(|| format!("vfguide solve on {}: no \"{k}\" in its --json output", grid.display()))
    };
    let points = num("grid_points")? as u64;
    let values = num("values")? as u64;
    let file_bytes = std::fs::metadata(vf).map(|m| m.len()).map_err(|e| format!("{}: {e}", vf.display()))?;
    Ok(Solved {
        points,
        modes: values.checked_div(points).unwrap_or(0),
        sweeps: num("iterations")? as u64,
        residual: num("residual")?,
        termination: v["termination"].as_str().unwrap_or("?").to_string(),
        wall_s: f.wall_s,
        solve_wall_s: num("solve_wall_s")?,
        peak_rss_mib: f.max_rss_kib as f64 / 1024.0,
        file_bytes,
    })
}

/// The goal tolerances and coasting step of a grid spec.
fn grid_goal(grid: &Path) -> Result<(GoalSet, Option<f64>), String> {
    let text = std::fs::read_to_string(grid).map_err(|e| format!("{}: cannot read: {e}", grid.display()))?;
    let v: toml::Value = toml::from_str(&text).map_err(|e| format!("{}: not TOML: {e}", grid.display()))?;
    let get = |k: &str| -> Result<f64, String> {
        match v.get("goal").and_then(|g| g.get(k)) {
            None => Ok(0.0),
            Some(x) => x
                .as_float()
                .or_else(|| x.as_integer().map(|i| i as f64))
                .ok_or_else(|| format!("{}: [goal].{k} must be a number", grid.display())),
        }
    };
    let goal = GoalSet { position_ft: get("position_tolerance_ft")?, heading_deg: get("heading_tolerance_deg")? };
    let coast = v.get("coast_s").and_then(|c| c.as_float().or_else(|| c.as_integer().map(|i| i as f64)));
    Ok((goal, coast))
}

/// Relative errors `value / reference - 1` where the value is finite.
fn rel_errors(values: &[Option<f64>], reference: &[f64]) -> Vec<f64> {
    values.iter().zip(reference).filter_map(|(v, r)| v.map(|v| v / r - 1.0)).collect()
}

/// (median |e|, p95 |e|, signed median), `None` for no values.
fn summary(errs: &[f64]) -> (Option<f64>, Option<f64>, Option<f64>) {
    if errs.is_empty() {
        return (None, None, None);
    }
    let abs = sorted(errs.iter().map(|e| e.abs()).collect());
    let signed = sorted(errs.to_vec());
    (Some(quantile(&abs, 0.5)), Some(quantile(&abs, 0.95)), Some(quantile(&signed, 0.5)))
}

fn measure(bin: &Path, grid: &Path, vf: &Path, set: &[BenchPose], fly: usize) -> Result<GridRecord, String> {
    let (goal, coast_s) = grid_goal(grid)?;
    let s = solve(bin, grid, vf)?;
    let states: Vec<[f64; 3]> = set.iter().map(|p| [p.pose.x, p.pose.y, p.pose.psi_deg]).collect();
    let values = process::query(bin, vf, TRIM, &states)?;
    let dubins: Vec<f64> = set.iter().map(|p| p.dubins_s).collect();
    let (set_goal, reference) = if goal == poses::DEFAULT_GOAL {
        (set.iter().map(|p| p.set_goal_s).collect(), format!("{} set_goal_s", poses::FILE))
    } else {
        eprintln!("computing the set-goal reference for {} ft / {} deg ...", goal.position_ft, goal.heading_deg);
        let from: Vec<Pose> = set.iter().map(|p| p.pose).collect();
        (poses::set_goal_times(&from, goal), format!("computed for {} ft / {} deg", goal.position_ft, goal.heading_deg))
    };
    let (median, p95, signed) = summary(&rel_errors(&values, &dubins));
    let (median_set, p95_set, signed_set) = summary(&rel_errors(&values, &set_goal));
    let finite = values.iter().flatten().count();
    let flown = if fly > 0 { Some(fly_runs(bin, vf, &set[..fly], &values[..fly], &set_goal[..fly])?) } else { None };
    Ok(GridRecord {
        grid: grid.display().to_string(),
        points_per_trim: s.points,
        modes: s.modes,
        sweeps: s.sweeps,
        residual: s.residual,
        termination: s.termination,
        wall_s: s.wall_s,
        solve_wall_s: s.solve_wall_s,
        peak_rss_mib: s.peak_rss_mib,
        file_bytes: s.file_bytes,
        coast_s,
        goal_tolerance_ft: goal.position_ft,
        heading_tolerance_deg: goal.heading_deg,
        poses: set.len(),
        finite,
        finite_share: finite as f64 / set.len().max(1) as f64,
        median_rel_err: median,
        p95_rel_err: p95,
        signed_median_rel_err: signed,
        median_rel_err_set_goal: median_set,
        p95_rel_err_set_goal: p95_set,
        signed_median_rel_err_set_goal: signed_set,
        set_goal_reference: reference,
        flown,
    })
}

/// Fly every pose of `set` with `vfguide plan` on [`FLY_THREADS`] threads.
fn fly_all(bin: &Path, vf: &Path, set: &[BenchPose]) -> Result<Vec<Flight>, String> {
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Flight, String>>>> = Mutex::new(vec![None; set.len()]);
    std::thread::scope(|scope| {
        for _ in 0..FLY_THREADS {
            scope.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(p) = set.get(i) else { break };
                let r = process::plan(bin, vf, TRIM, [p.pose.x, p.pose.y, p.pose.psi_deg]);
                let failed = r.is_err();
                results.lock().expect("no panics while holding the lock")[i] = Some(r);
                if failed {
                    next.store(set.len(), Ordering::Relaxed); // stop early
                }
            });
        }
    });
    let results = results.into_inner().expect("no panics while holding the lock");
    let mut flights = Vec::with_capacity(set.len());
    for r in results {
        match r {
            Some(Ok(f)) => flights.push(f),
            Some(Err(e)) => return Err(e),
            None => return Err("a flown run was skipped after another failed".into()),
        }
    }
    Ok(flights)
}

fn fly_runs(
    bin: &Path,
    vf: &Path,
    set: &[BenchPose],
    values: &[Option<f64>],
    set_goal: &[f64],
) -> Result<FlownRecord, String> {
    eprintln!("flying {} poses with vfguide plan ({FLY_THREADS} threads) ...", set.len());
    let flights = fly_all(bin, vf, set)?;
    let n = flights.len();
    let count = |o: &str| flights.iter().filter(|f| f.outcome == o).count();
    let reached: Vec<usize> = (0..n).filter(|&i| flights[i].outcome == "reached").collect();
    let finite_value = values.iter().flatten().count();
    let median = |v: Vec<f64>| (!v.is_empty()).then(|| quantile(&sorted(v), 0.5));
    let time = |i: usize| flights[i].time_s.unwrap_or(f64::NAN);
    let end = |i: usize| {
        let s = &flights[i].final_state;
        (s.len() == 3).then(|| (s[0].hypot(s[1]), heading_error_deg(s[2], 0.0)))
    };
    Ok(FlownRecord {
        n,
        reached: reached.len(),
        reached_share: reached.len() as f64 / n.max(1) as f64,
        finite_value,
        reached_share_of_finite: (finite_value > 0).then(|| reached.len() as f64 / finite_value as f64),
        median_rel_excess: median(reached.iter().map(|&i| time(i) / set[i].dubins_s - 1.0).collect()),
        median_rel_excess_set_goal: median(reached.iter().map(|&i| time(i) / set_goal[i] - 1.0).collect()),
        no_solution: count("no-solution"),
        time_limit: count("time-limit"),
        median_final_distance_ft: median(reached.iter().filter_map(|&i| end(i).map(|e| e.0)).collect()),
        median_final_heading_err_deg: median(reached.iter().filter_map(|&i| end(i).map(|e| e.1)).collect()),
    })
}
