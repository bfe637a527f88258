//! What the studies share: solving and recording a value function, flying
//! the strategies of a scenario, result rows and the common checks.

use automaton::{parse_spec, Automaton, TrimId};
use dp::{InfinityRule, Silent, Solution, Solver, SolverSettings};
use grid::storage::{encode, Precision, VfFile};
use guidance::law::Run;
use guidance::{Flight, Scenario, Strategy};

use super::error::{InItem, StudyError};
use super::{Results, Row, Solve};
use crate::project_root;

pub fn solve<P: dp::HybridProblem>(
    res: &mut Results,
    study: &str,
    name: &str,
    p: &P,
    parallel: bool,
    tol: f64,
    infinity: InfinityRule,
) -> Result<Solution, StudyError> {
    let solver = solver(parallel, tol, infinity).in_item(study, name)?;
    let sol = solver.solve(p, &mut Silent).in_item(study, name)?;
    record(res, study, name, p, sol)
}

/// [`solve`] for a maneuver automaton, through `guidance::plane::solve` (the
/// horizontal-plane kernel where it applies, the generic solver otherwise).
pub fn solve_ma(
    res: &mut Results,
    study: &str,
    name: &str,
    p: &guidance::MaProblem<'_>,
    parallel: bool,
    tol: f64,
    infinity: InfinityRule,
) -> Result<Solution, StudyError> {
    let solver = solver(parallel, tol, infinity).in_item(study, name)?;
    let sol = guidance::plane::solve(p, &solver, &mut Silent).in_item(study, name)?;
    record(res, study, name, p, sol)
}

fn solver(parallel: bool, tol: f64, infinity: InfinityRule) -> Result<Solver, dp::DpError> {
    Solver::new(SolverSettings { tolerance: tol, max_iterations: 20_000, parallel, infinity })
}

/// Log a solve, add it to `res.solves`, and fail unless it converged.
fn record<P: dp::HybridProblem>(
    res: &mut Results,
    study: &str,
    name: &str,
    p: &P,
    sol: Solution,
) -> Result<Solution, StudyError> {
    let bytes = encode(&VfFile::new(sol.values.clone()), Precision::F32).len();
    eprintln!(
        "[casestudy]   solve {name}: {} x {} points, {} iterations, residual {:.1e}, {:.3} s, {} finite",
        p.n_modes(),
        p.grid().len(),
        sol.iterations,
        sol.residual,
        sol.wall.as_secs_f64(),
        sol.values.finite_count()
    );
    res.solves.push(Solve {
        study: study.into(),
        name: name.into(),
        grid_points: p.grid().len(),
        modes: p.n_modes(),
        wall_s: sol.wall.as_secs_f64(),
        iterations: sol.iterations,
        residual: sol.residual,
        bytes,
    });
    if sol.termination != dp::Termination::Converged {
        return Err(StudyError::item(study, name, format!("solver stopped with {:?}", sol.termination)));
    }
    Ok(sol)
}

#[allow(clippy::too_many_arguments)]
pub fn row(
    res: &mut Results,
    study: &str,
    table: &str,
    case: &str,
    strategy: &str,
    run: &Run,
    thesis: Option<f64>,
    exact: Option<f64>,
    tol: f64,
) {
    let outcome = match &run.outcome {
        guidance::Outcome::Reached => format!("goal reached, {} decisions", run.decisions),
        guidance::Outcome::NoSolution { reason } => format!("no solution: {reason}"),
        guidance::Outcome::TimeLimit => format!("time limit at {:.1} s", run.time),
    };
    eprintln!("[casestudy]   table {table} {case} {strategy}: {outcome}, {:.4} s (thesis {thesis:?})", run.time);
    res.rows.push(Row {
        study: study.into(),
        table: table.into(),
        case: case.into(),
        strategy: strategy.into(),
        time_s: run.time_to_goal(),
        reached_goal: run.reached(),
        thesis_time_s: thesis,
        exact_time_s: exact,
        outcome,
        tolerance_s: tol,
    });
}

/// Check that `got` is within `tol` of `exact` (relative to `exact` when `rel`); `None` is a
/// run with no solution, a failure.
pub fn within(res: &mut Results, study: &str, name: &str, got: Option<f64>, exact: f64, tol: f64, rel: bool) {
    let lim = if rel { tol * exact } else { tol };
    let passed = got.is_some_and(|g| (g - exact).abs() <= lim);
    let detail = match got {
        Some(g) => format!(
            "{g:.4} s vs exact {exact:.4} s: error {:.4} s, allowed {}",
            (g - exact).abs(),
            if rel { format!("{:.1} % ({lim:.4} s)", tol * 100.0) } else { format!("{lim} s") }
        ),
        None => format!("no solution, exact {exact:.4} s"),
    };
    res.assert(study, name, passed, detail);
}

/// The automaton fixture `fixtures/automata/NAME`.
pub fn load(name: &str) -> Result<Automaton, StudyError> {
    let path = project_root().join("fixtures").join("automata").join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| StudyError::file("read", &path, e))?;
    Ok(parse_spec(&text, &path.display().to_string())?)
}

/// Fly each of `strategies` in `sc` from nominal trim `start` at `s0`
/// (`guidance::Scenario::fly`, the one strategy runner); an error names
/// `study` and the strategy.
pub fn fly_all<const N: usize>(
    study: &str,
    sc: &Scenario<'_>,
    strategies: [Strategy; N],
    start: TrimId,
    s0: &[f64],
) -> Result<[Flight; N], StudyError> {
    let flights =
        strategies.iter().map(|&s| sc.fly(s, start, s0).in_item(study, s.name())).collect::<Result<Vec<_>, _>>()?;
    Ok(flights.try_into().unwrap_or_else(|_| unreachable!("one flight per strategy")))
}

/// The check every reconfigured strategy must pass: `run` ended (goal
/// reached or no solution, not the time limit), and if it reached the goal,
/// not faster than `bound` (the recalculated optimum, s) less `slack`; a run
/// that reaches the goal where no bound is known fails.
pub fn ends_not_faster(
    res: &mut Results,
    study: &str,
    name: &str,
    run: &Run,
    bound: Option<f64>,
    slack: f64,
    detail: String,
) {
    let ended = !matches!(run.outcome, guidance::Outcome::TimeLimit);
    let not_faster = match (run.time_to_goal(), bound) {
        (Some(t), Some(b)) => t >= b - slack,
        (Some(_), None) => false,
        (None, _) => true,
    };
    res.assert(study, name, ended && not_faster, detail);
}
