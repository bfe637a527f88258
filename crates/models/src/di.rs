//! The double integrator of thesis Case Study I (section 3.2), units ft, s.
//!
//! * [`ContinuousDi`]: `x1'' = u`, `u in {zeta_a, zeta_b}` (bang-bang), state
//!   `(x1, x2)` = (position ft, velocity ft/s), minimum time to the ball
//!   `sqrt(x1^2 + x2^2) <= r`; optional lower velocity limit (Test 1).
//! * [`min_time`]: the closed-form minimum time to the origin (switching
//!   curve, Eq. 3.1-3.3), the exact oracle of the continuous problem.
//! * [`ma_automaton`]: the maneuver automaton whose trims are velocities and
//!   whose maneuvers change velocity at the acceleration limits (3.2.4).
//! * [`ma_oracle`]: exact minimum time of the MA double integrator by
//!   enumerating short trim sequences with closed-form coasting.

use automaton::{Automaton, Kinematics, ManeuverModel, Trim, TrimId};
use dp::{Action, HybridProblem};
use grid::Grid;

/// Label of `u = accel_min`.
pub const U_MIN: u32 = 0;
/// Label of `u = accel_max`.
pub const U_MAX: u32 = 1;

/// The continuous double integrator as a DP / guidance problem (one mode).
#[derive(Debug, Clone)]
pub struct ContinuousDi {
    /// Grid over `(x1 [ft], x2 [ft/s])`.
    pub grid: Grid,
    /// `zeta_a < 0`, ft/s^2.
    pub accel_min: f64,
    /// `zeta_b > 0`, ft/s^2.
    pub accel_max: f64,
    /// Time step of one action, s (DP step or guidance decision period).
    pub step: f64,
    /// Goal ball radius in the `(x1, x2)` plane (thesis: 0.1).
    pub goal_radius: f64,
    /// Lowest reachable velocity, ft/s (Test 1: -2); the plant saturates there.
    pub v_min: Option<f64>,
}

impl ContinuousDi {
    /// State after applying `u` for `h` seconds from `x` (exact, with the
    /// velocity saturating at `v_min` when set).
    pub fn flow(&self, x: &[f64], u: f64, h: f64) -> [f64; 2] {
        let (x1, x2) = (x[0], x[1]);
        if let Some(vmin) = self.v_min {
            if u < 0.0 && x2 + u * h < vmin {
                let t1 = ((vmin - x2) / u).max(0.0);
                let x1a = x1 + x2 * t1 + 0.5 * u * t1 * t1;
                let v = x2.min(vmin).max(vmin);
                return [x1a + v * (h - t1), vmin];
            }
        }
        [x1 + x2 * h + 0.5 * u * h * h, x2 + u * h]
    }

    /// The same problem with another step (e.g. the guidance period).
    pub fn with_step(&self, step: f64) -> Self {
        Self { step, ..self.clone() }
    }

    /// Whether `x` is in the goal ball.
    pub fn in_goal(&self, x: &[f64]) -> bool {
        x[0].hypot(x[1]) <= self.goal_radius
    }
}

impl HybridProblem for ContinuousDi {
    fn n_modes(&self) -> usize {
        1
    }

    fn grid(&self) -> &Grid {
        &self.grid
    }

    fn terminal(&self, _: usize, x: &[f64]) -> Option<f64> {
        self.in_goal(x).then_some(0.0)
    }

    fn admissible(&self, _: usize, x: &[f64]) -> bool {
        self.v_min.is_none_or(|v| x[1] >= v - 1e-12)
    }

    fn actions<F: FnMut(Action<'_>)>(&self, _: usize, x: &[f64], mut emit: F) {
        for (label, u) in [(U_MIN, self.accel_min), (U_MAX, self.accel_max)] {
            let to = self.flow(x, u, self.step);
            emit(Action { label, cost: self.step, duration: self.step, to_mode: 0, to_state: &to });
        }
    }
}

/// Closed-form minimum time from `(x1, x2)` to the origin with
/// `accel_min <= u <= accel_max` (thesis Eq. 3.1-3.3): one switch on the
/// switching curve. Without a velocity limit.
pub fn min_time(x1: f64, x2: f64, accel_min: f64, accel_max: f64) -> f64 {
    let (a, b) = (accel_min, accel_max);
    // switching curve: states reaching the origin with u = b (x2 <= 0) or u = a (x2 >= 0)
    // x1 = x2^2 / (2a) for x2 >= 0 (u = a, decelerating), x1 = x2^2 / (2b) for x2 <= 0... in signed form:
    let on_curve_x1 = if x2 >= 0.0 { x2 * x2 / (2.0 * a) } else { x2 * x2 / (2.0 * b) };
    // above the curve (x1 > curve): first u = a, then u = b
    let (u1, u2) = if x1 > on_curve_x1 || (x1 == on_curve_x1 && x2 > 0.0) { (a, b) } else { (b, a) };
    // apply u1 until reaching the u2-parabola through the origin: x1 = x2^2/(2 u2) with sign(x2) = -sign(u2)
    // invariant of u1: x1 - x2^2/(2 u1) = c1; of u2 through origin: x1 - x2^2/(2 u2) = 0
    let c1 = x1 - x2 * x2 / (2.0 * u1);
    // x2s^2 (1/(2 u2) - 1/(2 u1)) = c1
    let k = 1.0 / (2.0 * u2) - 1.0 / (2.0 * u1);
    let x2s_sq = (c1 / k).max(0.0);
    let x2s = -u2.signum() * x2s_sq.sqrt();
    let t1 = (x2s - x2) / u1;
    let t2 = -x2s / u2;
    t1.max(0.0) + t2.max(0.0)
}

/// Closed-form minimum time to the origin with a lower velocity limit
/// `v_min < 0` (Test 1): as [`min_time`], except that a decelerating arc
/// that would pass below `v_min` coasts at `v_min` until the `u = accel_max`
/// parabola through the origin.
pub fn min_time_with_vmin(x1: f64, x2: f64, accel_min: f64, accel_max: f64, v_min: f64) -> f64 {
    let t = min_time(x1, x2, accel_min, accel_max);
    let (a, b) = (accel_min, accel_max);
    // the unconstrained switch velocity on the u = a then u = b branch
    let c1 = x1 - x2 * x2 / (2.0 * a);
    let k = 1.0 / (2.0 * b) - 1.0 / (2.0 * a);
    let curve = if x2 >= 0.0 { x2 * x2 / (2.0 * a) } else { x2 * x2 / (2.0 * b) };
    let above = x1 > curve || (x1 == curve && x2 > 0.0);
    if !above || x2 < v_min {
        return if x2 < v_min { f64::INFINITY } else { t };
    }
    let x2s = -(c1 / k).max(0.0).sqrt();
    if x2s >= v_min {
        return t;
    }
    // decelerate to v_min, coast, accelerate to 0
    let t1 = (v_min - x2) / a;
    let x1a = x1 + x2 * t1 + 0.5 * a * t1 * t1;
    let x1b = v_min * v_min / (2.0 * b); // start of the final u = b arc (x1 > 0)
    let tc = (x1a - x1b) / (-v_min);
    let t3 = -v_min / b;
    t1 + tc.max(0.0) + t3
}

/// The MA double integrator (thesis 3.2.4, Appendix A.1): one trim per
/// velocity (ft/s), ids from 1 in the order given, all-to-all maneuvers at
/// constant acceleration `accel_min` / `accel_max` (ft/s^2).
///
/// # Errors
/// [`automaton::AutomatonError`] on duplicate or non-finite velocities.
pub fn ma_automaton(
    name: &str,
    velocities: &[f64],
    accel_min: f64,
    accel_max: f64,
) -> Result<Automaton, automaton::AutomatonError> {
    let trims: Vec<Trim> = velocities
        .iter()
        .enumerate()
        .map(|(i, &v)| Trim {
            id: i as TrimId + 1,
            name: format!("v = {v} ft/s"),
            velocity: v,
            flight_path_deg: 0.0,
            turn_rate_deg_s: 0.0,
            coast_cost_rate: 1.0,
        })
        .collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min, accel_max };
    Automaton::fully_connected(name, Kinematics::Line, model, trims)
}

/// The 23 velocities of thesis Table A.1, ft/s.
pub const TABLE_A1_VELOCITIES: [f64; 23] = [
    -10.0, -4.6416, -3.0, -2.1544, -1.0, -0.4642, -0.2154, -0.1, -0.0464, -0.0215, -0.01, 0.0, 0.01, 0.0215, 0.0464,
    0.1, 0.2154, 0.4642, 1.0, 2.1544, 3.0, 4.6416, 10.0,
];

/// Exact minimum cost of the MA double integrator from `(trim, x)` to
/// `(goal_trim, 0)`, by enumerating trim sequences of at most `max_maneuvers`
/// maneuvers. For a fixed sequence the coasting problem is a linear program
/// with one equality (`sum v_i t_i = -x - sum d_p`): its optimum coasts on the
/// visited trim of the needed sign with the largest `|v| / c` (coast cost
/// rate `c`). Also returns whether every decision-point position of the
/// optimal sequence stays inside `[lo, hi]` (the DP grid's domain), since the
/// DP cannot use paths that leave it.
pub fn ma_oracle(
    a: &Automaton,
    trim: usize,
    x: f64,
    goal_trim: usize,
    max_maneuvers: usize,
    lo: f64,
    hi: f64,
) -> (f64, bool) {
    let mut best = (f64::INFINITY, false);
    let mut seq = vec![trim];
    search(a, &mut seq, x, goal_trim, max_maneuvers, lo, hi, &mut best);
    best
}

#[allow(clippy::too_many_arguments)]
fn search(
    a: &Automaton,
    seq: &mut Vec<usize>,
    x: f64,
    goal: usize,
    left: usize,
    lo: f64,
    hi: f64,
    best: &mut (f64, bool),
) {
    let last = *seq.last().expect("non-empty");
    if last == goal {
        if let Some((cost, inside)) = evaluate(a, seq, x, lo, hi) {
            if cost < best.0 - 1e-12 || (cost <= best.0 + 1e-12 && inside && !best.1) {
                *best = (cost, inside);
            }
        }
    }
    if left == 0 {
        return;
    }
    for &m in a.maneuvers_from(last) {
        let to = a.target_index(m);
        seq.push(to);
        search(a, seq, x, goal, left - 1, lo, hi, best);
        seq.pop();
    }
}

fn evaluate(a: &Automaton, seq: &[usize], x0: f64, lo: f64, hi: f64) -> Option<(f64, bool)> {
    let mut man_cost = 0.0;
    let mut disp = 0.0;
    let mut ms = Vec::with_capacity(seq.len());
    for w in seq.windows(2) {
        let k = a.maneuver_between(a.trims()[w[0]].id, a.trims()[w[1]].id)?;
        let m = &a.maneuvers()[k];
        man_cost += m.cost;
        disp += m.displacement[0];
        ms.push(m.displacement[0]);
    }
    let need = -x0 - disp;
    let mut coast_at = None;
    let mut coast_t = 0.0;
    let mut coast_cost = 0.0;
    if need.abs() > 1e-12 {
        let mut best_rate = 0.0;
        for (i, &q) in seq.iter().enumerate() {
            let t = &a.trims()[q];
            if t.velocity * need > 0.0 {
                let rate = t.velocity.abs() / t.coast_cost_rate.max(1e-300);
                if rate > best_rate {
                    best_rate = rate;
                    coast_at = Some(i);
                }
            }
        }
        let i = coast_at?;
        let t = &a.trims()[seq[i]];
        coast_t = need / t.velocity;
        coast_cost = coast_t * t.coast_cost_rate;
    }
    // decision-point positions
    let mut pos = x0;
    let mut inside = pos >= lo && pos <= hi;
    for (i, _) in seq.iter().enumerate() {
        if coast_at == Some(i) {
            pos += a.trims()[seq[i]].velocity * coast_t;
            inside &= pos >= lo - 1e-9 && pos <= hi + 1e-9;
        }
        if i < ms.len() {
            pos += ms[i];
            inside &= pos >= lo - 1e-9 && pos <= hi + 1e-9;
        }
    }
    Some((man_cost + coast_cost, inside))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_minimum_time_matches_thesis_reference() {
        // DESIGN.md section 4: from (5, 3), 9.165 s
        let t = min_time(5.0, 3.0, -1.0, 1.0);
        assert!((t - (3.0 + 2.0 * 9.5f64.sqrt())).abs() < 1e-12, "{t}");
        assert!((t - 9.165).abs() < 1e-3);
        // symmetric
        assert!((min_time(-5.0, -3.0, -1.0, 1.0) - t).abs() < 1e-12);
        // on the switching curve: one arc
        assert!((min_time(0.5, -1.0, -1.0, 1.0) - 1.0).abs() < 1e-12);
        assert_eq!(min_time(0.0, 0.0, -1.0, 1.0), 0.0);
    }

    #[test]
    fn reconfigured_closed_forms() {
        // Test 1 (v >= -2): decelerate to -2 (5 s), coast 2.75 s, accelerate 2 s
        assert!((min_time_with_vmin(5.0, 3.0, -1.0, 1.0, -2.0) - 9.75).abs() < 1e-12);
        // Test 2 (-0.25 / 0.5): switch at |v| = sqrt(23/3)
        let vs = (23.0f64 / 3.0).sqrt();
        let expect = (3.0 + vs) / 0.25 + vs / 0.5;
        assert!((min_time(5.0, 3.0, -0.25, 0.5) - expect).abs() < 1e-9);
    }

    #[test]
    fn ma_oracle_reproduces_the_thesis_tables() {
        let nominal = ma_automaton("A.1", &TABLE_A1_VELOCITIES, -1.0, 1.0).unwrap();
        let goal = nominal.trim_index(12).unwrap();
        let (t, _) = ma_oracle(&nominal, nominal.trim_index(21).unwrap(), 5.0, goal, 3, -1e9, 1e9);
        assert!((t - 9.1667).abs() < 1e-4, "{t}");
        let (t, _) = ma_oracle(&nominal, nominal.trim_index(21).unwrap(), 8.0, goal, 3, -1e9, 1e9);
        assert!((t - 10.1667).abs() < 1e-4, "{t}");
        let (t, _) = ma_oracle(&nominal, nominal.trim_index(19).unwrap(), 1.0, goal, 3, -1e9, 1e9);
        assert!((t - 3.5).abs() < 1e-12, "{t}");
        let slow = ma_automaton("A.4", &TABLE_A1_VELOCITIES, -0.5, 1.0).unwrap();
        let (t, _) = ma_oracle(&slow, 18, 1.0, 11, 3, -1e9, 1e9);
        assert!((t - 5.5).abs() < 1e-12, "{t}");
        let fewer = ma_automaton("A.2", &TABLE_A1_VELOCITIES[4..], -1.0, 1.0).unwrap();
        let (t, _) = ma_oracle(&fewer, 16, 5.0, 7, 3, -1e9, 1e9);
        assert!((t - 13.5).abs() < 1e-12, "{t}");
        let mut v = TABLE_A1_VELOCITIES.to_vec();
        v.extend([3.45, -3.45]);
        v.sort_by(f64::total_cmp);
        let more = ma_automaton("A.3", &v, -1.0, 1.0).unwrap();
        let (t, _) = ma_oracle(&more, 21, 8.0, 12, 3, -1e9, 1e9);
        assert!((t - 10.0732).abs() < 1e-4, "{t}");
    }
}
