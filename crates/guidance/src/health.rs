//! The health state handed to guidance by a health monitor (thesis 4.2.1,
//! 4.3), and the safe trim guidance commands until a failure is identified.
//!
//! The thesis assumes a health monitor that tells guidance which motion
//! primitives are still achievable (turn rate, flight-path angle and
//! velocity limits) and models it as an input (section 4.3). Here that input
//! is a [`HealthReport`]: a [`HealthMask`] of the trims and maneuvers lost
//! (and changed acceleration limits), relative to the nominal automaton, and
//! the time the failure was identified.
//!
//! * [`reconfigure`] turns (nominal automaton, mask) into the reconfigured
//!   automaton with the reconfiguration edits of `automaton::apply_edits`;
//! * [`SafeTrim`] is the trim of the controllability core that every trim
//!   connects to (section 4.2.1: "maneuver the vehicle to a controllable trim
//!   state until the new system configuration is known");
//! * [`fly_with_health`] flies a run from the failure: the safe-trim command
//!   until the identification time, then any guidance law (usually Eq. 2.2
//!   with the catalogue's value function for the mask, [`crate::catalogue`]).

use std::collections::{BTreeSet, VecDeque};
use std::fmt;

use automaton::{apply_edits, Automaton, AutomatonError, Edit, TrimId};
use serde::{Deserialize, Serialize};

use crate::law::{simulate, Decision, Run, SimSettings, MAX_STATE};
use crate::ma::{apply_maneuver, coast, maneuver_label, MaProblem, COAST};

/// New acceleration limits of a constant-acceleration maneuver model, ft/s^2.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccelLimits {
    /// Deceleration limit, ft/s^2, < 0.
    pub accel_min: f64,
    /// Acceleration limit, ft/s^2, > 0.
    pub accel_max: f64,
}

/// What a failure took from the nominal automaton: the trims and maneuvers
/// no longer available (by trim ids) and, optionally, new acceleration
/// limits. The empty mask is the nominal vehicle.
///
/// A lost trim takes its maneuvers with it; [`HealthMask::canonical`] drops
/// such maneuvers from `lost_maneuvers` and sorts both lists, so two masks
/// describe the same vehicle exactly when their canonical forms are equal.
/// JSON / TOML form: `{"lost_trims": [9], "lost_maneuvers": [[1, 2]],
/// "accel_limits": {"accel_min": -0.5, "accel_max": 1.0}}` (every key optional).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HealthMask {
    /// Trims lost (ids of the nominal automaton).
    #[serde(default)]
    pub lost_trims: Vec<TrimId>,
    /// Maneuvers lost, `(from, to)` trim ids.
    #[serde(default)]
    pub lost_maneuvers: Vec<(TrimId, TrimId)>,
    /// Changed acceleration limits (constant-acceleration models only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel_limits: Option<AccelLimits>,
}

/// What a health monitor hands to guidance: the mask, and the time at which
/// the failure was identified, s after the failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthReport {
    /// What is no longer available.
    pub mask: HealthMask,
    /// Time of identification, s after the failure (>= 0).
    pub identified_at_s: f64,
}

/// A mask or a safe trim that does not fit the nominal automaton.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HealthError {
    /// The mask names a trim the automaton does not have.
    #[error("health mask: automaton `{automaton}` has no trim {trim} (known trims: {known})")]
    UnknownTrim {
        /// Automaton name.
        automaton: String,
        /// The trim id named.
        trim: TrimId,
        /// Comma-separated valid ids.
        known: String,
    },
    /// The mask names a maneuver the automaton does not have.
    #[error("health mask: automaton `{automaton}` has no maneuver {from} -> {to}")]
    UnknownManeuver {
        /// Automaton name.
        automaton: String,
        /// Start trim.
        from: TrimId,
        /// End trim.
        to: TrimId,
    },
    /// The availability vectors have the wrong length.
    #[error("health mask: {what} has {got} entries, automaton `{automaton}` has {expected}")]
    Length {
        /// `trims` or `maneuvers`.
        what: &'static str,
        /// Entries given.
        got: usize,
        /// Entries needed.
        expected: usize,
        /// Automaton name.
        automaton: String,
    },
    /// The reconfiguration edits of the mask do not apply.
    #[error("health mask {mask} on automaton `{automaton}`: {source}")]
    Edit {
        /// Automaton name.
        automaton: String,
        /// The mask, as [`HealthMask`]'s `Display`.
        mask: String,
        /// What `apply_edits` reported.
        #[source]
        source: Box<AutomatonError>,
    },
    /// The metadata text of a mask does not parse.
    #[error("health mask text {text:?}: {what}; expected `lost_trims=1,2;lost_maneuvers=2->1;accel_limits=none`")]
    Text {
        /// The text.
        text: String,
        /// What is wrong.
        what: String,
    },
    /// No trim of the controllability core can be reached from every trim.
    #[error("automaton `{automaton}`, goal trim {goal}: no safe trim: {why}")]
    NoSafeTrim {
        /// Automaton name.
        automaton: String,
        /// Goal trim id.
        goal: TrimId,
        /// Why not.
        why: String,
    },
}

fn id_list(ids: impl IntoIterator<Item = TrimId>) -> String {
    ids.into_iter().map(|i| i.to_string()).collect::<Vec<_>>().join(", ")
}

impl fmt::Display for HealthMask {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_nominal() {
            return write!(f, "(nominal: nothing lost)");
        }
        let mut parts = Vec::new();
        if !self.lost_trims.is_empty() {
            parts.push(format!("lost trims {}", id_list(self.lost_trims.iter().copied())));
        }
        if !self.lost_maneuvers.is_empty() {
            let m: Vec<String> = self.lost_maneuvers.iter().map(|(a, b)| format!("{a}->{b}")).collect();
            parts.push(format!("lost maneuvers {}", m.join(", ")));
        }
        if let Some(l) = self.accel_limits {
            parts.push(format!("accel limits {}:{} ft/s^2", l.accel_min, l.accel_max));
        }
        write!(f, "({})", parts.join("; "))
    }
}

impl HealthMask {
    /// The nominal vehicle: nothing lost.
    pub fn nominal() -> Self {
        Self::default()
    }

    /// One trim lost.
    pub fn lose_trim(trim: TrimId) -> Self {
        Self { lost_trims: vec![trim], ..Self::default() }
    }

    /// One maneuver lost.
    pub fn lose_maneuver(from: TrimId, to: TrimId) -> Self {
        Self { lost_maneuvers: vec![(from, to)], ..Self::default() }
    }

    /// True when nothing is lost and the limits are unchanged.
    pub fn is_nominal(&self) -> bool {
        self.lost_trims.is_empty() && self.lost_maneuvers.is_empty() && self.accel_limits.is_none()
    }

    /// Number of primitives named lost (after [`HealthMask::canonical`]: a
    /// lost trim counts once, whatever maneuvers it takes with it).
    pub fn losses(&self) -> usize {
        self.lost_trims.len() + self.lost_maneuvers.len()
    }

    /// The canonical form of the mask for `nominal`: ids checked, both lists
    /// sorted and deduplicated, maneuvers into or out of a lost trim dropped
    /// (the trim takes them with it).
    ///
    /// # Errors
    /// [`HealthError::UnknownTrim`] / [`HealthError::UnknownManeuver`] for
    /// an id or maneuver `nominal` does not have.
    pub fn canonical(&self, nominal: &Automaton) -> Result<HealthMask, HealthError> {
        let known = || id_list(nominal.trims().iter().map(|t| t.id));
        let mut trims = BTreeSet::new();
        for &t in &self.lost_trims {
            if nominal.trim_index(t).is_none() {
                return Err(HealthError::UnknownTrim { automaton: nominal.name().into(), trim: t, known: known() });
            }
            trims.insert(t);
        }
        let mut mans = BTreeSet::new();
        for &(a, b) in &self.lost_maneuvers {
            for t in [a, b] {
                if nominal.trim_index(t).is_none() {
                    return Err(HealthError::UnknownTrim { automaton: nominal.name().into(), trim: t, known: known() });
                }
            }
            if nominal.maneuver_between(a, b).is_none() {
                return Err(HealthError::UnknownManeuver { automaton: nominal.name().into(), from: a, to: b });
            }
            if !trims.contains(&a) && !trims.contains(&b) {
                mans.insert((a, b));
            }
        }
        Ok(HealthMask {
            lost_trims: trims.into_iter().collect(),
            lost_maneuvers: mans.into_iter().collect(),
            accel_limits: self.accel_limits,
        })
    }

    /// The mask of a vehicle whose available trims and maneuvers are
    /// `trims[i]` (trim index `i` of `nominal`) and `maneuvers[k]`
    /// (maneuver index `k`), in canonical form.
    ///
    /// # Errors
    /// [`HealthError::Length`] when a vector does not have one entry per
    /// trim / maneuver.
    pub fn from_available(nominal: &Automaton, trims: &[bool], maneuvers: &[bool]) -> Result<HealthMask, HealthError> {
        let len = |what, got, expected| HealthError::Length { what, got, expected, automaton: nominal.name().into() };
        if trims.len() != nominal.n_trims() {
            return Err(len("trims", trims.len(), nominal.n_trims()));
        }
        if maneuvers.len() != nominal.maneuvers().len() {
            return Err(len("maneuvers", maneuvers.len(), nominal.maneuvers().len()));
        }
        let mask = HealthMask {
            lost_trims: nominal.trims().iter().zip(trims).filter(|(_, &ok)| !ok).map(|(t, _)| t.id).collect(),
            lost_maneuvers: nominal
                .maneuvers()
                .iter()
                .zip(maneuvers)
                .filter(|(_, &ok)| !ok)
                .map(|(m, _)| (m.from, m.to))
                .collect(),
            accel_limits: None,
        };
        mask.canonical(nominal)
    }

    /// Availability of each trim of `nominal` (trim order).
    pub fn available_trims(&self, nominal: &Automaton) -> Vec<bool> {
        nominal.trims().iter().map(|t| !self.lost_trims.contains(&t.id)).collect()
    }

    /// Availability of each maneuver of `nominal` (maneuver order): false
    /// when it is lost or touches a lost trim.
    pub fn available_maneuvers(&self, nominal: &Automaton) -> Vec<bool> {
        nominal
            .maneuvers()
            .iter()
            .map(|m| {
                !(self.lost_maneuvers.contains(&(m.from, m.to))
                    || self.lost_trims.contains(&m.from)
                    || self.lost_trims.contains(&m.to))
            })
            .collect()
    }

    /// The reconfiguration edits of the mask, in the order they are applied:
    /// the acceleration limits, then the lost maneuvers, then the lost trims.
    pub fn edits(&self) -> Vec<Edit> {
        let mut e = Vec::new();
        if let Some(l) = self.accel_limits {
            e.push(Edit::SetAccelLimits { accel_min: l.accel_min, accel_max: l.accel_max });
        }
        e.extend(self.lost_maneuvers.iter().map(|&(from, to)| Edit::RemoveManeuver { from, to }));
        e.extend(self.lost_trims.iter().map(|&t| Edit::RemoveTrim(t)));
        e
    }

    /// True when a vehicle with mask `self` can do no more than one with
    /// `other`: `self` loses every primitive `other` loses (a maneuver also
    /// counts as lost when `self` loses one of its trims), with the same
    /// limits. Both masks must be canonical for the same automaton. Then a
    /// value function computed for `self` is achievable by `other`'s vehicle
    /// (it flies a subset of its primitives) and an upper bound of its
    /// optimum (thesis Lemma 3.1).
    pub fn covers(&self, other: &HealthMask) -> bool {
        self.accel_limits == other.accel_limits
            && other.lost_trims.iter().all(|t| self.lost_trims.contains(t))
            && other.lost_maneuvers.iter().all(|&(a, b)| {
                self.lost_maneuvers.contains(&(a, b)) || self.lost_trims.contains(&a) || self.lost_trims.contains(&b)
            })
    }

    /// The one-line text of the mask stored in `.vf` metadata:
    /// `lost_trims=1,2;lost_maneuvers=2->1,3->2;accel_limits=-0.5:1` (empty
    /// lists as `lost_trims=`, no limits as `accel_limits=none`). Numbers
    /// are written so that they read back exactly.
    pub fn to_metadata(&self) -> String {
        let trims = id_list(self.lost_trims.iter().copied()).replace(", ", ",");
        let mans: Vec<String> = self.lost_maneuvers.iter().map(|(a, b)| format!("{a}->{b}")).collect();
        let limits = match self.accel_limits {
            None => "none".to_string(),
            Some(l) => format!("{:?}:{:?}", l.accel_min, l.accel_max),
        };
        format!("lost_trims={trims};lost_maneuvers={};accel_limits={limits}", mans.join(","))
    }

    /// Parse [`HealthMask::to_metadata`].
    ///
    /// # Errors
    /// [`HealthError::Text`] naming what does not parse.
    pub fn from_metadata(text: &str) -> Result<HealthMask, HealthError> {
        let bad = |what: String| HealthError::Text { text: text.into(), what };
        let parts: Vec<&str> = text.split(';').collect();
        let [t, m, l] = parts[..] else { return Err(bad(format!("{} fields instead of 3", parts.len()))) };
        let value = |part: &str, key: &str| -> Result<String, HealthError> {
            part.strip_prefix(key)
                .and_then(|r| r.strip_prefix('='))
                .map(str::to_string)
                .ok_or_else(|| bad(format!("expected `{key}=` in {part:?}")))
        };
        let id = |s: &str| s.trim().parse::<TrimId>().map_err(|_| bad(format!("{s:?} is not a trim id")));
        let tv = value(t, "lost_trims")?;
        let lost_trims = if tv.is_empty() { Vec::new() } else { tv.split(',').map(id).collect::<Result<_, _>>()? };
        let mv = value(m, "lost_maneuvers")?;
        let mut lost_maneuvers = Vec::new();
        if !mv.is_empty() {
            for pair in mv.split(',') {
                let (a, b) = pair.split_once("->").ok_or_else(|| bad(format!("maneuver {pair:?} is not FROM->TO")))?;
                lost_maneuvers.push((id(a)?, id(b)?));
            }
        }
        let lv = value(l, "accel_limits")?;
        let accel_limits = if lv == "none" {
            None
        } else {
            let (a, b) = lv.split_once(':').ok_or_else(|| bad(format!("limits {lv:?} are not MIN:MAX")))?;
            let num = |s: &str| s.parse::<f64>().map_err(|_| bad(format!("{s:?} is not a number")));
            Some(AccelLimits { accel_min: num(a)?, accel_max: num(b)? })
        };
        Ok(HealthMask { lost_trims, lost_maneuvers, accel_limits })
    }
}

/// The reconfigured automaton of a vehicle with health `mask`: `nominal`
/// with the mask's edits ([`HealthMask::edits`]) applied by
/// `automaton::apply_edits` (name, description and kinematics kept; a lost
/// trim takes its maneuvers with it; new limits re-derive the derived
/// maneuvers).
///
/// # Errors
/// [`HealthError`] when the mask names something `nominal` lacks, or the
/// edits do not apply (new limits on an automaton without a
/// constant-acceleration model, every trim lost...).
pub fn reconfigure(nominal: &Automaton, mask: &HealthMask) -> Result<Automaton, HealthError> {
    let mask = mask.canonical(nominal)?;
    apply_edits(nominal, &mask.edits()).map_err(|source| HealthError::Edit {
        automaton: nominal.name().into(),
        mask: mask.to_string(),
        source: Box::new(source),
    })
}

/// The trim guidance commands while a failure is not yet identified
/// (thesis 4.2.1): a trim of the controllability core that every trim
/// connects to, with the route to it from each trim.
///
/// [`SafeTrim::select`] takes, among the core trims of the goal (the goal
/// trim included, `Automaton::controllability`), one that every other trim
/// has a maneuver to; the goal trim when it qualifies, else the first in
/// trim order. When no core trim is one maneuver away from every trim, it
/// takes the core trim with the fewest maneuvers on the longest route to it
/// (ties: the goal trim, then trim order), and guidance flies the route one
/// maneuver at a time ([`SafeTrim::next_hop`], a shortest route in the
/// nominal maneuver graph).
#[derive(Debug, Clone, PartialEq)]
pub struct SafeTrim {
    trim: TrimId,
    /// Next trim on a shortest route to `trim`, by nominal trim index
    /// (`None` at `trim` itself).
    next: Vec<Option<TrimId>>,
    ids: Vec<TrimId>,
    max_hops: usize,
}

impl SafeTrim {
    /// Select the safe trim of `nominal` for goal trim `goal` (see above).
    ///
    /// # Errors
    /// [`HealthError::NoSafeTrim`] when `goal` is unknown or no core trim can
    /// be reached from every trim.
    pub fn select(nominal: &Automaton, goal: TrimId) -> Result<SafeTrim, HealthError> {
        let no = |why: String| HealthError::NoSafeTrim { automaton: nominal.name().into(), goal, why };
        let report = nominal.controllability(goal).map_err(|e| no(e.to_string()))?;
        let mut best: Option<(usize, bool, SafeTrim)> = None;
        for &c in &report.core_trims {
            let Ok(s) = SafeTrim::with_trim(nominal, c) else { continue };
            let better = match &best {
                None => true,
                Some((hops, is_goal, _)) => s.max_hops < *hops || (s.max_hops == *hops && c == goal && !is_goal),
            };
            if better {
                best = Some((s.max_hops, c == goal, s));
            }
        }
        best.map(|(_, _, s)| s).ok_or_else(|| {
            no(format!(
                "no trim of the controllability core ({}) can be reached from every trim",
                id_list(report.core_trims.iter().copied())
            ))
        })
    }

    /// Use trim `trim` of `nominal` as the safe trim.
    ///
    /// # Errors
    /// [`HealthError::NoSafeTrim`] when `trim` is unknown or some trim has
    /// no route to it.
    pub fn with_trim(nominal: &Automaton, trim: TrimId) -> Result<SafeTrim, HealthError> {
        let no = |why: String| HealthError::NoSafeTrim { automaton: nominal.name().into(), goal: trim, why };
        let c = nominal.trim_index(trim).ok_or_else(|| no(format!("there is no trim {trim}")))?;
        let n = nominal.n_trims();
        // breadth-first search backwards from `c`: dist[q] maneuvers from q to c
        let mut preds: Vec<Vec<usize>> = vec![Vec::new(); n];
        for k in 0..nominal.maneuvers().len() {
            preds[nominal.target_index(k)].push(nominal.source_index(k));
        }
        let mut dist = vec![usize::MAX; n];
        dist[c] = 0;
        let mut queue = VecDeque::from([c]);
        while let Some(q) = queue.pop_front() {
            for &p in &preds[q] {
                if dist[p] == usize::MAX {
                    dist[p] = dist[q] + 1;
                    queue.push_back(p);
                }
            }
        }
        let ids: Vec<TrimId> = nominal.trims().iter().map(|t| t.id).collect();
        if let Some(q) = (0..n).find(|&q| dist[q] == usize::MAX) {
            return Err(no(format!("trim {} has no route to trim {trim}", ids[q])));
        }
        // the first maneuver (in spec order) that keeps to a shortest route
        let next = (0..n)
            .map(|q| {
                (q != c).then(|| {
                    let k = nominal
                        .maneuvers_from(q)
                        .iter()
                        .copied()
                        .find(|&k| dist[nominal.target_index(k)] + 1 == dist[q])
                        .expect("a shortest route has a first maneuver");
                    ids[nominal.target_index(k)]
                })
            })
            .collect();
        let max_hops = dist.iter().copied().max().unwrap_or(0);
        Ok(SafeTrim { trim, next, ids, max_hops })
    }

    /// The safe trim's id.
    pub fn trim(&self) -> TrimId {
        self.trim
    }

    /// Maneuvers on the longest shortest route to the safe trim (1: every
    /// trim connects to it directly; 0: the automaton has one trim).
    pub fn max_hops(&self) -> usize {
        self.max_hops
    }

    /// The trim to command next from trim `from` (a nominal trim id): the
    /// next trim on a shortest route; `None` at the safe trim or for an
    /// unknown id.
    pub fn next_hop(&self, from: TrimId) -> Option<TrimId> {
        let q = self.ids.iter().position(|&t| t == from)?;
        self.next[q]
    }

    /// The safe-trim command from `(mode, s)` of `problem` (the automaton
    /// actually flown, after the failure): in the safe trim, coast for
    /// `hold_s` s; elsewhere the maneuver to [`SafeTrim::next_hop`]; if the
    /// failure took that maneuver (the flown automaton lacks it) the command
    /// is not executed and the vehicle coasts in its trim for `hold_s` s.
    /// The decision's score is its cost (no value function is read).
    pub fn command(&self, problem: &MaProblem<'_>, mode: usize, s: &[f64], hold_s: f64) -> Decision {
        let a = problem.automaton();
        let kin = a.kinematics();
        let trim = &a.trims()[mode];
        let dim = s.len();
        let mut to = [0.0; MAX_STATE];
        let maneuver = self.next_hop(trim.id).and_then(|next| a.maneuver_between(trim.id, next));
        match maneuver {
            Some(k) => {
                let m = &a.maneuvers()[k];
                apply_maneuver(kin, m, s, &mut to[..dim]);
                Decision {
                    label: maneuver_label(k),
                    cost: m.cost,
                    duration: m.duration_s,
                    to_mode: a.target_index(k),
                    to_state: to,
                    dim,
                    score: m.cost,
                }
            }
            None => {
                coast(kin, trim, s, hold_s, &mut to[..dim]);
                let cost = trim.coast_cost_rate * hold_s;
                Decision { label: COAST, cost, duration: hold_s, to_mode: mode, to_state: to, dim, score: cost }
            }
        }
    }
}

/// A run flown from a failure: the safe-trim command until the failure was
/// identified, then the guidance law for the identified health state.
#[derive(Debug, Clone, PartialEq)]
pub struct HealthRun {
    /// The flight (time 0 is the failure).
    pub run: Run,
    /// The safe trim commanded until identification.
    pub safe_trim: TrimId,
    /// Time of identification, s.
    pub identified_at_s: f64,
    /// Time of the first decision of the identified law, s (the first
    /// decision at or after identification: a maneuver under way at
    /// identification is finished first); `None` if the run ended before.
    pub switch_time_s: Option<f64>,
    /// Mode and state at that decision: where the identified law takes
    /// over (`None` if the run ended before).
    pub switch_pose: Option<(usize, Vec<f64>)>,
    /// First time the vehicle was in the safe trim, s (`None`: never).
    pub in_safe_trim_s: Option<f64>,
}

/// Fly `problem` (the automaton actually flown after the failure) from
/// `(mode0, s0)` at the failure (time 0): [`SafeTrim::command`] while the
/// simulated time is before `identified_at_s` (coasting steps of at most
/// `hold_s` s, cut so that one ends exactly at identification), then
/// `identified(mode, s, t)`, usually `decide` with the value function the
/// catalogue holds for the identified mask ([`crate::catalogue`]).
/// `at_goal` ends the run, also before identification.
#[allow(clippy::too_many_arguments)]
pub fn fly_with_health<C, G>(
    problem: &MaProblem<'_>,
    safe: &SafeTrim,
    identified_at_s: f64,
    hold_s: f64,
    mut identified: C,
    at_goal: G,
    mode0: usize,
    s0: &[f64],
    sim: &SimSettings,
) -> HealthRun
where
    C: FnMut(usize, &[f64], f64) -> Option<Decision>,
    G: Fn(usize, &[f64]) -> bool,
{
    let hold = if hold_s.is_finite() && hold_s > 0.0 { hold_s } else { 1.0 };
    let t_id = if identified_at_s.is_finite() { identified_at_s.max(0.0) } else { f64::INFINITY };
    let a = problem.automaton();
    let safe_mode = a.trim_index(safe.trim());
    let mut switch = None;
    let mut switch_pose = None;
    let mut in_safe = None;
    let run = simulate(
        |m, s, t| {
            if Some(m) == safe_mode && in_safe.is_none() {
                in_safe = Some(t);
            }
            if t < t_id {
                // never step past the identification time while holding
                let left = t_id - t;
                let step = if left < hold { left } else { hold };
                Some(safe.command(problem, m, s, step))
            } else {
                if switch.is_none() {
                    switch = Some(t);
                    switch_pose = Some((m, s.to_vec()));
                }
                identified(m, s, t)
            }
        },
        at_goal,
        mode0,
        s0,
        COAST,
        sim,
    );
    if in_safe.is_none() && run.samples.last().is_some_and(|x| Some(x.mode) == safe_mode) {
        in_safe = run.samples.last().map(|x| x.t);
    }
    HealthRun {
        run,
        safe_trim: safe.trim(),
        identified_at_s: t_id,
        switch_time_s: switch,
        switch_pose,
        in_safe_trim_s: in_safe,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::di;
    use automaton::{Kinematics, ManeuverModel, Trim};

    #[test]
    fn canonical_masks_sort_dedupe_and_drop_implied_maneuvers() {
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let m = HealthMask {
            lost_trims: vec![4, 1, 4],
            lost_maneuvers: vec![(3, 2), (4, 2), (2, 3), (3, 2)],
            accel_limits: None,
        };
        let c = m.canonical(&a).unwrap();
        assert_eq!(c.lost_trims, vec![1, 4]);
        assert_eq!(c.lost_maneuvers, vec![(2, 3), (3, 2)]);
        assert_eq!(c.losses(), 4);
        let e = HealthMask::lose_trim(9).canonical(&a).unwrap_err();
        assert!(e.to_string().contains("no trim 9"), "{e}");
        let a2 = apply_edits(&a, &[Edit::RemoveManeuver { from: 1, to: 2 }]).unwrap();
        let e = HealthMask::lose_maneuver(1, 2).canonical(&a2).unwrap_err();
        assert!(e.to_string().contains("no maneuver 1 -> 2"), "{e}");
    }

    #[test]
    fn available_vectors_round_trip_through_from_available() {
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let m =
            HealthMask { lost_trims: vec![4], lost_maneuvers: vec![(1, 2)], accel_limits: None }.canonical(&a).unwrap();
        let t = m.available_trims(&a);
        let k = m.available_maneuvers(&a);
        assert_eq!(t, vec![true, true, true, false]);
        assert_eq!(k.iter().filter(|&&x| !x).count(), 1 + 6);
        assert_eq!(HealthMask::from_available(&a, &t, &k).unwrap(), m);
        assert!(HealthMask::from_available(&a, &t[..2], &k).is_err());
    }

    #[test]
    fn reconfigure_applies_the_edits_of_the_mask() {
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let m = HealthMask {
            lost_trims: vec![4],
            lost_maneuvers: vec![(1, 2)],
            accel_limits: Some(AccelLimits { accel_min: -0.5, accel_max: 1.0 }),
        };
        let r = reconfigure(&a, &m).unwrap();
        assert_eq!(r.n_trims(), 3);
        assert!(r.maneuver_between(1, 2).is_none());
        assert_eq!(r.maneuvers().len(), 6 - 1);
        let by_hand = apply_edits(
            &a,
            &[
                Edit::SetAccelLimits { accel_min: -0.5, accel_max: 1.0 },
                Edit::RemoveManeuver { from: 1, to: 2 },
                Edit::RemoveTrim(4),
            ],
        )
        .unwrap();
        assert_eq!(r.fingerprint(), by_hand.fingerprint());
        assert_eq!(reconfigure(&a, &HealthMask::nominal()).unwrap().fingerprint(), a.fingerprint());
    }

    #[test]
    fn metadata_text_round_trips_exactly() {
        for m in [
            HealthMask::nominal(),
            HealthMask::lose_trim(9),
            HealthMask { lost_trims: vec![1, 2], lost_maneuvers: vec![(3, 4), (5, 6)], accel_limits: None },
            HealthMask {
                lost_trims: vec![],
                lost_maneuvers: vec![],
                accel_limits: Some(AccelLimits { accel_min: -0.1 - 0.2, accel_max: 1e-300 }),
            },
        ] {
            let t = m.to_metadata();
            assert_eq!(HealthMask::from_metadata(&t).unwrap(), m, "{t}");
        }
        assert_eq!(HealthMask::nominal().to_metadata(), "lost_trims=;lost_maneuvers=;accel_limits=none");
        for bad in
            ["", "lost_trims=x;lost_maneuvers=;accel_limits=none", "lost_trims=;lost_maneuvers=1-2;accel_limits=none"]
        {
            assert!(HealthMask::from_metadata(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn covers_is_loss_inclusion_with_equal_limits() {
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let c = |m: HealthMask| m.canonical(&a).unwrap();
        let big = c(HealthMask { lost_trims: vec![4], lost_maneuvers: vec![(1, 2)], accel_limits: None });
        assert!(big.covers(&c(HealthMask::lose_trim(4))));
        assert!(big.covers(&c(HealthMask::lose_maneuver(4, 1))), "a maneuver of a lost trim is lost");
        assert!(big.covers(&HealthMask::nominal()));
        assert!(!c(HealthMask::lose_trim(4)).covers(&big));
        let limited = HealthMask { accel_limits: Some(AccelLimits { accel_min: -0.5, accel_max: 1.0 }), ..big.clone() };
        assert!(!limited.covers(&big) && !big.covers(&limited));
    }

    #[test]
    fn the_safe_trim_is_a_core_trim_every_trim_connects_to() {
        // all-to-all: the goal trim (v = 0) itself
        let a = di(&[-1.0, 0.0, 1.0, 2.0]);
        let s = SafeTrim::select(&a, 2).unwrap();
        assert_eq!((s.trim(), s.max_hops()), (2, 1));
        assert_eq!(s.next_hop(4), Some(2));
        assert_eq!(s.next_hop(2), None);
        // a chain 1 -> 2 -> 3 -> 1 with goal 3: route of two maneuvers from trim 1
        let trims = vec![Trim::new(1, -1.0), Trim::new(2, 0.0), Trim::new(3, 1.0)];
        let model = ManeuverModel::ConstantAcceleration { accel_min: -1.0, accel_max: 1.0 };
        let full = Automaton::fully_connected("chain", Kinematics::Line, model, trims).unwrap();
        let chain = apply_edits(
            &full,
            &[
                Edit::RemoveManeuver { from: 1, to: 3 },
                Edit::RemoveManeuver { from: 2, to: 1 },
                Edit::RemoveManeuver { from: 3, to: 2 },
            ],
        )
        .unwrap();
        let s = SafeTrim::with_trim(&chain, 3).unwrap();
        assert_eq!((s.max_hops(), s.next_hop(1), s.next_hop(2)), (2, Some(2), Some(3)));
        // without a way back to trim 3 there is no route from it
        let stuck = apply_edits(&chain, &[Edit::RemoveManeuver { from: 2, to: 3 }]).unwrap();
        assert!(SafeTrim::with_trim(&stuck, 3).is_err());
        assert!(SafeTrim::select(&stuck, 3).is_err());
    }
}
