//! Reading and writing the files the tool touches: automaton specs, grid
//! specs, `.vf` value functions, and atomic writes of outputs.

use std::path::Path;

use automaton::{parse_spec, Automaton, Edit};
use grid::storage::{self, StorageError, VfFile};
use grid::{AxisSpec, Grid};
use guidance::stored::{StoredError, ValueFile};
use serde::{Deserialize, Serialize};

use crate::error::{input, runtime, CliError};

/// Read a text file, mapping failures to bad-input errors naming the path.
pub fn read_text(path: &Path, what: &str) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|e| input(format!("cannot read {what} {}: {e}", path.display())))
}

/// Read and validate an automaton spec file.
pub fn load_spec(path: &Path) -> Result<Automaton, CliError> {
    let text = read_text(path, "spec file")?;
    parse_spec(&text, &path.display().to_string()).map_err(|e| input(format!("invalid automaton spec: {e}")))
}

/// Read and decode a `.vf` file; every failure is a bad-input error with the
/// storage codec's explanation (truncated, corrupt, foreign, newer version...).
pub fn read_vf(path: &Path) -> Result<VfFile, CliError> {
    storage::read(path).map_err(|e| vf_error(path, e))
}

/// Decode the bytes of a `.vf` file read from `origin` into a [`ValueFile`]:
/// what [`load_vf`] does after reading. Every failure is a bad-input error
/// naming `origin`; never a panic, whatever the bytes.
pub fn decode_vf(bytes: &[u8], origin: &str) -> Result<ValueFile, CliError> {
    let file = storage::decode(bytes).map_err(|e| input(format!("{origin}: {e}")))?;
    ValueFile::new(file, origin).map_err(stored_error)
}

/// Parse an edits file (`vfguide reconfigure --edits`): a JSON list of
/// [`Edit`]s; `origin` names the file in errors (with line and column).
pub fn parse_edits(text: &str, origin: &str) -> Result<Vec<Edit>, CliError> {
    serde_json::from_str(text).map_err(|e| {
        input(format!(
            "invalid edits file {origin}:{}:{}: {e}; expected a JSON list such as \
             [{{\"remove-trim\": 3}}, {{\"remove-maneuver\": {{\"from\": 2, \"to\": 1}}}}]",
            e.line(),
            e.column()
        ))
    })
}

/// Read a `.vf` file for its values and the problem it records
/// (`guidance::stored`): its values are read with the infinity rule its DP
/// used, and a malformed contract key is a bad-input error naming the file.
pub fn load_vf(path: &Path) -> Result<ValueFile, CliError> {
    ValueFile::new(read_vf(path)?, path.display().to_string()).map_err(stored_error)
}

/// A `.vf` contract error as a bad-input error (it names the file and key).
pub fn stored_error(e: StoredError) -> CliError {
    input(e.to_string())
}

/// Format a storage error for `path`.
pub fn vf_error(path: &Path, e: StorageError) -> CliError {
    match e {
        StorageError::Io { .. } => input(format!("{e}")),
        other => input(format!("{}: {other}", path.display())),
    }
}

/// The automaton a value function belongs to: `spec` if given (it must be
/// the automaton recorded in the file), else the spec embedded in the file.
pub fn automaton_for_vf(vf: &ValueFile, spec: Option<&Path>) -> Result<Automaton, CliError> {
    match spec {
        Some(p) => {
            let a = load_spec(p)?;
            check_fingerprint(vf, &a, p)?;
            Ok(a)
        }
        None => vf.embedded_automaton().map_err(stored_error)?.ok_or_else(|| {
            input(format!(
                "{} does not embed its automaton spec (not written by vfguide solve); give it with --spec",
                vf.origin()
            ))
        }),
    }
}

/// Error unless `a` is the automaton the value function was computed for.
pub fn check_fingerprint(vf: &ValueFile, a: &Automaton, spec_path: &Path) -> Result<(), CliError> {
    let fp = a.fingerprint();
    let md = vf.metadata();
    if md.automaton_fingerprint != fp {
        return Err(input(format!(
            "{} was computed for automaton `{}` (fingerprint {}), but {} is automaton `{}` (fingerprint {}). \
             A value function may be flown on another automaton only as an explicit reconfiguration: give the \
             automaton it was computed for as --spec and the one flown as --new-spec with --strategy \
             reconfigured or lookahead",
            vf.origin(),
            md.automaton_name,
            md.automaton_fingerprint,
            spec_path.display(),
            a.name(),
            fp
        )));
    }
    vf.check_automaton(a).map_err(stored_error)
}

/// Write an output file atomically ([`grid::storage::write_bytes_atomic`]:
/// temporary file in the same directory, `fsync`, rename, directory `fsync`);
/// a failure is a runtime error naming the file and the operation.
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    storage::write_bytes_atomic(path, bytes).map_err(|e| runtime(e.to_string()))
}

/// Format of grid spec files.
pub const GRID_FORMAT: &str = "vfguide-grid/1";

/// A grid spec file (TOML): the axes of the value-function grid, the
/// coasting step and the goal tolerances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSpec {
    /// Must be `"vfguide-grid/1"`.
    pub format: String,
    /// Axes in state order (`[[axis]]` tables, `grid::AxisSpec`).
    #[serde(rename = "axis", default)]
    pub axes: Vec<AxisSpec>,
    /// Coasting time of one DP action, s. Omit on line automata to coast
    /// exactly to the next breakpoint; required for plane automata.
    #[serde(default)]
    pub coast_s: Option<f64>,
    /// Longest coasting step, s: with it, the DP coasts for each of
    /// `coast_s * coast_ratio^k` up to this (a turning trim up to one full
    /// turn), the coasting time being a decision (thesis 2.3).
    #[serde(default)]
    pub coast_max_s: Option<f64>,
    /// Ratio of consecutive coasting steps with `coast_max_s` (default 2).
    #[serde(default)]
    pub coast_ratio: Option<f64>,
    /// Stop when the largest change of a value in one sweep is below this,
    /// s (`vfguide solve --tolerance` overrides it; default 1e-9).
    #[serde(default)]
    pub tolerance_s: Option<f64>,
    /// Interpolation rule at the edge of the reached region (`"strict"` or
    /// `"renormalize"`); `vfguide solve --infinity` overrides it.
    #[serde(default)]
    pub infinity: Option<String>,
    /// How the DP forms a move's total (`"blend"`, the default, or
    /// `"causal"`: never below the largest value it reads;
    /// `guidance::Reads`). Horizontal plane with the strict rule only.
    #[serde(default)]
    pub reads: Option<String>,
    /// Goal set.
    #[serde(default)]
    pub goal: GoalSpec,
}

/// Goal tolerances of a grid spec.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Position tolerance, ft (0: the grid node at the origin only).
    #[serde(default)]
    pub position_tolerance_ft: f64,
    /// Heading tolerance, deg (horizontal plane only).
    #[serde(default)]
    pub heading_tolerance_deg: f64,
    /// What entering the goal set costs (`"set"`, the default: nothing, or
    /// `"pose"`: the larger of the straight-line distance from the entry to
    /// the goal position at the greatest speed and the heading error at the
    /// fastest turn rate; `guidance::Arrival`).
    #[serde(default)]
    pub arrival: Option<String>,
}

/// A parsed grid spec with its grid.
pub struct LoadedGrid {
    /// The spec.
    pub spec: GridSpec,
    /// The grid it describes.
    pub grid: Grid,
}

impl GridSpec {
    /// The rule for a move's total in the DP (`reads`, default blend).
    ///
    /// # Errors
    /// When `reads` is not `"blend"` or `"causal"` (`path` names the file).
    pub fn reads_rule(&self, path: &Path) -> Result<guidance::Reads, CliError> {
        match &self.reads {
            None => Ok(guidance::Reads::Blend),
            Some(r) => guidance::Reads::parse(r).ok_or_else(|| {
                input(format!(
                    "invalid grid spec {}: `reads` = {r:?}; expected \"blend\" or \"causal\"",
                    path.display()
                ))
            }),
        }
    }

    /// What entering the goal set costs in the DP (`goal.arrival`, default `set`).
    ///
    /// # Errors
    /// When `goal.arrival` is not `"set"` or `"pose"` (`path` names the file).
    pub fn arrival_rule(&self, path: &Path) -> Result<guidance::Arrival, CliError> {
        match &self.goal.arrival {
            None => Ok(guidance::Arrival::Set),
            Some(r) => guidance::Arrival::parse(r).ok_or_else(|| {
                input(format!(
                    "invalid grid spec {}: `goal.arrival` = {r:?}; expected \"set\" or \"pose\"",
                    path.display()
                ))
            }),
        }
    }

    /// The coasting rule of a DP step for automaton `a`: geometric with
    /// `coast_max_s`, fixed with `coast_s` alone, breakpoint to breakpoint
    /// on a line without `coast_s`; `None` for plane automata without
    /// `coast_s`.
    pub fn coast_rule(&self, a: &automaton::Automaton) -> Option<guidance::CoastRule> {
        use guidance::CoastRule;
        match (self.coast_s, self.coast_max_s, a.kinematics()) {
            (Some(min_s), Some(max_s), _) => {
                Some(CoastRule::Geometric { min_s, max_s, ratio: self.coast_ratio.unwrap_or(2.0) })
            }
            (Some(t), None, _) => Some(CoastRule::Fixed(t)),
            (None, _, automaton::Kinematics::Line) => Some(CoastRule::ToNextNode),
            (None, _, _) => None,
        }
    }

    /// [`GridSpec::coast_rule`], or a bad-input error naming `path` (this
    /// grid spec's file) and saying what to set.
    pub fn coast_rule_or_error(&self, a: &automaton::Automaton, path: &Path) -> Result<guidance::CoastRule, CliError> {
        self.coast_rule(a).ok_or_else(|| {
            input(format!(
                "{}: automaton `{}` has {} kinematics: set `coast_s` (coasting time of one DP step, s) in the grid \
                 spec; only line automata can coast exactly from breakpoint to breakpoint",
                path.display(),
                a.name(),
                a.kinematics()
            ))
        })
    }
}

/// Read, validate and build a grid spec file.
pub fn load_grid(path: &Path) -> Result<LoadedGrid, CliError> {
    let text = read_text(path, "grid spec")?;
    parse_grid(&text, &path.display().to_string())
}

/// Parse a grid spec; `origin` names the file in errors.
pub fn parse_grid(text: &str, origin: &str) -> Result<LoadedGrid, CliError> {
    let spec: GridSpec = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        let at = line.map(|l| format!(":{l}")).unwrap_or_default();
        input(format!("invalid grid spec {origin}{at}: {}", e.message()))
    })?;
    if spec.format != GRID_FORMAT {
        return Err(input(format!(
            "invalid grid spec {origin}: `format` is {:?}; this reader understands format = {GRID_FORMAT:?}",
            spec.format
        )));
    }
    if let Some(c) = spec.coast_s {
        if !(c.is_finite() && c > 0.0) {
            return Err(input(format!("invalid grid spec {origin}: `coast_s` = {c}; expected a finite time > 0 s")));
        }
    }
    match (spec.coast_s, spec.coast_max_s, spec.coast_ratio) {
        (None, Some(_), _) | (None, _, Some(_)) => {
            return Err(input(format!(
                "invalid grid spec {origin}: `coast_max_s` and `coast_ratio` need `coast_s` (the shortest coasting step, s)"
            )))
        }
        (Some(_), None, Some(_)) => {
            return Err(input(format!("invalid grid spec {origin}: `coast_ratio` needs `coast_max_s` (the longest coasting step, s)")))
        }
        (Some(min), Some(max), ratio) => {
            if !(max.is_finite() && max >= min) {
                return Err(input(format!(
                    "invalid grid spec {origin}: `coast_max_s` = {max}; expected a finite time >= coast_s = {min} s"
                )));
            }
            if let Some(r) = ratio {
                if !(r.is_finite() && r > 1.0) {
                    return Err(input(format!("invalid grid spec {origin}: `coast_ratio` = {r}; expected a finite number > 1")));
                }
            }
        }
        _ => {}
    }
    if let Some(t) = spec.tolerance_s {
        if !(t.is_finite() && t > 0.0) {
            return Err(input(format!(
                "invalid grid spec {origin}: `tolerance_s` = {t}; expected a finite time > 0 s"
            )));
        }
    }
    if let Some(r) = &spec.reads {
        if guidance::Reads::parse(r).is_none() {
            return Err(input(format!(
                "invalid grid spec {origin}: `reads` = {r:?}; expected \"blend\" or \"causal\""
            )));
        }
        if r == "causal" && spec.infinity.as_deref() == Some("renormalize") {
            return Err(input(format!(
                "invalid grid spec {origin}: `reads` = \"causal\" needs `infinity` = \"strict\" (the \
                 horizontal-plane kernel's rule)"
            )));
        }
    }
    if let Some(r) = &spec.goal.arrival {
        if guidance::Arrival::parse(r).is_none() {
            return Err(input(format!(
                "invalid grid spec {origin}: `goal.arrival` = {r:?}; expected \"set\" (entering the goal set costs \
                 nothing) or \"pose\" (it costs a lower bound on the leg from the entry on to the goal pose)"
            )));
        }
    }
    if let Some(rule) = &spec.infinity {
        if rule != "strict" && rule != "renormalize" {
            return Err(input(format!(
                "invalid grid spec {origin}: `infinity` = {rule:?}; expected \"strict\" or \"renormalize\""
            )));
        }
    }
    for (k, v) in [
        ("goal.position_tolerance_ft", spec.goal.position_tolerance_ft),
        ("goal.heading_tolerance_deg", spec.goal.heading_tolerance_deg),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(input(format!("invalid grid spec {origin}: `{k}` = {v}; expected a finite number >= 0")));
        }
    }
    if spec.axes.is_empty() {
        return Err(input(format!(
            "invalid grid spec {origin}: no [[axis]] tables; give one per state component \
             (for example kind = \"uniform\", min, max, n)"
        )));
    }
    let mut axes = Vec::new();
    for (i, a) in spec.axes.iter().enumerate() {
        axes.push(a.build().map_err(|e| input(format!("invalid grid spec {origin}: [[axis]] #{}: {e}", i + 1)))?);
    }
    let grid = Grid::new(axes).map_err(|e| input(format!("invalid grid spec {origin}: {e}")))?;
    Ok(LoadedGrid { spec, grid })
}

/// Parse a comma-separated list of numbers (`-5`, `1000,200,90`).
pub fn parse_state(s: &str) -> Result<Vec<f64>, CliError> {
    s.split(',')
        .map(|p| {
            let p = p.trim();
            p.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| {
                input(format!("bad state {s:?}: {p:?} is not a finite number; give comma-separated numbers"))
            })
        })
        .collect()
}
