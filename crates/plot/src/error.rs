//! The error type.

/// Why a figure could not be drawn.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    /// A data vector does not have the length its grid implies.
    #[error("{what}: expected {expected} values, got {got}")]
    LengthMismatch {
        /// Which input.
        what: String,
        /// Length implied by the grid.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// An input that must not be empty is empty.
    #[error("{0}: empty")]
    Empty(String),
    /// A NaN where a number (or infinity, for field values) is required.
    #[error("{what}: NaN at index {index}")]
    NaN {
        /// Which input.
        what: String,
        /// Index of the first NaN.
        index: usize,
    },
    /// Grid breakpoints must be finite and strictly increasing.
    #[error("{what}: breakpoints must be finite and strictly increasing (index {index})")]
    BadAxis {
        /// Which axis.
        what: String,
        /// Index of the first offending breakpoint.
        index: usize,
    },
    /// Two fields that must share a grid do not.
    #[error("grids differ: {0}")]
    GridMismatch(String),
    /// Any other invalid argument (sizes, ranges, category indices, ...).
    #[error("invalid argument: {0}")]
    Invalid(String),
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// SVG parsing or rasterisation failed.
    #[error("PNG rendering failed: {0}")]
    Png(String),
}
