//! `vfguide solve --precision u16`: the quantised table is read by
//! inspect, query, plan and plot through the same loader as an f32 one,
//! with the stated error bound, and damaged u16 files are rejected.

mod common;

use common::*;

/// Solve the small double integrator at `precision` into `dir/name`.
fn solve_at(dir: &std::path::Path, precision: &str, name: &str) -> std::path::PathBuf {
    std::fs::write(dir.join("grid.toml"), SMALL_DI_GRID).unwrap();
    let spec = fixture("di-nominal.toml");
    let o = vfguide(
        dir,
        &[
            "solve",
            spec.to_str().unwrap(),
            "--grid",
            "grid.toml",
            "--goal",
            "12",
            "--precision",
            precision,
            "-q",
            "-o",
            name,
        ],
    );
    assert_code(&o, 0);
    dir.join(name)
}

#[test]
fn u16_table_is_read_by_inspect_query_plan_and_plot() {
    let tmp = tempfile::tempdir().unwrap();
    let (f32_vf, u16_vf) = (solve_at(tmp.path(), "f32", "f32.vf"), solve_at(tmp.path(), "u16", "u16.vf"));
    let size = |p: &std::path::Path| std::fs::metadata(p).unwrap().len();
    assert!(size(&u16_vf) < size(&f32_vf), "{} vs {}", size(&u16_vf), size(&f32_vf));

    let o = vfguide(tmp.path(), &["inspect", "u16.vf", "--json"]);
    assert_code(&o, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["format_version"], 2);
    assert_eq!(v["precision"], "u16");
    assert_eq!(v["solver"]["precision"], "u16");
    let bound = v["max_abs_error"].as_f64().unwrap();
    // the DI values span about 0..20 s: half a step is about 20 / 65534 / 2 = 1.5e-4 s
    assert!(bound > 0.0 && bound < 5e-4, "{bound}");
    let o = vfguide(tmp.path(), &["inspect", "f32.vf", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!((v["format_version"].as_u64(), v["precision"].as_str()), (Some(1), Some("f32")));
    assert!(v["max_abs_error"].is_null());
    let o = vfguide(tmp.path(), &["inspect", "u16.vf"]);
    assert!(
        stdout(&o).contains("U16 values") && stdout(&o).contains("quantised: |stored - solved| <="),
        "{}",
        stdout(&o)
    );

    // query: every answer within the bound (plus f32 rounding) of the f32 table's, infinities alike
    let mut input = String::new();
    for k in 0..=80 {
        let x = -20.0 + 0.5 * k as f64 + 0.013;
        for trim in [1, 5, 12, 18, 23] {
            input.push_str(&format!("{{\"trim\": {trim}, \"state\": [{x}]}}\n"));
        }
    }
    let answers = |vf: &str| -> Vec<Option<f64>> {
        let o = vfguide_stdin(tmp.path(), &["query", vf], input.as_bytes());
        assert_code(&o, 0);
        stdout(&o).lines().map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["cost"].as_f64()).collect()
    };
    let (a16, a32) = (answers("u16.vf"), answers("f32.vf"));
    assert_eq!(a16.len(), 81 * 5);
    let mut finite = 0;
    for (i, (x, y)) in a16.iter().zip(&a32).enumerate() {
        match (x, y) {
            (Some(x), Some(y)) => {
                finite += 1;
                assert!((x - y).abs() <= bound + 1e-5, "query {i}: u16 {x} vs f32 {y}");
            }
            (None, None) => {}
            _ => panic!("query {i}: u16 {x:?} vs f32 {y:?}"),
        }
    }
    assert!(finite > 300, "{finite}");

    // plan: the same flight within 0.05 s
    let fly = |vf: &str| {
        let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--from", "5", "--trim", "21", "--json"]);
        assert_code(&o, 0);
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        v["time_s"].as_f64().unwrap()
    };
    let (t16, t32) = (fly("u16.vf"), fly("f32.vf"));
    assert!((t16 - t32).abs() <= 0.05, "u16 {t16} s vs f32 {t32} s");

    let o = vfguide(tmp.path(), &["plot", "u16.vf", "--all-trims", "-o", "u16.svg"]);
    assert_code(&o, 0);
    assert!(std::fs::read_to_string(tmp.path().join("u16.svg")).unwrap().contains("<svg"));
}

#[test]
fn damaged_u16_files_are_rejected_naming_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let vf = solve_at(tmp.path(), "u16", "u16.vf");
    let bytes = std::fs::read(&vf).unwrap();
    std::fs::write(tmp.path().join("trunc.vf"), &bytes[..bytes.len() - 7]).unwrap();
    let mut flipped = bytes.clone();
    let k = flipped.len() / 2;
    flipped[k] ^= 0x04;
    std::fs::write(tmp.path().join("flip.vf"), &flipped).unwrap();
    // the u16 flag in a version-1 header
    let mut old = bytes.clone();
    old[8..10].copy_from_slice(&1u16.to_le_bytes());
    std::fs::write(tmp.path().join("v1.vf"), &old).unwrap();
    for (f, want) in [("trunc.vf", "truncated"), ("flip.vf", "checksum"), ("v1.vf", "format version 1 does not have")] {
        for cmd in [vec!["inspect", f], vec!["query", f], vec!["plot", f, "--all-trims", "-o", "x.svg"]] {
            let o = vfguide_stdin(tmp.path(), &cmd, b"{\"trim\": 12, \"state\": [0]}\n");
            assert_code(&o, 2);
            let e = stderr(&o);
            assert!(e.contains(want) && e.contains(f), "{cmd:?}: {e}");
            assert!(!e.contains("panicked"), "{e}");
        }
    }
}

#[test]
fn values_only_u16_table_flies_without_channels() {
    let tmp = tempfile::tempdir().unwrap();
    let full = solve_at(tmp.path(), "u16", "full.vf");
    let spec = fixture("di-nominal.toml");
    let o = vfguide(
        tmp.path(),
        &[
            "solve",
            spec.to_str().unwrap(),
            "--grid",
            "grid.toml",
            "--goal",
            "12",
            "--precision",
            "u16",
            "--values-only",
            "-q",
            "-o",
            "lean.vf",
        ],
    );
    assert_code(&o, 0);
    let lean = tmp.path().join("lean.vf");
    let size = |p: &std::path::Path| std::fs::metadata(p).unwrap().len();
    assert!(size(&lean) < size(&full), "{} vs {}", size(&lean), size(&full));
    let o = vfguide(tmp.path(), &["inspect", "lean.vf", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["channels"].as_array().map(Vec::len), Some(0));
    assert_eq!(v["precision"], "u16");
    // the same values: query answers and the nominal flight agree with the full file
    let q = b"{\"trim\": 21, \"state\": [5]}\n{\"trim\": 3, \"state\": [-7.25]}\n";
    let a = |f: &str| stdout(&vfguide_stdin(tmp.path(), &["query", f], q));
    assert_eq!(a("lean.vf"), a("full.vf"));
    let fly = |f: &str| {
        let o = vfguide(tmp.path(), &["plan", "--vf", f, "--from", "5", "--trim", "21", "--json"]);
        assert_code(&o, 0);
        serde_json::from_str::<serde_json::Value>(&stdout(&o)).unwrap()["time_s"].as_f64().unwrap()
    };
    assert_eq!(fly("lean.vf"), fly("full.vf"));
}
