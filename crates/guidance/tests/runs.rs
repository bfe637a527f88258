//! Guided runs always end: goal reached, no solution, or time limit
//! (DESIGN.md section 3), and reconfigured automata read the nominal value
//! function through trims matched by their parameters.

use automaton::{Automaton, Kinematics, ManeuverModel, Trim};
use dp::{InfinityRule, Silent, Solver, SolverSettings};
use grid::{Axis, Grid, ValueTable};
use vfguide_guidance::law::{decide, simulate, SimSettings};
use vfguide_guidance::{CoastRule, Goal, MaProblem, ModeMap, Outcome, ValueView, COAST};

fn line(velocities: &[f64], amin: f64, amax: f64) -> Automaton {
    let trims: Vec<Trim> = velocities.iter().enumerate().map(|(i, &v)| Trim::new(i as u32 + 1, v)).collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min: amin, accel_max: amax };
    Automaton::fully_connected("test", Kinematics::Line, model, trims).unwrap()
}

fn goal(a: &Automaton, tol: f64) -> Goal {
    let zero = a.trims().iter().position(|t| t.velocity == 0.0).unwrap();
    Goal { trims: vec![zero], position_tolerance: tol, heading_tolerance_deg: 0.0 }
}

fn solve(a: &Automaton, grid: &Grid) -> ValueTable {
    let p = MaProblem::new(a, grid, goal(a, 0.0), CoastRule::ToNextNode, 0.0);
    let s = SolverSettings { infinity: InfinityRule::Renormalize { min_weight: 1e-6 }, ..Default::default() };
    Solver::new(s).unwrap().solve(&p, &mut Silent).unwrap().values
}

#[test]
fn nominal_run_reaches_the_goal_at_the_exact_time() {
    let a = line(&[-2.0, -1.0, 0.0, 1.0, 2.0], -1.0, 1.0);
    let grid = Grid::new(vec![Axis::uniform(-10.0, 10.0, 2001).unwrap()]).unwrap();
    let vf = solve(&a, &grid);
    let g = goal(&a, 0.01);
    let p = MaProblem::new(&a, &grid, g.clone(), CoastRule::Fixed(0.001), 0.0);
    // from x = 4 at rest: accelerate to -2 (2 s, 2 ft), coast 0 ft... exact:
    // best is a triangle/trapezoid; compare with the value function itself
    let j0 = vf.interpolate(2, &[4.0]);
    let run = simulate(
        |m, s, _| decide(&p, &vf, m, s),
        |m, s| g.contains(Kinematics::Line, m, s),
        2,
        &[4.0],
        COAST,
        &SimSettings::default(),
    );
    assert_eq!(run.outcome, Outcome::Reached);
    assert!((run.time - j0).abs() < 0.01, "run {} s, J {} s", run.time, j0);
    // accelerate to -2 ft/s (2 s, -2 ft), coast 0 ft, decelerate (2 s, -2 ft): 4 s
    assert!((j0 - 4.0).abs() < 1e-6, "J = {j0}");
}

#[test]
fn no_finite_option_is_no_solution_not_a_hang() {
    let a = line(&[-1.0, 0.0, 1.0], -1.0, 1.0);
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 101).unwrap()]).unwrap();
    let inf = ValueTable::filled(grid.clone(), a.n_trims(), f64::INFINITY);
    let g = goal(&a, 0.01);
    let p = MaProblem::new(&a, &grid, g.clone(), CoastRule::Fixed(0.01), 0.0);
    let run = simulate(
        |m, s, _| decide(&p, &inf, m, s),
        |m, s| g.contains(Kinematics::Line, m, s),
        1,
        &[3.0],
        COAST,
        &SimSettings::default(),
    );
    assert!(matches!(run.outcome, Outcome::NoSolution { .. }), "{:?}", run.outcome);
    assert_eq!(run.time_to_goal(), None);
}

#[test]
fn a_policy_that_cycles_is_detected() {
    // a chooser that flips between two hybrid states without progress
    use vfguide_guidance::law::{Decision, MAX_STATE};
    let flip = |m: usize, s: &[f64], _t: f64| {
        let mut to_state = [0.0; MAX_STATE];
        to_state[0] = if m == 0 { s[0] + 1.0 } else { s[0] - 1.0 };
        Some(Decision { label: 7, cost: 1.0, duration: 1.0, to_mode: 1 - m, to_state, dim: 1, score: 1.0 })
    };
    let run = simulate(flip, |_, _| false, 0, &[3.0], COAST, &SimSettings::default());
    assert!(matches!(run.outcome, Outcome::NoSolution { ref reason } if reason.contains("cycle")), "{:?}", run.outcome);
    assert_eq!(run.decisions, 2);
}

#[test]
fn time_limit_ends_slow_runs() {
    let a = line(&[-0.001, 0.0, 0.001], -1.0, 1.0);
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 1001).unwrap()]).unwrap();
    let vf = solve(&a, &grid);
    let g = goal(&a, 0.001);
    let p = MaProblem::new(&a, &grid, g.clone(), CoastRule::Fixed(0.1), 0.0);
    let settings = SimSettings { max_time: 5.0, ..Default::default() };
    let run = simulate(
        |m, s, _| decide(&p, &vf, m, s),
        |m, s| g.contains(Kinematics::Line, m, s),
        1,
        &[3.0],
        COAST,
        &settings,
    );
    assert_eq!(run.outcome, Outcome::TimeLimit);
    assert!(run.time > 5.0 && run.time < 5.2);
}

#[test]
fn trims_are_matched_by_parameters_and_new_ones_interpolated() {
    let nominal = line(&[-2.0, 0.0, 2.0], -1.0, 1.0);
    // renumbered, with one trim removed and one added
    let flown = line(&[-2.0, 0.0, 1.0], -1.0, 1.0);
    let map = ModeMap::between(&nominal, &flown);
    assert_eq!(map.entry(0), &[(0, 1.0)]);
    assert_eq!(map.entry(1), &[(1, 1.0)]);
    assert_eq!(map.entry(2), &[(1, 0.5), (2, 0.5)]);
    assert_eq!(map.interpolated(), vec![2]);
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 3).unwrap()]).unwrap();
    let table = ValueTable::new(grid, 3, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0]).unwrap();
    let view = ValueView::new(&table, &map);
    assert_eq!(view.value(2, &[0.0]), 2.0);
    assert_eq!(view.value(2, &[5.0]), f64::INFINITY);
}

/// The partition function's valid region (Lemma 3.4): where the nominal
/// policy avoids every primitive a failure removed, the nominal value is the
/// reconfigured automaton's own optimum (checked against its recalculated
/// value function), and where it relies on a removed trim it is not valid.
#[test]
fn validity_marks_where_the_nominal_value_stays_exact() {
    use vfguide_guidance::partition::{primitive_usage, Validity};
    let nominal = line(&[-2.0, -1.0, 0.0, 1.0, 2.0], -1.0, 1.0);
    // Failure: the fast reverse trim (-2 ft/s) is lost.
    let rcfg = automaton::apply_edits(&nominal, &[automaton::Edit::RemoveTrim(1)]).unwrap();
    let grid = Grid::new(vec![Axis::uniform(-10.0, 10.0, 401).unwrap()]).unwrap();
    let p = MaProblem::new(&nominal, &grid, goal(&nominal, 0.0), CoastRule::ToNextNode, 0.0);
    let s = SolverSettings { infinity: InfinityRule::Renormalize { min_weight: 1e-6 }, ..Default::default() };
    let sol = Solver::new(s).unwrap().solve(&p, &mut Silent).unwrap();
    let usage = primitive_usage(&p, &sol);
    let recalc = solve(&rcfg, &grid);
    let valid = Validity::new(&nominal, &rcfg, &sol.values, &usage);
    let map = ModeMap::between(&nominal, &rcfg);
    let view = ValueView::new(&sol.values, &map);
    let (mut n_valid, mut n_invalid) = (0, 0);
    for q in 0..rcfg.n_trims() {
        for &x in grid.axes()[0].points() {
            let (jn, jr) = (view.value(q, &[x]), recalc.interpolate(q, &[x]));
            if valid.valid(q, &[x]) {
                n_valid += 1;
                assert!((jn - jr).abs() < 1e-6, "valid at trim {q}, x = {x}: nominal {jn} vs recalculated {jr}");
            } else {
                n_invalid += 1;
            }
        }
    }
    // Moving to the goal from x > 0 backs up: the nominal policy uses -2 ft/s from far away, so
    // both regions are non-empty.
    assert!(n_valid > 100 && n_invalid > 100, "{n_valid} valid, {n_invalid} not");
    // Far on the positive side, at rest, the nominal policy reverses at -2 ft/s: not valid.
    assert!(!valid.valid(rcfg.trim_index(3).unwrap(), &[9.0]));
}

/// The lateral automaton of the case study (thesis Table A.11) on a 41 x 41
/// x 36 grid of +-1000 ft.
fn lateral_on_a_small_grid() -> (Automaton, Grid) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let text = std::fs::read_to_string(root.join("fixtures/automata/lateral-nominal.toml")).unwrap();
    let a = automaton::parse_spec(&text, "lateral-nominal.toml").unwrap();
    let grid = Grid::new(vec![
        Axis::uniform(-1000.0, 1000.0, 41).unwrap(),
        Axis::uniform(-1000.0, 1000.0, 41).unwrap(),
        Axis::periodic(0.0, 360.0, 36).unwrap(),
    ])
    .unwrap();
    (a, grid)
}

/// Free trim switches (lateral automaton, instantaneous maneuvers) make every
/// trim's value equal, so a switch scored by `J` at the same state ties with
/// staying; the law scores a switch by the best move of the trim it switches
/// to, and the run reaches the goal instead of switching back and forth.
#[test]
fn free_switches_do_not_make_the_law_cycle() {
    let (a, grid) = lateral_on_a_small_grid();
    let straight = a.trim_index(2).unwrap();
    let g = Goal { trims: vec![straight], position_tolerance: 50.0, heading_tolerance_deg: 10.0 };
    let p = MaProblem::new(&a, &grid, g.clone(), CoastRule::Fixed(1.0), 50.0);
    let s = SolverSettings { infinity: InfinityRule::Renormalize { min_weight: 1e-6 }, ..Default::default() };
    let vf = Solver::new(s).unwrap().solve(&p, &mut Silent).unwrap().values;
    for s0 in [[-800.0, 300.0, 0.0], [0.0, 500.0, 180.0], [600.0, -400.0, 90.0]] {
        let run = simulate(
            |m, s, _| decide(&p, &vf, m, s),
            |m, s| g.contains(Kinematics::HorizontalPlane, m, s),
            straight,
            &s0,
            COAST,
            &SimSettings::default(),
        );
        assert_eq!(run.outcome, Outcome::Reached, "from {s0:?}: {:?} at {} s", run.outcome, run.time);
        let j0 = vf.interpolate(straight, &s0);
        assert!(run.time <= j0 + 10.0, "from {s0:?}: flown {} s, J = {j0} s", run.time);
    }
}

/// At the edge of the reachable set a strict read is infinite as soon as one
/// interpolation corner is unreached, although the vehicle sits between
/// reached nodes. There `decide` falls back on the reached corners
/// (`law::EDGE_RULE`), and still prefers any option that reads finite
/// strictly.
#[test]
fn strict_reads_fall_back_on_the_reached_corners_at_the_edge() {
    use vfguide_guidance::law::{Reader, EDGE_RULE};
    use vfguide_guidance::ValueSource;
    let a = line(&[-1.0, 0.0, 1.0], -1.0, 1.0);
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 11).unwrap()]).unwrap();
    let n = grid.len();
    // coasting at -1 ft/s (trim 0) from x = 2.5 for 0.25 s lands at 2.25, between
    // the reached node x = 2 and the unreached x = 3; every node of the other trims
    // is unreached
    let mut v = vec![f64::INFINITY; a.n_trims() * n];
    for (i, x) in grid.axes()[0].points().iter().enumerate() {
        if *x <= 2.0 {
            v[i] = 10.0 + x;
        }
    }
    let table = ValueTable::new(grid.clone(), a.n_trims(), v).unwrap();
    let p = MaProblem::new(&a, &grid, goal(&a, 0.01), CoastRule::Fixed(0.25), 0.0);
    let strict = Reader { table: &table, rule: InfinityRule::Strict };
    let s = [2.5];
    assert_eq!(strict.value(0, &[2.25]), f64::INFINITY);
    assert_eq!(strict.edge_value(0, &[2.25]), table.mode(0)[7]);
    assert_eq!(EDGE_RULE.interpolate(&grid, table.mode(0), &[2.25]), 12.0);
    let d = decide(&p, &strict, 0, &s).expect("the reached corner decides");
    assert_eq!((d.to_mode, d.label), (0, COAST));
    assert!((d.score - 12.25).abs() < 1e-12, "score {}", d.score);
    // renormalised tables have no fallback: their reads already skip unreached corners
    let renorm = Reader { table: &table, rule: InfinityRule::Renormalize { min_weight: 1e-6 } };
    assert_eq!(renorm.edge_value(0, &[2.25]), f64::INFINITY);
    // from x = 2.25 the strict read of the coasting step (to 2.0) is finite: no fallback
    let d = decide(&p, &strict, 0, &[2.25]).unwrap();
    assert!((d.score - 12.25).abs() < 1e-12, "score {}", d.score);
}

/// A chain of free switches (left turn, straight, right turn: the lateral
/// automaton has no direct switch between the turns) is scored by the best
/// move of the trim it ends in, as the solver's switch closure does: from
/// the left turn, where only the right turn leads anywhere good, the law
/// takes the chain's first switch (to straight) and then the second, instead
/// of flying on in the left turn.
#[test]
fn switch_chains_are_scored_by_their_last_trim() {
    use vfguide_guidance::ValueSource;
    let (a, grid) = lateral_on_a_small_grid();
    let (left, straight, right) = (a.trim_index(1).unwrap(), a.trim_index(2).unwrap(), a.trim_index(3).unwrap());
    let g = Goal { trims: vec![straight], position_tolerance: 50.0, heading_tolerance_deg: 10.0 };
    let p = MaProblem::new(&a, &grid, g, CoastRule::Fixed(1.0), 50.0);
    // a value that is low only after flying the right turn
    struct RightIsBest(usize);
    impl ValueSource for RightIsBest {
        fn value(&self, mode: usize, _s: &[f64]) -> f64 {
            if mode == self.0 {
                1.0
            } else {
                100.0
            }
        }
    }
    let v = RightIsBest(right);
    let s = [0.0, 0.0, 90.0];
    let first = decide(&p, &v, left, &s).unwrap();
    assert_eq!(first.to_mode, straight, "{first:?}");
    assert!((first.score - 2.0).abs() < 1e-12, "the chain's end: 1 s of right turn, then J = 1: {first:?}");
    let second = decide(&p, &v, straight, &s).unwrap();
    assert_eq!(second.to_mode, right, "{second:?}");
}
