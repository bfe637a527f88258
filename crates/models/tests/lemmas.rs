//! Lemmas 3.1 and 3.3 of the thesis as properties of the DP and of the
//! look-ahead strategy on random double-integrator maneuver automata.

use automaton::{apply_edits, Automaton, Edit};
use dp::{InfinityRule, Silent, Solution, Solver, SolverSettings};
use grid::{Axis, Grid};
use guidance::law::{decide, simulate, Reader, SimSettings};
use guidance::lookahead::{LookaheadPilot, LookaheadSettings};
use guidance::partition::{primitive_usage, removed_mask};
use guidance::{CoastRule, Goal, MaProblem, ModeMap, ValueView, COAST};
use proptest::prelude::*;
use vfguide_models::di::ma_automaton;

const POOL: [f64; 12] = [-6.0, -3.0, -1.5, -0.7, -0.3, -0.1, 0.1, 0.3, 0.7, 1.5, 3.0, 6.0];

fn grid() -> Grid {
    Grid::new(vec![Axis::uniform(-10.0, 10.0, 401).unwrap()]).unwrap()
}

fn solve(a: &Automaton, g: &Grid) -> Solution {
    solve_with(a, g, SolverSettings::default().infinity)
}

fn solve_with(a: &Automaton, g: &Grid, infinity: InfinityRule) -> Solution {
    let zero = a.trims().iter().position(|t| t.velocity == 0.0).unwrap();
    let goal = Goal { trims: vec![zero], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    let p = MaProblem::new(a, g, goal, CoastRule::ToNextNode, 0.0);
    let s = Solver::new(SolverSettings { tolerance: 1e-10, parallel: false, infinity, ..Default::default() }).unwrap();
    s.solve(&p, &mut Silent).unwrap()
}

fn velocities(mask: u16) -> Vec<f64> {
    let mut v: Vec<f64> = POOL.iter().enumerate().filter(|(i, _)| mask >> i & 1 == 1).map(|(_, v)| *v).collect();
    v.push(0.0);
    // keep both signs so that goals on either side are reachable
    if !v.iter().any(|x| *x > 0.0) {
        v.push(1.0);
    }
    if !v.iter().any(|x| *x < 0.0) {
        v.push(-1.0);
    }
    v.sort_by(f64::total_cmp);
    v
}

fn index_of(a: &Automaton, v: f64) -> usize {
    a.trims().iter().position(|t| t.velocity == v).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Lemma 3.1, first bullet: adding primitives to a connected automaton
    /// (U_nom subset of U_rcfg) never raises the cost-to-go:
    /// J*_nom(x) >= J*_rcfg(x) at every grid state of every nominal trim.
    #[test]
    fn lemma_3_1_adding_primitives_never_raises_cost(
        nom_mask in 1u16..(1 << 12),
        extra_mask in 1u16..(1 << 12),
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
    ) {
        let vn = velocities(nom_mask);
        // the reconfigured trims are the nominal ones plus extras from the pool
        let mut vr = vn.clone();
        vr.extend(POOL.iter().enumerate().filter(|(i, _)| extra_mask >> i & 1 == 1).map(|(_, v)| *v));
        vr.sort_by(f64::total_cmp);
        vr.dedup();
        let nom = ma_automaton("nominal", &vn, amin, amax).unwrap();
        let rcfg = ma_automaton("reconfigured", &vr, amin, amax).unwrap();
        let g = grid();
        let (jn, jr) = (solve(&nom, &g), solve(&rcfg, &g));
        for (q, t) in nom.trims().iter().enumerate() {
            let r = index_of(&rcfg, t.velocity);
            for node in 0..g.len() {
                let (a, b) = (jn.values.at(q, node), jr.values.at(r, node));
                prop_assert!(a >= b - 1e-7, "trim v = {} node {node}: J_nom = {a} < J_rcfg = {b}", t.velocity);
            }
        }
    }

    /// Lemma 3.1, second bullet: removing primitives (U_rcfg subset of
    /// U_nom, still connected) leaves the cost-to-go unchanged wherever the
    /// nominal optimal policy uses only primitives that remain
    /// (J*_nom(x) = J*_rcfg(x)); everywhere else it can only rise.
    #[test]
    fn lemma_3_1_removing_unused_primitives_keeps_cost(
        nom_mask in 1u16..(1 << 12),
        drop_trim in 0usize..12,
        drop_pairs in proptest::collection::vec((0usize..14, 0usize..14), 0..6),
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
    ) {
        let vn = velocities(nom_mask);
        let nom = ma_automaton("nominal", &vn, amin, amax).unwrap();
        let mut edits = Vec::new();
        let droppable: Vec<&automaton::Trim> = nom.trims().iter().filter(|t| t.velocity != 0.0).collect();
        let victim = droppable[drop_trim % droppable.len()];
        // keep at least one trim of each sign
        let same_sign = droppable.iter().filter(|t| t.velocity.signum() == victim.velocity.signum()).count();
        if same_sign > 1 {
            edits.push(Edit::RemoveTrim(victim.id));
        }
        let mut rcfg = apply_edits(&nom, &edits).unwrap();
        for (i, j) in drop_pairs {
            let n = rcfg.n_trims();
            let (a, b) = (rcfg.trims()[i % n].id, rcfg.trims()[j % n].id);
            if a == b || rcfg.maneuver_between(a, b).is_none() {
                continue;
            }
            let trial = apply_edits(&rcfg, &[Edit::RemoveManeuver { from: a, to: b }]).unwrap();
            if trial.is_strongly_connected() {
                rcfg = trial;
            }
        }
        prop_assume!(rcfg.is_strongly_connected());
        let g = grid();
        let (jn, jr) = (solve(&nom, &g), solve(&rcfg, &g));
        let zero = index_of(&nom, 0.0);
        let p = MaProblem::new(&nom, &g, Goal { trims: vec![zero], position_tolerance: 0.0, heading_tolerance_deg: 0.0 }, CoastRule::ToNextNode, 0.0);
        let usage = primitive_usage(&p, &jn);
        let mask = removed_mask(&nom, &rcfg);
        let mut unchanged = 0;
        for (q, t) in nom.trims().iter().enumerate() {
            let Some(r) = rcfg.trims().iter().position(|x| x.velocity == t.velocity) else { continue };
            for node in 0..g.len() {
                let (a, b) = (jn.values.at(q, node), jr.values.at(r, node));
                prop_assert!(b >= a - 1e-7, "removal lowered J at trim v = {} node {node}: {b} < {a}", t.velocity);
                if a.is_finite() && usage.disjoint(q, node, &mask) {
                    unchanged += 1;
                    prop_assert!((a - b).abs() <= 1e-7 * a.max(1.0), "trim v = {} node {node}: policy avoids removed primitives but J moved {a} -> {b}", t.velocity);
                }
            }
        }
        // the property must be exercised, not vacuous
        prop_assert!(unchanged > 0);
    }

}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Lemma 3.3: from a state with a sequence of surviving primitives to
    /// the goal (here: the recalculated guidance run reaches it), the
    /// look-ahead strategy, flying the reconfigured automaton with the
    /// *nominal* value function only, finds a path to the goal too.
    #[test]
    fn lemma_3_3_lookahead_reaches_the_goal_where_a_surviving_path_exists(
        nom_mask in 1u16..(1 << 12),
        drop_trim in 0usize..12,
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
        starts in proptest::collection::vec((0usize..14, -8.0f64..8.0), 3),
    ) {
        let vn = velocities(nom_mask);
        let nom = ma_automaton("nominal", &vn, amin, amax).unwrap();
        let droppable: Vec<&automaton::Trim> = nom.trims().iter().filter(|t| t.velocity != 0.0).collect();
        let victim = droppable[drop_trim % droppable.len()];
        let same_sign = droppable.iter().filter(|t| t.velocity.signum() == victim.velocity.signum()).count();
        prop_assume!(same_sign > 1);
        let rcfg = apply_edits(&nom, &[Edit::RemoveTrim(victim.id)]).unwrap();
        let g = grid();
        // renormalised reads: strict ones leave these tables unreached off the goal (maneuvers
        // land between nodes)
        let rule = InfinityRule::Renormalize { min_weight: 1e-6 };
        let (jn, jr) = (solve_with(&nom, &g, rule), solve_with(&rcfg, &g, rule));
        let zero = index_of(&rcfg, 0.0);
        // flown to within 0.01 ft of the goal (the DP's goal is the node itself)
        let goal = Goal { trims: vec![zero], position_tolerance: 0.01, heading_tolerance_deg: 0.0 };
        let p = MaProblem::new(&rcfg, &g, goal.clone(), CoastRule::ToNextNode, 0.0);
        let map = ModeMap::between(&nom, &rcfg);
        let view = ValueView::new(&jn.values, &map).with_rule(rule);
        let recalculated_vf = Reader { table: &jr.values, rule };
        let at_goal = |m: usize, x: &[f64]| goal.contains(automaton::Kinematics::Line, m, x);
        let sim = SimSettings { max_time: 200.0, max_decisions: 20_000, record_all: false };
        let mut exercised = 0;
        for (q, x) in starts {
            let mode = q % rcfg.n_trims();
            // start on a grid node, as the DP's values are exact there
            let x0 = [g.axes()[0].points()[g.axes()[0].locate(x).unwrap().0]];
            let recalculated = simulate(|m, s, _| decide(&p, &recalculated_vf, m, s), at_goal, mode, &x0, COAST, &sim);
            if !recalculated.reached() {
                continue;
            }
            exercised += 1;
            let mut pilot = LookaheadPilot::new(&p, &view, LookaheadSettings::default());
            let run = simulate(|m, s, t| pilot.choose(m, s, t), at_goal, mode, &x0, COAST, &sim);
            prop_assert!(
                run.reached(),
                "from trim v = {} at x = {}: recalculated run reaches the goal at {:.3} s, look-ahead ends {:?} at {:.3} s",
                rcfg.trims()[mode].velocity, x0[0], recalculated.time, run.outcome, run.time
            );
        }
        prop_assume!(exercised > 0);
    }
}
