//! Linear-model files (`vfguide-linear-model/1`): the input of maneuver
//! synthesis. The format is documented in `docs/FORMATS.md`; this module
//! parses and validates the text (it does no file IO).

use std::collections::HashSet;

use automaton::{Kinematics, TrimId};
use nalgebra::{DMatrix, DVector};
use serde::Deserialize;

use crate::discrete::zoh;

/// The `format` key this reader understands.
pub const MODEL_FORMAT: &str = "vfguide-linear-model/1";

/// A linear-model file that cannot be used, with where and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid linear model {origin}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct ModelError {
    /// The file (or other origin) the text came from.
    pub origin: String,
    /// 1-based line, for TOML-level errors.
    pub line: Option<usize>,
    /// The item at fault and what would be valid.
    pub message: String,
}

/// The file as written (see docs/FORMATS.md); [`parse_model`] validates it
/// into a [`LinearModel`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    format: String,
    name: String,
    #[serde(default)]
    description: String,
    kinematics: String,
    time: String,
    dt: f64,
    #[serde(default)]
    states: Vec<String>,
    #[serde(default)]
    inputs: Vec<String>,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    #[serde(rename = "B")]
    b: Vec<Vec<f64>>,
    #[serde(default)]
    drift_states: Vec<usize>,
    #[serde(default)]
    position: Option<RawPosition>,
    bounds: RawBounds,
    #[serde(rename = "trim", default)]
    trims: Vec<RawTrim>,
    #[serde(default)]
    cost: RawCost,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPosition {
    state: Option<String>,
    speed: Option<String>,
    flight_path: Option<String>,
    heading: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBounds {
    state_min: Vec<f64>,
    state_max: Vec<f64>,
    input_min: Vec<f64>,
    input_max: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTrim {
    id: TrimId,
    #[serde(default)]
    name: String,
    state: Vec<f64>,
    input: Vec<f64>,
    velocity: Option<f64>,
    flight_path_deg: Option<f64>,
    turn_rate_deg_s: Option<f64>,
    #[serde(default)]
    to: Option<Vec<TrimId>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCost {
    #[serde(default = "one")]
    time: f64,
    #[serde(default)]
    fuel: f64,
    #[serde(default)]
    input_weights: Option<Vec<f64>>,
    #[serde(default = "sixty")]
    max_duration_s: f64,
}

impl Default for RawCost {
    fn default() -> Self {
        RawCost { time: 1.0, fuel: 0.0, input_weights: None, max_duration_s: 60.0 }
    }
}

fn one() -> f64 {
    1.0
}

fn sixty() -> f64 {
    60.0
}

/// How a maneuver's position change is measured from the model's states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Position {
    /// `line`: state `state` is the position (ft); the displacement is its change.
    Line {
        /// Index of the position state.
        state: usize,
    },
    /// `vertical-plane`: `[dx, dz] = integral (v cos gamma, v sin gamma) dt`.
    VerticalPlane {
        /// Index of the speed state (ft/s).
        speed: usize,
        /// Index of the flight-path-angle state (deg).
        flight_path: usize,
    },
    /// `horizontal-plane`: `[forward, left] = integral v (cos, sin)(psi - psi_0) dt`
    /// in the frame of the start heading; the heading change is `psi_N - psi_0`.
    HorizontalPlane {
        /// Index of the speed state (ft/s).
        speed: usize,
        /// Index of the heading state (deg, counter-clockwise).
        heading: usize,
    },
}

/// A trim of a validated model: an equilibrium (drifting states aside) with
/// the kinematic parameters the automaton spec needs.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelTrim {
    /// Trim id in the synthesised spec.
    pub id: TrimId,
    /// Label.
    pub name: String,
    /// Equilibrium state (n).
    pub state: Vec<f64>,
    /// Equilibrium input (m).
    pub input: Vec<f64>,
    /// Speed, ft/s (signed on a line).
    pub velocity: f64,
    /// Flight-path angle, deg.
    pub flight_path_deg: f64,
    /// Turn rate, deg/s, counter-clockwise.
    pub turn_rate_deg_s: f64,
    /// Trims (indices into [`LinearModel::trims`]) to synthesise maneuvers to.
    pub to: Vec<usize>,
}

/// A validated linear model, discretised.
#[derive(Debug, Clone)]
pub struct LinearModel {
    /// Name of the automaton to write.
    pub name: String,
    /// Free text.
    pub description: String,
    /// Kinematics of the automaton to write.
    pub kinematics: Kinematics,
    /// True if the file gave a discrete-time model.
    pub discrete: bool,
    /// Sample time of the synthesis, s.
    pub dt: f64,
    /// State names (`x1..xn` when the file gives none).
    pub state_names: Vec<String>,
    /// Input names (`u1..um` when the file gives none).
    pub input_names: Vec<String>,
    /// Continuous-time `A` (`None` for discrete models).
    pub a_continuous: Option<DMatrix<f64>>,
    /// Continuous-time `B` (`None` for discrete models).
    pub b_continuous: Option<DMatrix<f64>>,
    /// Discrete-time `A` (zero-order hold of a continuous model).
    pub a: DMatrix<f64>,
    /// Discrete-time `B`.
    pub b: DMatrix<f64>,
    /// States that drift at a trim (sorted): `drift_states` plus the line
    /// position or the heading. Left free at the end of a maneuver.
    pub drift: Vec<usize>,
    /// How displacements are measured.
    pub position: Position,
    /// Lower state bounds.
    pub state_min: Vec<f64>,
    /// Upper state bounds.
    pub state_max: Vec<f64>,
    /// Lower input bounds.
    pub input_min: Vec<f64>,
    /// Upper input bounds.
    pub input_max: Vec<f64>,
    /// The trims, in file order.
    pub trims: Vec<ModelTrim>,
    /// Weight of the maneuver duration in the maneuver cost.
    pub time_weight: f64,
    /// Weight of the fuel term `dt sum_k sum_i w_i |u_{k,i} - u_to,i|`.
    pub fuel_weight: f64,
    /// Per-input fuel weights `w_i`.
    pub input_weights: Vec<f64>,
    /// Longest maneuver searched, s.
    pub max_duration_s: f64,
}

impl LinearModel {
    /// Number of states.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Number of ordered trim pairs to synthesise.
    pub fn n_pairs(&self) -> usize {
        self.trims.iter().map(|t| t.to.len()).sum()
    }
}

/// Parses and validates a linear-model file.
///
/// # Errors
/// [`ModelError`] naming the origin, the line (TOML errors) or the item, and
/// what would be valid: wrong format, unknown keys, dimensions, non-finite
/// numbers, bounds, trims outside the bounds or not in equilibrium, drifting
/// states that feed back into the others, kinematic parameters that
/// contradict the model, unknown `to` trims.
pub fn parse_model(text: &str, origin: &str) -> Result<LinearModel, ModelError> {
    let raw: RawModel = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        ModelError { origin: origin.to_string(), line, message: e.message().to_string() }
    })?;
    validate(raw).map_err(|message| ModelError { origin: origin.to_string(), line: None, message })
}

fn validate(m: RawModel) -> Result<LinearModel, String> {
    let (kinematics, discrete) = header(&m)?;
    let (n, nu) = dimensions(&m)?;
    let state_names = names(&m.states, n, "states", "x")?;
    let input_names = names(&m.inputs, nu, "inputs", "u")?;
    bounds(&m, n, nu, &state_names, &input_names)?;
    let position = position_map(&m, kinematics, &state_names)?;
    let a_in = DMatrix::from_fn(n, n, |i, j| m.a[i][j]);
    let b_in = DMatrix::from_fn(n, nu, |i, j| m.b[i][j]);
    let drift = drift_states(&m, position, &a_in, &state_names)?;
    let (a_d, b_d, a_c, b_c) = if discrete {
        (a_in.clone(), b_in.clone(), None, None)
    } else {
        let (ad, bd) = discretise(&a_in, &b_in, m.dt)?;
        (ad, bd, Some(a_in.clone()), Some(b_in.clone()))
    };
    let model = Rates { a: &a_in, b: &b_in, discrete, drift: &drift, position };
    let mut trims = model_trims(&m, &model, &state_names, &input_names)?;
    to_lists(&m, &mut trims)?;
    let input_weights = cost(&m, nu)?;
    let (b, c) = (&m.bounds, &m.cost);
    Ok(LinearModel {
        name: m.name,
        description: m.description,
        kinematics,
        discrete,
        dt: m.dt,
        state_names,
        input_names,
        a_continuous: a_c,
        b_continuous: b_c,
        a: a_d,
        b: b_d,
        drift,
        position,
        state_min: b.state_min.clone(),
        state_max: b.state_max.clone(),
        input_min: b.input_min.clone(),
        input_max: b.input_max.clone(),
        trims,
        time_weight: c.time,
        fuel_weight: c.fuel,
        input_weights,
        max_duration_s: c.max_duration_s,
    })
}

/// The format, kinematics and time base.
fn header(m: &RawModel) -> Result<(Kinematics, bool), String> {
    if m.format != MODEL_FORMAT {
        return Err(format!("`format` is {:?}; this reader understands format = {MODEL_FORMAT:?}", m.format));
    }
    let kinematics = match m.kinematics.as_str() {
        "line" => Kinematics::Line,
        "vertical-plane" => Kinematics::VerticalPlane,
        "horizontal-plane" => Kinematics::HorizontalPlane,
        other => {
            return Err(format!("`kinematics` = {other:?}; valid: \"line\", \"vertical-plane\", \"horizontal-plane\""))
        }
    };
    let discrete = match m.time.as_str() {
        "continuous" => false,
        "discrete" => true,
        other => return Err(format!("`time` = {other:?}; valid: \"continuous\" or \"discrete\"")),
    };
    if !(m.dt.is_finite() && m.dt > 0.0) {
        return Err(format!("`dt` = {}; expected a finite sample time > 0 s", m.dt));
    }
    Ok((kinematics, discrete))
}

/// The state and input counts of `A` (n x n) and `B` (n x nu), every entry finite.
/// Largest one-norm of `[A B] dt` that [`zoh`] is given: rates more than
/// 10^4 times faster than the step mean a wrong unit or a typo, and far
/// beyond it the matrix exponential's scaling overflows.
const MAX_ZOH_NORM: f64 = 1e4;

/// [`zoh`] of a continuous model, with an error instead of a panic or a
/// non-finite matrix for rates the step cannot resolve.
#[allow(clippy::type_complexity)]
fn discretise(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> Result<(DMatrix<f64>, DMatrix<f64>), String> {
    let norm =
        |x: &DMatrix<f64>| x.column_iter().map(|c| c.iter().map(|v| (v * dt).abs()).sum::<f64>()).fold(0.0, f64::max);
    let (na, nb) = (norm(a), norm(b));
    if !(na <= MAX_ZOH_NORM && nb <= MAX_ZOH_NORM) {
        let (which, n) = if na <= MAX_ZOH_NORM { ("B", nb) } else { ("A", na) };
        return Err(format!(
            "`{which}` times `dt` = {dt} s has one-norm {n:.3e}, above {MAX_ZOH_NORM:e}: rates this fast \
             cannot be sampled at this step (a wrong unit, or a smaller `dt`)"
        ));
    }
    let (ad, bd) = zoh(a, b, dt);
    if ad.iter().chain(bd.iter()).any(|v| !v.is_finite()) {
        return Err(format!(
            "the zero-order hold of `A` over `dt` = {dt} s overflows (exp(A dt) is beyond f64): the model \
             diverges too fast for this step"
        ));
    }
    Ok((ad, bd))
}

fn dimensions(m: &RawModel) -> Result<(usize, usize), String> {
    let n = m.a.len();
    if n == 0 {
        return Err("`A` is empty; give the n x n state matrix as a list of rows".into());
    }
    for (i, row) in m.a.iter().enumerate() {
        if row.len() != n {
            return Err(format!("`A` row {} has {} entries; A must be {n} x {n}", i + 1, row.len()));
        }
    }
    if m.b.len() != n {
        return Err(format!("`B` has {} rows; it must have n = {n} (one per state)", m.b.len()));
    }
    let nu = m.b[0].len();
    if nu == 0 {
        return Err("`B` has no columns; give at least one input".into());
    }
    for (i, row) in m.b.iter().enumerate() {
        if row.len() != nu {
            return Err(format!("`B` row {} has {} entries; B must be {n} x {nu}", i + 1, row.len()));
        }
    }
    for (name, mat) in [("A", &m.a), ("B", &m.b)] {
        for (i, row) in mat.iter().enumerate() {
            if let Some(j) = row.iter().position(|v| !v.is_finite()) {
                return Err(format!("`{name}`[{}][{}] is not finite", i + 1, j + 1));
            }
        }
    }
    Ok((n, nu))
}

/// The names of `count` states or inputs: as given (unique), or `prefix1`, `prefix2`, ...
fn names(given: &[String], count: usize, what: &str, prefix: &str) -> Result<Vec<String>, String> {
    if given.is_empty() {
        return Ok((1..=count).map(|i| format!("{prefix}{i}")).collect());
    }
    if given.len() != count {
        return Err(format!("`{what}` names {} {what}; the model has {count}", given.len()));
    }
    let mut seen = HashSet::new();
    if let Some(dup) = given.iter().find(|s| !seen.insert(s.as_str())) {
        return Err(format!("`{what}` names {dup:?} twice; names must be unique"));
    }
    Ok(given.to_vec())
}

/// The drift-state indices and the state and input bounds: right lengths, finite, ordered.
fn bounds(m: &RawModel, n: usize, nu: usize, state_names: &[String], input_names: &[String]) -> Result<(), String> {
    if let Some(&i) = m.drift_states.iter().find(|&&i| i >= n) {
        return Err(format!("`drift_states` has index {i}; state indices are 0..{}", n - 1));
    }
    let b = &m.bounds;
    for (name, v, len) in [
        ("bounds.state_min", &b.state_min, n),
        ("bounds.state_max", &b.state_max, n),
        ("bounds.input_min", &b.input_min, nu),
        ("bounds.input_max", &b.input_max, nu),
    ] {
        if v.len() != len {
            return Err(format!("`{name}` has {} entries; expected {len}", v.len()));
        }
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "`{name}`[{}] is not finite; use a large number (e.g. 1e9) for an unbounded component",
                i + 1
            ));
        }
    }
    ordered("state", state_names, &b.state_min, &b.state_max)?;
    ordered("input", input_names, &b.input_min, &b.input_max)?;

    Ok(())
}

/// The `[position]` table: which states give the displacement of a maneuver.
fn position_map(m: &RawModel, kinematics: Kinematics, state_names: &[String]) -> Result<Position, String> {
    let state_ref = |key: &str, value: &Option<String>| -> Result<usize, String> {
        let Some(name) = value else {
            return Err(format!(
                "`[position].{key}` is missing; kinematics {:?} needs it (a state name, one of {})",
                m.kinematics,
                state_names.join(", ")
            ));
        };
        state_names
            .iter()
            .position(|s| s == name)
            .ok_or_else(|| format!("`[position].{key}` = {name:?} is not a state; valid: {}", state_names.join(", ")))
    };
    let Some(pos) = &m.position else {
        return Err(format!(
            "no `[position]` table; kinematics {:?} needs it to measure maneuver displacements ({})",
            m.kinematics,
            match kinematics {
                Kinematics::Line => "`state` = the position state",
                Kinematics::VerticalPlane => "`speed` and `flight_path` states",
                Kinematics::HorizontalPlane => "`speed` and `heading` states",
            }
        ));
    };
    let unexpected = |key: &str, v: &Option<String>| -> Result<(), String> {
        match v {
            Some(_) => Err(format!("`[position].{key}` does not apply to kinematics {:?}", m.kinematics)),
            None => Ok(()),
        }
    };
    let position = match kinematics {
        Kinematics::Line => {
            unexpected("speed", &pos.speed)?;
            unexpected("flight_path", &pos.flight_path)?;
            unexpected("heading", &pos.heading)?;
            Position::Line { state: state_ref("state", &pos.state)? }
        }
        Kinematics::VerticalPlane => {
            unexpected("state", &pos.state)?;
            unexpected("heading", &pos.heading)?;
            Position::VerticalPlane {
                speed: state_ref("speed", &pos.speed)?,
                flight_path: state_ref("flight_path", &pos.flight_path)?,
            }
        }
        Kinematics::HorizontalPlane => {
            unexpected("state", &pos.state)?;
            unexpected("flight_path", &pos.flight_path)?;
            Position::HorizontalPlane {
                speed: state_ref("speed", &pos.speed)?,
                heading: state_ref("heading", &pos.heading)?,
            }
        }
    };
    Ok(position)
}

/// The states that drift at a trim (`drift_states` and the position's), none feeding back
/// into the others.
fn drift_states(
    m: &RawModel,
    position: Position,
    a_in: &DMatrix<f64>,
    state_names: &[String],
) -> Result<Vec<usize>, String> {
    let n = a_in.nrows();
    let mut drift: Vec<usize> = m.drift_states.clone();
    match position {
        Position::Line { state } => drift.push(state),
        Position::HorizontalPlane { heading, .. } => drift.push(heading),
        Position::VerticalPlane { .. } => {}
    }
    drift.sort_unstable();
    drift.dedup();

    // A drifting state may not feed back into the others: otherwise a trim
    // would not be a relative equilibrium.
    for &j in &drift {
        for i in (0..n).filter(|i| !drift.contains(i)) {
            if a_in[(i, j)] != 0.0 {
                return Err(format!(
                    "state {} ({}) drifts at a trim but A[{}][{}] = {} makes state {} ({}) depend on it; \
                     a drifting state (position, heading) must not feed back into the others",
                    j + 1,
                    state_names[j],
                    i + 1,
                    j + 1,
                    a_in[(i, j)],
                    i + 1,
                    state_names[i]
                ));
            }
        }
    }
    Ok(drift)
}

/// The model as written, for the rates at a trim.
struct Rates<'a> {
    a: &'a DMatrix<f64>,
    b: &'a DMatrix<f64>,
    discrete: bool,
    drift: &'a [usize],
    position: Position,
}

/// The `[[trim]]` tables: equilibria of the model within the bounds, their
/// speed, flight-path angle and turn rate from the model (`to` lists later).
fn model_trims(
    m: &RawModel,
    model: &Rates<'_>,
    state_names: &[String],
    input_names: &[String],
) -> Result<Vec<ModelTrim>, String> {
    let (n, nu) = (model.a.nrows(), model.b.ncols());
    let (a_in, b_in, discrete, drift, position) = (model.a, model.b, model.discrete, model.drift, model.position);
    let b = &m.bounds;
    if m.trims.len() < 2 {
        return Err(format!(
            "{} [[trim]] table(s); give at least two trims (state/input equilibria) to synthesise maneuvers between",
            m.trims.len()
        ));
    }
    let mut seen = HashSet::new();
    let mut trims = Vec::with_capacity(m.trims.len());
    for t in &m.trims {
        let item = format!("[[trim]] id {}", t.id);
        if !seen.insert(t.id) {
            return Err(format!("{item}: id used twice; trim ids must be unique"));
        }
        if t.state.len() != n || t.input.len() != nu {
            return Err(format!(
                "{item}: state has {} entries and input {}; expected {n} and {nu}",
                t.state.len(),
                t.input.len()
            ));
        }
        if t.state.iter().chain(&t.input).any(|v| !v.is_finite()) {
            return Err(format!("{item}: state and input must be finite"));
        }
        within(&item, "state", state_names, &t.state, &b.state_min, &b.state_max)?;
        within(&item, "input", input_names, &t.input, &b.input_min, &b.input_max)?;
        // Rates at the trim, from the model as written.
        let x = DVector::from_column_slice(&t.state);
        let u = DVector::from_column_slice(&t.input);
        let mut rate = a_in * &x + b_in * &u;
        if discrete {
            rate = (rate - &x) / m.dt;
        }
        let scale = 1.0 + t.state.iter().chain(&t.input).fold(0.0f64, |a, v| a.max(v.abs()));
        for i in (0..n).filter(|i| !drift.contains(i)) {
            if rate[i].abs() > 1e-6 * scale {
                return Err(format!(
                    "{item} is not an equilibrium: the rate of state {} ({}) is {:.6e}, expected 0 \
                     (list drifting states such as positions in `drift_states`)",
                    i + 1,
                    state_names[i],
                    rate[i]
                ));
            }
        }
        let (velocity, flight_path_deg, turn_rate_deg_s) = match position {
            Position::Line { state } => (rate[state], 0.0, 0.0),
            Position::VerticalPlane { speed, flight_path } => (t.state[speed], t.state[flight_path], 0.0),
            Position::HorizontalPlane { speed, heading } => (t.state[speed], 0.0, rate[heading]),
        };
        for (key, given, derived) in [
            ("velocity", t.velocity, velocity),
            ("flight_path_deg", t.flight_path_deg, flight_path_deg),
            ("turn_rate_deg_s", t.turn_rate_deg_s, turn_rate_deg_s),
        ] {
            if let Some(g) = given {
                if !g.is_finite() || (g - derived).abs() > 1e-6 * (1.0 + derived.abs()) {
                    return Err(format!(
                        "{item}: {key} = {g} contradicts the model, which gives {derived} at this trim \
                         (leave the key out to use the model's value)"
                    ));
                }
            }
        }
        trims.push(ModelTrim {
            id: t.id,
            name: t.name.clone(),
            state: t.state.clone(),
            input: t.input.clone(),
            velocity,
            flight_path_deg,
            turn_rate_deg_s,
            to: Vec::new(),
        });
    }
    Ok(trims)
}

/// Each trim's `to` list as trim indices (default: every other trim).
fn to_lists(m: &RawModel, trims: &mut [ModelTrim]) -> Result<(), String> {
    for (k, t) in m.trims.iter().enumerate() {
        let item = format!("[[trim]] id {}", t.id);
        let to = match &t.to {
            None => (0..trims.len()).filter(|&j| j != k).collect(),
            Some(ids) => {
                let mut out = Vec::with_capacity(ids.len());
                for id in ids {
                    let Some(j) = trims.iter().position(|u| u.id == *id) else {
                        return Err(format!("{item}: `to` names {id}, which is not a trim of the model"));
                    };
                    if j == k {
                        return Err(format!("{item}: `to` names the trim itself; coasting is not a maneuver"));
                    }
                    if out.contains(&j) {
                        return Err(format!("{item}: `to` names {id} twice"));
                    }
                    out.push(j);
                }
                out
            }
        };
        trims[k].to = to;
    }
    Ok(())
}

/// The cost weights: finite, not all zero; the input weights (default 1 each).
fn cost(m: &RawModel, nu: usize) -> Result<Vec<f64>, String> {
    let c = &m.cost;
    for (k, v) in [("time", c.time), ("fuel", c.fuel), ("max_duration_s", c.max_duration_s)] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(format!("`cost.{k}` = {v}; expected a finite number >= 0"));
        }
    }
    if c.time == 0.0 && c.fuel == 0.0 {
        return Err("`cost.time` and `cost.fuel` are both 0; every maneuver would be free".into());
    }
    if c.max_duration_s < m.dt {
        return Err(format!("`cost.max_duration_s` = {} is shorter than one step dt = {}", c.max_duration_s, m.dt));
    }
    let input_weights = match &c.input_weights {
        None => vec![1.0; nu],
        Some(w) => {
            if w.len() != nu {
                return Err(format!("`cost.input_weights` has {} entries; expected {nu} (one per input)", w.len()));
            }
            if let Some(i) = w.iter().position(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(format!("`cost.input_weights`[{}] = {}; expected a finite number >= 0", i + 1, w[i]));
            }
            w.clone()
        }
    };
    Ok(input_weights)
}

/// `lo[i] < hi[i]` for every component.
fn ordered(what: &str, names: &[String], lo: &[f64], hi: &[f64]) -> Result<(), String> {
    for (i, ((name, l), h)) in names.iter().zip(lo).zip(hi).enumerate() {
        if l >= h {
            return Err(format!("{what} {} ({name}): {what}_min {l} >= {what}_max {h}", i + 1));
        }
    }
    Ok(())
}

/// `lo[i] <= v[i] <= hi[i]` for every component.
fn within(item: &str, what: &str, names: &[String], v: &[f64], lo: &[f64], hi: &[f64]) -> Result<(), String> {
    for (i, (((name, x), l), h)) in names.iter().zip(v).zip(lo).zip(hi).enumerate() {
        if x < l || x > h {
            return Err(format!("{item}: {what} {} ({name}) = {x} is outside the bounds [{l}, {h}]", i + 1));
        }
    }
    Ok(())
}
