//! The fluid-coupled validation set-ups, as library functions that the tests, benchmarks and
//! `ebullition validate` share. Each states its physical set-up and converts it to lattice
//! units once.

pub mod light_body;
pub mod moving_cylinder;
pub mod schafer_turek;
pub mod settling_disk;
