//! The strategies of thesis 3.1 and 3.2.5 over one reconfiguration scenario.
//!
//! * nominal: nominal value function, nominal automaton;
//! * reconfigured: nominal value function, reconfigured automaton (Eq. 2.2);
//! * recalculated: value function recomputed for the reconfigured automaton;
//! * look-ahead: reconfigured, planning over several decisions ([`crate::lookahead`]);
//! * catalogue ([`Scenario::fly_catalogue`], thesis 4.2.1): the safe trim
//!   until the failure is identified, then Eq. 2.2 with the value function
//!   pre-computed for it;
//! * background recalculation ([`Scenario::fly_background`], thesis 4.2-4.3):
//!   the look-ahead until the recalculated value function is available, then
//!   Eq. 2.2 with it.
//!
//! [`Scenario::fly`] is the one place a strategy is flown: `vfguide plan`,
//! the case studies and library users all call it, each with the problems
//! guidance flies (automaton, grid, goal and coasting rule, which may differ
//! from the DP's) and the value functions read with the rule of the DP that
//! computed them.

use automaton::TrimId;

use crate::health::{fly_with_health, HealthRun, SafeTrim};
use crate::law::{decide, simulate, Reader, Run, SimSettings, ValueSource};
use crate::lookahead::{Achievable, FlownPartition, LookaheadPilot, LookaheadSettings, PilotStats};
use crate::ma::{MaProblem, COAST};
use crate::partition::Validity;
use crate::view::{ModeMap, ValueView};

/// A guidance strategy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Strategy {
    /// Nominal value function, nominal automaton.
    Nominal,
    /// Nominal value function, reconfigured automaton.
    Reconfigured,
    /// Recalculated value function, reconfigured automaton.
    Recalculated,
    /// Reconfigured with look-ahead.
    Lookahead(LookaheadSettings),
    /// Reconfigured with look-ahead that scores plans reaching the nominal
    /// value function's valid region exactly (the partition function,
    /// Lemma 3.4); needs [`Scenario::nominal_usage`].
    LookaheadPartition(LookaheadSettings),
}

impl Strategy {
    /// Every strategy, the look-aheads with [`LookaheadSettings::DEFAULT`]:
    /// nominal, reconfigured, recalculated, look-ahead, partition look-ahead.
    pub const ALL: [Strategy; 5] = [
        Strategy::Nominal,
        Strategy::Reconfigured,
        Strategy::Recalculated,
        Strategy::Lookahead(LookaheadSettings::DEFAULT),
        Strategy::LookaheadPartition(LookaheadSettings::DEFAULT),
    ];

    /// The name used in results (`nominal`, `reconfigured`, `recalculated`,
    /// `reconfigured-lookahead`, `reconfigured-lookahead-partition`).
    pub fn name(&self) -> &'static str {
        match self {
            Strategy::Nominal => "nominal",
            Strategy::Reconfigured => "reconfigured",
            Strategy::Recalculated => "recalculated",
            Strategy::Lookahead(_) => "reconfigured-lookahead",
            Strategy::LookaheadPartition(_) => "reconfigured-lookahead-partition",
        }
    }
}

/// A guidance law as [`crate::law::simulate`] calls it: `(mode, state, time)` to a decision.
type Law<'l> = dyn FnMut(usize, &[f64], f64) -> Option<crate::law::Decision> + 'l;

/// The health monitor of a run flown from a failure (thesis 4.2.1, 4.3):
/// no strategy over the reconfigured automaton knows what was lost until the
/// failure is identified, `at_s` after it; until then guidance commands the
/// safe trim of `safe` in coasting steps of at most `hold_s` s
/// ([`crate::health::fly_with_health`]).
#[derive(Debug, Clone, Copy)]
pub struct Identification<'s> {
    /// The safe trim of the nominal automaton's controllability core.
    pub safe: &'s SafeTrim,
    /// Time of identification after the failure, s.
    pub at_s: f64,
    /// Longest coasting step of the hold, s.
    pub hold_s: f64,
}

/// Errors setting up a guided run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GuidanceError {
    /// The start trim is not in the automaton flown.
    #[error("start trim {0} is not in automaton `{1}` (or has no counterpart with the same speed, flight-path angle and turn rate)")]
    StartTrim(TrimId, String),
    /// The recalculated strategy needs a recalculated value function.
    #[error("the recalculated strategy needs a value function computed for the reconfigured automaton")]
    NoRecalculated,
    /// The partition-aware look-ahead needs the nominal policy's usage.
    #[error("the partition-aware look-ahead needs the nominal policy's primitive usage (partition::primitive_usage)")]
    NoUsage,
    /// The nominal strategy flies no failure, so it has nothing to identify.
    #[error("the nominal strategy flies the nominal automaton: there is no failure to identify")]
    NominalAfterFailure,
    /// State of the wrong dimension.
    #[error("start state has {got} components, `{automaton}` needs {expected}")]
    StateDim {
        /// Components given.
        got: usize,
        /// Components needed.
        expected: usize,
        /// Automaton name.
        automaton: String,
    },
}

/// One reconfiguration scenario: the nominal automaton's problem and value
/// function, the reconfigured automaton's problem and (optionally) its
/// recalculated value function. The problems are the ones guidance flies:
/// their coasting rule and goal are the decisions of Eq. 2.2 and the goal set
/// of the run.
#[derive(Debug, Clone)]
pub struct Scenario<'a> {
    /// The nominal automaton as flown (its goal in the nominal trim indices).
    pub nominal: &'a MaProblem<'a>,
    /// Nominal value function (computed for `nominal`), with its infinity rule.
    pub nominal_vf: Reader<'a>,
    /// The reconfigured automaton as flown (its goal in its own trim
    /// indices); the nominal problem again when nothing changed.
    pub reconfigured: &'a MaProblem<'a>,
    /// Value function recomputed for `reconfigured`, with its infinity rule.
    pub recalculated_vf: Option<Reader<'a>>,
    /// Simulation budgets.
    pub sim: SimSettings,
    /// Primitive usage of the nominal policy ([`crate::partition::primitive_usage`]),
    /// for [`Strategy::LookaheadPartition`].
    pub nominal_usage: Option<&'a dp::usage::Usage>,
}

/// The background-recalculation strategy flown ([`Scenario::fly_background`]).
#[derive(Debug, Clone)]
pub struct BackgroundFlight {
    /// The closed-loop run (time 0 is the failure).
    pub run: Run,
    /// Simulated time of the first decision taken with the recalculated value
    /// function, s (`None`: the run ended first).
    pub switch_time_s: Option<f64>,
    /// What the look-ahead pilot did before the switch.
    pub pilot: PilotStats,
}

/// One strategy flown ([`Scenario::fly`]).
#[derive(Debug, Clone)]
pub struct Flight {
    /// The closed-loop run.
    pub run: Run,
    /// What the look-ahead pilot did (`None` for the strategies without one).
    pub pilot: Option<PilotStats>,
}

impl<'a> Scenario<'a> {
    /// A scenario without reconfiguration: `problem` flown with `values`
    /// (every strategy but recalculated flies the nominal value function).
    pub fn nominal_only(problem: &'a MaProblem<'a>, values: Reader<'a>, sim: SimSettings) -> Self {
        Self {
            nominal: problem,
            nominal_vf: values,
            reconfigured: problem,
            recalculated_vf: None,
            sim,
            nominal_usage: None,
        }
    }

    /// The problem `strategy` flies: the nominal one for [`Strategy::Nominal`],
    /// the reconfigured one otherwise.
    pub fn problem(&self, strategy: Strategy) -> &'a MaProblem<'a> {
        match strategy {
            Strategy::Nominal => self.nominal,
            _ => self.reconfigured,
        }
    }

    /// How the reconfigured automaton's trims read the nominal value function:
    /// the identity when both automata are the same (equal fingerprints),
    /// else trims matched by parameters ([`ModeMap::between`]).
    pub fn mode_map(&self) -> ModeMap {
        let (nominal, flown) = (self.nominal.automaton(), self.reconfigured.automaton());
        if std::ptr::eq(nominal, flown) || nominal.fingerprint() == flown.fingerprint() {
            ModeMap::identity(flown.n_trims())
        } else {
            ModeMap::between(nominal, flown)
        }
    }

    /// The trim index `strategy` starts in for nominal trim `start`: the trim
    /// itself for [`Strategy::Nominal`], else its counterpart in the
    /// reconfigured automaton ([`automaton::Automaton::matching_trim`]).
    ///
    /// # Errors
    /// [`GuidanceError::StartTrim`] when either is missing.
    pub fn start_mode(&self, strategy: Strategy, start: TrimId) -> Result<usize, GuidanceError> {
        let nominal = self.nominal.automaton();
        let i = nominal.trim_index(start).ok_or(GuidanceError::StartTrim(start, nominal.name().into()))?;
        match strategy {
            Strategy::Nominal => Ok(i),
            _ => {
                let a = self.reconfigured.automaton();
                a.matching_trim(&nominal.trims()[i]).ok_or(GuidanceError::StartTrim(start, a.name().into()))
            }
        }
    }

    /// The value `strategy` sees at `(mode, s)` of the automaton it flies
    /// (its estimate of the cost-to-go).
    ///
    /// # Errors
    /// [`GuidanceError::NoRecalculated`] for the recalculated strategy without its value function.
    pub fn value(&self, strategy: Strategy, mode: usize, s: &[f64]) -> Result<f64, GuidanceError> {
        Ok(match strategy {
            Strategy::Nominal => self.nominal_vf.value(mode, s),
            Strategy::Recalculated => self.recalculated()?.value(mode, s),
            _ => {
                let map = self.mode_map();
                self.view(&map).value(mode, s)
            }
        })
    }

    /// Fly `strategy` from nominal trim `start` (matched by parameters in the
    /// reconfigured automaton, [`Scenario::start_mode`]) at continuous state
    /// `s0` (vehicle minus goal).
    ///
    /// # Errors
    /// [`GuidanceError`] when the start trim, a value function or the usage
    /// is missing, or `s0` has the wrong dimension.
    pub fn fly(&self, strategy: Strategy, start: TrimId, s0: &[f64]) -> Result<Flight, GuidanceError> {
        let nominal = self.nominal.automaton();
        nominal.trim_index(start).ok_or(GuidanceError::StartTrim(start, nominal.name().into()))?;
        let problem = self.problem(strategy);
        check_state_dim(problem, s0)?;
        let a = problem.automaton();
        let mode0 = self.start_mode(strategy, start)?;
        let law = |values: &Reader<'_>| Flight { run: self.fly_law(problem, values, mode0, s0), pilot: None };
        let map = self.mode_map();
        Ok(match strategy {
            Strategy::Nominal => law(&self.nominal_vf),
            Strategy::Recalculated => law(self.recalculated()?),
            Strategy::Reconfigured => Flight { run: self.fly_law(problem, &self.view(&map), mode0, s0), pilot: None },
            Strategy::Lookahead(settings) => self.fly_pilot(&self.view(&map), settings, None, mode0, s0),
            Strategy::LookaheadPartition(settings) => {
                let usage = self.nominal_usage.ok_or(GuidanceError::NoUsage)?;
                let valid = (
                    Validity::new(nominal, a, self.nominal_vf.table, usage),
                    FlownPartition::new(self.nominal, &self.nominal_vf, a),
                );
                self.fly_pilot(&self.view(&map), settings, Some(&valid), mode0, s0)
            }
        })
    }

    /// `strategy` over the reconfigured automaton from nominal trim `start`
    /// at `s0`, time 0 being the failure, behind the health monitor `id`:
    /// the safe-trim hold until identification, then the strategy's law from
    /// wherever the hold left the vehicle. [`Strategy::Recalculated`] is the
    /// catalogue ([`Scenario::fly_catalogue`]).
    ///
    /// # Errors
    /// As [`Scenario::fly`], and [`GuidanceError::NominalAfterFailure`] for
    /// [`Strategy::Nominal`].
    pub fn fly_identified(
        &self,
        strategy: Strategy,
        start: TrimId,
        s0: &[f64],
        id: Identification<'_>,
    ) -> Result<HealthRun, GuidanceError> {
        let (problem, mode0) = self.reconfigured_start(start, s0)?;
        let (goal, kin) = (problem.goal(), problem.automaton().kinematics());
        let at_goal = |m: usize, s: &[f64]| goal.contains(kin, m, s);
        let fly = |law: &mut Law<'_>| {
            fly_with_health(problem, id.safe, id.at_s, id.hold_s, law, at_goal, mode0, s0, &self.sim)
        };
        let map = self.mode_map();
        let view = self.view(&map);
        Ok(match strategy {
            Strategy::Nominal => return Err(GuidanceError::NominalAfterFailure),
            Strategy::Recalculated => {
                let values = self.recalculated()?;
                fly(&mut |m, s, _| decide(problem, values, m, s))
            }
            Strategy::Reconfigured => fly(&mut |m, s, _| decide(problem, &view, m, s)),
            Strategy::Lookahead(settings) => {
                let mut pilot = LookaheadPilot::new(problem, &view, settings);
                fly(&mut |m, s, t| pilot.choose(m, s, t))
            }
            Strategy::LookaheadPartition(settings) => {
                let usage = self.nominal_usage.ok_or(GuidanceError::NoUsage)?;
                let nominal = self.nominal.automaton();
                let valid = (
                    Validity::new(nominal, problem.automaton(), self.nominal_vf.table, usage),
                    FlownPartition::new(self.nominal, &self.nominal_vf, problem.automaton()),
                );
                let mut pilot = LookaheadPilot::new(problem, &view, settings).with_validity(&valid);
                fly(&mut |m, s, t| pilot.choose(m, s, t))
            }
        })
    }

    /// The catalogue strategy (thesis 4.2.1) from nominal trim `start` at
    /// `s0`, time 0 being the failure: over the reconfigured automaton, the
    /// safe-trim command of `safe` (coasting steps of at most `hold_s` s)
    /// until the failure is identified at `identified_at_s`, then Eq. 2.2
    /// with the value function the catalogue holds for the identified health
    /// state, which is the value function recomputed for the reconfigured
    /// automaton: [`Scenario::recalculated_vf`] ([`crate::health::fly_with_health`]).
    ///
    /// # Errors
    /// [`GuidanceError`] when the start trim or the recalculated value
    /// function is missing, or `s0` has the wrong dimension.
    pub fn fly_catalogue(
        &self,
        start: TrimId,
        s0: &[f64],
        safe: &SafeTrim,
        identified_at_s: f64,
        hold_s: f64,
    ) -> Result<HealthRun, GuidanceError> {
        self.fly_identified(Strategy::Recalculated, start, s0, Identification { safe, at_s: identified_at_s, hold_s })
    }

    /// The background-recalculation strategy (thesis 4.2-4.3, issue 8 item 3)
    /// from nominal trim `start` at `s0`, time 0 being the failure: the
    /// look-ahead of `settings` over the reconfigured automaton with the
    /// nominal value function while the recalculation runs, then, from the
    /// first decision at or after `available_at_s` (simulated s, when the
    /// recalculated value function is ready), Eq. 2.2 with
    /// [`Scenario::recalculated_vf`]. A decision under way at
    /// `available_at_s` is finished first. `available_at_s = 0` is the
    /// recalculated strategy, `inf` the look-ahead.
    ///
    /// This is the switch of [`crate::inflight::fly_recalculating`] with the
    /// solve's duration given instead of measured on a paced clock, so that a
    /// failure solved once can be flown from many starts, reproducibly.
    ///
    /// # Errors
    /// [`GuidanceError`] when the start trim or the recalculated value
    /// function is missing, or `s0` has the wrong dimension.
    pub fn fly_background(
        &self,
        start: TrimId,
        s0: &[f64],
        settings: LookaheadSettings,
        available_at_s: f64,
    ) -> Result<BackgroundFlight, GuidanceError> {
        self.background(start, s0, settings, available_at_s, None)
    }

    /// [`Scenario::fly_background`] behind the health monitor `id`: the
    /// safe-trim hold until identification, the look-ahead from there, and
    /// the recalculated law from `available_at_s` (after the failure: the
    /// recalculation starts at identification, so this is at least
    /// `id.at_s`).
    ///
    /// # Errors
    /// As [`Scenario::fly_background`].
    pub fn fly_background_identified(
        &self,
        start: TrimId,
        s0: &[f64],
        settings: LookaheadSettings,
        available_at_s: f64,
        id: Identification<'_>,
    ) -> Result<BackgroundFlight, GuidanceError> {
        self.background(start, s0, settings, available_at_s, Some(id))
    }

    fn background(
        &self,
        start: TrimId,
        s0: &[f64],
        settings: LookaheadSettings,
        available_at_s: f64,
        id: Option<Identification<'_>>,
    ) -> Result<BackgroundFlight, GuidanceError> {
        let (problem, mode0) = self.reconfigured_start(start, s0)?;
        let values = self.recalculated()?;
        let map = self.mode_map();
        let view = self.view(&map);
        let mut pilot = LookaheadPilot::new(problem, &view, settings);
        let mut switch = None;
        let (goal, kin) = (problem.goal(), problem.automaton().kinematics());
        let mut law = |m: usize, s: &[f64], t: f64| {
            if t >= available_at_s {
                switch.get_or_insert(t);
                decide(problem, values, m, s)
            } else {
                pilot.choose(m, s, t)
            }
        };
        let at_goal = |m: usize, s: &[f64]| goal.contains(kin, m, s);
        let run = match id {
            None => simulate(&mut law, at_goal, mode0, s0, COAST, &self.sim),
            Some(id) => {
                fly_with_health(problem, id.safe, id.at_s, id.hold_s, &mut law, at_goal, mode0, s0, &self.sim).run
            }
        };
        Ok(BackgroundFlight { run, switch_time_s: switch, pilot: pilot.stats() })
    }

    /// The reconfigured problem and the mode a run from nominal trim `start` at `s0` starts in.
    fn reconfigured_start(&self, start: TrimId, s0: &[f64]) -> Result<(&'a MaProblem<'a>, usize), GuidanceError> {
        let problem = self.reconfigured;
        check_state_dim(problem, s0)?;
        Ok((problem, self.start_mode(Strategy::Reconfigured, start)?))
    }

    fn recalculated(&self) -> Result<&Reader<'a>, GuidanceError> {
        self.recalculated_vf.as_ref().ok_or(GuidanceError::NoRecalculated)
    }

    /// The nominal value function read in the reconfigured automaton's trims.
    fn view<'m>(&self, map: &'m ModeMap) -> ValueView<'m>
    where
        'a: 'm,
    {
        ValueView::new(self.nominal_vf.table, map).with_rule(self.nominal_vf.rule)
    }

    /// Eq. 2.2 over `problem`'s actions with `values`, to `problem`'s goal.
    fn fly_law<V: ValueSource + ?Sized>(&self, problem: &MaProblem<'_>, values: &V, mode0: usize, s0: &[f64]) -> Run {
        let (goal, kin) = (problem.goal(), problem.automaton().kinematics());
        simulate(|m, s, _| decide(problem, values, m, s), |m, s| goal.contains(kin, m, s), mode0, s0, COAST, &self.sim)
    }

    /// The look-ahead pilot over the reconfigured problem, ending its plans in
    /// `valid` when given.
    fn fly_pilot(
        &self,
        view: &ValueView<'_>,
        settings: LookaheadSettings,
        valid: Option<&dyn Achievable>,
        mode0: usize,
        s0: &[f64],
    ) -> Flight {
        let problem = self.reconfigured;
        let mut pilot = LookaheadPilot::new(problem, view, settings);
        if let Some(v) = valid {
            pilot = pilot.with_validity(v);
        }
        let (goal, kin) = (problem.goal(), problem.automaton().kinematics());
        let run =
            simulate(|m, s, t| pilot.choose(m, s, t), |m, s| goal.contains(kin, m, s), mode0, s0, COAST, &self.sim);
        Flight { run, pilot: Some(pilot.stats()) }
    }
}

/// [`GuidanceError::StateDim`] unless `s0` is a continuous state of `problem`'s automaton.
fn check_state_dim(problem: &MaProblem<'_>, s0: &[f64]) -> Result<(), GuidanceError> {
    let a = problem.automaton();
    let expected = a.kinematics().state_dim();
    if s0.len() != expected {
        return Err(GuidanceError::StateDim { got: s0.len(), expected, automaton: a.name().into() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ma::{CoastRule, Goal};
    use dp::{InfinityRule, Silent, Solver, SolverSettings};
    use grid::{Axis, Grid};

    fn four_speeds() -> automaton::Automaton {
        let trims = [-1.0, 0.0, 1.0, 2.0].iter().enumerate().map(|(i, &v)| automaton::Trim::new(i as TrimId + 1, v));
        let model = automaton::ManeuverModel::ConstantAcceleration { accel_min: -0.5, accel_max: 0.5 };
        automaton::Automaton::fully_connected("four-speeds", automaton::Kinematics::Line, model, trims.collect())
            .unwrap()
    }

    const RULE: InfinityRule = InfinityRule::Renormalize { min_weight: 1e-6 };

    /// Fly `check` on the four-speed line automaton after the loss of its fastest trim (v = 2 ft/s),
    /// from trim 3 (v = 1 ft/s) at x = -10 ft, goal trim 2 (v = 0) at the origin.
    fn with_scenario(check: impl FnOnce(&Scenario<'_>, &SafeTrim)) {
        let a = four_speeds();
        let b = automaton::apply_edits(&a, &[automaton::Edit::RemoveTrim(4)]).unwrap();
        let grid = Grid::new(vec![Axis::uniform(-20.0, 20.0, 161).unwrap()]).unwrap();
        let goal = Goal { trims: vec![a.trim_index(2).unwrap()], position_tolerance: 0.25, heading_tolerance_deg: 0.0 };
        let pn = MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 0.25);
        let pr = pn.for_automaton(&b).unwrap();
        let s =
            Solver::new(SolverSettings { tolerance: 1e-9, max_iterations: 10_000, parallel: false, infinity: RULE })
                .unwrap();
        let vn = crate::plane::solve(&pn, &s, &mut Silent).unwrap();
        let vr = crate::plane::solve(&pr, &s, &mut Silent).unwrap();
        let sc = Scenario {
            nominal: &pn,
            nominal_vf: Reader { table: &vn.values, rule: RULE },
            reconfigured: &pr,
            recalculated_vf: Some(Reader { table: &vr.values, rule: RULE }),
            sim: SimSettings { max_time: 200.0, max_decisions: 100_000, record_all: false },
            nominal_usage: None,
        };
        let safe = SafeTrim::select(&a, 2).unwrap();
        check(&sc, &safe);
    }

    #[test]
    fn background_recalculation_switches_from_the_lookahead_to_the_recalculated_law() {
        with_scenario(|sc, _| {
            let la = LookaheadSettings::DEFAULT;
            let rec = sc.fly(Strategy::Recalculated, 3, &[-10.0]).unwrap().run;
            let look = sc.fly(Strategy::Lookahead(la), 3, &[-10.0]).unwrap().run;
            assert!(rec.reached() && look.reached());
            // available at once: the recalculated strategy, decision for decision
            let now = sc.fly_background(3, &[-10.0], la, 0.0).unwrap();
            assert_eq!(now.switch_time_s, Some(0.0));
            assert_eq!(now.run.time, rec.time);
            assert_eq!(now.run.decisions, rec.decisions);
            // never available: the look-ahead
            let never = sc.fly_background(3, &[-10.0], la, f64::INFINITY).unwrap();
            assert_eq!(never.switch_time_s, None);
            assert_eq!(never.run.time, look.time);
            // in between: the switch is the first decision at or after the time given
            let mid = sc.fly_background(3, &[-10.0], la, 1.0).unwrap();
            let t = mid.switch_time_s.expect("the run lasts longer than 1 s");
            assert!(t >= 1.0, "switched at {t} s");
            assert!(mid.run.reached());
            assert!(mid.run.time >= rec.time - 1e-9, "{} s beats the recalculated {} s", mid.run.time, rec.time);
            assert!(mid.pilot.plans >= 1);
            // errors: a lost start trim, a wrong dimension, no recalculated values
            assert!(matches!(sc.fly_background(4, &[-10.0], la, 0.0), Err(GuidanceError::StartTrim(4, _))));
            assert!(matches!(sc.fly_background(3, &[1.0, 2.0], la, 0.0), Err(GuidanceError::StateDim { .. })));
            let bare = Scenario { recalculated_vf: None, ..sc.clone() };
            assert!(matches!(bare.fly_background(3, &[-10.0], la, 0.0), Err(GuidanceError::NoRecalculated)));
        });
    }

    #[test]
    fn the_catalogue_holds_the_safe_trim_until_identification_then_flies_its_value_function() {
        with_scenario(|sc, safe| {
            assert_eq!(safe.trim(), 2, "the goal trim is the safe trim of an all-to-all automaton");
            let rec = sc.fly(Strategy::Recalculated, 3, &[-10.0]).unwrap().run;
            // identified at once: the recalculated strategy
            let now = sc.fly_catalogue(3, &[-10.0], safe, 0.0, 0.5).unwrap();
            assert_eq!(now.run.time, rec.time);
            assert_eq!(now.switch_time_s, Some(0.0));
            // identified after 4 s: the vehicle goes to the safe trim (v = 0) and holds, then flies on
            let late = sc.fly_catalogue(3, &[-10.0], safe, 4.0, 0.5).unwrap();
            assert!(late.run.reached(), "{:?}", late.run.outcome);
            assert_eq!(late.identified_at_s, 4.0);
            let switch = late.switch_time_s.expect("identified before the goal");
            assert!(switch >= 4.0);
            assert!(late.in_safe_trim_s.is_some_and(|t| t <= 4.0), "{:?}", late.in_safe_trim_s);
            assert!(late.run.time > rec.time, "the hold costs time: {} s vs {} s", late.run.time, rec.time);
            let bare = Scenario { recalculated_vf: None, ..sc.clone() };
            assert!(matches!(bare.fly_catalogue(3, &[-10.0], safe, 0.0, 0.5), Err(GuidanceError::NoRecalculated)));
        });
    }

    #[test]
    fn every_strategy_behind_the_health_monitor_holds_until_identification() {
        with_scenario(|sc, safe| {
            let la = LookaheadSettings::DEFAULT;
            let at_once = Identification { safe, at_s: 0.0, hold_s: 0.5 };
            let late = Identification { safe, at_s: 4.0, hold_s: 0.5 };
            for st in [Strategy::Reconfigured, Strategy::Recalculated, Strategy::Lookahead(la)] {
                // identified at once: the strategy itself
                let plain = sc.fly(st, 3, &[-10.0]).unwrap().run;
                let now = sc.fly_identified(st, 3, &[-10.0], at_once).unwrap();
                assert_eq!(now.run.time, plain.time, "{}", st.name());
                assert_eq!(now.run.decisions, plain.decisions, "{}", st.name());
                // identified after 4 s: the same hold for every strategy, then its law
                let held = sc.fly_identified(st, 3, &[-10.0], late).unwrap();
                assert!(held.switch_time_s.is_some_and(|t| t >= 4.0), "{}: {:?}", st.name(), held.switch_time_s);
                assert!(held.in_safe_trim_s.is_some_and(|t| t <= 4.0), "{}", st.name());
                assert!(held.run.reached(), "{}: {:?}", st.name(), held.run.outcome);
                let first = |r: &Run| r.samples.iter().take_while(|x| x.t < 4.0).map(|x| x.mode).collect::<Vec<_>>();
                let cat = sc.fly_catalogue(3, &[-10.0], safe, 4.0, 0.5).unwrap();
                assert_eq!(first(&held.run), first(&cat.run), "{}: the hold differs", st.name());
            }
            assert!(matches!(
                sc.fly_identified(Strategy::Nominal, 3, &[-10.0], late),
                Err(GuidanceError::NominalAfterFailure)
            ));
            // background recalculation behind the monitor: hold, look-ahead, then the recalculated law
            let bg = sc.fly_background_identified(3, &[-10.0], la, 5.0, late).unwrap();
            assert!(bg.switch_time_s.is_some_and(|t| t >= 5.0), "{:?}", bg.switch_time_s);
            assert!(bg.run.reached());
            let now = sc.fly_background_identified(3, &[-10.0], la, 0.0, at_once).unwrap();
            assert_eq!(now.run.time, sc.fly_background(3, &[-10.0], la, 0.0).unwrap().run.time);
        });
    }
}
