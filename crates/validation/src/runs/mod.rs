//! The measured runs behind the validation cases: each sets up a problem with the libraries'
//! public API, runs it and returns what it measured. The cases of [`crate::validate`] compare
//! these results with their references; the libraries themselves carry no test harness.

pub mod bubble;
pub mod coupled;
pub mod dem;
pub mod ibm;
pub mod lbm;
pub mod psm;
