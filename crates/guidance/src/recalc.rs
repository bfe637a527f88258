//! Recalculation warm-started from the nominal value function (the
//! recalculated strategy of thesis 3.1, made cheap by Lemmas 3.1 and 3.4).
//!
//! After a reconfiguration, the value function of the new automaton is
//! usually solved again from `J = inf`. Most of it is known already: where
//! the nominal policy, closed over interpolation (the partition function,
//! [`crate::partition::primitive_usage`]), uses no primitive the new
//! automaton lacks, the nominal value is the new automaton's own value
//! (Lemma 3.4; the nominal policy is still available there and, by Lemma
//! 3.1, removing primitives cannot lower a value). [`warm_start`] builds the
//! table that holds the nominal value on those nodes and `inf` elsewhere.
//!
//! That table is a *supersolution* of the new Bellman equation: on a seeded
//! node the nominal action still exists and every corner it reads is seeded
//! with the same value, so one update cannot raise it; `inf` is above
//! anything. Value iteration from a supersolution comes down to a fixed
//! point, as from `J = inf` ([`dp::Solver::solve_from`]). With
//! renormalised reads, and with strict reads on the case-study grids, it is
//! the cold solve's to the solver tolerance (`cargo xtask bench recalc`
//! compares every single loss). With strict reads the discrete Bellman
//! equation can have more than one fixed point, though: the cold solve
//! from `J = inf` finds the greatest, and can leave infinite a seeded node
//! whose nominal value only interpolation between seeded nodes holds up
//! (found by the Lemma 3.4 property on small random grids,
//! docs/RELIABILITY.md); the warm start keeps that finite value, which the
//! partition function says the nominal policy reaches with surviving
//! primitives alone. It only has to fill in the
//! region the lost primitives served, and it never climbs from below
//! (which, on states that became unreachable, would take one sweep per
//! step towards infinity).
//!
//! Ties. The partition function closes over every action tied for a
//! node's minimum, not only the one its label names
//! ([`dp::usage::policy_usage`]). Closing over the label alone was not
//! safe: where two options tie (a left and a right U-turn facing away from
//! the goal on its axis) the label can name one whose closure holds itself
//! up through interpolation weights without ever needing the option that
//! first made the value finite. Found with the kernel that solves each
//! node's own equation (docs/PERFORMANCE.md, tenth and eleventh sessions):
//! in 2 of 6 runs the nominal lateral solve labelled such nodes with the
//! right turn, and after the loss of the left turn they were seeded with the
//! nominal 17.97 s where the right-turns-only optimum is 35.04 s. With the
//! tied options in the closure those nodes need the lost turn, and nothing
//! wrong is seeded (`cargo xtask bench recalc` compares every warm solve
//! with a cold one).
//!
//! When primitives are *added*, the nominal value is still an upper bound
//! wherever it is finite (more options cannot raise a value), so every
//! finite node is seeded and the solve comes down from there.

use dp::usage::Usage;
use dp::{DpError, HybridProblem, Observer, Solution, Solver};
use grid::ValueTable;

use crate::ma::MaProblem;
use crate::partition::removed_mask;
use crate::view::ModeMap;

/// Why a warm start cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WarmStartError {
    /// The two problems are not on the same grid.
    #[error("the nominal value function is on another grid ({nominal} nodes per trim, reconfigured {reconfigured})")]
    GridMismatch {
        /// Nodes per trim of the nominal table.
        nominal: usize,
        /// Nodes per trim of the reconfigured problem.
        reconfigured: usize,
    },
    /// The goals or coasting rules differ (the nominal values are for another problem).
    #[error("the nominal value function was solved for another {0}")]
    ProblemMismatch(&'static str),
    /// The usage does not fit the nominal table.
    #[error("the partition function has {got} entries, the nominal table {expected}")]
    UsageMismatch {
        /// Entries (trim, node) in the usage.
        got: usize,
        /// Entries in the nominal table.
        expected: usize,
    },
}

/// A recalculated value function and how much of it the warm start knew.
#[derive(Debug, Clone)]
pub struct Recalculation {
    /// The solve of the reconfigured problem.
    pub solution: Solution,
    /// `(trim, node)` values seeded from the nominal table.
    pub seeded: usize,
}

/// The warm-start table of `reconfigured` from the nominal solve
/// (`nominal_values` of `nominal`, whose [`crate::partition::primitive_usage`]
/// is `usage`): the nominal value on every `(trim, node)` where it is valid
/// for the reconfigured automaton (module docs), `inf` elsewhere, and the
/// number of values seeded. Trims are matched by their parameters
/// ([`ModeMap::between`]); a new trim has no nominal value.
///
/// # Errors
/// [`WarmStartError`] when the grids, goals or coasting rules differ or the
/// usage does not fit.
pub fn warm_start(
    nominal: &MaProblem<'_>,
    nominal_values: &ValueTable,
    usage: &Usage,
    reconfigured: &MaProblem<'_>,
) -> Result<(ValueTable, usize), WarmStartError> {
    let grid = reconfigured.grid();
    let n = grid.len();
    if nominal_values.grid() != grid || nominal.grid() != grid {
        return Err(WarmStartError::GridMismatch { nominal: nominal_values.grid().len(), reconfigured: n });
    }
    let (gn, gr) = (nominal.goal(), reconfigured.goal());
    if gn.position_tolerance != gr.position_tolerance
        || gn.heading_tolerance_deg != gr.heading_tolerance_deg
        || nominal.dp_goal().position_tolerance != reconfigured.dp_goal().position_tolerance
    {
        return Err(WarmStartError::ProblemMismatch("goal tolerance"));
    }
    if nominal.coast_rule() != reconfigured.coast_rule() {
        return Err(WarmStartError::ProblemMismatch("coasting rule"));
    }
    let (na, ra) = (nominal.automaton(), reconfigured.automaton());
    let map = ModeMap::between(na, ra);
    // the goal trims must be the same trims (by parameters)
    let goal_mapped: Vec<Option<usize>> = gr
        .trims
        .iter()
        .map(|&q| match map.entry(q) {
            [(m, w)] if *w == 1.0 => Some(*m),
            _ => None,
        })
        .collect();
    let mut mapped: Vec<usize> = goal_mapped.iter().flatten().copied().collect();
    mapped.sort_unstable();
    let mut nominal_goal = gn.trims.clone();
    nominal_goal.sort_unstable();
    if goal_mapped.contains(&None) || mapped != nominal_goal {
        return Err(WarmStartError::ProblemMismatch("goal trim"));
    }
    if usage.raw().len() != usage.words() * nominal_values.modes() * n {
        return Err(WarmStartError::UsageMismatch {
            got: usage.raw().len() / usage.words().max(1),
            expected: nominal_values.modes() * n,
        });
    }
    let mask = removed_mask(na, ra);
    let m = ra.n_trims();
    let mut values = vec![f64::INFINITY; m * n];
    let mut seeded = 0;
    for (r, block) in values.chunks_mut(n).enumerate() {
        let [(q, w)] = map.entry(r) else { continue };
        if *w != 1.0 {
            continue;
        }
        for (k, v) in block.iter_mut().enumerate() {
            let j = nominal_values.at(*q, k);
            if j.is_finite() && usage.disjoint(*q, k, &mask) {
                *v = j;
                seeded += 1;
            }
        }
    }
    let table = ValueTable::new(grid.clone(), m, values).expect("nominal values are never NaN");
    Ok((table, seeded))
}

/// Recalculate the value function of `reconfigured`, warm-started from the
/// nominal solve `nominal_solution` of `nominal` ([`warm_start`]), with the
/// horizontal-plane kernel where it applies ([`crate::plane::solve_from`]).
///
/// # Errors
/// [`RecalcError`]: the warm start does not fit, or the solve fails.
pub fn recalculate(
    nominal: &MaProblem<'_>,
    nominal_solution: &Solution,
    reconfigured: &MaProblem<'_>,
    solver: &Solver,
    observer: &mut dyn Observer,
) -> Result<Recalculation, RecalcError> {
    let usage = crate::partition::primitive_usage(nominal, nominal_solution);
    let (initial, seeded) = warm_start(nominal, &nominal_solution.values, &usage, reconfigured)?;
    let solution = crate::plane::solve_from(reconfigured, solver, Some(&initial), observer)?;
    Ok(Recalculation { solution, seeded })
}

/// Why a recalculation failed.
#[derive(Debug, thiserror::Error)]
pub enum RecalcError {
    /// The warm start does not fit.
    #[error(transparent)]
    WarmStart(#[from] WarmStartError),
    /// The solve failed.
    #[error(transparent)]
    Solve(#[from] DpError),
}

#[cfg(test)]
mod tests {
    use super::*;
    use automaton::{apply_edits, Edit};
    use dp::{InfinityRule, Silent, SolverSettings};
    use grid::{Axis, Grid};

    use crate::ma::{CoastRule, Goal};

    fn solver(infinity: InfinityRule) -> Solver {
        Solver::new(SolverSettings { tolerance: 1e-9, max_iterations: 10_000, parallel: false, infinity }).unwrap()
    }

    fn line_spec() -> automaton::Automaton {
        automaton::parse_spec(
            r#"
            format = "vfguide-automaton/1"
            name = "four-speeds"
            kinematics = "line"
            [maneuver_model]
            kind = "constant-acceleration"
            accel_min = -0.5
            accel_max = 0.5
            [[trim]]
            id = 1
            velocity = -1.0
            to = "all"
            [[trim]]
            id = 2
            velocity = 0.0
            to = "all"
            [[trim]]
            id = 3
            velocity = 1.0
            to = "all"
            [[trim]]
            id = 4
            velocity = 2.0
            to = "all"
            "#,
            "four-speeds.toml",
        )
        .unwrap()
    }

    /// Warm and cold solves of every single-trim and single-maneuver loss
    /// agree to the tolerance, and the warm start seeds exactly the nodes
    /// whose value did not move.
    #[test]
    fn warm_start_matches_a_cold_solve_after_each_single_loss() {
        let a = line_spec();
        let grid = Grid::new(vec![Axis::uniform(-20.0, 20.0, 81).unwrap()]).unwrap();
        let goal_trim = a.trim_index(2).unwrap();
        for rule in [InfinityRule::Strict, InfinityRule::Renormalize { min_weight: 1e-6 }] {
            let s = solver(rule);
            let goal = Goal { trims: vec![goal_trim], position_tolerance: 0.25, heading_tolerance_deg: 0.0 };
            let pn = MaProblem::new(&a, &grid, goal.clone(), CoastRule::ToNextNode, 0.25);
            let nominal = crate::plane::solve(&pn, &s, &mut Silent).unwrap();
            let mut edits: Vec<Edit> = a.trims().iter().filter(|t| t.id != 2).map(|t| Edit::RemoveTrim(t.id)).collect();
            edits.extend(a.maneuvers().iter().enumerate().map(|(k, _)| Edit::RemoveManeuver {
                from: a.trims()[a.source_index(k)].id,
                to: a.trims()[a.target_index(k)].id,
            }));
            assert!(edits.len() > 5);
            for e in edits {
                let b = apply_edits(&a, std::slice::from_ref(&e)).unwrap();
                let pr = pn.for_automaton(&b).unwrap();
                let cold = crate::plane::solve(&pr, &s, &mut Silent).unwrap();
                let warm = recalculate(&pn, &nominal, &pr, &s, &mut Silent).unwrap();
                assert!(warm.seeded > 0, "{e}: nothing seeded");
                // Lemma 3.4: the seeded values are already the reconfigured optimum
                let usage = crate::partition::primitive_usage(&pn, &nominal);
                let (seed, seeded) = warm_start(&pn, &nominal.values, &usage, &pr).unwrap();
                assert_eq!(seeded, warm.seeded);
                for (i, (v, c)) in seed.values().iter().zip(cold.values.values()).enumerate() {
                    if v.is_finite() {
                        assert!((v - c).abs() <= 1e-6, "{e} {rule:?}: seeded value {i} is {v}, the optimum {c}");
                    }
                }
                for (i, (c, w)) in cold.values.values().iter().zip(warm.solution.values.values()).enumerate() {
                    assert_eq!(c.is_finite(), w.is_finite(), "{e} {rule:?}: value {i}: cold {c}, warm {w}");
                    if c.is_finite() {
                        assert!((c - w).abs() <= 1e-6, "{e} {rule:?}: value {i}: cold {c}, warm {w}");
                    }
                }
                // Lemma 3.1: a removal never lowers a value
                let map = ModeMap::between(&a, &b);
                for r in 0..b.n_trims() {
                    let [(q, _)] = map.entry(r) else { panic!("{e}: trim {r} unmatched") };
                    for k in 0..grid.len() {
                        assert!(cold.values.at(r, k) >= nominal.values.at(*q, k) - 1e-9, "{e}: Lemma 3.1 at {k}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_warm_start_for_another_goal_is_refused() {
        let a = line_spec();
        let grid = Grid::new(vec![Axis::uniform(-20.0, 20.0, 41).unwrap()]).unwrap();
        let g = |q: usize, tol: f64| Goal { trims: vec![q], position_tolerance: tol, heading_tolerance_deg: 0.0 };
        let s = solver(InfinityRule::Strict);
        let pn = MaProblem::new(&a, &grid, g(1, 0.5), CoastRule::ToNextNode, 0.5);
        let nominal = crate::plane::solve(&pn, &s, &mut Silent).unwrap();
        let other_trim = MaProblem::new(&a, &grid, g(2, 0.5), CoastRule::ToNextNode, 0.5);
        let err = recalculate(&pn, &nominal, &other_trim, &s, &mut Silent).unwrap_err();
        assert!(err.to_string().contains("goal trim"), "{err}");
        let other_tol = MaProblem::new(&a, &grid, g(1, 1.0), CoastRule::ToNextNode, 1.0);
        let err = recalculate(&pn, &nominal, &other_tol, &s, &mut Silent).unwrap_err();
        assert!(err.to_string().contains("goal tolerance"), "{err}");
        let coarse = Grid::new(vec![Axis::uniform(-20.0, 20.0, 21).unwrap()]).unwrap();
        let other_grid = MaProblem::new(&a, &coarse, g(1, 0.5), CoastRule::ToNextNode, 0.5);
        let err = recalculate(&pn, &nominal, &other_grid, &s, &mut Silent).unwrap_err();
        assert!(err.to_string().contains("grid"), "{err}");
    }
}
