//! The order of a Gauss-Seidel sweep of the horizontal-plane kernel: runs
//! of heading slices, each in the causal order of its direction of travel
//! (module docs of `guidance::plane`).

use std::sync::atomic::{AtomicU32, AtomicU64, AtomicUsize, Ordering};

use dp::NO_ACTION;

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
    /// smaller). When `parallel`, each run is split into bands of y, one
    /// per thread ([`Kernel::sweep_run`]).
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
        let n_runs = self.runs.len();
        let bands = if parallel { rayon::current_num_threads().clamp(1, self.ny) } else { 1 };
        let mut worst: f64 = 0.0;
        for ri in 0..n_runs {
            let run = if back { n_runs - 1 - ri } else { ri };
            worst = worst.max(self.sweep_run(values, policy, choice, run, back, bands, bellman));
        }
        worst
    }

    /// One run of heading slices (`self.runs[run]`) in its causal order,
    /// split into `bands` bands of y (consecutive in the run's y order), one
    /// thread each, which go through the rows of constant x in the run's x
    /// order; a band starts a row only once the band before it has finished
    /// that row. So every band reads the rows the bands before it have
    /// already swept, as the one-thread sweep (which goes row by row, the
    /// whole of y in each) does, and the sweeps to convergence stay those
    /// of one thread; the bands before it may also be ahead, which only
    /// gives it newer values. (Rows split over the threads, as before,
    /// raced: a row often read a neighbour row another thread had not
    /// reached yet, and two-thread solves took a sweep or two more.)
    #[allow(clippy::too_many_arguments)]
    fn sweep_run(
        &self,
        values: &[AtomicU64],
        policy: &[AtomicU32],
        choice: &[AtomicU32],
        run: usize,
        back: bool,
        bands: usize,
        bellman: bool,
    ) -> f64 {
        let (k0, k1, rx, ry) = self.runs[run];
        let (nx, ny) = (self.nx, self.ny);
        // rows finished per band
        let done: Vec<AtomicUsize> = (0..bands).map(|_| AtomicUsize::new(0)).collect();
        let band = |b: usize| {
            let mut worst: f64 = 0.0;
            let mut own = vec![0.0; self.m];
            let mut lab = vec![NO_ACTION; self.m];
            let mut ch = vec![NONE; self.m];
            let (j0, j1) = (b * ny / bands, (b + 1) * ny / bands);
            for r in 0..nx {
                if b > 0 {
                    wait_for(&done[b - 1], r);
                }
                let i = if rx { nx - 1 - r } else { r };
                for jj in j0..j1 {
                    let j = if ry { ny - 1 - jj } else { jj };
                    for kk in 0..k1 - k0 {
                        let k = if back { k1 - 1 - kk } else { k0 + kk };
                        let node = (i * ny + j) * self.nk + k;
                        let d = if bellman {
                            self.update(values, policy, choice, node, (i, j, k), &mut own, &mut lab, &mut ch)
                        } else {
                            self.evaluate(values, choice, node, (i, j, k), &mut own)
                        };
                        worst = worst.max(d);
                    }
                }
                done[b].store(r + 1, Ordering::Release);
            }
            worst
        };
        chain(0, bands, &band)
    }
}

/// Run `band(b)` for every band from `b` on, each on its own task: the
/// first on this thread, the others forked after it ([`rayon::join`] runs
/// its first closure here at once, so a band that waits for the one before
/// it waits for a band that is already running, never for one queued
/// behind it on the same thread).
fn chain<F: Fn(usize) -> f64 + Sync>(b: usize, bands: usize, band: &F) -> f64 {
    if b + 1 >= bands {
        return band(b);
    }
    let (x, y) = rayon::join(|| band(b), || chain(b + 1, bands, band));
    x.max(y)
}

/// Wait until `done` (rows finished by the band before) is past `row`.
#[inline]
fn wait_for(done: &AtomicUsize, row: usize) {
    let mut spins = 0u32;
    while done.load(Ordering::Acquire) <= row {
        if spins < 1 << 12 {
            std::hint::spin_loop();
            spins += 1;
        } else {
            std::thread::yield_now();
        }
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
