//! The fuzz targets: every input path of vfguide, each called as the tool
//! calls it, and what counts as a correct answer.

use std::io::Cursor;

use automaton::{apply_edits, diff, parse_spec, to_spec_toml, Automaton};
use grid::storage::{encode, ChannelData, NamedChannel, Precision, VfFile};
use grid::{Axis, Grid, ValueTable};
use guidance::stored::{self, SolveRecord, SolvedFor, CHANNEL_PARTITION, CHANNEL_POLICY};
use guidance::CoastRule;
use vfguide_cli::{files, query};

/// The name every fuzzed text or file is given; errors must contain it.
pub const ORIGIN: &str = "FUZZ-INPUT";

/// What a target does with one input.
pub type RunFn = fn(&[u8]) -> Result<(), Verdict>;

/// Why an input is a finding (beyond a panic or an allocation over bound).
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// The input was rejected with a proper error (not a finding).
    Rejected,
    /// A finding: what is wrong.
    Bad(String),
}

/// Input kind: which mutations apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// Text files and lines.
    Text,
    /// `.vf` bytes.
    Binary,
}

/// One fuzz target.
pub struct Target {
    /// Name for `--target`.
    pub name: &'static str,
    /// What it covers.
    pub what: &'static str,
    /// Input kind.
    pub kind: Kind,
    /// The valid inputs the mutations start from.
    pub seeds: fn() -> Vec<Vec<u8>>,
    /// The call.
    pub run: RunFn,
    /// Largest single allocation allowed for an input of `n` bytes.
    pub alloc_bound: fn(usize) -> usize,
}

/// All targets, in the order `cargo xtask fuzz` runs them.
pub fn all() -> Vec<Target> {
    vec![
        Target {
            name: "spec",
            what: "automaton spec TOML (automaton::parse_spec), then controllability and the spec round trip",
            kind: Kind::Text,
            seeds: spec_seeds,
            run: run_spec,
            alloc_bound: text_bound,
        },
        Target {
            name: "grid",
            what: "grid spec TOML (vfguide_cli::files::parse_grid: axes, coasting, goal), then axis lookups",
            kind: Kind::Text,
            seeds: grid_seeds,
            run: run_grid,
            alloc_bound: text_bound,
        },
        Target {
            name: "model",
            what: "linear-model TOML (synth::model::parse_model, with the zero-order-hold discretisation)",
            kind: Kind::Text,
            seeds: model_seeds,
            run: run_model,
            alloc_bound: text_bound,
        },
        Target {
            name: "query",
            what: "vfguide query JSON lines (vfguide_cli::query::parse_line and answer) on a line and a plane .vf",
            kind: Kind::Text,
            seeds: query_seeds,
            run: run_query,
            alloc_bound: text_bound,
        },
        Target {
            name: "edits",
            what: "edits JSON (vfguide_cli::files::parse_edits, automaton::apply_edits on three automata, diff)",
            kind: Kind::Text,
            seeds: edits_seeds,
            run: run_edits,
            alloc_bound: text_bound,
        },
        Target {
            name: "vf",
            what:
                ".vf bytes (grid::storage::decode via vfguide_cli::files::decode_vf, guidance::stored contract, reads)",
            kind: Kind::Binary,
            seeds: vf_seeds,
            run: run_vf,
            alloc_bound: vf_bound,
        },
    ]
}

/// Text inputs: a generous fixed allowance (an axis of the largest allowed
/// size is 80 MB) plus 64 bytes per input byte.
fn text_bound(n: usize) -> usize {
    (96 << 20) + 64 * n
}

/// `.vf` inputs: nothing may be allocated that the file's size does not
/// pay for (64 bytes per input byte plus 1 MiB).
fn vf_bound(n: usize) -> usize {
    (1 << 20) + 64 * n
}

fn root() -> std::path::PathBuf {
    crate::project_root()
}

fn read_dir_matching(dir: &str, keep: impl Fn(&str) -> bool) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(root().join(dir)) else { return out };
    let mut paths: Vec<_> = rd.flatten().map(|e| e.path()).collect();
    paths.sort();
    for p in paths {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if keep(&name) {
            if let Ok(b) = std::fs::read(&p) {
                out.push(b);
            }
        }
    }
    out
}

fn is_spec(name: &str) -> bool {
    // (catalogue scenario lists, `*-scenarios.toml`, are not automaton specs)
    name.ends_with(".toml") && !name.contains("grid") && !name.contains("model") && !name.contains("scenarios")
}

fn spec_seeds() -> Vec<Vec<u8>> {
    let mut v = read_dir_matching("fixtures/automata", is_spec);
    v.extend(read_dir_matching("examples", is_spec));
    v.sort();
    v.dedup();
    v
}

fn grid_seeds() -> Vec<Vec<u8>> {
    let mut v = read_dir_matching("examples", |n| n.ends_with("grid.toml"));
    v.extend(read_dir_matching("fixtures/bench", |n| n.ends_with(".toml")));
    // every axis kind and every optional key at least once
    v.push(
        br#"format = "vfguide-grid/1"
coast_s = 0.5
coast_max_s = 8.0
coast_ratio = 2.0
tolerance_s = 1e-9
infinity = "renormalize"

[[axis]]
kind = "geometric"
name = "x [ft]"
center = 0.0
inner_step = 5.0
ratio = 1.1
half_width = 1000.0
max_step = 60.0

[[axis]]
kind = "explicit"
name = "y [ft]"
points = [-100.0, -10.0, 0.0, 10.0, 100.0]

[[axis]]
kind = "periodic"
name = "psi [deg]"
min = 0.0
period = 360.0
n = 24

[goal]
position_tolerance_ft = 10.0
heading_tolerance_deg = 5.0
"#
        .to_vec(),
    );
    v.push(
        br#"format = "vfguide-grid/1"
infinity = "strict"
reads = "causal"

[[axis]]
kind = "logarithmic"
name = "r [ft]"
min = 1.0
max = 1000.0
n = 31
"#
        .to_vec(),
    );
    v
}

fn model_seeds() -> Vec<Vec<u8>> {
    read_dir_matching("examples", |n| n.ends_with("model.toml"))
}

fn query_seeds() -> Vec<Vec<u8>> {
    [
        &br#"{"trim": 12, "state": [-5.5]}"#[..],
        br#" { "state" : [1e3, 2, -3.25E-1] , "trim":3 } "#,
        br#"{"trim": 2, "state": [-1000.0, 300.0, 0.0]}"#,
        br#"{"trim": 21, "state": [5]}
{"trim": 1, "state": [19.99]}

{"trim": 12, "state": [0.0]}"#,
        br#"{"tr\u0069m": 1, "state": [2]}"#,
        br#"{"trim": 1, "state": []}"#,
        br#"{"trim": 3, "state": [1, 2, 3, 4, 5, 6]}"#,
        br#"[{"trim": 1}]"#,
    ]
    .iter()
    .map(|s| s.to_vec())
    .collect()
}

fn edits_seeds() -> Vec<Vec<u8>> {
    [
        &br#"[{"remove-trim": 3},
 {"remove-maneuver": {"from": 2, "to": 1}},
 {"add-trim": {"trim": {"id": 24, "velocity": 3.45}, "to": [1, 2], "from": [1]}},
 {"add-maneuver": {"from": 2, "to": 1, "duration_s": 3.0, "cost": 3.0, "displacement": [-1.0]}},
 {"set-accel-limits": {"accel_min": -0.5, "accel_max": 1.0}}]"#[..],
        br#"[{"remove-trim": 1}, {"remove-trim": 2}, {"remove-trim": 3}, {"remove-trim": 4}]"#,
        br#"[{"set-accel-limits": {"accel_min": -0.5, "accel_max": 1.0}}]"#,
        br#"[{"add-trim": {"trim": {"id": 99, "velocity": 50.0, "turn_rate_deg_s": 10.0}, "to": [1, 2, 3], "from": [1, 2, 3]}}]"#,
        br#"[{"add-maneuver": {"from": 1, "to": 3, "duration_s": 2.0, "cost": 2.0, "displacement": [80.0, 5.0], "heading_change_deg": 12.0}}]"#,
        br#"[{"remove-maneuver": {"from": 1, "to": 2}}, {"remove-maneuver": {"from": 2, "to": 1}}]"#,
        br#"[]"#,
    ]
    .iter()
    .map(|s| s.to_vec())
    .collect()
}

/// The automata edits are applied to: one per kinematics.
fn edit_automata() -> &'static [Automaton] {
    static A: std::sync::OnceLock<Vec<Automaton>> = std::sync::OnceLock::new();
    A.get_or_init(|| {
        ["di-nominal.toml", "longitudinal-nominal.toml", "lateral-nominal.toml"]
            .iter()
            .map(|f| {
                let p = root().join("fixtures/automata").join(f);
                let text = std::fs::read_to_string(&p).expect("fixture automaton");
                parse_spec(&text, f).expect("fixture automaton parses")
            })
            .collect()
    })
}

/// A `.vf` as `vfguide solve` writes it (metadata contract, embedded spec,
/// policy and partition channels), for automaton `a` on `grid`.
pub fn vf_file(a: &Automaton, grid: Grid, goal_id: u32, coast: CoastRule) -> VfFile {
    let modes = a.n_trims();
    let nodes = grid.len();
    let values: Vec<f64> = (0..modes * nodes)
        .map(|i| if i % 7 == 3 { f64::INFINITY } else { (i % nodes) as f64 * 0.5 + (i / nodes) as f64 })
        .collect();
    let table = ValueTable::new(grid, modes, values).expect("sizes match");
    let solved = SolvedFor {
        automaton: a.clone(),
        goal_trim: a.trim_index(goal_id).expect("goal trim"),
        position_tolerance_ft: 0.5,
        heading_tolerance_deg: 5.0,
        coast,
        infinity: dp::InfinityRule::Strict,
        reads: guidance::Reads::Blend,
        arrival: guidance::Arrival::Set,
    };
    let record = SolveRecord {
        solver: "fuzz seed".into(),
        tolerance: 1e-9,
        max_iterations: 100,
        iterations: 3,
        residual: 0.0,
        termination: dp::Termination::Converged,
        wall_s: 0.0,
        precision: Precision::F32,
        spec_file: "spec.toml".into(),
        grid_file: "grid.toml".into(),
        created_by: "xtask fuzz".into(),
    };
    let metadata = stored::metadata(&solved, &record);
    let extra = vec![
        NamedChannel {
            name: CHANNEL_POLICY.into(),
            data: ChannelData::U32((0..modes * nodes).map(|i| (i % 3) as u32).collect()),
        },
        NamedChannel { name: CHANNEL_PARTITION.into(), data: ChannelData::U64((0..nodes).map(|i| i as u64).collect()) },
    ];
    VfFile { metadata, table, extra }
}

/// The two `.vf` files the query target answers from (line, plane).
fn query_files() -> &'static [guidance::ValueFile] {
    static F: std::sync::OnceLock<Vec<guidance::ValueFile>> = std::sync::OnceLock::new();
    F.get_or_init(|| {
        vf_seed_files()
            .into_iter()
            .map(|f| guidance::ValueFile::new(f, "seed.vf").expect("seed is a valid file"))
            .collect()
    })
}

fn vf_seed_files() -> Vec<VfFile> {
    let a = edit_automata();
    let line = Grid::new(vec![Axis::uniform(-20.0, 20.0, 9).unwrap().named("x [ft]")]).unwrap();
    let plane = Grid::new(vec![
        Axis::uniform(-300.0, 300.0, 4).unwrap().named("x [ft]"),
        Axis::explicit(vec![-300.0, -10.0, 0.0, 10.0, 300.0]).unwrap().named("y [ft]"),
        Axis::periodic(0.0, 360.0, 4).unwrap().named("psi [deg]"),
    ])
    .unwrap();
    let vertical = Grid::new(vec![
        Axis::uniform(-500.0, 500.0, 3).unwrap().named("dx [ft]"),
        Axis::uniform(-100.0, 100.0, 3).unwrap().named("dz [ft]"),
    ])
    .unwrap();
    let id = |a: &Automaton| a.trims()[a.n_trims() / 2].id;
    vec![
        vf_file(&a[0], line, id(&a[0]), CoastRule::ToNextNode),
        vf_file(&a[2], plane, id(&a[2]), CoastRule::Geometric { min_s: 0.5, max_s: 8.0, ratio: 2.0 }),
        vf_file(&a[1], vertical, id(&a[1]), CoastRule::Fixed(1.0)),
    ]
}

fn vf_seeds() -> Vec<Vec<u8>> {
    let mut v = Vec::new();
    for f in vf_seed_files() {
        v.push(encode(&f, Precision::F32));
        v.push(encode(&f, Precision::F64));
        // quantised (format version 2): offsets, steps, stated bound and raw 2-byte codes
        v.push(encode(&f, Precision::U16));
        // two plateaus per mode: neighbouring codes differ by at most 2 (wrapping, +inf included),
        // so the codes take the varint-delta form
        let mut g = f;
        let n = g.table.grid().len();
        for (i, x) in g.table.values_mut().iter_mut().enumerate() {
            if x.is_finite() {
                *x = if i % n < n / 2 { 1.0 } else { 2.0 };
            }
        }
        v.push(encode(&g, Precision::U16));
    }
    v
}

/// The `.vf` seeds (for tests: both u16 code forms are among them).
#[cfg(test)]
pub fn vf_seed_bytes() -> Vec<Vec<u8>> {
    vf_seeds()
}

fn text(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(bytes)
}

/// An error message must name the input (the file); else a finding.
fn named(msg: String) -> Result<(), Verdict> {
    if msg.contains(ORIGIN) {
        Err(Verdict::Rejected)
    } else {
        Err(Verdict::Bad(format!("the error does not name the file: {msg}")))
    }
}

fn run_spec(bytes: &[u8]) -> Result<(), Verdict> {
    let t = text(bytes);
    let a = match parse_spec(&t, ORIGIN) {
        Ok(a) => a,
        Err(e) => return named(e.to_string()),
    };
    let _ = a.strongly_connected_components();
    for t in a.trims().iter().take(3) {
        let _ = a.controllability(t.id);
    }
    let back = to_spec_toml(&a);
    match parse_spec(&back, "round-trip") {
        Ok(b) if b.fingerprint() == a.fingerprint() => Ok(()),
        Ok(_) => Err(Verdict::Bad("the written spec parses to another automaton".into())),
        Err(e) => Err(Verdict::Bad(format!("an accepted spec does not round-trip: {e}\n{back}"))),
    }
}

fn run_grid(bytes: &[u8]) -> Result<(), Verdict> {
    let t = text(bytes);
    let g = match files::parse_grid(&t, ORIGIN) {
        Ok(g) => g,
        Err(e) => return named(e.to_string()),
    };
    for a in g.grid.axes() {
        let probes = [a.min(), a.max(), 0.5 * (a.min() + a.max()), a.min() - 1.0, f64::NAN, f64::INFINITY, -0.0];
        for x in probes {
            if let Some((i, j, f)) = a.locate(x) {
                if i >= a.len() || j >= a.len() || !(0.0..=1.0).contains(&f) {
                    return Err(Verdict::Bad(format!(
                        "locate({x}) = ({i}, {j}, {f}) on an axis of {} points",
                        a.len()
                    )));
                }
            }
        }
    }
    Ok(())
}

fn run_model(bytes: &[u8]) -> Result<(), Verdict> {
    let t = text(bytes);
    match synth::model::parse_model(&t, ORIGIN) {
        Ok(_) => Ok(()),
        Err(e) => named(e.to_string()),
    }
}

fn run_query(bytes: &[u8]) -> Result<(), Verdict> {
    for line in bytes.split(|&b| b == b'\n') {
        if let Ok(q) = query::parse_line(line.trim_ascii()) {
            if q.dim > grid::MAX_DIMS {
                return Err(Verdict::Bad(format!("a query with {} components", q.dim)));
            }
        }
    }
    for vf in query_files() {
        let mut out = Vec::new();
        let n = query::answer(vf, Cursor::new(bytes), &mut out).map_err(|e| Verdict::Bad(e.to_string()))?;
        let text = String::from_utf8(out).map_err(|_| Verdict::Bad("the answer is not UTF-8".into()))?;
        if text.lines().count() != n {
            return Err(Verdict::Bad(format!("{n} queries read, {} lines answered", text.lines().count())));
        }
        for l in text.lines() {
            if serde_json::from_str::<serde_json::Value>(l).is_err() {
                return Err(Verdict::Bad(format!("an answer line is not JSON: {l}")));
            }
        }
    }
    Ok(())
}

fn run_edits(bytes: &[u8]) -> Result<(), Verdict> {
    let t = text(bytes);
    let edits = match files::parse_edits(&t, ORIGIN) {
        Ok(e) => e,
        Err(e) => return named(e.to_string()),
    };
    for a in edit_automata() {
        match apply_edits(a, &edits) {
            Ok(b) => {
                let _ = diff(a, &b);
                let back = to_spec_toml(&b);
                if let Err(e) = parse_spec(&back, "edited") {
                    return Err(Verdict::Bad(format!("an edited automaton does not round-trip: {e}\n{back}")));
                }
            }
            Err(e) => {
                let m = e.to_string();
                if m.trim().is_empty() {
                    return Err(Verdict::Bad("empty error message".into()));
                }
            }
        }
    }
    Ok(())
}

fn run_vf(bytes: &[u8]) -> Result<(), Verdict> {
    let vf = match files::decode_vf(bytes, ORIGIN) {
        Ok(v) => v,
        Err(e) => return named(e.to_string()),
    };
    let table = vf.table();
    // whatever decodes (f32, f64 or quantised u16) holds no NaN and no -inf
    if let Some(i) = table.values().iter().position(|v| v.is_nan() || *v == f64::NEG_INFINITY) {
        return Err(Verdict::Bad(format!("decoded value {i} is {}", table.values()[i])));
    }
    let grid = table.grid();
    let mut probe = vec![0.0; grid.dim()];
    for m in 0..table.modes().min(4) {
        for (x, a) in probe.iter_mut().zip(grid.axes()) {
            *x = a.min();
        }
        let _ = vf.value(m, &probe);
        grid.node_coords(grid.len() - 1, &mut probe);
        let _ = vf.value(m, &probe);
    }
    let _ = vf.policy();
    let _ = vf.goal_trim();
    match vf.solved_for() {
        Ok(s) => {
            use dp::HybridProblem as _;
            let p = s.problem(grid);
            grid.node_coords(0, &mut probe);
            for m in 0..p.n_modes().min(4) {
                let _ = p.terminal(m, &probe);
                let mut n = 0usize;
                p.actions(m, &probe, |_| n += 1);
            }
            Ok(())
        }
        Err(e) => named(e.to_string()),
    }
}
