//! The TOML spec file format `vfguide-automaton/1`: [`parse_spec`] and
//! [`to_spec_toml`].
//!
//! The format is documented on [`parse_spec`] and, in full with an example,
//! in `docs/FORMATS-automaton.md`.

use std::collections::{HashMap, HashSet};

use serde::Deserialize;
use toml::Spanned;

use crate::{Automaton, AutomatonError, Kinematics, Maneuver, ManeuverModel, Trim, TrimId};

/// The value of the `format` key this version reads and writes.
pub const SPEC_FORMAT: &str = "vfguide-automaton/1";

/// An error in a spec file. Every variant names the file (`origin`), the
/// 1-based line, the item concerned, and what would be valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// The text is not valid TOML, or a value has the wrong type, or a
    /// required field is missing.
    #[error("{origin}:{line}:{column}: {table}: {message}")]
    Toml {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Column, 1-based (in characters).
        column: usize,
        /// Enclosing table, e.g. `[[trim]] #3 (line 20)` or `top level`.
        table: String,
        /// The TOML reader's message.
        message: String,
    },
    /// A key that the format does not know (often a typo).
    #[error("{origin}:{line}: {table}: unknown field `{field}`; {expected}")]
    UnknownField {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Enclosing table, e.g. `[[trim]] #3 (line 20)` or `top level`.
        table: String,
        /// The unknown key.
        field: String,
        /// The keys that are valid there.
        expected: String,
    },
    /// The `format` key is missing or names another version.
    #[error("{origin}:{line}: top level: `format` is {found}; this reader understands format = \"{expected}\"")]
    Format {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// What was found (`missing` or the quoted value).
        found: String,
        /// The supported value, [`SPEC_FORMAT`].
        expected: String,
    },
    /// No `[[trim]]` table.
    #[error("{origin}:{line}: top level: the automaton has no trims; give at least one [[trim]] table with an `id` and a `velocity`")]
    Empty {
        /// File name.
        origin: String,
        /// Line, 1-based (the `kinematics` key).
        line: usize,
    },
    /// Two trims share an id.
    #[error("{origin}:{line}: trim {id}: id {id} is already used by the [[trim]] at line {first_line}; trim ids must be unique")]
    DuplicateTrim {
        /// File name.
        origin: String,
        /// Line of the second use, 1-based.
        line: usize,
        /// The id.
        id: TrimId,
        /// Line of the first use.
        first_line: usize,
    },
    /// A `to` list or a `[[maneuver]]` names a trim that does not exist.
    #[error("{origin}:{line}: {item}: unknown trim {missing}; known trims: {known}")]
    UnknownTrim {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Item, e.g. `trim 3, to` or `maneuver 1 -> 42`.
        item: String,
        /// The id that does not exist.
        missing: TrimId,
        /// The valid ids, e.g. `1-4, 6`.
        known: String,
    },
    /// The same start/end pair is given twice.
    #[error("{origin}:{line}: {item}: listed twice (first at line {first_line}); give each from/to pair once")]
    DuplicateManeuver {
        /// File name.
        origin: String,
        /// Line of the second listing, 1-based.
        line: usize,
        /// Item, e.g. `maneuver 1 -> 2`.
        item: String,
        /// Line of the first listing.
        first_line: usize,
    },
    /// A maneuver from a trim to itself.
    #[error("{origin}:{line}: {item}: a maneuver must connect two different trims (coasting in a trim needs no maneuver); remove it")]
    SelfLoop {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Item, e.g. `maneuver 2 -> 2` or `trim 2, to`.
        item: String,
    },
    /// A number out of range: NaN, infinite, negative duration, ...
    #[error("{origin}:{line}: {item}: `{field}` = {value} is invalid; expected {valid}")]
    BadValue {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Item, e.g. `trim 3` or `maneuver 1 -> 2`.
        item: String,
        /// Field name.
        field: String,
        /// The value given.
        value: f64,
        /// What would be valid.
        valid: String,
    },
    /// A displacement with the wrong number of components.
    #[error("{origin}:{line}: {item}: `displacement` has {found} components; kinematics \"{kinematics}\" needs {expected} ({labels})")]
    DisplacementLength {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Item, e.g. `maneuver 1 -> 2`.
        item: String,
        /// Number of components given.
        found: usize,
        /// Number needed.
        expected: usize,
        /// The automaton's kinematics.
        kinematics: Kinematics,
        /// What the components are.
        labels: String,
    },
    /// A `to` list but no `[maneuver_model]` to derive the maneuvers with.
    #[error("{origin}:{line}: {item}: `to` asks for derived maneuvers but the spec has no [maneuver_model]; add one (kind = \"instantaneous\" or \"constant-acceleration\") or list the maneuvers as [[maneuver]] tables")]
    ToWithoutModel {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Item, e.g. `trim 3`.
        item: String,
    },
    /// Anything else that is inconsistent (bad `to` value, unknown model
    /// kind, model that cannot serve the kinematics, ...).
    #[error("{origin}:{line}: {item}: {what}")]
    Invalid {
        /// File name.
        origin: String,
        /// Line, 1-based.
        line: usize,
        /// Item concerned.
        item: String,
        /// What is wrong and what would be valid.
        what: String,
    },
    /// The assembled automaton failed validation (should not happen once
    /// the checks above pass; kept so that no error is lost).
    #[error("{origin}: {source}")]
    Automaton {
        /// File name.
        origin: String,
        /// The validation error.
        source: AutomatonError,
    },
}

impl SpecError {
    /// The file name the error refers to.
    pub fn origin(&self) -> &str {
        match self {
            SpecError::Toml { origin, .. }
            | SpecError::UnknownField { origin, .. }
            | SpecError::Format { origin, .. }
            | SpecError::Empty { origin, .. }
            | SpecError::DuplicateTrim { origin, .. }
            | SpecError::UnknownTrim { origin, .. }
            | SpecError::DuplicateManeuver { origin, .. }
            | SpecError::SelfLoop { origin, .. }
            | SpecError::BadValue { origin, .. }
            | SpecError::DisplacementLength { origin, .. }
            | SpecError::ToWithoutModel { origin, .. }
            | SpecError::Invalid { origin, .. }
            | SpecError::Automaton { origin, .. } => origin,
        }
    }

    /// The 1-based line the error refers to, when there is one.
    pub fn line(&self) -> Option<usize> {
        match self {
            SpecError::Toml { line, .. }
            | SpecError::UnknownField { line, .. }
            | SpecError::Format { line, .. }
            | SpecError::Empty { line, .. }
            | SpecError::DuplicateTrim { line, .. }
            | SpecError::UnknownTrim { line, .. }
            | SpecError::DuplicateManeuver { line, .. }
            | SpecError::SelfLoop { line, .. }
            | SpecError::BadValue { line, .. }
            | SpecError::DisplacementLength { line, .. }
            | SpecError::ToWithoutModel { line, .. }
            | SpecError::Invalid { line, .. } => Some(*line),
            SpecError::Automaton { .. } => None,
        }
    }
}

// ---------------------------------------------------------------------------
// Raw (span-carrying) form of the file.

#[derive(Deserialize)]
struct RawHead {
    format: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    #[allow(dead_code)] // checked by RawHead first
    format: toml::Value,
    name: String,
    #[serde(default)]
    description: String,
    kinematics: Spanned<Kinematics>,
    #[serde(default)]
    maneuver_model: Option<Spanned<RawModel>>,
    #[serde(default)]
    trim: Vec<RawTrim>,
    #[serde(default)]
    maneuver: Vec<RawManeuver>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    kind: Spanned<String>,
    #[serde(default)]
    accel_min: Option<Spanned<f64>>,
    #[serde(default)]
    accel_max: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrim {
    id: Spanned<TrimId>,
    #[serde(default)]
    name: String,
    velocity: Spanned<f64>,
    #[serde(default)]
    flight_path_deg: Option<Spanned<f64>>,
    #[serde(default)]
    turn_rate_deg_s: Option<Spanned<f64>>,
    #[serde(default)]
    coast_cost_rate: Option<Spanned<f64>>,
    #[serde(default)]
    to: Option<Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManeuver {
    from: Spanned<TrimId>,
    to: Spanned<TrimId>,
    duration_s: Spanned<f64>,
    #[serde(default)]
    cost: Option<Spanned<f64>>,
    #[serde(default)]
    displacement: Option<Spanned<Vec<f64>>>,
    #[serde(default)]
    heading_change_deg: Option<Spanned<f64>>,
}

/// Maps byte offsets of the text to lines and columns, and finds the table
/// an offset lies in.
struct Source<'a> {
    text: &'a str,
    origin: &'a str,
}

impl Source<'_> {
    fn line(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        self.text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
    }

    fn column(&self, offset: usize) -> usize {
        let end = offset.min(self.text.len());
        let start = self.text.as_bytes()[..end].iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
        self.text.get(start..end).map_or(1, |s| s.chars().count() + 1)
    }

    /// `[[trim]] #3 (line 20)`, `[maneuver_model] (line 5)` or `top level`.
    fn table_at(&self, offset: usize) -> String {
        let target = self.line(offset);
        let mut current = String::from("top level");
        let mut counts: HashMap<String, usize> = HashMap::new();
        for (i, raw) in self.text.lines().enumerate() {
            let lineno = i + 1;
            if lineno > target {
                break;
            }
            let l = raw.trim_start();
            if let Some(rest) = l.strip_prefix("[[") {
                if let Some(end) = rest.find("]]") {
                    let name = rest[..end].trim().to_string();
                    let n = counts.entry(name.clone()).or_insert(0);
                    *n += 1;
                    current = format!("[[{name}]] #{n} (line {lineno})");
                }
            } else if let Some(rest) = l.strip_prefix('[') {
                if let Some(end) = rest.find(']') {
                    current = format!("[{}] (line {lineno})", rest[..end].trim());
                }
            }
        }
        current
    }

    fn toml_error(&self, e: &toml::de::Error) -> SpecError {
        let offset = e.span().map_or(0, |s| s.start);
        let line = self.line(offset);
        let table = self.table_at(offset);
        let message = e.message().trim().lines().map(str::trim).collect::<Vec<_>>().join("; ");
        if let Some(rest) = message.strip_prefix("unknown field `") {
            if let Some(end) = rest.find('`') {
                let field = rest[..end].to_string();
                let expected = rest[end + 1..].trim_start_matches(',').trim().to_string();
                let expected = if expected.is_empty() { "no fields are valid here".to_string() } else { expected };
                return SpecError::UnknownField { origin: self.origin.into(), line, table, field, expected };
            }
        }
        SpecError::Toml { origin: self.origin.into(), line, column: self.column(offset), table, message }
    }
}

/// Compact list of ids: `1-4, 6, 9-12`.
pub(crate) fn id_list(ids: impl IntoIterator<Item = TrimId>) -> String {
    let mut v: Vec<TrimId> = ids.into_iter().collect();
    v.sort_unstable();
    v.dedup();
    let mut out = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        out.push(match j - i {
            0 => v[i].to_string(),
            1 => format!("{}, {}", v[i], v[j]),
            _ => format!("{}-{}", v[i], v[j]),
        });
        i = j + 1;
    }
    if out.is_empty() {
        "(none)".into()
    } else {
        out.join(", ")
    }
}

/// Parse and validate a spec file of format `vfguide-automaton/1`.
/// `origin` (usually the file name) is used in error messages only.
///
/// The full description, with an example, is in `docs/FORMATS-automaton.md`.
/// In short (every key shown; units ft, s, deg):
///
/// ```toml
/// format = "vfguide-automaton/1"       # required, exactly this
/// name = "double-integrator-nominal"   # required
/// description = "Thesis Table A.1"     # optional
/// kinematics = "line"                  # line | vertical-plane | horizontal-plane
///
/// [maneuver_model]                     # optional; needed by `to` lists
/// kind = "constant-acceleration"       # or "instantaneous"
/// accel_min = -1.0                     # ft/s^2, < 0 (constant-acceleration only)
/// accel_max = 1.0                      # ft/s^2, > 0 (constant-acceleration only)
///
/// [[trim]]
/// id = 1                               # unique, >= 0
/// name = "reverse fast"                # optional
/// velocity = -10.0                     # ft/s
/// flight_path_deg = 0.0                # optional, deg, positive up
/// turn_rate_deg_s = 0.0                # optional, deg/s, positive counter-clockwise
/// coast_cost_rate = 1.0                # optional, cost per second of coasting
/// to = "all"                           # optional: "all" | "none" | [2, 3]
///
/// [[maneuver]]                         # explicit maneuvers
/// from = 1
/// to = 2
/// duration_s = 5.3
/// cost = 5.3                           # optional, default duration_s
/// displacement = [12.0]                # optional, default zeros
/// heading_change_deg = 0.0             # optional
/// ```
///
/// Order of the maneuvers in the resulting [`Automaton`]: grouped by start
/// trim, in trim order; inside a group first the trims of the `to` list in
/// list order (an explicit `[[maneuver]]` with the same start and end takes
/// the place of the derived one), then the other explicit maneuvers of that
/// start trim in file order.
///
/// ```
/// let text = r#"
/// format = "vfguide-automaton/1"
/// name = "two speeds"
/// kinematics = "line"
/// maneuver_model = { kind = "constant-acceleration", accel_min = -1.0, accel_max = 1.0 }
/// trim = [{ id = 1, velocity = -1.0, to = "all" }, { id = 2, velocity = 1.0, to = [1] }]
/// "#;
/// let a = vfguide_automaton::parse_spec(text, "two.toml").unwrap();
/// assert_eq!(a.maneuvers().len(), 2);
/// assert_eq!(a.maneuvers()[0].duration_s, 2.0);
///
/// let err = vfguide_automaton::parse_spec(&text.replace("to = [1]", "to = [3]"), "two.toml").unwrap_err();
/// assert_eq!(err.to_string(), "two.toml:6: trim 2, to: unknown trim 3; known trims: 1, 2");
/// ```
///
/// # Errors
/// [`SpecError`] naming the file, the line, the item and what would be valid.
pub fn parse_spec(text: &str, origin: &str) -> Result<Automaton, SpecError> {
    let src = Source { text, origin };
    // 1. The format version first, so that a file of another version is
    //    reported as such rather than as a list of unknown fields.
    src.check_format()?;
    // 2. The whole file, with unknown fields denied.
    let raw: RawSpec = toml::from_str(text).map_err(|e| src.toml_error(&e))?;
    let kinematics = *raw.kinematics.get_ref();
    // 3. Trims.
    let trims = src.trims(&raw)?;
    // 4. The maneuver model.
    let model = match &raw.maneuver_model {
        None => None,
        Some(m) => Some(parse_model(&src, m, kinematics)?),
    };
    // 5. Explicit maneuvers.
    let mut explicit: Vec<Maneuver> = Vec::with_capacity(raw.maneuver.len());
    let mut explicit_line: HashMap<(TrimId, TrimId), usize> = HashMap::new();
    for m in &raw.maneuver {
        explicit.push(src.explicit_maneuver(m, &trims, kinematics, &mut explicit_line)?);
    }
    // 6. `to` lists, assembled group by group with the explicit maneuvers.
    let mut maneuvers = Vec::new();
    for (t, trim) in raw.trim.iter().zip(&trims) {
        let mut group = src.derived_group(t, trim, &trims, model.as_ref(), kinematics, &explicit_line)?;
        for m in explicit.iter().filter(|m| m.from == trim.id) {
            match group.iter_mut().find(|g| g.to == m.to) {
                Some(slot) => *slot = m.clone(),
                None => group.push(m.clone()),
            }
        }
        maneuvers.extend(group);
    }
    let automaton = Automaton::new(raw.name, kinematics, model, trims, maneuvers)
        .map_err(|source| SpecError::Automaton { origin: origin.to_string(), source })?;
    Ok(automaton.with_description(raw.description))
}

/// The steps of [`parse_spec`].
impl Source<'_> {
    fn origin(&self) -> String {
        self.origin.to_string()
    }

    fn line_of(&self, s: std::ops::Range<usize>) -> usize {
        self.line(s.start)
    }

    /// The format line: present and [`SPEC_FORMAT`].
    fn check_format(&self) -> Result<(), SpecError> {
        let head: RawHead = toml::from_str(self.text).map_err(|e| self.toml_error(&e))?;
        match &head.format {
            None => Err(SpecError::Format {
                origin: self.origin(),
                line: 1,
                found: "missing".into(),
                expected: SPEC_FORMAT.into(),
            }),
            Some(f) if f.get_ref().as_str() != Some(SPEC_FORMAT) => Err(SpecError::Format {
                origin: self.origin(),
                line: self.line(f.span().start),
                found: f.get_ref().to_string(),
                expected: SPEC_FORMAT.into(),
            }),
            Some(_) => Ok(()),
        }
    }

    fn bad(&self, line: usize, item: &str, field: &str, value: f64, valid: &str) -> SpecError {
        SpecError::BadValue {
            origin: self.origin(),
            line,
            item: item.to_string(),
            field: field.to_string(),
            value,
            valid: valid.to_string(),
        }
    }

    fn finite(&self, x: &Spanned<f64>, item: &str, field: &str) -> Result<f64, SpecError> {
        if x.get_ref().is_finite() {
            Ok(*x.get_ref())
        } else {
            Err(self.bad(self.line_of(x.span()), item, field, *x.get_ref(), "a finite number"))
        }
    }

    fn opt_finite(&self, x: &Option<Spanned<f64>>, item: &str, field: &str, default: f64) -> Result<f64, SpecError> {
        match x {
            Some(x) => self.finite(x, item, field),
            None => Ok(default),
        }
    }

    /// The `[[trim]]` tables: ids unique, numbers finite, coasting costs >= 0.
    fn trims(&self, raw: &RawSpec) -> Result<Vec<Trim>, SpecError> {
        if raw.trim.is_empty() {
            return Err(SpecError::Empty { origin: self.origin(), line: self.line_of(raw.kinematics.span()) });
        }
        let mut trims = Vec::with_capacity(raw.trim.len());
        let mut trim_line: HashMap<TrimId, usize> = HashMap::new();
        for t in &raw.trim {
            let id = *t.id.get_ref();
            let line = self.line_of(t.id.span());
            if let Some(&first_line) = trim_line.get(&id) {
                return Err(SpecError::DuplicateTrim { origin: self.origin(), line, id, first_line });
            }
            trim_line.insert(id, line);
            let item = format!("trim {id}");
            let coast = self.opt_finite(&t.coast_cost_rate, &item, "coast_cost_rate", 1.0)?;
            if coast < 0.0 {
                let l = t.coast_cost_rate.as_ref().map_or(line, |c| self.line_of(c.span()));
                return Err(self.bad(l, &item, "coast_cost_rate", coast, "a finite number >= 0"));
            }
            trims.push(Trim {
                id,
                name: t.name.clone(),
                velocity: self.finite(&t.velocity, &item, "velocity")?,
                flight_path_deg: self.opt_finite(&t.flight_path_deg, &item, "flight_path_deg", 0.0)?,
                turn_rate_deg_s: self.opt_finite(&t.turn_rate_deg_s, &item, "turn_rate_deg_s", 0.0)?,
                coast_cost_rate: coast,
            });
        }
        Ok(trims)
    }

    /// One `[[maneuver]]` table, recorded with its line in `seen` (a second
    /// table for the same pair is an error).
    fn explicit_maneuver(
        &self,
        m: &RawManeuver,
        trims: &[Trim],
        kinematics: Kinematics,
        seen: &mut HashMap<(TrimId, TrimId), usize>,
    ) -> Result<Maneuver, SpecError> {
        let (from, to) = (*m.from.get_ref(), *m.to.get_ref());
        let line = self.line_of(m.from.span());
        let item = format!("maneuver {from} -> {to}");
        for (id, span) in [(from, m.from.span()), (to, m.to.span())] {
            if !trims.iter().any(|t| t.id == id) {
                return Err(SpecError::UnknownTrim {
                    origin: self.origin(),
                    line: self.line_of(span),
                    item,
                    missing: id,
                    known: id_list(trims.iter().map(|t| t.id)),
                });
            }
        }
        if from == to {
            return Err(SpecError::SelfLoop { origin: self.origin(), line, item });
        }
        if let Some(&first_line) = seen.get(&(from, to)) {
            return Err(SpecError::DuplicateManeuver { origin: self.origin(), line, item, first_line });
        }
        seen.insert((from, to), line);
        let nonneg = |x: &Spanned<f64>, field: &str, valid: &str| {
            let v = *x.get_ref();
            if v.is_finite() && v >= 0.0 {
                Ok(v)
            } else {
                Err(self.bad(self.line_of(x.span()), &item, field, v, valid))
            }
        };
        let duration_s = nonneg(&m.duration_s, "duration_s", "a finite number of seconds >= 0")?;
        let cost = match &m.cost {
            Some(c) => nonneg(c, "cost", "a finite number >= 0")?,
            None => duration_s,
        };
        let displacement = self.displacement(m, &item, kinematics)?;
        let heading_change_deg = self.opt_finite(&m.heading_change_deg, &item, "heading_change_deg", 0.0)?;
        Ok(Maneuver { from, to, duration_s, cost, displacement, heading_change_deg, derived: false })
    }

    /// A maneuver's displacement: as many finite components as the kinematics has (zero if absent).
    fn displacement(&self, m: &RawManeuver, item: &str, kinematics: Kinematics) -> Result<Vec<f64>, SpecError> {
        let dim = kinematics.displacement_dim();
        let Some(d) = &m.displacement else { return Ok(vec![0.0; dim]) };
        let dl = self.line_of(d.span());
        if d.get_ref().len() != dim {
            return Err(SpecError::DisplacementLength {
                origin: self.origin(),
                line: dl,
                item: item.to_string(),
                found: d.get_ref().len(),
                expected: dim,
                kinematics,
                labels: displacement_labels(kinematics).into(),
            });
        }
        if let Some(&x) = d.get_ref().iter().find(|x| !x.is_finite()) {
            return Err(self.bad(dl, item, "displacement", x, "finite numbers of feet"));
        }
        Ok(d.get_ref().clone())
    }

    /// The maneuvers of a trim's `to` list, derived by the maneuver model;
    /// pairs with an explicit table get a placeholder its table replaces.
    fn derived_group(
        &self,
        t: &RawTrim,
        trim: &Trim,
        trims: &[Trim],
        model: Option<&ManeuverModel>,
        kinematics: Kinematics,
        explicit_line: &HashMap<(TrimId, TrimId), usize>,
    ) -> Result<Vec<Maneuver>, SpecError> {
        let item = format!("trim {}", trim.id);
        let mut group: Vec<Maneuver> = Vec::new();
        let Some(to) = &t.to else { return Ok(group) };
        let line = self.line_of(to.span());
        let targets = parse_to_list(self, to, trim.id, trims, &item)?;
        let asks = !matches!(to.get_ref(), toml::Value::String(s) if s == "none");
        if asks && model.is_none() {
            return Err(SpecError::ToWithoutModel { origin: self.origin(), line, item });
        }
        for target in targets {
            if explicit_line.contains_key(&(trim.id, target)) {
                // Placeholder, replaced by the explicit maneuver.
                group.push(Maneuver {
                    from: trim.id,
                    to: target,
                    duration_s: 0.0,
                    cost: 0.0,
                    displacement: Vec::new(),
                    heading_change_deg: 0.0,
                    derived: false,
                });
                continue;
            }
            let to_trim = trims.iter().find(|x| x.id == target).expect("checked by parse_to_list");
            match model.and_then(|m| m.derive(kinematics, trim, to_trim)) {
                Some(m) => group.push(m),
                None => {
                    return Err(SpecError::Invalid {
                        origin: self.origin(),
                        line,
                        item,
                        what: format!(
                            "the maneuver model cannot derive maneuver {} -> {target} for kinematics \"{kinematics}\"; \
                             list it as a [[maneuver]] table instead",
                            trim.id
                        ),
                    })
                }
            }
        }
        Ok(group)
    }
}

fn displacement_labels(k: Kinematics) -> &'static str {
    match k {
        Kinematics::Line => "[dx] in ft",
        Kinematics::VerticalPlane => "[dx, dz] in ft, forward and up",
        Kinematics::HorizontalPlane => "[forward, left] in ft, body frame of the start heading",
    }
}

fn parse_model(src: &Source<'_>, m: &Spanned<RawModel>, kinematics: Kinematics) -> Result<ManeuverModel, SpecError> {
    let raw = m.get_ref();
    let line = src.line(m.span().start);
    let item = "[maneuver_model]".to_string();
    let invalid =
        |line: usize, what: String| SpecError::Invalid { origin: src.origin.into(), line, item: item.clone(), what };
    let kind_line = src.line(raw.kind.span().start);
    match raw.kind.get_ref().as_str() {
        "instantaneous" => {
            if let Some(a) = raw.accel_min.as_ref().or(raw.accel_max.as_ref()) {
                return Err(invalid(
                    src.line(a.span().start),
                    "accel_min / accel_max belong to kind = \"constant-acceleration\"; remove them or change the kind"
                        .into(),
                ));
            }
            Ok(ManeuverModel::Instantaneous)
        }
        "constant-acceleration" => {
            if kinematics != Kinematics::Line {
                return Err(invalid(
                    kind_line,
                    format!(
                        "kind = \"constant-acceleration\" needs kinematics = \"line\" (this spec has \"{kinematics}\"); \
                         use kind = \"instantaneous\" or list the maneuvers as [[maneuver]] tables"
                    ),
                ));
            }
            let get = |x: &Option<Spanned<f64>>, field: &str, negative: bool| -> Result<f64, SpecError> {
                let Some(x) = x else {
                    return Err(invalid(line, format!("kind = \"constant-acceleration\" needs `{field}` (ft/s^2)")));
                };
                let v = *x.get_ref();
                let ok = v.is_finite() && if negative { v < 0.0 } else { v > 0.0 };
                if ok {
                    Ok(v)
                } else {
                    Err(SpecError::BadValue {
                        origin: src.origin.into(),
                        line: src.line(x.span().start),
                        item: item.clone(),
                        field: field.into(),
                        value: v,
                        valid: if negative {
                            "a finite deceleration < 0 ft/s^2"
                        } else {
                            "a finite acceleration > 0 ft/s^2"
                        }
                        .into(),
                    })
                }
            };
            Ok(ManeuverModel::ConstantAcceleration {
                accel_min: get(&raw.accel_min, "accel_min", true)?,
                accel_max: get(&raw.accel_max, "accel_max", false)?,
            })
        }
        other => Err(invalid(
            kind_line,
            format!("unknown kind \"{other}\"; valid kinds are \"constant-acceleration\" and \"instantaneous\""),
        )),
    }
}

fn parse_to_list(
    src: &Source<'_>,
    to: &Spanned<toml::Value>,
    from: TrimId,
    trims: &[Trim],
    item: &str,
) -> Result<Vec<TrimId>, SpecError> {
    let line = src.line(to.span().start);
    let invalid = |what: String| SpecError::Invalid { origin: src.origin.into(), line, item: item.into(), what };
    const VALID: &str = "`to` must be \"all\", \"none\" or a list of trim ids such as [2, 3]";
    match to.get_ref() {
        toml::Value::String(s) if s == "all" => Ok(trims.iter().map(|t| t.id).filter(|&id| id != from).collect()),
        toml::Value::String(s) if s == "none" => Ok(Vec::new()),
        toml::Value::Array(list) => {
            let mut out = Vec::with_capacity(list.len());
            let mut seen = HashSet::new();
            for v in list {
                let id = match v {
                    toml::Value::Integer(i) => {
                        TrimId::try_from(*i).map_err(|_| invalid(format!("{i} is not a trim id; {VALID}")))?
                    }
                    other => return Err(invalid(format!("{other} is not a trim id; {VALID}"))),
                };
                if !trims.iter().any(|t| t.id == id) {
                    return Err(SpecError::UnknownTrim {
                        origin: src.origin.into(),
                        line,
                        item: format!("{item}, to"),
                        missing: id,
                        known: id_list(trims.iter().map(|t| t.id)),
                    });
                }
                if id == from {
                    return Err(SpecError::SelfLoop {
                        origin: src.origin.into(),
                        line,
                        item: format!("{item}, to = [... {id} ...]"),
                    });
                }
                if !seen.insert(id) {
                    return Err(SpecError::DuplicateManeuver {
                        origin: src.origin.into(),
                        line,
                        item: format!("{item}, to = [... {id} ...] (maneuver {from} -> {id})"),
                        first_line: line,
                    });
                }
                out.push(id);
            }
            Ok(out)
        }
        other => Err(invalid(format!("{other} is not valid; {VALID}"))),
    }
}

mod write;
pub use write::to_spec_toml;

#[cfg(test)]
mod tests;
