//! The DP value function of the MA double integrator against the exact
//! enumeration oracle (DESIGN.md section 4).

use dp::{Silent, Solver, SolverSettings};
use grid::{Axis, Grid};
use guidance::{CoastRule, Goal, MaProblem};
use vfguide_models::di::{ma_automaton, ma_oracle, TABLE_A1_VELOCITIES};

fn xorshift(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn ma_value_function_matches_exact_oracle() {
    let a = ma_automaton("A.1", &TABLE_A1_VELOCITIES, -1.0, 1.0).unwrap();
    let goal_trim = a.trim_index(12).unwrap();
    // the case study's settings (docs/CASESTUDIES.md)
    let grid = Grid::new(vec![Axis::uniform(-20.0, 20.0, 4001).unwrap()]).unwrap();
    let goal = Goal { trims: vec![goal_trim], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    let problem = MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 0.0);
    let infinity = dp::InfinityRule::Renormalize { min_weight: 1e-6 };
    let sol = Solver::new(SolverSettings { infinity, tolerance: 1e-7, ..Default::default() })
        .unwrap()
        .solve(&problem, &mut Silent)
        .unwrap();
    assert_eq!(sol.termination, dp::Termination::Converged);
    let mut rng = 0x9E3779B97F4A7C15u64;
    let mut rel = Vec::new();
    let mut finiteness_mismatch = 0;
    let mut compared = 0;
    while compared < 300 {
        let q = (xorshift(&mut rng) * a.n_trims() as f64) as usize;
        let x = -15.0 + 30.0 * xorshift(&mut rng);
        let (exact, inside) = ma_oracle(&a, q, x, goal_trim, 3, -20.0, 20.0);
        if !inside {
            continue;
        }
        compared += 1;
        let j = sol.values.interpolate(q, &[x]);
        if j.is_finite() != exact.is_finite() {
            finiteness_mismatch += 1;
            continue;
        }
        if exact.is_finite() && exact > 0.0 {
            rel.push((j - exact).abs() / exact);
        }
    }
    rel.sort_by(f64::total_cmp);
    let median = rel[rel.len() / 2];
    let p90 = rel[rel.len() * 9 / 10];
    eprintln!("iterations {} wall {:?}; median rel err {median:.2e}, p90 {p90:.2e}, max {:.2e}, finiteness mismatches {finiteness_mismatch}", sol.iterations, sol.wall, rel[rel.len() - 1]);
    assert!(median < 0.01, "median relative error {median}");
    assert_eq!(finiteness_mismatch, 0);
}
