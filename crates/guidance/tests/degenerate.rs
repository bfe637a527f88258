//! Degenerate problems are clear errors from `check_problem`, which
//! `vfguide solve` calls before solving (issue 9, numerical hygiene).

use automaton::{Automaton, Kinematics, ManeuverModel, Trim};
use grid::{Axis, Grid};
use vfguide_guidance::{check_problem, CoastRule, Goal, ProblemError};

fn line() -> Automaton {
    let trims: Vec<Trim> = [-1.0, 0.0, 1.0].iter().enumerate().map(|(i, &v)| Trim::new(i as u32 + 1, v)).collect();
    let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
    Automaton::fully_connected("line", Kinematics::Line, model, trims).unwrap()
}

fn goal() -> Goal {
    Goal { trims: vec![1], position_tolerance: 0.0, heading_tolerance_deg: 0.0 }
}

fn grid(min: f64, max: f64) -> Grid {
    Grid::new(vec![Axis::uniform(min, max, 11).unwrap().named("x [ft]")]).unwrap()
}

#[test]
fn a_well_posed_problem_passes() {
    check_problem(&line(), &grid(-5.0, 5.0), &goal(), CoastRule::ToNextNode).unwrap();
    check_problem(&line(), &grid(0.0, 5.0), &goal(), CoastRule::Fixed(0.1)).unwrap();
}

#[test]
fn a_goal_outside_the_domain_is_an_error_naming_the_axis() {
    let e = check_problem(&line(), &grid(1.0, 5.0), &goal(), CoastRule::ToNextNode).unwrap_err();
    assert!(matches!(e, ProblemError::GoalOutside { .. }));
    let m = e.to_string();
    assert!(m.contains("x [ft]") && m.contains("[1, 5]") && m.contains("contain 0"), "{m}");
}

#[test]
fn a_coasting_step_of_zero_is_an_error() {
    for rule in [
        CoastRule::Fixed(0.0),
        CoastRule::Fixed(-1.0),
        CoastRule::Fixed(f64::NAN),
        CoastRule::Geometric { min_s: 0.0, max_s: 8.0, ratio: 2.0 },
        CoastRule::Geometric { min_s: 1.0, max_s: 8.0, ratio: 1.0 },
    ] {
        let e = check_problem(&line(), &grid(-5.0, 5.0), &goal(), rule).unwrap_err();
        assert!(matches!(e, ProblemError::Coast { .. }), "{rule:?}: {e}");
        assert!(e.to_string().contains("> 0 s"), "{e}");
    }
}

#[test]
fn bad_goals_and_dimensions_are_errors() {
    let g = grid(-5.0, 5.0);
    let none = Goal { trims: vec![], ..goal() };
    assert!(matches!(check_problem(&line(), &g, &none, CoastRule::ToNextNode), Err(ProblemError::GoalTrims { .. })));
    let missing = Goal { trims: vec![7], ..goal() };
    assert!(matches!(check_problem(&line(), &g, &missing, CoastRule::ToNextNode), Err(ProblemError::GoalTrims { .. })));
    let neg = Goal { position_tolerance: -1.0, ..goal() };
    assert!(matches!(check_problem(&line(), &g, &neg, CoastRule::ToNextNode), Err(ProblemError::GoalTolerance { .. })));
    let two = Grid::new(vec![Axis::uniform(-1.0, 1.0, 3).unwrap(), Axis::uniform(-1.0, 1.0, 3).unwrap()]).unwrap();
    let e = check_problem(&line(), &two, &goal(), CoastRule::ToNextNode).unwrap_err();
    assert!(matches!(e, ProblemError::Dimension { grid: 2, state: 1, .. }), "{e}");
}
