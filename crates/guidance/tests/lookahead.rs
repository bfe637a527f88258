//! The look-ahead planner (`guidance::lookahead`): a best-first search over
//! the reconfigured automaton with the nominal value as heuristic. It is
//! exact where the search is (an admissible heuristic: the nominal value
//! never exceeds the reconfigured cost-to-go), so its flown time matches
//! the recalculated value function's, with the nominal value function only.

use automaton::{Automaton, Kinematics, ManeuverModel, Trim};
use dp::{InfinityRule, Silent, Solver, SolverSettings};
use grid::{Axis, Grid, ValueTable};
use vfguide_guidance::inflight::{fly_recalculating, InFlightSettings};
use vfguide_guidance::law::{simulate, Reader, SimSettings};
use vfguide_guidance::lookahead::{
    goal_reachable, plan, Achievable, FlownPartition, LookaheadPilot, LookaheadSettings, PlanEnd,
};
use vfguide_guidance::{plane, CoastRule, Goal, MaProblem, ModeMap, Outcome, ValueView, COAST};

fn line(velocities: &[f64]) -> Automaton {
    let trims: Vec<Trim> = velocities.iter().enumerate().map(|(i, &v)| Trim::new(i as u32 + 1, v)).collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    Automaton::fully_connected("line", Kinematics::Line, model, trims).unwrap()
}

fn line_goal(a: &Automaton, tol: f64) -> Goal {
    let zero = a.trims().iter().position(|t| t.velocity == 0.0).unwrap();
    Goal { trims: vec![zero], position_tolerance: tol, heading_tolerance_deg: 0.0 }
}

fn solve_line(a: &Automaton, grid: &Grid) -> ValueTable {
    let p = MaProblem::new(a, grid, line_goal(a, 0.0), CoastRule::ToNextNode, 0.0);
    let s = SolverSettings { infinity: InfinityRule::Renormalize { min_weight: 1e-6 }, ..Default::default() };
    Solver::new(s).unwrap().solve(&p, &mut Silent).unwrap().values
}

/// On a line, without the fastest trims, the planner reaches the goal in the
/// recalculated optimum's time (and never faster), from the nominal value
/// function alone.
#[test]
fn line_plan_matches_the_recalculated_optimum() {
    let nominal = line(&[-2.0, -1.0, 0.0, 1.0, 2.0]);
    let rcfg = line(&[-1.0, 0.0, 1.0]);
    let grid = Grid::new(vec![Axis::uniform(-10.0, 10.0, 2001).unwrap()]).unwrap();
    let nominal_vf = solve_line(&nominal, &grid);
    let recalculated = solve_line(&rcfg, &grid);
    let map = ModeMap::between(&nominal, &rcfg);
    let view = ValueView::new(&nominal_vf, &map).with_rule(InfinityRule::Renormalize { min_weight: 1e-6 });
    let g = line_goal(&rcfg, 0.01);
    let p = MaProblem::new(&rcfg, &grid, g.clone(), CoastRule::Fixed(0.001), 0.0);
    let rest = rcfg.trim_index(2).unwrap();
    for x0 in [4.0, -3.3, 7.25] {
        let exact = recalculated.interpolate(rest, &[x0]);
        assert!(view.value(rest, &[x0]) <= exact + 1e-9, "the nominal value is a lower bound");
        let reach = goal_reachable(&rcfg, &g.trims);
        let found = plan(&p, &view, None, &reach, rest, &[x0], &LookaheadSettings::default()).unwrap();
        assert_eq!(found.end, PlanEnd::Goal);
        let mut pilot = LookaheadPilot::new(&p, &view, LookaheadSettings::default());
        let run = simulate(
            |m, s, t| pilot.choose(m, s, t),
            |m, s| g.contains(Kinematics::Line, m, s),
            rest,
            &[x0],
            COAST,
            &SimSettings::default(),
        );
        assert_eq!(run.outcome, Outcome::Reached, "from {x0}");
        // the goal set (0.01 ft) can be entered up to 0.01 ft / 1 ft/s early
        assert!(run.time >= exact - 0.0101 && run.time <= exact + 0.01, "from {x0}: {} s vs {exact} s", run.time);
        assert_eq!(pilot.fallbacks, 0);
    }
}

/// Nothing to search for: no finite nominal value anywhere.
#[test]
fn plan_without_finite_values_is_none() {
    let a = line(&[-1.0, 0.0, 1.0]);
    let grid = Grid::new(vec![Axis::uniform(-5.0, 5.0, 101).unwrap()]).unwrap();
    let inf = ValueTable::filled(grid.clone(), a.n_trims(), f64::INFINITY);
    let g = line_goal(&a, 0.01);
    let p = MaProblem::new(&a, &grid, g.clone(), CoastRule::Fixed(0.01), 0.0);
    let reach = goal_reachable(&a, &g.trims);
    assert!(plan(&p, &inf, None, &reach, 0, &[3.0], &LookaheadSettings::default()).is_none());
}

fn dubins(rates: &[f64]) -> Automaton {
    let trims =
        rates.iter().enumerate().map(|(i, &w)| Trim { turn_rate_deg_s: w, ..Trim::new(i as u32 + 1, 50.0) }).collect();
    Automaton::fully_connected("dubins", Kinematics::HorizontalPlane, ManeuverModel::Instantaneous, trims).unwrap()
}

/// Time of the left-straight-left path from `s0` (ft, ft, deg) to the origin
/// heading East at `speed` ft/s turning `rate` deg/s: the optimum without
/// right turns from these starts.
fn lsl_time(s0: [f64; 3], speed: f64, rate: f64) -> f64 {
    let r = speed / rate.to_radians();
    let tau = std::f64::consts::TAU;
    let p0 = s0[2].to_radians();
    let (c0x, c0y) = (s0[0] - r * p0.sin(), s0[1] + r * p0.cos());
    let (c1x, c1y) = (0.0, r);
    let (dx, dy) = (c1x - c0x, c1y - c0y);
    let th = dy.atan2(dx);
    let a1 = (th - p0).rem_euclid(tau);
    let a2 = (-th).rem_euclid(tau);
    (r * a1 + dx.hypot(dy) + r * a2) / speed
}

/// A Dubins car that loses its right turn: the look-ahead flies the nominal
/// value function to the goal about as fast as the recalculated one, the
/// flown partition test tells a left-only approach from one that needs the
/// lost turn, the partition-aware pilot reaches the goal too, and so does a
/// flight that switches to the recalculated value function once it has
/// been solved in flight.
#[test]
fn lateral_lookahead_without_the_right_turn() {
    let nominal = dubins(&[20.0, 0.0, -20.0]);
    let rcfg = dubins(&[20.0, 0.0]);
    let axis = || Axis::geometric_capped(0.0, 10.0, 1.3, 300.0, 2000.0).unwrap();
    let grid = Grid::new(vec![axis(), axis(), Axis::periodic(0.0, 360.0, 36).unwrap()]).unwrap();
    let rule = CoastRule::Geometric { min_s: 0.25, max_s: 80.0, ratio: 2.0 };
    let goal = |a: &Automaton| Goal {
        trims: vec![a.trims().iter().position(|t| t.turn_rate_deg_s == 0.0).unwrap()],
        position_tolerance: 20.0,
        heading_tolerance_deg: 10.0,
    };
    let settings =
        SolverSettings { tolerance: 1e-3, max_iterations: 500, parallel: true, infinity: InfinityRule::Strict };
    let solver = Solver::new(settings).unwrap();
    let pn = MaProblem::new(&nominal, &grid, goal(&nominal), rule, 20.0);
    let pr = MaProblem::new(&rcfg, &grid, goal(&rcfg), rule, 20.0);
    let vn = plane::solve(&pn, &solver, &mut Silent).unwrap().values;
    let map = ModeMap::between(&nominal, &rcfg);
    let view = ValueView::new(&vn, &map).with_rule(InfinityRule::Strict);
    let nominal_reader = Reader { table: &vn, rule: InfinityRule::Strict };
    let flown = FlownPartition::new(&pn, &nominal_reader, &rcfg);
    let straight = rcfg.trim_index(2).unwrap();
    // on the final approach, heading East: the nominal policy flies straight in
    assert!(flown.valid(straight, &[-500.0, 0.0, 0.0]));
    // heading North below the goal: the nominal policy turns right (lost)
    assert!(!flown.valid(straight, &[-300.0, -300.0, 90.0]));
    let g = goal(&rcfg);
    // recalculation in flight: the look-ahead flies while the left-only value function is solved
    let s0 = [-1200.0, 400.0, 0.0];
    let inflight = InFlightSettings {
        lookahead: LookaheadSettings::default(),
        time_scale: 1.0,
        sim: SimSettings { max_time: 600.0, ..SimSettings::default() },
    };
    let at_goal = |m: usize, s: &[f64]| g.contains(Kinematics::HorizontalPlane, m, s);
    let r = fly_recalculating(&pr, &view, &solver, at_goal, straight, &s0, &inflight).unwrap();
    let exact = lsl_time(s0, 50.0, 20.0);
    assert_eq!(r.run.outcome, Outcome::Reached);
    assert!(r.run.time >= exact - 0.9 && r.run.time <= exact * 1.03, "flown {} s, LSL {exact} s", r.run.time);
    let t = r.switch_time_s.expect("the solve ends before the flight");
    assert!(t <= r.run.time && r.solve_wall_s > 0.0, "switch at {t} s, solve {} s", r.solve_wall_s);
    assert!(r.solution.values.interpolate(straight, &s0).is_finite());
    for s0 in [[-1200.0, 400.0, 0.0], [900.0, -700.0, 0.0], [300.0, 200.0, 180.0]] {
        let exact = lsl_time(s0, 50.0, 20.0);
        for partition in [false, true] {
            let mut pilot = LookaheadPilot::new(&pr, &view, LookaheadSettings::default());
            if partition {
                pilot = pilot.with_validity(&flown);
            }
            let run = simulate(
                |m, s, t| pilot.choose(m, s, t),
                |m, s| g.contains(Kinematics::HorizontalPlane, m, s),
                straight,
                &s0,
                COAST,
                &SimSettings { max_time: 600.0, ..SimSettings::default() },
            );
            assert_eq!(run.outcome, Outcome::Reached, "from {s0:?} (partition {partition})");
            // the 20 ft / 10 deg goal set is entered up to 20 ft / 50 ft/s + 10 deg / 20 deg/s early
            assert!(
                run.time >= exact - 0.9 && run.time <= exact * 1.03,
                "from {s0:?} (partition {partition}): flown {} s, left-straight-left {exact} s",
                run.time
            );
        }
    }
}
