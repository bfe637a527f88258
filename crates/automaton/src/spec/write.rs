//! Writing an automaton as a `vfguide-automaton/1` spec ([`to_spec_toml`]),
//! the inverse of [`super::parse_spec`].

use std::fmt::Write as _;

use super::SPEC_FORMAT;
use crate::{Automaton, Maneuver, ManeuverModel, TrimId};

/// A TOML float literal that reads back as exactly `x` (shortest
/// round-trip representation; `nan` / `inf` for the non-finite values,
/// which a valid automaton never holds).
fn float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

fn string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// Write a spec that [`crate::parse_spec`] reads back as the same automaton.
///
/// Compact: a maneuver that the automaton's model reproduces exactly and that
/// is flagged [`Maneuver::derived`] goes into its start trim's `to` list
/// (`"all"` when it covers every other trim in trim order); every other
/// maneuver becomes a `[[maneuver]]` table.
///
/// Round trip: `parse_spec(&to_spec_toml(&a), _) == Ok(a)` whenever the
/// maneuvers of `a` are grouped by start trim in trim order, which holds for
/// every automaton made by [`crate::parse_spec`] or [`crate::apply_edits`]. For other
/// automata the result holds the same maneuvers, regrouped in that order.
pub fn to_spec_toml(a: &Automaton) -> String {
    let kin = a.kinematics();
    let model = a.maneuver_model().copied();
    let mut s = String::new();
    let _ = writeln!(s, "format = {}", string(SPEC_FORMAT));
    let _ = writeln!(s, "name = {}", string(a.name()));
    if !a.description().is_empty() {
        let _ = writeln!(s, "description = {}", string(a.description()));
    }
    let _ = writeln!(s, "kinematics = {}", string(kin.as_str()));
    match model {
        None => {}
        Some(ManeuverModel::Instantaneous) => {
            let _ = write!(s, "\n[maneuver_model]\nkind = \"instantaneous\"\n");
        }
        Some(ManeuverModel::ConstantAcceleration { accel_min, accel_max }) => {
            let _ = write!(
                s,
                "\n[maneuver_model]\nkind = \"constant-acceleration\"\naccel_min = {}\naccel_max = {}\n",
                float(accel_min),
                float(accel_max)
            );
        }
    }

    let mut explicit: Vec<&Maneuver> = Vec::new();
    for (i, t) in a.trims().iter().enumerate() {
        let _ = write!(s, "\n[[trim]]\nid = {}\n", t.id);
        if !t.name.is_empty() {
            let _ = writeln!(s, "name = {}", string(&t.name));
        }
        let _ = writeln!(s, "velocity = {}", float(t.velocity));
        if t.flight_path_deg != 0.0 {
            let _ = writeln!(s, "flight_path_deg = {}", float(t.flight_path_deg));
        }
        if t.turn_rate_deg_s != 0.0 {
            let _ = writeln!(s, "turn_rate_deg_s = {}", float(t.turn_rate_deg_s));
        }
        if t.coast_cost_rate != 1.0 {
            let _ = writeln!(s, "coast_cost_rate = {}", float(t.coast_cost_rate));
        }
        let group: Vec<&Maneuver> = a.maneuvers_from(i).iter().map(|&k| &a.maneuvers()[k]).collect();
        let reproducible = |m: &Maneuver| {
            m.derived
                && model
                    .and_then(|md| md.derive(kin, t, &a.trims()[a.trim_index(m.to).unwrap_or(i)]))
                    .is_some_and(|d| d == *m)
        };
        let lead = group.iter().take_while(|m| reproducible(m)).count();
        let targets: Vec<TrimId>;
        if !group.iter().any(|m| reproducible(m)) {
            // Nothing derivable: every maneuver explicit, order kept.
            targets = Vec::new();
            explicit.extend(group.iter().copied());
        } else if group[lead..].iter().all(|m| !reproducible(m)) {
            // Derived first, then explicit ones: the natural layout.
            targets = group[..lead].iter().map(|m| m.to).collect();
            explicit.extend(group[lead..].iter().copied());
        } else {
            // Interleaved: list every target so that the explicit tables
            // replace their placeholders in place.
            targets = group.iter().map(|m| m.to).collect();
            explicit.extend(group.iter().copied().filter(|m| !reproducible(m)));
        }
        if !targets.is_empty() {
            let all: Vec<TrimId> = a.trims().iter().map(|x| x.id).filter(|&id| id != t.id).collect();
            if targets == all {
                let _ = writeln!(s, "to = \"all\"");
            } else {
                let list: Vec<String> = targets.iter().map(|x| x.to_string()).collect();
                let _ = writeln!(s, "to = [{}]", list.join(", "));
            }
        }
    }
    for m in explicit {
        let _ = write!(
            s,
            "\n[[maneuver]]\nfrom = {}\nto = {}\nduration_s = {}\ncost = {}\ndisplacement = [{}]\n",
            m.from,
            m.to,
            float(m.duration_s),
            float(m.cost),
            m.displacement.iter().map(|&x| float(x)).collect::<Vec<_>>().join(", ")
        );
        if m.heading_change_deg != 0.0 {
            let _ = writeln!(s, "heading_change_deg = {}", float(m.heading_change_deg));
        }
    }
    s
}
