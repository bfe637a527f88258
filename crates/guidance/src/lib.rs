//! Value-function guidance over maneuver automata (thesis chapter 2-4).
//!
//! * [`ma::MaProblem`]: an automaton, a grid and a goal as a DP problem
//!   (thesis Eq. 2.1) and as the action set of the guidance law;
//! * [`law::decide`]: the guidance law of Eq. 2.2, `argmin_u g(x, u) + J(f(x, u))`
//!   over the primitives the *current* automaton offers, with any value function;
//! * [`law::simulate`]: closed-loop runs that always end: goal reached, no
//!   solution (no finite option, or a cycle), or a time limit;
//! * [`view`]: reading a value function computed for another automaton
//!   (reconfiguration: trims matched by their parameters);
//! * [`strategy`]: the nominal, reconfigured, recalculated and look-ahead
//!   strategies of thesis 3.1 and 3.2.5;
//! * [`inflight`]: recalculation in flight (the look-ahead flies while the
//!   reconfigured value function is solved on another thread);
//! * [`health`]: the health state a health monitor hands to guidance (lost
//!   trims and maneuvers, changed limits, time of identification), the
//!   reconfigured automaton it leaves, and the safe trim commanded until the
//!   failure is identified (thesis 4.2.1, 4.3);
//! * [`catalogue`]: pre-computed value functions for failure scenarios
//!   (thesis 4.2.1): the plan, shards, the index and the lookup by health mask;
//! * [`coord`]: coordination queries with sensor geometry (thesis 4.5): the best
//!   approach over heading cones and standoffs as a minimum of value lookups;
//! * [`recalc`]: recalculation warm-started from the nominal value function
//!   (Lemmas 3.1 and 3.4: the nominal value where it stays valid, a supersolution);
//! * [`tracking`]: feedback around the trim trajectories and a replanning
//!   period for a plant that does not follow the automaton (thesis 4.3-4.4),
//!   and the altitude feedback and climb spiral of the mission (Fig. 4-3);
//! * [`partition`]: which trims the nominal policy relies on from each grid
//!   point (the partition function, thesis 4.2.2);
//! * [`stored`]: the `.vf` contract: the metadata keys and channels, the
//!   problem a file was solved for ([`stored::SolvedFor`]), and the one
//!   reader of its values ([`stored::ValueFile`], always with the infinity
//!   rule the DP used).
//!
//! No file IO and no printing here.
#![warn(missing_docs)]

pub mod capture;
pub mod catalogue;
pub mod coord;
pub mod health;
pub mod inflight;
pub mod law;
pub mod lookahead;
pub mod ma;
pub mod partition;
pub mod plane;
pub mod recalc;
pub mod stored;
pub mod strategy;
pub mod tracking;
pub mod view;

#[cfg(test)]
mod test_support;

pub use law::{decide, simulate, Decision, Outcome, Run, Sample, SimSettings, ValueSource};
pub use ma::{check_problem, Arrival, CoastRule, Goal, MaProblem, ProblemError, Reads, COAST};
pub use stored::{SolvedFor, ValueFile};
pub use strategy::{BackgroundFlight, Flight, GuidanceError, Identification, Scenario, Strategy};
pub use view::{ModeMap, ValueView};
