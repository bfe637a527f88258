//! Causal reads (`guidance::Reads::Causal`) against blend reads on a small-goal Dubins problem,
//! with the exact Dubins time as the reference.
//!
//! The lateral automaton (`fixtures/automata/lateral-nominal.toml`, a Dubins car of R = 143.24
//! ft at 50 ft/s) to a goal small against R (10 ft / 2.5 deg), as the coordination study's
//! LOCAAS problem is (60 ft / 2.5 deg against R = 1700 ft): x and y geometric about the goal (5
//! ft x1.1 up to 30 ft cells, out to +-600 ft), 72 headings, geometric coasting steps with goal
//! capture, strict reads. Queries: random poses 2R to 4R from the goal, any heading.
//!
//! What causal reads are for: with blend reads, a node behind the edge of the set of poses with
//! a direct path reads a blend of both sides of the jump in the value, and the next nodes read
//! that node, so values far below the exact time are carried out along the paths. The test
//! counts the queries read more than 2 s (40 % of a turn) below the exact time to the goal set
//! under each rule, and checks the causal table is nowhere below the blend one (its update is
//! never below the blend update, and both descend onto their fixed points from `inf`).

use dp::{InfinityRule, Silent, Solver, SolverSettings, Termination};
use grid::{Axis, Grid, ValueTable};
use guidance::{plane, CoastRule, Goal, MaProblem, Reads};
use vfguide_models::dubins::{min_time, Pose};

const V: f64 = 50.0;
const RATE: f64 = 20.0;
const GOAL_FT: f64 = 10.0;
const GOAL_DEG: f64 = 2.5;

fn xorshift(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

/// Exact time from `s` to the goal set: the least Dubins time to a ring of goal poses (the
/// disc's edge and centre, the heading window's ends and middle).
fn exact_to_set(s: &[f64; 3]) -> f64 {
    let from = Pose::new(s[0], s[1], s[2]);
    let mut best = f64::INFINITY;
    for k in 0..=12 {
        let (r, a) = if k == 12 { (0.0, 0.0) } else { (GOAL_FT, (k as f64 * 30.0).to_radians()) };
        for h in [-GOAL_DEG, 0.0, GOAL_DEG] {
            best = best.min(min_time(from, Pose::new(r * a.cos(), r * a.sin(), h), V, RATE));
        }
    }
    best
}

fn solve(reads: Reads) -> (ValueTable, usize) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/automata/lateral-nominal.toml");
    let a = automaton::parse_spec(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let straight = a.trim_index(2).unwrap();
    let ax = || Axis::geometric_capped(0.0, 5.0, 1.1, 30.0, 600.0).unwrap();
    let grid = Grid::new(vec![ax(), ax(), Axis::periodic(0.0, 360.0, 72).unwrap()]).unwrap();
    let goal = Goal { trims: vec![straight], position_tolerance: GOAL_FT, heading_tolerance_deg: GOAL_DEG };
    let coast = CoastRule::Geometric { min_s: 1.25 / RATE, max_s: 100.0, ratio: 2.0 };
    let p = MaProblem::new(&a, &grid, goal, coast, GOAL_FT).with_reads(reads);
    let settings =
        SolverSettings { tolerance: 1e-6, max_iterations: 2000, parallel: true, infinity: InfinityRule::Strict };
    let sol = plane::solve(&p, &Solver::new(settings).unwrap(), &mut Silent).unwrap();
    assert_eq!(sol.termination, Termination::Converged, "{reads:?}");
    (sol.values, straight)
}

#[test]
fn causal_reads_stop_the_blend_across_a_jump_from_spreading() {
    let (blend, q) = solve(Reads::Blend);
    let (causal, _) = solve(Reads::Causal);
    let below = blend.values().iter().zip(causal.values()).filter(|(b, c)| **c < **b - 1e-9).count();
    assert_eq!(below, 0, "causal values below blend ones");
    let above = blend.values().iter().zip(causal.values()).filter(|(b, c)| **c > **b + 1e-3).count();
    assert!(above > 0, "causal reads changed nothing");

    let r = V / RATE.to_radians();
    let mut rng = 0x0CA5_7A1D_2026_1224u64;
    let (mut n, mut low_blend, mut low_causal, mut high_blend, mut high_causal) = (0, 0, 0, 0, 0);
    while n < 2000 {
        let d = r * (2.0 + 2.0 * xorshift(&mut rng));
        let a = std::f64::consts::TAU * xorshift(&mut rng);
        let s = [d * a.cos(), d * a.sin(), 360.0 * xorshift(&mut rng)];
        let t = exact_to_set(&s);
        let read = |vf: &ValueTable| guidance::view::read(vf, InfinityRule::Strict, q, &s);
        let (b, c) = (read(&blend), read(&causal));
        n += 1;
        low_blend += usize::from(b < t - 2.0);
        low_causal += usize::from(c < t - 2.0);
        high_blend += usize::from(b > t + 2.0);
        high_causal += usize::from(c > t + 2.0);
    }
    // the price, not checked: causal reads read a loop within about a cell of the jump on the
    // side with a direct path (measured on 2026-12-24, nineteenth session, with the high-side
    // read of straddling cells: 139 of 2000 more than 2 s above, blend 5; 99 with the
    // largest-corner floor alone)
    eprintln!(
        "of {n} queries, more than 2 s below the exact time to the goal set: blend {low_blend}, causal \
         {low_causal}; more than 2 s above: blend {high_blend}, causal {high_causal}"
    );
    assert!(low_blend >= 20, "the problem shows the blend's error: {low_blend} of {n}");
    assert!(low_causal * 4 <= low_blend, "causal {low_causal} vs blend {low_blend} of {n}");
}
