//! The translation fast path ([`HybridProblem::shifts`]) against the
//! generic action path.

use grid::{Axis, Grid, MAX_DIMS};
use vfguide_dp::{Action, DpError, HybridProblem, InfinityRule, Shift, Silent, Solver, SolverSettings, Termination};

/// A translation-invariant problem that offers its actions as shifts
/// (`fast`) or only through `actions`.
struct Translations {
    grid: Grid,
    shifts: Vec<Vec<Shift>>,
    fast: bool,
}

impl HybridProblem for Translations {
    fn n_modes(&self) -> usize {
        self.shifts.len()
    }
    fn grid(&self) -> &Grid {
        &self.grid
    }
    fn terminal(&self, mode: usize, s: &[f64]) -> Option<f64> {
        (mode == 0 && s.iter().all(|x| x.abs() < 1e-9)).then_some(0.0)
    }
    fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, s: &[f64], mut emit: F) {
        let d = s.len();
        for sh in &self.shifts[mode] {
            let mut to = [0.0; MAX_DIMS];
            for a in 0..d {
                to[a] = s[a] + sh.delta[a];
            }
            emit(Action {
                label: sh.label,
                cost: sh.cost,
                duration: sh.duration,
                to_mode: sh.to_mode,
                to_state: &to[..d],
            });
        }
    }
    fn shifts(&self, mode: usize) -> Option<Vec<Shift>> {
        self.fast.then(|| self.shifts[mode].clone())
    }
}

fn shift(label: u32, cost: f64, to_mode: usize, delta: &[f64]) -> Shift {
    let mut d = [0.0; MAX_DIMS];
    d[..delta.len()].copy_from_slice(delta);
    Shift { label, cost, duration: cost, to_mode, delta: d }
}

/// Solve with and without the fast path under every rule and sweep
/// scheme; values within 1e-9 and the same policy.
fn fast_path_matches_generic(grid: Grid, shifts: Vec<Vec<Shift>>) {
    fast_path_matches_generic_with(grid, shifts, 2);
}

/// [`fast_path_matches_generic`], asserting that more than `1 / share` of the
/// values are finite.
fn fast_path_matches_generic_with(grid: Grid, shifts: Vec<Vec<Shift>>, share: usize) {
    let rules = [InfinityRule::Strict, InfinityRule::Renormalize { min_weight: 1e-6 }];
    for infinity in rules {
        for parallel in [false, true] {
            let settings = SolverSettings { tolerance: 1e-10, parallel, infinity, ..Default::default() };
            let solver = Solver::new(settings).unwrap();
            let fast = Translations { grid: grid.clone(), shifts: shifts.clone(), fast: true };
            let slow = Translations { grid: grid.clone(), shifts: shifts.clone(), fast: false };
            let a = solver.solve(&fast, &mut Silent).unwrap();
            let b = solver.solve(&slow, &mut Silent).unwrap();
            assert_eq!(a.termination, Termination::Converged);
            assert_eq!(b.termination, Termination::Converged);
            let mut finite = 0;
            for (i, (x, y)) in a.values.values().iter().zip(b.values.values()).enumerate() {
                assert!(x == y || (x - y).abs() < 1e-9, "{infinity:?} parallel {parallel}: node {i}: {x} vs {y}");
                finite += x.is_finite() as usize;
            }
            assert!(finite > grid.len() / share, "{infinity:?}: only {finite} finite values");
            assert_eq!(a.policy, b.policy, "{infinity:?} parallel {parallel}");
        }
    }
}

#[test]
fn shift_fast_path_matches_generic_1d() {
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 41).unwrap()]).unwrap();
    let h = 0.05;
    let shifts = vec![
        vec![shift(0, h, 0, &[h]), shift(1, h, 0, &[-h]), shift(2, 0.3, 1, &[0.13]), shift(3, 0.25, 1, &[-0.37])],
        vec![
            shift(0, 2.0 * h, 1, &[-h]),
            shift(4, 0.1, 0, &[0.071]),
            shift(5, 0.2, 0, &[-0.2]),
            shift(6, 0.05, 0, &[3.0]),
        ],
    ];
    fast_path_matches_generic(grid, shifts);
}

/// Every shift moves at least one cell along axis 0, all the same way
/// (`sign`; `rows` cells at least), with mode changes in both directions between three modes:
/// the causal row schedule applies, so the fast path reaches the fixed
/// point in one sweep and confirms it with a second (the mode-by-mode
/// schedule needs a sweep per mode change along a path), with the generic
/// path's values and policy.
fn causal_rows_case(sign: f64, rows: f64) {
    // (with `rows` > 1 the moves along axis 0 are whole cells, so that strict reads reach most nodes)
    let grid = Grid::new(vec![Axis::uniform(-2.0, 2.0, 41).unwrap(), Axis::uniform(-0.8, 0.8, 17).unwrap()]).unwrap();
    let h = 0.1 * sign * rows;
    let f = |x: f64| if rows > 1.0 { (x * rows).round() / rows } else { x };
    let shifts = vec![
        vec![shift(0, 0.1, 0, &[h, 0.0]), shift(1, 0.4, 1, &[f(2.3) * h, 0.1]), shift(2, 0.3, 2, &[h, -0.1])],
        vec![shift(0, 0.2, 1, &[f(1.7) * h, 0.0]), shift(3, 0.1, 0, &[f(1.2) * h, -0.2]), shift(4, 0.1, 2, &[h, 0.1])],
        vec![shift(0, 0.3, 2, &[3.0 * h, 0.0]), shift(5, 0.05, 1, &[f(1.5) * h, -0.1]), shift(6, 0.2, 0, &[h, 0.3])],
    ];
    // (whole-cell moves of at least three rows reach a sixth of this grid)
    fast_path_matches_generic_with(grid.clone(), shifts.clone(), if rows > 1.0 { 6 } else { 2 });
    for parallel in [false, true] {
        let settings = SolverSettings { tolerance: 1e-10, parallel, ..Default::default() };
        let fast = Translations { grid: grid.clone(), shifts: shifts.clone(), fast: true };
        let a = Solver::new(settings.clone()).unwrap().solve(&fast, &mut Silent).unwrap();
        assert_eq!(a.termination, Termination::Converged);
        assert_eq!(a.iterations, 2, "sign {sign} parallel {parallel}: residual {}", a.residual);
        assert_eq!(a.residual, 0.0);
        // the mode-by-mode schedule (generic path) needs more sweeps here
        let slow = Translations { grid: grid.clone(), shifts: shifts.clone(), fast: false };
        let b = Solver::new(settings).unwrap().solve(&slow, &mut Silent).unwrap();
        assert!(b.iterations > 2, "the case must need mode changes: {} sweeps", b.iterations);
    }
}

#[test]
fn causal_rows_reach_the_fixed_point_in_one_sweep_downstream_up() {
    causal_rows_case(1.0, 1.0);
}

/// Every action moves at least three rows: blocks of three rows are read
/// together.
#[test]
fn causal_rows_in_blocks_reach_the_fixed_point_in_one_sweep() {
    causal_rows_case(1.0, 3.0);
    causal_rows_case(-1.0, 3.0);
}

#[test]
fn causal_rows_reach_the_fixed_point_in_one_sweep_downstream_down() {
    causal_rows_case(-1.0, 1.0);
}

#[test]
fn shift_fast_path_matches_generic_2d() {
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap(), Axis::uniform(-0.8, 0.8, 17).unwrap()]).unwrap();
    let h = 0.1;
    let shifts = vec![
        vec![
            shift(0, h, 0, &[h, 0.0]),
            shift(1, h, 0, &[-h, 0.0]),
            shift(2, h, 0, &[0.0, h]),
            shift(3, h, 0, &[0.0, -h]),
            shift(4, 0.2, 1, &[0.13, -0.07]),
        ],
        vec![
            shift(0, 0.15, 1, &[0.0, 0.11]),
            shift(5, 0.3, 0, &[-0.21, 0.05]),
            shift(6, 0.1, 0, &[0.05, -0.3]),
            shift(7, 0.1, 1, &[h, h]),
        ],
    ];
    fast_path_matches_generic(grid, shifts);
}

#[test]
fn bad_shift_cost_is_reported() {
    let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 5).unwrap()]).unwrap();
    let p =
        Translations { grid, shifts: vec![vec![shift(0, 0.5, 0, &[0.5]), shift(9, f64::NAN, 0, &[-0.5])]], fast: true };
    let e = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap_err();
    assert!(matches!(e, DpError::BadCost { label: 9, .. }));
}
