//! Plot-area layout, axes with ticks, and clipping.

use crate::canvas::{self, text, text_width, Area, Txt, H, INK, LABEL_PX, TICK_PX, V};
use crate::color::Rgb;
use crate::data::Curve;
use crate::error::PlotError;
use crate::ticks::{fmt_tick, ticks};

/// A pixel rectangle.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rect {
    pub l: f64,
    pub t: f64,
    pub r: f64,
    pub b: f64,
}

impl Rect {
    pub fn new(l: f64, t: f64, r: f64, b: f64) -> Rect {
        Rect { l, t, r, b }
    }
    pub fn w(&self) -> f64 {
        self.r - self.l
    }
    pub fn h(&self) -> f64 {
        self.b - self.t
    }
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.l < o.r && o.l < self.r && self.t < o.b && o.t < self.b
    }
}

/// How to treat the aspect ratio.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Aspect {
    /// Fill the space.
    Free,
    /// Equal scales by shrinking the plot rectangle (ranges stay).
    EqualShrink,
    /// Equal scales by widening one data range (rectangle stays).
    EqualExpand,
}

/// Axis texts and whether tick labels are shown.
pub(crate) struct AxisText<'s> {
    pub x_label: &'s str,
    pub y_label: &'s str,
}

/// A laid-out plot: pixel rectangle, data ranges and ticks.
#[derive(Clone, Debug)]
pub(crate) struct Axes {
    pub rect: Rect,
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub xt: Vec<f64>,
    pub xstep: f64,
    pub yt: Vec<f64>,
    pub ystep: f64,
}

impl Axes {
    /// Data to pixel.
    pub fn px(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.rect.l + (x - self.x.0) / (self.x.1 - self.x.0) * self.rect.w(),
            self.rect.b - (y - self.y.0) / (self.y.1 - self.y.0) * self.rect.h(),
        )
    }
    /// Pixels per data unit along x and y.
    pub fn scale(&self) -> (f64, f64) {
        (self.rect.w() / (self.x.1 - self.x.0), self.rect.h() / (self.y.1 - self.y.0))
    }
}

/// Make a degenerate range usable.
pub(crate) fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo > 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        (lo, hi)
    } else {
        let d = (lo.abs() * 0.05).max(0.5);
        (lo - d, hi + d)
    }
}

/// Ticks for a pixel length, thinned until the labels do not collide.
fn axis_ticks(lo: f64, hi: f64, len_px: f64, horizontal: bool) -> (Vec<f64>, f64) {
    let mut target = if horizontal { (len_px / 70.0).floor() } else { (len_px / 45.0).floor() }.max(2.0) as usize;
    loop {
        let (t, step) = ticks(lo, hi, target);
        let step_px = len_px * step / (hi - lo);
        let need = if horizontal {
            t.iter().map(|&v| text_width(&fmt_tick(v, step), TICK_PX)).fold(0.0, f64::max) + 10.0
        } else {
            TICK_PX * 1.6
        };
        if step_px >= need || target <= 1 {
            return (t, step);
        }
        target -= 1;
    }
}

fn max_label_w(t: &[f64], step: f64) -> f64 {
    t.iter().map(|&v| text_width(&fmt_tick(v, step), TICK_PX)).fold(0.0, f64::max)
}

/// Lay out a plot inside `bounds`: `top` pixels are reserved above (title), `right` to the
/// right (colour bar / legend column).
pub(crate) fn plan(
    bounds: Rect,
    top: f64,
    right: f64,
    x: (f64, f64),
    y: (f64, f64),
    labels: &AxisText<'_>,
    aspect: Aspect,
) -> Result<Axes, PlotError> {
    let (mut x, mut y) = (widen(x.0, x.1), widen(y.0, y.1));
    let t = bounds.t + top;
    let b = bounds.b - 8.0 - (TICK_PX + 9.0) - if labels.x_label.is_empty() { 0.0 } else { LABEL_PX + 10.0 };
    let mut axes = None;
    let mut min_tick_w = 0.0f64;
    for _ in 0..4 {
        let (yt, ystep) = axis_ticks(y.0, y.1, b - t, false);
        let used_w = max_label_w(&yt, ystep).max(min_tick_w);
        let l = bounds.l + 8.0 + if labels.y_label.is_empty() { 0.0 } else { LABEL_PX + 10.0 } + used_w + 9.0;
        let (xt0, xstep0) = axis_ticks(x.0, x.1, (bounds.r - right - l).max(10.0), true);
        let last_half = xt0.last().map(|&v| text_width(&fmt_tick(v, xstep0), TICK_PX) / 2.0).unwrap_or(0.0);
        let r = bounds.r - right - (last_half + 4.0).max(if right > 0.0 { 4.0 } else { 14.0 });
        if r - l < 20.0 || b - t < 20.0 {
            return Err(PlotError::Invalid("figure too small for its labels".into()));
        }
        let mut rect = Rect::new(l, t, r, b);
        match aspect {
            Aspect::Free => {}
            Aspect::EqualShrink => {
                let k = (rect.w() / (x.1 - x.0)).min(rect.h() / (y.1 - y.0));
                let (w, h) = (k * (x.1 - x.0), k * (y.1 - y.0));
                let cx = 0.5 * (rect.l + rect.r);
                rect = Rect::new(cx - w / 2.0, rect.t, cx + w / 2.0, rect.t + h);
            }
            Aspect::EqualExpand => {
                let (kx, ky) = (rect.w() / (x.1 - x.0), rect.h() / (y.1 - y.0));
                if kx > ky * (1.0 + 1e-9) {
                    let half = 0.5 * rect.w() / ky;
                    let c = 0.5 * (x.0 + x.1);
                    x = (c - half, c + half);
                } else if ky > kx * (1.0 + 1e-9) {
                    let half = 0.5 * rect.h() / kx;
                    let c = 0.5 * (y.0 + y.1);
                    y = (c - half, c + half);
                }
            }
        }
        let (xt, xstep) = axis_ticks(x.0, x.1, rect.w(), true);
        let (yt, ystep) = axis_ticks(y.0, y.1, rect.h(), false);
        let new_w = max_label_w(&yt, ystep);
        let stable = new_w <= used_w + 0.5;
        min_tick_w = min_tick_w.max(new_w);
        axes = Some(Axes { rect, x, y, xt, xstep, yt, ystep });
        if stable {
            break;
        }
    }
    axes.ok_or_else(|| PlotError::Invalid("layout failed".into()))
}

/// Light grid lines at the ticks.
pub(crate) fn draw_grid(a: &Area<'_>, ax: &Axes) -> Result<(), PlotError> {
    let c = Rgb(228, 228, 228);
    for &v in &ax.xt {
        let (px, _) = ax.px(v, ax.y.0);
        canvas::polyline(a, &[(px, ax.rect.t), (px, ax.rect.b)], c, 1, Default::default())?;
    }
    for &v in &ax.yt {
        let (_, py) = ax.px(ax.x.0, v);
        canvas::polyline(a, &[(ax.rect.l, py), (ax.rect.r, py)], c, 1, Default::default())?;
    }
    Ok(())
}

/// Frame, outward ticks, tick labels and axis labels.
pub(crate) fn draw_axes(a: &Area<'_>, ax: &Axes, labels: &AxisText<'_>) -> Result<(), PlotError> {
    let r = ax.rect;
    canvas::stroke_rect(a, r.l, r.t, r.r, r.b, INK, 1)?;
    let mut widest = 0.0f64;
    for &v in &ax.xt {
        let (px, _) = ax.px(v, ax.y.0);
        canvas::polyline(a, &[(px, r.b), (px, r.b + 5.0)], INK, 1, Default::default())?;
        text(a, &fmt_tick(v, ax.xstep), px, r.b + 8.0, Txt::new(TICK_PX).anchor(H::Center, V::Top))?;
    }
    for &v in &ax.yt {
        let (_, py) = ax.px(ax.x.0, v);
        let s = fmt_tick(v, ax.ystep);
        widest = widest.max(text_width(&s, TICK_PX));
        canvas::polyline(a, &[(r.l - 5.0, py), (r.l, py)], INK, 1, Default::default())?;
        text(a, &s, r.l - 8.0, py, Txt::new(TICK_PX).anchor(H::Right, V::Center))?;
    }
    if !labels.x_label.is_empty() {
        let s = canvas::fit_text(labels.x_label, LABEL_PX, r.w() + 60.0);
        text(a, &s, 0.5 * (r.l + r.r), r.b + 8.0 + TICK_PX + 9.0, Txt::new(LABEL_PX).anchor(H::Center, V::Top))?;
    }
    if !labels.y_label.is_empty() {
        let s = canvas::fit_text(labels.y_label, LABEL_PX, r.h() + 40.0);
        let x = r.l - 8.0 - widest - 9.0 - LABEL_PX * 0.5;
        text(a, &s, x, 0.5 * (r.t + r.b), Txt::new(LABEL_PX).anchor(H::Center, V::Center).rotated())?;
    }
    Ok(())
}

/// Clip a polyline (non-finite points split it) to a data rectangle.
pub(crate) fn clip_polyline(pts: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    for w in pts.windows(2) {
        let (p0, p1) = (w[0], w[1]);
        if !finite(&p0) || !finite(&p1) {
            if cur.len() >= 2 {
                out.push(std::mem::take(&mut cur));
            }
            cur.clear();
            continue;
        }
        match clip_segment(p0, p1, x, y) {
            Some((a, b, a_clipped, b_clipped)) => {
                if cur.is_empty() || a_clipped {
                    if cur.len() >= 2 {
                        out.push(std::mem::take(&mut cur));
                    }
                    cur = vec![a];
                }
                cur.push(b);
                if b_clipped {
                    out.push(std::mem::take(&mut cur));
                }
            }
            None => {
                if cur.len() >= 2 {
                    out.push(std::mem::take(&mut cur));
                }
                cur.clear();
            }
        }
    }
    if cur.len() >= 2 {
        out.push(cur);
    }
    out
}

/// A clipped segment: its ends and whether each end was moved.
type ClippedSegment = ((f64, f64), (f64, f64), bool, bool);

/// Liang-Barsky; returns the clipped segment and whether each end was moved.
fn clip_segment(p0: (f64, f64), p1: (f64, f64), x: (f64, f64), y: (f64, f64)) -> Option<ClippedSegment> {
    let (dx, dy) = (p1.0 - p0.0, p1.1 - p0.1);
    let mut t0 = 0.0f64;
    let mut t1 = 1.0f64;
    for (pp, q) in [(-dx, p0.0 - x.0), (dx, x.1 - p0.0), (-dy, p0.1 - y.0), (dy, y.1 - p0.1)] {
        if pp == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let r = q / pp;
            if pp < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| (p0.0 + t * dx, p0.1 + t * dy);
    Some((at(t0), at(t1), t0 > 0.0, t1 < 1.0))
}

/// Draw overlay curves, clipped to the axes.
pub(crate) fn draw_overlays(a: &Area<'_>, ax: &Axes, curves: &[Curve]) -> Result<(), PlotError> {
    for c in curves {
        for piece in clip_polyline(&c.points, ax.x, ax.y) {
            let px: Vec<(f64, f64)> = piece.iter().map(|&(x, y)| ax.px(x, y)).collect();
            canvas::polyline(a, &px, c.color, c.width, c.dash)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping() {
        let pieces = clip_polyline(&[(-2.0, 0.0), (0.0, 0.0), (2.0, 0.0)], (-1.0, 1.0), (-1.0, 1.0));
        assert_eq!(pieces, vec![vec![(-1.0, 0.0), (0.0, 0.0), (1.0, 0.0)]]);
        let pieces =
            clip_polyline(&[(0.0, 0.0), (f64::INFINITY, 0.0), (0.5, 0.5), (0.6, 0.6)], (-1.0, 1.0), (-1.0, 1.0));
        assert_eq!(pieces.len(), 1);
        assert!(clip_polyline(&[(5.0, 5.0), (6.0, 6.0)], (-1.0, 1.0), (-1.0, 1.0)).is_empty());
    }
}
