//! `vfguide plan`: fly the guidance law (thesis Eq. 2.2) and report the run.

use std::fmt::Write as _;

use automaton::{Automaton, Kinematics};
use dp::usage::Usage;
use guidance::lookahead::LookaheadSettings;
use guidance::ma::label_maneuver;
use guidance::{CoastRule, Flight, Goal, MaProblem, ModeMap, Outcome, Run, Scenario, SimSettings, Strategy, ValueFile};
use serde_json::json;

use crate::cli::{PlanArgs, StrategyArg};
use crate::cmd_check::unknown_trim;
use crate::error::{input, CliError, CmdResult, EXIT_FAILURE};
use crate::files::{automaton_for_vf, check_fingerprint, load_spec, load_vf, parse_state, stored_error, write_output};

/// Index in `flown` of the trim of `nominal` with id `id`, matched by parameters.
fn map_trim(nominal: &Automaton, flown: &Automaton, id: u32, what: &str) -> Result<usize, CliError> {
    let i = nominal.trim_index(id).ok_or_else(|| unknown_trim(nominal, what, id))?;
    let t = &nominal.trims()[i];
    flown.matching_trim(t).ok_or_else(|| {
        input(format!(
            "{what} {id}: {} of `{}` has no counterpart (same speed, flight-path angle and turn rate) in the \
             flown automaton `{}`",
            t.describe(),
            nominal.name(),
            flown.name()
        ))
    })
}

/// A segment of the flown primitive sequence.
#[derive(Debug, Clone, serde::Serialize)]
struct Segment {
    t: f64,
    kind: &'static str,
    trim: u32,
    to: Option<u32>,
    duration_s: f64,
}

fn segments(a: &Automaton, run: &Run) -> Vec<Segment> {
    let mut out: Vec<Segment> = Vec::new();
    for (k, s) in run.samples.iter().enumerate() {
        if s.label == dp::NO_ACTION {
            continue;
        }
        let next_t = run.samples.get(k + 1).map_or(run.time, |n| n.t);
        let dur = next_t - s.t;
        let trim = a.trims()[s.mode].id;
        match label_maneuver(s.label) {
            None => match out.last_mut() {
                Some(last) if last.kind == "coast" && last.trim == trim => last.duration_s += dur,
                _ => out.push(Segment { t: s.t, kind: "coast", trim, to: None, duration_s: dur }),
            },
            Some(m) => {
                let to = a.trims()[a.target_index(m)].id;
                out.push(Segment { t: s.t, kind: "maneuver", trim, to: Some(to), duration_s: dur });
            }
        }
    }
    out
}

fn state_names(k: Kinematics) -> &'static [&'static str] {
    match k {
        Kinematics::Line => &["x"],
        Kinematics::VerticalPlane => &["dx", "dz"],
        Kinematics::HorizontalPlane => &["x", "y", "psi"],
    }
}

fn csv(a: &Automaton, run: &Run) -> String {
    let mut s = String::from("t,trim,");
    s.push_str(&state_names(a.kinematics()).join(","));
    s.push_str(",action\n");
    for p in &run.samples {
        let action = match (p.label, label_maneuver(p.label)) {
            (dp::NO_ACTION, _) => "end".to_string(),
            (_, None) => "coast".to_string(),
            (_, Some(m)) => format!("maneuver {}->{}", a.maneuvers()[m].from, a.maneuvers()[m].to),
        };
        let _ = write!(s, "{},{}", p.t, a.trims()[p.mode].id);
        for v in &p.state {
            let _ = write!(s, ",{v}");
        }
        let _ = writeln!(s, ",{action}");
    }
    s
}

/// The guidance strategy of `--strategy` (look-aheads with the default settings).
fn strategy_of(arg: StrategyArg) -> Strategy {
    match arg {
        StrategyArg::Nominal => Strategy::Nominal,
        StrategyArg::Reconfigured => Strategy::Reconfigured,
        StrategyArg::Recalculated => Strategy::Recalculated,
        StrategyArg::Lookahead => Strategy::Lookahead(LookaheadSettings::default()),
        StrategyArg::LookaheadPartition => Strategy::LookaheadPartition(LookaheadSettings::default()),
    }
}

/// The automaton `strategy` flies: the one of the value function (`nominal`)
/// or `--new-spec`, with a note where an argument is not used.
fn flown_automaton<'a>(
    strategy: StrategyArg,
    nominal: &'a Automaton,
    new: Option<&'a Automaton>,
    notes: &mut Vec<String>,
) -> Result<&'a Automaton, CliError> {
    Ok(match (strategy, new) {
        (StrategyArg::Nominal, Some(_)) => {
            notes.push("--strategy nominal flies the automaton of --spec; --new-spec is not used".to_string());
            nominal
        }
        (StrategyArg::Nominal, None) => nominal,
        (StrategyArg::Recalculated, None) => {
            return Err(input(
                "--strategy recalculated needs --new-spec (the reconfigured automaton) and --recalculated",
            ))
        }
        (_, None) => {
            notes.push(format!(
                "no --new-spec: {} flies the automaton of the value function itself (same as nominal)",
                match strategy {
                    StrategyArg::Lookahead => "lookahead",
                    StrategyArg::LookaheadPartition => "lookahead-partition",
                    _ => "reconfigured",
                }
            ));
            nominal
        }
        (_, Some(n)) => n,
    })
}

/// The `--recalculated` value function, checked against the flown automaton
/// (only the recalculated strategy reads it).
fn recalculated_vf(
    args: &PlanArgs,
    strategy: StrategyArg,
    flown: &Automaton,
    notes: &mut Vec<String>,
) -> Result<Option<ValueFile>, CliError> {
    match (strategy, &args.recalculated) {
        (StrategyArg::Recalculated, Some(p)) => {
            let r = load_vf(p)?;
            check_fingerprint(&r, flown, args.new_spec.as_deref().expect("checked by flown_automaton"))?;
            Ok(Some(r))
        }
        (StrategyArg::Recalculated, None) => {
            Err(input("--strategy recalculated needs --recalculated FILE2.vf (computed for --new-spec)"))
        }
        (_, Some(_)) => {
            notes.push("--recalculated is used only by --strategy recalculated".into());
            Ok(None)
        }
        _ => Ok(None),
    }
}

/// `--from`, with as many components as the flown automaton's state.
fn start_state(args: &PlanArgs, flown: &Automaton) -> Result<Vec<f64>, CliError> {
    let s0 = parse_state(&args.from)?;
    let dim = flown.kinematics().state_dim();
    if s0.len() != dim {
        return Err(input(format!(
            "--from {:?} has {} components; automaton `{}` ({} kinematics) needs {dim}: {}",
            args.from,
            s0.len(),
            flown.name(),
            flown.kinematics(),
            flown.kinematics().state_labels().join(", ")
        )));
    }
    Ok(s0)
}

/// The goal and the decisions guidance flies with: `--goal`, `--goal-tolerance`
/// and `--period`, else what the value function records.
struct FlightSettings {
    /// Goal trim id (in the value function's automaton).
    goal_id: u32,
    tolerance_ft: f64,
    heading_tolerance_deg: f64,
    coast: CoastRule,
    /// The DP's rule for a move's total (for the solves in flight).
    reads: guidance::Reads,
    /// What entering the goal set costs: the decisions score it as the value function did.
    arrival: guidance::Arrival,
}

fn flight_settings(args: &PlanArgs, vf: &ValueFile, flown: &Automaton) -> Result<FlightSettings, CliError> {
    let goal_id = match args.goal {
        Some(g) => g,
        None => vf
            .goal_trim()
            .map_err(stored_error)?
            .ok_or_else(|| input(format!("{} does not record its goal trim; give --goal", args.vf.display())))?,
    };
    let tolerance_ft = match args.goal_tolerance {
        Some(t) if t.is_finite() && t >= 0.0 => t,
        Some(t) => return Err(input(format!("--goal-tolerance {t}: expected a finite number >= 0 ft"))),
        None => vf.goal_tolerance_ft().map_err(stored_error)?.unwrap_or(0.0),
    };
    let heading_tolerance_deg = vf.heading_tolerance_deg().map_err(stored_error)?.unwrap_or(0.0);
    let stored_coast = vf.coast_rule().map_err(stored_error)?;
    let coast = match args.period {
        Some(p) if p.is_finite() && p > 0.0 => CoastRule::Fixed(p),
        Some(p) => return Err(input(format!("--period {p}: expected a finite time > 0 s"))),
        None if flown.kinematics() == Kinematics::Line => CoastRule::ToNextNode,
        // the coasting steps the value function was solved with
        None => match stored_coast {
            Some(r @ (CoastRule::Fixed(_) | CoastRule::Geometric { .. })) => r,
            _ => CoastRule::Fixed(0.1),
        },
    };
    if !(args.max_time.is_finite() && args.max_time > 0.0) {
        return Err(input(format!("--max-time {}: expected a finite time > 0 s", args.max_time)));
    }
    let reads = vf.reads().map_err(stored_error)?;
    let arrival = vf.arrival().map_err(stored_error)?;
    Ok(FlightSettings { goal_id, tolerance_ft, heading_tolerance_deg, coast, reads, arrival })
}

/// The `reconfiguration` object of the report: which automaton the value
/// function was computed for, which is flown, and how their trims matched.
fn reconfiguration_info(nominal: &Automaton, flown: &Automaton, map: &ModeMap) -> serde_json::Value {
    let interp = map.interpolated();
    let unmapped = map.unmapped();
    let ids = |v: &[usize]| v.iter().map(|&i| flown.trims()[i].id.to_string()).collect::<Vec<_>>().join(", ");
    let exact = flown.n_trims() - interp.len() - unmapped.len();
    let msg = format!(
        "reconfiguration: the value function was computed for `{}` (fingerprint {}) and is flown on `{}` \
         (fingerprint {}); trims matched by parameters: {exact} exact, {} interpolated{}, {} without value{}",
        nominal.name(),
        nominal.fingerprint(),
        flown.name(),
        flown.fingerprint(),
        interp.len(),
        if interp.is_empty() { String::new() } else { format!(" ({})", ids(&interp)) },
        unmapped.len(),
        if unmapped.is_empty() { String::new() } else { format!(" ({})", ids(&unmapped)) },
    );
    json!({
        "value_function_automaton": nominal.name(),
        "value_function_fingerprint": nominal.fingerprint(),
        "flown_automaton": flown.name(),
        "flown_fingerprint": flown.fingerprint(),
        "interpolated_trims": interp.iter().map(|&i| flown.trims()[i].id).collect::<Vec<_>>(),
        "trims_without_value": unmapped.iter().map(|&i| flown.trims()[i].id).collect::<Vec<_>>(),
        "message": msg,
    })
}

pub fn run(args: PlanArgs) -> CmdResult {
    let vf = load_vf(&args.vf)?;
    let nominal = automaton_for_vf(&vf, args.spec.as_deref())?;
    let new = match &args.new_spec {
        Some(p) => Some(load_spec(p)?),
        None => None,
    };
    let strategy_arg =
        args.strategy.unwrap_or(if new.is_some() { StrategyArg::Reconfigured } else { StrategyArg::Nominal });
    let strategy = strategy_of(strategy_arg);
    let mut notes = Vec::new();
    let flown = flown_automaton(strategy_arg, &nominal, new.as_ref(), &mut notes)?;
    let recalculated = recalculated_vf(&args, strategy_arg, flown, &mut notes)?;
    let s0 = start_state(&args, flown)?;
    let fs = flight_settings(&args, &vf, flown)?;
    let table = recalculated.as_ref().unwrap_or(&vf).table();
    let dim = flown.kinematics().state_dim();
    if table.grid().dim() != dim {
        return Err(input(format!(
            "the value function has {} axes, the flown automaton a {dim}-dimensional state",
            table.grid().dim()
        )));
    }
    if vf.table().grid().dim() != nominal.kinematics().state_dim() {
        return Err(input(format!(
            "{} has {} axes, its automaton `{}` a {}-dimensional state",
            args.vf.display(),
            vf.table().grid().dim(),
            nominal.name(),
            nominal.kinematics().state_dim()
        )));
    }
    // the start and goal trims have counterparts in the flown automaton (matched by parameters)
    map_trim(&nominal, flown, args.trim, "--trim")?;
    let goal_idx = map_trim(&nominal, flown, fs.goal_id, "--goal")?;
    let nominal_goal = nominal.trim_index(fs.goal_id).expect("checked by map_trim");
    let goal = Goal {
        trims: vec![goal_idx],
        position_tolerance: fs.tolerance_ft,
        heading_tolerance_deg: fs.heading_tolerance_deg,
    };
    let nominal_problem = MaProblem::new(
        &nominal,
        vf.table().grid(),
        Goal { trims: vec![nominal_goal], ..goal.clone() },
        fs.coast,
        fs.tolerance_ft,
    )
    .with_reads(fs.reads)
    .with_arrival(fs.arrival);
    let flown_problem = MaProblem::new(flown, table.grid(), goal, fs.coast, fs.tolerance_ft)
        .with_reads(fs.reads)
        .with_arrival(fs.arrival);
    let usage = match strategy {
        Strategy::LookaheadPartition(_) => Some(nominal_usage(&vf, &nominal)?),
        _ => None,
    };
    let scenario = Scenario {
        nominal: &nominal_problem,
        nominal_vf: vf.reader(),
        reconfigured: &flown_problem,
        recalculated_vf: recalculated.as_ref().map(ValueFile::reader),
        sim: SimSettings { max_time: args.max_time, ..SimSettings::default() },
        nominal_usage: usage.as_ref(),
    };
    let mode0 = scenario.start_mode(strategy, args.trim).map_err(|e| input(e.to_string()))?;
    let j0 = scenario.value(strategy, mode0, &s0).map_err(|e| input(e.to_string()))?;
    let flight = scenario.fly(strategy, args.trim, &s0).map_err(|e| input(e.to_string()))?;
    let reconfiguration =
        !matches!(strategy, Strategy::Nominal | Strategy::Recalculated) && flown.fingerprint() != nominal.fingerprint();
    let recon_info = reconfiguration.then(|| reconfiguration_info(&nominal, flown, &scenario.mode_map()));
    if let Some(p) = &args.csv {
        write_output(p, csv(flown, &flight.run).as_bytes())?;
    }
    for n in &notes {
        eprintln!("note: {n}");
    }
    // the terminal cost of a `goal.arrival = "pose"` value function where the flight entered the goal
    let arrival =
        (fs.arrival != guidance::Arrival::Set && flight.run.reached()).then(|| flight.run.arrival_cost(&flown_problem));
    let report =
        Report { args: &args, strategy, flown, recon_info, s0: &s0, goal_id: fs.goal_id, j0, flight: &flight, arrival };
    if args.json {
        report.print_json();
    } else {
        report.print_text();
    }
    Ok(if flight.run.reached() { 0 } else { EXIT_FAILURE })
}

/// What `vfguide plan` reports about a flight.
struct Report<'a> {
    args: &'a PlanArgs,
    strategy: Strategy,
    flown: &'a Automaton,
    recon_info: Option<serde_json::Value>,
    s0: &'a [f64],
    goal_id: u32,
    /// The value function's estimate of the cost-to-go at the start.
    j0: f64,
    flight: &'a Flight,
    /// The terminal cost where the flight entered the goal, when the value function charges one
    /// (`goal.arrival = "pose"`: the leg on to the goal pose).
    arrival: Option<f64>,
}

impl Report<'_> {
    fn print_json(&self) {
        let (run, flown, args) = (&self.flight.run, self.flown, self.args);
        let spec_name =
            args.spec.as_ref().map_or_else(|| format!("{} (embedded)", args.vf.display()), |p| p.display().to_string());
        let (outcome, reason) = match &run.outcome {
            Outcome::Reached => ("reached", None),
            Outcome::NoSolution { reason } => ("no-solution", Some(reason.clone())),
            Outcome::TimeLimit => ("time-limit", None),
        };
        let samples: Vec<_> = run
            .samples
            .iter()
            .map(|p| json!({"t": p.t, "trim": flown.trims()[p.mode].id, "state": p.state, "label": p.label}))
            .collect();
        let v = json!({
            "strategy": self.strategy.name(),
            "spec": spec_name,
            "value_function": args.vf.display().to_string(),
            "automaton": flown.name(),
            "reconfiguration": self.recon_info,
            "from": {"trim": args.trim, "state": self.s0},
            "goal_trim": self.goal_id,
            "estimated_cost": if self.j0.is_finite() { json!(self.j0) } else { json!(null) },
            "outcome": outcome,
            "reason": reason,
            "reached_goal": run.reached(),
            "time_s": run.time_to_goal(),
            "elapsed_s": run.time,
            "cost": run.cost,
            "arrival_cost": self.arrival,
            "decisions": run.decisions,
            "lookahead_fallbacks": self.flight.pilot.map(|p| p.fallbacks),
            "sequence": segments(flown, run),
            "samples": samples,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    }

    fn print_text(&self) {
        let (run, flown, args, j0) = (&self.flight.run, self.flown, self.args, self.j0);
        if let Some(r) = &self.recon_info {
            println!("{}", r["message"].as_str().unwrap_or_default());
        }
        let names = state_names(flown.kinematics());
        let st: Vec<String> = names.iter().zip(self.s0).map(|(n, v)| format!("{n} = {v}")).collect();
        println!(
            "plan: strategy {} on `{}`, from trim {} at {} to goal trim {}; estimated cost-to-go {}",
            self.strategy.name(),
            flown.name(),
            args.trim,
            st.join(", "),
            self.goal_id,
            if j0.is_finite() { format!("{j0:.4}") } else { "inf (unreachable)".into() }
        );
        for s in &segments(flown, run) {
            match s.to {
                None => println!("  t = {:>9.4} s  coast in trim {} for {:.4} s", s.t, s.trim, s.duration_s),
                Some(to) => println!("  t = {:>9.4} s  maneuver {} -> {} ({:.4} s)", s.t, s.trim, to, s.duration_s),
            }
        }
        match &run.outcome {
            Outcome::Reached => match self.arrival {
                None => println!(
                    "outcome: goal reached at t = {:.4} s (cost {:.4}, {} decisions)",
                    run.time, run.cost, run.decisions
                ),
                Some(a) => println!(
                    "outcome: goal reached at t = {:.4} s (cost {:.4}, plus {a:.4} for the leg on to the goal pose \
                     that the value function charges: {:.4}; {} decisions)",
                    run.time,
                    run.cost,
                    run.cost + a,
                    run.decisions
                ),
            },
            Outcome::NoSolution { reason } => {
                println!("outcome: no solution at t = {:.4} s: {reason} ({} decisions)", run.time, run.decisions)
            }
            Outcome::TimeLimit => {
                println!(
                    "outcome: time limit {} s reached without arriving ({} decisions)",
                    args.max_time, run.decisions
                )
            }
        }
        if let Some(p) = &args.csv {
            println!("trajectory written to {}", p.display());
        }
    }
}

/// The nominal policy's primitive usage (partition function), rebuilt from the
/// `.vf`'s `policy` channel and the problem it records (`guidance::stored`).
fn nominal_usage(vf: &ValueFile, nominal: &Automaton) -> Result<Usage, CliError> {
    let solved = vf.solved_for_automaton(nominal.clone()).map_err(stored_error)?;
    let problem = solved.problem(vf.table().grid());
    vf.primitive_usage(&problem).map_err(stored_error)?.ok_or_else(|| {
        input(format!(
            "{}: no `policy` channel (per-node optimal primitive); --strategy lookahead-partition needs a value \
             function written by `vfguide solve`",
            vf.origin()
        ))
    })
}
