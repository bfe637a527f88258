//! `vfguide solve SPEC --grid GRID --goal TRIM -o FILE.vf`.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use automaton::{Automaton, Kinematics};
use dp::{InfinityRule, Progress, Solver, SolverSettings, Termination};
use grid::storage::{write_atomic, ChannelData, NamedChannel, Precision, VfFile};
use guidance::partition::trim_usage;
use guidance::stored::{self, termination_name, SolveRecord, SolvedFor, CHANNEL_PARTITION, CHANNEL_POLICY};
use guidance::CoastRule;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use crate::cli::{InfinityArg, PrecisionArg, SolveArgs};
use crate::cmd_check::unknown_trim;
use crate::error::{input, runtime, CmdResult};
use crate::files::{load_grid, load_spec, vf_error, GridSpec};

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
    // the problem, as the .vf will record it (guidance::stored)
    let solved = SolvedFor {
        automaton: a,
        goal_trim: goal_idx,
        position_tolerance_ft: g.spec.goal.position_tolerance_ft,
        heading_tolerance_deg: g.spec.goal.heading_tolerance_deg,
        coast,
        infinity: settings.infinity,
    };
    let a = &solved.automaton;
    guidance::check_problem(a, grid, &solved.goal(), coast)
        .map_err(|e| input(format!("{} with {}: {e}", args.spec.display(), args.grid.display())))?;
    let problem = solved.problem(grid);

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
        extra.push(NamedChannel { name: CHANNEL_PARTITION.into(), data: ChannelData::U64(usage.raw().to_vec()) });
    } else {
        notes.push(format!("no partition channel: {} trims exceed the 64 bits of the channel", a.n_trims()));
    }
    extra.push(NamedChannel { name: CHANNEL_POLICY.into(), data: ChannelData::U32(sol.policy.clone()) });
    if cancel.load(Ordering::SeqCst) {
        return Err(runtime(format!("cancelled; nothing was written to {}", args.output.display())));
    }

    let termination = termination_name(sol.termination);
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
    let record = SolveRecord {
        solver: "value iteration (vfguide-dp: Gauss-Seidel sweeps; instantaneous trim switches as a closure per node)"
            .into(),
        tolerance,
        max_iterations: args.max_iterations,
        iterations: sol.iterations,
        residual: sol.residual,
        termination: sol.termination,
        wall_s: solve_wall,
        precision,
        spec_file: args.spec.display().to_string(),
        grid_file: args.grid.display().to_string(),
        created_by: format!("vfguide {}", env!("CARGO_PKG_VERSION")),
    };
    let metadata = stored::metadata(&solved, &record);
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

/// The convergence tolerance and infinity rule `vfguide solve` uses (and
/// `vfguide catalogue build`): the command line's, else the grid spec's
/// `tolerance_s` and `infinity`, else 1e-9 s and renormalize with
/// `min_weight`.
pub(crate) fn tolerance_and_rule(
    tolerance: Option<f64>,
    infinity: Option<InfinityArg>,
    min_weight: f64,
    spec: &GridSpec,
) -> (f64, InfinityRule) {
    let tolerance = tolerance.or(spec.tolerance_s).unwrap_or(1e-9);
    let from_spec = match spec.infinity.as_deref() {
        Some("strict") => Some(InfinityArg::Strict),
        Some(_) => Some(InfinityArg::Renormalize),
        None => None,
    };
    let rule = match infinity.or(from_spec).unwrap_or(InfinityArg::Renormalize) {
        InfinityArg::Strict => InfinityRule::Strict,
        InfinityArg::Renormalize => InfinityRule::Renormalize { min_weight },
    };
    (tolerance, rule)
}
