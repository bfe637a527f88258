//! The order of a Gauss-Seidel sweep of the horizontal-plane kernel: runs
//! of heading slices, each in the causal order of its direction of travel
//! (module docs of `guidance::plane`).

use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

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
    /// smaller). When `parallel` with two threads or more, two runs that are
    /// not neighbours go at once ([`run_pairs`]), each on its share of the
    /// threads, and a run's rows of constant x are split over the threads
    /// it has (with one, they go in order); below four runs the runs go one
    /// by one with their rows split over all threads.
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
        let run_at = |ri: usize| if back { n_runs - 1 - ri } else { ri };
        let threads = if parallel { rayon::current_num_threads().max(1) } else { 1 };
        let sweep_run = |run: usize, rows: &RowClaims, from_back: bool, workers: usize| {
            self.sweep_run(values, policy, choice, run, back, (rows, from_back), workers, bellman)
        };
        let mut worst: f64 = 0.0;
        match run_pairs(n_runs) {
            // two runs at a time, each on half the threads: a run's rows go in causal order
            // on one thread, so its straight moves read this sweep's values (rows split over
            // threads within a run read neighbour rows another thread has not reached yet);
            // a thread done with its run takes the other run's rows from the far end
            Some(pairs) if threads >= 2 => {
                let half = threads / 2;
                for (a, b) in pairs {
                    let (a, b) = (run_at(a), b.map(run_at));
                    let ra = RowClaims::new(self.nx);
                    let w = match b {
                        Some(b) => {
                            let rb = RowClaims::new(self.nx);
                            let (wa, wb) = rayon::join(
                                || sweep_run(a, &ra, false, half).max(sweep_run(b, &rb, true, half)),
                                || {
                                    sweep_run(b, &rb, false, threads - half).max(sweep_run(
                                        a,
                                        &ra,
                                        true,
                                        threads - half,
                                    ))
                                },
                            );
                            wa.max(wb)
                        }
                        None => sweep_run(a, &ra, false, threads),
                    };
                    worst = worst.max(w);
                }
            }
            _ => {
                for ri in 0..n_runs {
                    worst = worst.max(sweep_run(run_at(ri), &RowClaims::new(self.nx), false, threads));
                }
            }
        }
        worst
    }

    /// One run of heading slices (`self.runs[run]`) in its causal order: its
    /// rows of constant x as claimed from `rows` (from the far end of the
    /// order when `from_back`), by `workers` threads.
    #[allow(clippy::too_many_arguments)]
    fn sweep_run(
        &self,
        values: &[AtomicU64],
        policy: &[AtomicU32],
        choice: &[AtomicU32],
        run: usize,
        back: bool,
        (rows, from_back): (&RowClaims, bool),
        workers: usize,
        bellman: bool,
    ) -> f64 {
        let (k0, k1, rx, ry) = self.runs[run];
        let nx = self.nx;
        let worker = || {
            let mut worst: f64 = 0.0;
            let mut own = vec![0.0; self.m];
            let mut lab = vec![NO_ACTION; self.m];
            let mut ch = vec![NONE; self.m];
            while let Some(r) = rows.claim(from_back) {
                let i = if rx { nx - 1 - r } else { r };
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
        if workers > 1 {
            (0..workers).into_par_iter().map(|_| worker()).reduce(|| 0.0, f64::max)
        } else {
            worker()
        }
    }
}

/// The rows of one run left to sweep, claimed from the front of its causal
/// order by the threads it belongs to and from the back by a thread done
/// with its own run: `front << 32 | back`, the counts claimed at each end.
pub(super) struct RowClaims {
    state: AtomicU64,
    rows: u64,
}

impl RowClaims {
    pub(super) fn new(rows: usize) -> Self {
        Self { state: AtomicU64::new(0), rows: rows as u64 }
    }

    /// The next row (position in the causal order) from the front, or from
    /// the back; `None` once every row is claimed.
    #[inline]
    pub(super) fn claim(&self, from_back: bool) -> Option<usize> {
        let mut s = self.state.load(Ordering::Relaxed);
        loop {
            let (f, b) = (s >> 32, s & 0xFFFF_FFFF);
            if f + b >= self.rows {
                return None;
            }
            let next = if from_back { s + 1 } else { s + (1 << 32) };
            match self.state.compare_exchange_weak(s, next, Ordering::Relaxed, Ordering::Relaxed) {
                Ok(_) => return Some(if from_back { (self.rows - 1 - b) as usize } else { f as usize }),
                Err(now) => s = now,
            }
        }
    }
}

/// With at least four runs, the pairs of runs (by position in the sweep)
/// that are swept at the same time: `i` with `i + ceil(runs / 2)`, so that
/// no two runs of a pair are neighbours on the circle of headings (a short
/// turn reads the neighbouring run; the pairs share only long turns). The
/// last pair of an odd count has one run. `None` below four runs.
pub(super) fn run_pairs(runs: usize) -> Option<Vec<(usize, Option<usize>)>> {
    if runs < 4 {
        return None;
    }
    let h = runs.div_ceil(2);
    Some((0..h).map(|i| (i, (i + h < runs).then_some(i + h))).collect())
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
    /// Runs swept together are never neighbours on the circle of headings,
    /// and every run is in exactly one pair.
    #[test]
    fn run_pairs_never_pair_neighbours() {
        assert_eq!(run_pairs(3), None);
        assert_eq!(run_pairs(4), Some(vec![(0, Some(2)), (1, Some(3))]));
        assert_eq!(run_pairs(5), Some(vec![(0, Some(3)), (1, Some(4)), (2, None)]));
        for runs in 4..12 {
            let pairs = run_pairs(runs).unwrap();
            let mut seen = vec![0; runs];
            for &(a, b) in &pairs {
                seen[a] += 1;
                if let Some(b) = b {
                    seen[b] += 1;
                    let gap = a.abs_diff(b);
                    assert!(gap != 1 && gap != runs - 1, "{runs} runs: {a} and {b} are neighbours");
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "{runs} runs: {seen:?}");
        }
    }

    /// Claims from the front and from the back, on two threads at once,
    /// hand out every row exactly once: the front ones in causal order
    /// from the start, the back ones from the end.
    #[test]
    fn row_claims_hand_out_every_row_once() {
        for rows in [0, 1, 2, 7, 1000] {
            let claims = RowClaims::new(rows);
            let (front, back) = std::thread::scope(|s| {
                let f = s.spawn(|| std::iter::from_fn(|| claims.claim(false)).collect::<Vec<_>>());
                let b = s.spawn(|| std::iter::from_fn(|| claims.claim(true)).collect::<Vec<_>>());
                (f.join().unwrap(), b.join().unwrap())
            });
            assert!(front.windows(2).all(|w| w[1] == w[0] + 1) && front.first().is_none_or(|&r| r == 0));
            assert!(back.windows(2).all(|w| w[1] + 1 == w[0]) && back.first().is_none_or(|&r| r == rows - 1));
            let mut all: Vec<usize> = front.iter().chain(&back).copied().collect();
            all.sort_unstable();
            assert_eq!(all, (0..rows).collect::<Vec<_>>(), "{rows} rows");
        }
    }
}
