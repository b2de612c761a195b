//! Read-outs of a [`Simulation`] for the outputs, in SI units ([`records`]: the record types),
//! and a hash of the whole state for determinism tests (`hash`).

mod hash;
pub mod records;

pub use records::*;

use crate::simulation::Simulation;
use glam::DVec2;

impl Simulation {
    /// The phases this simulation has, and their sizes.
    pub fn composition(&self) -> Composition {
        Composition {
            lattice: self.fluid().map(|f| (f.lattice.nx(), f.lattice.ny())),
            grains: self.grains().map_or(0, |g| g.dem.particles().len()),
            bonds: self.grains().map_or(0, |g| g.dem.bonds().len()),
            bubbles: self.bubbles().map_or(0, |b| b.bubbles.len()),
            rigid_disks: self.rigid.as_ref().map_or(0, |r| r.disks.len()),
        }
    }

    /// Every rigid disk, in the order they were added.
    pub fn rigid_disk_records(&self) -> Vec<RigidDiskRecord> {
        let Some(r) = &self.rigid else {
            return Vec::new();
        };
        let (m, i) = &r.now;
        r.disks
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let f = m.force[k] + i.force[k];
                RigidDiskRecord {
                    x: d.centre.x,
                    y: d.centre.y,
                    vx: d.velocity.x,
                    vy: d.velocity.y,
                    angular_velocity: d.angular_velocity,
                    fx_hydro: f.x,
                    fy_hydro: f.y,
                    fx_markers: m.force[k].x,
                    fy_markers: m.force[k].y,
                    torque_hydro: m.torque[k] + i.torque[k],
                    implicit_added_mass: crate::phases::sub_cycle_added_mass(&r.response_mass[k]).0,
                }
            })
            .collect()
    }

    /// The immersed boundary of every body (markers, stencils, the last step's loads), for
    /// analyses of the forcing; `None` without immersed bodies.
    pub fn immersed_boundary(&self) -> Option<&ebullition_ibm::ImmersedBoundary> {
        self.fluid()?.immersed.as_ref().map(|im| &im.ibm)
    }

    /// What the immersed boundary's forcing did in the last step (passes, the slip left, the
    /// conjugate-gradient iterations); `None` without immersed bodies.
    pub fn forcing_report(&self) -> Option<ebullition_ibm::ForcingReport> {
        self.fluid()?.immersed.as_ref().map(|im| im.report)
    }

    /// What building the bubbles warned about (a bubble denser than the fluid).
    pub fn bubble_warnings(&self) -> &[ebullition_bubble::BubbleWarning] {
        self.bubbles().map_or(&[], |b| &b.warnings)
    }

    /// How many bonds have broken since the start (cheap: no records are built).
    pub fn breakage_count(&self) -> usize {
        self.grains().map_or(0, |g| g.dem.breakages().len())
    }

    /// Every bubble, in scene order.
    pub fn bubble_records(&self) -> Vec<BubbleRecord> {
        let Some(b) = self.bubbles() else {
            return Vec::new();
        };
        let bb = &b.bubbles;
        (0..bb.len())
            .map(|i| {
                let (x, v) = (bb.positions()[i], bb.velocities()[i]);
                let f = b.held.force[i] + b.implicit_load.force[i];
                BubbleRecord {
                    id: i,
                    x: x.x,
                    y: x.y,
                    vx: v.x,
                    vy: v.y,
                    radius: bb.radii()[i],
                    fx_hydro: f.x,
                    fy_hydro: f.y,
                }
            })
            .collect()
    }

    /// Every grain, in DEM order (explicit grains first, then the packing).
    pub fn grain_records(&self) -> Vec<GrainRecord> {
        let Some(g) = self.grains() else {
            return Vec::new();
        };
        let p = g.dem.particles();
        (0..p.len())
            .map(|i| GrainRecord {
                x: p.position[i].x,
                y: p.position[i].y,
                radius: p.radius[i],
                region: if g.initial_lower[i] {
                    Half::Lower
                } else {
                    Half::Upper
                },
            })
            .collect()
    }

    /// Every grain's velocity (m/s), in DEM order.
    pub fn grain_velocities(&self) -> Vec<DVec2> {
        self.grains()
            .map_or_else(Vec::new, |g| g.dem.particles().velocity.clone())
    }

    /// Every grain's velocity, spin, total force and torque and contact count, in DEM order.
    pub fn grain_dynamics(&self) -> Vec<GrainDynamics> {
        let Some(g) = self.grains() else {
            return Vec::new();
        };
        let (p, dem) = (g.dem.particles(), &g.dem);
        let mut contacts = vec![0u32; p.len()];
        let intact = dem.bonds().iter().filter(|b| !b.broken).map(|b| (b.i, b.j));
        for (i, j) in dem.touching_pairs().into_iter().chain(intact) {
            contacts[i] += 1;
            contacts[j] += 1;
        }
        (0..p.len())
            .map(|i| GrainDynamics {
                vx: p.velocity[i].x,
                vy: p.velocity[i].y,
                omega: p.angular_velocity[i],
                fx: dem.forces()[i].x,
                fy: dem.forces()[i].y,
                torque: dem.torques()[i],
                contacts: contacts[i],
            })
            .collect()
    }

    /// Every bond, intact or broken, in canonical order, with its forces and damage.
    pub fn bond_records(&self) -> Vec<BondRecord> {
        let Some(g) = self.grains() else {
            return Vec::new();
        };
        let breaking = g.dem.config().bond.map(|law| law.breaking_overlap());
        g.dem
            .bonds()
            .iter()
            .map(|b| BondRecord {
                i: b.i,
                j: b.j,
                normal_force: b.normal_force_n,
                tangential_force: b.tangential_force_n,
                damage: match breaking {
                    _ if b.broken => 1.0,
                    Some(d2) if d2 < 0.0 => (b.min_overlap_m / d2).clamp(0.0, 1.0),
                    _ => 0.0,
                },
                broken: b.broken,
            })
            .collect()
    }

    /// The dynamic pressure (ρ − ρ_f) c_s² (Pa, c_s = h/(√3 Δt)) of `fields` (this
    /// simulation's [`fluid_fields`](Self::fluid_fields)): the lattice's pressure, which holds
    /// no hydrostatic part.
    pub fn dynamic_pressure(&self, fields: &FluidFields) -> Vec<f64> {
        let u = self.units();
        let cs2 = (crate::units::CS_LATTICE * u.h_si / u.dt_si).powi(2);
        fields
            .density
            .iter()
            .map(|&r| (r - u.rho_si) * cs2)
            .collect()
    }

    /// The fraction of each lattice cell (index `i + nx * j`) covered by the grains at their
    /// hydraulic radius κR and by the rigid disks on partially saturated cells, in [0, 1]: on
    /// partially saturated cells, the cover the lattice holds after the step. `None` without a
    /// fluid.
    pub fn solid_fraction_field(&self) -> Option<Vec<f64>> {
        use crate::phases::solid::SolidBodies;
        let f = self.fluid()?;
        let (nx, ny, u) = (f.lattice.nx(), f.lattice.ny(), self.units());
        let mut disks = Vec::new();
        if let Some(g) = self.grains() {
            let p = g.dem.particles();
            disks.extend((0..p.len()).map(|k| SolidBodies::grain_disk(p, k, g.kappa, u)));
        }
        if let Some(r) = self.rigid.as_ref().filter(|r| r.on_cells) {
            disks.extend(r.disks.iter().map(|d| SolidBodies::rigid_disk(d, u)));
        }
        Some(crate::cover::disk_fractions(&disks, nx, ny, self.periodic))
    }

    /// The intact bonds as grain index pairs (lower first), in canonical order.
    pub fn intact_bonds(&self) -> Vec<(usize, usize)> {
        self.grains().map_or_else(Vec::new, |g| {
            g.dem
                .bonds()
                .iter()
                .filter(|b| !b.broken)
                .map(|b| (b.i, b.j))
                .collect()
        })
    }

    /// Every bond breakage since the start, in order.
    pub fn breakages(&self) -> Vec<BreakageRecord> {
        self.grains().map_or_else(Vec::new, |g| {
            g.dem
                .breakages()
                .iter()
                .zip(&g.breakage_steps)
                .map(|(b, &step)| BreakageRecord {
                    time_s: b.time_s,
                    step,
                    i: b.particles.0,
                    j: b.particles.1,
                    x: b.position.x,
                    y: b.position.y,
                    mode: b.mode,
                })
                .collect()
        })
    }

    /// The fluid's density and velocity (with the half-force shift) on the lattice, in SI;
    /// `None` without a fluid. Costs one moments pass.
    pub fn fluid_fields(&self) -> Option<FluidFields> {
        let f = self.fluid()?;
        let u = self.units();
        let (rho, ux, uy) = f.lattice.fields();
        let scale = u.h_si / u.dt_si;
        Some(FluidFields {
            nx: f.lattice.nx(),
            ny: f.lattice.ny(),
            spacing: u.h_si,
            density: rho.iter().map(|&r| u.density_si(r)).collect(),
            ux: ux.iter().map(|&v| v * scale).collect(),
            uy: uy.iter().map(|&v| v * scale).collect(),
        })
    }

    /// The total momentum of the lattice fluid Σ_q f_q c_q over fluid cells (without the
    /// half-force shift), in SI (kg·m/s per thickness b); `None` without a fluid. With periodic
    /// edges it changes over a step by exactly the force field's sum (Guo forcing).
    pub fn fluid_momentum_si(&self) -> Option<DVec2> {
        let f = self.fluid()?;
        let l = &f.lattice;
        let solid = l.solid_mask();
        let mut rows = Vec::with_capacity(l.ny());
        for j in 0..l.ny() {
            let mut p = DVec2::ZERO;
            for i in 0..l.nx() {
                if solid[l.cell(i, j)] {
                    continue;
                }
                let fq = l.populations(i, j);
                p.x += fq[1] - fq[3] + fq[5] - fq[6] - fq[7] + fq[8];
                p.y += fq[2] - fq[4] + fq[5] + fq[6] - fq[7] - fq[8];
            }
            rows.push(p);
        }
        Some(self.units().momentum_si(rows.iter().sum()))
    }
}
