//! Helpers shared by the unit tests of this crate (compiled for tests only).

use automaton::{Automaton, Kinematics, ManeuverModel, Trim, TrimId};

/// A fully connected double-integrator automaton on a line: trim `i + 1`
/// holds velocity `vs[i]` ft/s, maneuvers accelerate at -1..1 ft/s^2.
pub(crate) fn di(vs: &[f64]) -> Automaton {
    let trims = vs.iter().enumerate().map(|(i, &v)| Trim::new(i as TrimId + 1, v)).collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    Automaton::fully_connected("di", Kinematics::Line, model, trims).unwrap()
}
