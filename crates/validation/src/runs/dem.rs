//! The validation set-ups as library functions (shared by tests, benches and the CLI).
//!
//! Each function builds a small system, runs it and returns what was measured next to the
//! closed form it is compared with; tolerances are the caller's.

mod bed;
mod bond;
mod contact;

pub use bed::{
    DepositionRun, EnergyRun, MomentumSweep, deposition, energy_box, momentum_sweep,
    random_cluster, run_momentum,
};
pub use bond::{BondPull, BondShear, Cantilever, bond_pull, bond_shear, cantilever, test_bond_law};
pub use contact::{
    Incline, Restitution, SingleContact, incline, restitution, single_contact,
    single_contact_subcycled,
};

const QUARTZ: f64 = 2650.0;
