//! `vfguide coord`: a horizontal-plane value function as the coordination
//! function of task allocation (thesis 4.5, Eq. 4.1).

use automaton::Kinematics;
use serde_json::json;

use crate::cli::CoordArgs;
use crate::cmd_check::unknown_trim;
use crate::error::{input, CmdResult, EXIT_OK};
use crate::files::{automaton_for_vf, load_vf, parse_state, stored_error};

/// Pose of `vehicle` relative to `target`, in the target's frame (x, y ft; psi deg in [0, 360)).
pub fn relative(vehicle: [f64; 3], target: [f64; 3]) -> [f64; 3] {
    let (s, c) = target[2].to_radians().sin_cos();
    let (px, py) = (vehicle[0] - target[0], vehicle[1] - target[1]);
    [c * px + s * py, -s * px + c * py, (vehicle[2] - target[2]).rem_euclid(360.0)]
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
    let vehicle = pose(&args.vehicle, "--vehicle")?;
    let mut rows = Vec::with_capacity(args.targets.len());
    for (k, t) in args.targets.iter().enumerate() {
        let target = pose(t, "--target")?;
        let s = relative(vehicle, target);
        let j = vf.value(mode, &s);
        let inside = vf.table().grid().contains(&s);
        rows.push((k, target, s, j, inside));
    }
    if args.sort {
        rows.sort_by(|a, b| a.3.total_cmp(&b.3));
    }
    if args.json {
        let v: Vec<_> = rows
            .iter()
            .map(|(k, t, s, j, inside)| {
                json!({"target": k + 1, "pose": t, "relative": s, "cost": j.is_finite().then_some(*j),
                       "inside_grid": inside})
            })
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({"vehicle": vehicle, "trim": trim_id, "targets": v})).expect("JSON")
        );
    } else {
        println!(
            "vehicle at ({}, {}) ft heading {} deg in trim {trim_id}; cost-to-go from `{}`:",
            vehicle[0],
            vehicle[1],
            vehicle[2],
            a.name()
        );
        for (k, t, s, j, inside) in &rows {
            let cost = if j.is_finite() {
                format!("{j:.3}")
            } else if *inside {
                "unreachable".into()
            } else {
                "outside the grid".into()
            };
            println!(
                "  target {} at ({}, {}) ft, approach {} deg: {cost}   (relative pose {:.1}, {:.1}, {:.1})",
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
