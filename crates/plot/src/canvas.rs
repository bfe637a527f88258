//! The SVG writer every figure draws with, in pixel coordinates: rectangles,
//! polylines (solid or dashed), polygons, circles and text, written as SVG
//! elements into a string (see the crate docs for why this is not plotters).

use std::cell::RefCell;
use std::fmt::Write as _;
use std::marker::PhantomData;

use crate::color::Rgb;
use crate::data::LineDash;
use crate::error::PlotError;

/// The drawing surface every figure draws on: the SVG document being written.
pub(crate) struct Area<'a> {
    svg: RefCell<String>,
    _figure: PhantomData<&'a ()>,
}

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

/// Render a figure of `w` x `h` pixels into an SVG string.
pub(crate) fn render(w: u32, h: u32, f: impl FnOnce(&Area<'_>) -> Result<(), PlotError>) -> Result<String, PlotError> {
    if !(120..=20_000).contains(&w) || !(100..=20_000).contains(&h) {
        return Err(PlotError::Invalid(format!("figure size {w}x{h} px outside 120x100 ... 20000x20000")));
    }
    let area = Area {
        svg: RefCell::new(format!(
            "<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" xmlns=\"http://www.w3.org/2000/svg\">\n"
        )),
        _figure: PhantomData,
    };
    fill_rect(&area, 0.0, 0.0, f64::from(w), f64::from(h), Rgb(255, 255, 255))?;
    f(&area)?;
    let mut svg = area.svg.into_inner();
    svg.push_str("</svg>\n");
    Ok(svg)
}

fn p(x: f64, y: f64) -> (i32, i32) {
    (x.round() as i32, y.round() as i32)
}

/// `#RRGGBB`.
fn hex(c: Rgb) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

/// `s` with the five XML special characters escaped.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            other => out.push(other),
        }
    }
    out
}

/// `x,y ` for each point.
fn points(pts: &[(i32, i32)]) -> String {
    pts.iter().fold(String::new(), |mut s, (x, y)| {
        let _ = write!(s, "{x},{y} ");
        s
    })
}

impl Area<'_> {
    /// One element `<name a="v" ...>`: empty (`/>`) without `content`, else
    /// with `content` (escaped) on its own line.
    fn element(&self, name: &str, attrs: &[(&str, &str)], content: Option<&str>) {
        let mut svg = self.svg.borrow_mut();
        svg.push('<');
        svg.push_str(name);
        for (k, v) in attrs {
            let _ = write!(svg, " {k}=\"{}\"", escape(v));
        }
        match content {
            None => svg.push_str("/>\n"),
            Some(c) => {
                let _ = write!(svg, ">\n{}\n</{name}>\n", escape(c));
            }
        }
    }

    /// A rectangle between two corners, filled or outlined (no stroke width: 1 px).
    fn rect(&self, a: (i32, i32), b: (i32, i32), c: Rgb, alpha: f64, filled: bool) {
        if alpha == 0.0 {
            return;
        }
        let (a, b) = ((a.0.min(b.0), a.1.min(b.1)), (a.0.max(b.0), a.1.max(b.1)));
        let (fill, stroke) = if filled { (hex(c), "none".to_string()) } else { ("none".to_string(), hex(c)) };
        self.element(
            "rect",
            &[
                ("x", &a.0.to_string()),
                ("y", &a.1.to_string()),
                ("width", &(b.0 - a.0).to_string()),
                ("height", &(b.1 - a.1).to_string()),
                ("opacity", &alpha.to_string()),
                ("fill", &fill),
                ("stroke", &stroke),
            ],
            None,
        );
    }

    fn path(&self, pts: &[(i32, i32)], c: Rgb, w: u32) {
        let attrs = [
            ("fill", "none"),
            ("opacity", "1"),
            ("stroke", &hex(c)),
            ("stroke-width", &w.to_string()),
            ("points", &points(pts)),
        ];
        self.element("polyline", &attrs, None);
    }

    /// A dashed path as one polyline per dash: dashes of `size` px and gaps of
    /// `spacing` px measured along the path from its first point.
    fn dashed_path(&self, pts: &[(i32, i32)], size: f32, spacing: f32, c: Rgb, w: u32) {
        let to_i = |(x, y): (f32, f32)| (x.round() as i32, y.round() as i32);
        let Some(&first) = pts.first() else { return };
        let mut start = (first.0 as f32, first.1 as f32);
        let (mut dist, mut solid) = (0.0f32, true);
        let mut dash = vec![to_i(start)];
        for &(x, y) in &pts[1..] {
            let end = (x as f32, y as f32);
            while start != end {
                let (dx, dy) = (end.0 - start.0, end.1 - start.1);
                let d = dx.hypot(dy);
                let len = if solid { size } else { spacing };
                let left = len - dist;
                if left < d {
                    let t = left / d;
                    start = (start.0 + dx * t, start.1 + dy * t);
                    dist += left;
                } else {
                    start = end;
                    dist += d;
                }
                if solid {
                    dash.push(to_i(start));
                }
                if len <= dist {
                    if solid {
                        self.path(&dash, c, w);
                        dash.clear();
                    } else {
                        dash.push(to_i(start));
                    }
                    dist = 0.0;
                    solid = !solid;
                }
            }
        }
        if dash.len() > 1 {
            self.path(&dash, c, w);
        }
    }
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
    let (x, y) = p(x, y);
    let anchor = match o.h {
        H::Left => "start",
        H::Center => "middle",
        H::Right => "end",
    };
    let dy = match o.v {
        V::Top => "0.76em",
        V::Center => "0.5ex",
    };
    // the size as plotters wrote it (its fonts were 1.24 times the text size)
    let size = (o.px * 1.24 / 1.24).to_string();
    let (xs, ys, color) = (x.to_string(), y.to_string(), hex(o.color));
    let mut attrs = vec![
        ("x", xs.as_str()),
        ("y", ys.as_str()),
        ("dy", dy),
        ("text-anchor", anchor),
        ("font-family", FONT),
        ("font-size", size.as_str()),
        ("opacity", "1"),
        ("fill", color.as_str()),
    ];
    if o.bold {
        attrs.push(("font-weight", "bold"));
    }
    let rotate = format!("rotate(270, {x}, {y})");
    if o.rotated {
        attrs.push(("transform", rotate.as_str()));
    }
    a.element("text", &attrs, Some(s));
    Ok(())
}

pub(crate) fn fill_rect(a: &Area<'_>, l: f64, t: f64, r: f64, b: f64, c: Rgb) -> Result<(), PlotError> {
    a.rect(p(l, t), p(r, b), c, 1.0, true);
    Ok(())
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
    a.rect(p(l, t), p(r, b), c, alpha, true);
    Ok(())
}

/// An outlined rectangle (1 px: SVG viewers draw `w` as 1 here, as the
/// figures always have).
pub(crate) fn stroke_rect(a: &Area<'_>, l: f64, t: f64, r: f64, b: f64, c: Rgb, _w: u32) -> Result<(), PlotError> {
    a.rect(p(l, t), p(r, b), c, 1.0, false);
    Ok(())
}

pub(crate) fn polyline(a: &Area<'_>, pts: &[(f64, f64)], c: Rgb, w: u32, dash: LineDash) -> Result<(), PlotError> {
    if pts.len() < 2 {
        return Ok(());
    }
    let ip: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| p(x, y)).collect();
    let d = w.max(1) as f32;
    match dash {
        LineDash::Solid => a.path(&ip, c, w),
        LineDash::Dashed => a.dashed_path(&ip, 4.0 * d + 2.0, 2.0 * d + 2.0, c, w),
        LineDash::Dotted => a.dashed_path(&ip, d, 2.0 * d + 1.0, c, w),
    }
    Ok(())
}

pub(crate) fn polygon(a: &Area<'_>, pts: &[(f64, f64)], c: Rgb) -> Result<(), PlotError> {
    let ip: Vec<(i32, i32)> = pts.iter().map(|&(x, y)| p(x, y)).collect();
    a.element("polygon", &[("opacity", "1"), ("fill", &hex(c)), ("points", &points(&ip))], None);
    Ok(())
}

pub(crate) fn circle(a: &Area<'_>, x: f64, y: f64, r: f64, c: Rgb, filled: bool, w: u32) -> Result<(), PlotError> {
    let (cx, cy) = p(x, y);
    let (fill, stroke, w) = if filled { (hex(c), "none".to_string(), 1) } else { ("none".to_string(), hex(c), w) };
    let attrs = [
        ("cx", cx.to_string()),
        ("cy", cy.to_string()),
        ("r", (r.round().max(1.0) as u32).to_string()),
        ("opacity", "1".to_string()),
        ("fill", fill),
        ("stroke", stroke),
        ("stroke-width", w.to_string()),
    ];
    let attrs: Vec<(&str, &str)> = attrs.iter().map(|(k, v)| (*k, v.as_str())).collect();
    a.element("circle", &attrs, None);
    Ok(())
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
