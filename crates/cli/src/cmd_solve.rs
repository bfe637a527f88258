//! `vfguide solve SPEC --grid GRID --goal TRIM -o FILE.vf`.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use automaton::{to_spec_toml, Automaton, Kinematics};
use dp::{InfinityRule, Progress, Solver, SolverSettings, Termination};
use grid::storage::{write_atomic, ChannelData, NamedChannel, Precision, VfFile, VfMetadata};
use guidance::partition::trim_usage;
use guidance::{CoastRule, Goal, MaProblem};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use crate::cli::{InfinityArg, PrecisionArg, SolveArgs};
use crate::cmd_check::unknown_trim;
use crate::error::{input, runtime, CmdResult};
use crate::files::{
    load_grid, load_spec, vf_error, GridSpec, META_COAST, META_GOAL, META_GOAL_TOL, META_HEADING_TOL, META_KINEMATICS,
    META_SPEC,
};

/// Units recorded for an automaton's value function.
pub fn units(a: &Automaton) -> Vec<(String, String)> {
    let mut u: Vec<(String, String)> = match a.kinematics() {
        Kinematics::Line => vec![("x".into(), "ft".into())],
        Kinematics::VerticalPlane => vec![("dx".into(), "ft".into()), ("dz".into(), "ft".into())],
        Kinematics::HorizontalPlane => {
            vec![("x".into(), "ft".into()), ("y".into(), "ft".into()), ("psi".into(), "deg".into())]
        }
    };
    let min_time =
        a.trims().iter().all(|t| t.coast_cost_rate == 1.0) && a.maneuvers().iter().all(|m| m.cost == m.duration_s);
    u.push(("cost".into(), if min_time { "s" } else { "cost" }.into()));
    u.extend([("length".into(), "ft".into()), ("time".into(), "s".into()), ("angle".into(), "deg".into())]);
    u
}

/// The coasting rule for an automaton and a grid spec's `coast_s`,
/// `coast_max_s` and `coast_ratio`.
pub fn coast_rule(a: &Automaton, spec: &GridSpec) -> Option<CoastRule> {
    match (spec.coast_s, spec.coast_max_s, a.kinematics()) {
        (Some(min_s), Some(max_s), _) => {
            Some(CoastRule::Geometric { min_s, max_s, ratio: spec.coast_ratio.unwrap_or(2.0) })
        }
        (Some(t), None, _) => Some(CoastRule::Fixed(t)),
        (None, _, Kinematics::Line) => Some(CoastRule::ToNextNode),
        (None, _, _) => None,
    }
}

pub fn run(args: SolveArgs) -> CmdResult {
    let a = load_spec(&args.spec)?;
    let g = load_grid(&args.grid)?;
    let grid = &g.grid;
    let dim = a.kinematics().state_dim();
    if grid.dim() != dim {
        return Err(input(format!(
            "{}: the grid has {} axes but automaton `{}` ({} kinematics) has a {dim}-dimensional state ({}); \
             give one [[axis]] per state component",
            args.grid.display(),
            grid.dim(),
            a.name(),
            a.kinematics(),
            a.kinematics().state_labels().join(", ")
        )));
    }
    let goal_idx = a.trim_index(args.goal).ok_or_else(|| unknown_trim(&a, "--goal", args.goal))?;
    let coast = coast_rule(&a, &g.spec).ok_or_else(|| {
        input(format!(
            "{}: automaton `{}` has {} kinematics: set `coast_s` (coasting time of one DP step, s) in the grid \
             spec; only line automata can coast exactly from breakpoint to breakpoint",
            args.grid.display(),
            a.name(),
            a.kinematics()
        ))
    })?;
    let tolerance = args.tolerance.or(g.spec.tolerance_s).unwrap_or(1e-9);
    let from_spec = match g.spec.infinity.as_deref() {
        Some("strict") => Some(InfinityArg::Strict),
        Some(_) => Some(InfinityArg::Renormalize),
        None => None,
    };
    let infinity = match args.infinity.or(from_spec).unwrap_or(InfinityArg::Renormalize) {
        InfinityArg::Strict => InfinityRule::Strict,
        InfinityArg::Renormalize => InfinityRule::Renormalize { min_weight: args.min_weight },
    };
    let settings =
        SolverSettings { tolerance, max_iterations: args.max_iterations, infinity, ..SolverSettings::default() };
    let solver = Solver::new(settings.clone()).map_err(|e| input(format!("solver settings: {e}")))?;
    let tol = g.spec.goal.position_tolerance_ft;
    let goal = Goal {
        trims: vec![goal_idx],
        position_tolerance: tol,
        heading_tolerance_deg: g.spec.goal.heading_tolerance_deg,
    };
    let problem = MaProblem::new(&a, grid, goal, coast, tol);

    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        // a second handler cannot be installed in the same process; ignore that case
        let _ = ctrlc::set_handler(move || c.store(true, Ordering::SeqCst));
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(args.max_iterations as u64), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template("{spinner} sweep {pos}/{len} [{elapsed_precise}] {msg}")
                .expect("template")
                .tick_chars("-\\|/ "),
        );
        b
    };
    let total = a.n_trims() * grid.len();
    if !args.quiet {
        eprintln!(
            "solving `{}`: {} trims x {} nodes = {} values, goal trim {}, tolerance {:e}",
            a.name(),
            a.n_trims(),
            grid.len(),
            total,
            args.goal,
            tolerance
        );
    }
    let mut observer = |p: &Progress| {
        bar.set_position(p.iteration as u64);
        bar.set_message(format!(
            "residual {:.3e}, finite {:.1} %",
            p.residual,
            100.0 * p.finite as f64 / p.total.max(1) as f64
        ));
        if cancel.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let t0 = Instant::now();
    let sol =
        guidance::plane::solve(&problem, &solver, &mut observer).map_err(|e| runtime(format!("solve failed: {e}")))?;
    bar.finish_and_clear();
    if sol.termination == Termination::Cancelled || cancel.load(Ordering::SeqCst) {
        return Err(runtime(format!(
            "cancelled after {} sweeps (residual {:.3e}); nothing was written to {}",
            sol.iterations,
            sol.residual,
            args.output.display()
        )));
    }
    let solve_wall = sol.wall.as_secs_f64();

    // partition function (trim bit masks) and policy
    let mut extra = Vec::new();
    let mut notes = Vec::new();
    if a.n_trims() <= 64 {
        let usage = trim_usage(&problem, &sol);
        extra.push(NamedChannel { name: "partition".into(), data: ChannelData::U64(usage.raw().to_vec()) });
    } else {
        notes.push(format!("no partition channel: {} trims exceed the 64 bits of the channel", a.n_trims()));
    }
    extra.push(NamedChannel { name: "policy".into(), data: ChannelData::U32(sol.policy.clone()) });
    if cancel.load(Ordering::SeqCst) {
        return Err(runtime(format!("cancelled; nothing was written to {}", args.output.display())));
    }

    let termination = match sol.termination {
        Termination::Converged => "converged",
        Termination::MaxIterations => "max-iterations",
        Termination::Cancelled => "cancelled",
    };
    let coast_str = coast.to_metadata();
    let finite = sol.values.finite_count();
    if settings.infinity == InfinityRule::Strict && finite * 100 < total {
        eprintln!(
            "warning: only {finite} of {total} values are finite. With strict reads the reached region grows only \
             through cells whose corners are all reached: the goal must span whole cells (at least two breakpoints \
             per axis inside it) and short coasting steps must end near breakpoints (in the horizontal plane, a \
             turn of coast_s * turn rate that is a fraction of the heading spacing keeps the values from spreading; \
             examples/lateral-fine-grid.toml shows a working choice). Refine the grid at the goal, change coast_s, \
             or use --infinity renormalize."
        );
    }
    let precision = match args.precision {
        PrecisionArg::F32 => Precision::F32,
        PrecisionArg::F64 => Precision::F64,
    };
    let solver_md: Vec<(String, String)> = vec![
        (
            "solver".into(),
            "value iteration (vfguide-dp: Gauss-Seidel sweeps; instantaneous trim switches as a closure per node)"
                .into(),
        ),
        ("tolerance".into(), format!("{tolerance:e}")),
        ("max_iterations".into(), args.max_iterations.to_string()),
        ("infinity_rule".into(), format!("{:?}", settings.infinity)),
        ("iterations".into(), sol.iterations.to_string()),
        ("residual".into(), format!("{:e}", sol.residual)),
        ("termination".into(), termination.into()),
        ("wall_s".into(), format!("{solve_wall:.3}")),
        (META_GOAL.into(), args.goal.to_string()),
        (META_GOAL_TOL.into(), tol.to_string()),
        (META_HEADING_TOL.into(), g.spec.goal.heading_tolerance_deg.to_string()),
        (META_COAST.into(), coast_str.clone()),
        (META_KINEMATICS.into(), a.kinematics().as_str().into()),
        ("precision".into(), format!("{precision:?}").to_lowercase()),
        ("spec_file".into(), args.spec.display().to_string()),
        ("grid_file".into(), args.grid.display().to_string()),
        (META_SPEC.into(), to_spec_toml(&a)),
    ];
    let metadata = VfMetadata {
        automaton_name: a.name().into(),
        automaton_fingerprint: a.fingerprint(),
        mode_ids: a.trims().iter().map(|t| t.id).collect(),
        units: units(&a),
        solver: solver_md,
        created_by: format!("vfguide {}", env!("CARGO_PKG_VERSION")),
    };
    let file = VfFile { metadata, table: sol.values, extra };
    write_atomic(&args.output, &file, precision).map_err(|e| match e {
        grid::storage::StorageError::Io { .. } => runtime(e.to_string()),
        other => vf_error(&args.output, other),
    })?;
    let bytes = std::fs::metadata(&args.output).map(|m| m.len()).unwrap_or(0);
    let wall = t0.elapsed().as_secs_f64();
    if sol.termination == Termination::MaxIterations {
        eprintln!(
            "warning: not converged: the iteration cap {} was reached with residual {:.3e} > tolerance {:e}; \
             the values are an upper bound of the fixed point",
            args.max_iterations, sol.residual, tolerance
        );
    }
    for n in &notes {
        eprintln!("note: {n}");
    }
    if args.json {
        let v = json!({
            "output": args.output.display().to_string(),
            "automaton": a.name(),
            "fingerprint": a.fingerprint(),
            "goal_trim": args.goal,
            "grid_points": grid.len(),
            "values": total,
            "finite": finite,
            "iterations": sol.iterations,
            "residual": sol.residual,
            "termination": termination,
            "solve_wall_s": solve_wall,
            "wall_s": wall,
            "bytes": bytes,
            "coast": coast_str,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        println!(
            "wrote {} ({} bytes): {} after {} sweeps, residual {:.3e}, solve {:.2} s (total {:.2} s); \
             {:.1} % of {} values finite",
            args.output.display(),
            bytes,
            termination,
            sol.iterations,
            sol.residual,
            solve_wall,
            wall,
            100.0 * finite as f64 / total.max(1) as f64,
            total
        );
    }
    Ok(0)
}
