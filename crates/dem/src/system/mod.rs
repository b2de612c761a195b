//! The DEM system: configuration, construction checks, the critical step and the integrator.
//!
//! [`Dem`] holds the particles, the walls, the bonds, the contact state and the integrator;
//! build it with [`Dem::new`], which checks everything, then call [`Dem::step`] or
//! [`Dem::advance`]. Where the parts live (each file documents its part):
//!
//! - `config`: [`Domain`], [`TimeStep`], [`DemConfig`], [`BondCreation`] and the checks of the
//!   settings;
//! - `critical`: the critical step, [`critical_step`] and [`CriticalStep`] (Δt_crit = 2/ω_max
//!   over the contacts and bonds that can form, docs/model.md §3);
//! - `integrator`: velocity Verlet with predicted velocities for the dashpots, and the
//!   sub-cycling of [`Dem::advance`];
//! - `verlet`: the Verlet list, its rebuilds, and the canonical pair order that makes every
//!   force bit-for-bit independent of the number of threads;
//! - `contacts`: the pair and wall forces over the list, and the contact measures;
//! - `bonds`: bond creation ([`BondCreation`]) and the bond forces and breakage;
//! - `state`: [`DemState`], the dynamic state for checkpoints.
//!
//! - `bounds`: [`memory_bound_bytes`] bounds the heap a system holds, [`candidate_pairs_bound`]
//!   the number of its Verlet pairs and [`bonded_pairs_bound`] that of the bonds a gap tolerance
//!   creates.

use crate::bond::{Bond, Breakage};
use crate::contact::linear_spring_dashpot::Prepared;
use crate::error::DemError;
use crate::particles::Particles;
use crate::wall::Wall;
use glam::DVec2;

mod bonds;
mod bounds;
mod config;
mod contacts;
mod critical;
mod integrator;
mod state;
mod verlet;

pub use bounds::{bonded_pairs_bound, candidate_pairs_bound, memory_bound_bytes};
pub use config::{BondCreation, DemConfig, Domain, TimeStep};
pub use critical::{CriticalStep, critical_step};
pub use state::{DemState, PairEntry, WallEntry};

use bonds::Bonds;
use integrator::{ExternalLoads, IntegratorState};
use verlet::{Periodic, VerletList};

/// A DEM system: particles, walls, bonds, contact state, and the integrator.
///
/// Build with [`Dem::new`] (which checks everything), then call [`Dem::step`] or
/// [`Dem::advance`].
#[derive(Clone, Debug)]
pub struct Dem {
    /// The configuration and what is fixed at construction.
    settings: Settings,
    /// The particles.
    particles: Particles,
    /// The clock, the stored forces and the predicted velocities.
    integ: IntegratorState,
    /// The Verlet list with the contacts' history.
    verlet: VerletList,
    /// The bonds and their breakages.
    bonds: Bonds,
    /// The force sources' loads.
    loads: ExternalLoads,
}

/// The configuration and what construction derives from it.
#[derive(Clone, Debug)]
struct Settings {
    /// The configuration (its global damping may change, see
    /// [`Dem::set_global_damping_per_s`]).
    config: DemConfig,
    /// The contact law's coefficients.
    prepared: Prepared,
    /// The walls.
    walls: Vec<Wall>,
    /// The critical step.
    critical: CriticalStep,
    /// The time step Δt (s).
    dt: f64,
    /// The domain's periodic axes.
    periodic: Periodic,
    /// The Verlet skin (m).
    skin: f64,
}

/// The largest radius, the Verlet skin and the interaction range (m): 2 R_max + skin.
fn neighbour_range(config: &DemConfig, particles: &Particles) -> (f64, f64, f64) {
    let r_max = particles.radius.iter().copied().fold(0.0, f64::max);
    let skin = config.skin_fraction * r_max.max(f64::MIN_POSITIVE);
    let range = 2.0 * r_max + skin;
    (r_max, skin, range)
}

impl Dem {
    /// Builds and checks a system: parameters, particles (positive radius, mass, inertia;
    /// inside the domain; no initial overlap beyond the tolerance), bonds, and the time step.
    pub fn new(
        config: DemConfig,
        particles: Particles,
        walls: Vec<Wall>,
        bonds: BondCreation,
    ) -> Result<Self, DemError> {
        config::check(&config, &particles)?;
        let (r_max, skin, range) = neighbour_range(&config, &particles);
        let periodic = Periodic::new(&config.domain, range)?;
        let bonds = Bonds::create(&bonds, &config, &particles, periodic, r_max)?;
        let critical = critical_step(
            &particles,
            &config.contact,
            !walls.is_empty(),
            config.bond.as_ref(),
            &bonds.list,
        );
        let dt = critical::choose(config.time_step, &critical)?;
        let n = particles.len();
        let mut dem = Dem {
            verlet: VerletList::new(&config.domain, range, periodic, n),
            settings: Settings {
                prepared: Prepared::new(&config.contact),
                config,
                walls,
                critical,
                dt,
                periodic,
                skin,
            },
            integ: IntegratorState::new(&particles),
            bonds,
            loads: ExternalLoads::new(n),
            particles,
        };
        dem.start()?;
        Ok(dem)
    }

    /// Brings a newly assembled system to t = 0: inverse masses, the Verlet list, the check of
    /// the initial overlaps, and the forces at t = 0 (no history increment) for the first kick.
    fn start(&mut self) -> Result<(), DemError> {
        self.fill_kin_at_rest();
        self.refresh_inverse_masses();
        self.rebuild();
        self.check_initial_overlaps()?;
        self.compute_internal(0.0);
        self.gather_and_kick(0.0, false);
        Ok(())
    }

    /// The time step Δt (s).
    pub fn dt_s(&self) -> f64 {
        self.settings.dt
    }

    /// The critical step and its limiting mode.
    pub fn critical_step(&self) -> CriticalStep {
        self.settings.critical
    }

    /// The simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.integ.time
    }

    /// The number of steps (sub-steps) taken.
    pub fn steps(&self) -> u64 {
        self.integ.steps
    }

    /// How often the Verlet list was rebuilt.
    pub fn rebuilds(&self) -> u64 {
        self.verlet.rebuilds
    }

    /// The Verlet list's candidate pairs (i < j, bonded pairs included) now: the largest
    /// value over a run is the `pairs` of [`memory_bound_bytes`]; [`candidate_pairs_bound`]
    /// bounds it in advance.
    pub fn candidate_pairs(&self) -> usize {
        self.verlet.nb.len()
    }

    /// Changes the global damping rate (1/s, ≥ 0), e.g. to settle a bed and then measure.
    pub fn set_global_damping_per_s(&mut self, rate: f64) -> Result<(), DemError> {
        config::check_global_damping(rate)?;
        self.settings.config.global_damping_per_s = rate;
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &DemConfig {
        &self.settings.config
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The particles, mutably: velocities, extra forces, added masses and fixed flags may be
    /// changed between steps (positions too: the neighbour list notices). Do not add or remove
    /// particles (build a new system), and do not lower masses below what the time step was
    /// chosen for.
    pub fn particles_mut(&mut self) -> &mut Particles {
        self.integ.dirty = true;
        &mut self.particles
    }

    /// Sets every particle's added mass (kg) and added moment of inertia (kg·m²) — e.g. an
    /// implicit added mass from a fluid that changes every fluid step — without what
    /// [`Dem::particles_mut`] implies (a neighbour rebuild and fresh forces): only the inverse
    /// masses change; positions, velocities, contact history and stored forces are kept. The
    /// critical step only grows with the mass, so a step chosen without the added mass stays
    /// stable. Fails, changing nothing, on a negative or non-finite value.
    ///
    /// # Panics
    /// If a slice does not have one entry per particle (a programming error).
    pub fn set_added_masses(&mut self, mass: &[f64], inertia: &[f64]) -> Result<(), DemError> {
        let n = self.particles.len();
        assert!(
            mass.len() == n && inertia.len() == n,
            "set_added_masses: {n} particles, {} masses, {} inertias",
            mass.len(),
            inertia.len()
        );
        for (what, v) in mass
            .iter()
            .map(|&m| ("added mass (kg)", m))
            .chain(inertia.iter().map(|&i| ("added inertia (kg m^2)", i)))
        {
            if !(v.is_finite() && v >= 0.0) {
                return Err(DemError::OutOfRange {
                    what,
                    value: v,
                    lo: 0.0,
                    hi: f64::INFINITY,
                    fix: "an added mass is the fluid's share of a body's inertia: finite and not negative",
                });
            }
        }
        self.particles.added_mass.copy_from_slice(mass);
        self.particles.added_inertia.copy_from_slice(inertia);
        for i in 0..n {
            if !self.particles.fixed[i] {
                self.integ.inv_mass[i] = 1.0 / (self.particles.mass[i] + mass[i]);
                self.integ.inv_inertia[i] = 1.0 / (self.particles.inertia[i] + inertia[i]);
            }
        }
        Ok(())
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.settings.walls
    }

    /// The bonds (broken ones included, flagged).
    pub fn bonds(&self) -> &[Bond] {
        &self.bonds.list
    }

    /// Every bond breakage so far, in order.
    pub fn breakages(&self) -> &[Breakage] {
        &self.bonds.breakages
    }

    /// Total force on each particle at the current time (N), all contributions included.
    pub fn forces(&self) -> &[DVec2] {
        &self.integ.force
    }

    /// Total torque on each particle at the current time (N·m).
    pub fn torques(&self) -> &[f64] {
        &self.integ.torque
    }
}
