//! The TOML spec file format `vfguide-automaton/1`: [`parse_spec`] and
//! [`to_spec_toml`].
//!
//! The format is documented on [`parse_spec`] and, in full with an example,
//! in `docs/FORMATS-automaton.md`.

use std::collections::HashMap;

use serde::Deserialize;
use toml::Spanned;

use crate::{Automaton, AutomatonError, Kinematics, Maneuver, TrimId};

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

mod parse;
use parse::parse_model;

mod write;
pub use write::to_spec_toml;

#[cfg(test)]
mod tests;
