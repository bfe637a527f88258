//! `vfguide check SPEC [--goal TRIM]`.

use automaton::Automaton;
use serde_json::json;

use crate::cli::CheckArgs;
use crate::error::{input, CliError, CmdResult};
use crate::files::load_spec;

fn ids(v: &[u32]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.iter().map(u32::to_string).collect::<Vec<_>>().join(", ")
}

fn pairs(v: &[(u32, u32)]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.iter().map(|(a, b)| format!("{a}->{b}")).collect::<Vec<_>>().join(", ")
}

/// Known trim ids, for error messages.
pub fn known_trims(a: &Automaton) -> String {
    a.trims().iter().map(|t| t.id.to_string()).collect::<Vec<_>>().join(", ")
}

/// Error for an unknown trim id.
pub fn unknown_trim(a: &Automaton, what: &str, id: u32) -> CliError {
    input(format!("{what}: unknown trim {id} in automaton `{}`; known trims: {}", a.name(), known_trims(a)))
}

pub fn run(args: CheckArgs) -> CmdResult {
    let a = load_spec(&args.spec)?;
    let sccs = a.strongly_connected_components();
    let controllable = a.is_strongly_connected();
    let report = match args.goal {
        Some(g) => {
            if a.trim(g).is_none() {
                return Err(unknown_trim(&a, "--goal", g));
            }
            Some(a.controllability(g).map_err(|e| input(format!("--goal {g}: {e}")))?)
        }
        None => None,
    };
    if args.json {
        let v = json!({
            "spec": args.spec.display().to_string(),
            "valid": true,
            "name": a.name(),
            "description": a.description(),
            "kinematics": a.kinematics().as_str(),
            "trims": a.n_trims(),
            "maneuvers": a.maneuvers().len(),
            "fingerprint": a.fingerprint(),
            "sccs": sccs,
            "controllable": controllable,
            "goal_report": report,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
        return Ok(0);
    }
    println!("{}: valid automaton `{}`", args.spec.display(), a.name());
    if !a.description().is_empty() {
        println!("  {}", a.description());
    }
    println!(
        "  kinematics {} (state {}), {} trims, {} maneuvers, fingerprint {}",
        a.kinematics(),
        a.kinematics().state_labels().join(", "),
        a.n_trims(),
        a.maneuvers().len(),
        a.fingerprint()
    );
    println!("strongly connected components: {}", sccs.len());
    for (i, c) in sccs.iter().enumerate() {
        println!("  {}: trims {}", i + 1, ids(c));
    }
    if controllable {
        println!("controllable: yes (every trim can reach every other trim)");
    } else {
        println!("controllable: no (the maneuver graph is not strongly connected; see the components above)");
    }
    let Some(r) = report else {
        println!("(give --goal TRIM for reachability of a goal and the core vs performance set)");
        return Ok(0);
    };
    println!("goal trim {}:", r.goal);
    println!("  trims that can reach it: {}", ids(&r.can_reach_goal));
    if r.cannot_reach_goal.is_empty() {
        println!("  every trim can reach the goal trim");
    } else {
        println!("  unreachable ({} trims):", r.cannot_reach_goal.len());
        for u in &r.cannot_reach_goal {
            println!("    trim {}: {}", u.trim, u.reason);
        }
    }
    println!("  reach cone (directions the goal can be approached from): {}", r.reach_cone);
    println!("  controllability core: trims {}; maneuvers {}", ids(&r.core_trims), pairs(&r.core_maneuvers));
    println!(
        "  performance set: trims {}; maneuvers {}",
        ids(&r.performance_trims),
        if r.performance_maneuvers.len() > 40 {
            format!("{} maneuvers", r.performance_maneuvers.len())
        } else {
            pairs(&r.performance_maneuvers)
        }
    );
    if !r.core_reasons.is_empty() {
        println!("  why each core primitive is core:");
        for c in &r.core_reasons {
            println!("    {c}");
        }
    }
    Ok(0)
}
