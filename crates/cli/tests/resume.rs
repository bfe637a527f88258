//! `vfguide solve --checkpoint` / `--resume`: a solve killed with SIGKILL
//! continues from its last checkpoint to the uninterrupted solve's table,
//! bit for bit (one worker thread).

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::*;

fn table_and_policy(path: &std::path::Path) -> (Vec<u64>, Vec<u32>) {
    let f = grid::storage::read(path).unwrap();
    let bits = f.table.values().iter().map(|v| v.to_bits()).collect();
    let policy = match &f.extra.iter().find(|c| c.name == "policy").expect("policy channel").data {
        grid::storage::ChannelData::U32(v) => v.clone(),
        other => panic!("policy is {}", other.type_name()),
    };
    (bits, policy)
}

#[test]
fn a_killed_solve_resumes_to_the_same_table_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let spec = root().join("examples/lateral-nominal.toml");
    let grid = root().join("examples/lateral-fast-grid.toml");
    let (spec, grid) = (spec.to_str().unwrap(), grid.to_str().unwrap());
    let base = ["solve", spec, "--grid", grid, "-q", "--precision", "f64"];
    let run_for = |goal: &str, extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_vfguide"))
            .args(base)
            .args(["--goal", goal])
            .args(extra)
            .current_dir(dir)
            .env("RAYON_NUM_THREADS", "1")
            .output()
            .unwrap()
    };
    let run = |extra: &[&str]| run_for("2", extra);
    assert_code(&run(&["-o", "whole.vf"]), 0);

    // the same solve, checkpointing after every iteration, killed after the first checkpoint
    let mut child = Command::new(env!("CARGO_BIN_EXE_vfguide"))
        .args(base)
        .args(["--goal", "2", "-o", "cut.vf", "--checkpoint", "ck.vf", "--checkpoint-every", "0"])
        .current_dir(dir)
        .env("RAYON_NUM_THREADS", "1")
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while !dir.join("ck.vf").exists() {
        assert!(t0.elapsed() < Duration::from_secs(300), "no checkpoint written");
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the solve ended ({status}) before its first checkpoint");
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!dir.join("cut.vf").exists(), "the solve finished before it was killed: use a larger grid");

    let o = run(&["-o", "cut.vf", "--resume", "ck.vf"]);
    assert_code(&o, 0);
    let (whole, cut) = (table_and_policy(&dir.join("whole.vf")), table_and_policy(&dir.join("cut.vf")));
    assert!(whole.0 == cut.0, "resumed table differs from the uninterrupted one");
    assert!(whole.1 == cut.1, "resumed policy differs from the uninterrupted one");

    // a checkpoint of another problem is refused, naming what differs
    let o = run_for("1", &["-o", "x.vf", "--resume", "ck.vf"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("goal trim"), "{}", stderr(&o));
    let o = run(&["-o", "x.vf", "--resume", "whole.vf"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("not a checkpoint"), "{}", stderr(&o));
}
