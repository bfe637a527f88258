//! The strategies of thesis 3.1 and 3.2.5 over one reconfiguration scenario.
//!
//! * nominal: nominal value function, nominal automaton;
//! * reconfigured: nominal value function, reconfigured automaton (Eq. 2.2);
//! * recalculated: value function recomputed for the reconfigured automaton;
//! * look-ahead: reconfigured, planning over several decisions ([`crate::lookahead`]).

use automaton::{Automaton, TrimId};
use grid::{Grid, ValueTable};

use crate::law::{decide, simulate, Reader, Run, SimSettings};
use crate::lookahead::{FlownPartition, LookaheadPilot, LookaheadSettings};
use crate::ma::{CoastRule, Goal, MaProblem, COAST};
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

/// One reconfiguration scenario: a nominal automaton and value function, a
/// reconfigured automaton and (optionally) its recalculated value function.
#[derive(Debug, Clone)]
pub struct Scenario<'a> {
    /// Grid of both value functions.
    pub grid: &'a Grid,
    /// Nominal automaton.
    pub nominal: &'a Automaton,
    /// Goal in the nominal automaton's trim indices.
    pub nominal_goal: Goal,
    /// Nominal value function (computed for `nominal`).
    pub nominal_vf: &'a ValueTable,
    /// Reconfigured automaton.
    pub reconfigured: &'a Automaton,
    /// Goal in the reconfigured automaton's trim indices.
    pub reconfigured_goal: Goal,
    /// Value function recomputed for `reconfigured`.
    pub recalculated_vf: Option<&'a ValueTable>,
    /// Guidance decision period, s (the coasting step of Eq. 2.2).
    pub period: f64,
    /// Simulation budgets.
    pub sim: SimSettings,
    /// How both value functions are read: the infinity rule of the DP that
    /// computed them.
    pub rule: dp::InfinityRule,
    /// Primitive usage of the nominal policy ([`crate::partition::primitive_usage`]),
    /// for [`Strategy::LookaheadPartition`].
    pub nominal_usage: Option<&'a dp::usage::Usage>,
}

impl Scenario<'_> {
    /// Fly `strategy` from nominal trim `start` (matched by parameters in the
    /// reconfigured automaton) at continuous state `s0` (vehicle minus goal).
    ///
    /// # Errors
    /// [`GuidanceError`] when the start trim or a value function is missing.
    pub fn fly(&self, strategy: Strategy, start: TrimId, s0: &[f64]) -> Result<Run, GuidanceError> {
        let nominal_start =
            self.nominal.trim_index(start).ok_or(GuidanceError::StartTrim(start, self.nominal.name().into()))?;
        let (a, goal) = match strategy {
            Strategy::Nominal => (self.nominal, &self.nominal_goal),
            _ => (self.reconfigured, &self.reconfigured_goal),
        };
        if s0.len() != a.kinematics().state_dim() {
            return Err(GuidanceError::StateDim {
                got: s0.len(),
                expected: a.kinematics().state_dim(),
                automaton: a.name().into(),
            });
        }
        let mode0 = match strategy {
            Strategy::Nominal => nominal_start,
            _ => {
                let t = &self.nominal.trims()[nominal_start];
                a.matching_trim(t).ok_or(GuidanceError::StartTrim(start, a.name().into()))?
            }
        };
        let problem = MaProblem::new(a, self.grid, goal.clone(), CoastRule::Fixed(self.period), 0.0);
        let kin = a.kinematics();
        let at_goal = |m: usize, s: &[f64]| goal.contains(kin, m, s);
        let run = match strategy {
            Strategy::Nominal => {
                let vf = Reader { table: self.nominal_vf, rule: self.rule };
                simulate(|m, s, _| decide(&problem, &vf, m, s), at_goal, mode0, s0, COAST, &self.sim)
            }
            Strategy::Recalculated => {
                let vf = Reader { table: self.recalculated_vf.ok_or(GuidanceError::NoRecalculated)?, rule: self.rule };
                simulate(|m, s, _| decide(&problem, &vf, m, s), at_goal, mode0, s0, COAST, &self.sim)
            }
            Strategy::Reconfigured => {
                let map = ModeMap::between(self.nominal, a);
                let view = ValueView::new(self.nominal_vf, &map).with_rule(self.rule);
                simulate(|m, s, _| decide(&problem, &view, m, s), at_goal, mode0, s0, COAST, &self.sim)
            }
            Strategy::Lookahead(settings) => {
                let map = ModeMap::between(self.nominal, a);
                let view = ValueView::new(self.nominal_vf, &map).with_rule(self.rule);
                let mut pilot = LookaheadPilot::new(&problem, &view, settings);
                simulate(|m, s, t| pilot.choose(m, s, t), at_goal, mode0, s0, COAST, &self.sim)
            }
            Strategy::LookaheadPartition(settings) => {
                let usage = self.nominal_usage.ok_or(GuidanceError::NoUsage)?;
                let map = ModeMap::between(self.nominal, a);
                let view = ValueView::new(self.nominal_vf, &map).with_rule(self.rule);
                let nominal_problem = MaProblem::new(
                    self.nominal,
                    self.grid,
                    self.nominal_goal.clone(),
                    CoastRule::Fixed(self.period),
                    0.0,
                );
                let nominal_vf = Reader { table: self.nominal_vf, rule: self.rule };
                let valid = (
                    Validity::new(self.nominal, a, self.nominal_vf, usage),
                    FlownPartition::new(&nominal_problem, &nominal_vf, a),
                );
                let mut pilot = LookaheadPilot::new(&problem, &view, settings).with_validity(&valid);
                simulate(|m, s, t| pilot.choose(m, s, t), at_goal, mode0, s0, COAST, &self.sim)
            }
        };
        Ok(run)
    }
}
