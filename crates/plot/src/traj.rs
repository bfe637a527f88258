//! Trajectories in the plane and 1-D time series.

use crate::axes::{self, plan, Aspect, Axes, AxisText, Rect};
use crate::canvas::{self, render, Area};
use crate::color::{series_color, Rgb};
use crate::data::{Curve, LineDash, Series};
use crate::error::PlotError;
use crate::heatmap::{check_overlays, draw_title, overlay_entries, title_space};
use crate::legend::{draw_legend, draw_marker, legend_size, Entry, Marker, Swatch};
use crate::ticks::fmt_value;

/// Style of [`trajectories`].
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryStyle {
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// Figure title.
    pub title: String,
    /// Horizontal axis label, with unit.
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// Goal position, marked with a cross.
    pub goal: Option<(f64, f64)>,
    /// Radius of the goal tolerance circle (drawn only with a goal).
    pub tolerance: Option<f64>,
    /// Legend text of the goal marker.
    pub goal_label: String,
    /// Equal scales on both axes (one data range is widened to fill the plot).
    pub equal_aspect: bool,
    /// Mark each series' first point with a circle and its last with a square.
    pub markers: bool,
    /// Line width in pixels.
    pub line_width: u32,
    /// Curves drawn under the trajectories.
    pub overlays: Vec<Curve>,
}

impl Default for TrajectoryStyle {
    fn default() -> Self {
        TrajectoryStyle {
            width: 820,
            height: 620,
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            goal: None,
            tolerance: None,
            goal_label: "goal".into(),
            equal_aspect: true,
            markers: true,
            line_width: 2,
            overlays: Vec::new(),
        }
    }
}

/// Style of [`time_series`].
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSeriesStyle {
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// Figure title.
    pub title: String,
    /// Horizontal axis label (default `"t (s)"`).
    pub x_label: String,
    /// Vertical axis label, with unit.
    pub y_label: String,
    /// Goal value drawn as a dashed horizontal line.
    pub reference: Option<f64>,
    /// Half-width of a shaded tolerance band around the reference.
    pub tolerance: Option<f64>,
    /// Legend text of the reference line.
    pub reference_label: String,
    /// Mark each series' first and last point.
    pub markers: bool,
    /// Line width in pixels.
    pub line_width: u32,
}

impl Default for TimeSeriesStyle {
    fn default() -> Self {
        TimeSeriesStyle {
            width: 820,
            height: 480,
            title: String::new(),
            x_label: "t (s)".into(),
            y_label: String::new(),
            reference: None,
            tolerance: None,
            reference_label: "goal".into(),
            markers: true,
            line_width: 2,
        }
    }
}

const GOAL: Rgb = Rgb(0, 120, 60);

fn check_series(series: &[Series]) -> Result<(), PlotError> {
    if series.is_empty() {
        return Err(PlotError::Empty("series list".into()));
    }
    for (i, s) in series.iter().enumerate() {
        let what = format!("series {i} ({})", s.name);
        if s.points.is_empty() {
            return Err(PlotError::Empty(what));
        }
        s.validate(&what)?;
    }
    Ok(())
}

fn check_opt(what: &str, v: Option<f64>, positive: bool) -> Result<(), PlotError> {
    match v {
        Some(x) if x.is_nan() => Err(PlotError::NaN { what: what.into(), index: 0 }),
        Some(x) if !x.is_finite() || (positive && x < 0.0) => {
            Err(PlotError::Invalid(format!("{what} = {x} must be finite{}", if positive { " and >= 0" } else { "" })))
        }
        _ => Ok(()),
    }
}

fn bounds_of(pts: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = x;
    for (a, b) in pts {
        x = (x.0.min(a), x.1.max(a));
        y = (y.0.min(b), y.1.max(b));
    }
    (x, y)
}

fn pad(r: (f64, f64), f: f64) -> (f64, f64) {
    let (lo, hi) = axes::widen(r.0, r.1);
    let d = (hi - lo) * f;
    (lo - d, hi + d)
}

/// Draw the series with markers and a legend placed in the emptiest corner.
fn draw_series(
    a: &Area<'_>,
    ax: &Axes,
    series: &[Series],
    width: u32,
    markers: bool,
    mut entries: Vec<Entry>,
    extra_pts: &[(f64, f64)],
) -> Result<(), PlotError> {
    let mut pix: Vec<(f64, f64)> = Vec::new();
    for (i, s) in series.iter().enumerate() {
        let c = s.color.unwrap_or(series_color(i));
        for piece in axes::clip_polyline(&s.points, ax.x, ax.y) {
            let px: Vec<(f64, f64)> = piece.iter().map(|&(x, y)| ax.px(x, y)).collect();
            canvas::polyline(a, &px, c, width, s.dash)?;
            pix.extend(px);
        }
    }
    if markers {
        for (i, s) in series.iter().enumerate() {
            let c = s.color.unwrap_or(series_color(i));
            let (p0, p1) = (s.points[0], s.points[s.points.len() - 1]);
            let (x0, y0) = ax.px(p0.0, p0.1);
            let (x1, y1) = ax.px(p1.0, p1.1);
            draw_marker(a, Marker::Circle, x0, y0, 5.0, c)?;
            draw_marker(a, Marker::Square, x1, y1, 4.0, c)?;
            pix.push((x0, y0));
            pix.push((x1, y1));
        }
    }
    pix.extend(extra_pts.iter().map(|&(x, y)| ax.px(x, y)));
    let mut all = Vec::new();
    for (i, s) in series.iter().enumerate() {
        let c = s.color.unwrap_or(series_color(i));
        all.push(Entry::new(Swatch::Line(c, s.dash, width), s.name.clone()));
    }
    if markers {
        all.push(Entry::new(Swatch::Marker(Marker::Circle, Rgb(90, 90, 90)), "start"));
        all.push(Entry::new(Swatch::Marker(Marker::Square, Rgb(90, 90, 90)), "end"));
    }
    all.append(&mut entries);
    all.retain(|e| !e.label.is_empty());
    let max_w = (ax.rect.w() * 0.45).max(60.0);
    let (lw, lh) = legend_size(&all, max_w, true);
    let inset = 10.0;
    let r = ax.rect;
    let corners = [
        (r.r - inset - lw, r.t + inset),
        (r.l + inset, r.t + inset),
        (r.r - inset - lw, r.b - inset - lh),
        (r.l + inset, r.b - inset - lh),
    ];
    let count = |&(x, y): &(f64, f64)| {
        let rr = Rect::new(x - 4.0, y - 4.0, x + lw + 4.0, y + lh + 4.0);
        pix.iter().filter(|p| p.0 >= rr.l && p.0 <= rr.r && p.1 >= rr.t && p.1 <= rr.b).count()
    };
    let best = corners.iter().min_by_key(|c| count(c)).copied().unwrap_or(corners[0]);
    draw_legend(a, best.0, best.1, &all, max_w, true)
}

/// Several 2-D polylines (e.g. "nominal", "reconfigured", "recalculated" trajectories in
/// blue, black and red) with start (circle) and end (square) markers, an optional goal
/// cross and tolerance circle, overlay curves, and a legend in the emptiest corner.
pub fn trajectories(series: &[Series], style: &TrajectoryStyle) -> Result<String, PlotError> {
    check_series(series)?;
    check_overlays(&style.overlays)?;
    if let Some(g) = style.goal {
        check_opt("goal x", Some(g.0), false)?;
        check_opt("goal y", Some(g.1), false)?;
    }
    check_opt("tolerance", style.tolerance, true)?;
    let mut extra = Vec::new();
    if let Some(g) = style.goal {
        let r = style.tolerance.unwrap_or(0.0);
        extra.extend([(g.0 - r, g.1 - r), (g.0 + r, g.1 + r), g]);
    }
    let (x, y) = bounds_of(series.iter().flat_map(|s| s.points.iter().copied()).chain(extra.iter().copied()));
    let (x, y) = (pad(x, 0.06), pad(y, 0.06));
    let (w, h) = (style.width as f64, style.height as f64);
    render(style.width, style.height, |a| {
        draw_title(a, &style.title, w)?;
        let top = title_space(&style.title);
        let labels = AxisText { x_label: &style.x_label, y_label: &style.y_label };
        let aspect = if style.equal_aspect { Aspect::EqualExpand } else { Aspect::Free };
        let ax = plan(Rect::new(0.0, 0.0, w, h), top, 0.0, x, y, &labels, aspect)?;
        axes::draw_grid(a, &ax)?;
        let mut entries = Vec::new();
        let mut extra_px = Vec::new();
        if let Some(g) = style.goal {
            if let Some(r) = style.tolerance.filter(|&r| r > 0.0) {
                let circle: Vec<(f64, f64)> = (0..=120)
                    .map(|i| {
                        let t = i as f64 / 120.0 * std::f64::consts::TAU;
                        (g.0 + r * t.cos(), g.1 + r * t.sin())
                    })
                    .collect();
                let px: Vec<(f64, f64)> = circle.iter().map(|&(x, y)| ax.px(x, y)).collect();
                canvas::polygon(a, &px, GOAL.lighten(0.85))?;
                canvas::polyline(a, &px, GOAL, 1, LineDash::Dashed)?;
                entries.push(Entry::new(
                    Swatch::Ring(GOAL, LineDash::Dashed),
                    format!("tolerance (r = {})", fmt_value(r)),
                ));
                extra_px.extend(circle);
            }
            let (gx, gy) = ax.px(g.0, g.1);
            draw_marker(a, Marker::Plus, gx, gy, 6.0, GOAL)?;
            entries.insert(0, Entry::new(Swatch::Marker(Marker::Plus, GOAL), style.goal_label.clone()));
            extra_px.push(g);
        }
        axes::draw_overlays(a, &ax, &style.overlays)?;
        for c in &style.overlays {
            extra_px.extend(c.points.iter().copied().filter(|p| p.0.is_finite() && p.1.is_finite()));
        }
        entries.extend(overlay_entries(&style.overlays));
        draw_series(a, &ax, series, style.line_width, style.markers, entries, &extra_px)?;
        axes::draw_axes(a, &ax, &labels)
    })
}

/// 1-D states against time: each series' points are `(t, x)`. An optional reference
/// (goal) value is drawn as a dashed line with a shaded tolerance band.
pub fn time_series(series: &[Series], style: &TimeSeriesStyle) -> Result<String, PlotError> {
    check_series(series)?;
    check_opt("reference", style.reference, false)?;
    check_opt("tolerance", style.tolerance, true)?;
    let mut extra = Vec::new();
    let t0 = series.iter().flat_map(|s| s.points.iter().map(|p| p.0)).fold(f64::INFINITY, f64::min);
    if let Some(r) = style.reference {
        let tol = style.tolerance.unwrap_or(0.0);
        extra.extend([(t0, r - tol), (t0, r + tol)]);
    }
    let (x, y) = bounds_of(series.iter().flat_map(|s| s.points.iter().copied()).chain(extra.iter().copied()));
    let x = {
        let (lo, hi) = axes::widen(x.0, x.1);
        (lo, hi + (hi - lo) * 0.02)
    };
    let y = pad(y, 0.08);
    let (w, h) = (style.width as f64, style.height as f64);
    render(style.width, style.height, |a| {
        draw_title(a, &style.title, w)?;
        let top = title_space(&style.title);
        let labels = AxisText { x_label: &style.x_label, y_label: &style.y_label };
        let ax = plan(Rect::new(0.0, 0.0, w, h), top, 0.0, x, y, &labels, Aspect::Free)?;
        let mut entries = Vec::new();
        let mut extra_px = Vec::new();
        if let Some(r) = style.reference {
            if let Some(tol) = style.tolerance.filter(|&t| t > 0.0) {
                let (_, y0) = ax.px(ax.x.0, r - tol);
                let (_, y1) = ax.px(ax.x.0, r + tol);
                canvas::fill_rect(a, ax.rect.l, y1, ax.rect.r, y0, GOAL.lighten(0.85))?;
                entries.push(Entry::new(
                    Swatch::Fill(GOAL.lighten(0.85)),
                    format!("tolerance (\u{00b1}{})", fmt_value(tol)),
                ));
            }
            axes::draw_grid(a, &ax)?;
            let (_, yr) = ax.px(ax.x.0, r);
            canvas::polyline(a, &[(ax.rect.l, yr), (ax.rect.r, yr)], GOAL, 1, LineDash::Dashed)?;
            entries.insert(0, Entry::new(Swatch::Line(GOAL, LineDash::Dashed, 1), style.reference_label.clone()));
            extra_px.extend([(ax.x.0, r), (0.5 * (ax.x.0 + ax.x.1), r), (ax.x.1, r)]);
        } else {
            axes::draw_grid(a, &ax)?;
        }
        draw_series(a, &ax, series, style.line_width, style.markers, entries, &extra_px)?;
        axes::draw_axes(a, &ax, &labels)
    })
}
