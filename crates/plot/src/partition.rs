//! Categorical maps (which trim the policy uses where).

use crate::axes::{self, plan, Aspect, AxisText, Rect};
use crate::canvas::render;
use crate::color::{category, Rgb};
use crate::data::{CategoryField2, Curve};
use crate::error::PlotError;
use crate::heatmap::{check_overlays, domain, draw_cells, draw_title, overlay_entries, title_space, Side, SIDE_GAP};
use crate::legend::{Entry, Swatch};

/// Style of [`partition_map`].
#[derive(Clone, Debug, PartialEq)]
pub struct PartitionStyle {
    /// Figure width in pixels.
    pub width: u32,
    /// Figure height in pixels.
    pub height: u32,
    /// Colours per category index; `None` (or too few) uses a 14-colour palette.
    pub colors: Option<Vec<Rgb>>,
    /// Colour of cells without a category.
    pub none_color: Rgb,
    /// Legend text for cells without a category (shown only when there are any).
    pub none_label: String,
    /// List only the categories that occur (otherwise every name, for stable legends).
    pub only_present: bool,
    /// Curves drawn over the cells.
    pub overlays: Vec<Curve>,
    /// Equal scales on both axes.
    pub equal_aspect: bool,
}

impl Default for PartitionStyle {
    fn default() -> Self {
        PartitionStyle {
            width: 820,
            height: 600,
            colors: None,
            none_color: Rgb(235, 235, 235),
            none_label: "none (unreachable)".into(),
            only_present: false,
            overlays: Vec::new(),
            equal_aspect: false,
        }
    }
}

/// A categorical field as coloured cells with a legend naming each category; `names[k]`
/// names category `k`. A category index without a name is a [`PlotError`].
pub fn partition_map(field: &CategoryField2, names: &[&str], style: &PartitionStyle) -> Result<String, PlotError> {
    field.validate()?;
    check_overlays(&style.overlays)?;
    if let Some((i, k)) =
        field.categories.iter().enumerate().find_map(|(i, c)| c.filter(|&k| k >= names.len()).map(|k| (i, k)))
    {
        return Err(PlotError::Invalid(format!("category {k} at index {i} has no name ({} names given)", names.len())));
    }
    let color = |k: usize| match &style.colors {
        Some(cs) if k < cs.len() => cs[k],
        _ => category(k),
    };
    let mut present = vec![false; names.len()];
    let mut any_none = false;
    for c in &field.categories {
        match c {
            Some(k) => present[*k] = true,
            None => any_none = true,
        }
    }
    let mut entries: Vec<Entry> = names
        .iter()
        .enumerate()
        .filter(|(k, _)| !style.only_present || present[*k])
        .map(|(k, n)| Entry::new(Swatch::Fill(color(k)), *n))
        .collect();
    if any_none {
        entries.push(Entry::new(Swatch::Fill(style.none_color), style.none_label.clone()));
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
        draw_cells(a, &ax, &field.x, &field.y, &|i| field.categories[i].map(color).unwrap_or(style.none_color))?;
        axes::draw_overlays(a, &ax, &style.overlays)?;
        axes::draw_axes(a, &ax, &labels)?;
        side.draw(a, ax.rect.r + SIDE_GAP, ax.rect.t, ax.rect.b)
    })
}
