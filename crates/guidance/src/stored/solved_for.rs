//! The writer's half of the contract: [`SolvedFor`] (the problem a table was
//! solved for), [`SolveRecord`] (how the solve went), the metadata and
//! channels written beside a table, and checkpoint files.

use automaton::{to_spec_toml, Automaton, Kinematics, TrimId};
use dp::{InfinityRule, Termination};
use grid::storage::{ChannelData, NamedChannel, Precision, VfFile, VfMetadata};
use grid::Grid;

use super::keys::*;
use crate::ma::{Arrival, CoastRule, Goal, MaProblem, Reads};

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
    /// How the DP formed a move's total ([`Reads`]; recorded only when causal).
    pub reads: Reads,
    /// What entering the goal set cost in the DP ([`Arrival`]; recorded only when `pose`).
    pub arrival: Arrival,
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
            .with_reads(self.reads)
            .with_arrival(self.arrival)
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
    if solved.reads != Reads::Blend {
        // written only when not the default, so files of blend solves keep their bytes
        solver.push(kv(META_READS, solved.reads.as_str().into()));
    }
    if solved.arrival != Arrival::Set {
        solver.push(kv(META_ARRIVAL, solved.arrival.as_str().into()));
    }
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
