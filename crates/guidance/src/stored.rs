//! The `.vf` contract: what a value-function file records about the problem
//! it was solved for, and the one way to read its values.
//!
//! `grid::storage` is the container (header, checksum, table, free-form
//! metadata, channels). This module gives the free-form parts their meaning,
//! for `vfguide solve` (the writer), `vfguide plan`, `query`, `coord`,
//! `plot`, `inspect`, xtask and library users alike:
//!
//! * the solver-metadata keys (`META_*`) and channel names (`CHANNEL_*`);
//! * [`SolvedFor`], the problem a table was solved for (automaton, goal trim
//!   and tolerances, coasting rule, infinity rule), written with
//!   [`metadata`] and read back with [`ValueFile::solved_for`], which names
//!   the file, the key and what would be valid when something is wrong;
//!   [`SolvedFor::problem`] rebuilds the [`MaProblem`](crate::MaProblem);
//! * [`ValueFile`], a read `.vf` whose values are always read with the
//!   infinity rule its DP used ([`ValueFile::reader`], [`ValueFile::view`]):
//!   reading a renormalised table strictly would show holes the guidance law
//!   does not see.
//!
//! The keys and values are those `vfguide solve` has always written
//! (`docs/FORMATS.md`, "Value-function files written by `vfguide solve`"), so
//! files written before this module existed read the same.
//!
//! Submodules, by content: `keys` (the key and channel names, the text of
//! termination and infinity rule), `solved_for` (the writer: [`SolvedFor`],
//! [`SolveRecord`], [`metadata`], [`solution_channels`], [`checkpoint_file`]),
//! `value_file` (the reader: [`ValueFile`]). Everything is re-exported here,
//! so the paths are `guidance::stored::*`.

use automaton::SpecError;

mod keys;
mod solved_for;
mod value_file;

pub use keys::*;
pub use solved_for::{checkpoint_file, metadata, solution_channels, units, SolveRecord, SolvedFor};
pub use value_file::ValueFile;

/// Why a `.vf` does not describe the problem it was solved for. Every
/// variant names the file (as the caller named it) and the key or channel.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StoredError {
    /// A key is not recorded.
    #[error(
        "{file}: the solver metadata has no `{key}` ({what}); the file was not written by `vfguide solve` \
         (or guidance::stored::metadata)"
    )]
    Missing {
        /// The file.
        file: String,
        /// The key.
        key: &'static str,
        /// What the key holds.
        what: &'static str,
    },
    /// A key holds something that is not valid.
    #[error("{file}: solver metadata `{key}` = {value:?} is not valid; expected {expected}")]
    Invalid {
        /// The file.
        file: String,
        /// The key.
        key: &'static str,
        /// The value found.
        value: String,
        /// What would be valid.
        expected: String,
    },
    /// The embedded spec does not parse.
    #[error("{file}: invalid embedded automaton spec (solver metadata `{META_SPEC}`): {source}")]
    Spec {
        /// The file.
        file: String,
        /// The spec error (its origin is `FILE (embedded spec)`).
        #[source]
        source: Box<SpecError>,
    },
    /// The recorded description does not fit the table or the automaton.
    #[error("{file}: {what}")]
    Mismatch {
        /// The file.
        file: String,
        /// What does not fit, and with what.
        what: String,
    },
    /// A channel has the wrong type or size.
    #[error("{file}: channel `{name}` {what}")]
    Channel {
        /// The file.
        file: String,
        /// The channel.
        name: &'static str,
        /// What is wrong and what would be valid.
        what: String,
    },
}

#[cfg(test)]
mod tests;
