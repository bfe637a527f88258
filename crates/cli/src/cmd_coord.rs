//! `vfguide coord`: a horizontal-plane value function as the coordination
//! function of task allocation (thesis 4.5, Eq. 4.1); with `--queries`, JSON lines of queries
//! with sensor geometry (thesis 4.5.1: approach cones and standoffs,
//! `guidance::coord::best_approach`). With `--fly`, every cost is the guidance law flown on the
//! value function to the goal set (`guidance::coord::flown_cost`) instead of a lookup; with
//! `--hybrid`, the lookup where it is trusted and the flight near a jump of the value
//! (`guidance::coord::hybrid_cost`), by the look-ahead pilot with `--look-ahead`.

use std::io::{self, BufRead, BufWriter, Write};

use automaton::Kinematics;
use guidance::coord::{
    best_approach, best_flown_approach, best_hybrid_approach, flown_cost, hybrid_cost_judged, ApproachSet, JumpTest,
    Pilot,
};
use guidance::{MaProblem, ValueFile};
use serde::Deserialize;
use serde_json::json;

use crate::cli::CoordArgs;
use crate::cmd_check::unknown_trim;
use crate::error::{input, runtime, CmdResult, EXIT_OK};
use crate::files::{automaton_for_vf, load_vf, parse_state, stored_error};

/// Pose of `vehicle` relative to `target`, in the target's frame (x, y ft; psi deg in [0, 360)).
pub fn relative(vehicle: [f64; 3], target: [f64; 3]) -> [f64; 3] {
    guidance::coord::relative(vehicle, target)
}

fn pose(text: &str, what: &str) -> Result<[f64; 3], crate::error::CliError> {
    let v = parse_state(text)?;
    match v.as_slice() {
        [x, y, p] => Ok([*x, *y, *p]),
        _ => Err(input(format!("{what} {text:?} has {} components; a pose is x,y,psi (ft, ft, deg)", v.len()))),
    }
}

pub fn run(args: CoordArgs) -> CmdResult {
    let vf = load_vf(&args.vf)?;
    let a = automaton_for_vf(&vf, None)?;
    if a.kinematics() != Kinematics::HorizontalPlane {
        return Err(input(format!(
            "{}: automaton `{}` has {} kinematics; a coordination function needs a horizontal-plane value function",
            args.vf.display(),
            a.name(),
            a.kinematics()
        )));
    }
    let trim_id = match args.trim {
        Some(t) => t,
        None => vf
            .goal_trim()
            .map_err(stored_error)?
            .ok_or_else(|| input(format!("{} does not record its goal trim; give --trim", args.vf.display())))?,
    };
    let mode = a.trim_index(trim_id).ok_or_else(|| unknown_trim(&a, "--trim", trim_id))?;
    // --fly, --hybrid: the problem the table was solved for, whose guidance law is flown
    let solved =
        if args.fly || args.hybrid { Some(vf.solved_for_automaton(a.clone()).map_err(stored_error)?) } else { None };
    let problem = solved.as_ref().map(|sf| sf.problem(vf.table().grid()));
    let cost = match problem.as_ref() {
        Some(p) if args.hybrid => {
            let pilot = if args.look_ahead { Pilot::LookAhead(Default::default()) } else { Pilot::Law };
            Cost::Hybrid(p, JumpTest::of(p).flown_by(pilot))
        }
        Some(p) => Cost::Flown(p),
        None => Cost::Lookup,
    };
    if args.queries {
        let stdin = io::stdin();
        let stdout = io::stdout();
        let mut out = BufWriter::new(stdout.lock());
        let r = answer(&vf, &a, cost, mode, stdin.lock(), &mut out).and_then(|_| out.flush());
        return match r {
            Ok(()) => Ok(EXIT_OK),
            Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(EXIT_OK),
            Err(e) => Err(runtime(format!("coord I/O failed: {e}"))),
        };
    }
    let vehicle = pose(args.vehicle.as_deref().unwrap_or_default(), "--vehicle")?;
    let mut rows = Vec::with_capacity(args.targets.len());
    for (k, t) in args.targets.iter().enumerate() {
        let target = pose(t, "--target")?;
        let s = relative(vehicle, target);
        let (j, flown) = match cost {
            Cost::Flown(p) => (flown_cost(p, &vf.reader(), mode, &s, f64::INFINITY), true),
            Cost::Hybrid(p, test) => {
                let (c, judged) = hybrid_cost_judged(p, &vf.reader(), &test, mode, &s, f64::INFINITY);
                (c, judged.distrusted)
            }
            Cost::Lookup => (Some(vf.value(mode, &s)), false),
        };
        let j = j.unwrap_or(f64::INFINITY);
        let inside = vf.table().grid().contains(&s);
        rows.push((k, target, s, j, inside, flown));
    }
    if args.sort {
        rows.sort_by(|a, b| a.3.total_cmp(&b.3));
    }
    if args.json {
        let v: Vec<_> = rows
            .iter()
            .map(|(k, t, s, j, inside, flown)| {
                let mut row = json!({"target": k + 1, "pose": t, "relative": s, "cost": j.is_finite().then_some(*j),
                       "inside_grid": inside});
                match cost {
                    Cost::Lookup => {}
                    Cost::Flown(_) => row["flown"] = json!(true),
                    Cost::Hybrid(..) => {
                        row["hybrid"] = json!(true);
                        row["flown"] = json!(flown);
                    }
                }
                row
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"vehicle": vehicle, "trim": trim_id, "targets": v})).expect("JSON")
        );
    } else {
        let what = match cost {
            Cost::Lookup => "cost-to-go from",
            Cost::Flown(_) => "cost of flying the guidance law on",
            Cost::Hybrid(..) => "hybrid cost (lookup, or flight near a jump: *) on",
        };
        println!(
            "vehicle at ({}, {}) ft heading {} deg in trim {trim_id}; {what} `{}`:",
            vehicle[0],
            vehicle[1],
            vehicle[2],
            a.name()
        );
        for (k, t, s, j, inside, flown) in &rows {
            let mark = if matches!(cost, Cost::Hybrid(..)) && *flown { " *" } else { "" };
            let text = if j.is_finite() {
                format!("{j:.3}{mark}")
            } else if *inside {
                if *flown {
                    "no arrival".into()
                } else {
                    "unreachable".into()
                }
            } else {
                "outside the grid".into()
            };
            println!(
                "  target {} at ({}, {}) ft, approach {} deg: {text}   (relative pose {:.1}, {:.1}, {:.1})",
                k + 1,
                t[0],
                t[1],
                t[2],
                s[0],
                s[1],
                s[2]
            );
        }
    }
    Ok(EXIT_OK)
}

/// What a coordination cost is (`vfguide coord`, `--fly`, `--hybrid`).
#[derive(Clone, Copy)]
enum Cost<'p, 'a> {
    /// The value function read at the relative pose.
    Lookup,
    /// The guidance law flown on the value function (`guidance::coord::flown_cost`).
    Flown(&'p MaProblem<'a>),
    /// The lookup where it is trusted, the flight near a jump (`guidance::coord::hybrid_cost`).
    Hybrid(&'p MaProblem<'a>, JumpTest),
}

/// One query line of `vfguide coord --queries` (docs/FORMATS.md, "Coordination query lines").
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct QueryLine {
    /// Vehicle pose, [x ft, y ft, psi deg].
    vehicle: [f64; 3],
    /// Target pose, [x ft, y ft, psi deg]: the approach headings are relative to its psi.
    target: [f64; 3],
    /// Cone centres, deg relative to the target heading (default: `[0]`).
    #[serde(default = "zero_list")]
    approach_deg: Vec<f64>,
    /// Half width of each cone, deg (default 0).
    #[serde(default)]
    cone_deg: f64,
    /// Sampled headings per cone (default 1, or 5 with a cone).
    #[serde(default)]
    headings: Option<usize>,
    /// Standoff distances, ft (default: `[0]`).
    #[serde(default = "zero_list")]
    standoff_ft: Vec<f64>,
    /// Trim id of the vehicle (default: the value function's goal trim or --trim).
    #[serde(default)]
    trim: Option<u32>,
}

fn zero_list() -> Vec<f64> {
    vec![0.0]
}

/// The answer to one query line, as a JSON value (`{"error": ..}` for a bad line).
fn answer_line(
    vf: &ValueFile,
    a: &automaton::Automaton,
    cost: Cost<'_, '_>,
    default_mode: usize,
    line: &str,
) -> serde_json::Value {
    let q: QueryLine = match serde_json::from_str(line) {
        Ok(q) => q,
        Err(e) => return json!({"error": format!("not a coordination query: {e}")}),
    };
    let mode = match q.trim {
        None => default_mode,
        Some(t) => match a.trim_index(t) {
            Some(m) => m,
            None => {
                let ids: Vec<String> = a.trims().iter().map(|t| t.id.to_string()).collect();
                return json!({"error": format!("unknown trim {t}; the value function has trims {}", ids.join(", "))});
            }
        },
    };
    let set = ApproachSet {
        centres_deg: q.approach_deg,
        half_width_deg: q.cone_deg,
        headings_per_cone: q.headings.unwrap_or(if q.cone_deg > 0.0 { 5 } else { 1 }),
        standoffs_ft: q.standoff_ft,
    };
    if let Err(e) = set.validate() {
        return json!({"error": e.to_string()});
    }
    if let Some(v) = q.vehicle.iter().chain(&q.target).find(|v| !v.is_finite()) {
        return json!({"error": format!("pose component {v} is not a finite number")});
    }
    let grid = vf.table().grid();
    let best = match cost {
        Cost::Flown(p) => best_flown_approach(p, &vf.reader(), mode, q.vehicle, q.target, &set),
        Cost::Hybrid(p, test) => best_hybrid_approach(p, &vf.reader(), &test, mode, q.vehicle, q.target, &set),
        Cost::Lookup => best_approach(|s| vf.value(mode, s), q.vehicle, q.target, &set),
    };
    match best {
        Some(b) => {
            let mut out = json!({
                "cost": b.cost,
                "heading_deg": b.heading_deg,
                "approach_deg": b.relative_heading_deg,
                "standoff_ft": b.standoff_ft,
                "goal": b.goal,
                "relative": b.relative,
                "lookups": b.lookups,
            });
            match cost {
                Cost::Lookup => {}
                Cost::Flown(_) => out["flown"] = json!(true),
                Cost::Hybrid(..) => {
                    out["hybrid"] = json!(true);
                    out["flights"] = json!(b.flights);
                }
            }
            out
        }
        None => {
            let inside = set.candidates().any(|(h, d)| {
                let g = guidance::coord::approach_pose([q.target[0], q.target[1]], q.target[2] + h, d);
                grid.contains(&guidance::coord::relative(q.vehicle, g))
            });
            let note = if inside && !matches!(cost, Cost::Lookup) {
                "the guidance law arrives from no candidate approach"
            } else if inside {
                "goal not reachable from the vehicle for any candidate approach"
            } else {
                "every candidate approach puts the vehicle outside the grid"
            };
            json!({"cost": null, "note": note, "lookups": set.len()})
        }
    }
}

/// Answer every line of `input` (blank lines skipped) on `out`.
fn answer(
    vf: &ValueFile,
    a: &automaton::Automaton,
    cost: Cost<'_, '_>,
    mode: usize,
    input: impl BufRead,
    out: &mut impl Write,
) -> io::Result<()> {
    for line in input.lines() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        writeln!(out, "{}", answer_line(vf, a, cost, mode, &line))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::relative;

    #[test]
    fn relative_pose_is_in_the_target_frame() {
        // Target at (100, 0) heading north (90 deg); the vehicle at the origin heading east is
        // 100 ft west of it. In the target frame (x along the target's heading, north; y to its
        // left, west) that is x = 0, y = 100, and the vehicle heads -90 = 270 deg.
        let s = relative([0.0, 0.0, 0.0], [100.0, 0.0, 90.0]);
        assert!((s[0] - 0.0).abs() < 1e-12 && (s[1] - 100.0).abs() < 1e-12 && (s[2] - 270.0).abs() < 1e-12, "{s:?}");
        // Same pose: origin of the frame.
        assert_eq!(relative([5.0, 6.0, 30.0], [5.0, 6.0, 30.0]), [0.0, 0.0, 0.0]);
    }
}
