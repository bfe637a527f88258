//! The examples in docs/FORMATS.md are real files: each TOML block is
//! written out and read by the command that consumes it.

mod common;

use common::*;

/// The TOML code block that follows the heading `heading` in docs/FORMATS.md.
fn block(doc: &str, heading: &str) -> String {
    let at = doc.find(heading).unwrap_or_else(|| panic!("docs/FORMATS.md has no section {heading:?}"));
    let start = doc[at..].find("```toml\n").map(|i| at + i + "```toml\n".len()).expect("a toml block");
    let end = doc[start..].find("```").map(|i| start + i).expect("closed block");
    doc[start..end].to_string()
}

#[test]
fn formats_md_examples_are_accepted_by_the_tools() {
    let doc = std::fs::read_to_string(root().join("docs/FORMATS.md")).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    // Automaton spec: `vfguide check` accepts it.
    std::fs::write(tmp.path().join("spec.toml"), block(&doc, "## Automaton spec")).unwrap();
    let o = vfguide(tmp.path(), &["check", "spec.toml", "--goal", "2"]);
    assert_code(&o, 0);
    // Grid spec: `vfguide solve` accepts it (with the double-integrator example automaton).
    std::fs::write(tmp.path().join("grid.toml"), block(&doc, "## Grid spec")).unwrap();
    let spec = root().join("examples/di-nominal.toml");
    let o = vfguide(
        tmp.path(),
        &["solve", spec.to_str().unwrap(), "--grid", "grid.toml", "--goal", "12", "-q", "-o", "x.vf"],
    );
    assert_code(&o, 0);
    // Linear model: `vfguide synth` turns it into a spec that `vfguide check` accepts.
    std::fs::write(tmp.path().join("model.toml"), block(&doc, "## Linear model")).unwrap();
    let o = vfguide(tmp.path(), &["synth", "model.toml", "-q", "-o", "synth.toml"]);
    assert_code(&o, 0);
    let o = vfguide(tmp.path(), &["check", "synth.toml", "--goal", "1"]);
    assert_code(&o, 0);
}
