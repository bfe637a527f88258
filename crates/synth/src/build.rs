//! From a linear model to a maneuver automaton: one minimum-time, then
//! minimum-fuel LP maneuver per ordered trim pair (thesis 3.3.1), with the
//! displacement and cost the automaton needs.

use automaton::{Automaton, AutomatonError, Maneuver as SpecManeuver, Trim, TrimId};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

use crate::discrete::zoh;
use crate::model::{LinearModel, Position};
use crate::{synthesize, Maneuver, ProblemSpec, SynthError};

/// Sub-steps per sample for the displacement quadrature of continuous
/// models (Simpson's rule on exact sub-samples; even).
pub const SUBSTEPS: usize = 8;

/// Why synthesis of an automaton failed (an unreachable pair is not a
/// failure: it is reported in [`PairResult`] and left out of the automaton).
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// An LP could not be set up or solved.
    #[error("maneuver {from} -> {to}: {source}")]
    Lp {
        /// Start trim id.
        from: TrimId,
        /// End trim id.
        to: TrimId,
        /// What failed.
        #[source]
        source: SynthError,
    },
    /// The synthesised automaton is not valid.
    #[error("the synthesised automaton is not valid: {0}")]
    Automaton(#[from] AutomatonError),
}

/// The outcome for one ordered trim pair.
#[derive(Debug, Clone)]
pub struct PairResult {
    /// Start trim id.
    pub from: TrimId,
    /// End trim id.
    pub to: TrimId,
    /// The LP maneuver (`None`: not reachable within `max_duration_s`).
    pub lp: Option<Maneuver>,
    /// The automaton maneuver made from it.
    pub maneuver: Option<SpecManeuver>,
}

/// A synthesised automaton and the per-pair results, in the order the
/// pairs were listed (trim order, then each trim's `to` order).
#[derive(Debug, Clone)]
pub struct Synthesis {
    /// The automaton: the model's trims and every reachable pair's maneuver.
    pub automaton: Automaton,
    /// One entry per requested pair.
    pub pairs: Vec<PairResult>,
}

impl Synthesis {
    /// The pairs that were not reachable within the longest duration.
    pub fn unreachable(&self) -> impl Iterator<Item = &PairResult> {
        self.pairs.iter().filter(|p| p.lp.is_none())
    }
}

/// Synthesises one maneuver per requested ordered trim pair of `model`, in
/// parallel, and assembles the automaton (explicit maneuvers, no maneuver
/// model). `progress` is called once per finished pair.
///
/// Each pair solves Eq. 3.5 from the start trim's state to the end trim's
/// state, with drifting states (position, heading) free at the end:
/// the smallest number of steps by bisection, then the minimum of
/// `sum_k sum_i w_i |u_{k,i} - u_to,i|` at that number, where `u_to` is the
/// end trim's input (the thesis minimises `|u|`; for reference-command
/// inputs, whose trim values are not zero, the deviation from the trim
/// input is the meaningful fuel measure). The maneuver's cost is
/// `time_weight * T + fuel_weight * dt * sum_k sum_i w_i |u_{k,i} - u_to,i|`,
/// its displacement the integral of the kinematics over the trajectory.
///
/// # Errors
/// [`BuildError`] if an LP fails (not if it is infeasible) or the result is
/// not a valid automaton.
pub fn synthesize_automaton(model: &LinearModel, progress: &(dyn Fn() + Sync)) -> Result<Synthesis, BuildError> {
    let pairs: Vec<(usize, usize)> =
        model.trims.iter().enumerate().flat_map(|(i, t)| t.to.iter().map(move |&j| (i, j))).collect();
    let n_max = ((model.max_duration_s / model.dt) + 1e-9).floor().max(1.0) as usize;
    let sub = match (&model.a_continuous, &model.b_continuous) {
        (Some(a), Some(b)) => Some(zoh(a, b, model.dt / SUBSTEPS as f64)),
        _ => None,
    };
    let results: Result<Vec<PairResult>, BuildError> = pairs
        .par_iter()
        .map(|&(i, j)| {
            let r = synthesize_pair(model, i, j, n_max, sub.as_ref());
            progress();
            r
        })
        .collect();
    let pairs = results?;
    let trims: Vec<Trim> = model
        .trims
        .iter()
        .map(|t| Trim {
            id: t.id,
            name: t.name.clone(),
            velocity: t.velocity,
            flight_path_deg: t.flight_path_deg,
            turn_rate_deg_s: t.turn_rate_deg_s,
            coast_cost_rate: model.time_weight,
        })
        .collect();
    let maneuvers: Vec<SpecManeuver> = pairs.iter().filter_map(|p| p.maneuver.clone()).collect();
    let automaton = Automaton::new(model.name.clone(), model.kinematics, None, trims, maneuvers)?;
    Ok(Synthesis { automaton, pairs })
}

fn synthesize_pair(
    model: &LinearModel,
    i: usize,
    j: usize,
    n_max: usize,
    sub: Option<&(DMatrix<f64>, DMatrix<f64>)>,
) -> Result<PairResult, BuildError> {
    let (from, to) = (&model.trims[i], &model.trims[j]);
    let err = |source| BuildError::Lp { from: from.id, to: to.id, source };
    let mut spec = ProblemSpec::new(model.a.clone(), model.b.clone(), from.state.clone(), to.state.clone(), model.dt);
    spec.x_min = model.state_min.clone();
    spec.x_max = model.state_max.clone();
    spec.u_min = model.input_min.clone();
    spec.u_max = model.input_max.clone();
    spec.u_to = Some(to.input.clone());
    spec.u_ref = Some(to.input.clone());
    spec.weights = Some(model.input_weights.clone());
    spec.free_end = model.drift.clone();
    let problem = spec.check().map_err(err)?;
    let Some(lp) = synthesize(&problem, n_max).map_err(err)? else {
        return Ok(PairResult { from: from.id, to: to.id, lp: None, maneuver: None });
    };
    let (displacement, heading_change_deg) = displacement(model, &lp, sub);
    let cost = model.time_weight * lp.duration + model.fuel_weight * model.dt * lp.cost;
    // Spec files are read by people: `steps * dt` to the nanosecond, lengths to the micro-foot
    // (far below any grid spacing), so 6.800000000000001 s reads 6.8 s.
    let maneuver = SpecManeuver {
        from: from.id,
        to: to.id,
        duration_s: round_to(lp.duration, 1e-9),
        cost: round_to(cost, 1e-9),
        displacement: displacement.iter().map(|&d| round_to(d, 1e-6)).collect(),
        heading_change_deg: round_to(heading_change_deg, 1e-9),
        derived: false,
    };
    Ok(PairResult { from: from.id, to: to.id, lp: Some(lp), maneuver: Some(maneuver) })
}

fn round_to(x: f64, quantum: f64) -> f64 {
    let r = (x / quantum).round() * quantum;
    // `(x / q).round() * q` may itself print long (0.30000000000000004); the shortest decimal of
    // the rounded value parses back to it.
    format!("{r:.9}").parse::<f64>().map_or(r, |v| if (v - r).abs() <= quantum { v } else { r })
}

/// Position change over a maneuver (see [`Position`]) and heading change.
///
/// Continuous models are sub-sampled exactly ([`SUBSTEPS`] per step, the
/// step's input held) and integrated with Simpson's rule; discrete models
/// only have their samples, integrated with the trapezoidal rule.
pub fn displacement(model: &LinearModel, lp: &Maneuver, sub: Option<&(DMatrix<f64>, DMatrix<f64>)>) -> (Vec<f64>, f64) {
    let states = &lp.trajectory.states;
    let (first, last) = (&states[0], &states[states.len() - 1]);
    let position = model.position;
    if let Position::Line { state } = position {
        return (vec![last[state] - first[state]], 0.0);
    }
    let psi0 = match position {
        Position::HorizontalPlane { heading, .. } => first[heading],
        _ => 0.0,
    };
    let integrand = |x: &[f64]| velocity(position, psi0, x);
    let mut sum = [0.0f64; 2];
    match sub {
        Some((ah, bh)) => {
            let h = model.dt / SUBSTEPS as f64;
            for (k, u) in lp.trajectory.inputs.iter().enumerate() {
                let u = DVector::from_column_slice(u);
                let mut x = DVector::from_column_slice(&states[k]);
                let mut f = integrand(x.as_slice());
                let mut acc = [f[0], f[1]];
                for s in 1..=SUBSTEPS {
                    x = ah * &x + bh * &u;
                    // Exact sub-sample; at s = SUBSTEPS use the LP's sample so rounding cannot accumulate.
                    if s == SUBSTEPS {
                        x = DVector::from_column_slice(&states[k + 1]);
                    }
                    f = integrand(x.as_slice());
                    let w = if s == SUBSTEPS {
                        1.0
                    } else if s % 2 == 1 {
                        4.0
                    } else {
                        2.0
                    };
                    acc[0] += w * f[0];
                    acc[1] += w * f[1];
                }
                sum[0] += acc[0] * h / 3.0;
                sum[1] += acc[1] * h / 3.0;
            }
        }
        None => {
            for w in states.windows(2) {
                let (f0, f1) = (integrand(&w[0]), integrand(&w[1]));
                sum[0] += 0.5 * model.dt * (f0[0] + f1[0]);
                sum[1] += 0.5 * model.dt * (f0[1] + f1[1]);
            }
        }
    }
    let heading_change = match model.position {
        Position::HorizontalPlane { heading, .. } => last[heading] - first[heading],
        _ => 0.0,
    };
    (sum.to_vec(), heading_change)
}

/// Velocity in the displacement frame at state `x`: `(v cos gamma, v sin gamma)`
/// in the vertical plane, `v (cos, sin)(psi - psi0)` in the horizontal plane.
fn velocity(position: Position, psi0: f64, x: &[f64]) -> [f64; 2] {
    match position {
        Position::Line { .. } => [0.0, 0.0],
        Position::VerticalPlane { speed, flight_path } => {
            let (s, c) = x[flight_path].to_radians().sin_cos();
            [x[speed] * c, x[speed] * s]
        }
        Position::HorizontalPlane { speed, heading } => {
            let (s, c) = (x[heading] - psi0).to_radians().sin_cos();
            [x[speed] * c, x[speed] * s]
        }
    }
}
