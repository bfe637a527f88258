//! The strategies table (issue 8, first acceptance item; thesis 3.1, 3.2.5,
//! 4.2-4.3): which strategy should a vehicle fly after a failure?
//!
//! For each of the three automata (the double-integrator MA, the
//! longitudinal 9-trim MA, the lateral 3-trim MA on the fast grid
//! `examples/lateral-fast-grid.toml`) it flies, from the case-study failures
//! and from a fixed-seed sample of single-primitive failures and start
//! states, every strategy after the failure.
//!
//! Every strategy but the reference flies the reconfigured automaton, so it
//! needs to know what was lost: all of them fly behind the same health
//! monitor ([`guidance::Identification`], thesis 4.2.1 and 4.3), the safe
//! trim of `guidance::health` until the failure is identified
//! ([`Setup::identify_s`] after it), and their own law from there
//! ([`Scenario::fly_identified`]):
//!
//! * `greedy-reconfigured`: Eq. 2.2 with the nominal value function over the
//!   reconfigured automaton ([`Strategy::Reconfigured`]);
//! * `lookahead` and `lookahead-partition` ([`Strategy::Lookahead`],
//!   [`Strategy::LookaheadPartition`], default settings);
//! * `catalogue`: Eq. 2.2 with the value function pre-computed for the
//!   identified failure ([`Scenario::fly_catalogue`]);
//! * `background-recalculation`: the look-ahead until the recalculated value
//!   function is ready, then Eq. 2.2 with it
//!   ([`Scenario::fly_background_identified`]); the solve starts at
//!   identification and takes `sweeps x values / UPDATES_PER_S` simulated s
//!   (a flight computer doing [`UPDATES_PER_S`] value updates a second);
//! * `recalculated` (reference, not behind the monitor): Eq. 2.2 with the
//!   recalculated value function from the failure on, as if the failure were
//!   known at once and its value function ready.
//!
//! (Until 2026-12-18 only the catalogue held before identification, so the
//! greedy law and the look-aheads were given the failure for free; the
//! catalogue then lost to the greedy law at the median on the double
//! integrator and the longitudinal automaton by the cost of the hold alone.)
//!
//! The ratio of a run is its flown time over the recalculated optimum (the
//! recalculated value function at the start, s); a run that does not reach
//! the goal has ratio `inf`. Each failure's value function is recalculated
//! once (`guidance::recalc`, warm-started from the nominal) and flown from
//! every start drawn for it. A random start counts when the nominal value is
//! finite there and the failure matters: it raises the optimum there (the
//! recalculated value exceeds the nominal one by more than [`MATTERS_REL`]);
//! starts whose
//! recalculated value is infinite (the failure disconnects them from the
//! goal) are counted and not flown.

use std::fmt::Write as _;
use std::time::Instant;

use automaton::{apply_edits, Automaton, Edit, TrimId};
use dp::{InfinityRule, Silent, Solution, Solver, SolverSettings, Termination};
use grid::{Axis, Grid, ValueTable};
use guidance::health::SafeTrim;
use guidance::law::{Reader, Run, SimSettings};
use guidance::lookahead::LookaheadSettings;
use guidance::{Identification, MaProblem, Scenario, Strategy, ValueSource};
use rayon::prelude::*;

use super::{di, lateral, load, longitudinal, solve_ma, InItem, Results, Row, StudyError};
use crate::bench::poses::SplitMix64;
use crate::project_root;

pub const STUDY: &str = "strategies";

/// Random (failure, start) pairs flown per automaton (at least).
const N_RANDOM: usize = 200;
/// Seed of the sample.
const SEED: u64 = 0x5354_5241_5445_4759; // "STRATEGY"
/// Value updates (one Bellman backup of one (trim, node)) per second of the flight computer that
/// recalculates in the background: this machine does 4-17 million (docs/CASESTUDIES.md).
const UPDATES_PER_S: f64 = 1.0e6;
/// A failure matters at a start when it raises the optimum there by more than this fraction.
const MATTERS_REL: f64 = 1e-3;
/// Guidance period of the double integrator here, s (the case study's is 1 ms; 10 ms keeps 1,200
/// runs cheap).
const DI_PERIOD_S: f64 = 0.01;
/// Draws of a start per failure before the failure is given up as one that matters nowhere.
const MAX_DRAWS: usize = 4000;

/// The strategies of the table, in order.
pub const NAMES: [&str; 6] = [
    "greedy-reconfigured",
    "lookahead",
    "lookahead-partition",
    "catalogue",
    "background-recalculation",
    "recalculated",
];

/// One automaton of the study.
struct Setup<'a> {
    /// Table name.
    label: &'static str,
    nominal: &'a Automaton,
    /// The DP problem of the nominal automaton (recalculations use it with the failed automaton).
    dp: MaProblem<'a>,
    /// The problem guidance flies on an automaton.
    flight: for<'b> fn(&'b Automaton, &'b Grid) -> Result<MaProblem<'b>, StudyError>,
    grid: &'a Grid,
    rule: InfinityRule,
    tolerance: f64,
    /// Solve with the modes in parallel (the double integrator's one-sweep warm solves are
    /// faster without).
    parallel: bool,
    sim: SimSettings,
    /// Goal trim id.
    goal_trim: TrimId,
    /// The failure is identified this long after it happens, s (catalogue).
    identify_s: f64,
    /// Longest coasting step of the safe-trim hold, s.
    hold_s: f64,
    /// Case-study failures: (case, reconfigured spec, start trim, start state).
    cases: Vec<(&'static str, &'static str, TrimId, Vec<f64>)>,
    /// Random starts: the box of continuous states, [min, max] per axis.
    start_box: Vec<(f64, f64)>,
    /// Starts drawn per failure.
    per_failure: usize,
}

/// One failure: its automaton and recalculated value function.
struct Failure {
    name: String,
    automaton: Automaton,
    values: ValueTable,
    /// Bellman sweeps and (trim, node) values of the recalculation, and its wall time, s.
    sweeps: usize,
    n_values: usize,
    wall_s: f64,
}

/// One (failure, start) pair flown.
#[derive(Debug, Clone)]
struct Sample {
    set: &'static str,
    failure: usize,
    start: TrimId,
    s0: Vec<f64>,
    /// Recalculated value at the start, s.
    optimum: f64,
}

/// A strategy's run: time to the goal, s (`None`: not reached); the switch time, s, where it has
/// one; whether the recalculated value function is finite where the strategy starts flying it
/// (the takeover after the safe-trim hold; the failure for the reference).
type Outcome = (Option<f64>, Option<f64>, bool);

const CASE_SET: &str = "case-study failures";
const RANDOM_SET: &str = "random single failures";

fn solver(tol: f64, infinity: InfinityRule, parallel: bool) -> Result<Solver, StudyError> {
    Solver::new(SolverSettings { tolerance: tol, max_iterations: 20_000, parallel, infinity })
        .in_item(STUDY, "solver settings")
}

fn converged(sol: Solution, what: &str) -> Result<Solution, StudyError> {
    if sol.termination != Termination::Converged {
        return Err(StudyError::item(STUDY, what, format!("solver stopped with {:?}", sol.termination)));
    }
    Ok(sol)
}

/// Every single trim loss but the goal trim's, then every single maneuver loss.
fn single_losses(a: &Automaton, goal: TrimId) -> Vec<Edit> {
    let mut edits: Vec<Edit> = a.trims().iter().filter(|t| t.id != goal).map(|t| Edit::RemoveTrim(t.id)).collect();
    edits.extend(
        (0..a.maneuvers().len()).map(|k| Edit::RemoveManeuver {
            from: a.trims()[a.source_index(k)].id,
            to: a.trims()[a.target_index(k)].id,
        }),
    );
    edits
}

impl Setup<'_> {
    /// Recalculate `b`'s value function, warm-started from the nominal solve (its primitive
    /// usage `usage`) where that fits; `None` when the failure changes no value (the warm start
    /// keeps every finite nominal value: the nominal policy never uses what was lost).
    fn recalculate(
        &self,
        nominal: &Solution,
        usage: &dp::usage::Usage,
        name: String,
        b: Automaton,
        always: bool,
    ) -> Result<Option<Failure>, StudyError> {
        let s = solver(self.tolerance, self.rule, self.parallel)?;
        let pr =
            self.dp.for_automaton(&b).ok_or_else(|| StudyError::item(STUDY, name.clone(), "the goal trim is gone"))?;
        let t0 = Instant::now();
        let seed = guidance::recalc::warm_start(&self.dp, &nominal.values, usage, &pr).ok();
        if let Some((_, seeded)) = &seed {
            if !always && *seeded == nominal.values.finite_count() {
                return Ok(None);
            }
        }
        let initial = seed.as_ref().map(|(t, _)| t);
        let sol = guidance::plane::solve_from(&pr, &s, initial, &mut Silent).in_item(STUDY, name.clone())?;
        let wall_s = t0.elapsed().as_secs_f64();
        let sol = converged(sol, &name)?;
        let n_values = sol.values.values().len();
        Ok(Some(Failure { name, automaton: b, sweeps: sol.iterations, n_values, wall_s, values: sol.values }))
    }
}

/// Summary of one strategy over a set of runs.
#[derive(Debug, Clone)]
struct Summary {
    runs: usize,
    reached: usize,
    /// Runs whose recalculated optimum is finite where the strategy takes over that did not
    /// reach the goal.
    missed: usize,
    /// Runs whose recalculated optimum was finite at the failure but not where the strategy
    /// took over (the safe-trim hold flew the vehicle out of the reachable set).
    lost_before: usize,
    median_ratio: f64,
    worst_ratio: f64,
    median_time_s: Option<f64>,
    median_switch_s: Option<f64>,
}

impl Summary {
    /// Share of runs that reached the goal, %.
    fn share(&self) -> f64 {
        100.0 * self.reached as f64 / self.runs.max(1) as f64
    }
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn summarise(samples: &[&Sample], outcomes: &[&[Outcome; 6]], k: usize) -> Summary {
    let mut ratios = Vec::new();
    let mut times = Vec::new();
    let mut switches = Vec::new();
    let (mut reached, mut missed, mut lost_before) = (0, 0, 0);
    for (s, o) in samples.iter().zip(outcomes) {
        let (t, sw, takeover) = o[k];
        match t {
            Some(t) => {
                reached += 1;
                times.push(t);
                ratios.push(t / s.optimum);
            }
            None => {
                let finite = s.optimum.is_finite();
                missed += usize::from(finite && takeover);
                lost_before += usize::from(finite && !takeover);
                ratios.push(f64::INFINITY);
            }
        }
        if let Some(sw) = sw {
            switches.push(sw);
        }
    }
    let worst = ratios.iter().copied().fold(f64::NAN, f64::max);
    Summary {
        runs: samples.len(),
        reached,
        missed,
        lost_before,
        median_ratio: median(&mut ratios),
        worst_ratio: worst,
        median_time_s: (!times.is_empty()).then(|| median(&mut times)),
        median_switch_s: (!switches.is_empty()).then(|| median(&mut switches)),
    }
}

fn fmt_ratio(r: f64) -> String {
    if r.is_finite() {
        format!("{r:.4}")
    } else if r.is_nan() {
        "-".into()
    } else {
        "inf".into()
    }
}

/// Fly every strategy from one sample.
fn fly_sample(
    setup: &Setup<'_>,
    sc: &Scenario<'_>,
    safe: &SafeTrim,
    available_at_s: f64,
    s: &Sample,
) -> Result<[Outcome; 6], StudyError> {
    let t = |r: &Run| r.time_to_goal();
    let la = LookaheadSettings::DEFAULT;
    // every strategy but the reference needs the health state: the same hold until identification
    let id = Identification { safe, at_s: setup.identify_s, hold_s: setup.hold_s };
    let fly = |st: Strategy, name: &str| sc.fly_identified(st, s.start, &s.s0, id).in_item(STUDY, name);
    let greedy = fly(Strategy::Reconfigured, "greedy-reconfigured")?;
    let look = fly(Strategy::Lookahead(la), "lookahead")?;
    let part = fly(Strategy::LookaheadPartition(la), "lookahead-partition")?;
    let cat = fly(Strategy::Recalculated, "catalogue")?;
    let rec = sc.fly(Strategy::Recalculated, s.start, &s.s0).map(|f| f.run).in_item(STUDY, "recalculated")?;
    let bg = sc
        .fly_background_identified(s.start, &s.s0, la, available_at_s, id)
        .in_item(STUDY, "background recalculation")?;
    // the hold before identification can fly the vehicle out of the recalculated reachable set
    let takeover =
        cat.switch_pose.as_ref().is_none_or(|(m, x)| sc.recalculated_vf.is_some_and(|r| r.value(*m, x).is_finite()));
    Ok([
        (t(&greedy.run), None, takeover),
        (t(&look.run), None, takeover),
        (t(&part.run), None, takeover),
        (t(&cat.run), cat.switch_time_s, takeover),
        (t(&bg.run), bg.switch_time_s, takeover),
        (t(&rec), None, true),
    ])
}

/// Run the study on one automaton; its summaries go into `res` and the report text.
fn run_setup(res: &mut Results, setup: &Setup<'_>, report: &mut String) -> Result<(), StudyError> {
    let t0 = Instant::now();
    let nominal_sol = solve_ma(
        res,
        STUDY,
        &format!("{}-nominal", setup.label),
        &setup.dp,
        setup.parallel,
        setup.tolerance,
        setup.rule,
    )?;
    let nominal = Nominal {
        usage: guidance::partition::primitive_usage(&setup.dp, &nominal_sol),
        flight: (setup.flight)(setup.nominal, setup.grid)?,
        safe: SafeTrim::select(setup.nominal, setup.goal_trim).in_item(STUDY, "safe trim")?,
        solution: &nominal_sol,
    };
    // the failures: the case studies', then a shuffled list of single losses
    let (mut failures, mut samples) = (Vec::new(), Vec::new());
    case_samples(setup, &nominal, &mut failures, &mut samples)?;
    let drawn = random_samples(setup, &nominal, &mut failures, &mut samples)?;
    let solve_s = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let outcomes = fly_samples(setup, &nominal, &failures, &samples)?;
    let fly_s = t1.elapsed().as_secs_f64();
    write_header(report, setup, &failures, &drawn, solve_s, fly_s);
    eprintln!("[casestudy]   strategies {}: solves {solve_s:.1} s, flights {fly_s:.1} s", setup.label);
    let summaries = table(res, setup, report, &samples, &outcomes);
    let _ = writeln!(report);
    checks(res, setup.label, &summaries);
    Ok(())
}

/// The nominal solve of an automaton and what the strategies need of it.
struct Nominal<'s, 'p> {
    solution: &'s Solution,
    usage: dp::usage::Usage,
    /// The problem guidance flies on the nominal automaton.
    flight: MaProblem<'p>,
    safe: SafeTrim,
}

impl Nominal<'_, '_> {
    fn reader(&self, rule: InfinityRule) -> Reader<'_> {
        Reader { table: &self.solution.values, rule }
    }
}

/// How the random samples were drawn: starts flown, starts the failure disconnects, losses that
/// change no value, losses that raise it at no drawn start.
#[derive(Default)]
struct Drawn {
    flown: usize,
    disconnected: usize,
    unchanged: usize,
    skipped: usize,
}

/// The case studies' failures and starts.
fn case_samples(
    setup: &Setup<'_>,
    nominal: &Nominal<'_, '_>,
    failures: &mut Vec<Failure>,
    samples: &mut Vec<Sample>,
) -> Result<(), StudyError> {
    for (case, spec, start, s0) in &setup.cases {
        let b = load(spec)?;
        // the same automaton as an earlier case's: its value function is the same
        let k = match failures.iter().position(|f: &Failure| f.automaton.fingerprint() == b.fingerprint()) {
            Some(k) => k,
            None => {
                let f = setup
                    .recalculate(nominal.solution, &nominal.usage, case.to_string(), b, true)?
                    .expect("always solved");
                failures.push(f);
                failures.len() - 1
            }
        };
        let f = &failures[k];
        let q = f
            .automaton
            .trim_index(*start)
            .ok_or_else(|| StudyError::item(STUDY, *case, format!("no start trim {start}")))?;
        let optimum = Reader { table: &f.values, rule: setup.rule }.value(q, s0);
        samples.push(Sample { set: CASE_SET, failure: k, start: *start, s0: s0.clone(), optimum });
    }
    Ok(())
}

/// Random single losses (shuffled with a fixed seed) and starts where the loss raises the
/// optimum, until [`N_RANDOM`] starts are drawn.
fn random_samples(
    setup: &Setup<'_>,
    nominal: &Nominal<'_, '_>,
    failures: &mut Vec<Failure>,
    samples: &mut Vec<Sample>,
) -> Result<Drawn, StudyError> {
    let mut rng = SplitMix64::new(SEED ^ setup.label.len() as u64);
    let mut losses = single_losses(setup.nominal, setup.goal_trim);
    for i in (1..losses.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        losses.swap(i, j);
    }
    let nominal_reader = nominal.reader(setup.rule);
    let mut drawn = Drawn::default();
    for e in &losses {
        if drawn.flown >= N_RANDOM {
            break;
        }
        let b = apply_edits(setup.nominal, std::slice::from_ref(e)).in_item(STUDY, e.to_string())?;
        let Some(f) = setup.recalculate(nominal.solution, &nominal.usage, e.to_string(), b, false)? else {
            drawn.unchanged += 1;
            continue;
        };
        let rec = Reader { table: &f.values, rule: setup.rule };
        let starts: Vec<TrimId> =
            setup.nominal.trims().iter().map(|t| t.id).filter(|&id| f.automaton.trim_index(id).is_some()).collect();
        let mut got = 0;
        for _ in 0..MAX_DRAWS {
            if got == setup.per_failure {
                break;
            }
            let start = starts[(rng.next_u64() % starts.len() as u64) as usize];
            let s0: Vec<f64> = setup.start_box.iter().map(|&(lo, hi)| lo + (hi - lo) * rng.next_f64()).collect();
            let qn = setup.nominal.trim_index(start).expect("a nominal trim");
            let j = nominal_reader.value(qn, &s0);
            let qr = f.automaton.trim_index(start).expect("filtered");
            let optimum = rec.value(qr, &s0);
            // unreachable even nominally, or the failure does not raise the optimum here
            if !j.is_finite() || optimum <= j * (1.0 + MATTERS_REL) {
                continue;
            }
            if !optimum.is_finite() {
                drawn.disconnected += 1;
                continue;
            }
            samples.push(Sample { set: RANDOM_SET, failure: failures.len(), start, s0, optimum });
            got += 1;
        }
        if got == 0 {
            drawn.skipped += 1;
        }
        drawn.flown += got;
        failures.push(f);
    }
    Ok(drawn)
}

/// Fly every sample with every strategy (in parallel: one scenario per sample).
fn fly_samples(
    setup: &Setup<'_>,
    nominal: &Nominal<'_, '_>,
    failures: &[Failure],
    samples: &[Sample],
) -> Result<Vec<[Outcome; 6]>, StudyError> {
    let problems: Vec<MaProblem<'_>> =
        failures.iter().map(|f| (setup.flight)(&f.automaton, setup.grid)).collect::<Result<_, _>>()?;
    samples
        .par_iter()
        .map(|s| {
            let f = &failures[s.failure];
            let sc = Scenario {
                nominal: &nominal.flight,
                nominal_vf: nominal.reader(setup.rule),
                reconfigured: &problems[s.failure],
                recalculated_vf: Some(Reader { table: &f.values, rule: setup.rule }),
                sim: setup.sim,
                nominal_usage: Some(&nominal.usage),
            };
            // the recalculation starts when the failure is identified
            let available = setup.identify_s + f.sweeps as f64 * f.n_values as f64 / UPDATES_PER_S;
            fly_sample(setup, &sc, &nominal.safe, available, s)
                .map_err(|e| StudyError::item(STUDY, format!("{} {}", setup.label, f.name), e))
        })
        .collect()
}

/// The report's paragraph on an automaton's solves and samples, and its table header.
fn write_header(report: &mut String, setup: &Setup<'_>, failures: &[Failure], drawn: &Drawn, solve_s: f64, fly_s: f64) {
    let mut walls: Vec<f64> = failures.iter().map(|f| f.wall_s).collect();
    let mut avail: Vec<f64> = failures.iter().map(|f| f.sweeps as f64 * f.n_values as f64 / UPDATES_PER_S).collect();
    let rate: f64 = failures.iter().map(|f| (f.sweeps * f.n_values) as f64).sum::<f64>() / walls.iter().sum::<f64>();
    let _ = writeln!(
        report,
        "### {}\n\n{} failures recalculated (median {:.3} s wall, {:.1e} value updates/s on this machine; \
         background recalculation ready after a median {:.2} s simulated at {:.0e} updates/s), {} random \
         starts flown, {} drawn starts disconnected by their failure (not flown), {} losses that change no value and \
         {} that raise it at no drawn start skipped; solves {:.1} s, flights {:.1} s wall.\n",
        setup.label,
        failures.len(),
        median(&mut walls),
        rate,
        median(&mut avail),
        UPDATES_PER_S,
        drawn.flown,
        drawn.disconnected,
        drawn.unchanged,
        drawn.skipped,
        solve_s,
        fly_s
    );
    let _ = writeln!(
        report,
        "| set | strategy | runs | reached | share | reachable, not reached | lost to the hold | median ratio | worst \
         ratio | median time (s) | median switch (s) |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
}

/// One table line, one row and one summary per (set, strategy).
fn table(
    res: &mut Results,
    setup: &Setup<'_>,
    report: &mut String,
    samples: &[Sample],
    outcomes: &[[Outcome; 6]],
) -> Vec<(&'static str, &'static str, Summary)> {
    let mut summaries = Vec::new();
    for set in [CASE_SET, RANDOM_SET] {
        let idx: Vec<usize> = (0..samples.len()).filter(|&i| samples[i].set == set).collect();
        let ss: Vec<&Sample> = idx.iter().map(|&i| &samples[i]).collect();
        let os: Vec<&[Outcome; 6]> = idx.iter().map(|&i| &outcomes[i]).collect();
        for (k, name) in NAMES.iter().enumerate() {
            let sum = summarise(&ss, &os, k);
            let line = format!(
                "| {set} | {name} | {} | {} | {:.1} % | {} | {} | {} | {} | {} | {} |",
                sum.runs,
                sum.reached,
                sum.share(),
                sum.missed,
                sum.lost_before,
                fmt_ratio(sum.median_ratio),
                fmt_ratio(sum.worst_ratio),
                sum.median_time_s.map_or("-".into(), |t| format!("{t:.3}")),
                sum.median_switch_s.map_or("-".into(), |t| format!("{t:.2}")),
            );
            println!("{} {line}", setup.label);
            let _ = writeln!(report, "{line}");
            // a median of long runs moves with small changes of the values: 1 % of the median
            // time at least
            let base = setup.sim_tolerance().max(0.01 * sum.median_time_s.unwrap_or(0.0));
            let tol = if *name == "background-recalculation" { 4.0 } else { 1.0 } * base;
            res.rows.push(Row {
                study: STUDY.into(),
                table: setup.label.into(),
                case: set.into(),
                strategy: name.to_string(),
                time_s: sum.median_time_s,
                reached_goal: sum.runs > 0 && sum.missed == 0,
                thesis_time_s: None,
                exact_time_s: None,
                outcome: format!(
                    "{} runs, {} reached ({:.1} %), {} reachable not reached, {} lost to the safe-trim hold; flown \
                     / recalculated optimum: median {}, worst {}; time_s is the median flown time of the runs that \
                     reached, s",
                    sum.runs,
                    sum.reached,
                    sum.share(),
                    sum.missed,
                    sum.lost_before,
                    fmt_ratio(sum.median_ratio),
                    fmt_ratio(sum.worst_ratio)
                ),
                tolerance_s: tol,
            });
            summaries.push((set, *name, sum));
        }
    }
    summaries
}

impl Setup<'_> {
    /// Regression tolerance of a median flown time, s.
    fn sim_tolerance(&self) -> f64 {
        match self.label {
            "double-integrator-ma" => 0.05,
            _ => 0.5,
        }
    }
}

/// The acceptance claims: catalogue and background recalculation arrive whenever the recalculated
/// value is finite, and their median ratio beats the greedy law's (on the random failures).
fn checks(res: &mut Results, label: &str, summaries: &[(&str, &str, Summary)]) {
    let get = |set: &str, name: &str| summaries.iter().find(|(s, n, _)| *s == set && *n == name).map(|x| &x.2);
    for name in ["catalogue", "background-recalculation"] {
        let sum = |f: fn(&Summary) -> usize| -> usize {
            [CASE_SET, RANDOM_SET].iter().filter_map(|s| get(s, name)).map(f).sum()
        };
        let (missed, lost, runs) = (sum(|s| s.missed), sum(|s| s.lost_before), sum(|s| s.runs));
        res.assert(
            STUDY,
            &format!(
                "{label}: {name} reaches the goal whenever the recalculated value function is finite where it takes \
                 over"
            ),
            missed == 0,
            format!(
                "{missed} of {runs} runs with a finite recalculated value where the strategy took over did not reach \
                 the goal ({lost} more were flown out of the reachable set by the safe-trim hold)"
            ),
        );
        let (Some(s), Some(g)) = (get(RANDOM_SET, name), get(RANDOM_SET, "greedy-reconfigured")) else { continue };
        res.assert(
            STUDY,
            &format!("{label}: {name} beats the greedy reconfigured law's median ratio (random failures)"),
            s.median_ratio < g.median_ratio,
            format!(
                "median flown / recalculated optimum {} vs greedy {}",
                fmt_ratio(s.median_ratio),
                fmt_ratio(g.median_ratio)
            ),
        );
    }
}

fn di_flight<'a>(a: &'a Automaton, grid: &'a Grid) -> Result<MaProblem<'a>, StudyError> {
    Ok(MaProblem::new(a, grid, di::ma_goal(a)?, guidance::CoastRule::Fixed(DI_PERIOD_S), 0.0))
}

fn long_flight<'a>(a: &'a Automaton, grid: &'a Grid) -> Result<MaProblem<'a>, StudyError> {
    longitudinal::flight_problem(a, grid, longitudinal::PERIOD)
}

fn lateral_flight<'a>(a: &'a Automaton, grid: &'a Grid) -> Result<MaProblem<'a>, StudyError> {
    lateral_problem(a, grid)
}

/// The fast lateral grid's problem (coasting rule and goal of `examples/lateral-fast-grid.toml`).
fn lateral_problem<'a>(a: &'a Automaton, grid: &'a Grid) -> Result<MaProblem<'a>, StudyError> {
    let path = project_root().join("examples").join("lateral-fast-grid.toml");
    let g = vfguide_cli::files::load_grid(&path).map_err(|e| StudyError::file("read", &path, e))?;
    let coast = g.spec.coast_rule(a).ok_or_else(|| StudyError::file("read", &path, "no coasting rule"))?;
    let tol = (g.spec.goal.position_tolerance_ft, g.spec.goal.heading_tolerance_deg);
    lateral::problem(a, grid, coast, tol)
}

pub fn run(res: &mut Results) -> Result<(), StudyError> {
    let mut report = String::from(REPORT_INTRO);
    // double-integrator MA (thesis 3.2.4-3.2.5)
    {
        let grid = Grid::new(vec![Axis::uniform(-di::MA_X, di::MA_X, di::MA_NODES)
            .in_item(STUDY, "double-integrator grid")?
            .named("x [ft]")])
        .in_item(STUDY, "double-integrator grid")?;
        let a = load("di-nominal.toml")?;
        let goal = di::ma_goal(&a)?;
        let v = |v: f64| a.trims()[a.matching_trim(&automaton::Trim::new(0, v)).expect("di trim")].id;
        let setup = Setup {
            label: "double-integrator-ma",
            nominal: &a,
            dp: di::dp_problem(&a, &grid, &goal),
            flight: di_flight,
            grid: &grid,
            rule: di::MA_INF,
            tolerance: 1e-7,
            parallel: false,
            sim: SimSettings { max_time: 300.0, max_decisions: 2_000_000, record_all: false },
            goal_trim: a.trims()[goal.trims[0]].id,
            identify_s: 0.1,
            hold_s: 0.01,
            cases: vec![
                ("ma-test1-trim-removal", "di-test1-trim-removal.toml", v(3.0), vec![5.0]),
                ("ma-test2-trim-addition", "di-test2-trim-addition.toml", v(3.0), vec![8.0]),
                ("ma-test3-accel-limits", "di-test3-accel-limits.toml", v(1.0), vec![1.0]),
            ],
            start_box: vec![(-15.0, 15.0)],
            per_failure: 10,
        };
        run_setup(res, &setup, &mut report)?;
    }
    // longitudinal 9-trim MA (thesis 3.3)
    {
        let grid = longitudinal::grid()?;
        let a = load("longitudinal-nominal.toml")?;
        let wp = |x: f64, z: f64| vec![-x, -z];
        let start = longitudinal::START_TRIM;
        let setup = Setup {
            label: "longitudinal-9-trim",
            nominal: &a,
            dp: longitudinal::problem(&a, &grid)?,
            flight: long_flight,
            grid: &grid,
            rule: longitudinal::INF,
            tolerance: 1e-6,
            parallel: true,
            sim: SimSettings { max_time: 200.0, max_decisions: 100_000, record_all: false },
            goal_trim: longitudinal::GOAL_TRIM,
            identify_s: 1.0,
            hold_s: longitudinal::PERIOD,
            cases: vec![
                ("long-test1-part1a-core-trim", "longitudinal-test1-part1.toml", start, wp(14000.0, 800.0)),
                ("long-test1-part1b-core-trim", "longitudinal-test1-part1.toml", start, wp(14000.0, 1000.0)),
                ("long-test1-part2-performance-trim", "longitudinal-test1-part2.toml", start, wp(14000.0, 1000.0)),
                ("long-test2-maneuver-removal", "longitudinal-test2.toml", start, wp(14000.0, 1000.0)),
            ],
            start_box: vec![(-15000.0, -2000.0), (-1200.0, 1200.0)],
            per_failure: 20,
        };
        run_setup(res, &setup, &mut report)?;
    }
    // lateral 3-trim MA on the fast grid (thesis 3.4)
    {
        let path = project_root().join("examples").join("lateral-fast-grid.toml");
        let g = vfguide_cli::files::load_grid(&path).map_err(|e| StudyError::file("read", &path, e))?;
        let grid = g.grid;
        let tol = g.spec.tolerance_s.ok_or_else(|| StudyError::file("read", &path, "no tolerance_s"))?;
        let a = load("lateral-nominal.toml")?;
        let setup = Setup {
            label: "lateral-3-trim-fast-grid",
            nominal: &a,
            dp: lateral_problem(&a, &grid)?,
            flight: lateral_flight,
            grid: &grid,
            rule: InfinityRule::Strict,
            tolerance: tol,
            // one thread per solve (the nominal one too): the horizontal-plane kernel's rows race
            // on two threads, so the tables (and the greedy runs that graze their edges) would
            // differ run to run
            parallel: false,
            sim: SimSettings { max_time: 600.0, max_decisions: 100_000, record_all: false },
            goal_trim: lateral::STRAIGHT,
            identify_s: 1.0,
            hold_s: 0.25,
            cases: vec![
                ("lat-test1a-right-turn-lost", "lateral-test1.toml", lateral::STRAIGHT, vec![-2000.0, 500.0, 0.0]),
                ("lat-test1b-right-turn-lost", "lateral-test1.toml", lateral::STRAIGHT, vec![3000.0, -2000.0, 0.0]),
            ],
            start_box: vec![(-2500.0, 2500.0), (-2500.0, 2500.0), (0.0, 360.0)],
            per_failure: 34,
        };
        run_setup(res, &setup, &mut report)?;
    }
    res.report.push((STUDY.into(), report));
    Ok(())
}

const REPORT_INTRO: &str = "Every strategy after a failure (issue 8; thesis 3.1, 3.2.5, 4.2-4.3), from the \
case-study failures and from random single-primitive failures at random starts where the failure matters. Ratio: \
flown time / the recalculated optimum (the recalculated value function at the start); `inf` for a run that does \
not reach the goal. Catalogue: safe trim until identification (0.1 s after the failure for the double integrator, \
1 s for the others), then the failure's pre-computed value function. Background recalculation: look-ahead until \
the recalculated value function is ready (Bellman sweeps x values / 1e6 value updates per second, simulated), \
then Eq. 2.2 with it. Units: s. docs/CASESTUDIES.md, \"Strategies after a failure\".\n\n";
