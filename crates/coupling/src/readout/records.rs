//! The records the read-outs return: bubbles, grains and their dynamics, bonds, breakages,
//! rigid disks, the phases present and the fluid's fields, all in SI units.

#[cfg(doc)]
use crate::simulation::Simulation;
use ebullition_dem::BreakMode;

/// One bubble at the current step (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BubbleRecord {
    /// Index in the scene's bubble list.
    pub id: usize,
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Radius (m).
    pub radius: f64,
    /// Hydrodynamic force x held over the last fluid step (N per thickness b): markers'
    /// reaction plus internal-fluid term.
    pub fx_hydro: f64,
    /// Hydrodynamic force y (N).
    pub fy_hydro: f64,
}

/// Which half of the domain a grain started in (the paper's white and black regions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Half {
    /// y < H/2 at the start.
    Lower,
    /// y ≥ H/2 at the start.
    Upper,
}

/// One grain at the current step (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainRecord {
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Contact radius R (m).
    pub radius: f64,
    /// The half it started in.
    pub region: Half,
}

/// One bond breakage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BreakageRecord {
    /// Time of breakage (s, the DEM sub-step's).
    pub time_s: f64,
    /// The fluid step during which it broke.
    pub step: u64,
    /// Lower grain index.
    pub i: usize,
    /// Higher grain index.
    pub j: usize,
    /// The bond's contact point x (m).
    pub x: f64,
    /// The bond's contact point y (m).
    pub y: f64,
    /// Tension or shear.
    pub mode: BreakMode,
}

/// One rigid disk at the end of a step (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidDiskRecord {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Velocity x, m/s.
    pub vx: f64,
    /// Velocity y, m/s.
    pub vy: f64,
    /// Angular velocity, rad/s.
    pub angular_velocity: f64,
    /// The fluid's force on the disk over the last step, x, N: the markers' reaction plus the
    /// internal-fluid term, unfiltered (with the implicit correction's share).
    pub fx_hydro: f64,
    /// The same along y, N.
    pub fy_hydro: f64,
    /// The markers' share of `fx_hydro`, N.
    pub fx_markers: f64,
    /// The markers' share of `fy_hydro`, N.
    pub fy_markers: f64,
    /// The fluid's torque on the disk over the last step, N·m.
    pub torque_hydro: f64,
    /// The implicit added mass ½ (K_xx + K_yy) the disk took over the last step, kg (0 with
    /// the virtual mass).
    pub implicit_added_mass: f64,
}

/// One grain's motion and loads at the current step ([`Simulation::grain_dynamics`]; SI, per
/// disk of thickness b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainDynamics {
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Angular velocity, counter-clockwise (rad/s).
    pub omega: f64,
    /// Total force x (N): contacts, bonds, gravity and buoyancy, the fluid's load.
    pub fx: f64,
    /// Total force y (N).
    pub fy: f64,
    /// Total torque (N·m).
    pub torque: f64,
    /// The grains it touches unbonded (overlap ≥ 0) plus those it is bonded to intact; walls
    /// not counted.
    pub contacts: u32,
}

/// One bond at the current step ([`Simulation::bond_records`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondRecord {
    /// Lower grain index.
    pub i: usize,
    /// Higher grain index.
    pub j: usize,
    /// Normal force at the last evaluation (N, compression positive).
    pub normal_force: f64,
    /// Tangential force at the last evaluation (N).
    pub tangential_force: f64,
    /// Damage: the most tensile overlap reached over the breaking overlap δ₂, in [0, 1]
    /// (1 once broken).
    pub damage: f64,
    /// Whether it has broken.
    pub broken: bool,
}

/// The phases a simulation has, and their sizes ([`Simulation::composition`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Composition {
    /// The lattice's cells (nx, ny); `None` without a fluid.
    pub lattice: Option<(usize, usize)>,
    /// Grains (0 without a grain phase).
    pub grains: usize,
    /// Bonds, intact or broken, since the start.
    pub bonds: usize,
    /// Bubbles (0 without a bubble phase).
    pub bubbles: usize,
    /// Rigid disks (0 without any).
    pub rigid_disks: usize,
}

/// The fluid fields on the lattice (SI), index `i + nx * j`, cell centres ((i + ½) h, (j + ½) h).
#[derive(Clone, Debug, PartialEq)]
pub struct FluidFields {
    /// Cells in x.
    pub nx: usize,
    /// Cells in y.
    pub ny: usize,
    /// Lattice spacing h (m).
    pub spacing: f64,
    /// Density (kg/m³).
    pub density: Vec<f64>,
    /// Velocity x (m/s).
    pub ux: Vec<f64>,
    /// Velocity y (m/s).
    pub uy: Vec<f64>,
}

impl FluidFields {
    /// Speed |u| per cell (m/s).
    pub fn speed(&self) -> Vec<f64> {
        self.ux
            .iter()
            .zip(&self.uy)
            .map(|(a, b)| (a * a + b * b).sqrt())
            .collect()
    }

    /// The largest |ρ/ρ_ref − 1| over the cells with a positive density (the walls' cells carry
    /// none); 0 for none.
    pub fn max_density_deviation(&self, rho_ref: f64) -> f64 {
        self.density
            .iter()
            .filter(|r| **r > 0.0)
            .fold(0.0, |m, &r| m.max((r / rho_ref - 1.0).abs()))
    }
}
