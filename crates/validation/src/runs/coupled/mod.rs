//! The fluid-coupled validation runs (moving cylinder, Schäfer–Turek 2D-1, settling disk,
//! light bodies). Each states its physical set-up and converts it to lattice units once.

pub mod light_body;
pub mod moving_cylinder;
pub mod schafer_turek;
pub mod settling_disk;
