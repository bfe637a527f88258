//! SVG to PNG with resvg.

use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

use crate::error::PlotError;

fn fonts() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_system_fonts();
        if db.is_empty() {
            db.load_fonts_dir("/usr/share/fonts");
        }
        let has = |name: &str| db.faces().any(|f| f.families.iter().any(|(n, _)| n == name));
        for fam in ["DejaVu Sans", "Liberation Sans", "Helvetica", "Arial", "Noto Sans"] {
            if has(fam) {
                db.set_sans_serif_family(fam);
                break;
            }
        }
        Arc::new(db)
    })
    .clone()
}

/// Rasterise SVG text (e.g. a figure from this crate) to PNG bytes at `scale` times its
/// pixel size (e.g. 2.0 for a crisp image). Text is drawn with the system fonts (DejaVu
/// Sans when present); an SVG with text on a machine without any font is an error rather
/// than a picture without labels.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>, PlotError> {
    if !(scale.is_finite() && scale > 0.0 && scale <= 16.0) {
        return Err(PlotError::Invalid(format!("PNG scale {scale} must be in (0, 16]")));
    }
    let db = fonts();
    if db.is_empty() && svg.contains("<text") {
        return Err(PlotError::Png("no system fonts found, text cannot be rendered".into()));
    }
    let opt = usvg::Options { fontdb: db, font_family: "DejaVu Sans".into(), ..Default::default() };
    let tree = usvg::Tree::from_str(svg, &opt).map_err(|e| PlotError::Png(e.to_string()))?;
    let size = tree.size();
    let (w, h) = ((size.width() * scale).ceil() as u32, (size.height() * scale).ceil() as u32);
    if w == 0 || h == 0 || (w as u64) * (h as u64) > 400_000_000 {
        return Err(PlotError::Png(format!("bad raster size {w}x{h}")));
    }
    let mut pixmap = tiny_skia::Pixmap::new(w, h).ok_or_else(|| PlotError::Png(format!("cannot allocate {w}x{h}")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(&tree, tiny_skia::Transform::from_scale(scale, scale), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|e| PlotError::Png(e.to_string()))
}
