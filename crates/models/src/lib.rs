//! vfguide models (under construction).
#![warn(missing_docs)]
