//! vfguide automaton (under construction).
#![warn(missing_docs)]
