//! `vfguide catalogue build`: solve the scenarios of one share of the plan,
//! skipping those whose table is present and valid, then write the share's
//! index and timings. The steps: [`parse_build`] reads and checks the
//! inputs, [`survey`] finds what is there already, [`solve_share`] solves the
//! rest on `--jobs` threads, [`finish_share`] writes the index and timings
//! and [`report_build`] says what was done.

use super::*;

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
    shard: Option<Shard>,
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
        reads: guidance::Reads::Blend,
        arrival: guidance::Arrival::Set,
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

/// What `vfguide catalogue build` was asked for, read and checked: the
/// nominal automaton and grid, the solver settings every scenario shares,
/// the plan and the share of it to build.
struct BuildSetup {
    nominal: Automaton,
    grid: Grid,
    goal: TrimId,
    coast: CoastRule,
    settings: SolverSettings,
    precision: Precision,
    losses: Losses,
    plan: Plan,
    shard: Option<Shard>,
    problem: CatalogueProblem,
}

impl BuildSetup {
    /// The context every scenario's solve reads, writing to `out`.
    fn context<'a>(&'a self, out: &'a Path) -> Context<'a> {
        Context {
            nominal: &self.nominal,
            grid: &self.grid,
            goal: self.goal,
            problem: &self.problem,
            key: self.problem.key(),
            coast: self.coast,
            settings: self.settings.clone(),
            precision: self.precision,
            plan_len: self.plan.scenarios.len(),
            shard: self.shard,
            out,
        }
    }
}

/// Read the spec, grid and scenario list of `args`, check that the nominal
/// problem can be posed and the solver settings are valid, and make the plan.
fn parse_build(args: &CatalogueBuildArgs) -> Result<BuildSetup, CliError> {
    let nominal = load_spec(&args.spec)?;
    let LoadedGrid { spec: gspec, grid } = load_grid(&args.grid)?;
    let goal = match args.goal {
        Some(g) => nominal.trim(g).map(|t| t.id).ok_or_else(|| unknown_trim(&nominal, "--goal", g))?,
        None => default_goal(&nominal, &args.spec)?,
    };
    let coast = gspec.coast_rule_or_error(&nominal, &args.grid)?;
    if crate::cmd_solve::reads_rule(&args.solver, &gspec, &args.grid)? != guidance::Reads::Blend {
        return Err(input(format!(
            "{}: causal reads (`reads` = \"causal\" or --reads causal): catalogue builds solve with blend reads \
             only (their manifest does not record the rule); use `vfguide solve` for a causal table, or pass \
             --reads blend",
            args.grid.display()
        )));
    }
    if gspec.arrival_rule(&args.grid)? != guidance::Arrival::Set {
        return Err(input(format!(
            "{}: `goal.arrival` = \"pose\": catalogue builds solve with the default terminal cost only (their \
             manifest does not record it); use `vfguide solve` for such a table, or remove the key",
            args.grid.display()
        )));
    }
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
    Ok(BuildSetup { nominal, grid, goal, coast, settings, precision, losses, plan, shard, problem })
}

/// The scenarios of a share as found in the output directory.
struct Survey<'a> {
    /// Present and valid, by `k`.
    built: BTreeMap<usize, BuiltFile>,
    /// To solve, with their reconfigured automaton.
    todo: Vec<(&'a CatalogueScenario, Automaton)>,
    /// Files that are there but not this catalogue's table (they are rebuilt).
    notes: Vec<String>,
}

/// Find which scenarios of `mine` have their table already (removing the
/// temporaries an interrupted write left) and which are to be solved.
fn survey<'a>(ctx: &Context<'_>, mine: &[&'a CatalogueScenario]) -> Result<Survey<'a>, CliError> {
    let mut found = Survey { built: BTreeMap::new(), todo: Vec::new(), notes: Vec::new() };
    for &s in mine {
        let a =
            reconfigure(ctx.nominal, &s.mask).map_err(|e| input(format!("scenario {} (`{}`): {e}", s.k, s.name)))?;
        remove_stale_temporaries(&ctx.path(s));
        match existing(ctx, s, &a) {
            Some(Ok(b)) => {
                found.built.insert(s.k, b);
            }
            Some(Err(why)) => {
                found.notes.push(format!("rebuilding {}: {why}", ctx.path(s).display()));
                found.todo.push((s, a));
            }
            None => found.todo.push((s, a)),
        }
    }
    Ok(found)
}

/// The timings a previous run of this share recorded (those of the
/// scenarios still present), after removing the temporaries a build killed
/// while writing its timings or index left behind.
fn prior_timings(ctx: &Context<'_>, shard: Option<Shard>, built: &BTreeMap<usize, BuiltFile>) -> Timings {
    let timings_path = ctx.out.join(timings_name(shard));
    remove_stale_temporaries(&timings_path);
    remove_stale_temporaries(&ctx.out.join(index_name(shard)));
    let mut timings: Timings = std::fs::read(&timings_path)
        .ok()
        .and_then(|b| serde_json::from_slice::<Timings>(&b).ok())
        .filter(|t| t.key == ctx.key && t.format == TIMINGS_FORMAT)
        .unwrap_or_default();
    timings.format = TIMINGS_FORMAT.into();
    timings.key = ctx.key.clone();
    timings.scenarios.retain(|k, _| built.contains_key(k));
    timings
}

/// How many scenarios of the share are where, and on how many threads.
#[derive(Debug, Clone, Copy)]
struct ShareCounts {
    /// Scenarios of the share.
    mine: usize,
    /// Present before this run.
    present: usize,
    /// To solve in this run.
    todo: usize,
    /// Scenarios solved at the same time.
    jobs: usize,
}

/// Say on stderr what the build is about to do.
fn announce(setup: &BuildSetup, counts: ShareCounts, notes: &[String]) {
    let ShareCounts { mine, present, todo, jobs } = counts;
    eprintln!(
        "catalogue of `{}` (goal trim {}, {} losses{}): {} scenarios, {} skipped; shard {}: {mine} scenarios, \
         {present} present, {todo} to solve on {jobs} thread(s); {} trims x {} nodes nominal",
        setup.nominal.name(),
        setup.goal,
        setup.losses.as_str(),
        setup.problem.scenarios_file.as_ref().map(|f| format!(" + {f}")).unwrap_or_default(),
        setup.plan.scenarios.len(),
        setup.plan.skipped.len(),
        shard_label(setup.shard),
        setup.nominal.n_trims(),
        setup.grid.len()
    );
    for n in notes {
        eprintln!("note: {n}");
    }
}

/// The progress bar of `len` scenarios on stderr (hidden when `quiet`).
fn scenario_bar(quiet: bool, len: usize) -> ProgressBar {
    let b = counting_bar(quiet, len, "scenario");
    if !quiet {
        b.enable_steady_tick(std::time::Duration::from_millis(250));
    }
    b
}

/// Solve the scenarios of `todo` on `jobs` threads, each table written as
/// soon as it is solved and its time added to `timings` (rewritten at
/// `timings_path` after each, best effort). Stops at the first failure or
/// on `cancel`; returns the timings and what was solved, by `k`.
fn solve_share(
    ctx: &Context<'_>,
    todo: &[(&CatalogueScenario, Automaton)],
    jobs: usize,
    quiet: bool,
    cancel: &AtomicBool,
    timings: Timings,
) -> Result<(Timings, Vec<(usize, Solved)>), CliError> {
    let timings_path = ctx.out.join(timings_name(ctx.shard));
    let bar = scenario_bar(quiet, todo.len());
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
                match solve_scenario(ctx, s, a.clone(), cancel) {
                    Ok(Some(solved)) => {
                        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
                        if !quiet {
                            bar.suspend(|| report_scenario(ctx, s, &solved, n, todo.len()));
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
    if let Some(e) = errors.into_inner().expect("errors").into_iter().next() {
        return Err(e);
    }
    Ok((timings_lock.into_inner().expect("timings"), results.into_inner().expect("results")))
}

/// One line on stderr for the `n`-th of `total` scenarios solved.
fn report_scenario(ctx: &Context<'_>, s: &CatalogueScenario, solved: &Solved, n: usize, total: usize) {
    eprintln!(
        "[{n}/{total}] {}: {} sweeps, {:.1} % finite, solve {:.2} s, {} bytes",
        ctx.path(s).display(),
        solved.built.sweeps,
        100.0 * solved.built.finite_values as f64 / solved.built.values.max(1) as f64,
        solved.time.solve_s,
        solved.built.bytes
    );
}

/// `vfguide catalogue build`: the steps of the module docs, in order.
pub(super) fn build(args: CatalogueBuildArgs) -> CmdResult {
    let t_start = Instant::now();
    let setup = parse_build(&args)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| runtime(format!("cannot create the output directory {}: {e}", args.out.display())))?;
    let ctx = setup.context(&args.out);
    let share = setup.shard.unwrap_or(Shard::WHOLE);
    let mine: Vec<&CatalogueScenario> = setup.plan.scenarios.iter().filter(|s| share.contains(s.k)).collect();
    let Survey { mut built, todo, notes } = survey(&ctx, &mine)?;
    let timings = prior_timings(&ctx, setup.shard, &built);
    let jobs = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, todo.len().max(1));
    let counts = ShareCounts { mine: mine.len(), present: built.len(), todo: todo.len(), jobs };
    if !args.quiet {
        announce(&setup, counts, &notes);
    }
    let cancel = cancel_flag();
    let (timings, solved_now) = solve_share(&ctx, &todo, jobs, args.quiet, &cancel, timings)?;
    let n_solved = solved_now.len();
    built.extend(solved_now.into_iter().map(|(k, s)| (k, s.built)));
    if cancel.load(Ordering::SeqCst) || built.len() < mine.len() {
        return Err(runtime(format!(
            "cancelled: {} of the {} scenarios of shard {} are in {} ({n_solved} solved now); run the same command \
             again to solve the rest",
            built.len(),
            mine.len(),
            shard_label(setup.shard),
            args.out.display()
        )));
    }
    let run = RunTime { shard: shard_label(setup.shard), wall_s: 0.0, solved: n_solved, jobs };
    let (index, timings) = finish_share(&setup, &ctx, &built, timings, run, t_start)?;
    report_build(&args, &setup, &index, &timings, counts)
}

/// The share is complete: write its index, then its timings with this run
/// (`run`, whose wall time is measured from `t_start`) added.
fn finish_share(
    setup: &BuildSetup,
    ctx: &Context<'_>,
    built: &BTreeMap<usize, BuiltFile>,
    mut timings: Timings,
    mut run: RunTime,
    t_start: Instant,
) -> Result<(CatalogueIndex, Timings), CliError> {
    let index = make_index(&setup.plan, ctx, setup.shard, built);
    write_output(&ctx.out.join(index_name(setup.shard)), &to_json(&index))?;
    run.wall_s = t_start.elapsed().as_secs_f64();
    timings.runs.push(run);
    write_output(&ctx.out.join(timings_name(setup.shard)), &to_json(&timings))?;
    Ok((index, timings))
}

/// Say on stdout (JSON with `--json`) what the build wrote; the run is the
/// last of `timings.runs`.
fn report_build(
    args: &CatalogueBuildArgs,
    setup: &BuildSetup,
    index: &CatalogueIndex,
    timings: &Timings,
    counts: ShareCounts,
) -> CmdResult {
    let shard = setup.shard;
    let run = timings.runs.last().expect("this run is recorded");
    let (wall, n_solved, jobs, present) = (run.wall_s, run.solved, run.jobs, counts.present);
    let solve_sum: f64 = timings.scenarios.values().map(|t| t.solve_s).sum();
    if args.json {
        let v = json!({
            "out": args.out.display().to_string(),
            "index": index_name(shard),
            "shard": shard_label(shard),
            "scenarios_in_plan": setup.plan.scenarios.len(),
            "skipped": setup.plan.skipped.len(),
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
            counts.mine,
            setup.plan.scenarios.len(),
            shard_label(shard),
            index.files,
            index.total_bytes,
            mb(index.total_bytes),
        );
    }
    Ok(EXIT_OK)
}

/// The index of the share: every scenario of the plan, with its file where built.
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
