//! Tests of the `.vf` contract: writer and reader round trips, errors that
//! name the file and key.

use super::*;
use automaton::{Automaton, Kinematics, ManeuverModel, Trim};
use dp::{InfinityRule, Termination};
use grid::storage::{decode, encode, ChannelData, NamedChannel, Precision, VfFile};
use grid::{Axis, Grid, ValueTable};

use crate::law::ValueSource;
use crate::ma::CoastRule;
use crate::view::ModeMap;

fn line() -> Automaton {
    let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    Automaton::fully_connected("line", Kinematics::Line, model, vec![Trim::new(4, -1.0), Trim::new(7, 1.0)]).unwrap()
}

fn solved() -> SolvedFor {
    SolvedFor {
        automaton: line(),
        goal_trim: 1,
        position_tolerance_ft: 0.25,
        heading_tolerance_deg: 0.0,
        coast: CoastRule::ToNextNode,
        infinity: InfinityRule::Renormalize { min_weight: 1e-6 },
        reads: crate::ma::Reads::Blend,
        arrival: crate::ma::Arrival::Set,
    }
}

fn record() -> SolveRecord {
    SolveRecord {
        solver: "value iteration".into(),
        tolerance: 1e-9,
        max_iterations: 100,
        iterations: 12,
        residual: 0.0,
        termination: Termination::Converged,
        wall_s: 0.0123,
        precision: Precision::F64,
        spec_file: "line.toml".into(),
        grid_file: "grid.toml".into(),
        created_by: "test".into(),
    }
}

/// Two trims on `[0, 2]` (3 nodes); node 2 of each unreached.
fn file(s: &SolvedFor) -> VfFile {
    let grid = Grid::new(vec![Axis::uniform(0.0, 2.0, 3).unwrap()]).unwrap();
    let inf = f64::INFINITY;
    let table = ValueTable::new(grid, 2, vec![1.0, 2.0, inf, 3.0, 4.0, inf]).unwrap();
    VfFile { metadata: metadata(s, &record()), table, extra: Vec::new() }
}

fn with(vf: &VfFile, key: &str, value: Option<&str>) -> VfFile {
    let mut vf = vf.clone();
    vf.metadata.solver.retain(|(k, _)| k != key);
    if let Some(v) = value {
        vf.metadata.solver.push((key.into(), v.into()));
    }
    vf
}

#[test]
fn written_metadata_reads_back_as_the_same_problem() {
    let s = solved();
    let bytes = encode(&file(&s), Precision::F64);
    let vf = ValueFile::new(decode(&bytes).unwrap(), "x.vf").unwrap();
    assert_eq!(vf.solved_for().unwrap(), s);
    assert_eq!(vf.rule(), s.infinity);
    let p = s.problem(vf.table().grid());
    assert_eq!(dp::HybridProblem::n_modes(&p), 2);
    assert_eq!(dp::HybridProblem::terminal(&p, 1, &[0.25]), Some(0.0));
    assert_eq!(s.goal().trims, vec![1]);
    assert_eq!(s.goal_trim_id(), 7);
}

#[test]
fn causal_reads_are_recorded_and_blend_reads_leave_the_bytes_alone() {
    let blend = solved();
    assert_eq!(file(&blend).metadata.solver_setting(META_READS), None);
    let causal = SolvedFor { reads: crate::ma::Reads::Causal, ..solved() };
    let bytes = encode(&file(&causal), Precision::F64);
    let vf = ValueFile::new(decode(&bytes).unwrap(), "c.vf").unwrap();
    assert_eq!(vf.metadata().solver_setting(META_READS), Some("causal"));
    let back = vf.solved_for().unwrap();
    assert_eq!(back, causal);
    assert_eq!(back.problem(vf.table().grid()).reads(), crate::ma::Reads::Causal);
    let msg = ValueFile::new(with(vf.file(), META_READS, Some("sharp")), "r.vf")
        .unwrap()
        .solved_for()
        .unwrap_err()
        .to_string();
    assert!(msg.contains("`reads` = \"sharp\"") && msg.contains("`blend` or `causal`"), "{msg}");
}

#[test]
fn a_pose_arrival_is_recorded_and_the_default_leaves_the_bytes_alone() {
    assert_eq!(file(&solved()).metadata.solver_setting(META_ARRIVAL), None);
    let pose = SolvedFor { arrival: crate::ma::Arrival::Pose, ..solved() };
    let bytes = encode(&file(&pose), Precision::F64);
    let vf = ValueFile::new(decode(&bytes).unwrap(), "p.vf").unwrap();
    assert_eq!(vf.metadata().solver_setting(META_ARRIVAL), Some("pose"));
    let back = vf.solved_for().unwrap();
    assert_eq!(back, pose);
    assert_eq!(back.problem(vf.table().grid()).arrival(), crate::ma::Arrival::Pose);
    let msg = ValueFile::new(with(vf.file(), META_ARRIVAL, Some("centre")), "a.vf")
        .unwrap()
        .solved_for()
        .unwrap_err()
        .to_string();
    assert!(msg.contains("a.vf") && msg.contains("`arrival` = \"centre\"") && msg.contains("`set` or `pose`"), "{msg}");
}

#[test]
fn the_keys_and_values_are_those_vfguide_solve_writes() {
    let md = metadata(&solved(), &record());
    let keys: Vec<&str> = md.solver.iter().map(|(k, _)| k.as_str()).collect();
    assert_eq!(
        keys,
        [
            "solver",
            "tolerance",
            "max_iterations",
            "infinity_rule",
            "iterations",
            "residual",
            "termination",
            "wall_s",
            "goal_trim",
            "goal_tolerance_ft",
            "heading_tolerance_deg",
            "coast",
            "kinematics",
            "precision",
            "spec_file",
            "grid_file",
            "automaton_spec"
        ]
    );
    let get = |k| md.solver_setting(k).unwrap();
    assert_eq!(get(META_TOLERANCE), "1e-9");
    assert_eq!(get(META_INFINITY_RULE), "Renormalize { min_weight: 1e-6 }");
    assert_eq!(get(META_WALL_S), "0.012");
    assert_eq!(get(META_GOAL), "7");
    assert_eq!(get(META_GOAL_TOL), "0.25");
    assert_eq!(get(META_COAST), "to-next-node");
    assert_eq!(get(META_KINEMATICS), "line");
    assert_eq!(get(META_PRECISION), "f64");
    assert_eq!(md.mode_ids, vec![4, 7]);
    assert_eq!(md.unit("cost"), Some("s"));
}

#[test]
fn infinity_rules_round_trip_in_the_debug_form() {
    for rule in [
        InfinityRule::Strict,
        InfinityRule::Renormalize { min_weight: 1e-6 },
        InfinityRule::Renormalize { min_weight: 0.25 },
        InfinityRule::Renormalize { min_weight: 1.0 },
    ] {
        // byte-compatible with files written as format!("{:?}", rule)
        assert_eq!(infinity_rule_text(rule), format!("{rule:?}"));
        assert_eq!(parse_infinity_rule(&infinity_rule_text(rule)), Some(rule));
    }
    for bad in ["strict", "Renormalize", "Renormalize { min_weight: 0 }", "Renormalize { min_weight: 2 }", ""] {
        assert_eq!(parse_infinity_rule(bad), None, "{bad}");
    }
}

#[test]
fn every_reader_applies_the_stored_rule() {
    let vf = ValueFile::new(file(&solved()), "x.vf").unwrap();
    let map = ModeMap::identity(2);
    let view = vf.view(&map);
    // between a reached node (2 s) and an unreached one: renormalised
    for (m, want) in [(0, 2.0), (1, 4.0)] {
        assert_eq!(vf.value(m, &[1.5]), want);
        assert_eq!(vf.reader().value(m, &[1.5]), want);
        assert_eq!(ValueSource::value(&view, m, &[1.5]), want);
        assert_eq!(ValueSource::value(&vf, m, &[1.5]), want);
    }
    // a strict file reads strictly; one without a rule too
    let strict = ValueFile::new(with(vf.file(), META_INFINITY_RULE, Some("Strict")), "s.vf").unwrap();
    assert_eq!(strict.reader().value(0, &[1.5]), f64::INFINITY);
    let bare = ValueFile::new(VfFile::new(vf.table().clone()), "bare.vf").unwrap();
    assert_eq!(bare.rule(), InfinityRule::Strict);
}

#[test]
fn errors_name_the_file_the_key_and_what_is_valid() {
    let vf = file(&solved());
    let e = ValueFile::new(with(&vf, META_INFINITY_RULE, Some("Sometimes")), "bad.vf").unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("bad.vf: solver metadata `infinity_rule` = \"Sometimes\""), "{msg}");
    assert!(msg.contains("`Strict` or `Renormalize"), "{msg}");

    let read = |f: VfFile| ValueFile::new(f, "f.vf").unwrap().solved_for().unwrap_err().to_string();
    let msg = read(with(&vf, META_COAST, Some("fixed:-1")));
    assert!(msg.contains("`coast` = \"fixed:-1\"") && msg.contains("`to-next-node`, `fixed:<s>`"), "{msg}");
    let msg = read(with(&vf, META_GOAL, None));
    assert!(msg.starts_with("f.vf: the solver metadata has no `goal_trim`"), "{msg}");
    let msg = read(with(&vf, META_GOAL, Some("9")));
    assert!(msg.contains("trim 9, which automaton `line` does not have"), "{msg}");
    let msg = read(with(&vf, META_GOAL_TOL, Some("-1")));
    assert!(msg.contains("`goal_tolerance_ft` = \"-1\"") && msg.contains(">= 0 ft"), "{msg}");
    let msg = read(with(&vf, META_KINEMATICS, Some("horizontal-plane")));
    assert!(msg.contains("`kinematics` is horizontal-plane, but automaton `line` has line"), "{msg}");
    let msg = read(with(&vf, META_KINEMATICS, Some("sideways")));
    assert!(msg.contains("expected line, vertical-plane, horizontal-plane"), "{msg}");
    let msg = read(with(&vf, META_SPEC, Some("format = 1")));
    assert!(msg.starts_with("f.vf: invalid embedded automaton spec") && msg.contains("f.vf (embedded spec)"), "{msg}");
    let msg = read(with(&vf, META_SPEC, None));
    assert!(msg.contains("no `automaton_spec`"), "{msg}");
    let mut other = vf.clone();
    other.metadata.automaton_fingerprint = "0123456789abcdef".into();
    let msg = read(other);
    assert!(msg.contains("(fingerprint 0123456789abcdef), not `line`"), "{msg}");
}

#[test]
fn channels_are_checked_by_type_and_size() {
    let mut f = file(&solved());
    let vf = ValueFile::new(f.clone(), "c.vf").unwrap();
    assert_eq!(vf.policy().unwrap(), None);
    assert_eq!(vf.partition().unwrap(), None);
    f.extra.push(NamedChannel { name: CHANNEL_POLICY.into(), data: ChannelData::U64(vec![0; 6]) });
    f.extra.push(NamedChannel { name: CHANNEL_PARTITION.into(), data: ChannelData::U64(vec![1; 3]) });
    let vf = ValueFile::new(f.clone(), "c.vf").unwrap();
    assert!(vf.policy().unwrap_err().to_string().contains("c.vf: channel `policy` is u64; expected u32"));
    assert_eq!(vf.partition().unwrap(), Some(&[1u64, 1, 1][..]));
    f.extra[0].data = ChannelData::U32(vec![0; 3]);
    let vf = ValueFile::new(f.clone(), "c.vf").unwrap();
    assert!(vf.policy().unwrap_err().to_string().contains("has 3 entries; expected one per (mode, node), 6"));
    f.extra[0].data = ChannelData::U32(vec![5; 6]);
    assert_eq!(ValueFile::new(f, "c.vf").unwrap().policy().unwrap(), Some(&[5u32; 6][..]));
}
