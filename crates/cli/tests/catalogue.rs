//! `vfguide catalogue`: shares built in parallel merge to the one-shot
//! catalogue byte for byte, a killed build keeps its finished scenarios and
//! resumes to the same bytes, and lookup picks the table of a health mask.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{assert_code, root, stderr, stdout, vfguide, SMALL_DI_GRID};
use guidance::catalogue::{CatalogueIndex, ScenarioTag};
use guidance::health::reconfigure;

/// A work directory with the grid and the example scenario list.
fn setup(grid: &str) -> (tempfile::TempDir, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("grid.toml"), grid).unwrap();
    std::fs::copy(root().join("examples/di-scenarios.toml"), dir.path().join("scenarios.toml")).unwrap();
    let spec = root().join("examples/di-nominal.toml");
    let args = [spec.to_str().unwrap(), "--grid", "grid.toml", "--scenarios", "scenarios.toml", "-q"];
    (dir, args.iter().map(|s| s.to_string()).collect())
}

fn build_args<'a>(common: &'a [String], extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec!["catalogue", "build"];
    v.extend(common.iter().map(String::as_str));
    v.extend_from_slice(extra);
    v
}

/// Every file of a catalogue directory except the timings (build times
/// differ from run to run; they are kept out of the index for that reason).
fn catalogue_files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with("timings"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect()
}

fn vf_files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let mut v: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "vf") && !p.file_name().unwrap().to_string_lossy().starts_with('.')
        })
        .collect();
    v.sort();
    v
}

fn assert_same(a: &Path, b: &Path) {
    let (fa, fb) = (catalogue_files(a), catalogue_files(b));
    assert_eq!(fa.keys().collect::<Vec<_>>(), fb.keys().collect::<Vec<_>>(), "file lists of {a:?} and {b:?}");
    for (name, bytes) in &fa {
        assert!(bytes == &fb[name], "{name} differs between {a:?} and {b:?}");
    }
}

#[test]
fn two_shares_built_in_parallel_merge_to_the_one_shot_catalogue() {
    let (dir, common) = setup(SMALL_DI_GRID);
    let d = dir.path();
    let o = vfguide(d, &build_args(&common, &["--out", "whole"]));
    assert_code(&o, 0);
    // the two shares at the same time, in two processes, as a job array would
    let spawn = |shard: &str, out: &str| {
        Command::new(env!("CARGO_BIN_EXE_vfguide"))
            .args(build_args(&common, &["--shard", shard, "--out", out, "--jobs", "1"]))
            .current_dir(d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn("0/2", "share-a"), spawn("1/2", "share-b"));
    for c in [a, b] {
        assert_code(&c.wait_with_output().unwrap(), 0);
    }
    // scenario k in shard k mod 2: 0, 2, 4 and 1, 3
    let names = |p: &str| {
        vf_files(&d.join(p))
            .iter()
            .map(|f| f.file_name().unwrap().to_string_lossy()[..4].to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(names("share-a"), ["s000", "s002", "s004"]);
    assert_eq!(names("share-b"), ["s001", "s003"]);
    assert!(
        d.join("share-a/catalogue-shard-0-of-2.json").exists() && d.join("share-b/timings-shard-1-of-2.json").exists()
    );

    // one share alone is incomplete: the missing scenarios and their shard are named, nothing is written
    let o = vfguide(d, &["catalogue", "merge", "share-a", "--out", "partial"]);
    assert_code(&o, 1);
    let e = stderr(&o);
    assert!(
        e.contains("2 of 5 scenarios missing")
            && e.contains("s001-test1-trims-1-4.vf")
            && e.contains("shard(s) 1 of 2"),
        "{e}"
    );
    assert!(!d.join("partial/catalogue.json").exists());

    let o = vfguide(d, &["catalogue", "merge", "share-a", "share-b", "--out", "merged"]);
    assert_code(&o, 0);
    assert!(stdout(&o).contains("5 scenarios"), "{}", stdout(&o));
    assert_same(&d.join("whole"), &d.join("merged"));
    // the timings of both shares are carried over
    let t: serde_json::Value = serde_json::from_slice(&std::fs::read(d.join("merged/timings.json")).unwrap()).unwrap();
    assert_eq!(t["scenarios"].as_object().unwrap().len(), 5);
    assert_eq!(t["runs"].as_array().unwrap().len(), 2);

    // shares of another catalogue do not merge with these
    std::fs::write(d.join("grid201.toml"), SMALL_DI_GRID.replace("n = 401", "n = 201")).unwrap();
    let other: Vec<String> =
        common.iter().map(|a| if a == "grid.toml" { "grid201.toml".into() } else { a.clone() }).collect();
    let o = vfguide(d, &build_args(&other, &["--shard", "1/2", "--out", "other"]));
    assert_code(&o, 0);
    let o = vfguide(d, &["catalogue", "merge", "share-a", "other", "--out", "bad"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("does not belong with") && stderr(&o).contains("catalogue key"), "{}", stderr(&o));
    let o = vfguide(d, &build_args(&common, &["--shard", "1/3", "--out", "three"]));
    assert_code(&o, 0);
    let o = vfguide(d, &["catalogue", "merge", "share-a", "three", "--out", "bad"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("3 shards instead of 2"), "{}", stderr(&o));

    // every file carries its scenario, and its automaton is the nominal one with the mask applied
    let index: CatalogueIndex =
        serde_json::from_slice(&std::fs::read(d.join("merged/catalogue.json")).unwrap()).unwrap();
    let nominal = vfguide_cli::files::load_spec(&root().join("examples/di-nominal.toml")).unwrap();
    assert_eq!(index.skipped.len(), 1, "the loss of goal trim 12 is skipped");
    for e in &index.scenarios {
        let vf = vfguide_cli::files::load_vf(&d.join("merged").join(&e.file)).unwrap();
        let tag = ScenarioTag::read(vf.metadata(), &e.file).unwrap().unwrap();
        assert_eq!((tag.scenario.k, &tag.scenario.name, &tag.scenario.mask), (e.k, &e.name, &e.mask));
        assert_eq!(tag.key, index.key);
        assert_eq!(vf.metadata().automaton_fingerprint, reconfigure(&nominal, &e.mask).unwrap().fingerprint());
        assert!(vf.metadata().solver_setting("wall_s").is_none(), "no build time inside a catalogue table");
    }
    assert_eq!(
        index.total_bytes,
        vf_files(&d.join("merged")).iter().map(|p| std::fs::metadata(p).unwrap().len()).sum::<u64>()
    );
}

#[test]
fn a_killed_build_keeps_finished_scenarios_and_resumes_to_the_same_bytes() {
    // the example grid (4001 nodes): each scenario takes a while on one thread
    let grid = std::fs::read_to_string(root().join("examples/di-grid.toml")).unwrap();
    let (dir, common) = setup(&grid);
    let d = dir.path();
    let mut child = Command::new(env!("CARGO_BIN_EXE_vfguide"))
        .args(build_args(&common, &["--out", "killed", "--jobs", "1"]))
        .current_dir(d)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while vf_files(&d.join("killed")).is_empty() {
        assert!(child.try_wait().unwrap().is_none(), "the build ended before writing a scenario");
        assert!(t0.elapsed() < Duration::from_secs(300), "no scenario written in 300 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    // SIGKILL: no handler runs
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = vf_files(&d.join("killed"));
    assert!(!kept.is_empty() && kept.len() < 5, "killed after {} of 5 scenarios", kept.len());
    assert!(!d.join("killed/catalogue.json").exists(), "an incomplete build writes no index");
    for f in &kept {
        vfguide_cli::files::load_vf(f).unwrap();
    }
    let before: Vec<Vec<u8>> = kept.iter().map(|f| std::fs::read(f).unwrap()).collect();

    let o = vfguide(d, &build_args(&common, &["--out", "killed", "--json"]));
    assert_code(&o, 0);
    let summary: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(summary["present"].as_u64(), Some(kept.len() as u64), "the finished scenarios are skipped");
    assert_eq!(summary["solved"].as_u64(), Some(5 - kept.len() as u64));
    for (f, b) in kept.iter().zip(&before) {
        assert!(&std::fs::read(f).unwrap() == b, "{f:?} was rewritten");
    }
    let o = vfguide(d, &build_args(&common, &["--out", "reference"]));
    assert_code(&o, 0);
    assert_same(&d.join("killed"), &d.join("reference"));
    assert!(!std::fs::read_dir(d.join("killed")).unwrap().any(|e| e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .contains(".tmp-")));
}

#[test]
fn a_damaged_scenario_file_is_solved_again() {
    let (dir, common) = setup(SMALL_DI_GRID);
    let d = dir.path();
    assert_code(&vfguide(d, &build_args(&common, &["--out", "cat"])), 0);
    let reference = catalogue_files(&d.join("cat"));
    let victim = d.join("cat/s003-lose-23.vf");
    let bytes = std::fs::read(&victim).unwrap();
    std::fs::write(&victim, &bytes[..bytes.len() / 2]).unwrap();
    // a file of another scenario under this one's name is not taken either
    std::fs::copy(d.join("cat/s000-nominal.vf"), d.join("cat/s004-lose-21-12.vf")).unwrap();
    let o = vfguide(
        d,
        &build_args(&common, &["--out", "cat", "--json"]).into_iter().filter(|a| *a != "-q").collect::<Vec<_>>(),
    );
    assert_code(&o, 0);
    let e = stderr(&o);
    assert!(e.contains("rebuilding") && e.contains("s003-lose-23.vf") && e.contains("s004-lose-21-12.vf"), "{e}");
    let summary: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!((summary["solved"].as_u64(), summary["present"].as_u64()), (Some(2), Some(3)));
    assert_eq!(catalogue_files(&d.join("cat")), reference);
}

#[test]
fn lookup_picks_the_table_of_the_health_mask() {
    let (dir, common) = setup(SMALL_DI_GRID);
    let d = dir.path();
    assert_code(&vfguide(d, &build_args(&common, &["--out", "cat"])), 0);
    let pick = |args: &[&str]| {
        let mut v = vec!["catalogue", "lookup", "cat", "--json"];
        v.extend_from_slice(args);
        let o = vfguide(d, &v);
        let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap_or(serde_json::Value::Null);
        (o.status.code(), j)
    };
    let file = |j: &serde_json::Value| {
        j["file"].as_str().map(|f| Path::new(f).file_name().unwrap().to_string_lossy().into_owned())
    };
    // exact health states, whatever the order the losses are given in
    for (args, want) in [
        (vec![], "s000-nominal.vf"),
        (
            vec!["--lost-trim", "4", "--lost-trim", "2", "--lost-trim", "3", "--lost-trim", "1"],
            "s001-test1-trims-1-4.vf",
        ),
        (vec!["--accel-limits", "-0.5:1"], "s002-test3-decel.vf"),
        (vec!["--lost-trim", "23"], "s003-lose-23.vf"),
        (vec!["--lost-maneuver", "21:12"], "s004-lose-21-12.vf"),
        // a maneuver of a lost trim is lost with it
        (vec!["--lost-trim", "23", "--lost-maneuver", "23:12"], "s003-lose-23.vf"),
    ] {
        let (code, j) = pick(&args);
        assert_eq!((code, file(&j).as_deref()), (Some(0), Some(want)), "{args:?}: {j}");
        assert_eq!(j["match"], "exact", "{args:?}");
    }
    // covered by a scenario that lost more: conservative
    for (args, want, extra) in [
        (vec!["--lost-trim", "2"], "s001-test1-trims-1-4.vf", 3),
        (vec!["--lost-maneuver", "23:1"], "s003-lose-23.vf", 1),
    ] {
        let (code, j) = pick(&args);
        assert_eq!((code, file(&j).as_deref()), (Some(0), Some(want)), "{args:?}: {j}");
        assert_eq!(j["match"]["conservative"]["extra"], extra, "{args:?}: {j}");
    }
    // not covered, the goal trim lost, unknown ids
    assert_eq!(pick(&["--lost-trim", "5"]).0, Some(1));
    assert_eq!(pick(&["--lost-trim", "12"]).0, Some(1));
    assert_eq!(pick(&["--lost-trim", "99"]).0, Some(2));
    assert_eq!(pick(&["--lost-maneuver", "5-6"]).0, Some(2));
    // a directory of shards is not a catalogue
    assert_code(&vfguide(d, &build_args(&common, &["--shard", "0/2", "--out", "half"])), 0);
    let o = vfguide(d, &["catalogue", "lookup", "half"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("catalogue merge"), "{}", stderr(&o));
}

#[test]
fn bad_shards_goals_and_scenario_lists_are_input_errors() {
    let (dir, common) = setup(SMALL_DI_GRID);
    let d = dir.path();
    for (extra, want) in [
        (vec!["--shard", "2/2", "--out", "x"], "shard indices run from 0 to 1"),
        (vec!["--shard", "0/0", "--out", "x"], "at least 1"),
        (vec!["--goal", "99", "--out", "x"], "unknown trim 99"),
    ] {
        let o = vfguide(d, &build_args(&common, &extra));
        assert_code(&o, 2);
        assert!(stderr(&o).contains(want), "{extra:?}: {}", stderr(&o));
    }
    std::fs::write(
        d.join("bad.toml"),
        "format = \"vfguide-scenarios/1\"\n[[scenario]]\nname = \"x\"\nlost_trims = [12]\n",
    )
    .unwrap();
    let spec = root().join("examples/di-nominal.toml");
    let o = vfguide(
        d,
        &["catalogue", "build", spec.to_str().unwrap(), "--grid", "grid.toml", "--scenarios", "bad.toml", "--out", "x"],
    );
    assert_code(&o, 2);
    assert!(stderr(&o).contains("bad.toml: scenario 1 (`x`): it loses goal trim 12"), "{}", stderr(&o));
    std::fs::write(
        d.join("typo.json"),
        r#"{"format": "vfguide-scenarios/1", "scenario": [{"name": "x", "lost_trim": [3]}]}"#,
    )
    .unwrap();
    let o = vfguide(
        d,
        &[
            "catalogue",
            "build",
            spec.to_str().unwrap(),
            "--grid",
            "grid.toml",
            "--scenarios",
            "typo.json",
            "--out",
            "x",
        ],
    );
    assert_code(&o, 2);
    assert!(stderr(&o).contains("typo.json:1:") && stderr(&o).contains("lost_trim"), "{}", stderr(&o));
    // the lateral automaton's default goal is its only straight trim; the longitudinal one needs --goal
    let long = root().join("examples/longitudinal-nominal.toml");
    let g = root().join("examples/longitudinal-grid.toml");
    let o = vfguide(d, &["catalogue", "build", long.to_str().unwrap(), "--grid", g.to_str().unwrap(), "--out", "x"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("--goal"), "{}", stderr(&o));
}
