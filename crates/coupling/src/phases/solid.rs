//! Grains and rigid disks on partially saturated cells (`[coupling] grains = "psm"`,
//! [`crate::SimulationBuilder::rigid_coupling`]; docs/model.md §2b).
//!
//! Each fluid step, after the sub-cycle, the disks of radius κR cover the lattice by their exact
//! areas ([`crate::cover::disk_cover`]) with the velocity U + ω × r of the grain at each cell
//! centre, and the collide-and-stream drives the covered fluid towards it
//! ([`ebullition_lbm::solids`]). What each (cell, grain) pair exchanged in that collision is
//! summed per grain, serially in cell order (the same bits whatever the thread count), into
//! the force F_n = Σ m and the torque T_n = Σ r × m about the grain's centre (minimum image
//! across periodic edges). The grain holds F_n, T_n and the internal-fluid term over the next
//! fluid step's sub-cycle: the impulse the fluid lost in step n is what the grain gains in step
//! n + 1, exactly (no load filter).
//!
//! **The internal-fluid term.** The covered fluid is driven to the grain's motion, so F_n
//! carries its inertia: without a correction a disk released from rest starts at
//! (ρ_b − ρ_f) g/(ρ_b + 2ρ_f) instead of (ρ_b − ρ_f) g/(ρ_b + ρ_f). The grain gets back
//! ρ_f d/dt Σ B u h² b (and ρ_f d/dt Σ B r × u h² b), the rate of change of the momentum of the
//! fluid it covers, as a backward difference of the last two steps. The covered fluid's
//! velocity is u = u_s + m/(B ρ), from the exchanged momentum m = B ρ (u − u_s) of the pair;
//! ρ is taken as ρ_f there, an error of (ρ/ρ_f − 1) of the slip alone.

use crate::InternalFluidTerm;
use crate::cover::{DiskCover, LatticeDisk};
use crate::divergence::SimulationError;
use crate::phases::fluid::LatticeLoad;
use crate::units::SceneUnits;
use ebullition_lbm::{Lattice, SolidEntry, SolidWeighting};
use glam::DVec2;

/// The bodies on partially saturated cells: the cover of this step and the loads it gave. The
/// bodies are the grains (when the scene puts them there), then the rigid disks (when the
/// builder does), in that order; body tag = index in that order.
#[derive(Clone, Debug)]
pub struct SolidBodies {
    /// How many grains come first (all of them, or none).
    pub grains: usize,
    /// How many rigid disks follow (all of them, or none).
    pub rigid: usize,
    /// How a cell's solid fraction becomes its weight.
    pub weighting: SolidWeighting,
    /// Whether the grains get the internal-fluid term.
    pub internal_term: InternalFluidTerm,
    /// Σ B u and Σ B r × u over each grain's cells after the last collision (lattice units);
    /// `None` before the first.
    pub internal_previous: Option<Vec<(DVec2, f64)>>,
    /// The loads per grain from the last collision (lattice units, per lattice depth): the
    /// exchanged force and torque, and the internal-fluid term.
    pub loads: Vec<LatticeLoad>,
    /// The disks of this step (scratch).
    disks: Vec<LatticeDisk>,
    /// The cover of this step (scratch).
    entries: Vec<SolidEntry>,
    /// The cover's working memory.
    builder: DiskCover,
    /// Σ B u per grain of this step (scratch).
    internal_now: Vec<(DVec2, f64)>,
}

impl SolidBodies {
    /// The partially saturated cells of `grains` grains and `rigid` rigid disks.
    pub fn new(
        grains: usize,
        rigid: usize,
        weighting: SolidWeighting,
        internal_term: InternalFluidTerm,
    ) -> Self {
        let n = grains + rigid;
        SolidBodies {
            grains,
            rigid,
            weighting,
            internal_term,
            internal_previous: None,
            loads: vec![LatticeLoad::default(); n],
            disks: Vec::with_capacity(n),
            entries: Vec::new(),
            builder: DiskCover::default(),
            internal_now: vec![(DVec2::ZERO, 0.0); n],
        }
    }

    /// Sets the lattice's cover from the bodies as they are now: `disks` fills the (cleared)
    /// list of disks (lattice units), grains first, then rigid disks.
    pub fn cover(
        &mut self,
        lattice: &mut Lattice,
        disks: impl FnOnce(&mut Vec<LatticeDisk>),
        periodic: [bool; 2],
    ) -> Result<(), SimulationError> {
        self.disks.clear();
        disks(&mut self.disks);
        debug_assert_eq!(self.disks.len(), self.grains + self.rigid);
        self.builder.build(
            &self.disks,
            lattice.nx(),
            lattice.ny(),
            periodic,
            &mut self.entries,
        );
        lattice.set_solid_cover(self.weighting, &mut self.entries)?;
        Ok(())
    }

    /// Sums what the last collision exchanged into each grain's loads (see the module docs),
    /// with the disks of [`SolidBodies::cover`].
    pub fn take_exchange(&mut self, lattice: &Lattice, periodic: [bool; 2]) {
        let (nx, ny) = (lattice.nx(), lattice.ny());
        let extent = [nx as f64, ny as f64];
        for l in &mut self.loads {
            *l = LatticeLoad::default();
        }
        self.internal_now.fill((DVec2::ZERO, 0.0));
        let (half_x, half_y) = (0.5 * extent[0], 0.5 * extent[1]);
        // The minimum image of an offset along a periodic axis (grains are far smaller than
        // the lattice, so one wrap suffices).
        let image = |x: f64, periodic: bool, half: f64, length: f64| {
            if !periodic {
                x
            } else if x > half {
                x - length
            } else if x < -half {
                x + length
            } else {
                x
            }
        };
        for e in lattice.solid_exchange() {
            let k = e.body as usize;
            let d = &self.disks[k];
            let (i, j) = (e.cell % nx, e.cell / nx);
            // The offset from the grain's centre.
            let r = DVec2::new(
                image(i as f64 + 0.5 - d.centre[0], periodic[0], half_x, extent[0]),
                image(j as f64 + 0.5 - d.centre[1], periodic[1], half_y, extent[1]),
            );
            let m = DVec2::from_array(e.momentum);
            let load = &mut self.loads[k];
            load.force += m;
            load.torque += r.perp_dot(m);
            let u_s = DVec2::from_array(d.velocity) + d.spin * r.perp();
            let covered = e.weight * u_s + m;
            let (lin, ang) = &mut self.internal_now[k];
            *lin += covered;
            *ang += r.perp_dot(covered);
        }
        let previous = self.internal_previous.get_or_insert_with(|| {
            // The first step: no difference yet.
            self.internal_now.clone()
        });
        for (k, load) in self.loads.iter_mut().enumerate() {
            let ((lin, ang), (lin0, ang0)) = (self.internal_now[k], previous[k]);
            if self.internal_term == InternalFluidTerm::Included {
                // ρ_f = 1 on the lattice.
                load.internal_force = lin - lin0;
                load.internal_torque = ang - ang0;
            }
        }
        previous.clone_from(&self.internal_now);
    }

    /// The loads of bodies `range` into SI: `held` (the exchange plus the internal-fluid term),
    /// `exchange` (the exchange alone) and `internal` (the term alone), body k of the range at
    /// index k − range.start.
    pub fn loads_si(
        &self,
        range: std::ops::Range<usize>,
        units: &SceneUnits,
        held: &mut ebullition_dem::Loads,
        exchange: &mut ebullition_dem::Loads,
        mut internal: Option<&mut ebullition_dem::Loads>,
    ) {
        for (k, l) in self.loads[range].iter().enumerate() {
            held.force[k] = units.force_si(l.force + l.internal_force);
            held.torque[k] = units.torque_si(l.torque + l.internal_torque);
            exchange.force[k] = units.force_si(l.force);
            exchange.torque[k] = units.torque_si(l.torque);
            if let Some(i) = internal.as_deref_mut() {
                i.force[k] = units.force_si(l.internal_force);
                i.torque[k] = units.torque_si(l.internal_torque);
            }
        }
    }

    /// A grain of a particle set as a lattice disk of radius `kappa` R.
    pub fn grain_disk(
        p: &ebullition_dem::Particles,
        k: usize,
        kappa: f64,
        units: &SceneUnits,
    ) -> LatticeDisk {
        LatticeDisk {
            centre: units.position_lattice(p.position[k]).to_array(),
            radius: units.length_lattice(kappa * p.radius[k]),
            velocity: units.velocity_lattice(p.velocity[k]).to_array(),
            spin: units.rate_lattice(p.angular_velocity[k]),
        }
    }

    /// A rigid disk as a lattice disk of radius κR.
    pub fn rigid_disk(d: &crate::RigidDisk, units: &SceneUnits) -> LatticeDisk {
        LatticeDisk {
            centre: units.position_lattice(d.centre).to_array(),
            radius: units.length_lattice(d.kappa * d.radius),
            velocity: units.velocity_lattice(d.velocity).to_array(),
            spin: units.rate_lattice(d.angular_velocity),
        }
    }
}
