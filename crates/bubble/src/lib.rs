//! ebullition-bubble (being written).
