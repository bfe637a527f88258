//! Repository automation for vfguide (`cargo xtask ...`, matklad's cargo-xtask).
//!
//! * `cargo xtask casestudy [--only STUDY]... [--check] [--bless]`: reproduce
//!   the thesis case studies, write `target/casestudy/results.json`,
//!   `REPORT.md` and figures; `--check` compares with the committed
//!   `fixtures/casestudy/*.json` and exits non-zero naming every regression;
//!   `--bless` rewrites those fixtures from this run.
//! * `cargo xtask fixtures [--check]`: regenerate the LP-synthesised
//!   automaton fixtures (longitudinal Tables A.5-A.10) in `fixtures/automata/`
//!   and `examples/`; `--check` fails if a committed file differs.
//! * `cargo xtask bench lateral --grid GRID.toml [--grid ...] [--fly N]
//!   [--json OUT] [--regen-poses]`: accuracy benchmark of horizontal-plane
//!   value functions against exact Dubins times on the fixed pose set
//!   `fixtures/bench/lateral-poses.csv` (docs/BENCH-LATERAL.md).
//! * `cargo xtask fuzz [--cases N] [--target NAME]... [--seed S]`: fuzz every
//!   input path (specs, grids, models, query lines, edits, `.vf`) with
//!   mutations of valid files; findings go to `target/fuzz/<target>/crash-N`
//!   (docs/RELIABILITY.md).

mod bench;
mod casestudy;
mod fixtures;
mod fuzz;
mod overrides;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Every allocation goes through the fuzzer's watch (inert unless armed).
#[global_allocator]
static ALLOCATOR: fuzz::alloc::Tracking = fuzz::alloc::Tracking;

#[derive(Parser)]
#[command(name = "xtask", about = "vfguide repository automation")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Reproduce the thesis case studies as regression fixtures.
    Casestudy {
        /// Run only these studies (double-integrator, longitudinal, lateral, coordination, strategies).
        #[arg(long = "only", value_name = "STUDY")]
        only: Vec<String>,
        /// Compare with fixtures/casestudy/*.json and fail on any regression.
        #[arg(long)]
        check: bool,
        /// Rewrite fixtures/casestudy/*.json from this run.
        #[arg(long, conflicts_with = "check")]
        bless: bool,
        /// Skip figures (faster).
        #[arg(long)]
        no_figures: bool,
    },
    /// Regenerate the synthesised automaton fixtures (longitudinal, Tables A.5-A.10).
    Fixtures {
        /// Verify the committed files instead of writing them.
        #[arg(long)]
        check: bool,
    },
    /// Fuzz every input path with mutations of valid files (docs/RELIABILITY.md).
    Fuzz {
        /// Inputs per target.
        #[arg(long, default_value_t = 10_000)]
        cases: u64,
        /// Fuzz only these targets (spec, grid, model, query, edits, vf).
        #[arg(long = "target", value_name = "NAME")]
        targets: Vec<String>,
        /// Seed of the input generator (runs are deterministic per seed).
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
    /// Accuracy benchmarks (docs/BENCH-LATERAL.md).
    Bench {
        #[command(subcommand)]
        which: bench::BenchCmd,
    },
}

/// The workspace root.
pub fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask lives in the workspace").to_path_buf()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Casestudy { only, check, bless, no_figures } => match casestudy::run(&only, check, bless, !no_figures) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::FAILURE,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Cmd::Fixtures { check } => match fixtures::run(check) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::FAILURE,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Cmd::Fuzz { cases, targets, seed } => match fuzz::run(cases, &targets, seed) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::FAILURE,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Cmd::Bench { which } => match bench::run(which) {
            Ok(true) => ExitCode::SUCCESS,
            Ok(false) => ExitCode::FAILURE,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
    }
}
