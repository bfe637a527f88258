//! Quantised `u16` tables (`.vf` format version 2): round trips, the stated
//! error bound, infinities, fallbacks, and rejection of damaged or crafted
//! files.

use proptest::prelude::*;
use vfguide_grid::storage::{
    decode, decode_with_bound, encode, read_header, read_with_bound, write_atomic, ChannelData, Codes, NamedChannel,
    Precision, QuantisedValues, StorageError, StoredValues, VfFile, VfHeader, VfMetadata, VfPayload, FLAG_F32,
    FLAG_U16, FORMAT_VERSION, HEADER_LEN, U16_INFINITY, U16_MAX_FINITE, U16_ROUNDING_MARGIN,
};
use vfguide_grid::{Axis, Grid, ValueTable};

fn grid(n: usize) -> Grid {
    Grid::new(vec![Axis::uniform(0.0, 1.0, n).unwrap().named("x")]).unwrap()
}

/// Two modes over 12 nodes: a minimum-time-like ramp with infinities, and
/// a mode with a wide range.
fn file() -> VfFile {
    let g = Grid::new(vec![
        Axis::uniform(-1.0, 1.0, 3).unwrap().named("x"),
        Axis::periodic(0.0, 360.0, 4).unwrap().named("psi"),
    ])
    .unwrap();
    let n = g.len();
    let values: Vec<f64> = (0..2 * n)
        .map(|i| match i {
            _ if i % 5 == 3 => f64::INFINITY,
            _ if i < n => 0.1 * i as f64 + 1.0 / 3.0,
            _ => 37.25 * (i - n) as f64 + 0.125,
        })
        .collect();
    VfFile {
        metadata: VfMetadata {
            automaton_name: "lateral".into(),
            mode_ids: vec![3, 7],
            units: vec![("cost".into(), "s".into())],
            ..Default::default()
        },
        table: ValueTable::new(g, 2, values).unwrap(),
        extra: vec![NamedChannel { name: "policy".into(), data: ChannelData::U32((0..24).collect()) }],
    }
}

fn payload(bytes: &[u8]) -> VfPayload {
    postcard::from_bytes(&bytes[HEADER_LEN..]).unwrap()
}

/// Re-encode a payload behind a valid header (version 2, `flags`) and checksum.
fn wrap(p: &VfPayload, version: u16, flags: u16) -> Vec<u8> {
    let body = postcard::to_allocvec(p).unwrap();
    let h = VfHeader { version, flags, crc32: crc32fast::hash(&body), payload_len: body.len() as u64 };
    let mut out = h.to_bytes().to_vec();
    out.extend_from_slice(&body);
    out
}

fn quantised(p: &mut VfPayload) -> &mut QuantisedValues {
    match &mut p.table.values {
        StoredValues::U16(q) => q,
        other => panic!("expected u16 values, got {other:?}"),
    }
}

/// The raw code bytes of a payload whose codes are raw.
fn raw(p: &mut VfPayload) -> &mut Vec<u8> {
    match &mut quantised(p).codes {
        Codes::Raw(b) => b,
        other => panic!("expected raw codes, got {other:?}"),
    }
}

#[test]
fn u16_round_trip_is_within_the_stated_bound_and_keeps_infinities() {
    let f = file();
    let bytes = encode(&f, Precision::U16);
    let h = read_header(&bytes).unwrap();
    assert_eq!((h.version, h.flags, h.precision()), (2, FLAG_U16, Precision::U16));
    assert_eq!(FORMAT_VERSION, 2);
    let (back, stored) = decode_with_bound(&bytes).unwrap();
    assert_eq!(stored.precision, Precision::U16);
    let bound = stored.max_abs_error.unwrap();
    // mode 1 spans 37.25 * 10 = 372.5 (entries 13, 18 and 23 are infinite): half a step is 372.5 / 65534 / 2
    let half_step = 0.5 * 372.5 / 65534.0;
    // plus the floating-point margin on the mode's largest magnitude, 372.625
    assert!(bound >= half_step && bound <= half_step + U16_ROUNDING_MARGIN * 372.63, "{bound} vs {half_step}");
    assert_eq!(back.metadata, f.metadata);
    assert_eq!(back.extra, f.extra);
    assert_eq!(back.table.grid(), f.table.grid());
    let mut worst: f64 = 0.0;
    for (i, (&a, &b)) in f.table.values().iter().zip(back.table.values()).enumerate() {
        if a.is_infinite() {
            assert_eq!(b, f64::INFINITY, "entry {i}");
        } else {
            assert!(b.is_finite(), "entry {i}");
            worst = worst.max((a - b).abs());
        }
    }
    assert!(worst <= bound, "{worst} > {bound}");
    // the least finite value of each mode is exact (it is the offset)
    assert_eq!(back.table.values()[0], 1.0 / 3.0);
    assert_eq!(back.table.values()[12], 0.125);
    // codes far apart (about 6,000 between neighbours): raw, 2 bytes per value
    let q = quantised(&mut payload(&bytes)).clone();
    assert!(matches!(q.codes, Codes::Raw(ref b) if b.len() == 2 * 24), "{:?}", q.codes);
    assert_eq!(q.offsets, vec![1.0 / 3.0, 0.125]);
    assert_eq!(q.codes.unpack(24, 12).unwrap()[3], U16_INFINITY);
    // the non-u16 precisions state no absolute bound
    for p in [Precision::F32, Precision::F64] {
        let (_, s) = decode_with_bound(&encode(&f, p)).unwrap();
        assert_eq!((s.precision, s.max_abs_error), (p, None));
    }
}

#[test]
fn u16_table_bytes_are_half_the_f32_ones() {
    let n = 10_001;
    let values: Vec<f64> = (0..3 * n).map(|i| (i as f64 * 0.37).sin().abs() * 100.0).collect();
    let f = VfFile::new(ValueTable::new(grid(n), 3, values).unwrap());
    let (b16, b32, b64) =
        (encode(&f, Precision::U16).len(), encode(&f, Precision::F32).len(), encode(&f, Precision::F64).len());
    // values: 2, 4, 8 bytes each; the grid (8 bytes per breakpoint) is the same in all three
    let grid_bytes = b64 - 8 * 3 * n;
    assert!(grid_bytes < 8 * n + 200, "{grid_bytes}");
    assert_eq!(b32 - grid_bytes, 4 * 3 * n);
    assert!(b16 - grid_bytes <= 2 * 3 * n + 64, "{b16} {grid_bytes}");
    assert!(2 * (b16 - grid_bytes) <= (b32 - grid_bytes) + 128);
}

#[test]
fn smooth_tables_take_the_delta_form_under_half_of_raw() {
    // a minimum-time-like field: |x| / v with a little curvature, unreachable beyond 0.9
    let n = 20_001;
    let values: Vec<f64> = (0..n)
        .map(|i| {
            let x = i as f64 / (n - 1) as f64;
            if x > 0.9 {
                f64::INFINITY
            } else {
                30.0 * x + 2.0 * (7.0 * x).sin()
            }
        })
        .collect();
    let f = VfFile::new(ValueTable::new(grid(n), 1, values.clone()).unwrap());
    let bytes = encode(&f, Precision::U16);
    let q = quantised(&mut payload(&bytes)).clone();
    let Codes::Delta(ref d) = q.codes else { panic!("expected delta codes") };
    // about 2.4 codes per node: 1 byte each, 2 jumps to and from +inf
    assert!(d.len() <= n + 4, "{} delta bytes for {n} values", d.len());
    let (back, s) = decode_with_bound(&bytes).unwrap();
    for (a, b) in values.iter().zip(back.table.values()) {
        assert!(if a.is_finite() { (a - b).abs() <= s.max_abs_error.unwrap() } else { *b == f64::INFINITY });
    }
}

#[test]
fn constant_and_unreachable_modes_are_exact() {
    // mode 0 all infinite, mode 1 constant with infinities, mode 2 a single finite value, mode 3 all zero
    let n = 5;
    let inf = f64::INFINITY;
    let values =
        vec![inf, inf, inf, inf, inf, 4.5, inf, 4.5, 4.5, inf, inf, inf, 7.0, inf, inf, 0.0, 0.0, 0.0, 0.0, 0.0];
    let f = VfFile::new(ValueTable::new(grid(n), 4, values.clone()).unwrap());
    let bytes = encode(&f, Precision::U16);
    let (back, s) = decode_with_bound(&bytes).unwrap();
    assert_eq!(back.table.values(), &values[..]);
    // no step anywhere: the bound is the floating-point margin alone
    assert_eq!(s.max_abs_error, Some(7.0 * U16_ROUNDING_MARGIN));
    let q = quantised(&mut payload(&bytes)).clone();
    assert_eq!(q.offsets, vec![0.0, 4.5, 7.0, 0.0]);
    assert_eq!(q.steps, vec![0.0; 4]);
}

#[test]
fn u16_falls_back_to_f64_where_it_cannot_quantise() {
    // a finite range beyond f64, and a non-zero range below the normal step
    for values in [
        vec![-1e308, 1e308, 0.0],
        vec![1.0, 1.0 + 2f64.powi(-52), 1.0],
        vec![0.0, 1e-305, 5e-306],
        vec![0.0, 1e-320, 0.0],
    ] {
        let f = VfFile::new(ValueTable::new(grid(3), 1, values.clone()).unwrap());
        let bytes = encode(&f, Precision::U16);
        let h = read_header(&bytes).unwrap();
        let expect = if values[0] == 1.0 { Precision::U16 } else { Precision::F64 };
        assert_eq!(h.precision(), expect, "{values:?}");
        let back = decode(&bytes).unwrap();
        if expect == Precision::F64 {
            assert_eq!(back, f);
            assert_eq!(h.version, 1);
        } else {
            // a range of one ulp quantises fine: the step is normal
            assert!((back.table.values()[1] - values[1]).abs() <= 2f64.powi(-52));
        }
    }
    // NaN and -inf cannot be coded: written as f64, and rejected by decode (naming mode and node)
    let mut f = VfFile::new(ValueTable::new(grid(3), 2, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap());
    f.table.values_mut()[4] = f64::NAN;
    let bytes = encode(&f, Precision::U16);
    assert_eq!(read_header(&bytes).unwrap().precision(), Precision::F64);
    let e = decode(&bytes).unwrap_err();
    assert!(matches!(e, StorageError::NanInData { .. }) && e.to_string().contains("mode 1, node 1"), "{e}");
    f.table.values_mut()[4] = f64::NEG_INFINITY;
    assert!(matches!(decode(&encode(&f, Precision::U16)), Err(StorageError::NegativeInfinity { .. })));
}

#[test]
fn write_atomic_and_read_with_bound_at_u16() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.vf");
    let f = file();
    write_atomic(&path, &f, Precision::U16).unwrap();
    let (back, s) = read_with_bound(&path).unwrap();
    assert_eq!(s.precision, Precision::U16);
    assert_eq!(back.table.finite_count(), f.table.finite_count());
}

#[test]
fn every_single_bit_flip_and_truncation_of_a_u16_file_is_an_error() {
    let bytes = encode(&file(), Precision::U16);
    let mut damaged = bytes.clone();
    for i in 0..bytes.len() {
        for bit in 0..8 {
            damaged[i] ^= 1 << bit;
            let r = decode(&damaged);
            assert!(r.is_err(), "flipping bit {bit} of byte {i} went unnoticed");
            damaged[i] ^= 1 << bit;
        }
    }
    for len in 0..bytes.len() {
        assert!(matches!(decode(&bytes[..len]), Err(StorageError::Truncated { .. })), "length {len}");
    }
}

#[test]
fn crafted_u16_payloads_with_valid_checksums_are_rejected() {
    let bytes = encode(&file(), Precision::U16);
    let good = payload(&bytes);
    assert_eq!(wrap(&good, 2, FLAG_U16), bytes);
    let reject = |edit: &dyn Fn(&mut VfPayload), version: u16, flags: u16, want: &str| {
        let mut p = good.clone();
        edit(&mut p);
        let e = decode(&wrap(&p, version, flags)).unwrap_err();
        assert!(e.to_string().contains(want), "expected `{want}` in: {e}");
    };
    let none = |_: &mut VfPayload| {};
    // header: u16 in a version-1 file, both precision flags, flags that disagree with the payload
    reject(&none, 1, FLAG_U16, "format version 1 does not have");
    reject(&none, 2, FLAG_U16 | FLAG_F32, "both f32 and u16");
    reject(&none, 2, FLAG_F32, "header flags say F32 values, the payload holds U16");
    reject(&none, 2, 0, "header flags say F64 values, the payload holds U16");
    // sizes
    reject(&|p| raw(p).push(0), 2, FLAG_U16, "49 code bytes, expected 2 for each of the 24 values");
    reject(&|p| raw(p).truncate(46), 2, FLAG_U16, "23 values, but the grid has 12 nodes times 2 modes");
    // delta codes: a varint that runs past the end, a bad varint, left-over bytes
    let delta = |bytes: Vec<u8>| move |p: &mut VfPayload| quantised(p).codes = Codes::Delta(bytes.clone());
    let mut d = vec![0u8; 23];
    d.push(0x81);
    reject(&delta(d), 2, FLAG_U16, "23 values, but the grid has 12 nodes times 2 modes");
    let mut d = vec![0u8; 23];
    d.extend([0xff, 0xff, 0x7f]);
    reject(&delta(d), 2, FLAG_U16, "u16 table: value 23: delta 0x1fffff exceeds 0xffff");
    let mut d = vec![0u8; 24];
    d.push(0x80);
    reject(&delta(d), 2, FLAG_U16, "1 delta bytes after the 24 values");
    let mut p = good.clone();
    quantised(&mut p).codes = Codes::Delta(vec![0; 24]);
    assert!(decode(&wrap(&p, 2, FLAG_U16)).is_ok(), "24 zero deltas are 24 codes 0");
    reject(&|p| quantised(p).offsets.push(0.0), 2, FLAG_U16, "3 offsets and 2 steps for 2 modes");
    reject(&|p| quantised(p).steps.truncate(1), 2, FLAG_U16, "2 offsets and 1 steps");
    // per-mode data (the stated bound is recomputed so that only the edited field is wrong)
    let refresh = |q: &mut QuantisedValues| q.max_abs_error = QuantisedValues::bound(&q.offsets, &q.steps);
    for (what, o, s) in [
        ("NaN offset", f64::NAN, 0.01),
        ("infinite offset", f64::INFINITY, 0.01),
        ("negative step", 0.0, -0.01),
        ("NaN step", 0.0, f64::NAN),
        ("subnormal step", 0.0, 1e-310),
        ("overflowing top", 1e308, 1e305),
    ] {
        let edit = |p: &mut VfPayload| {
            let q = quantised(p);
            q.offsets[1] = o;
            q.steps[1] = s;
            refresh(q);
        };
        let mut p = good.clone();
        edit(&mut p);
        let e = decode(&wrap(&p, 2, FLAG_U16)).unwrap_err();
        assert!(e.to_string().contains("u16 table: mode 1: offset"), "{what}: {e}");
    }
    // a stated bound that is not the one the steps imply
    reject(&|p| quantised(p).max_abs_error *= 0.5, 2, FLAG_U16, "the stated error bound");
    reject(&|p| quantised(p).max_abs_error = f64::NAN, 2, FLAG_U16, "the stated error bound NaN");
    // a finite code other than 0 in a mode of step 0
    reject(
        &|p| {
            let q = quantised(p);
            q.steps[0] = 0.0;
            refresh(q);
            raw(p)[2..4].copy_from_slice(&7u16.to_le_bytes());
        },
        2,
        FLAG_U16,
        "table entry 1 (mode 0, node 1): code 7 in a mode of step 0",
    );
    // an edit that keeps everything consistent decodes: the largest finite code is finite
    let mut p = good.clone();
    raw(&mut p)[0..2].copy_from_slice(&U16_MAX_FINITE.to_le_bytes());
    let f = decode(&wrap(&p, 2, FLAG_U16)).unwrap();
    assert!(f.table.values()[0].is_finite());
}

fn arb_mode() -> impl Strategy<Value = Vec<f64>> {
    // a mode's values: an offset and a scale drawn over many magnitudes, some infinities
    (
        prop_oneof![-1e6..1e6f64, 1e9..1e13f64],
        prop_oneof![Just(0.0), 1e-6..1.0f64, 1.0..1e4f64, 1e4..1e12f64],
        1usize..40,
    )
        .prop_flat_map(|(lo, scale, n)| {
            prop::collection::vec(prop_oneof![8 => (0.0..1.0f64).prop_map(Some), 1 => Just(None)], n)
                .prop_map(move |u| u.into_iter().map(|x| x.map_or(f64::INFINITY, |x| lo + scale * x)).collect())
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// The stated bound holds for every finite value, equals the largest
    /// per-mode bound, and is half the widest mode's step up to the margin.
    #[test]
    fn u16_error_bound_is_honoured(modes in prop::collection::vec(arb_mode(), 1..4), pad in 1usize..4) {
        let n = modes.iter().map(Vec::len).max().unwrap() + pad;
        let mut values = Vec::new();
        for m in &modes {
            values.extend(m.iter().copied());
            values.extend(std::iter::repeat_n(f64::INFINITY, n - m.len()));
        }
        let f = VfFile::new(ValueTable::new(grid(n), modes.len(), values.clone()).unwrap());
        let bytes = encode(&f, Precision::U16);
        prop_assert_eq!(read_header(&bytes).unwrap().precision(), Precision::U16);
        let (back, s) = decode_with_bound(&bytes).unwrap();
        let bound = s.max_abs_error.unwrap();
        let mut widest: f64 = 0.0;
        let mut largest: f64 = 0.0;
        for m in 0..modes.len() {
            let block = &values[m * n..(m + 1) * n];
            let fin: Vec<f64> = block.iter().copied().filter(|v| v.is_finite()).collect();
            if let (Some(lo), Some(hi)) = (fin.iter().copied().reduce(f64::min), fin.iter().copied().reduce(f64::max)) {
                widest = widest.max(hi - lo);
                largest = largest.max(lo.abs()).max(hi.abs());
            }
            for (k, (&a, &b)) in block.iter().zip(&back.table.values()[m * n..(m + 1) * n]).enumerate() {
                if a.is_infinite() {
                    prop_assert_eq!(b, f64::INFINITY);
                } else {
                    prop_assert!(b.is_finite());
                    prop_assert!((a - b).abs() <= bound, "mode {} node {}: {} -> {} off by {:e} > {:e}", m, k, a, b, (a - b).abs(), bound);
                }
            }
        }
        let half = 0.5 * widest / 65534.0;
        prop_assert!(bound >= half * (1.0 - 1e-12));
        prop_assert!(bound <= half * (1.0 + 1e-12) + 2.0 * U16_ROUNDING_MARGIN * largest, "{} vs {}", bound, half);
    }

    /// Mutated u16 payloads (valid checksum) never panic, and whatever
    /// decodes has no NaN.
    #[test]
    fn decode_never_panics_on_mutated_u16_payloads(edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6)) {
        let bytes = encode(&file(), Precision::U16);
        let mut body = bytes[HEADER_LEN..].to_vec();
        for (i, b) in edits {
            let k = i.index(body.len());
            body[k] = b;
        }
        let h = VfHeader { version: 2, flags: FLAG_U16, crc32: crc32fast::hash(&body), payload_len: body.len() as u64 };
        let mut out = h.to_bytes().to_vec();
        out.extend_from_slice(&body);
        if let Ok(f) = decode(&out) {
            prop_assert!(f.table.values().iter().all(|v| !v.is_nan() && *v != f64::NEG_INFINITY));
        }
    }
}
