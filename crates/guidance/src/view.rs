//! Reading a value function computed for one automaton while flying another.

use automaton::{Automaton, Kinematics};
use dp::InfinityRule;
use grid::ValueTable;

/// `J(mode, s)` of `table` read the way the DP that computed it read it:
/// strict multilinear interpolation (any unreached corner gives `inf`) or
/// renormalised over the reached corners ([`InfinityRule`]). Guidance must
/// read a value function with the rule it was computed with, or the finite
/// region it flies in is not the one the DP proved reachable.
#[inline]
pub fn read(table: &ValueTable, rule: InfinityRule, mode: usize, s: &[f64]) -> f64 {
    rule.interpolate(table.grid(), table.mode(mode), s)
}

/// A lower bound of [`read`] at the same point ([`grid::RadialBound`]): the
/// table's radial bound for strict reads, its floor for renormalised ones.
#[inline]
pub fn read_bound(table: &ValueTable, rule: InfinityRule, mode: usize, s: &[f64]) -> f64 {
    let b = table.radial_bound(mode);
    match rule {
        InfinityRule::Strict => b.at(s),
        InfinityRule::Renormalize { .. } => b.floor,
    }
}

/// Whether [`read_bound`] at `s` is at least `level`, without its square root.
#[inline]
pub fn bound_reaches(table: &ValueTable, rule: InfinityRule, mode: usize, s: &[f64], level: f64) -> bool {
    let b = table.radial_bound(mode);
    match rule {
        InfinityRule::Strict => b.at_least(s, level),
        InfinityRule::Renormalize { .. } => b.floor >= level,
    }
}

/// How each trim of the automaton being flown reads the stored value
/// function: a weighted sum of stored modes (empty = no value, `J = inf`).
///
/// Trims are matched by their physical parameters (speed, flight-path angle,
/// turn rate: [`automaton::Trim::same_parameters`]), not by id: reconfigured automata renumber trims (thesis Table
/// A.3). On a line, a trim with no match reads the two stored trims whose
/// velocities bracket it, interpolated linearly in velocity (what the thesis
/// does with `interp2` for Test 2 of section 3.2.5); elsewhere it has no value.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeMap {
    entries: Vec<Vec<(usize, f64)>>,
}

impl ModeMap {
    /// Identity map (flying the automaton the table was computed for).
    pub fn identity(modes: usize) -> Self {
        Self { entries: (0..modes).map(|m| vec![(m, 1.0)]).collect() }
    }

    /// Map the trims of `flown` onto the modes of a table computed for `stored`.
    pub fn between(stored: &Automaton, flown: &Automaton) -> Self {
        let entries = flown
            .trims()
            .iter()
            .map(|t| {
                if let Some(i) = stored.matching_trim(t) {
                    return vec![(i, 1.0)];
                }
                if stored.kinematics() != Kinematics::Line {
                    return Vec::new();
                }
                let below = stored
                    .trims()
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| s.velocity < t.velocity)
                    .max_by(|a, b| a.1.velocity.total_cmp(&b.1.velocity));
                let above = stored
                    .trims()
                    .iter()
                    .enumerate()
                    .filter(|(_, s)| s.velocity > t.velocity)
                    .min_by(|a, b| a.1.velocity.total_cmp(&b.1.velocity));
                match (below, above) {
                    (Some((i, a)), Some((j, b))) => {
                        let w = (t.velocity - a.velocity) / (b.velocity - a.velocity);
                        vec![(i, 1.0 - w), (j, w)]
                    }
                    _ => Vec::new(),
                }
            })
            .collect();
        Self { entries }
    }

    /// The stored modes and weights read for flown trim `trim`.
    pub fn entry(&self, trim: usize) -> &[(usize, f64)] {
        &self.entries[trim]
    }

    /// Flown trims that have no value at all.
    pub fn unmapped(&self) -> Vec<usize> {
        self.entries.iter().enumerate().filter(|(_, e)| e.is_empty()).map(|(i, _)| i).collect()
    }

    /// Flown trims read by interpolation between stored trims.
    pub fn interpolated(&self) -> Vec<usize> {
        self.entries.iter().enumerate().filter(|(_, e)| e.len() > 1).map(|(i, _)| i).collect()
    }
}

/// A value table seen through a [`ModeMap`].
#[derive(Debug, Clone, Copy)]
pub struct ValueView<'a> {
    table: &'a ValueTable,
    map: &'a ModeMap,
    rule: InfinityRule,
}

impl<'a> ValueView<'a> {
    /// A view of `table` for the trims described by `map`.
    /// Values are read strictly ([`InfinityRule::Strict`]); see [`ValueView::with_rule`].
    pub fn new(table: &'a ValueTable, map: &'a ModeMap) -> Self {
        Self { table, map, rule: InfinityRule::Strict }
    }

    /// The same view, reading the table with `rule` (the rule of the DP that computed it).
    pub fn with_rule(mut self, rule: InfinityRule) -> Self {
        self.rule = rule;
        self
    }

    /// The table.
    pub fn table(&self) -> &'a ValueTable {
        self.table
    }

    /// `J(trim, s)` for a trim of the flown automaton.
    #[inline]
    pub fn value(&self, trim: usize, s: &[f64]) -> f64 {
        let e = self.map.entry(trim);
        match e.len() {
            0 => f64::INFINITY,
            1 => read(self.table, self.rule, e[0].0, s),
            _ => {
                let mut acc = 0.0;
                for &(m, w) in e {
                    let v = read(self.table, self.rule, m, s);
                    if v == f64::INFINITY {
                        return v;
                    }
                    acc += w * v;
                }
                acc
            }
        }
    }

    /// [`ValueView::value`] read over the reached corners only
    /// ([`crate::law::EDGE_RULE`]) when the view reads strictly, `inf`
    /// otherwise: what [`crate::law::decide`] falls back on where every
    /// option reads infinite.
    pub fn edge_value(&self, trim: usize, s: &[f64]) -> f64 {
        match self.rule {
            InfinityRule::Strict => self.with_rule(crate::law::EDGE_RULE).value(trim, s),
            InfinityRule::Renormalize { .. } => f64::INFINITY,
        }
    }

    /// Whether [`ValueView::lower_bound`] at `s` is at least `level`
    /// (without a square root for a trim read from one stored mode).
    #[inline]
    pub fn bound_reaches(&self, trim: usize, s: &[f64], level: f64) -> bool {
        let e = self.map.entry(trim);
        match e.len() {
            0 => true,
            1 => bound_reaches(self.table, self.rule, e[0].0, s, level),
            _ => self.lower_bound(trim, s) >= level,
        }
    }

    /// A lower bound of [`ValueView::value`] at the same point, without
    /// reading the table ([`read_bound`] of each stored mode read).
    #[inline]
    pub fn lower_bound(&self, trim: usize, s: &[f64]) -> f64 {
        let e = self.map.entry(trim);
        match e.len() {
            0 => f64::INFINITY,
            1 => read_bound(self.table, self.rule, e[0].0, s),
            _ => e.iter().map(|&(m, w)| w * read_bound(self.table, self.rule, m, s)).sum(),
        }
    }
}
