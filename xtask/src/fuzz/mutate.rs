//! Structure-aware mutations of valid input files, as proptest strategies.
//!
//! An input is a seed (a valid file from `examples/`, `fixtures/` or built
//! in memory) with one to four mutations applied. Text mutations work on
//! lines and number tokens (byte flips, truncation, deleting, duplicating or
//! swapping lines, splicing a line of another seed, numbers replaced by
//! extreme values such as `1e308`, `-0`, `nan`, `inf` or `2^64`, emptied
//! arrays, very long strings); binary mutations work on bytes and on the
//! postcard encoding (varints set to huge counts, floats set to `NaN`/`inf`),
//! and usually repair the `.vf` checksum and length afterwards so that the
//! payload decoder, not the checksum, is what is exercised.

use proptest::prelude::*;

/// A position or choice: `Ix(k).at(n)` is `k mod n` (`n > 0`).
#[derive(Debug, Clone, Copy)]
pub struct Ix(pub usize);

impl Ix {
    /// `k mod n`, for `n > 0`.
    pub fn at(self, n: usize) -> usize {
        self.0 % n.max(1)
    }
}

fn ix() -> impl Strategy<Value = Ix> {
    any::<usize>().prop_map(Ix)
}

/// Replacement tokens for numbers (and values) in text inputs.
pub const EXTREME_TOKENS: &[&str] = &[
    "1e308",
    "-1e308",
    "1.7976931348623157e308",
    "1e999",
    "-1e999",
    "-0",
    "-0.0",
    "0",
    "0.0",
    "nan",
    "NaN",
    "-nan",
    "inf",
    "-inf",
    "+inf",
    "5e-324",
    "1e-320",
    "1e-300",
    "-1",
    "1",
    "2",
    "3",
    "1000000",
    "4294967295",
    "4294967296",
    "2147483648",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "340282366920938463463374607431768211456",
    "[]",
    "[[]]",
    "{}",
    "\"\"",
    "true",
    "0x10",
    "1_000",
    "12.",
    ".5",
];

/// Tokens inserted at random positions of text inputs.
pub const INSERT_TOKENS: &[&str] = &[
    "\n",
    "[[trim]]\n",
    "[[maneuver]]\n",
    "[[axis]]\n",
    "[goal]\n",
    "\"",
    "'",
    "[",
    "]",
    "{",
    "}",
    ",",
    "=",
    "#",
    "\\u0000",
    "\u{0}",
    "\u{feff}",
    "é",
    "n = 0\n",
    "kind = \"explicit\"\npoints = []\n",
    "format = \"x\"\n",
];

/// Replacement counts for postcard varints (sequence lengths, integers).
pub const EXTREME_COUNTS: &[u64] =
    &[0, 1, 2, 3, 127, 128, 255, 65_535, 1 << 31, 1 << 32, 1 << 40, 1 << 62, u64::MAX >> 1, u64::MAX];

/// Replacement floats for binary inputs.
pub const EXTREME_FLOATS: &[f64] =
    &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 0.0, 1e308, -1e308, 5e-324, f64::MAX, 1.0];

/// One mutation of a text input.
#[derive(Debug, Clone)]
pub enum TextOp {
    /// Flip one bit of one byte.
    FlipBit(Ix, u8),
    /// Cut the input at a byte.
    Truncate(Ix),
    /// Delete a line.
    DeleteLine(Ix),
    /// Duplicate a line in place.
    DuplicateLine(Ix),
    /// Swap two lines.
    SwapLines(Ix, Ix),
    /// Insert a line of another seed before a line.
    Splice(Ix, Ix, Ix),
    /// Replace a number token by an extreme value.
    ReplaceNumber(Ix, Ix),
    /// Insert a token at a byte position.
    Insert(Ix, Ix),
    /// Empty an array `[...]` (the innermost that starts at a chosen `[`).
    EmptyArray(Ix),
    /// Replace a quoted string (or insert one) by a very long one.
    LongString(Ix, usize),
}

fn text_op() -> impl Strategy<Value = TextOp> {
    prop_oneof![
        2 => (ix(), 0u8..8).prop_map(|(i, b)| TextOp::FlipBit(i, b)),
        1 => ix().prop_map(TextOp::Truncate),
        2 => ix().prop_map(TextOp::DeleteLine),
        2 => ix().prop_map(TextOp::DuplicateLine),
        1 => (ix(), ix()).prop_map(|(a, b)| TextOp::SwapLines(a, b)),
        1 => (ix(), ix(), ix()).prop_map(|(s, l, a)| TextOp::Splice(s, l, a)),
        6 => (ix(), ix()).prop_map(|(n, t)| TextOp::ReplaceNumber(n, t)),
        1 => (ix(), ix()).prop_map(|(a, t)| TextOp::Insert(a, t)),
        1 => ix().prop_map(TextOp::EmptyArray),
        1 => (ix(), prop_oneof![Just(300usize), Just(5_000), Just(70_000)])
            .prop_map(|(i, n)| TextOp::LongString(i, n)),
    ]
}

/// A seed index and one to four text mutations.
pub fn text_input() -> impl Strategy<Value = (Ix, Vec<TextOp>)> {
    (ix(), prop::collection::vec(text_op(), 1..=4))
}

fn line_spans(s: &[u8]) -> Vec<(usize, usize)> {
    let mut v = Vec::new();
    let mut start = 0;
    for (i, &b) in s.iter().enumerate() {
        if b == b'\n' {
            v.push((start, i + 1));
            start = i + 1;
        }
    }
    if start < s.len() {
        v.push((start, s.len()));
    }
    v
}

/// Spans of number-like tokens (digits with sign, point, exponent) and of
/// the words `nan`/`inf`/`true`/`false`.
fn number_spans(s: &[u8]) -> Vec<(usize, usize)> {
    let mut v = Vec::new();
    let mut i = 0;
    while i < s.len() {
        let c = s[i];
        let starts = c.is_ascii_digit() || ((c == b'-' || c == b'+') && s.get(i + 1).is_some_and(u8::is_ascii_digit));
        let prev_ident = i > 0 && (s[i - 1].is_ascii_alphanumeric() || s[i - 1] == b'_');
        if starts && !prev_ident {
            let b = i;
            i += 1;
            while i < s.len() && matches!(s[i], b'0'..=b'9' | b'.' | b'e' | b'E' | b'_' | b'-' | b'+') {
                i += 1;
            }
            v.push((b, i));
        } else {
            i += 1;
        }
    }
    v
}

/// Apply text mutations to `seed` (`seeds` for splicing).
pub fn apply_text(seed: &[u8], seeds: &[Vec<u8>], ops: &[TextOp]) -> Vec<u8> {
    let mut s = seed.to_vec();
    for op in ops {
        match op {
            TextOp::FlipBit(i, b) if !s.is_empty() => {
                let k = i.at(s.len());
                s[k] ^= 1 << b;
            }
            TextOp::Truncate(i) => s.truncate(i.at(s.len() + 1)),
            TextOp::DeleteLine(i) => {
                let l = line_spans(&s);
                if !l.is_empty() {
                    let (a, b) = l[i.at(l.len())];
                    s.drain(a..b);
                }
            }
            TextOp::DuplicateLine(i) => {
                let l = line_spans(&s);
                if !l.is_empty() {
                    let (a, b) = l[i.at(l.len())];
                    let line = s[a..b].to_vec();
                    s.splice(b..b, line);
                }
            }
            TextOp::SwapLines(i, j) => {
                let l = line_spans(&s);
                if l.len() >= 2 {
                    let (mut x, mut y) = (i.at(l.len()), j.at(l.len()));
                    if x > y {
                        std::mem::swap(&mut x, &mut y);
                    }
                    if x != y {
                        let (a, b) = l[x];
                        let (c, d) = l[y];
                        let mut out = s[..a].to_vec();
                        out.extend_from_slice(&s[c..d]);
                        out.extend_from_slice(&s[b..c]);
                        out.extend_from_slice(&s[a..b]);
                        out.extend_from_slice(&s[d..]);
                        s = out;
                    }
                }
            }
            TextOp::Splice(si, li, at) if !seeds.is_empty() => {
                let other = &seeds[si.at(seeds.len())];
                let ol = line_spans(other);
                if !ol.is_empty() {
                    let (a, b) = ol[li.at(ol.len())];
                    let l = line_spans(&s);
                    let pos = if l.is_empty() { 0 } else { l[at.at(l.len())].0 };
                    s.splice(pos..pos, other[a..b].iter().copied());
                }
            }
            TextOp::ReplaceNumber(n, t) => {
                let spans = number_spans(&s);
                if !spans.is_empty() {
                    let (a, b) = spans[n.at(spans.len())];
                    let tok = EXTREME_TOKENS[t.at(EXTREME_TOKENS.len())];
                    s.splice(a..b, tok.bytes());
                }
            }
            TextOp::Insert(a, t) => {
                let pos = a.at(s.len() + 1);
                let tok = INSERT_TOKENS[t.at(INSERT_TOKENS.len())];
                s.splice(pos..pos, tok.bytes());
            }
            TextOp::EmptyArray(i) => {
                let opens: Vec<usize> = s.iter().enumerate().filter(|(_, &c)| c == b'[').map(|(k, _)| k).collect();
                if !opens.is_empty() {
                    let a = opens[i.at(opens.len())];
                    let mut depth = 0usize;
                    let mut end = None;
                    for (k, &c) in s.iter().enumerate().skip(a) {
                        match c {
                            b'[' => depth += 1,
                            b']' => {
                                depth -= 1;
                                if depth == 0 {
                                    end = Some(k);
                                    break;
                                }
                            }
                            _ => {}
                        }
                    }
                    if let Some(e) = end {
                        s.drain(a + 1..e);
                    }
                }
            }
            TextOp::LongString(i, n) => {
                let quotes: Vec<usize> = s.iter().enumerate().filter(|(_, &c)| c == b'"').map(|(k, _)| k).collect();
                let long = "x".repeat(*n);
                if quotes.len() >= 2 {
                    let q = i.at(quotes.len() - 1);
                    let (a, b) = (quotes[q], quotes[q + 1]);
                    s.splice(a + 1..b, long.bytes());
                } else {
                    let pos = i.at(s.len() + 1);
                    s.splice(pos..pos, format!("\"{long}\"").bytes());
                }
            }
            _ => {}
        }
    }
    s
}

/// One mutation of a binary input.
#[derive(Debug, Clone)]
pub enum BinOp {
    /// Flip one bit.
    FlipBit(Ix, u8),
    /// Overwrite one byte.
    SetByte(Ix, u8),
    /// Cut the input.
    Truncate(Ix),
    /// Delete up to 64 bytes.
    Delete(Ix, usize),
    /// Duplicate up to 64 bytes in place.
    Duplicate(Ix, usize),
    /// Overwrite with a postcard varint of an extreme count.
    Varint(Ix, Ix),
    /// Overwrite 4 bytes with an extreme `f32` or 8 with an extreme `f64`.
    Float(Ix, Ix, bool),
    /// Overwrite a header field (bytes 8..24) with an extreme value.
    Header(Ix, Ix),
}

fn bin_op() -> impl Strategy<Value = BinOp> {
    prop_oneof![
        3 => (ix(), 0u8..8).prop_map(|(i, b)| BinOp::FlipBit(i, b)),
        2 => (ix(), any::<u8>()).prop_map(|(i, b)| BinOp::SetByte(i, b)),
        1 => ix().prop_map(BinOp::Truncate),
        1 => (ix(), 1usize..64).prop_map(|(i, n)| BinOp::Delete(i, n)),
        1 => (ix(), 1usize..64).prop_map(|(i, n)| BinOp::Duplicate(i, n)),
        4 => (ix(), ix()).prop_map(|(i, v)| BinOp::Varint(i, v)),
        2 => (ix(), ix(), any::<bool>()).prop_map(|(i, v, w)| BinOp::Float(i, v, w)),
        1 => (ix(), ix()).prop_map(|(i, v)| BinOp::Header(i, v)),
    ]
}

/// A seed index, one to four binary mutations, and whether to repair the
/// `.vf` checksum and payload length afterwards (most of the time).
pub fn bin_input() -> impl Strategy<Value = (Ix, Vec<BinOp>, bool)> {
    (ix(), prop::collection::vec(bin_op(), 1..=4), prop::bool::weighted(0.85))
}

fn varint(mut v: u64) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return out;
        }
        out.push(b | 0x80);
    }
}

/// Apply binary mutations; with `repair`, rewrite the `.vf` CRC and payload
/// length so the mutated payload reaches the decoder.
pub fn apply_bin(seed: &[u8], ops: &[BinOp], repair: bool) -> Vec<u8> {
    use grid::storage::HEADER_LEN;
    let mut s = seed.to_vec();
    let body = |len: usize| if len > HEADER_LEN { HEADER_LEN..len } else { 0..len };
    for op in ops {
        match op {
            BinOp::FlipBit(i, b) if !s.is_empty() => {
                let k = i.at(s.len());
                s[k] ^= 1 << b;
            }
            BinOp::SetByte(i, v) if !s.is_empty() => {
                let k = i.at(s.len());
                s[k] = *v;
            }
            BinOp::Truncate(i) => s.truncate(i.at(s.len() + 1)),
            BinOp::Delete(i, n) if !s.is_empty() => {
                let a = i.at(s.len());
                let b = (a + n).min(s.len());
                s.drain(a..b);
            }
            BinOp::Duplicate(i, n) if !s.is_empty() => {
                let a = i.at(s.len());
                let b = (a + n).min(s.len());
                let chunk = s[a..b].to_vec();
                s.splice(b..b, chunk);
            }
            BinOp::Varint(i, v) => {
                let r = body(s.len());
                if !r.is_empty() {
                    let a = r.start + i.at(r.len());
                    let enc = varint(EXTREME_COUNTS[v.at(EXTREME_COUNTS.len())]);
                    // replace the varint that starts at `a` (its continuation bytes too)
                    let mut e = a;
                    while e < s.len() && s[e] & 0x80 != 0 && e - a < 10 {
                        e += 1;
                    }
                    let e = (e + 1).min(s.len());
                    s.splice(a..e, enc);
                }
            }
            BinOp::Float(i, v, wide) => {
                let f = EXTREME_FLOATS[v.at(EXTREME_FLOATS.len())];
                let bytes: Vec<u8> = if *wide { f.to_le_bytes().to_vec() } else { (f as f32).to_le_bytes().to_vec() };
                let r = body(s.len());
                if r.len() >= bytes.len() {
                    let a = r.start + i.at(r.len() - bytes.len() + 1);
                    s[a..a + bytes.len()].copy_from_slice(&bytes);
                }
            }
            BinOp::Header(i, v) if s.len() >= HEADER_LEN => {
                let c = EXTREME_COUNTS[v.at(EXTREME_COUNTS.len())];
                match i.at(3) {
                    0 => s[8..10].copy_from_slice(&(c as u16).to_le_bytes()),
                    1 => s[10..12].copy_from_slice(&(c as u16).to_le_bytes()),
                    _ => s[16..24].copy_from_slice(&c.to_le_bytes()),
                }
            }
            _ => {}
        }
    }
    if repair && s.len() >= HEADER_LEN && s[..8] == grid::storage::MAGIC {
        let crc = crc32(&s[HEADER_LEN..]);
        s[12..16].copy_from_slice(&crc.to_le_bytes());
        // (an extreme announced length from a Header op survives only without repair)
        let len = (s.len() - HEADER_LEN) as u64;
        s[16..24].copy_from_slice(&len.to_le_bytes());
    }
    s
}

/// CRC-32 (IEEE), bitwise: the checksum `.vf` headers carry.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc_matches_the_codec() {
        use grid::storage::{decode, encode, Precision, VfFile};
        use grid::{Axis, Grid, ValueTable};
        let g = Grid::new(vec![Axis::uniform(0.0, 1.0, 3).unwrap()]).unwrap();
        let f = VfFile::new(ValueTable::new(g, 1, vec![0.0, 1.0, 2.0]).unwrap());
        let bytes = encode(&f, Precision::F64);
        // a no-op mutation with repair leaves a decodable file
        let again = apply_bin(&bytes, &[], true);
        assert_eq!(again, bytes);
        assert!(decode(&again).is_ok());
    }

    #[test]
    fn number_spans_find_numbers_not_identifiers() {
        let s = b"a1 = 12.5e-3\nx = [-1, +2]\n";
        let v: Vec<&[u8]> = number_spans(s).iter().map(|&(a, b)| &s[a..b]).collect();
        assert_eq!(v, vec![&b"12.5e-3"[..], b"-1", b"+2"]);
    }

    #[test]
    fn text_ops_do_what_they_say() {
        let s = b"a = 1\nb = [2, 3]\n".to_vec();
        let out = apply_text(&s, &[], &[TextOp::EmptyArray(Ix(0))]);
        assert_eq!(out, b"a = 1\nb = []\n");
        let out = apply_text(&s, &[], &[TextOp::DeleteLine(Ix(0))]);
        assert_eq!(out, b"b = [2, 3]\n");
        let out = apply_text(&s, &[], &[TextOp::ReplaceNumber(Ix(0), Ix(0))]);
        assert_eq!(out, b"a = 1e308\nb = [2, 3]\n");
    }
}
