//! Runs the commands of the README's "Quick start" exactly as written, in a
//! temp dir holding a copy of examples/ (the README says to run them there).

mod common;

use common::{root, stderr, stdout};

fn quickstart_commands() -> Vec<String> {
    let md = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = md.find("## Quick start").expect("README.md has a `## Quick start` section");
    let mut out = Vec::new();
    let mut in_block = false;
    for line in md[start..].lines() {
        if line.starts_with("```") {
            if in_block {
                break; // the first code block only
            }
            in_block = line.trim() == "```sh" || line.trim() == "```console" || line.trim() == "```bash";
            continue;
        }
        if in_block {
            let l = line.trim();
            if !l.is_empty() && !l.starts_with('#') {
                out.push(l.to_string());
            }
        }
    }
    out
}

fn split_words(cmd: &str) -> Vec<String> {
    // the quick start uses no quoting
    cmd.split_whitespace().map(str::to_string).collect()
}

#[test]
fn quickstart_runs_as_written() {
    let cmds = quickstart_commands();
    assert_eq!(cmds.len(), 4, "the quick start has exactly four commands: {cmds:?}");
    let tmp = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(root().join("examples")).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() {
            std::fs::copy(&p, tmp.path().join(p.file_name().unwrap())).unwrap();
        }
    }
    let expected = ["check", "solve", "plan", "plot"];
    for (cmd, want) in cmds.iter().zip(expected) {
        let words = split_words(cmd);
        assert_eq!(words[0], "vfguide", "{cmd}");
        assert_eq!(words[1], want, "{cmd}");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_vfguide"))
            .args(&words[1..])
            .current_dir(tmp.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "`{cmd}` failed:\n{}\n{}", stdout(&o), stderr(&o));
    }
    for f in ["di.vf", "run.csv", "di.svg"] {
        assert!(tmp.path().join(f).is_file(), "{f} was not produced");
    }
}
