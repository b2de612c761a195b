//! Validation set-ups (being written).
