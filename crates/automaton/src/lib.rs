//! Maneuver automata (thesis 2.1-2.4): trims, maneuvers, the TOML spec file
//! format, connectivity (strongly connected components), the controllability
//! core versus the performance set, and reconfiguration edits with diffs.
//!
//! This crate describes what a vehicle can do. It does not solve for value
//! functions, guide, or read files other than the spec text it is handed.
#![warn(missing_docs)]

mod automaton;
mod edit;
mod graph;
mod model;
mod spec;
mod validate;

pub use automaton::{Automaton, AutomatonRepr};
pub use edit::{apply_edits, diff, AutomatonDiff, Edit, ManeuverChange, TrimChange};
pub use graph::{ControllabilityReport, CoreReason, Primitive, ReachCone, Unreachable};
pub use model::{Kinematics, Maneuver, ManeuverModel, Trim, TrimId, TRIM_MATCH_TOLERANCE};
pub use spec::{parse_spec, to_spec_toml, SpecError, SPEC_FORMAT};

/// Errors in an automaton: each names the item and what would be valid.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AutomatonError {
    /// The automaton has no trims.
    #[error("the automaton has no trims: give at least one [[trim]]")]
    Empty,
    /// Two trims share an id.
    #[error("trim id {0} is used twice: trim ids must be unique")]
    DuplicateTrim(TrimId),
    /// A maneuver names a trim that does not exist.
    #[error("maneuver {from} -> {to}: unknown trim {missing} (known trims: {known})")]
    UnknownTrim {
        /// Start trim of the maneuver.
        from: TrimId,
        /// End trim of the maneuver.
        to: TrimId,
        /// The id that does not exist.
        missing: TrimId,
        /// Comma-separated list of valid ids.
        known: String,
    },
    /// The same maneuver is listed twice.
    #[error("maneuver {from} -> {to} is listed twice")]
    DuplicateManeuver {
        /// Start trim.
        from: TrimId,
        /// End trim.
        to: TrimId,
    },
    /// A numeric field is out of range.
    #[error("{item}: `{field}` = {value} is invalid: {valid}")]
    BadValue {
        /// Item, e.g. `trim 3` or `maneuver 1 -> 2`.
        item: String,
        /// Field name.
        field: String,
        /// Value given.
        value: f64,
        /// What would be valid.
        valid: String,
    },
    /// Something else is inconsistent.
    #[error("{item}: {what}")]
    Invalid {
        /// Item concerned.
        item: String,
        /// What is wrong and what would be valid.
        what: String,
    },
}
