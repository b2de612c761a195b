//! ebullition-ibm (being written).
