//! Grains and rigid disks on partially saturated cells (`[coupling] grains = "psm"`,
//! [`crate::SimulationBuilder::rigid_coupling`]; docs/model.md §2b).
//!
//! Each fluid step, after the sub-cycle, the disks of radius κR cover the lattice by their exact
//! areas, in place ([`crate::cover::DiskCover::cover_lattice`]), with the velocity U + ω × r of
//! the grain at each cell centre, and the collide-and-stream drives the covered fluid towards
//! it ([`ebullition_lbm::solids`]). What each (cell, grain) pair exchanged in that collision is
//! summed per grain over the rows of its chord, each grain in one fixed order, then the shared
//! cells' pairs in cell order (the same bits whatever the thread count), into the force
//! F_n = Σ m and the torque T_n = Σ r × m about the grain's centre (in the grain's own frame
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
use crate::cover::{DiskCover, LatticeDisk, for_runs, wrap_index};
use crate::divergence::SimulationError;
use crate::phases::fluid::LatticeLoad;
use crate::units::SceneUnits;
use ebullition_lbm::{Lattice, SolidWeighting};
use glam::DVec2;
use rayon::prelude::*;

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
        self.builder
            .cover_lattice(&self.disks, lattice, periodic, self.weighting)?;
        Ok(())
    }

    /// Sums what the last collision exchanged into each grain's loads (see the module docs),
    /// with the disks of [`SolidBodies::cover`].
    ///
    /// Each grain sums the cells it covers alone over its chord, row by row (in
    /// parallel over the grains, each grain's sum in one fixed order), then the pairs of the
    /// shared cells and those under link rules, in cell order: the same bits whatever the
    /// thread count.
    pub fn take_exchange(&mut self, lattice: &Lattice, periodic: [bool; 2]) {
        let (nx, ny) = (lattice.nx(), lattice.ny());
        let Some(cells) = lattice.solid_cells() else {
            self.loads.fill(LatticeLoad::default());
            return;
        };
        let disks = &self.disks;
        self.loads
            .par_iter_mut()
            .zip(self.internal_now.par_iter_mut())
            .enumerate()
            .for_each(|(k, (load, internal))| {
                *load = LatticeLoad::default();
                *internal = (DVec2::ZERO, 0.0);
                let d = &disks[k];
                let Some((j0, j1)) = d.rows() else {
                    return;
                };
                let [cx, cy] = d.centre;
                for j in j0..j1.min(j0 + ny as i64) {
                    let Some(jj) = wrap_index(j, ny as i64, periodic[1]) else {
                        continue;
                    };
                    // The row's columns the disk can reach, as the cover took them.
                    let (_, reach) = d.chord(j);
                    let i0 = (cx - reach).floor() as i64;
                    let i1 = ((cx + reach).ceil() as i64).min(i0 + nx as i64);
                    let ry = j as f64 + 0.5 - cy;
                    // The row's sums, with r = (rx, ry) and ry fixed along the row: Σ B,
                    // Σ B rx, Σ B rx², Σ m and Σ rx m_y; the loads follow from them.
                    let mut row = RowSums::default();
                    for_runs(i0, i1, nx, periodic[0], |i_start, col, len| {
                        let span = cells.row_span(jj, col, len);
                        let n = span.body.len();
                        let (w, mx, my) = (&span.weight[..n], &span.mx[..n], &span.my[..n]);
                        let rx0 = i_start as f64 + 0.5 - cx;
                        let tag = k as u32;
                        // In registers, not through the captured `row`.
                        let mut run = RowSums::default();
                        for t in 0..n {
                            if span.body[t] == tag {
                                run.add(rx0 + t as f64, w[t], mx[t], my[t]);
                            }
                        }
                        row.merge(&run);
                    });
                    row.apply(load, internal, d, ry);
                }
            });
        let extent = [nx as f64, ny as f64];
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
        for e in cells.shared() {
            let k = e.body as usize;
            let d = &self.disks[k];
            let (i, j) = (e.cell % nx, e.cell / nx);
            // The offset from the grain's centre.
            let r = DVec2::new(
                image(i as f64 + 0.5 - d.centre[0], periodic[0], half_x, extent[0]),
                image(j as f64 + 0.5 - d.centre[1], periodic[1], half_y, extent[1]),
            );
            let m = DVec2::from_array(e.momentum);
            add_pair(
                &mut self.loads[k],
                &mut self.internal_now[k],
                d,
                r,
                e.weight,
                m,
            );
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

/// The sums of one row of a grain's cells that [`RowSums::apply`] turns into its loads.
#[derive(Clone, Copy, Default)]
struct RowSums {
    /// Σ B, Σ B rx, Σ B rx².
    w: f64,
    wx: f64,
    wxx: f64,
    /// Σ m_x, Σ m_y, Σ rx m_y.
    mx: f64,
    my: f64,
    xmy: f64,
}

impl RowSums {
    /// A cell at offset `rx` (the row's ry apart) of weight `w` that gave the grain (mx, my).
    #[inline]
    fn add(&mut self, rx: f64, w: f64, mx: f64, my: f64) {
        let wx = w * rx;
        self.w += w;
        self.wx += wx;
        self.wxx += wx * rx;
        self.mx += mx;
        self.my += my;
        self.xmy += rx * my;
    }

    /// Adds the sums of another piece of the row.
    #[inline]
    fn merge(&mut self, o: &RowSums) {
        self.w += o.w;
        self.wx += o.wx;
        self.wxx += o.wxx;
        self.mx += o.mx;
        self.my += o.my;
        self.xmy += o.xmy;
    }

    /// Adds the row to the grain's load and covered momentum, as [`add_pair`] would cell by
    /// cell: with u_s = U + ω (−ry, rx), Σ (B u_s + m) = U Σ B + ω (−ry Σ B, Σ B rx) + Σ m,
    /// and the torques r × m = rx m_y − ry m_x summed the same way.
    fn apply(&self, load: &mut LatticeLoad, internal: &mut (DVec2, f64), d: &LatticeDisk, ry: f64) {
        let [ux, uy] = d.velocity;
        let spin = d.spin;
        let m = DVec2::new(self.mx, self.my);
        load.force += m;
        load.torque += self.xmy - ry * self.mx;
        // Σ (B u_s + m), and Σ r × (B u_s + m) = Σ rx c_y − ry Σ c_x.
        let cx = ux * self.w - spin * ry * self.w + self.mx;
        let cy = uy * self.w + spin * self.wx + self.my;
        internal.0 += DVec2::new(cx, cy);
        internal.1 += uy * self.wx + spin * self.wxx + self.xmy - ry * cx;
    }
}

/// Adds one (cell, grain) pair to the grain's load and to its covered fluid's momentum:
/// `r` the cell centre's offset from the grain's centre, `weight` the pair's B, `m` the
/// momentum the grain received from the cell (lattice units).
#[inline]
fn add_pair(
    load: &mut LatticeLoad,
    internal: &mut (DVec2, f64),
    d: &LatticeDisk,
    r: DVec2,
    weight: f64,
    m: DVec2,
) {
    load.force += m;
    load.torque += r.perp_dot(m);
    let u_s = DVec2::from_array(d.velocity) + d.spin * r.perp();
    let covered = weight * u_s + m;
    internal.0 += covered;
    internal.1 += r.perp_dot(covered);
}
