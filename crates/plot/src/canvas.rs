//! Thin drawing layer over plotters' SVG backend, in pixel coordinates.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;

use crate::color::Rgb;
use crate::data::LineDash;
use crate::error::PlotError;

/// The drawing surface every figure draws on.
pub(crate) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Font stack written into the SVG.
pub(crate) const FONT: &str = "DejaVu Sans, Helvetica, Arial, sans-serif";
/// Figure title size (px).
pub(crate) const TITLE_PX: f64 = 17.0;
/// Axis label size.
pub(crate) const LABEL_PX: f64 = 14.0;
/// Tick label size.
pub(crate) const TICK_PX: f64 = 12.0;
/// Legend text size.
pub(crate) const LEGEND_PX: f64 = 12.0;
/// Dark grey for frames and text.
pub(crate) const INK: Rgb = Rgb(34, 34, 34);

pub(crate) fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

/// Render a figure of `w` x `h` pixels into an SVG string.
pub(crate) fn render(w: u32, h: u32, f: impl FnOnce(&Area<'_>) -> Result<(), PlotError>) -> Result<String, PlotError> {
    if !(120..=20_000).contains(&w) || !(100..=20_000).contains(&h) {
        return Err(PlotError::Invalid(format!("figure size {w}x{h} px outside 120x100 ... 20000x20000")));
    }
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        f(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(buf)
}

fn p(x: f64, y: f64) -> (i32, i32) {
    (x.round() as i32, y.round() as i32)
}

/// Estimated advance width of `s` at `px` (DejaVu Sans metrics, slightly generous).
pub(crate) fn text_width(s: &str, px: f64) -> f64 {
    s.chars()
        .map(|c| match c {
            'i' | 'l' | 'j' | '.' | ',' | ':' | ';' | '|' | '!' | '\'' | 'I' => 0.30,
            'f' | 't' | 'r' | ' ' | '(' | ')' | '[' | ']' | '/' => 0.40,
            'm' | 'w' | 'M' | 'W' => 0.95,
            '\u{2212}' | '=' | '+' | '<' | '>' | '\u{2207}' | '\u{0394}' => 0.84,
            'A'..='Z' => 0.72,
            '0'..='9' => 0.64,
            '\u{2080}'..='\u{2089}' => 0.42,
            _ => 0.62,
        })
        .sum::<f64>()
        * px
}

/// Horizontal text anchor.
#[derive(Clone, Copy)]
pub(crate) enum H {
    Left,
    Center,
    Right,
}

/// Vertical text anchor.
#[derive(Clone, Copy)]
pub(crate) enum V {
    Top,
    Center,
}

/// Text options.
#[derive(Clone, Copy)]
pub(crate) struct Txt {
    pub px: f64,
    pub color: Rgb,
    pub h: H,
    pub v: V,
    pub rotated: bool,
    pub bold: bool,
}

impl Txt {
    pub fn new(px: f64) -> Txt {
        Txt { px, color: INK, h: H::Left, v: V::Center, rotated: false, bold: false }
    }
    pub fn anchor(mut self, h: H, v: V) -> Txt {
        self.h = h;
        self.v = v;
        self
    }
    pub fn rotated(mut self) -> Txt {
        self.rotated = true;
        self
    }
    pub fn bold(mut self) -> Txt {
        self.bold = true;
        self
    }
    pub fn color(mut self, c: Rgb) -> Txt {
        self.color = c;
        self
    }
}

pub(crate) fn text(a: &Area<'_>, s: &str, x: f64, y: f64, o: Txt) -> Result<(), PlotError> {
    if s.is_empty() {
        return Ok(());
    }
    let color = o.color.to_plotters();
    let font = if o.bold { (FONT, o.px * 1.24, FontStyle::Bold).into_font() } else { (FONT, o.px * 1.24).into_font() };
    let h = match o.h {
        H::Left => HPos::Left,
        H::Center => HPos::Center,
        H::Right => HPos::Right,
    };
    let v = match o.v {
        V::Top => VPos::Top,
        V::Center => VPos::Center,
    };
    let mut style = TextStyle::from(font).color(&color).pos(Pos::new(h, v));
    if o.rotated {
        style = style.transform(FontTransform::Rotate270);
    }
    a.draw(&Text::new(s.to_string(), p(x, y), style)).map_err(draw_err)
}

pub(crate) fn fill_rect(a: &Area<'_>, l: f64, t: f64, r: f64, b: f64, c: Rgb) -> Result<(), PlotError> {
    a.draw(&Rectangle::new([p(l, t), p(r, b)], c.to_plotters().filled())).map_err(draw_err)
}

pub(crate) fn fill_rect_alpha(
    a: &Area<'_>,
    l: f64,
    t: f64,
    r: f64,
    b: f64,
    c: Rgb,
    alpha: f64,
) -> Result<(), PlotError> {
    a.draw(&Rectangle::new([p(l, t), p(r, b)], c.to_plotters().mix(alpha).filled())).map_err(draw_err)
}

pub(crate) fn stroke_rect(a: &Area<'_>, l: f64, t: f64, r: f64, b: f64, c: Rgb, w: u32) -> Result<(), PlotError> {
    a.draw(&Rectangle::new([p(l, t), p(r, b)], c.to_plotters().stroke_width(w))).map_err(draw_err)
}

pub(crate) fn polyline(a: &Area<'_>, pts: &[(f64, f64)], c: Rgb, w: u32, dash: LineDash) -> Result<(), PlotError> {
    if pts.len() < 2 {
        return Ok(());
    }
    let ip: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| p(x, y)).collect();
    let style = c.to_plotters().stroke_width(w);
    let w = w.max(1) as i32;
    match dash {
        LineDash::Solid => a.draw(&PathElement::new(ip, style)).map_err(draw_err),
        LineDash::Dashed => a.draw(&DashedPathElement::new(ip, 4 * w + 2, 2 * w + 2, style)).map_err(draw_err),
        LineDash::Dotted => a.draw(&DashedPathElement::new(ip, w, 2 * w + 1, style)).map_err(draw_err),
    }
}

pub(crate) fn polygon(a: &Area<'_>, pts: &[(f64, f64)], c: Rgb) -> Result<(), PlotError> {
    let ip: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| p(x, y)).collect();
    a.draw(&Polygon::new(ip, c.to_plotters().filled())).map_err(draw_err)
}

pub(crate) fn circle(a: &Area<'_>, x: f64, y: f64, r: f64, c: Rgb, filled: bool, w: u32) -> Result<(), PlotError> {
    let style = if filled { c.to_plotters().filled() } else { c.to_plotters().stroke_width(w) };
    a.draw(&Circle::new(p(x, y), r.round().max(1.0) as i32, style)).map_err(draw_err)
}

/// Title centred at `cx`, shrunk (down to 11 px) or truncated to fit `max_w`.
pub(crate) fn title(a: &Area<'_>, s: &str, cx: f64, top: f64, px: f64, max_w: f64) -> Result<(), PlotError> {
    let mut px = px;
    while px > 11.0 && text_width(s, px) > max_w {
        px -= 1.0;
    }
    let s = fit_text(s, px, max_w);
    text(a, &s, cx, top, Txt::new(px).anchor(H::Center, V::Top).bold())
}

/// Truncate `s` with an ellipsis so that it fits `max_w` at `px`.
pub(crate) fn fit_text(s: &str, px: f64, max_w: f64) -> String {
    if text_width(s, px) <= max_w {
        return s.to_string();
    }
    let mut out: String = s.to_string();
    while !out.is_empty() && text_width(&out, px) + text_width("\u{2026}", px) > max_w {
        out.pop();
    }
    out.push('\u{2026}');
    out
}

/// Greedy word wrap of `s` to lines no wider than `max_w`.
pub(crate) fn wrap(s: &str, px: f64, max_w: f64) -> Vec<String> {
    let mut lines = Vec::new();
    let mut cur = String::new();
    for word in s.split(' ') {
        let cand = if cur.is_empty() { word.to_string() } else { format!("{cur} {word}") };
        if text_width(&cand, px) <= max_w || cur.is_empty() {
            cur = cand;
        } else {
            lines.push(std::mem::take(&mut cur));
            cur = word.to_string();
        }
    }
    if !cur.is_empty() || lines.is_empty() {
        lines.push(cur);
    }
    lines.into_iter().map(|l| fit_text(&l, px, max_w)).collect()
}
