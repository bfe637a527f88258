//! A catalogue of pre-computed value functions, one per failure scenario
//! (thesis 4.2.1): the vehicle identifies its health state, then loads the
//! value function computed for that state ([`CatalogueIndex::pick`]).
//!
//! This module is the catalogue's contract, without file IO (the
//! `vfguide catalogue` commands read and write the files):
//!
//! * [`plan`]: the scenarios, in a fixed order: `nominal` first, then the
//!   single-primitive losses ([`Losses`]: by default every trim and every
//!   maneuver of the controllability core, one at a time), then the scenarios
//!   the user lists ([`ScenarioList`]); the loss of the goal trim is skipped
//!   (there is no goal left to guide to);
//! * [`Shard`]: the deterministic share of a build: scenario `k` belongs to
//!   shard `k mod n`, so the shards of a job array partition the plan;
//! * [`CatalogueProblem`] and its [`CatalogueProblem::key`]: what every table
//!   of one catalogue shares (nominal automaton, grid, goal, solver
//!   settings); every `.vf` of the catalogue records the key and its scenario
//!   ([`ScenarioTag`], solver-metadata keys `catalogue_*`, `health_mask`);
//! * [`CatalogueIndex`]: the index file (`catalogue.json`), and
//!   [`CatalogueIndex::pick`], the table for a health mask: the exact
//!   scenario, else the scenario with the fewest losses that still contains
//!   every loss of the mask (an upper bound, achievable: thesis Lemma 3.1).

use std::fmt;
use std::str::FromStr;

use automaton::{Automaton, TrimId};
use grid::storage::VfMetadata;
use grid::Grid;
use serde::{Deserialize, Serialize};

use crate::health::{reconfigure, AccelLimits, HealthMask};
use crate::stored::{StoredError, META_WALL_S};

/// `format` of the index file (`catalogue.json`, `catalogue-shard-I-of-N.json`).
pub const CATALOGUE_FORMAT: &str = "vfguide-catalogue/1";
/// `format` of a scenario list (`--scenarios FILE`, TOML or JSON).
pub const SCENARIOS_FORMAT: &str = "vfguide-scenarios/1";
/// Solver-metadata key: the catalogue's [`CatalogueProblem::key`].
pub const META_CATALOGUE_KEY: &str = "catalogue_key";
/// Solver-metadata key: the scenario's index `k` in the plan.
pub const META_SCENARIO_INDEX: &str = "catalogue_index";
/// Solver-metadata key: the scenario's name.
pub const META_SCENARIO_NAME: &str = "catalogue_scenario";
/// Solver-metadata key: the scenario's health mask ([`HealthMask::to_metadata`]).
pub const META_HEALTH_MASK: &str = "health_mask";
/// Solver-metadata key: the fingerprint of the nominal automaton the mask applies to.
pub const META_NOMINAL_FINGERPRINT: &str = "nominal_fingerprint";

/// Which single-primitive losses a catalogue holds besides `nominal` and
/// the listed scenarios.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Losses {
    /// Every trim and every maneuver of the controllability core of the goal
    /// (`Automaton::controllability`), one at a time: the failures that make
    /// part of the destination region unreachable, where the nominal value
    /// function is least fit to fly.
    Core,
    /// Every trim and every maneuver, one at a time.
    All,
    /// None: `nominal` and the listed scenarios only.
    None,
}

impl Losses {
    /// `core`, `all` or `none`.
    pub fn as_str(self) -> &'static str {
        match self {
            Losses::Core => "core",
            Losses::All => "all",
            Losses::None => "none",
        }
    }
}

/// A scenario of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CatalogueScenario {
    /// Position in the plan (0 = `nominal`).
    pub k: usize,
    /// Name (`nominal`, `trim-9`, `maneuver-1-2`, or the listed name).
    pub name: String,
    /// The health state (canonical).
    pub mask: HealthMask,
}

/// A scenario the plan leaves out, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Skipped {
    /// Name it would have had.
    pub name: String,
    /// Its health state.
    pub mask: HealthMask,
    /// Why it is not built.
    pub reason: String,
}

/// The scenarios of a catalogue, in plan order, and those left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Scenario `k` is `scenarios[k]`.
    pub scenarios: Vec<CatalogueScenario>,
    /// Left out (the loss of the goal trim).
    pub skipped: Vec<Skipped>,
}

/// A scenario list (`vfguide catalogue build --scenarios FILE`), TOML:
///
/// ```toml
/// format = "vfguide-scenarios/1"
///
/// [[scenario]]
/// name = "test1-trims-1-4"       # letters, digits, '.', '_', '-'
/// lost_trims = [1, 2, 3, 4]
///
/// [[scenario]]
/// name = "test3-decel"
/// lost_maneuvers = [[21, 12]]
/// accel_limits = { accel_min = -0.5, accel_max = 1.0 }   # ft/s^2
/// ```
///
/// or the same as JSON (`{"format": ..., "scenario": [{...}]}`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioList {
    /// Must be [`SCENARIOS_FORMAT`].
    pub format: String,
    /// The scenarios, in order.
    #[serde(default)]
    pub scenario: Vec<ListedScenario>,
}

/// One scenario of a [`ScenarioList`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ListedScenario {
    /// Name: 1-64 of `A-Z a-z 0-9 . _ -`, unique in the catalogue.
    pub name: String,
    /// Trims lost.
    #[serde(default)]
    pub lost_trims: Vec<TrimId>,
    /// Maneuvers lost, `[from, to]`.
    #[serde(default)]
    pub lost_maneuvers: Vec<(TrimId, TrimId)>,
    /// New acceleration limits, ft/s^2.
    #[serde(default)]
    pub accel_limits: Option<AccelLimits>,
}

impl ListedScenario {
    /// Its health mask (not yet canonical).
    pub fn mask(&self) -> HealthMask {
        HealthMask {
            lost_trims: self.lost_trims.clone(),
            lost_maneuvers: self.lost_maneuvers.clone(),
            accel_limits: self.accel_limits,
        }
    }
}

/// A plan, shard or scenario that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CatalogueError {
    /// A listed scenario is invalid.
    #[error("{origin}: scenario {number} (`{name}`): {what}")]
    Scenario {
        /// The scenario list, as named by the caller.
        origin: String,
        /// 1-based position in the list.
        number: usize,
        /// Its name.
        name: String,
        /// What is wrong and what would be valid.
        what: String,
    },
    /// A `--shard` text is invalid.
    #[error("shard {text:?}: {what}")]
    Shard {
        /// The text.
        text: String,
        /// What is wrong.
        what: String,
    },
    /// The goal trim is not a trim of the automaton.
    #[error("automaton `{automaton}`: goal trim {goal}: {what}")]
    Goal {
        /// Automaton name.
        automaton: String,
        /// The goal trim id given.
        goal: TrimId,
        /// What is wrong.
        what: String,
    },
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.len() <= 64
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '.' || c == '_' || c == '-')
}

/// The scenarios of a catalogue for `nominal` and goal trim `goal`:
/// `nominal` (k = 0), then the single losses of `losses` (trims in trim
/// order, then maneuvers in spec order), then `listed` in order.
/// `origin` names the scenario list in errors.
///
/// # Errors
/// [`CatalogueError::Scenario`] for a listed scenario with a bad or
/// duplicate name, a mask that names something `nominal` lacks or does not
/// apply, a loss of the goal trim, or the same health state as an earlier
/// scenario; [`CatalogueError::Goal`] when `goal` is not a trim.
pub fn plan(
    nominal: &Automaton,
    goal: TrimId,
    losses: Losses,
    listed: &[ListedScenario],
    origin: &str,
) -> Result<Plan, CatalogueError> {
    let report = nominal.controllability(goal).map_err(|e| CatalogueError::Goal {
        automaton: nominal.name().into(),
        goal,
        what: e.to_string(),
    })?;
    let mut out: Vec<CatalogueScenario> = Vec::new();
    let mut skipped = Vec::new();
    let push = |out: &mut Vec<CatalogueScenario>, name: String, mask: HealthMask| {
        let k = out.len();
        out.push(CatalogueScenario { k, name, mask });
    };
    push(&mut out, "nominal".into(), HealthMask::nominal());
    let (trims, maneuvers): (Vec<TrimId>, Vec<(TrimId, TrimId)>) = match losses {
        Losses::Core => (report.core_trims.clone(), report.core_maneuvers.clone()),
        Losses::All => (
            nominal.trims().iter().map(|t| t.id).collect(),
            nominal.maneuvers().iter().map(|m| (m.from, m.to)).collect(),
        ),
        Losses::None => (Vec::new(), Vec::new()),
    };
    for t in trims {
        let mask = HealthMask::lose_trim(t);
        if t == goal {
            skipped.push(Skipped {
                name: format!("trim-{t}"),
                mask,
                reason: format!("trim {t} is the goal trim: without it there is no goal to guide to"),
            });
        } else {
            push(&mut out, format!("trim-{t}"), mask);
        }
    }
    for (a, b) in maneuvers {
        push(&mut out, format!("maneuver-{a}-{b}"), HealthMask::lose_maneuver(a, b));
    }
    for (i, s) in listed.iter().enumerate() {
        let bad = |what: String| CatalogueError::Scenario {
            origin: origin.into(),
            number: i + 1,
            name: s.name.clone(),
            what,
        };
        if !valid_name(&s.name) {
            return Err(bad("the name must be 1-64 characters of A-Z, a-z, 0-9, '.', '_' and '-'".into()));
        }
        if let Some(o) = out.iter().find(|o| o.name == s.name) {
            return Err(bad(format!("the name is taken by scenario {} of the catalogue", o.k)));
        }
        let mask = s.mask().canonical(nominal).map_err(|e| bad(e.to_string()))?;
        if mask.lost_trims.contains(&goal) {
            return Err(bad(format!("it loses goal trim {goal}: there is no goal to guide to")));
        }
        reconfigure(nominal, &mask).map_err(|e| bad(e.to_string()))?;
        if let Some(o) = out.iter().find(|o| o.mask == mask) {
            return Err(bad(format!("it is the same health state as scenario {} (`{}`)", o.k, o.name)));
        }
        push(&mut out, s.name.clone(), mask);
    }
    Ok(Plan { scenarios: out, skipped })
}

/// The file name of scenario `k` of a plan of `total` scenarios:
/// `s007-trim-9.vf` (the index zero-padded to at least 3 digits, so the
/// files list in plan order).
pub fn file_name(k: usize, total: usize, name: &str) -> String {
    let width = total.saturating_sub(1).to_string().len().max(3);
    format!("s{k:0width$}-{name}.vf")
}

/// One share of a catalogue build: scenario `k` belongs to shard `k mod
/// count` (round-robin, so the shares of a plan whose costly scenarios
/// cluster stay balanced). Written `INDEX/COUNT` with `0 <= INDEX < COUNT`
/// (Slurm `--array=0-3` with `$SLURM_ARRAY_TASK_ID/4`, Kubernetes
/// `$JOB_COMPLETION_INDEX/4`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This share, `0..count`.
    pub index: usize,
    /// Number of shares.
    pub count: usize,
}

impl Shard {
    /// The whole catalogue in one share.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Whether scenario `k` is in this share.
    pub fn contains(&self, k: usize) -> bool {
        k % self.count == self.index
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = CatalogueError;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let bad = |what: String| CatalogueError::Shard { text: text.into(), what };
        let (i, n) = text.split_once('/').ok_or_else(|| bad("expected INDEX/COUNT, e.g. 0/4".into()))?;
        let i: usize = i.trim().parse().map_err(|_| bad(format!("{i:?} is not a shard index")))?;
        let n: usize = n.trim().parse().map_err(|_| bad(format!("{n:?} is not a shard count")))?;
        if n == 0 {
            return Err(bad("the shard count must be at least 1".into()));
        }
        if i >= n {
            return Err(bad(format!("shard indices run from 0 to {} for {n} shards", n - 1)));
        }
        Ok(Shard { index: i, count: n })
    }
}

/// 64-bit FNV-1a, as 16 hex digits.
fn fnv_hex(parts: &[&[u8]]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for &b in p.iter().chain([0u8].iter()) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

/// Fingerprint of a grid (16 hex digits): every axis's name, period and
/// breakpoints (their bits).
pub fn grid_fingerprint(grid: &Grid) -> String {
    let mut bytes = Vec::new();
    for a in grid.axes() {
        bytes.extend_from_slice(a.name().as_bytes());
        bytes.push(0);
        bytes.extend_from_slice(&a.period().unwrap_or(0.0).to_bits().to_le_bytes());
        for p in a.points() {
            bytes.extend_from_slice(&p.to_bits().to_le_bytes());
        }
    }
    fnv_hex(&[b"vfguide-grid-fingerprint/1", &bytes])
}

/// What every table of one catalogue shares, as its index records it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatalogueProblem {
    /// Name of the nominal automaton.
    pub nominal_name: String,
    /// Its fingerprint (`Automaton::fingerprint`).
    pub nominal_fingerprint: String,
    /// The spec file's name (not its directory).
    pub spec_file: String,
    /// The grid spec file's name.
    pub grid_file: String,
    /// Grid nodes.
    pub grid_points: usize,
    /// [`grid_fingerprint`].
    pub grid_fingerprint: String,
    /// Goal trim id.
    pub goal_trim: TrimId,
    /// Goal position tolerance, ft.
    pub position_tolerance_ft: f64,
    /// Goal heading tolerance, deg.
    pub heading_tolerance_deg: f64,
    /// Coasting rule (`CoastRule::to_metadata`).
    pub coast: String,
    /// Infinity rule (`stored::infinity_rule_text`).
    pub infinity_rule: String,
    /// Convergence tolerance of value iteration, cost units (s).
    pub tolerance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Storage precision (`f32`, `f64`).
    pub precision: String,
    /// The single losses catalogued.
    pub losses: Losses,
    /// The scenario list's file name, if any.
    pub scenarios_file: Option<String>,
}

impl CatalogueProblem {
    /// The catalogue key (16 hex digits): a hash of everything that makes the
    /// tables (nominal automaton, grid, goal, coasting, infinity rule,
    /// tolerance, iteration cap, precision); not of file names, nor of
    /// which scenarios are planned (a table stays valid when scenarios are
    /// added).
    pub fn key(&self) -> String {
        let text = format!(
            "{}\n{}\n{}\n{:?}\n{:?}\n{}\n{}\n{:?}\n{}\n{}",
            self.nominal_fingerprint,
            self.grid_fingerprint,
            self.goal_trim,
            self.position_tolerance_ft,
            self.heading_tolerance_deg,
            self.coast,
            self.infinity_rule,
            self.tolerance,
            self.max_iterations,
            self.precision
        );
        fnv_hex(&[b"vfguide-catalogue-key/1", text.as_bytes()])
    }
}

/// Key of a plan (16 hex digits): every scenario's index, name and mask and
/// every skipped scenario.
pub fn plan_key(plan: &Plan) -> String {
    let mut text = String::new();
    for s in &plan.scenarios {
        text.push_str(&format!("{} {} {}\n", s.k, s.name, s.mask.to_metadata()));
    }
    for s in &plan.skipped {
        text.push_str(&format!("skipped {} {}\n", s.name, s.mask.to_metadata()));
    }
    fnv_hex(&[b"vfguide-catalogue-plan/1", text.as_bytes()])
}

/// What a catalogue `.vf` records about its scenario (solver-metadata keys
/// [`META_CATALOGUE_KEY`], [`META_SCENARIO_INDEX`], [`META_SCENARIO_NAME`],
/// [`META_HEALTH_MASK`], [`META_NOMINAL_FINGERPRINT`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioTag {
    /// [`CatalogueProblem::key`].
    pub key: String,
    /// The scenario.
    pub scenario: CatalogueScenario,
    /// Fingerprint of the nominal automaton.
    pub nominal_fingerprint: String,
}

impl ScenarioTag {
    /// Record the tag in `md` (the metadata `stored::metadata` wrote for
    /// the scenario's table) and drop the solve's wall time: a catalogue
    /// table's bytes depend only on the problem, never on the machine or the
    /// moment it was built (build times go to the catalogue's timings file).
    pub fn write(&self, md: &mut VfMetadata) {
        md.solver.retain(|(k, _)| k != META_WALL_S);
        let kv = |k: &str, v: String| (k.to_string(), v);
        md.solver.extend([
            kv(META_CATALOGUE_KEY, self.key.clone()),
            kv(META_SCENARIO_INDEX, self.scenario.k.to_string()),
            kv(META_SCENARIO_NAME, self.scenario.name.clone()),
            kv(META_HEALTH_MASK, self.scenario.mask.to_metadata()),
            kv(META_NOMINAL_FINGERPRINT, self.nominal_fingerprint.clone()),
        ]);
    }

    /// Read the tag from a `.vf`'s metadata; `Ok(None)` when the file is not
    /// a catalogue table (no [`META_CATALOGUE_KEY`]). `origin` names the file.
    ///
    /// # Errors
    /// [`StoredError`] naming the file and key when a tag key is missing or
    /// malformed.
    pub fn read(md: &VfMetadata, origin: &str) -> Result<Option<ScenarioTag>, StoredError> {
        let Some(key) = md.solver_setting(META_CATALOGUE_KEY) else { return Ok(None) };
        let get = |key: &'static str, what: &'static str| {
            md.solver_setting(key).ok_or(StoredError::Missing { file: origin.into(), key, what })
        };
        let k_text = get(META_SCENARIO_INDEX, "the scenario's index in the catalogue")?;
        let k = k_text.parse().map_err(|_| StoredError::Invalid {
            file: origin.into(),
            key: META_SCENARIO_INDEX,
            value: k_text.into(),
            expected: "a scenario index (0, 1, ...)".into(),
        })?;
        let name = get(META_SCENARIO_NAME, "the scenario's name")?.to_string();
        let m_text = get(META_HEALTH_MASK, "the scenario's health mask")?;
        let mask = HealthMask::from_metadata(m_text).map_err(|e| StoredError::Invalid {
            file: origin.into(),
            key: META_HEALTH_MASK,
            value: m_text.into(),
            expected: e.to_string(),
        })?;
        let nominal_fingerprint = get(META_NOMINAL_FINGERPRINT, "the nominal automaton's fingerprint")?.to_string();
        Ok(Some(ScenarioTag { key: key.into(), scenario: CatalogueScenario { k, name, mask }, nominal_fingerprint }))
    }
}

/// What a built scenario's file holds, as the index lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuiltFile {
    /// Size of the `.vf` on disk, bytes.
    pub bytes: u64,
    /// CRC-32 of the `.vf` payload (its header's checksum), 8 hex digits.
    pub crc32: String,
    /// Fingerprint of the reconfigured automaton solved.
    pub automaton_fingerprint: String,
    /// Its trims.
    pub trims: usize,
    /// Its maneuvers.
    pub maneuvers: usize,
    /// Value-iteration sweeps.
    pub sweeps: usize,
    /// Residual of the last sweep, cost units.
    pub residual: f64,
    /// `converged` or `max-iterations`.
    pub termination: String,
    /// Finite values (states from which the goal is reachable).
    pub finite_values: usize,
    /// Values in the table (trims x grid nodes).
    pub values: usize,
}

/// One scenario in the index.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IndexEntry {
    /// Position in the plan.
    pub k: usize,
    /// Name.
    pub name: String,
    /// Health state.
    pub mask: HealthMask,
    /// File name, in the catalogue's directory.
    pub file: String,
    /// The file, when this index holds it (a shard's index lists the whole
    /// plan but holds only its share).
    #[serde(default)]
    pub built: Option<BuiltFile>,
}

/// How a picked table relates to the health mask asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MatchKind {
    /// The table was computed for exactly this health state: fly it on the
    /// reconfigured automaton, it is optimal there (up to the grid).
    Exact,
    /// The table was computed for a vehicle that lost more (every loss of
    /// the mask and more): fly it on the automaton it embeds; its values are
    /// achievable and an upper bound of the optimum.
    Conservative {
        /// Trims and maneuvers the table's scenario names lost that the mask
        /// does not (a trim counts once, with its maneuvers).
        extra: usize,
    },
}

/// The index of a catalogue (`catalogue.json`; a shard's is
/// `catalogue-shard-I-of-N.json`). Deterministic: the same plan, problem
/// and files give the same bytes, however the build was split; build times
/// are in the timings file beside it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CatalogueIndex {
    /// [`CATALOGUE_FORMAT`].
    pub format: String,
    /// [`CatalogueProblem::key`].
    pub key: String,
    /// [`plan_key`].
    pub plan_key: String,
    /// The shared problem.
    pub problem: CatalogueProblem,
    /// The share this index holds (`None`: the whole catalogue).
    pub shard: Option<Shard>,
    /// Every scenario of the plan, in order.
    pub scenarios: Vec<IndexEntry>,
    /// Scenarios left out.
    pub skipped: Vec<Skipped>,
    /// Files this index holds.
    pub files: usize,
    /// Their total size on disk, bytes.
    pub total_bytes: u64,
}

impl CatalogueIndex {
    /// The table for health state `mask` (canonical, for the nominal
    /// automaton of the catalogue): the scenario with exactly this mask;
    /// else, among the scenarios that [`HealthMask::covers`] it, the one
    /// with the fewest extra losses (then the fewest losses, then the lowest
    /// `k`); `None` if no built
    /// scenario covers it (guidance then flies the nominal value function
    /// reconfigured, with look-ahead, or recalculates).
    pub fn pick(&self, mask: &HealthMask) -> Option<(&IndexEntry, MatchKind)> {
        let built = || self.scenarios.iter().filter(|e| e.built.is_some());
        if let Some(e) = built().find(|e| &e.mask == mask) {
            return Some((e, MatchKind::Exact));
        }
        let extra = |e: &IndexEntry| {
            e.mask.lost_trims.iter().filter(|t| !mask.lost_trims.contains(t)).count()
                + e.mask.lost_maneuvers.iter().filter(|m| !mask.lost_maneuvers.contains(m)).count()
        };
        built()
            .filter(|e| e.mask.covers(mask))
            .min_by_key(|e| (extra(e), e.mask.losses(), e.k))
            .map(|e| (e, MatchKind::Conservative { extra: extra(e) }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::di;

    fn listed(name: &str, trims: &[TrimId], mans: &[(TrimId, TrimId)]) -> ListedScenario {
        ListedScenario {
            name: name.into(),
            lost_trims: trims.to_vec(),
            lost_maneuvers: mans.to_vec(),
            accel_limits: None,
        }
    }

    #[test]
    fn the_default_plan_is_nominal_then_core_losses_without_the_goal() {
        // trims -1, 0, 1, 2 ft/s, goal 2 (v = 0): trim 1 is the last negative one (core)
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let p = plan(&a, 2, Losses::Core, &[], "-").unwrap();
        let names: Vec<&str> = p.scenarios.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["nominal", "trim-1"]);
        assert_eq!(p.skipped.len(), 1);
        assert!(p.skipped[0].reason.contains("goal trim"), "{}", p.skipped[0].reason);
        let all = plan(&a, 2, Losses::All, &[], "-").unwrap();
        assert_eq!(all.scenarios.len(), 1 + 3 + 12);
        assert!(all.scenarios.iter().enumerate().all(|(k, s)| s.k == k));
        assert_eq!(plan(&a, 2, Losses::None, &[], "-").unwrap().scenarios.len(), 1);
        let e = plan(&a, 9, Losses::Core, &[], "-").unwrap_err();
        assert!(matches!(e, CatalogueError::Goal { goal: 9, .. }) && e.to_string().contains("goal trim 9"), "{e}");
    }

    #[test]
    fn listed_scenarios_are_checked_and_named_in_errors() {
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let ok = plan(&a, 2, Losses::Core, &[listed("lose-3-and-4", &[4, 3], &[(4, 1)])], "s.toml").unwrap();
        assert_eq!(ok.scenarios[2].mask.lost_trims, vec![3, 4]);
        assert!(ok.scenarios[2].mask.lost_maneuvers.is_empty());
        for (s, want) in [
            (listed("bad name", &[3], &[]), "name must be"),
            (listed("trim-1", &[3], &[]), "taken by scenario 1"),
            (listed("x", &[9], &[]), "no trim 9"),
            (listed("x", &[2], &[]), "loses goal trim 2"),
            (listed("x", &[1], &[]), "same health state as scenario 1"),
        ] {
            let e = plan(&a, 2, Losses::Core, &[s], "s.toml").unwrap_err().to_string();
            assert!(e.starts_with("s.toml: scenario 1 (`"), "{e}");
            assert!(e.contains(want), "{e}");
        }
    }

    #[test]
    fn shards_partition_the_plan_round_robin() {
        let shards: Vec<Shard> = (0..3).map(|i| format!("{i}/3").parse().unwrap()).collect();
        for k in 0..20 {
            assert_eq!(shards.iter().filter(|s| s.contains(k)).count(), 1);
            assert!(shards[k % 3].contains(k));
        }
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
        assert_eq!("2/5".parse::<Shard>().unwrap().to_string(), "2/5");
        assert_eq!(file_name(7, 12, "trim-9"), "s007-trim-9.vf");
        assert_eq!(file_name(7, 1200, "x"), "s0007-x.vf");
    }

    #[test]
    fn tags_round_trip_and_drop_the_wall_time() {
        let mut md = VfMetadata { solver: vec![("wall_s".into(), "1.5".into())], ..VfMetadata::default() };
        let tag = ScenarioTag {
            key: "0123456789abcdef".into(),
            scenario: CatalogueScenario { k: 3, name: "trim-9".into(), mask: HealthMask::lose_trim(9) },
            nominal_fingerprint: "fedcba9876543210".into(),
        };
        tag.write(&mut md);
        assert!(md.solver_setting(META_WALL_S).is_none());
        assert_eq!(ScenarioTag::read(&md, "f.vf").unwrap(), Some(tag));
        assert_eq!(ScenarioTag::read(&VfMetadata::default(), "f.vf").unwrap(), None);
        md.solver.retain(|(k, _)| k != META_HEALTH_MASK);
        let e = ScenarioTag::read(&md, "f.vf").unwrap_err().to_string();
        assert!(e.contains("f.vf") && e.contains(META_HEALTH_MASK), "{e}");
    }

    #[test]
    fn pick_prefers_the_exact_mask_then_the_smallest_cover() {
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let p = plan(
            &a,
            2,
            Losses::Core,
            &[listed("lose-4", &[4], &[]), listed("lose-3-4", &[3, 4], &[]), listed("lose-4-1", &[4], &[(3, 1)])],
            "-",
        )
        .unwrap();
        let entry = |s: &CatalogueScenario| IndexEntry {
            k: s.k,
            name: s.name.clone(),
            mask: s.mask.clone(),
            file: file_name(s.k, p.scenarios.len(), &s.name),
            built: Some(BuiltFile {
                bytes: 1,
                crc32: "0".into(),
                automaton_fingerprint: String::new(),
                trims: 0,
                maneuvers: 0,
                sweeps: 0,
                residual: 0.0,
                termination: "converged".into(),
                finite_values: 0,
                values: 0,
            }),
        };
        let index = CatalogueIndex {
            format: CATALOGUE_FORMAT.into(),
            key: String::new(),
            plan_key: plan_key(&p),
            problem: CatalogueProblem {
                nominal_name: "di".into(),
                nominal_fingerprint: a.fingerprint(),
                spec_file: String::new(),
                grid_file: String::new(),
                grid_points: 0,
                grid_fingerprint: String::new(),
                goal_trim: 2,
                position_tolerance_ft: 0.0,
                heading_tolerance_deg: 0.0,
                coast: String::new(),
                infinity_rule: String::new(),
                tolerance: 1e-9,
                max_iterations: 1,
                precision: "f32".into(),
                losses: Losses::Core,
                scenarios_file: None,
            },
            shard: None,
            scenarios: p.scenarios.iter().map(entry).collect(),
            skipped: p.skipped.clone(),
            files: 0,
            total_bytes: 0,
        };
        let pick = |m: HealthMask| index.pick(&m.canonical(&a).unwrap()).map(|(e, kind)| (e.name.as_str(), kind));
        assert_eq!(pick(HealthMask::nominal()), Some(("nominal", MatchKind::Exact)));
        assert_eq!(pick(HealthMask::lose_trim(4)), Some(("lose-4", MatchKind::Exact)));
        assert_eq!(pick(HealthMask::lose_trim(3)), Some(("lose-3-4", MatchKind::Conservative { extra: 1 })));
        assert_eq!(pick(HealthMask::lose_maneuver(4, 3)), Some(("lose-4", MatchKind::Conservative { extra: 1 })));
        // covered by `trim-1` and by `lose-4-1`, one extra loss each: the one with fewer losses
        assert_eq!(pick(HealthMask::lose_maneuver(3, 1)), Some(("trim-1", MatchKind::Conservative { extra: 1 })));
        assert_eq!(
            pick(HealthMask { lost_trims: vec![4], lost_maneuvers: vec![(3, 1)], accel_limits: None }),
            Some(("lose-4-1", MatchKind::Exact))
        );
        assert_eq!(pick(HealthMask::lose_maneuver(1, 3)), Some(("trim-1", MatchKind::Conservative { extra: 1 })));
        let limits = Some(crate::health::AccelLimits { accel_min: -0.5, accel_max: 1.0 });
        assert_eq!(
            pick(HealthMask { accel_limits: limits, ..HealthMask::nominal() }),
            None,
            "no table has these limits"
        );
        // the key ignores file names and the plan
        let mut other = index.problem.clone();
        other.spec_file = "elsewhere.toml".into();
        other.losses = Losses::All;
        assert_eq!(other.key(), index.problem.key());
        other.tolerance = 1e-6;
        assert_ne!(other.key(), index.problem.key());
    }
}
