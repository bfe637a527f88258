//! Axes, rectilinear N-dimensional grids, multilinear interpolation and the
//! value-table storage codec of vfguide.
//!
//! A value function of the thesis (section 2.3, Eq. 2.1) is stored on a grid
//! and read between grid points by multilinear interpolation (thesis 3.2.2,
//! 4.1.1). This crate provides exactly that and nothing more:
//!
//! * [`Axis`]: strictly increasing breakpoints (uniform, logarithmic,
//!   geometric around a centre, explicit) with an optional period (headings);
//! * [`Grid`]: the tensor product of axes, flat (row-major) node indexing;
//! * [`Grid::interpolate`] and [`Grid::interpolate_with_gradient`]:
//!   multilinear interpolation that never produces `NaN`: a query outside the
//!   domain, or one whose interpolation stencil touches an infinite node with
//!   non-zero weight, returns `f64::INFINITY` ("goal not reachable");
//! * [`storage`]: the versioned, checksummed `.vf` container.
//!
//! It deliberately knows nothing about automata, solvers or aircraft.
#![warn(missing_docs)]
// Numeric kernels index several parallel arrays by axis (`lo[k]`, `t[k]`,
// `strides[k]`), and `!(a > b)` is the deliberate NaN-rejecting comparison.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

mod axis;
mod bound;
mod grid;
pub mod storage;
mod table;

pub use axis::{Axis, AxisSpec, OuterZone, MAX_AXIS_POINTS, SNAP};
pub use bound::RadialBound;
pub use grid::{lerp_finite, Grid, Stencil, MAX_DIMS};
pub use table::ValueTable;

/// Errors raised when building axes and grids or reading value tables.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum GridError {
    /// An axis was given fewer than two points.
    #[error("axis `{axis}` needs at least 2 points, got {got}")]
    TooFewPoints {
        /// Axis name or position.
        axis: String,
        /// Number of points given.
        got: usize,
    },
    /// Breakpoints must be finite and strictly increasing.
    #[error("axis `{axis}`: breakpoint {index} ({value}) is not finite or not strictly greater than the previous one")]
    NotIncreasing {
        /// Axis name or position.
        axis: String,
        /// Index of the offending breakpoint.
        index: usize,
        /// Offending value.
        value: f64,
    },
    /// A parameter is out of its valid range.
    #[error("axis `{axis}`: {what}")]
    BadParameter {
        /// Axis name or position.
        axis: String,
        /// What is wrong and what would be valid.
        what: String,
    },
    /// Too many or too few dimensions.
    #[error("a grid needs 1 to {max} axes, got {got}")]
    BadDimension {
        /// Number of axes given.
        got: usize,
        /// Largest supported dimension.
        max: usize,
    },
    /// A value slice does not match the grid size.
    #[error("value table has {got} entries, the grid has {expected} nodes per mode times {modes} modes")]
    SizeMismatch {
        /// Entries given.
        got: usize,
        /// Nodes per mode.
        expected: usize,
        /// Number of modes.
        modes: usize,
    },
}
