//! One grid axis: strictly increasing breakpoints, optionally periodic.

use serde::{Deserialize, Serialize};

use crate::GridError;

/// How an axis is described in a grid spec file (TOML / JSON).
///
/// Every variant resolves to explicit breakpoints with [`AxisSpec::build`].
/// Units are those of the state component the axis spans (ft, ft/s, deg...).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum AxisSpec {
    /// `n` equally spaced points from `min` to `max` inclusive.
    Uniform {
        /// Name shown in errors and figures, e.g. `"x1 [ft]"`.
        #[serde(default)]
        name: String,
        /// First breakpoint.
        min: f64,
        /// Last breakpoint.
        max: f64,
        /// Number of breakpoints (>= 2).
        n: usize,
    },
    /// `n` points geometrically spaced from `min > 0` to `max`.
    Logarithmic {
        /// Axis name.
        #[serde(default)]
        name: String,
        /// First breakpoint, > 0.
        min: f64,
        /// Last breakpoint, > min.
        max: f64,
        /// Number of breakpoints (>= 2).
        n: usize,
    },
    /// Points symmetric about `center`: the first step is `inner_step`, each
    /// following step grows by `ratio` (>= 1) until `half_width` is covered;
    /// the last point is clipped to `center +- half_width`.
    Geometric {
        /// Axis name.
        #[serde(default)]
        name: String,
        /// Centre of refinement (usually the goal).
        center: f64,
        /// Smallest spacing, next to the centre, > 0.
        inner_step: f64,
        /// Growth factor of the spacing, >= 1.
        ratio: f64,
        /// Distance from the centre to either end, > 0.
        half_width: f64,
        /// Largest spacing: growth stops there (default: no cap).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        max_step: Option<f64>,
        /// From this distance on, another growth factor and cap (default:
        /// none, the same spacing rule out to the ends).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        outer: Option<OuterZone>,
    },
    /// Explicit breakpoints, strictly increasing.
    Explicit {
        /// Axis name.
        #[serde(default)]
        name: String,
        /// The breakpoints.
        points: Vec<f64>,
    },
    /// `n` points `min + k * period / n`, `k = 0..n`, wrapping at `min + period`
    /// (headings: `min = 0, period = 360` deg).
    Periodic {
        /// Axis name.
        #[serde(default)]
        name: String,
        /// First breakpoint.
        min: f64,
        /// Period, > 0.
        period: f64,
        /// Number of breakpoints per period (>= 2).
        n: usize,
    },
}

impl AxisSpec {
    /// Build the axis this spec describes.
    ///
    /// # Errors
    /// [`GridError`] naming the axis and the parameter that is out of range.
    pub fn build(&self) -> Result<Axis, GridError> {
        match self {
            AxisSpec::Uniform { name, min, max, n } => Axis::uniform(*min, *max, *n).map(|a| a.named(name)),
            AxisSpec::Logarithmic { name, min, max, n } => Axis::logarithmic(*min, *max, *n).map(|a| a.named(name)),
            AxisSpec::Geometric { name, center, inner_step, ratio, half_width, max_step, outer } => {
                let max_step = max_step.unwrap_or(f64::INFINITY);
                Axis::geometric_zoned(*center, *inner_step, *ratio, max_step, *outer, *half_width)
                    .map(|a| a.named(name))
            }
            AxisSpec::Explicit { name, points } => Axis::explicit(points.clone()).map(|a| a.named(name)),
            AxisSpec::Periodic { name, min, period, n } => Axis::periodic(*min, *period, *n).map(|a| a.named(name)),
        }
        .map_err(|e| rename_error(e, self.name()))
    }

    /// The axis name given in the spec (may be empty).
    pub fn name(&self) -> &str {
        match self {
            AxisSpec::Uniform { name, .. }
            | AxisSpec::Logarithmic { name, .. }
            | AxisSpec::Geometric { name, .. }
            | AxisSpec::Explicit { name, .. }
            | AxisSpec::Periodic { name, .. } => name,
        }
    }
}

/// The outer zone of a geometric axis ([`Axis::geometric_zoned`]): from
/// `from` (distance from the centre) on, the spacing grows by `ratio` per cell
/// up to `max_step` instead. Fine cells over a middle region and coarse ones
/// beyond it: e.g. cells of at most 50 ft within 3,400 ft of a goal, where
/// the final turns of paths into it run, growing to 150 ft out to the edge.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OuterZone {
    /// Distance from the centre where the zone begins, > 0.
    pub from: f64,
    /// Growth factor of the spacing there, >= 1.
    pub ratio: f64,
    /// Largest spacing there, > 0.
    pub max_step: f64,
}

fn rename_error(e: GridError, name: &str) -> GridError {
    if name.is_empty() {
        return e;
    }
    match e {
        GridError::TooFewPoints { got, .. } => GridError::TooFewPoints { axis: name.into(), got },
        GridError::NotIncreasing { index, value, .. } => GridError::NotIncreasing { axis: name.into(), index, value },
        GridError::BadParameter { what, .. } => GridError::BadParameter { axis: name.into(), what },
        other => other,
    }
}

/// A grid axis: strictly increasing, finite breakpoints.
///
/// A periodic axis with breakpoints `p_0 < ... < p_{n-1}` and period `P`
/// also interpolates across the cell `[p_{n-1}, p_0 + P)`; queries are
/// wrapped into `[p_0, p_0 + P)` first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    name: String,
    points: Vec<f64>,
    period: Option<f64>,
    /// `Some((min, 1/step))` when the breakpoints are uniform: O(1) lookup.
    uniform: Option<(f64, f64)>,
    /// Bucket index of explicit axes (built on first use): O(1) lookup too.
    #[serde(skip)]
    buckets: Buckets,
}

/// For explicit axes: buckets of one width no larger than the narrowest
/// cell, each holding the cell its left end lies in, so [`Axis::locate`]
/// finds a cell with one table read and at most one step instead of a
/// binary search. Derived from the breakpoints (never serialised; equal
/// for equal points, so it takes no part in equality).
#[derive(Debug, Clone, Default)]
struct Buckets(std::sync::OnceLock<BucketIndex>);

#[derive(Debug, Clone)]
struct BucketIndex {
    /// 1 / bucket width
    inv: f64,
    /// first cell of each bucket
    cell: Vec<u32>,
    /// 1 / width of each cell
    inv_width: Vec<f64>,
}

impl PartialEq for Buckets {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// Most buckets per breakpoint: axes whose narrowest cell is far below the
/// mean keep the binary search.
const MAX_BUCKETS_PER_POINT: usize = 64;
/// Most buckets of one axis (16 MB of `u32`): past it the binary search is
/// kept, so the lazily built index never costs more than that (fuzz finding:
/// a logarithmic axis of 10^6 points asked for 57 million buckets, 229 MB,
/// on its first lookup; at the 10^7-point axis limit it would have been 2.5 GB).
const MAX_BUCKETS: usize = 1 << 22;

impl BucketIndex {
    fn build(points: &[f64]) -> Option<Self> {
        let n = points.len();
        if n < 2 || n > u32::MAX as usize {
            return None;
        }
        let lo = points[0];
        let span = points[n - 1] - lo;
        let narrowest = points.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
        let count = (span / narrowest).ceil();
        if !(count.is_finite() && count >= 1.0 && count <= (MAX_BUCKETS_PER_POINT * n).min(MAX_BUCKETS) as f64) {
            return None;
        }
        let count = count as usize;
        let inv = count as f64 / span;
        let mut cell = Vec::with_capacity(count + 1);
        let mut i = 0;
        for b in 0..=count {
            let x = lo + b as f64 / inv;
            while i + 2 < n && points[i + 1] <= x {
                i += 1;
            }
            cell.push(i as u32);
        }
        let inv_width = points.windows(2).map(|w| 1.0 / (w[1] - w[0])).collect();
        Some(Self { inv, cell, inv_width })
    }
}

/// Most breakpoints an axis may have (80 MB of `f64`): a spec or file asking
/// for more is rejected before anything is allocated.
pub const MAX_AXIS_POINTS: usize = 10_000_000;

fn check_count(kind: &str, n: usize) -> Result<(), GridError> {
    if n < 2 {
        return Err(GridError::TooFewPoints { axis: String::new(), got: n });
    }
    if n > MAX_AXIS_POINTS {
        return Err(bad(format!("{kind} axis asks for n = {n} points; at most {MAX_AXIS_POINTS} are allowed")));
    }
    Ok(())
}

/// Error unless `points` (built from a formula) are strictly increasing: a
/// span or step at the edge of `f64` (`min = -1e308, max = 1e308`, a step
/// below the spacing of the numbers) is rejected instead of giving an axis
/// with repeated or infinite breakpoints.
fn check_increasing(kind: &str, points: &[f64]) -> Result<(), GridError> {
    match points.windows(2).position(|w| !(w[1] > w[0] && w[1].is_finite() && separated(w[0], w[1]))) {
        None => Ok(()),
        Some(i) => Err(bad(format!(
            "{kind} axis: breakpoints {i} and {} ({} and {}) are not finite and strictly increasing \
             (the span or step is at the limit of floating point)",
            i + 1,
            points[i],
            points[i + 1]
        ))),
    }
}

/// Two breakpoints far enough apart for interpolation: their distance is a
/// finite, normal `f64` (so its reciprocal, the fraction's scale, is finite).
fn separated(a: f64, b: f64) -> bool {
    let w = b - a;
    w.is_finite() && w >= f64::MIN_POSITIVE
}

impl Axis {
    /// `n >= 2` equally spaced breakpoints from `min` to `max`.
    ///
    /// # Errors
    /// Fewer than two or more than [`MAX_AXIS_POINTS`] points, `max <= min`,
    /// a non-finite bound or span, or a step too small to separate the points.
    pub fn uniform(min: f64, max: f64, n: usize) -> Result<Self, GridError> {
        check_count("uniform", n)?;
        if !(min.is_finite() && max.is_finite() && max > min) {
            return Err(bad(format!("uniform axis needs finite min < max, got min = {min}, max = {max}")));
        }
        let step = (max - min) / (n - 1) as f64;
        if !(step.is_finite() && step > 0.0) {
            return Err(bad(format!(
                "uniform axis from {min} to {max} with {n} points: the step {step} is not a finite number > 0"
            )));
        }
        let points: Vec<f64> = (0..n).map(|k| if k == n - 1 { max } else { min + step * k as f64 }).collect();
        check_increasing("uniform", &points)?;
        Ok(Self {
            name: String::new(),
            points,
            period: None,
            uniform: Some((min, 1.0 / step)),
            buckets: Buckets::default(),
        })
    }

    /// `n >= 2` geometrically spaced breakpoints from `min > 0` to `max`.
    ///
    /// # Errors
    /// `min <= 0`, `max <= min`, fewer than two or more than
    /// [`MAX_AXIS_POINTS`] points.
    pub fn logarithmic(min: f64, max: f64, n: usize) -> Result<Self, GridError> {
        check_count("logarithmic", n)?;
        if !(min > 0.0 && max.is_finite() && max > min) {
            return Err(bad(format!("logarithmic axis needs 0 < min < max, got min = {min}, max = {max}")));
        }
        let r = (max / min).ln() / (n - 1) as f64;
        let points = (0..n).map(|k| if k == n - 1 { max } else { min * (r * k as f64).exp() }).collect();
        Self::explicit(points)
    }

    /// Breakpoints symmetric about `center`, spacing `inner_step` next to the
    /// centre and growing by `ratio` per cell out to `center +- half_width`.
    ///
    /// # Errors
    /// Non-positive `inner_step` or `half_width`, `ratio < 1`, or more than
    /// [`MAX_AXIS_POINTS`] points.
    pub fn geometric(center: f64, inner_step: f64, ratio: f64, half_width: f64) -> Result<Self, GridError> {
        Self::geometric_capped(center, inner_step, ratio, f64::INFINITY, half_width)
    }

    /// As [`Axis::geometric`], but the spacing stops growing at `max_step`
    /// (fine near the centre, uniform far from it).
    ///
    /// # Errors
    /// As [`Axis::geometric`], and `max_step < inner_step`.
    pub fn geometric_capped(
        center: f64,
        inner_step: f64,
        ratio: f64,
        max_step: f64,
        half_width: f64,
    ) -> Result<Self, GridError> {
        Self::geometric_zoned(center, inner_step, ratio, max_step, None, half_width)
    }

    /// As [`Axis::geometric_capped`], and beyond `outer.from` from the
    /// centre the spacing follows `outer` (its own growth factor and cap):
    /// after each cell the next step is the last one times the ratio of the
    /// zone the cell ends in, capped by that zone's `max_step`.
    ///
    /// # Errors
    /// As [`Axis::geometric_capped`], and an outer zone with a non-positive
    /// or non-finite `from` or `max_step`, or a `ratio` below 1.
    pub fn geometric_zoned(
        center: f64,
        inner_step: f64,
        ratio: f64,
        max_step: f64,
        outer: Option<OuterZone>,
        half_width: f64,
    ) -> Result<Self, GridError> {
        if let Some(z) = outer {
            let positive = |x: f64| x > 0.0 && x.is_finite();
            if !(positive(z.from) && z.ratio >= 1.0 && z.ratio.is_finite() && positive(z.max_step)) {
                return Err(bad(format!(
                    "geometric axis outer zone needs from > 0, ratio >= 1, max_step > 0; got {}, {}, {}",
                    z.from, z.ratio, z.max_step
                )));
            }
        }
        if !(max_step >= inner_step) {
            return Err(bad(format!("geometric axis needs max_step >= inner_step, got {max_step} < {inner_step}")));
        }
        if !(inner_step > 0.0 && half_width > 0.0 && ratio >= 1.0 && center.is_finite() && ratio.is_finite()) {
            return Err(bad(format!(
                "geometric axis needs inner_step > 0, ratio >= 1, half_width > 0; got {inner_step}, {ratio}, {half_width}"
            )));
        }
        let mut offsets = vec![0.0];
        let mut step = inner_step;
        let mut at = 0.0;
        while at < half_width {
            at = (at + step).min(half_width);
            // avoid a sliver cell at the end
            if half_width - at < 0.25 * step {
                at = half_width;
            }
            offsets.push(at);
            step = match outer {
                Some(z) if at >= z.from => (step * z.ratio).min(z.max_step),
                _ => (step * ratio).min(max_step),
            };
            if 2 * offsets.len() > MAX_AXIS_POINTS {
                return Err(bad(format!("geometric axis would have more than {MAX_AXIS_POINTS} points")));
            }
        }
        let mut points: Vec<f64> = offsets.iter().rev().map(|o| center - o).collect();
        points.extend(offsets.iter().skip(1).map(|o| center + o));
        Self::explicit(points)
    }

    /// Explicit, strictly increasing, finite breakpoints.
    ///
    /// # Errors
    /// Fewer than two points, a non-finite point, a point not greater than
    /// its predecessor (the error gives its index), two points closer than
    /// the smallest normal `f64` (`2.2e-308`), or a span beyond the `f64`
    /// range (`max - min` infinite).
    pub fn explicit(points: Vec<f64>) -> Result<Self, GridError> {
        if points.len() < 2 {
            return Err(GridError::TooFewPoints { axis: String::new(), got: points.len() });
        }
        for (i, w) in points.windows(2).enumerate() {
            if !w[0].is_finite() {
                return Err(GridError::NotIncreasing { axis: String::new(), index: i, value: w[0] });
            }
            if !(w[1] > w[0]) || !w[1].is_finite() {
                return Err(GridError::NotIncreasing { axis: String::new(), index: i + 1, value: w[1] });
            }
            if !separated(w[0], w[1]) {
                return Err(bad(format!(
                    "breakpoints {i} and {} ({} and {}) are closer than 2.2e-308 or farther apart than 1.8e308",
                    i + 1,
                    w[0],
                    w[1]
                )));
            }
        }
        let (lo, hi) = (points[0], points[points.len() - 1]);
        if !(hi - lo).is_finite() {
            return Err(bad(format!("the span from {lo} to {hi} is beyond the floating-point range")));
        }
        Ok(Self { name: String::new(), points, period: None, uniform: None, buckets: Buckets::default() })
    }

    /// `n >= 2` breakpoints `min + k * period / n` of a periodic axis.
    ///
    /// # Errors
    /// Fewer than two or more than [`MAX_AXIS_POINTS`] points, a
    /// non-positive period, or a step too small to separate the points.
    pub fn periodic(min: f64, period: f64, n: usize) -> Result<Self, GridError> {
        check_count("periodic", n)?;
        if !(period > 0.0 && period.is_finite() && min.is_finite()) {
            return Err(bad(format!("periodic axis needs a finite period > 0, got {period}")));
        }
        let step = period / n as f64;
        let points: Vec<f64> = (0..n).map(|k| min + step * k as f64).collect();
        check_increasing("periodic", &points)?;
        if !((min + period).is_finite() && min + period > points[n - 1]) {
            return Err(bad(format!("periodic axis from {min} with period {period}: the wrap cell is empty")));
        }
        Ok(Self {
            name: String::new(),
            points,
            period: Some(period),
            uniform: Some((min, 1.0 / step)),
            buckets: Buckets::default(),
        })
    }

    /// Give the axis a name (shown in errors, headers and figures).
    pub fn named(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The axis name (may be empty).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The breakpoints.
    pub fn points(&self) -> &[f64] {
        &self.points
    }

    /// Number of breakpoints.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Always false: an axis has at least two points.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The period of a periodic axis.
    pub fn period(&self) -> Option<f64> {
        self.period
    }

    /// Smallest breakpoint.
    pub fn min(&self) -> f64 {
        self.points[0]
    }

    /// Largest breakpoint (for a periodic axis the domain extends to `min + period`).
    pub fn max(&self) -> f64 {
        self.points[self.points.len() - 1]
    }

    /// Wrap `x` into `[min, min + period)` on a periodic axis; identity otherwise.
    #[inline(always)]
    pub fn wrap(&self, x: f64) -> f64 {
        match self.period {
            Some(p) => {
                let m = self.points[0];
                let a = x - m;
                // within one period of the axis (the common case) without the division of
                // `rem_euclid`, giving its bits: a % p is a there, and a + p below zero
                #[allow(clippy::manual_range_contains)]
                let r = if a >= 0.0 && a < p {
                    a
                } else if a < 0.0 && a >= -p {
                    a + p
                } else {
                    a.rem_euclid(p)
                };
                // rem_euclid can return p for tiny negative inputs
                if r >= p {
                    m
                } else {
                    m + r
                }
            }
            None => x,
        }
    }

    /// Find the cell holding `x`: `(lower, upper, t)` with the point between
    /// breakpoints `lower` and `upper` at fraction `t` in `[0, 1]`.
    ///
    /// Returns `None` outside the domain (never for a periodic axis unless
    /// `x` is not finite). Points within `1e-9` of the span beyond either end
    /// count as on the end.
    #[inline(always)]
    pub fn locate(&self, x: f64) -> Option<(usize, usize, f64)> {
        let n = self.points.len();
        if let Some((m, inv)) = self.uniform {
            if self.period.is_some() {
                if !x.is_finite() {
                    return None;
                }
                let s = (self.wrap(x) - m) * inv;
                // s in [0, n] (wrap gives at least m): truncation is floor, and the signed
                // conversion is exact and cheaper than the saturating one
                let i = ((s as i64) as usize).min(n - 1);
                let t = snap(s - i as f64);
                return Some((i, if i + 1 == n { 0 } else { i + 1 }, t));
            }
            let last = (n - 1) as f64;
            let s = (x - m) * inv;
            if !(s >= -1e-9 * last && s <= last * (1.0 + 1e-9)) {
                return None;
            }
            let s = s.clamp(0.0, last);
            // s in [0, n - 1]: signed conversions are exact and cheaper
            let i = ((s as i64) as usize).min(n - 2);
            return Some((i, i + 1, snap(s - i as i64 as f64)));
        }
        let lo = self.points[0];
        let hi = self.points[n - 1];
        let slack = 1e-9 * (hi - lo);
        if !(x >= lo - slack && x <= hi + slack) {
            return None;
        }
        let x = x.clamp(lo, hi);
        if let Some(b) = self.bucket_index() {
            // the bucket's first cell, then at most a step or two (buckets are narrower than
            // cells); x >= lo, so the signed conversion is exact and cheaper than the saturating one
            let k = (((x - lo) * b.inv) as i64 as usize).min(b.cell.len() - 1);
            let mut i = b.cell[k] as usize;
            // (rounding of the bucket edge: step back if needed)
            while i > 0 && self.points[i] > x {
                i -= 1;
            }
            while i + 2 < n && self.points[i + 1] <= x {
                i += 1;
            }
            return Some((i, i + 1, snap((x - self.points[i]) * b.inv_width[i])));
        }
        let i = self.points.partition_point(|&p| p <= x).saturating_sub(1).min(n - 2);
        let (a, b) = (self.points[i], self.points[i + 1]);
        Some((i, i + 1, snap((x - a) / (b - a))))
    }

    /// The bucket index of an explicit axis, built on first use.
    #[inline]
    fn bucket_index(&self) -> Option<&BucketIndex> {
        let b = self.buckets.0.get_or_init(|| {
            BucketIndex::build(&self.points).unwrap_or(BucketIndex {
                inv: 0.0,
                cell: Vec::new(),
                inv_width: Vec::new(),
            })
        });
        (!b.cell.is_empty()).then_some(b)
    }

    /// The spacing of a uniform, non-periodic axis (`None` otherwise).
    pub fn uniform_step(&self) -> Option<f64> {
        match (self.uniform, self.period) {
            (Some(_), None) => Some((self.max() - self.min()) / (self.points.len() - 1) as f64),
            _ => None,
        }
    }

    /// A translation by `delta` on a uniform, non-periodic axis as an index
    /// offset and a fraction: `(k, t)` with `delta = (k + t) * step`,
    /// `k = floor(delta / step)` and `t` in `[0, 1)` snapped like the
    /// fraction of [`Axis::locate`] (a `t` that snaps to 1 moves to the next
    /// `k`). A node `i` then lands between nodes `i + k` and `i + k + 1`.
    ///
    /// `None` on non-uniform or periodic axes, or when `delta` is not finite
    /// or more than `2^52` cells.
    pub fn uniform_shift(&self, delta: f64) -> Option<(i64, f64)> {
        let (_, inv) = self.uniform?;
        if self.period.is_some() {
            return None;
        }
        let s = delta * inv;
        if !(s.is_finite() && s.abs() < (1u64 << 52) as f64) {
            return None;
        }
        let k = s.floor();
        let t = snap(s - k);
        let k = k as i64;
        Some(if t == 1.0 { (k + 1, 0.0) } else { (k, t) })
    }

    /// Width of the cell `[lower, upper]` found by [`Axis::locate`].
    #[inline]
    pub fn cell_width(&self, lower: usize) -> f64 {
        let n = self.points.len();
        if lower + 1 < n {
            self.points[lower + 1] - self.points[lower]
        } else {
            // periodic wrap cell
            self.points[0] + self.period.unwrap_or(0.0) - self.points[n - 1]
        }
    }

    /// Index of the breakpoint nearest to `x`, if `x` is in the domain.
    pub fn nearest(&self, x: f64) -> Option<usize> {
        self.locate(x).map(|(i, j, t)| if t < 0.5 { i } else { j })
    }
}

/// Fractions within `SNAP` of a breakpoint are moved onto it, so that a
/// query that lands on a node up to rounding error reads that node alone
/// (an infinite neighbour with weight 1e-16 must not make the value infinite).
pub const SNAP: f64 = 1e-9;

#[inline]
fn snap(t: f64) -> f64 {
    if t < SNAP {
        0.0
    } else if t > 1.0 - SNAP {
        1.0
    } else {
        t
    }
}

fn bad(what: String) -> GridError {
    GridError::BadParameter { axis: String::new(), what }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_locate() {
        let a = Axis::uniform(-1.0, 1.0, 5).unwrap();
        assert_eq!(a.points(), &[-1.0, -0.5, 0.0, 0.5, 1.0]);
        assert_eq!(a.locate(0.25), Some((2, 3, 0.5)));
        assert_eq!(a.locate(1.0), Some((3, 4, 1.0)));
        assert_eq!(a.locate(-1.0), Some((0, 1, 0.0)));
        assert_eq!(a.locate(1.1), None);
        assert_eq!(a.locate(f64::NAN), None);
    }

    #[test]
    fn uniform_shift_snaps_like_locate() {
        let a = Axis::uniform(-20.0, 20.0, 4001).unwrap();
        let h = a.uniform_step().unwrap();
        assert_eq!(a.uniform_shift(h), Some((1, 0.0)));
        assert_eq!(a.uniform_shift(-h), Some((-1, 0.0)));
        assert_eq!(a.uniform_shift(0.0), Some((0, 0.0)));
        let (k, t) = a.uniform_shift(-2.5 * h).unwrap();
        assert_eq!(k, -3);
        assert!((t - 0.5).abs() < 1e-9);
        assert_eq!(a.uniform_shift(f64::NAN), None);
        assert_eq!(Axis::periodic(0.0, 360.0, 4).unwrap().uniform_shift(1.0), None);
        assert_eq!(Axis::explicit(vec![0.0, 1.0, 3.0]).unwrap().uniform_shift(1.0), None);
        assert_eq!(Axis::explicit(vec![0.0, 1.0, 3.0]).unwrap().uniform_step(), None);
    }

    #[test]
    fn explicit_rejects_non_increasing() {
        assert_eq!(
            Axis::explicit(vec![0.0, 1.0, 1.0]),
            Err(GridError::NotIncreasing { axis: String::new(), index: 2, value: 1.0 })
        );
        assert!(matches!(Axis::explicit(vec![0.0]), Err(GridError::TooFewPoints { got: 1, .. })));
        assert!(Axis::explicit(vec![0.0, f64::NAN]).is_err());
        assert!(Axis::explicit(vec![f64::NEG_INFINITY, 0.0]).is_err());
    }

    #[test]
    fn the_bucket_index_stays_small_on_large_uneven_axes() {
        // fuzz finding: a logarithmic axis of 10^6 points from 3 to 1000 ft wanted
        // 57 million buckets (229 MB) on its first lookup
        let a = Axis::logarithmic(3.0, 1000.0, 1_000_000).unwrap();
        assert!(BucketIndex::build(a.points()).is_none());
        // lookups fall back to the binary search and stay right
        for x in [3.0, 3.5, 10.0, 999.9, 1000.0] {
            let (i, j, t) = a.locate(x).unwrap();
            assert!(j == i + 1 && (0.0..=1.0).contains(&t), "{x}: {i} {j} {t}");
            assert!(a.points()[i] <= x && x <= a.points()[j], "{x}: {} {}", a.points()[i], a.points()[j]);
        }
        // small uneven axes keep their index
        let b = Axis::logarithmic(3.0, 1000.0, 1000).unwrap();
        let idx = BucketIndex::build(b.points()).unwrap();
        assert!(idx.cell.len() <= MAX_BUCKETS + 1);
    }

    #[test]
    fn degenerate_axes_are_errors_not_panics() {
        // empty and one-point axes
        for n in [0, 1] {
            assert!(matches!(Axis::uniform(0.0, 1.0, n), Err(GridError::TooFewPoints { got, .. }) if got == n));
            assert!(matches!(Axis::periodic(0.0, 360.0, n), Err(GridError::TooFewPoints { .. })));
            assert!(matches!(Axis::logarithmic(1.0, 2.0, n), Err(GridError::TooFewPoints { .. })));
        }
        assert!(matches!(Axis::explicit(vec![]), Err(GridError::TooFewPoints { got: 0, .. })));
        assert!(matches!(Axis::explicit(vec![1.0]), Err(GridError::TooFewPoints { got: 1, .. })));
        // a count that cannot be allocated is rejected before allocating
        for n in [MAX_AXIS_POINTS + 1, 1 << 40, usize::MAX] {
            let e = Axis::uniform(0.0, 1.0, n).unwrap_err();
            assert!(e.to_string().contains("at most 10000000"), "{e}");
            assert!(Axis::periodic(0.0, 360.0, n).is_err());
            assert!(Axis::logarithmic(1.0, 2.0, n).is_err());
        }
        assert!(Axis::geometric(0.0, 1e-300, 1.0, 1.0).is_err());
        // spans and steps at the edge of f64 (fuzz finding: a geometric axis
        // with half_width = 1e-320 gave cells of 1e-320 ft, whose reciprocal
        // is infinite, and locate() returned a NaN fraction)
        assert!(Axis::uniform(-1e308, 1e308, 3).is_err());
        assert!(Axis::uniform(0.0, 1e-320, 3).is_err());
        assert!(Axis::uniform(1e300, 1e300 * (1.0 + 1e-15), 1000).is_err());
        assert!(Axis::periodic(1e300, 1.0, 4).is_err());
        assert!(Axis::explicit(vec![-1e308, 1e308]).is_err());
        assert!(Axis::explicit(vec![0.0, 1e-320]).is_err());
        assert!(Axis::geometric_capped(0.0, 5.0, 1.1, 110.0, 1e-320).is_err());
        // still fine: the smallest normal spacing
        let a = Axis::explicit(vec![0.0, f64::MIN_POSITIVE, 1.0]).unwrap();
        let (i, j, t) = a.locate(0.5).unwrap();
        assert!((i, j) == (1, 2) && (0.0..=1.0).contains(&t));
    }

    #[test]
    fn bad_parameters_are_rejected() {
        assert!(Axis::uniform(1.0, 1.0, 3).is_err());
        assert!(Axis::uniform(0.0, 1.0, 1).is_err());
        assert!(Axis::logarithmic(0.0, 1.0, 3).is_err());
        assert!(Axis::geometric(0.0, 0.0, 1.1, 1.0).is_err());
        assert!(Axis::geometric(0.0, 0.1, 0.9, 1.0).is_err());
        assert!(Axis::periodic(0.0, 0.0, 8).is_err());
    }

    #[test]
    fn explicit_locate_matches_binary_search() {
        let a = Axis::explicit(vec![0.0, 0.1, 0.5, 2.0]).unwrap();
        assert_eq!(a.locate(0.3).map(|l| l.0), Some(1));
        let (i, j, t) = a.locate(1.25).unwrap();
        assert_eq!((i, j), (2, 3));
        assert!((t - 0.5).abs() < 1e-12);
        assert_eq!(a.locate(2.0).map(|l| (l.0, l.1)), Some((2, 3)));
    }

    /// The bucket index gives exactly the cell of a binary search and its
    /// fraction to rounding, at breakpoints, bucket edges and between them.
    #[test]
    fn bucket_locate_is_the_binary_search() {
        let reference = |a: &Axis, x: f64| {
            let p = a.points();
            let n = p.len();
            let (lo, hi) = (p[0], p[n - 1]);
            let slack = 1e-9 * (hi - lo);
            if !(x >= lo - slack && x <= hi + slack) {
                return None;
            }
            let x = x.clamp(lo, hi);
            let i = p.partition_point(|&q| q <= x).saturating_sub(1).min(n - 2);
            Some((i, i + 1, snap((x - p[i]) / (p[i + 1] - p[i]))))
        };
        let axes = [
            Axis::geometric_capped(0.0, 5.0, 1.1, 110.0, 4000.0).unwrap(),
            Axis::geometric_capped(0.0, 5.0, 1.3, 800.0, 4000.0).unwrap(),
            Axis::explicit(vec![-3.0, -2.9, 0.0, 0.001, 7.5, 1e3]).unwrap(),
        ];
        for a in &axes {
            let p = a.points().to_vec();
            let mut xs: Vec<f64> = p.clone();
            xs.extend(p.windows(2).flat_map(|w| [0.5 * (w[0] + w[1]), w[0] + 1e-12, w[1] - 1e-12]));
            let (lo, hi) = (p[0], p[p.len() - 1]);
            // a deterministic scatter (Weyl sequence) over and just beyond the span
            xs.extend((0..20_000).map(|k| lo - 1.0 + (hi - lo + 2.0) * ((k as f64 * 0.618_033_988_749_895) % 1.0)));
            for &x in &xs {
                // the same cell; the fraction from a stored inverse width, to rounding
                let (got, want) = (a.locate(x), reference(a, x));
                assert_eq!(got.map(|g| (g.0, g.1)), want.map(|w| (w.0, w.1)), "x = {x}");
                if let (Some(g), Some(w)) = (got, want) {
                    assert!((g.2 - w.2).abs() <= 1e-12, "x = {x}: t {} vs {}", g.2, w.2);
                }
            }
        }
    }

    #[test]
    fn periodic_wraps() {
        let a = Axis::periodic(0.0, 360.0, 4).unwrap();
        assert_eq!(a.points(), &[0.0, 90.0, 180.0, 270.0]);
        let (i, j, t) = a.locate(315.0).unwrap();
        assert_eq!((i, j), (3, 0));
        assert!((t - 0.5).abs() < 1e-12);
        let (i, j, t) = a.locate(-45.0).unwrap();
        assert_eq!((i, j), (3, 0));
        assert!((t - 0.5).abs() < 1e-12);
        assert_eq!(a.locate(720.0).map(|l| l.0), Some(0));
        assert_eq!(a.cell_width(3), 90.0);
    }

    #[test]
    fn geometric_is_symmetric_and_refined_at_centre() {
        let a = Axis::geometric(0.0, 0.01, 1.2, 10.0).unwrap();
        let p = a.points();
        assert_eq!(p[0], -10.0);
        assert_eq!(*p.last().unwrap(), 10.0);
        let mid = p.len() / 2;
        assert_eq!(p[mid], 0.0);
        assert!((p[mid + 1] - 0.01).abs() < 1e-15);
        for k in 0..p.len() {
            assert!((p[k] + p[p.len() - 1 - k]).abs() < 1e-12);
        }
    }

    #[test]
    fn an_outer_zone_changes_the_spacing_from_its_distance_on() {
        // 10 ft cells growing by 1.1 up to 20 ft, then from 100 ft on by 1.5 up to 60 ft
        let z = OuterZone { from: 100.0, ratio: 1.5, max_step: 60.0 };
        let a = Axis::geometric_zoned(0.0, 10.0, 1.1, 20.0, Some(z), 500.0).unwrap();
        let p = a.points();
        let mid = p.len() / 2;
        let steps: Vec<f64> = p[mid..].windows(2).map(|w| w[1] - w[0]).collect();
        let mut at = 0.0;
        for (k, s) in steps.iter().enumerate() {
            if k + 1 == steps.len() {
                break; // the last cell is clipped to the half width
            }
            if at < 100.0 {
                assert!(*s <= 20.0 + 1e-12, "cell {k} at {at} ft is {s} ft");
            }
            if k > 0 {
                let prev = steps[k - 1];
                let want = if at >= 100.0 { (prev * 1.5).min(60.0) } else { (prev * 1.1).min(20.0) };
                assert!((s - want).abs() < 1e-9, "cell {k} at {at} ft: {s} ft, want {want}");
            }
            at += s;
        }
        assert!(steps.iter().any(|s| (*s - 60.0).abs() < 1e-9), "{steps:?}");
        assert_eq!((p[0], *p.last().unwrap()), (-500.0, 500.0));
        for k in 0..p.len() {
            assert!((p[k] + p[p.len() - 1 - k]).abs() < 1e-12);
        }
        // without the zone it is the capped axis; an outer zone beyond the half width changes nothing
        let capped = Axis::geometric_capped(0.0, 10.0, 1.1, 20.0, 500.0).unwrap();
        let far = OuterZone { from: 600.0, ..z };
        assert_eq!(Axis::geometric_zoned(0.0, 10.0, 1.1, 20.0, Some(far), 500.0).unwrap().points(), capped.points());
        assert_eq!(Axis::geometric_zoned(0.0, 10.0, 1.1, 20.0, None, 500.0).unwrap().points(), capped.points());
        // bad zones name what is wrong
        for bad in [OuterZone { from: 0.0, ..z }, OuterZone { ratio: 0.9, ..z }, OuterZone { max_step: f64::NAN, ..z }]
        {
            let e = Axis::geometric_zoned(0.0, 10.0, 1.1, 20.0, Some(bad), 500.0).unwrap_err();
            assert!(e.to_string().contains("outer zone"), "{e}");
        }
    }

    #[test]
    fn a_geometric_spec_reads_its_outer_zone() {
        let text = r#"{"kind": "geometric", "name": "x [ft]", "center": 0.0, "inner_step": 10.0, "ratio": 1.1,
            "max_step": 20.0, "half_width": 500.0, "outer": {"from": 100.0, "ratio": 1.5, "max_step": 60.0}}"#;
        let spec: AxisSpec = serde_json::from_str(text).unwrap();
        let z = OuterZone { from: 100.0, ratio: 1.5, max_step: 60.0 };
        assert_eq!(
            spec.build().unwrap().points(),
            Axis::geometric_zoned(0.0, 10.0, 1.1, 20.0, Some(z), 500.0).unwrap().points()
        );
        let typo = text.replace("\"from\"", "\"start\"");
        assert!(serde_json::from_str::<AxisSpec>(&typo).is_err());
    }

    #[test]
    fn spec_names_axis_in_errors() {
        let s = AxisSpec::Uniform { name: "x1".into(), min: 0.0, max: 1.0, n: 1 };
        assert_eq!(s.build(), Err(GridError::TooFewPoints { axis: "x1".into(), got: 1 }));
    }
}
