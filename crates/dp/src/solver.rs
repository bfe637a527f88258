//! The value-iteration loop: [`Solver`], the [`Solution`] it returns and why
//! it stopped ([`Termination`]). What stays fixed through a solve (node
//! classification, sweep orders, switch graph, compiled shifts) is set up
//! once in a [`SweepPlan`].

use std::time::{Duration, Instant};

use grid::{Grid, ValueTable};
use rayon::prelude::*;

use crate::bellman::{sweep_mode, update_node, Visit};
use crate::causal::CausalRows;
use crate::evaluate::{PolicyEvaluation, PolicyRecords};
use crate::order::fast_sweep_orders;
use crate::shift::CompiledShifts;
use crate::store::{InPlaceStore, JacobiStore};
use crate::switch::SwitchedModes;
use crate::{Checkpoint, DpError, HybridProblem, InfinityRule, Observer, Progress, SolverSettings, NO_ACTION};

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The residual fell below the tolerance.
    Converged,
    /// The iteration cap was reached first.
    MaxIterations,
    /// The observer asked to stop; the table holds the last full sweep
    /// (usable to warm-start; an upper bound of the fixed point with
    /// [`crate::InfinityRule::Strict`], whose Bellman operator is monotone,
    /// not necessarily with renormalised reads).
    Cancelled,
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
    /// How the values are read between nodes: the rule they were solved
    /// with ([`crate::SolverSettings::infinity`]).
    pub infinity: InfinityRule,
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
        self.run(problem, initial, 0, observer)
    }

    /// Continue a solve from a checkpoint ([`Observer::on_checkpoint`]) of
    /// this solver. The sweeps that follow are the ones the interrupted solve
    /// would have done (the same orders; the Bellman sweeps rebuild the
    /// policy), so the result is the uninterrupted solve's, bit for bit;
    /// `iterations` of the solution counts from the start of the first solve.
    ///
    /// # Errors
    /// As [`Solver::solve_from`]; [`DpError::InitialMismatch`] for a
    /// checkpoint of another shape.
    pub fn resume<P: HybridProblem>(
        &self,
        problem: &P,
        checkpoint: &Checkpoint,
        observer: &mut dyn Observer,
    ) -> Result<Solution, DpError> {
        let m = problem.n_modes();
        let grid = problem.grid();
        let values = ValueTable::new(grid.clone(), m.max(1), checkpoint.values.clone()).map_err(|_| {
            DpError::InitialMismatch {
                got_modes: checkpoint.values.len() / grid.len().max(1),
                got_nodes: grid.len(),
                modes: m,
                nodes: grid.len(),
            }
        })?;
        self.run(problem, Some(&values), checkpoint.iterations, observer)
    }

    fn run<P: HybridProblem>(
        &self,
        problem: &P,
        initial: Option<&ValueTable>,
        first_iteration: usize,
        observer: &mut dyn Observer,
    ) -> Result<Solution, DpError> {
        let start = Instant::now();
        check_shape(problem, initial)?;
        let plan = SweepPlan::new(problem, self.settings.infinity)?;
        let (m, n) = (plan.m, plan.n);
        let mut values = plan.initial_values(initial);
        let mut policy: Vec<u32> = (0..m * n).into_par_iter().map(|_| NO_ACTION).collect();
        // the causal row schedule sweeps in place: no second table to fill and copy after
        // every sweep (24.6 MB on the 15-trim grid)
        let in_place = plan.causal.is_some();
        let mut next = if in_place { Vec::new() } else { values.clone() };
        let mut iterations = first_iteration;
        let mut residual = f64::INFINITY;
        let mut termination = Termination::MaxIterations;
        // modified policy iteration: between Bellman sweeps, cheap sweeps
        // that apply only the minimising action of the last Bellman sweep
        // finish the geometric tail (when the action records fit the budget).
        // Not with switches: there a Bellman sweep interpolates about once
        // per value, as an evaluation sweep does
        // Not with the causal row schedule either: its first sweep is exact
        let mut records = PolicyRecords::new(m, n, plan.switched.is_none() && plan.causal.is_none(), &plan.shifts);
        debug_assert!(!in_place || !records.recording(), "policy evaluation sweeps need the second table");

        while iterations < self.settings.max_iterations {
            let (sweep_residual, finite) = if in_place {
                self.bellman_sweep(problem, &plan, iterations, &[], &mut values, &mut policy, &mut records)?
            } else {
                let r =
                    self.bellman_sweep(problem, &plan, iterations, &values, &mut next, &mut policy, &mut records)?;
                std::mem::swap(&mut values, &mut next);
                next.copy_from_slice(&values);
                r
            };
            residual = sweep_residual;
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
            if records.recording() && iterations < self.settings.max_iterations {
                let pe = plan.evaluation(&records, self.settings.infinity);
                if self.settings.parallel {
                    // `next` is a copy of `values` here, and stays one
                    pe.run(&mut values, Some(&mut next), residual, self.settings.tolerance);
                } else {
                    pe.run(&mut values, None, residual, self.settings.tolerance);
                    next.copy_from_slice(&values);
                }
            }
            if iterations < self.settings.max_iterations && observer.checkpoint_due(iterations) {
                let cp = Checkpoint { iterations, values: values.clone(), policy: policy.clone(), aux: Vec::new() };
                observer.on_checkpoint(&cp);
            }
        }
        let values = ValueTable::new(plan.grid.clone(), m, values).expect("solver keeps values finite or +inf");
        Ok(Solution {
            values,
            policy,
            iterations,
            residual,
            termination,
            wall: start.elapsed(),
            infinity: self.settings.infinity,
        })
    }

    /// One Bellman sweep of every mode into `next`, from `values` (the last
    /// sweep; `next` starts as a copy of it): block-Jacobi across modes in
    /// parallel, Gauss-Seidel across modes, or node by node over all modes
    /// with the switch closure. Returns (residual, finite count); the first
    /// error in mode order.
    #[allow(clippy::too_many_arguments)]
    fn bellman_sweep<P: HybridProblem>(
        &self,
        problem: &P,
        plan: &SweepPlan<'_>,
        iteration: usize,
        values: &[f64],
        next: &mut [f64],
        policy: &mut [u32],
        records: &mut PolicyRecords,
    ) -> Result<(f64, usize), DpError> {
        let (m, n) = (plan.m, plan.n);
        let rule = self.settings.infinity;
        let reverse = iteration % 2 == 1;
        if let Some(causal) = &plan.causal {
            let grid = plan.grid;
            let mut coords = [0.0; 2];
            return causal.sweep(
                grid,
                &plan.shifts,
                next,
                policy,
                &plan.fixed,
                rule,
                self.settings.parallel,
                |mode, node, store, pol| {
                    grid.node_coords(node, &mut coords);
                    update_node(problem, mode, node, store, pol, None, &coords)
                },
            );
        }
        let results: Vec<Result<(f64, usize), DpError>> = if let Some(sw) = &plan.switched {
            vec![sw.sweep(problem, next, policy, &plan.fixed, plan.fast_order(iteration), reverse, rule)]
        } else if self.settings.parallel {
            let st_blocks = records.per_mode(m, n);
            next.par_chunks_mut(n)
                .zip(policy.par_chunks_mut(n))
                .zip(st_blocks)
                .enumerate()
                .map(|(mode, ((block, pol), (st, sr)))| {
                    let mut store = JacobiStore { old: values, block, mode, n, rule };
                    let fx = &plan.fixed[mode * n..(mode + 1) * n];
                    let sh = plan.shifts.mode(mode);
                    sweep_mode(problem, mode, &mut store, pol, st, sr, fx, sh, plan.visit(mode, iteration))
                })
                .collect()
        } else {
            let mut st_blocks = records.per_mode(m, n).into_iter();
            (0..m)
                .map(|mode| {
                    let mut store = InPlaceStore { all: &mut *next, mode, n, rule };
                    let fx = &plan.fixed[mode * n..(mode + 1) * n];
                    let pol = &mut policy[mode * n..(mode + 1) * n];
                    let (st, sr) = st_blocks.next().unwrap_or((None, None));
                    let sh = plan.shifts.mode(mode);
                    sweep_mode(problem, mode, &mut store, pol, st, sr, fx, sh, plan.visit(mode, iteration))
                })
                .collect()
        };
        let mut finite = 0;
        let mut residual: f64 = 0.0;
        for r in results {
            let (res, fin) = r?;
            residual = residual.max(res);
            finite += fin;
        }
        Ok((residual, finite))
    }
}

/// Check that the problem has modes and that a warm-start table fits it.
fn check_shape<P: HybridProblem>(problem: &P, initial: Option<&ValueTable>) -> Result<(), DpError> {
    let m = problem.n_modes();
    if m == 0 {
        return Err(DpError::NoModes);
    }
    let n = problem.grid().len();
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
    Ok(())
}

/// What stays fixed through a solve: the node classification, the sweep
/// orders, the switch graph and the translation fast path.
struct SweepPlan<'a> {
    /// The problem's grid.
    grid: &'a Grid,
    /// Number of modes.
    m: usize,
    /// Nodes per mode.
    n: usize,
    /// Per `(mode, node)`, mode-major: the terminal cost of a goal node,
    /// `inf` on an inadmissible node, `None` on the nodes the sweeps update.
    fixed: Vec<Option<f64>>,
    /// Per mode, its nodes by decreasing sweep key
    /// ([`HybridProblem::sweep_key`]), `None` when it has no keys.
    orders: Vec<Option<Vec<u32>>>,
    /// The fast-sweeping orders ([`fast_sweep_orders`]) that unkeyed modes
    /// and switched sweeps cycle through.
    fast: Vec<Vec<u32>>,
    /// The switch graph, `None` when no mode has switches.
    switched: Option<SwitchedModes>,
    /// The translation fast path (for no mode when there are switches).
    shifts: CompiledShifts,
    /// Per mode on a two-axis grid with a sweep key: whether the row sweeps
    /// ([`crate::rows`]) visit axis 0 and axis 1 backward (the direction in
    /// which the key falls, as its order does).
    key_rows: Vec<Option<(bool, bool)>>,
    /// The causal row schedule across modes ([`crate::causal`]), when
    /// every action moves downstream along axis 0.
    causal: Option<CausalRows>,
}

impl<'a> SweepPlan<'a> {
    /// Classify the nodes, sort the sweep orders, check the switches and
    /// compile the shifts.
    fn new<P: HybridProblem>(problem: &'a P, rule: InfinityRule) -> Result<Self, DpError> {
        let grid = problem.grid();
        let (m, n) = (problem.n_modes(), grid.len());
        // instantaneous switches: node-by-node sweeps with the switch closure
        let switched = SwitchedModes::new(problem)?;
        let shifts = if switched.is_some() {
            CompiledShifts::none(m, grid.dim(), rule)
        } else {
            CompiledShifts::compile(problem, grid, rule)
        };
        let causal = CausalRows::detect(grid, &shifts, rule, switched.is_some());
        // the causal row schedule needs no per-mode orders
        let (fixed, orders) = classify_nodes(problem, causal.is_none());
        // fast sweeping (Zhao 2005): unkeyed modes (and switched sweeps)
        // cycle through the 2^d orderings that reverse a subset of the axes
        let unkeyed = causal.is_none() && (orders.iter().any(|o| o.is_none()) || switched.is_some());
        let fast = fast_sweep_orders(grid, unkeyed);
        let key_rows = (0..m).map(|mode| key_rows(problem, mode, orders[mode].is_some())).collect();
        Ok(SweepPlan { grid, m, n, fixed, orders, fast, switched, shifts, key_rows, causal })
    }

    /// How sweep `iteration` visits the nodes of `mode`.
    fn visit(&self, mode: usize, iteration: usize) -> Visit<'_> {
        Visit { order: self.order(mode, iteration), reverse: iteration % 2 == 1, rows: self.rows(mode, iteration) }
    }

    /// The row directions of `mode` in sweep `iteration` on a two-axis
    /// grid: the sweep key's, else the fast-sweeping order's.
    fn rows(&self, mode: usize, iteration: usize) -> Option<(bool, bool)> {
        if self.grid.dim() != 2 {
            return None;
        }
        match self.key_rows[mode] {
            Some(r) => Some(r),
            None if self.orders[mode].is_none() && !self.fast.is_empty() => {
                let mask = iteration % self.fast.len();
                Some((mask & 1 == 1, mask & 2 == 2))
            }
            None => None,
        }
    }

    /// The starting table: `initial` (or `inf`) with the fixed values set.
    fn initial_values(&self, initial: Option<&ValueTable>) -> Vec<f64> {
        // (on all threads, as `classify_nodes`)
        let fixed = self.fixed.par_iter();
        match initial {
            Some(t) => fixed.zip(t.values().par_iter()).map(|(f, &v)| f.unwrap_or(v)).collect(),
            None => fixed.map(|f| f.unwrap_or(f64::INFINITY)).collect(),
        }
    }

    /// The fast-sweeping order of sweep `iteration`, `None` if there are none.
    fn fast_order(&self, iteration: usize) -> Option<&[u32]> {
        if self.fast.is_empty() {
            None
        } else {
            Some(self.fast[iteration % self.fast.len()].as_slice())
        }
    }

    /// The node order of `mode` in sweep `iteration`: its sweep-key order,
    /// else the fast-sweeping order, else `None` (natural order).
    fn order(&self, mode: usize, iteration: usize) -> Option<&[u32]> {
        match &self.orders[mode] {
            Some(o) => Some(o.as_slice()),
            None => self.fast_order(iteration),
        }
    }

    /// The policy evaluation sweeps over `records`.
    fn evaluation<'r>(&'r self, records: &'r PolicyRecords, rule: InfinityRule) -> PolicyEvaluation<'r> {
        PolicyEvaluation {
            grid: self.grid,
            steps: &records.steps,
            fixed: &self.fixed,
            orders: &self.orders,
            fast: &self.fast,
            shifts: &self.shifts,
            shift_steps: &records.shift_steps,
            rule,
            n: self.n,
            key_rows: &self.key_rows,
        }
    }
}

/// On a two-axis grid, the directions in which a keyed mode's row sweeps
/// visit each axis: backward where the sweep key grows along it (the key
/// order visits larger keys first), from the key at the first nodes.
fn key_rows<P: HybridProblem>(problem: &P, mode: usize, keyed: bool) -> Option<(bool, bool)> {
    let grid = problem.grid();
    if !keyed || grid.dim() != 2 || grid.axes().iter().any(|a| a.len() < 2) {
        return None;
    }
    let key = |node: usize| {
        let mut c = [0.0; 2];
        grid.node_coords(node, &mut c);
        problem.sweep_key(mode, &c)
    };
    let (k0, k_axis0, k_axis1) = (key(0)?, key(grid.strides()[0])?, key(grid.strides()[1])?);
    Some((k_axis0 > k0, k_axis1 > k0))
}

/// Per `(mode, node)`, the fixed value of goal and inadmissible nodes; per
/// mode, when `keyed`, its nodes by decreasing sweep key if it has keys for
/// all of them.
fn classify_nodes<P: HybridProblem>(problem: &P, keyed: bool) -> (Vec<Option<f64>>, Vec<Option<Vec<u32>>>) {
    let grid = problem.grid();
    let (m, n) = (problem.n_modes(), grid.len());
    // the terminal or inadmissible value of every (mode, node), on all threads: the table is
    // written where it is computed (its first touch is a good part of a large grid's set-up)
    let fixed: Vec<Option<f64>> = (0..m * n)
        .into_par_iter()
        .map_init(
            || vec![0.0; grid.dim()],
            |coords, at| {
                let (mode, node) = (at / n, at % n);
                grid.node_coords(node, coords);
                match problem.terminal(mode, coords) {
                    Some(c) => Some(c),
                    None if !problem.admissible(mode, coords) => Some(f64::INFINITY),
                    None => None,
                }
            },
        )
        .collect();
    // modes in parallel: the sweep keys (a mode without a key at some node has no order) and the sort
    let orders: Vec<Option<Vec<u32>>> = (0..m)
        .into_par_iter()
        .map(|mode| {
            if !keyed {
                return None;
            }
            let mut coords = vec![0.0; grid.dim()];
            let mut keys: Vec<(f64, u32)> = Vec::with_capacity(n);
            for node in 0..n {
                grid.node_coords(node, &mut coords);
                keys.push((problem.sweep_key(mode, &coords)?, node as u32));
            }
            keys.sort_by(|a, b| b.0.total_cmp(&a.0));
            Some(keys.into_iter().map(|(_, i)| i).collect())
        })
        .collect();
    (fixed, orders)
}
