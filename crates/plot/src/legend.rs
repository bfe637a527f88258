//! Legends, markers and colour bars.

use crate::axes::Rect;
use crate::canvas::{self, text, text_width, wrap, Area, Txt, H, INK, LABEL_PX, LEGEND_PX, TICK_PX, V};
use crate::color::Rgb;
use crate::data::LineDash;
use crate::error::PlotError;
use crate::ticks::{fmt_tick, ticks};

/// Marker shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Marker {
    Circle,
    Square,
    Plus,
}

/// What a legend entry shows left of its label.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Swatch {
    Fill(Rgb),
    Line(Rgb, LineDash, u32),
    Marker(Marker, Rgb),
    Ring(Rgb, LineDash),
    Arrow(Rgb),
}

/// One legend line.
#[derive(Clone, Debug)]
pub(crate) struct Entry {
    pub swatch: Swatch,
    pub label: String,
}

impl Entry {
    pub fn new(swatch: Swatch, label: impl Into<String>) -> Entry {
        Entry { swatch, label: label.into() }
    }
}

const SW: f64 = 26.0; // swatch width
const GAP: f64 = 6.0;
const LINE_H: f64 = LEGEND_PX * 1.3;
const ROW_GAP: f64 = 5.0;
const PAD: f64 = 7.0;

fn lines(entries: &[Entry], max_label_w: f64) -> Vec<Vec<String>> {
    entries.iter().map(|e| wrap(&e.label, LEGEND_PX, max_label_w)).collect()
}

/// Size of a legend (including padding when boxed).
pub(crate) fn legend_size(entries: &[Entry], max_label_w: f64, boxed: bool) -> (f64, f64) {
    if entries.is_empty() {
        return (0.0, 0.0);
    }
    let ls = lines(entries, max_label_w);
    let w = ls.iter().flatten().map(|l| text_width(l, LEGEND_PX)).fold(0.0, f64::max) + SW + GAP;
    let h = ls.iter().map(|l| l.len() as f64 * LINE_H).sum::<f64>() + ROW_GAP * (ls.len() - 1) as f64;
    let pad = if boxed { 2.0 * PAD } else { 0.0 };
    (w + pad, h + pad)
}

/// Draw a legend with its top-left corner at `(x, y)`.
pub(crate) fn draw_legend(
    a: &Area<'_>,
    x: f64,
    y: f64,
    entries: &[Entry],
    max_label_w: f64,
    boxed: bool,
) -> Result<(), PlotError> {
    if entries.is_empty() {
        return Ok(());
    }
    let (w, h) = legend_size(entries, max_label_w, boxed);
    let (mut x0, mut y0) = (x, y);
    if boxed {
        canvas::fill_rect_alpha(a, x, y, x + w, y + h, Rgb::WHITE, 0.88)?;
        canvas::stroke_rect(a, x, y, x + w, y + h, Rgb(160, 160, 160), 1)?;
        x0 += PAD;
        y0 += PAD;
    }
    for (e, ls) in entries.iter().zip(lines(entries, max_label_w)) {
        let cy = y0 + LINE_H * 0.5;
        draw_swatch(a, e.swatch, x0, cy)?;
        for (k, l) in ls.iter().enumerate() {
            text(a, l, x0 + SW + GAP, cy + k as f64 * LINE_H, Txt::new(LEGEND_PX).anchor(H::Left, V::Center))?;
        }
        y0 += ls.len() as f64 * LINE_H + ROW_GAP;
    }
    Ok(())
}

fn draw_swatch(a: &Area<'_>, s: Swatch, x: f64, cy: f64) -> Result<(), PlotError> {
    match s {
        Swatch::Fill(c) => {
            canvas::fill_rect(a, x + 3.0, cy - 6.0, x + SW - 3.0, cy + 6.0, c)?;
            canvas::stroke_rect(a, x + 3.0, cy - 6.0, x + SW - 3.0, cy + 6.0, Rgb(110, 110, 110), 1)
        }
        Swatch::Line(c, d, w) => {
            if c.0 > 235 && c.1 > 235 && c.2 > 235 {
                // a light line: show it on a dark strip so it is visible
                canvas::fill_rect(a, x, cy - 5.0, x + SW, cy + 5.0, Rgb(70, 70, 90))?;
            }
            canvas::polyline(a, &[(x + 1.0, cy), (x + SW - 1.0, cy)], c, w, d)
        }
        Swatch::Marker(m, c) => draw_marker(a, m, x + SW / 2.0, cy, 5.0, c),
        Swatch::Ring(c, d) => {
            let pts: Vec<(f64, f64)> = (0..=40)
                .map(|i| {
                    let t = i as f64 / 40.0 * std::f64::consts::TAU;
                    (x + SW / 2.0 + 7.0 * t.cos(), cy + 7.0 * t.sin())
                })
                .collect();
            canvas::polyline(a, &pts, c, 1, d)
        }
        Swatch::Arrow(c) => draw_arrow(a, (x + 2.0, cy), (x + SW - 2.0, cy), c, 1),
    }
}

/// A marker centred at pixel `(x, y)` with half-size `r`.
pub(crate) fn draw_marker(a: &Area<'_>, m: Marker, x: f64, y: f64, r: f64, c: Rgb) -> Result<(), PlotError> {
    match m {
        Marker::Circle => {
            canvas::circle(a, x, y, r, c, true, 1)?;
            canvas::circle(a, x, y, r, Rgb::WHITE, false, 1)
        }
        Marker::Square => {
            canvas::fill_rect(a, x - r, y - r, x + r, y + r, c)?;
            canvas::stroke_rect(a, x - r, y - r, x + r, y + r, Rgb::WHITE, 1)
        }
        Marker::Plus => {
            canvas::polyline(a, &[(x - r - 2.0, y), (x + r + 2.0, y)], c, 2, LineDash::Solid)?;
            canvas::polyline(a, &[(x, y - r - 2.0), (x, y + r + 2.0)], c, 2, LineDash::Solid)
        }
    }
}

/// An arrow from `p0` to `p1` (pixels) with a filled head.
pub(crate) fn draw_arrow(a: &Area<'_>, p0: (f64, f64), p1: (f64, f64), c: Rgb, w: u32) -> Result<(), PlotError> {
    let (dx, dy) = (p1.0 - p0.0, p1.1 - p0.1);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return Ok(());
    }
    let (ux, uy) = (dx / len, dy / len);
    let head = (len * 0.4).clamp(3.0, 7.0);
    let half = head * 0.45;
    let base = (p1.0 - ux * head, p1.1 - uy * head);
    canvas::polyline(a, &[p0, base], c, w, LineDash::Solid)?;
    canvas::polygon(a, &[p1, (base.0 - uy * half, base.1 + ux * half), (base.0 + uy * half, base.1 - ux * half)], c)
}

/// A vertical colour bar.
pub(crate) struct ColorBar<'s> {
    pub lo: f64,
    pub hi: f64,
    pub label: &'s str,
    /// Colour of a value in `[lo, hi]`.
    pub color: &'s dyn Fn(f64) -> Rgb,
}

pub(crate) const BAR_W: f64 = 16.0;

fn bar_ticks(lo: f64, hi: f64, h: f64) -> (Vec<f64>, f64) {
    ticks(lo, hi, ((h / 45.0).floor() as usize).clamp(2, 10))
}

/// Width of a colour bar (bar, ticks, labels, unit label) of height `h`.
pub(crate) fn colorbar_width(cb: &ColorBar<'_>, h: f64) -> f64 {
    let (t, step) = bar_ticks(cb.lo, cb.hi, h);
    let tw = t.iter().map(|&v| text_width(&fmt_tick(v, step), TICK_PX)).fold(0.0, f64::max);
    BAR_W + 8.0 + tw + if cb.label.is_empty() { 0.0 } else { 10.0 + LABEL_PX }
}

/// Draw the bar into `r` (its width should be `BAR_W`).
pub(crate) fn draw_colorbar(a: &Area<'_>, cb: &ColorBar<'_>, r: Rect) -> Result<(), PlotError> {
    let n = (r.h() / 2.0).ceil().max(1.0) as usize;
    for i in 0..n {
        let y0 = r.b - r.h() * i as f64 / n as f64;
        let y1 = r.b - r.h() * (i + 1) as f64 / n as f64;
        let v = cb.lo + (cb.hi - cb.lo) * (i as f64 + 0.5) / n as f64;
        canvas::fill_rect(a, r.l, y1.floor(), r.r, y0.ceil(), (cb.color)(v))?;
    }
    canvas::stroke_rect(a, r.l, r.t, r.r, r.b, INK, 1)?;
    let (t, step) = bar_ticks(cb.lo, cb.hi, r.h());
    let mut tw = 0.0f64;
    for &v in &t {
        let y = r.b - (v - cb.lo) / (cb.hi - cb.lo) * r.h();
        let s = fmt_tick(v, step);
        tw = tw.max(text_width(&s, TICK_PX));
        canvas::polyline(a, &[(r.r, y), (r.r + 4.0, y)], INK, 1, LineDash::Solid)?;
        text(a, &s, r.r + 7.0, y, Txt::new(TICK_PX).anchor(H::Left, V::Center))?;
    }
    if !cb.label.is_empty() {
        let s = canvas::fit_text(cb.label, LABEL_PX, r.h() + 20.0);
        let x = r.r + 8.0 + tw + 10.0 + LABEL_PX * 0.5;
        text(a, &s, x, 0.5 * (r.t + r.b), Txt::new(LABEL_PX).anchor(H::Center, V::Center).rotated())?;
    }
    Ok(())
}
