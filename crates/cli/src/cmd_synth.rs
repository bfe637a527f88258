//! `vfguide synth MODEL -o SPEC`: validate a linear-model file. LP maneuver
//! synthesis is not in this build; the command says so and exits 1.

use serde::Deserialize;
use serde_json::json;

use crate::cli::SynthArgs;
use crate::error::{input, CliError, CmdResult, EXIT_FAILURE};
use crate::files::read_text;

/// Format of linear-model files.
pub const MODEL_FORMAT: &str = "vfguide-linear-model/1";

/// A linear model file (see docs/FORMATS.md).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearModel {
    /// `"vfguide-linear-model/1"`.
    pub format: String,
    /// Name of the vehicle / model.
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Kinematics of the automaton to synthesise (`line`, `vertical-plane`, `horizontal-plane`).
    pub kinematics: String,
    /// `"continuous"` (x' = A x + B u) or `"discrete"` (x[k+1] = A x[k] + B u[k]).
    pub time: String,
    /// Sample time, s: the step of a discrete model, the discretisation step of a continuous one.
    pub dt: f64,
    /// State names (optional; default x1, x2, ...).
    #[serde(default)]
    pub states: Vec<String>,
    /// Input names (optional; default u1, u2, ...).
    #[serde(default)]
    pub inputs: Vec<String>,
    /// n x n state matrix, rows.
    #[serde(rename = "A")]
    pub a: Vec<Vec<f64>>,
    /// n x m input matrix, rows.
    #[serde(rename = "B")]
    pub b: Vec<Vec<f64>>,
    /// Indices (0-based) of states that may drift at a trim (positions, heading): excluded
    /// from the equilibrium check.
    #[serde(default)]
    pub drift_states: Vec<usize>,
    /// State and input bounds.
    pub bounds: Bounds,
    /// Trims: state/input equilibria.
    #[serde(rename = "trim")]
    pub trims: Vec<ModelTrim>,
    /// Cost weights of the synthesis.
    #[serde(default)]
    pub cost: CostWeights,
}

/// Bounds of a linear model.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower state bounds (n); use a large number for "free".
    pub state_min: Vec<f64>,
    /// Upper state bounds (n).
    pub state_max: Vec<f64>,
    /// Lower input bounds (m).
    pub input_min: Vec<f64>,
    /// Upper input bounds (m).
    pub input_max: Vec<f64>,
}

/// One trim of a linear model.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelTrim {
    /// Trim id in the synthesised spec.
    pub id: u32,
    /// Label.
    #[serde(default)]
    pub name: String,
    /// Equilibrium state (n).
    pub state: Vec<f64>,
    /// Equilibrium input (m).
    pub input: Vec<f64>,
    /// Speed of the trim, ft/s (copied to the spec).
    pub velocity: f64,
    /// Flight-path angle, deg.
    #[serde(default)]
    pub flight_path_deg: f64,
    /// Turn rate, deg/s.
    #[serde(default)]
    pub turn_rate_deg_s: f64,
    /// Trims to synthesise maneuvers to (ids, or omitted for all).
    #[serde(default)]
    pub to: Option<Vec<u32>>,
}

/// Cost weights: cost = time * duration + fuel * sum |u - u_trim| dt.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CostWeights {
    /// Weight of the maneuver duration (1 = minimum time).
    #[serde(default = "one")]
    pub time: f64,
    /// Weight of the L1 input effort (fuel) of the second stage.
    #[serde(default)]
    pub fuel: f64,
    /// Longest maneuver considered, s.
    #[serde(default = "sixty")]
    pub max_duration_s: f64,
}

impl Default for CostWeights {
    fn default() -> Self {
        CostWeights { time: 1.0, fuel: 0.0, max_duration_s: 60.0 }
    }
}

fn one() -> f64 {
    1.0
}
fn sixty() -> f64 {
    60.0
}

/// Parse and validate a linear-model file.
pub fn parse_model(text: &str, origin: &str) -> Result<LinearModel, CliError> {
    let m: LinearModel = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].lines().count().max(1));
        let at = line.map(|l| format!(":{l}")).unwrap_or_default();
        input(format!("invalid linear model {origin}{at}: {}", e.message()))
    })?;
    let bad = |what: String| input(format!("invalid linear model {origin}: {what}"));
    if m.format != MODEL_FORMAT {
        return Err(bad(format!("`format` is {:?}; this reader understands format = {MODEL_FORMAT:?}", m.format)));
    }
    if !["line", "vertical-plane", "horizontal-plane"].contains(&m.kinematics.as_str()) {
        return Err(bad(format!(
            "`kinematics` = {:?}; valid: \"line\", \"vertical-plane\", \"horizontal-plane\"",
            m.kinematics
        )));
    }
    let discrete = match m.time.as_str() {
        "continuous" => false,
        "discrete" => true,
        other => return Err(bad(format!("`time` = {other:?}; valid: \"continuous\" or \"discrete\""))),
    };
    if !(m.dt.is_finite() && m.dt > 0.0) {
        return Err(bad(format!("`dt` = {}; expected a finite sample time > 0 s", m.dt)));
    }
    let n = m.a.len();
    if n == 0 {
        return Err(bad("`A` is empty; give the n x n state matrix as a list of rows".into()));
    }
    for (i, row) in m.a.iter().enumerate() {
        if row.len() != n {
            return Err(bad(format!("`A` row {} has {} entries; A must be {n} x {n}", i + 1, row.len())));
        }
    }
    if m.b.len() != n {
        return Err(bad(format!("`B` has {} rows; it must have n = {n} (one per state)", m.b.len())));
    }
    let nu = m.b[0].len();
    if nu == 0 {
        return Err(bad("`B` has no columns; give at least one input".into()));
    }
    for (i, row) in m.b.iter().enumerate() {
        if row.len() != nu {
            return Err(bad(format!("`B` row {} has {} entries; B must be {n} x {nu}", i + 1, row.len())));
        }
    }
    for (name, mat) in [("A", &m.a), ("B", &m.b)] {
        for (i, row) in mat.iter().enumerate() {
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(bad(format!("`{name}`[{}][{}] is not finite", i + 1, j + 1)));
            }
        }
    }
    if !m.states.is_empty() && m.states.len() != n {
        return Err(bad(format!("`states` names {} states; the model has {n}", m.states.len())));
    }
    if !m.inputs.is_empty() && m.inputs.len() != nu {
        return Err(bad(format!("`inputs` names {} inputs; the model has {nu}", m.inputs.len())));
    }
    if let Some(&i) = m.drift_states.iter().find(|&&i| i >= n) {
        return Err(bad(format!("`drift_states` has index {i}; state indices are 0..{}", n - 1)));
    }
    let b = &m.bounds;
    for (name, v, len) in [
        ("bounds.state_min", &b.state_min, n),
        ("bounds.state_max", &b.state_max, n),
        ("bounds.input_min", &b.input_min, nu),
        ("bounds.input_max", &b.input_max, nu),
    ] {
        if v.len() != len {
            return Err(bad(format!("`{name}` has {} entries; expected {len}", v.len())));
        }
        if v.iter().any(|x| x.is_nan()) {
            return Err(bad(format!("`{name}` contains NaN")));
        }
    }
    for i in 0..n {
        if b.state_min[i] >= b.state_max[i] {
            return Err(bad(format!("state {}: state_min {} >= state_max {}", i + 1, b.state_min[i], b.state_max[i])));
        }
    }
    for i in 0..nu {
        if b.input_min[i] >= b.input_max[i] {
            return Err(bad(format!("input {}: input_min {} >= input_max {}", i + 1, b.input_min[i], b.input_max[i])));
        }
    }
    if m.trims.is_empty() {
        return Err(bad("no [[trim]] tables; give at least two trims (state/input equilibria)".into()));
    }
    let mut seen = std::collections::HashSet::new();
    for t in &m.trims {
        let item = format!("[[trim]] id {}", t.id);
        if !seen.insert(t.id) {
            return Err(bad(format!("{item}: id used twice; trim ids must be unique")));
        }
        if t.state.len() != n || t.input.len() != nu {
            return Err(bad(format!(
                "{item}: state has {} entries and input {}; expected {n} and {nu}",
                t.state.len(),
                t.input.len()
            )));
        }
        if t.state.iter().chain(&t.input).chain([&t.velocity]).any(|v| !v.is_finite()) {
            return Err(bad(format!("{item}: state, input and velocity must be finite")));
        }
        for i in 0..n {
            if t.state[i] < b.state_min[i] || t.state[i] > b.state_max[i] {
                return Err(bad(format!("{item}: state {} = {} is outside the state bounds", i + 1, t.state[i])));
            }
        }
        for i in 0..nu {
            if t.input[i] < b.input_min[i] || t.input[i] > b.input_max[i] {
                return Err(bad(format!("{item}: input {} = {} is outside the input bounds", i + 1, t.input[i])));
            }
        }
        // equilibrium: A x + B u = 0 (continuous) or = x (discrete), except drifting states
        for i in 0..n {
            if m.drift_states.contains(&i) {
                continue;
            }
            let mut r: f64 = (0..n).map(|j| m.a[i][j] * t.state[j]).sum::<f64>()
                + (0..nu).map(|j| m.b[i][j] * t.input[j]).sum::<f64>();
            if discrete {
                r -= t.state[i];
            }
            let scale = 1.0 + t.state.iter().chain(&t.input).fold(0.0f64, |a, v| a.max(v.abs()));
            if r.abs() > 1e-6 * scale {
                return Err(bad(format!(
                    "{item} is not an equilibrium: row {} of {} is {r:.6e}, expected 0 \
                     (list drifting states such as positions in `drift_states`)",
                    i + 1,
                    if discrete { "A x + B u - x" } else { "A x + B u" }
                )));
            }
        }
        if let Some(to) = &t.to {
            if let Some(bad_id) = to.iter().find(|id| !m.trims.iter().any(|u| u.id == **id) || **id == t.id) {
                return Err(bad(format!("{item}: `to` names {bad_id}, which is not another trim of the model")));
            }
        }
    }
    for (k, v) in [("time", m.cost.time), ("fuel", m.cost.fuel), ("max_duration_s", m.cost.max_duration_s)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(format!("`cost.{k}` = {v}; expected a finite number >= 0")));
        }
    }
    Ok(m)
}

pub fn run(args: SynthArgs) -> CmdResult {
    let text = read_text(&args.model, "linear model")?;
    let m = parse_model(&text, &args.model.display().to_string())?;
    let msg = "LP maneuver synthesis is not available in this build yet (it arrives with the synthesis \
               issue); no spec was written";
    if args.json {
        let v = json!({
            "model": args.model.display().to_string(),
            "valid": true,
            "name": m.name,
            "states": m.a.len(),
            "inputs": m.b[0].len(),
            "description": m.description,
            "trims": m.trims.iter().map(|t| json!({"id": t.id, "name": t.name, "velocity": t.velocity,
                "flight_path_deg": t.flight_path_deg, "turn_rate_deg_s": t.turn_rate_deg_s})).collect::<Vec<_>>(),
            "synthesized": false,
            "error": msg,
        });
        println!("{}", serde_json::to_string_pretty(&v).expect("JSON"));
    } else {
        println!(
            "{}: valid linear model `{}` ({} time, dt = {} s): {} states, {} inputs, {} trims",
            args.model.display(),
            m.name,
            m.time,
            m.dt,
            m.a.len(),
            m.b[0].len(),
            m.trims.len()
        );
    }
    eprintln!("error: {msg}");
    Ok(EXIT_FAILURE)
}
