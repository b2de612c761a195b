//! A disk settling under gravity in a closed channel (Glowinski et al. 2001; Wan & Turek 2006;
//! Wang, Fan & Luo 2008): channel 2 × 6 cm, disk diameter d = 0.25 cm starting at rest at
//! (1, 4) cm, ρ_s = 1.25 and ρ_f = 1 g/cm³, μ = 0.1 g/(cm s) (ν = 0.1 cm²/s), g = 981 cm/s².
//!
//! **Which Reynolds number.** The published 17.3 (Glowinski et al.: 17.27; Wan & Turek:
//! 17.15–17.45 over their meshes) is the largest *particle* Reynolds number
//! Re_p = ρ_s U d / μ, with the particle's density, not U d / ν. With the fluid's density it
//! would be U d/ν = 17.3 and imply a drag coefficient (ρ_s − ρ_f) π d g / (2 ρ_f U²) = 2.0,
//! below that of an unbounded cylinder at that Reynolds number (Dennis & Chang 1970: 2.05 at
//! Re = 20, more below), although the walls at 4 d add drag; with ρ_s it means U d/ν = 13.84 and
//! C_D = 3.1, an unbounded cylinder's 2.4 raised by the confinement. An independent IB–LBM
//! reproduction of the same set-up (H. Jo, Phys. Fluids 2026, code and data at
//! github.com/mulgae-life/iblbm-mechanism-resolved, D = 160 cells, Peskin 4) reports both for
//! its run: U d/ν = 13.93 and ρ_s U d/μ = 17.42; its ρ_s = 1.5, ν = 0.01 case likewise gives
//! 336.3 and 504.5, the latter against the Re_max ≈ 503 that the same code quotes from Wang, Fan
//! & Luo (2008, §3.1).
//!
//! Lattice units: d = `diameter_cells`, h = d / cells; the time step follows from the lattice
//! speed `terminal_speed_lattice` chosen for the expected terminal speed 13.84 ν/d (Mach ≈ 0.07–0.09).

use super::{ibm, lattice_scene, step_disk};
use ebullition_coupling::scene::{EdgePair, GrainCoupling};
use ebullition_coupling::{RigidAddedMass, RigidDisk, Simulation, SimulationError};
use ebullition_ibm::{DeltaKernel, Forcing, VirtualMass};
use ebullition_lbm::Collision;
use glam::DVec2;

/// The solid-to-fluid density ratio ρ_s/ρ_f of the case.
pub const DENSITY_RATIO: f64 = 1.25;

/// The published largest particle Reynolds number ρ_s U d/μ (Glowinski et al. 2001: 17.27;
/// Wan & Turek 2006: 17.15–17.45).
pub const TERMINAL_REYNOLDS_REFERENCE: f64 = 17.3;

/// The same as U d/ν (with the fluid's density): 17.3 ρ_f/ρ_s = 13.84.
pub const TERMINAL_REYNOLDS_FLUID_REFERENCE: f64 = TERMINAL_REYNOLDS_REFERENCE / DENSITY_RATIO;

/// Settings of [`settling_disk`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettlingDisk {
    /// Disk diameter in cells (the channel is 8 d × 24 d).
    pub diameter_cells: usize,
    /// The lattice speed that the expected terminal speed (13.84 ν/d) maps to.
    pub terminal_speed_lattice: f64,
    /// Kernel.
    pub kernel: DeltaKernel,
    /// Forcing.
    pub forcing: Forcing,
    /// How far inside the contact radius the markers sit, cells (see
    /// [`super::light_body::LightBody::marker_retraction`]).
    pub marker_retraction: f64,
    /// The disk on the immersed boundary or on partially saturated cells (a disk of radius
    /// d/2 − `marker_retraction`; the internal-fluid term over it).
    pub coupling: GrainCoupling,
    /// Physical time to simulate, seconds (the disk is stopped earlier if it comes within
    /// one diameter of the bottom).
    pub duration_s: f64,
}

/// The outcome of [`settling_disk`].
#[derive(Clone, Debug, PartialEq)]
pub struct SettlingResult {
    /// The largest Reynolds number |U_y| d/ν reached (with the fluid's density).
    pub terminal_reynolds: f64,
    /// The same as the particle Reynolds number ρ_s |U_y| d/μ, the published quantity.
    pub terminal_reynolds_particle: f64,
    /// The drag coefficient the largest speed implies, (ρ_s − ρ_f) π d g / (2 ρ_f U²) (the
    /// buoyant weight over ½ ρ_f U² d).
    pub drag_coefficient: f64,
    /// The time it was reached, seconds.
    pub time_of_max_s: f64,
    /// Steps run.
    pub steps: u64,
    /// Relaxation time.
    pub tau: f64,
    /// (time s, Re) samples every 1 % of the run.
    pub history: Vec<(f64, f64)>,
}

/// Runs the settling disk.
pub fn settling_disk(s: &SettlingDisk) -> Result<SettlingResult, SimulationError> {
    let (d_cm, nu_cm2s, g_cms2) = (0.25, 0.1, 981.0);
    let d = s.diameter_cells as f64;
    let h = d_cm / d;
    let u_ref = TERMINAL_REYNOLDS_FLUID_REFERENCE * nu_cm2s / d_cm;
    let dt = s.terminal_speed_lattice * h / u_ref;
    let nu = nu_cm2s * dt / (h * h);
    let tau = 0.5 + 3.0 * nu;
    let g = g_cms2 * dt * dt / h;
    let cells = (8 * s.diameter_cells, 24 * s.diameter_cells);
    let walls = (EdgePair::Wall, EdgePair::Wall);
    let mut scene = lattice_scene("settling-disk", cells, tau, Collision::trt(), walls)?;
    scene.environment.gravity = g;
    let disk = RigidDisk::new(DVec2::new(1.0 / h, 4.0 / h), 0.5 * d, DENSITY_RATIO)
        .with_kappa(1.0 - s.marker_retraction / (0.5 * d));
    let config = ibm(s.kernel, s.forcing);
    let mut sim = Simulation::builder(&scene)
        .rigid_disks(vec![disk])
        .rigid_added_mass(RigidAddedMass::Virtual(VirtualMass::default()))
        .rigid_coupling(s.coupling)
        .ibm_config(config)
        .internal_radius_offset(s.marker_retraction)
        .build()?;
    let steps = (s.duration_s / dt).ceil() as u64;
    let sample = (steps / 100).max(1);
    let mut out = SettlingResult {
        terminal_reynolds: 0.0,
        terminal_reynolds_particle: 0.0,
        drag_coefficient: 0.0,
        time_of_max_s: 0.0,
        steps: 0,
        tau,
        history: Vec::new(),
    };
    for n in 1..=steps {
        let disk = step_disk(&mut sim)?;
        let re = disk.vy.abs() * d / nu;
        if re > out.terminal_reynolds {
            out.terminal_reynolds = re;
            out.time_of_max_s = n as f64 * dt;
        }
        if n % sample == 0 {
            out.history.push((n as f64 * dt, re));
        }
        out.steps = n;
        if disk.y < 1.5 * d {
            break;
        }
    }
    out.terminal_reynolds_particle = DENSITY_RATIO * out.terminal_reynolds;
    let u = out.terminal_reynolds * nu / d;
    if u > 0.0 {
        out.drag_coefficient = (DENSITY_RATIO - 1.0) * std::f64::consts::PI * d * g / (2.0 * u * u);
    }
    Ok(out)
}
