//! Figures for vfguide: value-function maps, difference maps, contour plots with vector
//! fields, trajectories, time series, policy partition maps and small multiples.
//!
//! Every figure function takes plain data types defined here ([`Field2`],
//! [`CategoryField2`], [`VectorField`], [`Series`], [`Curve`]) plus a style struct with a
//! sensible [`Default`], and returns the figure as SVG text. The crate depends on no other
//! vfguide crate, so the CLI, the case-study runner or a test can feed it whatever it has.
//!
//! | figure | function | thesis figures (in spirit) |
//! | --- | --- | --- |
//! | scalar field (value function) as coloured cells with a colour bar | [`heatmap`] | 3-2, 3-5 ... |
//! | change of a value function after a reconfiguration | [`difference_map`] | 3-10 ... |
//! | contour lines with labels plus arrows (e.g. `-grad J`) | [`contour_with_vectors`] | 3-3 ... |
//! | trajectories in the plane with start/end/goal markers | [`trajectories`] | 3-12 ... |
//! | 1-D state against time | [`time_series`] | 3-8 ... |
//! | which trim / category the policy uses where | [`partition_map`] | 4-2 |
//! | one heatmap per mode on one colour scale | [`mode_slices`] | 3-6 ... |
//!
//! Infinite values (`J = inf`, the goal is unreachable) are first-class: they are drawn in a
//! distinct grey and named in the legend, and contour lines skip grid cells that touch them.
//! NaN, mismatched lengths, unsorted breakpoints and the like are reported as [`PlotError`],
//! never as a panic.
//!
//! [`svg_to_png`] rasterises a figure with `resvg` using the system fonts (DejaVu Sans is
//! preferred; text is drawn in a `DejaVu Sans, Helvetica, Arial, sans-serif` font stack).
//!
//! ## Why no plotting library
//!
//! The figures are drawn by a small SVG writer of this crate's own (`canvas`: rectangles,
//! polylines, dashed polylines, polygons, circles, text). Until issue 7 the same primitives
//! went through plotters' SVG backend, and plotters did nothing else: the ticks (`ticks`), the
//! frame and grid (`axes`), the legends (`legend`), the colour bars, contours, non-uniform
//! cells and clipping were written here already, because plotters has no colour bar, contours
//! or clipping, and its mesh and legend lay a figure out differently (a chart built on them is
//! a different figure). So the choice was between using plotters' mesh and legend, which
//! would change every figure and still leave the colour bar, contours and clipping here, or
//! dropping plotters for the writer it was being used as. We dropped it. Measured: the
//! seven gallery figures (`cargo run -p vfguide-plot --example gallery`) are byte-for-byte
//! the same SVG before and after (the writer reproduces plotters' element and attribute
//! order, its 1-px rectangle outlines and its dash algorithm); `canvas.rs` grew from 224 to
//! 384 lines (160 lines: the writer replaces the plotters glue), and the build loses four
//! crates (plotters, plotters-backend, plotters-svg, web-sys).
//!
//! What this crate does **not** do: no file or network IO (callers write the returned
//! strings/bytes where they like), no interactive output, no 3-D surfaces, no computation of
//! value functions or trajectories (it only draws what it is given; the one exception is the
//! convenience finite-difference gradient [`VectorField::negative_gradient`]).
#![warn(missing_docs)]

mod axes;
mod canvas;
mod color;
mod contour;
mod data;
mod error;
mod heatmap;
mod legend;
mod partition;
mod png;
mod ticks;
mod traj;

pub use color::{ColorMap, Rgb};
pub use contour::{contour_lines, contour_with_vectors, ContourStyle};
pub use data::{CategoryField2, Curve, Field2, LineDash, Series, VectorField};
pub use error::PlotError;
pub use heatmap::{difference_map, heatmap, mode_slices, DifferenceStyle, HeatmapStyle, SlicesStyle};
pub use partition::{partition_map, PartitionStyle};
pub use png::svg_to_png;
pub use traj::{time_series, trajectories, TimeSeriesStyle, TrajectoryStyle};
