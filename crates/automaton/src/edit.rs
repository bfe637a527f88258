//! Reconfiguration edits (thesis 2.4.1: add or remove motion primitives, or
//! change the command limits), diffs between automata, and fingerprints.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::fmt;

use serde::{Deserialize, Serialize};

use crate::spec::id_list;
use crate::{Automaton, AutomatonError, Kinematics, Maneuver, ManeuverModel, Trim, TrimId};

/// One reconfiguration of an automaton, applied by [`apply_edits`].
///
/// Serialized externally tagged in kebab-case, e.g. JSON
/// `{"remove-trim": 3}` or `{"set-accel-limits": {"accel_min": -0.5, "accel_max": 1.0}}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Edit {
    /// Remove a trim and every maneuver into or out of it (a failure).
    RemoveTrim(TrimId),
    /// Remove one maneuver.
    RemoveManeuver {
        /// Start trim.
        from: TrimId,
        /// End trim.
        to: TrimId,
    },
    /// Add a trim, with maneuvers derived by the automaton's
    /// [`ManeuverModel`]: from the new trim to each trim of `to`, and from
    /// each trim of `from` to the new trim.
    AddTrim {
        /// The new trim; its id must be unused.
        trim: Trim,
        /// Trims the new trim gets maneuvers to.
        #[serde(default)]
        to: Vec<TrimId>,
        /// Trims that get maneuvers to the new trim.
        #[serde(default)]
        from: Vec<TrimId>,
    },
    /// Add an explicit maneuver; its start and end must exist and it must
    /// not exist yet (remove it first to replace it).
    AddManeuver(Maneuver),
    /// Change the acceleration limits of a constant-acceleration model and
    /// re-derive every maneuver flagged [`Maneuver::derived`] (thesis 3.2.5,
    /// Test 3: `zeta_a = -1/2`, `zeta_b = 1`). Explicit maneuvers are kept.
    SetAccelLimits {
        /// New deceleration limit, ft/s^2, < 0.
        accel_min: f64,
        /// New acceleration limit, ft/s^2, > 0.
        accel_max: f64,
    },
}

impl fmt::Display for Edit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Edit::RemoveTrim(t) => write!(f, "remove-trim {t}"),
            Edit::RemoveManeuver { from, to } => write!(f, "remove-maneuver {from} -> {to}"),
            Edit::AddTrim { trim, to, from } => write!(
                f,
                "add-trim {} (to {}; from {})",
                trim.describe(),
                id_list(to.iter().copied()),
                id_list(from.iter().copied())
            ),
            Edit::AddManeuver(m) => write!(f, "add-maneuver {} -> {}", m.from, m.to),
            Edit::SetAccelLimits { accel_min, accel_max } => {
                write!(f, "set-accel-limits accel_min = {accel_min}, accel_max = {accel_max}")
            }
        }
    }
}

/// Insert `m` after the last maneuver of its start trim (keeping maneuvers
/// grouped by start trim in trim order).
fn insert_grouped(mans: &mut Vec<Maneuver>, trims: &[Trim], m: Maneuver) {
    let pos_of = |id: TrimId| trims.iter().position(|t| t.id == id).unwrap_or(usize::MAX);
    let at = match mans.iter().rposition(|x| x.from == m.from) {
        Some(p) => p + 1,
        None => {
            let me = pos_of(m.from);
            mans.iter().position(|x| pos_of(x.from) > me).unwrap_or(mans.len())
        }
    };
    mans.insert(at, m);
}

/// Apply `edits` in order and validate the result. The name, description
/// and kinematics are kept. Maneuvers stay grouped by start trim in trim
/// order (new trims go last), so [`crate::to_spec_toml`] round-trips the
/// result exactly.
///
/// # Errors
/// [`AutomatonError`] naming the edit (`edit 2 (remove-trim 42)`) and what
/// would be valid, or the validation error of the result (for example
/// [`AutomatonError::Empty`] after removing every trim).
pub fn apply_edits(a: &Automaton, edits: &[Edit]) -> Result<Automaton, AutomatonError> {
    let mut d = Draft {
        kin: a.kinematics(),
        trims: a.trims().to_vec(),
        mans: a.maneuvers().to_vec(),
        model: a.maneuver_model().copied(),
    };
    for (n, e) in edits.iter().enumerate() {
        let item = format!("edit {} ({e})", n + 1);
        match e {
            Edit::RemoveTrim(id) => d.remove_trim(*id, &item)?,
            Edit::RemoveManeuver { from, to } => d.remove_maneuver(*from, *to, &item)?,
            Edit::AddTrim { trim, to, from } => d.add_trim(trim, to, from, &item)?,
            Edit::AddManeuver(m) => d.add_maneuver(m, &item)?,
            &Edit::SetAccelLimits { accel_min, accel_max } => d.set_accel_limits(accel_min, accel_max, &item)?,
        }
    }
    Ok(Automaton::new(a.name(), d.kin, d.model, d.trims, d.mans)?.with_description(a.description()))
}

/// An automaton being edited: its parts, checked as a whole by
/// [`Automaton::new`] once every edit is applied.
struct Draft {
    kin: Kinematics,
    trims: Vec<Trim>,
    mans: Vec<Maneuver>,
    model: Option<ManeuverModel>,
}

fn invalid(item: &str, what: String) -> AutomatonError {
    AutomatonError::Invalid { item: item.to_string(), what }
}

impl Draft {
    fn known(&self) -> String {
        id_list(self.trims.iter().map(|t| t.id))
    }

    /// `UnknownTrim` for maneuver `from -> to` unless both trims exist.
    fn check_trims(&self, from: TrimId, to: TrimId) -> Result<(), AutomatonError> {
        for id in [from, to] {
            if !self.trims.iter().any(|t| t.id == id) {
                return Err(AutomatonError::UnknownTrim { from, to, missing: id, known: self.known() });
            }
        }
        Ok(())
    }

    fn remove_trim(&mut self, id: TrimId, item: &str) -> Result<(), AutomatonError> {
        if !self.trims.iter().any(|t| t.id == id) {
            return Err(invalid(item, format!("there is no trim {id}; known trims: {}", self.known())));
        }
        self.trims.retain(|t| t.id != id);
        self.mans.retain(|m| m.from != id && m.to != id);
        Ok(())
    }

    fn remove_maneuver(&mut self, from: TrimId, to: TrimId, item: &str) -> Result<(), AutomatonError> {
        let before = self.mans.len();
        self.mans.retain(|m| !(m.from == from && m.to == to));
        if self.mans.len() == before {
            let have: Vec<String> = self.mans.iter().filter(|m| m.from == from).map(|m| m.to.to_string()).collect();
            return Err(invalid(
                item,
                format!(
                    "there is no maneuver {from} -> {to}; maneuvers from trim {from} go to: {}",
                    if have.is_empty() { "(none)".to_string() } else { have.join(", ") }
                ),
            ));
        }
        Ok(())
    }

    /// A new trim with maneuvers to `to` and from `from`, derived by the maneuver model.
    fn add_trim(&mut self, trim: &Trim, to: &[TrimId], from: &[TrimId], item: &str) -> Result<(), AutomatonError> {
        if self.trims.iter().any(|t| t.id == trim.id) {
            return Err(AutomatonError::DuplicateTrim(trim.id));
        }
        let Some(md) = self.model else {
            return Err(invalid(
                item,
                "the automaton has no maneuver model to derive the new trim's maneuvers; \
                 add the trim with empty `to`/`from` lists and add-maneuver edits"
                    .into(),
            ));
        };
        let kin = self.kin;
        let pairs = to.iter().map(|&t| (trim.id, t)).chain(from.iter().map(|&f| (f, trim.id)));
        let mut seen = HashSet::new();
        let mut new = Vec::new();
        self.trims.push(trim.clone());
        for (f, t) in pairs {
            self.check_trims(f, t)?;
            if f == t {
                return Err(invalid(item, "a trim cannot have a maneuver to itself".into()));
            }
            if !seen.insert((f, t)) {
                return Err(AutomatonError::DuplicateManeuver { from: f, to: t });
            }
            let tf = self.trims.iter().find(|x| x.id == f);
            let tt = self.trims.iter().find(|x| x.id == t);
            let m = tf.zip(tt).and_then(|(tf, tt)| md.derive(kin, tf, tt)).ok_or_else(|| {
                invalid(item, format!("the maneuver model cannot derive maneuver {f} -> {t} for kinematics \"{kin}\""))
            })?;
            new.push(m);
        }
        for m in new {
            insert_grouped(&mut self.mans, &self.trims, m);
        }
        Ok(())
    }

    fn add_maneuver(&mut self, m: &Maneuver, item: &str) -> Result<(), AutomatonError> {
        self.check_trims(m.from, m.to)?;
        if self.mans.iter().any(|x| x.from == m.from && x.to == m.to) {
            return Err(invalid(
                item,
                format!("maneuver {} -> {} exists already; remove it first to replace it", m.from, m.to),
            ));
        }
        insert_grouped(&mut self.mans, &self.trims, m.clone());
        Ok(())
    }

    /// New limits of the constant-acceleration model; the derived maneuvers are derived again.
    fn set_accel_limits(&mut self, accel_min: f64, accel_max: f64, item: &str) -> Result<(), AutomatonError> {
        for (field, v, ok, valid) in [
            ("accel_min", accel_min, accel_min < 0.0, "a finite deceleration < 0 ft/s^2"),
            ("accel_max", accel_max, accel_max > 0.0, "a finite acceleration > 0 ft/s^2"),
        ] {
            if !(ok && v.is_finite()) {
                return Err(AutomatonError::BadValue {
                    item: item.to_string(),
                    field: field.into(),
                    value: v,
                    valid: valid.into(),
                });
            }
        }
        let kin = self.kin;
        if kin != Kinematics::Line {
            return Err(invalid(
                item,
                format!("acceleration limits need kinematics \"line\"; this automaton is \"{kin}\""),
            ));
        }
        if let Some(ManeuverModel::Instantaneous) = self.model {
            return Err(invalid(
                item,
                "the maneuver model is \"instantaneous\"; acceleration limits apply to \"constant-acceleration\""
                    .into(),
            ));
        }
        let md = ManeuverModel::ConstantAcceleration { accel_min, accel_max };
        self.model = Some(md);
        let by_id: HashMap<TrimId, &Trim> = self.trims.iter().map(|t| (t.id, t)).collect();
        for m in self.mans.iter_mut().filter(|m| m.derived) {
            if let Some(d) = by_id.get(&m.from).zip(by_id.get(&m.to)).and_then(|(f, t)| md.derive(kin, f, t)) {
                *m = d;
            }
        }
        Ok(())
    }
}

/// A trim present in both automata with different fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrimChange {
    /// The trim in the first automaton.
    pub before: Trim,
    /// The trim in the second automaton.
    pub after: Trim,
}

/// A maneuver present in both automata with different fields.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManeuverChange {
    /// The maneuver in the first automaton.
    pub before: Maneuver,
    /// The maneuver in the second automaton.
    pub after: Maneuver,
}

/// What changed from one automaton to another, from [`diff`]. Trims are
/// matched by id, maneuvers by `(from, to)`; lists are in the order of the
/// automaton they come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AutomatonDiff {
    /// Trims of the first automaton missing from the second.
    pub removed_trims: Vec<Trim>,
    /// Trims of the second automaton missing from the first.
    pub added_trims: Vec<Trim>,
    /// Trims in both with different fields (the name included).
    pub changed_trims: Vec<TrimChange>,
    /// Maneuvers of the first automaton missing from the second.
    pub removed_maneuvers: Vec<Maneuver>,
    /// Maneuvers of the second automaton missing from the first.
    pub added_maneuvers: Vec<Maneuver>,
    /// Maneuvers in both with different fields (the `derived` flag included).
    pub changed_maneuvers: Vec<ManeuverChange>,
    /// Kinematics before and after, when they differ.
    pub kinematics: Option<(Kinematics, Kinematics)>,
    /// Maneuver model before and after, when it differs.
    pub maneuver_model: Option<(Option<ManeuverModel>, Option<ManeuverModel>)>,
}

impl AutomatonDiff {
    /// No trim, maneuver, kinematics or model differs (names and
    /// descriptions are not compared).
    pub fn is_empty(&self) -> bool {
        self.removed_trims.is_empty()
            && self.added_trims.is_empty()
            && self.changed_trims.is_empty()
            && self.removed_maneuvers.is_empty()
            && self.added_maneuvers.is_empty()
            && self.changed_maneuvers.is_empty()
            && self.kinematics.is_none()
            && self.maneuver_model.is_none()
    }
}

/// Compare two automata: what `b` removes, adds and changes relative to `a`.
pub fn diff(a: &Automaton, b: &Automaton) -> AutomatonDiff {
    let trims_b: HashMap<TrimId, &Trim> = b.trims().iter().map(|t| (t.id, t)).collect();
    let ids_a: HashSet<TrimId> = a.trims().iter().map(|t| t.id).collect();
    let mut d = AutomatonDiff {
        removed_trims: Vec::new(),
        added_trims: b.trims().iter().filter(|t| !ids_a.contains(&t.id)).cloned().collect(),
        changed_trims: Vec::new(),
        removed_maneuvers: Vec::new(),
        added_maneuvers: Vec::new(),
        changed_maneuvers: Vec::new(),
        kinematics: (a.kinematics() != b.kinematics()).then_some((a.kinematics(), b.kinematics())),
        maneuver_model: (a.maneuver_model() != b.maneuver_model())
            .then(|| (a.maneuver_model().copied(), b.maneuver_model().copied())),
    };
    for t in a.trims() {
        match trims_b.get(&t.id) {
            None => d.removed_trims.push(t.clone()),
            Some(&u) if u != t => d.changed_trims.push(TrimChange { before: t.clone(), after: u.clone() }),
            Some(_) => {}
        }
    }
    let mans_b: HashMap<(TrimId, TrimId), &Maneuver> = b.maneuvers().iter().map(|m| ((m.from, m.to), m)).collect();
    let pairs_a: HashSet<(TrimId, TrimId)> = a.maneuvers().iter().map(|m| (m.from, m.to)).collect();
    for m in a.maneuvers() {
        match mans_b.get(&(m.from, m.to)) {
            None => d.removed_maneuvers.push(m.clone()),
            Some(&n) if n != m => d.changed_maneuvers.push(ManeuverChange { before: m.clone(), after: n.clone() }),
            Some(_) => {}
        }
    }
    d.added_maneuvers = b.maneuvers().iter().filter(|m| !pairs_a.contains(&(m.from, m.to))).cloned().collect();
    d
}

fn pair_list(ms: &[&Maneuver]) -> String {
    let v: Vec<String> = ms.iter().map(|m| format!("{}->{}", m.from, m.to)).collect();
    v.join(", ")
}

fn model_str(m: &Option<ManeuverModel>) -> String {
    match m {
        None => "none".into(),
        Some(ManeuverModel::Instantaneous) => "instantaneous".into(),
        Some(ManeuverModel::ConstantAcceleration { accel_min, accel_max }) => {
            format!("constant-acceleration (accel_min {accel_min}, accel_max {accel_max} ft/s^2)")
        }
    }
}

/// A number for people: at most 6 decimals, trailing zeros dropped
/// (`1.6416000000000004` -> `1.6416`).
fn num(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

fn nums(v: &[f64]) -> String {
    format!("[{}]", v.iter().map(|&x| num(x)).collect::<Vec<_>>().join(", "))
}

fn maneuver_changes(a: &Maneuver, b: &Maneuver) -> String {
    let mut parts = Vec::new();
    if a.duration_s != b.duration_s {
        parts.push(format!("duration {} s -> {} s", num(a.duration_s), num(b.duration_s)));
    }
    if a.cost != b.cost {
        parts.push(format!("cost {} -> {}", num(a.cost), num(b.cost)));
    }
    if a.displacement != b.displacement {
        parts.push(format!("displacement {} ft -> {} ft", nums(&a.displacement), nums(&b.displacement)));
    }
    if a.heading_change_deg != b.heading_change_deg {
        parts.push(format!("heading change {} deg -> {} deg", num(a.heading_change_deg), num(b.heading_change_deg)));
    }
    if a.derived != b.derived {
        parts.push(if b.derived { "now derived" } else { "now explicit" }.to_string());
    }
    parts.join(", ")
}

impl fmt::Display for AutomatonDiff {
    /// A report for people: one line per changed item, maneuvers that go
    /// with a removed or added trim summarised per trim.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_empty() {
            return writeln!(f, "no differences");
        }
        writeln!(
            f,
            "trims: {} removed, {} added, {} changed; maneuvers: {} removed, {} added, {} changed",
            self.removed_trims.len(),
            self.added_trims.len(),
            self.changed_trims.len(),
            self.removed_maneuvers.len(),
            self.added_maneuvers.len(),
            self.changed_maneuvers.len()
        )?;
        if let Some((a, b)) = self.kinematics {
            writeln!(f, "~ kinematics: {a} -> {b}")?;
        }
        if let Some((a, b)) = &self.maneuver_model {
            writeln!(f, "~ maneuver model: {} -> {}", model_str(a), model_str(b))?;
        }
        let gone: BTreeSet<TrimId> = self.removed_trims.iter().map(|t| t.id).collect();
        let new: BTreeSet<TrimId> = self.added_trims.iter().map(|t| t.id).collect();
        for t in &self.removed_trims {
            let n = self.removed_maneuvers.iter().filter(|m| m.from == t.id || m.to == t.id).count();
            writeln!(f, "- {} with its {n} maneuver(s)", t.describe())?;
        }
        for t in &self.added_trims {
            let n = self.added_maneuvers.iter().filter(|m| m.from == t.id || m.to == t.id).count();
            writeln!(f, "+ {} with {n} maneuver(s)", t.describe())?;
        }
        for c in &self.changed_trims {
            writeln!(f, "~ {} -> {}", c.before.describe(), c.after.describe())?;
        }
        let lone_removed: Vec<&Maneuver> =
            self.removed_maneuvers.iter().filter(|m| !gone.contains(&m.from) && !gone.contains(&m.to)).collect();
        if !lone_removed.is_empty() {
            writeln!(f, "- maneuvers: {}", pair_list(&lone_removed))?;
        }
        let lone_added: Vec<&Maneuver> =
            self.added_maneuvers.iter().filter(|m| !new.contains(&m.from) && !new.contains(&m.to)).collect();
        if !lone_added.is_empty() {
            writeln!(f, "+ maneuvers: {}", pair_list(&lone_added))?;
        }
        for c in &self.changed_maneuvers {
            writeln!(f, "~ maneuver {} -> {}: {}", c.before.from, c.before.to, maneuver_changes(&c.before, &c.after))?;
        }
        Ok(())
    }
}

/// FNV-1a, 64 bit.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn u64(&mut self, x: u64) {
        self.bytes(&x.to_le_bytes());
    }
    fn f64(&mut self, x: f64) {
        // -0.0 and 0.0 compare equal, so they hash equal.
        self.u64(if x == 0.0 { 0 } else { x.to_bits() });
    }
}

impl Automaton {
    /// A stable 16-hex-digit fingerprint: FNV-1a 64 over a canonical
    /// little-endian serialization of the kinematics, the maneuver model,
    /// every trim (id, velocity, flight-path angle, turn rate, coasting cost;
    /// in trim order) and every maneuver (from, to, duration, cost,
    /// displacement, heading change; in maneuver order).
    ///
    /// It changes whenever anything a value function depends on changes,
    /// including the order of trims and maneuvers (value tables and
    /// partition functions index them by position). It ignores the names,
    /// the description and the [`Maneuver::derived`] flags.
    pub fn fingerprint(&self) -> String {
        let mut h = Fnv::new();
        h.bytes(b"vfguide-automaton-fingerprint/1\0");
        h.bytes(self.kinematics().as_str().as_bytes());
        h.bytes(b"\0");
        match self.maneuver_model() {
            None => h.u64(0),
            Some(ManeuverModel::Instantaneous) => h.u64(1),
            Some(&ManeuverModel::ConstantAcceleration { accel_min, accel_max }) => {
                h.u64(2);
                h.f64(accel_min);
                h.f64(accel_max);
            }
        }
        h.u64(self.trims().len() as u64);
        for t in self.trims() {
            h.u64(u64::from(t.id));
            for x in [t.velocity, t.flight_path_deg, t.turn_rate_deg_s, t.coast_cost_rate] {
                h.f64(x);
            }
        }
        h.u64(self.maneuvers().len() as u64);
        for m in self.maneuvers() {
            h.u64(u64::from(m.from));
            h.u64(u64::from(m.to));
            h.f64(m.duration_s);
            h.f64(m.cost);
            h.u64(m.displacement.len() as u64);
            for &x in &m.displacement {
                h.f64(x);
            }
            h.f64(m.heading_change_deg);
        }
        format!("{:016x}", h.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(vs: &[f64]) -> Automaton {
        let trims: Vec<Trim> = vs.iter().enumerate().map(|(i, &v)| Trim::new(i as TrimId + 1, v)).collect();
        let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
        let mut mans = Vec::new();
        for f in &trims {
            for t in trims.iter().filter(|t| t.id != f.id) {
                mans.extend(model.derive(Kinematics::Line, f, t));
            }
        }
        Automaton::new("line", Kinematics::Line, Some(model), trims, mans).unwrap().with_description("d")
    }

    #[test]
    fn remove_trim_removes_its_maneuvers() {
        let a = line(&[-1.0, 0.0, 1.0, 2.0]);
        let b = apply_edits(&a, &[Edit::RemoveTrim(1)]).unwrap();
        assert_eq!(b.n_trims(), 3);
        assert_eq!(b.maneuvers().len(), 6);
        assert_eq!(b.description(), "d");
        let d = diff(&a, &b);
        assert_eq!(d.removed_trims.len(), 1);
        assert_eq!(d.removed_maneuvers.len(), 6);
        assert!(d.added_maneuvers.is_empty() && d.changed_maneuvers.is_empty());
        let text = d.to_string();
        assert!(text.contains("- trim 1 (-1 ft/s) with its 6 maneuver(s)"), "{text}");
    }

    #[test]
    fn remove_maneuver_and_errors() {
        let a = line(&[-1.0, 0.0, 1.0]);
        let b = apply_edits(&a, &[Edit::RemoveManeuver { from: 1, to: 3 }]).unwrap();
        assert_eq!(b.maneuver_between(1, 3), None);
        assert!(diff(&a, &b).to_string().contains("- maneuvers: 1->3"));
        let e = apply_edits(&b, &[Edit::RemoveManeuver { from: 1, to: 3 }]).unwrap_err();
        assert!(e.to_string().contains("edit 1 (remove-maneuver 1 -> 3)"), "{e}");
        assert!(e.to_string().contains("go to: 2"), "{e}");
        let e = apply_edits(&a, &[Edit::RemoveTrim(1), Edit::RemoveTrim(9)]).unwrap_err();
        assert!(e.to_string().contains("edit 2 (remove-trim 9)") && e.to_string().contains("2, 3"), "{e}");
        let all: Vec<Edit> = (1..=3).map(Edit::RemoveTrim).collect();
        assert_eq!(apply_edits(&a, &all).unwrap_err(), AutomatonError::Empty);
    }

    #[test]
    fn add_trim_derives_maneuvers_and_keeps_grouping() {
        let a = line(&[-1.0, 0.0, 1.0]);
        let e = Edit::AddTrim { trim: Trim::new(7, 3.0), to: vec![1, 2], from: vec![3, 1] };
        let b = apply_edits(&a, &[e]).unwrap();
        assert_eq!(b.maneuvers().len(), 6 + 4);
        let m = &b.maneuvers()[b.maneuver_between(3, 7).unwrap()];
        assert_eq!((m.duration_s, m.displacement[0]), (2.0, 4.0));
        let from: Vec<TrimId> = b.maneuvers().iter().map(|m| m.from).collect();
        assert_eq!(from, vec![1, 1, 1, 2, 2, 3, 3, 3, 7, 7]);
        let again = crate::parse_spec(&crate::to_spec_toml(&b), "b.toml").unwrap();
        assert_eq!(again, b);
        let d = diff(&a, &b);
        assert_eq!(d.added_trims.len(), 1);
        assert!(d.to_string().contains("+ trim 7 (3 ft/s) with 4 maneuver(s)"), "{d}");

        let dup = Edit::AddTrim { trim: Trim::new(1, 3.0), to: vec![], from: vec![] };
        assert_eq!(apply_edits(&a, &[dup]).unwrap_err(), AutomatonError::DuplicateTrim(1));
        let unknown = Edit::AddTrim { trim: Trim::new(8, 3.0), to: vec![5], from: vec![] };
        assert!(matches!(apply_edits(&a, &[unknown]).unwrap_err(), AutomatonError::UnknownTrim { missing: 5, .. }));
    }

    #[test]
    fn add_maneuver() {
        let a = apply_edits(&line(&[-1.0, 0.0, 1.0]), &[Edit::RemoveManeuver { from: 2, to: 1 }]).unwrap();
        let m = Maneuver {
            from: 2,
            to: 1,
            duration_s: 3.0,
            cost: 3.0,
            displacement: vec![-1.0],
            heading_change_deg: 0.0,
            derived: false,
        };
        let b = apply_edits(&a, &[Edit::AddManeuver(m.clone())]).unwrap();
        assert_eq!(b.maneuvers()[b.maneuver_between(2, 1).unwrap()], m);
        assert!(apply_edits(&b, &[Edit::AddManeuver(m)]).unwrap_err().to_string().contains("exists already"));
    }

    #[test]
    fn set_accel_limits_rederives() {
        let a = line(&[-1.0, 0.0, 1.0]);
        let b = apply_edits(&a, &[Edit::SetAccelLimits { accel_min: -0.5, accel_max: 1.0 }]).unwrap();
        let m = &b.maneuvers()[b.maneuver_between(3, 1).unwrap()];
        assert_eq!(m.duration_s, 4.0);
        let d = diff(&a, &b);
        assert!(d.maneuver_model.is_some());
        assert_eq!(d.changed_maneuvers.len(), 3, "only decelerations change");
        let text = d.to_string();
        assert!(text.contains("~ maneuver 3 -> 1: duration 2 s -> 4 s"), "{text}");
        let e = apply_edits(&a, &[Edit::SetAccelLimits { accel_min: 0.5, accel_max: 1.0 }]).unwrap_err();
        assert!(matches!(e, AutomatonError::BadValue { ref field, .. } if field == "accel_min"), "{e}");
    }

    #[test]
    fn fingerprint_is_stable_and_sensitive() {
        let a = line(&[-1.0, 0.0, 1.0]);
        let fp = a.fingerprint();
        assert_eq!(fp.len(), 16);
        assert!(fp.chars().all(|c| c.is_ascii_hexdigit()));
        assert_eq!(fp, line(&[-1.0, 0.0, 1.0]).fingerprint());
        assert_eq!(fp, a.clone().with_name("other").with_description("x").fingerprint());
        assert_ne!(fp, line(&[-1.0, 0.0, 1.5]).fingerprint());
        let b = apply_edits(&a, &[Edit::SetAccelLimits { accel_min: -0.5, accel_max: 1.0 }]).unwrap();
        assert_ne!(fp, b.fingerprint());
        let c = apply_edits(&a, &[Edit::RemoveManeuver { from: 1, to: 2 }]).unwrap();
        assert_ne!(fp, c.fingerprint());
        // Pinned value: changing the serialization must be deliberate.
        assert_eq!(
            Automaton::new("x", Kinematics::Line, None, vec![Trim::new(1, 1.0)], vec![]).unwrap().fingerprint(),
            FINGERPRINT_ONE_TRIM
        );
    }

    const FINGERPRINT_ONE_TRIM: &str = "7ab0d4130b65a753";

    #[test]
    fn numbers_for_people() {
        assert_eq!(num(1.6416000000000004), "1.6416");
        assert_eq!(num(-6.2722252800000025), "-6.272225");
        assert_eq!(num(20.0), "20");
        assert_eq!(num(-0.0000001), "0");
    }

    #[test]
    fn edits_serialize() {
        let edits = vec![Edit::RemoveTrim(3), Edit::SetAccelLimits { accel_min: -0.5, accel_max: 1.0 }];
        let json = serde_json::to_string(&edits).unwrap();
        assert_eq!(json, r#"[{"remove-trim":3},{"set-accel-limits":{"accel_min":-0.5,"accel_max":1.0}}]"#);
        let back: Vec<Edit> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, edits);
    }
}
