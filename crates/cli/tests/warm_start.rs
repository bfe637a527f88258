//! `vfguide solve --warm-start`: recalculation from the nominal value function.

mod common;

use common::*;

fn solve_json(
    dir: &std::path::Path,
    spec: &str,
    out: &str,
    extra: &[&str],
) -> (std::process::Output, serde_json::Value) {
    let spec = fixture(spec);
    let mut a = vec!["solve", spec.to_str().unwrap(), "--grid", "grid.toml", "--goal", "12", "-q", "--json", "-o", out];
    a.extend_from_slice(extra);
    let o = vfguide(dir, &a);
    let v = serde_json::from_str(&stdout(&o)).unwrap_or(serde_json::Value::Null);
    (o, v)
}

fn values(path: &std::path::Path) -> Vec<f64> {
    grid::storage::read(path).unwrap().table.values().to_vec()
}

#[test]
fn warm_started_recalculation_equals_the_cold_solve() {
    let tmp = tempfile::tempdir().unwrap();
    let nominal = solve_small(tmp.path(), "di-nominal.toml", "nom.vf");
    let (o, cold) = solve_json(tmp.path(), "di-test1-trim-removal.toml", "cold.vf", &[]);
    assert_code(&o, 0);
    let (o, warm) = solve_json(tmp.path(), "di-test1-trim-removal.toml", "warm.vf", &["--warm-start", "nom.vf"]);
    assert_code(&o, 0);
    let kept = warm["warm_start_kept_share"].as_f64().unwrap();
    assert!(kept > 0.1 && kept < 1.0, "kept share {kept}");
    assert!(cold["warm_start"].is_null());
    let (c, w) = (values(&tmp.path().join("cold.vf")), values(&tmp.path().join("warm.vf")));
    assert_eq!(c.len(), w.len());
    for (i, (a, b)) in c.iter().zip(&w).enumerate() {
        assert_eq!(a.is_finite(), b.is_finite(), "value {i}: cold {a}, warm {b}");
        if a.is_finite() {
            assert!((a - b).abs() <= 1e-6 * a.abs().max(1.0), "value {i}: cold {a}, warm {b}");
        }
    }
    let (ic, iw) = (cold["iterations"].as_u64().unwrap(), warm["iterations"].as_u64().unwrap());
    assert!(iw <= ic, "warm {iw} sweeps, cold {ic}");
    assert!(nominal.exists());
}

#[test]
fn a_warm_start_for_another_problem_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    solve_small(tmp.path(), "di-nominal.toml", "nom.vf");
    let spec = fixture("di-test1-trim-removal.toml");
    let solve = |grid: &str, goal: &str, warm: &str| {
        let a =
            ["solve", spec.to_str().unwrap(), "--grid", grid, "--goal", goal, "-q", "-o", "x.vf", "--warm-start", warm];
        let o = vfguide(tmp.path(), &a);
        assert_code(&o, 2);
        stderr(&o)
    };
    // another grid
    let coarse = common::SMALL_DI_GRID.replace("n = 401", "n = 201");
    std::fs::write(tmp.path().join("coarse.toml"), coarse).unwrap();
    let e = solve("coarse.toml", "12", "nom.vf");
    assert!(e.contains("another grid"), "{e}");
    // another goal trim
    let e = solve("grid.toml", "11", "nom.vf");
    assert!(e.contains("goal trim"), "{e}");
    // not a value function
    std::fs::write(tmp.path().join("junk.vf"), b"not a vf").unwrap();
    let e = solve("grid.toml", "12", "junk.vf");
    assert!(e.contains("junk.vf"), "{e}");
    assert!(!tmp.path().join("x.vf").exists(), "nothing written on bad input");
}
