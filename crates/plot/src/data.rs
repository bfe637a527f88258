//! Plain input data types.

use crate::color::Rgb;
use crate::error::PlotError;

/// A scalar field on a rectilinear grid (breakpoints may be non-uniform).
///
/// `values[iy * x.len() + ix]` is the value at `(x[ix], y[iy])`. Values may be `+inf`
/// or `-inf` (drawn as "unreachable"), never NaN. Breakpoints must be finite and strictly
/// increasing; a single breakpoint per axis is allowed.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Field2 {
    /// Breakpoints along the horizontal axis.
    pub x: Vec<f64>,
    /// Breakpoints along the vertical axis.
    pub y: Vec<f64>,
    /// Row-major values, `values[iy * x.len() + ix]`.
    pub values: Vec<f64>,
    /// Figure (or panel) title.
    pub title: String,
    /// Horizontal axis label, with unit, e.g. `"x1 (m)"`.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// What the values are, with unit, e.g. `"J (s)"`; labels the colour bar.
    pub value_label: String,
}

impl Field2 {
    /// A field without labels.
    pub fn new(x: Vec<f64>, y: Vec<f64>, values: Vec<f64>) -> Field2 {
        Field2 { x, y, values, ..Default::default() }
    }

    /// Sample `f(x, y)` at every grid point.
    pub fn from_fn(x: Vec<f64>, y: Vec<f64>, f: impl Fn(f64, f64) -> f64) -> Field2 {
        let values = y.iter().flat_map(|&yv| x.iter().map(move |&xv| (xv, yv))).map(|(a, b)| f(a, b)).collect();
        Field2::new(x, y, values)
    }

    /// Set title and labels (builder style).
    pub fn with_labels(
        mut self,
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        value_label: impl Into<String>,
    ) -> Field2 {
        self.title = title.into();
        self.x_label = x_label.into();
        self.y_label = y_label.into();
        self.value_label = value_label.into();
        self
    }

    /// Value at grid indices `(ix, iy)`.
    pub fn at(&self, ix: usize, iy: usize) -> f64 {
        self.values[iy * self.x.len() + ix]
    }

    /// Check breakpoints and values; every figure function calls this.
    pub fn validate(&self) -> Result<(), PlotError> {
        check_axis("x breakpoints", &self.x)?;
        check_axis("y breakpoints", &self.y)?;
        check_len("field values", self.values.len(), self.x.len() * self.y.len())?;
        check_no_nan("field values", &self.values)
    }

    /// Smallest and largest finite value, if any.
    pub fn finite_range(&self) -> Option<(f64, f64)> {
        finite_range(&self.values)
    }
}

/// A categorical field on a rectilinear grid, e.g. which trim the optimal policy uses.
///
/// `categories[iy * x.len() + ix]` is `Some(k)` (an index into the names passed to
/// [`partition_map`](crate::partition_map)) or `None` (no category, e.g. unreachable).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct CategoryField2 {
    /// Breakpoints along the horizontal axis.
    pub x: Vec<f64>,
    /// Breakpoints along the vertical axis.
    pub y: Vec<f64>,
    /// Row-major categories.
    pub categories: Vec<Option<usize>>,
    /// Figure title.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
}

impl CategoryField2 {
    /// Check breakpoints and lengths.
    pub fn validate(&self) -> Result<(), PlotError> {
        check_axis("x breakpoints", &self.x)?;
        check_axis("y breakpoints", &self.y)?;
        check_len("categories", self.categories.len(), self.x.len() * self.y.len())
    }
}

/// A 2-D vector field `(u, v)` on a rectilinear grid, row-major like [`Field2`].
///
/// Non-finite components mean "no arrow here" (e.g. where the value function is infinite).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct VectorField {
    /// Breakpoints along the horizontal axis.
    pub x: Vec<f64>,
    /// Breakpoints along the vertical axis.
    pub y: Vec<f64>,
    /// Horizontal components, `u[iy * x.len() + ix]`.
    pub u: Vec<f64>,
    /// Vertical components.
    pub v: Vec<f64>,
    /// Legend label for the arrows, e.g. `"-grad J (direction)"`; empty for none.
    pub label: String,
}

impl VectorField {
    /// Check breakpoints and lengths (NaN components are allowed: no arrow).
    pub fn validate(&self) -> Result<(), PlotError> {
        check_axis("vector x breakpoints", &self.x)?;
        check_axis("vector y breakpoints", &self.y)?;
        let n = self.x.len() * self.y.len();
        check_len("vector u", self.u.len(), n)?;
        check_len("vector v", self.v.len(), n)
    }

    /// `-grad f` by finite differences on the field's own grid (central inside, one-sided
    /// at edges and next to infinite neighbours; NaN where `f` is infinite or no finite
    /// neighbour exists along an axis). A single-breakpoint axis gives a zero component.
    pub fn negative_gradient(field: &Field2) -> Result<VectorField, PlotError> {
        field.validate()?;
        let (nx, ny) = (field.x.len(), field.y.len());
        let mut u = vec![f64::NAN; nx * ny];
        let mut v = vec![f64::NAN; nx * ny];
        let deriv = |vals: &dyn Fn(usize) -> f64, axis: &[f64], i: usize| -> f64 {
            let n = axis.len();
            if n == 1 {
                return 0.0;
            }
            let c = vals(i);
            let lo = if i > 0 && vals(i - 1).is_finite() { Some(i - 1) } else { None };
            let hi = if i + 1 < n && vals(i + 1).is_finite() { Some(i + 1) } else { None };
            match (lo, hi) {
                (Some(a), Some(b)) => (vals(b) - vals(a)) / (axis[b] - axis[a]),
                (Some(a), None) => (c - vals(a)) / (axis[i] - axis[a]),
                (None, Some(b)) => (vals(b) - c) / (axis[b] - axis[i]),
                (None, None) => f64::NAN,
            }
        };
        for iy in 0..ny {
            for ix in 0..nx {
                let k = iy * nx + ix;
                if !field.values[k].is_finite() {
                    continue;
                }
                let gx = deriv(&|j| field.at(j, iy), &field.x, ix);
                let gy = deriv(&|j| field.at(ix, j), &field.y, iy);
                u[k] = -gx;
                v[k] = -gy;
            }
        }
        Ok(VectorField { x: field.x.clone(), y: field.y.clone(), u, v, label: "\u{2212}\u{2207}J (direction)".into() })
    }
}

/// Line style of a curve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LineDash {
    /// Continuous line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
}

/// An overlay curve (polyline in data coordinates), e.g. a switching curve or a boundary.
///
/// Non-finite points split the curve; the part outside the plot is clipped away. Overlays
/// never change the axis ranges.
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    /// Legend label; `None` keeps the curve out of the legend.
    pub label: Option<String>,
    /// Points in data coordinates.
    pub points: Vec<(f64, f64)>,
    /// Line colour.
    pub color: Rgb,
    /// Line style.
    pub dash: LineDash,
    /// Line width in pixels.
    pub width: u32,
}

impl Curve {
    /// A solid black 2 px curve with a legend label.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>) -> Curve {
        Curve { label: Some(label.into()), points, color: Rgb::BLACK, dash: LineDash::Solid, width: 2 }
    }

    /// Builder: set the colour.
    pub fn color(mut self, color: Rgb) -> Curve {
        self.color = color;
        self
    }

    /// Builder: set the dash style.
    pub fn dash(mut self, dash: LineDash) -> Curve {
        self.dash = dash;
        self
    }

    /// The double integrator's switching curve `x1 = -x2 |x2| / 2` for `x2` in
    /// `[x2_min, x2_max]` (horizontal axis `x1`, vertical `x2`), dashed white-ish
    /// so it shows on viridis; 200 points.
    pub fn double_integrator_switching_curve(x2_min: f64, x2_max: f64) -> Curve {
        let n = 200;
        let points = (0..=n)
            .map(|i| {
                let x2 = x2_min + (x2_max - x2_min) * i as f64 / n as f64;
                (-x2 * x2.abs() / 2.0, x2)
            })
            .collect();
        Curve {
            label: Some("switching curve".into()),
            points,
            color: Rgb(250, 250, 250),
            dash: LineDash::Dashed,
            width: 2,
        }
    }

    pub(crate) fn validate(&self, what: &str) -> Result<(), PlotError> {
        for (i, p) in self.points.iter().enumerate() {
            if p.0.is_nan() || p.1.is_nan() {
                return Err(PlotError::NaN { what: what.to_string(), index: i });
            }
        }
        Ok(())
    }
}

/// A named polyline: a trajectory in the plane, or `(t, x)` samples for
/// [`time_series`](crate::time_series).
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Series {
    /// Legend name, e.g. `"nominal"`.
    pub name: String,
    /// Points in data coordinates (finite).
    pub points: Vec<(f64, f64)>,
    /// Colour; `None` picks blue, black, red, green, ... by position.
    pub color: Option<Rgb>,
    /// Line style.
    pub dash: LineDash,
}

impl Series {
    /// A series with the default colour for its position.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series { name: name.into(), points, color: None, dash: LineDash::Solid }
    }

    /// Builder: set the colour.
    pub fn color(mut self, color: Rgb) -> Series {
        self.color = Some(color);
        self
    }

    /// Builder: set the dash style.
    pub fn dash(mut self, dash: LineDash) -> Series {
        self.dash = dash;
        self
    }

    pub(crate) fn validate(&self, what: &str) -> Result<(), PlotError> {
        for (i, p) in self.points.iter().enumerate() {
            if p.0.is_nan() || p.1.is_nan() {
                return Err(PlotError::NaN { what: what.to_string(), index: i });
            }
            if !p.0.is_finite() || !p.1.is_finite() {
                return Err(PlotError::Invalid(format!("{what}: infinite point at index {i}")));
            }
        }
        Ok(())
    }
}

pub(crate) fn check_axis(what: &str, v: &[f64]) -> Result<(), PlotError> {
    if v.is_empty() {
        return Err(PlotError::Empty(what.to_string()));
    }
    for (i, &a) in v.iter().enumerate() {
        if a.is_nan() {
            return Err(PlotError::NaN { what: what.to_string(), index: i });
        }
        if !a.is_finite() || (i > 0 && a <= v[i - 1]) {
            return Err(PlotError::BadAxis { what: what.to_string(), index: i });
        }
    }
    Ok(())
}

pub(crate) fn check_len(what: &str, got: usize, expected: usize) -> Result<(), PlotError> {
    if got != expected {
        return Err(PlotError::LengthMismatch { what: what.to_string(), expected, got });
    }
    Ok(())
}

pub(crate) fn check_no_nan(what: &str, v: &[f64]) -> Result<(), PlotError> {
    match v.iter().position(|a| a.is_nan()) {
        Some(index) => Err(PlotError::NaN { what: what.to_string(), index }),
        None => Ok(()),
    }
}

pub(crate) fn finite_range(v: &[f64]) -> Option<(f64, f64)> {
    let mut it = v.iter().copied().filter(|a| a.is_finite());
    let first = it.next()?;
    Some(it.fold((first, first), |(lo, hi), a| (lo.min(a), hi.max(a))))
}

/// Cell edges for breakpoints: midpoints between breakpoints, clamped to the first and
/// last breakpoint; a single breakpoint gets a unit-wide cell.
pub(crate) fn cell_edges(v: &[f64]) -> Vec<f64> {
    if v.len() == 1 {
        return vec![v[0] - 0.5, v[0] + 0.5];
    }
    let mut e = Vec::with_capacity(v.len() + 1);
    e.push(v[0]);
    for w in v.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    e.push(v[v.len() - 1]);
    e
}
