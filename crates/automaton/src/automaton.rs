//! The validated automaton and its adjacency.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use crate::{AutomatonError, Kinematics, Maneuver, ManeuverModel, Trim, TrimId};

/// A validated maneuver automaton `(Q_T, Q_M)` (thesis 2.1).
///
/// Trims are addressed by position (`usize` index, in the order given) inside
/// the code and by [`TrimId`] towards the user. Maneuvers are indexed by their
/// position in [`Automaton::maneuvers`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AutomatonRepr", into = "AutomatonRepr")]
pub struct Automaton {
    name: String,
    description: String,
    kinematics: Kinematics,
    maneuver_model: Option<ManeuverModel>,
    trims: Vec<Trim>,
    maneuvers: Vec<Maneuver>,
    index: HashMap<TrimId, usize>,
    out: Vec<Vec<usize>>,
    target: Vec<usize>,
}

/// Serialized form of an [`Automaton`] (no derived indices).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AutomatonRepr {
    /// Name.
    pub name: String,
    /// Free-text description (for example the thesis table it reproduces).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Kinematics.
    pub kinematics: Kinematics,
    /// Maneuver model used for derived maneuvers.
    pub maneuver_model: Option<ManeuverModel>,
    /// Trims.
    pub trims: Vec<Trim>,
    /// Maneuvers.
    pub maneuvers: Vec<Maneuver>,
}

impl TryFrom<AutomatonRepr> for Automaton {
    type Error = AutomatonError;
    fn try_from(r: AutomatonRepr) -> Result<Self, AutomatonError> {
        Ok(Automaton::new(r.name, r.kinematics, r.maneuver_model, r.trims, r.maneuvers)?
            .with_description(r.description))
    }
}

impl From<Automaton> for AutomatonRepr {
    fn from(a: Automaton) -> Self {
        AutomatonRepr {
            name: a.name,
            description: a.description,
            kinematics: a.kinematics,
            maneuver_model: a.maneuver_model,
            trims: a.trims,
            maneuvers: a.maneuvers,
        }
    }
}

impl Automaton {
    /// Validate and index an automaton.
    ///
    /// # Errors
    /// [`AutomatonError`] naming the offending trim or maneuver.
    pub fn new(
        name: impl Into<String>,
        kinematics: Kinematics,
        maneuver_model: Option<ManeuverModel>,
        trims: Vec<Trim>,
        maneuvers: Vec<Maneuver>,
    ) -> Result<Self, AutomatonError> {
        crate::validate::validate(kinematics, maneuver_model.as_ref(), &trims, &maneuvers)?;
        let index: HashMap<TrimId, usize> = trims.iter().enumerate().map(|(i, t)| (t.id, i)).collect();
        let mut out = vec![Vec::new(); trims.len()];
        let mut target = Vec::with_capacity(maneuvers.len());
        for (k, m) in maneuvers.iter().enumerate() {
            out[index[&m.from]].push(k);
            target.push(index[&m.to]);
        }
        Ok(Self {
            name: name.into(),
            description: String::new(),
            kinematics,
            maneuver_model,
            trims,
            maneuvers,
            index,
            out,
            target,
        })
    }

    /// An automaton whose maneuvers connect every ordered pair of distinct
    /// trims, all derived by `model` (the `to = "all"` of a spec file, e.g.
    /// thesis Table A.1). Pairs the model cannot connect are left out.
    ///
    /// # Errors
    /// [`AutomatonError`] as for [`Automaton::new`].
    pub fn fully_connected(
        name: impl Into<String>,
        kinematics: Kinematics,
        model: ManeuverModel,
        trims: Vec<Trim>,
    ) -> Result<Self, AutomatonError> {
        let mut maneuvers = Vec::new();
        for a in &trims {
            for b in &trims {
                if a.id != b.id {
                    maneuvers.extend(model.derive(kinematics, a, b));
                }
            }
        }
        Self::new(name, kinematics, Some(model), trims, maneuvers)
    }

    /// Name of the automaton.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Free-text description (empty unless set with
    /// [`Automaton::with_description`] or by the spec file).
    pub fn description(&self) -> &str {
        &self.description
    }

    /// The same automaton with this description.
    pub fn with_description(mut self, description: impl Into<String>) -> Self {
        self.description = description.into();
        self
    }

    /// The same automaton under another name.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// Kinematics of the continuous state.
    pub fn kinematics(&self) -> Kinematics {
        self.kinematics
    }

    /// The maneuver model, if maneuvers are derived from one.
    pub fn maneuver_model(&self) -> Option<&ManeuverModel> {
        self.maneuver_model.as_ref()
    }

    /// Trims, in index order.
    pub fn trims(&self) -> &[Trim] {
        &self.trims
    }

    /// Maneuvers, in index order.
    pub fn maneuvers(&self) -> &[Maneuver] {
        &self.maneuvers
    }

    /// Number of trims.
    pub fn n_trims(&self) -> usize {
        self.trims.len()
    }

    /// Index of the trim with this id.
    pub fn trim_index(&self, id: TrimId) -> Option<usize> {
        self.index.get(&id).copied()
    }

    /// The trim with this id.
    pub fn trim(&self, id: TrimId) -> Option<&Trim> {
        self.trim_index(id).map(|i| &self.trims[i])
    }

    /// Index of the first trim with the same parameters as `trim`
    /// ([`Trim::same_parameters`]: speed, flight-path angle, turn rate), the
    /// counterpart of a trim of another automaton.
    pub fn matching_trim(&self, trim: &Trim) -> Option<usize> {
        self.trims.iter().position(|t| t.same_parameters(trim))
    }

    /// Indices (into [`Automaton::maneuvers`]) of the maneuvers leaving trim index `trim`.
    pub fn maneuvers_from(&self, trim: usize) -> &[usize] {
        &self.out[trim]
    }

    /// Trim index a maneuver ends in.
    pub fn target_index(&self, maneuver: usize) -> usize {
        self.target[maneuver]
    }

    /// Trim index a maneuver starts in.
    pub fn source_index(&self, maneuver: usize) -> usize {
        self.index[&self.maneuvers[maneuver].from]
    }

    /// Index of the maneuver `from -> to` (trim ids), if present.
    pub fn maneuver_between(&self, from: TrimId, to: TrimId) -> Option<usize> {
        let i = self.trim_index(from)?;
        self.out[i].iter().copied().find(|&k| self.maneuvers[k].to == to)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matching_trim_finds_the_counterpart_by_parameters() {
        let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
        let a = Automaton::fully_connected("a", Kinematics::Line, model, vec![Trim::new(1, -10.0), Trim::new(2, 10.0)])
            .unwrap();
        // renumbered trims are found by velocity, not id
        assert_eq!(a.matching_trim(&Trim::new(7, 10.0)), Some(1));
        assert_eq!(a.matching_trim(&Trim::new(1, 0.0)), None);
    }
}
