//! Value iteration for horizontal-plane maneuver automata.
//!
//! [`solve`] is the entry point for any [`MaProblem`]: it runs the
//! horizontal-plane kernel where it applies and the generic
//! [`dp::Solver`] otherwise, with the same answers (the kernel is tested
//! against the generic path in `tests/plane.rs`).
//!
//! # The kernel
//! In the horizontal plane a coasting step or a maneuver from a grid node
//! moves the pose by a displacement that depends only on the trim, the step
//! and the node's heading, never on its position (the automaton is
//! invariant to translation). So within one heading slice every node has
//! the same successor offset, and on each position axis the cell and weight
//! of `x_i + dx` depend only on `(i, dx)`: the kernel tabulates them once per
//! axis, move and heading (a few MB), and a sweep reads each successor from
//! two table entries and eight corners, with no trigonometry and no search
//! (the axes may be non-uniform, e.g. geometric about the goal). The goal
//! capture of every coasting step ([`crate::capture`]) does not change from
//! sweep to sweep and is computed once. Sweeps are Gauss-Seidel in place
//! (values shared as atomics), split over the threads by bands of y that go
//! through the rows of x in step, each a row behind the band before it
//! (`Kernel::sweep_run`), so that two threads converge in the sweeps of one.
//!
//! Three things make it converge in few sweeps. Each heading slice is swept
//! in the causal order of its direction of travel (`Kernel::sweep`): a
//! straight run is settled in one sweep, where the four alternating
//! directions of fast sweeping served each heading in one sweep of four
//! (the 72-slice grid, maneuver 2 -> 1 lost: 8-10 sweeps instead of 13-15). A short
//! coasting step lands in a cell of which its own node is a corner, and the kernel solves that
//! node's equation `J = c + w J + rest` for `J` instead of iterating it
//! (`Kernel::total`). And once at most a quarter of the nodes are still
//! `inf` after a sweep, passes over those nodes alone settle the set of
//! finite values (`Kernel::settle_finite`) instead of whole sweeps finding
//! one more link of each chain at a time.
//!
//! # The lower bound
//! Every move costs at least `kappa` per foot of straight-line displacement
//! (the least cost per foot over the coasting steps, the maneuvers and, for
//! a step cut at the goal entry, the trims' cost rate over speed). So
//! `B(x, y) = kappa * max(0, |(x, y)| - r)`, with `r` the goal radius, is
//! below every value: it is 0 at the goal, `inf` is above it, and it is
//! convex, so a trilinear read of values above it is above its value at the
//! landing point (Jensen), and `cost + B(landing) >= B(node)`. A Bellman
//! update skips every move whose `cost + B(landing)` is already no better
//! than the node's stored value, before its eight-corner read; the skipped
//! moves could not have won, so the table is the same. (A start below the
//! bound, such as a warm start from another automaton's table, switches the
//! pruning off.)
//!
//! It applies to a horizontal-plane problem on a 3-axis grid whose third
//! axis is a periodic heading axis of period 360 deg, with a coasting rule
//! of fixed steps ([`CoastRule::Fixed`] or [`CoastRule::Geometric`]) and the
//! strict infinity rule. Anything else goes to the generic solver (which
//! refuses [`Reads::Causal`], the kernel's alone).

// a mode index addresses several tables at once (values, choices, moves)
#![allow(clippy::needless_range_loop)]

use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};
use std::time::Instant;

use automaton::Kinematics;
use dp::{
    Checkpoint, DpError, HybridProblem, InfinityRule, Observer, Progress, Solution, Solver, SolverSettings,
    Termination, NO_ACTION,
};
use grid::{Grid, ValueTable};
use rayon::prelude::*;

use crate::capture::{first_entry, CAPTURE_MIN_S};
use crate::ma::{coast, CoastRule, MaProblem, Reads, COAST};

mod reads;
mod sweep;

/// Developer override: the number of policy-evaluation sweeps the kernel runs
/// between Bellman sweeps (default [`PE_SWEEPS`]). It changes how a solve converges, so
/// `cargo xtask casestudy --bless` refuses to run while it is set (the one
/// list of such overrides is `xtask/src/overrides.rs`).
pub const PE_SWEEPS_ENV: &str = "VFG_PLANE_PE";

/// Most policy-evaluation sweeps between two Bellman sweeps of the kernel
/// (they stop earlier once their change falls below a tenth of the Bellman
/// residual). Measured on the 72-slice grid (now `examples/lateral-mission-grid.toml`) before the
/// kernel solved each node's own equation (solve s / Bellman sweeps, nominal
/// and left-turn-only automata): 6 sweeps 1.10 / 13 and 1.13 / 20; 12: 0.95
/// / 18 (left turns); 24: 0.91 / 12 and 0.87 / 16; 48 and 100 no faster.
/// With the own equation solved (eleventh session, one thread, three
/// single losses): 3, 6 and 12 sweeps take 12-16, 11-15 and 11-13 Bellman
/// sweeps, within the machine's noise of each other in wall time. It stays
/// at 6.
pub const PE_SWEEPS: usize = 6;

/// Solve `problem` with `solver`'s settings: the horizontal-plane kernel
/// where it applies, the generic solver otherwise.
///
/// # Errors
/// As [`Solver::solve`].
pub fn solve(problem: &MaProblem<'_>, solver: &Solver, observer: &mut dyn Observer) -> Result<Solution, DpError> {
    solve_from(problem, solver, None, observer)
}

/// [`solve`], warm-started from `initial` (see [`Solver::solve_from`]): a
/// table pointwise at or above the fixed point converges to it, usually in
/// fewer sweeps than from `J = inf` (recalculation, [`crate::recalc`]).
/// Goal and inadmissible nodes keep their fixed values whatever `initial`
/// holds there.
///
/// # Errors
/// As [`Solver::solve_from`], including a table whose shape does not fit.
pub fn solve_from(
    problem: &MaProblem<'_>,
    solver: &Solver,
    initial: Option<&ValueTable>,
    observer: &mut dyn Observer,
) -> Result<Solution, DpError> {
    let t0 = Instant::now();
    match Kernel::new(problem, solver.settings()) {
        Some(k) => {
            if std::env::var_os("VFG_DEBUG_PLANE").is_some() {
                eprintln!("kernel set up in {:.3} s", t0.elapsed().as_secs_f64());
            }
            let (m, n) = (problem.n_modes(), problem.grid().len());
            if let Some(t) = initial {
                check_start_shape(problem, t.grid().len(), &[t.values().len()])?;
            }
            let start = Checkpoint {
                iterations: 0,
                values: initial.map_or_else(|| vec![f64::INFINITY; m * n], |t| t.values().to_vec()),
                policy: vec![NO_ACTION; m * n],
                aux: vec![NONE; m * n],
            };
            k.run(solver.settings(), start, observer)
        }
        None => {
            causal_needs_kernel(problem, solver.settings())?;
            solver.solve_from(problem, initial, observer)
        }
    }
}

/// Error unless a start of the kernel fits `problem`: its grid has `nodes`
/// nodes, the problem's, and each of its `channels` (values; for a
/// checkpoint also policy and solver state) holds one entry per (mode, node).
fn check_start_shape(problem: &MaProblem<'_>, nodes: usize, channels: &[usize]) -> Result<(), DpError> {
    let (modes, n) = (problem.n_modes(), problem.grid().len());
    if nodes != n || channels.iter().any(|&c| c != modes * n) {
        let values = channels.first().copied().unwrap_or(0);
        return Err(DpError::InitialMismatch { got_modes: values / n.max(1), got_nodes: n, modes, nodes: n });
    }
    Ok(())
}

/// [`solve`] continued from a checkpoint that it handed to the observer
/// (see [`Solver::resume`]). With one worker thread (or on the generic
/// solver's path) the result is the uninterrupted solve's, bit for bit; with
/// more, a band of the kernel can read newer values of the band before it
/// than one thread would (`Kernel::sweep_run`), so runs need not agree bit
/// for bit, but every one converges to the fixed point.
///
/// # Errors
/// As [`Solver::resume`], including a checkpoint of another shape.
pub fn resume(
    problem: &MaProblem<'_>,
    solver: &Solver,
    checkpoint: &Checkpoint,
    observer: &mut dyn Observer,
) -> Result<Solution, DpError> {
    match Kernel::new(problem, solver.settings()) {
        Some(k) => {
            let c = checkpoint;
            check_start_shape(problem, problem.grid().len(), &[c.values.len(), c.policy.len(), c.aux.len()])?;
            k.run(solver.settings(), c.clone(), observer)
        }
        None => {
            causal_needs_kernel(problem, solver.settings())?;
            solver.resume(problem, checkpoint, observer)
        }
    }
}

/// Error when `problem` asks for [`Reads::Causal`] and the kernel does not
/// apply: the generic solver has no causal reads.
fn causal_needs_kernel(problem: &MaProblem<'_>, settings: &SolverSettings) -> Result<(), DpError> {
    if problem.reads() == Reads::Causal && !applies(problem, settings) {
        return Err(DpError::Unsupported(
            "causal reads need the horizontal-plane kernel: a 3-axis grid (x, y, periodic heading of 360 deg), \
             a fixed or geometric coasting rule and the strict infinity rule; use blend reads otherwise"
                .into(),
        ));
    }
    Ok(())
}

/// Whether [`solve`] takes the horizontal-plane kernel for `problem` under `settings`.
pub fn uses_kernel(problem: &MaProblem<'_>, settings: &SolverSettings) -> bool {
    applies(problem, settings)
}

fn applies(problem: &MaProblem<'_>, settings: &SolverSettings) -> bool {
    let g = problem.grid();
    problem.automaton().kinematics() == Kinematics::HorizontalPlane
        && g.dim() == 3
        && g.axes()[2].period() == Some(360.0)
        && g.axes()[0].period().is_none()
        && g.axes()[1].period().is_none()
        && matches!(problem.coast_rule(), CoastRule::Fixed(_) | CoastRule::Geometric { .. })
        && settings.infinity == InfinityRule::Strict
}

/// Cell of `x_i + d` on a position axis: lower breakpoint and fraction, or
/// `lo == OUT` outside the domain.
#[derive(Debug, Clone, Copy)]
struct Cell1 {
    lo: u32,
    hi: u32,
    t: f64,
}

const OUT: u32 = u32::MAX;

/// Stored choice of a node's mode: a move index, the capture, a switch
/// (`SWITCH + index`) or none.
const CAPTURE: u32 = 0xFFFF_0000;
const SWITCH: u32 = 0xFFFE_0000;
const NONE: u32 = u32::MAX;

/// One move (a coasting step or a maneuver with a duration) out of a mode.
struct Move {
    label: u32,
    cost: f64,
    /// Coasting step length, s (coasts only: capture cuts the steps at or past the entry).
    tau: Option<f64>,
    to_mode: usize,
    /// Row of this move's tables: `row * nk + k` for heading slice `k`.
    row: usize,
}

/// An instantaneous switch `from -> to` at `cost`.
#[derive(Clone, Copy)]
struct Sw {
    from: usize,
    to: usize,
    cost: f64,
    label: u32,
}

struct Kernel<'p, 'a> {
    problem: &'p MaProblem<'a>,
    m: usize,
    nx: usize,
    ny: usize,
    nk: usize,
    n: usize,
    moves: Vec<Vec<Move>>,
    /// Per `(row, i, k)` and `(row, j, k)`: the cells on x and y (heading
    /// innermost, the order of the sweep).
    xs: Vec<Cell1>,
    ys: Vec<Cell1>,
    /// Per `(row, k)`: the heading cell.
    hs: Vec<Cell1>,
    /// Per `(row, k)`: the displacement and the heading after the move,
    /// for the goal test of the landing.
    disp: Vec<[f64; 3]>,
    switches: Vec<Sw>,
    /// Least switch cost from each mode into a goal trim (0 for a goal trim).
    to_goal: Vec<f64>,
    /// Capture time of the coasting steps per `(mode, node)` (inf: none).
    entry: Vec<f64>,
    /// Terminal value per `(mode, node)`.
    fixed: Vec<Option<f64>>,
    goal_r2: f64,
    /// The pruning bound `kappa * max(0, |(x, y)| - lb_tol)` under every value (module
    /// docs, "The lower bound"); `kappa = 0` prunes nothing.
    kappa: f64,
    lb_tol: f64,
    /// Per `(row, k)`: whether the heading after the move is within the goal's
    /// heading tolerance.
    goal_heading: Vec<bool>,
    /// [`Reads::Causal`]: a move's total is at least the largest value it reads, or where the
    /// landing cell straddles a jump, its cost plus the blend of the high side.
    causal: bool,
    /// Least cost per ft and per degree of the automaton (`ma::least_cost_rates`), for the
    /// crossing cost of a landing cell ([`Reads::JUMP_FACTOR`]).
    per_ft: f64,
    per_deg: f64,
    /// Cell widths of the x, y (ft) and heading (deg) axes by lower breakpoint (the last
    /// repeats the one before; the heading's last is the periodic wrap).
    widths: [Vec<f64>; 3],
    /// The x and y breakpoints, ft.
    px: Vec<f64>,
    py: Vec<f64>,
    /// Runs of heading slices `k0..k1` with one causal order `(rev_x, rev_y)`.
    runs: Vec<(usize, usize, bool, bool)>,
}

/// Every move of every trim (coasting steps, then timed maneuvers) and the
/// instantaneous switches; per move row, per heading of the grid, the
/// displacement `(dx, dy)` and the heading after the move.
#[allow(clippy::type_complexity)]
fn moves_of(problem: &MaProblem<'_>) -> (Vec<Vec<Move>>, Vec<Sw>, Vec<Vec<[f64; 3]>>) {
    let a = problem.automaton();
    let m = a.n_trims();
    let psi = problem.grid().axes()[2].points();
    let mut moves: Vec<Vec<Move>> = (0..m).map(|_| Vec::new()).collect();
    let mut disp_rows: Vec<Vec<[f64; 3]>> = Vec::new(); // per row: per k (dx, dy, heading after)
    for (q, trim) in a.trims().iter().enumerate() {
        if trim.velocity != 0.0 || trim.turn_rate_deg_s != 0.0 {
            for &tau in problem.coast_steps(q) {
                let row = disp_rows.len();
                disp_rows.push(
                    psi.iter()
                        .map(|&h| {
                            let mut out = [0.0; 3];
                            coast(Kinematics::HorizontalPlane, trim, &[0.0, 0.0, h], tau, &mut out);
                            [out[0], out[1], h + trim.turn_rate_deg_s * tau]
                        })
                        .collect(),
                );
                let cost = trim.coast_cost_rate * tau;
                moves[q].push(Move { label: COAST, cost, tau: Some(tau), to_mode: q, row });
            }
        }
    }
    let mut switches = Vec::new();
    for q in 0..m {
        for e in problem.edges_from(q) {
            if e.is_switch() {
                switches.push(Sw { from: q, to: e.to_mode, cost: e.cost, label: e.label });
                continue;
            }
            let row = disp_rows.len();
            disp_rows.push(
                psi.iter()
                    .map(|&h| {
                        let (sn, cs) = h.to_radians().sin_cos();
                        let (f, l) = (e.d[0], e.d[1]);
                        [f * cs - l * sn, f * sn + l * cs, h + e.heading_change_deg]
                    })
                    .collect(),
            );
            moves[q].push(Move { label: e.label, cost: e.cost, tau: None, to_mode: e.to_mode, row });
        }
    }
    (moves, switches, disp_rows)
}

/// Per move row and heading slice, where a move lands on each axis (translation invariance):
/// the x cells per `(row, i, k)`, the y cells per `(row, j, k)`, the heading cell and the
/// displacement per `(row, k)`.
#[allow(clippy::type_complexity)]
fn landing_cells(g: &Grid, disp_rows: &[Vec<[f64; 3]>]) -> (Vec<Cell1>, Vec<Cell1>, Vec<Cell1>, Vec<[f64; 3]>) {
    let (ax, ay, ah) = (&g.axes()[0], &g.axes()[1], &g.axes()[2]);
    let (nx, ny, nk) = (ax.len(), ay.len(), ah.len());
    let rows = disp_rows.len();
    let mut xs = vec![Cell1 { lo: OUT, hi: OUT, t: 0.0 }; rows * nk * nx];
    let mut ys = vec![Cell1 { lo: OUT, hi: OUT, t: 0.0 }; rows * nk * ny];
    let mut hs = vec![Cell1 { lo: OUT, hi: OUT, t: 0.0 }; rows * nk];
    let mut disp = vec![[0.0; 3]; rows * nk];
    let cell = |c: Option<(usize, usize, f64)>| match c {
        Some((i, j, t)) => Cell1 { lo: i as u32, hi: j as u32, t },
        None => Cell1 { lo: OUT, hi: OUT, t: 0.0 },
    };
    for (row, per_k) in disp_rows.iter().enumerate() {
        for (k, d) in per_k.iter().enumerate() {
            let rk = row * nk + k;
            disp[rk] = *d;
            hs[rk] = cell(ah.locate(d[2]));
            for (i, &x) in ax.points().iter().enumerate() {
                xs[(row * nx + i) * nk + k] = cell(ax.locate(x + d[0]));
            }
            for (j, &y) in ay.points().iter().enumerate() {
                ys[(row * ny + j) * nk + k] = cell(ay.locate(y + d[1]));
            }
        }
    }
    (xs, ys, hs, disp)
}

/// Per `(mode, node)`: the terminal value, and the capture time of the coasting steps (inf:
/// none).
fn terminal_and_capture(problem: &MaProblem<'_>) -> (Vec<Option<f64>>, Vec<f64>) {
    let (a, g) = (problem.automaton(), problem.grid());
    let (m, n) = (a.n_trims(), g.len());
    let capture = problem.capture_set();
    let mut fixed = vec![None; m * n];
    let mut entry = vec![f64::INFINITY; m * n];
    fixed.par_chunks_mut(n).zip(entry.par_chunks_mut(n)).enumerate().for_each(|(q, (fx, en))| {
        let trim = &a.trims()[q];
        let longest = problem.coast_steps(q).last().copied().unwrap_or(0.0);
        let mut c = [0.0; 3];
        for node in 0..n {
            g.node_coords(node, &mut c);
            fx[node] = problem.terminal(q, &c);
            if let Some(gs) = capture {
                if let Some(t) = first_entry(gs, &c, trim.velocity, trim.turn_rate_deg_s, longest) {
                    if t > CAPTURE_MIN_S {
                        en[node] = t;
                    }
                }
            }
        }
    });
    (fixed, entry)
}

impl<'p, 'a> Kernel<'p, 'a> {
    fn new(problem: &'p MaProblem<'a>, settings: &SolverSettings) -> Option<Self> {
        if !applies(problem, settings) {
            return None;
        }
        let g = problem.grid();
        let (nx, ny, nk) = (g.axes()[0].len(), g.axes()[1].len(), g.axes()[2].len());
        let m = problem.automaton().n_trims();
        let (moves, switches, disp_rows) = moves_of(problem);
        let good = |c: f64| c.is_finite() && c >= 0.0;
        if !moves.iter().flatten().all(|mv| good(mv.cost)) || !switches.iter().all(|s| good(s.cost)) {
            return None; // the generic solver reports bad costs
        }
        let (xs, ys, hs, disp) = landing_cells(g, &disp_rows);
        let to_goal = problem.switch_cost_to_goal().to_vec();
        let (fixed, entry) = terminal_and_capture(problem);
        let dp_goal = problem.dp_goal();
        let kappa = cost_per_ft(problem, &moves, &disp_rows);
        // every terminal node lies within lb_tol of the goal, where the bound is 0
        let lb_tol = {
            let mut c = [0.0; 3];
            let mut r: f64 = dp_goal.position_tolerance;
            for (at, f) in fixed.iter().enumerate() {
                if f.is_some_and(f64::is_finite) {
                    g.node_coords(at % g.len(), &mut c);
                    r = r.max(c[0].hypot(c[1]));
                }
            }
            r
        };
        let (per_ft, per_deg) = crate::ma::least_cost_rates(problem.automaton());
        let goal_heading =
            disp.iter().map(|d| crate::capture::heading_error_deg(d[2]) <= dp_goal.heading_tolerance_deg).collect();
        Some(Self {
            problem,
            m,
            nx,
            ny,
            nk,
            n: g.len(),
            moves,
            xs,
            ys,
            hs,
            disp,
            switches,
            to_goal,
            entry,
            fixed,
            goal_r2: dp_goal.position_tolerance * dp_goal.position_tolerance,
            kappa,
            lb_tol,
            goal_heading,
            causal: problem.reads() == Reads::Causal,
            per_ft,
            per_deg,
            widths: std::array::from_fn(|d| {
                let ax = &g.axes()[d];
                let n = ax.len();
                (0..n).map(|i| ax.cell_width(if d < 2 { i.min(n.saturating_sub(2)) } else { i })).collect()
            }),
            px: g.axes()[0].points().to_vec(),
            py: g.axes()[1].points().to_vec(),
            runs: sweep::heading_runs(g.axes()[2].points()),
        })
    }

    /// The `(x, y, heading)` indices of `node` (storage order: heading innermost).
    #[inline]
    fn ijk(&self, node: usize) -> (usize, usize, usize) {
        (node / (self.ny * self.nk), (node / self.nk) % self.ny, node % self.nk)
    }

    /// The pruning bound at `node`.
    fn bound_at(&self, node: usize) -> f64 {
        let (i, j, _) = self.ijk(node);
        let r = self.px[i].hypot(self.py[j]);
        self.kappa * (r - self.lb_tol).max(0.0)
    }

    /// Iterate from `from` (values, policy labels and move choices; the
    /// fixed values of goal and inadmissible nodes override its values).
    fn run(
        mut self,
        settings: &SolverSettings,
        from: Checkpoint,
        observer: &mut dyn Observer,
    ) -> Result<Solution, DpError> {
        let start = Instant::now();
        let (m, n) = (self.m, self.n);
        // the bound holds for every iterate only if it holds for the start
        // (a warm start of another automaton need not satisfy it)
        if self.kappa > 0.0 {
            let below = from
                .values
                .par_iter()
                .enumerate()
                .any(|(at, &v)| self.fixed[at].is_none() && v < self.bound_at(at % n) * (1.0 - 1e-12) - 1e-12);
            if below {
                self.kappa = 0.0;
            }
        }
        let first_iteration = from.iterations;
        let values: Vec<AtomicU64> = from
            .values
            .iter()
            .enumerate()
            .map(|(i, &v)| AtomicU64::new(self.fixed[i].unwrap_or(v).to_bits()))
            .collect();
        let policy: Vec<AtomicU32> = from.policy.into_iter().map(AtomicU32::new).collect();
        let choice: Vec<AtomicU32> = from.aux.into_iter().map(AtomicU32::new).collect();
        let pe_max: usize = std::env::var(PE_SWEEPS_ENV).ok().and_then(|v| v.parse().ok()).unwrap_or(PE_SWEEPS);
        let mut iterations = first_iteration;
        let mut residual = f64::INFINITY;
        let termination = loop {
            if iterations >= settings.max_iterations {
                break Termination::MaxIterations;
            }
            iterations += 1;
            residual = self.sweep(&values, &policy, &choice, iterations, settings.parallel, true);
            if residual == f64::INFINITY {
                self.settle_finite(&values, &policy, &choice, settings.parallel);
            }
            // policy evaluation between Bellman sweeps: cheap sweeps that carry
            // the values along the current policy
            let t_pe = start.elapsed().as_secs_f64();
            let mut pe_done = 0;
            {
                for e in 0..pe_max {
                    pe_done += 1;
                    let r = self.sweep(&values, &policy, &choice, iterations + e + 1, settings.parallel, false);
                    if r < (0.1 * residual).max(settings.tolerance) {
                        break;
                    }
                }
            }
            let finite = if settings.parallel {
                values.par_iter().filter(|v| f64::from_bits(v.load(Ordering::Relaxed)).is_finite()).count()
            } else {
                values.iter().filter(|v| f64::from_bits(v.load(Ordering::Relaxed)).is_finite()).count()
            };
            if std::env::var_os("VFG_DEBUG_PLANE").is_some() {
                eprintln!(
                    "sweep {iterations}: residual {residual:.3e}, {finite} finite, at {:.2} s (pe {pe_done} from {t_pe:.2})",
                    start.elapsed().as_secs_f64()
                );
            }
            let progress = Progress { iteration: iterations, residual, finite, total: m * n, elapsed: start.elapsed() };
            if observer.on_sweep(&progress).is_break() {
                break Termination::Cancelled;
            }
            if residual < settings.tolerance {
                break Termination::Converged;
            }
            if iterations < settings.max_iterations && observer.checkpoint_due(iterations) {
                let load = |a: &[AtomicU32]| a.iter().map(|v| v.load(Ordering::Relaxed)).collect();
                observer.on_checkpoint(&Checkpoint {
                    iterations,
                    values: values.iter().map(|v| f64::from_bits(v.load(Ordering::Relaxed))).collect(),
                    policy: load(&policy),
                    aux: load(&choice),
                });
            }
        };
        let vals: Vec<f64> = values.into_iter().map(|v| f64::from_bits(v.into_inner())).collect();
        debug_assert!(vals.iter().all(|v| !v.is_nan()), "strict reads skip zero weights and costs are finite");
        let policy = policy.into_iter().map(AtomicU32::into_inner).collect();
        let values = ValueTable::new(self.problem.grid().clone(), m, vals).expect("shape checked");
        Ok(Solution {
            values,
            policy,
            iterations,
            residual,
            termination,
            wall: start.elapsed(),
            infinity: InfinityRule::Strict,
        })
    }

    /// After a Bellman sweep that made values finite: Bellman updates of the
    /// nodes that still hold an infinite value, and of those alone, in
    /// passes of alternating direction until a pass makes none finite, once
    /// they are at most a quarter of the nodes. A node becomes finite as soon
    /// as one of its moves reads only finite corners, which a whole sweep
    /// finds one link of a chain at a time: on the 72-slice grid after the loss
    /// of a maneuver the last 150 of 391,476 finite values took four whole
    /// sweeps, while a pass over the few thousand infinite nodes costs a few
    /// per cent of one. The updates are the ordinary ones (any order of them
    /// descends onto the same fixed point), so the set of finite values ends
    /// where the sweeps would have taken it, sooner.
    fn settle_finite(&self, values: &[AtomicU64], policy: &[AtomicU32], choice: &[AtomicU32], parallel: bool) {
        let (m, n) = (self.m, self.n);
        let open = |node: usize| {
            (0..m).any(|q| {
                let at = q * n + node;
                self.fixed[at].is_none() && f64::from_bits(values[at].load(Ordering::Relaxed)) == f64::INFINITY
            })
        };
        let mut list: Vec<u32> = if parallel {
            (0..n as u32).into_par_iter().filter(|&v| open(v as usize)).collect()
        } else {
            (0..n as u32).filter(|&v| open(v as usize)).collect()
        };
        if list.is_empty() || list.len() * 4 > n {
            return;
        }
        for pass in 0.. {
            let chunk = |nodes: &[u32]| {
                let (mut own, mut lab, mut ch) = (vec![0.0; m], vec![NO_ACTION; m], vec![NONE; m]);
                let mut visit = |node: u32| {
                    let node = node as usize;
                    self.update(values, policy, choice, node, self.ijk(node), &mut own, &mut lab, &mut ch);
                };
                if pass % 2 == 0 {
                    nodes.iter().for_each(|&v| visit(v));
                } else {
                    nodes.iter().rev().for_each(|&v| visit(v));
                }
            };
            if parallel {
                list.par_chunks(256).for_each(chunk);
            } else {
                chunk(&list);
            }
            let before = list.len();
            list.retain(|&v| open(v as usize));
            if list.len() == before || list.is_empty() {
                break;
            }
        }
    }

    /// Bellman update of every mode at one node; returns the largest change.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn update(
        &self,
        values: &[AtomicU64],
        policy: &[AtomicU32],
        choice: &[AtomicU32],
        node: usize,
        (i, j, k): (usize, usize, usize),
        own: &mut [f64],
        lab: &mut [u32],
        ch: &mut [u32],
    ) -> f64 {
        let n = self.n;
        for q in 0..self.m {
            // the iteration descends from inf (T is monotone and T(inf) <= inf), so the
            // current value bounds the update from above and prunes every move costing more
            let at = q * n + node;
            own[q] = f64::from_bits(values[at].load(Ordering::Relaxed));
            lab[q] = policy[at].load(Ordering::Relaxed);
            ch[q] = choice[at].load(Ordering::Relaxed);
            if self.fixed[at].is_some() {
                continue;
            }
            let entry = self.entry[q * n + node];
            for (mi, mv) in self.moves[q].iter().enumerate() {
                if let Some(tau) = mv.tau {
                    if tau >= entry {
                        continue;
                    }
                }
                if mv.cost >= own[q] {
                    continue;
                }
                let xy = self.landing_xy(mv, (i, j, k));
                if self.pruned(xy, own[q] - mv.cost) {
                    continue;
                }
                let total = self.total(values, mv, (i, j, k), q, own[q], xy);
                if total < own[q] {
                    if lab[q] == NO_ACTION || total < own[q] - dp::TIE {
                        lab[q] = mv.label;
                    }
                    own[q] = total;
                    ch[q] = mi as u32;
                }
            }
            if entry.is_finite() {
                let total = self.capture_value(values, q, node, entry);
                if total < own[q] {
                    if lab[q] == NO_ACTION || total < own[q] - dp::TIE {
                        lab[q] = COAST;
                    }
                    own[q] = total;
                    ch[q] = CAPTURE;
                }
            }
        }
        // the switch closure (Bellman-Ford over the few modes)
        for _ in 0..self.m {
            let mut changed = false;
            for (si, s) in self.switches.iter().enumerate() {
                if self.fixed[s.from * n + node].is_some() {
                    continue;
                }
                let c = s.cost + own[s.to];
                if c < own[s.from] {
                    own[s.from] = c;
                    lab[s.from] = s.label;
                    ch[s.from] = SWITCH + si as u32;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        for q in 0..self.m {
            choice[q * n + node].store(ch[q], Ordering::Relaxed);
        }
        self.lower(values, Some((policy, lab)), node, own)
    }

    /// Store the values of `own` at `node` that are below the stored ones
    /// (and their policy labels); returns the largest change. The iteration
    /// descends from `inf`, so a Bellman or evaluation update never raises a value.
    #[inline]
    fn lower(&self, values: &[AtomicU64], policy: Option<(&[AtomicU32], &[u32])>, node: usize, own: &[f64]) -> f64 {
        let mut worst: f64 = 0.0;
        for q in 0..self.m {
            let at = q * self.n + node;
            if self.fixed[at].is_some() {
                continue;
            }
            let old = f64::from_bits(values[at].load(Ordering::Relaxed));
            if own[q] < old {
                let d = if old.is_finite() { old - own[q] } else { f64::INFINITY };
                worst = worst.max(d);
                values[at].store(own[q].to_bits(), Ordering::Relaxed);
                if let Some((policy, lab)) = policy {
                    policy[at].store(lab[q], Ordering::Relaxed);
                }
            }
        }
        worst
    }

    /// Policy evaluation at one node: every mode's value under its stored
    /// choice (one read instead of all moves); returns the largest change.
    #[inline]
    fn evaluate(
        &self,
        values: &[AtomicU64],
        choice: &[AtomicU32],
        node: usize,
        ijk: (usize, usize, usize),
        own: &mut [f64],
    ) -> f64 {
        let n = self.n;
        for q in 0..self.m {
            let at = q * n + node;
            own[q] = f64::from_bits(values[at].load(Ordering::Relaxed));
            if self.fixed[at].is_some() {
                continue;
            }
            let c = choice[at].load(Ordering::Relaxed);
            if c == CAPTURE {
                own[q] = self.capture_value(values, q, node, self.entry[at]);
            } else if c < SWITCH {
                let mv = &self.moves[q][c as usize];
                own[q] = self.total(values, mv, ijk, q, own[q], self.landing_xy(mv, ijk));
            }
        }
        for _ in 0..self.m {
            let mut changed = false;
            for q in 0..self.m {
                let c = choice[q * n + node].load(Ordering::Relaxed);
                if (SWITCH..CAPTURE).contains(&c) {
                    let s = self.switches[(c - SWITCH) as usize];
                    let v = s.cost + own[s.to];
                    if v != own[q] {
                        own[q] = v;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        self.lower(values, None, node, own)
    }
}
/// The least cost per foot of any move, the bound's slope: over the coasting
/// steps and maneuvers, cost over the straight-line length of the
/// displacement, and over the moving trims (a coasting step cut at the goal
/// entry) the cost rate over the speed. 0 when a move costs nothing per foot.
fn cost_per_ft(problem: &MaProblem<'_>, moves: &[Vec<Move>], disp_rows: &[Vec<[f64; 3]>]) -> f64 {
    let mut kappa = f64::INFINITY;
    for mv in moves.iter().flatten() {
        for d in &disp_rows[mv.row] {
            let len = d[0].hypot(d[1]);
            if len > 0.0 {
                kappa = kappa.min(mv.cost / len);
            } else if mv.cost <= 0.0 {
                kappa = 0.0;
            }
        }
    }
    for trim in problem.automaton().trims() {
        if trim.velocity != 0.0 {
            kappa = kappa.min(trim.coast_cost_rate / trim.velocity.abs());
        }
    }
    if kappa.is_finite() && kappa > 0.0 {
        kappa
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use dp::Silent;
    use grid::Axis;

    use crate::ma::Goal;

    /// The bound's slope is the cost per foot of the fastest trim (1 s per
    /// 50 ft here), and it is under every value of the solved table.
    #[test]
    fn the_pruning_bound_is_under_every_value() {
        let a = crate::test_support::car();
        let axis = || Axis::geometric_capped(0.0, 5.0, 1.3, 60.0, 300.0).unwrap();
        let g = Grid::new(vec![axis(), axis(), Axis::periodic(0.0, 360.0, 72).unwrap()]).unwrap();
        let goal = Goal { trims: vec![1], position_tolerance: 10.0, heading_tolerance_deg: 5.0 };
        let p = MaProblem::new(&a, &g, goal, CoastRule::Geometric { min_s: 0.125, max_s: 20.0, ratio: 2.0 }, 10.0);
        let settings =
            SolverSettings { tolerance: 1e-6, max_iterations: 2000, parallel: false, infinity: InfinityRule::Strict };
        let k = Kernel::new(&p, &settings).unwrap();
        assert!((k.kappa - 1.0 / 50.0).abs() < 1e-12, "kappa {}", k.kappa);
        let sol = solve(&p, &Solver::new(settings).unwrap(), &mut Silent).unwrap();
        let mut c = [0.0; 3];
        let mut finite = 0;
        for q in 0..2 {
            for node in 0..g.len() {
                let v = sol.values.at(q, node);
                g.node_coords(node, &mut c);
                let b = k.kappa * (c[0].hypot(c[1]) - k.lb_tol).max(0.0);
                assert!(v >= b - 1e-9, "trim {q} node {node}: value {v} under the bound {b}");
                finite += usize::from(v.is_finite());
            }
        }
        assert!(finite > g.len() / 2, "{finite} finite values test too little");
    }
}
