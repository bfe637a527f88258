//! Guidance safety (docs/RELIABILITY.md): after any reconfiguration, the
//! guidance law of Eq. 2.2 flown with the nominal value function never
//! commands a primitive whose successor has an infinite value while a finite
//! option exists, picks the least option, and every run ends (goal, no
//! solution or budget) within the stated bound.
//!
//! `cargo test` runs 256 random reconfigurations; `PROPTEST_CASES=10000
//! cargo test --release -p vfguide-models --test safety` runs the 10,000 the
//! reliability issue asks for.

use automaton::{apply_edits, Automaton, Edit};
use dp::{HybridProblem, InfinityRule, Silent, Solver, SolverSettings};
use grid::{Axis, Grid};
use guidance::law::{decide, simulate, Decision, Outcome, SimSettings, ValueSource, DECISION_TIE};
use guidance::{CoastRule, Goal, MaProblem, ModeMap, ValueView, COAST};
use proptest::prelude::*;
use vfguide_models::di::ma_automaton;

const POOL: [f64; 12] = [-6.0, -3.0, -1.5, -0.7, -0.3, -0.1, 0.1, 0.3, 0.7, 1.5, 3.0, 6.0];

/// Budgets of every run: the stated bound is `max_time` plus the longest
/// primitive of the automaton flown (a maneuver, or a coasting step to the
/// next grid node: one cell at the slowest moving trim's speed), and
/// `max_decisions` decisions.
const SIM: SimSettings = SimSettings { max_time: 120.0, max_decisions: 20_000, record_all: true };

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

fn velocities(mask: u16) -> Vec<f64> {
    let mut v: Vec<f64> = POOL.iter().enumerate().filter(|(i, _)| mask >> i & 1 == 1).map(|(_, v)| *v).collect();
    v.push(0.0);
    v.sort_by(f64::total_cmp);
    v
}

/// A random reconfiguration of `nom`: trims removed (never the one at rest),
/// trims added from the pool, maneuvers removed; connectivity is not kept,
/// so some goals become unreachable.
fn reconfigure(nom: &Automaton, drop_trims: u16, add_mask: u16, drop_pairs: &[(usize, usize)]) -> Automaton {
    let mut edits: Vec<Edit> = nom
        .trims()
        .iter()
        .enumerate()
        .filter(|(i, t)| t.velocity != 0.0 && drop_trims >> (i % 16) & 1 == 1)
        .map(|(_, t)| Edit::RemoveTrim(t.id))
        .collect();
    let mut a = apply_edits(nom, &edits).unwrap();
    let mut next_id = nom.trims().iter().map(|t| t.id).max().unwrap() + 1;
    for (i, v) in POOL.iter().enumerate() {
        if add_mask >> i & 1 == 1 && a.trims().iter().all(|t| t.velocity != *v) {
            let all: Vec<u32> = a.trims().iter().map(|t| t.id).collect();
            let mut trim = a.trims()[0].clone();
            trim.id = next_id;
            trim.velocity = *v;
            next_id += 1;
            edits = vec![Edit::AddTrim { trim, to: all.clone(), from: all }];
            a = apply_edits(&a, &edits).unwrap();
        }
    }
    for &(i, j) in drop_pairs {
        let n = a.n_trims();
        let (f, t) = (a.trims()[i % n].id, a.trims()[j % n].id);
        if f != t && a.maneuver_between(f, t).is_some() {
            a = apply_edits(&a, &[Edit::RemoveManeuver { from: f, to: t }]).unwrap();
        }
    }
    a
}

/// Eq. 2.2 by brute force: the least score over every option, switches
/// excluded (a double integrator has none).
fn least_option<P: HybridProblem, V: ValueSource>(p: &P, v: &V, mode: usize, s: &[f64]) -> f64 {
    let mut best = f64::INFINITY;
    p.actions(mode, s, |a| {
        let j = p.terminal(a.to_mode, a.to_state).unwrap_or_else(|| v.value(a.to_mode, a.to_state));
        best = best.min(a.cost + j);
    });
    best
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    /// Guidance safety on random reconfigurations of random double-integrator
    /// automata (the nominal value function read through the trim map, as
    /// the reconfigured strategy does): (1) a decision with a finite score is
    /// the least option (to the law's tie margin, `DECISION_TIE`), (2) the law reports no
    /// decision only when every option is infinite, so it never commands an
    /// infinite successor while a finite one exists, (3) every run ends
    /// within `SIM.max_time` plus the longest primitive (maneuver or coasting
    /// step) and within
    /// `SIM.max_decisions` decisions, and a run that reports the goal ends in it.
    #[test]
    fn guidance_never_commands_an_infinite_successor_while_a_finite_option_exists(
        nom_mask in 1u16..(1 << 12),
        drop_trims in any::<u16>(),
        add_mask in any::<u16>(),
        drop_pairs in proptest::collection::vec((0usize..16, 0usize..16), 0..8),
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
        starts in proptest::collection::vec((-9.5f64..9.5, 0usize..16), 3),
    ) {
        let nom = ma_automaton("nominal", &velocities(nom_mask), amin, amax).unwrap();
        let rcfg = reconfigure(&nom, drop_trims, add_mask, &drop_pairs);
        let g = Grid::new(vec![Axis::uniform(-10.0, 10.0, 101).unwrap()]).unwrap();
        let rule = InfinityRule::Renormalize { min_weight: 1e-6 };
        let zero_n = nom.trims().iter().position(|t| t.velocity == 0.0).unwrap();
        let goal_n = Goal { trims: vec![zero_n], position_tolerance: 0.05, heading_tolerance_deg: 0.0 };
        let pn = MaProblem::new(&nom, &g, goal_n, CoastRule::ToNextNode, 0.05);
        let solver = Solver::new(SolverSettings { tolerance: 1e-9, parallel: false, infinity: rule, ..Default::default() }).unwrap();
        let jn = solver.solve(&pn, &mut Silent).unwrap();
        let pr = pn.for_automaton(&rcfg).expect("the trim at rest is kept");
        let map = ModeMap::between(&nom, &rcfg);
        let view = ValueView::new(&jn.values, &map).with_rule(rule);
        let longest_maneuver = rcfg.maneuvers().iter().map(|m| m.duration_s).fold(0.0, f64::max);
        // coasting goes node to node: one cell at the slowest moving trim's speed
        let cell = g.axes()[0].uniform_step().expect("uniform grid");
        let slowest = rcfg.trims().iter().map(|t| t.velocity.abs()).filter(|v| *v > 0.0).fold(f64::INFINITY, f64::min);
        let longest = longest_maneuver.max(cell / slowest);
        let goal = pr.goal().clone();
        let kin = rcfg.kinematics();
        for (x0, q0) in starts {
            let mode0 = q0 % rcfg.n_trims();
            let mut violation: Option<String> = None;
            let run = simulate(
                |m, s, _| {
                    let d: Option<Decision> = decide(&pr, &view, m, s);
                    let least = least_option(&pr, &view, m, s);
                    match d {
                        Some(d) if d.score.is_finite() => {
                            // the law keeps the first of near-ties (DECISION_TIE, relative)
                            let margin = 1.0001 * DECISION_TIE * least.abs().max(1.0);
                            if d.score > least + margin && violation.is_none() {
                                violation = Some(format!("trim {m} at {s:?}: chose {} but {least} exists", d.score));
                            }
                        }
                        _ if least.is_finite() && violation.is_none() => {
                            violation = Some(format!("trim {m} at {s:?}: no finite decision but {least} exists"));
                        }
                        _ => {}
                    }
                    d
                },
                |m, s| goal.contains(kin, m, s),
                mode0,
                &[x0],
                COAST,
                &SIM,
            );
            prop_assert!(violation.is_none(), "{}", violation.unwrap());
            prop_assert!(run.time <= SIM.max_time + longest + 1e-9, "run lasted {} s", run.time);
            prop_assert!(run.decisions <= SIM.max_decisions);
            if run.outcome == Outcome::Reached {
                let last = run.samples.last().unwrap();
                prop_assert!(goal.contains(kin, last.mode, &last.state));
            }
        }
    }
}
