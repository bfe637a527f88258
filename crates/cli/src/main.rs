//! `vfguide`: value-function guidance over maneuver automata, from the
//! command line. See `docs/CLI.md` (generated from this file's `--help`).

mod cli;
mod cmd_catalogue;
mod cmd_check;
mod cmd_coord;
mod cmd_edit;
mod cmd_inspect;
mod cmd_plan;
mod cmd_plot;
mod cmd_query;
mod cmd_solve;
mod cmd_synth;

use std::process::ExitCode;

use clap::Parser;
use vfguide_cli::{error, files};

use crate::cli::{Cli, Command};

fn main() -> ExitCode {
    // Rust ignores SIGPIPE, so printing into a closed pipe (`vfguide inspect f.vf | head`)
    // would panic; a command-line tool should simply stop, as other Unix tools do.
    #[cfg(unix)]
    // SAFETY: setting a signal disposition to its default before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Check(a) => cmd_check::run(a),
        Command::Synth(a) => cmd_synth::run(a),
        Command::Solve(a) => cmd_solve::run(a),
        Command::Query(a) => cmd_query::run(a),
        Command::Coord(a) => cmd_coord::run(a),
        Command::Plan(a) => cmd_plan::run(a),
        Command::Reconfigure(a) => cmd_edit::reconfigure(a),
        Command::Diff(a) => cmd_edit::diff(a),
        Command::Plot(a) => cmd_plot::run(a),
        Command::Inspect(a) => cmd_inspect::run(a),
        Command::Catalogue(a) => cmd_catalogue::run(a),
        Command::HelpMarkdown => {
            print!("{}", cli::help_markdown());
            Ok(error::EXIT_OK)
        }
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.code())
        }
    }
}
