//! The systems of the thesis's case studies, built on the generic crates:
//!
//! * [`di`]: the double integrator of Case Study I (section 3.2), continuous
//!   and as a maneuver automaton, with exact closed-form and enumeration
//!   oracles;
//! * [`longitudinal`]: vertical-plane automata of Case Study II (section
//!   3.3) and their exact minimum-cost oracle (sequence enumeration, coasting
//!   by second-order cone programme);
//! * [`lqr`]: the continuous-time LQR of section 3.2.2 by the matrix sign
//!   function.
//!
//! Units: ft, s (and ft/s, ft/s^2). No file IO.
#![warn(missing_docs)]

pub mod di;
pub mod dubins;
pub mod longitudinal;
pub mod lqr;
