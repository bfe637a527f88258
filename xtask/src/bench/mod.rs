//! `cargo xtask bench ...`: reproducible accuracy benchmarks (docs/BENCH-LATERAL.md).
//!
//! * `bench lateral --grid GRID.toml [--grid G2.toml ...] [--fly N] [--json OUT]`:
//!   value functions of the horizontal-plane automaton
//!   `examples/lateral-nominal.toml` (a Dubins car) solved with `vfguide
//!   solve` on each grid, queried with `vfguide query` at the 1,000 start
//!   poses of `fixtures/bench/lateral-poses.csv` and compared with the
//!   exact Dubins times; optionally the first N poses flown with `vfguide
//!   plan`. `--regen-poses` rewrites the pose set from its generator.
//! * `bench solvers [--threads 1,2] [--only NAME] [--json OUT]`: throughput
//!   of the case-study solves (docs/PERFORMANCE.md), written to
//!   `target/bench/results.json`.
//! * `bench recalc [--only NAME] [--max-failures N]`: recalculation after
//!   every single trim and maneuver loss, cold and warm-started from the
//!   nominal value function; the `recalculation` list of
//!   `target/bench/results.json`.
//! * `bench quantise [--only NAME] [--json OUT]`: the case-study tables
//!   stored as f32 and as quantised u16 (bytes, stated and measured error,
//!   the case-study flights with both), written to `target/bench/quantise.json`.

mod lateral;
pub mod poses;
mod process;
mod quantise;
mod recalc;
mod report;
mod solvers;

use std::path::PathBuf;

use clap::{Args, Subcommand};

/// The benchmarks.
#[derive(Subcommand)]
pub enum BenchCmd {
    /// Horizontal-plane value functions against exact Dubins times (docs/BENCH-LATERAL.md).
    Lateral(LateralArgs),
    /// Throughput of the case-study solves on 1 and 2 threads (docs/PERFORMANCE.md).
    Solvers(solvers::SolversArgs),
    /// Recalculation after every single trim and maneuver loss, cold and warm-started (docs/PERFORMANCE.md).
    Recalc(recalc::RecalcArgs),
    /// Quantised u16 tables against f32 ones on the case-study tables (docs/PERFORMANCE.md).
    Quantise(quantise::QuantiseArgs),
}

/// `cargo xtask bench lateral`.
#[derive(Args)]
pub struct LateralArgs {
    /// Grid spec to solve and measure (repeatable; one table row each).
    #[arg(long = "grid", value_name = "GRID.toml")]
    pub grids: Vec<PathBuf>,
    /// Also fly the first N poses with `vfguide plan` (2 threads).
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub fly: usize,
    /// Where to write the JSON records (default target/bench/lateral.json).
    #[arg(long, value_name = "OUT")]
    pub json: Option<PathBuf>,
    /// Rewrite fixtures/bench/lateral-poses.csv from its generator (then run any --grid).
    #[arg(long)]
    pub regen_poses: bool,
    /// Use the existing target/release/vfguide instead of building it first.
    #[arg(long)]
    pub no_build: bool,
}

/// Run a benchmark; `Ok(false)` when it ran but something failed a check.
pub fn run(cmd: BenchCmd) -> Result<bool, String> {
    match cmd {
        BenchCmd::Lateral(args) => lateral::run(&args),
        BenchCmd::Solvers(args) => solvers::run(&args),
        BenchCmd::Recalc(args) => recalc::run(&args),
        BenchCmd::Quantise(args) => quantise::run(&args),
    }
}

/// The `q` quantile (0..=1) of ascending `sorted` values, linearly
/// interpolated between order statistics (Hyndman-Fan type 7, as numpy's
/// default); NaN for no values.
pub fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let h = (sorted.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo])
}

/// `values` sorted ascending (NaN-free input expected).
pub fn sorted(mut values: Vec<f64>) -> Vec<f64> {
    values.sort_by(f64::total_cmp);
    values
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles() {
        let v = sorted(vec![3.0, 1.0, 2.0, 4.0]);
        assert_eq!(quantile(&v, 0.5), 2.5);
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 4.0);
        assert!((quantile(&v, 0.95) - 3.85).abs() < 1e-12);
        assert_eq!(quantile(&[7.0], 0.95), 7.0);
        assert!(quantile(&[], 0.5).is_nan());
        let w = sorted((1..=101).map(f64::from).collect());
        assert_eq!(quantile(&w, 0.5), 51.0);
        assert_eq!(quantile(&w, 0.95), 96.0);
    }
}
