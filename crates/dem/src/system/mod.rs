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
//! [`memory_bound_bytes`] bounds the heap a system holds, and [`candidate_pairs_bound`] the
//! number of its Verlet pairs.

use crate::bond::{Bond, Breakage};
use crate::contact::linear_spring_dashpot::{PairLoad, Prepared};
use crate::error::DemError;
use crate::neighbour::CellList;
use crate::particles::Particles;
use crate::wall::Wall;
use glam::DVec2;
use std::mem::size_of;

mod bonds;
mod config;
mod contacts;
mod critical;
mod integrator;
mod state;
mod verlet;

pub use config::{BondCreation, DemConfig, Domain, TimeStep};
pub use critical::{CriticalStep, critical_step};
pub use state::{DemState, PairEntry, WallEntry};

use bonds::Bonds;
use integrator::{ExternalLoads, IntegratorState};
use verlet::{GRAIN, PairSlot, Periodic, RebuildChunk, VerletList, WallSlot};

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

/// An upper bound of the Verlet list's candidate pairs (i < j) of `particles` non-overlapping
/// disks with radii in [`r_min`, `r_max`] (m) and the skin `skin_fraction` × `r_max` (as
/// [`DemConfig::skin_fraction`]), bonds not included: **add the number of bonds** for a bonded
/// system (a bonded pair is always a candidate, however far apart).
///
/// A pair is a candidate when its centres are closer than ρ = 2 r_max + skin. Shrink every
/// disk to radius r_min (they still do not overlap): those centred within ρ of a disk lie
/// inside the circle of radius ρ + r_min around it, and the density of a packing of equal
/// disks in the plane is at most π/√12 (Thue, Fejes Tóth: the 2D packing density bound), so
/// at most K = ⌊(π/√12)((ρ + r_min)/r_min)²⌋ − 1 centres besides its own are that close.
/// Each pair is counted from both ends, hence ⌊n K / 2⌋, and never more than all
/// n(n − 1)/2 pairs (also the answer when the radii or the skin are not valid: positive,
/// r_min ≤ r_max, finite). The small overlaps of a real packing (≪ r_min) change this little.
pub fn candidate_pairs_bound(
    particles: usize,
    r_min: f64,
    r_max: f64,
    skin_fraction: f64,
) -> usize {
    let n = particles;
    let all = if n.is_multiple_of(2) {
        (n / 2).saturating_mul(n.saturating_sub(1))
    } else {
        n.saturating_mul((n - 1) / 2)
    };
    if !(r_min > 0.0
        && r_max >= r_min
        && r_max.is_finite()
        && skin_fraction >= 0.0
        && skin_fraction.is_finite())
    {
        return all;
    }
    let rho = 2.0 * r_max + skin_fraction * r_max;
    let ratio = (rho + r_min) / r_min;
    let density = std::f64::consts::PI / 12f64.sqrt();
    let k = (density * ratio * ratio).floor() - 1.0;
    if k.is_nan() || k >= usize::MAX as f64 {
        return all;
    }
    let k = k.max(0.0) as usize;
    let pairs = if n.is_multiple_of(2) {
        (n / 2).saturating_mul(k)
    } else {
        n.saturating_mul(k) / 2
    };
    pairs.min(all)
}

/// An upper bound of the heap bytes a [`Dem`] holds at its peak, in [`Dem::new`] and in every
/// [`Dem::step`] (or [`Dem::advance`]) after, for `particles` particles, at most `pairs`
/// Verlet candidate pairs (i < j, bonded ones included; [`Dem::candidate_pairs`] over the run,
/// or [`candidate_pairs_bound`] plus the bonds in advance), `bonds` bonds (the pairs found by
/// [`BondCreation::GapTolerance`] or the length of [`BondCreation::Explicit`]'s list) and
/// `walls` walls. `None` when the bound overflows `usize`.
///
/// Counted, with [`size_of`] of each element: the particles' arrays and the walls moved in
/// (at their length: build them exactly, e.g. by cloning, or add their spare capacity), the
/// integrator's arrays, the two load arrays, the bonds with their slots, rotational
/// stiffnesses and the breakage record (allocated for every bond, as each breaks at most
/// once), and the Verlet list: reference positions, start arrays, pairs, pair loads, reverse
/// index, wall candidates (at most `particles` × `walls`), the cell list (at most
/// [`CellList::max_cells`] cells) and the rebuild's temporaries. The system allocates these
/// at their exact length; the only vectors that grow by `push` are the rebuild's candidate
/// chunks, counted at 3 × their length (a doubled buffer next to the old one while it
/// grows), and every vector is counted at 4 elements more than its length (the smallest
/// allocation of a growing vector). Time is split into phases — the bond search, then
/// construction and stepping, whose peak is a rebuild of the Verlet list or the index that
/// follows it — and the largest phase is the bound. Not counted: the caller's inputs that
/// the system does not keep (the explicit bond list, whose clone is counted) and the rayon
/// thread pool's own allocations (made once, when it starts).
pub fn memory_bound_bytes(
    particles: usize,
    pairs: usize,
    bonds: usize,
    walls: usize,
) -> Option<usize> {
    let n = particles;
    // Bytes of a vector of `len` elements of `size` bytes, with the smallest allocation's
    // slack (4 elements).
    let v = |len: usize, size: usize| len.checked_add(4)?.checked_mul(size);
    let sum = |parts: &[Option<usize>]| {
        parts
            .iter()
            .try_fold(0usize, |acc, &part| acc.checked_add(part?))
    };
    let (v2, f, u) = (size_of::<DVec2>(), size_of::<f64>(), size_of::<u32>());
    let n1 = n.checked_add(1)?;
    let wall_slots = n.checked_mul(walls)?;
    let chunks = n.div_ceil(GRAIN);
    // Held throughout: the particles' arrays (3 vectors, 8 scalars, the material tag and the
    // fixed flag), the walls, and the bonds with their slots, stiffnesses and breakages.
    let particles_bytes = sum(&[
        v(n, v2)?.checked_mul(3),
        v(n, f)?.checked_mul(8),
        v(n, size_of::<u16>()),
        v(n, size_of::<bool>()),
    ]);
    let bonds_bytes = sum(&[
        v(bonds, size_of::<Bond>()),
        v(bonds, u),
        v(bonds, f),
        v(bonds, size_of::<Breakage>()),
    ]);
    let held = sum(&[particles_bytes, v(walls, size_of::<Wall>()), bonds_bytes])?;
    // A cell list for n particles: starts, cursor, each particle's cell and the sorted items.
    let cells = CellList::max_cells(n);
    let cell_list = sum(&[
        v(cells.checked_add(1)?, u),
        v(cells, u),
        v(n, u)?.checked_mul(2),
    ]);
    // Phase 1, the bond search: its cell list and the bond pairs (i, j).
    let search = sum(&[Some(held), cell_list, v(bonds, size_of::<(usize, usize)>())])?;
    // Phase 2, from construction on: the integrator (3 vectors and 5 scalars a particle), the
    // scratch and included loads (a vector and a scalar each), the reference positions, the
    // three start arrays and the cell list.
    let base = sum(&[
        Some(held),
        v(n, v2)?.checked_mul(3),
        v(n, f)?.checked_mul(5),
        v(n, v2 + f)?.checked_mul(2),
        v(n, v2),
        v(n1, u)?.checked_mul(3),
        cell_list,
    ])?;
    let list = sum(&[
        v(pairs, size_of::<PairSlot>()),
        v(wall_slots, size_of::<WallSlot>()),
    ])?;
    // A rebuild holds the old list throughout (its old starts are the base's); then either
    // its first pass (the bonds' starts, the chunks with candidates still growing) or its
    // second (the new starts and the new list, next to the chunks at their final capacity and
    // each chunk's share of the new list).
    let chunk_list = v(chunks, size_of::<RebuildChunk>());
    let chunk_counts = v(n, u)?
        .checked_add(chunks.checked_mul(4 * u)?)?
        .checked_mul(2);
    let grown = |len: usize, factor: usize, size: usize| {
        len.checked_mul(factor)?
            .checked_add(chunks.checked_mul(4)?)?
            .checked_mul(size)
    };
    let first_pass = sum(&[
        v(n1, u),
        chunk_list,
        chunk_counts,
        grown(pairs, 3, size_of::<(u32, u32)>()),
        grown(wall_slots, 3, u),
    ]);
    let second_pass = sum(&[
        v(n1, u)?.checked_mul(2),
        chunk_list,
        chunk_counts,
        grown(pairs, 2, size_of::<(u32, u32)>()),
        grown(wall_slots, 2, u),
        Some(list),
        v(chunks, size_of::<&mut [PairSlot]>())?.checked_mul(2),
    ]);
    let rebuild = list.checked_add(first_pass?.max(second_pass?))?;
    // After a rebuild: the list, the pair loads, the reverse index and its cursor.
    let indexed = sum(&[
        Some(list),
        v(pairs, size_of::<PairLoad>()),
        v(pairs, u),
        v(n, u),
    ])?;
    let stepping = base.checked_add(rebuild.max(indexed))?;
    Some(search.max(stepping))
}

#[cfg(test)]
mod tests {
    use super::{candidate_pairs_bound, memory_bound_bytes};

    #[test]
    fn the_bounds_saturate_instead_of_overflowing() {
        assert_eq!(memory_bound_bytes(usize::MAX, 0, 0, 0), None);
        assert_eq!(memory_bound_bytes(1000, usize::MAX / 8, 0, 0), None);
        assert_eq!(memory_bound_bytes(1 << 40, 0, 0, 1 << 40), None);
        assert!(memory_bound_bytes(0, 0, 0, 0).is_some());
        // All pairs, when the radii give no better bound.
        assert_eq!(candidate_pairs_bound(5, 0.0, 1.0, 0.2), 10);
        assert_eq!(candidate_pairs_bound(5, f64::NAN, 1.0, 0.2), 10);
        assert_eq!(
            candidate_pairs_bound(usize::MAX, 1e-300, 1.0, 0.2),
            usize::MAX
        );
        // Equal disks, skin 0.2 R: ρ = 2.2 R, K = ⌊0.9069 · 3.2²⌋ − 1 = 8 partners, 4 pairs each.
        assert_eq!(candidate_pairs_bound(1000, 1.0, 1.0, 0.2), 4000);
    }
}
