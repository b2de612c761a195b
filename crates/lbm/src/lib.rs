//! ebullition-lbm (being written).
