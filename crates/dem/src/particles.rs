//! Disk particles in structure-of-arrays form.
//!
//! **Out-of-plane convention** (stated once, used everywhere in the crate): a particle is a disk
//! of radius R and thickness b (default 1 m). Its mass is m = ρ π R² b, its moment of inertia
//! about its axis I = ½ m R², and every force (N), torque (N·m), stiffness (N/m) and strength
//! (N) is per disk of thickness b. With b = 1 m the paper's numbers are used as printed.

use crate::error::DemError;
use glam::DVec2;

/// The disks of a DEM system, one entry per disk in each array (SI units).
///
/// Build with [`Particles::new`] and [`Particles::push_disk`]; the system checks all values
/// when it is built.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Particles {
    /// Out-of-plane thickness b (m), the same for all disks. Default: `1.0`.
    pub thickness_m: f64,
    /// Centre positions (m).
    pub position: Vec<DVec2>,
    /// Centre velocities (m/s).
    pub velocity: Vec<DVec2>,
    /// Rotation angles, counter-clockwise (rad).
    pub angle: Vec<f64>,
    /// Angular velocities, counter-clockwise (rad/s).
    pub angular_velocity: Vec<f64>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Masses (kg), per disk of thickness b.
    pub mass: Vec<f64>,
    /// Moments of inertia (kg·m²).
    pub inertia: Vec<f64>,
    /// A material or region tag (the paper's white/black regions); the contact law is the
    /// system's. Default: `0`.
    pub material: Vec<u16>,
    /// Added mass (kg) the integrator adds to `mass` (the fluid coupling's virtual mass).
    /// Default: `0.0`.
    pub added_mass: Vec<f64>,
    /// Added moment of inertia (kg·m²). Default: `0.0`.
    pub added_inertia: Vec<f64>,
    /// An extra force (N) added every step (the fluid coupling's extrapolated term).
    /// Default: zero.
    pub extra_force: Vec<DVec2>,
    /// An extra torque (N·m) added every step. Default: `0.0`.
    pub extra_torque: Vec<f64>,
    /// Kinematic particles: moved with their given velocity and angular velocity, never
    /// accelerated (a clamp, a prescribed displacement). Default: `false`.
    pub fixed: Vec<bool>,
}

impl Particles {
    /// No disks yet, thickness `thickness_m` (m; use 1.0 for the paper's convention).
    pub fn new(thickness_m: f64) -> Self {
        Self {
            thickness_m,
            ..Self::default()
        }
    }

    /// The number of disks.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when there are no disks.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Appends a disk of radius `radius` (m) and density `density` (kg/m³) at rest at
    /// `position` (m); returns its index. Mass and inertia follow the out-of-plane convention.
    pub fn push_disk(&mut self, position: DVec2, radius: f64, density: f64) -> usize {
        let mass = density * std::f64::consts::PI * radius * radius * self.thickness_m;
        self.push_with_mass(position, radius, mass, 0.5 * mass * radius * radius)
    }

    /// Appends a body with explicit mass (kg) and inertia (kg·m²); returns its index.
    pub fn push_with_mass(
        &mut self,
        position: DVec2,
        radius: f64,
        mass: f64,
        inertia: f64,
    ) -> usize {
        self.position.push(position);
        self.velocity.push(DVec2::ZERO);
        self.angle.push(0.0);
        self.angular_velocity.push(0.0);
        self.radius.push(radius);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.material.push(0);
        self.added_mass.push(0.0);
        self.added_inertia.push(0.0);
        self.extra_force.push(DVec2::ZERO);
        self.extra_torque.push(0.0);
        self.fixed.push(false);
        self.len() - 1
    }

    /// Total kinetic energy, translational and rotational (J, per thickness b).
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .map(|i| {
                0.5 * self.mass[i] * self.velocity[i].length_squared()
                    + 0.5 * self.inertia[i] * self.angular_velocity[i].powi(2)
            })
            .sum()
    }

    /// Total linear momentum Σ m v (kg·m/s) of the non-fixed disks.
    pub fn momentum(&self) -> DVec2 {
        (0..self.len())
            .filter(|&i| !self.fixed[i])
            .map(|i| self.mass[i] * self.velocity[i])
            .sum()
    }

    /// Checks every array has the same length and every radius, mass and inertia is positive.
    pub fn validate(&self) -> Result<(), DemError> {
        if !(self.thickness_m > 0.0 && self.thickness_m.is_finite()) {
            return Err(DemError::NonPositive {
                what: "thickness b (m)",
                value: self.thickness_m,
                fix: "use 1.0 for the paper's per-metre convention",
            });
        }
        let n = self.len();
        let lens = [
            self.velocity.len(),
            self.angle.len(),
            self.angular_velocity.len(),
            self.radius.len(),
            self.mass.len(),
            self.inertia.len(),
            self.material.len(),
            self.added_mass.len(),
            self.added_inertia.len(),
            self.extra_force.len(),
            self.extra_torque.len(),
            self.fixed.len(),
        ];
        if lens.iter().any(|&l| l != n) {
            return Err(DemError::BadDomain {
                reason: format!(
                    "particle arrays have different lengths ({n} positions, others {lens:?}): add disks with Particles::push_disk"
                ),
            });
        }
        for i in 0..n {
            let checks = [
                ("radius (m)", self.radius[i]),
                ("mass (kg)", self.mass[i]),
                ("inertia (kg m^2)", self.inertia[i]),
            ];
            for (what, value) in checks {
                if !(value > 0.0 && value.is_finite()) {
                    return Err(DemError::BadParticle {
                        index: i,
                        what,
                        value,
                    });
                }
            }
            for (what, value) in [
                ("added mass (kg)", self.added_mass[i]),
                ("added inertia (kg m^2)", self.added_inertia[i]),
            ] {
                if !(value >= 0.0 && value.is_finite()) {
                    return Err(DemError::BadParticle {
                        index: i,
                        what,
                        value,
                    });
                }
            }
            let p = self.position[i];
            if !(p.is_finite()
                && self.velocity[i].is_finite()
                && self.angular_velocity[i].is_finite())
            {
                return Err(DemError::BadParticle {
                    index: i,
                    what: "position/velocity (finite)",
                    value: f64::NAN,
                });
            }
        }
        Ok(())
    }
}
