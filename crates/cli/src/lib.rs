//! The library half of the `vfguide` command-line tool: its error type and
//! exit codes, the readers of the files it takes (automaton specs, grid
//! specs, `.vf` files) and the `vfguide query` line parser.
//!
//! The binary (`src/main.rs`) holds the subcommands; these parsers live here
//! so that tests and `cargo xtask fuzz` can call them directly. Not a stable
//! API: it follows the command line.
#![warn(missing_docs)]

pub mod error;
pub mod files;
pub mod query;
