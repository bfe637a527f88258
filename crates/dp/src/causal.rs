//! The causal row schedule: one Bellman sweep that visits the rows of a
//! two-axis grid (axis 0 fixed) across *all* modes, downstream first, when
//! every action of every mode moves the state at least one cell along
//! axis 0 in the same direction.
//!
//! Then the value of a node depends only on rows that are strictly
//! downstream of its own, in any mode (the successor's interpolation
//! corners all lie there), so a sweep that finishes a row in every mode
//! before it moves upstream computes each row from final values: one sweep
//! reaches the fixed point of the Bellman equation, and a second one
//! confirms it (residual zero). The mode-by-mode sweeps need one more sweep
//! for every mode change along the optimal path, plus policy evaluation.
//! The vertical plane of a fixed-wing maneuver automaton is the case in
//! point: every trim and maneuver flies forward, so downrange distance is
//! such an axis.
//!
//! Each row is done in two halves. The read half
//! ([`RowSweep::prepare`]) computes the minimum over the shifts of every
//! node of the row from the table as it is, for all modes, in parallel when
//! the solver is (it only reads, and nothing it reads is written in that
//! row's sweep); when every action moves at least `gap` rows, `gap`
//! consecutive rows read nothing of each other and their read halves run
//! together (the longitudinal 0.5 s coasting step moves 6 rows or more).
//! The write half stores the results, each mode's own rows in parallel,
//! then updates the nodes next to the goal on the generic path
//! ([`crate::shift::ModeShifts::near_terminal`]) in place and in order, so
//! that the answer does not depend on the number of threads. The arithmetic
//! per node is the row sweep's ([`crate::rows`]), so values are those of
//! the mode-by-mode schedule's fixed point.

use grid::Grid;
use rayon::prelude::*;

use crate::rows::{RowScratch, RowSweep};
use crate::shift::CompiledShifts;
use crate::store::{Frozen, InPlaceStore};
use crate::{DpError, InfinityRule};

/// The causal row schedule of a problem, when it has one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CausalRows {
    /// Visit axis 0 from its last node down (successors lie at larger
    /// indices).
    pub(crate) rev0: bool,
    /// The fewest rows any action moves downstream: this many consecutive
    /// rows read nothing of each other, so their read halves run together.
    pub(crate) gap: usize,
}

impl CausalRows {
    /// The schedule, if it applies: a two-axis grid, strict reads, no
    /// switches (the caller's `switched`), every mode on the translation
    /// fast path with valid costs, and every shift that can land inside the
    /// domain moving at least one full row along axis 0, all in the same
    /// direction.
    pub(crate) fn detect(grid: &Grid, shifts: &CompiledShifts, rule: InfinityRule, switched: bool) -> Option<Self> {
        if switched || grid.dim() != 2 || rule != InfinityRule::Strict || shifts.modes.is_empty() {
            return None;
        }
        let mut direction = 0isize;
        let mut gap = isize::MAX;
        for fm in &shifts.modes {
            let fm = fm.as_ref()?;
            if fm.bad().is_some() {
                return None;
            }
            for sh in &shifts.list[fm.range()] {
                if !sh.lands(2) {
                    continue;
                }
                let (first, last) = sh.rows0;
                let (d, rows) = if first >= 1 {
                    (1, first)
                } else if last <= -1 {
                    (-1, -last)
                } else {
                    return None;
                };
                gap = gap.min(rows);
                if direction != 0 && d != direction {
                    return None;
                }
                direction = d;
            }
        }
        (direction != 0).then(|| CausalRows { rev0: direction > 0, gap: gap.max(1) as usize })
    }

    /// One Bellman sweep of every mode in place in `values`, row by row
    /// downstream first; `generic(mode, node, store, policy)` updates a
    /// node next to the goal. Returns (residual, finite count).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn sweep(
        &self,
        grid: &Grid,
        shifts: &CompiledShifts,
        values: &mut [f64],
        policy: &mut [u32],
        fixed: &[Option<f64>],
        rule: InfinityRule,
        parallel: bool,
        mut generic: impl FnMut(usize, usize, &mut InPlaceStore<'_>, &mut u32) -> Result<(f64, bool), DpError>,
    ) -> Result<(f64, usize), DpError> {
        let (n0, n1) = (grid.axes()[0].len(), grid.axes()[1].len());
        let n = n0 * n1;
        let m = shifts.modes.len();
        let rows: Vec<RowSweep<'_>> = shifts
            .modes
            .iter()
            .map(|fm| RowSweep {
                shifts,
                fm: fm.as_ref().expect("detect: every mode has shifts"),
                n0,
                n1,
                rev0: self.rev0,
                rev1: false,
            })
            .collect();
        // the read halves of a block of `gap` rows, every mode: (row in block, mode) per entry
        let block = self.gap.min(n0).max(1);
        let mut scratch: Vec<RowScratch> = (0..block * m).map(|_| RowScratch::new(n1)).collect();
        let mut residual: f64 = 0.0;
        let mut finite = 0;
        let row_at = |r: usize| if self.rev0 { n0 - 1 - r } else { r };
        let mut r0 = 0;
        while r0 < n0 {
            let rows_here = block.min(n0 - r0);
            {
                let frozen = Frozen(values);
                let prepare = |(k, s): (usize, &mut RowScratch)| rows[k % m].prepare(&frozen, row_at(r0 + k / m), s);
                let used = &mut scratch[..rows_here * m];
                if parallel {
                    used.par_iter_mut().enumerate().for_each(prepare);
                } else {
                    used.iter_mut().enumerate().for_each(prepare);
                }
            }
            // the write halves: every mode's own rows in parallel, then the nodes next to the goal
            // (they read only downstream rows, final already) in order
            let done = &scratch[..rows_here * m];
            let write = |(mode, (vals, pol)): (usize, (&mut [f64], &mut [u32]))| {
                let fx = &fixed[mode * n..(mode + 1) * n];
                (0..rows_here).fold((0.0f64, 0usize), |(r, f), k| {
                    let (d, fin) = rows[mode].write_shifts(row_at(r0 + k), vals, pol, fx, &done[k * m + mode]);
                    (r.max(d), f + fin)
                })
            };
            let (d, fin) = if parallel {
                values
                    .par_chunks_mut(n)
                    .zip(policy.par_chunks_mut(n))
                    .enumerate()
                    .map(write)
                    .reduce(|| (0.0, 0), |a, b| (a.0.max(b.0), a.1 + b.1))
            } else {
                values
                    .chunks_mut(n)
                    .zip(policy.chunks_mut(n))
                    .enumerate()
                    .map(write)
                    .fold((0.0f64, 0usize), |a, b| (a.0.max(b.0), a.1 + b.1))
            };
            residual = residual.max(d);
            finite += fin;
            for (k, s) in done.iter().enumerate().filter(|(_, s)| RowSweep::has_generic(s)) {
                let (mode, i0) = (k % m, row_at(r0 + k / m));
                let (lo, hi) = (mode * n, (mode + 1) * n);
                let mut store = InPlaceStore { all: &mut *values, mode, n, rule };
                let mut g = |node: usize, st: &mut InPlaceStore<'_>, p: &mut u32| generic(mode, node, st, p);
                let (d, fin) =
                    rows[mode].write_generic(i0, &mut store, &mut policy[lo..hi], &fixed[lo..hi], s, &mut g)?;
                residual = residual.max(d);
                finite += fin;
            }
            r0 += rows_here;
        }
        Ok((residual, finite))
    }
}
