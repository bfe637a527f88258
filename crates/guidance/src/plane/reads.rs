//! How the horizontal-plane kernel reads a move's successor: the cells it
//! lands in (from the tables `Kernel::new` builds), the goal landing, the
//! strict trilinear read, the read without the node's own corner (for
//! solving the node's own equation), the distance-bound pruning and the
//! total of a coasting step cut at the goal entry; with causal reads, a
//! total is never below the largest value it reads, or where the landing
//! cell straddles a jump, reads its high side.

use std::sync::atomic::{AtomicU64, Ordering};

use automaton::Kinematics;
use dp::HybridProblem;

use super::{Cell1, Kernel, Move, OUT};
use crate::ma::{coast, Arrival, Reads};

impl Kernel<'_, '_> {
    /// Whether `mv` from node `(i, j, k)` lands where the bound is above
    /// `budget` (its cost subtracted from the value to beat), with a margin
    /// far above rounding: its read cannot beat the stored value.
    #[inline(always)]
    pub(super) fn pruned(&self, (x, y): (f64, f64), budget: f64) -> bool {
        if self.kappa == 0.0 || !budget.is_finite() {
            return false;
        }
        let reach = budget / self.kappa * (1.0 + 1e-9) + self.lb_tol + 1e-9;
        x * x + y * y > reach * reach
    }

    /// Where `mv` from node `(i, j, k)` lands in the plane, ft.
    #[inline(always)]
    pub(super) fn landing_xy(&self, mv: &Move, (i, j, k): (usize, usize, usize)) -> (f64, f64) {
        let d = self.disp[mv.row * self.nk + k];
        (self.px[i] + d[0], self.py[j] + d[1])
    }

    /// Total of the coasting step of mode `q` cut at the goal entry `entry` s from `node`.
    #[inline]
    pub(super) fn capture_value(&self, values: &[AtomicU64], q: usize, node: usize, entry: f64) -> f64 {
        let trim = &self.problem.automaton().trims()[q];
        let v = if self.to_goal[q].is_finite() && self.problem.arrival() == Arrival::Set {
            self.to_goal[q]
        } else {
            // where the step enters the goal set
            let mut c = [0.0; 3];
            self.problem.grid().node_coords(node, &mut c);
            let mut to = [0.0; 3];
            coast(Kinematics::HorizontalPlane, trim, &c, entry, &mut to);
            if self.to_goal[q].is_finite() {
                // the switch chain into the goal trim, and the terminal cost there
                self.to_goal[q] + self.problem.arrival_cost(&to)
            } else {
                self.read_at(values, q, &to)
            }
        };
        trim.coast_cost_rate * entry + v
    }

    /// The total of `mv` from node `(i, j, k)` of mode `q` (its cost plus the
    /// value after it), with the node's own equation solved where the move
    /// reads the node itself: a short coasting step lands in a cell of which
    /// its own node is a corner, with weight `w`, so the update is
    /// `J = c + w J + rest`, and Gauss-Seidel would only approach its fixed
    /// point by a factor `w` per sweep; solved, `J = (c + rest) / (1 - w)`,
    /// the same fixed points. A node still `inf` (`own`) keeps the strict
    /// read, so the set of finite values grows exactly as before, and the
    /// solved total is never below the fixed point when the other corners
    /// are not (it is monotone in them), so the iteration still descends
    /// onto the fixed point from above. `xy` is [`Kernel::landing_xy`].
    #[inline(always)]
    pub(super) fn total(
        &self,
        values: &[AtomicU64],
        mv: &Move,
        (i, j, k): (usize, usize, usize),
        q: usize,
        own: f64,
        xy: (f64, f64),
    ) -> f64 {
        let Some((cx, cy, ch)) = self.landing(mv, (i, j, k), xy) else {
            // in the goal set: the switch chain into the goal trim, and the terminal cost there
            let psi = self.disp[mv.row * self.nk + k][2];
            return mv.cost + self.to_goal[mv.to_mode] + self.problem.arrival_cost(&[xy.0, xy.1, psi]);
        };
        if cx.lo == OUT || cy.lo == OUT || ch.lo == OUT {
            return f64::INFINITY;
        }
        if self.causal {
            let own_at = if mv.to_mode == q && own.is_finite() {
                q * self.n + (i * self.ny + j) * self.nk + k
            } else {
                usize::MAX
            };
            let (rest, w, top, spread) = self.corners_causal(values, mv.to_mode, cx, cy, ch, own_at);
            if rest.is_finite() && spread > 0.0 {
                let margin = self.jump_margin(cx, cy, ch);
                if spread > margin && margin > 0.0 {
                    return mv.cost + self.high_side(values, mv.to_mode, cx, cy, ch, margin);
                }
            }
            return Self::own_solved(mv.cost, rest, w, own).max(top);
        }
        if mv.to_mode != q || !own.is_finite() {
            return mv.cost + self.corners(values, mv.to_mode, cx, cy, ch);
        }
        let (rest, w) = self.corners_but(values, q, cx, cy, ch, (i, j, k));
        Self::own_solved(mv.cost, rest, w, own)
    }

    /// How far apart the corners of the cells `cx, cy, ch` may be before they straddle a jump:
    /// [`Reads::JUMP_FACTOR`] times the least cost of crossing them (0, and no jump told, for
    /// an automaton that moves and turns for nothing).
    #[inline(always)]
    fn jump_margin(&self, cx: Cell1, cy: Cell1, ch: Cell1) -> f64 {
        let widths = [self.widths[0][cx.lo as usize], self.widths[1][cy.lo as usize], self.widths[2][ch.lo as usize]];
        Reads::JUMP_FACTOR * crate::ma::crossing_cost(self.per_ft, self.per_deg, widths)
    }

    /// The blend of the corners of the cells `cx, cy, ch` of `mode` within `margin` of the
    /// highest (of non-zero weight), their weights renormalised: the read of a landing cell
    /// that straddles a jump, on its high side ([`Reads::Causal`]). The corners are finite.
    #[inline(never)]
    fn high_side(&self, values: &[AtomicU64], mode: usize, cx: Cell1, cy: Cell1, ch: Cell1, margin: f64) -> f64 {
        let Stencil { wx, wy, wh, ix, iy, ih } = self.stencil(mode, cx, cy, ch);
        let mut corners = [(0.0, 0.0); 8];
        let mut top = f64::NEG_INFINITY;
        for (n, corner) in corners.iter_mut().enumerate() {
            let (a, b, c) = (n >> 2, (n >> 1) & 1, n & 1);
            let w = wx[a] * wy[b] * wh[c];
            let v = if w == 0.0 {
                f64::NEG_INFINITY
            } else {
                f64::from_bits(values[ix[a] + iy[b] + ih[c]].load(Ordering::Relaxed))
            };
            top = top.max(v);
            *corner = (w, v);
        }
        let (mut acc, mut weight) = (0.0, 0.0);
        for &(w, v) in &corners {
            if w != 0.0 && v >= top - margin {
                acc += w * v;
                weight += w;
            }
        }
        acc / weight
    }

    /// The total `cost + w J + rest` with the node's own equation solved
    /// (`w` the weight of its own corner, `rest` the other corners' sum).
    #[inline(always)]
    fn own_solved(cost: f64, rest: f64, w: f64, own: f64) -> f64 {
        if w == 0.0 || !rest.is_finite() {
            cost + rest
        } else if w < 1.0 {
            (cost + rest) / (1.0 - w)
        } else {
            // lands on its own node: no better than staying
            cost + own
        }
    }

    /// For [`Reads::Causal`](crate::ma::Reads::Causal): the weighted sum of
    /// the corners other than the one at table index `own` (`usize::MAX`:
    /// none), the weight of that one, the largest value of the others of
    /// non-zero weight (`-inf` if there are none), and the spread of every
    /// corner of non-zero weight (highest less lowest, the one at `own`
    /// included). Infinite sum and largest value when a corner of non-zero
    /// weight is.
    #[inline(always)]
    fn corners_causal(
        &self,
        values: &[AtomicU64],
        mode: usize,
        cx: Cell1,
        cy: Cell1,
        ch: Cell1,
        own: usize,
    ) -> (f64, f64, f64, f64) {
        let Stencil { wx, wy, wh, ix, iy, ih } = self.stencil(mode, cx, cy, ch);
        let first = ix[0] + iy[0] + ih[0];
        if wx[0] * wy[0] * wh[0] != 0.0 && f64::from_bits(values[first].load(Ordering::Relaxed)) == f64::INFINITY {
            return (f64::INFINITY, 0.0, f64::INFINITY, f64::INFINITY);
        }
        let (mut acc, mut own_w, mut top) = (0.0, 0.0, f64::NEG_INFINITY);
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        for a in 0..2 {
            for b in 0..2 {
                let w2 = wx[a] * wy[b];
                for c in 0..2 {
                    let w = w2 * wh[c];
                    let at = ix[a] + iy[b] + ih[c];
                    let v = f64::from_bits(values[at].load(Ordering::Relaxed));
                    let counted = w != 0.0 && at != own;
                    own_w += if at == own { w } else { 0.0 };
                    acc += if counted { w * v } else { 0.0 };
                    top = if counted { top.max(v) } else { top };
                    lowest = if w != 0.0 { lowest.min(v) } else { lowest };
                    highest = if w != 0.0 { highest.max(v) } else { highest };
                }
            }
        }
        (acc, own_w, top, highest - lowest)
    }

    /// The cells `mv` from node `(i, j, k)` lands in (`lo == OUT` outside the
    /// domain), or `None` when it lands in the goal set with a finite terminal
    /// (through switches into a goal trim): a coasting step is cut at the goal
    /// entry, but the entry is found a hair inside the goal, so a step can
    /// still end on its boundary.
    #[inline(always)]
    fn landing(
        &self,
        mv: &Move,
        (i, j, k): (usize, usize, usize),
        (x, y): (f64, f64),
    ) -> Option<(Cell1, Cell1, Cell1)> {
        let rk = mv.row * self.nk + k;
        let cx = self.xs[(mv.row * self.nx + i) * self.nk + k];
        let cy = self.ys[(mv.row * self.ny + j) * self.nk + k];
        let ch = self.hs[rk];
        if cx.lo == OUT || cy.lo == OUT || ch.lo == OUT {
            return Some((cx, cy, ch));
        }
        if self.goal_heading[rk] && x * x + y * y <= self.goal_r2 && self.to_goal[mv.to_mode].is_finite() {
            return None;
        }
        Some((cx, cy, ch))
    }

    /// [`Kernel::corners`] without the corner at node `(i, j, k)`: the
    /// weighted sum of the other corners (infinite if one of non-zero weight
    /// is) and the weight of that one (0 when the node is no corner of the
    /// cells, the common case, read by [`Kernel::corners`]).
    #[inline(always)]
    fn corners_but(
        &self,
        values: &[AtomicU64],
        mode: usize,
        cx: Cell1,
        cy: Cell1,
        ch: Cell1,
        (i, j, k): (usize, usize, usize),
    ) -> (f64, f64) {
        let base = mode * self.n;
        let (sx, sy) = (self.ny * self.nk, self.nk);
        let corner = |c: Cell1, at: usize| c.lo as usize == at || c.hi as usize == at;
        if !(corner(cx, i) && corner(cy, j) && corner(ch, k)) {
            return (self.corners(values, mode, cx, cy, ch), 0.0);
        }
        let own = base + i * sx + j * sy + k;
        let (acc, own_w, _, _) = self.corners_causal(values, mode, cx, cy, ch, own);
        (acc, own_w)
    }

    /// Strict trilinear read of `mode` over the cells `cx, cy, ch`: infinite
    /// if a corner of non-zero weight is. Branch-free over the eight corners
    /// (every corner index is in the table, whatever its weight), so their
    /// loads overlap; values are never `-inf` or NaN, so the sum is `inf`
    /// exactly when a corner of non-zero weight is.
    #[inline(always)]
    fn corners(&self, values: &[AtomicU64], mode: usize, cx: Cell1, cy: Cell1, ch: Cell1) -> f64 {
        let Stencil { wx, wy, wh, ix, iy, ih } = self.stencil(mode, cx, cy, ch);
        // most reads of the first sweeps meet an unreached corner: one load
        // answers them (a corner of zero weight does not count)
        let first = ix[0] + iy[0] + ih[0];
        if wx[0] * wy[0] * wh[0] != 0.0 && f64::from_bits(values[first].load(Ordering::Relaxed)) == f64::INFINITY {
            return f64::INFINITY;
        }
        let mut acc = 0.0;
        for a in 0..2 {
            for b in 0..2 {
                let w2 = wx[a] * wy[b];
                for c in 0..2 {
                    let w = w2 * wh[c];
                    let v = f64::from_bits(values[ix[a] + iy[b] + ih[c]].load(Ordering::Relaxed));
                    acc += if w != 0.0 { w * v } else { 0.0 };
                }
            }
        }
        acc
    }

    /// The corner weights and table offsets of the cells `cx, cy, ch` of
    /// `mode` (the mode's base in the x offsets).
    #[inline(always)]
    fn stencil(&self, mode: usize, cx: Cell1, cy: Cell1, ch: Cell1) -> Stencil {
        let base = mode * self.n;
        let (sx, sy) = (self.ny * self.nk, self.nk);
        Stencil {
            wx: [1.0 - cx.t, cx.t],
            wy: [1.0 - cy.t, cy.t],
            wh: [1.0 - ch.t, ch.t],
            ix: [base + cx.lo as usize * sx, base + cx.hi as usize * sx],
            iy: [cy.lo as usize * sy, cy.hi as usize * sy],
            ih: [ch.lo as usize, ch.hi as usize],
        }
    }

    /// Strict read of `mode` at an arbitrary pose.
    fn read_at(&self, values: &[AtomicU64], mode: usize, pose: &[f64; 3]) -> f64 {
        let ax = self.problem.grid().axes();
        let cell = |c: Option<(usize, usize, f64)>| c.map(|(i, j, t)| Cell1 { lo: i as u32, hi: j as u32, t });
        match (cell(ax[0].locate(pose[0])), cell(ax[1].locate(pose[1])), cell(ax[2].locate(pose[2]))) {
            (Some(cx), Some(cy), Some(ch)) => self.corners(values, mode, cx, cy, ch),
            _ => f64::INFINITY,
        }
    }
}

/// The eight corners of a landing cell, axis by axis: the weights of the
/// lower and upper breakpoint and their offsets in the value table (the
/// mode's base added on x); corner `(a, b, c)` is at `ix[a] + iy[b] + ih[c]`
/// with weight `wx[a] * wy[b] * wh[c]`.
struct Stencil {
    wx: [f64; 2],
    wy: [f64; 2],
    wh: [f64; 2],
    ix: [usize; 2],
    iy: [usize; 2],
    ih: [usize; 2],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ma::{CoastRule, Goal, MaProblem};
    use dp::{InfinityRule, SolverSettings};
    use grid::{Axis, Grid};

    /// A Dubins car (50 ft/s, 20 deg/s; 1 s per 50 ft, 1 s per 20 deg) on 20 ft x 20 ft x 5 deg
    /// cells (crossing cost 0.8 + 0.25 = 1.05 s), causal reads; every value 300 s but where the
    /// test sets one. A turning coasting step of 3.1 s (62 deg) from a node lands in a cell whose
    /// corners are all away from the node; `total` is read there.
    #[test]
    fn a_causal_read_across_a_jump_reads_the_high_side_and_charges_the_cost() {
        let a = crate::test_support::car();
        let axis = || Axis::uniform(-400.0, 400.0, 41).unwrap();
        let g = Grid::new(vec![axis(), axis(), Axis::periodic(0.0, 360.0, 72).unwrap()]).unwrap();
        let goal = Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 5.0 };
        let p = MaProblem::new(&a, &g, goal, CoastRule::Fixed(3.1), 10.0).with_reads(Reads::Causal);
        let settings =
            SolverSettings { tolerance: 1e-6, max_iterations: 10, parallel: false, infinity: InfinityRule::Strict };
        let k = Kernel::new(&p, &settings).unwrap();
        // node (-200, 120) ft heading 10 deg (slice 2), the turning trim
        let (i, j, kk, q) = (10, 26, 2, 0);
        let mv = k.moves[q].iter().find(|m| m.tau == Some(3.1)).unwrap();
        let xy = k.landing_xy(mv, (i, j, kk));
        let (cx, cy, ch) = k.landing(mv, (i, j, kk), xy).unwrap();
        assert!(cx.lo as usize > i + 1 && ch.t > 0.0 && cx.t > 0.0 && cy.t > 0.0, "{cx:?} {cy:?} {ch:?}");
        let st = k.stencil(q, cx, cy, ch);
        let at = |n: usize| st.ix[n >> 2] + st.iy[(n >> 1) & 1] + st.ih[n & 1];
        let weight = |n: usize| st.wx[n >> 2] * st.wy[(n >> 1) & 1] * st.wh[n & 1];
        let table = |low: f64, spot: usize| -> Vec<AtomicU64> {
            (0..2 * k.n).map(|t| AtomicU64::new(if t == at(spot) { low } else { 300.0 }.to_bits())).collect()
        };
        // the corner of least weight far below the others: a jump (295 s against a margin of 2.1 s)
        let spot = (0..8).min_by(|&a, &b| weight(a).total_cmp(&weight(b))).unwrap();
        let w = weight(spot);
        assert!(w > 0.0 && w * 295.0 > mv.cost, "the blend's dip {} must exceed the cost {}", w * 295.0, mv.cost);
        let total = k.total(&table(5.0, spot), mv, (i, j, kk), q, 400.0, xy);
        // the high side alone (300 s) and the move's 3.1 s; the largest-corner floor alone would
        // be 300 s, the blend 300 + 3.1 - 295 w
        assert!((total - (mv.cost + 300.0)).abs() < 1e-9, "total {total}, cost {}", mv.cost);
        // a smooth cell (one corner 1 s below, within the margin): the blend, never below the
        // largest corner
        let smooth = k.total(&table(299.0, spot), mv, (i, j, kk), q, 400.0, xy);
        let blend = mv.cost + 300.0 - w;
        assert!((smooth - blend.max(300.0)).abs() < 1e-9, "smooth {smooth} vs {blend}");
    }
}
