//! Validation of trims and maneuvers.

use std::collections::HashSet;

use crate::{AutomatonError, Kinematics, Maneuver, ManeuverModel, Trim};

pub(crate) fn validate(
    kinematics: Kinematics,
    _model: Option<&ManeuverModel>,
    trims: &[Trim],
    maneuvers: &[Maneuver],
) -> Result<(), AutomatonError> {
    if trims.is_empty() {
        return Err(AutomatonError::Empty);
    }
    let mut ids = HashSet::new();
    for t in trims {
        if !ids.insert(t.id) {
            return Err(AutomatonError::DuplicateTrim(t.id));
        }
        let item = format!("trim {}", t.id);
        finite(&item, "velocity", t.velocity)?;
        finite(&item, "flight_path_deg", t.flight_path_deg)?;
        finite(&item, "turn_rate_deg_s", t.turn_rate_deg_s)?;
        if kinematics != Kinematics::Line && (t.velocity.is_nan() || t.velocity <= 0.0) {
            return Err(bad(
                &item,
                "velocity",
                t.velocity,
                &format!("a speed > 0 ft/s: {kinematics} kinematics flies forward along its heading, a trim at rest cannot climb or turn"),
            ));
        }
        if !(t.coast_cost_rate >= 0.0 && t.coast_cost_rate.is_finite()) {
            return Err(bad(&item, "coast_cost_rate", t.coast_cost_rate, "a finite number >= 0"));
        }
    }
    let mut known: Vec<_> = ids.iter().copied().collect();
    known.sort_unstable();
    let known_s = known.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ");
    let mut seen = HashSet::new();
    for m in maneuvers {
        for id in [m.from, m.to] {
            if !ids.contains(&id) {
                return Err(AutomatonError::UnknownTrim {
                    from: m.from,
                    to: m.to,
                    missing: id,
                    known: known_s.clone(),
                });
            }
        }
        if !seen.insert((m.from, m.to)) {
            return Err(AutomatonError::DuplicateManeuver { from: m.from, to: m.to });
        }
        let item = format!("maneuver {} -> {}", m.from, m.to);
        if m.from == m.to {
            return Err(AutomatonError::Invalid { item, what: "a maneuver must connect two different trims".into() });
        }
        if !(m.duration_s >= 0.0 && m.duration_s.is_finite()) {
            return Err(bad(&item, "duration_s", m.duration_s, "a finite number of seconds >= 0"));
        }
        if !(m.cost >= 0.0 && m.cost.is_finite()) {
            return Err(bad(&item, "cost", m.cost, "a finite number >= 0"));
        }
        if m.displacement.len() != kinematics.displacement_dim() {
            return Err(AutomatonError::Invalid {
                item,
                what: format!(
                    "displacement has {} components, {:?} kinematics needs {}",
                    m.displacement.len(),
                    kinematics,
                    kinematics.displacement_dim()
                ),
            });
        }
        for &d in &m.displacement {
            finite(&item, "displacement", d)?;
        }
        finite(&item, "heading_change_deg", m.heading_change_deg)?;
        if m.duration_s == 0.0 {
            let moves = m.displacement.iter().find(|d| **d != 0.0).map(|d| format!("a displacement of {d} ft"));
            let turns =
                (m.heading_change_deg != 0.0).then(|| format!("a heading change of {} deg", m.heading_change_deg));
            if let Some(what) = moves.or(turns) {
                return Err(AutomatonError::Invalid {
                    item,
                    what: format!(
                        "a maneuver of 0 s has {what}; give duration_s > 0, or no displacement and no heading \
                         change (an instantaneous trim switch)"
                    ),
                });
            }
        }
    }
    Ok(())
}

fn finite(item: &str, field: &str, v: f64) -> Result<(), AutomatonError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(bad(item, field, v, "a finite number"))
    }
}

fn bad(item: &str, field: &str, value: f64, valid: &str) -> AutomatonError {
    AutomatonError::BadValue { item: item.into(), field: field.into(), value, valid: valid.into() }
}
