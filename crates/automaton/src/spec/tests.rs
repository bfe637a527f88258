//! Unit tests of [`super`]: parsing, validation and error messages of automaton specs.

use super::*;
use std::collections::HashSet;

use crate::{ManeuverModel, Trim};

const GOOD: &str = r#"format = "vfguide-automaton/1"
name = "small"
description = "three trims on a line"
kinematics = "line"

[maneuver_model]
kind = "constant-acceleration"
accel_min = -1.0
accel_max = 1.0

[[trim]]
id = 1
velocity = -1
to = "all"

[[trim]]
id = 2
velocity = 0.0
to = [1]

[[trim]]
id = 3
name = "forward"
velocity = 2.0

[[maneuver]]
from = 3
to = 1
duration_s = 4.0
displacement = [1.0]

[[maneuver]]
from = 1
to = 3
duration_s = 9.0
cost = 3.0
displacement = [2.5]
"#;

fn parse(text: &str) -> Result<Automaton, SpecError> {
    parse_spec(text, "t.toml")
}

#[test]
fn parses_derived_and_explicit_maneuvers_in_documented_order() {
    let a = parse(GOOD).unwrap();
    assert_eq!(a.name(), "small");
    assert_eq!(a.description(), "three trims on a line");
    assert_eq!(a.n_trims(), 3);
    let pairs: Vec<_> = a.maneuvers().iter().map(|m| (m.from, m.to, m.derived)).collect();
    // 1 -> 3 explicit replaces the derived one in place.
    assert_eq!(pairs, vec![(1, 2, true), (1, 3, false), (2, 1, true), (3, 1, false)]);
    let m12 = &a.maneuvers()[0];
    assert_eq!(m12.duration_s, 1.0);
    assert_eq!(m12.displacement, vec![-0.5]);
    let m31 = &a.maneuvers()[3];
    assert_eq!(m31.cost, 4.0, "cost defaults to the duration");
    assert_eq!(a.trim(3).unwrap().name, "forward");
}

#[test]
fn round_trip_of_the_example() {
    let a = parse(GOOD).unwrap();
    let text = to_spec_toml(&a);
    let b = parse_spec(&text, "written.toml").unwrap();
    assert_eq!(a, b);
    assert_eq!(a.description(), b.description());
    assert!(text.contains("to = [2]"), "{text}");
}

#[test]
fn interleaved_groups_round_trip() {
    let model = ManeuverModel::Instantaneous;
    let trims: Vec<Trim> = (1..=3).map(|i| Trim::new(i, 10.0 * f64::from(i))).collect();
    let k = Kinematics::VerticalPlane;
    let d = |f: usize, t: usize| model.derive(k, &trims[f], &trims[t]).unwrap();
    let explicit = Maneuver {
        from: 1,
        to: 2,
        duration_s: 1.0,
        cost: 1.0,
        displacement: vec![1.0, 2.0],
        heading_change_deg: 0.0,
        derived: false,
    };
    let a = Automaton::new("x", k, Some(model), trims.clone(), vec![explicit, d(0, 2), d(1, 0)]).unwrap();
    let text = to_spec_toml(&a);
    // 1 -> 2 is explicit but comes first: the `to` list names every
    // target and the [[maneuver]] table replaces its placeholder.
    assert!(text.contains("to = \"all\""), "{text}");
    assert_eq!(parse(&text).unwrap(), a);
}

#[test]
fn id_lists_are_compact() {
    assert_eq!(id_list([5, 1, 2, 3, 4, 7, 9, 10]), "1-5, 7, 9, 10");
    assert_eq!(id_list([]), "(none)");
}

fn err(text: &str) -> SpecError {
    match parse(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

#[test]
fn format_version_is_checked_first() {
    let e = err("format = \"vfguide-automaton/2\"\nname = \"x\"\nfoo = 1\n");
    assert!(matches!(e, SpecError::Format { line: 1, .. }), "{e}");
    assert!(e.to_string().contains("vfguide-automaton/1"), "{e}");
    let e = err("name = \"x\"\n");
    assert!(matches!(e, SpecError::Format { .. }), "{e}");
}

#[test]
fn unknown_field_names_the_table() {
    let text = GOOD.replace("name = \"forward\"", "nmae = \"forward\"");
    let e = err(&text);
    match &e {
        SpecError::UnknownField { line, table, field, .. } => {
            assert_eq!(*line, 23);
            assert_eq!(field, "nmae");
            assert_eq!(table, "[[trim]] #3 (line 21)");
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("`velocity`"), "{e}");
}

#[test]
fn unknown_model_field_is_rejected() {
    let text = GOOD.replace("accel_max = 1.0", "accel_max = 1.0\njerk = 2");
    assert!(matches!(err(&text), SpecError::UnknownField { line: 10, .. }));
}

#[test]
fn syntax_errors_carry_line_and_column() {
    let text = GOOD.replace("velocity = -1", "velocity = -1 +");
    let e = err(&text);
    assert!(matches!(e, SpecError::Toml { line: 13, .. }), "{e}");
    let text = GOOD.replace("velocity = -1", "velocity = \"fast\"");
    let e = err(&text);
    assert!(matches!(e, SpecError::Toml { line: 13, column: 12, .. }), "{e}");
    assert!(e.to_string().contains("[[trim]] #1"), "{e}");
}

#[test]
fn semantic_errors() {
    let e = err(&GOOD.replace("to = [1]", "to = [1, 7]"));
    assert!(matches!(&e, SpecError::UnknownTrim { line: 19, missing: 7, known, .. } if known == "1-3"), "{e}");
    let e = err(&GOOD.replace("to = [1]", "to = [1, 2]"));
    assert!(matches!(e, SpecError::SelfLoop { line: 19, .. }), "{e}");
    let e = err(&GOOD.replace("to = [1]", "to = [1, 1]"));
    assert!(matches!(e, SpecError::DuplicateManeuver { line: 19, .. }), "{e}");
    let e = err(&GOOD.replace("to = [1]", "to = \"some\""));
    assert!(matches!(e, SpecError::Invalid { line: 19, .. }), "{e}");
    let e = err(&GOOD.replace("id = 3", "id = 1"));
    assert!(matches!(e, SpecError::DuplicateTrim { line: 22, id: 1, first_line: 12, .. }), "{e}");
    let e = err(&GOOD.replace("duration_s = 4.0", "duration_s = -4.0"));
    assert!(matches!(e, SpecError::BadValue { line: 29, ref field, .. } if field == "duration_s"), "{e}");
    let e = err(&GOOD.replace("velocity = 2.0", "velocity = nan"));
    assert!(matches!(e, SpecError::BadValue { line: 24, ref item, .. } if item == "trim 3"), "{e}");
    let e = err(&GOOD.replace("cost = 3.0", "cost = inf"));
    assert!(matches!(e, SpecError::BadValue { line: 36, .. }), "{e}");
    let e = err(&GOOD.replace("[2.5]", "[2.5, 1.0]"));
    assert!(matches!(e, SpecError::DisplacementLength { line: 37, found: 2, expected: 1, .. }), "{e}");
    let e = err(&GOOD.replace("to = 1\n", "to = 9\n"));
    assert!(matches!(e, SpecError::UnknownTrim { line: 28, missing: 9, .. }), "{e}");
    let e = err(&GOOD.replace("accel_min = -1.0", "accel_min = 1.0"));
    assert!(matches!(e, SpecError::BadValue { line: 8, .. }), "{e}");
    let e = err(&GOOD.replace("kind = \"constant-acceleration\"", "kind = \"teleport\""));
    assert!(matches!(e, SpecError::Invalid { line: 7, .. }), "{e}");
    let e = err(&GOOD.replace("kinematics = \"line\"", "kinematics = \"vertical-plane\""));
    assert!(matches!(e, SpecError::Invalid { line: 7, .. }), "{e}");
}

#[test]
fn to_list_needs_a_model() {
    let text =
        GOOD.replace("[maneuver_model]\nkind = \"constant-acceleration\"\naccel_min = -1.0\naccel_max = 1.0\n", "");
    let e = err(&text);
    assert!(matches!(&e, SpecError::ToWithoutModel { line: 10, item, .. } if item == "trim 1"), "{e}");
    // "none" is fine without a model.
    let text = text.replace("to = \"all\"", "to = \"none\"").replace("to = [1]", "");
    assert_eq!(parse(&text).unwrap().maneuvers().len(), 2);
}

#[test]
fn empty_automaton() {
    let e = err("format = \"vfguide-automaton/1\"\nname = \"x\"\nkinematics = \"line\"\n");
    assert!(matches!(e, SpecError::Empty { line: 3, .. }), "{e}");
    assert!(e.to_string().starts_with("t.toml:3:"), "{e}");
}

#[test]
fn messages_name_file_line_and_item() {
    let e = err(&GOOD.replace("to = [1]", "to = [1, 7]"));
    let msg = e.to_string();
    assert!(msg.starts_with("t.toml:19: trim 2, to: unknown trim 7"), "{msg}");
    assert_eq!(e.origin(), "t.toml");
    assert_eq!(e.line(), Some(19));
}

#[test]
fn inline_array_of_tables_is_accepted() {
    let text = "format = \"vfguide-automaton/1\"\nname = \"x\"\nkinematics = \"horizontal-plane\"\n\
                maneuver_model = { kind = \"instantaneous\" }\n\
                trim = [{ id = 1, velocity = 50, to = \"all\" }, { id = 2, velocity = 50, turn_rate_deg_s = 20, to = \"all\" }]\n";
    let a = parse(text).unwrap();
    assert_eq!(a.maneuvers().len(), 2);
    assert_eq!(a.maneuvers()[0].displacement, vec![0.0, 0.0]);
}

mod props {
    use super::*;
    use proptest::prelude::*;

    fn automaton() -> impl Strategy<Value = Automaton> {
        (
            prop::collection::vec((-20.0f64..20.0, 0.0f64..3.0, any::<bool>()), 1..6),
            -2.0f64..-0.1,
            0.1f64..2.0,
            prop::collection::vec((0usize..6, 0usize..6, 0u8..3, 0.0f64..50.0), 0..20),
        )
            .prop_map(|(ts, amin, amax, ms)| {
                let trims: Vec<Trim> = ts
                    .iter()
                    .enumerate()
                    .map(|(i, &(v, c, named))| Trim {
                        id: 10 * i as TrimId + 3,
                        name: if named { format!("t \"{i}\"") } else { String::new() },
                        velocity: v,
                        flight_path_deg: 0.0,
                        turn_rate_deg_s: 0.0,
                        coast_cost_rate: c,
                    })
                    .collect();
                let model = ManeuverModel::ConstantAcceleration { accel_min: amin, accel_max: amax };
                let n = trims.len();
                let mut seen = HashSet::new();
                let mut mans = Vec::new();
                for (f, t, kind, x) in ms {
                    let (f, t) = (f % n, t % n);
                    if f == t || !seen.insert((f, t)) {
                        continue;
                    }
                    let mut m = model.derive(Kinematics::Line, &trims[f], &trims[t]).unwrap();
                    match kind {
                        0 => {}
                        1 => {
                            m.derived = false;
                        }
                        _ => {
                            m.derived = false;
                            m.duration_s = x;
                            m.cost = x / 3.0;
                            m.displacement = vec![-x];
                        }
                    }
                    mans.push(m);
                }
                // Group by start trim, the order parse_spec produces.
                let idx = |id: TrimId| trims.iter().position(|t| t.id == id).unwrap();
                mans.sort_by_key(|m| idx(m.from));
                Automaton::new("prop", Kinematics::Line, Some(model), trims, mans)
                    .unwrap()
                    .with_description("line 1\nline 2 \\ \"quoted\"")
            })
    }

    proptest! {
        #[test]
        fn parse_of_written_spec_is_identity(a in automaton()) {
            let text = to_spec_toml(&a);
            let b = parse_spec(&text, "p.toml").map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert_eq!(&b, &a);
            prop_assert_eq!(b.description(), a.description());
        }
    }
}
