//! Case Study II (thesis 3.3): maneuver automata in the vertical plane, and
//! an exact oracle for their minimum cost.
//!
//! In the vertical plane a trim `q` coasts along the constant velocity
//! `w_q = v_q (cos gamma_q, sin gamma_q)` (ft/s) and a maneuver `p` moves the
//! vehicle by its displacement `d_p` (ft). For a fixed sequence of trims and
//! maneuvers the only free choices are the coasting times `tau_i >= 0`, and the
//! vehicle state after the sequence is affine in them:
//! `s_f = s_0 + sum_p d_p + sum_i tau_i w_i`. Minimising
//! `sum_p g_p + sum_i c_i tau_i` subject to `|s_f| <= r` (the goal ball) is a
//! small second-order cone programme, solved exactly with Clarabel.
//! Enumerating every sequence of at most `max_maneuvers` maneuvers that ends
//! in the goal trim gives the exact optimum of the automaton (in free space:
//! a grid's domain bounds are not modelled) -- the reference the value
//! function and the guidance runs are compared with.

use automaton::{Automaton, Kinematics};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

/// The optimum found by [`ma_oracle`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneOptimum {
    /// Minimum cost (for minimum-time automata: seconds).
    pub cost: f64,
    /// Trim indices of the optimal sequence, start to goal trim.
    pub trims: Vec<usize>,
    /// Coasting time in each of them, s.
    pub coast_s: Vec<f64>,
}

/// Exact minimum cost of a vertical-plane automaton from trim `start` at
/// state `s0 = (dx, dz)` (vehicle minus goal, ft) to the goal set (trim
/// `goal`, `|s| <= radius`), over sequences of at most `max_maneuvers`
/// maneuvers. `None` if no such sequence reaches the goal set.
///
/// Sequences are searched depth first and pruned by the cost of their
/// maneuvers alone, so the search is exact for the given depth.
///
/// # Panics
/// If the automaton is not in the vertical plane or an index is out of range.
pub fn ma_oracle(
    a: &Automaton,
    start: usize,
    s0: [f64; 2],
    goal: usize,
    radius: f64,
    max_maneuvers: usize,
) -> Option<PlaneOptimum> {
    assert_eq!(a.kinematics(), Kinematics::VerticalPlane, "ma_oracle is for vertical-plane automata");
    assert!(start < a.n_trims() && goal < a.n_trims());
    let mut best: Option<PlaneOptimum> = None;
    let mut path = vec![start];
    search(a, s0, goal, radius.max(0.0), max_maneuvers, &mut path, 0.0, [0.0, 0.0], &mut best);
    best
}

#[allow(clippy::too_many_arguments)]
fn search(
    a: &Automaton,
    s0: [f64; 2],
    goal: usize,
    radius: f64,
    depth_left: usize,
    path: &mut Vec<usize>,
    maneuver_cost: f64,
    displacement: [f64; 2],
    best: &mut Option<PlaneOptimum>,
) {
    if best.as_ref().is_some_and(|b| maneuver_cost >= b.cost) {
        return;
    }
    let last = *path.last().expect("non-empty");
    if last == goal {
        let q = [s0[0] + displacement[0], s0[1] + displacement[1]];
        if let Some((coast_cost, taus)) = coast(a, path, q, radius) {
            let cost = maneuver_cost + coast_cost;
            if best.as_ref().is_none_or(|b| cost < b.cost) {
                *best = Some(PlaneOptimum { cost, trims: path.clone(), coast_s: taus });
            }
        }
    }
    if depth_left == 0 {
        return;
    }
    for &k in a.maneuvers_from(last) {
        let m = &a.maneuvers()[k];
        let to = a.target_index(k);
        path.push(to);
        let d = [displacement[0] + m.displacement[0], displacement[1] + m.displacement[1]];
        search(a, s0, goal, radius, depth_left - 1, path, maneuver_cost + m.cost, d, best);
        path.pop();
    }
}

/// Best coasting for a fixed trim sequence: `min sum_i c_i tau_i` subject to
/// `tau >= 0`, `|q + sum_i tau_i w_i| <= radius`.
fn coast(a: &Automaton, path: &[usize], q: [f64; 2], radius: f64) -> Option<(f64, Vec<f64>)> {
    let k = path.len();
    let trims = a.trims();
    let w: Vec<[f64; 2]> = path
        .iter()
        .map(|&i| {
            let t = &trims[i];
            let g = t.flight_path_deg.to_radians();
            [t.velocity * g.cos(), t.velocity * g.sin()]
        })
        .collect();
    let c: Vec<f64> = path.iter().map(|&i| trims[i].coast_cost_rate).collect();
    // Clarabel: min c'x s.t. A x + s = b, s in K.
    // Rows 0..k: -tau + s = 0, s >= 0. Rows k..k+3: s = (r, q + W tau) in SOC(3).
    let (mut rows, mut cols, mut vals) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..k {
        rows.push(i);
        cols.push(i);
        vals.push(-1.0);
    }
    for (i, wi) in w.iter().enumerate() {
        for (d, &wd) in wi.iter().enumerate() {
            if wd != 0.0 {
                rows.push(k + 1 + d);
                cols.push(i);
                vals.push(-wd);
            }
        }
    }
    let a_mat = CscMatrix::new_from_triplets(k + 3, k, rows, cols, vals);
    let mut b = vec![0.0; k + 3];
    b[k] = radius;
    b[k + 1] = q[0];
    b[k + 2] = q[1];
    let p_mat = CscMatrix::<f64>::zeros((k, k));
    let cones = [SupportedConeT::NonnegativeConeT(k), SupportedConeT::SecondOrderConeT(3)];
    let settings = DefaultSettingsBuilder::default().verbose(false).build().ok()?;
    let mut solver = DefaultSolver::new(&p_mat, &c, &a_mat, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        _ => return None,
    }
    let taus: Vec<f64> = solver.solution.x.iter().map(|t| t.max(0.0)).collect();
    // Verify (the interior-point solution is feasible to solver tolerance).
    let f = [
        q[0] + taus.iter().zip(&w).map(|(t, w)| t * w[0]).sum::<f64>(),
        q[1] + taus.iter().zip(&w).map(|(t, w)| t * w[1]).sum::<f64>(),
    ];
    if f[0].hypot(f[1]) > radius + 1e-6 * (1.0 + radius) {
        return None;
    }
    Some((taus.iter().zip(&c).map(|(t, c)| t * c).sum(), taus))
}

#[cfg(test)]
mod tests {
    use super::*;
    use automaton::{Maneuver, Trim};

    fn trim(id: u32, v: f64, gamma: f64) -> Trim {
        Trim { flight_path_deg: gamma, ..Trim::new(id, v) }
    }

    fn maneuver(from: u32, to: u32, t: f64, d: [f64; 2]) -> Maneuver {
        Maneuver { from, to, duration_s: t, cost: t, displacement: d.to_vec(), heading_change_deg: 0.0, derived: false }
    }

    /// Level 100 ft/s and a 45-degree climb at 100 sqrt(2) ft/s (1 s maneuvers of 50 ft forward).
    fn two_trims() -> Automaton {
        Automaton::new(
            "t",
            Kinematics::VerticalPlane,
            None,
            vec![trim(1, 100.0, 0.0), trim(2, 100.0 * 2f64.sqrt(), 45.0)],
            vec![maneuver(1, 2, 1.0, [50.0, 0.0]), maneuver(2, 1, 1.0, [50.0, 0.0])],
        )
        .unwrap()
    }

    #[test]
    fn straight_coast_is_distance_over_speed() {
        let a = two_trims();
        let o = ma_oracle(&a, 0, [-1000.0, 0.0], 0, 0.0, 3).unwrap();
        assert!((o.cost - 10.0).abs() < 1e-6, "{o:?}");
        assert_eq!(o.trims, vec![0]);
        // Within a 100 ft ball: 9 s.
        let o = ma_oracle(&a, 0, [-1000.0, 0.0], 0, 100.0, 3).unwrap();
        assert!((o.cost - 9.0).abs() < 1e-5, "{o:?}");
    }

    #[test]
    fn climb_then_level() {
        // 1000 ft ahead, 300 ft up: 1 -> 2 (1 s, 50 ft), climb 3 s (300 ft forward, 300 up),
        // 2 -> 1 (1 s, 50 ft), level for the remaining 600 ft (6 s): 11 s in all.
        let a = two_trims();
        let o = ma_oracle(&a, 0, [-1000.0, -300.0], 0, 0.0, 3).unwrap();
        assert!((o.cost - 11.0).abs() < 1e-5, "{o:?}");
        assert_eq!(o.trims, vec![0, 1, 0]);
        // Below the start and no way down: unreachable.
        assert!(ma_oracle(&a, 0, [-1000.0, 300.0], 0, 0.0, 4).is_none());
        // Depth 0 cannot climb.
        assert!(ma_oracle(&a, 0, [-1000.0, -300.0], 0, 0.0, 0).is_none());
    }
}
