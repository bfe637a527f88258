//! Lemmas 3.2 and 3.3 of the thesis as properties on random maneuver
//! automata of the lateral (horizontal-plane) and longitudinal
//! (vertical-plane) kinds with small grids, and Lemma 3.2 on the
//! double-integrator kind (its Lemma 3.3 is in `lemmas.rs`).
//!
//! Each case draws a nominal automaton, removes one trim or one maneuver
//! (never the goal trim; the reconfigured automaton stays strongly
//! connected, the lemmas' connectivity condition), solves the nominal value
//! function `J_nom` and, cold, the recalculated one `J_rcfg` of the
//! reconfigured automaton on the same grid, and starts from random grid
//! nodes (the DP's values are exact there) among those where the premise
//! can hold (`J_nom` finite, outside the region `C`).
//!
//! The two plane kinds check both lemmas on each case (one pair of solves
//! serves both: the solves are most of the time), over `cases()` cases
//! (256; `PROPTEST_CASES=N` runs `N`), and assert that each lemma was
//! exercised. `--nocapture` prints how often. The sequences "into C" are
//! flown, so the premise is checked on the states the flight visits; `C`
//! membership compares the two tables to 1e-3 relative (both solves stop
//! at a residual of 1e-4).

use std::cell::RefCell;
use std::fmt::Write as _;

use automaton::{apply_edits, parse_spec, Automaton, Edit};
use dp::{HybridProblem, InfinityRule, Silent, Solution, Solver, SolverSettings, Termination};
use grid::{Axis, Grid};
use guidance::law::{decide, simulate, Reader, Run, SimSettings, ValueSource};
use guidance::lookahead::{LookaheadPilot, LookaheadSettings};
use guidance::{CoastRule, Goal, MaProblem, ModeMap, ValueView, COAST};
use proptest::prelude::*;
use proptest::test_runner::{TestCaseError, TestRunner};
use vfguide_models::di::ma_automaton;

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
    pr: MaProblem<'a>,
    jn: Solution,
    jr: Solution,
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
    let map = ModeMap::between(&case.nom, &case.rcfg);
    Ok(Solved { pr, jn, jr, map })
}

fn same(a: f64, b: f64) -> bool {
    a.is_finite() && b.is_finite() && (a - b).abs() <= 1e-3 * a.abs().max(1.0)
}

/// The reads and tests both lemmas use.
struct Env<'c, 's> {
    case: &'c Case,
    s: &'s Solved<'c>,
    nominal: ValueView<'s>,
    recalculated: Reader<'s>,
}

impl<'c, 's> Env<'c, 's> {
    fn new(case: &'c Case, s: &'s Solved<'c>) -> Self {
        let nominal = ValueView::new(&s.jn.values, &s.map).with_rule(case.rule);
        let recalculated = Reader { table: &s.jr.values, rule: case.rule };
        Self { case, s, nominal, recalculated }
    }

    fn at_goal(&self, m: usize, x: &[f64]) -> bool {
        self.s.pr.terminal(m, x).is_some() || self.s.pr.goal().contains(self.case.rcfg.kinematics(), m, x)
    }

    /// In the unaffected region of Lemma 3.2, `J_nom = J_rcfg < inf`, or the goal.
    fn in_c(&self, m: usize, x: &[f64]) -> bool {
        self.at_goal(m, x) || same(self.nominal.value(m, x), self.recalculated.value(m, x))
    }

    /// The grid nodes `(trim of the reconfigured automaton, state)` that pass `keep`.
    fn nodes(&self, keep: impl Fn(usize, &[f64]) -> bool) -> Vec<(usize, Vec<f64>)> {
        let g = &self.case.grid;
        let mut out = Vec::new();
        let mut x = vec![0.0; g.dim()];
        for m in 0..self.case.rcfg.n_trims() {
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
    let candidates = env.nodes(|m, x| !env.in_c(m, x) && env.nominal.value(m, x).is_finite());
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
    let candidates = env.nodes(|m, x| !env.at_goal(m, x) && env.nominal.value(m, x).is_finite());
    if candidates.is_empty() {
        return Ok(0);
    }
    let pr = &env.s.pr;
    let mut exercised = 0;
    for pick in picks {
        let (mode, y) = &candidates[pick % candidates.len()];
        let rec = simulate(
            |m, x, _| decide(pr, &env.recalculated, m, x),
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

/// Cases run and starts exercised per lemma.
#[derive(Debug, Default)]
struct Totals {
    cases: usize,
    lemma_3_2: Found32,
    lemma_3_3: usize,
}

/// Both lemmas on `cases()` cases of `strategy` (cases it cannot build are
/// rejected); panics on a counterexample or when a lemma was never
/// exercised.
fn both_lemmas(kind: &str, strategy: impl Strategy<Value = (Option<Case>, Vec<usize>)>) {
    let totals = RefCell::new(Totals::default());
    let config = ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() };
    let mut runner = TestRunner::new(config);
    let result = runner.run(&strategy, |(case, picks)| {
        let Some(case) = case else { return Err(TestCaseError::reject("not strongly connected")) };
        let s = solve(&case)?;
        let env = Env::new(&case, &s);
        let (a, b) = (lemma_3_2(&env, &picks)?, lemma_3_3(&env, &picks)?);
        let mut t = totals.borrow_mut();
        t.cases += 1;
        t.lemma_3_2.exercised += a.exercised;
        t.lemma_3_2.seen += a.seen;
        t.lemma_3_2.missed += a.missed;
        t.lemma_3_3 += b;
        Ok(())
    });
    if let Err(e) = result {
        panic!("{kind}: {e}");
    }
    let t = totals.into_inner();
    eprintln!("{kind}: {t:?}");
    assert!(
        t.lemma_3_2.exercised > 0 && t.lemma_3_2.seen > 0 && t.lemma_3_3 > 0,
        "{kind}: a lemma was never exercised: {t:?}"
    );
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
    both_lemmas("lateral", (lateral_case(), proptest::collection::vec(any::<usize>(), 3)));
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
    both_lemmas("longitudinal", (longitudinal_case(), proptest::collection::vec(any::<usize>(), 3)));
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
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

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
