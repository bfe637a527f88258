//! Feedback around trim trajectories and replanning (thesis 4.3-4.4) on the
//! point-mass aircraft with disturbances (issue 8, item 4).
//!
//! The lateral automaton (thesis Table A.11) plans a path to the waypoint of
//! thesis Table 3.12 (2000 ft East, 500 ft South, heading East) with its value
//! function (Eq. 2.2); the point mass flies it in a 7.8 ft/s wind with a
//! 0.3 s command delay and a turn-rate execution error of +10 % and
//! +0.5 deg/s. The position error is the distance from the waypoint where the
//! vehicle crosses its gate (the line through it perpendicular to its
//! heading, `guidance::tracking`). Open-loop execution of the planned trims
//! drifts (wind alone: 7.8 ft/s over a 43 s plan); feedback around the trim
//! trajectory, a replanning period, or both keep the error under the bound.

use automaton::Automaton;
use dp::{InfinityRule, Silent, Solver, SolverSettings, Termination};
use grid::{Axis, Grid};
use guidance::law::{decide, simulate, Reader, Run, SimSettings};
use guidance::tracking::{fly_leg, LegSettings, Plant, TrackingGains, TrimCommand};
use guidance::{CoastRule, Goal, MaProblem, COAST};
use vfguide_models::pointmass::{Airframe, Command, Disturbance, PointMass, State};

/// The bound on the position error at the waypoint with feedback, ft: four times the value
/// function's goal tolerance (10 ft).
const BOUND_FT: f64 = 40.0;

const DISTURBANCE: Disturbance =
    Disturbance { wind_ft_s: (5.0, -6.0), command_delay_s: 0.3, turn_rate_scale_error: 0.1, turn_rate_bias_deg_s: 0.5 };

struct Uav(PointMass);

impl Plant for Uav {
    fn pose(&self) -> [f64; 3] {
        self.0.ground_pose()
    }
    fn apply(&mut self, c: &TrimCommand, dt: f64) {
        self.0.command(Command { speed_ft_s: c.speed_ft_s, turn_rate_deg_s: c.turn_rate_deg_s, gamma_deg: 0.0 });
        self.0.step(dt);
    }
}

fn lateral() -> Automaton {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/automata/lateral-nominal.toml");
    automaton::parse_spec(&std::fs::read_to_string(path).unwrap(), path).unwrap()
}

/// Fly the leg with `settings`; the position error at the gate, ft (`None`: never crossed).
fn fly(p: &MaProblem<'_>, values: &Reader<'_>, settings: &LegSettings, dist: Disturbance) -> Option<f64> {
    let a = p.automaton();
    let (goal, kin) = (p.goal().clone(), a.kinematics());
    let sim = SimSettings { max_time: 300.0, max_decisions: 10_000, record_all: true };
    let plan = |m: usize, s: &[f64; 3], _t: f64| -> Run {
        simulate(|m, s, _| decide(p, values, m, s), |m, s| goal.contains(kin, m, s), m, s, COAST, &sim)
    };
    let mut uav = Uav(PointMass::new(Airframe::SMALL_UAV, dist, State::level(0.0, 0.0, 1000.0, 0.0, 50.0)));
    let waypoint = [2000.0, -500.0, 0.0];
    let straight = a.trim_index(2).unwrap();
    let leg = fly_leg(a, &waypoint, &mut uav, straight, plan, settings, (0.0, 150.0), 1.0).unwrap();
    leg.error_ft()
}

#[test]
fn feedback_and_replanning_keep_the_error_under_the_bound_that_open_loop_exceeds() {
    let a = lateral();
    let axis = || Axis::geometric_capped(0.0, 5.0, 1.3, 400.0, 2500.0).unwrap();
    let grid = Grid::new(vec![axis(), axis(), Axis::periodic(0.0, 360.0, 72).unwrap()]).unwrap();
    let goal = Goal { trims: vec![a.trim_index(2).unwrap()], position_tolerance: 10.0, heading_tolerance_deg: 5.0 };
    let coast = CoastRule::Geometric { min_s: 0.125, max_s: 200.0, ratio: 2.0 };
    let p = MaProblem::new(&a, &grid, goal, coast, 10.0);
    let settings =
        SolverSettings { tolerance: 0.01, max_iterations: 20_000, parallel: true, infinity: InfinityRule::Strict };
    let sol = guidance::plane::solve(&p, &Solver::new(settings).unwrap(), &mut Silent).unwrap();
    assert_eq!(sol.termination, Termination::Converged);
    let values = Reader { table: &sol.values, rule: InfinityRule::Strict };

    let open = LegSettings::open_loop(0.05, 2000.0, 90.0);
    let feedback = LegSettings { gains: Some(TrackingGains::LATERAL_50FT_S), ..open };
    let replan = LegSettings { replan_s: Some(2.0), replan_at_end: true, ..open };
    let both = LegSettings { gains: Some(TrackingGains::LATERAL_50FT_S), ..replan };

    // without disturbances open-loop execution is close (the inner loop's lag only)
    let calm = fly(&p, &values, &open, Disturbance::NONE);
    let e_open = fly(&p, &values, &open, DISTURBANCE);
    let e_fb = fly(&p, &values, &feedback, DISTURBANCE);
    let e_replan = fly(&p, &values, &replan, DISTURBANCE);
    let e_both = fly(&p, &values, &both, DISTURBANCE);
    eprintln!("position error at the waypoint, ft: calm open loop {calm:?}, open loop {e_open:?}, feedback {e_fb:?}, replanning every 2 s {e_replan:?}, both {e_both:?}");
    assert!(calm.is_some_and(|e| e < BOUND_FT), "calm open loop: {calm:?}");
    assert!(e_open.is_none_or(|e| e > BOUND_FT), "open loop with disturbances: {e_open:?} ft");
    for (name, e) in [("feedback", e_fb), ("replanning", e_replan), ("feedback and replanning", e_both)] {
        assert!(e.is_some_and(|e| e < BOUND_FT), "{name}: {e:?} ft, bound {BOUND_FT} ft");
    }
}
