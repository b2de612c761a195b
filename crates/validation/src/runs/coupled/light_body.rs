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
//! Two couplings of the body ([`AddedMass`]): the explicit virtual mass with the rigid-disk
//! update of [`RigidDisks`] through [`ImmersedStep`], or the implicit added mass of the coupled
//! simulator ([`ebullition_coupling::Simulation`]'s bubbles): the body integrates with K = −J Δt from
//! [`RigidResponse`] as added mass, and the correction [`FluidPhase::correct`] moves the fluid
//! at the markers to the new velocity before collide-and-stream.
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

use ebullition_coupling::adapter::FluidBuffers;
use ebullition_coupling::phases::fluid::{FluidPhase, Immersed, LatticeLoad};
use ebullition_coupling::phases::sub_cycle_added_mass;
use ebullition_coupling::{CouplingError, ImmersedStep, InternalFluidTerm, RigidDisk, RigidDisks};
use ebullition_ibm::{
    BodyKinematics, DeltaKernel, Forcing, IbmConfig, MarkerSpacing, RigidResponse, VirtualMass,
};
use ebullition_lbm::{Collision, EdgeKind, Edges, Lattice, LatticeConfig};
use glam::DVec2;

/// How the released body takes the fluid's reaction to its acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AddedMass {
    /// The explicit virtual mass of Schwarz, Kempe & Fröhlich (2015) with the rigid-disk update
    /// ([`RigidDisks`], stepped by [`ImmersedStep`]: body update after collide-and-stream).
    Explicit(VirtualMass),
    /// The coupled simulator's implicit added mass: the body update between the forcing and
    /// collide-and-stream with K = −J Δt from [`RigidResponse`] (its translational
    /// ½ (K_xx + K_yy) and rotational K_ωω, [`sub_cycle_added_mass`]) and the fluid corrected
    /// with the body's velocity change ([`FluidPhase::correct`]); the rest of what the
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
struct StepOut {
    centre_y: f64,
    velocity: DVec2,
    marker_force_y: f64,
    internal_force_y: f64,
    implicit_mass: f64,
}

/// The coupled simulator's implicit added mass on one free rigid disk.
struct ImplicitDisk {
    fluid: FluidPhase,
    centre: DVec2,
    velocity: DVec2,
    angular_velocity: f64,
    marker_radius: f64,
    mass: f64,
    inertia: f64,
    /// (ρ_b − ρ_f) V g.
    weight: DVec2,
    /// The last step's raw load, for the two-step mean (`LoadFilter::TwoStepMean`, as the
    /// simulator's bubbles).
    previous: Option<LatticeLoad>,
}

impl ImplicitDisk {
    fn step(&mut self) -> Result<StepOut, String> {
        let ny = self.fluid.lattice.ny() as f64;
        // The grid is periodic along y: the markers follow the centre modulo the height.
        let kinematics = BodyKinematics {
            centre: DVec2::new(self.centre.x, self.centre.y.rem_euclid(ny)),
            radius: self.marker_radius,
            velocity: self.velocity,
            angular_velocity: self.angular_velocity,
            growth_rate: 0.0,
        };
        self.fluid
            .force(std::slice::from_ref(&kinematics))
            .map_err(|e| e.to_string())?;
        let (now, k) = {
            let im = self.fluid.immersed.as_ref().expect("one body");
            let response =
                RigidResponse::of(&im.ibm, 0, &im.kinematics[0], &self.fluid.buffers.view());
            // K = −J Δt with Δt = 1; without the internal-fluid term the body's load is the
            // markers' alone, and so is its Jacobian.
            let j = match im.internal_term {
                InternalFluidTerm::Included => response.jacobian(),
                InternalFluidTerm::Omitted => response.marker_jacobian(),
            };
            let k = j.map(|row| row.map(|j| -j));
            (im.loads[0], k)
        };
        let held = match self.previous {
            Some(p) => LatticeLoad {
                force: 0.5 * (now.force + p.force),
                torque: 0.5 * (now.torque + p.torque),
                internal_force: 0.5 * (now.internal_force + p.internal_force),
                internal_torque: 0.5 * (now.internal_torque + p.internal_torque),
            },
            None => now,
        };
        self.previous = Some(now);
        let (t, r) = sub_cycle_added_mass(&k);
        let (m, i) = (self.mass + t, self.inertia + r);
        let du = (held.force + held.internal_force + self.weight) / m;
        let dw = (held.torque + held.internal_torque) / i;
        let c = self.fluid.correct(&[(du, dw)]).map_err(|e| e.to_string())?[0];
        // What the correction gave the body beyond the added mass it took (cross terms,
        // K_xx ≠ K_yy): a velocity change now (`Simulation::finish_implicit`).
        let rest_f = c.force + c.internal_force + t * du;
        let rest_t = c.torque + c.internal_torque + r * dw;
        let u0 = self.velocity;
        self.velocity = u0 + du + rest_f / m;
        self.angular_velocity += dw + rest_t / i;
        let speed = self.velocity.length();
        if !speed.is_finite() || speed > 0.5 {
            return Err(format!("body unstable: speed {speed:e} (lattice units)"));
        }
        self.centre += 0.5 * (u0 + self.velocity);
        self.fluid.stream();
        Ok(StepOut {
            centre_y: self.centre.y,
            velocity: self.velocity,
            marker_force_y: now.force.y + c.force.y,
            internal_force_y: now.internal_force.y + c.internal_force.y,
            implicit_mass: t,
        })
    }
}

/// The released disk with either coupling.
enum Coupled {
    Explicit {
        lattice: Box<Lattice>,
        step: Box<ImmersedStep>,
        bodies: RigidDisks,
    },
    Implicit(Box<ImplicitDisk>),
}

impl Coupled {
    fn step(&mut self) -> Result<StepOut, String> {
        match self {
            Coupled::Explicit {
                lattice,
                step,
                bodies,
            } => {
                step.step(lattice, bodies).map_err(|e| e.to_string())?;
                let d = &bodies.disks[0];
                Ok(StepOut {
                    centre_y: d.centre.y,
                    velocity: d.velocity,
                    marker_force_y: d.last_load.hydro.force.y,
                    internal_force_y: d.last_load.internal_force.y,
                    implicit_mass: f64::NAN,
                })
            }
            Coupled::Implicit(disk) => disk.step(),
        }
    }

    fn lattice(&self) -> &Lattice {
        match self {
            Coupled::Explicit { lattice, .. } => lattice,
            Coupled::Implicit(disk) => &disk.fluid.lattice,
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
pub fn light_body(s: &LightBody) -> Result<LightBodyResult, CouplingError> {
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
    let edges = Edges {
        left: EdgeKind::Wall,
        right: EdgeKind::Wall,
        bottom: EdgeKind::Periodic,
        top: EdgeKind::Periodic,
    };
    let lattice = Lattice::new(
        LatticeConfig::new(nx, ny, tau)
            .with_collision(s.collision)
            .with_edges(edges)
            .with_force([0.0, compensation]),
    )?;
    let config = IbmConfig {
        kernel: s.kernel,
        forcing: s.forcing,
        thickness_lattice: 1.0,
    };
    let marker_radius = retracted(r, s.marker_retraction)?;
    let centre = DVec2::new(0.5 * nx as f64, 0.5 * ny as f64);
    let mut coupled = match s.added_mass {
        AddedMass::Explicit(vm) => {
            let mut disk = RigidDisk::new(centre, r, rho_b);
            disk.kappa = marker_radius / r;
            let mut bodies = RigidDisks::new(vec![disk]);
            bodies.gravity = DVec2::new(0.0, -g);
            bodies.virtual_mass = vm;
            // The internal-fluid term covers the contact radius R: the markers at κR plus
            // the retraction.
            let step = ImmersedStep::new(config, s.internal_term, rho_f, &lattice, &bodies)?
                .with_internal_radius_offset(s.marker_retraction);
            Coupled::Explicit {
                lattice: Box::new(lattice),
                step: Box::new(step),
                bodies,
            }
        }
        AddedMass::Implicit => {
            let kinematics = BodyKinematics {
                centre,
                radius: marker_radius,
                velocity: DVec2::ZERO,
                angular_velocity: 0.0,
                growth_rate: 0.0,
            };
            let buffers = FluidBuffers::new(&lattice);
            let mut immersed = Immersed::new(
                config,
                buffers.grid,
                MarkerSpacing::default(),
                &[kinematics],
                &[true],
            )?;
            immersed.internal_term = s.internal_term;
            let mass = rho_b * volume;
            let disk = ImplicitDisk {
                fluid: FluidPhase {
                    lattice,
                    buffers,
                    immersed: Some(immersed),
                    mach_limit: 0.5,
                },
                centre,
                velocity: DVec2::ZERO,
                angular_velocity: 0.0,
                marker_radius,
                mass,
                inertia: 0.5 * mass * r * r,
                weight: (rho_b - rho_f) * volume * DVec2::new(0.0, -g),
                previous: None,
            };
            Coupled::Implicit(Box::new(disk))
        }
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
        let out = match coupled.step() {
            Ok(out) => out,
            Err(e) => {
                failure = Some(e);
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
        if n % 500 == 0
            && let Err(e) = coupled.lattice().check_stability(0.5)
        {
            failure = Some(e.to_string());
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
) -> Result<AcceleratedCylinderResult, CouplingError> {
    let r = s.radius_cells;
    let d = 2.0 * r;
    let nx = (s.width_diameters as f64 * d).round() as usize;
    let ny = (s.height_diameters as f64 * d).round() as usize;
    let edges = Edges {
        left: EdgeKind::Wall,
        right: EdgeKind::Wall,
        bottom: EdgeKind::Periodic,
        top: EdgeKind::Periodic,
    };
    let mut lattice = Lattice::new(
        LatticeConfig::new(nx, ny, 0.5 + 3.0 * s.nu_lattice)
            .with_collision(s.collision)
            .with_edges(edges),
    )?;
    let marker_radius = retracted(r, s.marker_retraction)?;
    let centre = DVec2::new(0.5 * nx as f64, 0.5 * ny as f64);
    let mut disk =
        RigidDisk::new(centre, r, 1.0).with_motion(ebullition_coupling::Motion::Prescribed {
            velocity: DVec2::ZERO,
            angular_velocity: 0.0,
        });
    disk.kappa = marker_radius / r;
    let mut bodies = RigidDisks::new(vec![disk]);
    let config = IbmConfig {
        kernel: s.kernel,
        forcing: s.forcing,
        thickness_lattice: 1.0,
    };
    let mut step = ImmersedStep::new(config, InternalFluidTerm::Omitted, 1.0, &lattice, &bodies)?;
    let cs = (1.0f64 / 3.0).sqrt();
    let t0 = (5.0 * r / cs).ceil() as u64;
    let t1 = (1.2e-4 * r * r / s.nu_lattice).floor() as u64;
    let a = s.acceleration_lattice;
    let cells = (nx * ny) as f64;
    let mut reaction = 0.0;
    for n in 1..=t1 {
        // The markers move at a (n − 1) during step n; the body update sets a n.
        bodies.disks[0].motion = ebullition_coupling::Motion::Prescribed {
            velocity: DVec2::new(0.0, a * n as f64),
            angular_velocity: 0.0,
        };
        step.step(&mut lattice, &mut bodies)?;
        let f = bodies.disks[0].last_load.hydro.force;
        lattice.set_uniform_force([f.x / cells, f.y / cells])?;
        if n > t0 {
            reaction += f.y;
        }
        if n % 500 == 0 {
            lattice.check_stability(0.5)?;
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
fn retracted(r: f64, retraction: f64) -> Result<f64, CouplingError> {
    let marker_radius = r - retraction;
    if marker_radius <= 0.0 {
        return Err(CouplingError::BadSetup {
            what: format!(
                "marker retraction {retraction} cells leaves no markers on a disk of radius {r}"
            ),
        });
    }
    Ok(marker_radius)
}
