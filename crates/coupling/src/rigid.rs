//! Rigid disks: bodies that the fluid moves (or that move the fluid) without contacts, for the
//! fluid–body benchmarks (a fixed cylinder in a channel, a cylinder dragged through a box, a
//! disk settling or rising from rest) and for obstacles. They are added to a
//! [`crate::Simulation`] with [`crate::SimulationBuilder::rigid_disks`] and step through the
//! same immersed boundary, load filter and divergence check as grains and bubbles.
//!
//! A free disk follows the body equation of docs/model.md §2 in SI units (per disk of
//! thickness b), once per fluid step Δt:
//!
//! (m + m_a)(U^{n+1} − U^n)/Δt = F_markers + F_internal + (ρ_b − ρ_f) V g + F_v,
//! (I + I_a)(ω^{n+1} − ω^n)/Δt = T_markers + T_internal + T_v,
//! X^{n+1} = X^n + Δt (U^n + U^{n+1})/2,
//!
//! with m = ρ_b V, V = π R² b (the contact radius R carries mass and buoyancy), I = m R²/2.
//! The fluid's reaction to the acceleration enters in one of two ways ([`RigidAddedMass`]):
//!
//! - **virtual mass** (Schwarz, Kempe & Fröhlich 2015): m_a = C_V ρ_f V, I_a = m_a R²/2, and
//!   F_v = m_a a_ex with the extrapolated acceleration;
//! - **implicit**: m_a = ½ (K_xx + K_yy) and I_a = K_ωω of the immersed boundary's response
//!   mass K = −J Δt, and the fluid at the markers is corrected to the new velocity within the
//!   step; the rest of what the correction gives the disk is a velocity change (as for the
//!   bubbles).
//!
//! A prescribed disk moves with its given velocity whatever the loads; a fixed one is a
//! prescribed disk at rest. Its loads are still recorded ([`crate::RigidDiskRecord`]).

use crate::phases::sub_cycle_added_mass;
use ebullition_dem::Loads;
use ebullition_ibm::{AccelerationHistory, VirtualMass};
use glam::DVec2;

/// How a rigid disk moves.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Motion {
    /// Free: the body equation with the fluid loads and gravity with buoyancy.
    Free,
    /// Moves with this velocity (m/s) and angular velocity (rad/s) whatever the loads.
    Prescribed {
        /// Velocity, m/s.
        velocity: DVec2,
        /// Angular velocity, rad/s (counter-clockwise positive).
        angular_velocity: f64,
    },
}

impl Motion {
    /// A disk held at rest.
    pub const FIXED: Motion = Motion::Prescribed {
        velocity: DVec2::ZERO,
        angular_velocity: 0.0,
    };
}

/// How free rigid disks take the fluid's reaction to their acceleration (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum RigidAddedMass {
    /// The explicit virtual mass with these settings.
    Virtual(VirtualMass),
    /// The immersed boundary's response mass, taken implicitly.
    Implicit,
}

impl Default for RigidAddedMass {
    fn default() -> Self {
        RigidAddedMass::Virtual(VirtualMass::default())
    }
}

/// One rigid disk (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidDisk {
    /// Centre, m.
    pub centre: DVec2,
    /// Velocity, m/s.
    pub velocity: DVec2,
    /// Angle, rad.
    pub angle: f64,
    /// Angular velocity, rad/s.
    pub angular_velocity: f64,
    /// Contact radius R, m (mass, buoyancy).
    pub radius: f64,
    /// Hydraulic radius factor κ: the markers sit at κR. Default 1.
    pub kappa: f64,
    /// Density ρ_b, kg/m³.
    pub density: f64,
    /// How it moves.
    pub motion: Motion,
}

impl RigidDisk {
    /// A free disk at rest with κ = 1.
    pub fn new(centre: DVec2, radius: f64, density: f64) -> Self {
        RigidDisk {
            centre,
            velocity: DVec2::ZERO,
            angle: 0.0,
            angular_velocity: 0.0,
            radius,
            kappa: 1.0,
            density,
            motion: Motion::Free,
        }
    }

    /// The same disk with a prescribed motion (it starts with that velocity).
    pub fn with_motion(mut self, motion: Motion) -> Self {
        self.motion = motion;
        if let Motion::Prescribed {
            velocity,
            angular_velocity,
        } = motion
        {
            self.velocity = velocity;
            self.angular_velocity = angular_velocity;
        }
        self
    }

    /// The same disk with its markers at κR.
    pub fn with_kappa(mut self, kappa: f64) -> Self {
        self.kappa = kappa;
        self
    }
}

/// The rigid disks of a simulation and their coupling state (SI units).
#[derive(Clone, Debug)]
pub(crate) struct RigidPhase {
    /// The disks.
    pub disks: Vec<RigidDisk>,
    /// How free disks take their added mass.
    pub added_mass: RigidAddedMass,
    /// Thickness b, m.
    pub thickness: f64,
    /// Fluid density ρ_f, kg/m³.
    pub rho_fluid: f64,
    /// Gravity g (m/s², the vector).
    pub gravity: DVec2,
    /// The filtered fluid load held for this step: marker reaction plus internal term.
    pub held: Loads,
    /// The filtered marker reaction alone.
    pub marker: Loads,
    /// The unfiltered marker reaction and internal term of the previous step.
    pub previous: Option<(Loads, Loads)>,
    /// This step's unfiltered marker reaction and internal term (the read-out), with the
    /// implicit correction's share added.
    pub now: (Loads, Loads),
    /// Acceleration history per disk (virtual mass).
    pub history: Vec<AccelerationHistory>,
    /// The implicit response mass K of this step per disk (SI).
    pub response_mass: Vec<[[f64; 3]; 3]>,
    /// Velocities at the start of the step.
    pub start: Vec<(DVec2, f64)>,
    /// Whether the disks are on partially saturated cells (the simulation's `SolidBodies`)
    /// rather than on the immersed boundary.
    pub on_cells: bool,
}

impl RigidPhase {
    /// The phase of `disks` in a fluid of density `rho_fluid`, under `gravity`.
    pub fn new(
        disks: Vec<RigidDisk>,
        added_mass: RigidAddedMass,
        thickness: f64,
        rho_fluid: f64,
        gravity: DVec2,
    ) -> Self {
        let n = disks.len();
        RigidPhase {
            disks,
            added_mass,
            thickness,
            rho_fluid,
            gravity,
            held: Loads::new(n),
            marker: Loads::new(n),
            previous: None,
            now: (Loads::new(n), Loads::new(n)),
            history: vec![AccelerationHistory::new(); n],
            response_mass: vec![[[0.0; 3]; 3]; n],
            start: vec![(DVec2::ZERO, 0.0); n],
            on_cells: false,
        }
    }

    /// Whether the free disks take the implicit added mass.
    pub fn implicit(&self) -> bool {
        self.added_mass == RigidAddedMass::Implicit
    }

    /// V = π R² b of disk `i`.
    fn volume(&self, i: usize) -> f64 {
        let r = self.disks[i].radius;
        std::f64::consts::PI * r * r * self.thickness
    }

    /// Mass and moment of inertia of disk `i`, with the added mass of this step.
    fn masses(&self, i: usize) -> (f64, f64) {
        let (r, v) = (self.disks[i].radius, self.volume(i));
        let m = self.disks[i].density * v;
        let inertia = 0.5 * m * r * r;
        match self.added_mass {
            RigidAddedMass::Virtual(vm) => (
                m + vm.added_mass(self.rho_fluid, v),
                inertia + vm.added_inertia(self.rho_fluid, v, r),
            ),
            RigidAddedMass::Implicit => {
                let (t, rot) = sub_cycle_added_mass(&self.response_mass[i]);
                (m + t, inertia + rot)
            }
        }
    }

    /// The velocity update of one fluid step `dt` (s) with the held loads; positions follow in
    /// [`RigidPhase::finish`], after the implicit correction.
    pub fn advance(&mut self, dt: f64) {
        for i in 0..self.disks.len() {
            let d = self.disks[i];
            self.start[i] = (d.velocity, d.angular_velocity);
            if let Motion::Prescribed {
                velocity,
                angular_velocity,
            } = d.motion
            {
                self.disks[i].velocity = velocity;
                self.disks[i].angular_velocity = angular_velocity;
                continue;
            }
            let (v, r) = (self.volume(i), d.radius);
            let (f_v, t_v) = match self.added_mass {
                RigidAddedMass::Virtual(vm) => {
                    vm.explicit_load(&self.history[i], self.rho_fluid, v, r)
                }
                RigidAddedMass::Implicit => (DVec2::ZERO, 0.0),
            };
            let force = self.held.force[i] + (d.density - self.rho_fluid) * v * self.gravity + f_v;
            let torque = self.held.torque[i] + t_v;
            let (m, inertia) = self.masses(i);
            let a = force / m;
            let alpha = torque / inertia;
            self.disks[i].velocity += a * dt;
            self.disks[i].angular_velocity += alpha * dt;
            if !self.implicit() {
                self.history[i].record(a, alpha);
            }
        }
    }

    /// The velocity change of disk `i` over this step so far (m/s, rad/s).
    pub fn change(&self, i: usize) -> (DVec2, f64) {
        let (u0, w0) = self.start[i];
        let d = &self.disks[i];
        (d.velocity - u0, d.angular_velocity - w0)
    }

    /// What the implicit correction gave free disk `i` over the step: `marker` and `internal`
    /// (N, N·m). Beyond the added mass it took, the disk gets it as a velocity change now.
    pub fn correct(&mut self, i: usize, marker: (DVec2, f64), internal: (DVec2, f64), dt: f64) {
        self.now.0.force[i] += marker.0;
        self.now.0.torque[i] += marker.1;
        self.now.1.force[i] += internal.0;
        self.now.1.torque[i] += internal.1;
        if self.disks[i].motion != Motion::Free {
            return;
        }
        let (du, dw) = self.change(i);
        let (t, r) = sub_cycle_added_mass(&self.response_mass[i]);
        let (m, inertia) = self.masses(i);
        let rest_f = (marker.0 + internal.0) * dt + t * du;
        let rest_t = (marker.1 + internal.1) * dt + r * dw;
        let (u0, w0) = self.start[i];
        let d = &mut self.disks[i];
        d.velocity = u0 + du + rest_f / m;
        d.angular_velocity = w0 + dw + rest_t / inertia;
    }

    /// Moves every disk with the mean of its old and new velocity.
    pub fn finish(&mut self, dt: f64) {
        for (d, &(u0, w0)) in self.disks.iter_mut().zip(&self.start) {
            d.centre += 0.5 * (u0 + d.velocity) * dt;
            d.angle += 0.5 * (w0 + d.angular_velocity) * dt;
        }
    }
}
