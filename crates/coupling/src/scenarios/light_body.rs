//! A disk released from rest in quiescent fluid, at density ratios from 1.5 down to 0.001: the
//! early acceleration against the potential-flow value a₀ = (ρ_f − ρ_b) g / (ρ_b + C_A ρ_f).
//!
//! Box: `width_diameters` D wide with no-slip side walls, periodic along the motion (y), and a
//! uniform force on the fluid, −(ρ_b − ρ_f) V g / (nx ny), so that fluid and body together carry
//! no net external force, as in a closed tall box whose ends are far away. C_A for the
//! cylinder between the side walls (images of a doublet moving parallel to two walls at
//! spacing H): C_A = 1 + (2π²/3)(R/H)².
//!
//! Window: t ∈ [5 R/c_s, 1.2e-4 R²/ν] (after the acoustic start-up, before the viscous
//! correction grows; the Basset-like correction scales as √(ν t)/R, ≈ 1 % at the window's end).

use crate::{CouplingError, ImmersedStep, InternalFluidTerm, RigidDisk, RigidDisks};
use ebullition_ibm::{DeltaKernel, Forcing, IbmConfig, VirtualMass};
use ebullition_lbm::{Collision, EdgeKind, Edges, Lattice, LatticeConfig};
use glam::DVec2;

/// Settings of [`light_body`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBody {
    /// Disk radius in cells.
    pub radius_cells: f64,
    /// Box width in diameters (≥ 10).
    pub width_diameters: usize,
    /// Box height in diameters (periodic).
    pub height_diameters: usize,
    /// Density ratio ρ_b / ρ_f.
    pub density_ratio: f64,
    /// Lattice viscosity ν_lb.
    pub nu_lattice: f64,
    /// Gravity, lattice units (along −y).
    pub gravity_lattice: f64,
    /// Virtual mass.
    pub virtual_mass: VirtualMass,
    /// Internal-fluid term.
    pub internal_term: InternalFluidTerm,
    /// Kernel.
    pub kernel: DeltaKernel,
    /// Forcing.
    pub forcing: Forcing,
    /// Keep running after the window until the body has travelled this many diameters (the
    /// boundedness check), or for at most `max_steps`; 0 for none.
    pub travel_diameters: f64,
    /// The step cap of the travel run.
    pub max_steps: u64,
    /// How far inside the contact radius the markers sit, cells (Breugem 2012's retraction;
    /// the markers are at κR with κ = 1 − retraction/R). The diffuse boundary moves the fluid
    /// rigidly out to about `retraction` beyond the markers, so the body's hydrodynamic radius
    /// is then R.
    pub marker_retraction: f64,
    /// Also run to this step and report the body's velocity there (0: not needed).
    pub probe_step: u64,
}

/// The outcome of [`light_body`].
#[derive(Clone, Debug, PartialEq)]
pub struct LightBodyResult {
    /// Mean acceleration over the window, along y (lattice units).
    pub acceleration: f64,
    /// The potential-flow value a₀ with C_A and the effective radius.
    pub expected: f64,
    /// The value that omitting the internal-fluid term would give, (ρ_f − ρ_b) g/(ρ_b + (C_A + 1) ρ_f).
    pub expected_without_internal: f64,
    /// C_A used.
    pub added_mass_coefficient: f64,
    /// The window, steps.
    pub window: (u64, u64),
    /// Distance travelled over the whole run, diameters.
    pub travel_diameters: f64,
    /// Whether the velocity stayed finite and below the Mach guard over the whole run.
    pub bounded: bool,
    /// Largest speed, lattice units.
    pub max_speed: f64,
    /// Steps run.
    pub steps: u64,
    /// The error, if the run stopped on one.
    pub failure: Option<String>,
    /// The velocity (y) at `probe_step`, lattice units (NaN if not reached).
    pub probe_velocity: f64,
    /// Mean marker force over the window, over ρ_f V a (the added mass it implies, C_A + 1
    /// in potential flow).
    pub marker_force_over_rho_v_a: f64,
    /// Mean internal-fluid force over the window, over ρ_f V a (1 when the interior follows).
    pub internal_force_over_rho_v_a: f64,
}

/// Runs the released disk.
pub fn light_body(s: &LightBody) -> Result<LightBodyResult, CouplingError> {
    let r = s.radius_cells;
    let d = 2.0 * r;
    let nx = (s.width_diameters as f64 * d).round() as usize;
    let ny = (s.height_diameters as f64 * d).round() as usize;
    let tau = 0.5 + 3.0 * s.nu_lattice;
    let g = s.gravity_lattice;
    let volume = std::f64::consts::PI * r * r;
    let rho_f = 1.0;
    let rho_b = s.density_ratio * rho_f;
    let compensation = -(rho_b - rho_f) * volume * (-g) / (nx * ny) as f64;
    let edges = Edges {
        left: EdgeKind::Wall,
        right: EdgeKind::Wall,
        bottom: EdgeKind::Periodic,
        top: EdgeKind::Periodic,
    };
    let mut lattice = Lattice::new(
        LatticeConfig::new(nx, ny, tau)
            .with_collision(Collision::trt())
            .with_edges(edges)
            .with_force([0.0, compensation]),
    )?;
    let mut disk = RigidDisk::new(DVec2::new(0.5 * nx as f64, 0.5 * ny as f64), r, rho_b);
    disk.kappa = 1.0 - s.marker_retraction / r;
    let mut bodies = RigidDisks::new(vec![disk]);
    bodies.gravity = DVec2::new(0.0, -g);
    bodies.virtual_mass = s.virtual_mass;
    let config = IbmConfig {
        kernel: s.kernel,
        forcing: s.forcing,
        thickness_lattice: 1.0,
    };
    // The internal-fluid term covers the hydrodynamic body, radius R: the markers at κR plus
    // the shell they move rigidly.
    let mut coupled = ImmersedStep::new(config, s.internal_term, rho_f, &lattice, &bodies)?
        .with_internal_radius_offset(s.marker_retraction);
    let cs = (1.0f64 / 3.0).sqrt();
    let t0 = (5.0 * r / cs).ceil() as u64;
    let t1 = (1.2e-4 * r * r / s.nu_lattice).floor() as u64;
    let r_eff = r;
    let c_a = 1.0 + (2.0 * std::f64::consts::PI.powi(2) / 3.0) * (r_eff / nx as f64).powi(2);
    // The fluid's inertia acts on the effective volume, the buoyancy on the contact volume.
    let v_ratio = (r_eff / r).powi(2);
    let expected = (rho_f - rho_b) * g / (rho_b + c_a * rho_f * v_ratio);
    let expected_without_internal = (rho_f - rho_b) * g / (rho_b + (c_a + 1.0) * rho_f * v_ratio);
    let start_y = bodies.disks[0].centre.y;
    let (mut u0, mut u1) = (0.0, 0.0);
    let mut max_speed = 0.0f64;
    let mut failure = None;
    let total = if s.travel_diameters > 0.0 {
        s.max_steps.max(t1)
    } else {
        t1
    }
    .max(s.probe_step);
    let mut probe_velocity = f64::NAN;
    let mut steps = 0;
    let mut travelled = 0.0;
    let (mut f_markers, mut f_internal) = (0.0, 0.0);
    for n in 1..=total {
        if let Err(e) = coupled.step(&mut lattice, &mut bodies) {
            failure = Some(e.to_string());
            break;
        }
        steps = n;
        let disk = &bodies.disks[0];
        max_speed = max_speed.max(disk.velocity.length());
        travelled = (disk.centre.y - start_y).abs() / d;
        if n > t0 && n <= t1 {
            f_markers += disk.last_load.hydro.force.y;
            f_internal += disk.last_load.internal_force.y;
        }
        if n == t0 {
            u0 = disk.velocity.y;
        }
        if n == t1 {
            u1 = disk.velocity.y;
        }
        if n == s.probe_step {
            probe_velocity = disk.velocity.y;
        }
        if n >= t1 && n >= s.probe_step && travelled >= s.travel_diameters {
            break;
        }
        if n % 500 == 0
            && let Err(e) = lattice.check_stability(0.5)
        {
            failure = Some(e.to_string());
            break;
        }
    }
    let acceleration = if steps >= t1 && t1 > t0 {
        (u1 - u0) / t1.saturating_sub(t0) as f64
    } else {
        f64::NAN
    };
    let rho_v_a = rho_f * volume * acceleration * t1.saturating_sub(t0) as f64;
    Ok(LightBodyResult {
        probe_velocity,
        marker_force_over_rho_v_a: -f_markers / rho_v_a,
        internal_force_over_rho_v_a: f_internal / rho_v_a,
        acceleration,
        expected,
        expected_without_internal,
        added_mass_coefficient: c_a,
        window: (t0, t1),
        travel_diameters: travelled,
        bounded: failure.is_none() && max_speed.is_finite(),
        max_speed,
        steps,
        failure,
    })
}
