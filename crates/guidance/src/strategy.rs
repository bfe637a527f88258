//! The strategies of thesis 3.1 and 3.2.5 over one reconfiguration scenario.
//!
//! * nominal: nominal value function, nominal automaton;
//! * reconfigured: nominal value function, reconfigured automaton (Eq. 2.2);
//! * recalculated: value function recomputed for the reconfigured automaton;
//! * look-ahead: reconfigured, planning over several decisions ([`crate::lookahead`]).
//!
//! [`Scenario::fly`] is the one place a strategy is flown: `vfguide plan`,
//! the case studies and library users all call it, each with the problems
//! guidance flies (automaton, grid, goal and coasting rule, which may differ
//! from the DP's) and the value functions read with the rule of the DP that
//! computed them.

use automaton::TrimId;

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
        let a = problem.automaton();
        if s0.len() != a.kinematics().state_dim() {
            return Err(GuidanceError::StateDim {
                got: s0.len(),
                expected: a.kinematics().state_dim(),
                automaton: a.name().into(),
            });
        }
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
