//! Integration tests of every subcommand, including bad input.

mod common;

use common::*;

#[test]
fn check_reports_core_and_performance() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = fixture("lateral-nominal.toml");
    let o = vfguide(tmp.path(), &["check", spec.to_str().unwrap(), "--goal", "2", "--json"]);
    assert_code(&o, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["controllable"], true);
    assert_eq!(v["goal_report"]["core_trims"], serde_json::json!([2]));
    assert_eq!(v["goal_report"]["performance_trims"], serde_json::json!([1, 3]));
    let o = vfguide(tmp.path(), &["check", spec.to_str().unwrap(), "--goal", "2"]);
    assert_code(&o, 0);
    assert!(stdout(&o).contains("controllability core: trims 2"), "{}", stdout(&o));
}

#[test]
fn check_explains_unreachable_trims() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("oneway.toml"),
        "format = \"vfguide-automaton/1\"\nname = \"oneway\"\nkinematics = \"line\"\n\
         [maneuver_model]\nkind = \"constant-acceleration\"\naccel_min = -1.0\naccel_max = 1.0\n\
         [[trim]]\nid = 1\nvelocity = 0.0\nto = [2]\n[[trim]]\nid = 2\nvelocity = 1.0\n",
    )
    .unwrap();
    let o = vfguide(tmp.path(), &["check", "oneway.toml", "--goal", "1"]);
    assert_code(&o, 0);
    let out = stdout(&o);
    assert!(out.contains("controllable: no"), "{out}");
    assert!(out.contains("unreachable (1 trims)") && out.contains("trim 2:"), "{out}");
}

#[test]
fn malformed_spec_names_file_line_and_item() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("bad.toml"),
        "format = \"vfguide-automaton/1\"\nname = \"bad\"\nkinematics = \"line\"\n\n[[trim]]\nid = 1\nvelocty = 3.0\n",
    )
    .unwrap();
    let o = vfguide(tmp.path(), &["check", "bad.toml"]);
    assert_code(&o, 2);
    let e = stderr(&o);
    assert!(e.contains("bad.toml:7") && e.contains("velocty") && e.contains("velocity"), "{e}");
    // a missing file is bad input too
    let o = vfguide(tmp.path(), &["check", "missing.toml"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("missing.toml"));
}

#[test]
fn unknown_trim_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = fixture("di-nominal.toml");
    let o = vfguide(tmp.path(), &["check", spec.to_str().unwrap(), "--goal", "99"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("unknown trim 99"), "{}", stderr(&o));
    std::fs::write(tmp.path().join("grid.toml"), SMALL_DI_GRID).unwrap();
    let o =
        vfguide(tmp.path(), &["solve", spec.to_str().unwrap(), "--grid", "grid.toml", "--goal", "99", "-o", "x.vf"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("known trims: 1, 2"), "{}", stderr(&o));
    assert!(!tmp.path().join("x.vf").exists());
}

#[test]
fn solve_inspect_query_roundtrip() {
    let tmp = tempfile::tempdir().unwrap();
    let vf = solve_small(tmp.path(), "di-nominal.toml", "di.vf");
    let o = vfguide(tmp.path(), &["inspect", vf.to_str().unwrap(), "--json"]);
    assert_code(&o, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["automaton_name"], "di-nominal");
    assert_eq!(v["modes"], 23);
    assert_eq!(v["grid"]["nodes"], 401);
    assert_eq!(v["solver"]["termination"], "converged");
    assert_eq!(v["solver"]["goal_trim"], "12");
    assert_eq!(v["units"]["x"], "ft");
    let chans: Vec<&str> = v["channels"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(chans, ["partition", "policy"]);
    let o = vfguide(tmp.path(), &["inspect", vf.to_str().unwrap()]);
    assert_code(&o, 0);
    assert!(stdout(&o).contains("fingerprint"));

    let input = b"{\"trim\": 12, \"state\": [0.0]}\n{\"trim\": 21, \"state\": [5]}\n\n{\"trim\": 99, \"state\": [1]}\n\
{\"trim\": 12, \"state\": [25.0]}\nnot json\n{\"trim\": 12, \"state\": [1, 2]}\n{\"state\": [-1.5], \"trim\": 12}\n";
    let o = vfguide_stdin(tmp.path(), &["query", vf.to_str().unwrap()], input);
    assert_code(&o, 0);
    let lines: Vec<serde_json::Value> = stdout(&o).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 7, "{}", stdout(&o));
    assert_eq!(lines[0]["cost"], 0.0);
    let j = lines[1]["cost"].as_f64().unwrap();
    assert!((j - 9.1667).abs() < 0.05, "J(21, 5) = {j}");
    assert!(lines[2]["error"].as_str().unwrap().contains("unknown trim 99"));
    assert!(lines[3]["cost"].is_null());
    assert!(lines[3]["note"].as_str().unwrap().contains("outside"));
    assert!(lines[4]["error"].as_str().unwrap().contains("invalid JSON"));
    assert!(lines[5]["error"].as_str().unwrap().contains("2 components"));
    assert!(lines[6]["cost"].as_f64().unwrap() > 0.0);
}

/// A solve stopped at the iteration cap says so, and what its values are: an upper bound of
/// the fixed point with strict reads only (renormalised reads are not monotone).
#[test]
fn a_solve_stopped_at_the_cap_warns_and_says_what_its_values_bound() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("grid.toml"), SMALL_DI_GRID).unwrap();
    let spec = fixture("di-nominal.toml");
    for (rule, says) in
        [("strict", "an upper bound of the fixed point"), ("renormalize", "need not bound the fixed point")]
    {
        let extra = ["--max-iterations", "1", "--infinity", rule];
        let o = solve_cmd(tmp.path(), &spec, "grid.toml", "12", &extra, "capped.vf");
        assert_code(&o, 0);
        let e = stderr(&o);
        assert!(
            e.contains("warning: not converged: the iteration cap 1 was reached") && e.contains(says),
            "{rule}: {e}"
        );
        let o = vfguide(tmp.path(), &["inspect", "capped.vf", "--json"]);
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["solver"]["termination"], "max-iterations");
    }
    // causal reads (horizontal plane, strict) are not monotone either
    let grid = small_plane_grid(13, 100.0, "infinity = \"strict\"\nreads = \"causal\"\n");
    std::fs::write(tmp.path().join("plane.toml"), grid).unwrap();
    let spec = fixture("lateral-nominal.toml");
    let o = solve_cmd(tmp.path(), &spec, "plane.toml", "2", &["--max-iterations", "1"], "capped-plane.vf");
    assert_code(&o, 0);
    let e = stderr(&o);
    assert!(e.contains("not converged") && e.contains("with causal reads the values need not bound"), "{e}");
}

#[test]
fn damaged_contract_keys_are_bad_input_naming_file_and_key() {
    let tmp = tempfile::tempdir().unwrap();
    let vf = solve_small(tmp.path(), "di-nominal.toml", "di.vf");
    let good = grid::storage::read(&vf).unwrap();
    let damage = |name: &str, key: &str, value: &str| {
        let mut f = good.clone();
        for (k, v) in f.metadata.solver.iter_mut() {
            if k == key {
                *v = value.into();
            }
        }
        grid::storage::write_atomic(&tmp.path().join(name), &f, grid::storage::Precision::F32).unwrap();
    };
    damage("rule.vf", "infinity_rule", "Renormalise");
    damage("coast.vf", "coast", "fixed:never");
    for cmd in [vec!["query", "rule.vf"], vec!["plot", "rule.vf", "--all-trims", "-o", "x.svg"]] {
        let o = vfguide_stdin(tmp.path(), &cmd, b"{\"trim\": 12, \"state\": [0]}\n");
        assert_code(&o, 2);
        let e = stderr(&o);
        assert!(e.contains("rule.vf: solver metadata `infinity_rule` = \"Renormalise\" is not valid"), "{cmd:?}: {e}");
    }
    // inspect still shows the container
    assert_code(&vfguide(tmp.path(), &["inspect", "rule.vf"]), 0);
    // a damaged key is an error even when an option would override it
    for period in [None, Some("0.1")] {
        let mut cmd = vec!["plan", "--vf", "coast.vf", "--from", "5", "--trim", "21"];
        cmd.extend(period.map(|p| ["--period", p]).into_iter().flatten());
        let o = vfguide(tmp.path(), &cmd);
        assert_code(&o, 2);
        assert!(stderr(&o).contains("coast.vf: solver metadata `coast` = \"fixed:never\""), "{}", stderr(&o));
    }
}

#[test]
fn truncated_and_bit_flipped_vf_are_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let vf = solve_small(tmp.path(), "di-nominal.toml", "di.vf");
    let bytes = std::fs::read(&vf).unwrap();
    std::fs::write(tmp.path().join("trunc.vf"), &bytes[..bytes.len() / 2]).unwrap();
    std::fs::write(tmp.path().join("short.vf"), &bytes[..10]).unwrap();
    let mut flipped = bytes.clone();
    let k = flipped.len() - 100;
    flipped[k] ^= 0x10;
    std::fs::write(tmp.path().join("flip.vf"), &flipped).unwrap();
    std::fs::write(tmp.path().join("foreign.vf"), b"PK\x03\x04 this is a zip file, not a value function").unwrap();
    for (f, want) in [
        ("trunc.vf", "truncated"),
        ("short.vf", "truncated"),
        ("flip.vf", "checksum"),
        ("foreign.vf", "not a vfguide value-function file"),
    ] {
        for cmd in [vec!["inspect", f], vec!["query", f], vec!["plot", f, "--all-trims", "-o", "x.svg"]] {
            let o = vfguide_stdin(tmp.path(), &cmd, b"{\"trim\": 12, \"state\": [0]}\n");
            assert_code(&o, 2);
            assert!(stderr(&o).contains(want), "{cmd:?}: {}", stderr(&o));
            assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        }
        let o = vfguide(tmp.path(), &["plan", "--vf", f, "--from", "5", "--trim", "21"]);
        assert_code(&o, 2);
    }
}

#[test]
fn plan_nominal_reconfigured_recalculated() {
    let tmp = tempfile::tempdir().unwrap();
    let vf = solve_small(tmp.path(), "di-nominal.toml", "nom.vf");
    let rec = solve_small(tmp.path(), "di-test1-trim-removal.toml", "t1.vf");
    let nom = fixture("di-nominal.toml");
    let t1 = fixture("di-test1-trim-removal.toml");
    let (vf, rec, nom, t1) = (vf.to_str().unwrap(), rec.to_str().unwrap(), nom.to_str().unwrap(), t1.to_str().unwrap());
    let run = |extra: &[&str]| {
        let mut a = vec!["plan", "--vf", vf, "--spec", nom, "--from", "5", "--trim", "21", "--json"];
        a.extend_from_slice(extra);
        let o = vfguide(tmp.path(), &a);
        (o.status.code(), serde_json::from_str::<serde_json::Value>(&stdout(&o)).ok(), stderr(&o))
    };
    let (code, v, _) = run(&[]);
    assert_eq!(code, Some(0));
    let v = v.unwrap();
    assert_eq!(v["strategy"], "nominal");
    assert!(v["reconfiguration"].is_null());
    let t = v["time_s"].as_f64().unwrap();
    assert!((t - 9.1667).abs() < 0.2, "nominal time {t}");

    let (code, v, _) = run(&["--new-spec", t1, "--strategy", "reconfigured"]);
    assert_eq!(code, Some(0));
    let v = v.unwrap();
    assert!(v["reconfiguration"]["message"].as_str().unwrap().contains("reconfiguration"));
    assert!(v["time_s"].as_f64().unwrap() > t);

    let (code, v, _) = run(&["--new-spec", t1, "--strategy", "recalculated", "--recalculated", rec]);
    assert_eq!(code, Some(0), "{v:?}");
    assert_eq!(v.unwrap()["strategy"], "recalculated");

    let (code, v, _) = run(&["--new-spec", t1, "--strategy", "lookahead"]);
    assert!(code == Some(0) || code == Some(1), "{v:?}");

    // recalculated value function that does not belong to --new-spec
    let (code, _, e) = run(&["--new-spec", t1, "--strategy", "recalculated", "--recalculated", vf]);
    assert_eq!(code, Some(2));
    assert!(e.contains("fingerprint"), "{e}");
    // value function flown on another automaton without saying so
    let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--spec", t1, "--from", "5", "--trim", "21"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("reconfiguration"), "{}", stderr(&o));
    // text output and CSV
    let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--from", "5", "--trim", "21", "--csv", "run.csv"]);
    assert_code(&o, 0);
    assert!(stdout(&o).contains("outcome: goal reached"), "{}", stdout(&o));
    let csv = std::fs::read_to_string(tmp.path().join("run.csv")).unwrap();
    assert!(csv.starts_with("t,trim,x,action\n"), "{csv}");
}

#[test]
fn plan_state_outside_domain_and_bad_state() {
    let tmp = tempfile::tempdir().unwrap();
    let vf = solve_small(tmp.path(), "di-nominal.toml", "di.vf");
    let vf = vf.to_str().unwrap();
    let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--from", "100", "--trim", "12", "--json"]);
    assert_code(&o, 1);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["outcome"], "no-solution");
    assert!(v["estimated_cost"].is_null());
    let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--from", "1,2", "--trim", "12"]);
    assert_code(&o, 2);
    let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--from", "abc", "--trim", "12"]);
    assert_code(&o, 2);
    let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--from", "1", "--trim", "77"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("unknown trim 77"));
}

#[test]
fn reconfigure_and_diff() {
    let tmp = tempfile::tempdir().unwrap();
    let nom = fixture("di-nominal.toml");
    let nom = nom.to_str().unwrap();
    let o = vfguide(
        tmp.path(),
        &[
            "reconfigure",
            nom,
            "--remove-trim",
            "1",
            "--remove-trim",
            "2",
            "--remove-trim",
            "3",
            "--remove-trim",
            "4",
            "--name",
            "di-test1-trim-removal",
            "-o",
            "t1.toml",
        ],
    );
    assert_code(&o, 0);
    // equal to the fixture (same fingerprint, empty diff)
    let fx = fixture("di-test1-trim-removal.toml");
    let o = vfguide(tmp.path(), &["diff", fx.to_str().unwrap(), "t1.toml", "--json"]);
    assert_code(&o, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["identical"], true, "{v}");
    assert_eq!(v["fingerprint_old"], v["fingerprint_new"]);
    let o = vfguide(tmp.path(), &["reconfigure", nom, "--accel-limits", "-0.5:1", "-o", "t3.toml"]);
    assert_code(&o, 0);
    let fx3 = fixture("di-test3-accel-limits.toml");
    let o = vfguide(tmp.path(), &["diff", fx3.to_str().unwrap(), "t3.toml", "--json"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["identical"], true, "{v}");
    let o = vfguide(
        tmp.path(),
        &[
            "reconfigure",
            nom,
            "--add-trim",
            "id=24,velocity=3.45",
            "--remove-maneuver",
            "2:1",
            "--add-maneuver",
            "from=2,to=1,duration_s=3,displacement=-1",
            "-o",
            "t2.toml",
        ],
    );
    assert_code(&o, 0);
    let o = vfguide(tmp.path(), &["diff", nom, "t2.toml"]);
    assert_code(&o, 0);
    assert!(stdout(&o).contains("1 added"), "{}", stdout(&o));
    // bad edits
    let o = vfguide(tmp.path(), &["reconfigure", nom, "--remove-trim", "99", "-o", "x.toml"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("99"));
    assert!(!tmp.path().join("x.toml").exists());
    let o = vfguide(tmp.path(), &["reconfigure", nom, "--remove-maneuver", "2-1", "-o", "x.toml"]);
    assert_code(&o, 2);
    let o = vfguide(tmp.path(), &["reconfigure", nom, "-o", "x.toml"]);
    assert_code(&o, 2);
}

#[test]
fn plot_every_kind() {
    let tmp = tempfile::tempdir().unwrap();
    let vf = solve_small(tmp.path(), "di-nominal.toml", "nom.vf");
    let t1 = solve_small(tmp.path(), "di-test1-trim-removal.toml", "t1.vf");
    let (vf, t1) = (vf.to_str().unwrap(), t1.to_str().unwrap());
    let o = vfguide(tmp.path(), &["plan", "--vf", vf, "--from", "5", "--trim", "21", "--csv", "run.csv"]);
    assert_code(&o, 0);
    for (args, out) in [
        (vec!["--all-trims"], "all.svg"),
        (vec!["--trim", "21"], "one.svg"),
        (vec!["--diff", t1], "diff.svg"),
        (vec!["--partition"], "part.svg"),
        (vec!["--policy"], "pol.svg"),
        (vec!["--trajectory", "run.csv"], "traj.svg"),
        (vec!["--all-trims", "--trajectory", "run.csv"], "all.png"),
    ] {
        let mut a = vec!["plot", vf];
        a.extend(args);
        a.extend(["-o", out]);
        let o = vfguide(tmp.path(), &a);
        assert_code(&o, 0);
        let bytes = std::fs::read(tmp.path().join(out)).unwrap();
        if out.ends_with(".svg") {
            assert!(String::from_utf8(bytes).unwrap().contains("<svg"));
        } else {
            assert_eq!(&bytes[1..4], b"PNG");
        }
    }
    let o = vfguide(tmp.path(), &["plot", vf, "--trim", "99", "-o", "x.svg"]);
    assert_code(&o, 2);
    let o = vfguide(tmp.path(), &["plot", vf, "--all-trims", "-o", "x.pdf"]);
    assert_code(&o, 2);
}

#[test]
fn plane_automaton_solve_plan_plot() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("grid.toml"), small_plane_grid(25, 60.0, "")).unwrap();
    let spec = fixture("lateral-nominal.toml");
    let o = vfguide(
        tmp.path(),
        &["solve", spec.to_str().unwrap(), "--grid", "grid.toml", "--goal", "2", "-q", "-o", "lat.vf"],
    );
    assert_code(&o, 0);
    let o = vfguide(tmp.path(), &["plot", "lat.vf", "--trim", "2", "-o", "lat.svg"]);
    assert_code(&o, 0);
    let o = vfguide(tmp.path(), &["plot", "lat.vf", "--all-trims", "--at", "90", "-o", "all.svg"]);
    assert_code(&o, 0);
    let o = vfguide(tmp.path(), &["plan", "--vf", "lat.vf", "--from", "-400,0,0", "--trim", "2", "--csv", "run.csv"]);
    assert!(o.status.code() == Some(0) || o.status.code() == Some(1), "{}", stderr(&o));
    let o = vfguide(tmp.path(), &["plot", "lat.vf", "--trajectory", "run.csv", "-o", "traj.svg"]);
    assert_code(&o, 0);
    // causal reads: the kernel's (strict reads), recorded in the file; refused with renormalised reads
    let o = vfguide(
        tmp.path(),
        &["solve", spec.to_str().unwrap(), "--grid", "grid.toml", "--goal", "2", "--reads", "causal", "-o", "c.vf"],
    );
    assert_ne!(o.status.code(), Some(0));
    assert!(stderr(&o).contains("causal reads need the horizontal-plane kernel"), "{}", stderr(&o));
    let args = ["--goal", "2", "--reads", "causal", "--infinity", "strict", "-q", "-o", "c.vf"];
    let o = vfguide(tmp.path(), &[&["solve", spec.to_str().unwrap(), "--grid", "grid.toml"][..], &args[..]].concat());
    assert_code(&o, 0);
    let o = vfguide(tmp.path(), &["inspect", "c.vf"]);
    assert!(stdout(&o).contains("reads = causal"), "{}", stdout(&o));
    // a pose arrival (`goal.arrival`): recorded in the file, charged by the value and by `plan`
    let text = std::fs::read_to_string(tmp.path().join("grid.toml")).unwrap();
    std::fs::write(tmp.path().join("pose.toml"), format!("{text}arrival = \"pose\"\n")).unwrap();
    let o = vfguide(
        tmp.path(),
        &["solve", spec.to_str().unwrap(), "--grid", "pose.toml", "--goal", "2", "-q", "-o", "pose.vf"],
    );
    assert_code(&o, 0);
    let o = vfguide(tmp.path(), &["inspect", "pose.vf"]);
    assert!(stdout(&o).contains("arrival = pose"), "{}", stdout(&o));
    let value = |vf: &str| {
        let o = vfguide_stdin(tmp.path(), &["query", vf], b"{\"trim\": 2, \"state\": [-400.0, 0.0, 0.0]}\n");
        let line: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        line["cost"].as_f64().unwrap()
    };
    // straight on along the axis: the set is entered 60 ft short of the goal, 1.2 s at 50 ft/s
    let (set, pose) = (value("lat.vf"), value("pose.vf"));
    assert!((set - 340.0 / 50.0).abs() < 1e-6 && (pose - 400.0 / 50.0).abs() < 1e-6, "set {set}, pose {pose}");
    let o = vfguide(tmp.path(), &["plan", "--vf", "pose.vf", "--from", "-400,0,0", "--trim", "2", "--json"]);
    assert_code(&o, 0);
    let plan: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let (cost, leg) = (plan["cost"].as_f64().unwrap(), plan["arrival_cost"].as_f64().unwrap());
    assert!((leg - 1.2).abs() < 1e-6 && (cost + leg - pose).abs() < 1e-6, "{plan}");
    // a line grid for a plane automaton is bad input, and so is a missing coast_s
    std::fs::write(tmp.path().join("line.toml"), SMALL_DI_GRID).unwrap();
    let o = vfguide(tmp.path(), &["solve", spec.to_str().unwrap(), "--grid", "line.toml", "--goal", "2", "-o", "x.vf"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("axes"), "{}", stderr(&o));
}

#[test]
fn bad_grid_spec() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = fixture("di-nominal.toml");
    std::fs::write(
        tmp.path().join("g.toml"),
        "format = \"vfguide-grid/1\"\n[[axis]]\nkind = \"uniform\"\nmin = 1.0\nmax = -1.0\nn = 5\n",
    )
    .unwrap();
    let o = vfguide(tmp.path(), &["solve", spec.to_str().unwrap(), "--grid", "g.toml", "--goal", "12", "-o", "x.vf"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("g.toml"), "{}", stderr(&o));
    std::fs::write(
        tmp.path().join("g2.toml"),
        "format = \"vfguide-grid/1\"\n[[axis]]\nkind = \"uniform\"\nmin = -1.0\nmax = 1.0\nn = 5\nstep = 3\n",
    )
    .unwrap();
    let o = vfguide(tmp.path(), &["solve", spec.to_str().unwrap(), "--grid", "g2.toml", "--goal", "12", "-o", "x.vf"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("g2.toml:") && stderr(&o).contains("step"), "{}", stderr(&o));
}

#[test]
fn synth_writes_a_spec_that_matches_the_constant_acceleration_model() {
    let tmp = tempfile::tempdir().unwrap();
    let model = root().join("examples/di-model.toml");
    let o = vfguide(tmp.path(), &["synth", model.to_str().unwrap(), "-o", "out.toml", "--json", "-q"]);
    assert_code(&o, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["maneuvers"], 5, "{v}");
    // The synthesised spec is a valid automaton ...
    let o = vfguide(tmp.path(), &["check", "out.toml", "--goal", "2"]);
    assert_code(&o, 0);
    // ... whose maneuvers are the exact constant-acceleration ones (|u| <= 1 ft/s^2):
    // -3 -> 0 ft/s takes 3 s over -4.5 ft; -3 -> +3 ft/s takes 6 s over 0 ft.
    let text = std::fs::read_to_string(tmp.path().join("out.toml")).unwrap();
    let a = automaton::parse_spec(&text, "out.toml").unwrap();
    let m = &a.maneuvers()[a.maneuver_between(1, 2).unwrap()];
    assert!((m.duration_s - 3.0).abs() < 1e-9 && (m.displacement[0] + 4.5).abs() < 1e-6, "{m:?}");
    let m = &a.maneuvers()[a.maneuver_between(1, 3).unwrap()];
    assert!((m.duration_s - 6.0).abs() < 1e-9 && m.displacement[0].abs() < 1e-6, "{m:?}");
    assert!(a.maneuver_between(3, 1).is_none(), "trim 3 lists `to = [2]` only");
    // The time histories: -3 -> 0 ft/s decelerates at the +1 ft/s^2 limit for 30 steps of 0.1 s.
    let o = vfguide(tmp.path(), &["synth", model.to_str().unwrap(), "-o", "out.toml", "-q", "--trajectories", "m.csv"]);
    assert_code(&o, 0);
    let csv = std::fs::read_to_string(tmp.path().join("m.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("from,to,step,t_s,x1,x2,u"));
    let rows: Vec<Vec<&str>> =
        lines.map(|l| l.split(',').collect()).filter(|r: &Vec<&str>| r[0] == "1" && r[1] == "2").collect();
    assert_eq!(rows.len(), 31, "N + 1 samples");
    assert!(rows[..30].iter().all(|r| (r[6].parse::<f64>().unwrap() - 1.0).abs() < 1e-6), "bang at +1");
    assert_eq!(rows[30][6], "", "no input after the last sample");
    assert!(
        (rows[30][5].parse::<f64>().unwrap()).abs() < 1e-6 && (rows[30][4].parse::<f64>().unwrap() + 4.5).abs() < 1e-5
    );
}

#[test]
fn synth_rejects_bad_models_naming_the_item() {
    let tmp = tempfile::tempdir().unwrap();
    let base = "format = \"vfguide-linear-model/1\"\nname = \"x\"\nkinematics = \"line\"\ntime = \"continuous\"\n\
                dt = 0.1\nA = [[0.0, 1.0], [0.0, 0.0]]\nB = [[0.0], [1.0]]\n\
                [bounds]\nstate_min = [-10.0, -10.0]\nstate_max = [10.0, 10.0]\ninput_min = [-1.0]\ninput_max = [1.0]\n";
    let trims =
        "[[trim]]\nid = 1\nstate = [0.0, 0.0]\ninput = [0.0]\n[[trim]]\nid = 2\nstate = [0.0, 3.0]\ninput = [0.0]\n";
    // No [position] table: the displacement could not be measured.
    std::fs::write(tmp.path().join("nopos.toml"), format!("{base}{trims}")).unwrap();
    let o = vfguide(tmp.path(), &["synth", "nopos.toml", "-o", "out.toml"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("nopos.toml") && stderr(&o).contains("[position]"), "{}", stderr(&o));
    // The velocity declared as the drifting position feeds back into the position.
    let pos_x2 = "[position]\nstate = \"x2\"\n";
    std::fs::write(tmp.path().join("fb.toml"), format!("{base}{pos_x2}{trims}")).unwrap();
    let o = vfguide(tmp.path(), &["synth", "fb.toml", "-o", "out.toml"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("must not feed back"), "{}", stderr(&o));
    // A trim that is not an equilibrium: u = 0.5 keeps accelerating.
    let pos_x1 = "[position]\nstate = \"x1\"\n";
    let accelerating = trims.replace("state = [0.0, 3.0]\ninput = [0.0]", "state = [0.0, 3.0]\ninput = [0.5]");
    std::fs::write(tmp.path().join("bad.toml"), format!("{base}{pos_x1}{accelerating}")).unwrap();
    let o = vfguide(tmp.path(), &["synth", "bad.toml", "-o", "out.toml"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("[[trim]] id 2 is not an equilibrium"), "{}", stderr(&o));
    // A typo is reported with its line.
    std::fs::write(tmp.path().join("typo.toml"), format!("{base}[position]\nstat = \"x1\"\n{trims}")).unwrap();
    let o = vfguide(tmp.path(), &["synth", "typo.toml", "-o", "out.toml"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("typo.toml:") && stderr(&o).contains("stat"), "{}", stderr(&o));
    assert!(!tmp.path().join("out.toml").exists(), "nothing is written on error");
}

#[test]
fn plan_lookahead_partition_recovers_a_lost_climb_trim() {
    // Longitudinal Test 1 part 1b (thesis Table 3.8): trim 9, the steep climb, is lost; the greedy
    // reconfigured strategy runs out of climb, the partition-aware look-ahead reaches the waypoint.
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("g.toml"),
        "format = \"vfguide-grid/1\"\ncoast_s = 0.5\n\
         [[axis]]\nkind = \"uniform\"\nmin = -16000.0\nmax = 1000.0\nn = 171\n\
         [[axis]]\nkind = \"uniform\"\nmin = -1500.0\nmax = 1500.0\nn = 76\n\
         [goal]\nposition_tolerance_ft = 150.0\n",
    )
    .unwrap();
    let nominal = root().join("examples/longitudinal-nominal.toml");
    let lost9 = root().join("examples/longitudinal-test1-part1.toml");
    let o = vfguide(
        tmp.path(),
        &[
            "solve",
            nominal.to_str().unwrap(),
            "--grid",
            "g.toml",
            "--goal",
            "4",
            "--infinity",
            "strict",
            "-q",
            "-o",
            "n.vf",
        ],
    );
    assert_code(&o, 0);
    let plan = |strategy: &str| {
        let o = vfguide(
            tmp.path(),
            &[
                "plan",
                "--vf",
                "n.vf",
                "--new-spec",
                lost9.to_str().unwrap(),
                "--strategy",
                strategy,
                "--from",
                "-14000,-1000",
                "--trim",
                "4",
                "--json",
            ],
        );
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap_or_else(|e| panic!("{e}: {}", stdout(&o)));
        v
    };
    let v = plan("lookahead-partition");
    assert_eq!(v["strategy"], "reconfigured-lookahead-partition", "{v}");
    assert_eq!(v["outcome"], "reached", "{v}");
    let v = plan("reconfigured");
    assert_ne!(v["outcome"], "reached", "the greedy strategy is expected to run out of climb here: {v}");
}

#[test]
fn coord_ranks_targets_by_cost_to_go() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("g.toml"),
        "format = \"vfguide-grid/1\"\ncoast_s = 1.0\n\
         [[axis]]\nkind = \"uniform\"\nmin = -1000.0\nmax = 1000.0\nn = 41\n\
         [[axis]]\nkind = \"uniform\"\nmin = -1000.0\nmax = 1000.0\nn = 41\n\
         [[axis]]\nkind = \"periodic\"\nmin = 0.0\nperiod = 360.0\nn = 36\n\
         [goal]\nposition_tolerance_ft = 50.0\nheading_tolerance_deg = 10.0\n",
    )
    .unwrap();
    let spec = fixture("lateral-nominal.toml");
    let o =
        vfguide(tmp.path(), &["solve", spec.to_str().unwrap(), "--grid", "g.toml", "--goal", "2", "-q", "-o", "l.vf"]);
    assert_code(&o, 0);
    // Target 1 straight ahead, approached heading east: a straight line of 600 ft (about 11-12 s
    // to the 50 ft ball at 50 ft/s). Target 2 behind the vehicle, approached heading east: a loop.
    let o = vfguide(
        tmp.path(),
        &["coord", "l.vf", "--vehicle", "0,0,0", "--target", "-600,0,0", "--target", "600,0,0", "--sort", "--json"],
    );
    assert_code(&o, 0);
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let t = &v["targets"];
    assert_eq!(t[0]["target"], 2, "{v}");
    let ahead = t[0]["cost"].as_f64().unwrap();
    assert!((10.0..=12.5).contains(&ahead), "{v}");
    assert!(t[1]["cost"].as_f64().is_none_or(|c| c > ahead + 10.0), "{v}");
    // A pose needs three components.
    let o = vfguide(tmp.path(), &["coord", "l.vf", "--vehicle", "0,0", "--target", "1,1,1"]);
    assert_code(&o, 2);
    assert!(stderr(&o).contains("pose is x,y,psi"), "{}", stderr(&o));
}
