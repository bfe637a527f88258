//! Errors of the command-line tool and their exit codes.

use std::fmt;

/// Exit code: success.
pub const EXIT_OK: u8 = 0;
/// Exit code: runtime failure (no solution, cancelled, I/O failure, not available).
pub const EXIT_FAILURE: u8 = 1;
/// Exit code: bad input (command line, spec, grid, model or `.vf` file).
pub const EXIT_INPUT: u8 = 2;

/// An error to report on stderr, with the exit code it maps to.
#[derive(Debug)]
pub enum CliError {
    /// Bad input: exit code 2.
    Input(String),
    /// Runtime failure: exit code 1.
    Runtime(String),
}

impl CliError {
    /// The process exit code.
    pub fn code(&self) -> u8 {
        match self {
            CliError::Input(_) => EXIT_INPUT,
            CliError::Runtime(_) => EXIT_FAILURE,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input(m) | CliError::Runtime(m) => f.write_str(m),
        }
    }
}

/// Shorthand for a bad-input error.
pub fn input(msg: impl Into<String>) -> CliError {
    CliError::Input(msg.into())
}

/// Shorthand for a runtime error.
pub fn runtime(msg: impl Into<String>) -> CliError {
    CliError::Runtime(msg.into())
}

/// Result of a subcommand: the exit code on success.
pub type CmdResult = Result<u8, CliError>;
