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
#![warn(missing_docs)]

use std::ops::ControlFlow;
use std::time::{Duration, Instant};

use grid::{Grid, ValueTable, MAX_DIMS};
use rayon::prelude::*;

pub mod usage;

/// Label of "no action": the node is a goal node or unreachable.
pub const NO_ACTION: u32 = u32::MAX;

/// Two action values closer than this (units of cost) are a tie for the
/// policy: the action emitted first is kept.
pub const TIE: f64 = 1e-9;

/// One action available from a hybrid state, as emitted by
/// [`HybridProblem::actions`].
#[derive(Debug, Clone, Copy)]
pub struct Action<'a> {
    /// Problem-defined label (e.g. a primitive index), stored in the policy.
    pub label: u32,
    /// Cost of taking the action (finite, >= 0).
    pub cost: f64,
    /// Time the action takes, s (the solver ignores it; simulation uses it).
    pub duration: f64,
    /// Mode after the action.
    pub to_mode: usize,
    /// Continuous state after the action.
    pub to_state: &'a [f64],
}

/// An action that translates the continuous state by a fixed vector, the
/// same from every grid node of a mode: see [`HybridProblem::shifts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shift {
    /// Problem-defined label, as [`Action::label`].
    pub label: u32,
    /// Cost of the action (finite, >= 0).
    pub cost: f64,
    /// Time the action takes, s (the solver ignores it).
    pub duration: f64,
    /// Mode after the action.
    pub to_mode: usize,
    /// Translation of the continuous state: the successor of `s` is
    /// `s + delta` (first `dim` entries; the others are ignored).
    pub delta: [f64; MAX_DIMS],
}

/// An instantaneous mode switch: from every state of its mode, go to
/// `to_mode` at the *same* continuous state, in zero time, for `cost`
/// (a maneuver of zero duration, displacement and heading change); see
/// [`HybridProblem::switches`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Switch {
    /// Problem-defined label, as [`Action::label`]; it identifies the
    /// switch among the actions [`HybridProblem::actions`] emits.
    pub label: u32,
    /// Cost of the switch (finite, >= 0).
    pub cost: f64,
    /// Mode after the switch.
    pub to_mode: usize,
}

/// A deterministic optimal-control problem over `mode x grid`.
pub trait HybridProblem: Sync {
    /// Number of discrete modes (trims).
    fn n_modes(&self) -> usize;

    /// The grid every mode's values live on.
    fn grid(&self) -> &Grid;

    /// Terminal cost if `(mode, state)` is in the goal set, `None` otherwise.
    /// It is applied both to grid nodes and to the states actions lead to,
    /// so a goal region smaller than a cell is still hit exactly.
    fn terminal(&self, mode: usize, state: &[f64]) -> Option<f64>;

    /// Whether the state is admissible (inside the state constraints);
    /// inadmissible states have `J = inf`. Defaults to true.
    fn admissible(&self, _mode: usize, _state: &[f64]) -> bool {
        true
    }

    /// Call `emit` once for every action available from `(mode, state)`.
    fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, state: &[f64], emit: F);

    /// Optional ordering hint for the Gauss-Seidel sweep of `mode`: nodes with
    /// larger keys are updated first. Return the coordinate along the
    /// coasting direction (downstream first). `None` means natural order,
    /// alternating direction every iteration.
    fn sweep_key(&self, _mode: usize, _state: &[f64]) -> Option<f64> {
        None
    }

    /// The actions of `mode` as translations, for the solver's fast path.
    /// Defaults to `None` (the solver calls [`HybridProblem::actions`]).
    ///
    /// Contract when `Some(shifts)`: from every grid node `s` of `mode`,
    /// [`HybridProblem::actions`] emits exactly these actions, in this
    /// order, with successor `s + delta` (an action whose successor leaves
    /// the domain may be left out, its value is infinite either way), and
    /// [`HybridProblem::terminal`]`(to_mode, s + delta)` is `Some` only when
    /// `s + delta` is a goal grid node, so that reading the node value (which
    /// holds the terminal cost) is the same as applying the terminal cost.
    ///
    /// When every axis of the grid is uniform and non-periodic, the solver
    /// then turns each shift once into an index offset and interpolation
    /// weights ([`grid::Axis::uniform_shift`]) and evaluates its Bellman
    /// updates by index arithmetic, with the same prune, tie rule,
    /// [`InfinityRule`] and cost check as the generic path; values agree
    /// with the generic path up to rounding. [`bellman_min`] always uses
    /// `actions`.
    fn shifts(&self, _mode: usize) -> Option<Vec<Shift>> {
        None
    }

    /// The instantaneous switches out of `mode`. Defaults to none.
    ///
    /// Contract: from every state `s` of `mode`, each switch leads to
    /// `(to_mode, s)` for its cost, and its label differs from the labels of
    /// the mode's other actions. [`HybridProblem::actions`] may emit the
    /// switches too (a one-step look-up such as [`bellman_min`] needs them);
    /// the solver skips emitted actions that carry a switch label of the
    /// mode and applies the switches itself, as a closure at each node:
    /// `J(q, s) = min over q' of d(q, q') + C(q', s)`, where `C` is the
    /// minimum over the other actions and `d` the least total cost of a chain
    /// of switches from `q` to `q'` (`d(q, q) = 0`). A chain of switches then
    /// costs no sweeps, and a cycle of zero-cost switches is never iterated
    /// (in value iteration such a cycle also keeps stale values alive: with
    /// [`InfinityRule::Renormalize`] a value may have to rise as more of a
    /// stencil is reached, and two modes that each switch to the other hold
    /// each other's old value). Likewise an action whose successor state is
    /// terminal in a mode its target mode reaches by switches scores that
    /// terminal cost plus `d`: the goal is reached by switching there.
    ///
    /// When any mode has switches, the solver sweeps node by node over all
    /// modes (Gauss-Seidel, one core, fast-sweeping orders in 2-D and up;
    /// [`SolverSettings::parallel`] and [`HybridProblem::shifts`] are not
    /// used), so that the closure reads the values of this sweep.
    fn switches(&self, _mode: usize) -> Vec<Switch> {
        Vec::new()
    }
}

/// How the value after an action is read when its interpolation stencil
/// touches unreached (infinite) nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InfinityRule {
    /// Any infinite node with non-zero weight makes the value infinite
    /// (conservative; right when actions move at least a cell, as coasting
    /// node to node does).
    Strict,
    /// Interpolate over the finite nodes only, renormalising their weights,
    /// when they carry at least `min_weight` of the weight
    /// ([`grid::Grid::interpolate_finite`]); needed when one action moves
    /// less than a cell and the goal is smaller than a cell.
    Renormalize {
        /// Least total weight of finite nodes, in (0, 1].
        min_weight: f64,
    },
}

/// Solver settings, validated by [`SolverSettings::check`].
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSettings {
    /// Stop when the largest change of a finite value in one sweep is below
    /// this (units of cost) and no value changed finiteness.
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// `true`: block-Jacobi across modes, modes swept in parallel (rayon);
    /// `false`: Gauss-Seidel across modes, sequential and in place (fewer
    /// sweeps, one core). Problems with switches
    /// ([`HybridProblem::switches`]) are always swept node by node, in place.
    pub parallel: bool,
    /// How unreached nodes enter interpolation.
    pub infinity: InfinityRule,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self { tolerance: 1e-9, max_iterations: 10_000, parallel: true, infinity: InfinityRule::Strict }
    }
}

/// Invalid solver settings or problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DpError {
    /// Tolerance must be finite and > 0.
    #[error("tolerance must be a finite number > 0, got {0}")]
    BadTolerance(f64),
    /// The iteration cap must be >= 1.
    #[error("max_iterations must be at least 1")]
    NoIterations,
    /// The renormalisation weight must be in (0, 1].
    #[error("InfinityRule::Renormalize needs 0 < min_weight <= 1, got {0}")]
    BadMinWeight(f64),
    /// The problem has no modes.
    #[error("the problem has no modes")]
    NoModes,
    /// A warm-start table does not fit the problem.
    #[error("initial table has {got_modes} modes x {got_nodes} nodes, the problem has {modes} x {nodes}")]
    InitialMismatch {
        /// Modes in the table.
        got_modes: usize,
        /// Nodes in the table.
        got_nodes: usize,
        /// Modes in the problem.
        modes: usize,
        /// Nodes in the problem.
        nodes: usize,
    },
    /// A switch has a negative or non-finite cost, or leads to no mode.
    #[error("mode {mode}: switch {label} to mode {to_mode} has cost {cost}; costs must be finite and >= 0 and the mode must exist")]
    BadSwitch {
        /// Mode the switch leaves.
        mode: usize,
        /// Switch label.
        label: u32,
        /// Mode it leads to.
        to_mode: usize,
        /// Cost reported.
        cost: f64,
    },
    /// An action reported a negative or non-finite cost.
    #[error("mode {mode}, node {node}: action {label} has cost {cost}; costs must be finite and >= 0")]
    BadCost {
        /// Mode.
        mode: usize,
        /// Node.
        node: usize,
        /// Action label.
        label: u32,
        /// Cost reported.
        cost: f64,
    },
}

impl SolverSettings {
    /// Check the settings.
    ///
    /// # Errors
    /// [`DpError::BadTolerance`] or [`DpError::NoIterations`].
    pub fn check(self) -> Result<Self, DpError> {
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return Err(DpError::BadTolerance(self.tolerance));
        }
        if self.max_iterations == 0 {
            return Err(DpError::NoIterations);
        }
        if let InfinityRule::Renormalize { min_weight } = self.infinity {
            if !(min_weight > 0.0 && min_weight <= 1.0) {
                return Err(DpError::BadMinWeight(min_weight));
            }
        }
        Ok(self)
    }
}

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The residual fell below the tolerance.
    Converged,
    /// The iteration cap was reached first.
    MaxIterations,
    /// The observer asked to stop; the table holds the last full sweep
    /// (an upper bound of the fixed point, usable to warm-start).
    Cancelled,
}

/// Progress of one sweep, handed to the [`Observer`].
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    /// Sweeps done.
    pub iteration: usize,
    /// Largest change of a finite value in this sweep (`inf` if some value
    /// became finite).
    pub residual: f64,
    /// Number of finite values.
    pub finite: usize,
    /// Total number of values.
    pub total: usize,
    /// Time since the solve started.
    pub elapsed: Duration,
}

/// Receives progress after every sweep; return `ControlFlow::Break(())` to stop.
pub trait Observer {
    /// Called after each sweep.
    fn on_sweep(&mut self, progress: &Progress) -> ControlFlow<()>;
}

/// An observer that does nothing.
pub struct Silent;

impl Observer for Silent {
    fn on_sweep(&mut self, _: &Progress) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

impl<F: FnMut(&Progress) -> ControlFlow<()>> Observer for F {
    fn on_sweep(&mut self, p: &Progress) -> ControlFlow<()> {
        self(p)
    }
}

/// Result of a solve.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The value function `J(mode, node)`.
    pub values: ValueTable,
    /// Label of the minimising action per `(mode, node)`, mode-major;
    /// [`NO_ACTION`] on goal and unreachable nodes.
    pub policy: Vec<u32>,
    /// Sweeps done.
    pub iterations: usize,
    /// Residual of the last sweep.
    pub residual: f64,
    /// Why it stopped.
    pub termination: Termination,
    /// Wall-clock time of the solve.
    pub wall: Duration,
}

/// `P` without its translation fast path: every method is forwarded except
/// [`HybridProblem::shifts`], so the solver takes the generic action path.
/// For comparing the two paths in tests and benchmarks.
#[derive(Debug, Clone)]
pub struct WithoutShifts<P>(pub P);

impl<P: HybridProblem> HybridProblem for WithoutShifts<P> {
    fn n_modes(&self) -> usize {
        self.0.n_modes()
    }
    fn grid(&self) -> &Grid {
        self.0.grid()
    }
    fn terminal(&self, mode: usize, state: &[f64]) -> Option<f64> {
        self.0.terminal(mode, state)
    }
    fn admissible(&self, mode: usize, state: &[f64]) -> bool {
        self.0.admissible(mode, state)
    }
    fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, state: &[f64], emit: F) {
        self.0.actions(mode, state, emit)
    }
    fn sweep_key(&self, mode: usize, state: &[f64]) -> Option<f64> {
        self.0.sweep_key(mode, state)
    }
    fn switches(&self, mode: usize) -> Vec<Switch> {
        self.0.switches(mode)
    }
}

/// Value-iteration solver.
#[derive(Debug, Clone)]
pub struct Solver {
    settings: SolverSettings,
}

impl Solver {
    /// A solver with checked settings.
    ///
    /// # Errors
    /// See [`SolverSettings::check`].
    pub fn new(settings: SolverSettings) -> Result<Self, DpError> {
        Ok(Self { settings: settings.check()? })
    }

    /// The settings.
    pub fn settings(&self) -> &SolverSettings {
        &self.settings
    }

    /// Solve from `J = inf` (terminal costs on goal nodes).
    ///
    /// # Errors
    /// [`DpError`] if the problem has no modes or reports a bad cost.
    pub fn solve<P: HybridProblem>(&self, problem: &P, observer: &mut dyn Observer) -> Result<Solution, DpError> {
        self.solve_from(problem, None, observer)
    }

    /// Solve, warm-starting from `initial` (for example a cancelled run).
    /// Any table that is pointwise >= the fixed point converges to it.
    ///
    /// # Errors
    /// [`DpError`] if the table does not fit or a cost is bad.
    pub fn solve_from<P: HybridProblem>(
        &self,
        problem: &P,
        initial: Option<&ValueTable>,
        observer: &mut dyn Observer,
    ) -> Result<Solution, DpError> {
        let start = Instant::now();
        let m = problem.n_modes();
        if m == 0 {
            return Err(DpError::NoModes);
        }
        let grid = problem.grid();
        let n = grid.len();
        let d = grid.dim();
        if let Some(t) = initial {
            if t.modes() != m || t.grid().len() != n {
                return Err(DpError::InitialMismatch {
                    got_modes: t.modes(),
                    got_nodes: t.grid().len(),
                    modes: m,
                    nodes: n,
                });
            }
        }

        // node classification and sweep orders
        let mut fixed: Vec<Option<f64>> = vec![None; m * n]; // terminal or inadmissible value
        let mut orders: Vec<Option<Vec<u32>>> = Vec::with_capacity(m);
        let mut coords = vec![0.0; d];
        for mode in 0..m {
            let mut keys: Vec<(f64, u32)> = Vec::new();
            let mut keyed = true;
            for node in 0..n {
                grid.node_coords(node, &mut coords);
                if let Some(c) = problem.terminal(mode, &coords) {
                    fixed[mode * n + node] = Some(c);
                } else if !problem.admissible(mode, &coords) {
                    fixed[mode * n + node] = Some(f64::INFINITY);
                }
                if keyed {
                    match problem.sweep_key(mode, &coords) {
                        Some(k) => keys.push((k, node as u32)),
                        None => keyed = false,
                    }
                }
            }
            orders.push(if keyed {
                keys.sort_by(|a, b| b.0.total_cmp(&a.0));
                Some(keys.into_iter().map(|(_, i)| i).collect())
            } else {
                None
            });
        }

        // instantaneous switches: node-by-node sweeps with the switch closure
        let coupled = Coupled::new(problem)?;

        // fast sweeping (Zhao 2005): unkeyed modes (and coupled sweeps)
        // cycle through the 2^d orderings that reverse a subset of the axes
        let n_orders = 1usize << d;
        let unkeyed = orders.iter().any(|o| o.is_none()) || coupled.is_some();
        let fast: Vec<Vec<u32>> = if unkeyed && d >= 2 && n_orders * n <= 1 << 26 {
            (0..n_orders).map(|mask| axis_order(grid, mask)).collect()
        } else {
            Vec::new()
        };

        let shifts = if coupled.is_some() {
            Shifts::none(m, d, self.settings.infinity)
        } else {
            Shifts::compile(problem, grid, self.settings.infinity)
        };

        let mut values: Vec<f64> = match initial {
            Some(t) => t.values().to_vec(),
            None => vec![f64::INFINITY; m * n],
        };
        for (v, f) in values.iter_mut().zip(&fixed) {
            if let Some(c) = f {
                *v = *c;
            }
        }
        let mut policy = vec![NO_ACTION; m * n];
        let mut next = values.clone();
        let mut iterations = 0;
        let mut residual = f64::INFINITY;
        let mut termination = Termination::MaxIterations;
        // modified policy iteration: between Bellman sweeps, cheap sweeps
        // that apply only the minimising action of the last Bellman sweep
        // finish the geometric tail (when the action records fit the budget).
        // Not with switches: there a Bellman sweep interpolates about once
        // per value, as an evaluation sweep does
        let evaluate = coupled.is_none();
        let mut steps: Vec<Step> = if evaluate && m * n <= STEP_BUDGET / std::mem::size_of::<Step>() {
            vec![Step::NONE; m * n]
        } else {
            Vec::new()
        };
        let record = !steps.is_empty();
        // the minimising shift of nodes on the fast path, as an index into
        // `shifts.list` (compact, so that evaluation sweeps stay in cache)
        let mut shift_steps: Vec<u32> =
            if record && shifts.modes.iter().any(Option::is_some) { vec![Step::NO_SHIFT; m * n] } else { Vec::new() };

        while iterations < self.settings.max_iterations {
            let reverse = iterations % 2 == 1;
            let sweep_order = |mode: usize| -> Option<&[u32]> {
                match &orders[mode] {
                    Some(o) => Some(o.as_slice()),
                    None if !fast.is_empty() => Some(fast[iterations % fast.len()].as_slice()),
                    None => None,
                }
            };
            let results: Vec<Result<(f64, usize), DpError>> = if let Some(c) = &coupled {
                let order = if fast.is_empty() { None } else { Some(fast[iterations % fast.len()].as_slice()) };
                vec![c.sweep(problem, &mut next, &mut policy, &fixed, order, reverse, self.settings.infinity)]
            } else if self.settings.parallel {
                let st_blocks = records(&mut steps, &mut shift_steps, m, n);
                let old = &values;
                next.par_chunks_mut(n)
                    .zip(policy.par_chunks_mut(n))
                    .zip(st_blocks)
                    .enumerate()
                    .map(|(mode, ((block, pol), (st, sr)))| {
                        let mut store = Jacobi { old, block, mode, n, rule: self.settings.infinity };
                        let fx = &fixed[mode * n..(mode + 1) * n];
                        let sh = shifts.mode(mode);
                        sweep_mode(problem, mode, &mut store, pol, st, sr, fx, sh, sweep_order(mode), reverse)
                    })
                    .collect()
            } else {
                let mut st_blocks = records(&mut steps, &mut shift_steps, m, n).into_iter();
                (0..m)
                    .map(|mode| {
                        let mut store = InPlace { all: &mut next, mode, n, rule: self.settings.infinity };
                        let fx = &fixed[mode * n..(mode + 1) * n];
                        let pol = &mut policy[mode * n..(mode + 1) * n];
                        let (st, sr) = st_blocks.next().unwrap_or((None, None));
                        let sh = shifts.mode(mode);
                        sweep_mode(problem, mode, &mut store, pol, st, sr, fx, sh, sweep_order(mode), reverse)
                    })
                    .collect()
            };
            let mut finite = 0;
            residual = 0.0;
            for r in results {
                let (res, fin) = r?;
                residual = residual.max(res);
                finite += fin;
            }
            std::mem::swap(&mut values, &mut next);
            next.copy_from_slice(&values);
            iterations += 1;
            let progress = Progress { iteration: iterations, residual, finite, total: m * n, elapsed: start.elapsed() };
            if residual < self.settings.tolerance {
                termination = Termination::Converged;
                let _ = observer.on_sweep(&progress);
                break;
            }
            if observer.on_sweep(&progress).is_break() {
                termination = Termination::Cancelled;
                break;
            }
            if record && iterations < self.settings.max_iterations {
                let eval = Evaluation {
                    grid,
                    steps: &steps,
                    fixed: &fixed,
                    orders: &orders,
                    fast: &fast,
                    shifts: &shifts,
                    shift_steps: &shift_steps,
                    rule: self.settings.infinity,
                    n,
                };
                eval.run(&mut values, residual, self.settings.tolerance);
                next.copy_from_slice(&values);
            }
        }
        let values = ValueTable::new(grid.clone(), m, values).expect("solver keeps values finite or +inf");
        Ok(Solution { values, policy, iterations, residual, termination, wall: start.elapsed() })
    }
}

/// One mode's action records for the policy evaluation sweeps: generic
/// [`Step`]s and fast-path shift indices.
type Records<'a> = (Option<&'a mut [Step]>, Option<&'a mut [u32]>);

/// The action records of every mode (none when nothing is recorded).
fn records<'a>(steps: &'a mut [Step], shift_steps: &'a mut [u32], m: usize, n: usize) -> Vec<Records<'a>> {
    if steps.is_empty() {
        return (0..m).map(|_| (None, None)).collect();
    }
    let sh: Vec<Option<&mut [u32]>> = if shift_steps.is_empty() {
        (0..m).map(|_| None).collect()
    } else {
        shift_steps.chunks_mut(n).map(Some).collect()
    };
    steps.chunks_mut(n).map(Some).zip(sh).collect()
}

/// Node order of a row-major sweep with the axes in `mask` reversed.
fn axis_order(grid: &Grid, mask: usize) -> Vec<u32> {
    let d = grid.dim();
    let lens: Vec<usize> = grid.axes().iter().map(|a| a.len()).collect();
    let mut idx = vec![0usize; d];
    let mut out = Vec::with_capacity(grid.len());
    loop {
        let node: usize = (0..d)
            .map(|k| {
                let i = if mask >> k & 1 == 1 { lens[k] - 1 - idx[k] } else { idx[k] };
                i * grid.strides()[k]
            })
            .sum();
        out.push(node as u32);
        let mut k = d;
        loop {
            if k == 0 {
                return out;
            }
            k -= 1;
            idx[k] += 1;
            if idx[k] < lens[k] {
                break;
            }
            idx[k] = 0;
        }
    }
}

/// Where a sweep reads and writes values.
trait Store {
    /// Interpolated value of `to_mode` at `x`.
    fn read(&self, grid: &Grid, to_mode: usize, x: &[f64]) -> f64;

    /// The node values of `to_mode`, as [`Store::read`] sees them, as a
    /// slice and the offset of the mode in it (`to_off = to_mode * n`).
    fn values(&self, to_mode: usize, to_off: usize) -> (&[f64], usize);

    /// Current value of a node of the mode being swept.
    fn get(&self, node: usize) -> f64;
    /// Set a node of the mode being swept.
    fn set(&mut self, node: usize, v: f64);
}

/// Block-Jacobi across modes: other modes read from the last sweep, the
/// swept mode in place.
struct Jacobi<'a> {
    old: &'a [f64],
    block: &'a mut [f64],
    mode: usize,
    n: usize,
    rule: InfinityRule,
}

#[inline]
fn interp(grid: &Grid, values: &[f64], x: &[f64], rule: InfinityRule) -> f64 {
    match rule {
        InfinityRule::Strict => grid.interpolate(values, x),
        InfinityRule::Renormalize { min_weight } => grid.interpolate_finite(values, x, min_weight),
    }
}

impl Store for Jacobi<'_> {
    #[inline]
    fn read(&self, grid: &Grid, to_mode: usize, x: &[f64]) -> f64 {
        if to_mode == self.mode {
            interp(grid, self.block, x, self.rule)
        } else {
            interp(grid, &self.old[to_mode * self.n..(to_mode + 1) * self.n], x, self.rule)
        }
    }

    #[inline]
    fn values(&self, to_mode: usize, to_off: usize) -> (&[f64], usize) {
        if to_mode == self.mode {
            (self.block, 0)
        } else {
            (self.old, to_off)
        }
    }

    #[inline]
    fn get(&self, node: usize) -> f64 {
        self.block[node]
    }
    #[inline]
    fn set(&mut self, node: usize, v: f64) {
        self.block[node] = v;
    }
}

/// Gauss-Seidel across all modes: everything in place.
struct InPlace<'a> {
    all: &'a mut [f64],
    mode: usize,
    n: usize,
    rule: InfinityRule,
}

impl Store for InPlace<'_> {
    #[inline]
    fn read(&self, grid: &Grid, to_mode: usize, x: &[f64]) -> f64 {
        interp(grid, &self.all[to_mode * self.n..(to_mode + 1) * self.n], x, self.rule)
    }

    #[inline]
    fn values(&self, _to_mode: usize, to_off: usize) -> (&[f64], usize) {
        (self.all, to_off)
    }

    #[inline]
    fn get(&self, node: usize) -> f64 {
        self.all[self.mode * self.n + node]
    }
    #[inline]
    fn set(&mut self, node: usize, v: f64) {
        self.all[self.mode * self.n + node] = v;
    }
}

/// Bellman update of one node in place; returns (|change| or inf, finite).
/// When `step` is given it receives the minimising action (for the policy
/// evaluation sweeps).
#[inline]
fn update_node<P: HybridProblem, S: Store>(
    problem: &P,
    mode: usize,
    node: usize,
    store: &mut S,
    pol: &mut u32,
    step: Option<&mut Step>,
    coords: &[f64],
) -> Result<(f64, bool), DpError> {
    let mut min = Minimiser {
        problem,
        reader: &*store,
        best: f64::INFINITY,
        best_label: NO_ACTION,
        bad: None,
        recording: step.is_some(),
        arg: Step::NONE,
    };
    problem.actions(mode, coords, |a: Action<'_>| min.offer(&a));
    let Minimiser { best, best_label, bad, arg, .. } = min;
    if let Some((label, cost)) = bad {
        return Err(DpError::BadCost { mode, node, label, cost });
    }
    Ok(finish_node(node, store, pol, step, best, best_label, arg))
}

/// Store the result of one Bellman update; returns (|change| or inf, finite).
#[inline]
fn finish_node<S: Store>(
    node: usize,
    store: &mut S,
    pol: &mut u32,
    step: Option<&mut Step>,
    best: f64,
    best_label: u32,
    arg: Step,
) -> (f64, bool) {
    if let Some(st) = step {
        *st = if best.is_finite() { arg } else { Step::NONE };
    }
    let prev = store.get(node);
    let mut delta = 0.0;
    if best != prev {
        store.set(node, best);
        delta = if prev.is_finite() && best.is_finite() { (prev - best).abs() } else { f64::INFINITY };
    }
    *pol = if best.is_finite() { best_label } else { NO_ACTION };
    (delta, best.is_finite())
}

/// Bellman update of one node from its mode's shifts (the fast path of
/// [`HybridProblem::shifts`]); the same result as [`update_node`] with the
/// actions the shifts stand for. `rec` receives the index of the
/// minimising shift in [`Shifts::list`] (for the policy evaluation sweeps).
#[inline]
#[allow(clippy::too_many_arguments)]
fn update_node_shifts<S: Store>(
    shifts: &Shifts,
    fm: &FastMode,
    mode: usize,
    node: usize,
    idx: &[isize; MAX_DIMS],
    store: &mut S,
    pol: &mut u32,
    rec: Option<&mut u32>,
) -> Result<(f64, bool), DpError> {
    if let Some((label, cost)) = fm.bad {
        return Err(DpError::BadCost { mode, node, label, cost });
    }
    let list = &shifts.list[fm.range.clone()];
    let i0 = idx[0];
    // one monomorphised loop per case, so that nothing is dispatched per
    // action; on one axis, nodes whose successors are all inside skip the
    // domain checks
    let interior = i0 >= fm.lo0 && i0 <= fm.hi0;
    let (best, best_label, arg) = match (shifts.dim, shifts.rule) {
        (1, InfinityRule::Strict) if interior => {
            best_shift(list, node, &*store, |_| true, |sh, vals, base| value_1d_strict(sh.t0, vals, base))
        }
        (1, InfinityRule::Renormalize { min_weight }) if interior => {
            best_shift(list, node, &*store, |_| true, |sh, vals, base| value_1d_finite(sh, vals, base, min_weight))
        }
        (1, InfinityRule::Strict) => {
            best_shift(list, node, &*store, |sh| sh.inside_1d(i0), |sh, vals, base| value_1d_strict(sh.t0, vals, base))
        }
        (1, InfinityRule::Renormalize { min_weight }) => best_shift(
            list,
            node,
            &*store,
            |sh| sh.inside_1d(i0),
            |sh, vals, base| value_1d_finite(sh, vals, base, min_weight),
        ),
        _ => {
            best_shift(list, node, &*store, |sh| shifts.inside(sh, idx), |sh, vals, base| shifts.value(sh, vals, base))
        }
    };
    if let Some(r) = rec {
        *r = if best.is_finite() { (fm.range.start + arg) as u32 } else { Step::NO_SHIFT };
    }
    Ok(finish_node(node, store, pol, None, best, best_label, Step::NONE))
}

/// The minimum over a mode's shifts from one node: (best, label, index of
/// the minimising shift in `list`).
#[inline(always)]
fn best_shift<S: Store>(
    list: &[Compiled],
    node: usize,
    store: &S,
    inside: impl Fn(&Compiled) -> bool,
    value: impl Fn(&Compiled, &[f64], usize) -> f64,
) -> (f64, u32, usize) {
    let mut best = f64::INFINITY;
    let mut best_label = NO_ACTION;
    let mut arg = 0;
    for (k, sh) in list.iter().enumerate() {
        if !inside(sh) {
            continue;
        }
        let (vals, at) = store.values(sh.to_mode, sh.to_off);
        let base = (node as isize + sh.off) as usize + at;
        let total = sh.cost + value(sh, vals, base);
        // the prune, update and tie rule of `Minimiser::offer`, as selects
        // (the prune `cost >= best` matters only for negative values, i.e.
        // negative terminal costs; as a branch it mispredicts)
        let better = (total < best) & (sh.cost < best);
        let relabel = better && (best_label == NO_ACTION || total < best - TIE);
        best_label = if relabel { sh.label } else { best_label };
        arg = if better { k } else { arg };
        best = if better { total } else { best };
    }
    (best, best_label, arg)
}

impl Compiled {
    /// [`Shifts::inside`] on one axis.
    #[inline(always)]
    fn inside_1d(&self, i: isize) -> bool {
        i >= self.lo[0] && i <= self.hi[0]
    }
}

/// `Grid::interpolate` on one axis (`lerp`) at fraction `t` of the cell
/// whose lower node is `base`.
#[inline(always)]
fn value_1d_strict(t: f64, vals: &[f64], base: usize) -> f64 {
    let a = vals[base];
    if t == 0.0 {
        a
    } else {
        let b = vals[base + 1];
        if a == f64::INFINITY || b == f64::INFINITY {
            f64::INFINITY
        } else {
            a + (b - a) * t
        }
    }
}

/// `Grid::interpolate_finite` on one axis (the same arithmetic) at the
/// shift's fraction of the cell whose lower node is `base`.
#[inline(always)]
fn value_1d_finite(sh: &Compiled, vals: &[f64], base: usize, min_weight: f64) -> f64 {
    // `min_weight <= 1` (checked by `SolverSettings::check`)
    let t = sh.t0;
    if t == 0.0 {
        let a = vals[base];
        return if a.is_finite() { a } else { f64::INFINITY };
    }
    let &[a, b] = <&[f64; 2]>::try_from(&vals[base..base + 2]).expect("two corners");
    if (a + b).is_finite() {
        // both corners finite (`w0 > 0` as `t < 1`): the general arithmetic
        // below with the shift's weight sum
        let acc = sh.w0 * a + t * b;
        return match sh.both {
            Both::Whole => acc,
            Both::Divide => acc / sh.wsum,
            Both::Infinite => f64::INFINITY,
        };
    }
    grid::lerp_finite(a, b, t, min_weight)
}

/// Shifts of all modes compiled to index offsets and weights
/// ([`HybridProblem::shifts`] on a grid of uniform, non-periodic axes).
struct Shifts {
    list: Vec<Compiled>,
    /// Corners `(flat offset from the lower corner, weight)` with weight > 0,
    /// in the order of the generic interpolation.
    corners: Vec<(usize, f64)>,
    modes: Vec<Option<FastMode>>,
    dim: usize,
    rule: InfinityRule,
}

/// The shifts of one mode.
struct FastMode {
    /// Range in [`Shifts::list`].
    range: std::ops::Range<usize>,
    /// The first shift with a bad cost (reported at the first node updated).
    bad: Option<(u32, f64)>,
    /// On one axis, nodes `lo0 <= i <= hi0` have every successor inside.
    lo0: isize,
    hi0: isize,
}

/// One shift as index arithmetic. `repr(C)` keeps what the evaluation
/// sweeps read in the first cache line.
#[derive(Debug, Clone)]
#[repr(C)]
struct Compiled {
    cost: f64,
    /// Flat offset of the lower corner of the successor's cell.
    off: isize,
    /// `to_mode * n`: where the mode's values start in the value table.
    to_off: usize,
    /// Fraction along axis 0 (the one-axis formulas), `1 - t0` and
    /// `(1 - t0) + t0`.
    t0: f64,
    w0: f64,
    wsum: f64,
    /// What `Renormalize` does with two finite corners on one axis.
    both: Both,
    /// Range in [`Shifts::corners`].
    corners: (u32, u32),
    label: u32,
    to_mode: usize,
    /// Multi-indices `lo[a] <= i[a] <= hi[a]` land inside the domain.
    lo: [isize; MAX_DIMS],
    hi: [isize; MAX_DIMS],
}

/// The end of [`Grid::interpolate_finite`] on one axis with both corners
/// finite, decided once per shift from its weight sum.
#[derive(Debug, Clone, Copy)]
enum Both {
    /// The weights sum to exactly one: the weighted sum.
    Whole,
    /// Divide by the weight sum.
    Divide,
    /// The weight sum is below `min_weight`.
    Infinite,
}

impl Shifts {
    /// Compile the problem's shifts; modes without shifts, or every mode
    /// when an axis is not uniform or is periodic, use the generic path.
    fn compile<P: HybridProblem>(problem: &P, grid: &Grid, rule: InfinityRule) -> Shifts {
        let d = grid.dim();
        let m = problem.n_modes();
        let mut out =
            Shifts { list: Vec::new(), corners: Vec::new(), modes: (0..m).map(|_| None).collect(), dim: d, rule };
        if grid.axes().iter().any(|a| a.uniform_step().is_none()) {
            return out;
        }
        for mode in 0..m {
            let Some(shifts) = problem.shifts(mode) else { continue };
            let start = out.list.len();
            let mut bad = None;
            for sh in &shifts {
                if bad.is_none() && !(sh.cost >= 0.0 && sh.cost.is_finite()) {
                    bad = Some((sh.label, sh.cost));
                }
                let mut c = Compiled {
                    label: sh.label,
                    cost: sh.cost,
                    to_mode: sh.to_mode,
                    to_off: sh.to_mode * grid.len(),
                    off: 0,
                    lo: [0; MAX_DIMS],
                    hi: [-1; MAX_DIMS],
                    t0: 0.0,
                    w0: 1.0,
                    wsum: 1.0,
                    both: Both::Whole,
                    corners: (0, 0),
                };
                let mut t = [0.0; MAX_DIMS];
                let mut valid = true;
                for (a, axis) in grid.axes().iter().enumerate() {
                    match axis.uniform_shift(sh.delta[a]) {
                        Some((k, f)) if k.unsigned_abs() < axis.len() as u64 => {
                            let k = k as isize;
                            let len = axis.len() as isize;
                            c.lo[a] = (-k).max(0);
                            c.hi[a] = len - 1 - k - isize::from(f > 0.0);
                            c.off += k * grid.strides()[a] as isize;
                            t[a] = f;
                        }
                        _ => valid = false,
                    }
                }
                if !valid {
                    // never lands inside the domain
                    c.lo = [0; MAX_DIMS];
                    c.hi = [-1; MAX_DIMS];
                    c.off = 0;
                }
                c.t0 = t[0];
                c.w0 = 1.0 - t[0];
                c.wsum = c.w0 + t[0];
                let min_weight = match rule {
                    InfinityRule::Strict => 1.0,
                    InfinityRule::Renormalize { min_weight } => min_weight,
                };
                c.both = if c.wsum == 1.0 {
                    Both::Whole
                } else if c.wsum > 0.0 && c.wsum >= min_weight {
                    Both::Divide
                } else {
                    Both::Infinite
                };
                // corners with non-zero weight, as the generic loop forms them
                let c0 = out.corners.len() as u32;
                for mask in 0..(1usize << d) {
                    let mut w = 1.0;
                    let mut node = 0;
                    for (k, (&tk, &stride)) in t[..d].iter().zip(grid.strides()).enumerate() {
                        if mask >> k & 1 == 1 {
                            w *= tk;
                            node += stride;
                        } else {
                            w *= 1.0 - tk;
                        }
                    }
                    if w > 0.0 {
                        out.corners.push((node, w));
                    }
                }
                c.corners = (c0, out.corners.len() as u32);
                out.list.push(c);
            }
            let list = &out.list[start..];
            let lo0 = list.iter().map(|c| c.lo[0]).max().unwrap_or(0);
            let hi0 = list.iter().map(|c| c.hi[0]).min().unwrap_or(isize::MAX);
            out.modes[mode] = Some(FastMode { range: start..out.list.len(), bad, lo0, hi0 });
        }
        out
    }

    /// No fast path for any mode.
    fn none(m: usize, dim: usize, rule: InfinityRule) -> Shifts {
        Shifts { list: Vec::new(), corners: Vec::new(), modes: (0..m).map(|_| None).collect(), dim, rule }
    }

    fn mode(&self, mode: usize) -> Option<(&Shifts, &FastMode)> {
        self.modes[mode].as_ref().map(|f| (self, f))
    }

    /// Whether the node with multi-index `idx` has its successor inside.
    #[inline(always)]
    fn inside(&self, sh: &Compiled, idx: &[isize; MAX_DIMS]) -> bool {
        if self.dim == 1 {
            return idx[0] >= sh.lo[0] && idx[0] <= sh.hi[0];
        }
        (0..self.dim).all(|a| idx[a] >= sh.lo[a] && idx[a] <= sh.hi[a])
    }

    /// Interpolated value of the successor whose lower corner is `base`,
    /// with the arithmetic of [`interp`] (same bits for the same fraction).
    #[inline(always)]
    fn value(&self, sh: &Compiled, vals: &[f64], base: usize) -> f64 {
        if self.dim == 1 {
            return match self.rule {
                InfinityRule::Strict => value_1d_strict(sh.t0, vals, base),
                InfinityRule::Renormalize { min_weight } => value_1d_finite(sh, vals, base, min_weight),
            };
        }
        let corners = &self.corners[sh.corners.0 as usize..sh.corners.1 as usize];
        match self.rule {
            InfinityRule::Strict => {
                let mut acc = 0.0;
                for &(o, w) in corners {
                    let v = vals[base + o];
                    if v == f64::INFINITY {
                        return f64::INFINITY;
                    }
                    acc += w * v;
                }
                acc
            }
            InfinityRule::Renormalize { min_weight } => {
                let mut acc = 0.0;
                let mut wsum = 0.0;
                for &(o, w) in corners {
                    let v = vals[base + o];
                    if v.is_finite() {
                        acc += w * v;
                        wsum += w;
                    }
                }
                if wsum > 0.0 && wsum >= min_weight {
                    acc / wsum
                } else {
                    f64::INFINITY
                }
            }
        }
    }
}

/// The running minimum of one Bellman update. The per-action work lives in
/// an always-inlined method so that it is inlined into the problem's action
/// loop (as a closure body it is too large for the inliner).
struct Minimiser<'a, P, S> {
    problem: &'a P,
    reader: &'a S,
    best: f64,
    best_label: u32,
    bad: Option<(u32, f64)>,
    recording: bool,
    arg: Step,
}

impl<P: HybridProblem, S: Store> Minimiser<'_, P, S> {
    #[inline(always)]
    fn offer(&mut self, a: &Action<'_>) {
        if !(a.cost >= 0.0 && a.cost.is_finite()) {
            self.bad = Some((a.label, a.cost));
            return;
        }
        if a.cost >= self.best {
            return;
        }
        let terminal = self.problem.terminal(a.to_mode, a.to_state);
        let v = match terminal {
            Some(t) => t,
            None => self.reader.read(self.problem.grid(), a.to_mode, a.to_state),
        };
        let total = a.cost + v;
        if total < self.best {
            // the value is the exact minimum; the policy keeps the earlier
            // action on (numerical) ties so that partition maps are not
            // speckled by rounding
            if self.best_label == NO_ACTION || total < self.best - TIE {
                self.best_label = a.label;
            }
            self.best = total;
            if self.recording {
                self.arg = Step::of(a, terminal.map(|_| total));
            }
        }
    }
}

/// One Gauss-Seidel sweep of one mode; returns (residual, finite count).
#[allow(clippy::too_many_arguments)]
fn sweep_mode<P: HybridProblem, S: Store>(
    problem: &P,
    mode: usize,
    store: &mut S,
    pol: &mut [u32],
    mut steps: Option<&mut [Step]>,
    mut shift_steps: Option<&mut [u32]>,
    fixed: &[Option<f64>],
    shifts: Option<(&Shifts, &FastMode)>,
    order: Option<&[u32]>,
    reverse: bool,
) -> Result<(f64, usize), DpError> {
    let grid = problem.grid();
    let mut idx = [0isize; MAX_DIMS];
    let n = grid.len();
    let line = (grid.dim() == 1).then(|| grid.axes()[0].points());
    let mut coords = vec![0.0; grid.dim()];
    let mut residual: f64 = 0.0;
    let mut finite = 0;
    let mut visit = |node: usize, store: &mut S| -> Result<(), DpError> {
        if let Some(c) = fixed[node] {
            if c.is_finite() {
                finite += 1;
            }
            return Ok(());
        }
        let (d, fin) = if let Some((sh, fm)) = shifts {
            if line.is_some() {
                idx[0] = node as isize;
            } else {
                let mut rem = node;
                for (a, &stride) in grid.strides().iter().enumerate() {
                    idx[a] = (rem / stride) as isize;
                    rem %= stride;
                }
            }
            let rec = shift_steps.as_deref_mut().map(|s| &mut s[node]);
            update_node_shifts(sh, fm, mode, node, &idx, store, &mut pol[node], rec)?
        } else {
            let step = steps.as_deref_mut().map(|s| &mut s[node]);
            match line {
                Some(p) => coords[0] = p[node],
                None => grid.node_coords(node, &mut coords),
            }
            update_node(problem, mode, node, store, &mut pol[node], step, &coords)?
        };
        residual = residual.max(d);
        finite += fin as usize;
        Ok(())
    };
    match (order, reverse) {
        (Some(o), _) => {
            for &node in o {
                visit(node as usize, store)?;
            }
        }
        (None, false) => {
            for node in 0..n {
                visit(node, store)?;
            }
        }
        (None, true) => {
            for node in (0..n).rev() {
                visit(node, store)?;
            }
        }
    }
    Ok((residual, finite))
}

/// The instantaneous switches of a problem ([`HybridProblem::switches`]),
/// applied as a closure over the modes at each node.
struct Coupled {
    /// Labels of each mode's switches (skipped among its emitted actions).
    labels: Vec<Vec<u32>>,
    /// Switches into each mode: `(from, cost, label)`.
    into: Vec<Vec<(usize, f64, u32)>>,
    /// The other modes each mode reaches by chains of switches, with the
    /// least total cost: `(mode, cost)`.
    reach: Vec<Vec<(usize, f64)>>,
}

impl Coupled {
    /// The problem's switches, `None` if it has none.
    fn new<P: HybridProblem>(problem: &P) -> Result<Option<Coupled>, DpError> {
        let m = problem.n_modes();
        let mut labels = vec![Vec::new(); m];
        let mut into = vec![Vec::new(); m];
        let mut any = false;
        for (mode, own) in labels.iter_mut().enumerate() {
            for sw in problem.switches(mode) {
                if !(sw.cost >= 0.0 && sw.cost.is_finite()) || sw.to_mode >= m {
                    return Err(DpError::BadSwitch { mode, label: sw.label, to_mode: sw.to_mode, cost: sw.cost });
                }
                any = true;
                own.push(sw.label);
                into[sw.to_mode].push((mode, sw.cost, sw.label));
            }
        }
        if !any {
            return Ok(None);
        }
        // least switch cost between modes (Bellman-Ford from every mode; the
        // switch graph is small)
        let mut reach = Vec::with_capacity(m);
        for from in 0..m {
            let mut d = vec![f64::INFINITY; m];
            d[from] = 0.0;
            for _ in 0..m {
                let mut changed = false;
                for (to, ins) in into.iter().enumerate() {
                    for &(q, c, _) in ins {
                        if d[q] + c < d[to] {
                            d[to] = d[q] + c;
                            changed = true;
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
            reach.push((0..m).filter(|&q| q != from && d[q].is_finite()).map(|q| (q, d[q])).collect());
        }
        Ok(Some(Coupled { labels, into, reach }))
    }

    /// One Gauss-Seidel sweep over the nodes in `order` (natural order,
    /// backward when `reverse`, if `None`), all modes of a node at once and
    /// in place: first every mode's minimum over its actions other than
    /// switches, then the switch closure (Dijkstra over the modes, so that
    /// a mode's label points to a mode settled before it and the policy has
    /// no switch cycles). Returns (residual, finite count).
    #[allow(clippy::too_many_arguments)]
    fn sweep<P: HybridProblem>(
        &self,
        problem: &P,
        values: &mut [f64],
        policy: &mut [u32],
        fixed: &[Option<f64>],
        order: Option<&[u32]>,
        reverse: bool,
        rule: InfinityRule,
    ) -> Result<(f64, usize), DpError> {
        let grid = problem.grid();
        let n = grid.len();
        let m = self.labels.len();
        let mut coords = vec![0.0; grid.dim()];
        // per-mode scratch of one node
        let mut own = vec![f64::INFINITY; m]; // minimum over the mode's other actions
        let mut own_label = vec![NO_ACTION; m];
        let mut best = vec![f64::INFINITY; m];
        let mut via = vec![NO_ACTION; m]; // first switch, NO_ACTION: own action
        let mut settled = vec![false; m];
        let mut residual: f64 = 0.0;
        let mut finite = 0;
        let mut visit = |node: usize| -> Result<(), DpError> {
            grid.node_coords(node, &mut coords);
            for q in 0..m {
                if let Some(c) = fixed[q * n + node] {
                    own[q] = c;
                    own_label[q] = NO_ACTION;
                    continue;
                }
                let mut min = SwitchedMinimiser {
                    problem,
                    all: &*values,
                    n,
                    rule,
                    reach: &self.reach,
                    best: f64::INFINITY,
                    best_label: NO_ACTION,
                    bad: None,
                };
                let skip = &self.labels[q];
                problem.actions(q, &coords, |a: Action<'_>| {
                    if !skip.contains(&a.label) {
                        min.offer(&a)
                    }
                });
                if let Some((label, cost)) = min.bad {
                    return Err(DpError::BadCost { mode: q, node, label, cost });
                }
                own[q] = min.best;
                own_label[q] = min.best_label;
            }
            // closure: J(q) = min over q' of d(q, q') + own(q'), by Dijkstra
            // over the reversed switches (costs >= 0)
            best.copy_from_slice(&own);
            via.fill(NO_ACTION);
            settled.fill(false);
            loop {
                let mut k = usize::MAX;
                let mut kb = f64::INFINITY;
                for q in 0..m {
                    if !settled[q] && best[q] < kb {
                        kb = best[q];
                        k = q;
                    }
                }
                if k == usize::MAX {
                    break;
                }
                settled[k] = true;
                for &(p, c, label) in &self.into[k] {
                    if settled[p] || fixed[p * n + node].is_some() {
                        continue;
                    }
                    if kb + c < best[p] {
                        best[p] = kb + c;
                        via[p] = label;
                    }
                }
            }
            for q in 0..m {
                let i = q * n + node;
                if let Some(c) = fixed[i] {
                    finite += c.is_finite() as usize;
                    continue;
                }
                let v = best[q];
                // the policy keeps the mode's own action on (numerical) ties
                let label = if via[q] == NO_ACTION || (own_label[q] != NO_ACTION && own[q] < v + TIE) {
                    own_label[q]
                } else {
                    via[q]
                };
                let prev = values[i];
                if v != prev {
                    values[i] = v;
                    let d = if prev.is_finite() && v.is_finite() { (prev - v).abs() } else { f64::INFINITY };
                    residual = residual.max(d);
                }
                policy[i] = if v.is_finite() { label } else { NO_ACTION };
                finite += v.is_finite() as usize;
            }
            Ok(())
        };
        match (order, reverse) {
            (Some(o), _) => {
                for &node in o {
                    visit(node as usize)?;
                }
            }
            (None, false) => {
                for node in 0..n {
                    visit(node)?;
                }
            }
            (None, true) => {
                for node in (0..n).rev() {
                    visit(node)?;
                }
            }
        }
        Ok((residual, finite))
    }
}

/// The running minimum of one node's actions other than switches in a
/// [`Coupled`] sweep (values read in place). An action that lands where a
/// mode reachable by switches is terminal scores that terminal cost plus the
/// switches' cost: the switch at the end of the action is free of time, so
/// reaching the goal set in any trim that can switch into a goal trim is
/// reaching the goal (the one-step look-up sees the same, one decision later).
struct SwitchedMinimiser<'a, P> {
    problem: &'a P,
    all: &'a [f64],
    n: usize,
    rule: InfinityRule,
    reach: &'a [Vec<(usize, f64)>],
    best: f64,
    best_label: u32,
    bad: Option<(u32, f64)>,
}

impl<P: HybridProblem> SwitchedMinimiser<'_, P> {
    #[inline(always)]
    fn offer(&mut self, a: &Action<'_>) {
        if !(a.cost >= 0.0 && a.cost.is_finite()) {
            self.bad = Some((a.label, a.cost));
            return;
        }
        if a.cost >= self.best {
            return;
        }
        let to = a.to_mode;
        let mut v = match self.problem.terminal(to, a.to_state) {
            Some(t) => t,
            None => interp(self.problem.grid(), &self.all[to * self.n..(to + 1) * self.n], a.to_state, self.rule),
        };
        for &(q, d) in &self.reach[to] {
            if let Some(t) = self.problem.terminal(q, a.to_state) {
                v = v.min(d + t);
            }
        }
        let total = a.cost + v;
        if total < self.best {
            // as `Minimiser::offer`: exact minimum, earlier label on ties
            if self.best_label == NO_ACTION || total < self.best - TIE {
                self.best_label = a.label;
            }
            self.best = total;
        }
    }
}

/// Memory allowed for the per-node action records of the policy
/// evaluation sweeps, bytes; larger problems run plain value iteration.
const STEP_BUDGET: usize = 256 << 20;

/// Policy evaluation sweeps stop after this many sweeps without reaching
/// their tolerance.
const EVAL_MAX_SWEEPS: usize = 400;

/// The minimising action of a node in the last Bellman sweep.
#[derive(Debug, Clone, Copy)]
struct Step {
    /// Action cost; the whole value when `to_mode == Step::TERMINAL`.
    cost: f64,
    /// Mode after the action, [`Step::TERMINAL`] or [`Step::NO_STEP`].
    to_mode: u32,
    /// Continuous state after the action (first `dim` entries).
    to_state: [f64; MAX_DIMS],
}

impl Step {
    const NO_STEP: u32 = u32::MAX;
    const TERMINAL: u32 = u32::MAX - 1;
    /// "No shift" in the per-node shift records of the fast path.
    const NO_SHIFT: u32 = u32::MAX;
    const NONE: Step = Step { cost: 0.0, to_mode: Step::NO_STEP, to_state: [0.0; MAX_DIMS] };

    #[inline]
    fn of(a: &Action<'_>, terminal_total: Option<f64>) -> Step {
        match terminal_total {
            Some(total) => Step { cost: total, to_mode: Step::TERMINAL, ..Step::NONE },
            None => {
                let mut to_state = [0.0; MAX_DIMS];
                to_state[..a.to_state.len()].copy_from_slice(a.to_state);
                Step { cost: a.cost, to_mode: a.to_mode as u32, to_state }
            }
        }
    }

    /// Total of the recorded action with `read(to_mode, to_state)`, computed
    /// as the Bellman sweep computes it (`to_mode` must not be `NO_STEP`).
    #[inline]
    fn total(&self, dim: usize, read: impl FnOnce(usize, &[f64]) -> f64) -> f64 {
        if self.to_mode == Step::TERMINAL {
            self.cost
        } else {
            self.cost + read(self.to_mode as usize, &self.to_state[..dim])
        }
    }
}

/// Policy evaluation: Gauss-Seidel sweeps over all modes in place that
/// apply only the recorded minimising action of each node. They are cheap
/// (one interpolation per node) and carry the value around the cycles the
/// interpolation creates, which is what makes plain value iteration's tail
/// geometric; the Bellman sweeps that follow decide convergence.
struct Evaluation<'a> {
    grid: &'a Grid,
    steps: &'a [Step],
    fixed: &'a [Option<f64>],
    orders: &'a [Option<Vec<u32>>],
    fast: &'a [Vec<u32>],
    shifts: &'a Shifts,
    shift_steps: &'a [u32],
    rule: InfinityRule,
    n: usize,
}

impl Evaluation<'_> {
    /// Sweep until the change falls well below `tolerance` (or stalls).
    fn run(&self, values: &mut [f64], bellman_residual: f64, tolerance: f64) {
        let goal = 0.1 * tolerance;
        let mut last = bellman_residual;
        for k in 0..EVAL_MAX_SWEEPS {
            let r = self.sweep(values, k);
            if r < goal || r > 0.9 * last && k >= 4 {
                break;
            }
            last = r;
        }
    }

    /// One sweep, modes forward on even `k` and backward on odd `k`.
    fn sweep(&self, values: &mut [f64], k: usize) -> f64 {
        // one monomorphised sweep per case of the fast-path interpolation
        match (self.shifts.dim, self.rule) {
            (1, InfinityRule::Strict) => self.sweep_with(values, k, |sh, v, b| value_1d_strict(sh.t0, v, b)),
            (1, InfinityRule::Renormalize { min_weight }) => {
                self.sweep_with(values, k, |sh, v, b| value_1d_finite(sh, v, b, min_weight))
            }
            _ => self.sweep_with(values, k, |sh, v, b| self.shifts.value(sh, v, b)),
        }
    }

    /// [`Evaluation::sweep`] with the fast-path interpolation `value`.
    #[inline(always)]
    fn sweep_with(&self, values: &mut [f64], k: usize, value: impl Fn(&Compiled, &[f64], usize) -> f64) -> f64 {
        let m = self.orders.len();
        let mut residual: f64 = 0.0;
        let backward = k % 2 == 1;
        for j in 0..m {
            let mode = if backward { m - 1 - j } else { j };
            let mut visit = |node: usize| self.visit(values, mode, node, &value, &mut residual);
            match &self.orders[mode] {
                Some(o) => o.iter().for_each(|&node| visit(node as usize)),
                None if !self.fast.is_empty() => {
                    self.fast[k % self.fast.len()].iter().for_each(|&node| visit(node as usize))
                }
                None if backward => (0..self.n).rev().for_each(&mut visit),
                None => (0..self.n).for_each(&mut visit),
            }
        }
        residual
    }

    /// Evaluate one node (in place).
    #[inline(always)]
    fn visit(
        &self,
        values: &mut [f64],
        mode: usize,
        node: usize,
        value: &impl Fn(&Compiled, &[f64], usize) -> f64,
        residual: &mut f64,
    ) {
        let i = mode * self.n + node;
        let n = self.n;
        let v = match self.shift_steps.get(i) {
            // recorded only on nodes that are not fixed
            Some(&k) if k != Step::NO_SHIFT => {
                let sh = &self.shifts.list[k as usize];
                // the node was inside for this shift when it was recorded
                let base = (node as isize + sh.off) as usize + sh.to_off;
                sh.cost + value(sh, values, base)
            }
            _ => {
                if self.fixed[i].is_some() {
                    return;
                }
                let st = &self.steps[i];
                if st.to_mode == Step::NO_STEP {
                    return;
                }
                st.total(self.grid.dim(), |to, x| interp(self.grid, &values[to * n..(to + 1) * n], x, self.rule))
            }
        };
        let prev = values[i];
        if v != prev && v.is_finite() {
            *residual = residual.max((prev - v).abs());
            values[i] = v;
        }
    }
}

/// Evaluate the Bellman right-hand side at an arbitrary state with a given
/// value table: `min_a cost(a) + J(next(a))`, returning the best label too.
/// This is the one-step look-up of the guidance law (thesis Eq. 2.2) when
/// `problem` describes the *current* primitives and `values` any table.
pub fn bellman_min<P: HybridProblem>(problem: &P, values: &ValueTable, mode: usize, state: &[f64]) -> (f64, u32) {
    let mut best = f64::INFINITY;
    let mut label = NO_ACTION;
    problem.actions(mode, state, |a: Action<'_>| {
        let v = problem.terminal(a.to_mode, a.to_state).unwrap_or_else(|| values.interpolate(a.to_mode, a.to_state));
        let t = a.cost + v;
        if t < best {
            best = t;
            label = a.label;
        }
    });
    (best, label)
}

#[cfg(test)]
mod tests {
    use super::*;
    use grid::Axis;

    /// 1-D shortest time to x = 0 moving at unit speed either way: J = |x|.
    struct Walk {
        grid: Grid,
        step: f64,
    }

    impl HybridProblem for Walk {
        fn n_modes(&self) -> usize {
            1
        }
        fn grid(&self) -> &Grid {
            &self.grid
        }
        fn terminal(&self, _: usize, s: &[f64]) -> Option<f64> {
            (s[0].abs() < 1e-12).then_some(0.0)
        }
        fn actions<F: FnMut(Action<'_>)>(&self, _: usize, s: &[f64], mut emit: F) {
            for (label, dir) in [(0, -1.0), (1, 1.0)] {
                let to = [s[0] + dir * self.step];
                emit(Action { label, cost: self.step, duration: self.step, to_mode: 0, to_state: &to });
            }
        }
    }

    #[test]
    fn walk_converges_to_distance() {
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
        let p = Walk { grid, step: 0.1 };
        let s = Solver::new(SolverSettings { parallel: false, ..Default::default() })
            .unwrap()
            .solve(&p, &mut Silent)
            .unwrap();
        assert_eq!(s.termination, Termination::Converged);
        for node in 0..21 {
            let x = p.grid.coords(node)[0];
            assert!(
                (s.values.at(0, node) - x.abs()).abs() < 1e-9,
                "x = {x} J = {} it {} {:?}",
                s.values.at(0, node),
                s.iterations,
                s.termination
            );
        }
        // left half walks right (label 1), right half walks left (label 0)
        assert_eq!(s.policy[0], 1);
        assert_eq!(s.policy[20], 0);
        assert_eq!(s.policy[10], NO_ACTION);
        // alternating sweeps converge in a handful of iterations
        assert!(s.iterations <= 4, "{} iterations", s.iterations);
    }

    #[test]
    fn unreachable_stays_infinite_and_never_nan() {
        struct OneWay(Grid);
        impl HybridProblem for OneWay {
            fn n_modes(&self) -> usize {
                1
            }
            fn grid(&self) -> &Grid {
                &self.0
            }
            fn terminal(&self, _: usize, s: &[f64]) -> Option<f64> {
                (s[0].abs() < 1e-12).then_some(0.0)
            }
            fn actions<F: FnMut(Action<'_>)>(&self, _: usize, s: &[f64], mut emit: F) {
                emit(Action { label: 0, cost: 0.1, duration: 0.1, to_mode: 0, to_state: &[s[0] + 0.1] });
            }
        }
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
        let p = OneWay(grid);
        let s = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap();
        for node in 0..21 {
            let v = s.values.at(0, node);
            assert!(!v.is_nan());
            if node > 10 {
                assert_eq!(v, f64::INFINITY);
            } else {
                assert!(v.is_finite());
            }
        }
    }

    #[test]
    fn settings_are_checked() {
        assert_eq!(
            Solver::new(SolverSettings { tolerance: 0.0, ..Default::default() }).unwrap_err(),
            DpError::BadTolerance(0.0)
        );
        assert_eq!(
            Solver::new(SolverSettings { max_iterations: 0, ..Default::default() }).unwrap_err(),
            DpError::NoIterations
        );
    }

    #[test]
    fn observer_can_cancel_and_warm_start_resumes() {
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 201).unwrap()]).unwrap();
        let p = Walk { grid, step: 0.01 };
        let solver = Solver::new(SolverSettings { parallel: false, ..Default::default() }).unwrap();
        let mut stop_after_one = |_: &Progress| ControlFlow::Break(());
        let partial = solver.solve(&p, &mut stop_after_one).unwrap();
        assert_eq!(partial.termination, Termination::Cancelled);
        assert_eq!(partial.iterations, 1);
        let full = solver.solve_from(&p, Some(&partial.values), &mut Silent).unwrap();
        assert_eq!(full.termination, Termination::Converged);
        let direct = solver.solve(&p, &mut Silent).unwrap();
        for (a, b) in full.values.values().iter().zip(direct.values.values()) {
            assert!((a - b).abs() < 1e-9);
        }
    }

    /// A translation-invariant problem that offers its actions as shifts
    /// (`fast`) or only through `actions`.
    struct Translations {
        grid: Grid,
        shifts: Vec<Vec<Shift>>,
        fast: bool,
    }

    impl HybridProblem for Translations {
        fn n_modes(&self) -> usize {
            self.shifts.len()
        }
        fn grid(&self) -> &Grid {
            &self.grid
        }
        fn terminal(&self, mode: usize, s: &[f64]) -> Option<f64> {
            (mode == 0 && s.iter().all(|x| x.abs() < 1e-9)).then_some(0.0)
        }
        fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, s: &[f64], mut emit: F) {
            let d = s.len();
            for sh in &self.shifts[mode] {
                let mut to = [0.0; MAX_DIMS];
                for a in 0..d {
                    to[a] = s[a] + sh.delta[a];
                }
                emit(Action {
                    label: sh.label,
                    cost: sh.cost,
                    duration: sh.duration,
                    to_mode: sh.to_mode,
                    to_state: &to[..d],
                });
            }
        }
        fn shifts(&self, mode: usize) -> Option<Vec<Shift>> {
            self.fast.then(|| self.shifts[mode].clone())
        }
    }

    fn shift(label: u32, cost: f64, to_mode: usize, delta: &[f64]) -> Shift {
        let mut d = [0.0; MAX_DIMS];
        d[..delta.len()].copy_from_slice(delta);
        Shift { label, cost, duration: cost, to_mode, delta: d }
    }

    /// Solve with and without the fast path under every rule and sweep
    /// scheme; values within 1e-9 and the same policy.
    fn fast_path_matches_generic(grid: Grid, shifts: Vec<Vec<Shift>>) {
        let rules = [InfinityRule::Strict, InfinityRule::Renormalize { min_weight: 1e-6 }];
        for infinity in rules {
            for parallel in [false, true] {
                let settings = SolverSettings { tolerance: 1e-10, parallel, infinity, ..Default::default() };
                let solver = Solver::new(settings).unwrap();
                let fast = Translations { grid: grid.clone(), shifts: shifts.clone(), fast: true };
                let slow = Translations { grid: grid.clone(), shifts: shifts.clone(), fast: false };
                let a = solver.solve(&fast, &mut Silent).unwrap();
                let b = solver.solve(&slow, &mut Silent).unwrap();
                assert_eq!(a.termination, Termination::Converged);
                assert_eq!(b.termination, Termination::Converged);
                let mut finite = 0;
                for (i, (x, y)) in a.values.values().iter().zip(b.values.values()).enumerate() {
                    assert!(x == y || (x - y).abs() < 1e-9, "{infinity:?} parallel {parallel}: node {i}: {x} vs {y}");
                    finite += x.is_finite() as usize;
                }
                assert!(finite > grid.len() / 2, "{infinity:?}: only {finite} finite values");
                assert_eq!(a.policy, b.policy, "{infinity:?} parallel {parallel}");
            }
        }
    }

    #[test]
    fn shift_fast_path_matches_generic_1d() {
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 41).unwrap()]).unwrap();
        let h = 0.05;
        let shifts = vec![
            vec![shift(0, h, 0, &[h]), shift(1, h, 0, &[-h]), shift(2, 0.3, 1, &[0.13]), shift(3, 0.25, 1, &[-0.37])],
            vec![
                shift(0, 2.0 * h, 1, &[-h]),
                shift(4, 0.1, 0, &[0.071]),
                shift(5, 0.2, 0, &[-0.2]),
                shift(6, 0.05, 0, &[3.0]),
            ],
        ];
        fast_path_matches_generic(grid, shifts);
    }

    #[test]
    fn shift_fast_path_matches_generic_2d() {
        let grid =
            Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap(), Axis::uniform(-0.8, 0.8, 17).unwrap()]).unwrap();
        let h = 0.1;
        let shifts = vec![
            vec![
                shift(0, h, 0, &[h, 0.0]),
                shift(1, h, 0, &[-h, 0.0]),
                shift(2, h, 0, &[0.0, h]),
                shift(3, h, 0, &[0.0, -h]),
                shift(4, 0.2, 1, &[0.13, -0.07]),
            ],
            vec![
                shift(0, 0.15, 1, &[0.0, 0.11]),
                shift(5, 0.3, 0, &[-0.21, 0.05]),
                shift(6, 0.1, 0, &[0.05, -0.3]),
                shift(7, 0.1, 1, &[h, h]),
            ],
        ];
        fast_path_matches_generic(grid, shifts);
    }

    #[test]
    fn bad_shift_cost_is_reported() {
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 5).unwrap()]).unwrap();
        let p = Translations {
            grid,
            shifts: vec![vec![shift(0, 0.5, 0, &[0.5]), shift(9, f64::NAN, 0, &[-0.5])]],
            fast: true,
        };
        let e = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap_err();
        assert!(matches!(e, DpError::BadCost { label: 9, .. }));
    }

    #[test]
    fn bad_cost_is_reported() {
        struct Neg(Grid);
        impl HybridProblem for Neg {
            fn n_modes(&self) -> usize {
                1
            }
            fn grid(&self) -> &Grid {
                &self.0
            }
            fn terminal(&self, _: usize, _: &[f64]) -> Option<f64> {
                None
            }
            fn actions<F: FnMut(Action<'_>)>(&self, _: usize, s: &[f64], mut emit: F) {
                emit(Action { label: 7, cost: -1.0, duration: 0.0, to_mode: 0, to_state: s });
            }
        }
        let p = Neg(Grid::new(vec![Axis::uniform(0.0, 1.0, 2).unwrap()]).unwrap());
        let e = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap_err();
        assert!(matches!(e, DpError::BadCost { label: 7, .. }));
    }

    /// 1-D, mode 0 moves right and mode 1 left by `step` (cost `step`),
    /// mode 2 does not move; switches between them (emitted by `actions`
    /// too) with the given costs; goal x = 0 in `goal_mode`, or
    /// `|x| <= goal_tol`.
    struct Switching {
        grid: Grid,
        step: f64,
        switches: Vec<Vec<Switch>>,
        goal_mode: usize,
        goal_tol: f64,
        /// Offer the switches to the solver (`false`: only as actions).
        closure: bool,
    }

    impl HybridProblem for Switching {
        fn n_modes(&self) -> usize {
            self.switches.len()
        }
        fn grid(&self) -> &Grid {
            &self.grid
        }
        fn terminal(&self, mode: usize, s: &[f64]) -> Option<f64> {
            (mode == self.goal_mode && s[0].abs() <= self.goal_tol + 1e-12).then_some(0.0)
        }
        fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, s: &[f64], mut emit: F) {
            let dir = [1.0, -1.0, 0.0][mode];
            if dir != 0.0 {
                let to = [s[0] + dir * self.step];
                emit(Action { label: 0, cost: self.step, duration: self.step, to_mode: mode, to_state: &to });
            }
            for sw in &self.switches[mode] {
                emit(Action { label: sw.label, cost: sw.cost, duration: 0.0, to_mode: sw.to_mode, to_state: s });
            }
        }
        fn switches(&self, mode: usize) -> Vec<Switch> {
            if self.closure {
                self.switches[mode].clone()
            } else {
                Vec::new()
            }
        }
    }

    fn sw(label: u32, cost: f64, to_mode: usize) -> Switch {
        Switch { label, cost, to_mode }
    }

    #[test]
    fn zero_cost_switches_are_a_closure() {
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 41).unwrap()]).unwrap();
        let switches = vec![vec![sw(1, 0.0, 1)], vec![sw(2, 0.0, 0)], vec![sw(3, 0.0, 0), sw(4, 0.0, 1)]];
        let mk = |closure| Switching {
            grid: grid.clone(),
            step: 0.05,
            switches: switches.clone(),
            goal_mode: 0,
            goal_tol: 0.0,
            closure,
        };
        for infinity in [InfinityRule::Strict, InfinityRule::Renormalize { min_weight: 1e-6 }] {
            let settings = SolverSettings { tolerance: 1e-12, infinity, ..Default::default() };
            let closed = Solver::new(settings.clone()).unwrap().solve(&mk(true), &mut Silent).unwrap();
            let iterated = Solver::new(settings).unwrap().solve(&mk(false), &mut Silent).unwrap();
            assert_eq!(closed.termination, Termination::Converged);
            assert_eq!(iterated.termination, Termination::Converged);
            // the closure needs no sweep per switch
            assert!(closed.iterations <= 3, "{} sweeps", closed.iterations);
            assert!(closed.iterations < iterated.iterations, "{} vs {}", closed.iterations, iterated.iterations);
            for node in 0..grid.len() {
                let x = grid.coords(node)[0];
                for q in 0..3 {
                    let j = closed.values.at(q, node);
                    assert!((j - x.abs()).abs() < 1e-9, "mode {q} x {x}: {j}");
                    assert!((iterated.values.at(q, node) - j).abs() < 1e-9);
                }
                // the moving modes keep their own action on ties
                if x > 0.0 {
                    assert_eq!(closed.policy[41 + node], 0, "x {x}");
                    assert_eq!(closed.policy[node], 1, "x {x}");
                } else if x < 0.0 {
                    assert_eq!(closed.policy[node], 0, "x {x}");
                    assert_eq!(closed.policy[41 + node], 2, "x {x}");
                }
                // the resting mode switches to a moving one, whose label is its
                // own action or a switch to the other moving one: no cycle
                let p2 = closed.policy[82 + node];
                assert!(p2 == 3 || p2 == 4, "x {x}: {p2}");
            }
        }
    }

    #[test]
    fn switch_chains_add_their_costs() {
        // 2 -> 1 -> 0 costs 0.25 + 0.5; 2 -> 0 directly costs 1
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
        let switches = vec![vec![], vec![sw(1, 0.5, 0)], vec![sw(2, 1.0, 0), sw(3, 0.25, 1)]];
        let p = Switching { grid: grid.clone(), step: 0.1, switches, goal_mode: 0, goal_tol: 0.0, closure: true };
        let s = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap();
        assert_eq!(s.termination, Termination::Converged);
        for node in 0..21 {
            let x = grid.coords(node)[0];
            // mode 0 only moves right; mode 1 moves left to the origin and switches
            let j0 = if x <= 0.0 { -x } else { f64::INFINITY };
            let j1 = if x >= 0.0 { x + 0.5 } else { 0.5 + j0 };
            let j2 = (0.25 + j1).min(1.0 + j0);
            for (q, want) in [(0, j0), (1, j1), (2, j2)] {
                let got = s.values.at(q, node);
                assert!(got == want || (got - want).abs() < 1e-9, "mode {q} x {x}: {got} vs {want}");
            }
            if x < -0.3 {
                // 0.25 + 0.5 beats 1: the first switch of the chain
                assert_eq!(s.policy[42 + node], 3, "x {x}");
            }
        }
    }

    #[test]
    fn an_action_ending_where_a_switch_reaches_the_goal_ends_there() {
        // mode 0 moves right by 0.13 between nodes 0.1 apart; the goal is
        // mode 1 within 0.05 of the origin, a free switch away
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 21).unwrap()]).unwrap();
        let switches = vec![vec![sw(1, 0.0, 1)], vec![], vec![]];
        let p = Switching { grid: grid.clone(), step: 0.13, switches, goal_mode: 1, goal_tol: 0.05, closure: true };
        let settings =
            SolverSettings { infinity: InfinityRule::Renormalize { min_weight: 1e-6 }, ..Default::default() };
        let s = Solver::new(settings).unwrap().solve(&p, &mut Silent).unwrap();
        // from -0.1 one step lands at 0.03: in the goal after the switch
        let node = grid.axes()[0].nearest(-0.1).unwrap();
        assert!((s.values.at(0, node) - 0.13).abs() < 1e-12, "{}", s.values.at(0, node));
        assert_eq!(s.policy[node], 0);
        // at the origin mode 0 switches into the goal
        let o = grid.axes()[0].nearest(0.0).unwrap();
        assert_eq!(s.values.at(0, o), 0.0);
        assert_eq!(s.policy[o], 1);
    }

    #[test]
    fn bad_switches_are_reported() {
        let grid = Grid::new(vec![Axis::uniform(-1.0, 1.0, 5).unwrap()]).unwrap();
        for (bad, cost, to) in [(vec![sw(5, -1.0, 1)], -1.0, 1), (vec![sw(5, 0.0, 7)], 0.0, 7)] {
            let p = Switching {
                grid: grid.clone(),
                step: 0.5,
                switches: vec![bad, vec![], vec![]],
                goal_mode: 0,
                goal_tol: 0.0,
                closure: true,
            };
            let e = Solver::new(SolverSettings::default()).unwrap().solve(&p, &mut Silent).unwrap_err();
            assert_eq!(e, DpError::BadSwitch { mode: 0, label: 5, to_mode: to, cost });
        }
    }
}
