//! `vfguide reconfigure` and `vfguide diff`.

use automaton::{apply_edits, diff as automaton_diff, to_spec_toml, Automaton, Edit, Maneuver, Trim};
use serde_json::json;

use crate::cli::{DiffArgs, ReconfigureArgs};
use crate::error::{input, CliError, CmdResult};
use crate::files::{load_spec, parse_edits, read_text, write_output};

fn num(key: &str, v: &str, ctx: &str) -> Result<f64, CliError> {
    v.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| input(format!("{ctx}: `{key}` = {v:?} is not a finite number")))
}

fn id(key: &str, v: &str, ctx: &str) -> Result<u32, CliError> {
    v.trim().parse::<u32>().map_err(|_| input(format!("{ctx}: `{key}` = {v:?} is not a trim id (integer >= 0)")))
}

fn id_list(a: &Automaton, key: &str, v: &str, ctx: &str) -> Result<Vec<u32>, CliError> {
    match v.trim() {
        "all" => Ok(a.trims().iter().map(|t| t.id).collect()),
        "none" | "" => Ok(Vec::new()),
        s => s.split(';').map(|p| id(key, p, ctx)).collect(),
    }
}

fn pairs<'s>(s: &'s str, ctx: &str) -> Result<Vec<(&'s str, &'s str)>, CliError> {
    s.split(',')
        .map(|kv| {
            kv.split_once('=')
                .map(|(k, v)| (k.trim(), v.trim()))
                .ok_or_else(|| input(format!("{ctx}: {kv:?} is not key=value")))
        })
        .collect()
}

fn parse_add_trim(a: &Automaton, s: &str) -> Result<Edit, CliError> {
    let ctx = format!("--add-trim {s:?}");
    let mut trim_id = None;
    let mut velocity = None;
    let mut trim = Trim::new(0, 0.0);
    let mut to = None;
    let mut from = None;
    for (k, v) in pairs(s, &ctx)? {
        match k {
            "id" => trim_id = Some(id(k, v, &ctx)?),
            "velocity" => velocity = Some(num(k, v, &ctx)?),
            "name" => trim.name = v.to_string(),
            "flight_path_deg" => trim.flight_path_deg = num(k, v, &ctx)?,
            "turn_rate_deg_s" => trim.turn_rate_deg_s = num(k, v, &ctx)?,
            "coast_cost_rate" => trim.coast_cost_rate = num(k, v, &ctx)?,
            "to" => to = Some(id_list(a, k, v, &ctx)?),
            "from" => from = Some(id_list(a, k, v, &ctx)?),
            other => {
                return Err(input(format!(
                    "{ctx}: unknown key `{other}`; valid keys: id, velocity, name, flight_path_deg, \
                     turn_rate_deg_s, coast_cost_rate, to, from"
                )))
            }
        }
    }
    trim.id = trim_id.ok_or_else(|| input(format!("{ctx}: give the new trim's id=N")))?;
    trim.velocity = velocity.ok_or_else(|| input(format!("{ctx}: give the new trim's velocity=V (ft/s)")))?;
    let all: Vec<u32> = a.trims().iter().map(|t| t.id).collect();
    Ok(Edit::AddTrim { trim, to: to.unwrap_or_else(|| all.clone()), from: from.unwrap_or(all) })
}

fn parse_add_maneuver(a: &Automaton, s: &str) -> Result<Edit, CliError> {
    let ctx = format!("--add-maneuver {s:?}");
    let (mut from, mut to, mut dur, mut cost, mut disp, mut heading) = (None, None, None, None, None, 0.0);
    for (k, v) in pairs(s, &ctx)? {
        match k {
            "from" => from = Some(id(k, v, &ctx)?),
            "to" => to = Some(id(k, v, &ctx)?),
            "duration_s" => dur = Some(num(k, v, &ctx)?),
            "cost" => cost = Some(num(k, v, &ctx)?),
            "displacement" => disp = Some(v.split(';').map(|p| num(k, p, &ctx)).collect::<Result<Vec<_>, _>>()?),
            "heading_change_deg" => heading = num(k, v, &ctx)?,
            other => {
                return Err(input(format!(
                    "{ctx}: unknown key `{other}`; valid keys: from, to, duration_s, cost, displacement, \
                     heading_change_deg"
                )))
            }
        }
    }
    let duration_s = dur.ok_or_else(|| input(format!("{ctx}: give duration_s=T")))?;
    Ok(Edit::AddManeuver(Maneuver {
        from: from.ok_or_else(|| input(format!("{ctx}: give from=ID")))?,
        to: to.ok_or_else(|| input(format!("{ctx}: give to=ID")))?,
        duration_s,
        cost: cost.unwrap_or(duration_s),
        displacement: disp.unwrap_or_else(|| vec![0.0; a.kinematics().displacement_dim()]),
        heading_change_deg: heading,
        derived: false,
    }))
}

fn colon_pair(s: &str) -> Option<(&str, &str)> {
    let (a, b) = s.split_once(':')?;
    Some((a.trim(), b.trim()))
}

/// The edits the command line asks for, in application order.
pub fn collect_edits(a: &Automaton, args: &ReconfigureArgs) -> Result<Vec<Edit>, CliError> {
    let mut edits = Vec::new();
    if let Some(p) = &args.edits {
        let text = read_text(p, "edits file")?;
        let list = parse_edits(&text, &p.display().to_string())?;
        edits.extend(list);
    }
    for s in &args.remove_maneuver {
        let (f, t) = colon_pair(s)
            .ok_or_else(|| input(format!("--remove-maneuver {s:?}: expected FROM:TO trim ids, e.g. 2:1")))?;
        edits.push(Edit::RemoveManeuver {
            from: id("from", f, "--remove-maneuver")?,
            to: id("to", t, "--remove-maneuver")?,
        });
    }
    edits.extend(args.remove_trim.iter().map(|&t| Edit::RemoveTrim(t)));
    for s in &args.add_trim {
        edits.push(parse_add_trim(a, s)?);
    }
    for s in &args.add_maneuver {
        edits.push(parse_add_maneuver(a, s)?);
    }
    if let Some(s) = &args.accel_limits {
        let (lo, hi) = colon_pair(s)
            .ok_or_else(|| input(format!("--accel-limits {s:?}: expected MIN:MAX in ft/s^2, e.g. -0.5:1")))?;
        edits.push(Edit::SetAccelLimits {
            accel_min: num("min", lo, "--accel-limits")?,
            accel_max: num("max", hi, "--accel-limits")?,
        });
    }
    Ok(edits)
}

pub fn reconfigure(args: ReconfigureArgs) -> CmdResult {
    let a = load_spec(&args.spec)?;
    let edits = collect_edits(&a, &args)?;
    if edits.is_empty() {
        return Err(input(
            "no edits given: use --remove-trim, --remove-maneuver, --add-trim, --add-maneuver, --accel-limits \
             or --edits",
        ));
    }
    let mut b = apply_edits(&a, &edits).map_err(|e| input(format!("{}: {e}", args.spec.display())))?;
    if let Some(n) = &args.name {
        b = b.with_name(n.clone());
    }
    let text = format!(
        "# Written by vfguide reconfigure from {} with edits:\n{}\n{}",
        args.spec.display(),
        edits.iter().map(|e| format!("#   {e}")).collect::<Vec<_>>().join("\n"),
        to_spec_toml(&b)
    );
    // make sure what we write reads back as the automaton we mean
    let check = automaton::parse_spec(&text, &args.output.display().to_string())
        .map_err(|e| input(format!("internal: the written spec does not read back: {e}")))?;
    debug_assert_eq!(check.fingerprint(), b.fingerprint());
    write_output(&args.output, text.as_bytes())?;
    let d = automaton_diff(&a, &b);
    if args.json {
        let v = json!({
            "input": args.spec.display().to_string(),
            "output": args.output.display().to_string(),
            "edits": edits,
            "fingerprint_before": a.fingerprint(),
            "fingerprint_after": b.fingerprint(),
            "diff": d,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        println!(
            "wrote {} ({} trims, {} maneuvers, fingerprint {})",
            args.output.display(),
            b.n_trims(),
            b.maneuvers().len(),
            b.fingerprint()
        );
        print!("{d}");
        if !d.to_string().ends_with('\n') {
            println!();
        }
    }
    Ok(0)
}

pub fn diff(args: DiffArgs) -> CmdResult {
    let a = load_spec(&args.old)?;
    let b = load_spec(&args.new)?;
    let d = automaton_diff(&a, &b);
    if args.json {
        let v = json!({
            "old": args.old.display().to_string(),
            "new": args.new.display().to_string(),
            "identical": d.is_empty(),
            "fingerprint_old": a.fingerprint(),
            "fingerprint_new": b.fingerprint(),
            "diff": d,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        println!("--- {} ({}, fingerprint {})", args.old.display(), a.name(), a.fingerprint());
        println!("+++ {} ({}, fingerprint {})", args.new.display(), b.name(), b.fingerprint());
        let s = d.to_string();
        print!("{s}");
        if !s.ends_with('\n') {
            println!();
        }
    }
    Ok(0)
}
