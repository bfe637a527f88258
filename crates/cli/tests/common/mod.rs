//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The workspace root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// A fixture automaton spec.
pub fn fixture(name: &str) -> PathBuf {
    root().join("fixtures/automata").join(name)
}

/// Run `vfguide` with arguments in `dir`.
pub fn vfguide(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vfguide")).args(args).current_dir(dir).output().expect("run vfguide")
}

/// Run `vfguide` with stdin.
pub fn vfguide_stdin(dir: &Path, args: &[&str], stdin: &[u8]) -> Output {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_vfguide"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn vfguide");
    // the tool may reject its input file and exit before reading stdin: a
    // broken pipe here is expected, not a failure
    let _ = child.stdin.take().unwrap().write_all(stdin);
    child.wait_with_output().unwrap()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Assert an exit code, showing the output on failure.
pub fn assert_code(o: &Output, code: i32) {
    assert_eq!(o.status.code(), Some(code), "stdout:\n{}\nstderr:\n{}", stdout(o), stderr(o));
}

/// A small grid spec for the double integrator (fast in debug builds).
pub const SMALL_DI_GRID: &str = r#"format = "vfguide-grid/1"
[[axis]]
kind = "uniform"
name = "x [ft]"
min = -20.0
max = 20.0
n = 401
[goal]
position_tolerance_ft = 0.05
"#;

/// A small horizontal-plane grid spec: x and y uniform over [-600, 600] ft with `n_xy`
/// points each, 12 heading slices, 1 s coasting steps, any heading at the goal within
/// `goal_ft`; `settings` are extra top-level keys (e.g. `infinity = "strict"\n`).
pub fn small_plane_grid(n_xy: usize, goal_ft: f64, settings: &str) -> String {
    let xy = format!("[[axis]]\nkind = \"uniform\"\nmin = -600.0\nmax = 600.0\nn = {n_xy}\n");
    format!(
        "format = \"vfguide-grid/1\"\ncoast_s = 1.0\n{settings}{xy}{xy}\
         [[axis]]\nkind = \"periodic\"\nmin = 0.0\nperiod = 360.0\nn = 12\n\
         [goal]\nposition_tolerance_ft = {goal_ft:.1}\nheading_tolerance_deg = 180.0\n"
    )
}

/// Run `vfguide solve SPEC --grid GRID --goal GOAL -q EXTRA... -o OUT` in `dir`.
pub fn solve_cmd(dir: &Path, spec: &Path, grid: &str, goal: &str, extra: &[&str], out: &str) -> Output {
    let spec = spec.to_str().unwrap();
    let mut args = vec!["solve", spec, "--grid", grid, "--goal", goal, "-q"];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["-o", out]);
    vfguide(dir, &args)
}

/// Solve the double integrator on the small grid into `dir/name`.
pub fn solve_small(dir: &Path, spec: &str, name: &str) -> PathBuf {
    std::fs::write(dir.join("grid.toml"), SMALL_DI_GRID).unwrap();
    let o = solve_cmd(dir, &fixture(spec), "grid.toml", "12", &[], name);
    assert_code(&o, 0);
    dir.join(name)
}
