//! Unit tests of [`super`]: actions, coasting steps, goal capture and solves.

use super::*;
use automaton::{ManeuverModel, Trim};
use dp::{InfinityRule, Silent, Solver, SolverSettings};
use grid::Axis;

fn line() -> Automaton {
    let trims: Vec<Trim> =
        [-2.0, -1.0, 0.0, 1.0, 2.0].iter().enumerate().map(|(i, &v)| Trim::new(i as u32 + 1, v)).collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    Automaton::fully_connected("test", Kinematics::Line, model, trims).unwrap()
}

#[test]
fn line_shifts_are_the_actions_from_every_node() {
    let a = line();
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 101).unwrap()]).unwrap();
    let goal = Goal { trims: vec![2], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    for coast in [CoastRule::ToNextNode, CoastRule::Fixed(0.25)] {
        let p = MaProblem::new(&a, &grid, goal.clone(), coast, 0.0);
        for mode in 0..p.n_modes() {
            let shifts = p.shifts(mode).unwrap();
            for &x in grid.axes()[0].points() {
                let mut emitted = Vec::new();
                p.actions(mode, &[x], |act| emitted.push((act.label, act.cost, act.to_mode, act.to_state[0])));
                // actions leaving the domain may be left out
                let expected: Vec<_> = shifts
                    .iter()
                    .filter(|s| grid.contains(&[x + s.delta[0]]) || emitted.iter().any(|e| e.0 == s.label))
                    .collect();
                assert_eq!(emitted.len(), expected.len(), "{coast:?} mode {mode} x {x}");
                for (e, s) in emitted.iter().zip(&expected) {
                    assert_eq!((e.0, e.2), (s.label, s.to_mode));
                    assert!((e.1 - s.cost).abs() < 1e-12 && (e.3 - (x + s.delta[0])).abs() < 1e-12);
                }
            }
        }
        // a goal region: shifts still, with the region boxed for the solver
        let loose = MaProblem::new(&a, &grid, goal.clone(), coast, 0.5);
        assert!(loose.shifts(0).is_some());
        assert_eq!(loose.terminal_box(2).map(|b| b[0]), Some((-0.5, 0.5)));
        assert_eq!(loose.terminal_box(1), None);
        assert_eq!(p.terminal_box(2), None);
    }
}

#[test]
fn fast_path_matches_the_generic_solve() {
    let a = line();
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 201).unwrap()]).unwrap();
    let goal = Goal { trims: vec![2], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 0.0);
    let settings = SolverSettings {
        tolerance: 1e-9,
        parallel: false,
        infinity: InfinityRule::Renormalize { min_weight: 1e-6 },
        ..Default::default()
    };
    let solver = Solver::new(settings).unwrap();
    let fast = solver.solve(&p, &mut Silent).unwrap();
    let slow = solver.solve(&dp::WithoutShifts(p.clone()), &mut Silent).unwrap();
    for (x, y) in fast.values.values().iter().zip(slow.values.values()) {
        assert!(x == y || (x - y).abs() < 1e-9, "{x} vs {y}");
    }
    assert_eq!(fast.policy, slow.policy);
}

/// With a goal region larger than a node (line: 0.3 ft; vertical plane:
/// the longitudinal automaton of thesis Table A.5 with a 100 ft goal), the
/// fast path, which updates the nodes next to the goal generically, reaches
/// the generic solve's values and policy.
#[test]
fn fast_path_with_a_goal_region_matches_the_generic_solve() {
    let check = |p: &MaProblem<'_>, rule: InfinityRule| {
        let settings = SolverSettings { tolerance: 1e-9, parallel: false, infinity: rule, ..Default::default() };
        let solver = Solver::new(settings).unwrap();
        let fast = solver.solve(p, &mut Silent).unwrap();
        let slow = solver.solve(&dp::WithoutShifts(p.clone()), &mut Silent).unwrap();
        let finite = fast.values.finite_count();
        assert!(finite > fast.values.values().len() / 5, "{finite} finite");
        assert_eq!(finite, slow.values.finite_count());
        for (x, y) in fast.values.values().iter().zip(slow.values.values()) {
            assert!(x == y || (x - y).abs() < 1e-7 * x.abs().max(1.0), "{x} vs {y}");
        }
        let same = fast.policy.iter().zip(&slow.policy).filter(|(a, b)| a == b).count();
        assert!(
            same as f64 >= 0.999 * fast.policy.len() as f64,
            "{same} of {} policy entries agree",
            fast.policy.len()
        );
    };
    let a = line();
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 201).unwrap()]).unwrap();
    let goal = Goal { trims: vec![2], position_tolerance: 0.3, heading_tolerance_deg: 0.0 };
    for rule in [InfinityRule::Strict, InfinityRule::Renormalize { min_weight: 1e-6 }] {
        check(&MaProblem::new(&a, &grid, goal.clone(), CoastRule::Fixed(0.25), 0.3), rule);
    }
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/longitudinal-nominal.toml"))
            .unwrap();
    let a = automaton::parse_spec(&text, "longitudinal-nominal.toml").unwrap();
    let grid =
        Grid::new(vec![Axis::uniform(-4000.0, 500.0, 91).unwrap(), Axis::uniform(-600.0, 600.0, 61).unwrap()]).unwrap();
    let goal = Goal { trims: vec![a.trim_index(4).unwrap()], position_tolerance: 100.0, heading_tolerance_deg: 0.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::Fixed(0.5), 100.0);
    assert!(p.shifts(0).is_some() && p.terminal_box(a.trim_index(4).unwrap()).is_some());
    check(&p, InfinityRule::Strict);
}

/// A lateral automaton like the thesis's (Table A.11): 50 ft/s, turning
/// at +20, 0, -20 deg/s, instantaneous switches between every pair.
fn lateral() -> Automaton {
    let trims: Vec<Trim> = [20.0, 0.0, -20.0]
        .iter()
        .enumerate()
        .map(|(i, &r)| Trim { turn_rate_deg_s: r, ..Trim::new(i as u32 + 1, 50.0) })
        .collect();
    Automaton::fully_connected("lateral", Kinematics::HorizontalPlane, ManeuverModel::Instantaneous, trims).unwrap()
}

fn lateral_grid(n: usize, npsi: usize) -> Grid {
    Grid::new(vec![
        Axis::uniform(-500.0, 500.0, n).unwrap(),
        Axis::uniform(-500.0, 500.0, n).unwrap(),
        Axis::periodic(0.0, 360.0, npsi).unwrap(),
    ])
    .unwrap()
}

#[test]
fn instantaneous_maneuvers_are_switches() {
    let a = lateral();
    let grid = lateral_grid(5, 36);
    let goal = Goal { trims: vec![1], position_tolerance: 50.0, heading_tolerance_deg: 10.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::Fixed(1.0), 50.0);
    for q in 0..3 {
        let sw = p.switches(q);
        let from: Vec<usize> = a.maneuvers_from(q).to_vec();
        assert_eq!(sw.len(), from.len());
        for (s, &mi) in sw.iter().zip(&from) {
            assert_eq!((s.label, s.to_mode, s.cost), (maneuver_label(mi), a.target_index(mi), 0.0));
        }
        // still emitted as actions, to the same state
        let x = [120.0, -40.0, 30.0];
        let mut n = 0;
        p.actions(q, &x, |act| {
            if act.label != COAST {
                n += 1;
                assert_eq!(act.to_state, &x[..]);
            }
        });
        assert_eq!(n, sw.len());
    }
    // maneuvers that take time are not switches
    let di = line();
    let g1 = Grid::new(vec![Axis::uniform(-5.0, 5.0, 11).unwrap()]).unwrap();
    let goal = Goal { trims: vec![2], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    let p = MaProblem::new(&di, &g1, goal, CoastRule::ToNextNode, 0.0);
    assert!((0..di.n_trims()).all(|q| p.switches(q).is_empty()));
}

#[test]
fn horizontal_coasting_is_coast() {
    let a = lateral();
    let grid = lateral_grid(5, 36);
    let goal = Goal { trims: vec![1], position_tolerance: 50.0, heading_tolerance_deg: 10.0 };
    let geometric = CoastRule::Geometric { min_s: 0.5, max_s: 40.0, ratio: 2.0 };
    for rule in [CoastRule::Fixed(1.0), CoastRule::Fixed(0.3), CoastRule::ToNextNode, geometric] {
        // a DP goal tolerance of 0: no capture, every coasting step is emitted whole
        let p = MaProblem::new(&a, &grid, goal.clone(), CoastRule::Fixed(7.0), 0.0).with_coast(rule);
        for q in 0..3 {
            let trim = &a.trims()[q];
            let taus = match rule {
                CoastRule::ToNextNode => vec![0.1],
                _ => p.coast_steps(q).to_vec(),
            };
            // breakpoints (table), between them and beyond the period (formula)
            let headings = grid.axes()[2].points().iter().copied().chain([5.0, -30.0, 370.0, 359.999]);
            for h in headings {
                for (x, y) in [(0.0, 0.0), (-123.4, 56.7)] {
                    let s = [x, y, h];
                    let want: Vec<(f64, [f64; 3])> = taus
                        .iter()
                        .map(|&tau| {
                            let mut w = [0.0; 3];
                            coast(Kinematics::HorizontalPlane, trim, &s, tau, &mut w);
                            (tau, w)
                        })
                        .collect();
                    let mut got = Vec::new();
                    p.actions(q, &s, |act| {
                        if act.label == COAST {
                            got.push((act.duration, [act.to_state[0], act.to_state[1], act.to_state[2]]));
                        }
                    });
                    if grid.axes()[2].points().contains(&h) {
                        assert_eq!(got, want, "{rule:?} trim {q} from {s:?}");
                    } else {
                        // rotated body-frame steps: the same to rounding
                        assert_eq!(got.len(), want.len(), "{rule:?} trim {q} from {s:?}");
                        for ((gt, g), (wt, w)) in got.iter().zip(&want) {
                            assert_eq!(gt, wt);
                            for c in 0..3 {
                                assert!((g[c] - w[c]).abs() <= 1e-9 * w[c].abs().max(1.0), "{g:?} vs {w:?}");
                            }
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn geometric_steps_end_at_max_or_one_full_turn() {
    let rule = CoastRule::Geometric { min_s: 0.5, max_s: 40.0, ratio: 2.0 };
    assert_eq!(rule.durations(Kinematics::HorizontalPlane, 0.0), vec![0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 40.0]);
    // 20 deg/s turns once around in 18 s
    assert_eq!(rule.durations(Kinematics::HorizontalPlane, -20.0), vec![0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 18.0]);
    assert_eq!(rule.durations(Kinematics::VerticalPlane, 20.0).last(), Some(&40.0));
    assert!(rule.is_valid());
    assert!(!CoastRule::Geometric { min_s: 0.5, max_s: 40.0, ratio: 1.0 }.is_valid());
    assert!(!CoastRule::Geometric { min_s: 0.0, max_s: 40.0, ratio: 2.0 }.is_valid());
    assert!(!CoastRule::Fixed(f64::NAN).is_valid());
    for r in [rule, CoastRule::Fixed(0.25), CoastRule::ToNextNode] {
        assert_eq!(CoastRule::from_metadata(&r.to_metadata()), Some(r));
    }
    for bad in ["fixed:-1", "geometric:1,2", "geometric:1,0.5,2", "geometric:1,2,3,4", "fixed", ""] {
        assert_eq!(CoastRule::from_metadata(bad), None, "{bad}");
    }
}

#[test]
fn a_coast_through_the_goal_ends_there() {
    let a = lateral();
    let grid = lateral_grid(5, 36);
    let goal = Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 5.0 };
    let rule = CoastRule::Geometric { min_s: 0.5, max_s: 40.0, ratio: 2.0 };
    let p = MaProblem::new(&a, &grid, goal, rule, 10.0);
    // straight (trim index 1) from 1000 ft west heading East: in the goal after 990 ft
    let mut coasts = Vec::new();
    p.actions(1, &[-1000.0, 3.0, 0.0], |act| {
        if act.label == COAST {
            coasts.push((act.duration, act.to_state.to_vec()));
        }
    });
    let (t, end) = coasts.last().unwrap();
    assert!((t - (1000.0 - (100.0f64 - 9.0).sqrt()) / 50.0).abs() < 1e-6, "{t}");
    assert_eq!(p.terminal(1, end), Some(0.0));
    // the steps shorter than the entry come first, none longer
    assert!(coasts[..coasts.len() - 1].iter().all(|(d, _)| d < t));
    assert_eq!(coasts.len(), 7); // 0.5 .. 16 s, then the capture at 19.8 s
}

/// A capture step ends on the boundary of the capture set; from there the
/// next capture would be an entry after a rounding-sized time that does not
/// move the vehicle. No capture step shorter than `CAPTURE_MIN_S` is
/// offered: the vehicle is in the goal (or switches into the goal trim).
#[test]
fn no_capture_step_from_the_capture_boundary() {
    use crate::capture::CAPTURE_MIN_S;
    let a = lateral();
    let grid = lateral_grid(5, 36);
    let goal = Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 5.0 };
    let rule = CoastRule::Geometric { min_s: 0.5, max_s: 40.0, ratio: 2.0 };
    let p = MaProblem::new(&a, &grid, goal, rule, 10.0);
    let coasts = |m: usize, s: &[f64]| {
        let mut out = Vec::new();
        p.actions(m, s, |act| {
            if act.label == COAST {
                out.push((act.duration, act.to_state.to_vec()));
            }
        });
        out
    };
    // a left turn (trim index 0, 20 deg/s) on the boundary of the capture set: heading
    // error 5 (1 - 1e-9) deg, heading unwrapped past two turns (as a long flight leaves it;
    // found so in the strategies study, where the vehicle then made 100,000 steps of 1e-14 s)
    let end = [2.2769824815312028, 1.1539926346995726, 715.000000005];
    let again = coasts(0, &end);
    assert!(!again.is_empty());
    assert!(again.iter().all(|(d, _)| *d > CAPTURE_MIN_S), "{again:?}");
}

#[test]
fn lateral_trims_agree_and_the_policy_has_no_switch_cycles() {
    let a = lateral();
    let grid = lateral_grid(21, 36);
    let goal = Goal { trims: vec![1], position_tolerance: 50.0, heading_tolerance_deg: 10.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::Fixed(1.0), 50.0);
    let settings = SolverSettings {
        tolerance: 1e-9,
        infinity: InfinityRule::Renormalize { min_weight: 1e-6 },
        ..Default::default()
    };
    let s = Solver::new(settings).unwrap().solve(&p, &mut Silent).unwrap();
    assert_eq!(s.termination, dp::Termination::Converged);
    let n = grid.len();
    let mut finite = 0;
    for node in 0..n {
        let j = s.values.at(1, node);
        finite += j.is_finite() as usize;
        for q in 0..3 {
            // switches are free: every trim has the same value
            assert_eq!(s.values.at(q, node), j, "node {node}");
            // a switch never leads to a trim that switches back
            if let Some(mi) = label_maneuver(s.policy[q * n + node]) {
                let to = a.target_index(mi);
                if let Some(back) = label_maneuver(s.policy[to * n + node]) {
                    assert_ne!(a.target_index(back), q, "node {node}: {q} -> {to} -> {q}");
                }
            }
        }
    }
    assert!(finite > n / 2, "{finite} of {n}");
    // straight ahead on the goal line: 50 ft per second
    let ahead = grid.flat_index(&[5, 10, 0]); // (-250, 0, 0)
    assert_eq!(grid.coords(ahead), vec![-250.0, 0.0, 0.0]);
    assert!((s.values.at(1, ahead) - 4.0).abs() < 1e-9, "{}", s.values.at(1, ahead));
}

/// [`MaProblem`] without its override of `terminal_through_switches`: the
/// trait's default, which searches the switches.
struct DefaultArrival<'a>(&'a MaProblem<'a>);

impl HybridProblem for DefaultArrival<'_> {
    fn n_modes(&self) -> usize {
        self.0.n_modes()
    }
    fn grid(&self) -> &Grid {
        self.0.grid()
    }
    fn terminal(&self, mode: usize, state: &[f64]) -> Option<f64> {
        self.0.terminal(mode, state)
    }
    fn actions<F: FnMut(dp::Action<'_>)>(&self, mode: usize, state: &[f64], emit: F) {
        self.0.actions(mode, state, emit)
    }
    fn switches(&self, mode: usize) -> std::borrow::Cow<'_, [Switch]> {
        self.0.switches(mode)
    }
}

/// In the goal region every trim that switches into the goal trim arrives
/// at the cost of its switches; elsewhere, or without such a chain, none
/// does; and the precomputed override agrees with the trait's search.
#[test]
fn arrival_through_switches_costs_the_chain_into_the_goal_trim() {
    let grid = lateral_grid(5, 36);
    let goal = Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 5.0 };
    // free switches between all three trims
    let a = lateral();
    let p = MaProblem::new(&a, &grid, goal.clone(), CoastRule::Fixed(1.0), 10.0);
    for m in 0..3 {
        assert_eq!(p.terminal_through_switches(m, &[3.0, -4.0, 2.0]), Some(0.0), "trim {m}");
        assert_eq!(p.terminal_through_switches(m, &[3.0, -14.0, 2.0]), None, "trim {m}: outside the disc");
        assert_eq!(p.terminal_through_switches(m, &[3.0, -4.0, 12.0]), None, "trim {m}: heading off");
    }
    assert_eq!(p.terminal(0, &[3.0, -4.0, 2.0]), None, "the left turn is not the goal trim");
    // left and right turns reach the straight trim only through each other, at a cost
    let text = "format = \"vfguide-automaton/1\"\nname = \"chain\"\nkinematics = \"horizontal-plane\"\n\
                [maneuver_model]\nkind = \"instantaneous\"\n\
                [[trim]]\nid = 1\nvelocity = 50.0\nturn_rate_deg_s = 20.0\n\
                [[trim]]\nid = 2\nvelocity = 50.0\nto = [1]\n\
                [[trim]]\nid = 3\nvelocity = 50.0\nturn_rate_deg_s = -20.0\n\
                [[maneuver]]\nfrom = 1\nto = 3\nduration_s = 0.0\ndisplacement = [0.0, 0.0]\ncost = 0.5\n\
                [[maneuver]]\nfrom = 3\nto = 2\nduration_s = 0.0\ndisplacement = [0.0, 0.0]\ncost = 0.25\n";
    let b = automaton::parse_spec(text, "chain.toml").unwrap();
    let q = MaProblem::new(&b, &grid, goal, CoastRule::Fixed(1.0), 10.0);
    let at = [3.0, -4.0, 2.0];
    assert_eq!(q.terminal_through_switches(0, &at), Some(0.75), "left -> right -> straight");
    assert_eq!(q.terminal_through_switches(2, &at), Some(0.25));
    assert_eq!(q.terminal_through_switches(1, &at), Some(0.0));
    for (prob, n) in [(&p, 3), (&q, 3)] {
        let d = DefaultArrival(prob);
        for m in 0..n {
            for s in [[3.0, -4.0, 2.0], [0.0, 0.0, 358.0], [9.0, 0.0, 0.0], [30.0, 0.0, 0.0], [0.0, 0.0, 90.0]] {
                assert_eq!(prob.terminal_through_switches(m, &s), d.terminal_through_switches(m, &s), "{m} {s:?}");
            }
        }
    }
}

#[test]
fn reads_round_trip_as_text_and_carry_over_to_another_automaton() {
    for r in [Reads::Blend, Reads::Causal] {
        assert_eq!(Reads::parse(r.as_str()), Some(r));
    }
    assert_eq!(Reads::parse("Causal"), None);
    assert_eq!(Reads::default(), Reads::Blend);
    let a = line();
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 11).unwrap()]).unwrap();
    let goal = Goal { trims: vec![2], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 0.0);
    assert_eq!(p.reads(), Reads::Blend);
    let c = p.with_reads(Reads::Causal);
    assert_eq!(c.reads(), Reads::Causal);
    assert_eq!(c.for_automaton(&a).unwrap().reads(), Reads::Causal);
    assert_eq!(c.with_coast(CoastRule::Fixed(0.5)).reads(), Reads::Causal);
}

#[test]
fn an_arrival_rule_round_trips_and_charges_the_distance_at_the_least_cost_per_ft() {
    for r in [Arrival::Set, Arrival::Pose] {
        assert_eq!(Arrival::parse(r.as_str()), Some(r));
    }
    assert_eq!(Arrival::parse("Pose"), None);
    assert_eq!(Arrival::default(), Arrival::Set);
    // speeds -2..2 ft/s at 1 s per s: the least cost per ft is 1/2, the trim at rest left out
    let a = line();
    assert_eq!(Arrival::Set.per_ft(&a), 0.0);
    assert_eq!(Arrival::Pose.per_ft(&a), 0.5);
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 11).unwrap()]).unwrap();
    let goal = Goal { trims: vec![2], position_tolerance: 1.5, heading_tolerance_deg: 0.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 1.5);
    assert_eq!((p.arrival(), p.arrival_cost(&[-1.0])), (Arrival::Set, 0.0));
    assert_eq!(p.terminal(2, &[-1.0]), Some(0.0));
    let q = p.with_arrival(Arrival::Pose);
    assert_eq!(q.arrival_cost(&[-1.0]), 0.5);
    // the terminal cost of a goal state, directly and through the switches into the goal trim
    assert_eq!(q.terminal(2, &[-1.0]), Some(0.5));
    assert_eq!(q.terminal(2, &[-2.0]), None);
    assert_eq!(q.for_automaton(&a).unwrap().arrival(), Arrival::Pose);
    assert_eq!(q.with_coast(CoastRule::Fixed(0.5)).arrival(), Arrival::Pose);
    // a trim alone at rest: nothing moves, nothing is charged
    let rest = Automaton::fully_connected(
        "rest",
        Kinematics::Line,
        ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 },
        vec![Trim::new(1, 0.0)],
    )
    .unwrap();
    assert_eq!(Arrival::Pose.per_ft(&rest), 0.0);
}

#[test]
fn a_pose_arrival_in_the_plane_charges_the_larger_of_the_distance_and_the_heading_error() {
    // 50 ft/s, 20 deg/s at 1 s per s: 1/50 s per ft and 1/20 s per deg of heading error
    let a = lateral();
    assert_eq!(Arrival::Pose.per_deg(&a), 1.0 / 20.0);
    assert_eq!(Arrival::Set.per_deg(&a), 0.0);
    let grid = lateral_grid(5, 36);
    let goal = Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 5.0 };
    let p = MaProblem::new(&a, &grid, goal, CoastRule::Fixed(0.5), 10.0).with_arrival(Arrival::Pose);
    // 10 ft at the goal heading: the leg, 0.2 s
    assert!((p.arrival_cost(&[-10.0, 0.0, 0.0]) - 0.2).abs() < 1e-12);
    // at the goal position 4 deg off (either side, across the wrap): the turn, 0.2 s
    assert!((p.arrival_cost(&[0.0, 0.0, 4.0]) - 0.2).abs() < 1e-12);
    assert!((p.arrival_cost(&[0.0, 0.0, 356.0]) - 0.2).abs() < 1e-12);
    // both: the larger bound, not the sum (one flight covers both at once)
    assert!((p.arrival_cost(&[6.0, 8.0, -3.0]) - 0.2).abs() < 1e-12);
    assert!((p.arrival_cost(&[3.0, 0.0, -5.0]) - 0.25).abs() < 1e-12);
    assert_eq!(p.terminal(1, &[3.0, 0.0, -5.0]), Some(p.arrival_cost(&[3.0, 0.0, -5.0])));
    // a straight-only automaton turns nowhere: only the distance counts
    let straight = Automaton::fully_connected(
        "straight",
        Kinematics::HorizontalPlane,
        ManeuverModel::Instantaneous,
        vec![Trim::new(1, 50.0)],
    )
    .unwrap();
    assert_eq!(Arrival::Pose.per_deg(&straight), 0.0);
}
