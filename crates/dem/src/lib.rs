//! ebullition-dem (being written).
