//! `vfguide catalogue build | merge | lookup`: the failure catalogue of
//! thesis 4.2.1 (docs/CATALOGUE.md). What the files mean is
//! `guidance::catalogue`'s; this module reads and writes them.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use automaton::{Automaton, Kinematics, TrimId};
use dp::{Progress, Solver, SolverSettings, Termination};
use grid::storage::{self, Precision, VfFile};
use grid::Grid;
use guidance::catalogue::{
    self, BuiltFile, CatalogueIndex, CatalogueProblem, CatalogueScenario, IndexEntry, Losses, MatchKind, Plan,
    ScenarioList, ScenarioTag, Shard, CATALOGUE_FORMAT, SCENARIOS_FORMAT,
};
use guidance::health::{reconfigure, AccelLimits, HealthMask};
use guidance::stored::{self, infinity_rule_text, SolveRecord, SolvedFor, META_ITERATIONS};
use guidance::{CoastRule, ValueFile};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::cli::{
    CatalogueArgs, CatalogueBuildArgs, CatalogueCommand, CatalogueLookupArgs, CatalogueMergeArgs, LossesArg,
};
use crate::cmd_check::unknown_trim;
use crate::cmd_solve::tolerance_and_rule;
use crate::error::{input, runtime, CliError, CmdResult, EXIT_FAILURE, EXIT_OK};
use crate::files::{automaton_for_vf, load_grid, load_spec, load_vf, read_text, write_output, LoadedGrid};

/// `format` of the timings files.
mod index;

use index::{lookup, merge};

const TIMINGS_FORMAT: &str = "vfguide-catalogue-timings/1";

pub fn run(args: CatalogueArgs) -> CmdResult {
    match args.command {
        CatalogueCommand::Build(a) => build(a),
        CatalogueCommand::Merge(a) => merge(a),
        CatalogueCommand::Lookup(a) => lookup(a),
    }
}

/// Build times of a share (or of a merged catalogue): not part of the
/// index, whose bytes do not depend on when or where it was built.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Timings {
    format: String,
    key: String,
    /// Every run that completed a share (a re-run of a complete share adds
    /// one that solved nothing): its wall time and jobs.
    runs: Vec<RunTime>,
    /// Per scenario, by `k`.
    scenarios: BTreeMap<usize, ScenarioTime>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunTime {
    /// `I/N`, or `whole`.
    shard: String,
    /// Wall time of the run, s.
    wall_s: f64,
    /// Scenarios it solved (the others were present already).
    solved: usize,
    /// Scenarios solved at the same time.
    jobs: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioTime {
    name: String,
    /// Value iteration, s.
    solve_s: f64,
    /// Reconfiguration, solve, channels, encoding and the atomic write, s.
    total_s: f64,
}

fn shard_label(shard: Option<Shard>) -> String {
    shard.map_or("whole".into(), |s| s.to_string())
}

fn index_name(shard: Option<Shard>) -> String {
    match shard {
        None => "catalogue.json".into(),
        Some(s) => format!("catalogue-shard-{}-of-{}.json", s.index, s.count),
    }
}

fn timings_name(shard: Option<Shard>) -> String {
    match shard {
        None => "timings.json".into(),
        Some(s) => format!("timings-shard-{}-of-{}.json", s.index, s.count),
    }
}

fn to_json<T: Serialize>(v: &T) -> Vec<u8> {
    let mut s = serde_json::to_string_pretty(v).expect("catalogue JSON");
    s.push('\n');
    s.into_bytes()
}

fn file_name_of(p: &Path) -> String {
    p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// The default goal trim: a line automaton's trim at rest, a plane
/// automaton's only straight and level trim.
fn default_goal(a: &Automaton, spec: &Path) -> Result<TrimId, CliError> {
    let candidates: Vec<TrimId> = a
        .trims()
        .iter()
        .filter(|t| match a.kinematics() {
            Kinematics::Line => t.velocity == 0.0,
            _ => t.flight_path_deg == 0.0 && t.turn_rate_deg_s == 0.0,
        })
        .map(|t| t.id)
        .collect();
    match candidates[..] {
        [g] => Ok(g),
        _ => Err(input(format!(
            "{}: give the goal trim with --goal TRIM: automaton `{}` has {} {} (the default goal)",
            spec.display(),
            a.name(),
            candidates.len(),
            if a.kinematics() == Kinematics::Line { "trims at rest" } else { "straight and level trims" }
        ))),
    }
}

/// Read a scenario list (TOML, or JSON for a `.json` file).
fn load_scenarios(path: &Path) -> Result<ScenarioList, CliError> {
    let text = read_text(path, "scenario list")?;
    let origin = path.display();
    let list: ScenarioList = if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("json")) {
        serde_json::from_str(&text)
            .map_err(|e| input(format!("invalid scenario list {origin}:{}:{}: {e}", e.line(), e.column())))?
    } else {
        toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
            let at = line.map(|l| format!(":{l}")).unwrap_or_default();
            input(format!("invalid scenario list {origin}{at}: {}", e.message()))
        })?
    };
    if list.format != SCENARIOS_FORMAT {
        return Err(input(format!(
            "invalid scenario list {origin}: `format` is {:?}; this reader understands format = {SCENARIOS_FORMAT:?}",
            list.format
        )));
    }
    Ok(list)
}

/// Everything a scenario's solve needs.
struct Context<'a> {
    nominal: &'a Automaton,
    grid: &'a Grid,
    goal: TrimId,
    problem: &'a CatalogueProblem,
    key: String,
    coast: CoastRule,
    settings: SolverSettings,
    precision: Precision,
    plan_len: usize,
    out: &'a Path,
}

impl Context<'_> {
    fn path(&self, s: &CatalogueScenario) -> PathBuf {
        self.out.join(catalogue::file_name(s.k, self.plan_len, &s.name))
    }

    fn tag(&self, s: &CatalogueScenario) -> ScenarioTag {
        ScenarioTag { key: self.key.clone(), scenario: s.clone(), nominal_fingerprint: self.nominal.fingerprint() }
    }
}

/// The index entry of a scenario's file.
fn built_file(bytes: &[u8], file: &VfFile, a: &Automaton) -> BuiltFile {
    let header = storage::read_header(bytes).expect("a decoded .vf has a header");
    let md = &file.metadata;
    let setting = |k: &str| md.solver_setting(k).unwrap_or_default().to_string();
    BuiltFile {
        bytes: bytes.len() as u64,
        crc32: format!("{:08x}", header.crc32),
        automaton_fingerprint: md.automaton_fingerprint.clone(),
        trims: a.n_trims(),
        maneuvers: a.maneuvers().len(),
        sweeps: setting(META_ITERATIONS).parse().unwrap_or(0),
        residual: setting(stored::META_RESIDUAL).parse().unwrap_or(f64::NAN),
        termination: setting(stored::META_TERMINATION),
        finite_values: file.table.finite_count(),
        values: file.table.values().len(),
    }
}

/// The file of scenario `s` if it is present and is this scenario's table
/// of this catalogue; `Err(why)` when a file is there but is not.
fn existing(ctx: &Context<'_>, s: &CatalogueScenario, a: &Automaton) -> Option<Result<BuiltFile, String>> {
    let path = ctx.path(s);
    let bytes = std::fs::read(&path).ok()?;
    let check = || -> Result<BuiltFile, String> {
        let file = storage::decode(&bytes).map_err(|e| e.to_string())?;
        let tag = ScenarioTag::read(&file.metadata, &path.display().to_string())
            .map_err(|e| e.to_string())?
            .ok_or("not a catalogue table")?;
        if tag != ctx.tag(s) {
            return Err(format!(
                "it holds scenario {} (`{}`, {}) of catalogue {}",
                tag.scenario.k, tag.scenario.name, tag.scenario.mask, tag.key
            ));
        }
        if file.metadata.automaton_fingerprint != a.fingerprint() {
            return Err("its automaton is not the scenario's".into());
        }
        Ok(built_file(&bytes, &file, a))
    };
    Some(check())
}

/// Remove temporary files an interrupted atomic write of `path` left (only
/// this scenario's: no other share writes that name).
fn remove_stale_temporaries(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else { return };
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with(&prefix) {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// What solving one scenario gave.
struct Solved {
    built: BuiltFile,
    time: ScenarioTime,
}

/// Solve scenario `s` through the library path of `vfguide solve`
/// (`SolvedFor::problem`, `guidance::plane::solve`,
/// `stored::solution_channels`, `stored::metadata`) and write its `.vf`
/// atomically. `Ok(None)`: cancelled, nothing written.
fn solve_scenario(
    ctx: &Context<'_>,
    s: &CatalogueScenario,
    a: Automaton,
    cancel: &AtomicBool,
) -> Result<Option<Solved>, CliError> {
    let t0 = Instant::now();
    let what = || format!("scenario {} (`{}`, {})", s.k, s.name, s.mask);
    let goal_trim = a.trim_index(ctx.goal).ok_or_else(|| runtime(format!("{}: the goal trim is lost", what())))?;
    // named after its scenario (the fingerprint does not depend on the name)
    let a = if s.mask.is_nominal() { a } else { a.with_name(format!("{}--{}", ctx.nominal.name(), s.name)) };
    let solved = SolvedFor {
        automaton: a,
        goal_trim,
        position_tolerance_ft: ctx.problem.position_tolerance_ft,
        heading_tolerance_deg: ctx.problem.heading_tolerance_deg,
        coast: ctx.coast,
        infinity: ctx.settings.infinity,
    };
    guidance::check_problem(&solved.automaton, ctx.grid, &solved.goal(), ctx.coast)
        .map_err(|e| input(format!("{}: {e}", what())))?;
    let problem = solved.problem(ctx.grid);
    let solver = Solver::new(ctx.settings.clone()).map_err(|e| input(format!("solver settings: {e}")))?;
    let mut observer = |_: &Progress| {
        if cancel.load(Ordering::SeqCst) {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let sol = guidance::plane::solve(&problem, &solver, &mut observer)
        .map_err(|e| runtime(format!("{}: solve failed: {e}", what())))?;
    if sol.termination == Termination::Cancelled || cancel.load(Ordering::SeqCst) {
        return Ok(None);
    }
    let solve_s = sol.wall.as_secs_f64();
    let (extra, _notes) = stored::solution_channels(&problem, &sol);
    let record = SolveRecord {
        solver: "value iteration (vfguide-dp: Gauss-Seidel sweeps on one thread; instantaneous trim switches as a \
                 closure per node)"
            .into(),
        tolerance: ctx.problem.tolerance,
        max_iterations: ctx.problem.max_iterations,
        iterations: sol.iterations,
        residual: sol.residual,
        termination: sol.termination,
        wall_s: solve_s,
        precision: ctx.precision,
        spec_file: ctx.problem.spec_file.clone(),
        grid_file: ctx.problem.grid_file.clone(),
        created_by: format!("vfguide {}", env!("CARGO_PKG_VERSION")),
    };
    let mut metadata = stored::metadata(&solved, &record);
    ctx.tag(s).write(&mut metadata);
    let file = VfFile { metadata, table: sol.values, extra };
    let bytes = storage::encode(&file, ctx.precision);
    let path = ctx.path(s);
    write_output(&path, &bytes)?;
    let built = built_file(&bytes, &file, &solved.automaton);
    Ok(Some(Solved {
        built,
        time: ScenarioTime { name: s.name.clone(), solve_s, total_s: t0.elapsed().as_secs_f64() },
    }))
}

fn mb(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}

fn build(args: CatalogueBuildArgs) -> CmdResult {
    let t_start = Instant::now();
    let nominal = load_spec(&args.spec)?;
    let LoadedGrid { spec: gspec, grid } = load_grid(&args.grid)?;
    let goal = match args.goal {
        Some(g) => nominal.trim(g).map(|t| t.id).ok_or_else(|| unknown_trim(&nominal, "--goal", g))?,
        None => default_goal(&nominal, &args.spec)?,
    };
    let coast = gspec.coast_rule_or_error(&nominal, &args.grid)?;
    let (tolerance, infinity) = tolerance_and_rule(&args.solver, &gspec);
    // one thread per solve: the bytes of a table do not depend on the machine (the
    // horizontal-plane kernel's parallel sweeps would); scenarios run in parallel instead
    let settings = SolverSettings { tolerance, max_iterations: args.solver.max_iterations, infinity, parallel: false };
    Solver::new(settings.clone()).map_err(|e| input(format!("solver settings: {e}")))?;
    let nominal_goal = guidance::Goal {
        trims: vec![nominal.trim_index(goal).expect("goal checked")],
        position_tolerance: gspec.goal.position_tolerance_ft,
        heading_tolerance_deg: gspec.goal.heading_tolerance_deg,
    };
    guidance::check_problem(&nominal, &grid, &nominal_goal, coast)
        .map_err(|e| input(format!("{} with {}: {e}", args.spec.display(), args.grid.display())))?;
    let precision = args.solver.precision.precision();
    let losses = match args.losses {
        LossesArg::Core => Losses::Core,
        LossesArg::All => Losses::All,
        LossesArg::None => Losses::None,
    };
    let listed = match &args.scenarios {
        Some(p) => load_scenarios(p)?.scenario,
        None => Vec::new(),
    };
    let origin = args.scenarios.as_ref().map_or_else(|| "--scenarios".into(), |p| p.display().to_string());
    let plan: Plan = catalogue::plan(&nominal, goal, losses, &listed, &origin).map_err(|e| input(e.to_string()))?;
    let shard = match &args.shard {
        Some(t) => Some(t.parse::<Shard>().map_err(|e| input(format!("--shard: {e}")))?),
        None => None,
    };
    let share = shard.unwrap_or(Shard::WHOLE);
    let problem = CatalogueProblem {
        nominal_name: nominal.name().into(),
        nominal_fingerprint: nominal.fingerprint(),
        spec_file: file_name_of(&args.spec),
        grid_file: file_name_of(&args.grid),
        grid_points: grid.len(),
        grid_fingerprint: catalogue::grid_fingerprint(&grid),
        goal_trim: goal,
        position_tolerance_ft: gspec.goal.position_tolerance_ft,
        heading_tolerance_deg: gspec.goal.heading_tolerance_deg,
        coast: coast.to_metadata(),
        infinity_rule: infinity_rule_text(infinity),
        tolerance,
        max_iterations: args.solver.max_iterations,
        precision: format!("{precision:?}").to_lowercase(),
        losses,
        scenarios_file: args.scenarios.as_deref().map(file_name_of),
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| runtime(format!("cannot create the output directory {}: {e}", args.out.display())))?;
    let ctx = Context {
        nominal: &nominal,
        grid: &grid,
        goal,
        problem: &problem,
        key: problem.key(),
        coast,
        settings,
        precision,
        plan_len: plan.scenarios.len(),
        out: &args.out,
    };

    // what is there already
    let mine: Vec<&CatalogueScenario> = plan.scenarios.iter().filter(|s| share.contains(s.k)).collect();
    let mut built: BTreeMap<usize, BuiltFile> = BTreeMap::new();
    let mut todo: Vec<(&CatalogueScenario, Automaton)> = Vec::new();
    let mut notes = Vec::new();
    for &s in &mine {
        let a = reconfigure(&nominal, &s.mask).map_err(|e| input(format!("scenario {} (`{}`): {e}", s.k, s.name)))?;
        remove_stale_temporaries(&ctx.path(s));
        match existing(&ctx, s, &a) {
            Some(Ok(b)) => {
                built.insert(s.k, b);
            }
            Some(Err(why)) => {
                notes.push(format!("rebuilding {}: {why}", ctx.path(s).display()));
                todo.push((s, a));
            }
            None => todo.push((s, a)),
        }
    }
    let present = built.len();
    let timings_path = args.out.join(timings_name(shard));
    // a build killed while writing its timings or index leaves a temporary behind
    remove_stale_temporaries(&timings_path);
    remove_stale_temporaries(&args.out.join(index_name(shard)));
    let mut timings: Timings = std::fs::read(&timings_path)
        .ok()
        .and_then(|b| serde_json::from_slice::<Timings>(&b).ok())
        .filter(|t| t.key == ctx.key && t.format == TIMINGS_FORMAT)
        .unwrap_or_default();
    timings.format = TIMINGS_FORMAT.into();
    timings.key = ctx.key.clone();
    timings.scenarios.retain(|k, _| built.contains_key(k));

    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, todo.len().max(1));
    if !args.quiet {
        eprintln!(
            "catalogue of `{}` (goal trim {goal}, {} losses{}): {} scenarios, {} skipped; shard {}: {} scenarios, \
             {present} present, {} to solve on {jobs} thread(s); {} trims x {} nodes nominal",
            nominal.name(),
            losses.as_str(),
            problem.scenarios_file.as_ref().map(|f| format!(" + {f}")).unwrap_or_default(),
            plan.scenarios.len(),
            plan.skipped.len(),
            shard_label(shard),
            mine.len(),
            todo.len(),
            nominal.n_trims(),
            grid.len()
        );
        for n in &notes {
            eprintln!("note: {n}");
        }
    }

    let cancel = Arc::new(AtomicBool::new(false));
    {
        let c = cancel.clone();
        let _ = ctrlc::set_handler(move || c.store(true, Ordering::SeqCst));
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(todo.len() as u64), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template("{spinner} scenario {pos}/{len} [{elapsed_precise}] {msg}")
                .expect("template")
                .tick_chars("-\\|/ "),
        );
        b.enable_steady_tick(std::time::Duration::from_millis(250));
        b
    };
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    let results: Mutex<Vec<(usize, Solved)>> = Mutex::new(Vec::new());
    let errors: Mutex<Vec<CliError>> = Mutex::new(Vec::new());
    let timings_lock = Mutex::new(timings);
    let done = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                if cancel.load(Ordering::SeqCst) || failed.load(Ordering::SeqCst) {
                    break;
                }
                let i = next.fetch_add(1, Ordering::SeqCst);
                let Some((s, a)) = todo.get(i) else { break };
                bar.set_message(format!("solving {}", s.name));
                match solve_scenario(&ctx, s, a.clone(), &cancel) {
                    Ok(Some(solved)) => {
                        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
                        if !args.quiet {
                            bar.suspend(|| {
                                eprintln!(
                                    "[{n}/{}] {}: {} sweeps, {:.1} % finite, solve {:.2} s, {} bytes",
                                    todo.len(),
                                    ctx.path(s).display(),
                                    solved.built.sweeps,
                                    100.0 * solved.built.finite_values as f64 / solved.built.values.max(1) as f64,
                                    solved.time.solve_s,
                                    solved.built.bytes
                                )
                            });
                        }
                        bar.inc(1);
                        {
                            let mut t = timings_lock.lock().expect("timings lock");
                            t.scenarios.insert(s.k, solved.time.clone());
                            // best effort: the times of finished scenarios survive an interruption
                            let _ = write_output(&timings_path, &to_json(&*t));
                        }
                        results.lock().expect("results lock").push((s.k, solved));
                    }
                    Ok(None) => break,
                    Err(e) => {
                        failed.store(true, Ordering::SeqCst);
                        errors.lock().expect("errors lock").push(e);
                        break;
                    }
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut timings = timings_lock.into_inner().expect("timings");
    let solved_now = results.into_inner().expect("results");
    let n_solved = solved_now.len();
    for (k, s) in solved_now {
        built.insert(k, s.built);
    }
    if let Some(e) = errors.into_inner().expect("errors").into_iter().next() {
        return Err(e);
    }
    if cancel.load(Ordering::SeqCst) || built.len() < mine.len() {
        return Err(runtime(format!(
            "cancelled: {} of the {} scenarios of shard {} are in {} ({n_solved} solved now); run the same command \
             again to solve the rest",
            built.len(),
            mine.len(),
            shard_label(shard),
            args.out.display()
        )));
    }

    // the share is complete: its index, then its timings
    let index = make_index(&plan, &ctx, shard, &built);
    write_output(&args.out.join(index_name(shard)), &to_json(&index))?;
    let wall = t_start.elapsed().as_secs_f64();
    timings.runs.push(RunTime { shard: shard_label(shard), wall_s: wall, solved: n_solved, jobs });
    write_output(&timings_path, &to_json(&timings))?;
    let solve_sum: f64 = timings.scenarios.values().map(|t| t.solve_s).sum();
    if args.json {
        let v = json!({
            "out": args.out.display().to_string(),
            "index": index_name(shard),
            "shard": shard_label(shard),
            "scenarios_in_plan": plan.scenarios.len(),
            "skipped": plan.skipped.len(),
            "files": index.files,
            "solved": n_solved,
            "present": present,
            "bytes": index.total_bytes,
            "wall_s": wall,
            "solve_s_sum": solve_sum,
            "jobs": jobs,
            "key": index.key,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        println!(
            "wrote {} ({} of {} scenarios, shard {}): {} files, {} bytes ({}) on disk; {n_solved} solved now, \
             {present} present; {wall:.2} s wall on {jobs} thread(s), solves {solve_sum:.2} s summed",
            args.out.join(index_name(shard)).display(),
            mine.len(),
            plan.scenarios.len(),
            shard_label(shard),
            index.files,
            index.total_bytes,
            mb(index.total_bytes),
        );
    }
    Ok(EXIT_OK)
}

fn make_index(
    plan: &Plan,
    ctx: &Context<'_>,
    shard: Option<Shard>,
    built: &BTreeMap<usize, BuiltFile>,
) -> CatalogueIndex {
    let scenarios: Vec<IndexEntry> = plan
        .scenarios
        .iter()
        .map(|s| IndexEntry {
            k: s.k,
            name: s.name.clone(),
            mask: s.mask.clone(),
            file: catalogue::file_name(s.k, ctx.plan_len, &s.name),
            built: built.get(&s.k).cloned(),
        })
        .collect();
    CatalogueIndex {
        format: CATALOGUE_FORMAT.into(),
        key: ctx.key.clone(),
        plan_key: catalogue::plan_key(plan),
        problem: ctx.problem.clone(),
        shard,
        files: built.len(),
        total_bytes: built.values().map(|b| b.bytes).sum(),
        scenarios,
        skipped: plan.skipped.clone(),
    }
}
