//! The problem a solve works on: [`HybridProblem`] and the action types it
//! emits ([`Action`], [`Shift`], [`Switch`]), the policy labels
//! ([`NO_ACTION`], [`TIE`]) and [`WithoutShifts`].

use std::borrow::Cow;

use grid::{Grid, MAX_DIMS};

/// Label of "no action": the node is a goal node or unreachable.
pub const NO_ACTION: u32 = u32::MAX;

/// Two action values closer than this (units of cost) are a tie for the
/// policy: the action emitted first is kept.
pub const TIE: f64 = 1e-9;

/// One action available from a hybrid state, as emitted by
/// [`HybridProblem::actions`].
#[derive(Debug, Clone, Copy)]
pub struct Action<'a> {
    /// Problem-defined label (e.g. a primitive index), stored in the policy.
    pub label: u32,
    /// Cost of taking the action (finite, >= 0).
    pub cost: f64,
    /// Time the action takes, s (the solver ignores it; simulation uses it).
    pub duration: f64,
    /// Mode after the action.
    pub to_mode: usize,
    /// Continuous state after the action.
    pub to_state: &'a [f64],
}

/// An action that translates the continuous state by a fixed vector, the
/// same from every grid node of a mode: see [`HybridProblem::shifts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shift {
    /// Problem-defined label, as [`Action::label`].
    pub label: u32,
    /// Cost of the action (finite, >= 0).
    pub cost: f64,
    /// Time the action takes, s (the solver ignores it).
    pub duration: f64,
    /// Mode after the action.
    pub to_mode: usize,
    /// Translation of the continuous state: the successor of `s` is
    /// `s + delta` (first `dim` entries; the others are ignored).
    pub delta: [f64; MAX_DIMS],
}

/// An instantaneous mode switch: from every state of its mode, go to
/// `to_mode` at the *same* continuous state, in zero time, for `cost`
/// (a maneuver of zero duration, displacement and heading change); see
/// [`HybridProblem::switches`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Switch {
    /// Problem-defined label, as [`Action::label`]; it identifies the
    /// switch among the actions [`HybridProblem::actions`] emits.
    pub label: u32,
    /// Cost of the switch (finite, >= 0).
    pub cost: f64,
    /// Mode after the switch.
    pub to_mode: usize,
}

/// A deterministic optimal-control problem over `mode x grid`.
pub trait HybridProblem: Sync {
    /// Number of discrete modes (trims).
    fn n_modes(&self) -> usize;

    /// The grid every mode's values live on.
    fn grid(&self) -> &Grid;

    /// Terminal cost if `(mode, state)` is in the goal set, `None` otherwise.
    /// It is applied both to grid nodes and to the states actions lead to,
    /// so a goal region smaller than a cell is still hit exactly.
    fn terminal(&self, mode: usize, state: &[f64]) -> Option<f64>;

    /// The terminal cost of arriving at `state` in `mode` when instantaneous
    /// switches ([`HybridProblem::switches`]) follow for free of time: the
    /// least `d + terminal(q, state)` over `mode` itself (`d = 0`) and every
    /// mode `q` a chain of switches reaches from it (`d` the chain's least
    /// total cost). `Some` whenever [`HybridProblem::terminal`] is, and never
    /// above it. The solver credits an action that lands there with this
    /// (the switch closure); the guidance law reads the same. The default
    /// searches the switches; problems with many calls override it.
    fn terminal_through_switches(&self, mode: usize, state: &[f64]) -> Option<f64> {
        let own = self.terminal(mode, state);
        if self.switches(mode).is_empty() {
            return own;
        }
        // Bellman-Ford over the modes (few)
        let m = self.n_modes();
        let mut d = vec![f64::INFINITY; m];
        d[mode] = 0.0;
        for _ in 0..m {
            let mut changed = false;
            for q in 0..m {
                if !d[q].is_finite() {
                    continue;
                }
                for w in self.switches(q).iter() {
                    let c = d[q] + w.cost;
                    if c < d[w.to_mode] {
                        d[w.to_mode] = c;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        let mut best = own;
        for (q, &dq) in d.iter().enumerate() {
            if q != mode && dq.is_finite() {
                if let Some(t) = self.terminal(q, state) {
                    let c = dq + t;
                    if best.is_none_or(|b| c < b) {
                        best = Some(c);
                    }
                }
            }
        }
        best
    }

    /// Whether the state is admissible (inside the state constraints);
    /// inadmissible states have `J = inf`. Defaults to true.
    fn admissible(&self, _mode: usize, _state: &[f64]) -> bool {
        true
    }

    /// Call `emit` once for every action available from `(mode, state)`.
    fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, state: &[f64], emit: F);

    /// Optional ordering hint for the Gauss-Seidel sweep of `mode`: nodes with
    /// larger keys are updated first. Return the coordinate along the
    /// coasting direction (downstream first). `None` means natural order,
    /// alternating direction every iteration.
    fn sweep_key(&self, _mode: usize, _state: &[f64]) -> Option<f64> {
        None
    }

    /// The actions of `mode` as translations, for the solver's fast path.
    /// Defaults to `None` (the solver calls [`HybridProblem::actions`]).
    ///
    /// Contract when `Some(shifts)`: from every grid node `s` of `mode`,
    /// [`HybridProblem::actions`] emits exactly these actions, in this
    /// order, with successor `s + delta` (an action whose successor leaves
    /// the domain may be left out, its value is infinite either way), and
    /// [`HybridProblem::terminal`]`(to_mode, s + delta)` is `Some` only when
    /// `s + delta` is a goal grid node, so that reading the node value (which
    /// holds the terminal cost) is the same as applying the terminal cost,
    /// or when `s + delta` lies in the box [`HybridProblem::terminal_box`]
    /// gives for `to_mode`: nodes with such a successor take the generic path.
    ///
    /// When every axis of the grid is uniform and non-periodic, the solver
    /// then turns each shift once into an index offset and interpolation
    /// weights ([`grid::Axis::uniform_shift`]) and evaluates its Bellman
    /// updates by index arithmetic, with the same prune, tie rule,
    /// [`InfinityRule`](crate::InfinityRule) and cost check as the generic
    /// path; values agree with the generic path up to rounding.
    fn shifts(&self, _mode: usize) -> Option<Vec<Shift>> {
        None
    }

    /// A box (per axis `[lo, hi]`, first `dim` entries) outside which
    /// [`HybridProblem::terminal`]`(mode, s)` is `Some` only at grid nodes,
    /// e.g. a goal disc around the origin. `None` (the default): terminal
    /// states are grid nodes only. The translation fast path
    /// ([`HybridProblem::shifts`]) updates the nodes whose successor may fall
    /// into such a box by the generic path, which applies the terminal cost
    /// there.
    fn terminal_box(&self, _mode: usize) -> Option<[(f64, f64); MAX_DIMS]> {
        None
    }

    /// The instantaneous switches out of `mode`. Defaults to none.
    ///
    /// Contract: from every state `s` of `mode`, each switch leads to
    /// `(to_mode, s)` for its cost, and its label differs from the labels of
    /// the mode's other actions. [`HybridProblem::actions`] may emit the
    /// switches too (a one-step look-up such as the guidance law's needs
    /// them); the solver skips emitted actions that carry a switch label of
    /// the mode and applies the switches itself, as a closure at each node:
    /// `J(q, s) = min over q' of d(q, q') + C(q', s)`, where `C` is the
    /// minimum over the other actions and `d` the least total cost of a chain
    /// of switches from `q` to `q'` (`d(q, q) = 0`). A chain of switches then
    /// costs no sweeps, and a cycle of zero-cost switches is never iterated
    /// (in value iteration such a cycle also keeps stale values alive: with
    /// [`InfinityRule::Renormalize`](crate::InfinityRule::Renormalize) a
    /// value may have to rise as more of a stencil is reached, and two modes
    /// that each switch to the other hold each other's old value). Likewise
    /// an action whose successor state is terminal in a mode its target mode
    /// reaches by switches scores that terminal cost plus `d`: the goal is
    /// reached by switching there.
    ///
    /// When any mode has switches, the solver sweeps node by node over all
    /// modes (Gauss-Seidel, one core, fast-sweeping orders in 2-D and up;
    /// [`SolverSettings::parallel`](crate::SolverSettings::parallel) and
    /// [`HybridProblem::shifts`] are not used), so that the closure reads the
    /// values of this sweep.
    fn switches(&self, _mode: usize) -> Cow<'_, [Switch]> {
        Cow::Borrowed(&[])
    }
}

/// [`HybridProblem::shifts`], so the solver takes the generic action path.
/// For comparing the two paths in tests and benchmarks.
#[derive(Debug, Clone)]
pub struct WithoutShifts<P>(pub P);

impl<P: HybridProblem> HybridProblem for WithoutShifts<P> {
    fn n_modes(&self) -> usize {
        self.0.n_modes()
    }
    fn grid(&self) -> &Grid {
        self.0.grid()
    }
    fn terminal(&self, mode: usize, state: &[f64]) -> Option<f64> {
        self.0.terminal(mode, state)
    }
    fn terminal_through_switches(&self, mode: usize, state: &[f64]) -> Option<f64> {
        self.0.terminal_through_switches(mode, state)
    }
    fn admissible(&self, mode: usize, state: &[f64]) -> bool {
        self.0.admissible(mode, state)
    }
    fn actions<F: FnMut(Action<'_>)>(&self, mode: usize, state: &[f64], emit: F) {
        self.0.actions(mode, state, emit)
    }
    fn sweep_key(&self, mode: usize, state: &[f64]) -> Option<f64> {
        self.0.sweep_key(mode, state)
    }
    fn switches(&self, mode: usize) -> Cow<'_, [Switch]> {
        self.0.switches(mode)
    }
    fn terminal_box(&self, mode: usize) -> Option<[(f64, f64); MAX_DIMS]> {
        self.0.terminal_box(mode)
    }
}
