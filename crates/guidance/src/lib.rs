//! vfguide guidance (under construction).
#![warn(missing_docs)]
