//! Heatmaps of scalar fields, difference maps and small multiples.

use crate::axes::{self, plan, Aspect, Axes, AxisText, Rect};
use crate::canvas::{self, render, Area, LABEL_PX, TITLE_PX};
use crate::color::{diverging, ColorMap, Rgb};
use crate::data::{cell_edges, finite_range, Curve, Field2};
use crate::error::PlotError;
use crate::legend::{self, colorbar_width, draw_colorbar, ColorBar, Entry, Swatch, BAR_W};

/// Style of [`heatmap`].
#[derive(Clone, Debug, PartialEq)]
pub struct HeatmapStyle {
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// Colour map for finite values.
    pub colormap: ColorMap,
    /// Colour range; `None` uses the finite minimum and maximum. Values outside are clamped.
    pub range: Option<(f64, f64)>,
    /// Legend text for infinite cells (shown only when there are any).
    pub infinite_label: String,
    /// Curves drawn over the cells (e.g. the switching curve).
    pub overlays: Vec<Curve>,
    /// Equal scales on both axes (the plot rectangle shrinks to fit).
    pub equal_aspect: bool,
}

impl Default for HeatmapStyle {
    fn default() -> Self {
        HeatmapStyle {
            width: 820,
            height: 600,
            colormap: ColorMap::Viridis,
            range: None,
            infinite_label: "unreachable (J = inf)".into(),
            overlays: Vec::new(),
            equal_aspect: false,
        }
    }
}

/// Style of [`difference_map`].
#[derive(Clone, Debug, PartialEq)]
pub struct DifferenceStyle {
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// Title; empty gives `"<b.title> minus <a.title>"` (or a generic title).
    pub title: String,
    /// Colour bar label; empty gives `"Δ" + a.value_label`.
    pub value_label: String,
    /// Symmetric colour limit `L` (the map spans `[-L, L]`); `None` uses the largest `|b - a|`.
    pub limit: Option<f64>,
    /// Legend text where `a` is finite and `b` infinite.
    pub became_unreachable: String,
    /// Legend text where `a` is infinite and `b` finite.
    pub became_reachable: String,
    /// Legend text where both are infinite.
    pub both_unreachable: String,
    /// Curves drawn over the cells.
    pub overlays: Vec<Curve>,
    /// Equal scales on both axes.
    pub equal_aspect: bool,
}

impl Default for DifferenceStyle {
    fn default() -> Self {
        DifferenceStyle {
            width: 820,
            height: 600,
            title: String::new(),
            value_label: String::new(),
            limit: None,
            became_unreachable: "became unreachable".into(),
            became_reachable: "became reachable".into(),
            both_unreachable: "unreachable in both".into(),
            overlays: Vec::new(),
            equal_aspect: false,
        }
    }
}

/// Style of [`mode_slices`].
#[derive(Clone, Debug, PartialEq)]
pub struct SlicesStyle {
    /// Width of one panel in pixels.
    pub panel_width: u32,
    /// Height of one panel in pixels.
    pub panel_height: u32,
    /// Panels per row; `None` picks up to 3.
    pub columns: Option<usize>,
    /// Figure title above all panels.
    pub title: String,
    /// Colour bar label; empty uses the first field's `value_label`.
    pub value_label: String,
    /// Colour map for finite values.
    pub colormap: ColorMap,
    /// Shared colour range; `None` spans the finite values of all fields.
    pub range: Option<(f64, f64)>,
    /// Legend text for infinite cells.
    pub infinite_label: String,
    /// Curves drawn over every panel.
    pub overlays: Vec<Curve>,
    /// Equal scales on both axes of every panel.
    pub equal_aspect: bool,
}

impl Default for SlicesStyle {
    fn default() -> Self {
        SlicesStyle {
            panel_width: 380,
            panel_height: 330,
            columns: None,
            title: String::new(),
            value_label: String::new(),
            colormap: ColorMap::Viridis,
            range: None,
            infinite_label: "unreachable (J = inf)".into(),
            overlays: Vec::new(),
            equal_aspect: false,
        }
    }
}

/// Pixels reserved for a figure title (or a small top margin).
pub(crate) fn title_space(title: &str) -> f64 {
    if title.is_empty() {
        16.0
    } else {
        14.0 + TITLE_PX * 1.25 + 14.0
    }
}

pub(crate) fn draw_title(a: &Area<'_>, title: &str, w: f64) -> Result<(), PlotError> {
    if title.is_empty() {
        return Ok(());
    }
    canvas::title(a, title, w / 2.0, 14.0, TITLE_PX, w - 30.0)
}

/// Horizontal extent of a grid's cells.
pub(crate) fn domain(v: &[f64]) -> (f64, f64) {
    let e = cell_edges(v);
    (e[0], e[e.len() - 1])
}

/// Draw rectilinear cells; horizontally adjacent cells of one colour are merged.
pub(crate) fn draw_cells(
    a: &Area<'_>,
    ax: &Axes,
    x: &[f64],
    y: &[f64],
    color: &dyn Fn(usize) -> Rgb,
) -> Result<(), PlotError> {
    let (xe, ye) = (cell_edges(x), cell_edges(y));
    let nx = x.len();
    let xp: Vec<f64> = xe.iter().map(|&v| ax.px(v, ax.y.0).0.round()).collect();
    let yp: Vec<f64> = ye.iter().map(|&v| ax.px(ax.x.0, v).1.round()).collect();
    for iy in 0..y.len() {
        let (top, bot) = (yp[iy + 1], yp[iy]);
        if bot <= top {
            continue;
        }
        let mut ix = 0;
        while ix < nx {
            let c = color(iy * nx + ix);
            let mut j = ix + 1;
            while j < nx && color(iy * nx + j) == c {
                j += 1;
            }
            if xp[j] > xp[ix] {
                // overlap the next run and row by a pixel so that anti-aliasing leaves no seams
                let r = if j < nx { xp[j] + 1.0 } else { xp[j] };
                let t = if iy + 1 < y.len() { top - 1.0 } else { top };
                canvas::fill_rect(a, xp[ix], t, r, bot, c)?;
            }
            ix = j;
        }
    }
    Ok(())
}

fn check_range(r: (f64, f64)) -> Result<(f64, f64), PlotError> {
    if !(r.0.is_finite() && r.1.is_finite()) || r.0 > r.1 {
        return Err(PlotError::Invalid(format!("colour range {:?} must be finite with min <= max", r)));
    }
    Ok(axes::widen(r.0, r.1))
}

pub(crate) fn check_overlays(curves: &[Curve]) -> Result<(), PlotError> {
    curves.iter().enumerate().try_for_each(|(i, c)| c.validate(&format!("overlay curve {i}")))
}

pub(crate) fn overlay_entries(curves: &[Curve]) -> Vec<Entry> {
    curves
        .iter()
        .filter_map(|c| c.label.as_ref().map(|l| Entry::new(Swatch::Line(c.color, c.dash, c.width), l.clone())))
        .collect()
}

pub(crate) const SIDE_GAP: f64 = 22.0;
pub(crate) const SIDE_LABEL_W: f64 = 160.0;

/// A colour bar with a legend under it, right of the plot.
pub(crate) struct Side<'s> {
    pub bar: Option<ColorBar<'s>>,
    pub entries: Vec<Entry>,
}

impl Side<'_> {
    pub fn width(&self, est_h: f64) -> f64 {
        let bw = self.bar.as_ref().map(|b| colorbar_width(b, est_h) + 8.0).unwrap_or(0.0);
        let lw = legend::legend_size(&self.entries, SIDE_LABEL_W, false).0;
        SIDE_GAP + bw.max(lw) + 10.0
    }

    pub fn draw(&self, a: &Area<'_>, x: f64, t: f64, b: f64) -> Result<(), PlotError> {
        let lh = legend::legend_size(&self.entries, SIDE_LABEL_W, false).1;
        let bar_b = if self.entries.is_empty() { b } else { (b - lh - 18.0).max(t + 0.4 * (b - t)) };
        if let Some(bar) = &self.bar {
            draw_colorbar(a, bar, Rect::new(x, t, x + BAR_W, bar_b))?;
        }
        let ly = if self.bar.is_some() { bar_b + 18.0 } else { t };
        legend::draw_legend(a, x, ly, &self.entries, SIDE_LABEL_W, false)
    }
}

/// A scalar field as coloured cells with a colour bar.
///
/// Cells span the midpoints between breakpoints (the outer cells end at the first and
/// last breakpoint; a single breakpoint gets a unit-wide cell). Infinite values are drawn
/// in [`Rgb::UNREACHABLE`] grey and named in the legend under the colour bar, together with
/// the labelled overlay curves.
pub fn heatmap(field: &Field2, style: &HeatmapStyle) -> Result<String, PlotError> {
    field.validate()?;
    check_overlays(&style.overlays)?;
    let range = check_range(style.range.or_else(|| field.finite_range()).unwrap_or((0.0, 1.0)))?;
    let cmap = style.colormap;
    let color_of = |v: f64| {
        if v.is_infinite() {
            Rgb::UNREACHABLE
        } else {
            cmap.sample((v - range.0) / (range.1 - range.0))
        }
    };
    let mut entries = Vec::new();
    if field.values.iter().any(|v| v.is_infinite()) {
        entries.push(Entry::new(Swatch::Fill(Rgb::UNREACHABLE), style.infinite_label.clone()));
    }
    entries.extend(overlay_entries(&style.overlays));
    let bar_color = |v: f64| color_of(v);
    let side = Side {
        bar: Some(ColorBar { lo: range.0, hi: range.1, label: &field.value_label, color: &bar_color }),
        entries,
    };
    let (w, h) = (style.width as f64, style.height as f64);
    render(style.width, style.height, |a| {
        draw_title(a, &field.title, w)?;
        let top = title_space(&field.title);
        let labels = AxisText { x_label: &field.x_label, y_label: &field.y_label };
        let aspect = if style.equal_aspect { Aspect::EqualShrink } else { Aspect::Free };
        let right = side.width(h - top - 60.0);
        let ax = plan(Rect::new(0.0, 0.0, w, h), top, right, domain(&field.x), domain(&field.y), &labels, aspect)?;
        draw_cells(a, &ax, &field.x, &field.y, &|k| color_of(field.values[k]))?;
        axes::draw_overlays(a, &ax, &style.overlays)?;
        axes::draw_axes(a, &ax, &labels)?;
        side.draw(a, ax.rect.r + SIDE_GAP, ax.rect.t, ax.rect.b)
    })
}

fn same_axis(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| (p - q).abs() <= 1e-9 * p.abs().max(q.abs()).max(1.0))
}

/// `b - a` on a diverging blue-white-red map centred on zero (blue: `b` lower).
///
/// Both fields must share the grid. Cells where exactly one is infinite get their own
/// colours ("became unreachable": black, "became reachable": gold), cells infinite in both
/// the usual grey; each is named in the legend when present. Axis labels come from `a`.
pub fn difference_map(a: &Field2, b: &Field2, style: &DifferenceStyle) -> Result<String, PlotError> {
    a.validate()?;
    b.validate()?;
    check_overlays(&style.overlays)?;
    if !same_axis(&a.x, &b.x) || !same_axis(&a.y, &b.y) {
        return Err(PlotError::GridMismatch(format!(
            "a is {}x{}, b is {}x{} (breakpoints must match)",
            a.x.len(),
            a.y.len(),
            b.x.len(),
            b.y.len()
        )));
    }
    const GONE: Rgb = Rgb(25, 25, 25);
    const CAME: Rgb = Rgb(255, 196, 0);
    let diff: Vec<f64> = a.values.iter().zip(&b.values).map(|(p, q)| q - p).collect();
    let lim = match style.limit {
        Some(l) if l.is_finite() && l > 0.0 => l,
        Some(l) => return Err(PlotError::Invalid(format!("difference limit {l} must be finite and > 0"))),
        None => {
            let m = a
                .values
                .iter()
                .zip(&b.values)
                .filter(|(p, q)| p.is_finite() && q.is_finite())
                .map(|(p, q)| (q - p).abs())
                .fold(0.0, f64::max);
            if m > 0.0 {
                m
            } else {
                1.0
            }
        }
    };
    let kind = |k: usize| -> u8 {
        match (a.values[k].is_finite(), b.values[k].is_finite()) {
            (true, true) => 0,
            (true, false) => 1,
            (false, true) => 2,
            (false, false) => 3,
        }
    };
    let color_of = |k: usize| match kind(k) {
        0 => diverging((diff[k] / lim).clamp(-1.0, 1.0)),
        1 => GONE,
        2 => CAME,
        _ => Rgb::UNREACHABLE,
    };
    let n = a.values.len();
    let mut entries = Vec::new();
    for (kk, c, l) in [
        (1, GONE, &style.became_unreachable),
        (2, CAME, &style.became_reachable),
        (3, Rgb::UNREACHABLE, &style.both_unreachable),
    ] {
        if (0..n).any(|k| kind(k) == kk) {
            entries.push(Entry::new(Swatch::Fill(c), l.clone()));
        }
    }
    entries.extend(overlay_entries(&style.overlays));
    let title = if !style.title.is_empty() {
        style.title.clone()
    } else if !a.title.is_empty() && !b.title.is_empty() {
        format!("{} minus {}", b.title, a.title)
    } else {
        "Change of the value function".to_string()
    };
    let vlabel = if !style.value_label.is_empty() {
        style.value_label.clone()
    } else if !a.value_label.is_empty() {
        format!("\u{0394}{}", a.value_label)
    } else {
        "difference".to_string()
    };
    let bar_color = |v: f64| diverging(v / lim);
    let side = Side { bar: Some(ColorBar { lo: -lim, hi: lim, label: &vlabel, color: &bar_color }), entries };
    let (w, h) = (style.width as f64, style.height as f64);
    render(style.width, style.height, |ar| {
        draw_title(ar, &title, w)?;
        let top = title_space(&title);
        let labels = AxisText { x_label: &a.x_label, y_label: &a.y_label };
        let aspect = if style.equal_aspect { Aspect::EqualShrink } else { Aspect::Free };
        let right = side.width(h - top - 60.0);
        let ax = plan(Rect::new(0.0, 0.0, w, h), top, right, domain(&a.x), domain(&a.y), &labels, aspect)?;
        draw_cells(ar, &ax, &a.x, &a.y, &color_of)?;
        axes::draw_overlays(ar, &ax, &style.overlays)?;
        axes::draw_axes(ar, &ax, &labels)?;
        side.draw(ar, ax.rect.r + SIDE_GAP, ax.rect.t, ax.rect.b)
    })
}

/// Small multiples: one heatmap per field (e.g. the value function of each trim), in a
/// grid of panels sharing one colour scale and one colour bar. Panel titles are the
/// fields' titles.
pub fn mode_slices(fields: &[Field2], style: &SlicesStyle) -> Result<String, PlotError> {
    if fields.is_empty() {
        return Err(PlotError::Empty("mode_slices fields".into()));
    }
    for f in fields {
        f.validate()?;
    }
    check_overlays(&style.overlays)?;
    let all: Vec<f64> = fields.iter().flat_map(|f| f.values.iter().copied()).collect();
    let range = check_range(style.range.or_else(|| finite_range(&all)).unwrap_or((0.0, 1.0)))?;
    let cols = style.columns.unwrap_or(fields.len().min(3));
    if cols == 0 {
        return Err(PlotError::Invalid("mode_slices: columns must be >= 1".into()));
    }
    let rows = fields.len().div_ceil(cols);
    let cmap = style.colormap;
    let color_of = |v: f64| {
        if v.is_infinite() {
            Rgb::UNREACHABLE
        } else {
            cmap.sample((v - range.0) / (range.1 - range.0))
        }
    };
    let mut entries = Vec::new();
    if all.iter().any(|v| v.is_infinite()) {
        entries.push(Entry::new(Swatch::Fill(Rgb::UNREACHABLE), style.infinite_label.clone()));
    }
    entries.extend(overlay_entries(&style.overlays));
    let vlabel = if style.value_label.is_empty() { fields[0].value_label.clone() } else { style.value_label.clone() };
    let bar_color = |v: f64| color_of(v);
    let side = Side { bar: Some(ColorBar { lo: range.0, hi: range.1, label: &vlabel, color: &bar_color }), entries };
    let top = title_space(&style.title);
    let (pw, ph) = (style.panel_width as f64, style.panel_height as f64);
    let right = side.width(rows as f64 * ph - 60.0);
    let w = cols as f64 * pw + right;
    let h = top + rows as f64 * ph;
    if w > 20_000.0 || h > 20_000.0 {
        return Err(PlotError::Invalid(format!("mode_slices figure would be {w}x{h} px")));
    }
    render(w.round() as u32, h.round() as u32, |a| {
        draw_title(a, &style.title, w)?;
        let mut rect_span: Option<(f64, f64)> = None;
        for (i, f) in fields.iter().enumerate() {
            let (r, c) = (i / cols, i % cols);
            let bounds = Rect::new(c as f64 * pw, top + r as f64 * ph, (c + 1) as f64 * pw, top + (r + 1) as f64 * ph);
            let ptop = if f.title.is_empty() { 8.0 } else { LABEL_PX * 1.3 + 10.0 };
            if !f.title.is_empty() {
                canvas::title(a, &f.title, bounds.l + pw / 2.0, bounds.t + 2.0, LABEL_PX, pw - 16.0)?;
            }
            let labels = AxisText { x_label: &f.x_label, y_label: &f.y_label };
            let aspect = if style.equal_aspect { Aspect::EqualShrink } else { Aspect::Free };
            let ax = plan(bounds, ptop, 0.0, domain(&f.x), domain(&f.y), &labels, aspect)?;
            draw_cells(a, &ax, &f.x, &f.y, &|k| color_of(f.values[k]))?;
            axes::draw_overlays(a, &ax, &style.overlays)?;
            axes::draw_axes(a, &ax, &labels)?;
            let span = rect_span.get_or_insert((ax.rect.t, ax.rect.b));
            span.0 = span.0.min(ax.rect.t);
            span.1 = span.1.max(ax.rect.b);
        }
        let (t, b) = rect_span.unwrap_or((top, h - 40.0));
        side.draw(a, cols as f64 * pw + SIDE_GAP * 0.5, t, b)
    })
}
