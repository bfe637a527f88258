//! Coordination queries with sensor geometry (`guidance::coord::best_approach`, thesis 4.5.1)
//! on a solved value function against brute force: the exact Dubins time from the vehicle to
//! every candidate goal pose (computed in the world frame, no goal-frame transform), minimised.
//!
//! Value function: the lateral automaton (`fixtures/automata/lateral-nominal.toml`, a Dubins
//! car of R = 143.24 ft at 50 ft/s) solved with the lateral study's machinery on a small grid
//! (x, y geometric about the goal: 10 ft x1.2 up to 60 ft cells, out to +-1500 ft; 72
//! headings; geometric coasting steps with goal capture; 20 ft / 5 deg goal; strict reads).
//! Queries: 40 random vehicle poses 3R to 1000 ft from a target with a random heading; the
//! classify geometry (four cardinal cones +- 10 deg, 5 headings each, standoffs 50, 100, 150 ft).
//! The same sweep on flown costs (`best_flown_approach`: the guidance law flown to each
//! candidate) is checked against the same brute force, and against the flight to the lookup's
//! best candidate; on hybrid costs (`best_hybrid_approach`: lookups, flights where a cell
//! straddles a jump) against the same brute force and the least hybrid cost of every candidate.

use dp::{InfinityRule, Silent, Solver, SolverSettings, Termination};
use grid::{Axis, Grid};
use guidance::coord::{
    approach_pose, best_approach, best_flown_approach, best_hybrid_approach, flown_cost, hybrid_cost, relative,
    ApproachSet, JumpTest, RestBound,
};
use guidance::law::Reader;
use guidance::{plane, CoastRule, Goal, MaProblem};
use vfguide_models::dubins::{min_time, Pose};

const V: f64 = 50.0;
const RATE: f64 = 20.0;
/// Tolerance of a query, s: about the size of the goal set (20 ft at 50 ft/s is 0.4 s; 5 deg of
/// heading at 20 deg/s is 0.25 s) plus interpolation (measured: -0.40 to +0.19 s).
const TOL_S: f64 = 0.6;
/// How far a flight may arrive before the exact time to the goal *pose*, s: it stops at the goal
/// set, 20 ft (0.4 s at 50 ft/s) and 5 deg (0.25 s of turn) from the pose.
const SET_OFFSET_S: f64 = 0.65;

fn xorshift(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 53) as f64
}

fn exact(from: [f64; 3], to: [f64; 3]) -> f64 {
    min_time(Pose::new(from[0], from[1], from[2]), Pose::new(to[0], to[1], to[2]), V, RATE)
}

#[test]
fn sensor_geometry_queries_match_brute_force_dubins() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/automata/lateral-nominal.toml");
    let a = automaton::parse_spec(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let straight = a.trim_index(2).unwrap();
    let ax = || Axis::geometric_capped(0.0, 10.0, 1.2, 60.0, 1500.0).unwrap();
    let grid = Grid::new(vec![ax(), ax(), Axis::periodic(0.0, 360.0, 72).unwrap()]).unwrap();
    let goal = Goal { trims: vec![straight], position_tolerance: 20.0, heading_tolerance_deg: 5.0 };
    let coast = CoastRule::Geometric { min_s: 0.25, max_s: 100.0, ratio: 2.0 };
    let p = MaProblem::new(&a, &grid, goal, coast, 20.0);
    let solver = Solver::new(SolverSettings {
        tolerance: 1e-6,
        max_iterations: 2000,
        parallel: true,
        infinity: InfinityRule::Strict,
    })
    .unwrap();
    let sol = plane::solve(&p, &solver, &mut Silent).unwrap();
    assert_eq!(sol.termination, Termination::Converged);
    let vf = |s: &[f64; 3]| guidance::view::read(&sol.values, InfinityRule::Strict, straight, s);

    let r = V / RATE.to_radians();
    let set = ApproachSet::cardinal(10.0, 5, vec![50.0, 100.0, 150.0]);
    let mut rng = 0xC0FF_EE00_1234_5678u64;
    let mut errs = Vec::new();
    let mut flown_errs = Vec::new();
    let reader = Reader { table: &sol.values, rule: InfinityRule::Strict };
    let jumps = JumpTest::of(&p);
    let (mut hybrid_errs, mut straddle_count, mut hybrid_flights) = (Vec::new(), 0, 0);
    let mut n = 0;
    while n < 40 {
        let target = [
            200.0 * (2.0 * xorshift(&mut rng) - 1.0),
            200.0 * (2.0 * xorshift(&mut rng) - 1.0),
            360.0 * xorshift(&mut rng),
        ];
        let (d, b) = (3.0 * r + (1000.0 - 3.0 * r) * xorshift(&mut rng), 360.0 * xorshift(&mut rng));
        let (sb, cb) = b.to_radians().sin_cos();
        let vehicle = [target[0] + d * cb, target[1] + d * sb, 360.0 * xorshift(&mut rng)];
        n += 1;
        // brute force in the world frame
        let (mut want, mut arg) = (f64::INFINITY, (0.0, 0.0));
        for (h, s) in set.candidates() {
            let t = exact(vehicle, approach_pose([target[0], target[1]], target[2] + h, s));
            if t < want {
                (want, arg) = (t, (h, s));
            }
        }
        // the sweep on exact costs (read in the goal frame) is the brute force
        let e = best_approach(|s| exact(*s, [0.0, 0.0, 0.0]), vehicle, target, &set).unwrap();
        assert!((e.cost - want).abs() < 1e-9, "{vehicle:?} -> {target:?}: {} vs {want}", e.cost);
        assert_eq!((e.relative_heading_deg, e.standoff_ft), arg);
        // the sweep on the value function: the least lookup, reported with its geometry
        let got = best_approach(vf, vehicle, target, &set).expect("inside the grid");
        assert_eq!(got.lookups, set.len());
        assert_eq!(got.relative, relative(vehicle, got.goal));
        assert_eq!(got.cost, vf(&got.relative));
        assert!(set.candidates().any(|c| c == (got.relative_heading_deg, got.standoff_ft)));
        // and close to the exact optimum over the same samples
        assert!((got.cost - want).abs() <= TOL_S, "{vehicle:?} -> {target:?}: value {} vs exact {want}", got.cost);
        errs.push(got.cost - want);
        // flown: the least flight over the same candidates, no faster than the goal set allows,
        // no slower than the lookup's tolerance, and no slower than flying to the lookup's choice
        let f = best_flown_approach(&p, &reader, straight, vehicle, target, &set).expect("a flight arrives");
        assert!(set.candidates().any(|c| c == (f.relative_heading_deg, f.standoff_ft)));
        assert_eq!(f.relative, relative(vehicle, f.goal));
        assert_eq!(Some(f.cost), flown_cost(&p, &reader, straight, &f.relative, f64::INFINITY));
        assert!(
            f.cost >= want - SET_OFFSET_S && f.cost <= want + TOL_S,
            "{vehicle:?} -> {target:?}: flown {} vs exact {want}",
            f.cost
        );
        let to_lookup_choice = flown_cost(&p, &reader, straight, &got.relative, f64::INFINITY).unwrap_or(f64::INFINITY);
        assert!(f.cost <= to_lookup_choice, "{vehicle:?} -> {target:?}: {} vs {to_lookup_choice}", f.cost);
        flown_errs.push(f.cost - want);
        // hybrid: the lookup where the cell is smooth, the flight where it straddles a jump; the
        // sweep (which skips the flights that cannot win) finds the least hybrid cost over
        // every candidate, and reports the cost of its own candidate
        let h = best_hybrid_approach(&p, &reader, &jumps, straight, vehicle, target, &set).expect("finite");
        let brute = set
            .candidates()
            .filter_map(|(hd, sd)| {
                let s = relative(vehicle, approach_pose([target[0], target[1]], target[2] + hd, sd));
                hybrid_cost(&p, &reader, &jumps, straight, &s, f64::INFINITY)
            })
            .fold(f64::INFINITY, f64::min);
        assert_eq!(h.cost, brute, "{vehicle:?} -> {target:?}: hybrid sweep against every candidate");
        assert_eq!(Some(h.cost), hybrid_cost(&p, &reader, &jumps, straight, &h.relative, f64::INFINITY));
        assert!((h.cost - want).abs() <= TOL_S, "{vehicle:?} -> {target:?}: hybrid {} vs exact {want}", h.cost);
        let straddling = set.candidates().filter(|&(hd, sd)| {
            let s = relative(vehicle, approach_pose([target[0], target[1]], target[2] + hd, sd));
            jumps.judge(&p, &reader, straight, &s).distrusted
        });
        straddle_count += straddling.count();
        hybrid_flights += h.flights;
        hybrid_errs.push(h.cost - want);
    }
    // the test exercises both branches: some candidates are distrusted and some are flown
    assert!(straddle_count > 0 && hybrid_flights > 0, "{straddle_count} distrusted, {hybrid_flights} flown");
    hybrid_errs.sort_by(f64::total_cmp);
    eprintln!(
        "hybrid minus brute-force exact: min {:.3} s, median {:.3} s, max {:.3} s; {straddle_count} of {} candidates \
         near a jump, {hybrid_flights} flown",
        hybrid_errs[0],
        hybrid_errs[hybrid_errs.len() / 2],
        hybrid_errs[hybrid_errs.len() - 1],
        40 * set.len()
    );
    flown_errs.sort_by(f64::total_cmp);
    errs.sort_by(f64::total_cmp);
    eprintln!(
        "{} sweeps, {:?}; value minus brute-force exact over {} queries: min {:.3} s, median {:.3} s, max {:.3} s",
        sol.iterations,
        sol.wall,
        errs.len(),
        errs[0],
        errs[errs.len() / 2],
        errs[errs.len() - 1]
    );
    eprintln!(
        "flown minus brute-force exact: min {:.3} s, median {:.3} s, max {:.3} s",
        flown_errs[0],
        flown_errs[flown_errs.len() / 2],
        flown_errs[flown_errs.len() - 1]
    );
}

/// A flight's ceiling: below its cost the flight is cut short (`None`), above it the cost is
/// the same as without one; and a flight that cannot arrive (outside the grid) is `None`.
#[test]
fn flown_cost_respects_its_ceiling() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/automata/lateral-nominal.toml");
    let a = automaton::parse_spec(&std::fs::read_to_string(path).unwrap(), path).unwrap();
    let straight = a.trim_index(2).unwrap();
    let ax = || Axis::geometric_capped(0.0, 10.0, 1.3, 100.0, 800.0).unwrap();
    let grid = Grid::new(vec![ax(), ax(), Axis::periodic(0.0, 360.0, 36).unwrap()]).unwrap();
    let goal = Goal { trims: vec![straight], position_tolerance: 20.0, heading_tolerance_deg: 10.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::Geometric { min_s: 0.5, max_s: 100.0, ratio: 2.0 }, 20.0);
    let settings =
        SolverSettings { tolerance: 1e-4, max_iterations: 500, parallel: false, infinity: InfinityRule::Strict };
    let sol = plane::solve(&p, &Solver::new(settings).unwrap(), &mut Silent).unwrap();
    let reader = Reader { table: &sol.values, rule: InfinityRule::Strict };
    let pose = [-600.0, 250.0, 120.0];
    let c = flown_cost(&p, &reader, straight, &pose, f64::INFINITY).expect("arrives");
    // at least the straight line to the goal disc
    assert!(c >= (pose[0].hypot(pose[1]) - 20.0) / V, "{c}");
    assert_eq!(flown_cost(&p, &reader, straight, &pose, c + 1e-9), Some(c));
    assert_eq!(flown_cost(&p, &reader, straight, &pose, c), None);
    assert_eq!(flown_cost(&p, &reader, straight, &pose, 0.5 * c), None);
    assert_eq!(flown_cost(&p, &reader, straight, &[5000.0, 0.0, 0.0], f64::INFINITY), None);

    // the bound of the rest: 50 ft/s, 20 deg/s, 1 s a second; distance or turn, the larger
    let b = RestBound::of(&p);
    assert!((b.at(&pose) - (650.0 - 20.0) / 50.0).abs() < 1e-9, "{b:?}");
    assert!((b.at(&[-30.0, 0.0, 180.0]) - (180.0 - 10.0) / 20.0).abs() < 1e-9, "{b:?}");
    assert!((b.at(&[-30.0, 0.0, -90.0]) - (90.0 - 10.0) / 20.0).abs() < 1e-9, "{b:?}");
    assert_eq!(b.at(&[5.0, 5.0, 355.0]), 0.0);
    // never above the exact time to the pose, nor above a flight
    let mut rng = 0x0BAD_5EED_u64;
    for _ in 0..500 {
        let s = [1600.0 * xorshift(&mut rng) - 800.0, 1600.0 * xorshift(&mut rng) - 800.0, 360.0 * xorshift(&mut rng)];
        let t = exact(s, [0.0, 0.0, 0.0]);
        assert!(b.at(&s) <= t + 1e-9, "{s:?}: bound {} above the exact {t}", b.at(&s));
        if let Some(f) = flown_cost(&p, &reader, straight, &s, f64::INFINITY) {
            assert!(b.at(&s) <= f + 1e-9, "{s:?}: bound {} above the flight {f}", b.at(&s));
        }
    }
}
