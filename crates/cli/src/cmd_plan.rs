//! `vfguide plan`: fly the guidance law (thesis Eq. 2.2) and report the run.

use std::fmt::Write as _;

use automaton::{Automaton, Kinematics};
use dp::usage::Usage;
use dp::{Solution, Termination};
use guidance::law::{Reader, ValueSource};
use guidance::lookahead::{FlownPartition, LookaheadPilot, LookaheadSettings};
use guidance::ma::label_maneuver;
use guidance::partition::{primitive_usage, Validity};
use guidance::{
    decide, simulate, CoastRule, Goal, MaProblem, ModeMap, Outcome, Run, SimSettings, ValueFile, ValueView, COAST,
};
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

/// The values `vfguide plan` flies with, each read with the infinity rule
/// its file records: the nominal table through `map` (reconfigured and
/// look-ahead strategies), and the table flown as it is (the recalculated
/// one if given, else the nominal one).
pub(crate) fn readers<'a>(
    nominal: &'a ValueFile,
    recalculated: Option<&'a ValueFile>,
    map: &'a ModeMap,
) -> (ValueView<'a>, Reader<'a>) {
    (nominal.view(map), recalculated.unwrap_or(nominal).reader())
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

pub fn run(args: PlanArgs) -> CmdResult {
    let vf = load_vf(&args.vf)?;
    let nominal = automaton_for_vf(&vf, args.spec.as_deref())?;
    let spec_name =
        args.spec.as_ref().map_or_else(|| format!("{} (embedded)", args.vf.display()), |p| p.display().to_string());
    let new = match &args.new_spec {
        Some(p) => Some(load_spec(p)?),
        None => None,
    };
    let strategy =
        args.strategy.unwrap_or(if new.is_some() { StrategyArg::Reconfigured } else { StrategyArg::Nominal });
    let mut notes = Vec::new();
    let flown: &Automaton = match (strategy, &new) {
        (StrategyArg::Nominal, Some(_)) => {
            notes.push("--strategy nominal flies the automaton of --spec; --new-spec is not used".to_string());
            &nominal
        }
        (StrategyArg::Nominal, None) => &nominal,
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
            &nominal
        }
        (_, Some(n)) => n,
    };
    let recalculated = match (strategy, &args.recalculated) {
        (StrategyArg::Recalculated, Some(p)) => {
            let r = load_vf(p)?;
            check_fingerprint(&r, flown, args.new_spec.as_deref().expect("checked above"))?;
            Some(r)
        }
        (StrategyArg::Recalculated, None) => {
            return Err(input("--strategy recalculated needs --recalculated FILE2.vf (computed for --new-spec)"))
        }
        (_, Some(_)) => {
            notes.push("--recalculated is used only by --strategy recalculated".into());
            None
        }
        _ => None,
    };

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
    let goal_id = match args.goal {
        Some(g) => g,
        None => vf
            .goal_trim()
            .map_err(stored_error)?
            .ok_or_else(|| input(format!("{} does not record its goal trim; give --goal", args.vf.display())))?,
    };
    let mode0 = map_trim(&nominal, flown, args.trim, "--trim")?;
    let goal_idx = map_trim(&nominal, flown, goal_id, "--goal")?;
    let tol = match args.goal_tolerance {
        Some(t) if t.is_finite() && t >= 0.0 => t,
        Some(t) => return Err(input(format!("--goal-tolerance {t}: expected a finite number >= 0 ft"))),
        None => vf.goal_tolerance_ft().map_err(stored_error)?.unwrap_or(0.0),
    };
    let heading_tol = vf.heading_tolerance_deg().map_err(stored_error)?.unwrap_or(0.0);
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
    let table = recalculated.as_ref().unwrap_or(&vf).table();
    if table.grid().dim() != dim {
        return Err(input(format!(
            "the value function has {} axes, the flown automaton a {dim}-dimensional state",
            table.grid().dim()
        )));
    }
    let goal = Goal { trims: vec![goal_idx], position_tolerance: tol, heading_tolerance_deg: heading_tol };
    let problem = MaProblem::new(flown, table.grid(), goal.clone(), coast, tol);
    let sim = SimSettings { max_time: args.max_time, ..SimSettings::default() };
    let kin = flown.kinematics();
    let at_goal = |m: usize, s: &[f64]| goal.contains(kin, m, s);

    let reconfiguration = !matches!(strategy, StrategyArg::Nominal | StrategyArg::Recalculated)
        && flown.fingerprint() != nominal.fingerprint();
    let map = if reconfiguration { ModeMap::between(&nominal, flown) } else { ModeMap::identity(flown.n_trims()) };
    let (view, reader) = readers(&vf, recalculated.as_ref(), &map);
    let mut recon_info = None;
    if reconfiguration {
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
        recon_info = Some(json!({
            "value_function_automaton": nominal.name(),
            "value_function_fingerprint": nominal.fingerprint(),
            "flown_automaton": flown.name(),
            "flown_fingerprint": flown.fingerprint(),
            "interpolated_trims": interp.iter().map(|&i| flown.trims()[i].id).collect::<Vec<_>>(),
            "trims_without_value": unmapped.iter().map(|&i| flown.trims()[i].id).collect::<Vec<_>>(),
            "message": msg,
        }));
    }
    let j0 = match strategy {
        StrategyArg::Recalculated => reader.value(mode0, &s0),
        _ => view.value(mode0, &s0),
    };
    let mut fallbacks = None;
    let run = match strategy {
        StrategyArg::Nominal | StrategyArg::Recalculated => {
            simulate(|m, s, _| decide(&problem, &reader, m, s), at_goal, mode0, &s0, COAST, &sim)
        }
        StrategyArg::Reconfigured => {
            simulate(|m, s, _| decide(&problem, &view, m, s), at_goal, mode0, &s0, COAST, &sim)
        }
        StrategyArg::LookaheadPartition => {
            let usage = nominal_usage(&vf, &nominal)?;
            // the nominal policy flown from a state, for the flown partition test
            let nominal_goal = nominal
                .trim_index(goal_id)
                .ok_or_else(|| input(format!("goal trim {goal_id} is not in the value function's automaton")))?;
            let nominal_problem = MaProblem::new(
                &nominal,
                vf.table().grid(),
                Goal { trims: vec![nominal_goal], ..goal.clone() },
                coast,
                tol,
            );
            let reader_nominal = vf.reader();
            let valid = (
                Validity::new(&nominal, flown, vf.table(), &usage),
                FlownPartition::new(&nominal_problem, &reader_nominal, flown),
            );
            let mut pilot = LookaheadPilot::new(&problem, &view, LookaheadSettings::default()).with_validity(&valid);
            let r = simulate(|m, s, t| pilot.choose(m, s, t), at_goal, mode0, &s0, COAST, &sim);
            fallbacks = Some(pilot.fallbacks);
            r
        }
        StrategyArg::Lookahead => {
            let mut pilot = LookaheadPilot::new(&problem, &view, LookaheadSettings::default());
            let r = simulate(|m, s, t| pilot.choose(m, s, t), at_goal, mode0, &s0, COAST, &sim);
            fallbacks = Some(pilot.fallbacks);
            r
        }
    };
    let segs = segments(flown, &run);
    if let Some(p) = &args.csv {
        write_output(p, csv(flown, &run).as_bytes())?;
    }
    let strategy_name = match strategy {
        StrategyArg::Nominal => "nominal",
        StrategyArg::Reconfigured => "reconfigured",
        StrategyArg::Recalculated => "recalculated",
        StrategyArg::Lookahead => "reconfigured-lookahead",
        StrategyArg::LookaheadPartition => "reconfigured-lookahead-partition",
    };
    let (outcome, reason) = match &run.outcome {
        Outcome::Reached => ("reached", None),
        Outcome::NoSolution { reason } => ("no-solution", Some(reason.clone())),
        Outcome::TimeLimit => ("time-limit", None),
    };
    for n in &notes {
        eprintln!("note: {n}");
    }
    if args.json {
        let samples: Vec<_> = run
            .samples
            .iter()
            .map(|p| json!({"t": p.t, "trim": flown.trims()[p.mode].id, "state": p.state, "label": p.label}))
            .collect();
        let v = json!({
            "strategy": strategy_name,
            "spec": spec_name,
            "value_function": args.vf.display().to_string(),
            "automaton": flown.name(),
            "reconfiguration": recon_info,
            "from": {"trim": args.trim, "state": s0},
            "goal_trim": goal_id,
            "estimated_cost": if j0.is_finite() { json!(j0) } else { json!(null) },
            "outcome": outcome,
            "reason": reason,
            "reached_goal": run.reached(),
            "time_s": run.time_to_goal(),
            "elapsed_s": run.time,
            "cost": run.cost,
            "decisions": run.decisions,
            "lookahead_fallbacks": fallbacks,
            "sequence": segs,
            "samples": samples,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        if let Some(r) = &recon_info {
            println!("{}", r["message"].as_str().unwrap_or_default());
        }
        let names = state_names(kin);
        let st: Vec<String> = names.iter().zip(&s0).map(|(n, v)| format!("{n} = {v}")).collect();
        println!(
            "plan: strategy {strategy_name} on `{}`, from trim {} at {} to goal trim {goal_id}; estimated cost-to-go {}",
            flown.name(),
            args.trim,
            st.join(", "),
            if j0.is_finite() { format!("{j0:.4}") } else { "inf (unreachable)".into() }
        );
        for s in &segs {
            match s.to {
                None => println!("  t = {:>9.4} s  coast in trim {} for {:.4} s", s.t, s.trim, s.duration_s),
                Some(to) => println!("  t = {:>9.4} s  maneuver {} -> {} ({:.4} s)", s.t, s.trim, to, s.duration_s),
            }
        }
        match &run.outcome {
            Outcome::Reached => println!(
                "outcome: goal reached at t = {:.4} s (cost {:.4}, {} decisions)",
                run.time, run.cost, run.decisions
            ),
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
    Ok(if run.reached() { 0 } else { EXIT_FAILURE })
}

/// The nominal policy's primitive usage (partition function), rebuilt from the
/// `.vf`'s `policy` channel and the problem it records (`guidance::stored`).
fn nominal_usage(vf: &ValueFile, nominal: &Automaton) -> Result<Usage, CliError> {
    let policy = vf.policy().map_err(stored_error)?.ok_or_else(|| {
        input(format!(
            "{}: no `policy` channel (per-node optimal primitive); --strategy lookahead-partition needs a value \
             function written by `vfguide solve`",
            vf.origin()
        ))
    })?;
    let solved = vf.solved_for_automaton(nominal.clone()).map_err(stored_error)?;
    let problem = solved.problem(vf.table().grid());
    let solution = Solution {
        values: vf.table().clone(),
        policy: policy.to_vec(),
        iterations: 0,
        residual: 0.0,
        termination: Termination::Converged,
        wall: std::time::Duration::ZERO,
    };
    Ok(primitive_usage(&problem, &solution))
}
