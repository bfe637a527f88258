//! Helpers shared by the unit tests of this crate (compiled for tests only).

use automaton::{Automaton, Kinematics, ManeuverModel, Trim, TrimId};

/// A fully connected double-integrator automaton on a line: trim `i + 1`
/// holds velocity `vs[i]` ft/s, maneuvers accelerate at -1..1 ft/s^2.
pub(crate) fn di(vs: &[f64]) -> Automaton {
    let trims = vs.iter().enumerate().map(|(i, &v)| Trim::new(i as TrimId + 1, v)).collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    Automaton::fully_connected("di", Kinematics::Line, model, trims).unwrap()
}

/// A Dubins car in the horizontal plane: trim 1 turns at 20 deg/s, trim 2 flies straight, both
/// at 50 ft/s, switching freely (instantaneous maneuvers).
pub(crate) fn car() -> Automaton {
    let text = "format = \"vfguide-automaton/1\"\nname = \"car\"\nkinematics = \"horizontal-plane\"\n\
                [maneuver_model]\nkind = \"instantaneous\"\n\
                [[trim]]\nid = 1\nvelocity = 50.0\nturn_rate_deg_s = 20.0\nto = [2]\n\
                [[trim]]\nid = 2\nvelocity = 50.0\nto = [1]\n";
    automaton::parse_spec(text, "car.toml").unwrap()
}
