//! Connectivity of the maneuver graph and the controllability core.
//!
//! The automaton is a directed graph: trims are nodes, maneuvers are edges.
//! Definition 2.1 of the thesis (section 2.2.1) calls an MA controllable when
//! every trim can be brought to every other trim by a connected sequence of
//! maneuvers, i.e. when the graph is strongly connected.
//!
//! The controllability core and the performance set are defined on
//! [`ControllabilityReport`].

use std::collections::VecDeque;

use petgraph::graph::{DiGraph, NodeIndex};
use serde::{Deserialize, Serialize};

use crate::spec::id_list;
use crate::{Automaton, AutomatonError, Kinematics, TrimId};

/// A primitive of the automaton, named by trim ids.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Primitive {
    /// A trim.
    Trim(TrimId),
    /// The maneuver `from -> to`.
    Maneuver {
        /// Start trim.
        from: TrimId,
        /// End trim.
        to: TrimId,
    },
}

impl std::fmt::Display for Primitive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Primitive::Trim(t) => write!(f, "trim {t}"),
            Primitive::Maneuver { from, to } => write!(f, "maneuver {from} -> {to}"),
        }
    }
}

/// Why a primitive belongs to the controllability core.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CoreReason {
    /// The primitive.
    pub item: Primitive,
    /// It is the goal trim.
    pub goal: bool,
    /// Trims that could reach the goal and could not without it.
    pub strands: Vec<TrimId>,
    /// Removing it shrinks the reach cone.
    pub shrinks_reach_cone: bool,
}

impl std::fmt::Display for CoreReason {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mut why = Vec::new();
        if self.goal {
            why.push("it is the goal trim".to_string());
        }
        if !self.strands.is_empty() {
            let noun = if self.strands.len() == 1 { "trim" } else { "trims" };
            why.push(format!("without it {noun} {} cannot reach the goal", id_list(self.strands.iter().copied())));
        }
        if self.shrinks_reach_cone {
            why.push("without it the reach cone shrinks".to_string());
        }
        write!(f, "{}: {}", self.item, why.join("; "))
    }
}

/// A trim from which the goal trim cannot be reached.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Unreachable {
    /// The trim.
    pub trim: TrimId,
    /// Why, in words.
    pub reason: String,
}

/// The reach cone: directions of motion relative to the goal available to
/// the trims that can reach the goal trim, as defined on [`ControllabilityReport`].
///
/// Angles are in degrees in `(-180, 180]`, measured counter-clockwise from
/// the first state axis (forward `dx` in the vertical plane, `+x` in the
/// horizontal plane).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ReachCone {
    /// No trim that can reach the goal moves.
    Point,
    /// Line kinematics: which velocity signs are available.
    Signs {
        /// Some trim moves in `-x`.
        negative: bool,
        /// Some trim moves in `+x`.
        positive: bool,
    },
    /// A convex sector narrower than 180 deg (a ray when both bounds agree),
    /// counter-clockwise from `from_deg` to `to_deg`.
    Sector {
        /// Clockwise-most direction.
        from_deg: f64,
        /// Counter-clockwise-most direction.
        to_deg: f64,
    },
    /// A straight line through the origin: `direction_deg` and its opposite.
    Line {
        /// One of the two directions.
        direction_deg: f64,
    },
    /// A closed half-plane, counter-clockwise from `from_deg` through 180 deg.
    HalfPlane {
        /// Clockwise-most direction.
        from_deg: f64,
    },
    /// Every direction.
    FullPlane,
}

impl std::fmt::Display for ReachCone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            ReachCone::Point => f.write_str("no motion (no moving trim reaches the goal)"),
            ReachCone::Signs { negative, positive } => f.write_str(match (negative, positive) {
                (true, true) => "both directions",
                (true, false) => "-x only",
                (false, true) => "+x only",
                (false, false) => "no motion",
            }),
            ReachCone::Sector { from_deg, to_deg } if from_deg == to_deg => write!(f, "ray at {from_deg:.3} deg"),
            ReachCone::Sector { from_deg, to_deg } => write!(f, "sector from {from_deg:.3} deg to {to_deg:.3} deg"),
            ReachCone::Line { direction_deg } => write!(f, "line through {direction_deg:.3} deg"),
            ReachCone::HalfPlane { from_deg } => write!(f, "half-plane counter-clockwise from {from_deg:.3} deg"),
            ReachCone::FullPlane => f.write_str("full plane"),
        }
    }
}

/// Connectivity and controllability-core analysis for one goal trim, from
/// [`Automaton::controllability`]. Id lists follow trim order; maneuver lists
/// follow [`Automaton::maneuvers`] order.
///
/// # Controllability core and performance set (operational definition)
///
/// Thesis sections 2.4.2 and 3.3.3 split the primitives into the
/// *controllability core*, whose loss makes some part of the achievable
/// destination region unreachable (a region of the value function becomes
/// infinite), and the *performance set*, whose loss only costs time or fuel.
/// The thesis gives no algorithm; vfguide uses this operational definition,
/// for a given goal trim `g`:
///
/// * `R` is the set of trims that can reach `g` through maneuvers
///   ([`Automaton::trims_reaching`]).
/// * The *reach cone* `K(R)` is the convex cone spanned by the coasting
///   velocity vectors of the trims in `R`: the directions in which the
///   vehicle can move relative to the goal while still able to finish in `g`.
///   * [`Kinematics::Line`]: the signs of the velocities available (both signs
///     are needed to reach goals on both sides).
///   * [`Kinematics::VerticalPlane`]: the vectors `v (cos gamma, sin gamma)`.
///     Table A.5 spans the sector from -10 to +10 deg: removing the steepest
///     climb (trim 9, +10 deg) shrinks it, removing the 500 ft/s level trim
///     (trim 6) does not, because trims 4 and 5 fly level too.
///   * [`Kinematics::HorizontalPlane`]: a trim with non-zero turn rate rotates
///     the heading through every direction, so one turning trim plus one trim
///     of non-zero speed in `R` span the full plane; without a turning trim
///     the cone is spanned by the body-frame velocities `(v, 0)` (the heading
///     cannot change). Heading changes of maneuvers are not counted.
/// * A trim `q` is **core** if it is the goal trim, or if removing it (with its
///   maneuvers) (a) leaves some other trim of `R` unable to reach `g`, or (b)
///   shrinks the reach cone: `K(R')` is a proper subset of `K(R)`.
/// * A maneuver is **core** if removing it (a) leaves some trim of `R` unable
///   to reach `g` (then (b) follows or not; it is core either way). Removing a
///   maneuver that leaves `R` intact cannot change the cone.
/// * Everything else is the **performance set**, including primitives that do
///   not touch `R` at all (they do not help reach `g`; the report lists such
///   trims in [`ControllabilityReport::cannot_reach_goal`]).
///
/// Consequences worth knowing: in Table A.1 with goal trim 12 (v = 0) every
/// trim but the goal is performance, since each sign has several trims;
/// the last trim of a sign would be core. In the lateral Table A.11 with goal
/// trim 2 (straight), either turning trim alone keeps the full plane, so each
/// is performance (Table A.12 removes one), while the maneuvers into the goal
/// (1 -> 2 and 3 -> 2) are core.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllabilityReport {
    /// The goal trim analysed.
    pub goal: TrimId,
    /// Strongly connected components (see
    /// [`Automaton::strongly_connected_components`]).
    pub sccs: Vec<Vec<TrimId>>,
    /// Definition 2.1: every trim reaches every other trim.
    pub controllable: bool,
    /// Trims from which the goal trim can be reached (the goal included).
    pub can_reach_goal: Vec<TrimId>,
    /// Trims from which it cannot, with the reason.
    pub cannot_reach_goal: Vec<Unreachable>,
    /// The reach cone of [`ControllabilityReport::can_reach_goal`].
    pub reach_cone: ReachCone,
    /// Controllability-core trims.
    pub core_trims: Vec<TrimId>,
    /// Performance-set trims.
    pub performance_trims: Vec<TrimId>,
    /// Controllability-core maneuvers `(from, to)`.
    pub core_maneuvers: Vec<(TrimId, TrimId)>,
    /// Performance-set maneuvers `(from, to)`.
    pub performance_maneuvers: Vec<(TrimId, TrimId)>,
    /// Why each core primitive is core (trims first, then maneuvers).
    pub core_reasons: Vec<CoreReason>,
}

impl std::fmt::Display for ControllabilityReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let comps: Vec<String> = self.sccs.iter().map(|c| format!("{{{}}}", id_list(c.iter().copied()))).collect();
        writeln!(
            f,
            "controllable (strongly connected): {}; {} strongly connected component(s): {}",
            if self.controllable { "yes" } else { "no" },
            self.sccs.len(),
            comps.join(" ")
        )?;
        writeln!(f, "goal trim {}: reached from trims {}", self.goal, id_list(self.can_reach_goal.iter().copied()))?;
        for u in &self.cannot_reach_goal {
            writeln!(f, "  trim {} cannot reach the goal: {}", u.trim, u.reason)?;
        }
        writeln!(f, "reach cone: {}", self.reach_cone)?;
        writeln!(f, "core trims: {}", id_list(self.core_trims.iter().copied()))?;
        writeln!(f, "performance trims: {}", id_list(self.performance_trims.iter().copied()))?;
        let pairs = |v: &[(TrimId, TrimId)]| {
            if v.is_empty() {
                "(none)".to_string()
            } else {
                v.iter().map(|(a, b)| format!("{a}->{b}")).collect::<Vec<_>>().join(", ")
            }
        };
        writeln!(f, "core maneuvers: {}", pairs(&self.core_maneuvers))?;
        writeln!(f, "performance maneuvers: {} of them", self.performance_maneuvers.len())?;
        for r in &self.core_reasons {
            writeln!(f, "  {r}")?;
        }
        Ok(())
    }
}

impl Automaton {
    /// The maneuver graph: node `i` carries the id of trim index `i`, each
    /// edge carries the index of its maneuver in [`Automaton::maneuvers`].
    pub fn graph(&self) -> DiGraph<TrimId, usize> {
        let mut g = DiGraph::with_capacity(self.n_trims(), self.maneuvers().len());
        for t in self.trims() {
            g.add_node(t.id);
        }
        for k in 0..self.maneuvers().len() {
            g.add_edge(NodeIndex::new(self.source_index(k)), NodeIndex::new(self.target_index(k)), k);
        }
        g
    }

    /// Strongly connected components (Tarjan), each listed in trim order,
    /// the components ordered by their first trim.
    pub fn strongly_connected_components(&self) -> Vec<Vec<TrimId>> {
        let g = self.graph();
        let mut comps: Vec<Vec<usize>> = petgraph::algo::tarjan_scc(&g)
            .into_iter()
            .map(|c| {
                let mut c: Vec<usize> = c.into_iter().map(|n| n.index()).collect();
                c.sort_unstable();
                c
            })
            .collect();
        comps.sort_by_key(|c| c[0]);
        comps.into_iter().map(|c| c.into_iter().map(|i| self.trims()[i].id).collect()).collect()
    }

    /// Definition 2.1 (thesis 2.2.1): the automaton is controllable iff every
    /// trim reaches every other trim through maneuvers.
    pub fn is_strongly_connected(&self) -> bool {
        let n = self.n_trims();
        n <= 1 || {
            let fwd = self.reach(0, Direction::Forward, None, None);
            let bwd = self.reach(0, Direction::Backward, None, None);
            fwd.iter().all(|&x| x) && bwd.iter().all(|&x| x)
        }
    }

    /// Trims (in trim order) from which `goal` can be reached, `goal` included.
    ///
    /// # Errors
    /// [`AutomatonError::Invalid`] when `goal` is not a trim of the automaton.
    pub fn trims_reaching(&self, goal: TrimId) -> Result<Vec<TrimId>, AutomatonError> {
        let g = self.require_trim(goal, "goal trim")?;
        Ok(self.ids(&self.reach(g, Direction::Backward, None, None)))
    }

    /// Trims (in trim order) reachable from `start`, `start` included.
    ///
    /// # Errors
    /// [`AutomatonError::Invalid`] when `start` is not a trim of the automaton.
    pub fn trims_reachable_from(&self, start: TrimId) -> Result<Vec<TrimId>, AutomatonError> {
        let s = self.require_trim(start, "start trim")?;
        Ok(self.ids(&self.reach(s, Direction::Forward, None, None)))
    }

    /// The reach cone of the trims that can reach `goal`.
    ///
    /// # Errors
    /// [`AutomatonError::Invalid`] when `goal` is not a trim of the automaton.
    pub fn reach_cone(&self, goal: TrimId) -> Result<ReachCone, AutomatonError> {
        let g = self.require_trim(goal, "goal trim")?;
        Ok(describe_cone(self.kinematics(), &self.cone_generators(&self.reach(g, Direction::Backward, None, None))))
    }

    /// Connectivity, reachability of `goal` and the controllability core
    /// versus performance set, as defined on [`ControllabilityReport`].
    ///
    /// Cost: one reverse search per trim and per maneuver.
    ///
    /// # Errors
    /// [`AutomatonError::Invalid`] when `goal` is not a trim of the automaton.
    pub fn controllability(&self, goal: TrimId) -> Result<ControllabilityReport, AutomatonError> {
        let g = self.require_trim(goal, "goal trim")?;
        let n = self.n_trims();
        let reach = self.reach(g, Direction::Backward, None, None);
        let gens = self.cone_generators(&reach);

        let mut cannot = Vec::new();
        for i in (0..n).filter(|&i| !reach[i]) {
            let fwd = self.reach(i, Direction::Forward, None, None);
            let reason = if self.maneuvers_from(i).is_empty() {
                "no maneuver leaves it".to_string()
            } else {
                format!("it reaches only trims {}, and none of them has a path to trim {goal}", id_list(self.ids(&fwd)))
            };
            cannot.push(Unreachable { trim: self.trims()[i].id, reason });
        }

        let stranded = |after: &[bool], skip: Option<usize>| -> Vec<TrimId> {
            (0..n).filter(|&j| reach[j] && !after[j] && Some(j) != skip).map(|j| self.trims()[j].id).collect()
        };

        let mut reasons = Vec::new();
        let (mut core_trims, mut perf_trims) = (Vec::new(), Vec::new());
        for (i, trim) in self.trims().iter().enumerate() {
            let id = trim.id;
            let reason = if i == g {
                Some(CoreReason {
                    item: Primitive::Trim(id),
                    goal: true,
                    strands: Vec::new(),
                    shrinks_reach_cone: false,
                })
            } else if !reach[i] {
                None
            } else {
                let after = self.reach(g, Direction::Backward, Some(i), None);
                let strands = stranded(&after, Some(i));
                let smaller = self.cone_generators(&after);
                let shrinks = !gens.iter().all(|&u| in_cone(u, &smaller));
                (shrinks || !strands.is_empty()).then_some(CoreReason {
                    item: Primitive::Trim(id),
                    goal: false,
                    strands,
                    shrinks_reach_cone: shrinks,
                })
            };
            match reason {
                Some(r) => {
                    core_trims.push(id);
                    reasons.push(r);
                }
                None => perf_trims.push(id),
            }
        }

        let (mut core_m, mut perf_m) = (Vec::new(), Vec::new());
        for (k, m) in self.maneuvers().iter().enumerate() {
            let pair = (m.from, m.to);
            if !reach[self.source_index(k)] {
                perf_m.push(pair);
                continue;
            }
            let after = self.reach(g, Direction::Backward, None, Some(k));
            let strands = stranded(&after, None);
            if strands.is_empty() {
                perf_m.push(pair);
            } else {
                let shrinks = !gens.iter().all(|&u| in_cone(u, &self.cone_generators(&after)));
                core_m.push(pair);
                reasons.push(CoreReason {
                    item: Primitive::Maneuver { from: m.from, to: m.to },
                    goal: false,
                    strands,
                    shrinks_reach_cone: shrinks,
                });
            }
        }

        Ok(ControllabilityReport {
            goal,
            sccs: self.strongly_connected_components(),
            controllable: self.is_strongly_connected(),
            can_reach_goal: self.ids(&reach),
            cannot_reach_goal: cannot,
            reach_cone: describe_cone(self.kinematics(), &gens),
            core_trims,
            performance_trims: perf_trims,
            core_maneuvers: core_m,
            performance_maneuvers: perf_m,
            core_reasons: reasons,
        })
    }

    fn require_trim(&self, id: TrimId, what: &str) -> Result<usize, AutomatonError> {
        self.trim_index(id).ok_or_else(|| AutomatonError::Invalid {
            item: format!("{what} {id}"),
            what: format!("no such trim; known trims: {}", id_list(self.trims().iter().map(|t| t.id))),
        })
    }

    fn ids(&self, mask: &[bool]) -> Vec<TrimId> {
        mask.iter().zip(self.trims()).filter(|(&m, _)| m).map(|(_, t)| t.id).collect()
    }

    /// Breadth-first search from trim index `start` along (or against) the
    /// maneuvers, ignoring trim index `skip_trim` and maneuver `skip_maneuver`.
    fn reach(&self, start: usize, dir: Direction, skip_trim: Option<usize>, skip_maneuver: Option<usize>) -> Vec<bool> {
        let n = self.n_trims();
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); n];
        for k in (0..self.maneuvers().len()).filter(|&k| Some(k) != skip_maneuver) {
            let (s, t) = (self.source_index(k), self.target_index(k));
            if Some(s) == skip_trim || Some(t) == skip_trim {
                continue;
            }
            match dir {
                Direction::Forward => adj[s].push(t),
                Direction::Backward => adj[t].push(s),
            }
        }
        let mut seen = vec![false; n];
        if Some(start) == skip_trim {
            return seen;
        }
        seen[start] = true;
        let mut queue = VecDeque::from([start]);
        while let Some(i) = queue.pop_front() {
            for &j in &adj[i] {
                if !seen[j] {
                    seen[j] = true;
                    queue.push_back(j);
                }
            }
        }
        seen
    }

    /// Unit generators of the reach cone of the trims in `mask`.
    fn cone_generators(&self, mask: &[bool]) -> Vec<[f64; 2]> {
        let trims = self.trims().iter().zip(mask).filter(|(_, &m)| m).map(|(t, _)| t);
        let raw: Vec<[f64; 2]> = match self.kinematics() {
            Kinematics::Line => trims.map(|t| [t.velocity, 0.0]).collect(),
            Kinematics::VerticalPlane => trims
                .map(|t| {
                    let g = t.flight_path_deg.to_radians();
                    [t.velocity * g.cos(), t.velocity * g.sin()]
                })
                .collect(),
            Kinematics::HorizontalPlane => {
                let ts: Vec<_> = trims.collect();
                let turns = ts.iter().any(|t| t.turn_rate_deg_s != 0.0);
                let moves = ts.iter().any(|t| t.velocity != 0.0);
                if turns && moves {
                    vec![[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]
                } else {
                    ts.iter().map(|t| [t.velocity, 0.0]).collect()
                }
            }
        };
        raw.into_iter()
            .filter_map(|[x, y]| {
                let r = x.hypot(y);
                (r > 0.0 && r.is_finite()).then(|| [x / r, y / r])
            })
            .collect()
    }
}

#[derive(Clone, Copy)]
enum Direction {
    Forward,
    Backward,
}

const EPS: f64 = 1e-9;

fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Is the unit vector `u` in the convex cone of the unit vectors `gens`? By
/// Caratheodory's theorem for cones it suffices to try single generators
/// and pairs.
fn in_cone(u: [f64; 2], gens: &[[f64; 2]]) -> bool {
    if gens.iter().any(|&g| cross(g, u).abs() <= EPS && dot(g, u) > 0.0) {
        return true;
    }
    for (i, &a) in gens.iter().enumerate() {
        for &b in &gens[i + 1..] {
            let det = cross(a, b);
            if det.abs() <= EPS {
                continue;
            }
            // u = alpha a + beta b
            let alpha = cross(u, b) / det;
            let beta = cross(a, u) / det;
            if alpha >= -EPS && beta >= -EPS {
                return true;
            }
        }
    }
    false
}

fn describe_cone(kinematics: Kinematics, gens: &[[f64; 2]]) -> ReachCone {
    if gens.is_empty() {
        return ReachCone::Point;
    }
    if kinematics == Kinematics::Line {
        return ReachCone::Signs {
            negative: gens.iter().any(|g| g[0] < 0.0),
            positive: gens.iter().any(|g| g[0] > 0.0),
        };
    }
    let mut ang: Vec<f64> = gens.iter().map(|g| g[1].atan2(g[0]).to_degrees()).collect();
    ang.sort_by(f64::total_cmp);
    ang.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let n = ang.len();
    // Largest counter-clockwise gap between consecutive directions.
    let (mut gap, mut after) = (0.0f64, 0usize);
    for i in 0..n {
        let next = if i + 1 < n { ang[i + 1] } else { ang[0] + 360.0 };
        let d = next - ang[i];
        if d > gap {
            gap = d;
            after = (i + 1) % n;
        }
    }
    let norm = |a: f64| {
        if a <= -180.0 {
            a + 360.0
        } else if a > 180.0 {
            a - 360.0
        } else {
            a
        }
    };
    let from = ang[after];
    let to = norm(ang[(after + n - 1) % n]);
    if n == 1 {
        return ReachCone::Sector { from_deg: from, to_deg: from };
    }
    const TOL: f64 = 1e-7;
    if gap < 180.0 - TOL {
        ReachCone::FullPlane
    } else if gap > 180.0 + TOL {
        ReachCone::Sector { from_deg: from, to_deg: to }
    } else if n == 2 {
        ReachCone::Line { direction_deg: from }
    } else {
        ReachCone::HalfPlane { from_deg: from }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Maneuver, ManeuverModel, Trim};

    /// An automaton from (id, velocity, gamma, turn rate) and a connectivity
    /// list, with instantaneous (dummy) maneuvers.
    fn build(kin: Kinematics, trims: &[(TrimId, f64, f64, f64)], to: &[(TrimId, &[TrimId])]) -> Automaton {
        let trims: Vec<Trim> = trims
            .iter()
            .map(|&(id, v, g, r)| Trim { flight_path_deg: g, turn_rate_deg_s: r, ..Trim::new(id, v) })
            .collect();
        let mut mans = Vec::new();
        for &(from, tos) in to {
            for &t in tos {
                mans.push(Maneuver {
                    from,
                    to: t,
                    duration_s: 0.0,
                    cost: 0.0,
                    displacement: vec![0.0; kin.displacement_dim()],
                    heading_change_deg: 0.0,
                    derived: true,
                });
            }
        }
        Automaton::new("t", kin, Some(ManeuverModel::Instantaneous), trims, mans).unwrap()
    }

    const A5_TRIMS: [(TrimId, f64, f64, f64); 9] = [
        (1, 300.0, -10.0, 0.0),
        (2, 300.0, -5.0, 0.0),
        (3, 400.0, -5.0, 0.0),
        (4, 300.0, 0.0, 0.0),
        (5, 400.0, 0.0, 0.0),
        (6, 500.0, 0.0, 0.0),
        (7, 300.0, 5.0, 0.0),
        (8, 400.0, 5.0, 0.0),
        (9, 300.0, 10.0, 0.0),
    ];

    /// Table A.5 connectivity (maneuvers would come from LP synthesis; only
    /// the graph matters here).
    fn table_a5() -> Automaton {
        build(
            Kinematics::VerticalPlane,
            &A5_TRIMS,
            &[
                (1, &[2, 3, 4, 5, 6, 7, 8, 9]),
                (2, &[1, 3, 4, 5, 6, 7, 8, 9]),
                (3, &[1, 2, 4, 5, 6, 7, 9]),
                (4, &[1, 2, 3, 5, 6, 7, 8, 9]),
                (5, &[1, 2, 3, 4, 6, 7, 8, 9]),
                (6, &[1, 2, 3, 4, 5, 7, 8, 9]),
                (7, &[1, 2, 3, 4, 5, 6, 8, 9]),
                (8, &[1, 2, 4, 5, 6, 7, 9]),
                (9, &[1, 2, 3, 4, 5, 6, 7, 8]),
            ],
        )
    }

    #[test]
    fn table_a5_core_is_the_extreme_flight_path_angles_and_the_goal() {
        let a = table_a5();
        assert!(a.is_strongly_connected());
        let r = a.controllability(4).unwrap();
        assert!(r.controllable);
        assert_eq!(r.sccs, vec![(1..=9).collect::<Vec<_>>()]);
        assert_eq!(r.core_trims, vec![1, 4, 9]);
        assert!(r.performance_trims.contains(&6));
        assert!(r.core_maneuvers.is_empty(), "{r}");
        assert_eq!(r.performance_maneuvers.len(), a.maneuvers().len());
        match r.reach_cone {
            ReachCone::Sector { from_deg, to_deg } => {
                assert!((from_deg + 10.0).abs() < 1e-9 && (to_deg - 10.0).abs() < 1e-9, "{}", r.reach_cone);
            }
            other => panic!("{other}"),
        }
        let nine = r.core_reasons.iter().find(|c| c.item == Primitive::Trim(9)).unwrap();
        assert!(nine.shrinks_reach_cone && nine.strands.is_empty());
    }

    #[test]
    fn table_a8_sparse_connectivity_makes_maneuvers_core() {
        let a = build(
            Kinematics::VerticalPlane,
            &A5_TRIMS,
            &[
                (1, &[2, 4]),
                (2, &[1, 3, 4]),
                (3, &[2, 4, 5]),
                (4, &[2, 3, 5, 7, 8]),
                (5, &[3, 4, 6, 8]),
                (6, &[5]),
                (7, &[4, 8, 9]),
                (8, &[4, 5, 7]),
                (9, &[4, 7]),
            ],
        );
        let r = a.controllability(4).unwrap();
        assert!(r.controllable);
        // Trim 6 leaves only through 6 -> 5: that maneuver is core, trim 5 too
        // (trim 6 depends on it), and 6 itself is performance.
        assert!(r.core_maneuvers.contains(&(6, 5)));
        assert!(r.core_trims.contains(&5));
        assert!(r.performance_trims.contains(&6));
        // Trim 1 is reached from 2 only and is the steepest dive: core.
        assert!(r.core_trims.contains(&1));
    }

    #[test]
    fn lateral_a11_turns_are_performance_maneuvers_into_goal_are_core() {
        let a = build(
            Kinematics::HorizontalPlane,
            &[(1, 50.0, 0.0, 20.0), (2, 50.0, 0.0, 0.0), (3, 50.0, 0.0, -20.0)],
            &[(1, &[2]), (2, &[1, 3]), (3, &[2])],
        );
        let r = a.controllability(2).unwrap();
        assert_eq!(r.reach_cone, ReachCone::FullPlane);
        assert_eq!(r.core_trims, vec![2]);
        assert_eq!(r.performance_trims, vec![1, 3]);
        assert_eq!(r.core_maneuvers, vec![(1, 2), (3, 2)]);
        assert_eq!(r.performance_maneuvers, vec![(2, 1), (2, 3)]);
        // Goal trim 1: trim 2 is the only way from 3 to 1.
        let r1 = a.controllability(1).unwrap();
        assert!(r1.core_trims.contains(&2));
    }

    #[test]
    fn horizontal_plane_without_turns_is_a_ray() {
        let a =
            build(Kinematics::HorizontalPlane, &[(1, 50.0, 0.0, 0.0), (2, 80.0, 0.0, 0.0)], &[(1, &[2]), (2, &[1])]);
        assert_eq!(a.reach_cone(1).unwrap(), ReachCone::Sector { from_deg: 0.0, to_deg: 0.0 });
    }

    #[test]
    fn line_last_trim_of_a_sign_is_core() {
        let all: &[(TrimId, &[TrimId])] = &[(1, &[2, 3]), (2, &[1, 3]), (3, &[1, 2])];
        let a = build(Kinematics::Line, &[(1, -1.0, 0.0, 0.0), (2, 0.0, 0.0, 0.0), (3, 1.0, 0.0, 0.0)], all);
        let r = a.controllability(2).unwrap();
        assert_eq!(r.core_trims, vec![1, 2, 3]);
        assert_eq!(r.reach_cone, ReachCone::Signs { negative: true, positive: true });
        let b = build(Kinematics::Line, &[(1, -1.0, 0.0, 0.0), (2, -2.0, 0.0, 0.0), (3, 1.0, 0.0, 0.0)], all);
        let r = b.controllability(3).unwrap();
        assert_eq!(r.core_trims, vec![3], "two negative trims: neither is core alone");
        assert_eq!(r.performance_trims, vec![1, 2]);
    }

    #[test]
    fn unreachable_trims_are_reported_with_reasons() {
        let a = build(
            Kinematics::Line,
            &[(1, -1.0, 0.0, 0.0), (2, 0.0, 0.0, 0.0), (3, 1.0, 0.0, 0.0), (4, 2.0, 0.0, 0.0)],
            &[(1, &[2]), (2, &[1, 3]), (3, &[4]), (4, &[3])],
        );
        assert!(!a.is_strongly_connected());
        assert_eq!(a.strongly_connected_components(), vec![vec![1, 2], vec![3, 4]]);
        assert_eq!(a.trims_reaching(2).unwrap(), vec![1, 2]);
        assert_eq!(a.trims_reachable_from(2).unwrap(), vec![1, 2, 3, 4]);
        let r = a.controllability(2).unwrap();
        assert!(!r.controllable);
        assert_eq!(r.cannot_reach_goal.len(), 2);
        assert!(r.cannot_reach_goal[0].reason.contains("reaches only trims 3, 4"), "{:?}", r.cannot_reach_goal);
        assert_eq!(r.reach_cone, ReachCone::Signs { negative: true, positive: false });
        assert_eq!(r.core_trims, vec![1, 2]);
        assert!(r.performance_trims.contains(&3));
        assert!(r.core_maneuvers.contains(&(1, 2)));
        assert!(r.to_string().contains("trim 3 cannot reach the goal"), "{r}");
        assert!(a.controllability(99).is_err());
    }

    #[test]
    fn single_trim_is_controllable() {
        let a = build(Kinematics::Line, &[(1, 1.0, 0.0, 0.0)], &[]);
        assert!(a.is_strongly_connected());
        assert_eq!(a.controllability(1).unwrap().core_trims, vec![1]);
    }

    #[test]
    fn cones() {
        let d = |deg: f64| [deg.to_radians().cos(), deg.to_radians().sin()];
        assert!(in_cone(d(3.0), &[d(-10.0), d(10.0)]));
        assert!(!in_cone(d(12.0), &[d(-10.0), d(10.0)]));
        assert!(in_cone(d(170.0), &[d(0.0), d(120.0), d(240.0)]));
        assert!(!in_cone(d(90.0), &[d(0.0), d(180.0)]));
        let k = Kinematics::VerticalPlane;
        assert_eq!(describe_cone(k, &[d(0.0), d(120.0), d(240.0)]), ReachCone::FullPlane);
        assert!(matches!(describe_cone(k, &[d(0.0), d(180.0)]), ReachCone::Line { .. }));
        assert!(matches!(describe_cone(k, &[d(0.0), d(90.0), d(180.0)]), ReachCone::HalfPlane { .. }));
        assert!(matches!(describe_cone(k, &[d(170.0), d(-170.0)]),
            ReachCone::Sector { from_deg, to_deg } if (from_deg - 170.0).abs() < 1e-9 && (to_deg + 170.0).abs() < 1e-9));
        assert_eq!(describe_cone(k, &[]), ReachCone::Point);
    }

    #[test]
    fn graph_has_one_edge_per_maneuver() {
        let a = table_a5();
        let g = a.graph();
        assert_eq!(g.node_count(), 9);
        assert_eq!(g.edge_count(), a.maneuvers().len());
    }
}
