//! The DP value function of the lateral maneuver automaton against the
//! Dubins oracle (DESIGN.md section 4).
//!
//! With instantaneous trim switches the lateral automaton (50 ft/s, turn
//! rates +20, 0, -20 deg/s) is a Dubins car of radius `R = 143.24 ft`, so
//! the minimum time to reach the goal pose *exactly* is the Dubins shortest
//! path over `V`, `T`. The DP's goal is a ball (50 ft, 10 deg, in the
//! straight trim), reached at the end of a one-second coasting step, so its
//! exact value `T_ball` (sampled below, over goal poses in the ball) is at
//! most `T`: the value function may be below `T`, but not below `T_ball`
//! beyond interpolation, and it sits above both by the discretisation error.
//!
//! The state is the vehicle pose relative to the goal pose in the goal frame
//! (`MaProblem`): the goal pose is the origin with heading 0, and the trim
//! does not matter (switches are free, so the three trims' values agree).
//!
//! Measured on this grid (49 x 49 x 36: 50 ft, 10 deg; coast 1 s = one
//! cell, as in the example grid; 300 random off-grid states in the domain
//! less a loop's room, 40 sweeps to 1e-6): relative error `(J - T) / T`
//! over the 157 states at least 4R from the goal: median +6.2 %, p90
//! +16.4 %, range -7.0 % .. +20.8 % (`J - T` from -0.85 s to +4.6 s); the
//! thesis's nominal times sit 5-7 % above Dubins. `J - T_ball` over the 218
//! states at least 3R from the goal: min +0.15 s, median +3.2 s. Closer to
//! the goal the time-to-go jumps at the ball's boundary (just behind the
//! goal one must loop around), and interpolating across the jump lets some
//! nodes within 3R of the goal read values up to 13 s too low (122 of the
//! 15,141 nodes within 4R are more than 1 s below `T_ball`, none beyond
//! 3R): discretisation of the goal set, not the solver, so the lower bound
//! is checked from 3R out. Halving the spacing and the coasting step
//! (97 x 97 x 36, coast 0.5 s) brings the error to median -0.3 %, p90
//! +4.6 % (`J - T` from -0.93 s to +1.7 s).

use dp::{InfinityRule, Silent, Solver, SolverSettings, Termination};
use grid::{Axis, Grid};
use guidance::{CoastRule, Goal, MaProblem};
use vfguide_models::dubins::{min_time, Pose};

fn xorshift(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

const V: f64 = 50.0;
const RATE: f64 = 20.0;
const TOL_FT: f64 = 50.0;
const TOL_DEG: f64 = 10.0;

/// Minimum time from `s` into the goal ball, sampled over goal poses in the
/// ball (radii every 10 ft, bearings every 10 deg, headings every 2 deg): an
/// upper bound of the exact ball time, close to it.
fn ball_time(s: Pose) -> f64 {
    let mut best = f64::INFINITY;
    for i in 0..=5 {
        let rho = TOL_FT * i as f64 / 5.0;
        for j in 0..if i == 0 { 1 } else { 36 } {
            let (sn, cs) = (j as f64 * 10.0).to_radians().sin_cos();
            for k in -5..=5 {
                let g = Pose::new(rho * cs, rho * sn, k as f64 * TOL_DEG / 5.0);
                best = best.min(min_time(s, g, V, RATE));
            }
        }
    }
    best
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

#[test]
fn lateral_value_function_matches_dubins_time() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/automata/lateral-nominal.toml");
    let text = std::fs::read_to_string(path).unwrap();
    let a = automaton::parse_spec(&text, path).unwrap();
    let goal_trim = a.trim_index(2).unwrap();
    assert!(a.trims().iter().all(|t| t.velocity == V && (t.turn_rate_deg_s.abs() == RATE || t.turn_rate_deg_s == 0.0)));
    let half = 1200.0;
    let grid = Grid::new(vec![
        Axis::uniform(-half, half, 49).unwrap(),
        Axis::uniform(-half, half, 49).unwrap(),
        Axis::periodic(0.0, 360.0, 36).unwrap(),
    ])
    .unwrap();
    let goal = Goal { trims: vec![goal_trim], position_tolerance: TOL_FT, heading_tolerance_deg: TOL_DEG };
    let problem = MaProblem::new(&a, &grid, goal, CoastRule::Fixed(1.0), TOL_FT);
    let settings = SolverSettings {
        tolerance: 1e-6,
        infinity: InfinityRule::Renormalize { min_weight: 1e-6 },
        ..Default::default()
    };
    let sol = Solver::new(settings).unwrap().solve(&problem, &mut Silent).unwrap();
    assert_eq!(sol.termination, Termination::Converged, "{} sweeps, residual {}", sol.iterations, sol.residual);
    assert!(sol.iterations <= 80, "{} sweeps", sol.iterations);
    // free switches: the trims' values agree
    let n = grid.len();
    for node in 0..n {
        let j = sol.values.at(goal_trim, node);
        for q in 0..3 {
            assert_eq!(sol.values.at(q, node), j, "node {node} trim {q}");
        }
    }

    let r = V / RATE.to_radians();
    let goal_pose = Pose::new(0.0, 0.0, 0.0);
    let inner = half - 3.0 * r; // room for a loop inside the domain
    let mut rng = 0x9E3779B97F4A7C15u64;
    let (mut rel, mut over, mut over_ball) = (Vec::new(), Vec::new(), Vec::new());
    let mut near_low = 0;
    for _ in 0..300 {
        let s = Pose::new(
            inner * (2.0 * xorshift(&mut rng) - 1.0),
            inner * (2.0 * xorshift(&mut rng) - 1.0),
            360.0 * xorshift(&mut rng),
        );
        let q = (xorshift(&mut rng) * 3.0) as usize;
        let j = sol.values.interpolate(q, &[s.x, s.y, s.psi_deg]);
        assert!(j.is_finite(), "{s:?}: J = {j}");
        let t = min_time(s, goal_pose, V, RATE);
        let tb = ball_time(s);
        assert!(tb <= t + 1e-9);
        // above the exact-pose time by a bounded discretisation error
        assert!(j - t < 0.3 * t + 2.0, "{s:?}: J {j} vs Dubins {t}");
        let dist = s.x.hypot(s.y);
        if dist >= 3.0 * r {
            // never below the ball time beyond interpolation
            assert!(j > tb - 0.5, "{s:?}: J {j} below the ball time {tb}");
            over_ball.push(j - tb);
        } else if j < tb - 1.0 {
            near_low += 1;
        }
        if dist >= 4.0 * r {
            // far from the goal the ball's slack is about (50 ft + R x 10 deg) / V = 1.5 s
            assert!(j > t - 1.5, "{s:?}: J {j} vs Dubins {t}");
            rel.push((j - t) / t);
            over.push(j - t);
        }
    }
    for v in [&mut rel, &mut over, &mut over_ball] {
        v.sort_by(f64::total_cmp);
    }
    let (median, p90) = (percentile(&rel, 0.5), percentile(&rel, 0.9));
    eprintln!(
        "{} sweeps, {:?}; (J - T) / T over {} states >= 4R: median {median:.4}, p90 {p90:.4}, range {:.4} .. {:.4} \
         (J - T {:.3} .. {:.3} s); J - T_ball over {} states >= 3R: min {:.3}, median {:.3} s; \
         {near_low} states within 3R more than 1 s below T_ball",
        sol.iterations,
        sol.wall,
        rel.len(),
        rel[0],
        rel[rel.len() - 1],
        over[0],
        over[over.len() - 1],
        over_ball.len(),
        over_ball[0],
        percentile(&over_ball, 0.5),
    );
    assert!(rel.len() >= 100 && over_ball.len() >= 150);
    assert!(median > 0.0 && median < 0.1, "median relative error {median}");
    assert!(p90 < 0.22, "p90 relative error {p90}");
}
