//! The `.vf` codec: round trips, precision, and robustness against every
//! kind of damaged or foreign input.

use proptest::prelude::*;
use serde::{Deserialize, Serialize};
use vfguide_grid::storage::{
    decode, encode, read, read_header, write_atomic, write_bytes_atomic, ChannelData, NamedChannel, Precision,
    StorageError, StoredValues, VfFile, VfHeader, VfMetadata, FORMAT_VERSION, HEADER_LEN, MAGIC,
};
use vfguide_grid::{Axis, Grid, ValueTable};

fn small_grid() -> Grid {
    Grid::new(vec![
        Axis::uniform(-1.0, 1.0, 3).unwrap().named("x"),
        Axis::periodic(0.0, 360.0, 4).unwrap().named("psi"),
    ])
    .unwrap()
}

/// A small but complete file: 2 axes (one periodic), 2 modes, infinities,
/// full metadata and two channels.
fn small_file() -> VfFile {
    let grid = small_grid();
    let n = grid.len();
    let values: Vec<f64> =
        (0..2 * n).map(|i| if i % 5 == 3 { f64::INFINITY } else { 0.1 * i as f64 + 1.0 / 3.0 }).collect();
    VfFile {
        metadata: VfMetadata {
            automaton_name: "lateral".into(),
            automaton_fingerprint: "sha256:0123abcd".into(),
            mode_ids: vec![3, 7],
            units: vec![("x".into(), "ft".into()), ("psi".into(), "deg".into()), ("cost".into(), "s".into())],
            solver: vec![("tolerance".into(), "1e-9".into()), ("iterations".into(), "42".into())],
            created_by: "vfguide-grid tests".into(),
        },
        table: ValueTable::new(grid, 2, values).unwrap(),
        extra: vec![
            NamedChannel { name: "partition".into(), data: ChannelData::U64((0..n as u64).map(|i| i % 4).collect()) },
            NamedChannel { name: "policy".into(), data: ChannelData::U32((0..2 * n as u32).collect()) },
        ],
    }
}

#[test]
fn f64_round_trip_is_exact() {
    let f = small_file();
    let bytes = encode(&f, Precision::F64);
    assert_eq!(&bytes[..8], &MAGIC);
    let back = decode(&bytes).unwrap();
    assert_eq!(back, f);
    let h = read_header(&bytes).unwrap();
    // f64 and f32 tables are still written as format version 1 (older builds read them)
    assert_eq!(h.version, 1);
    assert!(h.version < FORMAT_VERSION);
    assert_eq!(h.precision(), Precision::F64);
    assert_eq!(h.file_len(), bytes.len() as u64);
}

#[test]
fn f32_round_trip_is_within_the_stated_bound() {
    let grid = Grid::new(vec![Axis::explicit(vec![0.0, 0.5, 2.0, 3.0, 7.0, 8.0, 9.0, 10.0]).unwrap()]).unwrap();
    let values = vec![0.0, 1.0 / 3.0, f64::INFINITY, -2.5e7, 9.165_151_389_911_68, 1e-30, 3.0e38, 1e-40];
    let f = VfFile::new(ValueTable::new(grid, 1, values.clone()).unwrap());
    assert_eq!(Precision::default(), Precision::F32);
    let bytes = encode(&f, Precision::F32);
    assert_eq!(read_header(&bytes).unwrap().precision(), Precision::F32);
    assert!(bytes.len() < encode(&f, Precision::F64).len());
    let back = decode(&bytes).unwrap();
    let bound = Precision::F32.relative_error_bound();
    assert_eq!(bound, 2f64.powi(-24));
    for (a, b) in values.iter().zip(back.table.values()) {
        if a.is_infinite() {
            assert_eq!(a, b);
        } else if a.abs() < 2f64.powi(-126) {
            // below the f32 normal range the bound is absolute
            assert!((a - b).abs() <= 2f64.powi(-150), "{a} -> {b}");
        } else {
            assert!((a - b).abs() <= bound * a.abs(), "{a} -> {b}");
        }
    }
    assert_eq!(back.table.grid(), f.table.grid());
}

#[test]
fn f32_falls_back_to_f64_for_values_beyond_f32_range() {
    let grid = Grid::new(vec![Axis::uniform(0.0, 1.0, 2).unwrap()]).unwrap();
    let f = VfFile::new(ValueTable::new(grid, 1, vec![1e300, 1.0]).unwrap());
    let bytes = encode(&f, Precision::F32);
    assert_eq!(read_header(&bytes).unwrap().precision(), Precision::F64);
    assert_eq!(decode(&bytes).unwrap(), f);
}

#[test]
fn every_truncation_is_an_error() {
    let bytes = encode(&small_file(), Precision::F32);
    for len in 0..bytes.len() {
        match decode(&bytes[..len]) {
            Err(StorageError::Truncated { expected, got }) => {
                assert_eq!(got, len as u64);
                let want = if len < HEADER_LEN { HEADER_LEN } else { bytes.len() } as u64;
                assert_eq!(expected, want);
            }
            other => panic!("length {len}: expected Truncated, got {other:?}"),
        }
    }
    let msg = decode(&bytes[..100]).unwrap_err().to_string();
    assert!(msg.contains(&format!("expected {} bytes, got 100", bytes.len())), "{msg}");
}

#[test]
fn every_single_bit_flip_is_an_error() {
    for precision in [Precision::F32, Precision::F64] {
        let bytes = encode(&small_file(), precision);
        let mut damaged = bytes.clone();
        for i in 0..bytes.len() {
            for bit in 0..8 {
                damaged[i] ^= 1 << bit;
                let r = decode(&damaged);
                assert!(r.is_err(), "flipping bit {bit} of byte {i} went unnoticed ({precision:?})");
                if i >= HEADER_LEN {
                    assert!(matches!(r, Err(StorageError::ChecksumMismatch { .. })), "{r:?}");
                }
                damaged[i] ^= 1 << bit;
            }
        }
        assert_eq!(damaged, bytes);
    }
}

#[test]
fn checksum_mismatch_says_corrupt() {
    let mut bytes = encode(&small_file(), Precision::F64);
    let last = bytes.len() - 1;
    bytes[last] ^= 0x40;
    let e = decode(&bytes).unwrap_err();
    assert!(matches!(e, StorageError::ChecksumMismatch { .. }));
    assert!(e.to_string().contains("corrupt"), "{e}");
}

#[test]
fn foreign_bytes_are_not_a_vf_file() {
    let json = br#"{"rows": []}"#;
    let e = decode(json).unwrap_err();
    assert!(matches!(e, StorageError::NotVfFile { .. }));
    let msg = e.to_string();
    assert!(msg.contains("not a vfguide value-function file"), "{msg}");
    assert!(msg.contains("7b 22 72 6f 77 73 22 3a"), "{msg}");
    assert!(msg.contains(r#"{\"rows\":"#), "{msg}");

    let png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR";
    let msg = decode(png).unwrap_err().to_string();
    assert!(msg.contains("89 50 4e 47 0d 0a 1a 0a"), "{msg}");

    assert!(decode(b"VFGUIDX\0 and more").unwrap_err().to_string().contains("not a vfguide"));
    assert!(decode(b"hi").unwrap_err().to_string().contains("68 69"));
    // an empty file and a prefix of the magic are truncated vf files
    assert!(matches!(decode(b""), Err(StorageError::Truncated { expected: 24, got: 0 })));
    assert!(matches!(decode(b"VFGU"), Err(StorageError::Truncated { expected: 24, got: 4 })));
}

#[test]
fn wrong_version_names_the_supported_ones() {
    let mut bytes = encode(&small_file(), Precision::F32);
    bytes[8..10].copy_from_slice(&3u16.to_le_bytes());
    let e = decode(&bytes).unwrap_err();
    assert!(matches!(e, StorageError::UnsupportedVersion { found: 3 }));
    let msg = e.to_string();
    assert!(msg.contains("version 3") && msg.contains("reads version(s) 1, 2") && msg.contains("newer"), "{msg}");
    bytes[8..10].copy_from_slice(&0u16.to_le_bytes());
    let msg = decode(&bytes).unwrap_err().to_string();
    assert!(msg.contains("version 0") && !msg.contains("newer"), "{msg}");
    // the version is checked even when the rest of the header is missing
    assert!(matches!(read_header(&bytes[..10]), Err(StorageError::UnsupportedVersion { found: 0 })));
}

#[test]
fn unknown_flags_and_trailing_bytes_are_rejected() {
    let mut bytes = encode(&small_file(), Precision::F32);
    bytes[10] |= 0x80;
    assert!(matches!(decode(&bytes), Err(StorageError::UnsupportedFlags { flags: 0x81 })));
    let mut bytes = encode(&small_file(), Precision::F32);
    bytes[10] |= 0x04;
    assert!(matches!(decode(&bytes), Err(StorageError::UnsupportedFlags { flags: 0x05 })));
    let mut bytes = encode(&small_file(), Precision::F32);
    let n = bytes.len() as u64;
    bytes.push(0);
    let e = decode(&bytes).unwrap_err();
    assert!(matches!(e, StorageError::TrailingBytes { expected, got } if expected == n && got == n + 1), "{e:?}");
}

#[test]
fn header_is_the_documented_layout() {
    let bytes = encode(&small_file(), Precision::F32);
    let h = read_header(&bytes[..HEADER_LEN]).unwrap();
    assert_eq!(h.to_bytes(), bytes[..HEADER_LEN]);
    assert_eq!(u16::from_le_bytes([bytes[8], bytes[9]]), 1);
    assert_eq!(u16::from_le_bytes([bytes[10], bytes[11]]), 1, "f32 flag");
    assert_eq!(u32::from_le_bytes(bytes[12..16].try_into().unwrap()), crc32fast::hash(&bytes[HEADER_LEN..]));
    assert_eq!(u64::from_le_bytes(bytes[16..24].try_into().unwrap()), (bytes.len() - HEADER_LEN) as u64);
    let p: vfguide_grid::storage::VfPayload = postcard::from_bytes(&bytes[HEADER_LEN..]).unwrap();
    assert!(matches!(p.table.values, StoredValues::F32(ref v) if v.len() == 24));
    assert_eq!(p.table.modes, 2);
}

#[test]
fn nan_is_rejected_on_write_and_on_read() {
    let mut f = small_file();
    f.table.values_mut()[13] = f64::NAN;
    let e = f.validate().unwrap_err();
    assert!(matches!(e, StorageError::NanInData { .. }));
    assert!(e.to_string().contains("mode 1, node 1"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nan.vf");
    assert!(matches!(write_atomic(&path, &f, Precision::F64), Err(StorageError::NanInData { .. })));
    assert!(!path.exists());
    for p in [Precision::F32, Precision::F64] {
        assert!(matches!(decode(&encode(&f, p)), Err(StorageError::NanInData { .. })));
    }
    f.table.values_mut()[13] = f64::NEG_INFINITY;
    assert!(matches!(decode(&encode(&f, Precision::F32)), Err(StorageError::NegativeInfinity { .. })));
    let mut f = small_file();
    f.extra.push(NamedChannel { name: "speed".into(), data: ChannelData::F32(vec![f32::NAN; 12]) });
    let e = decode(&encode(&f, Precision::F32)).unwrap_err();
    assert!(e.to_string().contains("NaN in channel `speed` entry 0"), "{e}");
}

#[test]
fn metadata_and_channels_are_checked() {
    let mut f = small_file();
    f.metadata.mode_ids = vec![1, 2, 3];
    assert!(decode(&encode(&f, Precision::F32)).unwrap_err().to_string().contains("3 mode ids"));
    f.metadata.mode_ids = vec![5, 5];
    assert!(decode(&encode(&f, Precision::F32)).unwrap_err().to_string().contains("appears twice"));
    f.metadata.mode_ids = vec![];
    assert!(decode(&encode(&f, Precision::F32)).is_ok());
    let mut f = small_file();
    f.extra.push(NamedChannel { name: "policy".into(), data: ChannelData::U32(vec![0; 12]) });
    assert!(decode(&encode(&f, Precision::F32)).unwrap_err().to_string().contains("channel `policy` appears twice"));
    let mut f = small_file();
    f.extra.push(NamedChannel { name: "odd".into(), data: ChannelData::U64(vec![0; 13]) });
    let e = decode(&encode(&f, Precision::F32)).unwrap_err();
    assert!(matches!(e, StorageError::ChannelSizeMismatch { got: 13, nodes: 12, modes: 2, .. }), "{e:?}");
}

#[test]
fn metadata_helpers() {
    let f = small_file();
    let m = &f.metadata;
    assert_eq!(m.mode_of(7, 2), Some(1));
    assert_eq!(m.mode_of(4, 2), None);
    assert_eq!(m.trim_of(0), Some(3));
    assert_eq!(m.unit("cost"), Some("s"));
    assert_eq!(m.solver_setting("iterations"), Some("42"));
    assert_eq!(f.channel("partition").unwrap().data.type_name(), "u64");
    let identity = VfMetadata::default();
    assert_eq!(identity.mode_of(1, 2), Some(1));
    assert_eq!(identity.mode_of(2, 2), None);
}

#[test]
fn write_atomic_then_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("vf.vf");
    let f = small_file();
    write_atomic(&path, &f, Precision::F64).unwrap();
    assert_eq!(read(&path).unwrap(), f);
    // replacing an existing file
    let mut g = small_file();
    g.metadata.created_by = "second".into();
    write_atomic(&path, &g, Precision::F32).unwrap();
    assert_eq!(read(&path).unwrap().metadata.created_by, "second");
    // no temporary files left behind
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("vf.vf")]);
}

#[test]
fn write_bytes_atomic_replaces_and_cleans_up() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.csv");
    write_bytes_atomic(&path, b"first\n").unwrap();
    write_bytes_atomic(&path, b"second, longer\n").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"second, longer\n");
    let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("out.csv")]);
    // a path that names no file
    let e = write_bytes_atomic(std::path::Path::new(""), b"x").unwrap_err();
    assert!(e.to_string().contains("does not name a file"), "{e}");
    // a failure names the file and leaves no temporary file
    let missing = dir.path().join("no-such-dir").join("out.svg");
    let e = write_bytes_atomic(&missing, b"x").unwrap_err();
    assert!(matches!(e, StorageError::Io { op: "create", .. }) && e.to_string().contains("no-such-dir"), "{e}");
    let blocked = dir.path().join("a-dir");
    std::fs::create_dir(&blocked).unwrap();
    let e = write_bytes_atomic(&blocked, b"x").unwrap_err();
    assert!(e.to_string().contains("a-dir"), "{e}");
    let mut names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name()).collect();
    names.sort();
    assert_eq!(names, vec![std::ffi::OsString::from("a-dir"), std::ffi::OsString::from("out.csv")]);
}

#[test]
fn io_errors_name_the_path() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-dir").join("x.vf");
    let e = write_atomic(&missing, &small_file(), Precision::F32).unwrap_err();
    assert!(matches!(e, StorageError::Io { .. }));
    assert!(e.to_string().contains("no-such-dir"), "{e}");
    let e = read(&dir.path().join("absent.vf")).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("cannot read ") && msg.contains("absent.vf"), "{msg}");
}

// ---------------------------------------------------------------------------
// Hand-crafted payloads with a valid checksum: the decoder must not trust the
// structure just because the CRC matches.

/// Same serde shape as `Axis` (name, points, period, uniform lookup data).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct RawAxis {
    name: String,
    points: Vec<f64>,
    period: Option<f64>,
    uniform: Option<(f64, f64)>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct RawGrid {
    axes: Vec<RawAxis>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct RawTable {
    grid: RawGrid,
    modes: u64,
    values: StoredValues,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct RawPayload {
    metadata: VfMetadata,
    table: RawTable,
    extra: Vec<NamedChannel>,
}

fn wrap(payload: &[u8], flags: u16) -> Vec<u8> {
    let h = VfHeader { version: 1, flags, crc32: crc32fast::hash(payload), payload_len: payload.len() as u64 };
    let mut out = h.to_bytes().to_vec();
    out.extend_from_slice(payload);
    out
}

fn raw_file(axes: Vec<RawAxis>, modes: u64, values: Vec<f64>) -> Vec<u8> {
    let p = RawPayload {
        metadata: VfMetadata::default(),
        table: RawTable { grid: RawGrid { axes }, modes, values: StoredValues::F64(values) },
        extra: vec![],
    };
    wrap(&postcard::to_allocvec(&p).unwrap(), 0)
}

fn raw_uniform(n: usize) -> RawAxis {
    let step = 1.0 / (n - 1) as f64;
    let points = (0..n).map(|k| if k == n - 1 { 1.0 } else { step * k as f64 }).collect();
    RawAxis { name: String::new(), points, period: None, uniform: Some((0.0, 1.0 / step)) }
}

#[test]
fn raw_payload_mirror_has_the_real_shape() {
    let bytes = encode(&small_file(), Precision::F64);
    let raw: RawPayload = postcard::from_bytes(&bytes[HEADER_LEN..]).unwrap();
    assert_eq!(raw.table.grid.axes.len(), 2);
    assert_eq!(raw.table.grid.axes[1].period, Some(360.0));
    let again = wrap(&postcard::to_allocvec(&raw).unwrap(), 0);
    assert_eq!(again, bytes);
    // and a well-formed raw file decodes
    assert!(decode(&raw_file(vec![raw_uniform(3)], 1, vec![0.0, 1.0, 2.0])).is_ok());
}

#[test]
fn inconsistent_axes_are_rejected() {
    let cases: Vec<(RawAxis, &str)> = vec![
        (RawAxis { points: vec![], ..raw_uniform(2) }, "at least 2 breakpoints"),
        (RawAxis { points: vec![0.0], ..raw_uniform(2) }, "at least 2 breakpoints"),
        (RawAxis { points: vec![0.0, f64::NAN, 1.0], uniform: None, ..raw_uniform(3) }, "axis 0"),
        (RawAxis { points: vec![0.0, 2.0, 1.0], uniform: None, ..raw_uniform(3) }, "axis 0"),
        // periodic without lookup data: `Axis::locate` would panic on it
        (RawAxis { period: Some(1.5), uniform: None, ..raw_uniform(3) }, "inconsistent"),
        (RawAxis { period: Some(f64::NAN), ..raw_uniform(3) }, "axis 0"),
        (RawAxis { uniform: Some((0.0, 7.0)), ..raw_uniform(3) }, "inconsistent"),
        (RawAxis { uniform: Some((f64::NAN, f64::NAN)), ..raw_uniform(3) }, "inconsistent"),
    ];
    for (axis, want) in cases {
        let n = axis.points.len().max(1);
        let r = decode(&raw_file(vec![axis.clone()], 1, vec![0.0; n]));
        let msg = r.as_ref().map(|_| String::new()).unwrap_or_else(|e| e.to_string());
        assert!(r.is_err() && msg.contains(want), "{axis:?}: {msg}");
    }
    // explicit and periodic axes built by the constructors pass
    let p = Axis::periodic(0.0, 1.5, 3).unwrap();
    let raw: RawAxis = postcard::from_bytes(&postcard::to_allocvec(&p).unwrap()).unwrap();
    assert!(decode(&raw_file(vec![raw], 1, vec![0.0; 3])).is_ok());
}

#[test]
fn table_size_mismatches_are_rejected() {
    let e = decode(&raw_file(vec![raw_uniform(3)], 1, vec![0.0; 4])).unwrap_err();
    assert!(matches!(e, StorageError::TableSizeMismatch { got: 4, nodes: 3, modes: 1 }), "{e:?}");
    assert!(e.to_string().contains("4 values, but the grid has 3 nodes times 1 modes"), "{e}");
    assert!(matches!(
        decode(&raw_file(vec![raw_uniform(3)], 0, vec![])),
        Err(StorageError::TableSizeMismatch { modes: 0, .. })
    ));
    // modes * nodes overflowing u64
    assert!(matches!(
        decode(&raw_file(vec![raw_uniform(3)], u64::MAX, vec![0.0; 3])),
        Err(StorageError::TableSizeMismatch { .. })
    ));
    // no axes, or too many
    assert!(matches!(decode(&raw_file(vec![], 1, vec![0.0])), Err(StorageError::Decode(_))));
    assert!(matches!(decode(&raw_file(vec![raw_uniform(2); 7], 1, vec![0.0; 128])), Err(StorageError::Decode(_))));
}

#[test]
fn flags_must_match_the_stored_precision() {
    let bytes = encode(&small_file(), Precision::F64);
    let e = decode(&wrap(&bytes[HEADER_LEN..], 1)).unwrap_err();
    assert!(matches!(e, StorageError::Invalid(_)), "{e:?}");
    assert!(e.to_string().contains("header flags say F32"), "{e}");
}

#[test]
fn garbage_payload_with_valid_checksum_is_a_decode_error() {
    let e = decode(&wrap(&[0xff; 40], 0)).unwrap_err();
    assert!(matches!(e, StorageError::Decode(_)), "{e:?}");
    assert!(e.to_string().starts_with("corrupt .vf file: cannot decode the payload"), "{e}");
    let mut payload = encode(&small_file(), Precision::F64)[HEADER_LEN..].to_vec();
    payload.extend_from_slice(&[1, 2, 3]);
    let e = decode(&wrap(&payload, 0)).unwrap_err();
    assert!(e.to_string().contains("3 unused bytes"), "{e}");
}

fn arb_raw_axis() -> impl Strategy<Value = RawAxis> {
    let f = prop_oneof![
        4 => -10.0..10.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(0.0),
    ];
    (
        prop::collection::vec(f.clone(), 0..5),
        prop::option::of(f.clone()),
        prop::option::of((f.clone(), f)),
        any::<bool>(),
    )
        .prop_map(|(mut points, period, uniform, sorted)| {
            if sorted {
                points.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
            }
            RawAxis { name: "a".into(), points, period, uniform }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn decode_never_panics_on_arbitrary_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let _ = decode(&bytes);
        let _ = read_header(&bytes);
        // the same bytes behind a valid header and checksum reach the payload decoder
        let _ = decode(&wrap(&bytes, 0));
        let _ = decode(&wrap(&bytes, 1));
    }

    #[test]
    fn decode_never_panics_on_mutated_payloads(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        f32 in any::<bool>(),
    ) {
        let precision = if f32 { Precision::F32 } else { Precision::F64 };
        let bytes = encode(&small_file(), precision);
        let mut payload = bytes[HEADER_LEN..].to_vec();
        for (i, b) in edits {
            let k = i.index(payload.len());
            payload[k] = b;
        }
        if let Ok(f) = decode(&wrap(&payload, u16::from(f32))) {
            // whatever decodes is usable without panics
            let t = &f.table;
            for m in 0..t.modes() {
                let _ = t.interpolate(m, &[0.3, 100.0]);
            }
        }
    }

    #[test]
    fn decode_never_panics_on_crafted_axes(axes in prop::collection::vec(arb_raw_axis(), 1..3), modes in 0u64..3) {
        let nodes: usize = axes.iter().map(|a| a.points.len()).product();
        let values = vec![1.0; nodes * modes as usize];
        if let Ok(f) = decode(&raw_file(axes, modes, values)) {
            let g = f.table.grid();
            let x: Vec<f64> = g.axes().iter().map(|a| 0.5 * (a.min() + a.max())).collect();
            let v = f.table.interpolate(0, &x);
            prop_assert!(!v.is_nan());
        }
    }
}

#[test]
fn nan_never_reaches_a_file_through_the_one_atomic_writer() {
    // encode() does not validate; write_bytes_atomic refuses the bytes anyway
    let mut f = small_file();
    f.table.values_mut()[14] = f64::NAN; // mode 1, node 2 (12 nodes per mode)
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("nan.vf");
    for p in [Precision::F32, Precision::F64] {
        let e = write_bytes_atomic(&path, &encode(&f, p)).unwrap_err();
        assert!(matches!(e, StorageError::NanInData { .. }), "{e}");
        assert!(e.to_string().contains("mode 1, node 2"), "{e}");
        assert!(!path.exists());
    }
    // a -inf and a corrupt .vf are refused too; other bytes are written as they are
    f.table.values_mut()[14] = f64::NEG_INFINITY;
    assert!(matches!(
        write_bytes_atomic(&path, &encode(&f, Precision::F64)),
        Err(StorageError::NegativeInfinity { .. })
    ));
    let mut bytes = encode(&small_file(), Precision::F64);
    let last = bytes.len() - 1;
    bytes[last] ^= 1;
    assert!(matches!(write_bytes_atomic(&path, &bytes), Err(StorageError::ChecksumMismatch { .. })));
    assert!(!path.exists());
    write_bytes_atomic(&path, b"not a value function").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"not a value function");
}

#[test]
fn infinities_survive_storage_at_both_precisions() {
    let grid = small_grid();
    let n = grid.len();
    // all infinite in mode 0, alternating in mode 1, and the largest finite f32 / f64
    let mut values = vec![f64::INFINITY; 2 * n];
    for (k, v) in values[n..].iter_mut().enumerate() {
        if k % 2 == 0 {
            *v = k as f64;
        }
    }
    values[n + 2] = f32::MAX as f64;
    let file = VfFile::new(ValueTable::new(grid.clone(), 2, values.clone()).unwrap());
    for p in [Precision::F32, Precision::F64] {
        let back = decode(&encode(&file, p)).unwrap();
        for (i, (&a, &b)) in values.iter().zip(back.table.values()).enumerate() {
            assert_eq!(a.is_infinite(), b.is_infinite(), "{p:?} entry {i}: {a} -> {b}");
            assert!(b == f64::INFINITY || b.is_finite(), "{p:?} entry {i}: {b}");
            if a.is_finite() {
                assert!((a - b).abs() <= a.abs() * p.relative_error_bound(), "{p:?} entry {i}: {a} -> {b}");
            }
        }
    }
    // a finite value beyond f32 stays finite (stored as f64)
    let mut big = values;
    big[n + 4] = 1e300;
    let file = VfFile::new(ValueTable::new(grid, 2, big).unwrap());
    let back = decode(&encode(&file, Precision::F32)).unwrap();
    assert_eq!(back.table.values()[n + 4], 1e300);
    assert_eq!(back.table.values()[0], f64::INFINITY);
}

#[test]
fn a_nan_table_names_its_mode_and_node() {
    let grid = small_grid();
    let mut v = vec![0.0; 24];
    v[13] = f64::NAN;
    let e = ValueTable::new(grid, 2, v).unwrap_err();
    assert!(e.to_string().contains("mode 1, node 1"), "{e}");
}
