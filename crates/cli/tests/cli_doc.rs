//! docs/CLI.md is generated from clap and must match `--help` of every subcommand.
//! Regenerate with `VFGUIDE_BLESS=1 cargo test -p vfguide-cli --test cli_doc`.

mod common;

use common::{assert_code, root, stdout, vfguide};

#[test]
fn cli_md_matches_help() {
    let dir = root();
    let o = vfguide(&dir, &["help-markdown"]);
    assert_code(&o, 0);
    let generated = stdout(&o);
    let path = dir.join("docs/CLI.md");
    if std::env::var("VFGUIDE_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "docs/CLI.md is out of date; run VFGUIDE_BLESS=1 cargo test -p vfguide-cli --test cli_doc"
    );
    // every subcommand's real --help output is in the document verbatim
    for sub in
        ["check", "synth", "solve", "query", "coord", "plan", "reconfigure", "diff", "plot", "inspect", "catalogue"]
    {
        let o = vfguide(&dir, &[sub, "--help"]);
        assert_code(&o, 0);
        let help = stdout(&o);
        assert!(committed.contains(&format!("## `vfguide {sub}`")), "no section for {sub}");
        assert!(committed.contains(&help), "docs/CLI.md does not contain the --help of {sub}:\n{help}");
    }
    let o = vfguide(&dir, &["--help"]);
    assert!(committed.contains(&stdout(&o)), "docs/CLI.md does not contain vfguide --help");
}
