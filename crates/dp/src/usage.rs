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

/// Compute the usage closure of a solution's policy.
///
/// `bits(mode, label, out)` sets the bits one step contributes (`label` is
/// [`NO_ACTION`] on goal nodes). Unreachable nodes get the empty set.
pub fn policy_usage<P, B>(problem: &P, solution: &Solution, words: usize, bits: B) -> Usage
where
    P: HybridProblem,
    B: Fn(usize, u32, &mut [u64]),
{
    let grid = problem.grid();
    let n = grid.len();
    let m = problem.n_modes();
    let mut usage = vec![0u64; m * n * words];
    // stencil targets of each node's policy action, flattened
    let mut deps: Vec<Vec<(usize, usize)>> = vec![Vec::new(); m * n];
    let mut coords = vec![0.0; grid.dim()];
    let mut stencil = Stencil::default();
    for mode in 0..m {
        for node in 0..n {
            let i = mode * n + node;
            if !solution.values.at(mode, node).is_finite() {
                continue;
            }
            let label = solution.policy[i];
            bits(mode, label, &mut usage[i * words..(i + 1) * words]);
            if label == NO_ACTION {
                continue;
            }
            grid.node_coords(node, &mut coords);
            problem.actions(mode, &coords, |a: Action<'_>| {
                if a.label != label || problem.terminal(a.to_mode, a.to_state).is_some() {
                    return;
                }
                grid.stencil(a.to_state, &mut stencil);
                for &k in stencil.nodes() {
                    deps[i].push((a.to_mode, k));
                }
            });
        }
    }
    // propagate to a fixed point, alternating sweep direction
    let mut scratch = vec![0u64; words];
    for pass in 0..100_000 {
        let mut changed = false;
        let mut step = |i: usize, usage: &mut [u64]| {
            scratch.copy_from_slice(&usage[i * words..(i + 1) * words]);
            for &(mode, k) in &deps[i] {
                let j = mode * n + k;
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
