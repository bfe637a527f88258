//! The quantised u16 encoding of `.vf` value tables (docs/FORMATS-vf.md,
//! "Quantised u16 tables"): per-mode offset and step, `+inf` as a reserved
//! code, codes stored raw or as zigzag varint deltas, whichever is shorter.

use super::*;

/// A value table quantised to `u16` codes, one offset and step per mode.
///
/// Code `c` of mode `m` decodes to `offsets[m] + c as f64 * steps[m]` (in
/// `f64`, in this order) for `c <= U16_MAX_FINITE` and to `+inf` for
/// [`U16_INFINITY`]. The encoder takes `offsets[m]` = the least finite value
/// of the mode, `steps[m]` = (greatest - least) / 65534 (0 when the mode has
/// at most one distinct finite value, and then every finite code is 0), and
/// rounds each finite value to the nearest code. A mode without finite
/// values has offset 0 and step 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuantisedValues {
    /// Per mode: the value of code 0.
    pub offsets: Vec<f64>,
    /// Per mode: the value difference between consecutive codes (>= 0).
    pub steps: Vec<f64>,
    /// The stated worst-case absolute error of a finite value, in the units
    /// of the values: the largest [`QuantisedValues::mode_bound`] over the
    /// modes ([`decode`] rejects a file whose statement differs).
    pub max_abs_error: f64,
    /// The codes, mode-major.
    pub codes: Codes,
}

/// How the `u16` codes of a [`QuantisedValues`] are laid out; the encoder
/// writes whichever is shorter (value functions are smooth, so the delta
/// form is usually about half the raw one).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Codes {
    /// Each code as 2 bytes, little-endian (postcard would write a `u16` as
    /// a varint of up to 3 bytes).
    Raw(Vec<u8>),
    /// Per mode, the difference of each code from the previous one (the
    /// first from 0), as `u16` wrapping arithmetic, zigzag-mapped
    /// (`0, -1, 1, -2 ... -> 0, 1, 2, 3 ...`) and written as an unsigned
    /// LEB128 varint of 1 to 3 bytes (canonical: no trailing zero byte, at
    /// most `0xffff`).
    Delta(Vec<u8>),
}

pub(super) fn zigzag(d: u16) -> u16 {
    let d = d as i16;
    ((d << 1) ^ (d >> 15)) as u16
}

pub(super) fn unzigzag(z: u16) -> u16 {
    (z >> 1) ^ (z & 1).wrapping_neg()
}

fn delta_bytes(z: u16) -> usize {
    match z {
        0..=0x7f => 1,
        0x80..=0x3fff => 2,
        _ => 3,
    }
}

impl Codes {
    /// Number of codes: half the bytes (raw), or the number of varints
    /// (bytes without the continuation bit; delta).
    pub fn len(&self) -> usize {
        match self {
            Codes::Raw(b) => b.len() / 2,
            Codes::Delta(b) => b.iter().filter(|&&x| x & 0x80 == 0).count(),
        }
    }

    /// True when there are no codes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The shorter layout of `codes` (mode-major, `nodes` per mode).
    pub(super) fn pack(codes: &[u16], nodes: usize) -> Self {
        let mut delta_len = 0;
        for block in codes.chunks(nodes.max(1)) {
            let mut prev = 0u16;
            for &c in block {
                delta_len += delta_bytes(zigzag(c.wrapping_sub(prev)));
                prev = c;
            }
        }
        if delta_len >= 2 * codes.len() {
            return Codes::Raw(codes.iter().flat_map(|c| c.to_le_bytes()).collect());
        }
        let mut out = Vec::with_capacity(delta_len);
        for block in codes.chunks(nodes.max(1)) {
            let mut prev = 0u16;
            for &c in block {
                let mut z = zigzag(c.wrapping_sub(prev));
                while z >= 0x80 {
                    out.push((z as u8 & 0x7f) | 0x80);
                    z >>= 7;
                }
                out.push(z as u8);
                prev = c;
            }
        }
        Codes::Delta(out)
    }

    /// The codes, checked: `n` of them, mode-major with `nodes` per mode.
    /// Allocates `2 n` bytes, no more than the input holds (a raw code is
    /// 2 bytes, a delta one at least 1).
    ///
    /// # Errors
    /// What is wrong with the bytes: a raw length other than `2 n`, a delta
    /// stream that ends early, has bytes left over, or holds a varint that is
    /// longer than 3 bytes, not canonical or above `0xffff`.
    pub fn unpack(&self, n: usize, nodes: usize) -> Result<Vec<u16>, String> {
        match self {
            Codes::Raw(b) => {
                if b.len() != 2 * n {
                    return Err(format!("{} code bytes, expected 2 for each of the {n} values", b.len()));
                }
                Ok(b.chunks_exact(2).map(|p| u16::from_le_bytes([p[0], p[1]])).collect())
            }
            Codes::Delta(b) => {
                if b.len() < n {
                    return Err(format!("{} delta bytes cannot hold {n} values (at least 1 byte each)", b.len()));
                }
                let mut out = Vec::with_capacity(n);
                let mut at = 0;
                let mut prev = 0u16;
                for i in 0..n {
                    if nodes > 0 && i % nodes == 0 {
                        prev = 0;
                    }
                    let (mut z, mut shift) = (0u32, 0);
                    loop {
                        let Some(&byte) = b.get(at) else {
                            return Err(format!("the delta codes end inside value {i} of {n}"));
                        };
                        at += 1;
                        z |= u32::from(byte & 0x7f) << shift;
                        shift += 7;
                        if byte & 0x80 == 0 {
                            if shift > 7 && byte == 0 {
                                return Err(format!("value {i}: a delta varint with a trailing zero byte"));
                            }
                            break;
                        }
                        if shift >= 21 {
                            return Err(format!("value {i}: a delta varint longer than 3 bytes"));
                        }
                    }
                    let z = u16::try_from(z).map_err(|_| format!("value {i}: delta {z:#x} exceeds 0xffff"))?;
                    prev = prev.wrapping_add(unzigzag(z));
                    out.push(prev);
                }
                if at != b.len() {
                    return Err(format!("{} delta bytes after the {n} values", b.len() - at));
                }
                Ok(out)
            }
        }
    }
}

impl QuantisedValues {
    /// The error bound of a mode with this offset and step: half a step
    /// plus [`U16_ROUNDING_MARGIN`] times the mode's largest magnitude
    /// (`max(|offset|, |offset + 65534 step|)`), the rounding of
    /// `(v - offset) / step` and of `offset + c * step` in `f64`.
    pub fn mode_bound(offset: f64, step: f64) -> f64 {
        let top = offset + f64::from(U16_MAX_FINITE) * step;
        0.5 * step + U16_ROUNDING_MARGIN * offset.abs().max(top.abs())
    }

    /// The largest [`QuantisedValues::mode_bound`] over `offsets` and `steps` (0 for none).
    pub fn bound(offsets: &[f64], steps: &[f64]) -> f64 {
        offsets.iter().zip(steps).map(|(&o, &s)| Self::mode_bound(o, s)).fold(0.0, f64::max)
    }

    /// Quantise `t`, or `None` when it cannot be done within a meaningful
    /// bound: a `NaN` or `-inf` value (not representable), a mode whose
    /// finite range overflows `f64`, or whose step would be below the
    /// smallest normal `f64` (finite values differing by less than 1.5e-304).
    pub fn quantise(t: &ValueTable) -> Option<Self> {
        let n = t.grid().len();
        let modes = t.modes();
        let mut offsets = Vec::with_capacity(modes);
        let mut steps = Vec::with_capacity(modes);
        let mut codes: Vec<u16> = Vec::with_capacity(t.values().len());
        for m in 0..modes {
            let vals = &t.values()[m * n..(m + 1) * n];
            let mut range: Option<(f64, f64)> = None;
            for &v in vals {
                if v.is_nan() || v == f64::NEG_INFINITY {
                    return None;
                }
                if v.is_finite() {
                    range = Some(range.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
                }
            }
            let (lo, hi) = range.unwrap_or((0.0, 0.0));
            let width = hi - lo;
            let step = if width > 0.0 { width / f64::from(U16_MAX_FINITE) } else { 0.0 };
            // (a positive width whose step underflows, even to 0, is refused too)
            if !width.is_finite() || (width > 0.0 && !step.is_normal()) {
                return None;
            }
            if !(lo + f64::from(U16_MAX_FINITE) * step).is_finite() {
                return None;
            }
            for &v in vals {
                let c = if v.is_infinite() {
                    U16_INFINITY
                } else if step == 0.0 {
                    0
                } else {
                    // in [0, 65534] up to rounding; the clamp makes it exact
                    ((v - lo) / step).round().clamp(0.0, f64::from(U16_MAX_FINITE)) as u16
                };
                codes.push(c);
            }
            offsets.push(lo);
            steps.push(step);
        }
        let max_abs_error = Self::bound(&offsets, &steps);
        Some(Self { offsets, steps, max_abs_error, codes: Codes::pack(&codes, n) })
    }

    /// Number of values (codes).
    pub fn len(&self) -> usize {
        self.codes.len()
    }

    /// True when there are no codes.
    pub fn is_empty(&self) -> bool {
        self.codes.is_empty()
    }

    /// Check the per-mode data against `modes` and `nodes` and decode to
    /// `f64` values (mode-major). Allocates only after the sizes agree.
    pub(super) fn decode_values(&self, modes: u64, nodes: u64) -> Result<Vec<f64>, StorageError> {
        let bad = |why: String| Err(StorageError::Invalid(format!("u16 table: {why}")));
        let got = self.len() as u64;
        if modes == 0 || nodes.checked_mul(modes) != Some(got) {
            return Err(StorageError::TableSizeMismatch { got, nodes, modes });
        }
        if self.offsets.len() as u64 != modes || self.steps.len() as u64 != modes {
            return bad(format!(
                "{} offsets and {} steps for {modes} modes (one each per mode)",
                self.offsets.len(),
                self.steps.len()
            ));
        }
        for (m, (&o, &s)) in self.offsets.iter().zip(&self.steps).enumerate() {
            let top = o + f64::from(U16_MAX_FINITE) * s;
            if !o.is_finite() || !(s == 0.0 || (s.is_normal() && s > 0.0)) || !top.is_finite() {
                return bad(format!(
                    "mode {m}: offset {o} and step {s} (the offset must be finite, the step 0 or a positive                      normal number, and the largest finite code must decode to a finite value)"
                ));
            }
        }
        let implied = Self::bound(&self.offsets, &self.steps);
        if self.max_abs_error.to_bits() != implied.to_bits() {
            return bad(format!(
                "the stated error bound {:e} differs from the {implied:e} the steps imply",
                self.max_abs_error
            ));
        }
        let n = usize::try_from(nodes).map_err(|_| StorageError::TableSizeMismatch { got, nodes, modes })?;
        // got fits in memory (the codes hold at least one byte per value)
        let total = usize::try_from(got).map_err(|_| StorageError::TableSizeMismatch { got, nodes, modes })?;
        let codes = match self.codes.unpack(total, n) {
            Ok(c) => c,
            Err(why) => return bad(why),
        };
        let mut values = Vec::with_capacity(total);
        for (i, &c) in codes.iter().enumerate() {
            let m = i / n;
            let (o, s) = (self.offsets[m], self.steps[m]);
            values.push(if c == U16_INFINITY {
                f64::INFINITY
            } else if s == 0.0 && c != 0 {
                return bad(format!(
                    "{}: code {c} in a mode of step 0 (only 0 and {U16_INFINITY} are valid)",
                    table_location(i, n)
                ));
            } else {
                o + f64::from(c) * s
            });
        }
        Ok(values)
    }
}
