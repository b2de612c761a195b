//! Unbonded contact laws.
//!
//! Which one should I use? There is one: [`linear_spring_dashpot`], the linear spring–dashpot
//! normal force with a Cundall–Strack tangential spring and an optional elastic–plastic
//! rolling resistance. It is what the paper (and LAMMPS' `gran/hooke/history`) uses.

pub mod linear_spring_dashpot;

pub use linear_spring_dashpot::{ContactLaw, RollingResistance};
