//! A cylinder dragged at constant speed through a periodic box of fluid initially at rest: the
//! slip the forcing leaves at its markers.

use super::{ibm, lattice_scene};
use ebullition_coupling::scene::EdgePair;
use ebullition_coupling::{Motion, RigidDisk, Simulation, SimulationError};
use ebullition_ibm::{DeltaKernel, Forcing};
use ebullition_lbm::Collision;
use glam::DVec2;

/// Settings of [`moving_cylinder`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MovingCylinder {
    /// Box size, cells (periodic both ways).
    pub box_cells: usize,
    /// Cylinder radius, cells.
    pub radius: f64,
    /// Speed, lattice units (along x, with a small y component).
    pub speed: f64,
    /// Relaxation time τ.
    pub tau: f64,
    /// Steps to run.
    pub steps: u64,
    /// Kernel.
    pub kernel: DeltaKernel,
    /// Forcing.
    pub forcing: Forcing,
}

/// The slip after the forcing, over the last half of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlipResult {
    /// Largest max-slip / speed over the last half of the steps.
    pub max_slip_relative: f64,
    /// Largest rms-slip / speed over the same steps.
    pub rms_slip_relative: f64,
    /// Largest initial (before-correction) slip / speed over the same steps.
    pub initial_slip_relative: f64,
    /// Mean CG iterations per step (0 for passes).
    pub mean_cg_iterations: f64,
    /// Drag on the cylinder at the end, lattice units per unit depth.
    pub drag: f64,
}

/// Runs the moving cylinder.
pub fn moving_cylinder(s: &MovingCylinder) -> Result<SlipResult, SimulationError> {
    let n = s.box_cells;
    let periodic = (EdgePair::Periodic, EdgePair::Periodic);
    let scene = lattice_scene("moving-cylinder", (n, n), s.tau, Collision::trt(), periodic)?;
    let velocity = s.speed * DVec2::new(0.96, 0.28);
    let c = 0.5 * n as f64;
    let disk = RigidDisk::new(DVec2::new(c + 0.3, c - 0.2), s.radius, 1.0).with_motion(
        Motion::Prescribed {
            velocity,
            angular_velocity: 0.0,
        },
    );
    let config = ibm(s.kernel, s.forcing);
    let mut sim = Simulation::builder(&scene)
        .rigid_disks(vec![disk])
        .ibm_config(config)
        .build()?;
    let mut out = SlipResult {
        max_slip_relative: 0.0,
        rms_slip_relative: 0.0,
        initial_slip_relative: 0.0,
        mean_cg_iterations: 0.0,
        drag: 0.0,
    };
    let mut counted = 0u64;
    for n in 0..s.steps {
        sim.step()?;
        let r = sim.forcing_report().expect("a body in the fluid");
        if 2 * n >= s.steps {
            out.max_slip_relative = out.max_slip_relative.max(r.max_slip / s.speed);
            out.rms_slip_relative = out.rms_slip_relative.max(r.rms_slip / s.speed);
            out.initial_slip_relative = out.initial_slip_relative.max(r.initial_max_slip / s.speed);
            out.mean_cg_iterations += r.cg_iterations as f64;
            counted += 1;
        }
    }
    out.mean_cg_iterations /= counted.max(1) as f64;
    let d = sim.rigid_disk_records()[0];
    out.drag = -DVec2::new(d.fx_hydro, d.fy_hydro).dot(velocity) / s.speed;
    Ok(out)
}
