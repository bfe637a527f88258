//! The reader's half of the contract: [`ValueFile`], a read `.vf` whose
//! values are only ever read with the infinity rule its DP used, and which
//! rebuilds the problem it was solved for ([`ValueFile::solved_for`]).

use crate::ma::{Arrival, Reads};
use automaton::{parse_spec, Automaton, Kinematics, TrimId};
use dp::{InfinityRule, Termination};
use grid::storage::{ChannelData, VfFile, VfMetadata};
use grid::ValueTable;

#[cfg(doc)]
use super::checkpoint_file;
use super::keys::*;
use super::{SolvedFor, StoredError};
use crate::law::{Reader, ValueSource};
use crate::ma::{CoastRule, MaProblem};
use crate::view::{ModeMap, ValueView};

/// A read `.vf` file with the infinity rule its values are read with.
///
/// Every read of the values goes through [`ValueFile::reader`],
/// [`ValueFile::view`] or [`ValueSource`] on the file, all with the recorded
/// rule; a file that records no rule (not written by `vfguide solve`) is
/// read strictly, the DP's default.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueFile {
    file: VfFile,
    origin: String,
    rule: InfinityRule,
}

impl ValueFile {
    /// Wrap a decoded file; `origin` names it in errors (usually its path).
    ///
    /// # Errors
    /// [`StoredError::Invalid`] when the recorded infinity rule does not parse.
    pub fn new(file: VfFile, origin: impl Into<String>) -> Result<Self, StoredError> {
        let origin = origin.into();
        let rule = match file.metadata.solver_setting(META_INFINITY_RULE) {
            None => InfinityRule::Strict,
            Some(text) => parse_infinity_rule(text).ok_or_else(|| StoredError::Invalid {
                file: origin.clone(),
                key: META_INFINITY_RULE,
                value: text.into(),
                expected: "`Strict` or `Renormalize { min_weight: W }` with 0 < W <= 1".into(),
            })?,
        };
        Ok(Self { file, origin, rule })
    }

    /// The decoded file.
    pub fn file(&self) -> &VfFile {
        &self.file
    }

    /// The decoded file, consumed.
    pub fn into_file(self) -> VfFile {
        self.file
    }

    /// The name of the file in errors.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// The value table.
    pub fn table(&self) -> &ValueTable {
        &self.file.table
    }

    /// The metadata.
    pub fn metadata(&self) -> &VfMetadata {
        &self.file.metadata
    }

    /// The infinity rule every read applies.
    pub fn rule(&self) -> InfinityRule {
        self.rule
    }

    /// The values, for the automaton they were solved for.
    pub fn reader(&self) -> Reader<'_> {
        Reader { table: &self.file.table, rule: self.rule }
    }

    /// The values seen through `map` (flying another automaton).
    pub fn view<'a>(&'a self, map: &'a ModeMap) -> ValueView<'a> {
        ValueView::new(&self.file.table, map).with_rule(self.rule)
    }

    /// `J(mode, s)` read with the recorded rule.
    #[inline]
    pub fn value(&self, mode: usize, s: &[f64]) -> f64 {
        crate::view::read(&self.file.table, self.rule, mode, s)
    }

    fn setting(&self, key: &'static str) -> Option<&str> {
        self.file.metadata.solver_setting(key)
    }

    fn invalid(&self, key: &'static str, value: &str, expected: &str) -> StoredError {
        StoredError::Invalid { file: self.origin.clone(), key, value: value.into(), expected: expected.into() }
    }

    fn missing(&self, key: &'static str, what: &'static str) -> StoredError {
        StoredError::Missing { file: self.origin.clone(), key, what }
    }

    /// The automaton embedded by the writer, `None` if the file embeds none.
    ///
    /// # Errors
    /// [`StoredError::Spec`] when the embedded spec does not parse,
    /// [`StoredError::Mismatch`] when it is not the automaton the file
    /// records (fingerprint, trims).
    pub fn embedded_automaton(&self) -> Result<Option<Automaton>, StoredError> {
        let Some(text) = self.setting(META_SPEC) else { return Ok(None) };
        let origin = format!("{} (embedded spec)", self.origin);
        let a = parse_spec(text, &origin)
            .map_err(|e| StoredError::Spec { file: self.origin.clone(), source: Box::new(e) })?;
        self.check_automaton(&a)?;
        Ok(Some(a))
    }

    /// Error unless `a` is the automaton the table was solved for: the
    /// recorded fingerprint, one table mode per trim, the recorded trim ids.
    ///
    /// # Errors
    /// [`StoredError::Mismatch`] saying what differs.
    pub fn check_automaton(&self, a: &Automaton) -> Result<(), StoredError> {
        let md = &self.file.metadata;
        let mismatch = |what: String| StoredError::Mismatch { file: self.origin.clone(), what };
        if md.automaton_fingerprint != a.fingerprint() {
            return Err(mismatch(format!(
                "computed for automaton `{}` (fingerprint {}), not `{}` (fingerprint {})",
                md.automaton_name,
                md.automaton_fingerprint,
                a.name(),
                a.fingerprint()
            )));
        }
        let modes = self.file.table.modes();
        if modes != a.n_trims() {
            return Err(mismatch(format!(
                "the table has {modes} modes, automaton `{}` {} trims",
                a.name(),
                a.n_trims()
            )));
        }
        if let Some(m) = (0..modes).find(|&m| md.trim_of(m) != Some(a.trims()[m].id)) {
            return Err(mismatch(format!(
                "table mode {m} is trim {:?}, but trim {m} of automaton `{}` is {}",
                md.trim_of(m),
                a.name(),
                a.trims()[m].id
            )));
        }
        let dim = a.kinematics().state_dim();
        if self.file.table.grid().dim() != dim {
            return Err(mismatch(format!(
                "the grid has {} axes, automaton `{}` ({} kinematics) a {dim}-dimensional state",
                self.file.table.grid().dim(),
                a.name(),
                a.kinematics()
            )));
        }
        Ok(())
    }

    /// The recorded goal trim id, if any.
    ///
    /// # Errors
    /// [`StoredError::Invalid`] when it is not a trim id.
    pub fn goal_trim(&self) -> Result<Option<TrimId>, StoredError> {
        let Some(v) = self.setting(META_GOAL) else { return Ok(None) };
        v.parse().map(Some).map_err(|_| self.invalid(META_GOAL, v, "a trim id (an integer >= 0)"))
    }

    fn tolerance(&self, key: &'static str, unit: &str) -> Result<Option<f64>, StoredError> {
        let Some(v) = self.setting(key) else { return Ok(None) };
        match v.parse::<f64>() {
            Ok(t) if t.is_finite() && t >= 0.0 => Ok(Some(t)),
            _ => Err(self.invalid(key, v, &format!("a finite number >= 0 {unit}"))),
        }
    }

    /// The recorded goal position tolerance, ft, if any.
    ///
    /// # Errors
    /// [`StoredError::Invalid`] unless it is a finite number >= 0.
    pub fn goal_tolerance_ft(&self) -> Result<Option<f64>, StoredError> {
        self.tolerance(META_GOAL_TOL, "ft")
    }

    /// The recorded goal heading tolerance, deg, if any.
    ///
    /// # Errors
    /// [`StoredError::Invalid`] unless it is a finite number >= 0.
    pub fn heading_tolerance_deg(&self) -> Result<Option<f64>, StoredError> {
        self.tolerance(META_HEADING_TOL, "deg")
    }

    /// The recorded coasting rule, if any.
    ///
    /// # Errors
    /// [`StoredError::Invalid`] unless it is one [`CoastRule::to_metadata`] writes.
    pub fn coast_rule(&self) -> Result<Option<CoastRule>, StoredError> {
        let Some(v) = self.setting(META_COAST) else { return Ok(None) };
        CoastRule::from_metadata(v).map(Some).ok_or_else(|| {
            self.invalid(
                META_COAST,
                v,
                "`to-next-node`, `fixed:<s>` (s > 0) or `geometric:<min_s>,<max_s>,<ratio>` \
                 (0 < min_s <= max_s, ratio > 1)",
            )
        })
    }

    /// How the DP formed a move's total ([`Reads`]; a file that records none
    /// was solved with blend reads).
    ///
    /// # Errors
    /// [`StoredError::Invalid`] unless it is `blend` or `causal`.
    pub fn reads(&self) -> Result<Reads, StoredError> {
        match self.setting(META_READS) {
            None => Ok(Reads::Blend),
            Some(v) => Reads::parse(v).ok_or_else(|| self.invalid(META_READS, v, "`blend` or `causal`")),
        }
    }

    /// What entering the goal set cost in the DP ([`Arrival`]; a file that
    /// records none was solved with [`Arrival::Set`]).
    ///
    /// # Errors
    /// [`StoredError::Invalid`] unless it is `set` or `pose`.
    pub fn arrival(&self) -> Result<Arrival, StoredError> {
        match self.setting(META_ARRIVAL) {
            None => Ok(Arrival::Set),
            Some(v) => Arrival::parse(v).ok_or_else(|| self.invalid(META_ARRIVAL, v, "`set` or `pose`")),
        }
    }

    /// The problem the table was solved for, with the embedded automaton.
    ///
    /// # Errors
    /// [`StoredError::Missing`] for an unrecorded key, or any error of
    /// [`ValueFile::embedded_automaton`] and [`ValueFile::solved_for_automaton`].
    pub fn solved_for(&self) -> Result<SolvedFor, StoredError> {
        let a = self.embedded_automaton()?.ok_or_else(|| self.missing(META_SPEC, "the automaton's spec"))?;
        self.solved_for_automaton(a)
    }

    /// The problem the table was solved for, with `automaton` given by the
    /// caller (a file that embeds no spec); it must be the one recorded
    /// ([`ValueFile::check_automaton`]).
    ///
    /// # Errors
    /// [`StoredError::Missing`] for an unrecorded goal, tolerance or coasting
    /// rule, [`StoredError::Invalid`] for a malformed one,
    /// [`StoredError::Mismatch`] when the automaton, its kinematics or the
    /// goal trim do not fit.
    pub fn solved_for_automaton(&self, automaton: Automaton) -> Result<SolvedFor, StoredError> {
        self.check_automaton(&automaton)?;
        let kin = self.setting(META_KINEMATICS).ok_or_else(|| self.missing(META_KINEMATICS, "the kinematics"))?;
        if kin != automaton.kinematics().as_str() {
            let names: Vec<&str> = Kinematics::ALL.iter().map(|k| k.as_str()).collect();
            return Err(match Kinematics::ALL.iter().find(|k| k.as_str() == kin) {
                None => self.invalid(META_KINEMATICS, kin, &names.join(", ")),
                Some(_) => StoredError::Mismatch {
                    file: self.origin.clone(),
                    what: format!(
                        "solver metadata `{META_KINEMATICS}` is {kin}, but automaton `{}` has {} kinematics",
                        automaton.name(),
                        automaton.kinematics()
                    ),
                },
            });
        }
        let goal_id = self.goal_trim()?.ok_or_else(|| self.missing(META_GOAL, "the goal trim id"))?;
        let goal_trim = automaton.trim_index(goal_id).ok_or_else(|| StoredError::Mismatch {
            file: self.origin.clone(),
            what: format!(
                "solver metadata `{META_GOAL}` is trim {goal_id}, which automaton `{}` does not have",
                automaton.name()
            ),
        })?;
        let position_tolerance_ft =
            self.goal_tolerance_ft()?.ok_or_else(|| self.missing(META_GOAL_TOL, "the goal position tolerance, ft"))?;
        let heading_tolerance_deg = self
            .heading_tolerance_deg()?
            .ok_or_else(|| self.missing(META_HEADING_TOL, "the goal heading tolerance, deg"))?;
        let coast = self.coast_rule()?.ok_or_else(|| self.missing(META_COAST, "the coasting rule"))?;
        if self.setting(META_INFINITY_RULE).is_none() {
            return Err(self.missing(META_INFINITY_RULE, "the infinity rule of the DP"));
        }
        let reads = self.reads()?;
        let arrival = self.arrival()?;
        Ok(SolvedFor {
            automaton,
            goal_trim,
            position_tolerance_ft,
            heading_tolerance_deg,
            coast,
            infinity: self.rule,
            reads,
            arrival,
        })
    }

    /// The [`CHANNEL_POLICY`] channel, if present.
    ///
    /// # Errors
    /// [`StoredError::Channel`] unless it is `u32` per (mode, node).
    pub fn policy(&self) -> Result<Option<&[u32]>, StoredError> {
        let Some(ch) = self.file.channel(CHANNEL_POLICY) else { return Ok(None) };
        let bad = |what: String| StoredError::Channel { file: self.origin.clone(), name: CHANNEL_POLICY, what };
        match &ch.data {
            ChannelData::U32(v) if v.len() == self.file.table.values().len() => Ok(Some(v)),
            ChannelData::U32(v) => Err(bad(format!(
                "has {} entries; expected one per (mode, node), {}",
                v.len(),
                self.file.table.values().len()
            ))),
            other => Err(bad(format!("is {}; expected u32", other.type_name()))),
        }
    }

    /// The checkpoint this file holds ([`checkpoint_file`]), `None` for a
    /// table that is not one.
    ///
    /// # Errors
    /// [`StoredError::Invalid`] for a malformed iteration count,
    /// [`StoredError::Missing`] or [`StoredError::Channel`] for a missing or
    /// malformed policy or solver-state channel.
    pub fn checkpoint(&self) -> Result<Option<dp::Checkpoint>, StoredError> {
        let Some(text) = self.setting(META_CHECKPOINT) else { return Ok(None) };
        let iterations: usize =
            text.parse().map_err(|_| self.invalid(META_CHECKPOINT, text, "a count of iterations"))?;
        let policy = self.policy()?.ok_or_else(|| self.missing(CHANNEL_POLICY, "the policy of the checkpoint"))?;
        let aux = match self.file.channel(CHANNEL_SOLVER_STATE) {
            None => Vec::new(),
            Some(ch) => match &ch.data {
                ChannelData::U32(v) if v.len() == self.file.table.values().len() => v.clone(),
                other => {
                    return Err(StoredError::Channel {
                        file: self.origin.clone(),
                        name: CHANNEL_SOLVER_STATE,
                        what: format!(
                            "is {} with {} entries; expected u32 per (mode, node)",
                            other.type_name(),
                            other.len()
                        ),
                    })
                }
            },
        };
        Ok(Some(dp::Checkpoint { iterations, values: self.file.table.values().to_vec(), policy: policy.to_vec(), aux }))
    }

    /// The partition function of the stored policy over trims and maneuvers
    /// ([`crate::partition::primitive_usage`] of `problem`, the problem the
    /// table was solved for: [`SolvedFor::problem`] on the table's grid),
    /// rebuilt from the [`CHANNEL_POLICY`] channel; `None` without one.
    ///
    /// # Errors
    /// As [`ValueFile::policy`].
    pub fn primitive_usage(&self, problem: &MaProblem<'_>) -> Result<Option<dp::usage::Usage>, StoredError> {
        let Some(policy) = self.policy()? else { return Ok(None) };
        // the tie margin of the usage (`dp::usage::policy_usage`): the recorded residual, plus a
        // whole step of a quantised table (its values are off by up to half a step each)
        let recorded = self.setting(META_RESIDUAL).and_then(|t| t.parse::<f64>().ok()).filter(|r| r.is_finite());
        let quantised = self.setting(META_PRECISION) == Some("u16");
        let step = if quantised {
            self.file.table.values().iter().filter(|v| v.is_finite()).fold(0.0f64, |a, v| a.max(v.abs())) / 65535.0
        } else {
            0.0
        };
        let solution = dp::Solution {
            values: self.file.table.clone(),
            policy: policy.to_vec(),
            iterations: 0,
            residual: recorded.unwrap_or(0.0).max(0.0) + step,
            termination: Termination::Converged,
            wall: std::time::Duration::ZERO,
            infinity: self.rule,
        };
        Ok(Some(crate::partition::primitive_usage(problem, &solution)))
    }

    /// The [`CHANNEL_PARTITION`] channel, if present (per node or per (mode, node)).
    ///
    /// # Errors
    /// [`StoredError::Channel`] unless it is `u64`.
    pub fn partition(&self) -> Result<Option<&[u64]>, StoredError> {
        let Some(ch) = self.file.channel(CHANNEL_PARTITION) else { return Ok(None) };
        match &ch.data {
            ChannelData::U64(v) => Ok(Some(v)),
            other => Err(StoredError::Channel {
                file: self.origin.clone(),
                name: CHANNEL_PARTITION,
                what: format!("is {}; expected u64", other.type_name()),
            }),
        }
    }
}

impl ValueSource for ValueFile {
    #[inline]
    fn value(&self, mode: usize, s: &[f64]) -> f64 {
        ValueFile::value(self, mode, s)
    }
}
