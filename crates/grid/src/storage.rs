//! The `.vf` value-function container: versioned, checksummed, atomic.
//!
//! A `.vf` file is a 24-byte header followed by a [postcard] payload
//! (`docs/FORMATS-vf.md` is the normative description):
//!
//! | offset | size | field                                                        |
//! |-------:|-----:|--------------------------------------------------------------|
//! | 0      | 8    | magic `b"VFGUIDE\0"`                                         |
//! | 8      | 2    | format version, u16 little-endian (1, or 2 for `u16` tables) |
//! | 10     | 2    | flags, u16 LE (bit 0 [`FLAG_F32`], bit 1 [`FLAG_U16`])       |
//! | 12     | 4    | CRC-32 (IEEE, as `crc32fast`) of the payload, u32 LE         |
//! | 16     | 8    | payload length in bytes, u64 LE                              |
//! | 24     | n    | payload: [`VfPayload`] encoded with postcard                 |
//!
//! Values are stored as `f64` (exact), `f32` or quantised `u16`
//! ([`Precision`]): `f32` rounds each finite value `v` to the nearest `f32`,
//! so the decoded value differs from `v` by at most `2^-24 |v|` (relative,
//! ≈ 6e-8) for `|v| >= 2^-126`, and by at most `2^-150` (absolute) below
//! that; `+inf` ("goal not reachable") is preserved exactly. A table holding
//! a finite value beyond the `f32` range (`|v| > 3.4e38`) is stored as `f64`
//! even when `f32` was asked for, so a finite value never becomes infinite.
//!
//! `u16` ([`QuantisedValues`], format version 2) stores each mode `m` as
//! codes `c` with `v = offset_m + c * step_m` for `c <= 65534` and `+inf`
//! for the reserved code 65535; `offset_m` is the mode's least finite value
//! and `step_m` its finite range over 65534. Every finite value is off by
//! at most half a step plus a floating-point margin
//! ([`QuantisedValues::mode_bound`]); the file states the largest such
//! bound over the modes ([`QuantisedValues::max_abs_error`], in the units
//! of the values: seconds for minimum-time tables), and [`decode`] checks
//! that the statement is the one the steps imply. No code decodes to `NaN`
//! or `-inf`. The codes are stored raw (2 bytes each) or as varint deltas
//! along the fastest axis ([`Codes`]), whichever is shorter.
//!
//! [`decode`] never panics: any byte string is either a valid [`VfFile`]
//! or a [`StorageError`] that says what is wrong.
//!
//! ```
//! use vfguide_grid::{Axis, Grid, ValueTable};
//! use vfguide_grid::storage::{decode, encode, Precision, VfFile, VfMetadata};
//!
//! let grid = Grid::new(vec![Axis::uniform(-10.0, 10.0, 21).unwrap().named("x")]).unwrap();
//! let values = (0..21).map(|i| (i as f64 - 10.0).abs()).collect();
//! let file = VfFile {
//!     metadata: VfMetadata { automaton_name: "di".into(), mode_ids: vec![7], ..Default::default() },
//!     table: ValueTable::new(grid, 1, values).unwrap(),
//!     extra: vec![],
//! };
//! let bytes = encode(&file, Precision::F64);
//! assert_eq!(decode(&bytes).unwrap(), file);
//! ```

use std::collections::HashSet;
use std::fmt::Write as _;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use serde::{Deserialize, Serialize};

use crate::{Axis, Grid, ValueTable};

/// The 8 bytes every `.vf` file starts with.
pub const MAGIC: [u8; 8] = *b"VFGUIDE\0";
/// The newest format version this build writes: version 2 adds quantised
/// `u16` tables ([`StoredValues::U16`]). A file is written at the oldest
/// version that holds it ([`format_version`]): `f32` and `f64` tables stay
/// version 1, byte for byte as before, so older builds keep reading them.
pub const FORMAT_VERSION: u16 = 2;
/// The format versions this build reads.
pub const SUPPORTED_VERSIONS: &[u16] = &[1, 2];
/// Length of the fixed header in bytes.
pub const HEADER_LEN: usize = 24;
/// Header flag: the table values are stored as `f32` (else `f64`).
pub const FLAG_F32: u16 = 1;
/// Header flag: the table values are quantised `u16` codes (format version
/// 2 and later; never together with [`FLAG_F32`]).
pub const FLAG_U16: u16 = 2;
/// All flag bits this build understands; any other set bit is rejected.
pub const KNOWN_FLAGS: u16 = FLAG_F32 | FLAG_U16;
/// The `u16` code of `+inf` (unreachable): the one reserved code.
pub const U16_INFINITY: u16 = u16::MAX;
/// The largest `u16` code of a finite value: a mode's finite range is cut
/// into this many steps.
pub const U16_MAX_FINITE: u16 = u16::MAX - 1;
/// Floating-point margin of the `u16` error bound, relative to the largest
/// magnitude of a mode (`2^-44`, about 5.7e-14): covers the rounding of
/// encoding and decoding in `f64` (at most about `2^-50`), see
/// [`QuantisedValues::mode_bound`].
pub const U16_ROUNDING_MARGIN: f64 = 1.0 / 17_592_186_044_416.0; // 2^-44

/// The format version a table stored at `precision` is written as: 2 for
/// [`Precision::U16`], 1 otherwise.
pub fn format_version(precision: Precision) -> u16 {
    match precision {
        Precision::U16 => 2,
        Precision::F32 | Precision::F64 => 1,
    }
}

/// Precision of the stored table values.
///
/// `F32` (the default for files) halves the size; each finite value is
/// rounded to the nearest `f32` (relative error at most `2^-24 ≈ 6e-8`,
/// absolute `2^-150` for `|v| < 2^-126`), infinities are kept exactly.
/// `F64` is lossless. `U16` halves the `f32` size again: per-mode linear
/// quantisation with an absolute bound stated in the file
/// ([`QuantisedValues`]), infinities kept exactly by a reserved code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Precision {
    /// 4 bytes per value, rounded to nearest.
    #[default]
    F32,
    /// 8 bytes per value, exact.
    F64,
    /// 16-bit codes (at most 2 bytes per value, [`Codes`]): per-mode offset and step, absolute error at most
    /// half a step (stated in the file, [`QuantisedValues::max_abs_error`]).
    U16,
}

impl Precision {
    /// The largest relative rounding error of a finite, normal value stored
    /// at this precision (`2^-24` for `F32`, `0` for `F64`; `+inf` for
    /// `U16`, whose bound is absolute: a value within half a step of a
    /// mode's least value may decode to it).
    pub fn relative_error_bound(self) -> f64 {
        match self {
            Precision::F32 => f64::powi(2.0, -24),
            Precision::F64 => 0.0,
            Precision::U16 => f64::INFINITY,
        }
    }
}

/// Descriptive metadata stored with a value function.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct VfMetadata {
    /// Name of the maneuver automaton the values were computed for.
    pub automaton_name: String,
    /// Fingerprint (e.g. a hash of the canonical spec) of that automaton, so a
    /// consumer can tell whether a value function matches the automaton it flies.
    pub automaton_fingerprint: String,
    /// User trim id of each mode, in mode order: `mode_ids[m]` is the trim of
    /// table mode `m`. Either empty (mode `m` is trim `m`) or one distinct id per mode.
    pub mode_ids: Vec<u32>,
    /// Units: state component (or `"cost"`) -> unit, e.g. `("x", "ft")`, `("cost", "s")`.
    pub units: Vec<(String, String)>,
    /// Free-form solver settings and results: tolerance, iterations, residual, wall time...
    pub solver: Vec<(String, String)>,
    /// Tool and version that wrote the file, e.g. `"vfguide 0.1.0"`.
    pub created_by: String,
}

impl VfMetadata {
    /// The table mode of user trim `trim_id` (identity when `mode_ids` is empty).
    pub fn mode_of(&self, trim_id: u32, modes: usize) -> Option<usize> {
        if self.mode_ids.is_empty() {
            let m = usize::try_from(trim_id).ok()?;
            return (m < modes).then_some(m);
        }
        self.mode_ids.iter().position(|&t| t == trim_id)
    }

    /// The user trim id of table mode `mode` (identity when `mode_ids` is empty).
    pub fn trim_of(&self, mode: usize) -> Option<u32> {
        if self.mode_ids.is_empty() {
            return u32::try_from(mode).ok();
        }
        self.mode_ids.get(mode).copied()
    }

    /// The unit of a state component or of `"cost"`, if recorded.
    pub fn unit(&self, component: &str) -> Option<&str> {
        self.units.iter().find(|(c, _)| c == component).map(|(_, u)| u.as_str())
    }

    /// A solver setting, if recorded.
    pub fn solver_setting(&self, key: &str) -> Option<&str> {
        self.solver.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// Data of a per-node extra channel.
///
/// A channel holds either one entry per grid node (`grid.len()` entries) or
/// one per (mode, node), mode-major (`modes * grid.len()` entries), like the
/// value table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ChannelData {
    /// Unsigned 64-bit entries, e.g. the partition function: bit `q` set when
    /// the nominal policy from this node relies on trim (mode) `q`.
    U64(Vec<u64>),
    /// `f32` entries (no `NaN`; use `+inf` for "none").
    F32(Vec<f32>),
    /// Unsigned 32-bit entries, e.g. the policy: index of the optimal primitive.
    U32(Vec<u32>),
}

impl ChannelData {
    /// Number of entries.
    pub fn len(&self) -> usize {
        match self {
            ChannelData::U64(v) => v.len(),
            ChannelData::F32(v) => v.len(),
            ChannelData::U32(v) => v.len(),
        }
    }

    /// True when the channel has no entries.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Name of the entry type (`"u64"`, `"f32"`, `"u32"`), for reports.
    pub fn type_name(&self) -> &'static str {
        match self {
            ChannelData::U64(_) => "u64",
            ChannelData::F32(_) => "f32",
            ChannelData::U32(_) => "u32",
        }
    }
}

/// A named per-node extra stored beside the value table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedChannel {
    /// Channel name, unique within a file, e.g. `"partition"` or `"policy"`.
    pub name: String,
    /// The entries.
    pub data: ChannelData,
}

/// Table values as stored: `f32`, `f64` or quantised `u16`, mode-major like
/// [`ValueTable::values`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum StoredValues {
    /// Values rounded to `f32`.
    F32(Vec<f32>),
    /// Values as `f64`.
    F64(Vec<f64>),
    /// Values quantised to `u16` codes (format version 2 and later).
    U16(QuantisedValues),
}

mod file;
mod quantise;

pub use file::{read, read_with_bound, write_atomic, write_bytes_atomic};
pub use quantise::{Codes, QuantisedValues};

/// The value table as stored in the payload.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StoredTable {
    /// The grid (its axes, with names, breakpoints and periods).
    pub grid: Grid,
    /// Number of modes.
    pub modes: u64,
    /// `modes * grid.len()` values, mode-major.
    pub values: StoredValues,
}

/// The postcard-encoded payload of a `.vf` file (format version 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VfPayload {
    /// Descriptive metadata.
    pub metadata: VfMetadata,
    /// The value table.
    pub table: StoredTable,
    /// Per-node extra channels.
    pub extra: Vec<NamedChannel>,
}

// Borrowing mirrors of the payload types: same serde shape, no copy of the
// grid or of f64 values when encoding.
#[derive(Serialize)]
struct PayloadRef<'a> {
    metadata: &'a VfMetadata,
    table: TableRef<'a>,
    extra: &'a [NamedChannel],
}

#[derive(Serialize)]
struct TableRef<'a> {
    grid: &'a Grid,
    modes: u64,
    values: ValuesRef<'a>,
}

#[derive(Serialize)]
enum ValuesRef<'a> {
    F32(Vec<f32>),
    F64(&'a [f64]),
    U16(QuantisedValues),
}

/// A value function with its metadata and extra channels, as held in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct VfFile {
    /// Descriptive metadata.
    pub metadata: VfMetadata,
    /// The value table (grid, modes, values).
    pub table: ValueTable,
    /// Per-node extra channels (partition function, policy...).
    pub extra: Vec<NamedChannel>,
}

impl VfFile {
    /// A file with the given table, default metadata and no channels.
    pub fn new(table: ValueTable) -> Self {
        Self { metadata: VfMetadata::default(), table, extra: Vec::new() }
    }

    /// The channel called `name`, if any.
    pub fn channel(&self, name: &str) -> Option<&NamedChannel> {
        self.extra.iter().find(|c| c.name == name)
    }

    /// Check what [`decode`] checks beyond the bytes: no `NaN` or `-inf`
    /// values, `mode_ids` empty or one distinct id per mode, channel names
    /// unique and channel sizes `grid.len()` or `modes * grid.len()`, no
    /// `NaN` in `f32` channels. [`write_atomic`] calls it before writing.
    ///
    /// # Errors
    /// The first violation found.
    pub fn validate(&self) -> Result<(), StorageError> {
        let t = &self.table;
        let nodes = t.grid().len();
        check_values(t.values().iter().copied(), nodes)?;
        check_metadata(&self.metadata, t.modes())?;
        check_channels(&self.extra, nodes, t.modes())
    }
}

/// What the fixed 24-byte header says (see [`read_header`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct VfHeader {
    /// Format version.
    pub version: u16,
    /// Raw flag bits.
    pub flags: u16,
    /// Stored CRC-32 of the payload.
    pub crc32: u32,
    /// Payload length in bytes.
    pub payload_len: u64,
}

impl VfHeader {
    /// Precision of the stored values, from the flags ([`read_header`]
    /// rejects both flags set).
    pub fn precision(&self) -> Precision {
        if self.flags & FLAG_U16 != 0 {
            Precision::U16
        } else if self.flags & FLAG_F32 != 0 {
            Precision::F32
        } else {
            Precision::F64
        }
    }

    /// Total file length the header announces (header + payload), saturating.
    pub fn file_len(&self) -> u64 {
        self.payload_len.saturating_add(HEADER_LEN as u64)
    }

    /// The 24 header bytes.
    pub fn to_bytes(&self) -> [u8; HEADER_LEN] {
        let mut h = [0u8; HEADER_LEN];
        h[0..8].copy_from_slice(&MAGIC);
        h[8..10].copy_from_slice(&self.version.to_le_bytes());
        h[10..12].copy_from_slice(&self.flags.to_le_bytes());
        h[12..16].copy_from_slice(&self.crc32.to_le_bytes());
        h[16..24].copy_from_slice(&self.payload_len.to_le_bytes());
        h
    }
}

/// Why a `.vf` file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum StorageError {
    /// The bytes do not start with the `.vf` magic.
    #[error("not a vfguide value-function file: expected it to start with \"VFGUIDE\\0\", found {found}")]
    NotVfFile {
        /// The first bytes found, in hex and as text.
        found: String,
    },
    /// The format version is not one this build reads.
    #[error(
        "unsupported .vf format version {found}: this build reads version(s) {supported}{hint}",
        supported = fmt_versions(SUPPORTED_VERSIONS),
        hint = version_hint(.found)
    )]
    UnsupportedVersion {
        /// Version found in the header.
        found: u16,
    },
    /// Header flag bits this build does not know.
    #[error("unsupported .vf header flags {flags:#06x}: this build knows only {KNOWN_FLAGS:#06x} (written by a newer vfguide, or corrupt)")]
    UnsupportedFlags {
        /// Flags found.
        flags: u16,
    },
    /// The file is shorter than its header says (e.g. an interrupted copy).
    #[error("truncated .vf file: expected {expected} bytes, got {got}")]
    Truncated {
        /// Bytes expected (the header, or header plus announced payload).
        expected: u64,
        /// Bytes present.
        got: u64,
    },
    /// The file is longer than its header says.
    #[error("corrupt .vf file: the header announces {expected} bytes, the file has {got} (trailing data)")]
    TrailingBytes {
        /// Bytes announced by the header.
        expected: u64,
        /// Bytes present.
        got: u64,
    },
    /// The payload does not match its CRC-32.
    #[error("corrupt .vf file: payload checksum mismatch (header says {stored:#010x}, payload has {computed:#010x})")]
    ChecksumMismatch {
        /// CRC stored in the header.
        stored: u32,
        /// CRC of the payload bytes.
        computed: u32,
    },
    /// The payload passed the checksum but is not a valid payload of its version.
    #[error("corrupt .vf file: cannot decode the payload: {0}")]
    Decode(String),
    /// The payload decodes but is inconsistent (bad axis, flags vs data, mode ids, channels...).
    #[error("invalid .vf file: {0}")]
    Invalid(String),
    /// The number of values does not match grid nodes times modes.
    #[error("table size mismatch: {got} values, but the grid has {nodes} nodes times {modes} modes")]
    TableSizeMismatch {
        /// Values present.
        got: u64,
        /// Grid nodes.
        nodes: u64,
        /// Modes.
        modes: u64,
    },
    /// A channel has neither one entry per node nor one per (mode, node).
    #[error(
        "channel `{name}` has {got} entries, expected {nodes} (one per node) or {nodes} x {modes} (per mode and node)"
    )]
    ChannelSizeMismatch {
        /// Channel name.
        name: String,
        /// Entries present.
        got: u64,
        /// Grid nodes.
        nodes: u64,
        /// Modes.
        modes: u64,
    },
    /// A `NaN` where numbers are expected.
    #[error("NaN in {location}: values must be finite or +inf")]
    NanInData {
        /// Where: table entry (mode, node) or channel entry.
        location: String,
    },
    /// A `-inf` value in the table.
    #[error("-inf in {location}: values must be finite or +inf")]
    NegativeInfinity {
        /// Where: table entry (mode, node).
        location: String,
    },
    /// An operating-system error while reading or writing `path`.
    #[error("cannot {op} {}: {source}", path.display())]
    Io {
        /// What was being done ("read", "create", "write", "sync", "rename"...).
        op: &'static str,
        /// The file concerned.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: io::Error,
    },
}

fn version_hint(found: &u16) -> &'static str {
    if *found > FORMAT_VERSION {
        " (the file was written by a newer vfguide)"
    } else {
        ""
    }
}

fn fmt_versions(v: &[u16]) -> String {
    v.iter().map(u16::to_string).collect::<Vec<_>>().join(", ")
}

/// Encode a value function as the bytes of a `.vf` file.
///
/// With [`Precision::F32`] each finite value is rounded to the nearest `f32`
/// (see the module docs for the bound); if a finite value does not fit in
/// `f32` the table is stored as `f64` instead. With [`Precision::U16`] the
/// table is quantised ([`QuantisedValues::quantise`]) and written as format
/// version 2; when it cannot be (a `NaN` or `-inf`, or a finite range
/// beyond `f64`, or below 1.5e-304 without being 0) it is stored as `f64`
/// instead. The header flags always say what was stored. The table is not
/// validated: a `NaN` put in through [`ValueTable::values_mut`] is written
/// (as `f64` when `u16` was asked for) and [`decode`] will reject it;
/// [`write_atomic`] validates first.
pub fn encode(file: &VfFile, precision: Precision) -> Vec<u8> {
    let t = &file.table;
    let values = match precision {
        Precision::F32 if t.values().iter().all(|v| !v.is_finite() || v.abs() <= f32::MAX as f64) => {
            ValuesRef::F32(t.values().iter().map(|&v| v as f32).collect())
        }
        Precision::U16 => QuantisedValues::quantise(t).map_or(ValuesRef::F64(t.values()), ValuesRef::U16),
        _ => ValuesRef::F64(t.values()),
    };
    let (flags, stored) = match values {
        ValuesRef::F32(_) => (FLAG_F32, Precision::F32),
        ValuesRef::F64(_) => (0, Precision::F64),
        ValuesRef::U16(_) => (FLAG_U16, Precision::U16),
    };
    let payload = PayloadRef {
        metadata: &file.metadata,
        table: TableRef { grid: t.grid(), modes: t.modes() as u64, values },
        extra: &file.extra,
    };
    // Serializing plain data into a Vec cannot fail in postcard (all our
    // sequences have known lengths and the output grows as needed).
    let body = postcard::to_allocvec(&payload).expect("postcard serialization of a VfPayload cannot fail");
    let header = VfHeader {
        version: format_version(stored),
        flags,
        crc32: crc32fast::hash(&body),
        payload_len: body.len() as u64,
    };
    let mut out = Vec::with_capacity(HEADER_LEN + body.len());
    out.extend_from_slice(&header.to_bytes());
    out.extend_from_slice(&body);
    out
}

/// Parse and check the fixed header: magic, version, flags.
///
/// Needs only the first [`HEADER_LEN`] bytes (so `inspect` can read the
/// header of a large file without loading it); it does not check the
/// payload length or checksum, [`decode`] does.
///
/// # Errors
/// [`StorageError::NotVfFile`], [`StorageError::UnsupportedVersion`],
/// [`StorageError::UnsupportedFlags`], [`StorageError::Invalid`] for both
/// precision flags set or the `u16` flag in a version-1 file, or
/// [`StorageError::Truncated`] when fewer than 24 bytes are given.
pub fn read_header(bytes: &[u8]) -> Result<VfHeader, StorageError> {
    let n = bytes.len().min(MAGIC.len());
    if bytes[..n] != MAGIC[..n] {
        return Err(StorageError::NotVfFile { found: describe_bytes(bytes) });
    }
    if bytes.len() >= 10 {
        let version = u16::from_le_bytes([bytes[8], bytes[9]]);
        if !SUPPORTED_VERSIONS.contains(&version) {
            return Err(StorageError::UnsupportedVersion { found: version });
        }
    }
    if bytes.len() < HEADER_LEN {
        return Err(StorageError::Truncated { expected: HEADER_LEN as u64, got: bytes.len() as u64 });
    }
    let le16 = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
    let mut b4 = [0u8; 4];
    b4.copy_from_slice(&bytes[12..16]);
    let mut b8 = [0u8; 8];
    b8.copy_from_slice(&bytes[16..24]);
    let header = VfHeader {
        version: le16(8),
        flags: le16(10),
        crc32: u32::from_le_bytes(b4),
        payload_len: u64::from_le_bytes(b8),
    };
    if header.flags & !KNOWN_FLAGS != 0 {
        return Err(StorageError::UnsupportedFlags { flags: header.flags });
    }
    if header.flags & FLAG_F32 != 0 && header.flags & FLAG_U16 != 0 {
        return Err(StorageError::Invalid(format!(
            "header flags {:#06x} say both f32 and u16 values (at most one precision flag may be set)",
            header.flags
        )));
    }
    if header.flags & FLAG_U16 != 0 && header.version < format_version(Precision::U16) {
        return Err(StorageError::Invalid(format!(
            "header flags {:#06x} say u16 values, which format version {} does not have (u16 tables are \
             version {} and later)",
            header.flags,
            header.version,
            format_version(Precision::U16)
        )));
    }
    Ok(header)
}

/// Decode the bytes of a `.vf` file, checking everything: header, length,
/// checksum, payload structure, axes, table size, `NaN`, metadata and channels.
///
/// Never panics, whatever the bytes.
///
/// # Errors
/// A [`StorageError`] saying what is wrong (see its variants).
pub fn decode(bytes: &[u8]) -> Result<VfFile, StorageError> {
    decode_with_bound(bytes).map(|(file, _)| file)
}

/// How a decoded file's values were stored, and what storing them lost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StoredPrecision {
    /// The precision the values were stored at (the header flags).
    pub precision: Precision,
    /// For [`Precision::U16`], the stated worst-case absolute error of a
    /// finite value ([`QuantisedValues::max_abs_error`], checked against the
    /// steps; in the units of the values); `None` for `f32` (relative bound,
    /// [`Precision::relative_error_bound`]) and `f64` (exact).
    pub max_abs_error: Option<f64>,
}

/// [`decode`], also saying how the values were stored
/// ([`StoredPrecision`]: the stated error bound of a `u16` table).
///
/// # Errors
/// As [`decode`].
pub fn decode_with_bound(bytes: &[u8]) -> Result<(VfFile, StoredPrecision), StorageError> {
    let header = read_header(bytes)?;
    let got = bytes.len() as u64;
    let expected = header.file_len();
    if got < expected {
        return Err(StorageError::Truncated { expected, got });
    }
    if got > expected {
        return Err(StorageError::TrailingBytes { expected, got });
    }
    let body = &bytes[HEADER_LEN..];
    let computed = crc32fast::hash(body);
    if computed != header.crc32 {
        return Err(StorageError::ChecksumMismatch { stored: header.crc32, computed });
    }
    let (payload, rest) =
        postcard::take_from_bytes::<VfPayload>(body).map_err(|e| StorageError::Decode(e.to_string()))?;
    if !rest.is_empty() {
        return Err(StorageError::Decode(format!("{} unused bytes after the payload", rest.len())));
    }
    from_payload(payload, header.precision())
}

fn from_payload(p: VfPayload, precision: Precision) -> Result<(VfFile, StoredPrecision), StorageError> {
    let VfPayload { metadata, table, extra } = p;
    let stored_precision = match table.values {
        StoredValues::F32(_) => Precision::F32,
        StoredValues::F64(_) => Precision::F64,
        StoredValues::U16(_) => Precision::U16,
    };
    if stored_precision != precision {
        return Err(StorageError::Invalid(format!(
            "the header flags say {precision:?} values, the payload holds {stored_precision:?}"
        )));
    }
    for (k, axis) in table.grid.axes().iter().enumerate() {
        check_axis(k, axis)?;
    }
    let nodes = table.grid.len() as u64;
    let got = match &table.values {
        StoredValues::F32(v) => v.len(),
        StoredValues::F64(v) => v.len(),
        StoredValues::U16(q) => q.len(),
    } as u64;
    let modes = table.modes;
    if modes == 0 || nodes.checked_mul(modes) != Some(got) {
        return Err(StorageError::TableSizeMismatch { got, nodes, modes });
    }
    // got == nodes * modes fits in memory, so modes fits in usize
    let modes_usize = usize::try_from(modes).map_err(|_| StorageError::TableSizeMismatch { got, nodes, modes })?;
    let mut max_abs_error = None;
    let values: Vec<f64> = match table.values {
        StoredValues::F32(v) => v.into_iter().map(f64::from).collect(),
        StoredValues::F64(v) => v,
        StoredValues::U16(q) => {
            max_abs_error = Some(q.max_abs_error);
            q.decode_values(modes, nodes)?
        }
    };
    let n = table.grid.len();
    check_values(values.iter().copied(), n)?;
    check_metadata(&metadata, modes_usize)?;
    check_channels(&extra, n, modes_usize)?;
    let table = ValueTable::new(table.grid, modes_usize, values).map_err(|e| StorageError::Invalid(e.to_string()))?;
    Ok((VfFile { metadata, table, extra }, StoredPrecision { precision, max_abs_error }))
}

/// An axis decoded by serde is trusted blindly by `Axis`; accept it only if
/// it is exactly what one of the constructors builds from its public data.
fn check_axis(k: usize, a: &Axis) -> Result<(), StorageError> {
    let bad = |why: String| {
        let name = if a.name().is_empty() { String::new() } else { format!(" `{}`", a.name()) };
        Err(StorageError::Invalid(format!("axis {k}{name}: {why}")))
    };
    let p = a.points();
    if p.len() < 2 {
        return bad(format!("needs at least 2 breakpoints, has {}", p.len()));
    }
    let (lo, hi, n) = (p[0], p[p.len() - 1], p.len());
    let rebuilt = match a.period() {
        Some(period) => Axis::periodic(lo, period, n).map(|b| vec![b]),
        None => Axis::explicit(p.to_vec()).map(|b| {
            let mut v = vec![b];
            v.extend(Axis::uniform(lo, hi, n).ok());
            v
        }),
    };
    match rebuilt {
        Err(e) => bad(e.to_string()),
        Ok(cands) if cands.iter().any(|b| b.clone().named(a.name()) == *a) => Ok(()),
        Ok(_) => bad("breakpoints, period and lookup data are inconsistent".into()),
    }
}

fn table_location(i: usize, nodes: usize) -> String {
    match (i.checked_div(nodes), i.checked_rem(nodes)) {
        (Some(m), Some(n)) => format!("table entry {i} (mode {m}, node {n})"),
        _ => format!("table entry {i}"),
    }
}

fn check_values(values: impl Iterator<Item = f64>, nodes: usize) -> Result<(), StorageError> {
    for (i, v) in values.enumerate() {
        if v.is_nan() {
            return Err(StorageError::NanInData { location: table_location(i, nodes) });
        }
        if v == f64::NEG_INFINITY {
            return Err(StorageError::NegativeInfinity { location: table_location(i, nodes) });
        }
    }
    Ok(())
}

fn check_metadata(m: &VfMetadata, modes: usize) -> Result<(), StorageError> {
    if !m.mode_ids.is_empty() && m.mode_ids.len() != modes {
        return Err(StorageError::Invalid(format!(
            "metadata lists {} mode ids, the table has {modes} modes",
            m.mode_ids.len()
        )));
    }
    let mut seen = HashSet::new();
    if let Some(d) = m.mode_ids.iter().find(|&&id| !seen.insert(id)) {
        return Err(StorageError::Invalid(format!("trim id {d} appears twice in the mode ids")));
    }
    Ok(())
}

fn check_channels(extra: &[NamedChannel], nodes: usize, modes: usize) -> Result<(), StorageError> {
    let mut seen = HashSet::new();
    for c in extra {
        if !seen.insert(c.name.as_str()) {
            return Err(StorageError::Invalid(format!("channel `{}` appears twice", c.name)));
        }
        let len = c.data.len();
        if len != nodes && Some(len) != nodes.checked_mul(modes) {
            return Err(StorageError::ChannelSizeMismatch {
                name: c.name.clone(),
                got: len as u64,
                nodes: nodes as u64,
                modes: modes as u64,
            });
        }
        if let ChannelData::F32(v) = &c.data {
            if let Some(i) = v.iter().position(|x| x.is_nan()) {
                return Err(StorageError::NanInData { location: format!("channel `{}` entry {i}", c.name) });
            }
        }
    }
    Ok(())
}

/// The first bytes in hex and as escaped text, e.g. `7b 22 72 6f 77 73 22 3a ("{\"rows\":")`.
fn describe_bytes(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "an empty file".into();
    }
    let head = &bytes[..bytes.len().min(8)];
    let mut s = String::new();
    for (i, b) in head.iter().enumerate() {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{b:02x}");
    }
    let text: String = head.iter().flat_map(|&b| std::ascii::escape_default(b)).map(char::from).collect();
    let _ = write!(s, " (\"{text}\")");
    s
}

#[cfg(test)]
mod tests;
