//! Recalculation in flight (thesis 4.2-4.3): after a failure, fly the
//! look-ahead with the nominal value function while the value function of
//! the reconfigured automaton is solved on another thread, then switch to
//! the guidance law of Eq. 2.2 with the recalculated values.
//!
//! The flight is paced in real time while the solve runs (a decision at
//! simulated time `t` waits until `t * time_scale` seconds of wall-clock
//! time have passed since the failure), so the switch happens where a
//! flight computer of this speed would make it; the switch time is part of
//! the result. After the switch, and once the solve has finished, the rest
//! of the run is simulated without waiting.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use dp::{DpError, Silent, Solution, Solver};

use crate::law::{decide, simulate, Decision, Reader, Run, SimSettings, ValueSource};
use crate::lookahead::{LookaheadPilot, LookaheadSettings};
use crate::ma::{MaProblem, COAST};

/// A run flown while the recalculated value function was being computed.
#[derive(Debug, Clone)]
pub struct InFlightRun {
    /// The flight.
    pub run: Run,
    /// Simulated time at which guidance switched to the recalculated value
    /// function, s (`None`: the run ended first).
    pub switch_time_s: Option<f64>,
    /// Wall-clock time of the solve, s.
    pub solve_wall_s: f64,
    /// The recalculated solution.
    pub solution: Solution,
}

/// Settings of [`fly_recalculating`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InFlightSettings {
    /// The look-ahead flown until the switch.
    pub lookahead: LookaheadSettings,
    /// Wall-clock seconds per simulated second while the solve runs (1: real
    /// time; smaller values model a faster flight computer).
    pub time_scale: f64,
    /// Simulation budgets.
    pub sim: SimSettings,
}

/// Fly `problem` (the reconfigured automaton) from `(mode0, s0)`: the
/// look-ahead with `nominal` (the nominal value function read in its
/// trims) until `solver` has recalculated `problem`'s value function on
/// another thread, then Eq. 2.2 with it (read with the solver's infinity
/// rule). `at_goal` ends the run.
///
/// # Errors
/// The solver's error, if the solve fails (the flight up to then is lost
/// with it: nothing is returned half done).
pub fn fly_recalculating<V, G>(
    problem: &MaProblem<'_>,
    nominal: &V,
    solver: &Solver,
    at_goal: G,
    mode0: usize,
    s0: &[f64],
    settings: &InFlightSettings,
) -> Result<InFlightRun, DpError>
where
    V: ValueSource + ?Sized,
    G: Fn(usize, &[f64]) -> bool,
{
    let rule = solver.settings().infinity;
    let scale = if settings.time_scale.is_finite() && settings.time_scale >= 0.0 { settings.time_scale } else { 1.0 };
    std::thread::scope(|scope| {
        let (tx, rx) = mpsc::channel();
        let start = Instant::now();
        scope.spawn(move || {
            let r = crate::plane::solve(problem, solver, &mut Silent);
            // the receiver may be gone if the flight ended first
            let _ = tx.send((r, start.elapsed()));
        });
        let mut done: Option<(Result<Solution, DpError>, Duration)> = None;
        let mut switch_time = None;
        let mut pilot = LookaheadPilot::new(problem, nominal, settings.lookahead);
        let run = {
            let choose = |m: usize, s: &[f64], t: f64| -> Option<Decision> {
                if done.is_none() {
                    // real-time pacing: this decision is taken t s after the failure
                    let due = start + Duration::from_secs_f64((t * scale).min(1e9));
                    let wait = due.saturating_duration_since(Instant::now());
                    done = rx.recv_timeout(wait).ok();
                }
                match &done {
                    Some((Ok(sol), _)) => {
                        switch_time.get_or_insert(t);
                        decide(problem, &Reader { table: &sol.values, rule }, m, s)
                    }
                    // a failed solve: the look-ahead flies on, the error is returned at the end
                    _ => pilot.choose(m, s, t),
                }
            };
            simulate(choose, &at_goal, mode0, s0, COAST, &settings.sim)
        };
        let (result, wall) = match done {
            Some(d) => d,
            None => rx.recv().expect("the solver thread sends its result before it ends"),
        };
        let solution = result?;
        Ok(InFlightRun { run, switch_time_s: switch_time, solve_wall_s: wall.as_secs_f64(), solution })
    })
}
