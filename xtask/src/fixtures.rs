//! `cargo xtask fixtures [--check]`: the synthesised automaton fixtures.
//!
//! The longitudinal automata of thesis Tables A.5-A.10 have LP-synthesised
//! maneuvers, so their spec files are generated, not written by hand:
//! `examples/longitudinal-model.toml` (the closed-loop model, Table A.5's
//! trims and connectivity) is synthesised ([`synth::synthesize_automaton`])
//! into the nominal automaton, and the reconfigured tables are edits of it
//! (a failure removes trims or maneuvers; Test 3 adds maneuvers back from the
//! nominal set). The files are written to `fixtures/automata/` and copied to
//! `examples/`; `--check` regenerates them in memory and fails if a committed
//! file differs beyond rounding (1e-6 s, 1e-3 ft).

use std::collections::BTreeSet;
use std::path::Path;

use automaton::{apply_edits, parse_spec, to_spec_toml, Automaton, Edit, TrimId};

use crate::project_root;

/// Table A.8 (longitudinal Test 2, also the nominal of Test 3, Table A.9):
/// the maneuvers each trim keeps after the failure.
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

/// Table A.10 (longitudinal Test 3): the maneuvers Table A.9 gains.
const TABLE_A10_ADDED: &[(TrimId, TrimId)] = &[(3, 6), (6, 3), (6, 4), (6, 8), (8, 6)];

struct Fixture {
    /// The linear-model file the maneuvers were synthesised from.
    model: &'static str,
    file: &'static str,
    name: &'static str,
    description: &'static str,
    automaton: Automaton,
}

fn generate() -> Result<Vec<Fixture>, String> {
    let root = project_root();
    let model_path = root.join("examples/longitudinal-model.toml");
    let text = std::fs::read_to_string(&model_path).map_err(|e| format!("{}: {e}", model_path.display()))?;
    let model = synth::parse_model(&text, "examples/longitudinal-model.toml").map_err(|e| e.to_string())?;
    let s = synth::synthesize_automaton(&model, &|| {}).map_err(|e| e.to_string())?;
    if let Some(p) = s.unreachable().next() {
        return Err(format!("Table A.5 maneuver {} -> {} is not reachable with the example model", p.from, p.to));
    }
    let nominal = s.automaton;
    let edit = |edits: &[Edit]| apply_edits(&nominal, edits).map_err(|e| e.to_string());
    let keep_only = |table: &[(TrimId, &[TrimId])]| -> Vec<Edit> {
        let keep: BTreeSet<(TrimId, TrimId)> =
            table.iter().flat_map(|(f, ts)| ts.iter().map(move |t| (*f, *t))).collect();
        nominal
            .maneuvers()
            .iter()
            .filter(|m| !keep.contains(&(m.from, m.to)))
            .map(|m| Edit::RemoveManeuver { from: m.from, to: m.to })
            .collect()
    };
    let test2 = edit(&keep_only(TABLE_A8))?;
    let mut add = Vec::new();
    for &(f, t) in TABLE_A10_ADDED {
        let k = nominal.maneuver_between(f, t).ok_or(format!("nominal has no maneuver {f} -> {t}"))?;
        add.push(Edit::AddManeuver(nominal.maneuvers()[k].clone()));
    }
    let test3 = apply_edits(&test2, &add).map_err(|e| e.to_string())?;
    // the 15-trim automaton (thesis section 3.3 mentions one of 15 trims and about 200 maneuvers):
    // every ordered pair the LP reaches
    let path15 = root.join("examples/longitudinal-15-model.toml");
    let text15 = std::fs::read_to_string(&path15).map_err(|e| format!("{}: {e}", path15.display()))?;
    let model15 = synth::parse_model(&text15, "examples/longitudinal-15-model.toml").map_err(|e| e.to_string())?;
    let fifteen = synth::synthesize_automaton(&model15, &|| {}).map_err(|e| e.to_string())?.automaton;
    Ok(vec![
        Fixture {
            model: "examples/longitudinal-model.toml",
            file: "longitudinal-nominal.toml",
            name: "longitudinal-nominal",
            description: "Nominal 9-trim longitudinal MA (thesis Table A.5); maneuvers LP-synthesised from \
                          examples/longitudinal-model.toml",
            automaton: nominal.clone(),
        },
        Fixture {
            model: "examples/longitudinal-model.toml",
            file: "longitudinal-test1-part1.toml",
            name: "longitudinal-test1-part1",
            description: "Table A.6: no climb above +7.5 deg, trim 9 (300 ft/s, +10 deg) lost (a controllability \
                          core trim)",
            automaton: edit(&[Edit::RemoveTrim(9)])?,
        },
        Fixture {
            model: "examples/longitudinal-model.toml",
            file: "longitudinal-test1-part2.toml",
            name: "longitudinal-test1-part2",
            description: "Table A.7: no flight above 450 ft/s, trim 6 (500 ft/s, 0 deg) lost (a performance set \
                          trim); the printed table's rows 3, 7, 8 and 9 list maneuvers into trim 6 and into \
                          themselves, read here as Table A.5 without trim 6",
            automaton: edit(&[Edit::RemoveTrim(6)])?,
        },
        Fixture {
            model: "examples/longitudinal-model.toml",
            file: "longitudinal-test2.toml",
            name: "longitudinal-test2",
            description: "Table A.8 (= Table A.9, the nominal of Test 3): a failure leaves the maneuvers listed",
            automaton: test2,
        },
        Fixture {
            model: "examples/longitudinal-model.toml",
            file: "longitudinal-test3.toml",
            name: "longitudinal-test3",
            description: "Table A.10: Table A.9 plus maneuvers 3->6, 6->3, 6->4, 6->8 and 8->6",
            automaton: test3,
        },
        Fixture {
            model: "examples/longitudinal-15-model.toml",
            file: "longitudinal-15.toml",
            name: "longitudinal-15-trim",
            description: "15 trims (300-500 ft/s by 50, -5/0/+5 deg) and a maneuver for every ordered pair the LP \
                          reaches; maneuvers LP-synthesised from examples/longitudinal-15-model.toml",
            automaton: fifteen,
        },
    ])
}

fn render(f: &Fixture) -> String {
    let a = f.automaton.clone().with_name(f.name).with_description(f.description);
    format!(
        "# Generated by `cargo xtask fixtures` from {} (LP maneuver synthesis,\n\
         # thesis 3.3.1). Do not edit: change the model or xtask/src/fixtures.rs and regenerate.\n\
         # Units: ft, s, deg. State (dx, dz) ft, forward and up.\n{}",
        f.model,
        to_spec_toml(&a)
    )
}

/// Numerical comparison of two automata (same trims and maneuvers, values to rounding).
fn same(a: &Automaton, b: &Automaton) -> Result<(), String> {
    if a.trims() != b.trims() {
        return Err("trims differ".into());
    }
    if a.maneuvers().len() != b.maneuvers().len() {
        return Err(format!("{} maneuvers vs {}", a.maneuvers().len(), b.maneuvers().len()));
    }
    for (m, n) in a.maneuvers().iter().zip(b.maneuvers()) {
        let close = |x: f64, y: f64, tol: f64| (x - y).abs() <= tol;
        let ok = m.from == n.from
            && m.to == n.to
            && close(m.duration_s, n.duration_s, 1e-6)
            && close(m.cost, n.cost, 1e-6)
            && m.displacement.iter().zip(&n.displacement).all(|(x, y)| close(*x, *y, 1e-3))
            && close(m.heading_change_deg, n.heading_change_deg, 1e-6);
        if !ok {
            return Err(format!("maneuver {} -> {} differs: {m:?} vs {n:?}", m.from, m.to));
        }
    }
    Ok(())
}

/// Writes (or, with `check`, verifies) the generated fixtures. Returns false
/// when a check fails.
pub fn run(check: bool) -> Result<bool, String> {
    let root = project_root();
    let fixtures = generate()?;
    let mut ok = true;
    for f in &fixtures {
        let text = render(f);
        for dir in ["fixtures/automata", "examples"] {
            let path = root.join(dir).join(f.file);
            let rel = Path::new(dir).join(f.file);
            if check {
                let committed = match std::fs::read_to_string(&path) {
                    Ok(t) => t,
                    Err(e) => {
                        eprintln!("FAIL {}: {e}", rel.display());
                        ok = false;
                        continue;
                    }
                };
                let parsed = parse_spec(&committed, &rel.display().to_string()).map_err(|e| e.to_string())?;
                let fresh = parse_spec(&text, "generated").map_err(|e| e.to_string())?;
                match same(&parsed, &fresh) {
                    Ok(()) => println!("ok   {}", rel.display()),
                    Err(why) => {
                        eprintln!("FAIL {}: {why} (regenerate with `cargo xtask fixtures`)", rel.display());
                        ok = false;
                    }
                }
            } else {
                grid::storage::write_bytes_atomic(&path, text.as_bytes()).map_err(|e| e.to_string())?;
                println!(
                    "wrote {} ({} trims, {} maneuvers)",
                    rel.display(),
                    f.automaton.n_trims(),
                    f.automaton.maneuvers().len()
                );
            }
        }
    }
    Ok(ok)
}
