//! Which actions the optimal policy relies on from each node.
//!
//! The *usage* of a node is the set of labels (or anything a caller maps a
//! label to, such as the trims and maneuvers of an automaton) met when the
//! policy is followed from that node, closed over interpolation: the value
//! at a node depends on every node in the stencil of its action's target,
//! so their usage is included. This is the partition function of thesis
//! section 4.2.2, and it decides where Lemma 3.1 (second bullet) applies: a
//! node whose usage avoids every removed primitive keeps its value.

use grid::Stencil;
use rayon::prelude::*;

use crate::{Action, HybridProblem, Solution, NO_ACTION};

/// Bit sets of `words` 64-bit words per `(mode, node)`, mode-major.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Usage {
    words: usize,
    nodes: usize,
    bits: Vec<u64>,
}

impl Usage {
    /// Words per entry.
    pub fn words(&self) -> usize {
        self.words
    }

    /// The bit set of `(mode, node)`.
    pub fn get(&self, mode: usize, node: usize) -> &[u64] {
        let i = (mode * self.nodes + node) * self.words;
        &self.bits[i..i + self.words]
    }

    /// True when bit `b` is set for `(mode, node)`.
    pub fn contains(&self, mode: usize, node: usize, b: usize) -> bool {
        self.get(mode, node)[b / 64] >> (b % 64) & 1 == 1
    }

    /// True when the entry shares no bit with `mask`.
    pub fn disjoint(&self, mode: usize, node: usize, mask: &[u64]) -> bool {
        self.get(mode, node).iter().zip(mask).all(|(a, b)| a & b == 0)
    }

    /// All words, mode-major.
    pub fn raw(&self) -> &[u64] {
        &self.bits
    }
}

/// One `(mode, node)`'s own bits and the `(mode, node)` stencil targets of
/// its policy's actions.
type NodeUsage = (Vec<u64>, Vec<(u32, u32)>);

/// Relative part of the tie margin of [`policy_usage`]: above the rounding
/// of values stored as `f32` (`2^-24`) and of the reads between them.
pub const USAGE_TIE_REL: f64 = 1e-6;

/// Compute the usage closure of a solution's policy.
///
/// `bits(mode, label, out)` sets the bits one step contributes (`label` is
/// [`NO_ACTION`] on goal nodes). Unreachable nodes get the empty set.
///
/// **Ties.** The policy of a node is every action whose total (its cost
/// plus the value it reads, with the solution's infinity rule, or its
/// terminal cost) is within a margin of the least total there, not only
/// the one its label names: the solution's residual plus
/// [`USAGE_TIE_REL`] of the value (the values are converged to the
/// residual, so actions closer than that are tied as far as the table can
/// tell). At an exact tie (a left and a right U-turn facing away from the
/// goal on its axis) the label names one option, chosen by the sweep order
/// or by the race between threads, and the closure of that one option can
/// hold itself up through interpolation weights without ever needing the
/// option that first made the value finite: the warm start of a
/// recalculation then seeded values the reconfigured automaton cannot
/// reach (docs/PERFORMANCE.md, tenth session). With every tied action in
/// the closure the seeded region is closed under the actions that attain
/// its values. The label's own actions are always included, so the usage
/// holds at least what the label alone gives.
pub fn policy_usage<P, B>(problem: &P, solution: &Solution, words: usize, bits: B) -> Usage
where
    P: HybridProblem,
    B: Fn(usize, u32, &mut [u64]) + Sync,
{
    let grid = problem.grid();
    let n = grid.len();
    let m = problem.n_modes();
    let rule = solution.infinity;
    assert!(n <= u32::MAX as usize, "the usage indexes nodes as u32");
    let residual = if solution.residual.is_finite() { solution.residual.max(0.0) } else { 0.0 };
    // per (mode, node): its own bits and the stencil targets of its policy's actions
    let per_node: Vec<NodeUsage> = (0..m * n)
        .into_par_iter()
        .map_init(
            || (vec![0.0; grid.dim()], Stencil::default(), Vec::new()),
            |(coords, stencil, offered), i| {
                let (mode, node) = (i / n, i % n);
                let mut own = vec![0u64; words];
                let mut deps = Vec::new();
                let v = solution.values.at(mode, node);
                if !v.is_finite() {
                    return (own, deps);
                }
                let label = solution.policy[i];
                bits(mode, label, &mut own);
                if label == NO_ACTION {
                    return (own, deps);
                }
                grid.node_coords(node, coords);
                // every action's total, then those within the margin of the least
                offered.clear();
                let mut least = f64::INFINITY;
                problem.actions(mode, coords, |a: Action<'_>| {
                    let terminal = problem.terminal(a.to_mode, a.to_state);
                    let j = match terminal {
                        Some(t) => t,
                        None => rule.interpolate(grid, solution.values.mode(a.to_mode), a.to_state),
                    };
                    let total = a.cost + j;
                    least = least.min(total);
                    let mut to = [0.0; grid::MAX_DIMS];
                    to[..a.to_state.len()].copy_from_slice(a.to_state);
                    offered.push((a.label, total, terminal.is_some(), a.to_mode, to));
                });
                let margin = residual + USAGE_TIE_REL * least.abs().max(1.0);
                for (l, total, terminal, to_mode, to) in offered.iter() {
                    let tied = total.is_finite() && *total <= least + margin;
                    if *l != label && !tied {
                        continue;
                    }
                    if *l != label {
                        bits(mode, *l, &mut own);
                    }
                    if *terminal {
                        continue;
                    }
                    grid.stencil(&to[..grid.dim()], stencil);
                    for &k in stencil.nodes() {
                        deps.push((*to_mode as u32, k as u32));
                    }
                }
                deps.sort_unstable();
                deps.dedup();
                (own, deps)
            },
        )
        .collect();
    let mut usage = vec![0u64; m * n * words];
    let mut deps: Vec<Vec<(u32, u32)>> = Vec::with_capacity(m * n);
    for (i, (own, d)) in per_node.into_iter().enumerate() {
        usage[i * words..(i + 1) * words].copy_from_slice(&own);
        deps.push(d);
    }
    // propagate to a fixed point, alternating sweep direction
    let mut scratch = vec![0u64; words];
    for pass in 0..100_000 {
        let mut changed = false;
        let mut step = |i: usize, usage: &mut [u64]| {
            scratch.copy_from_slice(&usage[i * words..(i + 1) * words]);
            for &(mode, k) in &deps[i] {
                let j = mode as usize * n + k as usize;
                for w in 0..words {
                    scratch[w] |= usage[j * words + w];
                }
            }
            if scratch[..] != usage[i * words..(i + 1) * words] {
                usage[i * words..(i + 1) * words].copy_from_slice(&scratch);
                changed = true;
            }
        };
        if pass % 2 == 0 {
            for i in 0..m * n {
                step(i, &mut usage);
            }
        } else {
            for i in (0..m * n).rev() {
                step(i, &mut usage);
            }
        }
        if !changed {
            break;
        }
    }
    Usage { words, nodes: n, bits: usage }
}
