//! Flying from a failure with a health state (thesis 4.2.1): the safe trim is
//! commanded until the failure is identified, then the value function of the
//! identified health state.

use automaton::{Automaton, Kinematics, ManeuverModel, Trim};
use dp::{InfinityRule, Silent, Solver, SolverSettings};
use grid::{Axis, Grid};
use vfguide_guidance::health::{fly_with_health, reconfigure, HealthMask, SafeTrim};
use vfguide_guidance::law::{decide, Reader};
use vfguide_guidance::{CoastRule, Goal, MaProblem, SimSettings, COAST};

/// Double integrator, trims -2, -1, 0, 1, 2 ft/s (ids 1-5), all to all.
fn nominal() -> Automaton {
    let trims = [-2.0, -1.0, 0.0, 1.0, 2.0].iter().enumerate().map(|(i, &v)| Trim::new(i as u32 + 1, v)).collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    Automaton::fully_connected("di-5", Kinematics::Line, model, trims).unwrap()
}

fn grid() -> Grid {
    Grid::new(vec![Axis::uniform(-20.0, 20.0, 401).unwrap().named("x [ft]")]).unwrap()
}

const TOL: f64 = 0.05;

fn goal(a: &Automaton) -> Goal {
    Goal { trims: vec![a.trim_index(3).unwrap()], position_tolerance: TOL, heading_tolerance_deg: 0.0 }
}

struct Flown {
    run: vfguide_guidance::health::HealthRun,
    flown: Automaton,
}

/// Fly the vehicle with `mask` from trim 4 (1 ft/s) at x = -10 ft, the
/// failure identified at `t_id` s, then Eq. 2.2 with the value function
/// recalculated for the mask (what the catalogue holds for it).
fn fly(mask: &HealthMask, t_id: f64) -> Flown {
    let a = nominal();
    let g = grid();
    let flown = reconfigure(&a, mask).unwrap();
    let problem = MaProblem::new(&flown, &g, goal(&flown), CoastRule::ToNextNode, TOL);
    let settings = SolverSettings { infinity: InfinityRule::Strict, ..SolverSettings::default() };
    let solver = Solver::new(settings).unwrap();
    let sol = vfguide_guidance::plane::solve(&problem, &solver, &mut Silent).unwrap();
    let table = Reader { table: &sol.values, rule: InfinityRule::Strict };
    let safe = SafeTrim::select(&a, 3).unwrap();
    assert_eq!(safe.trim(), 3, "the goal trim (at rest) is core and every trim connects to it");
    let kin = flown.kinematics();
    let gl = goal(&flown);
    let run = fly_with_health(
        &problem,
        &safe,
        t_id,
        0.5,
        |m, s, _| decide(&problem, &table, m, s),
        |m, s| gl.contains(kin, m, s),
        flown.trim_index(4).unwrap(),
        &[-10.0],
        &SimSettings::default(),
    );
    Flown { run, flown }
}

#[test]
fn guidance_commands_the_safe_trim_until_identification() {
    let t_id = 3.0;
    let Flown { run, flown } = fly(&HealthMask::lose_trim(5), t_id);
    let id = |mode: usize| flown.trims()[mode].id;
    let before: Vec<_> = run.run.samples.iter().filter(|s| s.t < t_id).collect();
    // the maneuver 4 -> 3 (1 s at -1 ft/s^2, 0.5 ft), then holding trim 3 at rest
    let to_safe = vfguide_guidance::ma::maneuver_label(flown.maneuver_between(4, 3).unwrap());
    assert_eq!((before[0].t, id(before[0].mode), before[0].label), (0.0, 4, to_safe));
    for s in &before[1..] {
        assert_eq!((id(s.mode), s.label), (3, COAST), "at t = {} s", s.t);
        assert!((s.state[0] + 9.5).abs() < 1e-12, "at rest at -9.5 ft, got {:?} at t = {}", s.state, s.t);
    }
    assert_eq!(run.in_safe_trim_s, Some(1.0));
    // the hold is cut to end exactly at identification, where the identified law takes over
    assert_eq!(run.switch_time_s, Some(t_id));
    let after = run.run.samples.iter().find(|s| s.t >= t_id).unwrap();
    assert_eq!((after.t, id(after.mode)), (t_id, 3));
    assert_ne!(after.label, COAST, "the identified law accelerates towards the goal");
    assert!(run.run.reached(), "{:?}", run.run.outcome);
    // from rest 9.5 ft short: accelerate to 1 ft/s, coast, brake (without trim 5 at 2 ft/s):
    // 1 s + 8.5 s + 1 s after identification
    assert!((run.run.time - (t_id + 10.5)).abs() < 0.2, "time {}", run.run.time);
}

#[test]
fn a_lost_maneuver_to_the_safe_trim_is_not_executed_before_identification() {
    let t_id = 2.0;
    let Flown { run, flown } = fly(&HealthMask::lose_maneuver(4, 3), t_id);
    let before: Vec<_> = run.run.samples.iter().filter(|s| s.t < t_id).collect();
    assert!(!before.is_empty());
    for s in &before {
        assert_eq!((flown.trims()[s.mode].id, s.label), (4, COAST), "at t = {} s", s.t);
    }
    let at = run.run.samples.iter().find(|s| s.t >= t_id).unwrap();
    assert!((at.state[0] - (-10.0 + t_id)).abs() < 1e-9, "coasted at 1 ft/s: {:?}", at.state);
    assert_eq!(run.in_safe_trim_s.map(|t| t > t_id), Some(true));
    assert!(run.run.reached(), "{:?}", run.run.outcome);
}

#[test]
fn identification_at_the_failure_flies_the_identified_law_from_the_start() {
    let Flown { run, .. } = fly(&HealthMask::lose_trim(5), 0.0);
    assert_eq!(run.switch_time_s, Some(0.0));
    assert!(run.run.reached());
    // the direct law: 9.5 ft of coasting at 1 ft/s from -10 ft, then the 1 s stop of 0.5 ft
    assert!((run.run.time - 10.5).abs() < 0.2, "time {}", run.run.time);
}
