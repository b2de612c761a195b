//! The fluid-coupled validation runs (moving cylinder, Schäfer–Turek 2D-1, settling disk,
//! light bodies). Each states its physical set-up, converts it to lattice units once, and runs
//! it as a [`Simulation`] built from a scene in lattice units ([`lattice_scene`]), so that it
//! steps through the same code as `ebullition run`.

pub mod light_body;
pub mod moving_cylinder;
pub mod schafer_turek;
pub mod settling_disk;

use ebullition_coupling::scene::{Domain, EdgePair, LatticeSection, Operator, Run, Scene};
use ebullition_coupling::{Simulation, SimulationError};
use ebullition_ibm::{DeltaKernel, Forcing, IbmConfig};
use ebullition_lbm::Collision;

/// The Mach number above which the runs count the fluid or a body as diverged (the guard the
/// cases used before they ran on the simulation).
const MACH_LIMIT: f64 = 0.5;

/// A scene whose SI values are lattice units: h = 1 m, Δt = 1 s, ρ_f = 1 kg/m³, b = 1 m, so a
/// benchmark written in lattice units runs on the [`Simulation`] unchanged (every conversion
/// multiplies by exactly 1). `nx` × `ny` cells, relaxation time `tau`, the fluid's viscosity
/// (τ − ½)/3, no gravity, the given edge pairs. MRT must have s_ε = 1 (the scene's).
pub fn lattice_scene(
    name: &str,
    (nx, ny): (usize, usize),
    tau: f64,
    collision: Collision,
    (x_edges, y_edges): (EdgePair, EdgePair),
) -> Result<Scene, SimulationError> {
    let mut lattice = LatticeSection::new(1.0, 1.0, tau);
    lattice.mach_limit = MACH_LIMIT;
    match collision {
        Collision::Bgk => lattice.collision = Operator::Bgk,
        Collision::Trt {
            magic,
            tau_minus_max,
        } => {
            lattice.collision = Operator::Trt;
            (lattice.trt_magic, lattice.tau_minus_max) = (magic, tau_minus_max);
        }
        Collision::Mrt {
            s_bulk,
            s_epsilon: 1.0,
            magic,
            tau_minus_max,
        } => {
            lattice.collision = Operator::Mrt;
            lattice.mrt_bulk_rate = s_bulk;
            (lattice.trt_magic, lattice.tau_minus_max) = (magic, tau_minus_max);
        }
        other => {
            return Err(SimulationError::Setup {
                what: format!("{other:?}: a scene's MRT has s_epsilon = 1"),
            });
        }
    }
    let domain = Domain::new(nx as f64, ny as f64).with_edges(x_edges, y_edges);
    // The case steps the simulation itself; the end time (10⁹ steps of Δt = 1) is not used.
    let mut scene = Scene::new(name, domain, Run::new(1e9)).with_lattice(lattice);
    scene.fluid.density = 1.0;
    scene.fluid.viscosity = (tau - 0.5) / 3.0;
    scene.environment.gravity = 0.0;
    Ok(scene)
}

/// One step of `sim`, and its first rigid disk after it.
fn step_disk(
    sim: &mut Simulation,
) -> Result<ebullition_coupling::RigidDiskRecord, SimulationError> {
    sim.step()?;
    Ok(sim.rigid_disk_records()[0])
}

/// The immersed boundary of a run: its kernel and forcing, per unit depth.
fn ibm(kernel: DeltaKernel, forcing: Forcing) -> IbmConfig {
    IbmConfig {
        kernel,
        forcing,
        thickness_lattice: 1.0,
    }
}
