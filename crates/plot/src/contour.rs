//! Contour lines (marching squares on a rectilinear grid) with a vector field.

use std::collections::HashMap;

use crate::axes::{self, plan, Aspect, Axes, AxisText, Rect};
use crate::canvas::{self, render, text, text_width, Area, Txt, H, TICK_PX, V};
use crate::color::{ColorMap, Rgb};
use crate::data::{Curve, Field2, LineDash, VectorField};
use crate::error::PlotError;
use crate::heatmap::{check_overlays, domain, draw_cells, draw_title, overlay_entries, title_space, Side, SIDE_GAP};
use crate::legend::{draw_arrow, Entry, Swatch};
use crate::ticks::{fmt_tick, ticks};

/// Polylines in data coordinates.
type Polylines = Vec<Vec<(f64, f64)>>;

/// Style of [`contour_with_vectors`].
#[derive(Clone, Debug, PartialEq)]
pub struct ContourStyle {
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// One colour for all contour lines; `None` colours them by level with `colormap`.
    pub line_color: Option<Rgb>,
    /// Colour map for contour lines by level.
    pub colormap: ColorMap,
    /// Write the level on each sufficiently long contour line.
    pub label_levels: bool,
    /// Arrow colour.
    pub arrow_color: Rgb,
    /// About this many arrows along each axis (the vector grid is subsampled).
    pub arrows_per_axis: usize,
    /// Draw every arrow with the same length (direction only); otherwise lengths are
    /// proportional to the magnitude, the longest filling one subsampled cell.
    pub normalize_arrows: bool,
    /// Shade cells touching infinite values in light grey.
    pub shade_infinite: bool,
    /// Legend text for shaded infinite cells.
    pub infinite_label: String,
    /// Curves drawn over the contours.
    pub overlays: Vec<Curve>,
    /// Equal scales on both axes.
    pub equal_aspect: bool,
}

impl Default for ContourStyle {
    fn default() -> Self {
        ContourStyle {
            width: 820,
            height: 600,
            line_color: None,
            colormap: ColorMap::Viridis,
            label_levels: true,
            arrow_color: Rgb(70, 70, 70),
            arrows_per_axis: 18,
            normalize_arrows: true,
            shade_infinite: true,
            infinite_label: "unreachable (J = inf)".into(),
            overlays: Vec::new(),
            equal_aspect: false,
        }
    }
}

/// Contour lines of `field` at `level`: polylines in data coordinates (closed ones end
/// where they start). Marching squares on the grid nodes with linear interpolation along
/// cell edges; saddles are resolved by the cell-centre mean; cells with an infinite corner
/// are skipped. A grid with a single row or column has no contours.
pub fn contour_lines(field: &Field2, level: f64) -> Result<Vec<Vec<(f64, f64)>>, PlotError> {
    field.validate()?;
    if !level.is_finite() {
        return Err(PlotError::Invalid(format!("contour level {level} must be finite")));
    }
    Ok(march(field, level))
}

fn march(f: &Field2, level: f64) -> Vec<Vec<(f64, f64)>> {
    let (nx, ny) = (f.x.len(), f.y.len());
    if nx < 2 || ny < 2 {
        return Vec::new();
    }
    let nh = ny * (nx - 1);
    let hid = |i: usize, j: usize| j * (nx - 1) + i;
    let vid = |i: usize, j: usize| nh + j * nx + i;
    let point = |id: usize| -> (f64, f64) {
        let (i0, j0, i1, j1) = if id < nh {
            let (j, i) = (id / (nx - 1), id % (nx - 1));
            (i, j, i + 1, j)
        } else {
            let k = id - nh;
            let (j, i) = (k / nx, k % nx);
            (i, j, i, j + 1)
        };
        let (v0, v1) = (f.at(i0, j0), f.at(i1, j1));
        let t = if v1 != v0 { ((level - v0) / (v1 - v0)).clamp(0.0, 1.0) } else { 0.5 };
        (f.x[i0] + t * (f.x[i1] - f.x[i0]), f.y[j0] + t * (f.y[j1] - f.y[j0]))
    };
    let mut segs: Vec<(usize, usize)> = Vec::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let v = [f.at(i, j), f.at(i + 1, j), f.at(i + 1, j + 1), f.at(i, j + 1)];
            if v.iter().any(|a| !a.is_finite()) {
                continue;
            }
            let b = v.map(|a| a >= level);
            let e = [hid(i, j), vid(i + 1, j), hid(i, j + 1), vid(i, j)];
            let crossed: Vec<usize> = [(0, b[0] != b[1]), (1, b[1] != b[2]), (2, b[2] != b[3]), (3, b[3] != b[0])]
                .iter()
                .filter(|c| c.1)
                .map(|c| e[c.0])
                .collect();
            match crossed.len() {
                2 => segs.push((crossed[0], crossed[1])),
                4 => {
                    let centre_above = v.iter().sum::<f64>() / 4.0 >= level;
                    if b[0] == centre_above {
                        segs.push((e[0], e[1]));
                        segs.push((e[2], e[3]));
                    } else {
                        segs.push((e[3], e[0]));
                        segs.push((e[1], e[2]));
                    }
                }
                _ => {}
            }
        }
    }
    let mut at_edge: HashMap<usize, Vec<usize>> = HashMap::new();
    for (k, &(p, q)) in segs.iter().enumerate() {
        at_edge.entry(p).or_default().push(k);
        at_edge.entry(q).or_default().push(k);
    }
    let mut used = vec![false; segs.len()];
    let mut out = Vec::new();
    for s in 0..segs.len() {
        if used[s] {
            continue;
        }
        used[s] = true;
        let mut chain = std::collections::VecDeque::from([segs[s].0, segs[s].1]);
        for forward in [true, false] {
            loop {
                let end = if forward { *chain.back().unwrap_or(&0) } else { *chain.front().unwrap_or(&0) };
                let next = at_edge.get(&end).and_then(|ks| ks.iter().copied().find(|&k| !used[k]));
                let Some(k) = next else { break };
                used[k] = true;
                let other = if segs[k].0 == end { segs[k].1 } else { segs[k].0 };
                if forward {
                    chain.push_back(other);
                } else {
                    chain.push_front(other);
                }
            }
        }
        out.push(chain.into_iter().map(point).collect());
    }
    out
}

/// Contour lines of `field` at `levels` (empty: about ten nice levels over the finite
/// range), each labelled with its level, plus arrows of `vectors` (e.g.
/// [`VectorField::negative_gradient`]) on a subsampled grid, plus overlay curves. Cells
/// touching infinity carry no contour and are shaded grey.
pub fn contour_with_vectors(
    field: &Field2,
    levels: &[f64],
    vectors: Option<&VectorField>,
    style: &ContourStyle,
) -> Result<String, PlotError> {
    field.validate()?;
    check_overlays(&style.overlays)?;
    if let Some(vf) = vectors {
        vf.validate()?;
    }
    if let Some(i) = levels.iter().position(|l| !l.is_finite()) {
        return Err(PlotError::Invalid(format!("contour level {} (index {i}) must be finite", levels[i])));
    }
    let levels = contour_levels(field, levels);
    let level_step = levels.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let fmt_level = |l: f64| {
        if level_step.is_finite() && (l / level_step - (l / level_step).round()).abs() < 1e-6 {
            fmt_tick(l, level_step)
        } else {
            crate::ticks::fmt_value(l)
        }
    };
    let (lmin, lmax) = (levels.first().copied().unwrap_or(0.0), levels.last().copied().unwrap_or(1.0));
    let level_color = |l: f64| match style.line_color {
        Some(c) => c,
        None => {
            let t = if lmax > lmin { (l - lmin) / (lmax - lmin) } else { 0.5 };
            style.colormap.sample(0.02 + 0.8 * t)
        }
    };
    let lines: Vec<(f64, Polylines)> = levels.iter().map(|&l| (l, march(field, l))).collect();

    let has_inf = field.values.iter().any(|v| v.is_infinite());
    let shade = Rgb::UNREACHABLE.lighten(0.35);
    let mut entries = Vec::new();
    if !levels.is_empty() {
        let what = if field.value_label.is_empty() { "field".to_string() } else { field.value_label.clone() };
        entries.push(Entry::new(
            Swatch::Line(level_color(0.5 * (lmin + lmax)), LineDash::Solid, 2),
            format!("contours of {what}"),
        ));
    }
    if let Some(vf) = vectors {
        if !vf.label.is_empty() {
            entries.push(Entry::new(Swatch::Arrow(style.arrow_color), vf.label.clone()));
        }
    }
    if has_inf && style.shade_infinite {
        entries.push(Entry::new(Swatch::Fill(shade), style.infinite_label.clone()));
    }
    entries.extend(overlay_entries(&style.overlays));
    let side = Side { bar: None, entries };
    let (w, h) = (style.width as f64, style.height as f64);
    render(style.width, style.height, |a| {
        draw_title(a, &field.title, w)?;
        let top = title_space(&field.title);
        let labels = AxisText { x_label: &field.x_label, y_label: &field.y_label };
        let aspect = if style.equal_aspect { Aspect::EqualShrink } else { Aspect::Free };
        let ax =
            plan(Rect::new(0.0, 0.0, w, h), top, side.width(h), domain(&field.x), domain(&field.y), &labels, aspect)?;
        if has_inf && style.shade_infinite {
            // a node-centred cell is grey when its value is infinite
            draw_cells(a, &ax, &field.x, &field.y, &|k| {
                if field.values[k].is_infinite() {
                    shade
                } else {
                    Rgb::WHITE
                }
            })?;
        }
        axes::draw_grid(a, &ax)?;
        // contour lines
        let to_px = |pts: &[(f64, f64)]| pts.iter().map(|&(x, y)| ax.px(x, y)).collect::<Vec<_>>();
        for (l, polys) in &lines {
            for poly in polys {
                canvas::polyline(a, &to_px(poly), level_color(*l), 2, LineDash::Solid)?;
            }
        }
        if let Some(vf) = vectors {
            draw_vectors(a, &ax, vf, style)?;
        }
        axes::draw_overlays(a, &ax, &style.overlays)?;
        if style.label_levels {
            draw_level_labels(a, &ax, &lines, &fmt_level)?;
        }
        axes::draw_axes(a, &ax, &labels)?;
        side.draw(a, ax.rect.r + SIDE_GAP, ax.rect.t, ax.rect.b)
    })
}

/// The contour levels: `given` sorted without repeats, or about ten nice
/// levels inside the finite range of `field`.
fn contour_levels(field: &Field2, given: &[f64]) -> Vec<f64> {
    let mut levels: Vec<f64> = if given.is_empty() {
        match field.finite_range() {
            Some((lo, hi)) if hi > lo => ticks(lo, hi, 10).0.into_iter().filter(|&l| l > lo && l < hi).collect(),
            _ => Vec::new(),
        }
    } else {
        given.to_vec()
    };
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    levels
}

/// Arrows of `vf` on a grid subsampled to about `style.arrows_per_axis` per axis, centred
/// on their nodes, scaled to the longest (or all one length).
fn draw_vectors(a: &Area<'_>, ax: &Axes, vf: &VectorField, style: &ContourStyle) -> Result<(), PlotError> {
    let per = style.arrows_per_axis.max(1);
    let (nx, ny) = (vf.x.len(), vf.y.len());
    let (sx, sy) = (nx.div_ceil(per).max(1), ny.div_ceil(per).max(1));
    let cell_px = (ax.rect.w() / (nx as f64 / sx as f64)).min(ax.rect.h() / (ny as f64 / sy as f64));
    let len = (0.75 * cell_px).clamp(4.0, 40.0);
    let (kx, ky) = ax.scale();
    let mut picks = Vec::new();
    let mut maxmag = 0.0f64;
    for iy in (sy / 2..ny).step_by(sy) {
        for ix in (sx / 2..nx).step_by(sx) {
            let k = iy * nx + ix;
            let (u, v) = (vf.u[k] * kx, -vf.v[k] * ky);
            let m = (u * u + v * v).sqrt();
            if !m.is_finite() || m == 0.0 {
                continue;
            }
            let (x, y) = (vf.x[ix], vf.y[iy]);
            if x < ax.x.0 || x > ax.x.1 || y < ax.y.0 || y > ax.y.1 {
                continue;
            }
            maxmag = maxmag.max(m);
            picks.push((ax.px(x, y), u / m, v / m, m));
        }
    }
    for ((cx, cy), ux, uy, m) in picks {
        let l = if style.normalize_arrows { len } else { len * m / maxmag };
        if l < 2.0 {
            continue;
        }
        draw_arrow(
            a,
            (cx - ux * l / 2.0, cy - uy * l / 2.0),
            (cx + ux * l / 2.0, cy + uy * l / 2.0),
            style.arrow_color,
            1,
        )?;
    }
    Ok(())
}

/// The level of each contour line written on a white box at its straightest spot, the boxes
/// avoiding each other and the frame.
fn draw_level_labels(
    a: &Area<'_>,
    ax: &Axes,
    lines: &[(f64, Polylines)],
    fmt_level: &dyn Fn(f64) -> String,
) -> Result<(), PlotError> {
    let to_px = |pts: &[(f64, f64)]| pts.iter().map(|&(x, y)| ax.px(x, y)).collect::<Vec<_>>();
    let mut placed: Vec<Rect> = Vec::new();
    for (l, polys) in lines {
        let s = fmt_level(*l);
        let (tw, th) = (text_width(&s, TICK_PX) + 6.0, TICK_PX + 4.0);
        for poly in polys {
            let px = to_px(poly);
            let cum: Vec<f64> = std::iter::once(0.0)
                .chain(px.windows(2).scan(0.0, |acc, w| {
                    *acc += ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt();
                    Some(*acc)
                }))
                .collect();
            let total = *cum.last().unwrap_or(&0.0);
            if total < 2.5 * tw {
                continue;
            }
            let at = |target: f64| {
                let target = target.rem_euclid(total);
                let i = cum.partition_point(|&c| c < target).clamp(1, px.len() - 1);
                let seg = cum[i] - cum[i - 1];
                let t = if seg > 0.0 { (target - cum[i - 1]) / seg } else { 0.0 };
                (px[i - 1].0 + t * (px[i].0 - px[i - 1].0), px[i - 1].1 + t * (px[i].1 - px[i - 1].1))
            };
            let closed = poly.first() == poly.last();
            // candidate spots, straightest first (labels on cusps look wrong)
            let mut cands: Vec<(f64, f64)> = (1..20)
                .map(|k| total * k as f64 / 20.0)
                .filter(|&c| closed || (c > tw && c < total - tw))
                .map(|c| {
                    let (p, q) = (at(c - tw), at(c + tw));
                    let chord = ((q.0 - p.0).powi(2) + (q.1 - p.1).powi(2)).sqrt() / (2.0 * tw);
                    (c, chord - 0.02 * ((c / total - 0.5).abs()))
                })
                .filter(|&(_, straight)| straight > 0.85)
                .collect();
            cands.sort_by(|p, q| q.1.total_cmp(&p.1));
            for (c, _) in cands {
                let (x, y) = at(c);
                let r = Rect::new(x - tw / 2.0, y - th / 2.0, x + tw / 2.0, y + th / 2.0);
                let inside = r.l > ax.rect.l && r.r < ax.rect.r && r.t > ax.rect.t && r.b < ax.rect.b;
                if inside && !placed.iter().any(|p| p.overlaps(&r)) {
                    canvas::fill_rect_alpha(a, r.l, r.t, r.r, r.b, Rgb::WHITE, 0.85)?;
                    text(a, &s, x, y, Txt::new(TICK_PX).anchor(H::Center, V::Center).color(Rgb(20, 20, 20)))?;
                    placed.push(r);
                    break;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_contour_is_closed() {
        let xs: Vec<f64> = (0..21).map(|i| -1.0 + 0.1 * i as f64).collect();
        let f = Field2::from_fn(xs.clone(), xs, |x, y| (x * x + y * y).sqrt());
        let lines = contour_lines(&f, 0.5).unwrap();
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.first(), l.last());
        for &(x, y) in l {
            assert!(((x * x + y * y).sqrt() - 0.5).abs() < 0.02);
        }
    }
}
