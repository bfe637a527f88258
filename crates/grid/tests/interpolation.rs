//! Multilinear interpolation reproduces multilinear functions on random grids.
//!
//! Multilinear interpolation is exact on the tensor product of the spaces of
//! piecewise-linear functions of each axis. On an ordinary axis we use
//! `phi(x) = x` (affine); on a periodic axis, where `x` itself is not periodic,
//! we use the periodic piecewise-linear interpolant of random node values,
//! which also exercises the wrap-around cell.

use proptest::prelude::*;
use vfguide_grid::{Axis, Grid};

#[derive(Debug, Clone)]
enum AxisCase {
    /// Explicit breakpoints `start + cumsum(gaps)`.
    Explicit { start: f64, gaps: Vec<f64> },
    /// Periodic axis with random node values of the 1-D factor.
    Periodic { min: f64, period: f64, node_values: Vec<f64> },
}

impl AxisCase {
    fn axis(&self) -> Axis {
        match self {
            AxisCase::Explicit { start, gaps } => {
                let mut p = vec![*start];
                for g in gaps {
                    p.push(p[p.len() - 1] + g);
                }
                Axis::explicit(p).unwrap()
            }
            AxisCase::Periodic { min, period, node_values } => {
                Axis::periodic(*min, *period, node_values.len()).unwrap()
            }
        }
    }

    /// The 1-D factor `phi_k` at `x` (computed independently of the crate).
    fn phi(&self, axis: &Axis, x: f64) -> f64 {
        match self {
            AxisCase::Explicit { .. } => x,
            AxisCase::Periodic { min, period, node_values } => {
                let n = node_values.len();
                let s = (x - min).rem_euclid(*period) / period * n as f64;
                let i = (s.floor() as usize).min(n - 1);
                let t = s - i as f64;
                let _ = axis;
                node_values[i] * (1.0 - t) + node_values[(i + 1) % n] * t
            }
        }
    }
}

fn axis_case(periodic: bool) -> BoxedStrategy<AxisCase> {
    if periodic {
        (-180.0..180.0f64, 1.0..400.0f64, prop::collection::vec(-5.0..5.0f64, 2..7))
            .prop_map(|(min, period, node_values)| AxisCase::Periodic { min, period, node_values })
            .boxed()
    } else {
        (-100.0..100.0f64, prop::collection::vec(0.01..10.0f64, 1..6))
            .prop_map(|(start, gaps)| AxisCase::Explicit { start, gaps })
            .boxed()
    }
}

/// 1-4 axes; sometimes one of them (at a random position) is periodic.
fn cases() -> impl Strategy<Value = Vec<AxisCase>> {
    (1usize..=4, prop::option::weighted(0.4, any::<prop::sample::Index>())).prop_flat_map(|(d, periodic)| {
        let p = periodic.map(|i| i.index(d));
        (0..d).map(|k| axis_case(p == Some(k))).collect::<Vec<_>>()
    })
}

/// `f(x) = sum over subsets S of c_S prod_{k in S} phi_k(x_k)`.
fn eval(cases: &[AxisCase], axes: &[Axis], coef: &[f64], x: &[f64]) -> (f64, f64) {
    let d = cases.len();
    let phi: Vec<f64> = (0..d).map(|k| cases[k].phi(&axes[k], x[k])).collect();
    let (mut sum, mut mag) = (0.0, 0.0);
    for (mask, c) in coef.iter().enumerate().take(1 << d) {
        let term = (0..d).filter(|k| mask >> k & 1 == 1).fold(*c, |acc, k| acc * phi[k]);
        sum += term;
        mag += term.abs();
    }
    (sum, mag)
}

/// A query coordinate from a unit sample: inside the domain, on its ends, or
/// several periods away on a periodic axis.
fn coord(axis: &Axis, u: f64, pick: u8) -> f64 {
    match (axis.period(), pick % 8) {
        (Some(p), 0) => axis.min() + (u * 6.0 - 3.0) * p,
        (Some(p), _) => axis.min() + u * p,
        (None, 0) => axis.min(),
        (None, 1) => axis.max(),
        (None, 2) => axis.points()[(u * (axis.len() - 1) as f64).round() as usize],
        (None, _) => axis.min() + u * (axis.max() - axis.min()),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn multilinear_functions_are_reproduced(
        cases in cases(),
        coef in prop::collection::vec(-10.0..10.0f64, 16),
        queries in prop::collection::vec((prop::collection::vec(0.0..=1.0f64, 4), prop::collection::vec(any::<u8>(), 4)), 1..20),
    ) {
        let axes: Vec<Axis> = cases.iter().map(AxisCase::axis).collect();
        let grid = Grid::new(axes.clone()).unwrap();
        let values: Vec<f64> = (0..grid.len()).map(|n| eval(&cases, &axes, &coef, &grid.coords(n)).0).collect();
        for (us, picks) in &queries {
            let x: Vec<f64> = axes.iter().enumerate().map(|(k, a)| coord(a, us[k], picks[k])).collect();
            let (want, mag) = eval(&cases, &axes, &coef, &x);
            let got = grid.interpolate(&values, &x);
            prop_assert!(!got.is_nan());
            prop_assert!((got - want).abs() <= 1e-9 * (1.0 + mag), "x = {:?}: got {}, want {}", x, got, want);
            let (g2, grad) = grid.interpolate_with_gradient(&values, &x);
            prop_assert!((g2 - want).abs() <= 1e-9 * (1.0 + mag));
            prop_assert!(grad.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn never_nan_with_infinite_nodes_or_outside_queries(
        cases in cases(),
        node_values in prop::collection::vec(prop_oneof![4 => -1e6..1e6f64, 1 => Just(f64::INFINITY)], 1296),
        queries in prop::collection::vec(prop::collection::vec(prop_oneof![
            8 => -300.0..300.0f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::NEG_INFINITY),
        ], 4), 1..20),
    ) {
        let axes: Vec<Axis> = cases.iter().map(AxisCase::axis).collect();
        let grid = Grid::new(axes).unwrap();
        let values = &node_values[..grid.len()];
        for q in &queries {
            let x = &q[..grid.dim()];
            let v = grid.interpolate(values, x);
            prop_assert!(!v.is_nan(), "NaN at {:?}", x);
            if !grid.contains(x) {
                prop_assert_eq!(v, f64::INFINITY);
            }
            let (g, grad) = grid.interpolate_with_gradient(values, x);
            prop_assert!(!g.is_nan() && grad.iter().all(|d| !d.is_nan()));
        }
    }
}
