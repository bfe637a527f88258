//! vfguide dp (under construction).
#![warn(missing_docs)]
