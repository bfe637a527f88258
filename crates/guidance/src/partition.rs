//! The partition function (thesis 4.2.2): for each grid point of a value
//! function, which trims (and maneuvers) the optimal policy relies on to
//! reach the goal, closed over interpolation (see [`dp::usage`]).

use dp::usage::{policy_usage, Usage};
use dp::{Solution, NO_ACTION};

use crate::ma::{label_maneuver, MaProblem};

/// Usage of trims and maneuvers from each `(trim, node)`: bit `q` for trim
/// index `q`, bit `n_trims + k` for maneuver index `k`.
pub fn primitive_usage(problem: &MaProblem<'_>, solution: &Solution) -> Usage {
    let a = problem.automaton();
    let nt = a.n_trims();
    let bits = nt + a.maneuvers().len();
    policy_usage(problem, solution, bits.div_ceil(64), |mode, label, out| {
        out[mode / 64] |= 1 << (mode % 64);
        if let Some(k) = label_maneuver(label) {
            let b = nt + k;
            out[b / 64] |= 1 << (b % 64);
        }
    })
}

/// Usage of trims only: the partition function stored beside a value function.
pub fn trim_usage(problem: &MaProblem<'_>, solution: &Solution) -> Usage {
    let nt = problem.automaton().n_trims();
    policy_usage(problem, solution, nt.div_ceil(64), |mode, _, out| out[mode / 64] |= 1 << (mode % 64))
}

/// The trim the policy moves to next from each `(trim, node)`, mode-major:
/// the maneuver's target, the trim itself when coasting, `u32::MAX` at the
/// goal or where the goal is unreachable (thesis Fig. 4-2).
pub fn next_trim(problem: &MaProblem<'_>, solution: &Solution) -> Vec<u32> {
    let a = problem.automaton();
    let n = solution.values.grid().len();
    solution
        .policy
        .iter()
        .enumerate()
        .map(|(i, &label)| {
            if label == NO_ACTION {
                u32::MAX
            } else {
                match label_maneuver(label) {
                    Some(k) => a.target_index(k) as u32,
                    None => (i / n) as u32,
                }
            }
        })
        .collect()
}

/// Bit mask (in [`primitive_usage`] layout) of the primitives of `nominal`
/// that `reconfigured` lacks (matched by trim parameters).
pub fn removed_mask(nominal: &automaton::Automaton, reconfigured: &automaton::Automaton) -> Vec<u64> {
    let nt = nominal.n_trims();
    let bits = nt + nominal.maneuvers().len();
    let mut mask = vec![0u64; bits.div_ceil(64)];
    let map = crate::view::ModeMap::between(reconfigured, nominal);
    // a nominal trim is kept if it maps exactly onto a reconfigured trim
    let kept: Vec<Option<usize>> = (0..nt)
        .map(|q| match map.entry(q) {
            [(r, w)] if *w == 1.0 => Some(*r),
            _ => None,
        })
        .collect();
    for q in 0..nt {
        if kept[q].is_none() {
            mask[q / 64] |= 1 << (q % 64);
        }
    }
    for (k, m) in nominal.maneuvers().iter().enumerate() {
        let from = nominal.source_index(k);
        let to = nominal.target_index(k);
        let present = match (kept[from], kept[to]) {
            (Some(f), Some(t)) => {
                let (fid, tid) = (reconfigured.trims()[f].id, reconfigured.trims()[t].id);
                reconfigured.maneuver_between(fid, tid).is_some_and(|r| {
                    let rm = &reconfigured.maneuvers()[r];
                    rm.duration_s == m.duration_s
                        && rm.cost == m.cost
                        && rm.displacement == m.displacement
                        && rm.heading_change_deg == m.heading_change_deg
                })
            }
            _ => false,
        };
        if !present {
            let b = nt + k;
            mask[b / 64] |= 1 << (b % 64);
        }
    }
    mask
}

/// Where a nominal value function is *valid* for a reconfigured automaton
/// (thesis Lemma 3.4, the achievable destination region): states whose whole
/// interpolation stencil is reached and whose nominal policy, closed over
/// interpolation ([`primitive_usage`]), uses no primitive the reconfigured
/// automaton lacks ([`removed_mask`]). There the nominal `J` is the
/// reconfigured automaton's own optimal cost-to-go (Lemma 3.1, second
/// bullet), so a plan that reaches such a state can be scored exactly.
#[derive(Debug, Clone)]
pub struct Validity<'a> {
    usage: &'a Usage,
    mask: Vec<u64>,
    map: crate::view::ModeMap,
    table: &'a grid::ValueTable,
}

impl<'a> Validity<'a> {
    /// `usage` is [`primitive_usage`] of the nominal solution whose values are `table`.
    pub fn new(
        nominal: &automaton::Automaton,
        reconfigured: &automaton::Automaton,
        table: &'a grid::ValueTable,
        usage: &'a Usage,
    ) -> Self {
        Self {
            usage,
            mask: removed_mask(nominal, reconfigured),
            map: crate::view::ModeMap::between(nominal, reconfigured),
            table,
        }
    }

    /// True when the nominal value of reconfigured trim `mode` at `s` is valid.
    pub fn valid(&self, mode: usize, s: &[f64]) -> bool {
        let [(m, w)] = self.map.entry(mode) else { return false };
        if *w != 1.0 {
            return false;
        }
        let grid = self.table.grid();
        let mut st = grid::Stencil::default();
        grid.stencil(s, &mut st);
        !st.nodes().is_empty()
            && st.nodes().iter().all(|&k| self.table.at(*m, k).is_finite() && self.usage.disjoint(*m, k, &self.mask))
    }
}
