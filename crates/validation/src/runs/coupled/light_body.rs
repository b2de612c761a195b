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
//! Potential flow also needs the body to have moved little: the boundary layer of a disk
//! accelerated from rest separates and the wake's drag grows once the displacement is a
//! fraction of R, so the result reports the displacement over the window in radii and the
//! acceleration over each half of the window.
//!
//! Two couplings of the body ([`AddedMass`]), both a free rigid disk of a [`Simulation`]: the
//! explicit virtual mass, or the implicit added mass (as the simulator's bubbles take it): the
//! body integrates with K = −J Δt of the immersed boundary's response as added mass, and the
//! fluid at the markers is corrected to the new velocity before collide-and-stream.
//!
//! The effective radius. The diffuse boundary moves the fluid rigidly out to a hydrodynamic
//! radius R_e beyond the markers (at R_m = R − retraction); the internal-fluid term covers a
//! circle R_i (R with the explicit coupling, whose internal circle is widened by the
//! retraction; R_m with the implicit one, as in the simulator). Fluid within R_e moves with the
//! body, the potential flow outside adds C_A(R_e) ρ_f V_e, and the internal term gives back
//! ρ_f V_i a, so
//! a₀ = (ρ_f − ρ_b) g V / (ρ_b V + ρ_f ((1 + C_A) V_e − V_i)),
//! with V = π R² (the contact radius carries mass and buoyancy), V_e = π R_e², V_i = π R_i²
//! (0 without the internal term). With R_e = R_i = R it is the textbook value.
//!
//! The rise to a terminal velocity: the result keeps the body's velocity after every step
//! ([`LightBodyResult::velocity_history`]), and with [`LightBody::steady`] the run goes on until
//! the speed is steady ([`SteadyStop`]), so that a time defined by the terminal velocity U_T
//! (3 D/U_T for `ibm/light-body-convergence`) is read from the history after the run.

use super::{ibm, lattice_scene};
use ebullition_coupling::scene::EdgePair;
use ebullition_coupling::{
    InternalFluidTerm, Motion, RigidAddedMass, RigidDisk, RigidDiskRecord, Simulation,
    SimulationError,
};
use ebullition_ibm::{DeltaKernel, Forcing, VirtualMass};
use ebullition_lbm::Collision;
use glam::DVec2;

/// How the released body takes the fluid's reaction to its acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AddedMass {
    /// The explicit virtual mass of Schwarz, Kempe & Fröhlich (2015)
    /// ([`RigidAddedMass::Virtual`]).
    Explicit(VirtualMass),
    /// The simulator's implicit added mass ([`RigidAddedMass::Implicit`]): K = −J Δt of the
    /// immersed boundary's response (its translational ½ (K_xx + K_yy) and rotational K_ωω)
    /// as added mass, the fluid corrected with the body's velocity change; the rest of what the
    /// correction gives the body is a velocity change, as for the simulator's bubbles.
    Implicit,
}

/// Settings of [`light_body`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBody {
    /// Disk radius in cells (the contact radius R: mass and buoyancy).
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
    /// How the body takes its added mass.
    pub added_mass: AddedMass,
    /// Internal-fluid term.
    pub internal_term: InternalFluidTerm,
    /// Kernel.
    pub kernel: DeltaKernel,
    /// Forcing.
    pub forcing: Forcing,
    /// The lattice's collision operator.
    pub collision: Collision,
    /// Keep running after the window until the body has travelled this many diameters (the
    /// boundedness check), or for at most `max_steps`; 0 for none.
    pub travel_diameters: f64,
    /// The step cap of the travel run.
    pub max_steps: u64,
    /// How far inside the contact radius the markers sit, cells (Breugem 2012's retraction;
    /// the markers are at κR with κ = 1 − retraction/R). With the explicit coupling the
    /// internal-fluid term is taken over R (the markers' circle widened by the retraction),
    /// with the implicit one over the markers' circle.
    pub marker_retraction: f64,
    /// How far beyond the markers the fluid moves rigidly with the body (the hydrodynamic
    /// radius is R − `marker_retraction` + this), cells: the expected a₀ uses it (module docs).
    pub effective_radius_offset: f64,
    /// Keep running until the rise speed is steady ([`SteadyStop`]), or for at most
    /// `max_steps`; `None`: no such stop.
    pub steady: Option<SteadyStop>,
}

/// When the released body's speed counts as steady (its terminal velocity U_T): at step n, with
/// k = `span_diameters` · D/|u(n)| steps (the time to travel that many diameters at the present
/// speed), the mean velocity over the last k steps differs from the mean over the k steps before
/// by at most `tolerance` times the former (means: the step-to-step velocity carries a small
/// acoustic ripple), and the body has travelled at least `min_travel_diameters`. U_T is the mean
/// over the last span ([`LightBodyResult::terminal_velocity`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadyStop {
    /// Relative change allowed between the two spans' means.
    pub tolerance: f64,
    /// The span, in diameters travelled at the present speed.
    pub span_diameters: f64,
    /// No stop before the body has travelled this far, diameters (past the start-up).
    pub min_travel_diameters: f64,
}

/// The outcome of [`light_body`].
#[derive(Clone, Debug, PartialEq)]
pub struct LightBodyResult {
    /// Mean acceleration over the window, along y (lattice units).
    pub acceleration: f64,
    /// Mean acceleration over the first and over the second half of the window: they differ
    /// when a force other than the added mass (the wake's drag) grows over the window.
    pub acceleration_halves: (f64, f64),
    /// The potential-flow value a₀ with C_A and the effective radius (module docs).
    pub expected: f64,
    /// The value that omitting the internal-fluid term would give (V_i = 0 in a₀).
    pub expected_without_internal: f64,
    /// C_A used (for the effective radius).
    pub added_mass_coefficient: f64,
    /// The hydrodynamic radius R_e the expected value uses, cells.
    pub effective_radius: f64,
    /// The window, steps.
    pub window: (u64, u64),
    /// The displacement over the window, in contact radii.
    pub window_travel_radii: f64,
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
    /// The body's velocity along y after each step, lattice units: entry n − 1 after step n
    /// (the velocity at time n; it is 0 at time 0). [`LightBodyResult::velocity_at`] reads it
    /// at any time of the run.
    pub velocity_history: Vec<f64>,
    /// The step at which the speed became steady ([`LightBody::steady`]); `None` if it did not
    /// within `max_steps` (or no steady stop was asked for).
    pub steady_step: Option<u64>,
    /// The terminal velocity along y: the mean over the last span at `steady_step` (NaN if
    /// the speed did not become steady).
    pub terminal_velocity: f64,
    /// Mean marker force over the window (with the implicit coupling: the forcing's plus the
    /// correction's), over ρ_f V a (the added mass it implies, (1 + C_A) V_e/V in potential
    /// flow).
    pub marker_force_over_rho_v_a: f64,
    /// Mean internal-fluid force over the window, over ρ_f V a (V_i/V when the interior follows).
    pub internal_force_over_rho_v_a: f64,
    /// Mean implicit translational added mass ½ (K_xx + K_yy) over the window, over ρ_f V
    /// (NaN with the explicit coupling).
    pub implicit_mass_over_rho_v: f64,
}

impl LightBodyResult {
    /// The velocity along y at time `t` (steps, not necessarily whole), linear between the
    /// recorded steps, from 0 at t = 0; NaN outside the run.
    pub fn velocity_at(&self, t: f64) -> f64 {
        let u = |n: usize| {
            if n == 0 {
                0.0
            } else {
                self.velocity_history[n - 1]
            }
        };
        let last = self.velocity_history.len() as f64;
        if !(0.0..=last).contains(&t) {
            return f64::NAN;
        }
        let n = t.floor() as usize;
        let w = t - n as f64;
        if w == 0.0 {
            u(n)
        } else {
            (1.0 - w) * u(n) + w * u(n + 1)
        }
    }
}

/// What one coupled step gives the released disk (lattice units, y components).
/// What one step gave the body (lattice units).
struct StepOut {
    centre_y: f64,
    velocity: DVec2,
    marker_force_y: f64,
    internal_force_y: f64,
    implicit_mass: f64,
}

impl StepOut {
    fn of(d: &RigidDiskRecord, implicit: bool) -> Self {
        StepOut {
            centre_y: d.y,
            velocity: DVec2::new(d.vx, d.vy),
            marker_force_y: d.fy_markers,
            internal_force_y: d.fy_hydro - d.fy_markers,
            implicit_mass: if implicit {
                d.implicit_added_mass
            } else {
                f64::NAN
            },
        }
    }
}

impl LightBody {
    /// The box's width, cells.
    fn width_cells(&self) -> f64 {
        (self.width_diameters as f64 * 2.0 * self.radius_cells).round()
    }

    /// The potential-flow acceleration a₀ of the module docs for a hydrodynamic radius
    /// `effective_radius_offset` cells beyond the markers, with the internal-fluid term over
    /// the coupling's circle (R for [`AddedMass::Explicit`], the markers' R_m for
    /// [`AddedMass::Implicit`]) or without it: along y, lattice units.
    pub fn expected_acceleration(
        &self,
        effective_radius_offset: f64,
        internal_term: InternalFluidTerm,
    ) -> f64 {
        let pi = std::f64::consts::PI;
        let r = self.radius_cells;
        let marker_radius = r - self.marker_retraction;
        let r_eff = marker_radius + effective_radius_offset;
        let c_a = box_added_mass(r_eff, self.width_cells());
        let internal_radius = match (internal_term, self.added_mass) {
            (InternalFluidTerm::Omitted, _) => 0.0,
            (InternalFluidTerm::Included, AddedMass::Explicit(_)) => r,
            (InternalFluidTerm::Included, AddedMass::Implicit) => marker_radius,
        };
        let (v, v_e, v_i) = (
            pi * r * r,
            pi * r_eff * r_eff,
            pi * internal_radius * internal_radius,
        );
        let (rho_f, rho_b) = (1.0, self.density_ratio);
        (rho_f - rho_b) * self.gravity_lattice * v / (rho_b * v + rho_f * ((1.0 + c_a) * v_e - v_i))
    }
}

/// C_A of a cylinder of radius `r` moving parallel to two walls `h` apart, midway (images of
/// a doublet): 1 + (2π²/3)(r/h)².
fn box_added_mass(r: f64, h: f64) -> f64 {
    1.0 + (2.0 * std::f64::consts::PI.powi(2) / 3.0) * (r / h).powi(2)
}

/// Runs the released disk.
pub fn light_body(s: &LightBody) -> Result<LightBodyResult, SimulationError> {
    let r = s.radius_cells;
    let d = 2.0 * r;
    let nx = (s.width_diameters as f64 * d).round() as usize;
    let ny = (s.height_diameters as f64 * d).round() as usize;
    let tau = 0.5 + 3.0 * s.nu_lattice;
    let g = s.gravity_lattice;
    let pi = std::f64::consts::PI;
    let volume = pi * r * r;
    let rho_f = 1.0;
    let rho_b = s.density_ratio * rho_f;
    let compensation = -(rho_b - rho_f) * volume * (-g) / (nx * ny) as f64;
    let edges = (EdgePair::Wall, EdgePair::Periodic);
    let mut scene = lattice_scene("light-body", (nx, ny), tau, s.collision, edges)?;
    scene.environment.gravity = g;
    let config = ibm(s.kernel, s.forcing);
    let marker_radius = retracted(r, s.marker_retraction)?;
    let centre = DVec2::new(0.5 * nx as f64, 0.5 * ny as f64);
    let disk = RigidDisk::new(centre, r, rho_b).with_kappa(marker_radius / r);
    let builder = Simulation::builder(&scene)
        .rigid_disks(vec![disk])
        .ibm_config(config)
        .internal_term(s.internal_term)
        .fluid_acceleration(DVec2::new(0.0, compensation / rho_f));
    let implicit = s.added_mass == AddedMass::Implicit;
    let mut sim = match s.added_mass {
        // The internal-fluid term covers the contact radius R: the markers at κR plus the
        // retraction.
        AddedMass::Explicit(vm) => builder
            .rigid_added_mass(RigidAddedMass::Virtual(vm))
            .internal_radius_offset(s.marker_retraction)
            .build()?,
        AddedMass::Implicit => builder.rigid_added_mass(RigidAddedMass::Implicit).build()?,
    };
    let cs = (1.0f64 / 3.0).sqrt();
    let t0 = (5.0 * r / cs).ceil() as u64;
    let t1 = (1.2e-4 * r * r / s.nu_lattice).floor() as u64;
    let tm = (t0 + t1) / 2;
    let r_eff = marker_radius + s.effective_radius_offset;
    let c_a = box_added_mass(r_eff, nx as f64);
    let expected = s.expected_acceleration(s.effective_radius_offset, s.internal_term);
    let expected_without_internal =
        s.expected_acceleration(s.effective_radius_offset, InternalFluidTerm::Omitted);
    let start_y = centre.y;
    let (mut u0, mut um, mut u1) = (0.0, 0.0, 0.0);
    let (mut y0, mut y1) = (start_y, start_y);
    let mut max_speed = 0.0f64;
    let mut failure = None;
    let total = if s.travel_diameters > 0.0 || s.steady.is_some() {
        s.max_steps.max(t1)
    } else {
        t1
    };
    let mut history = Vec::with_capacity(total.min(1 << 20) as usize);
    // Prefix sums of the history (entry n: the sum over steps 1..=n), for the spans' means.
    let mut sums = vec![0.0];
    let mut steady_step = None;
    let mut terminal_velocity = f64::NAN;
    let mut steps = 0;
    let mut travelled = 0.0;
    let (mut f_markers, mut f_internal, mut k_sum) = (0.0, 0.0, 0.0);
    for n in 1..=total {
        let out = match sim.step() {
            Ok(()) => StepOut::of(&sim.rigid_disk_records()[0], implicit),
            Err(e) => {
                failure = Some(e.to_string());
                break;
            }
        };
        steps = n;
        max_speed = max_speed.max(out.velocity.length());
        travelled = (out.centre_y - start_y).abs() / d;
        if n > t0 && n <= t1 {
            f_markers += out.marker_force_y;
            f_internal += out.internal_force_y;
            k_sum += out.implicit_mass;
        }
        if n == t0 {
            u0 = out.velocity.y;
            y0 = out.centre_y;
        }
        if n == tm {
            um = out.velocity.y;
        }
        if n == t1 {
            u1 = out.velocity.y;
            y1 = out.centre_y;
        }
        history.push(out.velocity.y);
        sums.push(sums[sums.len() - 1] + out.velocity.y);
        let mut steady_now = s.steady.is_none();
        if let Some(st) = s.steady
            && steady_step.is_none()
            && travelled >= st.min_travel_diameters
        {
            let k = (st.span_diameters * d / out.velocity.y.abs()).round();
            if k.is_finite() && k >= 1.0 && 2 * (k as u64) <= n {
                let (n, k) = (n as usize, k as usize);
                let last = (sums[n] - sums[n - k]) / k as f64;
                let before = (sums[n - k] - sums[n - 2 * k]) / k as f64;
                if (last - before).abs() <= st.tolerance * last.abs() {
                    steady_now = true;
                    steady_step = Some(n as u64);
                    terminal_velocity = last;
                }
            }
        }
        if n >= t1 && travelled >= s.travel_diameters && steady_now {
            break;
        }
    }
    let reached = steps >= t1 && t1 > t0;
    let span = t1.saturating_sub(t0) as f64;
    let acceleration = if reached { (u1 - u0) / span } else { f64::NAN };
    let acceleration_halves = if reached && tm > t0 && t1 > tm {
        ((um - u0) / (tm - t0) as f64, (u1 - um) / (t1 - tm) as f64)
    } else {
        (f64::NAN, f64::NAN)
    };
    let rho_v_a = rho_f * volume * acceleration * span;
    Ok(LightBodyResult {
        velocity_history: history,
        steady_step,
        terminal_velocity,
        marker_force_over_rho_v_a: -f_markers / rho_v_a,
        internal_force_over_rho_v_a: f_internal / rho_v_a,
        implicit_mass_over_rho_v: k_sum / (span * rho_f * volume),
        acceleration,
        acceleration_halves,
        expected,
        expected_without_internal,
        added_mass_coefficient: c_a,
        effective_radius: r_eff,
        window: (t0, t1),
        window_travel_radii: if reached {
            (y1 - y0).abs() / r
        } else {
            f64::NAN
        },
        travel_diameters: travelled,
        bounded: failure.is_none() && max_speed.is_finite(),
        max_speed,
        steps,
        failure,
    })
}

/// Settings of [`accelerated_cylinder`]: the released disk's box and window, with the disk's
/// motion prescribed instead of free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AcceleratedCylinder {
    /// Disk radius in cells.
    pub radius_cells: f64,
    /// Box width in diameters (walls), and its periodic height.
    pub width_diameters: usize,
    /// Box height in diameters (periodic).
    pub height_diameters: usize,
    /// Lattice viscosity ν_lb.
    pub nu_lattice: f64,
    /// The prescribed acceleration along +y, lattice units.
    pub acceleration_lattice: f64,
    /// Kernel.
    pub kernel: DeltaKernel,
    /// Forcing.
    pub forcing: Forcing,
    /// The lattice's collision operator.
    pub collision: Collision,
    /// How far inside R the markers sit, cells.
    pub marker_retraction: f64,
}

/// The outcome of [`accelerated_cylinder`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AcceleratedCylinderResult {
    /// The mean marker reaction over the window over ρ_f π R² a: (1 + C_A) (R_e/R)² in
    /// potential flow.
    pub marker_force_over_rho_v_a: f64,
    /// The hydrodynamic radius R_e that this added mass implies, cells.
    pub effective_radius: f64,
    /// R_e minus the marker radius, cells: [`LightBody::effective_radius_offset`].
    pub effective_radius_offset: f64,
    /// The window, steps (as for [`light_body`]).
    pub window: (u64, u64),
}

/// The diffuse boundary's hydrodynamic radius for the added mass: a disk in the box of
/// [`light_body`], accelerated from rest at a prescribed constant rate (a rigid-disk motion
/// imposed on the markers, no body equation), the marker reaction averaged over the same window
/// t ∈ [5 R/c_s, 1.2e-4 R²/ν]. In potential flow the markers accelerate the fluid within R_e
/// with the body and the flow outside with C_A(R_e) ρ_f π R_e²: F = (1 + C_A) ρ_f π R_e² a,
/// solved for R_e. The fluid gets each step a uniform force equal to the markers' last reaction
/// spread over the lattice, so that its total momentum stays zero as in a closed box (the
/// released disk of density ρ_f, [`light_body`]'s compensation).
pub fn accelerated_cylinder(
    s: &AcceleratedCylinder,
) -> Result<AcceleratedCylinderResult, SimulationError> {
    let r = s.radius_cells;
    let d = 2.0 * r;
    let nx = (s.width_diameters as f64 * d).round() as usize;
    let ny = (s.height_diameters as f64 * d).round() as usize;
    let edges = (EdgePair::Wall, EdgePair::Periodic);
    let tau = 0.5 + 3.0 * s.nu_lattice;
    let scene = lattice_scene("accelerated-cylinder", (nx, ny), tau, s.collision, edges)?;
    let marker_radius = retracted(r, s.marker_retraction)?;
    let centre = DVec2::new(0.5 * nx as f64, 0.5 * ny as f64);
    let disk = RigidDisk::new(centre, r, 1.0)
        .with_motion(Motion::FIXED)
        .with_kappa(marker_radius / r);
    let config = ibm(s.kernel, s.forcing);
    let mut sim = Simulation::builder(&scene)
        .rigid_disks(vec![disk])
        .ibm_config(config)
        .internal_term(InternalFluidTerm::Omitted)
        .build()?;
    let cs = (1.0f64 / 3.0).sqrt();
    let t0 = (5.0 * r / cs).ceil() as u64;
    let t1 = (1.2e-4 * r * r / s.nu_lattice).floor() as u64;
    let a = s.acceleration_lattice;
    let cells = (nx * ny) as f64;
    let mut reaction = 0.0;
    for n in 1..=t1 {
        // The markers move at a (n − 1) during step n; the body update sets a n.
        let motion = Motion::Prescribed {
            velocity: DVec2::new(0.0, a * n as f64),
            angular_velocity: 0.0,
        };
        sim.set_rigid_motion(0, motion)?;
        sim.step()?;
        let d = sim.rigid_disk_records()[0];
        let f = DVec2::new(d.fx_markers, d.fy_markers);
        sim.set_fluid_acceleration(f / cells)?;
        if n > t0 {
            reaction += f.y;
        }
    }
    let pi = std::f64::consts::PI;
    let ratio = -reaction / ((t1 - t0) as f64 * pi * r * r * a);
    // (1 + C_A(R_e)) (R_e/R)² = ratio; C_A depends on R_e only through (R_e/H)², so a few
    // fixed-point steps converge to round-off.
    let mut r_eff = r;
    for _ in 0..20 {
        r_eff = r * (ratio / (1.0 + box_added_mass(r_eff, nx as f64))).sqrt();
    }
    Ok(AcceleratedCylinderResult {
        marker_force_over_rho_v_a: ratio,
        effective_radius: r_eff,
        effective_radius_offset: r_eff - marker_radius,
        window: (t0, t1),
    })
}

/// The markers' radius, `retraction` cells inside the disk's radius `r` (cells).
fn retracted(r: f64, retraction: f64) -> Result<f64, SimulationError> {
    let marker_radius = r - retraction;
    if marker_radius <= 0.0 {
        return Err(SimulationError::Setup {
            what: format!(
                "marker retraction {retraction} cells leaves no markers on a disk of radius {r}"
            ),
        });
    }
    Ok(marker_radius)
}
