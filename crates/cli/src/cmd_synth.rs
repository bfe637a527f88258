//! `vfguide synth MODEL -o SPEC`: LP maneuver synthesis (thesis 3.3.1) from a
//! linear-model file into an automaton spec.

use std::fmt::Write as _;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::json;
use synth::{parse_model, synthesize_automaton, LinearModel, Synthesis};

use crate::cli::SynthArgs;
use crate::error::{input, runtime, CmdResult, EXIT_OK};
use crate::files::{read_text, write_output};

pub fn run(args: SynthArgs) -> CmdResult {
    let text = read_text(&args.model, "linear model")?;
    let origin = args.model.display().to_string();
    let model = parse_model(&text, &origin).map_err(|e| input(e.to_string()))?;
    let n_pairs = model.n_pairs();
    if !args.quiet {
        eprintln!(
            "synthesising `{}`: {} trims, {} maneuvers to find ({} model, dt = {} s, at most {} s each)",
            model.name,
            model.trims.len(),
            n_pairs,
            if model.discrete { "discrete" } else { "continuous" },
            model.dt,
            model.max_duration_s
        );
    }
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        let b = ProgressBar::with_draw_target(Some(n_pairs as u64), ProgressDrawTarget::stderr());
        b.set_style(
            ProgressStyle::with_template("{spinner} maneuver {pos}/{len} [{elapsed_precise}]")
                .expect("template")
                .tick_chars("-\\|/ "),
        );
        b
    };
    let start = Instant::now();
    let result = synthesize_automaton(&model, &|| bar.inc(1));
    bar.finish_and_clear();
    let s = result.map_err(|e| runtime(format!("synthesis of {origin} failed: {e}")))?;
    let wall = start.elapsed().as_secs_f64();

    let description = if model.description.is_empty() {
        format!("synthesised by `vfguide synth` from {origin}")
    } else {
        format!("{} (synthesised by `vfguide synth` from {origin})", model.description)
    };
    let automaton = s.automaton.clone().with_description(description);
    let header = header(&model, &s, &origin);
    let body = automaton::to_spec_toml(&automaton);
    write_output(&args.output, format!("{header}{body}").as_bytes())?;

    if let Some(path) = &args.trajectories {
        write_output(path, trajectories_csv(&model, &s).as_bytes())?;
    }
    let unreachable: Vec<_> = s.unreachable().map(|p| json!([p.from, p.to])).collect();
    if args.json {
        let v = json!({
            "model": origin,
            "output": args.output.display().to_string(),
            "name": model.name,
            "kinematics": model.kinematics.as_str(),
            "dt_s": model.dt,
            "trims": model.trims.len(),
            "maneuvers": automaton.maneuvers().len(),
            "unreachable": unreachable,
            "wall_s": wall,
            "pairs": s.pairs.iter().map(|p| {
                let m = p.maneuver.as_ref();
                json!({
                    "from": p.from,
                    "to": p.to,
                    "steps": p.lp.as_ref().map(|l| l.steps),
                    "duration_s": m.map(|m| m.duration_s),
                    "cost": m.map(|m| m.cost),
                    "displacement_ft": m.map(|m| m.displacement.clone()),
                    "heading_change_deg": m.map(|m| m.heading_change_deg),
                    "fuel": p.lp.as_ref().map(|l| l.cost * model.dt),
                })
            }).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        let durations: Vec<f64> = automaton.maneuvers().iter().map(|m| m.duration_s).collect();
        let (lo, hi) = durations.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
        println!(
            "wrote {}: `{}`, {} trims, {} maneuvers (durations {:.2} .. {:.2} s) in {:.2} s",
            args.output.display(),
            automaton.name(),
            automaton.n_trims(),
            automaton.maneuvers().len(),
            lo,
            hi,
            wall
        );
        if !unreachable.is_empty() {
            let list: Vec<String> = s.unreachable().map(|p| format!("{} -> {}", p.from, p.to)).collect();
            println!("not reachable within {} s (left out of the spec): {}", model.max_duration_s, list.join(", "));
        }
    }
    Ok(EXIT_OK)
}

/// Every maneuver's time history: one row per sample `k = 0..N` with the time,
/// the states and the inputs held over the next step (empty at `k = N`).
fn trajectories_csv(model: &LinearModel, s: &Synthesis) -> String {
    let mut out = String::from("from,to,step,t_s");
    for n in model.state_names.iter().chain(&model.input_names) {
        let _ = write!(out, ",{n}");
    }
    out.push('\n');
    for p in &s.pairs {
        let Some(lp) = &p.lp else { continue };
        let tr = &lp.trajectory;
        for (k, x) in tr.states.iter().enumerate() {
            let _ = write!(out, "{},{},{k},{}", p.from, p.to, k as f64 * model.dt);
            for v in x {
                let _ = write!(out, ",{v}");
            }
            match tr.inputs.get(k) {
                Some(u) => {
                    for v in u {
                        let _ = write!(out, ",{v}");
                    }
                }
                None => out.push_str(&",".repeat(model.n_inputs())),
            }
            out.push('\n');
        }
    }
    out
}

/// Comment block at the top of the written spec: where it came from and how
/// each maneuver was found.
fn header(model: &LinearModel, s: &Synthesis, origin: &str) -> String {
    let mut h = String::new();
    let _ = writeln!(h, "# Synthesised by `vfguide synth {origin}` (LP maneuver synthesis, thesis 3.3.1):");
    let _ = writeln!(h, "# minimum steps by bisection, then minimum weighted L1 input deviation, dt = {} s.", model.dt);
    let _ = writeln!(h, "# Units: ft, s, deg. Maneuvers not reachable within {} s are left out.", model.max_duration_s);
    for p in s.unreachable() {
        let _ = writeln!(h, "# not reachable: {} -> {}", p.from, p.to);
    }
    h
}
