//! A cheap lower bound of a value table that grows with the distance from
//! the goal: lets the guidance law skip options that cannot win without
//! reading the table (one square root instead of a multilinear read).

use crate::ValueTable;

/// `J(x) >= floor + slope * max(0, |p| - radius)` for every strict
/// multilinear read of one mode of a table, where `p` is the part of `x`
/// on the leading non-periodic axes (at most two: the position of a
/// horizontal- or vertical-plane problem, the position of a line).
///
/// Built from the stored values alone, so it holds for any table: `floor`
/// is the smallest finite value, and `radius` and `slope` are fitted so that
/// the bound holds at every node. It then holds between nodes too: a strict
/// multilinear read is a convex combination of corner values whose weights
/// reproduce the position, and the bound is a convex function of the
/// position (Jensen's inequality). Reads that renormalise over finite corners
/// are not such combinations; for them use [`RadialBound::floor`] alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadialBound {
    /// Smallest finite value of the mode (`0` if none is finite).
    pub floor: f64,
    /// Distance from the origin within which only `floor` is claimed.
    pub radius: f64,
    /// Growth of the bound per unit of distance beyond `radius` (`>= 0`).
    pub slope: f64,
    /// Leading axes that make up the position (0 to 2).
    pub dims: usize,
}

impl RadialBound {
    /// The bound at `x` (a state of the table's grid).
    #[inline]
    pub fn at(&self, x: &[f64]) -> f64 {
        let d = match self.dims {
            1 => x[0].abs(),
            // (no overflow to guard against at grid coordinates: plain sqrt, not hypot)
            2 => (x[0] * x[0] + x[1] * x[1]).sqrt(),
            _ => return self.floor,
        };
        if d > self.radius {
            self.floor + self.slope * (d - self.radius)
        } else {
            self.floor
        }
    }

    /// Whether the bound at `x` is at least `level`: `self.at(x) >= level`
    /// up to rounding, without the square root (the guidance law asks this
    /// of every option it may skip).
    #[inline]
    pub fn at_least(&self, x: &[f64], level: f64) -> bool {
        if level <= self.floor {
            return true;
        }
        if self.slope <= 0.0 {
            return false;
        }
        // floor + slope * (d - radius) >= level  <=>  slope * d >= reach (> 0), no division
        let reach = self.slope * self.radius + (level - self.floor);
        match self.dims {
            1 => self.slope * x[0].abs() >= reach,
            2 => self.slope * self.slope * (x[0] * x[0] + x[1] * x[1]) >= reach * reach,
            _ => false,
        }
    }

    /// The bound of `mode` of `table`.
    ///
    /// # Panics
    /// If `mode >= table.modes()`.
    pub fn of(table: &ValueTable, mode: usize) -> Self {
        let grid = table.grid();
        let axes = grid.axes();
        let dims = axes.iter().take(2).take_while(|a| a.period().is_none()).count();
        let values = table.mode(mode);
        let floor = values.iter().copied().filter(|v| v.is_finite()).fold(f64::INFINITY, f64::min);
        let floor = if floor.is_finite() { floor } else { 0.0 };
        let none = Self { floor, radius: 0.0, slope: 0.0, dims };
        if dims == 0 {
            return none;
        }
        // the smallest value over every node of each position (the other axes
        // are contiguous blocks), with its distance from the origin
        let block = grid.strides()[dims - 1];
        let p0 = axes[0].points();
        let p1: &[f64] = if dims == 2 { axes[1].points() } else { &[0.0] };
        let mut pts: Vec<(f64, f64)> = Vec::with_capacity(p0.len() * p1.len());
        for (b, chunk) in values.chunks_exact(block).enumerate() {
            let (i0, i1) = (b / p1.len(), b % p1.len());
            let m = chunk.iter().copied().fold(f64::INFINITY, f64::min);
            if m.is_finite() {
                pts.push(((p0[i0] * p0[i0] + p1[i1] * p1[i1]).sqrt(), m - floor));
            }
        }
        if pts.is_empty() {
            return none;
        }
        // the radius that gives the largest bound at the median distance:
        // candidates from the farthest node at the floor outwards
        let r0 = pts.iter().filter(|p| p.1 <= 0.0).map(|p| p.0).fold(0.0, f64::max);
        let mut ds: Vec<f64> = pts.iter().map(|p| p.0).collect();
        ds.sort_by(f64::total_cmp);
        let median = ds[ds.len() / 2];
        let mut best = none;
        let mut best_at_median = 0.0;
        for k in 0..=32 {
            let radius = r0 + (median - r0).max(0.0) * k as f64 / 64.0;
            let slope = pts.iter().filter(|p| p.0 > radius).map(|p| p.1 / (p.0 - radius)).fold(f64::INFINITY, f64::min);
            if !slope.is_finite() {
                continue;
            }
            // (a hair below the fit: the bound must not exceed a value by rounding)
            let slope = slope.max(0.0) * (1.0 - 1e-9);
            let at_median = slope * (median - radius).max(0.0);
            if at_median > best_at_median {
                best_at_median = at_median;
                best = Self { floor, radius, slope, dims };
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Axis, Grid};

    fn table(f: impl Fn(f64, f64, f64) -> f64) -> ValueTable {
        let g = Grid::new(vec![
            Axis::uniform(-100.0, 100.0, 41).unwrap(),
            Axis::uniform(-100.0, 100.0, 41).unwrap(),
            Axis::periodic(0.0, 360.0, 12).unwrap(),
        ])
        .unwrap();
        let mut v = Vec::with_capacity(g.len());
        let mut c = [0.0; 3];
        for n in 0..g.len() {
            g.node_coords(n, &mut c);
            v.push(f(c[0], c[1], c[2]));
        }
        ValueTable::new(g, 1, v).unwrap()
    }

    #[test]
    fn holds_at_every_read_and_is_tight_for_a_cone() {
        // a time-to-go cone at 50 ft/s outside a 10 ft goal, plus a heading term
        let t = table(|x, y, psi| (x.hypot(y) - 10.0).max(0.0) / 50.0 + (psi / 360.0));
        let b = RadialBound::of(&t, 0);
        assert_eq!(b.dims, 2);
        assert!(b.slope > 0.9 / 50.0 && b.slope <= 1.0 / 50.0, "{b:?}");
        let mut worst: f64 = f64::INFINITY;
        for i in 0..2000 {
            let q = i as f64;
            let x = [((q * 0.7371).fract() - 0.5) * 200.0, ((q * 0.3119).fract() - 0.5) * 200.0, (q * 7.3) % 360.0];
            worst = worst.min(t.interpolate(0, &x) - b.at(&x));
        }
        assert!(worst >= 0.0, "bound above a read by {}", -worst);
    }

    #[test]
    fn at_least_agrees_with_at() {
        let cases = [
            RadialBound { floor: 2.0, radius: 10.0, slope: 0.02, dims: 2 },
            RadialBound { floor: 0.0, radius: 0.0, slope: 1.5, dims: 1 },
            RadialBound { floor: 1.0, radius: 5.0, slope: 0.0, dims: 2 },
            RadialBound { floor: 1.0, radius: 5.0, slope: 0.3, dims: 0 },
        ];
        for b in cases {
            for i in 0..4000 {
                let q = i as f64;
                let x = [((q * 0.7371).fract() - 0.5) * 400.0, ((q * 0.3119).fract() - 0.5) * 400.0, 0.0];
                let level = (q * 0.1713).fract() * 8.0 - 1.0;
                let v = b.at(&x);
                // (a level within rounding of the bound may go either way)
                if (v - level).abs() > 1e-9 {
                    assert_eq!(b.at_least(&x, level), v >= level, "{b:?} at {x:?}, level {level}, bound {v}");
                }
            }
        }
    }

    #[test]
    fn periodic_leading_axis_or_negative_values_give_a_flat_bound() {
        let g = Grid::new(vec![Axis::periodic(0.0, 360.0, 8).unwrap(), Axis::uniform(0.0, 1.0, 3).unwrap()]).unwrap();
        let t = ValueTable::new(g, 1, (0..24).map(|i| i as f64 - 5.0).collect()).unwrap();
        let b = RadialBound::of(&t, 0);
        assert_eq!((b.dims, b.slope, b.floor), (0, 0.0, -5.0));
        assert_eq!(b.at(&[10.0, 0.5]), -5.0);
    }

    #[test]
    fn unreached_table_claims_nothing_beyond_zero() {
        let t = table(|_, _, _| f64::INFINITY);
        let b = RadialBound::of(&t, 0);
        assert_eq!(b.at(&[50.0, 50.0, 0.0]), 0.0);
    }
}
