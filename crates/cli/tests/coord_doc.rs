//! The coordination-query example of docs/FORMATS.md ("Coordination query lines") is real:
//! its input lines are run through `vfguide coord --queries` on the value function it names,
//! and the answers must match the document to the printed precision. Also: a sensor-geometry
//! query is the minimum of its candidates asked one by one.

mod common;

use common::*;
use serde_json::Value;

const GRID: &str = "format = \"vfguide-grid/1\"\ncoast_s = 1.0\n\
     [[axis]]\nkind = \"uniform\"\nmin = -1000.0\nmax = 1000.0\nn = 41\n\
     [[axis]]\nkind = \"uniform\"\nmin = -1000.0\nmax = 1000.0\nn = 41\n\
     [[axis]]\nkind = \"periodic\"\nmin = 0.0\nperiod = 360.0\nn = 36\n\
     [goal]\nposition_tolerance_ft = 50.0\nheading_tolerance_deg = 10.0\n";

/// (input line, expected answer) pairs of the example block.
fn example(doc: &str) -> Vec<(String, Value)> {
    let at = doc.find("## Coordination query lines").expect("docs/FORMATS.md has the section");
    let start = doc[at..].find("```text\n").map(|i| at + i + "```text\n".len()).expect("a text block");
    let end = doc[start..].find("```").map(|i| start + i).expect("closed block");
    let lines: Vec<&str> = doc[start..end].lines().collect();
    assert!(lines.chunks_exact(2).remainder().is_empty() && !lines.is_empty(), "input/answer pairs");
    lines
        .chunks(2)
        .map(|p| {
            let want = p[1].trim().strip_prefix("-> ").unwrap_or_else(|| panic!("answer line {:?}", p[1]));
            (p[0].to_string(), serde_json::from_str(want).unwrap_or_else(|e| panic!("{want}: {e}")))
        })
        .collect()
}

/// `got` matches `want`: the same keys, equal strings and nulls, numbers within 0.006 (the
/// document prints at most two decimals).
fn matches(got: &Value, want: &Value) -> bool {
    match (got, want) {
        (Value::Number(a), Value::Number(b)) => (a.as_f64().unwrap() - b.as_f64().unwrap()).abs() <= 0.006,
        (Value::Array(a), Value::Array(b)) => a.len() == b.len() && a.iter().zip(b).all(|(x, y)| matches(x, y)),
        (Value::Object(a), Value::Object(b)) => {
            a.len() == b.len() && b.iter().all(|(k, v)| a.get(k).is_some_and(|g| matches(g, v)))
        }
        (a, b) => a == b,
    }
}

fn solve(dir: &std::path::Path) {
    std::fs::write(dir.join("g.toml"), GRID).unwrap();
    let spec = root().join("examples/lateral-nominal.toml");
    let o = vfguide(dir, &["solve", spec.to_str().unwrap(), "--grid", "g.toml", "--goal", "2", "-q", "-o", "l.vf"]);
    assert_code(&o, 0);
}

#[test]
fn formats_md_coordination_example_is_what_vfguide_answers() {
    let doc = std::fs::read_to_string(root().join("docs/FORMATS.md")).unwrap();
    let pairs = example(&doc);
    let tmp = tempfile::tempdir().unwrap();
    solve(tmp.path());
    let input: String = pairs.iter().map(|(l, _)| format!("{l}\n\n")).collect();
    let o = vfguide_stdin(tmp.path(), &["coord", "l.vf", "--queries"], input.as_bytes());
    assert_code(&o, 0);
    let out = stdout(&o);
    let got: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(got.len(), pairs.len(), "one answer per query, blank lines skipped:\n{out}");
    for ((line, want), got) in pairs.iter().zip(&got) {
        assert!(matches(got, want), "{line}\n  got  {got}\n  want {want}");
    }

    // The cone query is the least of its 40 candidates asked one at a time (single approach,
    // single standoff), and it reports that candidate.
    let (cone_line, _) = &pairs[1];
    let q: Value = serde_json::from_str(cone_line).unwrap();
    let mut singles = String::new();
    let mut cands = Vec::new();
    for c in q["approach_deg"].as_array().unwrap() {
        for k in 0..5 {
            let h = c.as_f64().unwrap() - 10.0 + 5.0 * k as f64;
            for d in q["standoff_ft"].as_array().unwrap() {
                let d = d.as_f64().unwrap();
                cands.push((h, d));
                singles.push_str(&format!(
                    "{{\"vehicle\": {}, \"target\": {}, \"approach_deg\": [{h}], \"standoff_ft\": [{d}]}}\n",
                    q["vehicle"], q["target"]
                ));
            }
        }
    }
    let o = vfguide_stdin(tmp.path(), &["coord", "l.vf", "--queries"], singles.as_bytes());
    assert_code(&o, 0);
    let costs: Vec<f64> = stdout(&o)
        .lines()
        .map(|l| serde_json::from_str::<Value>(l).unwrap()["cost"].as_f64().unwrap_or(f64::INFINITY))
        .collect();
    assert_eq!(costs.len(), 40);
    let (k, least) = costs.iter().enumerate().fold((0, f64::INFINITY), |b, (k, &c)| if c < b.1 { (k, c) } else { b });
    let best = &got[1];
    assert!((best["cost"].as_f64().unwrap() - least).abs() < 1e-9, "{best} vs {least}");
    assert_eq!(best["approach_deg"].as_f64().unwrap(), cands[k].0, "{best}");
    assert_eq!(best["standoff_ft"].as_f64().unwrap(), cands[k].1, "{best}");
}

#[test]
fn coord_queries_reject_flags_of_the_single_mode() {
    let tmp = tempfile::tempdir().unwrap();
    solve(tmp.path());
    let o = vfguide(tmp.path(), &["coord", "l.vf", "--queries", "--vehicle", "0,0,0"]);
    assert_code(&o, 2);
    // without --queries the pose flags are still required
    let o = vfguide(tmp.path(), &["coord", "l.vf"]);
    assert_code(&o, 2);
    // an unknown key and a bad trim are error lines, not a failure
    let o = vfguide_stdin(
        tmp.path(),
        &["coord", "l.vf", "--queries"],
        b"{\"vehicle\": [0, 0, 0], \"target\": [1, 1, 1], \"standoff\": [1]}\n{\"vehicle\": [0, 0, 0], \"target\": [1, 1, 1], \"trim\": 99}\n",
    );
    assert_code(&o, 0);
    let out = stdout(&o);
    let lines: Vec<&str> = out.lines().collect();
    assert!(lines[0].contains("\"error\"") && lines[0].contains("standoff"), "{out}");
    assert!(lines[1].contains("unknown trim 99"), "{out}");
}

/// `--fly`: every cost is the guidance law flown to the goal set. A flown sweep reports
/// `"flown": true` with the same fields, and its cost is what `vfguide plan` flies from the
/// relative pose it reports (the same law, coasting steps and goal, two code paths).
#[test]
fn coord_fly_answers_what_plan_flies() {
    let doc = std::fs::read_to_string(root().join("docs/FORMATS.md")).unwrap();
    let pairs = example(&doc);
    let tmp = tempfile::tempdir().unwrap();
    solve(tmp.path());
    let input: String = pairs[..2].iter().map(|(l, _)| format!("{l}\n")).collect();
    let o = vfguide_stdin(tmp.path(), &["coord", "l.vf", "--queries", "--fly"], input.as_bytes());
    assert_code(&o, 0);
    let out = stdout(&o);
    let got: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(got.len(), 2, "{out}");
    for (g, (_, lookup)) in got.iter().zip(&pairs) {
        assert_eq!(g["flown"], Value::Bool(true), "{g}");
        assert_eq!(g["lookups"], lookup["lookups"], "{g}");
        let rel: Vec<String> =
            g["relative"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap().to_string()).collect();
        let from = format!("--from={}", rel.join(","));
        let o = vfguide(tmp.path(), &["plan", "--vf", "l.vf", &from, "--trim", "2", "--json"]);
        assert_code(&o, 0);
        let plan: Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(plan["outcome"], "reached", "{plan}");
        let (c, p) = (g["cost"].as_f64().unwrap(), plan["cost"].as_f64().unwrap());
        assert!((c - p).abs() < 1e-9, "coord --fly {c} vs plan {p} from {from}");
    }
    // the single-pose form says what it answers
    let o = vfguide(tmp.path(), &["coord", "l.vf", "--fly", "--vehicle=0,0,0", "--target", "600,0,0", "--json"]);
    assert_code(&o, 0);
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["targets"][0]["flown"], Value::Bool(true), "{v}");
    assert!((v["targets"][0]["cost"].as_f64().unwrap() - 11.0).abs() < 1e-9, "{v}");
}

/// `--hybrid`: each cost is the lookup where it is trusted and the flight near a jump of the
/// value (`"flown": true`); the two branches answer what `coord` and `coord --fly` answer.
#[test]
fn coord_hybrid_is_the_lookup_or_the_flight() {
    let tmp = tempfile::tempdir().unwrap();
    solve(tmp.path());
    // targets about a vehicle at the origin heading east: rings of 300-900 ft, every 7.5 deg,
    // approached with headings every 45 deg (some of them across a jump of the value)
    let mut args: Vec<String> = ["coord", "l.vf", "--vehicle=0,0,0", "--json"].map(String::from).to_vec();
    for (k, r) in [300.0_f64, 600.0, 900.0].iter().enumerate() {
        for i in 0..48 {
            let b = (i as f64 * 7.5_f64).to_radians();
            let h = ((i + k) % 8) as f64 * 45.0;
            args.push("--target".into());
            args.push(format!("{},{},{h}", r * b.cos(), r * b.sin()));
        }
    }
    let run = |extra: &[&str]| -> Value {
        let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
        a.extend_from_slice(extra);
        let o = vfguide(tmp.path(), &a);
        assert_code(&o, 0);
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    let (hybrid, lookup, flown) = (run(&["--hybrid"]), run(&[]), run(&["--fly"]));
    let mut counts = [0, 0];
    for k in 0..144 {
        let h = &hybrid["targets"][k];
        assert_eq!(h["hybrid"], Value::Bool(true), "{h}");
        let want = if h["flown"] == Value::Bool(true) {
            counts[1] += 1;
            &flown["targets"][k]["cost"]
        } else {
            counts[0] += 1;
            &lookup["targets"][k]["cost"]
        };
        assert_eq!(&h["cost"], want, "target {}: {h}", k + 1);
    }
    assert!(counts[0] > 0 && counts[1] > 0, "looked up, flown: {counts:?}");
    // --look-ahead: the same lookups, and the flown ones are what `vfguide plan --strategy
    // lookahead` flies (on the same automaton) from the relative pose
    let ahead = run(&["--hybrid", "--look-ahead"]);
    let spec = root().join("examples/lateral-nominal.toml");
    let mut checked = 0;
    for k in 0..144 {
        let (h, la) = (&hybrid["targets"][k], &ahead["targets"][k]);
        assert_eq!(h["flown"], la["flown"], "target {}", k + 1);
        if la["flown"] != Value::Bool(true) {
            assert_eq!(h["cost"], la["cost"], "target {}", k + 1);
            continue;
        }
        if checked == 3 {
            continue;
        }
        checked += 1;
        let rel: Vec<String> =
            la["relative"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap().to_string()).collect();
        let from = format!("--from={}", rel.join(","));
        let args = [
            "plan",
            "--vf",
            "l.vf",
            &from,
            "--trim",
            "2",
            "--strategy",
            "lookahead",
            "--new-spec",
            spec.to_str().unwrap(),
        ];
        let o = vfguide(tmp.path(), &[&args[..], &["--json"]].concat());
        assert_code(&o, 0);
        let plan: Value = serde_json::from_str(&stdout(&o)).unwrap();
        let (c, p) = (la["cost"].as_f64().unwrap(), plan["cost"].as_f64().unwrap());
        assert!((c - p).abs() < 1e-9, "coord --hybrid --look-ahead {c} vs plan {p} from {from}");
    }
    assert_eq!(checked, 3);
}
