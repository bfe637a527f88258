//! vfguide plot (under construction).
#![warn(missing_docs)]
