//! Generic value iteration over a hybrid state space `mode x grid`
//! (thesis Eq. 2.1), solved semi-Lagrangian: the value after an action is
//! read from the grid by multilinear interpolation.
//!
//! A problem says what it offers through [`HybridProblem`]: the modes, the
//! grid, the goal (terminal cost), which nodes are admissible, and the actions
//! from a state (cost, next mode, next continuous state). [`Solver`] owns the
//! loop: it starts from `J = inf` off the goal, sweeps until the largest
//! change falls below a tolerance (or an iteration cap, or an observer asks it
//! to stop) and returns a [`Solution`] with the value table, the policy and a
//! [`Termination`] reason. `J = inf` marks states from which the goal cannot
//! be reached inside the domain; the solver never produces `NaN`.
//!
//! Sweeps are block-Jacobi across modes (modes in parallel with rayon) and
//! Gauss-Seidel inside a mode, in an order the problem may suggest
//! ([`HybridProblem::sweep_key`]): ordering nodes downstream-first along the
//! coasting flow lets one sweep carry the value along a whole trim line.
//! Problems with instantaneous mode switches ([`HybridProblem::switches`],
//! e.g. the zero-time trim switches of a lateral maneuver automaton) are
//! swept node by node over all modes instead, with the switches applied as a
//! closure at each node, so that a chain or a zero-cost cycle of switches
//! costs no sweeps.
//!
//! The crate knows nothing of automata, aircraft or files; progress goes to an
//! [`Observer`], never to the terminal.
//!
//! # Modules
//!
//! The public items are re-exported here; the modules split the crate by
//! concern:
//!
//! - `problem`: [`HybridProblem`], the actions it emits ([`Action`],
//!   [`Shift`], [`Switch`]), [`NO_ACTION`], [`TIE`] and [`WithoutShifts`];
//! - `settings`: [`SolverSettings`], [`InfinityRule`], [`DpError`];
//! - `observe`: [`Observer`], [`Progress`], [`Silent`];
//! - `solver`: [`Solver`] and its loop, [`Solution`], [`Termination`];
//! - `order`: sweep orders (sweep keys, fast-sweeping axis orders);
//! - `store`: where a sweep reads and writes values (block-Jacobi or in
//!   place) and interpolation under an [`InfinityRule`];
//! - `bellman`: the generic Bellman update and the Gauss-Seidel sweep of
//!   one mode;
//! - `shift`: the translation fast path of [`HybridProblem::shifts`];
//! - `rows`: that fast path a grid row at a time on two axes;
//! - `causal`: the causal row schedule across modes, one sweep to the fixed
//!   point when every action moves downstream along axis 0;
//! - `switch`: the node-by-node sweep with the switch closure of
//!   [`HybridProblem::switches`];
//! - `evaluate`: the policy evaluation sweeps between Bellman sweeps;
//! - [`usage`]: which actions the optimal policy relies on from each node;
//! - `work`: the work of one sweep ([`work_per_sweep`]), for throughput figures.
#![warn(missing_docs)]

mod bellman;
mod causal;
mod evaluate;
mod observe;
mod order;
mod problem;
mod rows;
mod settings;
mod shift;
mod solver;
mod store;
mod switch;
pub mod usage;
mod work;

pub use observe::{Checkpoint, Observer, Progress, Silent};
pub use problem::{Action, HybridProblem, Shift, Switch, WithoutShifts, NO_ACTION, TIE};
pub use settings::{DpError, InfinityRule, SolverSettings};
pub use solver::{Solution, Solver, Termination};
pub use work::{work_per_sweep, Work};
