//! `cargo xtask casestudy`: the thesis case studies as regression fixtures
//! (contract: DESIGN.md section 5.1, docs/CASESTUDIES.md).

mod common;
mod coord_queries;
mod coordination;
mod dead_end;
pub(crate) mod di;
mod error;
mod figures;
pub(crate) mod lateral;
pub(crate) mod longitudinal;
mod mission;
mod strategies;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::project_root;

pub use common::{ends_not_faster, fly_all, load, row, solve, solve_ma, within};
pub use error::{InItem, StudyError};

/// One result row (results.json contract).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Row {
    pub study: String,
    pub table: String,
    pub case: String,
    pub strategy: String,
    /// Time to the goal, s; `null` when no solution was found.
    pub time_s: Option<f64>,
    pub reached_goal: bool,
    /// The thesis's number, s (`null`: none, or "No Solution").
    pub thesis_time_s: Option<f64>,
    /// Exact optimum from a closed form or an enumeration oracle, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exact_time_s: Option<f64>,
    /// How the run ended, in words.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub outcome: String,
    /// Regression tolerance on `time_s` used by `--bless`, s.
    #[serde(skip)]
    pub tolerance_s: f64,
}

/// One value-function solve.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Solve {
    pub study: String,
    pub name: String,
    pub grid_points: usize,
    pub modes: usize,
    pub wall_s: f64,
    pub iterations: usize,
    pub residual: f64,
    /// Size of the value function stored as a `.vf` file (f32), bytes.
    pub bytes: usize,
}

/// A check against an exact reference (acceptance criteria of the issues).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Assertion {
    pub study: String,
    pub name: String,
    pub passed: bool,
    pub detail: String,
    /// A known failure (an acceptance criterion that does not hold yet, documented in
    /// docs/CASESTUDIES.md): reported as open, not counted as a failure by `--check` while it
    /// fails; once it passes, `--check` fails until it is no longer marked open.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub known_open: bool,
}

/// Everything a study produces.
#[derive(Debug, Default, Clone, Serialize, Deserialize)]
pub struct Results {
    pub rows: Vec<Row>,
    pub solves: Vec<Solve>,
    #[serde(default)]
    pub assertions: Vec<Assertion>,
    /// Developer overrides in effect for this run (`crate::overrides`), name
    /// -> value; empty for a run of the committed studies.
    #[serde(default)]
    pub overrides: BTreeMap<String, String>,
    /// Report sections (markdown), by study.
    #[serde(skip)]
    pub report: Vec<(String, String)>,
}

impl Results {
    fn assert(&mut self, study: &str, name: &str, passed: bool, detail: String) {
        self.assertions.push(Assertion { study: study.into(), name: name.into(), passed, detail, known_open: false });
    }

    /// [`Results::assert`] for a check that is known to fail (`open`): see [`Assertion::known_open`].
    fn assert_or_open(&mut self, study: &str, name: &str, passed: bool, detail: String, open: bool) {
        self.assertions.push(Assertion { study: study.into(), name: name.into(), passed, detail, known_open: open });
    }
}

/// A committed fixture: the expected rows of one study.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Fixture {
    study: String,
    note: String,
    rows: Vec<FixtureRow>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct FixtureRow {
    table: String,
    case: String,
    strategy: String,
    time_s: Option<f64>,
    reached_goal: bool,
    tolerance_s: f64,
}

pub const STUDIES: [&str; 6] =
    ["double-integrator", "longitudinal", "lateral", "coordination", "strategies", "mission"];

/// Studies that run (with `--only`) but are not finished: no committed fixture yet, known
/// failures documented in docs/CASESTUDIES.md.
const IN_PROGRESS: [&str; 0] = [];

pub fn out_dir() -> PathBuf {
    project_root().join("target").join("casestudy")
}

fn fixture_path(study: &str) -> PathBuf {
    project_root().join("fixtures").join("casestudy").join(format!("{study}.json"))
}

/// Run the studies; `Ok(false)` when `--check` found a regression.
pub fn run(only: &[String], check: bool, bless: bool, figures: bool) -> Result<bool, StudyError> {
    let selected = select(only)?;
    let overrides = crate::overrides::active();
    if bless {
        crate::overrides::refuse_bless(&overrides).map_err(StudyError::Overrides)?;
    }
    for (k, v) in &overrides {
        eprintln!("[casestudy] developer override {k}={v:?} in effect (recorded in results.json)");
    }
    for d in crate::overrides::diagnostics() {
        eprintln!("[casestudy] {d} is set: diagnostics only, no number changes");
    }
    let out = out_dir();
    fs::create_dir_all(out.join("figures")).map_err(|e| StudyError::file("create", &out, e))?;
    let mut all = Results { overrides, ..Results::default() };
    let not_built = run_selected(&selected, &mut all, figures, &out.join("figures"))?;
    let json =
        serde_json::to_string_pretty(&all).map_err(|e| StudyError::file("write", &out.join("results.json"), e))?;
    write(&out.join("results.json"), &json)?;
    let (mut check_lines, open_lines) = assertion_lines(&all);
    for study in selected.iter().filter(|s| !not_built.iter().any(|n| n == *s)) {
        let rows: Vec<&Row> = all.rows.iter().filter(|r| r.study == *study).collect();
        let path = fixture_path(study);
        if bless {
            bless_fixture(study, &rows, &path)?;
        }
        if check && IN_PROGRESS.contains(study) && !path.exists() {
            eprintln!("[casestudy] {study}: no committed fixture yet (in progress); rows not compared");
        } else if check {
            let text = fs::read_to_string(&path).map_err(|e| StudyError::file("read fixture", &path, e))?;
            let fx: Fixture = serde_json::from_str(&text).map_err(|e| StudyError::file("parse fixture", &path, e))?;
            check_lines.extend(compare(&fx, &rows, &path));
        }
    }
    let report = report(&all, &check_lines, check, &not_built);
    write(&out.join("REPORT.md"), &report)?;
    eprintln!(
        "[casestudy] wrote {}, {} and figures/",
        out.join("results.json").display(),
        out.join("REPORT.md").display()
    );
    for l in open_lines.iter().chain(&check_lines) {
        eprintln!("{l}");
    }
    if check {
        let n_rows = all.rows.len();
        let n_assert = all.assertions.len();
        let failed = check_lines.len();
        let open = open_lines.len();
        eprintln!(
            "[casestudy] check: {n_rows} rows, {n_assert} exact-reference assertions ({open} known open, not \
             counted), {failed} failure(s)"
        );
        println!("{} passed, {} failed", (n_rows + n_assert).saturating_sub(failed + open), failed);
    }
    Ok(check_lines.is_empty())
}

/// The studies to run: those named by `--only`, else every finished one.
fn select(only: &[String]) -> Result<Vec<&'static str>, StudyError> {
    for s in only {
        if !STUDIES.contains(&s.as_str()) {
            return Err(StudyError::UnknownStudy { name: s.clone(), valid: STUDIES.join(", ") });
        }
    }
    // Studies still being built run only when asked for by name (`--only`), so that the
    // default run and `--check` cover the finished ones.
    let selected = STUDIES
        .iter()
        .copied()
        .filter(|s| if only.is_empty() { !IN_PROGRESS.contains(s) } else { only.iter().any(|o| o == s) })
        .collect();
    if only.is_empty() {
        for s in IN_PROGRESS {
            eprintln!("[casestudy] {s}: in progress, not part of the default run (try --only {s}); skipped");
        }
    }
    Ok(selected)
}

/// Run each selected study into `all`; the names of those not implemented yet.
fn run_selected(
    selected: &[&str],
    all: &mut Results,
    figures: bool,
    fig_dir: &Path,
) -> Result<Vec<String>, StudyError> {
    let mut not_built = Vec::new();
    for study in selected {
        let t0 = Instant::now();
        eprintln!("[casestudy] {study} ...");
        match *study {
            "double-integrator" => di::run(all, figures, fig_dir)?,
            "longitudinal" => longitudinal::run(all, figures, fig_dir)?,
            "lateral" => lateral::run(all, figures, fig_dir)?,
            "coordination" => coordination::run(all, figures, fig_dir)?,
            "strategies" => strategies::run(all)?,
            "mission" => mission::run(all, figures, fig_dir)?,
            other => {
                eprintln!("[casestudy] {other}: not implemented yet (arrives with its issue); skipped");
                not_built.push(other.to_string());
                continue;
            }
        }
        eprintln!("[casestudy] {study} done in {:.1} s", t0.elapsed().as_secs_f64());
    }
    Ok(not_built)
}

/// The failed exact-reference assertions (and known-open ones that now pass),
/// and the known-open failures.
fn assertion_lines(all: &Results) -> (Vec<String>, Vec<String>) {
    let mut check_lines = Vec::new();
    let mut open_lines = Vec::new();
    for a in &all.assertions {
        match (a.passed, a.known_open) {
            (false, false) => {
                check_lines.push(format!("FAIL exact reference: [{}] {}: {}", a.study, a.name, a.detail));
            }
            (true, true) => {
                check_lines.push(format!(
                    "FAIL known-open check now passes (make it a plain assertion): [{}] {}: {}",
                    a.study, a.name, a.detail
                ));
            }
            (false, true) => open_lines.push(format!("OPEN (known failure): [{}] {}: {}", a.study, a.name, a.detail)),
            (true, false) => {}
        }
    }
    (check_lines, open_lines)
}

/// Rewrite the committed fixture of `study` from this run's rows (`--bless`).
fn bless_fixture(study: &str, rows: &[&Row], path: &Path) -> Result<(), StudyError> {
    let fx = Fixture {
        study: study.to_string(),
        note:
            "Expected case-study results; regenerate with `cargo xtask casestudy --bless` after a deliberate change. \
               Tolerances are regression tolerances; exact-reference checks live in the study code."
                .into(),
        rows: rows
            .iter()
            .map(|r| FixtureRow {
                table: r.table.clone(),
                case: r.case.clone(),
                strategy: r.strategy.clone(),
                time_s: r.time_s.map(|t| (t * 1e4).round() / 1e4),
                reached_goal: r.reached_goal,
                tolerance_s: r.tolerance_s,
            })
            .collect(),
    };
    let text = serde_json::to_string_pretty(&fx).map_err(|e| StudyError::file("write fixture", path, e))?;
    write(path, &(text + "\n"))?;
    eprintln!("[casestudy] blessed {}", path.display());
    Ok(())
}

fn compare(fx: &Fixture, rows: &[&Row], path: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let key = |t: &str, c: &str, s: &str| format!("table {t} / {c} / {s}");
    let got: BTreeMap<String, &Row> = rows.iter().map(|r| (key(&r.table, &r.case, &r.strategy), *r)).collect();
    for e in &fx.rows {
        let k = key(&e.table, &e.case, &e.strategy);
        match got.get(&k) {
            None => out.push(format!("FAIL {}: row `{k}` is missing from this run", path.display())),
            Some(r) => {
                if r.reached_goal != e.reached_goal {
                    out.push(format!(
                        "FAIL {}: row `{k}`: reached_goal {} (expected {})",
                        path.display(),
                        r.reached_goal,
                        e.reached_goal
                    ));
                }
                match (r.time_s, e.time_s) {
                    (Some(a), Some(b)) if (a - b).abs() > e.tolerance_s => out.push(format!(
                        "FAIL {}: row `{k}`: time {a:.4} s moved from {b:.4} s (tolerance {} s)",
                        path.display(),
                        e.tolerance_s
                    )),
                    (None, Some(b)) => {
                        out.push(format!("FAIL {}: row `{k}`: no solution, expected {b:.4} s", path.display()))
                    }
                    (Some(a), None) => {
                        out.push(format!("FAIL {}: row `{k}`: {a:.4} s, expected no solution", path.display()))
                    }
                    _ => {}
                }
            }
        }
    }
    let expected: std::collections::BTreeSet<String> =
        fx.rows.iter().map(|e| key(&e.table, &e.case, &e.strategy)).collect();
    for k in got.keys() {
        if !expected.contains(k) {
            out.push(format!("FAIL {}: row `{k}` is new (not in the fixture; bless it if intended)", path.display()));
        }
    }
    out
}

fn fmt_t(t: Option<f64>) -> String {
    t.map_or("No Solution".into(), |t| format!("{t:.4}"))
}

fn report(all: &Results, check_lines: &[String], check: bool, not_built: &[String]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# vfguide case studies\n");
    let _ = writeln!(
        s,
        "Generated by `cargo xtask casestudy`. Every number below comes from this run; the thesis column \
         is the number printed in the thesis; the exact column is a closed form or an enumeration oracle \
         (DESIGN.md section 4). Units: ft, s.\n"
    );
    if !not_built.is_empty() {
        let _ = writeln!(s, "Not yet implemented (later issues): {}.\n", not_built.join(", "));
    }
    if !all.overrides.is_empty() {
        let set: Vec<String> = all.overrides.iter().map(|(k, v)| format!("`{k}={v}`")).collect();
        let _ = writeln!(
            s,
            "**Developer overrides in effect: {}.** These numbers are not the committed studies (`--bless` \
             refuses such a run).\n",
            set.join(", ")
        );
    }
    let mut tables: Vec<(&str, &str)> = Vec::new();
    for r in &all.rows {
        if !tables.iter().any(|(st, t)| *st == r.study && *t == r.table) {
            tables.push((&r.study, &r.table));
        }
    }
    for (study, sec) in &all.report {
        let _ = writeln!(s, "## {study}\n\n{sec}\n");
        for (st, t) in &tables {
            if st != study {
                continue;
            }
            // figure-based rows (`Fig. 4-4`) are not a table of the thesis
            let head = if t.starts_with("Fig.") { t.to_string() } else { format!("Table {t}") };
            let _ = writeln!(s, "### {head}\n");
            let _ = writeln!(s, "| case | strategy | vfguide (s) | thesis (s) | exact (s) | outcome |");
            let _ = writeln!(s, "|---|---|---|---|---|---|");
            for r in all.rows.iter().filter(|r| r.study == *st && r.table == *t) {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} |",
                    r.case,
                    r.strategy,
                    fmt_t(r.time_s),
                    r.thesis_time_s.map_or("-".into(), |t| format!("{t:.4}")),
                    r.exact_time_s.map_or("-".into(), |t| format!("{t:.4}")),
                    r.outcome
                );
            }
            let _ = writeln!(s);
        }
    }
    let _ = writeln!(s, "## Value-function solves\n");
    let _ = writeln!(s, "| study | name | modes | grid points | iterations | residual | wall (s) | .vf bytes |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|");
    for v in &all.solves {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {:.1e} | {:.3} | {} |",
            v.study, v.name, v.modes, v.grid_points, v.iterations, v.residual, v.wall_s, v.bytes
        );
    }
    let _ = writeln!(s, "\n## Checks against exact references\n");
    for a in &all.assertions {
        let mark = match (a.passed, a.known_open) {
            (true, _) => "[x]",
            (false, false) => "[ ]",
            (false, true) => "[ ] OPEN (known failure, docs/CASESTUDIES.md)",
        };
        let _ = writeln!(s, "- {mark} {}: {}", a.name, a.detail);
    }
    if check {
        let _ = writeln!(s, "\n## Regression check\n");
        if check_lines.is_empty() {
            let _ = writeln!(s, "All rows match the committed fixtures.");
        }
        for l in check_lines {
            let _ = writeln!(s, "- {l}");
        }
    }
    s
}

/// Write `text` to `path` atomically, creating its directory.
pub fn write(path: &Path, text: &str) -> Result<(), StudyError> {
    if let Some(p) = path.parent() {
        fs::create_dir_all(p).map_err(|e| StudyError::file("create", p, e))?;
    }
    Ok(grid::storage::write_bytes_atomic(path, text.as_bytes())?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_json_records_the_overrides_in_effect() {
        let mut r = Results::default();
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["overrides"], serde_json::json!({}), "a run of the committed studies says so");
        r.overrides.insert("VFG_LONG".into(), "1,0.5".into());
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["overrides"]["VFG_LONG"], "1,0.5");
        // the rest of the contract is unchanged
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        assert_eq!(keys, ["assertions", "overrides", "rows", "solves"]);
        // a results.json written before the field existed still reads
        let old: Results = serde_json::from_str(r#"{"rows": [], "solves": [], "assertions": []}"#).unwrap();
        assert!(old.overrides.is_empty());
    }

    #[test]
    fn report_names_the_overrides() {
        let mut r = Results::default();
        assert!(!report(&r, &[], false, &[]).contains("overrides in effect"));
        r.overrides.insert("VFG_PLANE_PE".into(), "3".into());
        assert!(report(&r, &[], false, &[]).contains("Developer overrides in effect: `VFG_PLANE_PE=3`"));
    }
}
