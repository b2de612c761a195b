//! Rigid disks in lattice units, advanced by the body equation of docs/model.md §2 with the
//! virtual-mass scheme of Schwarz, Kempe & Fröhlich (2015):
//!
//! (m + m_V)(U^{n+1} − U^n) = F_hydro + F_internal + (ρ_b − ρ_f) V g + F_extra + m_V a_ex,
//! (I + I_V)(ω^{n+1} − ω^n) = T_hydro + T_internal + m_V-analogue,
//! X^{n+1} = X^n + (U^n + U^{n+1})/2,
//!
//! with m = ρ_b V, V = π R² b (contact radius R), I = m R²/2, m_V = C_V ρ_f V, I_V = m_V R²/2,
//! a_ex the extrapolated acceleration, Δt = 1.

use super::{BodySet, FluidLoad};
use crate::CouplingError;
use ebullition_ibm::{AccelerationHistory, BodyKinematics, MarkerSpacing, VirtualMass};
use glam::DVec2;

/// How a disk moves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Free: Newton's second law with the loads.
    Free,
    /// Prescribed velocity and angular velocity (a fixed cylinder: both zero); the loads are
    /// recorded, not applied.
    Prescribed {
        /// Velocity, lattice units.
        velocity: DVec2,
        /// Angular velocity, radians per step.
        angular_velocity: f64,
    },
}

/// One rigid disk (lattice units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidDisk {
    /// Centre.
    pub centre: DVec2,
    /// Velocity.
    pub velocity: DVec2,
    /// Angle (radians).
    pub angle: f64,
    /// Angular velocity (radians per step).
    pub angular_velocity: f64,
    /// Contact radius R.
    pub radius: f64,
    /// Hydraulic radius factor κ: the markers sit at κR.
    pub kappa: f64,
    /// Body density ρ_b (lattice units; the fluid's is ρ_f).
    pub density: f64,
    /// How it moves.
    pub motion: Motion,
    /// Markers.
    pub markers: MarkerSpacing,
    /// A constant extra force (contacts, drives), lattice units.
    pub extra_force: DVec2,
    /// The last fluid load received.
    pub last_load: FluidLoad,
    previous_load: Option<FluidLoad>,
    history: AccelerationHistory,
}

impl RigidDisk {
    /// A free disk at rest, κ = 1, one marker per lattice spacing.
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
            markers: MarkerSpacing::default(),
            extra_force: DVec2::ZERO,
            last_load: FluidLoad::default(),
            previous_load: None,
            history: AccelerationHistory::new(),
        }
    }

    /// The same disk with a prescribed motion.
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

    /// The total hydrodynamic force of the last step (markers + internal fluid).
    pub fn hydro_force(&self) -> DVec2 {
        self.last_load.hydro.force + self.last_load.internal_force
    }
}

/// A set of rigid disks sharing the fluid density, gravity, thickness and virtual mass.
#[derive(Clone, Debug)]
pub struct RigidDisks {
    /// The disks.
    pub disks: Vec<RigidDisk>,
    /// Fluid density ρ_f (lattice units). Default 1.
    pub rho_fluid: f64,
    /// Gravity g (lattice units); bodies get (ρ_b − ρ_f) V g, the fluid none.
    pub gravity: DVec2,
    /// Thickness b (lattice units), the same as the IBM's.
    pub thickness_lattice: f64,
    /// Virtual-mass settings (C_V = 0 turns it off).
    pub virtual_mass: VirtualMass,
    /// How the loads of successive fluid steps are combined. Default: `TwoStepMean`.
    pub load_filter: LoadFilter,
}

/// How a body combines the fluid loads of successive steps.
///
/// The direct forcing targets the half-step velocity u = u* + F/(2ρ), so the fluid momentum at
/// the markers overshoots by the correction and the next step takes it back: the load carries a
/// mode that alternates sign from step to step (factor −1 per step with an exact correction,
/// 1 − 2κ with passes that remove a fraction κ). A fixed or prescribed body does not care; a
/// free light body answers it and the coupling diverges. The mean of the last two loads removes
/// that mode exactly, keeps a steady load exact, and keeps the impulse given to the body equal
/// to that given to the fluid up to half of one step's load (no drift).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LoadFilter {
    /// Each step's load as it comes.
    None,
    /// The mean of this step's and the previous step's load.
    #[default]
    TwoStepMean,
}

impl RigidDisks {
    /// Disks in a fluid of density 1, no gravity, b = 1, the default virtual mass (C_V = 1).
    pub fn new(disks: Vec<RigidDisk>) -> Self {
        RigidDisks {
            disks,
            rho_fluid: 1.0,
            gravity: DVec2::ZERO,
            thickness_lattice: 1.0,
            virtual_mass: VirtualMass::default(),
            load_filter: LoadFilter::default(),
        }
    }

    /// Volume V = π R² b of disk `d`.
    pub fn volume(&self, d: &RigidDisk) -> f64 {
        std::f64::consts::PI * d.radius * d.radius * self.thickness_lattice
    }
}

impl BodySet for RigidDisks {
    fn len(&self) -> usize {
        self.disks.len()
    }

    fn gather(&self, out: &mut Vec<BodyKinematics>) {
        out.extend(self.disks.iter().map(|d| BodyKinematics {
            centre: d.centre,
            radius: d.kappa * d.radius,
            velocity: d.velocity,
            angular_velocity: d.angular_velocity,
            growth_rate: 0.0,
        }));
    }

    fn marker_spacing(&self, index: usize) -> MarkerSpacing {
        self.disks[index].markers
    }

    fn advance(&mut self, loads: &[FluidLoad], step: u64) -> Result<(), CouplingError> {
        let (rho_f, g, vm) = (self.rho_fluid, self.gravity, self.virtual_mass);
        let b = self.thickness_lattice;
        let filter = self.load_filter;
        for (index, (d, now)) in self.disks.iter_mut().zip(loads).enumerate() {
            d.last_load = *now;
            let load = match (filter, d.previous_load) {
                (LoadFilter::TwoStepMean, Some(p)) => FluidLoad {
                    hydro: ebullition_ibm::HydroLoad {
                        force: 0.5 * (now.hydro.force + p.hydro.force),
                        torque: 0.5 * (now.hydro.torque + p.hydro.torque),
                    },
                    internal_force: 0.5 * (now.internal_force + p.internal_force),
                    internal_torque: 0.5 * (now.internal_torque + p.internal_torque),
                },
                _ => *now,
            };
            d.previous_load = Some(*now);
            let u0 = d.velocity;
            match d.motion {
                Motion::Prescribed {
                    velocity,
                    angular_velocity,
                } => {
                    d.velocity = velocity;
                    d.angular_velocity = angular_velocity;
                }
                Motion::Free => {
                    let v = std::f64::consts::PI * d.radius * d.radius * b;
                    let m = d.density * v;
                    let inertia = 0.5 * m * d.radius * d.radius;
                    let m_v = vm.added_mass(rho_f, v);
                    let i_v = vm.added_inertia(rho_f, v, d.radius);
                    let (f_v, t_v) = vm.explicit_load(&d.history, rho_f, v, d.radius);
                    let force = load.hydro.force
                        + load.internal_force
                        + (d.density - rho_f) * v * g
                        + d.extra_force
                        + f_v;
                    let torque = load.hydro.torque + load.internal_torque + t_v;
                    let a = force / (m + m_v);
                    let alpha = torque / (inertia + i_v);
                    d.velocity += a;
                    d.angular_velocity += alpha;
                    d.history.record(a, alpha);
                }
            }
            let speed = d.velocity.length();
            if !speed.is_finite() || speed > 0.5 {
                return Err(CouplingError::BodyUnstable {
                    body: index,
                    step,
                    speed,
                });
            }
            d.centre += 0.5 * (u0 + d.velocity);
            d.angle += d.angular_velocity;
        }
        Ok(())
    }
}
