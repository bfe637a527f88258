//! The `.vf` contract: what a value-function file records about the problem
//! it was solved for, and the one way to read its values.
//!
//! `grid::storage` is the container (header, checksum, table, free-form
//! metadata, channels). This module gives the free-form parts their meaning,
//! for `vfguide solve` (the writer), `vfguide plan`, `query`, `coord`,
//! `plot`, `inspect`, xtask and library users alike:
//!
//! * the solver-metadata keys (`META_*`) and channel names (`CHANNEL_*`);
//! * [`SolvedFor`], the problem a table was solved for (automaton, goal trim
//!   and tolerances, coasting rule, infinity rule), written with
//!   [`metadata`] and read back with [`ValueFile::solved_for`], which names
//!   the file, the key and what would be valid when something is wrong;
//!   [`SolvedFor::problem`] rebuilds the [`MaProblem`];
//! * [`ValueFile`], a read `.vf` whose values are always read with the
//!   infinity rule its DP used ([`ValueFile::reader`], [`ValueFile::view`]):
//!   reading a renormalised table strictly would show holes the guidance law
//!   does not see.
//!
//! The keys and values are those `vfguide solve` has always written
//! (`docs/FORMATS.md`, "Value-function files written by `vfguide solve`"), so
//! files written before this module existed read the same.

use automaton::{parse_spec, to_spec_toml, Automaton, Kinematics, SpecError, TrimId};
use dp::{InfinityRule, Termination};
use grid::storage::{ChannelData, NamedChannel, Precision, VfFile, VfMetadata};
use grid::{Grid, ValueTable};

use crate::law::{Reader, ValueSource};
use crate::ma::{CoastRule, Goal, MaProblem};
use crate::view::{ModeMap, ValueView};

/// Solver-metadata key: a one-line description of the solver.
pub const META_SOLVER: &str = "solver";
/// Solver-metadata key: the convergence tolerance (`1e-9`).
pub const META_TOLERANCE: &str = "tolerance";
/// Solver-metadata key: the iteration cap.
pub const META_MAX_ITERATIONS: &str = "max_iterations";
/// Solver-metadata key: the infinity rule of the DP (`Strict` or
/// `Renormalize { min_weight: W }`), the rule every read applies.
pub const META_INFINITY_RULE: &str = "infinity_rule";
/// Solver-metadata key: sweeps done.
pub const META_ITERATIONS: &str = "iterations";
/// Solver-metadata key: residual of the last sweep.
pub const META_RESIDUAL: &str = "residual";
/// Solver-metadata key: why the solve stopped (`converged`, `max-iterations`).
pub const META_TERMINATION: &str = "termination";
/// Solver-metadata key: wall time of the solve, s.
pub const META_WALL_S: &str = "wall_s";
/// Solver-metadata key: the goal trim id.
pub const META_GOAL: &str = "goal_trim";
/// Solver-metadata key: the goal position tolerance, ft.
pub const META_GOAL_TOL: &str = "goal_tolerance_ft";
/// Solver-metadata key: the goal heading tolerance, deg.
pub const META_HEADING_TOL: &str = "heading_tolerance_deg";
/// Solver-metadata key: the coasting rule ([`CoastRule::to_metadata`]).
pub const META_COAST: &str = "coast";
/// Solver-metadata key: the kinematics (`line`, `vertical-plane`, `horizontal-plane`).
pub const META_KINEMATICS: &str = "kinematics";
/// Solver-metadata key: the precision the table was stored at (`f32`, `f64`).
pub const META_PRECISION: &str = "precision";
/// Solver-metadata key: the spec file solved, as given.
pub const META_SPEC_FILE: &str = "spec_file";
/// Solver-metadata key: the grid file solved on, as given.
pub const META_GRID_FILE: &str = "grid_file";
/// Solver-metadata key: the canonical spec text ([`to_spec_toml`]) of the
/// automaton solved, so a `.vf` carries its automaton.
pub const META_SPEC: &str = "automaton_spec";

/// Channel of the partition function: `U64` per (mode, node), bit `m` set
/// when the optimal policy from that node relies on table mode `m`; omitted
/// above 64 trims.
pub const CHANNEL_PARTITION: &str = "partition";
/// Channel of the optimal policy: `U32` per (mode, node), the label of the
/// minimising action (`0` coast, `k + 1` maneuver `k`, `dp::NO_ACTION` none).
pub const CHANNEL_POLICY: &str = "policy";

/// Solver-metadata key of a checkpoint file (`vfguide solve --checkpoint`):
/// the iterations done when it was taken. A checkpoint is a `.vf` at f64
/// with the policy and [`CHANNEL_SOLVER_STATE`] channels; its values are an
/// upper bound of the fixed point, readable like any table.
pub const META_CHECKPOINT: &str = "checkpoint_iterations";
/// Channel of a checkpoint: `U32` per (mode, node), state private to the
/// solver that took it ([`dp::Checkpoint::aux`]; empty for the generic solver).
pub const CHANNEL_SOLVER_STATE: &str = "solver_state";

/// The `.vf` of checkpoint `cp` of the solve of `solved` on `grid`
/// (metadata as [`metadata`], with [`META_CHECKPOINT`]); store it at f64 so
/// that the solve resumes bit for bit.
///
/// # Errors
/// When the values do not fit the grid and automaton.
pub fn checkpoint_file(
    solved: &SolvedFor,
    record: &SolveRecord,
    grid: &Grid,
    cp: &dp::Checkpoint,
) -> Result<VfFile, grid::GridError> {
    let table = grid::ValueTable::new(grid.clone(), solved.automaton.n_trims(), cp.values.clone())?;
    let mut metadata = metadata(solved, record);
    metadata.solver.push((META_CHECKPOINT.into(), cp.iterations.to_string()));
    let mut extra = vec![NamedChannel { name: CHANNEL_POLICY.into(), data: ChannelData::U32(cp.policy.clone()) }];
    if !cp.aux.is_empty() {
        extra.push(NamedChannel { name: CHANNEL_SOLVER_STATE.into(), data: ChannelData::U32(cp.aux.clone()) });
    }
    Ok(VfFile { metadata, table, extra })
}

/// Why a `.vf` does not describe the problem it was solved for. Every
/// variant names the file (as the caller named it) and the key or channel.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StoredError {
    /// A key is not recorded.
    #[error(
        "{file}: the solver metadata has no `{key}` ({what}); the file was not written by `vfguide solve` \
         (or guidance::stored::metadata)"
    )]
    Missing {
        /// The file.
        file: String,
        /// The key.
        key: &'static str,
        /// What the key holds.
        what: &'static str,
    },
    /// A key holds something that is not valid.
    #[error("{file}: solver metadata `{key}` = {value:?} is not valid; expected {expected}")]
    Invalid {
        /// The file.
        file: String,
        /// The key.
        key: &'static str,
        /// The value found.
        value: String,
        /// What would be valid.
        expected: String,
    },
    /// The embedded spec does not parse.
    #[error("{file}: invalid embedded automaton spec (solver metadata `{META_SPEC}`): {source}")]
    Spec {
        /// The file.
        file: String,
        /// The spec error (its origin is `FILE (embedded spec)`).
        #[source]
        source: Box<SpecError>,
    },
    /// The recorded description does not fit the table or the automaton.
    #[error("{file}: {what}")]
    Mismatch {
        /// The file.
        file: String,
        /// What does not fit, and with what.
        what: String,
    },
    /// A channel has the wrong type or size.
    #[error("{file}: channel `{name}` {what}")]
    Channel {
        /// The file.
        file: String,
        /// The channel.
        name: &'static str,
        /// What is wrong and what would be valid.
        what: String,
    },
}

/// The problem a value function was solved for, as its `.vf` records it:
/// everything [`MaProblem::new`] needs besides the grid (which is the
/// table's), and the rule its values are read with.
#[derive(Debug, Clone, PartialEq)]
pub struct SolvedFor {
    /// The automaton solved (table mode `m` is its trim `m`).
    pub automaton: Automaton,
    /// Index (in `automaton`) of the goal trim.
    pub goal_trim: usize,
    /// The goal position tolerance, ft (0: the node at the origin only).
    pub position_tolerance_ft: f64,
    /// The goal heading tolerance, deg (horizontal plane).
    pub heading_tolerance_deg: f64,
    /// How long a coasting action of the DP lasts.
    pub coast: CoastRule,
    /// How the DP read cells with unreached corners.
    pub infinity: InfinityRule,
}

impl SolvedFor {
    /// The kinematics of the automaton.
    pub fn kinematics(&self) -> Kinematics {
        self.automaton.kinematics()
    }

    /// Id of the goal trim.
    ///
    /// # Panics
    /// If `goal_trim` is not a trim index of `automaton`.
    pub fn goal_trim_id(&self) -> TrimId {
        self.automaton.trims()[self.goal_trim].id
    }

    /// The goal set (trim indices of `automaton`).
    pub fn goal(&self) -> Goal {
        Goal {
            trims: vec![self.goal_trim],
            position_tolerance: self.position_tolerance_ft,
            heading_tolerance_deg: self.heading_tolerance_deg,
        }
    }

    /// The DP problem on `grid` (the table's grid for a read file): the same
    /// problem `vfguide solve` built.
    pub fn problem<'a>(&'a self, grid: &'a Grid) -> MaProblem<'a> {
        MaProblem::new(&self.automaton, grid, self.goal(), self.coast, self.position_tolerance_ft)
    }
}

/// How one solve went, recorded next to [`SolvedFor`].
#[derive(Debug, Clone, PartialEq)]
pub struct SolveRecord {
    /// One-line description of the solver.
    pub solver: String,
    /// Convergence tolerance.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Sweeps done.
    pub iterations: usize,
    /// Residual of the last sweep.
    pub residual: f64,
    /// Why it stopped.
    pub termination: Termination,
    /// Wall time of the solve, s.
    pub wall_s: f64,
    /// Precision the table is stored at.
    pub precision: Precision,
    /// The spec file, as given (empty: not recorded).
    pub spec_file: String,
    /// The grid file, as given (empty: not recorded).
    pub grid_file: String,
    /// Tool and version writing the file (`vfguide 0.1.0`).
    pub created_by: String,
}

/// The name of a termination in the metadata.
pub fn termination_name(t: Termination) -> &'static str {
    match t {
        Termination::Converged => "converged",
        Termination::MaxIterations => "max-iterations",
        Termination::Cancelled => "cancelled",
    }
}

/// The metadata text of an infinity rule: `Strict` or
/// `Renormalize { min_weight: W }` (the `Debug` form, which is what
/// `vfguide solve` has always written).
pub fn infinity_rule_text(rule: InfinityRule) -> String {
    match rule {
        InfinityRule::Strict => "Strict".into(),
        InfinityRule::Renormalize { min_weight } => format!("Renormalize {{ min_weight: {min_weight:?} }}"),
    }
}

/// Parse [`infinity_rule_text`]; `None` for anything else, or a weight
/// outside `(0, 1]`.
pub fn parse_infinity_rule(text: &str) -> Option<InfinityRule> {
    let text = text.trim();
    if text == "Strict" {
        return Some(InfinityRule::Strict);
    }
    let inner = text.strip_prefix("Renormalize")?.trim().strip_prefix('{')?.strip_suffix('}')?;
    let w: f64 = inner.trim().strip_prefix("min_weight")?.trim().strip_prefix(':')?.trim().parse().ok()?;
    (w > 0.0 && w <= 1.0).then_some(InfinityRule::Renormalize { min_weight: w })
}

/// Units recorded for an automaton's value function: per state component
/// (`x ft`; `dx ft, dz ft`; `x ft, y ft, psi deg`), `cost` (`s` when every
/// cost is time, else `cost`), and `length ft`, `time s`, `angle deg`.
pub fn units(a: &Automaton) -> Vec<(String, String)> {
    let pair = |k: &str, v: &str| (k.to_string(), v.to_string());
    let mut u: Vec<(String, String)> = match a.kinematics() {
        Kinematics::Line => vec![pair("x", "ft")],
        Kinematics::VerticalPlane => vec![pair("dx", "ft"), pair("dz", "ft")],
        Kinematics::HorizontalPlane => vec![pair("x", "ft"), pair("y", "ft"), pair("psi", "deg")],
    };
    let min_time =
        a.trims().iter().all(|t| t.coast_cost_rate == 1.0) && a.maneuvers().iter().all(|m| m.cost == m.duration_s);
    u.push(pair("cost", if min_time { "s" } else { "cost" }));
    u.extend([pair("length", "ft"), pair("time", "s"), pair("angle", "deg")]);
    u
}

/// The metadata of a `.vf` holding a table solved for `solved`: automaton
/// name, fingerprint, trim ids, units, and the solver keys in the order
/// `vfguide solve` writes them (so files stay byte-identical).
///
/// # Panics
/// If `solved.goal_trim` is not a trim index of the automaton.
pub fn metadata(solved: &SolvedFor, record: &SolveRecord) -> VfMetadata {
    let a = &solved.automaton;
    let kv = |k: &str, v: String| (k.to_string(), v);
    let mut solver = vec![
        kv(META_SOLVER, record.solver.clone()),
        kv(META_TOLERANCE, format!("{:e}", record.tolerance)),
        kv(META_MAX_ITERATIONS, record.max_iterations.to_string()),
        kv(META_INFINITY_RULE, infinity_rule_text(solved.infinity)),
        kv(META_ITERATIONS, record.iterations.to_string()),
        kv(META_RESIDUAL, format!("{:e}", record.residual)),
        kv(META_TERMINATION, termination_name(record.termination).into()),
        kv(META_WALL_S, format!("{:.3}", record.wall_s)),
        kv(META_GOAL, solved.goal_trim_id().to_string()),
        kv(META_GOAL_TOL, solved.position_tolerance_ft.to_string()),
        kv(META_HEADING_TOL, solved.heading_tolerance_deg.to_string()),
        kv(META_COAST, solved.coast.to_metadata()),
        kv(META_KINEMATICS, a.kinematics().as_str().into()),
        kv(META_PRECISION, format!("{:?}", record.precision).to_lowercase()),
    ];
    if !record.spec_file.is_empty() {
        solver.push(kv(META_SPEC_FILE, record.spec_file.clone()));
    }
    if !record.grid_file.is_empty() {
        solver.push(kv(META_GRID_FILE, record.grid_file.clone()));
    }
    solver.push(kv(META_SPEC, to_spec_toml(a)));
    VfMetadata {
        automaton_name: a.name().into(),
        automaton_fingerprint: a.fingerprint(),
        mode_ids: a.trims().iter().map(|t| t.id).collect(),
        units: units(a),
        solver,
        created_by: record.created_by.clone(),
    }
}

/// The channels `vfguide solve` stores beside a solved table: the partition
/// function ([`CHANNEL_PARTITION`], `crate::partition::trim_usage`; only up to
/// 64 trims) and the policy ([`CHANNEL_POLICY`]), in that order; and a note
/// for each channel left out (why). `problem` is the problem `solution` solved.
pub fn solution_channels(problem: &MaProblem<'_>, solution: &dp::Solution) -> (Vec<NamedChannel>, Vec<String>) {
    let nt = problem.automaton().n_trims();
    let mut channels = Vec::new();
    let mut notes = Vec::new();
    if nt <= 64 {
        let usage = crate::partition::trim_usage(problem, solution);
        channels.push(NamedChannel { name: CHANNEL_PARTITION.into(), data: ChannelData::U64(usage.raw().to_vec()) });
    } else {
        notes.push(format!("no partition channel: {nt} trims exceed the 64 bits of the channel"));
    }
    channels.push(NamedChannel { name: CHANNEL_POLICY.into(), data: ChannelData::U32(solution.policy.clone()) });
    (channels, notes)
}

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
        Ok(SolvedFor { automaton, goal_trim, position_tolerance_ft, heading_tolerance_deg, coast, infinity: self.rule })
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
        let solution = dp::Solution {
            values: self.file.table.clone(),
            policy: policy.to_vec(),
            iterations: 0,
            residual: 0.0,
            termination: Termination::Converged,
            wall: std::time::Duration::ZERO,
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

#[cfg(test)]
mod tests {
    use super::*;
    use automaton::{ManeuverModel, Trim};
    use grid::storage::{decode, encode, NamedChannel};
    use grid::Axis;

    fn line() -> Automaton {
        let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
        Automaton::fully_connected("line", Kinematics::Line, model, vec![Trim::new(4, -1.0), Trim::new(7, 1.0)])
            .unwrap()
    }

    fn solved() -> SolvedFor {
        SolvedFor {
            automaton: line(),
            goal_trim: 1,
            position_tolerance_ft: 0.25,
            heading_tolerance_deg: 0.0,
            coast: CoastRule::ToNextNode,
            infinity: InfinityRule::Renormalize { min_weight: 1e-6 },
        }
    }

    fn record() -> SolveRecord {
        SolveRecord {
            solver: "value iteration".into(),
            tolerance: 1e-9,
            max_iterations: 100,
            iterations: 12,
            residual: 0.0,
            termination: Termination::Converged,
            wall_s: 0.0123,
            precision: Precision::F64,
            spec_file: "line.toml".into(),
            grid_file: "grid.toml".into(),
            created_by: "test".into(),
        }
    }

    /// Two trims on `[0, 2]` (3 nodes); node 2 of each unreached.
    fn file(s: &SolvedFor) -> VfFile {
        let grid = Grid::new(vec![Axis::uniform(0.0, 2.0, 3).unwrap()]).unwrap();
        let inf = f64::INFINITY;
        let table = ValueTable::new(grid, 2, vec![1.0, 2.0, inf, 3.0, 4.0, inf]).unwrap();
        VfFile { metadata: metadata(s, &record()), table, extra: Vec::new() }
    }

    fn with(vf: &VfFile, key: &str, value: Option<&str>) -> VfFile {
        let mut vf = vf.clone();
        vf.metadata.solver.retain(|(k, _)| k != key);
        if let Some(v) = value {
            vf.metadata.solver.push((key.into(), v.into()));
        }
        vf
    }

    #[test]
    fn written_metadata_reads_back_as_the_same_problem() {
        let s = solved();
        let bytes = encode(&file(&s), Precision::F64);
        let vf = ValueFile::new(decode(&bytes).unwrap(), "x.vf").unwrap();
        assert_eq!(vf.solved_for().unwrap(), s);
        assert_eq!(vf.rule(), s.infinity);
        let p = s.problem(vf.table().grid());
        assert_eq!(dp::HybridProblem::n_modes(&p), 2);
        assert_eq!(dp::HybridProblem::terminal(&p, 1, &[0.25]), Some(0.0));
        assert_eq!(s.goal().trims, vec![1]);
        assert_eq!(s.goal_trim_id(), 7);
    }

    #[test]
    fn the_keys_and_values_are_those_vfguide_solve_writes() {
        let md = metadata(&solved(), &record());
        let keys: Vec<&str> = md.solver.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "solver",
                "tolerance",
                "max_iterations",
                "infinity_rule",
                "iterations",
                "residual",
                "termination",
                "wall_s",
                "goal_trim",
                "goal_tolerance_ft",
                "heading_tolerance_deg",
                "coast",
                "kinematics",
                "precision",
                "spec_file",
                "grid_file",
                "automaton_spec"
            ]
        );
        let get = |k| md.solver_setting(k).unwrap();
        assert_eq!(get(META_TOLERANCE), "1e-9");
        assert_eq!(get(META_INFINITY_RULE), "Renormalize { min_weight: 1e-6 }");
        assert_eq!(get(META_WALL_S), "0.012");
        assert_eq!(get(META_GOAL), "7");
        assert_eq!(get(META_GOAL_TOL), "0.25");
        assert_eq!(get(META_COAST), "to-next-node");
        assert_eq!(get(META_KINEMATICS), "line");
        assert_eq!(get(META_PRECISION), "f64");
        assert_eq!(md.mode_ids, vec![4, 7]);
        assert_eq!(md.unit("cost"), Some("s"));
    }

    #[test]
    fn infinity_rules_round_trip_in_the_debug_form() {
        for rule in [
            InfinityRule::Strict,
            InfinityRule::Renormalize { min_weight: 1e-6 },
            InfinityRule::Renormalize { min_weight: 0.25 },
            InfinityRule::Renormalize { min_weight: 1.0 },
        ] {
            // byte-compatible with files written as format!("{:?}", rule)
            assert_eq!(infinity_rule_text(rule), format!("{rule:?}"));
            assert_eq!(parse_infinity_rule(&infinity_rule_text(rule)), Some(rule));
        }
        for bad in ["strict", "Renormalize", "Renormalize { min_weight: 0 }", "Renormalize { min_weight: 2 }", ""] {
            assert_eq!(parse_infinity_rule(bad), None, "{bad}");
        }
    }

    #[test]
    fn every_reader_applies_the_stored_rule() {
        let vf = ValueFile::new(file(&solved()), "x.vf").unwrap();
        let map = ModeMap::identity(2);
        let view = vf.view(&map);
        // between a reached node (2 s) and an unreached one: renormalised
        for (m, want) in [(0, 2.0), (1, 4.0)] {
            assert_eq!(vf.value(m, &[1.5]), want);
            assert_eq!(vf.reader().value(m, &[1.5]), want);
            assert_eq!(ValueSource::value(&view, m, &[1.5]), want);
            assert_eq!(ValueSource::value(&vf, m, &[1.5]), want);
        }
        // a strict file reads strictly; one without a rule too
        let strict = ValueFile::new(with(vf.file(), META_INFINITY_RULE, Some("Strict")), "s.vf").unwrap();
        assert_eq!(strict.reader().value(0, &[1.5]), f64::INFINITY);
        let bare = ValueFile::new(VfFile::new(vf.table().clone()), "bare.vf").unwrap();
        assert_eq!(bare.rule(), InfinityRule::Strict);
    }

    #[test]
    fn errors_name_the_file_the_key_and_what_is_valid() {
        let vf = file(&solved());
        let e = ValueFile::new(with(&vf, META_INFINITY_RULE, Some("Sometimes")), "bad.vf").unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("bad.vf: solver metadata `infinity_rule` = \"Sometimes\""), "{msg}");
        assert!(msg.contains("`Strict` or `Renormalize"), "{msg}");

        let read = |f: VfFile| ValueFile::new(f, "f.vf").unwrap().solved_for().unwrap_err().to_string();
        let msg = read(with(&vf, META_COAST, Some("fixed:-1")));
        assert!(msg.contains("`coast` = \"fixed:-1\"") && msg.contains("`to-next-node`, `fixed:<s>`"), "{msg}");
        let msg = read(with(&vf, META_GOAL, None));
        assert!(msg.starts_with("f.vf: the solver metadata has no `goal_trim`"), "{msg}");
        let msg = read(with(&vf, META_GOAL, Some("9")));
        assert!(msg.contains("trim 9, which automaton `line` does not have"), "{msg}");
        let msg = read(with(&vf, META_GOAL_TOL, Some("-1")));
        assert!(msg.contains("`goal_tolerance_ft` = \"-1\"") && msg.contains(">= 0 ft"), "{msg}");
        let msg = read(with(&vf, META_KINEMATICS, Some("horizontal-plane")));
        assert!(msg.contains("`kinematics` is horizontal-plane, but automaton `line` has line"), "{msg}");
        let msg = read(with(&vf, META_KINEMATICS, Some("sideways")));
        assert!(msg.contains("expected line, vertical-plane, horizontal-plane"), "{msg}");
        let msg = read(with(&vf, META_SPEC, Some("format = 1")));
        assert!(
            msg.starts_with("f.vf: invalid embedded automaton spec") && msg.contains("f.vf (embedded spec)"),
            "{msg}"
        );
        let msg = read(with(&vf, META_SPEC, None));
        assert!(msg.contains("no `automaton_spec`"), "{msg}");
        let mut other = vf.clone();
        other.metadata.automaton_fingerprint = "0123456789abcdef".into();
        let msg = read(other);
        assert!(msg.contains("(fingerprint 0123456789abcdef), not `line`"), "{msg}");
    }

    #[test]
    fn channels_are_checked_by_type_and_size() {
        let mut f = file(&solved());
        let vf = ValueFile::new(f.clone(), "c.vf").unwrap();
        assert_eq!(vf.policy().unwrap(), None);
        assert_eq!(vf.partition().unwrap(), None);
        f.extra.push(NamedChannel { name: CHANNEL_POLICY.into(), data: ChannelData::U64(vec![0; 6]) });
        f.extra.push(NamedChannel { name: CHANNEL_PARTITION.into(), data: ChannelData::U64(vec![1; 3]) });
        let vf = ValueFile::new(f.clone(), "c.vf").unwrap();
        assert!(vf.policy().unwrap_err().to_string().contains("c.vf: channel `policy` is u64; expected u32"));
        assert_eq!(vf.partition().unwrap(), Some(&[1u64, 1, 1][..]));
        f.extra[0].data = ChannelData::U32(vec![0; 3]);
        let vf = ValueFile::new(f.clone(), "c.vf").unwrap();
        assert!(vf.policy().unwrap_err().to_string().contains("has 3 entries; expected one per (mode, node), 6"));
        f.extra[0].data = ChannelData::U32(vec![5; 6]);
        assert_eq!(ValueFile::new(f, "c.vf").unwrap().policy().unwrap(), Some(&[5u32; 6][..]));
    }
}
