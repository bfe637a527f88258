//! Lemmas 3.2, 3.3 and 3.4, Definition 2.3 and Theorem 3.1 of the thesis
//! as properties on random maneuver automata of the lateral
//! (horizontal-plane) and longitudinal (vertical-plane) kinds with small
//! grids, and Lemma 3.2 on the double-integrator kind (the others on that
//! kind are in `lemmas.rs`).
//!
//! Each case draws a nominal automaton, removes one trim or one maneuver
//! (never the goal trim; the reconfigured automaton stays strongly
//! connected, the lemmas' connectivity condition), solves the nominal value
//! function `J_nom` and, cold, the recalculated one `J_rcfg` of the
//! reconfigured automaton on the same grid, and starts from random grid
//! nodes (the DP's values are exact there) among those where the premise
//! can hold (`J_nom` finite, outside the region `C`).
//!
//! The two plane kinds check every claim on each case (one pair of solves
//! serves all: the solves are most of the time), over `cases()` cases
//! (256; `PROPTEST_CASES=N` runs `N`), in one shared run per kind that the
//! first of its tests starts; each test then asserts its claim held on
//! every case and was exercised. `--nocapture` prints how often. The
//! sequences "into C" are flown, so the premise is checked on the states
//! the flight visits; `C` membership compares the two tables to 1e-3
//! relative (both solves stop at a residual of 1e-4). Definition 2.3 and
//! Theorem 3.1 are checked on nominal guidance runs from the same starts.

use std::cell::RefCell;
use std::fmt::Write as _;
use std::sync::OnceLock;

use automaton::{apply_edits, parse_spec, Automaton, Edit, Kinematics};
use dp::{HybridProblem, InfinityRule, Silent, Solution, Solver, SolverSettings, Termination, NO_ACTION};
use grid::{Axis, Grid};
use guidance::law::{decide, simulate, Reader, Run, SimSettings, ValueSource};
use guidance::lookahead::{LookaheadPilot, LookaheadSettings};
use guidance::partition::{primitive_usage, removed_mask};
use guidance::{CoastRule, Goal, MaProblem, ModeMap, ValueView, COAST};
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use vfguide_models::di::ma_automaton;
use vfguide_models::dubins::{self, Pose};
use vfguide_models::longitudinal;

/// The random cases are drawn from a fixed seed, so that `cargo test` checks
/// the same 256 cases on every machine (some claims are pooled shares over
/// the run, and a CI run should not depend on the draw);
/// `PROPTEST_RNG_SEED=N` draws others.
fn seed() -> proptest::test_runner::RngSeed {
    let n = std::env::var("PROPTEST_RNG_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(0x4c45_4d4d_4153);
    proptest::test_runner::RngSeed::Fixed(n)
}

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(256)
}

/// One random reconfiguration: the automata, the grid and the problem
/// parameters shared by the nominal and the recalculated solve.
#[derive(Debug)]
struct Case {
    nom: Automaton,
    rcfg: Automaton,
    grid: Grid,
    /// goal trim index in `nom`
    goal_trim: usize,
    position_tolerance: f64,
    heading_tolerance_deg: f64,
    /// the DP's goal tolerance (0: the goal node only)
    dp_tolerance: f64,
    coast: CoastRule,
    rule: InfinityRule,
    /// Lemma 3.2 asserted from every start that satisfies its premise (else
    /// only where the DP's reads see the sequence; see [`lemma_3_2`])
    strong_3_2: bool,
    sim: SimSettings,
    look: LookaheadSettings,
}

/// The two solves of a case.
struct Solved<'a> {
    /// the nominal problem (flown by the nominal runs of Definition 2.3 and Theorem 3.1)
    pn: MaProblem<'a>,
    pr: MaProblem<'a>,
    jn: Solution,
    jr: Solution,
    /// `J_rcfg` as vfguide recalculates it in flight: warm-started from
    /// `J_nom` (`guidance::recalc::recalculate`, Lemmas 3.1 and 3.4)
    jw: Solution,
    map: ModeMap,
}

fn solve(case: &Case) -> Result<Solved<'_>, TestCaseError> {
    let goal = Goal {
        trims: vec![case.goal_trim],
        position_tolerance: case.position_tolerance,
        heading_tolerance_deg: case.heading_tolerance_deg,
    };
    let pn = MaProblem::new(&case.nom, &case.grid, goal, case.coast, case.dp_tolerance);
    let pr = pn.for_automaton(&case.rcfg).expect("the goal trim is kept");
    let settings = SolverSettings { tolerance: 1e-4, max_iterations: 5000, parallel: false, infinity: case.rule };
    let solver = Solver::new(settings).unwrap();
    let jn = guidance::plane::solve(&pn, &solver, &mut Silent).unwrap();
    let jr = guidance::plane::solve(&pr, &solver, &mut Silent).unwrap();
    // the lemmas are about the fixed points: a case whose value iteration does not converge
    // within the cap is left out (rare; seen once in CI on a double-integrator automaton with
    // trims -6, -0.1, 0 and 6 ft/s, -0.3 ft/s^2, renormalised reads: docs/RELIABILITY.md)
    prop_assume!(jn.termination == Termination::Converged && jr.termination == Termination::Converged);
    let jw = guidance::recalc::recalculate(&pn, &jn, &pr, &solver, &mut Silent).unwrap().solution;
    prop_assert_eq!(jw.termination, Termination::Converged, "the warm-started recalculation did not converge");
    let map = ModeMap::between(&case.nom, &case.rcfg);
    Ok(Solved { pn, pr, jn, jr, jw, map })
}

fn same(a: f64, b: f64) -> bool {
    a.is_finite() && b.is_finite() && (a - b).abs() <= 1e-3 * a.abs().max(1.0)
}

/// Eq. 2.2 as the thesis states it: without the law's fallback onto the
/// reached corners where every option reads infinite
/// (`guidance::law::EDGE_RULE`), so that a run ends where the value function
/// says no option is finite. The claims below are statements about that law.
struct NoEdge<'v, V>(&'v V);

impl<V: ValueSource> ValueSource for NoEdge<'_, V> {
    fn value(&self, mode: usize, s: &[f64]) -> f64 {
        self.0.value(mode, s)
    }
    fn lower_bound(&self, mode: usize, s: &[f64]) -> f64 {
        self.0.lower_bound(mode, s)
    }
}

/// The reads and tests both lemmas use.
struct Env<'c, 's> {
    case: &'c Case,
    s: &'s Solved<'c>,
    nominal: ValueView<'s>,
    recalculated: Reader<'s>,
    /// `J_nom` on the nominal automaton's own trims
    own: Reader<'s>,
}

impl<'c, 's> Env<'c, 's> {
    fn new(case: &'c Case, s: &'s Solved<'c>) -> Self {
        let nominal = ValueView::new(&s.jn.values, &s.map).with_rule(case.rule);
        let recalculated = Reader { table: &s.jr.values, rule: case.rule };
        let own = Reader { table: &s.jn.values, rule: case.rule };
        Self { case, s, nominal, recalculated, own }
    }

    fn at_goal(&self, m: usize, x: &[f64]) -> bool {
        self.s.pr.terminal(m, x).is_some() || self.s.pr.goal().contains(self.case.rcfg.kinematics(), m, x)
    }

    /// In the unaffected region of Lemma 3.2, `J_nom = J_rcfg < inf`, or the goal.
    fn in_c(&self, m: usize, x: &[f64]) -> bool {
        self.at_goal(m, x) || same(self.nominal.value(m, x), self.recalculated.value(m, x))
    }

    /// In the goal of the nominal problem (the DP's goal set, or the flown one).
    fn at_goal_nominal(&self, m: usize, x: &[f64]) -> bool {
        self.s.pn.terminal(m, x).is_some() || self.s.pn.goal().contains(self.case.nom.kinematics(), m, x)
    }

    /// `J_nom` of nominal trim `m` at `x` as the guidance law reads it: the
    /// terminal cost in the DP's goal set, else the interpolated table.
    fn value_nominal(&self, m: usize, x: &[f64]) -> f64 {
        // as the DP and the law score an arrival: a switch chain into a goal trim ends the run
        let v = self.s.pn.terminal(m, x).unwrap_or_else(|| self.own.value(m, x));
        self.s.pn.terminal_through_switches(m, x).map_or(v, |t| v.min(t))
    }

    /// The exact floor of the tail of a nominal run from sample `i` to its
    /// end `end`: no path of the nominal automaton from `x_i` to `x_end`
    /// (trim `q_end`) is faster, in free space.
    ///
    /// * Lateral: every trim flies forward at the same speed `v` and turns at
    ///   most at the largest turn rate `w` (a roll maneuver turns at the
    ///   mean of two rates), so the flown path is a Dubins car's path of
    ///   radius `v / w`: the floor is the Dubins shortest time to the end
    ///   pose (`dubins::min_time`).
    /// * Longitudinal: the exact optimum over sequences of at most as many
    ///   maneuvers as the tail flies, to within 0.01 ft of `x_end`
    ///   (`longitudinal::ma_oracle`), where the tail flies at most two; else
    ///   the distance over the largest trim speed (a maneuver moves at the
    ///   mean velocity of its trims).
    fn floor(&self, run: &Run, i: usize, end: &guidance::law::Sample) -> f64 {
        let a = &self.case.nom;
        let (p, trims) = (&run.samples[i], a.trims());
        match a.kinematics() {
            Kinematics::HorizontalPlane => {
                let v = trims[0].velocity;
                assert!(trims.iter().all(|t| t.velocity == v), "the lateral automata fly one speed");
                let w = trims.iter().map(|t| t.turn_rate_deg_s.abs()).fold(0.0, f64::max);
                // relaxed by 1e-6 deg of end heading and 1e-6 of turn rate (a few 1e-8 s):
                // `dubins::min_time` returns a full loop when rounding makes a vanishing arc
                // of the optimal word (a straight or a turn at the largest rate) negative
                let from = Pose::new(p.state[0], p.state[1], p.state[2]);
                let d = (end.state[0] - p.state[0]).hypot(end.state[1] - p.state[1]);
                if d < 1.0 {
                    // closer than 1 ft the words' arcs are all rounding: the straight line
                    return d / v;
                }
                [-1e-6, 0.0, 1e-6]
                    .iter()
                    .map(|d| Pose::new(end.state[0], end.state[1], end.state[2] + d))
                    .map(|to| dubins::min_time(from, to, v, w * (1.0 + 1e-6)))
                    .fold(f64::INFINITY, f64::min)
            }
            _ => {
                let d = [p.state[0] - end.state[0], p.state[1] - end.state[1]];
                let maneuvers = run.samples[i..].iter().filter(|s| s.label != COAST && s.label != NO_ACTION).count();
                if maneuvers <= 2 {
                    longitudinal::ma_oracle(a, p.mode, d, end.mode, 0.01, maneuvers).map_or(f64::INFINITY, |o| o.cost)
                } else {
                    d[0].hypot(d[1]) / trims.iter().map(|t| t.velocity).fold(0.0, f64::max)
                }
            }
        }
    }

    /// True when every trim that a chain of instantaneous switches of the
    /// nominal automaton reaches from a trim is one switch away.
    fn switches_one_step(&self) -> bool {
        let pn = &self.s.pn;
        (0..self.case.nom.n_trims()).all(|m| {
            let next = |q: usize| pn.switches(q).iter().map(|w| w.to_mode).collect::<Vec<_>>();
            let one = next(m);
            one.iter().all(|&q| next(q).iter().all(|r| *r == m || one.contains(r)))
        })
    }

    /// Over the options of the nominal problem from `(m, x)` and from the
    /// trims instantaneous switches reach from there: the largest finite
    /// [`spread`] of `J_nom` at an option's end (how far a read of any
    /// option the DP may have taken can sit from the values it
    /// interpolates), and whether an option ends in the goal or is a coast
    /// cut short at the goal set (a duration not among the trim's steps).
    fn options(&self, m: usize, x: &[f64]) -> (f64, bool) {
        let (pn, table) = (&self.s.pn, &self.s.jn.values);
        let mut modes = vec![m];
        let mut i = 0;
        while i < modes.len() {
            for w in pn.switches(modes[i]).iter() {
                if !modes.contains(&w.to_mode) {
                    modes.push(w.to_mode);
                }
            }
            i += 1;
        }
        let (mut widest, mut goal) = (0.0f64, false);
        for &q in &modes {
            let steps = pn.coast_steps(q);
            pn.actions(q, x, |a: dp::Action<'_>| {
                if pn.terminal(a.to_mode, a.to_state).is_some() || (a.label == COAST && !steps.contains(&a.duration)) {
                    goal = true;
                    return;
                }
                let sp = spread(table, a.to_mode, a.to_state);
                if sp.is_finite() {
                    widest = widest.max(sp);
                }
            });
        }
        (widest, goal)
    }

    /// The grid nodes `(trim, state)` of the first `n_modes` trims that pass `keep`.
    fn nodes(&self, n_modes: usize, keep: impl Fn(usize, &[f64]) -> bool) -> Vec<(usize, Vec<f64>)> {
        let g = &self.case.grid;
        let mut out = Vec::new();
        let mut x = vec![0.0; g.dim()];
        for m in 0..n_modes {
            for k in 0..g.len() {
                g.node_coords(k, &mut x);
                if keep(m, &x) {
                    out.push((m, x.clone()));
                }
            }
        }
        out
    }

    fn lookahead(&self, mode: usize, y: &[f64], sim: &SimSettings) -> Run {
        let mut pilot = LookaheadPilot::new(&self.s.pr, &self.nominal, self.case.look);
        simulate(|m, x, t| pilot.choose(m, x, t), |m, x| self.at_goal(m, x), mode, y, COAST, sim)
    }

    fn describe(&self, mode: usize, y: &[f64]) -> String {
        let t = &self.case.rcfg.trims()[mode];
        format!(
            "{} -> {} trims, from trim {} (v {}, gamma {}, rate {}) at {y:?}",
            self.case.nom.n_trims(),
            self.case.rcfg.n_trims(),
            t.id,
            t.velocity,
            t.flight_path_deg,
            t.turn_rate_deg_s
        )
    }

    /// The decisions of `run` up to sample `upto`, with both values there.
    fn path(&self, run: &Run, upto: usize) -> String {
        let mut out = String::new();
        for p in &run.samples[..=upto] {
            let (a, b) = (self.nominal.value(p.mode, &p.state), self.recalculated.value(p.mode, &p.state));
            let _ = write!(out, "[t {:.2} trim {} {:?} J_nom {a:.3} J_rcfg {b:.3}] ", p.t, p.mode, p.state);
        }
        out
    }
}

/// What [`lemma_3_2`] found over a case's starts.
#[derive(Debug, Default, Clone, Copy)]
struct Found32 {
    /// starts from which the flown sequence reaches `C` (the premise)
    exercised: usize,
    /// of those, starts where `J_rcfg` reads finite along the whole sequence
    seen: usize,
    /// starts with `J_rcfg(y) = inf` although the premise holds (allowed only
    /// where `Case::strong_3_2` is false: the strict reads' discretisation)
    missed: usize,
}

/// Lemma 3.2 on one case: for each start `y` (a grid node outside `C`)
/// from which the look-ahead pilot, flying the reconfigured automaton with
/// the *nominal* value function only (so every primitive it commands
/// survives, and it never reads `J_rcfg`), passes through a state of
/// `C = {x : J_nom(x) = J_rcfg(x) < inf}` (or the goal), `J_rcfg(y)` is
/// finite. Where `Case::strong_3_2` is false this is asserted only when
/// `J_rcfg` reads finite at every state of the sequence after `y` (the
/// DP's Bellman equation at the node `y` then gives it); otherwise the
/// start is counted as missed.
fn lemma_3_2(env: &Env<'_, '_>, picks: &[usize]) -> Result<Found32, TestCaseError> {
    let mut found = Found32::default();
    let candidates = env.nodes(env.case.rcfg.n_trims(), |m, x| !env.in_c(m, x) && env.nominal.value(m, x).is_finite());
    if candidates.is_empty() {
        return Ok(found);
    }
    let sim = SimSettings { record_all: true, ..env.case.sim };
    for pick in picks {
        let (mode, y) = &candidates[pick % candidates.len()];
        let run = env.lookahead(*mode, y, &sim);
        let Some(k) = run.samples.iter().position(|p| env.in_c(p.mode, &p.state)) else { continue };
        found.exercised += 1;
        let seen = run.samples[1..=k].iter().all(|p| env.recalculated.value(p.mode, &p.state).is_finite());
        found.seen += usize::from(seen);
        let j = env.recalculated.value(*mode, y);
        if !j.is_finite() && !seen && !env.case.strong_3_2 {
            found.missed += 1;
            continue;
        }
        prop_assert!(
            j.is_finite(),
            "{}: J_rcfg(y) = {j} but {k} surviving decisions lead into C: {}",
            env.describe(*mode, y),
            env.path(&run, k)
        );
    }
    Ok(found)
}

/// Lemma 3.3 on one case: for each start `y` (a grid node with `J_nom`
/// finite, outside the goal) from which the recalculated law (Eq. 2.2 on
/// `J_rcfg`) flies a sequence of surviving primitives into the achievable
/// region `C` (a state one primitive from the goal: the run's last
/// decision; the run reaches the goal), `J_rcfg(y)` is finite, and the
/// look-ahead pilot flying the reconfigured automaton with the *nominal*
/// value function only reaches the goal too. Returns the number of starts
/// exercised.
fn lemma_3_3(env: &Env<'_, '_>, picks: &[usize]) -> Result<usize, TestCaseError> {
    let candidates =
        env.nodes(env.case.rcfg.n_trims(), |m, x| !env.at_goal(m, x) && env.nominal.value(m, x).is_finite());
    if candidates.is_empty() {
        return Ok(0);
    }
    let pr = &env.s.pr;
    let mut exercised = 0;
    for pick in picks {
        let (mode, y) = &candidates[pick % candidates.len()];
        let rec = simulate(
            |m, x, _| decide(pr, &NoEdge(&env.recalculated), m, x),
            |m, x| env.at_goal(m, x),
            *mode,
            y,
            COAST,
            &env.case.sim,
        );
        if !rec.reached() {
            continue;
        }
        exercised += 1;
        let j = env.recalculated.value(*mode, y);
        prop_assert!(
            j.is_finite(),
            "{}: the recalculated law reaches the goal in {:.3} s but J_rcfg(y) = {j}",
            env.describe(*mode, y),
            rec.time
        );
        let run = env.lookahead(*mode, y, &env.case.sim);
        prop_assert!(
            run.reached(),
            "{}: the recalculated run reaches the goal in {:.3} s, the look-ahead ends {:?} at {:.3} s",
            env.describe(*mode, y),
            rec.time,
            run.outcome,
            run.time
        );
    }
    Ok(exercised)
}

/// Relative agreement of [`lemma_3_4`]: both solves stop when a sweep
/// changes no value by more than 1e-4, so equal fixed points can differ by
/// a few times that.
const LEMMA_3_4_TOL: f64 = 1e-3;

/// Least share of the region's nodes on which [`lemma_3_4`] must find
/// `J_rcfg = J_nom` over a run (measured over seven runs of 256 cases:
/// 99.35-99.87 % longitudinal, lateral all nodes, or all but 4 to 8 in 10^5).
const LEMMA_3_4_EQUAL_SHARE: f64 = 0.97;

/// What [`lemma_3_4`] found on a case.
#[derive(Debug, Default, Clone, Copy)]
struct Found34 {
    /// `(trim, node)` pairs off the goal, `J_nom` finite, whose closed usage
    /// avoids every removed primitive: the region of the lemma
    nodes: usize,
    /// of those, nodes with `J_rcfg = J_nom` (to `LEMMA_3_4_TOL`)
    equal: usize,
    /// of those, nodes where the cold solve left `J_rcfg = inf`
    lost: usize,
    /// largest `(J_rcfg - J_nom) / max(1, J_nom)` where `J_rcfg` is finite
    worst: f64,
    /// largest `|J_warm - J_nom| / max(1, J_nom)` over the region, with
    /// `J_warm` the warm-started recalculation (asserted `<= LEMMA_3_4_TOL`
    /// at every node)
    worst_warm: f64,
}

/// Lemma 3.4 on one case: at every grid node of a nominal trim the
/// reconfigured automaton keeps, off the goal, where `J_nom` is finite and
/// the partition function ([`primitive_usage`] of the nominal solution:
/// the primitives the nominal policy uses from there, closed over the
/// interpolation stencils of its targets) shares no primitive with
/// [`removed_mask`], the recalculated value is not below the nominal one,
/// `J_rcfg >= J_nom - LEMMA_3_4_TOL max(1, J_nom)`; the nodes where they
/// are equal are counted (the run asserts their share). The recalculation
/// vfguide flies, warm-started from `J_nom` ([`guidance::recalc`]), equals
/// `J_nom` there at every node, to the solvers' tolerance: the lemma
/// itself, for the value function the product computes.
fn lemma_3_4(env: &Env<'_, '_>) -> Result<Found34, TestCaseError> {
    let (case, s) = (env.case, env.s);
    let usage = primitive_usage(&s.pn, &s.jn);
    let mask = removed_mask(&case.nom, &case.rcfg);
    let mut found = Found34::default();
    let mut x = vec![0.0; case.grid.dim()];
    for (q, t) in case.nom.trims().iter().enumerate() {
        let Some(r) = case.rcfg.matching_trim(t) else { continue };
        for node in 0..case.grid.len() {
            let a = s.jn.values.at(q, node);
            if !a.is_finite() || !usage.disjoint(q, node, &mask) {
                continue;
            }
            case.grid.node_coords(node, &mut x);
            if s.pn.terminal(q, &x).is_some() {
                continue;
            }
            let w = s.jw.values.at(r, node);
            let warm = (w - a).abs() / a.max(1.0);
            prop_assert!(
                warm <= LEMMA_3_4_TOL,
                "{}: the closed nominal policy avoids the removed primitives, but the warm-started \
                 recalculation gives {w} against J_nom = {a}",
                env.describe(r, &x)
            );
            found.worst_warm = found.worst_warm.max(warm);
            let b = s.jr.values.at(r, node);
            let dev = (b - a) / a.max(1.0);
            prop_assert!(
                dev >= -LEMMA_3_4_TOL,
                "{}: the closed nominal policy avoids the removed primitives, but J_rcfg = {b} < J_nom = {a}",
                env.describe(r, &x)
            );
            found.nodes += 1;
            found.equal += usize::from(dev <= LEMMA_3_4_TOL);
            if b.is_finite() {
                found.worst = found.worst.max(dev);
            } else {
                found.lost += 1;
            }
        }
    }
    Ok(found)
}

/// The slack of Definition 2.3 and Theorem 3.1 at a value: the solves'
/// stopping residual and the tables' rounding.
fn eps(v: f64) -> f64 {
    1e-3 * v.abs().max(1.0)
}

/// The spread of `J_nom` (trim `m`) over the interpolation stencil of `x`:
/// the largest minus the smallest node value with a positive weight (0 at a
/// grid node; `inf` off the grid or where a corner is unreached).
fn spread(table: &grid::ValueTable, m: usize, x: &[f64]) -> f64 {
    let mut st = grid::Stencil::default();
    table.grid().stencil(x, &mut st);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (&k, &w) in st.nodes().iter().zip(st.weights()) {
        if w > 0.0 {
            let v = table.at(m, k);
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if hi.is_finite() {
        hi - lo
    } else {
        f64::INFINITY
    }
}

/// The decision points of a run, as sample indices: its samples less those
/// reached by an instantaneous switch (same time and state, another trim),
/// and its end. The guidance law scores a switch by the best move of the
/// trim it switches to (`decide`), so a switch and the move after it are
/// one decision, valued at the state and trim before the switch.
fn decision_points(run: &Run) -> Vec<usize> {
    let n = run.samples.len();
    (0..n)
        .filter(|&i| {
            let p = &run.samples[i];
            i == 0 || i + 1 == n || run.samples[i - 1].t != p.t || run.samples[i - 1].state != p.state
        })
        .collect()
}

/// The nominal guidance runs of a case: Eq. 2.2 on `J_nom`, flying the
/// nominal automaton, from grid nodes off the goal with `J_nom` finite,
/// every decision recorded.
fn nominal_runs(env: &Env<'_, '_>, picks: &[usize]) -> Vec<Run> {
    let pn = &env.s.pn;
    let candidates =
        env.nodes(env.case.nom.n_trims(), |m, x| !env.at_goal_nominal(m, x) && env.own.value(m, x).is_finite());
    if candidates.is_empty() {
        return Vec::new();
    }
    let sim = SimSettings { record_all: true, ..env.case.sim };
    picks
        .iter()
        .map(|pick| {
            let (mode, y) = &candidates[pick % candidates.len()];
            simulate(
                |m, x, _| decide(pn, &NoEdge(&env.own), m, x),
                |m, x| env.at_goal_nominal(m, x),
                *mode,
                y,
                COAST,
                &sim,
            )
        })
        .collect()
}

/// What [`definition_2_3`] and [`theorem_3_1`] found on a case's nominal runs.
#[derive(Debug, Default, Clone, Copy)]
struct FoundRuns {
    /// nominal runs flown
    runs: usize,
    /// Definition 2.3: decisions checked at a grid node
    at_nodes: usize,
    /// Definition 2.3: decisions checked between grid nodes
    between: usize,
    /// Definition 2.3: largest `rise / bound` between nodes
    worst_rise: f64,
    /// Definition 2.3: decisions left out, with an option into the goal
    into_goal: usize,
    /// Definition 2.3: runs on automata whose trims some trim reaches only
    /// by a chain of instantaneous switches (checked since `decide` scores
    /// switch chains; they were left out before)
    chained: usize,
    /// Theorem 3.1: runs that reach the goal
    reached: usize,
    /// Theorem 3.1: tails after the first decision checked against `J_nom`
    tails: usize,
    /// Theorem 3.1: largest `(tail excess - run excess) / slack` over them
    worst_tail: f64,
    /// Theorem 3.1: tails checked against the exact floor
    floors: usize,
}

/// Definition 2.3 on one case's nominal runs: with `V` the nominal value
/// read as the law reads it (`J_nom`, the terminal cost in the DP's goal
/// set), at every decision point `x_k` (trim `q_k`) the next one satisfies
/// `V(x_{k+1}) + dt_k <= V(x_k) + spread(x_k) + eps(V(x_k))`.
fn definition_2_3(env: &Env<'_, '_>, runs: &[Run], found: &mut FoundRuns) -> Result<(), TestCaseError> {
    if !env.switches_one_step() {
        found.chained += runs.len();
    }
    for run in runs {
        let points = decision_points(run);
        for w in points.windows(2) {
            let (a, b) = (&run.samples[w[0]], &run.samples[w[1]]);
            let (v0, v1) = (env.value_nominal(a.mode, &a.state), env.value_nominal(b.mode, &b.state));
            let rise = v1 + (b.t - a.t) - v0;
            let (widest, goal) = env.options(a.mode, &a.state);
            let sp = spread(&env.s.jn.values, a.mode, &a.state);
            if goal {
                found.into_goal += 1;
            }
            let bound = sp + widest + eps(v0);
            prop_assert!(
                rise <= bound,
                "{}: V = {v0:.4} at t = {:.3} s (trim {}, {:?}) -> {v1:.4} at t = {:.3} s (trim {}, {:?}): rise {rise:.4} s > bound {bound:.4} s (spread at x_k {sp:.4})",
                env.case.nom.name(),
                a.t,
                a.mode,
                a.state,
                b.t,
                b.mode,
                b.state
            );
            if sp == 0.0 {
                found.at_nodes += 1;
            } else {
                found.between += 1;
                found.worst_rise = found.worst_rise.max(rise / bound);
            }
        }
    }
    Ok(())
}

/// Theorem 3.1 on one case's nominal runs that reach the goal (time `T`,
/// excess `e = T - V(x_0)` over the DP's value at the start node): at each
/// later decision point `x_k` (time `t_k`) the tail's time `T - t_k`
///
/// * exceeds `V(x_k)` by at most `max(e, 0) + S_k`, `S_k` the sum of
///   `spread(x_j)` over the earlier decision points plus `eps(V(x_0))`;
/// * is not below the exact floor from `x_k` to where the run ended
///   ([`Env::floor`]), `1e-3` s slack.
fn theorem_3_1(env: &Env<'_, '_>, runs: &[Run], found: &mut FoundRuns) -> Result<(), TestCaseError> {
    for run in runs.iter().filter(|r| r.reached()) {
        found.reached += 1;
        let points = decision_points(run);
        let end = &run.samples[*points.last().unwrap()];
        let first = &run.samples[points[0]];
        let excess = run.time - env.value_nominal(first.mode, &first.state);
        let mut slack = eps(env.value_nominal(first.mode, &first.state));
        for (k, &i) in points[..points.len() - 1].iter().enumerate() {
            let p = &run.samples[i];
            let tail = run.time - p.t;
            let v = env.value_nominal(p.mode, &p.state);
            let what = || {
                format!(
                    "{}: tail from t = {:.3} s (trim {}, {:?}): {tail:.4} s, V = {v:.4}, run {:.4} s, excess {excess:.4} s",
                    env.case.nom.name(),
                    p.t,
                    p.mode,
                    p.state,
                    run.time
                )
            };
            if k > 0 {
                // a run that beats `V(x_0)` (the table over-reads its start) bounds its tails by
                // the table's own value, not by less: the excess enters when it is positive
                // (found in CI: a run 0.168 s under `V(x_0)` whose tail was 0.022 s over `V(x_k)`)
                prop_assert!(
                    tail <= v + excess.max(0.0) + slack,
                    "tail further from V than its run (slack {slack:.4}): {}",
                    what()
                );
                found.tails += 1;
                found.worst_tail = found.worst_tail.max((tail - v - excess.max(0.0)) / slack);
            }
            let floor = env.floor(run, i, end);
            prop_assert!(tail >= floor - 1e-3, "tail faster than the exact floor {floor:.4} s: {}", what());
            found.floors += 1;
            slack += spread(&env.s.jn.values, p.mode, &p.state);
        }
    }
    Ok(())
}

/// Cases run and what each check found over them.
#[derive(Debug, Default)]
struct Totals {
    cases: usize,
    lemma_3_2: Found32,
    lemma_3_3: usize,
    /// Lemma 3.4: nodes asserted, cases with at least one, the worst deviation
    lemma_3_4: Found34,
    lemma_3_4_cases: usize,
    runs: FoundRuns,
}

/// The claims checked on each case, in the order they are checked; a
/// counterexample's message starts with its claim's tag.
const CLAIMS: [&str; 5] = ["lemma 3.2", "lemma 3.3", "lemma 3.4", "definition 2.3", "theorem 3.1"];

fn tagged<T>(claim: &str, r: Result<T, TestCaseError>) -> Result<T, TestCaseError> {
    r.map_err(|e| match e {
        TestCaseError::Fail(why) => TestCaseError::fail(format!("[{claim}] {why}")),
        reject => reject,
    })
}

/// One shared run of every claim on `cases()` cases of a kind: the totals,
/// and the counterexample (after shrinking) that stopped it, if any.
#[derive(Debug)]
struct Outcome {
    kind: &'static str,
    totals: Totals,
    failure: Option<String>,
}

impl Outcome {
    /// Panics unless `claim` held on every case and `exercised(totals)`.
    fn check(&self, claim: &str, exercised: impl Fn(&Totals) -> bool) {
        let (kind, t) = (self.kind, &self.totals);
        if let Some(f) = &self.failure {
            if f.contains(&format!("[{claim}]")) {
                panic!("{kind}: {f}");
            }
            panic!("{kind}: {claim} was checked on {} cases only: the shared run stopped at a counterexample of another claim: {f}", t.cases);
        }
        assert!(exercised(t), "{kind}: {claim} was never exercised (or, Lemma 3.4, equal on too few nodes): {t:?}");
    }
}

/// Every claim on `cases()` cases of `strategy` (cases it cannot build
/// are rejected), one pair of solves per case; prints the totals
/// (`--nocapture`).
fn all_claims(kind: &'static str, strategy: impl Strategy<Value = (Option<Case>, Vec<usize>)>) -> Outcome {
    let totals = RefCell::new(Totals::default());
    let config =
        ProptestConfig { cases: cases(), failure_persistence: None, rng_seed: seed(), ..ProptestConfig::default() };
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |(case, picks)| {
        let Some(case) = case else { return Err(TestCaseError::reject("not strongly connected")) };
        let s = solve(&case)?;
        let env = Env::new(&case, &s);
        let a = tagged(CLAIMS[0], lemma_3_2(&env, &picks))?;
        let b = tagged(CLAIMS[1], lemma_3_3(&env, &picks))?;
        let c = tagged(CLAIMS[2], lemma_3_4(&env))?;
        let runs = nominal_runs(&env, &picks);
        let mut found = FoundRuns { runs: runs.len(), ..FoundRuns::default() };
        tagged(CLAIMS[3], definition_2_3(&env, &runs, &mut found))?;
        tagged(CLAIMS[4], theorem_3_1(&env, &runs, &mut found))?;
        let mut t = totals.borrow_mut();
        t.cases += 1;
        t.lemma_3_2.exercised += a.exercised;
        t.lemma_3_2.seen += a.seen;
        t.lemma_3_2.missed += a.missed;
        t.lemma_3_3 += b;
        t.lemma_3_4.nodes += c.nodes;
        t.lemma_3_4.equal += c.equal;
        t.lemma_3_4.lost += c.lost;
        t.lemma_3_4.worst = t.lemma_3_4.worst.max(c.worst);
        t.lemma_3_4.worst_warm = t.lemma_3_4.worst_warm.max(c.worst_warm);
        t.lemma_3_4_cases += usize::from(c.nodes > 0);
        let r = &mut t.runs;
        r.runs += found.runs;
        r.at_nodes += found.at_nodes;
        r.between += found.between;
        r.worst_rise = r.worst_rise.max(found.worst_rise);
        r.chained += found.chained;
        r.into_goal += found.into_goal;
        r.reached += found.reached;
        r.tails += found.tails;
        r.worst_tail = r.worst_tail.max(found.worst_tail);
        r.floors += found.floors;
        Ok(())
    });
    let totals = totals.into_inner();
    eprintln!("{kind}: {totals:?}");
    Outcome { kind, totals, failure: result.err().map(|e| e.to_string()) }
}

// ---------------------------------------------------------------- the lateral kind

/// Heading change and body-frame displacement `[forward, left]` of `d`
/// seconds at `v` ft/s turning at the constant rate `rate` deg/s.
fn arc(v: f64, rate: f64, d: f64) -> (f64, [f64; 2]) {
    let w = rate.to_radians();
    if w.abs() < 1e-12 {
        return (0.0, [v * d, 0.0]);
    }
    (rate * d, [v * (w * d).sin() / w, v * (1.0 - (w * d).cos()) / w])
}

/// A random lateral automaton: a straight trim (id 1, the goal trim) and
/// turn trims at `v` ft/s with turn rates `rates` (deg/s, positive left),
/// each connected to the straight trim both ways, and turn trims connected
/// to each other where `cross` says so. With `timed` the connections are
/// roll maneuvers of `roll_s` seconds (the mean of the two turn rates
/// flown for that time), else instantaneous switches.
fn lateral(v: f64, rates: &[f64], cross: bool, timed: bool, roll_s: f64) -> Automaton {
    let n = rates.len() + 1;
    let rate = |id: usize| if id == 1 { 0.0 } else { rates[id - 2] };
    let linked = |a: usize, b: usize| a != b && (a == 1 || b == 1 || cross);
    let mut text =
        String::from("format = \"vfguide-automaton/1\"\nname = \"lat\"\nkinematics = \"horizontal-plane\"\n");
    if !timed {
        text.push_str("[maneuver_model]\nkind = \"instantaneous\"\n");
    }
    for id in 1..=n {
        let _ = write!(text, "[[trim]]\nid = {id}\nvelocity = {v}\nturn_rate_deg_s = {}\n", rate(id));
        if !timed {
            let to: Vec<String> = (1..=n).filter(|&b| linked(id, b)).map(|b| b.to_string()).collect();
            let _ = writeln!(text, "to = [{}]", to.join(", "));
        }
    }
    if timed {
        for a in 1..=n {
            for b in (1..=n).filter(|&b| linked(a, b)) {
                let (dpsi, d) = arc(v, 0.5 * (rate(a) + rate(b)), roll_s);
                let _ = write!(
                    text,
                    "[[maneuver]]\nfrom = {a}\nto = {b}\nduration_s = {roll_s}\ndisplacement = [{}, {}]\nheading_change_deg = {dpsi}\n",
                    d[0], d[1]
                );
            }
        }
    }
    parse_spec(&text, "lateral.toml").unwrap()
}

/// Remove from `nom` a trim (`trim`) or else a maneuver (`which`-th, modulo
/// their number), never the goal trim (index `keep`); `None` when the
/// result would not be strongly connected.
fn reconfigure(nom: &Automaton, keep: usize, trim: bool, which: usize) -> Option<Automaton> {
    let edit = if trim || nom.maneuvers().is_empty() {
        let others: Vec<_> = nom.trims().iter().enumerate().filter(|(i, _)| *i != keep).map(|(_, t)| t.id).collect();
        Edit::RemoveTrim(others[which % others.len()])
    } else {
        let k = which % nom.maneuvers().len();
        let (f, t) = (nom.source_index(k), nom.target_index(k));
        Edit::RemoveManeuver { from: nom.trims()[f].id, to: nom.trims()[t].id }
    };
    let r = apply_edits(nom, &[edit]).ok()?;
    r.is_strongly_connected().then_some(r)
}

/// 15 x 15 x 24 geometric grid about the goal: 10 ft inner cells growing
/// by 1.6 to +-400 ft, 15 deg headings.
fn plane_grid() -> Grid {
    let a = || Axis::geometric_capped(0.0, 10.0, 1.6, 200.0, 400.0).unwrap();
    Grid::new(vec![a(), a(), Axis::periodic(0.0, 360.0, 24).unwrap()]).unwrap()
}

prop_compose! {
    fn lateral_case()(
        v in 40.0f64..60.0,
        left in proptest::collection::vec(10.0f64..30.0, 1..=2),
        right in proptest::collection::vec(10.0f64..30.0, 1..=2),
        cross in any::<bool>(),
        timed in any::<bool>(),
        roll_s in 0.5f64..1.5,
        trim in any::<bool>(),
        which in 0usize..16,
    ) -> Option<Case> {
        let mut rates: Vec<f64> = left;
        rates.extend(right.iter().map(|r| -r));
        let nom = lateral(v, &rates, cross, timed, roll_s);
        let rcfg = reconfigure(&nom, 0, trim, which)?;
        Some(Case {
            nom,
            rcfg,
            grid: plane_grid(),
            goal_trim: 0,
            // a goal of about a cell: smaller ones leave most of this grid unreached
            // under strict reads
            position_tolerance: 40.0,
            heading_tolerance_deg: 30.0,
            dp_tolerance: 40.0,
            coast: CoastRule::Geometric { min_s: 0.25, max_s: 20.0, ratio: 3.0 },
            rule: InfinityRule::Strict,
            strong_3_2: false,
            sim: SimSettings { max_time: 120.0, max_decisions: 5_000, record_all: false },
            look: LookaheadSettings { budget: 20_000, subdivision: 1 },
        })
    }
}

/// Lemma 3.2 and Lemma 3.3 on random lateral automata (horizontal plane: a
/// straight goal trim and one or two turn trims each way, 40-60 ft/s,
/// 10-30 deg/s, instantaneous switches or timed roll maneuvers; 15 x 15 x
/// 24 geometric grid, the kernel's strict reads), one pair of solves per
/// case for both:
///
/// * Lemma 3.2: from a grid node `y` outside `C = {J_nom = J_rcfg < inf}`
///   from which the look-ahead pilot (reading `J_nom` only, commanding
///   surviving primitives only) flies into `C` or the goal, `J_rcfg(y)` is
///   finite. Weaker than the thesis: strict reads on this grid lose part of
///   the reachable set (one unreached corner makes a read inf), so it is
///   asserted only where `J_rcfg` reads finite along the flown sequence
///   after `y`. Measured over one run of 256 cases: 340 starts exercised,
///   199 asserted, 109 (32 %) with `J_rcfg(y) = inf` although the sequence
///   was flown.
/// * Lemma 3.3: from a grid node `y` from which the recalculated law flies
///   into the achievable region (its last decision, one primitive from the
///   goal), `J_rcfg(y)` is finite and the look-ahead pilot flying the
///   nominal value function only reaches the goal. Asserted in full (643
///   starts in that run). Weaker than the thesis: the sequence into `C` is
///   the recalculated law's own flight, not any surviving sequence.
#[test]
fn lemma_3_2_and_lemma_3_3_lateral() {
    let o = lateral_run();
    o.check("lemma 3.2", |t| t.lemma_3_2.exercised > 0 && t.lemma_3_2.seen > 0);
    o.check("lemma 3.3", |t| t.lemma_3_3 > 0);
}

/// The shared run of every claim on the lateral kind (the first test to ask runs it).
fn lateral_run() -> &'static Outcome {
    static RUN: OnceLock<Outcome> = OnceLock::new();
    RUN.get_or_init(|| all_claims("lateral", (lateral_case(), proptest::collection::vec(any::<usize>(), 3))))
}

/// Lemma 3.4 on random lateral automata (the cases and solves of
/// `lemma_3_2_and_lemma_3_3_lateral`): where the partition function says
/// the nominal policy, closed over the interpolation stencils of its
/// targets, uses only primitives the reconfigured automaton keeps
/// (`primitive_usage`, `removed_mask`; grid nodes off the goal with `J_nom`
/// finite), the nominal value is the reconfigured automaton's own:
/// `J_rcfg = J_nom`, to 1e-3 relative (both solves stop at a residual of
/// 1e-4).
///
/// Asserted, for the recalculation vfguide performs (warm-started from
/// `J_nom`, `guidance::recalc::recalculate`): `J_rcfg = J_nom` at every
/// such node, to 1e-3 relative: the lemma as the thesis states it. (The
/// mutation checks: seeds 1 % low, or no seeds, make it fail.) For a cold
/// solve from `J = inf`: `J_rcfg >= J_nom` at every such node, and
/// `J_rcfg = J_nom` on at least 97 % of them over the run. Weaker
/// than the thesis, because with strict reads the DP's fixed point is not unique: a
/// nominal value can be held up by interpolation among nodes of the region
/// alone, which the cold recalculation from `J = inf` never seeds, so
/// there `J_rcfg` stays `inf` or settles higher although the nominal
/// policy is still flyable (found on the longitudinal kind: a level trim
/// 100 ft below the goal, which reaches the 100 ft goal disc only at its
/// tangent point, `J_nom` = 8.93 s, `J_rcfg = inf`; elsewhere 3.84 ->
/// 3.87 s). Measured over one run of 256 cases: the region was non-empty in
/// all 256, 516,097 nodes, all equal (worst 1.1e-5); another run found 5
/// nodes `inf` and 3 higher among 168,026.
#[test]
fn lemma_3_4_recalculated_value_equals_nominal_where_the_partition_avoids_lost_primitives_lateral() {
    lateral_run().check("lemma 3.4", |t| {
        t.lemma_3_4.nodes > 0 && t.lemma_3_4.equal as f64 >= LEMMA_3_4_EQUAL_SHARE * t.lemma_3_4.nodes as f64
    });
}

/// Definition 2.3 (Lyapunov-like function) on random lateral automata:
/// along a nominal guidance run (Eq. 2.2 on `J_nom` flying the nominal
/// automaton, from three random grid nodes off the goal per case, the same
/// solves as the lemmas), the value falls by at least the time flown, up
/// to interpolation. With `V` the value as the law reads it (`J_nom`,
/// strict reads; in the DP's goal region the cost of the switches into the
/// goal trim, `terminal_through_switches`, when lower) and `x_k` the decision points (a
/// zero-time switch and the move after it are one decision: `decide`
/// scores them together), the stated bound is
///
/// `V(x_{k+1}) + dt_k <= V(x_k) + spread(x_k) + widest(x_k) + 1e-3 max(1, V(x_k))`,
///
/// `spread(x)` the largest minus the smallest value over the stencil of
/// `x` (0 at a node) and `widest(x)` the largest finite spread at the end
/// of any option from `x` or from a trim switched to. At a node it follows
/// from the DP's Bellman equation (the DP's best option reads within
/// `widest` of what the law reads for it); between nodes the extra
/// `spread(x_k)` is a stated bound, not a theorem. Formerly left out:
///
/// * (no longer left out: decisions with an option that ends in the goal
///   or is a coast cut at the goal set, counted in `into_goal`. The DP
///   credits a landing in the goal region with the switches into the goal
///   trim, which the law's options missed (found at nodes: rises of 0.023 s
///   and 0.44 s); `decide` now scores such an option the same way,
///   `HybridProblem::terminal_through_switches`);
/// * (no longer left out: automata in which a trim reaches another only by
///   a chain of two instantaneous switches. `decide` scored one switch and a
///   move, so it could not follow the DP's chain (found: it flew a full
///   18.97 s circle from a node instead); it now scores a chain by the best
///   move of the trim it ends in, and these runs are checked, counted in
///   `chained`);
/// * (no longer left out: decisions that end within 1 ft of where they
///   started. They were taken for full turns back to the start pose (one of
///   14.04 s was found before the two fixes above). The 7 left on the
///   fixed cases start at grid nodes and all meet the bound; the one
///   inspected, as proptest shrank it, was a coast of 3e-9 s cut at the
///   goal set's boundary, tied with the maneuver after it).
///
/// Nothing is left out. Measured over one run of 256 cases (2026-12-23):
/// 768 runs, all reaching the goal (757 before the law credited the switch
/// into the goal), 889 decisions checked at nodes and 3,663 between (the
/// largest rise 30 % of its bound), 1,766 of them with an option into the
/// goal; 108 runs on chained automata.
#[test]
fn definition_2_3_value_is_lyapunov_like_along_nominal_runs_lateral() {
    lateral_run().check("definition 2.3", |t| t.runs.between > 0 && t.runs.at_nodes > 0);
}

/// Theorem 3.1 (principle of optimality: the tails of an optimal run are
/// optimal runs) on random lateral automata, on the nominal runs of
/// `definition_2_3_value_is_lyapunov_like_along_nominal_runs_lateral` that
/// reach the goal. A plane automaton on a grid has no exact optimum to
/// compare with, so the DP stands in for it from above and an exact floor
/// from below: for a run of time `T` from a grid node `x_0`, with excess
/// `e = T - V(x_0)` over the DP's value there, at each later decision
/// point `x_k` (time `t_k`) the tail's time `T - t_k`
///
/// * exceeds `V(x_k)` by at most `max(e, 0) + S_k`, with `S_k = 1e-3
///   max(1, V(x_0)) + sum_{j<k} spread(x_j)`: a tail is no further from
///   optimal than its run, up to the interpolation error at the decisions
///   before it (with exact values `S_k = 0` and `e >= 0`, and it is the
///   theorem: no state reached at `t_k` has `t_k + J*(x_k) < J*(x_0)`). A
///   run faster than `V(x_0)` (`e < 0`: the table over-reads its start) only
///   bounds its tails by `V` itself (found in CI: a run 0.168 s under
///   `V(x_0)` with a tail 0.022 s over `V(x_k)`);
/// * is not below the exact floor from `x_k` to the run's end (1e-3 s):
///   every trim flies at one speed and turns at most at the largest rate,
///   so the flown path is a Dubins car's, and the floor is the Dubins
///   shortest time to the end pose (`dubins::min_time`, relaxed by a few
///   1e-8 s against its rounding; closer than 1 ft, the straight line).
///
/// Measured over one run of 256 cases: 735 runs reached the goal; 4,839
/// tails checked against `V` (at most 32 % of `S_k` used) and 5,574
/// against the floor.
#[test]
fn theorem_3_1_tails_of_guided_runs_are_no_further_from_optimal_than_their_runs_lateral() {
    lateral_run().check("theorem 3.1", |t| t.runs.tails > 0 && t.runs.floors > 0);
}

// ----------------------------------------------------------- the longitudinal kind

/// A random longitudinal automaton: a level trim (id 1, the goal trim) at
/// `v0` ft/s and trims `(speed, flight-path angle)`, fully connected. With
/// `timed` each connection is a maneuver lasting `base_s` plus the time to
/// change the flight-path angle at `gamma_rate` deg/s and the speed at
/// `accel` ft/s^2, displaced by the mean velocity of the two trims over
/// that time (kinematically consistent, not the LP-synthesised maneuvers of
/// thesis 3.3.1, which are too slow to build per case); else instantaneous
/// switches.
fn longitudinal(v0: f64, trims: &[(f64, f64)], timed: bool, base_s: f64, gamma_rate: f64, accel: f64) -> Automaton {
    let mut all = vec![(v0, 0.0)];
    all.extend_from_slice(trims);
    let n = all.len();
    let mut text = String::from("format = \"vfguide-automaton/1\"\nname = \"lon\"\nkinematics = \"vertical-plane\"\n");
    if !timed {
        text.push_str("[maneuver_model]\nkind = \"instantaneous\"\n");
    }
    for (i, (v, g)) in all.iter().enumerate() {
        let _ = write!(text, "[[trim]]\nid = {}\nvelocity = {v}\nflight_path_deg = {g}\n", i + 1);
        if !timed {
            text.push_str("to = \"all\"\n");
        }
    }
    if timed {
        for a in 0..n {
            for b in (0..n).filter(|&b| b != a) {
                let ((va, ga), (vb, gb)) = (all[a], all[b]);
                let d = base_s + (ga - gb).abs() / gamma_rate + (va - vb).abs() / accel;
                let (v, g) = (0.5 * (va + vb), (0.5 * (ga + gb)).to_radians());
                let _ = write!(
                    text,
                    "[[maneuver]]\nfrom = {}\nto = {}\nduration_s = {d}\ndisplacement = [{}, {}]\n",
                    a + 1,
                    b + 1,
                    v * g.cos() * d,
                    v * g.sin() * d
                );
            }
        }
    }
    parse_spec(&text, "longitudinal.toml").unwrap()
}

/// 34 x 17 nodes: dx from -3000 to 300 ft (100 ft), dz +-400 ft (50 ft).
fn vertical_grid() -> Grid {
    Grid::new(vec![Axis::uniform(-3000.0, 300.0, 34).unwrap(), Axis::uniform(-400.0, 400.0, 17).unwrap()]).unwrap()
}

prop_compose! {
    fn longitudinal_case()(
        v0 in 250.0f64..400.0,
        climbs in proptest::collection::vec((250.0f64..500.0, 3.0f64..12.0), 1..=2),
        dives in proptest::collection::vec((250.0f64..500.0, 3.0f64..12.0), 1..=2),
        timed in any::<bool>(),
        base_s in 0.5f64..2.0,
        gamma_rate in 2.0f64..10.0,
        accel in 10.0f64..30.0,
        trim in any::<bool>(),
        which in 0usize..32,
    ) -> Option<Case> {
        let mut trims = climbs;
        trims.extend(dives.iter().map(|(v, g)| (*v, -g)));
        let nom = longitudinal(v0, &trims, timed, base_s, gamma_rate, accel);
        let rcfg = reconfigure(&nom, 0, trim, which)?;
        Some(Case {
            nom,
            rcfg,
            grid: vertical_grid(),
            goal_trim: 0,
            position_tolerance: 100.0,
            heading_tolerance_deg: 0.0,
            dp_tolerance: 100.0,
            coast: CoastRule::Geometric { min_s: 0.1, max_s: 12.8, ratio: 2.0 },
            // strict reads: renormalised ones (which see every sequence flown here) take
            // hundreds of sweeps on some of these automata, 0.8 s a case
            rule: InfinityRule::Strict,
            strong_3_2: false,
            sim: SimSettings { max_time: 60.0, max_decisions: 5_000, record_all: false },
            look: LookaheadSettings { budget: 20_000, subdivision: 1 },
        })
    }
}

/// Lemma 3.2 and Lemma 3.3 on random longitudinal automata (vertical
/// plane: a level goal trim at 250-400 ft/s, one or two climbing and diving
/// trims at 250-500 ft/s and 3-12 deg, fully connected by instantaneous
/// switches or timed maneuvers; 34 x 17 grid, strict reads), stated and
/// weakened as for the lateral kind (`lemma_3_2_and_lemma_3_3_lateral`).
/// Measured over one run of 256 cases: Lemma 3.2 exercised from 107
/// starts, asserted from 69, 15 (14 %) with `J_rcfg(y) = inf` although the
/// sequence was flown; Lemma 3.3 from 717 starts.
#[test]
fn lemma_3_2_and_lemma_3_3_longitudinal() {
    let o = longitudinal_run();
    o.check("lemma 3.2", |t| t.lemma_3_2.exercised > 0 && t.lemma_3_2.seen > 0);
    o.check("lemma 3.3", |t| t.lemma_3_3 > 0);
}

/// The shared run of every claim on the longitudinal kind (the first test to ask runs it).
fn longitudinal_run() -> &'static Outcome {
    static RUN: OnceLock<Outcome> = OnceLock::new();
    RUN.get_or_init(|| all_claims("longitudinal", (longitudinal_case(), proptest::collection::vec(any::<usize>(), 3))))
}

/// Lemma 3.4 on random longitudinal automata, stated as for the lateral
/// kind (exact for the warm-started recalculation, weakened for the cold
/// solve)
/// (`lemma_3_4_recalculated_value_equals_nominal_where_the_partition_avoids_lost_primitives_lateral`).
/// Measured over one run of 256 cases: the region was non-empty in all
/// 256, 89,002 nodes, 88,424 (99.35 %) equal, 336 `inf` in `J_rcfg`, the
/// rest higher by at most 2.6 %.
#[test]
fn lemma_3_4_recalculated_value_equals_nominal_where_the_partition_avoids_lost_primitives_longitudinal() {
    longitudinal_run().check("lemma 3.4", |t| {
        t.lemma_3_4.nodes > 0 && t.lemma_3_4.equal as f64 >= LEMMA_3_4_EQUAL_SHARE * t.lemma_3_4.nodes as f64
    });
}

/// Definition 2.3 on random longitudinal automata, stated as for the
/// lateral kind (`definition_2_3_value_is_lyapunov_like_along_nominal_runs_lateral`;
/// these automata switch between any two trims, and no run flew a full
/// turn). Measured over one run of 256 cases (2026-12-18): 768 runs, all
/// reaching the goal (748 before), 775 decisions checked at nodes and
/// 16,291 between (the largest rise 69 % of its bound), 5,946 of them with
/// an option into the goal.
#[test]
fn definition_2_3_value_is_lyapunov_like_along_nominal_runs_longitudinal() {
    longitudinal_run().check("definition 2.3", |t| t.runs.between > 0 && t.runs.at_nodes > 0);
}

/// Theorem 3.1 on random longitudinal automata, stated as for the lateral
/// kind (`theorem_3_1_tails_of_guided_runs_are_no_further_from_optimal_than_their_runs_lateral`)
/// but with the floor of the vertical plane: the exact optimum over
/// sequences of at most as many maneuvers as the tail flies, to within
/// 0.01 ft of its end (`longitudinal::ma_oracle`, free space), where the
/// tail flies at most two; else the distance over the largest trim speed
/// (a maneuver moves at the mean velocity of its two trims). Measured over
/// one run of 256 cases: 749 runs reached the goal; 14,964 tails checked
/// against `V` (at most 36 % of `S_k` used) and 15,713 against the floor.
#[test]
fn theorem_3_1_tails_of_guided_runs_are_no_further_from_optimal_than_their_runs_longitudinal() {
    longitudinal_run().check("theorem 3.1", |t| t.runs.tails > 0 && t.runs.floors > 0);
}

// ------------------------------------------------------ the double-integrator kind

const POOL: [f64; 12] = [-6.0, -3.0, -1.5, -0.7, -0.3, -0.1, 0.1, 0.3, 0.7, 1.5, 3.0, 6.0];

/// The trims of `mask` in [`POOL`], the trim at rest and at least one
/// trim of each sign (as in `lemmas.rs`).
fn velocities(mask: u16) -> Vec<f64> {
    let mut v: Vec<f64> = POOL.iter().enumerate().filter(|(i, _)| mask >> i & 1 == 1).map(|(_, v)| *v).collect();
    v.push(0.0);
    if !v.iter().any(|x| *x > 0.0) {
        v.push(1.0);
    }
    if !v.iter().any(|x| *x < 0.0) {
        v.push(-1.0);
    }
    v.sort_by(f64::total_cmp);
    v
}

prop_compose! {
    fn di_case()(
        mask in 1u16..(1 << 12),
        amin in -2.0f64..-0.3,
        amax in 0.3f64..2.0,
        which in 0usize..16,
    ) -> Option<Case> {
        let nom = ma_automaton("nominal", &velocities(mask), amin, amax).unwrap();
        let zero = nom.trims().iter().position(|t| t.velocity == 0.0).unwrap();
        let rcfg = reconfigure(&nom, zero, true, which)?;
        Some(Case {
            nom,
            rcfg,
            grid: Grid::new(vec![Axis::uniform(-10.0, 10.0, 201).unwrap()]).unwrap(),
            goal_trim: zero,
            // flown to within 0.01 ft of the goal (the DP's goal is the node itself)
            position_tolerance: 0.01,
            heading_tolerance_deg: 0.0,
            dp_tolerance: 0.0,
            coast: CoastRule::ToNextNode,
            // renormalised reads: strict ones leave these tables unreached off the goal
            rule: InfinityRule::Renormalize { min_weight: 1e-6 },
            strong_3_2: true,
            sim: SimSettings { max_time: 200.0, max_decisions: 20_000, record_all: false },
            look: LookaheadSettings::default(),
        })
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), rng_seed: seed(), ..ProptestConfig::default() })]

    /// Lemma 3.2 on random double-integrator automata (as in `lemmas.rs`, one
    /// moving trim removed; 201-node line grid, renormalised reads): from a
    /// grid node `y` outside `C = {J_nom = J_rcfg < inf}` from which the
    /// look-ahead pilot (reading `J_nom` only, commanding surviving
    /// primitives only) flies into `C` or the goal, `J_rcfg(y)` is finite.
    /// Asserted from every such start (the renormalised reads see every
    /// sequence flown here); each case has at least one.
    #[test]
    fn lemma_3_2_double_integrator_surviving_path_into_the_unaffected_region_keeps_the_value_finite(
        case in di_case(),
        picks in proptest::collection::vec(any::<usize>(), 3),
    ) {
        prop_assume!(case.is_some());
        let case = case.unwrap();
        let s = solve(&case)?;
        let found = lemma_3_2(&Env::new(&case, &s), &picks)?;
        prop_assume!(found.exercised > 0);
    }
}
