//! Colours and colour maps.

/// An opaque sRGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// White.
    pub const WHITE: Rgb = Rgb(255, 255, 255);
    /// The blue used for the first series ("nominal" in the thesis).
    pub const BLUE: Rgb = Rgb(0, 83, 214);
    /// The red used for the third series ("recalculated" in the thesis).
    pub const RED: Rgb = Rgb(214, 39, 40);
    /// A green.
    pub const GREEN: Rgb = Rgb(0, 140, 70);
    /// A mid grey.
    pub const GREY: Rgb = Rgb(128, 128, 128);
    /// The grey in which infinite values are drawn.
    pub const UNREACHABLE: Rgb = Rgb(178, 178, 178);

    /// Colour from `0xRRGGBB`.
    pub const fn from_hex(hex: u32) -> Rgb {
        Rgb((hex >> 16) as u8, (hex >> 8) as u8, hex as u8)
    }

    /// Blend towards white: `t = 0` keeps the colour, `t = 1` gives white.
    pub fn lighten(self, t: f64) -> Rgb {
        let t = t.clamp(0.0, 1.0);
        let f = |c: u8| (c as f64 + (255.0 - c as f64) * t).round() as u8;
        Rgb(f(self.0), f(self.1), f(self.2))
    }
}

/// A sequential colour map for scalar fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ColorMap {
    /// Perceptually uniform dark blue -> green -> yellow (matplotlib's viridis).
    #[default]
    Viridis,
    /// Perceptually uniform black -> red -> pale yellow (matplotlib's inferno).
    Inferno,
    /// Light to dark blue, for print.
    Blues,
}

const VIRIDIS: [u32; 11] =
    [0x440154, 0x482475, 0x414487, 0x355f8d, 0x2a788e, 0x21918c, 0x22a884, 0x44bf70, 0x7ad151, 0xbddf26, 0xfde725];
const INFERNO: [u32; 11] =
    [0x000004, 0x160b39, 0x420a68, 0x6a176e, 0x932667, 0xbc3754, 0xdd513a, 0xf37819, 0xfca50a, 0xf6d746, 0xfcffa4];
const BLUES: [u32; 9] = [0xf7fbff, 0xdeebf7, 0xc6dbef, 0x9ecae1, 0x6baed6, 0x4292c6, 0x2171b5, 0x08519c, 0x08306b];
/// Blue (negative) - white - red (positive): matplotlib's RdBu reversed.
const DIVERGING: [u32; 11] =
    [0x053061, 0x2166ac, 0x4393c3, 0x92c5de, 0xd1e5f0, 0xf7f7f7, 0xfddbc7, 0xf4a582, 0xd6604d, 0xb2182b, 0x67001f];

fn sample_table(table: &[u32], t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let pos = t * (table.len() - 1) as f64;
    let i = (pos.floor() as usize).min(table.len() - 2);
    let f = pos - i as f64;
    let a = Rgb::from_hex(table[i]);
    let b = Rgb::from_hex(table[i + 1]);
    let lerp = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * f).round() as u8;
    Rgb(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

impl ColorMap {
    /// Colour at `t` in `[0, 1]` (clamped; NaN gives the low end).
    pub fn sample(&self, t: f64) -> Rgb {
        match self {
            ColorMap::Viridis => sample_table(&VIRIDIS, t),
            ColorMap::Inferno => sample_table(&INFERNO, t),
            ColorMap::Blues => sample_table(&BLUES, t),
        }
    }
}

/// Diverging map: `t` in `[-1, 1]`, white at 0.
pub(crate) fn diverging(t: f64) -> Rgb {
    sample_table(&DIVERGING, 0.5 + 0.5 * t)
}

const CATEGORICAL: [u32; 14] = [
    0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b, 0xe377c2, 0xbcbd22, 0x17becf, 0x393b79, 0xaec7e8,
    0xffbb78, 0x98df8a, 0xff9896,
];

/// Distinct colour for category `i` (cycles after 14).
pub(crate) fn category(i: usize) -> Rgb {
    Rgb::from_hex(CATEGORICAL[i % CATEGORICAL.len()])
}

/// Default colour of the `i`-th trajectory: blue, black, red as in the thesis, then more.
pub(crate) fn series_color(i: usize) -> Rgb {
    const S: [Rgb; 8] = [
        Rgb::BLUE,
        Rgb::BLACK,
        Rgb::RED,
        Rgb::GREEN,
        Rgb(230, 120, 0),
        Rgb(120, 60, 170),
        Rgb(140, 86, 75),
        Rgb(23, 160, 180),
    ];
    S[i % S.len()]
}
