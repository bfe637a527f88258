//! Command-line definition (clap derive). `docs/CLI.md` is generated from it.
// The doc comments below are clap help texts, shown verbatim by `--help`: TOML table names
// such as [[axis]] stay unescaped there, so rustdoc must not read them as links.
#![allow(rustdoc::broken_intra_doc_links)]

use std::path::PathBuf;

use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};

const EXIT_CODES: &str = "Exit codes: 0 success; 1 runtime failure (no solution, time limit, cancelled, \
feature not available); 2 bad input (command line, spec, grid, model or .vf file).";

/// Value-function guidance over maneuver automata.
///
/// A maneuver automaton (MA) is a set of trims (steady motions) and maneuvers (transitions
/// between trims), described in a TOML spec file (docs/FORMATS.md). `vfguide` checks specs,
/// computes value functions (minimum cost-to-go to a goal) on a grid, answers cost queries,
/// flies the guidance law of thesis Eq. 2.2 (also after a reconfiguration: lost or added
/// trims), edits and compares automata, and draws figures.
///
/// Units: feet, seconds, degrees. Continuous states are relative to the goal, in the goal
/// frame: `x` on a line, `dx,dz` in the vertical plane, `x,y,psi` in the horizontal plane.
#[derive(Parser, Debug)]
#[command(name = "vfguide", version, after_help = EXIT_CODES, max_term_width = 100)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Validate a spec: connectivity, controllability, core vs performance set for a goal.
    Check(CheckArgs),
    /// Synthesise maneuvers between the trims of a linear model (LP, thesis 3.3.1) into a spec.
    Synth(SynthArgs),
    /// Compute the value function (and partition function) of a spec on a grid.
    Solve(SolveArgs),
    /// Answer cost-to-go queries (JSON lines on stdin) from a value function.
    Query(QueryArgs),
    /// Coordination function (thesis 4.5): cost from a vehicle pose to each target pose, for task allocation.
    Coord(CoordArgs),
    /// Fly the guidance law from a start state and print the primitive sequence.
    Plan(PlanArgs),
    /// Edit an automaton (remove/add trims and maneuvers, change limits) into a new spec.
    Reconfigure(ReconfigureArgs),
    /// Compare two automaton specs.
    Diff(DiffArgs),
    /// Draw value-function maps, difference maps, partition maps and trajectories (SVG/PNG).
    Plot(PlotArgs),
    /// Show what a .vf file holds: header, grid, automaton, solver settings, size.
    Inspect(InspectArgs),
    /// Failure catalogue (thesis 4.2.1): value functions pre-computed per health state,
    /// built in shards, merged, and looked up by health mask.
    Catalogue(CatalogueArgs),
    /// Print the help of every subcommand as Markdown (docs/CLI.md).
    #[command(hide = true)]
    HelpMarkdown,
}

/// `vfguide check`.
#[derive(Args, Debug)]
#[command(after_help = EXIT_CODES)]
pub struct CheckArgs {
    /// Automaton spec file (TOML, format "vfguide-automaton/1").
    pub spec: PathBuf,
    /// Goal trim id: report which trims can reach it, why others cannot, and the
    /// controllability core (primitives the goal cannot do without) vs the performance set.
    #[arg(long, value_name = "TRIM")]
    pub goal: Option<u32>,
    /// Machine-readable JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide synth`.
#[derive(Args, Debug)]
#[command(after_help = "Exit codes: 0 never (synthesis is not available in this build); 1 the model is \
valid but LP synthesis is not available yet; 2 the model file is invalid.")]
pub struct SynthArgs {
    /// Linear-model file (TOML, format "vfguide-linear-model/1", see docs/FORMATS.md).
    pub model: PathBuf,
    /// Automaton spec file to write (written atomically).
    #[arg(short, long, value_name = "SPEC")]
    pub output: PathBuf,
    /// Machine-readable JSON on stdout: every pair with steps, duration, displacement, cost.
    #[arg(long)]
    pub json: bool,
    /// No progress bar on stderr.
    #[arg(short, long)]
    pub quiet: bool,
    /// Also write every maneuver's time history (states and inputs per step) as CSV.
    #[arg(long, value_name = "CSV")]
    pub trajectories: Option<PathBuf>,
}

/// Storage precision of the values.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrecisionArg {
    /// 4 bytes per value (relative rounding error <= 6e-8).
    F32,
    /// 8 bytes per value, lossless.
    F64,
    /// 16-bit codes (at most 2 bytes per value): quantised per trim (offset + step), |error| <= half a step, stated in
    /// the file (`vfguide inspect`); infinities exact.
    U16,
}

impl PrecisionArg {
    /// The storage precision.
    pub fn precision(self) -> grid::storage::Precision {
        use grid::storage::Precision;
        match self {
            PrecisionArg::F32 => Precision::F32,
            PrecisionArg::F64 => Precision::F64,
            PrecisionArg::U16 => Precision::U16,
        }
    }
}

/// The solver settings and storage precision of `vfguide solve` and `vfguide catalogue build`.
#[derive(Args, Debug, Clone)]
pub struct SolverArgs {
    /// Stop when the largest change of a value in one sweep is below this (cost units, s;
    /// default: the grid spec's tolerance_s, else 1e-9).
    #[arg(long, value_name = "T")]
    pub tolerance: Option<f64>,
    /// Iteration cap (per solve).
    #[arg(long, default_value_t = 10_000, value_name = "N")]
    pub max_iterations: usize,
    /// Interpolation rule at the edge of the reached region (default: the grid spec's
    /// `infinity`, else renormalize).
    #[arg(long, value_enum)]
    pub infinity: Option<InfinityArg>,
    /// Least weight of reached nodes for --infinity renormalize, in (0, 1].
    #[arg(long, default_value_t = 1e-6, value_name = "W")]
    pub min_weight: f64,
    /// How the DP forms a move's total (default: the grid spec's `reads`, else blend): blend
    /// (cost plus the multilinear read) or causal (no blend across a jump of the value;
    /// horizontal plane with strict reads only; docs/FORMATS.md, grid spec).
    #[arg(long, value_enum)]
    pub reads: Option<ReadsArg>,
    /// Storage precision of the values.
    #[arg(long, value_enum, default_value_t = PrecisionArg::F32)]
    pub precision: PrecisionArg,
}

/// How the DP forms a move's total (`guidance::Reads`).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReadsArg {
    /// The cost plus the multilinear read where the move lands (the thesis's scheme).
    Blend,
    /// No blend across a jump in the value (the edge of the poses with a direct path to a small
    /// goal): a landing cell whose corners straddle one is read on its high side, any other
    /// read is never below the largest value it reads.
    Causal,
}

impl ReadsArg {
    /// The rule.
    pub fn reads(self) -> guidance::Reads {
        match self {
            ReadsArg::Blend => guidance::Reads::Blend,
            ReadsArg::Causal => guidance::Reads::Causal,
        }
    }
}

/// How the solver reads values whose interpolation stencil touches unreached nodes.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum InfinityArg {
    /// Any unreached node in the stencil makes the value unreached (conservative; the reached
    /// region can stall when no action lands exactly on a reached node).
    Strict,
    /// Interpolate over the reached nodes when they carry at least --min-weight of the weight
    /// (the default: robust for any grid; values converge to the same fixed point inside the
    /// reachable region).
    Renormalize,
}

/// `vfguide solve`.
#[derive(Args, Debug)]
#[command(after_help = "The file holds the value function J(trim, s), a `partition` channel (bit m set \
when the optimal policy from a node relies on table mode m; at most 64 trims) and a `policy` channel \
(0 = coast, k + 1 = maneuver k of the spec, 4294967295 = none), with the automaton's name, fingerprint \
and canonical spec, trim ids, units and solver statistics. Ctrl-C cancels the solve and writes nothing.\n\n\
Exit codes: 0 written (also when the iteration cap was reached: a warning says so); 1 cancelled or \
failed; 2 bad input.")]
pub struct SolveArgs {
    /// Automaton spec file.
    pub spec: PathBuf,
    /// Grid spec file (TOML, format "vfguide-grid/1": [[axis]] tables, coast_s, [goal]).
    #[arg(long, value_name = "GRID")]
    pub grid: PathBuf,
    /// Goal trim id (the goal is this trim at the origin, within the grid spec's tolerance).
    #[arg(long, value_name = "TRIM")]
    pub goal: u32,
    /// Solver settings and storage precision.
    #[command(flatten)]
    pub solver: SolverArgs,
    /// Write the value table without the `partition` and `policy` channels (the smallest file,
    /// e.g. an onboard table with --precision u16: guidance, query and plot need only the values;
    /// plan --strategy lookahead-partition and policy plots need the policy channel).
    #[arg(long)]
    pub values_only: bool,
    /// Output value-function file (written atomically).
    #[arg(short, long, value_name = "FILE.vf")]
    pub output: PathBuf,
    /// Recalculate from this value function of another automaton on the same grid and goal (for
    /// example the nominal one, SPEC being a reconfigured automaton): values where its policy
    /// uses no primitive SPEC lacks are kept (thesis Lemmas 3.1 and 3.4), the rest is solved;
    /// the result is the cold solve's to the tolerance, in fewer sweeps. Needs its policy channel.
    #[arg(long, value_name = "NOMINAL.vf", conflicts_with = "resume")]
    pub warm_start: Option<PathBuf>,
    /// Write the solver's state to this file (atomically, f64) every --checkpoint-every seconds, so
    /// that a solve killed at any moment (even by SIGKILL) continues with --resume.
    #[arg(long, value_name = "FILE.vf")]
    pub checkpoint: Option<PathBuf>,
    /// Interval between checkpoints, s of wall time (0: after every iteration).
    #[arg(long, default_value_t = 60.0, value_name = "S", requires = "checkpoint")]
    pub checkpoint_every: f64,
    /// Continue the solve from this checkpoint (written by --checkpoint for the same spec, grid,
    /// goal and settings). On one thread (RAYON_NUM_THREADS=1) the result is the uninterrupted
    /// solve's, bit for bit; on more, the same fixed point to the tolerance.
    #[arg(long, value_name = "FILE.vf")]
    pub resume: Option<PathBuf>,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide query`.
#[derive(Args, Debug)]
#[command(after_help = "Input: one JSON object per line, {\"trim\": ID, \"state\": [s1, ...]} (the state \
relative to the goal: x ft on a line; dx,dz ft; x,y ft and psi deg). Blank lines are skipped.\n\
Output: one line per query: {\"cost\": J} (multilinear interpolation), {\"cost\": null} where the goal \
cannot be reached, {\"cost\": null, \"note\": \"...\"} for a state outside the grid, and \
{\"error\": \"...\"} for a line that is not a valid query (unknown trim, wrong dimension, bad JSON).\n\n\
Exit codes: 0 all input read (even with error lines); 1 I/O failure; 2 bad .vf file.")]
pub struct QueryArgs {
    /// Value-function file written by `vfguide solve`.
    pub vf: PathBuf,
}

/// `vfguide coord`.
#[derive(Args, Debug)]
#[command(after_help = "The value function of a horizontal-plane automaton is a coordination function \
(thesis 4.5, Eq. 4.1): the cost-to-go from the vehicle's pose to a target pose approached with a given heading is \
the value at the vehicle's pose relative to the target, in the target's frame. Poses are x,y,psi in ft, ft and deg \
(headings counter-clockwise from +x). One line per target, best first with --sort.\n\n\
With --queries: JSON lines on stdin, one query with sensor geometry per line (thesis 4.5.1), \
{\"vehicle\": [x, y, psi], \"target\": [x, y, psi], \"approach_deg\": [0, 90, 180, 270], \"cone_deg\": 10, \
\"headings\": 5, \"standoff_ft\": [500, 1000]} (approach headings relative to the target's heading; optional \
\"trim\"); one line out per query: {\"cost\": J, \"heading_deg\": .., \"approach_deg\": .., \"standoff_ft\": .., \
\"goal\": [x, y, psi], \"relative\": [x, y, psi], \"lookups\": N}, the least value over the candidate approaches \
(no path is planned), {\"cost\": null, ...} when no candidate is reachable inside the grid, {\"error\": \"...\"} for \
a bad line. Fields and units: docs/FORMATS.md, \"Coordination query lines\".\n\n\
Exit codes: 0 success (with --queries: all input read, even with error lines); 1 I/O failure; 2 bad input (file, \
pose, trim).")]
pub struct CoordArgs {
    /// Value-function file of a horizontal-plane automaton (written by `vfguide solve`).
    pub vf: PathBuf,
    /// Vehicle pose x,y,psi (ft, ft, deg).
    #[arg(long, value_name = "X,Y,PSI", allow_hyphen_values = true, required_unless_present = "queries")]
    pub vehicle: Option<String>,
    /// Target pose x,y,psi: position and approach heading (repeat for several targets).
    #[arg(long = "target", value_name = "X,Y,PSI", required_unless_present = "queries", allow_hyphen_values = true)]
    pub targets: Vec<String>,
    /// Trim the vehicle is in (default: the value function's goal trim).
    #[arg(long)]
    pub trim: Option<u32>,
    /// List targets by cost, cheapest first.
    #[arg(long)]
    pub sort: bool,
    /// Machine-readable JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Answer queries with sensor geometry, JSON lines on stdin (instead of --vehicle/--target).
    #[arg(long, conflicts_with_all = ["vehicle", "targets", "sort", "json"])]
    pub queries: bool,
    /// Cost of flying the guidance law (Eq. 2.2) on the value function from the vehicle to the
    /// goal set, instead of the lookup: the time the vehicle's own guidance takes (slower: a
    /// decision per step of the flight; never below the exact optimum).
    #[arg(long, conflicts_with = "hybrid")]
    pub fly: bool,
    /// Hybrid cost: the lookup where it is trusted, the flight of the guidance law near a jump
    /// of the value (a cell whose corners, or whose lookup and Bellman score, differ by more
    /// than twice the least time to cross it), where a lookup reads a blend of the two sides of
    /// a path discontinuity. A lookup and one decision per candidate, a flight for a few.
    #[arg(long)]
    pub hybrid: bool,
    /// With --hybrid: fly the distrusted candidates with the look-ahead pilot (thesis 3.5: a
    /// best-first search over the automaton's decisions scored by cost plus the value), which
    /// plans past a jump where the guidance law can take the wrong side (about 3 ms a flight
    /// instead of 0.1 ms on the LOCAAS study's value function).
    #[arg(long, requires = "hybrid")]
    pub look_ahead: bool,
}

/// Guidance strategies (thesis 3.1, 3.2.5).
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum StrategyArg {
    /// Nominal value function, nominal automaton (--spec).
    Nominal,
    /// Nominal value function flown on the reconfigured automaton (--new-spec).
    Reconfigured,
    /// Value function recomputed for the reconfigured automaton (--recalculated), flown on it.
    Recalculated,
    /// Reconfigured, planning many decisions ahead: best-first search over the reconfigured
    /// automaton, each plan scored by its cost plus the nominal J, to the goal.
    Lookahead,
    /// Look-ahead that may also stop where the nominal policy uses no lost primitive (the
    /// partition function, thesis Lemma 3.4, tabulated and along the flown nominal law; needs the
    /// .vf's policy channel).
    LookaheadPartition,
}

/// `vfguide plan`.
#[derive(Args, Debug)]
#[command(after_help = "The value function must belong to --spec (same automaton fingerprint). Flying it on \
another automaton is a reconfiguration: give that automaton as --new-spec and use --strategy \
reconfigured or lookahead (trims are matched by speed, flight-path angle and turn rate; a line trim \
without a match reads the two bracketing trims), or --strategy recalculated with the value function \
recomputed for --new-spec as --recalculated. --trim and --goal are trim ids of --spec.\n\n\
Exit codes: 0 goal reached; 1 no solution or time limit; 2 bad input.")]
pub struct PlanArgs {
    /// Value function computed for --spec.
    #[arg(long, value_name = "FILE.vf")]
    pub vf: PathBuf,
    /// Automaton the value function was computed for (default: the spec embedded in the .vf file).
    #[arg(long, value_name = "SPEC")]
    pub spec: Option<PathBuf>,
    /// Start state relative to the goal, comma-separated (x | dx,dz | x,y,psi), ft and deg.
    #[arg(long, value_name = "STATE", allow_hyphen_values = true)]
    pub from: String,
    /// Start trim id (of --spec).
    #[arg(long, value_name = "ID")]
    pub trim: u32,
    /// Goal trim id (of --spec; default: the goal the value function was solved for).
    #[arg(long, value_name = "TRIM")]
    pub goal: Option<u32>,
    /// Guidance strategy (default: nominal, or reconfigured when --new-spec is given).
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyArg>,
    /// Reconfigured automaton that is actually flown.
    #[arg(long, value_name = "SPEC2")]
    pub new_spec: Option<PathBuf>,
    /// Value function recomputed for --new-spec (strategy recalculated).
    #[arg(long, value_name = "FILE2.vf")]
    pub recalculated: Option<PathBuf>,
    /// Decision period, s: coast this long between decisions (default: line automata coast to
    /// the next grid breakpoint, others use the coast_s the value function was solved with).
    #[arg(long, value_name = "S")]
    pub period: Option<f64>,
    /// Goal position tolerance, ft (default: the one the value function was solved with).
    #[arg(long, value_name = "FT")]
    pub goal_tolerance: Option<f64>,
    /// Simulated time limit, s.
    #[arg(long, default_value_t = 600.0, value_name = "S")]
    pub max_time: f64,
    /// Write the trajectory as CSV (t, trim, state..., action) to this file.
    #[arg(long, value_name = "F")]
    pub csv: Option<PathBuf>,
    /// Print the run (outcome, sequence, trajectory) as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide reconfigure`.
#[derive(Args, Debug)]
#[command(after_help = "Edits are applied in this order: --edits file, --remove-maneuver, --remove-trim, \
--add-trim, --add-maneuver, --accel-limits. Removing a trim removes its maneuvers. New trims get \
maneuvers derived by the spec's maneuver model.\n\n\
Exit codes: 0 written; 1 cannot write; 2 bad input or an edit that does not apply.")]
pub struct ReconfigureArgs {
    /// Spec of the automaton to edit.
    pub spec: PathBuf,
    /// Remove a trim and its maneuvers (repeatable).
    #[arg(long, value_name = "ID")]
    pub remove_trim: Vec<u32>,
    /// Remove the maneuver FROM -> TO (repeatable), e.g. 2:1.
    #[arg(long, value_name = "A:B")]
    pub remove_maneuver: Vec<String>,
    /// Add a trim (repeatable): comma-separated key=value with id and velocity, optional
    /// name, flight_path_deg, turn_rate_deg_s, coast_cost_rate, to and from (trim ids separated
    /// by ';', or all / none; default all), e.g. id=24,velocity=3.45,to=all,from=all.
    #[arg(long, value_name = "K=V,...")]
    pub add_trim: Vec<String>,
    /// Add an explicit maneuver (repeatable): from, to, duration_s, optional cost,
    /// displacement (components separated by ';') and heading_change_deg,
    /// e.g. from=2,to=1,duration_s=3,displacement=-1.
    #[arg(long, value_name = "K=V,...")]
    pub add_maneuver: Vec<String>,
    /// New acceleration limits of a constant-acceleration model, ft/s^2; re-derives the derived
    /// maneuvers (thesis Test 3: -0.5:1).
    #[arg(long, value_name = "MIN:MAX", allow_hyphen_values = true)]
    pub accel_limits: Option<String>,
    /// JSON file with a list of edits (docs/FORMATS.md), applied first.
    #[arg(long, value_name = "FILE.json")]
    pub edits: Option<PathBuf>,
    /// Name of the new automaton (default: the old name).
    #[arg(long)]
    pub name: Option<String>,
    /// Output spec file (written atomically).
    #[arg(short, long, value_name = "NEW_SPEC")]
    pub output: PathBuf,
    /// Print the edits and the diff as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide diff`.
#[derive(Args, Debug)]
#[command(after_help = "Trims are matched by id, maneuvers by (from, to). Exit codes: 0 compared (whether \
or not they differ); 2 bad input.")]
pub struct DiffArgs {
    /// The old spec.
    pub old: PathBuf,
    /// The new spec.
    pub new: PathBuf,
    /// Machine-readable JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide plot`.
#[derive(Args, Debug)]
#[command(after_help = "What is drawn: --diff: the change OTHER - FILE (trims matched by parameters); \
--partition / --policy: partition map; --trim or --all-trims: value-function map; only --trajectory: \
the trajectory. Line automata draw all trims as one map over (x, trim velocity) and --trim as a curve \
J(x); plane automata draw a map per trim over the first two axes (further axes fixed by --at). \
A --trajectory CSV (from `vfguide plan --csv`) is drawn over maps.\n\n\
Exit codes: 0 written; 1 cannot draw or write; 2 bad input.")]
pub struct PlotArgs {
    /// Value-function file.
    pub vf: PathBuf,
    /// Trim to draw.
    #[arg(long, value_name = "ID", conflicts_with = "all_trims")]
    pub trim: Option<u32>,
    /// Draw every trim.
    #[arg(long)]
    pub all_trims: bool,
    /// Draw the difference OTHER - FILE.
    #[arg(long, value_name = "OTHER.vf")]
    pub diff: Option<PathBuf>,
    /// Draw the partition function: which set of trims the optimal policy relies on.
    #[arg(long, conflicts_with = "policy")]
    pub partition: bool,
    /// Draw the trim the optimal policy moves to next.
    #[arg(long)]
    pub policy: bool,
    /// Trajectory CSV written by `vfguide plan --csv`.
    #[arg(long, value_name = "run.csv")]
    pub trajectory: Option<PathBuf>,
    /// Values of the axes beyond the first two, comma-separated (default 0, or the axis minimum).
    #[arg(long, value_name = "V,...", allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Spec of the automaton (default: the spec embedded in the .vf file).
    #[arg(long, value_name = "SPEC")]
    pub spec: Option<PathBuf>,
    /// Output figure: .svg or .png.
    #[arg(short, long, value_name = "OUT.svg|OUT.png")]
    pub output: PathBuf,
    /// Print what was written as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide inspect`.
#[derive(Args, Debug)]
#[command(after_help = EXIT_CODES)]
pub struct InspectArgs {
    /// Value-function file.
    pub vf: PathBuf,
    /// Machine-readable JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide catalogue`.
#[derive(Args, Debug)]
pub struct CatalogueArgs {
    /// The catalogue subcommand.
    #[command(subcommand)]
    pub command: CatalogueCommand,
}

/// Catalogue subcommands.
#[derive(Subcommand, Debug)]
pub enum CatalogueCommand {
    /// Solve the value function of every failure scenario (or of one shard of them) into a directory.
    Build(CatalogueBuildArgs),
    /// Join the shards of a catalogue into one catalogue.
    Merge(CatalogueMergeArgs),
    /// Pick the catalogue's value function for a health state.
    Lookup(CatalogueLookupArgs),
}

/// Which single-primitive losses a catalogue holds.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum LossesArg {
    /// Every trim and every maneuver of the goal's controllability core, one at a time.
    Core,
    /// Every trim and every maneuver, one at a time.
    All,
    /// None: the nominal table and the --scenarios list only.
    None,
}

/// `vfguide catalogue build`.
#[derive(Args, Debug)]
#[command(after_help = "The plan: scenario 0 is `nominal`, then the single losses of --losses (trims in \
trim order, then maneuvers in spec order; the loss of the goal trim is skipped), then the --scenarios list \
in order. Scenario k belongs to shard k mod N: `--shard I/N` (0 <= I < N) builds that share only, so the N \
tasks of a job array build the whole catalogue between them (docs/CATALOGUE.md).\n\n\
Each scenario's table is solved on one thread (scenarios run in parallel, --jobs) so that its bytes do not \
depend on the machine; it is written atomically to DIR/sKKK-NAME.vf as soon as it is solved, with its scenario \
in the metadata. A re-run skips every scenario whose file is present and valid, so a killed build continues \
where it stopped. When the share is complete the index is written: DIR/catalogue.json (with --shard: \
catalogue-shard-I-of-N.json), and the build times to timings.json (timings-shard-I-of-N.json). Ctrl-C stops \
the solves under way; finished scenarios are kept.\n\n\
Exit codes: 0 the share is complete; 1 cancelled or a solve failed (finished scenarios are kept); 2 bad input.")]
pub struct CatalogueBuildArgs {
    /// Nominal automaton spec file.
    pub spec: PathBuf,
    /// Grid spec file (as for `vfguide solve`).
    #[arg(long, value_name = "GRID")]
    pub grid: PathBuf,
    /// Goal trim id (default: a line automaton's trim at rest, or a plane automaton's only straight
    /// and level trim).
    #[arg(long, value_name = "TRIM")]
    pub goal: Option<u32>,
    /// Single-primitive losses to catalogue.
    #[arg(long, value_enum, default_value_t = LossesArg::Core)]
    pub losses: LossesArg,
    /// More scenarios (TOML, or JSON for a .json file; format "vfguide-scenarios/1": [[scenario]]
    /// tables with name, lost_trims, lost_maneuvers, accel_limits).
    #[arg(long, value_name = "FILE")]
    pub scenarios: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Build only share I of N (0-based): the scenarios k with k mod N = I.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Scenarios solved at the same time (default: the available cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Solver settings and storage precision (per scenario).
    #[command(flatten)]
    pub solver: SolverArgs,
    /// No progress bar and no line per scenario.
    #[arg(short, long)]
    pub quiet: bool,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide catalogue merge`.
#[derive(Args, Debug)]
#[command(after_help = "Reads every catalogue-shard-I-of-N.json (and catalogue.json) in the DIRs, checks that \
they belong to one catalogue (same nominal automaton, grid, goal, solver settings and scenario plan) and one \
shard count, that no scenario is missing, and that every file has the size and checksum its index gives; then \
copies the files to --out (atomically) and writes catalogue.json and timings.json there. The result is the \
catalogue a one-shot build writes, byte for byte (timings.json aside). Nothing is written when a scenario is \
missing: the report names the scenarios and the shards to re-run.\n\n\
Exit codes: 0 merged; 1 scenarios missing or a file cannot be written; 2 bad input (indexes that do not \
belong together, damaged files).")]
pub struct CatalogueMergeArgs {
    /// Directories holding shards (a directory may hold several).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Output directory (created if missing; may be one of the DIRs).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// `vfguide catalogue lookup`.
#[derive(Args, Debug)]
#[command(after_help = "Prints the file of the scenario with exactly this health state, else of the scenario \
with the fewest extra losses that contains every loss given (conservative: its values are achievable and an \
upper bound, thesis Lemma 3.1; fly it on the automaton it embeds). Trim and maneuver ids are those of the \
nominal automaton.\n\n\
Exit codes: 0 a table was found; 1 no scenario covers the health state; 2 bad input.")]
pub struct CatalogueLookupArgs {
    /// Catalogue directory (with catalogue.json: a complete or merged catalogue).
    pub dir: PathBuf,
    /// A lost trim (repeatable).
    #[arg(long, value_name = "ID")]
    pub lost_trim: Vec<u32>,
    /// A lost maneuver FROM:TO (repeatable).
    #[arg(long, value_name = "A:B")]
    pub lost_maneuver: Vec<String>,
    /// Changed acceleration limits MIN:MAX, ft/s^2.
    #[arg(long, value_name = "MIN:MAX", allow_hyphen_values = true)]
    pub accel_limits: Option<String>,
    /// Print the answer as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// Exactly what `vfguide ARGS... --help` prints.
fn help_of(args: &[&str]) -> String {
    let mut argv = vec!["vfguide"];
    argv.extend_from_slice(args);
    argv.push("--help");
    match Cli::command().try_get_matches_from(argv) {
        Err(e) => e.render().to_string(),
        Ok(_) => unreachable!("--help always stops parsing"),
    }
}

/// Help of `vfguide` and every subcommand as Markdown (the content of docs/CLI.md).
pub fn help_markdown() -> String {
    let cmd = Cli::command();
    let mut out = String::new();
    out.push_str("# `vfguide` command-line reference\n\n");
    out.push_str(
        "Generated from the clap definitions in `crates/cli/src/cli.rs`; do not edit by hand. \
         Regenerate with `VFGUIDE_BLESS=1 cargo test -p vfguide-cli --test cli_doc` \
         (or `vfguide help-markdown > docs/CLI.md`). File formats: [FORMATS.md](FORMATS.md).\n\n",
    );
    out.push_str("## `vfguide`\n\n```text\n");
    out.push_str(&help_of(&[]));
    out.push_str("```\n");
    for s in cmd.get_subcommands().filter(|s| !s.is_hide_set()) {
        let name = s.get_name();
        if name == "help" {
            continue;
        }
        out.push_str(&format!("\n## `vfguide {name}`\n\n```text\n"));
        out.push_str(&help_of(&[name]));
        out.push_str("```\n");
        for sub in s.get_subcommands().filter(|c| !c.is_hide_set() && c.get_name() != "help") {
            let sub = sub.get_name();
            out.push_str(&format!("\n### `vfguide {name} {sub}`\n\n```text\n"));
            out.push_str(&help_of(&[name, sub]));
            out.push_str("```\n");
        }
    }
    out
}
