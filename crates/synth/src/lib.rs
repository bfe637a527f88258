//! LP maneuver synthesis for a discrete-time linear model, after thesis
//! section 3.3.1 ("Maneuver Design for Longitudinal MA Tests"), Eq. 3.5:
//!
//! ```text
//! min J = sum_k f_k(x_k, u_k)
//! s.t.  x_{k+1} = A x_k + B u_k,   k = 0..N-1
//!       x_0 = x_from,  x_N = x_to
//!       x_min <= x_k <= x_max,     k = 0..N
//!       u_min <= u_k <= u_max,     k = 0..N-1
//! ```
//!
//! Following the thesis, a maneuver is found in two stages:
//!
//! 1. [`min_time`]: the smallest number of steps `N_min` for which Eq. 3.5 is
//!    feasible, by bisection on `N`, each step a feasibility LP with zero cost
//!    ([`feasible`]);
//! 2. [`min_fuel`]: at that `N`, the input sequence minimising the weighted
//!    L1 norm `sum_k sum_i w_i |u_{k,i} - r_i|`, linearised with auxiliary
//!    variables `t_{k,i} >= |u_{k,i} - r_i|`.
//!
//! [`synthesize`] chains the two and returns a [`Maneuver`]. The LPs are
//! solved with Clarabel (`P = 0`, equalities in a zero cone, then finite bounds
//! in a nonnegative cone). An infeasible LP means "not achievable" and comes
//! back as `Ok(None)`; only bad parameters and solver failures are errors
//! ([`SynthError`]).
//!
//! On top of the LP, [`model`] reads linear-model files
//! (`vfguide-linear-model/1`, continuous models discretised by zero-order
//! hold, [`zoh`]) and [`synthesize_automaton`] turns a model's trims into a
//! maneuver automaton: one maneuver per ordered trim pair, in parallel, with
//! its duration, cost and the displacement integrated along the trajectory.
//! The crate does no file IO and prints nothing.
//!
//! ```
//! use nalgebra::DMatrix;
//! use vfguide_synth::{synthesize, ProblemSpec};
//!
//! // Double integrator, |u| <= 1, dt = 0.5: rest at 0 to rest at 1.
//! let dt = 0.5;
//! let a = DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]);
//! let b = DMatrix::from_row_slice(2, 1, &[dt * dt / 2.0, dt]);
//! let mut spec = ProblemSpec::new(a, b, vec![0.0, 0.0], vec![1.0, 0.0], dt);
//! spec.u_min = vec![-1.0];
//! spec.u_max = vec![1.0];
//! spec.u_to = Some(vec![0.0]);
//! let problem = spec.check()?;
//! let m = synthesize(&problem, 10)?.expect("reachable");
//! // Continuous minimum time is 2 s, i.e. 4 steps of 0.5 s.
//! assert_eq!(m.steps, 4);
//! assert!((m.duration - 2.0).abs() < 1e-12);
//! # Ok::<(), vfguide_synth::SynthError>(())
//! ```
#![warn(missing_docs)]

mod build;
mod discrete;
pub mod model;

pub use build::{displacement, synthesize_automaton, BuildError, PairResult, Synthesis, SUBSTEPS};
pub use discrete::zoh;
pub use model::{parse_model, LinearModel, ModelError, ModelTrim, Position, MODEL_FORMAT};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::DMatrix;

/// Errors of this crate: bad parameters, or a solver that failed.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A vector or matrix has the wrong size.
    #[error("{what} has {got}, expected {expected}")]
    Dimension {
        /// Which item is wrong.
        what: &'static str,
        /// Its size.
        got: String,
        /// The valid size.
        expected: String,
    },
    /// A value is NaN (or infinite where only finite values are valid).
    #[error("{what}[{index}] = {value} is not valid: {valid}")]
    NotFinite {
        /// Which item is wrong.
        what: &'static str,
        /// Flat (row-major for matrices) index of the bad entry.
        index: usize,
        /// The bad value.
        value: f64,
        /// What would be valid.
        valid: &'static str,
    },
    /// A lower bound exceeds its upper bound.
    #[error("{what}: lower bound {lo} > upper bound {hi} at component {index}; need lo <= hi")]
    Bounds {
        /// Which pair of bounds.
        what: &'static str,
        /// Component index.
        index: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// The time step is not a positive finite number.
    #[error("time step dt = {0} is not valid; need a finite dt > 0")]
    TimeStep(f64),
    /// A fuel weight is negative.
    #[error("fuel weight[{index}] = {value} is not valid; need a finite weight >= 0")]
    Weight {
        /// Component index.
        index: usize,
        /// The bad weight.
        value: f64,
    },
    /// The target input violates the input bounds.
    #[error("u_to[{index}] = {value} is outside the input bounds; need {lo} <= u_to[{index}] <= {hi}")]
    TargetInput {
        /// Component index.
        index: usize,
        /// The bad value.
        value: f64,
        /// Lower input bound.
        lo: f64,
        /// Upper input bound.
        hi: f64,
    },
    /// The target input does not hold the target state (`A x_to + B u_to != x_to`).
    #[error(
        "u_to does not hold x_to: |A x_to + B u_to - x_to| = {residual:e} at component {index}; \
         need an equilibrium (residual <= {tol:e})"
    )]
    NotEquilibrium {
        /// Component of the largest residual.
        index: usize,
        /// Its absolute value.
        residual: f64,
        /// The tolerance used.
        tol: f64,
    },
    /// A step count outside the valid range.
    #[error("{what} = {got} is not valid; need {valid}")]
    Steps {
        /// Which argument.
        what: &'static str,
        /// Its value.
        got: usize,
        /// What would be valid.
        valid: &'static str,
    },
    /// Clarabel rejected the problem data or settings.
    #[error("clarabel setup failed for {context}: {source}")]
    Setup {
        /// Which LP (stage and N).
        context: String,
        /// Clarabel's error.
        #[source]
        source: clarabel::solver::SolverError,
    },
    /// Clarabel's settings builder failed.
    #[error("clarabel settings failed for {context}: {message}")]
    Settings {
        /// Which LP (stage and N).
        context: String,
        /// The builder's message.
        message: String,
    },
    /// Clarabel stopped without a solution or an infeasibility certificate.
    #[error("clarabel stopped with status {status:?} for {context}")]
    Solver {
        /// Which LP (stage and N).
        context: String,
        /// The final status.
        status: SolverStatus,
    },
}

/// A state and input sequence: `states` holds `x_0..x_N` (N + 1 vectors of
/// the state dimension), `inputs` holds `u_0..u_{N-1}` (N vectors of the
/// input dimension).
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// `x_0..x_N`.
    pub states: Vec<Vec<f64>>,
    /// `u_0..u_{N-1}`.
    pub inputs: Vec<Vec<f64>>,
}

/// The result of [`synthesize`]: a minimum-time, then minimum-fuel maneuver.
#[derive(Debug, Clone, PartialEq)]
pub struct Maneuver {
    /// Number of steps `N_min`.
    pub steps: usize,
    /// Duration `N_min * dt`.
    pub duration: f64,
    /// The minimum-fuel trajectory at `N_min`.
    pub trajectory: Trajectory,
    /// Its cost `sum_k sum_i w_i |u_{k,i} - r_i|`, evaluated on the returned inputs.
    pub cost: f64,
}

/// Unchecked problem data; [`ProblemSpec::check`] turns it into a [`Problem`].
///
/// Bounds use `f64::INFINITY` / `f64::NEG_INFINITY` for "none"; such rows are
/// left out of the LP.
#[derive(Debug, Clone)]
pub struct ProblemSpec {
    /// State matrix `A` (n x n).
    pub a: DMatrix<f64>,
    /// Input matrix `B` (n x m).
    pub b: DMatrix<f64>,
    /// Lower state bound (n).
    pub x_min: Vec<f64>,
    /// Upper state bound (n).
    pub x_max: Vec<f64>,
    /// Lower input bound (m).
    pub u_min: Vec<f64>,
    /// Upper input bound (m).
    pub u_max: Vec<f64>,
    /// Start state `x_0` (n, finite).
    pub x_from: Vec<f64>,
    /// Target state `x_N` (n, finite).
    pub x_to: Vec<f64>,
    /// Input that holds `x_to` after the maneuver (m, finite), if any. When
    /// given it must satisfy `A x_to + B u_to = x_to` and the input bounds.
    pub u_to: Option<Vec<f64>>,
    /// Time step (finite, > 0).
    pub dt: f64,
    /// Fuel reference `r` (m, finite); `None` means zero.
    pub u_ref: Option<Vec<f64>>,
    /// Fuel weights `w` (m, finite, >= 0); `None` means one.
    pub weights: Option<Vec<f64>>,
    /// State indices left free at the end (`x_to` is ignored there): states
    /// that drift at a trim, such as a position or a heading. They are also
    /// left out of the equilibrium check of `u_to`.
    pub free_end: Vec<usize>,
}

impl ProblemSpec {
    /// Problem data with no bounds, no target input and default fuel cost.
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, x_from: Vec<f64>, x_to: Vec<f64>, dt: f64) -> Self {
        let (n, m) = (a.nrows(), b.ncols());
        Self {
            a,
            b,
            x_min: vec![f64::NEG_INFINITY; n],
            x_max: vec![f64::INFINITY; n],
            u_min: vec![f64::NEG_INFINITY; m],
            u_max: vec![f64::INFINITY; m],
            x_from,
            x_to,
            u_to: None,
            dt,
            u_ref: None,
            weights: None,
            free_end: Vec::new(),
        }
    }

    /// Validates dimensions, values and bounds.
    ///
    /// # Errors
    /// [`SynthError`] naming the first bad item and what would be valid:
    /// sizes, NaN (anywhere) or infinities (outside bounds), `dt <= 0`,
    /// `lo > hi`, negative weights, or a `u_to` that does not hold `x_to` or
    /// violates the input bounds.
    pub fn check(self) -> Result<Problem, SynthError> {
        let n = self.a.nrows();
        let m = self.b.ncols();
        if n == 0 || self.a.ncols() != n {
            return Err(dim("A", self.a.shape(), "a non-empty square n x n matrix".into()));
        }
        if m == 0 || self.b.nrows() != n {
            return Err(dim("B", self.b.shape(), format!("{n} x m with m >= 1")));
        }
        finite("A", self.a.transpose().as_slice())?;
        finite("B", self.b.transpose().as_slice())?;
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(SynthError::TimeStep(self.dt));
        }
        len("x_min", &self.x_min, n)?;
        len("x_max", &self.x_max, n)?;
        len("u_min", &self.u_min, m)?;
        len("u_max", &self.u_max, m)?;
        len("x_from", &self.x_from, n)?;
        len("x_to", &self.x_to, n)?;
        bounds("x_min/x_max", &self.x_min, &self.x_max)?;
        bounds("u_min/u_max", &self.u_min, &self.u_max)?;
        finite("x_from", &self.x_from)?;
        finite("x_to", &self.x_to)?;
        if let Some(&i) = self.free_end.iter().find(|&&i| i >= n) {
            return Err(SynthError::Dimension {
                what: "free_end",
                got: format!("index {i}"),
                expected: format!("state indices 0..{n}"),
            });
        }
        let u_ref = match self.u_ref {
            Some(r) => {
                len("u_ref", &r, m)?;
                finite("u_ref", &r)?;
                r
            }
            None => vec![0.0; m],
        };
        let weights = match self.weights {
            Some(w) => {
                len("weights", &w, m)?;
                finite("weights", &w)?;
                if let Some((index, &value)) = w.iter().enumerate().find(|(_, &v)| v < 0.0) {
                    return Err(SynthError::Weight { index, value });
                }
                w
            }
            None => vec![1.0; m],
        };
        if let Some(u) = &self.u_to {
            len("u_to", u, m)?;
            finite("u_to", u)?;
            for (index, ((&value, &lo), &hi)) in u.iter().zip(&self.u_min).zip(&self.u_max).enumerate() {
                if !(lo <= value && value <= hi) {
                    return Err(SynthError::TargetInput { index, value, lo, hi });
                }
            }
            let x = nalgebra::DVector::from_column_slice(&self.x_to);
            let uu = nalgebra::DVector::from_column_slice(u);
            let mut r = &self.a * &x + &self.b * &uu - &x;
            for &i in &self.free_end {
                r[i] = 0.0;
            }
            let scale = 1.0 + x.amax() + uu.amax();
            let tol = 1e-9 * scale;
            let (index, residual) = r.iamax_full_pair();
            if residual > tol {
                return Err(SynthError::NotEquilibrium { index, residual, tol });
            }
        }
        Ok(Problem {
            a: self.a,
            b: self.b,
            x_min: self.x_min,
            x_max: self.x_max,
            u_min: self.u_min,
            u_max: self.u_max,
            x_from: self.x_from,
            x_to: self.x_to,
            u_to: self.u_to,
            dt: self.dt,
            u_ref,
            weights,
            free_end: self.free_end,
        })
    }
}

/// Largest absolute entry and its index.
trait AmaxPair {
    fn iamax_full_pair(&self) -> (usize, f64);
}

impl AmaxPair for nalgebra::DVector<f64> {
    fn iamax_full_pair(&self) -> (usize, f64) {
        let i = self.iamax();
        (i, self[i].abs())
    }
}

fn dim(what: &'static str, got: (usize, usize), expected: String) -> SynthError {
    SynthError::Dimension { what, got: format!("shape {} x {}", got.0, got.1), expected }
}

fn len(what: &'static str, v: &[f64], n: usize) -> Result<(), SynthError> {
    if v.len() == n {
        Ok(())
    } else {
        Err(SynthError::Dimension { what, got: format!("length {}", v.len()), expected: format!("length {n}") })
    }
}

fn finite(what: &'static str, v: &[f64]) -> Result<(), SynthError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(SynthError::NotFinite { what, index, value: v[index], valid: "a finite number" }),
    }
}

fn bounds(what: &'static str, lo: &[f64], hi: &[f64]) -> Result<(), SynthError> {
    for (i, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        if l.is_nan() || h.is_nan() {
            return Err(SynthError::NotFinite {
                what,
                index: i,
                value: f64::NAN,
                valid: "a number or +-infinity (none)",
            });
        }
        if l > h {
            return Err(SynthError::Bounds { what, index: i, lo: l, hi: h });
        }
    }
    Ok(())
}

/// A validated problem (see [`ProblemSpec`]).
#[derive(Debug, Clone)]
pub struct Problem {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    x_min: Vec<f64>,
    x_max: Vec<f64>,
    u_min: Vec<f64>,
    u_max: Vec<f64>,
    x_from: Vec<f64>,
    x_to: Vec<f64>,
    u_to: Option<Vec<f64>>,
    dt: f64,
    u_ref: Vec<f64>,
    weights: Vec<f64>,
    free_end: Vec<usize>,
}

impl Problem {
    /// State dimension `n`.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Input dimension `m`.
    pub fn n_inputs(&self) -> usize {
        self.b.ncols()
    }

    /// Time step.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The input that holds the target after the maneuver, if given.
    pub fn u_to(&self) -> Option<&[f64]> {
        self.u_to.as_deref()
    }

    /// Fuel cost `sum_k sum_i w_i |u_{k,i} - r_i|` of an input sequence.
    pub fn fuel_cost(&self, inputs: &[Vec<f64>]) -> f64 {
        inputs
            .iter()
            .flat_map(|u| u.iter().zip(&self.weights).zip(&self.u_ref))
            .map(|((u, w), r)| w * (u - r).abs())
            .sum()
    }
}

/// Which LP to build.
#[derive(Clone, Copy, PartialEq)]
enum Stage {
    Feasibility,
    Fuel,
}

fn check_steps(what: &'static str, n: usize) -> Result<(), SynthError> {
    if n == 0 {
        Err(SynthError::Steps { what, got: n, valid: "at least 1 step" })
    } else {
        Ok(())
    }
}

/// Builds and solves Eq. 3.5 with `n_steps` steps.
///
/// Variables, in order: `x_0..x_N` (n each), `u_0..u_{N-1}` (m each), and for
/// the fuel stage `t_0..t_{N-1}` (m each).
fn solve(p: &Problem, n_steps: usize, stage: Stage) -> Result<Option<Trajectory>, SynthError> {
    let (n, m, nn) = (p.n_states(), p.n_inputs(), n_steps);
    let v = Vars::new(p, nn, stage);
    let Lp { rows, cols, vals, rhs, q, n_eq, n_ineq } = lp(p, &v, stage);
    let (row, nv) = (n_eq + n_ineq, v.nv);
    let (xi, ui) = (|k, i| v.x(k, i), |k, i| v.u(k, i));
    let a_mat = CscMatrix::new_from_triplets(row, nv, rows, cols, vals);
    let p_mat = CscMatrix::<f64>::zeros((nv, nv));
    debug_assert!(a_mat.check_format().is_ok());
    debug_assert!(p_mat.check_format().is_ok());
    let mut cones = vec![SupportedConeT::ZeroConeT(n_eq)];
    if n_ineq > 0 {
        cones.push(SupportedConeT::NonnegativeConeT(n_ineq));
    }
    let context = || {
        let what = match stage {
            Stage::Feasibility => "feasibility LP",
            Stage::Fuel => "minimum-fuel LP",
        };
        format!("{what} with N = {nn}")
    };
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| SynthError::Settings { context: context(), message: e.to_string() })?;
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &rhs, &cones, settings)
        .map_err(|source| SynthError::Setup { context: context(), source })?;
    solver.solve();
    let sol = &solver.solution;
    match sol.status {
        SolverStatus::Solved => {}
        SolverStatus::PrimalInfeasible
        | SolverStatus::DualInfeasible
        | SolverStatus::AlmostPrimalInfeasible
        | SolverStatus::AlmostDualInfeasible => return Ok(None),
        status => return Err(SynthError::Solver { context: context(), status }),
    }
    let x = &sol.x;
    Ok(Some(Trajectory {
        states: (0..=nn).map(|k| x[xi(k, 0)..xi(k, 0) + n].to_vec()).collect(),
        inputs: (0..nn).map(|k| x[ui(k, 0)..ui(k, 0) + m].to_vec()).collect(),
    }))
}

/// Where each variable of Eq. 3.5 sits: `x_0..x_N` (n each), `u_0..u_{N-1}`
/// (m each), and for the fuel stage `t_0..t_{N-1}` (m each).
struct Vars {
    n: usize,
    m: usize,
    /// Steps N.
    nn: usize,
    nx: usize,
    nu: usize,
    /// All variables.
    nv: usize,
}

impl Vars {
    fn new(p: &Problem, nn: usize, stage: Stage) -> Self {
        let (n, m) = (p.n_states(), p.n_inputs());
        let nx = n * (nn + 1);
        let nu = m * nn;
        let nt = if stage == Stage::Fuel { nu } else { 0 };
        Self { n, m, nn, nx, nu, nv: nx + nu + nt }
    }

    /// Index of `x_k[i]`.
    fn x(&self, k: usize, i: usize) -> usize {
        k * self.n + i
    }

    /// Index of `u_k[i]`.
    fn u(&self, k: usize, i: usize) -> usize {
        self.nx + k * self.m + i
    }

    /// Index of `t_k[i]` (fuel stage).
    fn t(&self, k: usize, i: usize) -> usize {
        self.nx + self.nu + k * self.m + i
    }
}

/// The LP of Eq. 3.5 in Clarabel's form: constraint triplets and right-hand
/// sides (`n_eq` equalities, then `n_ineq` inequalities `a'z <= b`) and the cost `q`.
struct Lp {
    rows: Vec<usize>,
    cols: Vec<usize>,
    vals: Vec<f64>,
    rhs: Vec<f64>,
    q: Vec<f64>,
    n_eq: usize,
    n_ineq: usize,
}

fn lp(p: &Problem, v: &Vars, stage: Stage) -> Lp {
    let (n, m, nn, nv) = (v.n, v.m, v.nn, v.nv);
    let (xi, ui, ti) = (|k, i| v.x(k, i), |k, i| v.u(k, i), |k, i| v.t(k, i));
    let (mut rows, mut cols, mut vals, mut rhs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut row = 0usize;
    let mut push = |r: usize, c: usize, v: f64| {
        if v != 0.0 {
            rows.push(r);
            cols.push(c);
            vals.push(v);
        }
    };
    // Equalities: x_0 = x_from, x_N = x_to, x_{k+1} - A x_k - B u_k = 0.
    for i in 0..n {
        push(row, xi(0, i), 1.0);
        rhs.push(p.x_from[i]);
        row += 1;
    }
    for i in (0..n).filter(|i| !p.free_end.contains(i)) {
        push(row, xi(nn, i), 1.0);
        rhs.push(p.x_to[i]);
        row += 1;
    }
    for k in 0..nn {
        for i in 0..n {
            push(row, xi(k + 1, i), 1.0);
            for j in 0..n {
                push(row, xi(k, j), -p.a[(i, j)]);
            }
            for j in 0..m {
                push(row, ui(k, j), -p.b[(i, j)]);
            }
            rhs.push(0.0);
            row += 1;
        }
    }
    let n_eq = row;
    // Inequalities `a'z <= b`, finite bounds only.
    let mut bound = |var: usize, lo: f64, hi: f64, row: &mut usize, rhs: &mut Vec<f64>| {
        if hi.is_finite() {
            push(*row, var, 1.0);
            rhs.push(hi);
            *row += 1;
        }
        if lo.is_finite() {
            push(*row, var, -1.0);
            rhs.push(-lo);
            *row += 1;
        }
    };
    for k in 0..=nn {
        for i in 0..n {
            bound(xi(k, i), p.x_min[i], p.x_max[i], &mut row, &mut rhs);
        }
    }
    for k in 0..nn {
        for i in 0..m {
            bound(ui(k, i), p.u_min[i], p.u_max[i], &mut row, &mut rhs);
        }
    }
    let mut q = vec![0.0; nv];
    if stage == Stage::Fuel {
        // u - t <= r and -u - t <= -r, i.e. t >= |u - r|.
        for k in 0..nn {
            for i in 0..m {
                push(row, ui(k, i), 1.0);
                push(row, ti(k, i), -1.0);
                rhs.push(p.u_ref[i]);
                row += 1;
                push(row, ui(k, i), -1.0);
                push(row, ti(k, i), -1.0);
                rhs.push(-p.u_ref[i]);
                row += 1;
                q[ti(k, i)] = p.weights[i];
            }
        }
    }
    let n_ineq = row - n_eq;
    Lp { rows, cols, vals, rhs, q, n_eq, n_ineq }
}

/// Feasibility LP of Eq. 3.5 with `n_steps` steps and zero cost.
///
/// # Errors
/// [`SynthError::Steps`] if `n_steps == 0`; [`SynthError::Setup`] or
/// [`SynthError::Solver`] if Clarabel fails (any status other than solved or
/// (almost) primal/dual infeasible). Infeasibility is `Ok(None)`.
pub fn feasible(problem: &Problem, n_steps: usize) -> Result<Option<Trajectory>, SynthError> {
    check_steps("n_steps", n_steps)?;
    solve(problem, n_steps, Stage::Feasibility)
}

/// Smallest feasible `N` in `1..=n_max`, by bisection (thesis 3.3.1), with a
/// feasible trajectory for it.
///
/// `n_max` is tried first; if it is infeasible the result is `Ok(None)`.
/// Bisection then keeps an infeasible lower end and a feasible upper end.
///
/// The result is the true minimum when feasibility is monotone in `N`. That
/// holds when `x_to` is an equilibrium held by an admissible `u_to`
/// ([`ProblemSpec::u_to`], checked by [`ProblemSpec::check`]): a feasible
/// `N`-step trajectory extended by one step with `u_N = u_to` stays at `x_to`
/// and is feasible for `N + 1`. Without `u_to` the result is a feasible `N`
/// at which `N - 1` is infeasible, not necessarily the global minimum.
///
/// # Errors
/// As [`feasible`]; [`SynthError::Steps`] if `n_max == 0`.
pub fn min_time(problem: &Problem, n_max: usize) -> Result<Option<(usize, Trajectory)>, SynthError> {
    check_steps("n_max", n_max)?;
    let Some(mut best) = feasible(problem, n_max)? else {
        return Ok(None);
    };
    let (mut lo, mut hi) = (0usize, n_max); // lo infeasible (0 = sentinel), hi feasible
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        match feasible(problem, mid)? {
            Some(t) => {
                hi = mid;
                best = t;
            }
            None => lo = mid,
        }
    }
    Ok(Some((hi, best)))
}

/// Minimum-fuel LP of Eq. 3.5 with `n` steps: minimises
/// `sum_{k<N} sum_i w_i |u_{k,i} - r_i|` through auxiliary variables
/// `t_{k,i}` with `u - t <= r`, `-u - t <= -r`.
///
/// # Errors
/// As [`feasible`]. Infeasibility is `Ok(None)`.
pub fn min_fuel(problem: &Problem, n: usize) -> Result<Option<Trajectory>, SynthError> {
    check_steps("n", n)?;
    solve(problem, n, Stage::Fuel)
}

/// Minimum time ([`min_time`] on `1..=n_max`), then minimum fuel
/// ([`min_fuel`]) at that `N`.
///
/// # Errors
/// As [`min_time`] and [`min_fuel`]. `Ok(None)` if the target is not
/// reachable within `n_max` steps.
pub fn synthesize(problem: &Problem, n_max: usize) -> Result<Option<Maneuver>, SynthError> {
    let Some((steps, feasible_traj)) = min_time(problem, n_max)? else {
        return Ok(None);
    };
    // The fuel LP has the same feasible set; should the solver still call it
    // infeasible at a degenerate N_min, keep the feasibility solution.
    let trajectory = min_fuel(problem, steps)?.unwrap_or(feasible_traj);
    let cost = problem.fuel_cost(&trajectory.inputs);
    Ok(Some(Maneuver { steps, duration: steps as f64 * problem.dt, trajectory, cost }))
}
