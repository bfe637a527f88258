//! Why value iteration with renormalised reads can fail to converge (docs/RELIABILITY.md).
//!
//! A double-integrator maneuver automaton (thesis 3.1.2) found by the Lemma 3.2 property
//! (`crates/models/tests/lemmas_plane.rs`): trims -6, -1.5, -0.7, -0.3, -0.1, 0 and 6 ft/s,
//! accelerations -0.542 / +1.763 ft/s^2, a 201-node line grid on [-10, 10] ft, the goal the
//! node at 0 ft in the trim at rest. The only trim that moves right is 6 ft/s, and stopping
//! from it takes about 33 ft: from the left of the goal no path stays on the grid.
//!
//! Strict reads leave every state but the goal unreached on this grid (no cell of a successor
//! has all its corners reached: the reason the property reads renormalised). Renormalised reads
//! drop unreached corners and read the reached ones, so a cell with one reached corner of small
//! weight reads finite: states that cannot reach the goal read each other round cycles that
//! leak a little weight towards the goal, and their values grow by about the cost of a cycle at
//! every sweep without settling (counting to infinity): after the 5,000-sweep cap, hundreds of
//! values are above 1000 s and still rising by about 0.31 s a sweep. The example prints both
//! solves.
//!
//! ```text
//! cargo run --release -p vfguide-models --example renormalised_creep
//! ```

use std::error::Error;
use std::ops::ControlFlow;

use dp::{InfinityRule, Observer, Progress, Solver, SolverSettings};
use grid::{Axis, Grid};
use guidance::{CoastRule, Goal, MaProblem};
use vfguide_models::di::ma_automaton;

/// Residual of every sweep.
struct Residuals(Vec<f64>);

impl Observer for Residuals {
    fn on_sweep(&mut self, p: &Progress) -> ControlFlow<()> {
        self.0.push(p.residual);
        ControlFlow::Continue(())
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let a = ma_automaton("creep", &[-6.0, -1.5, -0.7, -0.3, -0.1, 0.0, 6.0], -0.542_221_3, 1.763_310_4)?;
    let grid = Grid::new(vec![Axis::uniform(-10.0, 10.0, 201)?.named("x [ft]")])?;
    let rest = a.trims().iter().position(|t| t.velocity == 0.0).ok_or("no trim at rest")?;
    let goal = Goal { trims: vec![rest], position_tolerance: 0.01, heading_tolerance_deg: 0.0 };
    let problem = MaProblem::new(&a, &grid, goal, CoastRule::ToNextNode, 0.0);
    for (name, rule) in
        [("strict", InfinityRule::Strict), ("renormalised", InfinityRule::Renormalize { min_weight: 1e-6 })]
    {
        let settings = SolverSettings { tolerance: 1e-4, max_iterations: 5000, parallel: false, infinity: rule };
        let mut residuals = Residuals(Vec::new());
        let sol = guidance::plane::solve(&problem, &Solver::new(settings)?, &mut residuals)?;
        let values = sol.values.values();
        let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
        let largest = finite.iter().copied().fold(0.0, f64::max);
        let over = finite.iter().filter(|&&v| v > 1000.0).count();
        println!(
            "{name}: {:?} after {} sweeps, residual {:.4} s; {} of {} values finite, {over} of them above 1000 s, largest {largest:.1} s",
            sol.termination,
            sol.iterations,
            sol.residual,
            finite.len(),
            values.len()
        );
        if let [.., a, b] = residuals.0[..] {
            if b > 0.0 && a > 0.0 {
                println!("  last two residuals {a:.6} and {b:.6} s: ratio {:.7}", b / a);
            }
        }
    }
    Ok(())
}
