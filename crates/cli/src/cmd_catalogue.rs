//! `vfguide catalogue build | merge | lookup`: the failure catalogue of
//! thesis 4.2.1 (docs/CATALOGUE.md). What the files mean is
//! `guidance::catalogue`'s; this module reads and writes them.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use automaton::{Automaton, Kinematics, TrimId};
use dp::{Progress, Solver, SolverSettings, Termination};
use grid::storage::{self, Precision, VfFile};
use grid::Grid;
use guidance::catalogue::{
    self, BuiltFile, CatalogueIndex, CatalogueProblem, CatalogueScenario, IndexEntry, Losses, MatchKind, Plan,
    ScenarioList, ScenarioTag, Shard, CATALOGUE_FORMAT, SCENARIOS_FORMAT,
};
use guidance::health::{reconfigure, AccelLimits, HealthMask};
use guidance::stored::{self, infinity_rule_text, SolveRecord, SolvedFor, META_ITERATIONS};
use guidance::{CoastRule, ValueFile};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};
use serde_json::json;

use crate::cli::{
    CatalogueArgs, CatalogueBuildArgs, CatalogueCommand, CatalogueLookupArgs, CatalogueMergeArgs, LossesArg,
};
use crate::cmd_check::unknown_trim;
use crate::cmd_solve::{cancel_flag, counting_bar, tolerance_and_rule};
use crate::error::{input, runtime, CliError, CmdResult, EXIT_FAILURE, EXIT_OK};
use crate::files::{automaton_for_vf, load_grid, load_spec, load_vf, read_text, write_output, LoadedGrid};

mod build;
mod index;

use build::build;
use index::{lookup, merge};

/// `format` of the timings files.
const TIMINGS_FORMAT: &str = "vfguide-catalogue-timings/1";

pub fn run(args: CatalogueArgs) -> CmdResult {
    match args.command {
        CatalogueCommand::Build(a) => build(a),
        CatalogueCommand::Merge(a) => merge(a),
        CatalogueCommand::Lookup(a) => lookup(a),
    }
}

/// Build times of a share (or of a merged catalogue): not part of the
/// index, whose bytes do not depend on when or where it was built.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Timings {
    format: String,
    key: String,
    /// Every run that completed a share (a re-run of a complete share adds
    /// one that solved nothing): its wall time and jobs.
    runs: Vec<RunTime>,
    /// Per scenario, by `k`.
    scenarios: BTreeMap<usize, ScenarioTime>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RunTime {
    /// `I/N`, or `whole`.
    shard: String,
    /// Wall time of the run, s.
    wall_s: f64,
    /// Scenarios it solved (the others were present already).
    solved: usize,
    /// Scenarios solved at the same time.
    jobs: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioTime {
    name: String,
    /// Value iteration, s.
    solve_s: f64,
    /// Reconfiguration, solve, channels, encoding and the atomic write, s.
    total_s: f64,
}

fn shard_label(shard: Option<Shard>) -> String {
    shard.map_or("whole".into(), |s| s.to_string())
}

fn index_name(shard: Option<Shard>) -> String {
    match shard {
        None => "catalogue.json".into(),
        Some(s) => format!("catalogue-shard-{}-of-{}.json", s.index, s.count),
    }
}

fn timings_name(shard: Option<Shard>) -> String {
    match shard {
        None => "timings.json".into(),
        Some(s) => format!("timings-shard-{}-of-{}.json", s.index, s.count),
    }
}

fn to_json<T: Serialize>(v: &T) -> Vec<u8> {
    let mut s = serde_json::to_string_pretty(v).expect("catalogue JSON");
    s.push('\n');
    s.into_bytes()
}

fn file_name_of(p: &Path) -> String {
    p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}

fn mb(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}
