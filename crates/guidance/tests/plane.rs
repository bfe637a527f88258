//! The horizontal-plane kernel ([`guidance::plane::solve`]) against the
//! generic solver ([`dp::Solver::solve`]) on the same problems: the same
//! fixed point, to the solver tolerance.

use automaton::{parse_spec, Automaton};
use dp::{InfinityRule, Silent, Solver, SolverSettings, WithoutShifts};
use grid::{Axis, Grid};
use vfguide_guidance::plane::{solve, uses_kernel};
use vfguide_guidance::{Arrival, CoastRule, Goal, MaProblem, Reads};

/// The lateral automaton of thesis Table A.11 with instantaneous switches,
/// or with timed maneuvers (duration, displacement and heading change).
fn lateral(timed: bool) -> Automaton {
    let (model, to1, to2, to3) = if timed {
        ("", "", "", "")
    } else {
        ("[maneuver_model]\nkind = \"instantaneous\"\n", "to = [2]\n", "to = [1, 3]\n", "to = [2]\n")
    };
    let mut text = format!(
        "format = \"vfguide-automaton/1\"\nname = \"lat\"\nkinematics = \"horizontal-plane\"\n{model}\
         [[trim]]\nid = 1\nvelocity = 50.0\nturn_rate_deg_s = 20.0\n{to1}\
         [[trim]]\nid = 2\nvelocity = 50.0\n{to2}\
         [[trim]]\nid = 3\nvelocity = 50.0\nturn_rate_deg_s = -20.0\n{to3}"
    );
    if timed {
        // roll-in / roll-out: 1 s, 49 ft forward, 3 ft to the side, 10 deg of turn
        for (from, to, left, dpsi) in [(2, 1, 3.0, 10.0), (1, 2, 3.0, 10.0), (2, 3, -3.0, -10.0), (3, 2, -3.0, -10.0)] {
            text.push_str(&format!(
                "[[maneuver]]\nfrom = {from}\nto = {to}\nduration_s = 1.0\ndisplacement = [49.0, {left}]\nheading_change_deg = {dpsi}\n"
            ));
        }
    }
    parse_spec(&text, "lat.toml").unwrap()
}

fn grid() -> Grid {
    let a = || Axis::geometric_capped(0.0, 5.0, 1.3, 60.0, 400.0).unwrap();
    Grid::new(vec![a(), a(), Axis::periodic(0.0, 360.0, 72).unwrap()]).unwrap()
}

/// The goal of these problems: trim 2 (straight) within 10 ft and 5 deg.
fn goal_of(a: &Automaton) -> Goal {
    Goal { trims: vec![a.trim_index(2).unwrap()], position_tolerance: 10.0, heading_tolerance_deg: 5.0 }
}

/// Every value of `x` equals the one of `y` to 1e-7 (relative, or absolute below 1).
fn assert_same_values(what: &str, x: &[f64], y: &[f64], names: (&str, &str)) {
    for (i, (a, b)) in x.iter().zip(y).enumerate() {
        let same = (a == b) || (a - b).abs() <= 1e-7 * a.abs().max(1.0);
        assert!(same, "{what}value {i}: {} {a}, {} {b}", names.0, names.1);
    }
}

fn check(a: &Automaton, rule: CoastRule, min_finite: usize) {
    check_arrival(a, rule, min_finite, Arrival::Set, true);
}

/// [`check`] with a terminal cost (against the generic solver if `generic`); returns the
/// kernel's values.
fn check_arrival(a: &Automaton, rule: CoastRule, min_finite: usize, arrival: Arrival, generic: bool) -> Vec<f64> {
    let g = grid();
    let goal = goal_of(a);
    let p = MaProblem::new(a, &g, goal, rule, 10.0).with_arrival(arrival);
    let settings =
        SolverSettings { tolerance: 1e-8, max_iterations: 5000, parallel: true, infinity: InfinityRule::Strict };
    assert!(uses_kernel(&p, &settings));
    let solver = Solver::new(settings).unwrap();
    let fast = solve(&p, &solver, &mut Silent).unwrap();
    assert_eq!(fast.termination, dp::Termination::Converged);
    let f = fast.values.values();
    let finite = f.iter().filter(|v| v.is_finite()).count();
    assert!(finite >= min_finite, "{finite} of {} finite", f.len());
    if generic {
        let slow = solver.solve(&WithoutShifts(p.clone()), &mut Silent).unwrap();
        assert_eq!(slow.termination, dp::Termination::Converged);
        assert_same_values(&format!("{rule:?}, {arrival:?}: "), f, slow.values.values(), ("kernel", "generic"));
    }
    f.to_vec()
}

/// With `Arrival::Pose` entering the goal costs the leg on to the goal pose: the
/// kernel and the generic solver agree, no value is below the `Arrival::Set` one, and on the
/// straight approach (behind the goal on its axis, heading along it) the value is the time to
/// the goal position itself, x / V, where the set's is (x - r) / V.
#[test]
fn a_pose_arrival_charges_the_leg_on_to_the_goal_position() {
    let (a, rule) = (lateral(false), CoastRule::Geometric { min_s: 0.1, max_s: 40.0, ratio: 2.0 });
    // (the set's values against the generic solver: kernel_matches_the_generic_solver_with_switches_and_geometric_steps)
    let set = check_arrival(&a, rule, 30_000, Arrival::Set, false);
    let pose = check_arrival(&a, rule, 30_000, Arrival::Pose, true);
    assert!(set.iter().zip(&pose).all(|(s, p)| p >= s || (s - p) <= 1e-9), "a pose arrival lowered a value");
    let (g, straight) = (grid(), a.trim_index(2).unwrap());
    let mut checked = 0;
    for node in 0..g.len() {
        let mut c = [0.0; 3];
        g.node_coords(node, &mut c);
        if c[1] == 0.0 && c[2] == 0.0 && c[0] < -10.0 {
            let at = straight * g.len() + node;
            let x = -c[0];
            assert!((set[at] - (x - 10.0) / 50.0).abs() < 1e-9, "set value at x = {}: {}", c[0], set[at]);
            assert!((pose[at] - x / 50.0).abs() < 1e-9, "pose value at x = {}: {}", c[0], pose[at]);
            checked += 1;
        }
    }
    assert!(checked >= 10, "{checked} nodes on the approach");
    // and the arrival is recorded per problem, not shared: the default stays the set
    assert_eq!(MaProblem::new(&a, &g, goal_of(&a), rule, 10.0).arrival(), Arrival::Set);
}

#[test]
fn kernel_matches_the_generic_solver_with_switches_and_geometric_steps() {
    check(&lateral(false), CoastRule::Geometric { min_s: 0.1, max_s: 40.0, ratio: 2.0 }, 30_000);
}

#[test]
fn kernel_matches_the_generic_solver_with_other_steps() {
    check(&lateral(false), CoastRule::Geometric { min_s: 0.1, max_s: 25.0, ratio: 1.7 }, 30_000);
}

#[test]
fn kernel_matches_the_generic_solver_with_timed_maneuvers() {
    // (timed switches reach a 5 deg goal from fewer states on this small grid)
    check(&lateral(true), CoastRule::Geometric { min_s: 0.1, max_s: 40.0, ratio: 2.0 }, 100);
}

#[test]
fn renormalised_problems_take_the_generic_solver() {
    let a = lateral(false);
    let g = grid();
    let goal = Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 10.0 };
    let p = MaProblem::new(&a, &g, goal, CoastRule::Fixed(1.0), 10.0);
    let s = SolverSettings { infinity: InfinityRule::Renormalize { min_weight: 1e-6 }, ..SolverSettings::default() };
    assert!(!uses_kernel(&p, &s));
    // the generic solver has no causal reads: it refuses them instead of solving with blend reads
    let causal = p.with_reads(Reads::Causal);
    let e = solve(&causal, &Solver::new(s).unwrap(), &mut Silent).unwrap_err();
    assert!(
        matches!(&e, dp::DpError::Unsupported(m) if m.contains("causal reads need the horizontal-plane kernel")),
        "{e}"
    );
}

/// A value source without the lower bound: every option is read (with the
/// same edge fallback).
struct Unbounded<'a>(vfguide_guidance::law::Reader<'a>);

impl vfguide_guidance::ValueSource for Unbounded<'_> {
    fn value(&self, mode: usize, s: &[f64]) -> f64 {
        self.0.value(mode, s)
    }
    fn edge_value(&self, mode: usize, s: &[f64]) -> f64 {
        self.0.edge_value(mode, s)
    }
}

/// The table's radial bound ([`grid::RadialBound`]) is never above a read,
/// and skipping the options it rules out leaves every decision of Eq. 2.2
/// as it was, on the kernel's solution with switches and with timed
/// maneuvers, from states all over the grid.
#[test]
fn lower_bound_prunes_without_changing_a_decision() {
    use proptest::prelude::*;
    use vfguide_guidance::ValueSource;
    for timed in [false, true] {
        let a = lateral(timed);
        let g = grid();
        let goal = goal_of(&a);
        let rule = CoastRule::Geometric { min_s: 0.125, max_s: 40.0, ratio: 2.0 };
        let p = MaProblem::new(&a, &g, goal, rule, 10.0);
        let settings =
            SolverSettings { tolerance: 1e-6, max_iterations: 5000, parallel: true, infinity: InfinityRule::Strict };
        let vf = solve(&p, &Solver::new(settings).unwrap(), &mut Silent).unwrap();
        let reader = vfguide_guidance::law::Reader { table: &vf.values, rule: InfinityRule::Strict };
        assert!(vf.values.radial_bound(0).slope > 0.0, "a bound that prunes nothing tests nothing");
        let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(512));
        runner
            .run(&(-400.0..400.0f64, -400.0..400.0f64, 0.0..360.0f64, 0..3usize), |(x, y, psi, m)| {
                let s = [x, y, psi];
                let (v, lb) = (reader.value(m, &s), reader.lower_bound(m, &s));
                prop_assert!(lb <= v, "bound {lb} above the value {v} at {s:?}, trim {m}");
                let (with, without) = (
                    vfguide_guidance::decide(&p, &reader, m, &s),
                    vfguide_guidance::decide(&p, &Unbounded(reader), m, &s),
                );
                prop_assert_eq!(with, without);
                Ok(())
            })
            .unwrap();
    }
}

/// Stops a solve after iteration `at`, keeping the checkpoint taken there.
struct StopAfter {
    at: usize,
    taken: Option<dp::Checkpoint>,
}

impl dp::Observer for StopAfter {
    fn on_sweep(&mut self, _: &dp::Progress) -> std::ops::ControlFlow<()> {
        if self.taken.is_some() {
            std::ops::ControlFlow::Break(())
        } else {
            std::ops::ControlFlow::Continue(())
        }
    }
    fn checkpoint_due(&mut self, iteration: usize) -> bool {
        iteration == self.at
    }
    fn on_checkpoint(&mut self, c: &dp::Checkpoint) {
        self.taken = Some(c.clone());
    }
}

/// A solve stopped after a checkpoint and resumed from it ends with the
/// uninterrupted solve's table and policy, bit for bit (one thread).
fn resumes_bit_for_bit(p: &MaProblem<'_>, solver: &Solver, at: usize) {
    let whole = solve(p, solver, &mut Silent).unwrap();
    assert!(whole.iterations > at + 1, "{} iterations: too few to interrupt after {at}", whole.iterations);
    let mut stop = StopAfter { at, taken: None };
    let cut = solve(p, solver, &mut stop).unwrap();
    assert_eq!(cut.termination, dp::Termination::Cancelled);
    let cp = stop.taken.expect("a checkpoint");
    assert_eq!(cp.iterations, at);
    let resumed = vfguide_guidance::plane::resume(p, solver, &cp, &mut Silent).unwrap();
    assert_eq!(resumed.iterations, whole.iterations);
    let bits = |s: &dp::Solution| s.values.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert!(bits(&resumed) == bits(&whole), "resumed table differs");
    assert_eq!(resumed.policy, whole.policy);
}

#[test]
fn resumed_solves_match_the_uninterrupted_ones_bit_for_bit() {
    let settings =
        SolverSettings { tolerance: 1e-5, max_iterations: 5000, parallel: false, infinity: InfinityRule::Strict };
    let solver = Solver::new(settings).unwrap();
    let g = grid();
    for timed in [false, true] {
        let a = lateral(timed);
        let goal = goal_of(&a);
        let rule = CoastRule::Geometric { min_s: 0.125, max_s: 200.0, ratio: 2.0 };
        let p = MaProblem::new(&a, &g, goal, rule, 10.0);
        assert!(uses_kernel(&p, solver.settings()));
        resumes_bit_for_bit(&p, &solver, 2);
    }
    // the generic solver (renormalised reads)
    let renorm = Solver::new(SolverSettings {
        infinity: InfinityRule::Renormalize { min_weight: 1e-6 },
        ..solver.settings().clone()
    })
    .unwrap();
    let a = lateral(false);
    let goal = goal_of(&a);
    let p = MaProblem::new(&a, &g, goal, CoastRule::Fixed(1.0), 10.0);
    assert!(!uses_kernel(&p, renorm.settings()));
    resumes_bit_for_bit(&p, &renorm, 2);
}

/// The kernel on a pool of three threads (three bands of y per run of
/// heading slices, more threads than this machine may have cores) reaches
/// the one-thread fixed point, in at most one sweep more: a band reads the
/// rows the bands before it have swept, as the one-thread order does.
#[test]
fn bands_of_three_threads_reach_the_one_thread_fixed_point() {
    let a = lateral(false);
    let g = grid();
    let goal = goal_of(&a);
    let p = MaProblem::new(&a, &g, goal, CoastRule::Geometric { min_s: 0.1, max_s: 40.0, ratio: 2.0 }, 10.0);
    let settings =
        |parallel| SolverSettings { tolerance: 1e-8, max_iterations: 5000, parallel, infinity: InfinityRule::Strict };
    let one = solve(&p, &Solver::new(settings(false)).unwrap(), &mut Silent).unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
    let three = pool.install(|| solve(&p, &Solver::new(settings(true)).unwrap(), &mut Silent).unwrap());
    assert_eq!(three.termination, dp::Termination::Converged);
    assert!(
        three.iterations <= one.iterations + 1,
        "{} sweeps on three threads, {} on one",
        three.iterations,
        one.iterations
    );
    assert_same_values("", three.values.values(), one.values.values(), ("three threads", "one"));
}
