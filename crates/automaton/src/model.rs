//! The in-memory maneuver automaton: trims, maneuvers, kinematics.

use serde::{Deserialize, Serialize};

/// User-facing trim identifier (the thesis numbers trims from 1).
pub type TrimId = u32;

/// How the continuous state relative to the goal moves.
///
/// Units throughout vfguide: feet, seconds, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kinematics {
    /// One axis: `s = [x]` ft; a trim moves at its signed `velocity` ft/s
    /// (double integrator MA, thesis 3.2.4).
    Line,
    /// Longitudinal plane: `s = [dx, dz]` ft (forward, up); a trim moves at
    /// `velocity * (cos gamma, sin gamma)` (thesis 3.3).
    VerticalPlane,
    /// Lateral plane: `s = [x, y, psi]` (ft, ft, deg, heading measured
    /// counter-clockwise from +x); a trim moves forward at `velocity` and
    /// turns at `turn_rate_deg_s` (thesis 3.4, 4.5).
    HorizontalPlane,
}

impl Kinematics {
    /// All kinematics, in declaration order.
    pub const ALL: [Kinematics; 3] = [Kinematics::Line, Kinematics::VerticalPlane, Kinematics::HorizontalPlane];

    /// The name used in spec files (`line`, `vertical-plane`, `horizontal-plane`).
    pub fn as_str(self) -> &'static str {
        match self {
            Kinematics::Line => "line",
            Kinematics::VerticalPlane => "vertical-plane",
            Kinematics::HorizontalPlane => "horizontal-plane",
        }
    }

    /// Dimension of the continuous state `s`.
    pub fn state_dim(self) -> usize {
        match self {
            Kinematics::Line => 1,
            Kinematics::VerticalPlane => 2,
            Kinematics::HorizontalPlane => 3,
        }
    }

    /// Number of displacement components of a maneuver (position only).
    pub fn displacement_dim(self) -> usize {
        match self {
            Kinematics::Line => 1,
            Kinematics::VerticalPlane | Kinematics::HorizontalPlane => 2,
        }
    }

    /// Names and units of the state components.
    pub fn state_labels(self) -> &'static [&'static str] {
        match self {
            Kinematics::Line => &["x [ft]"],
            Kinematics::VerticalPlane => &["dx [ft]", "dz [ft]"],
            Kinematics::HorizontalPlane => &["x [ft]", "y [ft]", "psi [deg]"],
        }
    }
}

impl std::fmt::Display for Kinematics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Largest difference (ft/s, deg, deg/s) at which two trims' parameters are
/// the same for [`Trim::same_parameters`].
pub const TRIM_MATCH_TOLERANCE: f64 = 1e-9;

/// A trim trajectory (relative equilibrium), thesis 2.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trim {
    /// Identifier, unique in the automaton.
    pub id: TrimId,
    /// Optional human-readable name ("level 300 fps").
    #[serde(default)]
    pub name: String,
    /// Speed in ft/s (signed on a [`Kinematics::Line`]).
    pub velocity: f64,
    /// Flight-path angle in degrees (vertical plane), positive up.
    #[serde(default)]
    pub flight_path_deg: f64,
    /// Turn rate in deg/s (horizontal plane), positive counter-clockwise.
    #[serde(default)]
    pub turn_rate_deg_s: f64,
    /// Cost per second of coasting in this trim (1 = minimum time).
    #[serde(default = "one")]
    pub coast_cost_rate: f64,
}

impl Trim {
    /// A trim with this id and velocity, no name, level, not turning, and a
    /// coasting cost of 1 per second (minimum time).
    pub fn new(id: TrimId, velocity: f64) -> Self {
        Trim { id, name: String::new(), velocity, flight_path_deg: 0.0, turn_rate_deg_s: 0.0, coast_cost_rate: 1.0 }
    }

    /// Whether `other` is the same trim trajectory: speed, flight-path angle
    /// and turn rate each within [`TRIM_MATCH_TOLERANCE`] (absolute). Ids,
    /// names and coasting costs are not compared: reconfigured automata
    /// renumber trims (thesis Table A.3), and this is the one rule by which
    /// vfguide matches trims across automata (value-function views, mode maps,
    /// start and goal trims of a reconfiguration).
    pub fn same_parameters(&self, other: &Trim) -> bool {
        (self.velocity - other.velocity).abs() < TRIM_MATCH_TOLERANCE
            && (self.flight_path_deg - other.flight_path_deg).abs() < TRIM_MATCH_TOLERANCE
            && (self.turn_rate_deg_s - other.turn_rate_deg_s).abs() < TRIM_MATCH_TOLERANCE
    }

    /// Short human-readable description: `trim 9 (300 ft/s, gamma +10 deg)`.
    pub fn describe(&self) -> String {
        let mut s = format!("trim {} ({} ft/s", self.id, self.velocity);
        if self.flight_path_deg != 0.0 {
            s.push_str(&format!(", gamma {:+} deg", self.flight_path_deg));
        }
        if self.turn_rate_deg_s != 0.0 {
            s.push_str(&format!(", turn {:+} deg/s", self.turn_rate_deg_s));
        }
        if self.coast_cost_rate != 1.0 {
            s.push_str(&format!(", coast cost {}/s", self.coast_cost_rate));
        }
        if !self.name.is_empty() {
            s.push_str(&format!(", \"{}\"", self.name));
        }
        s.push(')');
        s
    }
}

fn one() -> f64 {
    1.0
}

/// A maneuver: a finite transition between two trims, thesis 2.1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Maneuver {
    /// Trim the maneuver starts in.
    pub from: TrimId,
    /// Trim the maneuver ends in.
    pub to: TrimId,
    /// Duration in seconds (>= 0).
    pub duration_s: f64,
    /// Cost of flying it (for minimum-time automata: the duration).
    pub cost: f64,
    /// Position change over the maneuver, ft: `[dx]` on a line, `[dx, dz]`
    /// in the vertical plane, `[forward, left]` in the body frame of the
    /// starting heading in the horizontal plane.
    pub displacement: Vec<f64>,
    /// Heading change in degrees (horizontal plane), counter-clockwise.
    #[serde(default)]
    pub heading_change_deg: f64,
    /// True when the maneuver was generated by the automaton's
    /// [`ManeuverModel`] rather than listed explicitly.
    #[serde(default)]
    pub derived: bool,
}

/// How maneuvers are generated from the trims they connect when the spec
/// lists only connectivity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ManeuverModel {
    /// Line kinematics: change velocity at a constant acceleration,
    /// `accel_max` (> 0, ft/s^2) to speed up and `accel_min` (< 0) to slow
    /// down. Duration `dv / a`, displacement `(v'^2 - v^2) / (2 a)`, cost =
    /// duration (thesis 3.2.4, Appendix A.1-A.4).
    ConstantAcceleration {
        /// Deceleration limit, ft/s^2, < 0 (thesis `zeta_a`).
        accel_min: f64,
        /// Acceleration limit, ft/s^2, > 0 (thesis `zeta_b`).
        accel_max: f64,
    },
    /// Instantaneous trim switch: zero duration, displacement and cost
    /// (the lateral and LOCAAS automata, thesis 3.4 and 4.5.2).
    Instantaneous,
}

impl ManeuverModel {
    /// Duration, displacement and cost of a maneuver between two trims, or
    /// `None` when the model cannot connect them (for example a
    /// constant-acceleration model on a non-line automaton).
    pub fn derive(&self, kinematics: Kinematics, from: &Trim, to: &Trim) -> Option<Maneuver> {
        match *self {
            ManeuverModel::ConstantAcceleration { accel_min, accel_max } => {
                if kinematics != Kinematics::Line {
                    return None;
                }
                let dv = to.velocity - from.velocity;
                let a = if dv >= 0.0 { accel_max } else { accel_min };
                let (t, dx) = if dv == 0.0 {
                    (0.0, 0.0)
                } else {
                    (dv / a, (to.velocity * to.velocity - from.velocity * from.velocity) / (2.0 * a))
                };
                Some(Maneuver {
                    from: from.id,
                    to: to.id,
                    duration_s: t,
                    cost: t,
                    displacement: vec![dx],
                    heading_change_deg: 0.0,
                    derived: true,
                })
            }
            ManeuverModel::Instantaneous => Some(Maneuver {
                from: from.id,
                to: to.id,
                duration_s: 0.0,
                cost: 0.0,
                displacement: vec![0.0; kinematics.displacement_dim()],
                heading_change_deg: 0.0,
                derived: true,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trims_match_by_parameters_within_the_tolerance() {
        let a = Trim { name: "a".into(), coast_cost_rate: 2.0, flight_path_deg: 5.0, ..Trim::new(3, 300.0) };
        // id, name and coasting cost do not matter
        let b = Trim { flight_path_deg: 5.0, ..Trim::new(9, 300.0) };
        assert!(a.same_parameters(&b) && b.same_parameters(&a));
        let near = Trim { velocity: 300.0 + 0.5 * TRIM_MATCH_TOLERANCE, ..b.clone() };
        assert!(a.same_parameters(&near));
        for far in [
            Trim { velocity: 300.0 + 2.0 * TRIM_MATCH_TOLERANCE, ..b.clone() },
            Trim { flight_path_deg: 5.1, ..b.clone() },
            Trim { turn_rate_deg_s: -3.0, ..b.clone() },
        ] {
            assert!(!a.same_parameters(&far), "{far:?}");
        }
    }
}
