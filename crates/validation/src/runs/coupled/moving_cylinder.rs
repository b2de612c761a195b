//! A cylinder dragged at constant speed through a periodic box of fluid initially at rest: the
//! slip the forcing leaves at its markers.

use ebullition_coupling::{
    CouplingError, ImmersedStep, InternalFluidTerm, Motion, RigidDisk, RigidDisks,
};
use ebullition_ibm::{DeltaKernel, Forcing, IbmConfig};
use ebullition_lbm::{Lattice, LatticeConfig};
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
pub fn moving_cylinder(s: &MovingCylinder) -> Result<SlipResult, CouplingError> {
    let mut lattice = Lattice::new(LatticeConfig::new(s.box_cells, s.box_cells, s.tau))?;
    let velocity = s.speed * DVec2::new(0.96, 0.28);
    let c = 0.5 * s.box_cells as f64;
    let mut bodies = RigidDisks::new(vec![
        RigidDisk::new(DVec2::new(c + 0.3, c - 0.2), s.radius, 1.0).with_motion(
            Motion::Prescribed {
                velocity,
                angular_velocity: 0.0,
            },
        ),
    ]);
    let config = IbmConfig {
        kernel: s.kernel,
        forcing: s.forcing,
        thickness_lattice: 1.0,
    };
    let mut coupled =
        ImmersedStep::new(config, InternalFluidTerm::Included, 1.0, &lattice, &bodies)?;
    let mut out = SlipResult {
        max_slip_relative: 0.0,
        rms_slip_relative: 0.0,
        initial_slip_relative: 0.0,
        mean_cg_iterations: 0.0,
        drag: 0.0,
    };
    let mut counted = 0u64;
    for n in 0..s.steps {
        let r = coupled.step(&mut lattice, &mut bodies)?;
        if 2 * n >= s.steps {
            out.max_slip_relative = out.max_slip_relative.max(r.max_slip / s.speed);
            out.rms_slip_relative = out.rms_slip_relative.max(r.rms_slip / s.speed);
            out.initial_slip_relative = out.initial_slip_relative.max(r.initial_max_slip / s.speed);
            out.mean_cg_iterations += r.cg_iterations as f64;
            counted += 1;
        }
    }
    lattice.check_stability(0.5)?;
    out.mean_cg_iterations /= counted.max(1) as f64;
    out.drag = -bodies.disks[0].hydro_force().dot(velocity) / s.speed;
    Ok(out)
}
