//! ebullition-coupling (being written).
