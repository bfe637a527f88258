//! The order of a Gauss-Seidel sweep of the horizontal-plane kernel: runs
//! of heading slices, each in the causal order of its direction of travel
//! (module docs of `guidance::plane`).

use std::sync::atomic::{AtomicU32, AtomicU64, AtomicUsize, Ordering};

use dp::NO_ACTION;
use rayon::prelude::*;

use super::{Kernel, NONE};

impl Kernel<'_, '_> {
    /// One Gauss-Seidel sweep over all nodes, every mode at each node, then
    /// the switch closure; returns the largest change. The nodes go run by
    /// run of heading slices ([`heading_runs`]), each run in the causal
    /// order of its direction of travel (a node heading into +x is updated
    /// after the nodes at larger x, which its forward moves read), the
    /// slices of a run innermost (the storage order), and the runs and the
    /// slices within them forwards on even sweeps and backwards on odd ones
    /// (a left turn reads slices of larger heading, a right turn of
    /// smaller). Within a run, rows of constant x are split over the threads
    /// when `parallel`.
    pub(super) fn sweep(
        &self,
        values: &[AtomicU64],
        policy: &[AtomicU32],
        choice: &[AtomicU32],
        order: usize,
        parallel: bool,
        bellman: bool,
    ) -> f64 {
        let back = order % 2 == 1;
        let mut worst: f64 = 0.0;
        let n_runs = self.runs.len();
        for ri in 0..n_runs {
            let (k0, k1, rx, ry) = self.runs[if back { n_runs - 1 - ri } else { ri }];
            let next = AtomicUsize::new(0);
            let rows = self.nx;
            let worker = || {
                let mut worst: f64 = 0.0;
                let mut own = vec![0.0; self.m];
                let mut lab = vec![NO_ACTION; self.m];
                let mut ch = vec![NONE; self.m];
                loop {
                    let r = next.fetch_add(1, Ordering::Relaxed);
                    if r >= rows {
                        break;
                    }
                    let i = if rx { rows - 1 - r } else { r };
                    for jj in 0..self.ny {
                        let j = if ry { self.ny - 1 - jj } else { jj };
                        for kk in 0..k1 - k0 {
                            let k = if back { k1 - 1 - kk } else { k0 + kk };
                            let node = (i * self.ny + j) * self.nk + k;
                            let d = if bellman {
                                self.update(values, policy, choice, node, (i, j, k), &mut own, &mut lab, &mut ch)
                            } else {
                                self.evaluate(values, choice, node, (i, j, k), &mut own)
                            };
                            worst = worst.max(d);
                        }
                    }
                }
                worst
            };
            let w = if parallel {
                let threads = rayon::current_num_threads().max(1);
                (0..threads).into_par_iter().map(|_| worker()).reduce(|| 0.0, f64::max)
            } else {
                worker()
            };
            worst = worst.max(w);
        }
        worst
    }
}

/// Runs of consecutive heading slices whose forward direction has the same
/// signs on x and y (a zero component fits either).
pub(super) fn heading_runs(psi: &[f64]) -> Vec<(usize, usize, bool, bool)> {
    let mut runs: Vec<(usize, usize, Option<bool>, Option<bool>)> = Vec::new();
    for (k, &h) in psi.iter().enumerate() {
        let (s, c) = h.to_radians().sin_cos();
        let sign = |v: f64| if v.abs() < 1e-9 { None } else { Some(v > 0.0) };
        let (rx, ry) = (sign(c), sign(s));
        let fits = |a: Option<bool>, b: Option<bool>| a.is_none() || b.is_none() || a == b;
        match runs.last_mut() {
            Some(r) if fits(r.2, rx) && fits(r.3, ry) => {
                r.1 = k + 1;
                r.2 = r.2.or(rx);
                r.3 = r.3.or(ry);
            }
            _ => runs.push((k, k + 1, rx, ry)),
        }
    }
    runs.into_iter().map(|(a, b, x, y)| (a, b, x.unwrap_or(false), y.unwrap_or(false))).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The heading runs cover every slice once, in order, and within a run
    /// every slice's direction of travel has the run's signs (a zero
    /// component fits either): four quadrant runs for 72 slices from 0 deg,
    /// five from -180 deg (the run of headings between -90 and 0 deg and
    /// the one that starts at 0 deg are not joined across the wrap).
    #[test]
    fn heading_runs_split_the_slices_by_quadrant() {
        for (min, count) in [(0.0, 4), (-180.0, 4), (2.5, 4), (-7.5, 5)] {
            let psi: Vec<f64> = (0..72).map(|k| min + 5.0 * k as f64).collect();
            let runs = heading_runs(&psi);
            assert_eq!(runs.len(), count, "from {min} deg: {runs:?}");
            assert_eq!(runs[0].0, 0);
            assert_eq!(runs.last().unwrap().1, 72);
            for w in runs.windows(2) {
                assert_eq!(w[0].1, w[1].0);
            }
            for &(k0, k1, rx, ry) in &runs {
                for &h in &psi[k0..k1] {
                    let (s, c) = h.to_radians().sin_cos();
                    assert!(c.abs() < 1e-9 || (c > 0.0) == rx, "{h} deg in {k0}..{k1}");
                    assert!(s.abs() < 1e-9 || (s > 0.0) == ry, "{h} deg in {k0}..{k1}");
                }
            }
        }
    }
}
