//! The Appendix A / Table 4.1 fixtures: they load, have the thesis's counts,
//! agree with the reconfiguration edits that describe them, round-trip, and
//! give the expected connectivity. Plus bad specs and their messages.

use std::path::PathBuf;

use vfguide_automaton::{
    apply_edits, diff, parse_spec, to_spec_toml, Automaton, Edit, Kinematics, ManeuverModel, ReachCone, SpecError,
    Trim, TrimId,
};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/automata")
}

fn load(name: &str) -> Automaton {
    let path = dir().join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse_spec(&text, name).unwrap_or_else(|e| panic!("{e}"))
}

const A1_VELOCITIES: [f64; 23] = [
    -10.0, -4.6416, -3.0, -2.1544, -1.0, -0.4642, -0.2154, -0.1, -0.0464, -0.0215, -0.01, 0.0, 0.01, 0.0215, 0.0464,
    0.1, 0.2154, 0.4642, 1.0, 2.1544, 3.0, 4.6416, 10.0,
];

fn maneuver(a: &Automaton, from: TrimId, to: TrimId) -> &vfguide_automaton::Maneuver {
    &a.maneuvers()[a.maneuver_between(from, to).unwrap_or_else(|| panic!("no maneuver {from} -> {to}"))]
}

#[test]
fn every_fixture_loads_and_round_trips() {
    let mut names: Vec<String> = std::fs::read_dir(dir())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    assert_eq!(names.len(), 13, "{names:?}");
    let mut fingerprints = Vec::new();
    for name in &names {
        let a = load(name);
        let text = to_spec_toml(&a);
        let b = parse_spec(&text, "written.toml").unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(a, b, "{name}");
        assert_eq!(a.description(), b.description());
        assert!(!a.description().is_empty(), "{name} has a description");
        assert_eq!(a.fingerprint(), b.fingerprint());
        // Compact output: no explicit [[maneuver]] tables for derived maneuvers (the
        // longitudinal maneuvers are LP-synthesised, hence all explicit).
        if a.maneuvers().iter().all(|m| m.derived) {
            assert!(!text.contains("[[maneuver]]"), "{name}:\n{text}");
        } else {
            assert!(name.starts_with("longitudinal-"), "{name} has explicit maneuvers");
        }
        fingerprints.push(a.fingerprint());
    }
    fingerprints.sort();
    fingerprints.dedup();
    assert_eq!(fingerprints.len(), names.len(), "fingerprints are distinct");
}

#[test]
fn table_a1_nominal() {
    let a = load("di-nominal.toml");
    assert_eq!(a.kinematics(), Kinematics::Line);
    assert_eq!(a.n_trims(), 23);
    assert_eq!(a.maneuvers().len(), 506);
    let v: Vec<f64> = a.trims().iter().map(|t| t.velocity).collect();
    assert_eq!(v, A1_VELOCITIES);
    let ids: Vec<TrimId> = a.trims().iter().map(|t| t.id).collect();
    assert_eq!(ids, (1..=23).collect::<Vec<_>>());
    assert_eq!(a.maneuver_model(), Some(&ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 }));
    // -10 -> +10 ft/s at 1 ft/s^2: 20 s, back where it started.
    let m = maneuver(&a, 1, 23);
    assert_eq!((m.duration_s, m.cost, m.displacement[0]), (20.0, 20.0, 0.0));
    let m = maneuver(&a, 12, 23);
    assert_eq!((m.duration_s, m.displacement[0]), (10.0, 50.0));
    let m = maneuver(&a, 23, 12);
    assert_eq!((m.duration_s, m.displacement[0]), (10.0, 50.0));
    assert!(a.maneuvers().iter().all(|m| m.derived));
}

#[test]
fn table_a2_is_a1_without_trims_1_to_4() {
    let a1 = load("di-nominal.toml");
    let a2 = load("di-test1-trim-removal.toml");
    assert_eq!(a2.n_trims(), 19);
    assert_eq!(a2.maneuvers().len(), 342);
    let edited = apply_edits(&a1, &(1..=4).map(Edit::RemoveTrim).collect::<Vec<_>>()).unwrap();
    let d = diff(&edited, &a2);
    assert!(d.is_empty(), "{d}");
    assert_eq!(edited.trims(), a2.trims());
    assert_eq!(edited.maneuvers(), a2.maneuvers());
    assert_eq!(edited.fingerprint(), a2.fingerprint());

    let d = diff(&a1, &a2);
    assert_eq!(d.removed_trims.iter().map(|t| t.id).collect::<Vec<_>>(), vec![1, 2, 3, 4]);
    assert_eq!(d.removed_maneuvers.len(), 506 - 342);
    assert!(d.added_trims.is_empty() && d.changed_trims.is_empty() && d.changed_maneuvers.is_empty());
    let text = d.to_string();
    assert!(text.contains("4 removed") && text.contains("- trim 1 (-10 ft/s) with its 44 maneuver(s)"), "{text}");
}

#[test]
fn table_a3_is_a1_plus_two_trims_renumbered() {
    let a1 = load("di-nominal.toml");
    let a3 = load("di-test2-trim-addition.toml");
    assert_eq!(a3.n_trims(), 25);
    assert_eq!(a3.maneuvers().len(), 600);
    assert_eq!(a3.trim(3).unwrap().velocity, -3.45);
    assert_eq!(a3.trim(23).unwrap().velocity, 3.45);
    assert_eq!(a3.trim(13).unwrap().velocity, 0.0);

    // The same automaton as adding trims 24 and 25 to Table A.1, once trims
    // are matched by velocity (the table renumbers them).
    let mut ids: Vec<TrimId> = (1..=23).collect();
    let first = Edit::AddTrim { trim: Trim::new(24, -3.45), to: ids.clone(), from: ids.clone() };
    ids.push(24);
    let second = Edit::AddTrim { trim: Trim::new(25, 3.45), to: ids.clone(), from: ids };
    let edited = apply_edits(&a1, &[first, second]).unwrap();
    assert_eq!(edited.maneuvers().len(), 600);
    let by_v = |a: &Automaton, v: f64| a.trims().iter().find(|t| t.velocity == v).map(|t| t.id).unwrap();
    for m3 in a3.maneuvers() {
        let (vf, vt) = (a3.trim(m3.from).unwrap().velocity, a3.trim(m3.to).unwrap().velocity);
        let me = maneuver(&edited, by_v(&edited, vf), by_v(&edited, vt));
        assert_eq!((me.duration_s, me.cost, &me.displacement), (m3.duration_s, m3.cost, &m3.displacement));
    }
}

#[test]
fn table_a4_is_a1_with_new_accel_limits() {
    let a1 = load("di-nominal.toml");
    let a4 = load("di-test3-accel-limits.toml");
    assert_eq!((a4.n_trims(), a4.maneuvers().len()), (23, 506));
    let edited = apply_edits(&a1, &[Edit::SetAccelLimits { accel_min: -0.5, accel_max: 1.0 }]).unwrap();
    let d = diff(&edited, &a4);
    assert!(d.is_empty(), "{d}");
    assert_eq!(edited.maneuvers(), a4.maneuvers());
    // Slowing down takes twice as long and twice the distance.
    let m = maneuver(&a4, 23, 12);
    assert_eq!((m.duration_s, m.displacement[0]), (20.0, 100.0));
    let m = maneuver(&a4, 12, 23);
    assert_eq!((m.duration_s, m.displacement[0]), (10.0, 50.0));
    let d = diff(&a1, &a4);
    assert!(d.maneuver_model.is_some());
    assert_eq!(d.changed_maneuvers.len(), 253, "every deceleration, none of the accelerations");
}

#[test]
fn double_integrator_connectivity() {
    for name in ["di-nominal.toml", "di-test1-trim-removal.toml", "di-test2-trim-addition.toml"] {
        let a = load(name);
        assert!(a.is_strongly_connected(), "{name}");
        assert_eq!(a.strongly_connected_components().len(), 1);
    }
    // Goal trim 12 (v = 0): every other trim has a sibling of its sign, so
    // only the goal is core.
    let a1 = load("di-nominal.toml");
    let r = a1.controllability(12).unwrap();
    assert!(r.controllable);
    assert_eq!(r.can_reach_goal.len(), 23);
    assert!(r.cannot_reach_goal.is_empty());
    assert_eq!(r.reach_cone, ReachCone::Signs { negative: true, positive: true });
    assert_eq!(r.core_trims, vec![12]);
    assert!(r.performance_trims.contains(&1) && r.performance_trims.contains(&23));
    assert_eq!(r.performance_trims.len(), 22);
    assert!(r.core_maneuvers.is_empty());
    assert_eq!(r.performance_maneuvers.len(), 506);
    // Keep only trim 23 of the positive ones: it becomes the last of its sign.
    let one_positive = apply_edits(&a1, &(13..=22).map(Edit::RemoveTrim).collect::<Vec<_>>()).unwrap();
    let r = one_positive.controllability(12).unwrap();
    assert_eq!(r.core_trims, vec![12, 23]);
    let why = r.core_reasons.iter().find(|c| c.item == vfguide_automaton::Primitive::Trim(23)).unwrap();
    assert!(why.shrinks_reach_cone && why.strands.is_empty());
    // The report is serializable.
    let json = serde_json::to_string(&r).unwrap();
    assert!(json.contains("\"core_trims\":[12,23]"), "{json}");
    let back: vfguide_automaton::ControllabilityReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
}

#[test]
fn lateral_fixtures() {
    let a = load("lateral-nominal.toml");
    assert_eq!(a.kinematics(), Kinematics::HorizontalPlane);
    assert_eq!((a.n_trims(), a.maneuvers().len()), (3, 4));
    assert_eq!(a.trim(1).unwrap().turn_rate_deg_s, 20.0);
    assert_eq!(a.trim(3).unwrap().turn_rate_deg_s, -20.0);
    assert!(a.maneuvers().iter().all(|m| m.from != m.to && m.duration_s == 0.0 && m.displacement == [0.0, 0.0]));
    assert_eq!(a.maneuver_between(1, 3), None, "turns switch through straight flight only");
    assert!(a.is_strongly_connected());
    let r = a.controllability(2).unwrap();
    assert_eq!(r.reach_cone, ReachCone::FullPlane);
    assert_eq!(r.core_trims, vec![2]);
    assert_eq!(r.performance_trims, vec![1, 3], "Table A.12 removes a performance-set trim (thesis 3.4 Test 1)");
    assert_eq!(r.core_maneuvers, vec![(1, 2), (3, 2)]);

    let t1 = load("lateral-test1.toml");
    assert_eq!((t1.n_trims(), t1.maneuvers().len()), (2, 2));
    let edited = apply_edits(&a, &[Edit::RemoveTrim(3)]).unwrap();
    assert!(diff(&edited, &t1).is_empty(), "{}", diff(&edited, &t1));
    assert_eq!(edited.trims(), t1.trims());
    assert_eq!(edited.maneuvers(), t1.maneuvers());
    // With one turn direction left, that turn becomes core.
    let r = t1.controllability(2).unwrap();
    assert_eq!(r.core_trims, vec![1, 2]);
    assert_eq!(r.reach_cone, ReachCone::FullPlane);
}

#[test]
fn locaas_fixture() {
    let a = load("locaas.toml");
    assert_eq!((a.n_trims(), a.maneuvers().len()), (3, 6));
    let rates: Vec<f64> = a.trims().iter().map(|t| t.turn_rate_deg_s).collect();
    assert_eq!(rates, vec![0.0, -13.269, 13.269]);
    assert!(a.trims().iter().all(|t| t.velocity == 393.7));
    // Turn radius 1700 ft (thesis 4.5).
    let radius = 393.7 / 13.269f64.to_radians();
    assert!((radius - 1700.0).abs() < 0.1, "{radius}");
    assert_eq!(a.trim(2).unwrap().name, "turn right");
    let r = a.controllability(1).unwrap();
    assert!(r.controllable);
    assert_eq!(r.core_trims, vec![1]);
    assert_eq!(r.performance_trims, vec![2, 3]);
}

// ---------------------------------------------------------------------------
// Bad specs: the exact variant, and a message naming file, line and item.

const HEAD: &str = "format = \"vfguide-automaton/1\"\nname = \"bad\"\nkinematics = \"line\"\n";
const MODEL: &str = "[maneuver_model]\nkind = \"constant-acceleration\"\naccel_min = -1.0\naccel_max = 1.0\n";

fn bad(file: &str, text: &str) -> SpecError {
    match parse_spec(text, file) {
        Ok(_) => panic!("{file} accepted:\n{text}"),
        Err(e) => e,
    }
}

fn assert_names(e: &SpecError, file: &str, line: usize, item: &str) {
    let msg = e.to_string();
    assert!(msg.starts_with(&format!("{file}:{line}:")), "file and line in: {msg}");
    assert!(msg.contains(item), "item {item:?} in: {msg}");
    assert_eq!(e.origin(), file);
    assert_eq!(e.line(), Some(line));
}

#[test]
fn bad_unknown_trim_in_to_list() {
    let text =
        format!("{HEAD}{MODEL}\n[[trim]]\nid = 1\nvelocity = 1.0\nto = [2, 5]\n\n[[trim]]\nid = 2\nvelocity = -1.0\n");
    let e = bad("unknown-to.toml", &text);
    assert!(matches!(&e, SpecError::UnknownTrim { missing: 5, known, .. } if known == "1, 2"), "{e}");
    assert_names(&e, "unknown-to.toml", 12, "trim 1, to: unknown trim 5; known trims: 1, 2");
}

#[test]
fn bad_unknown_trim_in_maneuver() {
    let text = format!(
        "{HEAD}\n[[trim]]\nid = 1\nvelocity = 1.0\n\n[[maneuver]]\nfrom = 1\nto = 3\nduration_s = 1.0\ndisplacement = [0.0]\n"
    );
    let e = bad("unknown-maneuver.toml", &text);
    assert!(matches!(e, SpecError::UnknownTrim { missing: 3, .. }), "{e}");
    assert_names(&e, "unknown-maneuver.toml", 11, "maneuver 1 -> 3");
}

#[test]
fn bad_duplicate_trim_id() {
    let text = format!("{HEAD}\n[[trim]]\nid = 1\nvelocity = 1.0\n\n[[trim]]\nid = 1\nvelocity = 2.0\n");
    let e = bad("dup.toml", &text);
    assert!(matches!(e, SpecError::DuplicateTrim { id: 1, first_line: 6, .. }), "{e}");
    assert_names(&e, "dup.toml", 10, "trim 1: id 1 is already used by the [[trim]] at line 6");
}

#[test]
fn bad_negative_duration() {
    let text = format!(
        "{HEAD}\n[[trim]]\nid = 1\nvelocity = 1.0\n\n[[trim]]\nid = 2\nvelocity = 2.0\n\n\
         [[maneuver]]\nfrom = 1\nto = 2\nduration_s = -1.5\ndisplacement = [0.0]\n"
    );
    let e = bad("neg.toml", &text);
    assert!(matches!(&e, SpecError::BadValue { field, value, .. } if field == "duration_s" && *value == -1.5), "{e}");
    assert_names(&e, "neg.toml", 16, "maneuver 1 -> 2: `duration_s` = -1.5 is invalid; expected a finite number");
}

#[test]
fn bad_nan_and_inf() {
    let text = format!("{HEAD}\n[[trim]]\nid = 4\nvelocity = nan\n");
    let e = bad("nan.toml", &text);
    assert!(matches!(&e, SpecError::BadValue { field, .. } if field == "velocity"), "{e}");
    assert_names(&e, "nan.toml", 7, "trim 4: `velocity` = NaN");
    let text = format!("{HEAD}\n[[trim]]\nid = 4\nvelocity = 1.0\nturn_rate_deg_s = -inf\n");
    let e = bad("inf.toml", &text);
    assert!(matches!(&e, SpecError::BadValue { field, .. } if field == "turn_rate_deg_s"), "{e}");
    assert_names(&e, "inf.toml", 8, "trim 4: `turn_rate_deg_s` = -inf");
}

#[test]
fn bad_empty_automaton() {
    let e = bad("empty.toml", &format!("{HEAD}{MODEL}"));
    assert!(matches!(e, SpecError::Empty { .. }), "{e}");
    assert_names(&e, "empty.toml", 3, "the automaton has no trims; give at least one [[trim]]");
}

#[test]
fn bad_unknown_field() {
    let text = format!("{HEAD}\n[[trim]]\nid = 1\nvelocty = 1.0\n");
    let e = bad("typo.toml", &text);
    assert!(matches!(&e, SpecError::UnknownField { field, .. } if field == "velocty"), "{e}");
    assert_names(&e, "typo.toml", 7, "[[trim]] #1 (line 5): unknown field `velocty`");
    assert!(e.to_string().contains("`velocity`"), "lists the valid fields: {e}");
    let e = bad("typo-top.toml", &format!("{HEAD}kinematic = \"line\"\n"));
    assert!(matches!(e, SpecError::UnknownField { .. }), "{e}");
    assert_names(&e, "typo-top.toml", 4, "top level: unknown field `kinematic`");
}

#[test]
fn bad_format_version() {
    let text = "name = \"x\"\nformat = \"vfguide-automaton/0\"\nkinematics = \"line\"\n";
    let e = bad("old.toml", text);
    assert!(matches!(&e, SpecError::Format { found, .. } if found == "\"vfguide-automaton/0\""), "{e}");
    assert_names(&e, "old.toml", 2, "format = \"vfguide-automaton/1\"");
}

#[test]
fn bad_displacement_length() {
    let text = "format = \"vfguide-automaton/1\"\nname = \"x\"\nkinematics = \"vertical-plane\"\n\n\
                [[trim]]\nid = 1\nvelocity = 300.0\n\n[[trim]]\nid = 2\nvelocity = 300.0\nflight_path_deg = 5.0\n\n\
                [[maneuver]]\nfrom = 1\nto = 2\nduration_s = 3.0\ndisplacement = [900.0]\n";
    let e = bad("disp.toml", text);
    assert!(
        matches!(e, SpecError::DisplacementLength { found: 1, expected: 2, kinematics: Kinematics::VerticalPlane, .. }),
        "{e}"
    );
    assert_names(&e, "disp.toml", 18, "maneuver 1 -> 2: `displacement` has 1 components");
}

#[test]
fn bad_to_list_without_model() {
    let text = format!("{HEAD}\n[[trim]]\nid = 1\nvelocity = 1.0\nto = \"all\"\n");
    let e = bad("nomodel.toml", &text);
    assert!(matches!(e, SpecError::ToWithoutModel { .. }), "{e}");
    assert_names(&e, "nomodel.toml", 8, "trim 1: `to` asks for derived maneuvers but the spec has no [maneuver_model]");
}

#[test]
fn bad_toml_syntax() {
    let text = format!("{HEAD}\n[[trim]\nid = 1\n");
    let e = bad("syntax.toml", &text);
    assert!(matches!(e, SpecError::Toml { .. }), "{e}");
    assert_names(&e, "syntax.toml", 5, "syntax.toml:5:");
}

#[test]
fn the_documented_example_parses_as_described() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/FORMATS-automaton.md");
    let doc = std::fs::read_to_string(path).unwrap();
    let start = doc.find("```toml\n").unwrap() + "```toml\n".len();
    let end = start + doc[start..].find("```").unwrap();
    let a = parse_spec(&doc[start..end], "FORMATS-automaton.md").unwrap_or_else(|e| panic!("{e}"));
    let pairs: Vec<(TrimId, TrimId, bool)> = a.maneuvers().iter().map(|m| (m.from, m.to, m.derived)).collect();
    assert_eq!(pairs, vec![(1, 2, true), (1, 3, true), (2, 1, true), (2, 3, false), (3, 2, true), (3, 1, false)]);
    assert_eq!(maneuver(&a, 2, 3).cost, 12.0);
    assert_eq!(a.trim(1).unwrap().name, "reverse");
}

/// Connectivity of thesis Tables A.5 (nominal), A.8 (Test 2, = A.9) and A.10
/// (Test 3), row by row as printed: trim id, flight-path angle, maneuver targets.
const TABLE_A5: &[(TrimId, f64, f64, &[TrimId])] = &[
    (1, 300.0, -10.0, &[2, 3, 4, 5, 6, 7, 8, 9]),
    (2, 300.0, -5.0, &[1, 3, 4, 5, 6, 7, 8, 9]),
    (3, 400.0, -5.0, &[1, 2, 4, 5, 6, 7, 9]),
    (4, 300.0, 0.0, &[1, 2, 3, 5, 6, 7, 8, 9]),
    (5, 400.0, 0.0, &[1, 2, 3, 4, 6, 7, 8, 9]),
    (6, 500.0, 0.0, &[1, 2, 3, 4, 5, 7, 8, 9]),
    (7, 300.0, 5.0, &[1, 2, 3, 4, 5, 6, 8, 9]),
    (8, 400.0, 5.0, &[1, 2, 4, 5, 6, 7, 9]),
    (9, 300.0, 10.0, &[1, 2, 3, 4, 5, 6, 7, 8]),
];
const TABLE_A8: &[(TrimId, &[TrimId])] = &[
    (1, &[2, 4]),
    (2, &[1, 3, 4]),
    (3, &[2, 4, 5]),
    (4, &[2, 3, 5, 7, 8]),
    (5, &[3, 4, 6, 8]),
    (6, &[5]),
    (7, &[4, 8, 9]),
    (8, &[4, 5, 7]),
    (9, &[4, 7]),
];
const TABLE_A10: &[(TrimId, &[TrimId])] = &[
    (1, &[2, 4]),
    (2, &[1, 3, 4]),
    (3, &[2, 4, 5, 6]),
    (4, &[2, 3, 5, 7, 8]),
    (5, &[3, 4, 6, 8]),
    (6, &[3, 4, 5, 8]),
    (7, &[4, 8, 9]),
    (8, &[4, 5, 6, 7]),
    (9, &[4, 7]),
];

fn targets(a: &Automaton, from: TrimId) -> Vec<TrimId> {
    let i = a.trim_index(from).unwrap();
    let mut t: Vec<TrimId> = a.maneuvers_from(i).iter().map(|&k| a.maneuvers()[k].to).collect();
    t.sort_unstable();
    t
}

#[test]
fn longitudinal_fixtures_have_the_appendix_a_trims_and_connectivity() {
    let nominal = load("longitudinal-nominal.toml");
    assert_eq!(nominal.kinematics(), Kinematics::VerticalPlane);
    for &(id, v, gamma, to) in TABLE_A5 {
        let t = nominal.trim(id).unwrap();
        assert_eq!((t.velocity, t.flight_path_deg), (v, gamma), "trim {id}");
        assert_eq!(targets(&nominal, id), to, "Table A.5 trim {id}");
    }
    // Table A.6: Table A.5 without trim 9; Table A.7: without trim 6.
    for (file, lost) in [("longitudinal-test1-part1.toml", 9), ("longitudinal-test1-part2.toml", 6)] {
        let a = load(file);
        assert!(a.trim(lost).is_none(), "{file}");
        for &(id, _, _, to) in TABLE_A5.iter().filter(|r| r.0 != lost) {
            let expect: Vec<TrimId> = to.iter().copied().filter(|&t| t != lost).collect();
            assert_eq!(targets(&a, id), expect, "{file} trim {id}");
            // The maneuvers kept are the nominal ones, unchanged.
            for &t in &expect {
                assert_eq!(maneuver(&a, id, t), maneuver(&nominal, id, t));
            }
        }
    }
    for (file, table) in [("longitudinal-test2.toml", TABLE_A8), ("longitudinal-test3.toml", TABLE_A10)] {
        let a = load(file);
        for &(id, to) in table {
            assert_eq!(targets(&a, id), to, "{file} trim {id}");
            for &t in to {
                assert_eq!(maneuver(&a, id, t), maneuver(&nominal, id, t), "{file} {id} -> {t}");
            }
        }
    }
    // Durations are whole synthesis steps (0.2 s) and maneuvers move forward.
    for m in nominal.maneuvers() {
        assert!(((m.duration_s / 0.2) - (m.duration_s / 0.2).round()).abs() < 1e-6, "{m:?}");
        assert!(m.displacement[0] > 0.0 && m.cost == m.duration_s, "{m:?}");
    }
}
