//! Instantaneous switches ([`HybridProblem::switches`]) as a closure at
//! each node.

use grid::{Axis, Grid};
use vfguide_dp::{Action, DpError, HybridProblem, InfinityRule, Silent, Solver, SolverSettings, Switch, Termination};

/// 1-D, mode 0 moves right and mode 1 left by `step` (cost `step`),
/// mode 2 does not move; switches between them (emitted by `actions`
/// too) with the given costs; goal x = 0 in `goal_mode`, or
/// `|x| <= goal_tol`.
struct Switching {
    grid: Grid,
    step: f64,
    switches: Vec<Vec<Switch>>,
    goal_mode: usize,
    goal_tol: f64,
    /// Offer the switches to the solver (`false`: only as actions).
    closure: bool,
}

impl HybridProblem for Switching {
    fn n_modes(&self) -> usize {
        self.switches.len()
    }
    fn grid(&self) -> &Grid {
        &self.grid
    }
    fn terminal(&self, mode: usize, s: &[f64]) -> Option<f64> {
        (mode == self.goal_mode && s[0].abs() <= self.goal_tol + 1e-12).then_some(0.0)
    }
    fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, s: &[f64], mut emit: F) {
        let dir = [1.0, -1.0, 0.0][mode];
        if dir != 0.0 {
            let to = [s[0] + dir * self.step];
            emit(Action { label: 0, cost: self.step, duration: self.step, to_mode: mode, to_state: &to });
        }
        for sw in &self.switches[mode] {
            emit(Action { label: sw.label, cost: sw.cost, duration: 0.0, to_mode: sw.to_mode, to_state: s });
        }
    }
    fn switches(&self, mode: usize) -> std::borrow::Cow<'_, [Switch]> {
        if self.closure {
            std::borrow::Cow::Borrowed(&self.switches[mode])
        } else {
            std::borrow::Cow::Borrowed(&[])
        }
    }
}

fn sw(label: u32, cost: f64, to_mode: usize) -> Switch {
    Switch { label, cost, to_mode }
}

#[test]
fn zero_cost_switches_are_a_closure() {
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 41).unwrap()]).unwrap();
    let switches = vec![vec![sw(1, 0.0, 1)], vec![sw(2, 0.0, 0)], vec![sw(3, 0.0, 0), sw(4, 0.0, 1)]];
    let mk = |closure| Switching {
        grid: grid.clone(),
        step: 0.05,
        switches: switches.clone(),
        goal_mode: 0,
        goal_tol: 0.0,
        closure,
    };
    for infinity in [InfinityRule::Strict, InfinityRule::Renormalize { min_weight: 1e-6 }] {
        let settings = SolverSettings { tolerance: 1e-12, infinity, ..Default::default() };
        let closed = Solver::new(settings.clone()).unwrap().solve(&mk(true), &mut Silent).unwrap();
        let iterated = Solver::new(settings).unwrap().solve(&mk(false), &mut Silent).unwrap();
        assert_eq!(closed.termination, Termination::Converged);
        assert_eq!(iterated.termination, Termination::Converged);
        // the closure needs no sweep per switch
        assert!(closed.iterations <= 3, "{} sweeps", closed.iterations);
        assert!(closed.iterations < iterated.iterations, "{} vs {}", closed.iterations, iterated.iterations);
        for node in 0..grid.len() {
            let x = grid.coords(node)[0];
            for q in 0..3 {
                let j = closed.values.at(q, node);
                assert!((j - x.abs()).abs() < 1e-9, "mode {q} x {x}: {j}");
                assert!((iterated.values.at(q, node) - j).abs() < 1e-9);
            }
            // the moving modes keep their own action on ties
            if x > 0.0 {
                assert_eq!(closed.policy[41 + node], 0, "x {x}");
                assert_eq!(closed.policy[node], 1, "x {x}");
            } else if x < 0.0 {
                assert_eq!(closed.policy[node], 0, "x {x}");
                assert_eq!(closed.policy[41 + node], 2, "x {x}");
            }
            // the resting mode switches to a moving one, whose label is its
            // own action or a switch to the other moving one: no cycle
            let p2 = closed.policy[82 + node];
            assert!(p2 == 3 || p2 == 4, "x {x}: {p2}");
        }
    }
}

#[test]
fn switch_chains_add_their_costs() {
    // 2 -> 1 -> 0 costs 0.25 + 0.5; 2 -> 0 directly costs 1
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
    let switches = vec![vec![], vec![sw(1, 0.5, 0)], vec![sw(2, 1.0, 0), sw(3, 0.25, 1)]];
    let p = Switching { grid: grid.clone(), step: 0.1, switches, goal_mode: 0, goal_tol: 0.0, closure: true };
    let s = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap();
    assert_eq!(s.termination, Termination::Converged);
    for node in 0..21 {
        let x = grid.coords(node)[0];
        // mode 0 only moves right; mode 1 moves left to the origin and switches
        let j0 = if x <= 0.0 { -x } else { f64::INFINITY };
        let j1 = if x >= 0.0 { x + 0.5 } else { 0.5 + j0 };
        let j2 = (0.25 + j1).min(1.0 + j0);
        for (q, want) in [(0, j0), (1, j1), (2, j2)] {
            let got = s.values.at(q, node);
            assert!(got == want || (got - want).abs() < 1e-9, "mode {q} x {x}: {got} vs {want}");
        }
        if x < -0.3 {
            // 0.25 + 0.5 beats 1: the first switch of the chain
            assert_eq!(s.policy[42 + node], 3, "x {x}");
        }
    }
}

#[test]
fn an_action_ending_where_a_switch_reaches_the_goal_ends_there() {
    // mode 0 moves right by 0.13 between nodes 0.1 apart; the goal is
    // mode 1 within 0.05 of the origin, a free switch away
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
    let switches = vec![vec![sw(1, 0.0, 1)], vec![], vec![]];
    let p = Switching { grid: grid.clone(), step: 0.13, switches, goal_mode: 1, goal_tol: 0.05, closure: true };
    let settings = SolverSettings { infinity: InfinityRule::Renormalize { min_weight: 1e-6 }, ..Default::default() };
    let s = Solver::new(settings).unwrap().solve(&p, &mut Silent).unwrap();
    // from -0.1 one step lands at 0.03: in the goal after the switch
    let node = grid.axes()[0].nearest(-0.1).unwrap();
    assert!((s.values.at(0, node) - 0.13).abs() < 1e-12, "{}", s.values.at(0, node));
    assert_eq!(s.policy[node], 0);
    // at the origin mode 0 switches into the goal
    let o = grid.axes()[0].nearest(0.0).unwrap();
    assert_eq!(s.values.at(0, o), 0.0);
    assert_eq!(s.policy[o], 1);
}

#[test]
fn bad_switches_are_reported() {
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 5).unwrap()]).unwrap();
    for (bad, cost, to) in [(vec![sw(5, -1.0, 1)], -1.0, 1), (vec![sw(5, 0.0, 7)], 0.0, 7)] {
        let p = Switching {
            grid: grid.clone(),
            step: 0.5,
            switches: vec![bad, vec![], vec![]],
            goal_mode: 0,
            goal_tol: 0.0,
            closure: true,
        };
        let e = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap_err();
        assert_eq!(e, DpError::BadSwitch { mode: 0, label: 5, to_mode: to, cost });
    }
}
