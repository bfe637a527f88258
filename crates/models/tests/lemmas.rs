//! Lemmas 3.1, 3.3 and 3.4, Theorem 3.1 and Definition 2.3 of the thesis as
//! properties of the DP, the guidance law and the look-ahead strategy on
//! random double-integrator maneuver automata.

use automaton::{apply_edits, Automaton, Edit};
use dp::{InfinityRule, Silent, Solution, Solver, SolverSettings, Termination};
use grid::{Axis, Grid};
use guidance::law::{decide, simulate, Reader, SimSettings, ValueSource};
use guidance::lookahead::{LookaheadPilot, LookaheadSettings};
use guidance::partition::{primitive_usage, removed_mask, Validity};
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

/// The solution of value iteration, converged or not: wrap it in [`converged!`].
fn solve_with(a: &Automaton, g: &Grid, infinity: InfinityRule) -> Solution {
    let zero = a.trims().iter().position(|t| t.velocity == 0.0).unwrap();
    let goal = Goal { trims: vec![zero], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
    let p = MaProblem::new(a, g, goal, CoastRule::ToNextNode, 0.0);
    let s = Solver::new(SolverSettings { tolerance: 1e-10, parallel: false, infinity, ..Default::default() }).unwrap();
    s.solve(&p, &mut Silent).unwrap()
}

/// The solution `$sol` if value iteration converged; otherwise the case is rejected
/// (`prop_assume!`). The lemmas are statements about the fixed point of Eq. 2.1, and a
/// table stopped at the iteration cap is not one. Such automata exist among the random
/// ones: states that cannot stop on the grid read each other through renormalised
/// stencils and count to infinity (docs/RELIABILITY.md, "Found, diagnosed, open"). A
/// random run of the Definition 2.3 property met one before this guard: velocities
/// {-6, -1.5, -0.7, -0.1, 0, 6} ft/s, amax = 1.762 ft/s^2, 10,000 sweeps, residual
/// 0.51 s, values near 20,577 s that rise along a coasting step (saved in
/// `lemmas.proptest-regressions`). They are rare: on that velocity set 6 of 600
/// (amin, amax) pairs, all with amax in [1.76, 1.77] ft/s^2; none of 300 random automata.
macro_rules! converged {
    ($sol:expr) => {{
        let sol: Solution = $sol;
        let why = format!("value iteration stopped at {} sweeps, residual {:.3e}", sol.iterations, sol.residual);
        prop_assume!(sol.termination == Termination::Converged, "{}", why);
        sol
    }};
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

/// A random double-integrator automaton solved on a 0.1 ft line grid for
/// flying runs: its value function, the trim at rest and the flown goal
/// (0.01 ft of the origin, at rest).
struct NominalRun {
    a: Automaton,
    g: Grid,
    rule: InfinityRule,
    j: Solution,
    zero: usize,
    goal: Goal,
}

fn nominal_run(nom_mask: u16, amin: f64, amax: f64) -> NominalRun {
    let a = ma_automaton("nominal", &velocities(nom_mask), amin, amax).unwrap();
    let g = Grid::new(vec![Axis::uniform(-10.0, 10.0, 201).unwrap()]).unwrap();
    let rule = InfinityRule::Renormalize { min_weight: 1e-6 };
    let j = solve_with(&a, &g, rule);
    let zero = index_of(&a, 0.0);
    let goal = Goal { trims: vec![zero], position_tolerance: 0.01, heading_tolerance_deg: 0.0 };
    NominalRun { a, g, rule, j, zero, goal }
}

/// The moving trim picked by `pick` (modulo their number) if another moving
/// trim of the same sign remains once it is removed (the automaton stays
/// controllable), else `None`.
fn droppable_trim(nom: &Automaton, pick: usize) -> Option<automaton::TrimId> {
    let moving: Vec<&automaton::Trim> = nom.trims().iter().filter(|t| t.velocity != 0.0).collect();
    let victim = moving[pick % moving.len()];
    let same_sign = moving.iter().filter(|t| t.velocity.signum() == victim.velocity.signum()).count();
    (same_sign > 1).then_some(victim.id)
}

fn index_of(a: &Automaton, v: f64) -> usize {
    a.trims().iter().position(|t| t.velocity == v).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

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
        let (jn, jr) = (converged!(solve(&nom, &g)), converged!(solve(&rcfg, &g)));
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
        let (jn, jr) = (converged!(solve(&nom, &g)), converged!(solve(&rcfg, &g)));
        let zero = index_of(&nom, 0.0);
        let p = MaProblem::new(&nom, &g, Goal { trims: vec![zero], position_tolerance: 0.0, heading_tolerance_deg: 0.0 }, CoastRule::ToNextNode, 0.0);
        let usage = primitive_usage(&p, &jn);
        let mask = removed_mask(&nom, &rcfg);
        let mut unchanged = 0;
        for (q, t) in nom.trims().iter().enumerate() {
            let Some(r) = rcfg.matching_trim(t) else { continue };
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
        let victim = droppable_trim(&nom, drop_trim);
        prop_assume!(victim.is_some());
        let rcfg = apply_edits(&nom, &[Edit::RemoveTrim(victim.unwrap())]).unwrap();
        let g = grid();
        // renormalised reads: strict ones leave these tables unreached off the goal (maneuvers
        // land between nodes)
        let rule = InfinityRule::Renormalize { min_weight: 1e-6 };
        let (jn, jr) = (converged!(solve_with(&nom, &g, rule)), converged!(solve_with(&rcfg, &g, rule)));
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Lemma 3.4: where the partition function says the nominal policy
    /// (closed over interpolation) uses only primitives the reconfigured
    /// automaton still has, and every stencil node is reached
    /// (`partition::Validity`, the achievable destination region), the
    /// nominal value function is valid under U_rcfg: the reconfigured
    /// automaton achieves it, `J_rcfg <= J_nom` (1e-7 relative), at grid
    /// nodes and between them. With exact values Lemma 3.1 adds `J_rcfg >=
    /// J_nom`, so they are equal; with the renormalised reads these small
    /// grids need (strict reads leave them unreached off the goal), removing
    /// primitives changes which corners are reached and `J_rcfg` can fall
    /// below `J_nom` (measured: up to 1.1 % on this 0.1 ft grid), so only
    /// the direction the lemma claims is asserted.
    #[test]
    fn lemma_3_4_nominal_value_is_valid_where_the_partition_avoids_lost_primitives(
        nom_mask in 1u16..(1 << 12),
        drop_trim in 0usize..12,
        drop_pairs in proptest::collection::vec((0usize..14, 0usize..14), 0..4),
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
        probes in proptest::collection::vec((0usize..14, -10.0f64..10.0), 32),
    ) {
        let vn = velocities(nom_mask);
        let nom = ma_automaton("nominal", &vn, amin, amax).unwrap();
        let mut rcfg = match droppable_trim(&nom, drop_trim) {
            Some(id) => apply_edits(&nom, &[Edit::RemoveTrim(id)]).unwrap(),
            None => nom.clone(),
        };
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
        let g = Grid::new(vec![Axis::uniform(-10.0, 10.0, 201).unwrap()]).unwrap();
        // renormalised reads: strict ones leave these tables unreached off the goal
        // (maneuvers land between nodes), which would make the property nearly vacuous
        let rule = InfinityRule::Renormalize { min_weight: 1e-6 };
        let (jn, jr) = (converged!(solve_with(&nom, &g, rule)), converged!(solve_with(&rcfg, &g, rule)));
        let zero = index_of(&nom, 0.0);
        let goal = Goal { trims: vec![zero], position_tolerance: 0.0, heading_tolerance_deg: 0.0 };
        let p = MaProblem::new(&nom, &g, goal, CoastRule::ToNextNode, 0.0);
        let usage = primitive_usage(&p, &jn);
        let validity = Validity::new(&nom, &rcfg, &jn.values, &usage);
        let map = ModeMap::between(&nom, &rcfg);
        let nominal = ValueView::new(&jn.values, &map).with_rule(rule);
        let recalculated = Reader { table: &jr.values, rule };
        let nodes = g.axes()[0].points().to_vec();
        let mut valid = 0;
        let points = (0..rcfg.n_trims()).flat_map(|r| nodes.iter().map(move |&x| (r, x)));
        for (r, x) in points.chain(probes.into_iter().map(|(q, x)| (q % rcfg.n_trims(), x))) {
            if !validity.valid(r, &[x]) {
                continue;
            }
            valid += 1;
            let (a, b) = (nominal.value(r, &[x]), recalculated.value(r, &[x]));
            prop_assert!(a.is_finite(), "valid but infinite at trim v = {} x = {x}", rcfg.trims()[r].velocity);
            // valid under U_rcfg: the nominal value is achieved by the reconfigured automaton
            prop_assert!(b <= a + 1e-7 * a.max(1.0),
                "trim v = {} x = {x}: valid region, but J_rcfg = {b} > J_nom = {a}", rcfg.trims()[r].velocity);

        }
        // the property must be exercised (the goal node is always valid)
        prop_assert!(valid > 0);
    }

    /// Theorem 3.1 (principle of optimality): the tails of an optimal run
    /// are optimal runs. A run flown by the guidance law (Eq. 2.2) from a
    /// random state, of total time `T`, is compared at each of its maneuver
    /// decisions `k` (time `t_k`, state `x_k`) with exact optima from the
    /// enumeration oracle (not the DP): the tail's time `T - t_k`
    ///
    /// * exceeds the exact optimum `J*(x_k)` by at most what the whole run
    ///   exceeds `J*(x_0)` (1e-6 s slack): a tail is never further from
    ///   optimal than its run, so the tails of an optimal run are optimal;
    /// * is not below the exact optimum from `x_k` to where the run ended
    ///   (`x_end`, within the flown goal's 0.01 ft of the origin, at rest):
    ///   the tail is such a path, so no tail beats the optimum.
    #[test]
    fn theorem_3_1_tails_of_optimal_runs_are_optimal(
        nom_mask in 1u16..(1 << 12),
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
        starts in proptest::collection::vec((0usize..14, -8.0f64..8.0), 2),
    ) {
        let NominalRun { a, g, rule, j, zero, goal } = nominal_run(nom_mask, amin, amax);
        let j = converged!(j);
        let p = MaProblem::new(&a, &g, goal.clone(), CoastRule::ToNextNode, 0.0);
        let reader = Reader { table: &j.values, rule };
        let at_goal = |m: usize, x: &[f64]| goal.contains(automaton::Kinematics::Line, m, x);
        let sim = SimSettings { max_time: 200.0, max_decisions: 20_000, record_all: false };
        let oracle = |q: usize, x: f64| vfguide_models::di::ma_oracle(&a, q, x, zero, 3, -10.0, 10.0);
        let mut tails = 0;
        for (q, x) in starts {
            let q = q % a.n_trims();
            let (best, inside) = oracle(q, x);
            if !(inside && best.is_finite()) {
                continue;
            }
            let run = simulate(|m, s, _| decide(&p, &reader, m, s), at_goal, q, &[x], COAST, &sim);
            // the theorem is about runs that reach the goal (on this coarse grid the law
            // can end in a decision cycle from a few states; guidance safety is another test)
            if !run.reached() {
                continue;
            }
            let e = run.time - best;
            for s in &run.samples[..run.samples.len() - 1] {
                let (opt, inside) = oracle(s.mode, s.state[0]);
                if !inside {
                    continue;
                }
                tails += 1;
                let tail = run.time - s.t;
                let what = format!(
                    "tail from t = {:.4} s (trim v = {}, x = {:.4}): {tail:.4} s, exact optimum {opt:.4} s, run {:.4} s, excess {e:.4} s",
                    s.t, a.trims()[s.mode].velocity, s.state[0], run.time
                );
                prop_assert!(tail <= opt + e + 1e-6, "tail further from optimal than its run: {what}");
                // the optimum to the point where the run ended (the oracle's goal is the origin)
                let x_end = run.samples[run.samples.len() - 1].state[0];
                let floor = oracle(s.mode, s.state[0] - x_end).0;
                prop_assert!(tail >= floor - 1e-6, "tail faster than the optimum to its end point ({floor:.4} s): {what}");
            }
        }
        prop_assume!(tails > 0);
    }

    /// Definition 2.3 (Lyapunov-like function): along a nominal guidance run
    /// the value function is non-increasing from decision to decision.
    /// Stated bound, for every decision `k` taken at a grid node (coasting
    /// goes from node to node, so most decisions are; the DP's values are
    /// converged there): `V(x_{k+1}) + dt_k <= V(x_k) + 1e-6 max(1, V(x_k))`,
    /// i.e. the value falls by at least the time flown. Decisions between
    /// nodes (after a maneuver that lands inside a cell) are not covered:
    /// there interpolation can under-read the value by far more than a
    /// cell's spread (found: `V` = 1.92 -> 40.74 s on a trim at rest 0.015 ft
    /// from the goal, between the goal node and its neighbour).
    #[test]
    fn definition_2_3_value_is_lyapunov_like_along_nominal_runs(
        nom_mask in 1u16..(1 << 12),
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
        starts in proptest::collection::vec((0usize..14, -8.0f64..8.0), 2),
    ) {
        let NominalRun { a, g, rule, j, goal, .. } = nominal_run(nom_mask, amin, amax);
        let j = converged!(j);
        let p = MaProblem::new(&a, &g, goal.clone(), CoastRule::ToNextNode, 0.0);
        let reader = Reader { table: &j.values, rule };
        let at_goal = |m: usize, x: &[f64]| goal.contains(automaton::Kinematics::Line, m, x);
        let sim = SimSettings { max_time: 200.0, max_decisions: 20_000, record_all: true };
        let mut steps = 0;
        for (q, x) in starts {
            let q = q % a.n_trims();
            if !reader.value(q, &[x]).is_finite() {
                continue;
            }
            // every decision of the run, reaching the goal or not (a run that ends in a
            // decision cycle is non-increasing up to its end too)
            let run = simulate(|m, s, _| decide(&p, &reader, m, s), at_goal, q, &[x], COAST, &sim);
            let nodes = g.axes()[0].points();
            for w in run.samples.windows(2) {
                let (s0, s1) = (&w[0], &w[1]);
                if !nodes.contains(&s0.state[0]) {
                    continue;
                }
                let (v0, v1) = (reader.value(s0.mode, &s0.state), reader.value(s1.mode, &s1.state));
                let eps = 1e-6 * v0.max(1.0);
                steps += 1;
                prop_assert!(v1 + (s1.t - s0.t) <= v0 + eps,
                    "t = {:.4} -> {:.4} s: V = {v0:.6} -> {v1:.6} (trim v = {} -> {}, x = {:.4} -> {:.4})",
                    s0.t, s1.t, a.trims()[s0.mode].velocity, a.trims()[s1.mode].velocity, s0.state[0], s1.state[0]);
            }
        }
        prop_assume!(steps > 0);
    }
}
