//! The error of a case study that cannot run.
//!
//! A check that fails is not an error: it is a failed assertion or fixture
//! row, which `--check` reports and counts. A [`StudyError`] is a study that
//! could not run at all: a file that cannot be read, parsed or written, or an
//! item of a study (grid, goal, automaton, solve, flight, figure) that cannot
//! be built or run. Every variant names the file, or the study and the item.

use std::fmt::Display;
use std::path::{Path, PathBuf};

/// Why a case study could not run.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A file cannot be read, parsed, created or written.
    #[error("cannot {action} {}: {what}", path.display())]
    File {
        /// `read`, `parse`, `create`, `write`.
        action: &'static str,
        /// The file or directory.
        path: PathBuf,
        /// Why.
        what: String,
    },
    /// An item of a study cannot be built or run.
    #[error("{study}: {item}: {what}")]
    Item {
        /// The study (`double-integrator`, `longitudinal`, `lateral`, `coordination`).
        study: String,
        /// What it was building or running (a grid, a goal, a solve, a strategy, a figure).
        item: String,
        /// Why.
        what: String,
    },
    /// An output file cannot be written through `grid::storage` (an OS
    /// error names the operation and the file).
    #[error(transparent)]
    Storage(#[from] grid::storage::StorageError),
    /// A figure cannot be drawn or written.
    #[error("figure {name}: {what}")]
    Figure {
        /// The figure's file name, without extension.
        name: String,
        /// Why.
        what: String,
    },
    /// An automaton spec fixture does not parse (the error names the file,
    /// line and item).
    #[error(transparent)]
    Spec(#[from] automaton::SpecError),
    /// `--only` names a study that does not exist.
    #[error("unknown study `{name}`; valid: {valid}")]
    UnknownStudy {
        /// The name given.
        name: String,
        /// The studies there are.
        valid: String,
    },
    /// `--bless` while developer overrides are set (the text names them and
    /// says how to unset them).
    #[error("{0}")]
    Overrides(String),
}

impl StudyError {
    /// [`StudyError::File`].
    pub fn file(action: &'static str, path: &Path, what: impl Display) -> Self {
        StudyError::File { action, path: path.to_path_buf(), what: what.to_string() }
    }

    /// [`StudyError::Item`].
    pub fn item(study: &str, item: impl Into<String>, what: impl Display) -> Self {
        StudyError::Item { study: study.into(), item: item.into(), what: what.to_string() }
    }
}

/// Name the study and item of an error: `result.in_item(STUDY, "grid")?`.
pub trait InItem<T> {
    /// The error as [`StudyError::Item`] of `study`, `item`.
    fn in_item(self, study: &str, item: impl Into<String>) -> Result<T, StudyError>;
}

impl<T, E: Display> InItem<T> for Result<T, E> {
    fn in_item(self, study: &str, item: impl Into<String>) -> Result<T, StudyError> {
        self.map_err(|e| StudyError::item(study, item, e))
    }
}

/// The benches (`cargo xtask bench`) report their errors as text and call
/// the studies' set-up functions.
impl From<StudyError> for String {
    fn from(e: StudyError) -> String {
        e.to_string()
    }
}
