//! Packing generation (being written).
