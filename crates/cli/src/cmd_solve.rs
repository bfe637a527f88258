//! `vfguide solve SPEC --grid GRID --goal TRIM -o FILE.vf [--warm-start NOMINAL.vf]`.

use std::ops::ControlFlow;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use dp::{Checkpoint, HybridProblem, InfinityRule, Progress, Solution, Solver, SolverSettings, Termination};
use grid::storage::{write_atomic, Precision, VfFile};
use grid::{Grid, ValueTable};
use guidance::stored::{self, termination_name, SolveRecord, SolvedFor, CHANNEL_POLICY};
use guidance::MaProblem;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;

use crate::cli::{InfinityArg, SolveArgs, SolverArgs};
use crate::cmd_check::unknown_trim;
use crate::error::{input, runtime, CliError, CmdResult};
use crate::files::{load_grid, load_spec, load_vf, stored_error, vf_error, GridSpec, LoadedGrid};

/// What a solve is set up from: the problem as the `.vf` will record it,
/// its grid and the solver settings.
struct Setup {
    solved: SolvedFor,
    grid: Grid,
    settings: SolverSettings,
}

/// Read the spec and grid spec and check that they make a problem.
fn setup(args: &SolveArgs) -> Result<Setup, CliError> {
    let a = load_spec(&args.spec)?;
    let LoadedGrid { grid, spec } = load_grid(&args.grid)?;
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
    let goal_trim = a.trim_index(args.goal).ok_or_else(|| unknown_trim(&a, "--goal", args.goal))?;
    let coast = spec.coast_rule_or_error(&a, &args.grid)?;
    let (tolerance, infinity) = tolerance_and_rule(&args.solver, &spec);
    let settings =
        SolverSettings { tolerance, max_iterations: args.solver.max_iterations, infinity, ..SolverSettings::default() };
    let solved = SolvedFor {
        automaton: a,
        goal_trim,
        position_tolerance_ft: spec.goal.position_tolerance_ft,
        heading_tolerance_deg: spec.goal.heading_tolerance_deg,
        coast,
        infinity,
        reads: reads_rule(&args.solver, &spec, &args.grid)?,
        arrival: spec.arrival_rule(&args.grid)?,
    };
    guidance::check_problem(&solved.automaton, &grid, &solved.goal(), coast)
        .map_err(|e| input(format!("{} with {}: {e}", args.spec.display(), args.grid.display())))?;
    Ok(Setup { solved, grid, settings })
}

/// The warm-start table from `path` for `problem` ([`guidance::recalc::warm_start`]),
/// and the share of the values it seeds.
fn warm_start(path: &Path, problem: &MaProblem<'_>, grid_file: &Path) -> Result<(ValueTable, f64), CliError> {
    let vf = load_vf(path)?;
    let nominal = vf.solved_for().map_err(stored_error)?;
    if vf.table().grid() != problem.grid() {
        return Err(input(format!(
            "--warm-start {}: its table is on another grid than {} (a warm start needs the same breakpoints)",
            path.display(),
            grid_file.display()
        )));
    }
    let pn = nominal.problem(vf.table().grid());
    let usage = vf.primitive_usage(&pn).map_err(stored_error)?.ok_or_else(|| {
        input(format!(
            "--warm-start {}: no `{CHANNEL_POLICY}` channel (written by vfguide solve since the warm start exists); \
             solve the nominal value function again",
            path.display()
        ))
    })?;
    let (table, seeded) = guidance::recalc::warm_start(&pn, vf.table(), &usage, problem)
        .map_err(|e| input(format!("--warm-start {}: {e}", path.display())))?;
    let share = seeded as f64 / table.values().len().max(1) as f64;
    Ok((table, share))
}

/// A Ctrl-C flag (a second handler cannot be installed in the same process;
/// that case is ignored).
pub(crate) fn cancel_flag() -> Arc<AtomicBool> {
    let cancel = Arc::new(AtomicBool::new(false));
    let c = cancel.clone();
    let _ = ctrlc::set_handler(move || c.store(true, Ordering::SeqCst));
    cancel
}

fn progress_bar(quiet: bool, max_iterations: usize) -> ProgressBar {
    counting_bar(quiet, max_iterations, "sweep")
}

/// A progress bar on stderr counting `len` of `what` (`sweep 3/100`, with
/// the elapsed time and a message), hidden when `quiet`.
pub(crate) fn counting_bar(quiet: bool, len: usize, what: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template(&format!("{{spinner}} {what} {{pos}}/{{len}} [{{elapsed_precise}}] {{msg}}"))
            .expect("template")
            .tick_chars("-\\|/ "),
    );
    b
}

/// Where a solve starts.
enum Start {
    /// From `J = inf`.
    Cold,
    /// From a warm-start table ([`warm_start`]).
    Warm(ValueTable),
    /// From a checkpoint ([`resume_from`]).
    Resume(Checkpoint),
}

/// The observer of `vfguide solve`: the progress bar, Ctrl-C, and the
/// periodic checkpoints of `--checkpoint`.
struct SolveObserver<'a> {
    bar: ProgressBar,
    cancel: &'a AtomicBool,
    checkpoints: Option<CheckpointWriter<'a>>,
    residual: f64,
}

/// Writes `--checkpoint` files.
struct CheckpointWriter<'a> {
    path: &'a Path,
    every_s: f64,
    last: Instant,
    solved: &'a SolvedFor,
    grid: &'a Grid,
    settings: &'a SolverSettings,
    args: &'a SolveArgs,
    written: usize,
}

impl dp::Observer for SolveObserver<'_> {
    fn on_sweep(&mut self, p: &Progress) -> ControlFlow<()> {
        self.residual = p.residual;
        self.bar.set_position(p.iteration as u64);
        let saved = match &self.checkpoints {
            Some(c) if c.written > 0 => format!(", {} checkpoints", c.written),
            _ => String::new(),
        };
        self.bar.set_message(format!(
            "residual {:.3e}, finite {:.1} %{saved}",
            p.residual,
            100.0 * p.finite as f64 / p.total.max(1) as f64
        ));
        if self.cancel.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    fn checkpoint_due(&mut self, _iteration: usize) -> bool {
        self.checkpoints.as_ref().is_some_and(|c| c.last.elapsed().as_secs_f64() >= c.every_s)
    }

    fn on_checkpoint(&mut self, cp: &Checkpoint) {
        let residual = self.residual;
        if let Some(c) = &mut self.checkpoints {
            match c.write(cp, residual) {
                Ok(()) => c.written += 1,
                Err(e) => self.bar.println(format!("warning: checkpoint not written: {e}")),
            }
            c.last = Instant::now();
        }
    }
}

impl CheckpointWriter<'_> {
    fn write(&self, cp: &Checkpoint, residual: f64) -> Result<(), String> {
        let record =
            record(self.args, self.settings, cp.iterations, residual, Termination::Cancelled, 0.0, Precision::F64);
        let file = stored::checkpoint_file(self.solved, &record, self.grid, cp).map_err(|e| e.to_string())?;
        write_atomic(self.path, &file, Precision::F64).map_err(|e| e.to_string())
    }
}

/// The checkpoint in `path`, checked to belong to the problem being solved.
fn resume_from(path: &Path, setup: &Setup) -> Result<Checkpoint, CliError> {
    let vf = load_vf(path)?;
    let bad = |what: String| input(format!("--resume {}: {what}", path.display()));
    let cp = vf.checkpoint().map_err(stored_error)?.ok_or_else(|| {
        bad("not a checkpoint (no `checkpoint_iterations` key; vfguide solve --checkpoint writes them)".into())
    })?;
    let was = vf.solved_for().map_err(stored_error)?;
    let now = &setup.solved;
    if was.automaton.fingerprint() != now.automaton.fingerprint() {
        return Err(bad(format!(
            "taken for automaton `{}` (fingerprint {}), not {} (fingerprint {})",
            was.automaton.name(),
            was.automaton.fingerprint(),
            now.automaton.name(),
            now.automaton.fingerprint()
        )));
    }
    let same = [
        ("goal trim", was.goal_trim == now.goal_trim),
        ("goal position tolerance", was.position_tolerance_ft == now.position_tolerance_ft),
        ("goal heading tolerance", was.heading_tolerance_deg == now.heading_tolerance_deg),
        ("coasting rule", was.coast == now.coast),
        ("infinity rule", was.infinity == now.infinity),
        ("rule for a move's total (reads)", was.reads == now.reads),
        ("terminal cost (goal.arrival)", was.arrival == now.arrival),
        ("grid", vf.table().grid() == &setup.grid),
    ];
    if let Some((what, _)) = same.iter().find(|(_, ok)| !ok) {
        return Err(bad(format!("taken with another {what} than this solve")));
    }
    Ok(cp)
}

/// Solve with a progress bar from `start`; Ctrl-C cancels and nothing is
/// written but the last checkpoint.
fn solve(
    problem: &MaProblem<'_>,
    setup: &Setup,
    start: &Start,
    args: &SolveArgs,
    cancel: &AtomicBool,
) -> Result<Solution, CliError> {
    let settings = &setup.settings;
    let solver = Solver::new(settings.clone()).map_err(|e| input(format!("solver settings: {e}")))?;
    if !(args.checkpoint_every >= 0.0 && args.checkpoint_every.is_finite()) {
        return Err(input(format!("--checkpoint-every {}: expected seconds >= 0", args.checkpoint_every)));
    }
    let checkpoints = args.checkpoint.as_deref().map(|path| CheckpointWriter {
        path,
        every_s: args.checkpoint_every,
        last: Instant::now(),
        solved: &setup.solved,
        grid: &setup.grid,
        settings,
        args,
        written: 0,
    });
    let mut observer = SolveObserver {
        bar: progress_bar(args.quiet, args.solver.max_iterations),
        cancel,
        checkpoints,
        residual: f64::INFINITY,
    };
    let sol = match start {
        Start::Cold => guidance::plane::solve(problem, &solver, &mut observer),
        Start::Warm(t) => guidance::plane::solve_from(problem, &solver, Some(t), &mut observer),
        Start::Resume(cp) => guidance::plane::resume(problem, &solver, cp, &mut observer),
    }
    .map_err(|e| runtime(format!("solve failed: {e}")))?;
    observer.bar.finish_and_clear();
    if sol.termination == Termination::Cancelled || cancel.load(Ordering::SeqCst) {
        let kept = match (&args.checkpoint, &observer.checkpoints) {
            (Some(p), Some(c)) if c.written > 0 => {
                format!("; the last checkpoint is in {} (continue with --resume)", p.display())
            }
            _ => String::new(),
        };
        return Err(runtime(format!(
            "cancelled after {} sweeps (residual {:.3e}); nothing was written to {}{kept}",
            sol.iterations,
            sol.residual,
            args.output.display()
        )));
    }
    Ok(sol)
}

/// The solve record of the metadata.
fn record(
    args: &SolveArgs,
    settings: &SolverSettings,
    iterations: usize,
    residual: f64,
    termination: Termination,
    wall_s: f64,
    precision: Precision,
) -> SolveRecord {
    SolveRecord {
        solver: "value iteration (vfguide-dp: Gauss-Seidel sweeps; instantaneous trim switches as a closure per node)"
            .into(),
        tolerance: settings.tolerance,
        max_iterations: args.solver.max_iterations,
        iterations,
        residual,
        termination,
        wall_s,
        precision,
        spec_file: args.spec.display().to_string(),
        grid_file: args.grid.display().to_string(),
        created_by: format!("vfguide {}", env!("CARGO_PKG_VERSION")),
    }
}

/// The convergence tolerance and infinity rule `vfguide solve` uses (and
/// `vfguide catalogue build`): the command line's, else the grid spec's
/// `tolerance_s` and `infinity`, else 1e-9 s and renormalize with
/// `min_weight`.
pub(crate) fn tolerance_and_rule(args: &SolverArgs, spec: &GridSpec) -> (f64, InfinityRule) {
    let (tolerance, infinity, min_weight) = (args.tolerance, args.infinity, args.min_weight);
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

/// The DP's rule for a move's total: `--reads`, else the grid spec's `reads` (`grid` names
/// the file in errors), else blend.
pub(crate) fn reads_rule(args: &SolverArgs, spec: &GridSpec, grid: &Path) -> Result<guidance::Reads, CliError> {
    match args.reads {
        Some(r) => Ok(r.reads()),
        None => spec.reads_rule(grid),
    }
}

/// What the values of a solve stopped at the iteration cap are, by the rules it read with.
/// Strict blend reads make the Bellman operator monotone, and the iteration starts above its
/// fixed point (at infinity, or a warm start's valid values), so it stays above. Renormalised
/// reads are not monotone (where no path stays on the grid, states can read each other through
/// their finite corners and count to infinity, docs/RELIABILITY.md), nor are causal reads
/// (lowering a corner can turn a blend into a high-side read).
fn unconverged_values(rule: dp::InfinityRule, reads: guidance::Reads) -> &'static str {
    match (rule, reads) {
        (dp::InfinityRule::Strict, guidance::Reads::Blend) => "the values are an upper bound of the fixed point",
        (dp::InfinityRule::Strict, guidance::Reads::Causal) => {
            "with causal reads the values need not bound the fixed point: raise --max-iterations"
        }
        (dp::InfinityRule::Renormalize { .. }, _) => {
            "with renormalised reads the values need not bound the fixed point (where no path stays on the \
             grid they can rise without end, docs/RELIABILITY.md): raise --max-iterations, or solve with \
             --infinity strict"
        }
    }
}

/// Warn when strict reads left most values unreached.
fn warn_if_sparse(infinity: InfinityRule, finite: usize, total: usize) {
    if infinity == InfinityRule::Strict && finite * 100 < total {
        eprintln!(
            "warning: only {finite} of {total} values are finite. With strict reads the reached region grows only \
             through cells whose corners are all reached: the goal must span whole cells (at least two breakpoints \
             per axis inside it) and short coasting steps must end near breakpoints (in the horizontal plane, a \
             turn of coast_s * turn rate that is a fraction of the heading spacing keeps the values from spreading; \
             examples/lateral-fine-grid.toml shows a working choice). Refine the grid at the goal, change coast_s, \
             or use --infinity renormalize."
        );
    }
}

pub fn run(args: SolveArgs) -> CmdResult {
    let t0 = Instant::now();
    let setup = setup(&args)?;
    let Setup { solved, grid, settings } = &setup;
    let problem = solved.problem(grid);
    let a = &solved.automaton;
    let warm = match &args.warm_start {
        Some(p) => Some(warm_start(p, &problem, &args.grid)?),
        None => None,
    };
    let resumed = match &args.resume {
        Some(p) => Some(resume_from(p, &setup)?),
        None => None,
    };
    let total = a.n_trims() * grid.len();
    if !args.quiet {
        let from = match &warm {
            Some((_, share)) => format!(
                ", warm start from {} ({:.1} % of the values kept)",
                args.warm_start.as_deref().map(Path::display).expect("warm start given"),
                100.0 * share
            ),
            None => match &resumed {
                Some(cp) => format!(
                    ", resumed from {} after {} iterations",
                    args.resume.as_deref().map(Path::display).expect("resume given"),
                    cp.iterations
                ),
                None => String::new(),
            },
        };
        let reads = if solved.reads == guidance::Reads::Causal { ", causal reads" } else { "" };
        eprintln!(
            "solving `{}`: {} trims x {} nodes = {} values, goal trim {}, tolerance {:e}{reads}{from}",
            a.name(),
            a.n_trims(),
            grid.len(),
            total,
            args.goal,
            settings.tolerance,
        );
    }
    let cancel = cancel_flag();
    let warm_share = warm.as_ref().map(|w| w.1);
    let start = match (warm, resumed) {
        (Some((t, _)), _) => Start::Warm(t),
        (None, Some(cp)) => Start::Resume(cp),
        (None, None) => Start::Cold,
    };
    let sol = solve(&problem, &setup, &start, &args, &cancel)?;
    let (extra, notes) = stored::solution_channels(&problem, &sol);
    if cancel.load(Ordering::SeqCst) {
        return Err(runtime(format!("cancelled; nothing was written to {}", args.output.display())));
    }
    let finite = sol.values.finite_count();
    warn_if_sparse(settings.infinity, finite, total);
    let precision = args.solver.precision.precision();
    let record =
        record(&args, settings, sol.iterations, sol.residual, sol.termination, sol.wall.as_secs_f64(), precision);
    let file = VfFile {
        metadata: stored::metadata(solved, &record),
        table: sol.values,
        extra: if args.values_only { Vec::new() } else { extra },
    };
    write_atomic(&args.output, &file, precision).map_err(|e| match e {
        grid::storage::StorageError::Io { .. } => runtime(e.to_string()),
        other => vf_error(&args.output, other),
    })?;
    if sol.termination == Termination::MaxIterations {
        eprintln!(
            "warning: not converged: the iteration cap {} was reached with residual {:.3e} > tolerance {:e}; {}",
            args.solver.max_iterations,
            sol.residual,
            settings.tolerance,
            unconverged_values(settings.infinity, solved.reads)
        );
    }
    for n in &notes {
        eprintln!("note: {n}");
    }
    let summary = Summary {
        solved,
        grid_points: grid.len(),
        total,
        finite,
        record: &record,
        warm_share,
        wall_s: t0.elapsed().as_secs_f64(),
    };
    summary.print(&args);
    Ok(0)
}

/// What `vfguide solve` reports on stdout.
struct Summary<'a> {
    solved: &'a SolvedFor,
    grid_points: usize,
    total: usize,
    finite: usize,
    record: &'a SolveRecord,
    warm_share: Option<f64>,
    wall_s: f64,
}

impl Summary<'_> {
    fn print(&self, args: &SolveArgs) {
        let bytes = std::fs::metadata(&args.output).map(|m| m.len()).unwrap_or(0);
        let r = self.record;
        let a = &self.solved.automaton;
        if args.json {
            let v = json!({
                "output": args.output.display().to_string(),
                "automaton": a.name(),
                "fingerprint": a.fingerprint(),
                "goal_trim": args.goal,
                "grid_points": self.grid_points,
                "values": self.total,
                "finite": self.finite,
                "iterations": r.iterations,
                "residual": r.residual,
                "termination": termination_name(r.termination),
                "solve_wall_s": r.wall_s,
                "wall_s": self.wall_s,
                "bytes": bytes,
                "coast": self.solved.coast.to_metadata(),
                "warm_start": args.warm_start.as_ref().map(|p| p.display().to_string()),
                "warm_start_kept_share": self.warm_share,
            });
            println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
        } else {
            println!(
                "wrote {} ({} bytes): {} after {} sweeps, residual {:.3e}, solve {:.2} s (total {:.2} s); \
                 {:.1} % of {} values finite",
                args.output.display(),
                bytes,
                termination_name(r.termination),
                r.iterations,
                r.residual,
                r.wall_s,
                self.wall_s,
                100.0 * self.finite as f64 / self.total.max(1) as f64,
                self.total
            );
        }
    }
}
