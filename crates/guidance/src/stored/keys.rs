//! The solver-metadata keys and channel names of a `.vf`, and the text of
//! the values that are not plain numbers (termination, infinity rule).

use dp::{InfinityRule, Termination};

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
/// Solver-metadata key: the coasting rule ([`CoastRule::to_metadata`](crate::CoastRule::to_metadata)).
pub const META_COAST: &str = "coast";
/// Solver-metadata key: how the DP formed a move's total ([`crate::ma::Reads`]:
/// `causal`; absent means `blend`).
pub const META_READS: &str = "reads";
/// Solver-metadata key: what entering the goal set cost in the DP ([`crate::ma::Arrival`]:
/// `pose`; absent means `set`).
pub const META_ARRIVAL: &str = "arrival";
/// Solver-metadata key: the kinematics (`line`, `vertical-plane`, `horizontal-plane`).
pub const META_KINEMATICS: &str = "kinematics";
/// Solver-metadata key: the precision the table was stored at (`f32`, `f64`).
pub const META_PRECISION: &str = "precision";
/// Solver-metadata key: the spec file solved, as given.
pub const META_SPEC_FILE: &str = "spec_file";
/// Solver-metadata key: the grid file solved on, as given.
pub const META_GRID_FILE: &str = "grid_file";
/// Solver-metadata key: the canonical spec text ([`to_spec_toml`](automaton::to_spec_toml)) of the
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
