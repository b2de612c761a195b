//! What the immersed boundary needs of a body, and what it gives back.
//!
//! [`BoundaryBody`] is the seam: grains (`dem`) and bubbles (`bubble`) implement it through
//! adapters in `coupling`, and [`RigidCircle`] is the plain implementation this crate tests with.
//! The immersed boundary itself only sees [`BodyKinematics`] (plain data, gathered once per step
//! in a fixed body order) and hands back one [`HydroLoad`] per body.

use glam::DVec2;

/// The state of a body's surface as the immersed boundary sees it (lattice units).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct BodyKinematics {
    /// Centre X_c.
    pub centre: DVec2,
    /// Radius of the circle the markers sit on (κR for a grain, R for a bubble).
    pub radius: f64,
    /// Translational velocity U.
    pub velocity: DVec2,
    /// Angular velocity ω (counter-clockwise positive).
    pub angular_velocity: f64,
    /// Growth rate Ṙ of the marker radius.
    pub growth_rate: f64,
}

/// The hydrodynamic load the fluid puts on a body over one fluid step (lattice units, per
/// thickness b as configured).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HydroLoad {
    /// Force F_body = −Σ_passes Σ_k 2 ρ_k δU_k Δs_k b / Δt.
    pub force: DVec2,
    /// Torque T_body = −Σ (X_k − X_c) × (2 ρ_k δU_k Δs_k b / Δt).
    pub torque: f64,
}

/// A body with a circular immersed boundary: what it gives (centre, radius, velocity, angular
/// velocity, growth rate) and what it gets back (hydrodynamic force and torque).
pub trait BoundaryBody {
    /// Centre (lattice units).
    fn centre(&self) -> DVec2;
    /// Radius of the immersed boundary (lattice units): κR for a grain, R for a bubble.
    fn boundary_radius(&self) -> f64;
    /// Translational velocity (lattice units).
    fn velocity(&self) -> DVec2;
    /// Angular velocity (radians per lattice time step).
    fn angular_velocity(&self) -> f64;
    /// Rate of change of the boundary radius (lattice units per step); 0 for a rigid grain.
    fn growth_rate(&self) -> f64 {
        0.0
    }
    /// Receives the hydrodynamic load of the last fluid step.
    fn set_hydro_load(&mut self, load: HydroLoad);

    /// The kinematics gathered into plain data.
    fn kinematics(&self) -> BodyKinematics {
        BodyKinematics {
            centre: self.centre(),
            radius: self.boundary_radius(),
            velocity: self.velocity(),
            angular_velocity: self.angular_velocity(),
            growth_rate: self.growth_rate(),
        }
    }
}

/// A rigid circle: contact radius R, immersed boundary at κR (the paper's hydraulic-radius fix
/// for 2D pores that touching disks would seal; κ = 1 for a bubble).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidCircle {
    /// Centre (lattice units).
    pub centre: DVec2,
    /// Contact radius R (lattice units).
    pub radius: f64,
    /// Hydraulic radius factor κ ∈ (0, 1]: the markers sit at κR.
    pub kappa: f64,
    /// Velocity (lattice units).
    pub velocity: DVec2,
    /// Angular velocity (radians per step).
    pub angular_velocity: f64,
    /// Growth rate Ṙ of the contact radius (lattice units per step).
    pub growth_rate: f64,
    /// The last hydrodynamic load received.
    pub load: HydroLoad,
}

impl RigidCircle {
    /// A circle at rest with κ = 1.
    pub fn new(centre: DVec2, radius: f64) -> Self {
        RigidCircle {
            centre,
            radius,
            kappa: 1.0,
            velocity: DVec2::ZERO,
            angular_velocity: 0.0,
            growth_rate: 0.0,
            load: HydroLoad::default(),
        }
    }
}

impl BoundaryBody for RigidCircle {
    fn centre(&self) -> DVec2 {
        self.centre
    }
    fn boundary_radius(&self) -> f64 {
        self.kappa * self.radius
    }
    fn velocity(&self) -> DVec2 {
        self.velocity
    }
    fn angular_velocity(&self) -> f64 {
        self.angular_velocity
    }
    fn growth_rate(&self) -> f64 {
        self.kappa * self.growth_rate
    }
    fn set_hydro_load(&mut self, load: HydroLoad) {
        self.load = load;
    }
}
