//! The `.vf` container (to be written).
