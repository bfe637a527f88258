//! The systems of the thesis's case studies, built on the generic crates:
//!
//! * [`di`]: the double integrator of Case Study I (section 3.2), continuous
//!   and as a maneuver automaton, with exact closed-form and enumeration
//!   oracles;
//! * [`longitudinal`]: vertical-plane automata of Case Study II (section
//!   3.3) and their exact minimum-cost oracle (sequence enumeration, coasting
//!   by second-order cone programme);
//! * [`dubins`]: shortest paths of a Dubins car (all six words), the exact
//!   optimum of the lateral automaton with free switches (Case Study III,
//!   section 3.4) and of the coordination queries (section 4.5);
//! * [`lqr`]: the continuous-time LQR of section 3.2.2 by the matrix sign
//!   function;
//! * [`pointmass`]: a nonlinear point-mass aircraft with an inner loop
//!   tracking trim commands, and the disturbances of sections 4.3-4.4 (wind,
//!   command delay, maneuver execution error).
//!
//! The root re-exports the types and the LQR solver; the exact references
//! (`di::min_time`, `di::ma_oracle`, `longitudinal::ma_oracle`,
//! `dubins::min_time`, ...) keep their module paths, which say which system
//! they are exact for.
//!
//! Units: ft, s (and ft/s, ft/s^2). No file IO.
#![warn(missing_docs)]

pub mod di;
pub mod dubins;
pub mod longitudinal;
pub mod lqr;
pub mod pointmass;

pub use di::{ContinuousDi, TABLE_A1_VELOCITIES};
pub use dubins::{Path as DubinsPath, Pose, Segment, Word};
pub use longitudinal::PlaneOptimum;
pub use lqr::{care, LqrError};
