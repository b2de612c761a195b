//! Read-outs of a [`Simulation`] for the outputs, in SI units, and a hash of the whole state
//! for determinism tests.

use crate::simulation::Simulation;
use ebullition_dem::BreakMode;
use glam::DVec2;

/// One bubble at the current step (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BubbleRecord {
    /// Index in the scene's bubble list.
    pub id: usize,
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Radius (m).
    pub radius: f64,
    /// Hydrodynamic force x held over the last fluid step (N per thickness b): markers'
    /// reaction plus internal-fluid term.
    pub fx_hydro: f64,
    /// Hydrodynamic force y (N).
    pub fy_hydro: f64,
}

/// Which half of the domain a grain started in (the paper's white and black regions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Half {
    /// y < H/2 at the start.
    Lower,
    /// y ≥ H/2 at the start.
    Upper,
}

/// One grain at the current step (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainRecord {
    /// Centre x (m).
    pub x: f64,
    /// Centre y (m).
    pub y: f64,
    /// Contact radius R (m).
    pub radius: f64,
    /// The half it started in.
    pub region: Half,
}

/// One bond breakage.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BreakageRecord {
    /// Time of breakage (s, the DEM sub-step's).
    pub time_s: f64,
    /// The fluid step during which it broke.
    pub step: u64,
    /// Lower grain index.
    pub i: usize,
    /// Higher grain index.
    pub j: usize,
    /// The bond's contact point x (m).
    pub x: f64,
    /// The bond's contact point y (m).
    pub y: f64,
    /// Tension or shear.
    pub mode: BreakMode,
}

/// One rigid disk at the end of a step (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidDiskRecord {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Velocity x, m/s.
    pub vx: f64,
    /// Velocity y, m/s.
    pub vy: f64,
    /// Angular velocity, rad/s.
    pub angular_velocity: f64,
    /// The fluid's force on the disk over the last step, x, N: the markers' reaction plus the
    /// internal-fluid term, unfiltered (with the implicit correction's share).
    pub fx_hydro: f64,
    /// The same along y, N.
    pub fy_hydro: f64,
    /// The markers' share of `fx_hydro`, N.
    pub fx_markers: f64,
    /// The markers' share of `fy_hydro`, N.
    pub fy_markers: f64,
    /// The fluid's torque on the disk over the last step, N·m.
    pub torque_hydro: f64,
    /// The implicit added mass ½ (K_xx + K_yy) the disk took over the last step, kg (0 with
    /// the virtual mass).
    pub implicit_added_mass: f64,
}

/// One grain's motion and loads at the current step ([`Simulation::grain_dynamics`]; SI, per
/// disk of thickness b).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainDynamics {
    /// Velocity x (m/s).
    pub vx: f64,
    /// Velocity y (m/s).
    pub vy: f64,
    /// Angular velocity, counter-clockwise (rad/s).
    pub omega: f64,
    /// Total force x (N): contacts, bonds, gravity and buoyancy, the fluid's load.
    pub fx: f64,
    /// Total force y (N).
    pub fy: f64,
    /// Total torque (N·m).
    pub torque: f64,
    /// The grains it touches unbonded (overlap ≥ 0) plus those it is bonded to intact; walls
    /// not counted.
    pub contacts: u32,
}

/// One bond at the current step ([`Simulation::bond_records`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BondRecord {
    /// Lower grain index.
    pub i: usize,
    /// Higher grain index.
    pub j: usize,
    /// Normal force at the last evaluation (N, compression positive).
    pub normal_force: f64,
    /// Tangential force at the last evaluation (N).
    pub tangential_force: f64,
    /// Damage: the most tensile overlap reached over the breaking overlap δ₂, in [0, 1]
    /// (1 once broken).
    pub damage: f64,
    /// Whether it has broken.
    pub broken: bool,
}

/// The phases a simulation has, and their sizes ([`Simulation::composition`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Composition {
    /// The lattice's cells (nx, ny); `None` without a fluid.
    pub lattice: Option<(usize, usize)>,
    /// Grains (0 without a grain phase).
    pub grains: usize,
    /// Bonds, intact or broken, since the start.
    pub bonds: usize,
    /// Bubbles (0 without a bubble phase).
    pub bubbles: usize,
    /// Rigid disks (0 without any).
    pub rigid_disks: usize,
}

/// The fluid fields on the lattice (SI), index `i + nx * j`, cell centres ((i + ½) h, (j + ½) h).
#[derive(Clone, Debug, PartialEq)]
pub struct FluidFields {
    /// Cells in x.
    pub nx: usize,
    /// Cells in y.
    pub ny: usize,
    /// Lattice spacing h (m).
    pub spacing: f64,
    /// Density (kg/m³).
    pub density: Vec<f64>,
    /// Velocity x (m/s).
    pub ux: Vec<f64>,
    /// Velocity y (m/s).
    pub uy: Vec<f64>,
}

impl FluidFields {
    /// Speed |u| per cell (m/s).
    pub fn speed(&self) -> Vec<f64> {
        self.ux
            .iter()
            .zip(&self.uy)
            .map(|(a, b)| (a * a + b * b).sqrt())
            .collect()
    }
}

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
        let mut entries = Vec::new();
        crate::cover::disk_cover(&disks, nx, ny, self.periodic, &mut entries);
        let mut fraction = vec![0.0; nx * ny];
        for e in entries {
            fraction[e.cell] += e.fraction;
        }
        Some(fraction.into_iter().map(|v: f64| v.min(1.0)).collect())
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

    /// A 64-bit FNV-1a hash of the complete state: clock, fluid populations and force field,
    /// the immersed boundary's history, grains (kinematics, forces, contact history, bonds,
    /// breakages, held loads, acceleration history, implicit response masses and carried load)
    /// and bubbles (full states, held and implicit loads, response masses, contact loads,
    /// history). Equal hashes mean bit-identical runs (determinism tests).
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv::default();
        h.u64(self.step_count());
        if let Some(f) = self.fluid() {
            let l = &f.lattice;
            for j in 0..l.ny() {
                for i in 0..l.nx() {
                    for v in l.populations(i, j) {
                        h.f64(v);
                    }
                }
            }
            let (fx, fy) = l.force_field();
            fx.iter().chain(fy).for_each(|&v| h.f64(v));
            if let Some(im) = &f.immersed {
                for m in im.internal_previous.iter().flatten() {
                    h.vec(m.linear);
                    h.f64(m.angular);
                    h.f64(m.volume);
                }
            }
        }
        if let Some(g) = self.grains() {
            let p = g.dem.particles();
            for i in 0..p.len() {
                h.vec(p.position[i]);
                h.vec(p.velocity[i]);
                h.f64(p.angle[i]);
                h.f64(p.angular_velocity[i]);
                h.vec(p.extra_force[i]);
                h.f64(p.extra_torque[i]);
                h.vec(g.dem.forces()[i]);
                h.f64(g.dem.torques()[i]);
                hash_history(&mut h, &g.history[i]);
            }
            for b in g.dem.bonds() {
                h.u64(b.i as u64);
                h.u64(b.j as u64);
                h.f64(b.min_overlap_m);
                h.f64(b.tangential_m);
                h.f64(b.normal_force_n);
                h.f64(b.tangential_force_n);
                h.u64(b.broken as u64);
            }
            for b in g.dem.breakages() {
                h.f64(b.time_s);
                h.vec(b.position);
            }
            // The contacts' tangential and rolling history, in the neighbour list's order.
            let state = g.dem.state();
            for c in &state.pairs {
                h.u64(c.partner as u64);
                h.f64(c.history.tangential_m);
                h.f64(c.history.rolling_rad);
            }
            for c in &state.wall_contacts {
                h.u64(c.wall as u64);
                h.f64(c.history.tangential_m);
                h.f64(c.history.rolling_rad);
            }
            hash_loads(&mut h, &g.held);
            hash_loads(&mut h, &g.virtual_load);
            hash_loads(&mut h, &g.implicit_carry);
            g.response_mass
                .iter()
                .flatten()
                .flatten()
                .for_each(|&k| h.f64(k));
            if let Some((m, i)) = &g.previous {
                hash_loads(&mut h, m);
                hash_loads(&mut h, i);
            }
        }
        if let Some(b) = self.bubbles() {
            for s in b.bubbles.states() {
                h.vec(s.position);
                h.vec(s.velocity);
                h.f64(s.angular_velocity);
                h.f64(s.radius);
                h.f64(s.mass);
                h.f64(s.radius_rate);
            }
            for hist in &b.history {
                hash_history(&mut h, hist);
            }
            hash_loads(&mut h, &b.held);
            hash_loads(&mut h, &b.implicit_load);
            hash_loads(&mut h, &b.implicit_marker);
            b.response_mass
                .iter()
                .flatten()
                .flatten()
                .for_each(|&k| h.f64(k));
            hash_loads(&mut h, &b.contact);
            hash_loads(&mut h, &b.contact_before);
            if let Some((m, i)) = &b.previous {
                hash_loads(&mut h, m);
                hash_loads(&mut h, i);
            }
        }
        if let Some(r) = &self.rigid {
            for d in &r.disks {
                h.vec(d.centre);
                h.vec(d.velocity);
                h.f64(d.angle);
                h.f64(d.angular_velocity);
            }
            for hist in &r.history {
                hash_history(&mut h, hist);
            }
            hash_loads(&mut h, &r.held);
            if let Some((m, i)) = &r.previous {
                hash_loads(&mut h, m);
                hash_loads(&mut h, i);
            }
        }
        h.0
    }
}

fn hash_loads(h: &mut Fnv, l: &ebullition_dem::Loads) {
    l.force.iter().for_each(|&f| h.vec(f));
    l.torque.iter().for_each(|&t| h.f64(t));
}

fn hash_history(h: &mut Fnv, hist: &ebullition_ibm::AccelerationHistory) {
    use ebullition_ibm::Extrapolation;
    for order in [Extrapolation::Constant, Extrapolation::Linear] {
        let (a, alpha) = hist.extrapolated(order);
        h.vec(a);
        h.f64(alpha);
    }
}

/// FNV-1a, 64 bit: stable across platforms and Rust versions (unlike `DefaultHasher`).
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn u64(&mut self, v: u64) {
        for byte in v.to_le_bytes() {
            self.0 ^= byte as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn vec(&mut self, v: DVec2) {
        self.f64(v.x);
        self.f64(v.y);
    }
}
