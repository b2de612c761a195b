//! The DEM system: configuration, construction checks, the critical step and the integrator.
//!
//! # Integrator: velocity Verlet
//!
//! Velocity Verlet (kick–drift–kick) because it is second order, symplectic for the
//! conservative part (the energy of elastic contacts does not drift) and needs one force
//! evaluation per step; symplectic Euler is only first order. Per step Δt:
//!
//! 1. v½ = vⁿ + Δt/2 · aⁿ, xⁿ⁺¹ = xⁿ + Δt v½ (the same for ω and θ);
//! 2. the velocity-dependent forces (dashpots, global damping) use the predicted velocity
//!    v* = v½ + Δt/2 · aⁿ, which is second-order accurate at tⁿ⁺¹ (using v½ instead would make
//!    every dashpot first order); the tangential springs grow by the exact drift v½ Δt;
//! 3. aⁿ⁺¹ from all forces at xⁿ⁺¹, then vⁿ⁺¹ = v½ + Δt/2 · aⁿ⁺¹.
//!
//! The body equation is (m + m_a) a = F_contact + F_bond + F_sources + F_extra − c m v with
//! c the global (mass-proportional) damping rate, and the same for rotation with I.
//!
//! # Critical step (PHYSICS.md §3)
//!
//! Δt_crit = 2/ω_max, ω_max² the largest of k_n/m*, 3k_t/m*, k_roll (1/I₁ + 1/I₂) over all
//! pairs that can touch (bounded by the two lightest disks, or the lightest against a wall or
//! fixed particle) and of K_n^b/m*, 3K_t^b/m*, k_r (1/I₁ + 1/I₂) over the bonds, with
//! m* = m₁m₂/(m₁ + m₂) (added masses included). The step is C · Δt_crit with C = 0.1 by default.
//! A fixed step above Δt_crit is refused ([`DemError::TimeStepAboveCritical`]);
//! [`Dem::advance`] sub-cycles any outer step with stable sub-steps instead.
//!
//! # Sub-cycling
//!
//! [`Dem::advance`] evaluates the force sources once, holds them over ⌈Δt_outer/Δt⌉ equal
//! sub-steps and recomputes contacts and bonds every sub-step; the held loads' impulse over the
//! outer step is exactly F Δt_outer.
//!
//! # Neighbours and determinism
//!
//! A Verlet list of candidate pairs (i < j, centre distance below R_i + R_j + skin, plus every
//! intact bond) is built from a [`CellList`] and rebuilt once a particle has moved more than half
//! the skin. Pairs are stored per particle, sorted by partner index (the canonical order); pair
//! forces are computed in parallel over particle ranges, each pair once, and each particle then
//! sums its own pairs in partner order and the pairs where it is the partner in index order, so
//! every force is bit-for-bit independent of the number of threads.

use crate::bond::{Bond, BondLaw, BreakMode, Breakage};
use crate::contact::ContactLaw;
use crate::contact::linear_spring_dashpot::{self as lsd, History, PairLoad, Prepared};
use crate::error::DemError;
use crate::force::{BodyView, ForceSource, Loads};
use crate::neighbour::CellList;
use crate::particles::Particles;
use crate::wall::Wall;
use glam::DVec2;
use rayon::prelude::*;

mod state;
pub use state::{DemState, PairEntry, WallEntry};

/// The rectangle the particles live in, and which of its axes are periodic.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Lower-left corner (m).
    pub min: DVec2,
    /// Upper-right corner (m).
    pub max: DVec2,
    /// Periodic along x. Default: `false`.
    #[serde(default)]
    pub periodic_x: bool,
    /// Periodic along y. Default: `false`.
    #[serde(default)]
    pub periodic_y: bool,
}

impl Domain {
    /// A non-periodic rectangle [min, max] (m).
    pub fn new(min: DVec2, max: DVec2) -> Self {
        Self {
            min,
            max,
            periodic_x: false,
            periodic_y: false,
        }
    }
}

/// How the DEM time step is chosen.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum TimeStep {
    /// Δt = C · Δt_crit (the default, C = 0.1).
    FractionOfCritical {
        /// The safety factor C ∈ (0, 1].
        fraction: f64,
    },
    /// A fixed step (s); refused if above the critical step.
    Fixed {
        /// The step (s).
        dt_s: f64,
    },
}

impl Default for TimeStep {
    fn default() -> Self {
        TimeStep::FractionOfCritical { fraction: 0.1 }
    }
}

/// The system's settings (SI units).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemConfig {
    /// The domain. Required.
    pub domain: Domain,
    /// The unbonded contact law. Default: [`ContactLaw::default`].
    #[serde(default)]
    pub contact: ContactLaw,
    /// The bond law, if bonds are used. Default: none.
    #[serde(default)]
    pub bond: Option<BondLaw>,
    /// The time step. Default: 0.1 of the critical step.
    #[serde(default)]
    pub time_step: TimeStep,
    /// Global mass-proportional damping rate c/m (1/s): a force −c m v and torque −c I ω.
    /// Default: `0.0` (the paper's presets use none).
    #[serde(default)]
    pub global_damping_per_s: f64,
    /// Verlet skin as a fraction of the largest radius. Default: `0.2`.
    #[serde(default = "default_skin")]
    pub skin_fraction: f64,
    /// Largest initial overlap accepted, as a fraction of the smaller radius. Default: `0.01`.
    #[serde(default = "default_overlap_tol")]
    pub initial_overlap_tolerance: f64,
}

fn default_skin() -> f64 {
    0.2
}
fn default_overlap_tol() -> f64 {
    0.01
}

impl DemConfig {
    /// Default settings in `domain`.
    pub fn new(domain: Domain) -> Self {
        Self {
            domain,
            contact: ContactLaw::default(),
            bond: None,
            time_step: TimeStep::default(),
            global_damping_per_s: 0.0,
            skin_fraction: default_skin(),
            initial_overlap_tolerance: default_overlap_tol(),
        }
    }
}

/// How bonds are created when the system is built.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum BondCreation {
    /// No bonds. The default.
    #[default]
    None,
    /// Bond every pair whose surfaces are closer than `gap_m` (m) (the silt set-up).
    GapTolerance {
        /// The largest surface gap bonded (m, ≥ 0).
        gap_m: f64,
    },
    /// Bond exactly these pairs.
    Explicit {
        /// Particle index pairs.
        pairs: Vec<(usize, usize)>,
    },
}

/// The critical time step and the mode that limits it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalStep {
    /// 2/ω_max (s); infinite when no contact or bond can form.
    pub dt_s: f64,
    /// ω_max (rad/s).
    pub omega_max: f64,
    /// The limiting mode: `normal`, `tangential`, `rolling`, `bond-normal`,
    /// `bond-tangential` or `bond-rotation`.
    pub mode: &'static str,
}

/// The critical step of PHYSICS.md §3 for these particles and laws.
///
/// `walls` says whether walls exist (a disk against a wall has m* = m).
pub fn critical_step(
    particles: &Particles,
    contact: &ContactLaw,
    walls: bool,
    bond_law: Option<&BondLaw>,
    bonds: &[Bond],
) -> CriticalStep {
    let m_eff = |i: usize| particles.mass[i] + particles.added_mass[i];
    let i_eff = |i: usize| particles.inertia[i] + particles.added_inertia[i];
    let mut best = (0.0f64, "normal");
    let mut consider = |w2: f64, mode: &'static str| {
        if w2 > best.0 {
            best = (w2, mode);
        }
    };
    // The two lightest movable disks bound m* of any pair; a wall or fixed particle gives m.
    let mut light = [f64::INFINITY; 2];
    let mut any_fixed = false;
    let mut max_r2_over_i = 0.0f64;
    for i in 0..particles.len() {
        if particles.fixed[i] {
            any_fixed = true;
            continue;
        }
        let m = m_eff(i);
        if m < light[0] {
            light = [m, light[0]];
        } else if m < light[1] {
            light[1] = m;
        }
        max_r2_over_i = max_r2_over_i.max(particles.radius[i].powi(2) / i_eff(i));
    }
    let mut m_star = f64::INFINITY;
    if light[1].is_finite() {
        m_star = light[0] * light[1] / (light[0] + light[1]);
    }
    if (walls || any_fixed) && light[0].is_finite() {
        m_star = m_star.min(light[0]);
    }
    if m_star.is_finite() {
        consider(contact.normal_stiffness_n_per_m / m_star, "normal");
        consider(
            3.0 * contact.tangential_stiffness_n_per_m / m_star,
            "tangential",
        );
        if contact.rolling_coefficient() > 0.0 {
            // k_roll (1/I₁ + 1/I₂) ≤ k_t (R₁²/I₁ + R₂²/I₂) since R_eff ≤ R₁, R₂.
            consider(
                2.0 * contact.tangential_stiffness_n_per_m * max_r2_over_i,
                "rolling",
            );
        }
    }
    if let Some(law) = bond_law {
        for b in bonds.iter().filter(|b| !b.broken) {
            let inv = |k: usize| {
                if particles.fixed[k] {
                    (0.0, 0.0)
                } else {
                    (1.0 / m_eff(k), 1.0 / i_eff(k))
                }
            };
            let ((mi, ii), (mj, ij)) = (inv(b.i), inv(b.j));
            if mi + mj == 0.0 {
                continue;
            }
            let m_red = 1.0 / (mi + mj);
            // A dashpot of ratio ζ lowers the explicit step's limit to 2(√(1 + ζ²) − ζ)/ω.
            let z = law.damping_ratio;
            let damped = ((1.0 + z * z).sqrt() - z).powi(-2);
            consider(law.normal_stiffness_n_per_m / m_red * damped, "bond-normal");
            consider(
                3.0 * law.tangential_stiffness_n_per_m / m_red * damped,
                "bond-tangential",
            );
            let kr = law.rotational_stiffness(particles.radius[b.i], particles.radius[b.j]);
            consider(kr * (ii + ij) * damped, "bond-rotation");
        }
    }
    let omega = best.0.sqrt();
    CriticalStep {
        dt_s: if omega > 0.0 {
            2.0 / omega
        } else {
            f64::INFINITY
        },
        omega_max: omega,
        mode: best.1,
    }
}

const NO_BOND: u32 = u32::MAX;

/// One chunk of a rebuild: pair counts and slots, wall counts and slots.
type RebuildChunk = (Vec<u32>, Vec<PairSlot>, Vec<u32>, Vec<WallSlot>);
/// Particles per task when rebuilding the neighbour list.
const GRAIN: usize = 1024;

/// Particles per task in the per-step loops: about four tasks per thread, between 256 and
/// 4096. Every per-particle and per-pair result is computed independently of the split, so
/// the split may follow the thread count without changing any result.
fn step_grain(n: usize) -> usize {
    (n / (4 * rayon::current_num_threads()).max(1)).clamp(256, 4096)
}

#[derive(Clone, Copy, Debug, Default)]
struct PairSlot {
    j: u32,
    bond: u32,
    /// Dashpot coefficient c_n = 2ζ√(m* k_n) (N·s/m), fixed between rebuilds.
    damp: f64,
    hist: History,
}

#[derive(Clone, Copy, Debug, Default)]
struct WallSlot {
    wall: u32,
    damp: f64,
    hist: History,
}

/// The per-particle data the pair loop reads (gathered from the arrays of one particle).
#[derive(Clone, Copy, Debug, Default)]
struct Kin {
    x: DVec2,
    /// Velocity over the drift (v½).
    vh: DVec2,
    /// Predicted velocity at the force time (v*).
    vp: DVec2,
    /// Angular velocity over the drift.
    wh: f64,
    r: f64,
}

#[derive(Clone, Copy, Debug)]
struct Periodic {
    on: [bool; 2],
    len: DVec2,
}

impl Periodic {
    #[inline(always)]
    fn image(&self, mut d: DVec2) -> DVec2 {
        if self.on[0] {
            d.x -= self.len.x * (d.x / self.len.x).round();
        }
        if self.on[1] {
            d.y -= self.len.y * (d.y / self.len.y).round();
        }
        d
    }
}

/// m* of a pair: m₁m₂/(m₁+m₂), or the free one's mass against a fixed particle.
#[inline]
fn reduced_mass(m1: f64, f1: bool, m2: f64, f2: bool) -> f64 {
    match (f1, f2) {
        (false, true) => m1,
        (true, false) => m2,
        _ => m1 * m2 / (m1 + m2),
    }
}

/// A DEM system: particles, walls, bonds, contact state, and the integrator.
///
/// Build with [`Dem::new`] (which checks everything), then call [`Dem::step`] or
/// [`Dem::advance`].
#[derive(Clone, Debug)]
pub struct Dem {
    config: DemConfig,
    prepared: Prepared,
    particles: Particles,
    walls: Vec<Wall>,
    critical: CriticalStep,
    dt: f64,
    time: f64,
    steps: u64,
    periodic: Periodic,
    skin: f64,
    // Totals at the current time (used by the next kick).
    force: Vec<DVec2>,
    torque: Vec<f64>,
    vel_pred: Vec<DVec2>,
    angvel_pred: Vec<f64>,
    /// 1/(m + m_a), 0 for fixed particles.
    inv_mass: Vec<f64>,
    /// 1/(I + I_a), 0 for fixed particles.
    inv_inertia: Vec<f64>,
    /// Set by `particles_mut`: derived arrays and the neighbour list are refreshed next step.
    dirty: bool,
    /// Whether any extra force or torque is non-zero (refreshed with the inverse masses).
    has_extra: bool,
    own_force: Vec<DVec2>,
    own_torque: Vec<f64>,
    // Verlet list.
    cells: CellList,
    x_ref: Vec<DVec2>,
    nb_start: Vec<u32>,
    nb: Vec<PairSlot>,
    pair_load: Vec<PairLoad>,
    rev_start: Vec<u32>,
    rev: Vec<u32>,
    wl_start: Vec<u32>,
    wl: Vec<WallSlot>,
    rebuilds: u64,
    // Bonds.
    bond_law: Option<BondLaw>,
    bonds: Vec<Bond>,
    bond_slot: Vec<u32>,
    bond_kr: Vec<f64>,
    breakages: Vec<Breakage>,
    // External loads: scratch and the part included in `force`.
    ext: Loads,
    last_ext: Loads,
    sources_primed: bool,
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
        config.contact.validate()?;
        if let Some(b) = &config.bond {
            b.validate()?;
        }
        particles.validate()?;
        if !(config.global_damping_per_s >= 0.0 && config.global_damping_per_s.is_finite()) {
            return Err(DemError::OutOfRange {
                what: "global damping rate (1/s)",
                value: config.global_damping_per_s,
                lo: 0.0,
                hi: f64::INFINITY,
                fix: "use 0 for none",
            });
        }
        lsd::positive("skin fraction", config.skin_fraction)?;
        if config.initial_overlap_tolerance.is_nan() || config.initial_overlap_tolerance < 0.0 {
            return Err(DemError::OutOfRange {
                what: "initial overlap tolerance",
                value: config.initial_overlap_tolerance,
                lo: 0.0,
                hi: 1.0,
                fix: "use a small fraction such as 0.01",
            });
        }
        let d = config.domain;
        if !(d.min.is_finite() && d.max.is_finite() && d.max.x > d.min.x && d.max.y > d.min.y) {
            return Err(DemError::BadDomain {
                reason: format!(
                    "domain [{:?}, {:?}] is empty or not finite: give min < max on both axes",
                    d.min, d.max
                ),
            });
        }
        let n = particles.len();
        for i in 0..n {
            let p = particles.position[i];
            let inside_x = p.x >= d.min.x && (p.x <= d.max.x) && !(d.periodic_x && p.x >= d.max.x);
            let inside_y = p.y >= d.min.y && (p.y <= d.max.y) && !(d.periodic_y && p.y >= d.max.y);
            if !(inside_x && inside_y) {
                return Err(DemError::OutsideDomain {
                    index: i,
                    x: p.x,
                    y: p.y,
                    min: d.min,
                    max: d.max,
                });
            }
        }
        let r_max = particles.radius.iter().copied().fold(0.0, f64::max);
        let skin = config.skin_fraction * r_max.max(f64::MIN_POSITIVE);
        let range = 2.0 * r_max + skin;
        let size = d.max - d.min;
        for (axis, on, len) in [("x", d.periodic_x, size.x), ("y", d.periodic_y, size.y)] {
            if on && len < 3.0 * range {
                return Err(DemError::BadDomain {
                    reason: format!(
                        "periodic along {axis} with length {len:.3e} m, less than 3 interaction ranges ({:.3e} m): widen the domain",
                        3.0 * range
                    ),
                });
            }
        }
        let periodic = Periodic {
            on: [d.periodic_x, d.periodic_y],
            len: size,
        };

        // Bonds.
        let mut bond_list = Vec::new();
        let mut pairs: Vec<(usize, usize)> = match &bonds {
            BondCreation::None => Vec::new(),
            BondCreation::Explicit { pairs } => pairs.clone(),
            BondCreation::GapTolerance { gap_m } => {
                if !(*gap_m >= 0.0 && gap_m.is_finite()) {
                    return Err(DemError::OutOfRange {
                        what: "bond gap tolerance (m)",
                        value: *gap_m,
                        lo: 0.0,
                        hi: f64::INFINITY,
                        fix: "use a small non-negative gap",
                    });
                }
                let mut cl = CellList::new(
                    d.min,
                    d.max,
                    (2.0 * r_max + gap_m).max(f64::MIN_POSITIVE),
                    periodic.on,
                );
                cl.build(&particles.position);
                let mut out = Vec::new();
                for i in 0..n {
                    cl.for_each_near(particles.position[i], |j| {
                        if j > i {
                            let dist = periodic
                                .image(particles.position[j] - particles.position[i])
                                .length();
                            if dist < particles.radius[i] + particles.radius[j] + gap_m {
                                out.push((i, j));
                            }
                        }
                    });
                }
                out
            }
        };
        if !pairs.is_empty() && config.bond.is_none() {
            return Err(DemError::NoBondLaw);
        }
        for p in pairs.iter_mut() {
            if p.0 == p.1 || p.0 >= n || p.1 >= n {
                return Err(DemError::BadBond { a: p.0, b: p.1, n });
            }
            if p.0 > p.1 {
                *p = (p.1, p.0);
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        for &(i, j) in &pairs {
            let dist = periodic
                .image(particles.position[j] - particles.position[i])
                .length();
            bond_list.push(Bond::new(
                i,
                j,
                dist,
                particles.angle[j] - particles.angle[i],
            ));
        }
        let bond_kr = bond_list
            .iter()
            .map(|b| {
                config.bond.as_ref().map_or(0.0, |l| {
                    l.rotational_stiffness(particles.radius[b.i], particles.radius[b.j])
                })
            })
            .collect();

        let critical = critical_step(
            &particles,
            &config.contact,
            !walls.is_empty(),
            config.bond.as_ref(),
            &bond_list,
        );
        let dt = match config.time_step {
            TimeStep::FractionOfCritical { fraction } => {
                if !(fraction > 0.0 && fraction <= 1.0) {
                    return Err(DemError::OutOfRange {
                        what: "time-step fraction C",
                        value: fraction,
                        lo: 0.0,
                        hi: 1.0,
                        fix: "use 0 < C ≤ 1 (0.1 is safe)",
                    });
                }
                if !critical.dt_s.is_finite() {
                    return Err(DemError::NonPositive {
                        what: "critical step stiffness (no contact or bond can form)",
                        value: 0.0,
                        fix: "use TimeStep::Fixed when no contact can form",
                    });
                }
                fraction * critical.dt_s
            }
            TimeStep::Fixed { dt_s } => {
                lsd::positive("time step (s)", dt_s)?;
                if dt_s > critical.dt_s {
                    return Err(DemError::TimeStepAboveCritical {
                        dt_s,
                        critical_s: critical.dt_s,
                        mode: critical.mode,
                    });
                }
                dt_s
            }
        };

        let mut dem = Dem {
            prepared: Prepared::new(&config.contact),
            bond_law: config.bond,
            config,
            walls,
            critical,
            dt,
            time: 0.0,
            steps: 0,
            periodic,
            skin,
            force: vec![DVec2::ZERO; n],
            torque: vec![0.0; n],
            vel_pred: particles.velocity.clone(),
            angvel_pred: particles.angular_velocity.clone(),
            inv_mass: vec![0.0; n],
            inv_inertia: vec![0.0; n],
            dirty: false,
            has_extra: false,
            own_force: vec![DVec2::ZERO; n],
            own_torque: vec![0.0; n],
            cells: CellList::new(d.min, d.max, range, periodic.on),
            x_ref: Vec::new(),
            nb_start: vec![0; n + 1],
            nb: Vec::new(),
            pair_load: Vec::new(),
            rev_start: vec![0; n + 1],
            rev: Vec::new(),
            wl_start: vec![0; n + 1],
            wl: Vec::new(),
            rebuilds: 0,
            bond_slot: vec![NO_BOND; bond_list.len()],
            bonds: bond_list,
            bond_kr,
            breakages: Vec::new(),
            ext: Loads::new(n),
            last_ext: Loads::new(n),
            sources_primed: false,
            particles,
        };
        dem.fill_kin_at_rest();
        dem.refresh_inverse_masses();
        dem.rebuild();
        dem.check_initial_overlaps()?;
        // Forces at t = 0 (no history increment), for the first kick.
        dem.compute_internal(0.0);
        dem.gather_and_kick(0.0, false);
        Ok(dem)
    }

    fn fill_kin_at_rest(&mut self) {
        let p = &self.particles;
        self.vel_pred.clone_from(&p.velocity);
        self.angvel_pred.clone_from(&p.angular_velocity);
    }

    /// After `particles_mut`: derived arrays, the neighbour list and the stored forces (with the
    /// same external part as before) are brought up to date with the edited particles.
    fn refresh_after_edit(&mut self) {
        self.dirty = false;
        self.refresh_inverse_masses();
        self.fill_kin_at_rest();
        self.rebuild();
        std::mem::swap(&mut self.ext, &mut self.last_ext);
        self.compute_internal(0.0);
        self.gather_and_kick(0.0, false);
        std::mem::swap(&mut self.ext, &mut self.last_ext);
    }

    fn refresh_inverse_masses(&mut self) {
        let p = &self.particles;
        for i in 0..p.len() {
            let free = !p.fixed[i];
            self.inv_mass[i] = if free {
                1.0 / (p.mass[i] + p.added_mass[i])
            } else {
                0.0
            };
            self.inv_inertia[i] = if free {
                1.0 / (p.inertia[i] + p.added_inertia[i])
            } else {
                0.0
            };
        }
        self.has_extra = p.extra_force.iter().any(|f| *f != DVec2::ZERO)
            || p.extra_torque.iter().any(|t| *t != 0.0);
    }

    fn check_initial_overlaps(&self) -> Result<(), DemError> {
        let tol = self.config.initial_overlap_tolerance;
        let p = &self.particles;
        for i in 0..p.len() {
            for k in self.nb_start[i] as usize..self.nb_start[i + 1] as usize {
                let s = self.nb[k];
                if s.bond != NO_BOND {
                    continue;
                }
                let j = s.j as usize;
                let dist = self.periodic.image(p.position[j] - p.position[i]).length();
                let depth = p.radius[i] + p.radius[j] - dist;
                let allowed = tol * p.radius[i].min(p.radius[j]);
                if depth > allowed {
                    return Err(DemError::Overlap {
                        a: i,
                        b: j,
                        depth,
                        tolerance: allowed,
                    });
                }
            }
            for k in self.wl_start[i] as usize..self.wl_start[i + 1] as usize {
                let w = self.wl[k].wall as usize;
                let dist = (self.walls[w].nearest_point(p.position[i]) - p.position[i]).length();
                let depth = p.radius[i] - dist;
                let allowed = tol * p.radius[i];
                if depth > allowed {
                    return Err(DemError::WallOverlap {
                        particle: i,
                        wall: w,
                        depth,
                        tolerance: allowed,
                    });
                }
            }
        }
        Ok(())
    }

    /// Rebuilds the Verlet list (candidate pairs, wall candidates, reverse index), carrying the
    /// contact history of pairs that stay candidates.
    fn rebuild(&mut self) {
        let n = self.particles.len();
        self.rebuilds += 1;
        self.cells.build(&self.particles.position);
        // Intact bonds per lower particle, sorted by partner (bonds are sorted by (i, j)).
        let mut bond_start = vec![0u32; n + 1];
        for b in self.bonds.iter().filter(|b| !b.broken) {
            bond_start[b.i + 1] += 1;
        }
        for i in 0..n {
            bond_start[i + 1] += bond_start[i];
        }
        let intact: Vec<u32> = (0..self.bonds.len() as u32)
            .filter(|&b| !self.bonds[b as usize].broken)
            .collect();
        let skin = self.skin;
        let (cells, p, periodic, walls) =
            (&self.cells, &self.particles, self.periodic, &self.walls);
        let (old_start, old_nb, old_wl_start, old_wl) =
            (&self.nb_start, &self.nb, &self.wl_start, &self.wl);
        let bonds = &self.bonds;
        let zeta = self.prepared.zeta;
        let kn = self.prepared.kn;
        let chunks: Vec<RebuildChunk> = (0..n.div_ceil(GRAIN))
            .into_par_iter()
            .map(|c| {
                let (i0, i1) = (c * GRAIN, ((c + 1) * GRAIN).min(n));
                let mut counts = Vec::with_capacity(i1 - i0);
                let mut slots = Vec::new();
                let mut wcounts = Vec::with_capacity(i1 - i0);
                let mut wslots = Vec::new();
                let mut cand: Vec<(u32, u32)> = Vec::new();
                for i in i0..i1 {
                    cand.clear();
                    let xi = p.position[i];
                    let ri = p.radius[i];
                    cells.for_each_near(xi, |j| {
                        if j > i {
                            let cut = ri + p.radius[j] + skin;
                            if periodic.image(p.position[j] - xi).length_squared() < cut * cut {
                                cand.push((j as u32, NO_BOND));
                            }
                        }
                    });
                    for &b in &intact[bond_start[i] as usize..bond_start[i + 1] as usize] {
                        cand.push((bonds[b as usize].j as u32, b));
                    }
                    // Canonical order: by partner; a bonded entry wins over a plain duplicate.
                    cand.sort_unstable_by_key(|&(j, b)| (j, b != NO_BOND));
                    cand.dedup_by(|next, prev| {
                        if next.0 == prev.0 {
                            prev.1 = prev.1.min(next.1);
                            true
                        } else {
                            false
                        }
                    });
                    // Carry the history of surviving pairs (both lists sorted by partner).
                    let old = &old_nb[old_start[i] as usize..old_start[i + 1] as usize];
                    let mut o = 0;
                    for &(j, b) in &cand {
                        while o < old.len() && old[o].j < j {
                            o += 1;
                        }
                        let hist = if o < old.len()
                            && old[o].j == j
                            && old[o].bond == NO_BOND
                            && b == NO_BOND
                        {
                            old[o].hist
                        } else {
                            History::default()
                        };
                        let ju = j as usize;
                        let m_red = reduced_mass(p.mass[i], p.fixed[i], p.mass[ju], p.fixed[ju]);
                        slots.push(PairSlot {
                            j,
                            bond: b,
                            damp: lsd::dashpot(zeta, m_red, kn),
                            hist,
                        });
                    }
                    counts.push(cand.len() as u32);
                    // Walls.
                    let oldw = &old_wl[old_wl_start[i] as usize..old_wl_start[i + 1] as usize];
                    let mut nw = 0;
                    for (w, wall) in walls.iter().enumerate() {
                        let dist2 = (wall.nearest_point(xi) - xi).length_squared();
                        if dist2 < (ri + skin) * (ri + skin) {
                            let hist = oldw
                                .iter()
                                .find(|s| s.wall as usize == w)
                                .map_or(History::default(), |s| s.hist);
                            wslots.push(WallSlot {
                                wall: w as u32,
                                damp: lsd::dashpot(zeta, p.mass[i], kn),
                                hist,
                            });
                            nw += 1;
                        }
                    }
                    wcounts.push(nw);
                }
                (counts, slots, wcounts, wslots)
            })
            .collect();
        let mut nb = Vec::with_capacity(self.nb.len());
        let mut wl = Vec::with_capacity(self.wl.len());
        let mut i = 0;
        self.nb_start[0] = 0;
        self.wl_start[0] = 0;
        for (counts, slots, wcounts, wslots) in chunks {
            for (c, w) in counts.into_iter().zip(wcounts) {
                self.nb_start[i + 1] = self.nb_start[i] + c;
                self.wl_start[i + 1] = self.wl_start[i] + w;
                i += 1;
            }
            nb.extend(slots);
            wl.extend(wslots);
        }
        self.nb = nb;
        self.wl = wl;
        self.index_pairs();
        self.x_ref.clone_from(&self.particles.position);
    }

    /// The indices derived from the pair list `nb`: the pair loads' slots, the reverse index
    /// (for each particle, the pairs where it is the partner, in pair order) and each bond's
    /// slot. Called by `rebuild` and when a saved state is restored.
    fn index_pairs(&mut self) {
        let n = self.particles.len();
        self.pair_load.clear();
        self.pair_load.resize(self.nb.len(), PairLoad::default());
        // Reverse index: for each particle, the pairs where it is the partner, in pair order.
        self.rev_start.fill(0);
        for s in &self.nb {
            self.rev_start[s.j as usize + 1] += 1;
        }
        for i in 0..n {
            self.rev_start[i + 1] += self.rev_start[i];
        }
        self.rev.clear();
        self.rev.resize(self.nb.len(), 0);
        let mut next: Vec<u32> = self.rev_start[..n].to_vec();
        for (k, s) in self.nb.iter().enumerate() {
            let slot = &mut next[s.j as usize];
            self.rev[*slot as usize] = k as u32;
            *slot += 1;
        }
        self.bond_slot.fill(NO_BOND);
        for (k, s) in self.nb.iter().enumerate() {
            if s.bond != NO_BOND {
                self.bond_slot[s.bond as usize] = k as u32;
            }
        }
    }

    /// Pair, wall and bond forces at the current positions into `own_force`/`own_torque`
    /// (and `pair_load`), growing the springs by the drift over `dt`.
    fn compute_internal(&mut self, dt: f64) {
        let ctx = PairCtx {
            grain: step_grain(self.particles.len()),
            x: &self.particles.position,
            vh: &self.particles.velocity,
            vp: &self.vel_pred,
            wh: &self.particles.angular_velocity,
            r: &self.particles.radius,
            p: self.prepared,
            dt,
            periodic: self.periodic,
            walls: &self.walls,
            nb_start: &self.nb_start,
            wl_start: &self.wl_start,
        };
        let n = self.particles.len();
        pair_range(
            &ctx,
            0,
            n,
            &mut self.nb,
            &mut self.pair_load,
            &mut self.own_force,
            &mut self.own_torque,
            &mut self.wl,
        );
        self.compute_bonds(dt);
    }

    fn compute_bonds(&mut self, dt: f64) {
        let Some(law) = self.bond_law else { return };
        for b in 0..self.bonds.len() {
            let bond = &mut self.bonds[b];
            if bond.broken {
                continue;
            }
            let (i, j) = (bond.i, bond.j);
            let p = &self.particles;
            let kin = |k: usize| Kin {
                x: p.position[k],
                vh: p.velocity[k],
                vp: self.vel_pred[k],
                wh: p.angular_velocity[k],
                r: p.radius[k],
            };
            let (ki, kj) = (kin(i), kin(j));
            let d = self.periodic.image(kj.x - ki.x);
            let dist = d.length();
            let nrm = d / dist;
            let t = nrm.perp();
            let delta = bond.rest_distance_m - dist;
            let li = ki.r * dist / (ki.r + kj.r);
            let lj = dist - li;
            let mut broke = None;
            let mut min_overlap = bond.min_overlap_m;
            let fn_ = law.normal_force(delta, &mut min_overlap);
            let vt = (kj.vh - ki.vh).dot(t) - (ki.wh * li + kj.wh * lj);
            let xi = bond.tangential_m + vt * dt;
            let ft = law.tangential_stiffness_n_per_m * xi;
            match fn_ {
                None => broke = Some(BreakMode::Tension),
                Some(f) => {
                    if ft.abs() > law.shear_strength_n + law.friction * f.max(0.0) {
                        broke = Some(BreakMode::Shear);
                    }
                }
            }
            if let Some(mode) = broke {
                bond.broken = true;
                bond.normal_force_n = 0.0;
                bond.tangential_force_n = 0.0;
                self.breakages.push(Breakage {
                    time_s: self.time + dt,
                    particles: (i, j),
                    position: ki.x + li * nrm,
                    mode,
                });
                let slot = self.bond_slot[b];
                if slot != NO_BOND {
                    self.nb[slot as usize].bond = NO_BOND;
                    self.nb[slot as usize].hist = History::default();
                }
                continue;
            }
            let f = fn_.unwrap_or(0.0);
            bond.min_overlap_m = min_overlap;
            bond.tangential_m = xi;
            bond.normal_force_n = f;
            bond.tangential_force_n = ft;
            let rot = (self.particles.angle[j] - self.particles.angle[i]) - bond.rest_rotation_rad;
            let tr = self.bond_kr[b] * rot;
            // The dashpots on the relative velocity at this time (the predicted velocities, as
            // the contacts' dashpots), normal, tangential and rotational; not counted towards
            // breaking. The rotational one, c = 2ζ√(k_r I*), damps the mode in which a pair
            // counter-rotates without slip at the bond: there the normal and tangential
            // dashpots see nothing, and the undamped k_r spring (a period far below the fluid
            // step for silt's grains) let such pairs spin up to thousands of rad/s.
            let trd = if law.damping_ratio > 0.0 {
                let ii = p.inertia[i] + p.added_inertia[i];
                let ij = p.inertia[j] + p.added_inertia[j];
                let i_star = ii * ij / (ii + ij);
                2.0 * law.damping_ratio
                    * (self.bond_kr[b] * i_star).sqrt()
                    * (self.angvel_pred[j] - self.angvel_pred[i])
            } else {
                0.0
            };
            let tr = tr + trd;
            let (fd, ftd) = if law.damping_ratio > 0.0 {
                let (mi, mj) = (p.mass[i] + p.added_mass[i], p.mass[j] + p.added_mass[j]);
                let m_star = mi * mj / (mi + mj);
                let dv = kj.vp - ki.vp;
                let (wi, wj) = (self.angvel_pred[i], self.angvel_pred[j]);
                let vn = dv.dot(nrm);
                let vtp = dv.dot(t) - (wi * li + wj * lj);
                let c = |k: f64| 2.0 * law.damping_ratio * (k * m_star).sqrt();
                (
                    c(law.normal_stiffness_n_per_m) * vn,
                    c(law.tangential_stiffness_n_per_m) * vtp,
                )
            } else {
                (0.0, 0.0)
            };
            let force = (fd - f) * nrm + (ft + ftd) * t;
            self.own_force[i] += force;
            self.own_force[j] -= force;
            self.own_torque[i] += li * (ft + ftd) + tr;
            self.own_torque[j] += lj * (ft + ftd) - tr;
        }
    }

    /// Sums each particle's loads (own pairs, reverse pairs, external, extra, damping), stores
    /// them and, when `kick` is set, applies the closing half kick over `dt`.
    fn gather_and_kick(&mut self, dt: f64, kick: bool) {
        let alpha = self.config.global_damping_per_s;
        let grain = step_grain(self.force.len());
        let (rev_start, rev, pair_load) = (&self.rev_start, &self.rev, &self.pair_load);
        let (own_f, own_t) = (&self.own_force, &self.own_torque);
        let ext = &self.ext;
        let p = &mut self.particles;
        let (vp, wp) = (&self.vel_pred, &self.angvel_pred);
        let (mass, inertia) = (&p.mass, &p.inertia);
        let (xf, xt) = (&p.extra_force, &p.extra_torque);
        let (inv_m, inv_i) = (&self.inv_mass, &self.inv_inertia);
        let h = if kick { 0.5 * dt } else { 0.0 };
        let has_extra = self.has_extra;
        self.force
            .par_chunks_mut(grain)
            .zip(self.torque.par_chunks_mut(grain))
            .zip(p.velocity.par_chunks_mut(grain))
            .zip(p.angular_velocity.par_chunks_mut(grain))
            .enumerate()
            .for_each(|(c, (((fs, ts), vs), ws))| {
                let base = c * grain;
                let end = base + fs.len();
                let lin = own_f[base..end]
                    .iter()
                    .zip(&ext.force[base..end])
                    .zip(&xf[base..end])
                    .zip(&mass[base..end])
                    .zip(&vp[base..end])
                    .zip(&inv_m[base..end]);
                let ang = own_t[base..end]
                    .iter()
                    .zip(&ext.torque[base..end])
                    .zip(&xt[base..end])
                    .zip(&inertia[base..end])
                    .zip(&wp[base..end])
                    .zip(&inv_i[base..end]);
                let starts = rev_start[base..=end].windows(2);
                let outs = fs
                    .iter_mut()
                    .zip(ts.iter_mut())
                    .zip(vs.iter_mut())
                    .zip(ws.iter_mut());
                for (
                    (((((((of, ef), xfi), m), vpi), im), (((((ot, et), xti), ii_), wpi), ii)), se),
                    (((f_out, t_out), v), w),
                ) in lin.zip(ang).zip(starts).zip(outs)
                {
                    let mut f = *of;
                    let mut t = *ot;
                    for &k in &rev[se[0] as usize..se[1] as usize] {
                        let l = &pair_load[k as usize];
                        f -= l.force;
                        t += l.torque_2;
                    }
                    f += *ef;
                    t += *et;
                    // Only read what is in use: the zipped references cost nothing untouched.
                    if has_extra {
                        f += *xfi;
                        t += *xti;
                    }
                    if alpha > 0.0 {
                        f -= alpha * *m * *vpi;
                        t -= alpha * *ii_ * *wpi;
                    }
                    *f_out = f;
                    *t_out = t;
                    *v += f * (h * *im);
                    *w += t * (h * *ii);
                }
            });
    }

    /// First half kick and drift; fills the predicted velocities.
    /// Returns the largest displacement since the last rebuild, or the first non-finite particle.
    fn kick_drift(&mut self, dt: f64) -> Result<f64, usize> {
        let grain = step_grain(self.force.len());
        let p = &mut self.particles;
        let (force, torque) = (&self.force, &self.torque);
        let (inv_m, inv_i) = (&self.inv_mass, &self.inv_inertia);
        let (min, max) = (self.config.domain.min, self.config.domain.max);
        let periodic = self.periodic;
        let x_ref = &self.x_ref;
        let h = 0.5 * dt;
        let result = p
            .position
            .par_chunks_mut(grain)
            .zip(p.velocity.par_chunks_mut(grain))
            .zip(p.angle.par_chunks_mut(grain))
            .zip(p.angular_velocity.par_chunks_mut(grain))
            .zip(self.vel_pred.par_chunks_mut(grain))
            .zip(self.angvel_pred.par_chunks_mut(grain))
            .enumerate()
            .map(|(c, (((((xs, vs), ths), ws), vps), wps))| {
                let base = c * grain;
                let end = base + xs.len();
                let mut worst = 0.0f64;
                let mut bad = usize::MAX;
                let inputs = force[base..end]
                    .iter()
                    .zip(&torque[base..end])
                    .zip(&inv_m[base..end])
                    .zip(&inv_i[base..end])
                    .zip(&x_ref[base..end]);
                let outputs = xs
                    .iter_mut()
                    .zip(vs.iter_mut())
                    .zip(ths.iter_mut())
                    .zip(ws.iter_mut())
                    .zip(vps.iter_mut())
                    .zip(wps.iter_mut());
                for (o, (((((f, t), im), ii), xr), (((((x, v), th), w), vp), wp))) in
                    inputs.zip(outputs).enumerate()
                {
                    // Fixed particles have zero inverse mass: their velocity stays prescribed.
                    let a = *f * *im;
                    let alpha = *t * *ii;
                    let vh = *v + h * a;
                    let wh = *w + h * alpha;
                    let mut xn = *x + dt * vh;
                    if periodic.on[0] {
                        if xn.x < min.x {
                            xn.x += periodic.len.x;
                        } else if xn.x >= max.x {
                            xn.x -= periodic.len.x;
                        }
                    }
                    if periodic.on[1] {
                        if xn.y < min.y {
                            xn.y += periodic.len.y;
                        } else if xn.y >= max.y {
                            xn.y -= periodic.len.y;
                        }
                    }
                    *x = xn;
                    *v = vh;
                    *w = wh;
                    *th += dt * wh;
                    *vp = vh + h * a;
                    *wp = wh + h * alpha;
                    let disp = periodic.image(xn - *xr).length_squared();
                    if !(disp.is_finite() && wh.is_finite()) && bad == usize::MAX {
                        bad = base + o;
                    }
                    worst = worst.max(disp);
                }
                (worst, bad)
            })
            .reduce(|| (0.0, usize::MAX), |a, b| (a.0.max(b.0), a.1.min(b.1)));
        if result.1 != usize::MAX {
            Err(result.1)
        } else {
            Ok(result.0.sqrt())
        }
    }

    fn advance_one<S: ForceSource + ?Sized>(
        &mut self,
        dt: f64,
        sources: Option<&mut S>,
    ) -> Result<(), DemError> {
        if self.dirty {
            self.refresh_after_edit();
        }
        let disp = self.kick_drift(dt).map_err(|particle| DemError::Diverged {
            step: self.steps + 1,
            time_s: self.time + dt,
            particle,
        })?;
        if disp > 0.5 * self.skin {
            self.rebuild();
        }
        self.compute_internal(dt);
        if let Some(f) = sources {
            self.ext.clear();
            let view = BodyView::new(
                &self.particles.position,
                &self.vel_pred,
                &self.angvel_pred,
                &self.particles.radius,
                &self.particles.mass,
            );
            f.accumulate(self.time + dt, &view, &mut self.ext);
        }
        self.gather_and_kick(dt, true);
        self.time += dt;
        self.steps += 1;
        Ok(())
    }

    /// Replaces the external part of the stored forces by `self.ext` (what the next kick uses).
    fn swap_in_ext(&mut self) {
        for i in 0..self.force.len() {
            self.force[i] += self.ext.force[i] - self.last_ext.force[i];
            self.torque[i] += self.ext.torque[i] - self.last_ext.torque[i];
        }
        self.last_ext.clone_from(&self.ext);
    }

    /// One step of Δt ([`Dem::dt_s`]) with `sources` evaluated at the new positions every step.
    /// Sources see the positions at t + Δt and the predicted velocities v* (second-order
    /// accurate at t + Δt), as the dashpots do.
    ///
    /// Fails only if the state becomes non-finite ([`DemError::Diverged`]).
    pub fn step(&mut self, sources: &mut impl ForceSource) -> Result<(), DemError> {
        if !self.sources_primed {
            self.eval_sources_now(sources);
            self.swap_in_ext();
            self.sources_primed = true;
        }
        let dt = self.dt;
        self.advance_one(dt, Some(sources))?;
        std::mem::swap(&mut self.ext, &mut self.last_ext);
        Ok(())
    }

    fn eval_sources_now(&mut self, sources: &mut impl ForceSource) {
        self.ext.clear();
        let view = BodyView::new(
            &self.particles.position,
            &self.particles.velocity,
            &self.particles.angular_velocity,
            &self.particles.radius,
            &self.particles.mass,
        );
        sources.accumulate(self.time, &view, &mut self.ext);
    }

    /// Advances by an outer step `dt_outer` (s) with ⌈dt_outer/Δt⌉ equal stable sub-steps,
    /// `sources` evaluated once at the start and held over all of them (PHYSICS.md §3: the
    /// hydrodynamic force of one fluid step). Contacts and bonds are recomputed every sub-step.
    /// Returns the number of sub-steps.
    pub fn advance(
        &mut self,
        dt_outer: f64,
        sources: &mut impl ForceSource,
    ) -> Result<usize, DemError> {
        lsd::positive("outer step (s)", dt_outer)?;
        let n_sub = ((dt_outer / self.dt) * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let dt = dt_outer / n_sub as f64;
        self.eval_sources_now(sources);
        self.swap_in_ext();
        self.sources_primed = true;
        for _ in 0..n_sub {
            self.advance_one::<()>(dt, None)?;
        }
        Ok(n_sub)
    }

    /// The time step Δt (s).
    pub fn dt_s(&self) -> f64 {
        self.dt
    }

    /// The critical step and its limiting mode.
    pub fn critical_step(&self) -> CriticalStep {
        self.critical
    }

    /// The simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time
    }

    /// The number of steps (sub-steps) taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// How often the Verlet list was rebuilt.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    /// Changes the global damping rate (1/s, ≥ 0), e.g. to settle a bed and then measure.
    pub fn set_global_damping_per_s(&mut self, rate: f64) -> Result<(), DemError> {
        if !(rate >= 0.0 && rate.is_finite()) {
            return Err(DemError::OutOfRange {
                what: "global damping rate (1/s)",
                value: rate,
                lo: 0.0,
                hi: f64::INFINITY,
                fix: "use 0 for none",
            });
        }
        self.config.global_damping_per_s = rate;
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &DemConfig {
        &self.config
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
        self.dirty = true;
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
                self.inv_mass[i] = 1.0 / (self.particles.mass[i] + mass[i]);
                self.inv_inertia[i] = 1.0 / (self.particles.inertia[i] + inertia[i]);
            }
        }
        Ok(())
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The bonds (broken ones included, flagged).
    pub fn bonds(&self) -> &[Bond] {
        &self.bonds
    }

    /// Every bond breakage so far, in order.
    pub fn breakages(&self) -> &[Breakage] {
        &self.breakages
    }

    /// Total force on each particle at the current time (N), all contributions included.
    pub fn forces(&self) -> &[DVec2] {
        &self.force
    }

    /// Total torque on each particle at the current time (N·m).
    pub fn torques(&self) -> &[f64] {
        &self.torque
    }

    /// The touching unbonded pairs (i < j, overlap ≥ 0) in canonical order.
    pub fn touching_pairs(&self) -> Vec<(usize, usize)> {
        let p = &self.particles;
        let mut out = Vec::new();
        for i in 0..p.len() {
            for s in &self.nb[self.nb_start[i] as usize..self.nb_start[i + 1] as usize] {
                let j = s.j as usize;
                let dist = self.periodic.image(p.position[j] - p.position[i]).length();
                if s.bond == NO_BOND && dist <= p.radius[i] + p.radius[j] {
                    out.push((i, j));
                }
            }
        }
        out
    }

    /// The number of touching unbonded pairs (overlap ≥ 0), wall contacts excluded.
    pub fn contact_count(&self) -> usize {
        let p = &self.particles;
        let mut count = 0;
        for i in 0..p.len() {
            for s in &self.nb[self.nb_start[i] as usize..self.nb_start[i + 1] as usize] {
                let j = s.j as usize;
                let dist = self.periodic.image(p.position[j] - p.position[i]).length();
                if s.bond == NO_BOND && dist <= p.radius[i] + p.radius[j] {
                    count += 1;
                }
            }
        }
        count
    }

    /// The largest overlap of an unbonded pair or wall contact as a fraction of the smaller
    /// radius.
    pub fn max_overlap_ratio(&self) -> f64 {
        let p = &self.particles;
        let mut worst = 0.0f64;
        for i in 0..p.len() {
            for s in &self.nb[self.nb_start[i] as usize..self.nb_start[i + 1] as usize] {
                let j = s.j as usize;
                let dist = self.periodic.image(p.position[j] - p.position[i]).length();
                if s.bond == NO_BOND {
                    worst = worst
                        .max((p.radius[i] + p.radius[j] - dist) / p.radius[i].min(p.radius[j]));
                }
            }
            for s in &self.wl[self.wl_start[i] as usize..self.wl_start[i + 1] as usize] {
                let d = (self.walls[s.wall as usize].nearest_point(p.position[i]) - p.position[i])
                    .length();
                worst = worst.max((p.radius[i] - d) / p.radius[i]);
            }
        }
        worst
    }

    /// Elastic energy stored in contacts and bonds at the current positions (J): ½k_nδ² of
    /// touching pairs and walls, ½ξ²k_t and the rolling spring, and for bonds ½K_n^b δ² (the
    /// secant ½Fδ once softened), ½K_t^b ξ², ½k_r Δθ².
    pub fn elastic_energy(&self) -> f64 {
        let p = &self.particles;
        let pr = &self.prepared;
        let mut e = 0.0;
        let spring = |delta: f64, h: &History, r_eff: f64| {
            let mut e = 0.5 * pr.kn * delta * delta + 0.5 * pr.kt * h.tangential_m.powi(2);
            if pr.mu_roll > 0.0 {
                e += 0.5 * pr.kt * r_eff * r_eff * h.rolling_rad.powi(2);
            }
            e
        };
        for i in 0..p.len() {
            for s in &self.nb[self.nb_start[i] as usize..self.nb_start[i + 1] as usize] {
                let j = s.j as usize;
                let dist = self.periodic.image(p.position[j] - p.position[i]).length();
                let delta = p.radius[i] + p.radius[j] - dist;
                if s.bond == NO_BOND && delta >= 0.0 {
                    let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                    e += spring(delta, &s.hist, r_eff);
                }
            }
            for s in &self.wl[self.wl_start[i] as usize..self.wl_start[i + 1] as usize] {
                let d = (self.walls[s.wall as usize].nearest_point(p.position[i]) - p.position[i])
                    .length();
                let delta = p.radius[i] - d;
                if delta >= 0.0 {
                    e += spring(delta, &s.hist, p.radius[i]);
                }
            }
        }
        if let Some(law) = &self.bond_law {
            for (b, bond) in self.bonds.iter().enumerate().filter(|(_, b)| !b.broken) {
                let dist = self
                    .periodic
                    .image(p.position[bond.j] - p.position[bond.i])
                    .length();
                let delta = bond.rest_distance_m - dist;
                e += 0.5 * bond.normal_force_n * delta;
                e += 0.5 * law.tangential_stiffness_n_per_m * bond.tangential_m.powi(2);
                let rot = p.angle[bond.j] - p.angle[bond.i] - bond.rest_rotation_rad;
                e += 0.5 * self.bond_kr[b] * rot * rot;
            }
        }
        e
    }
}

struct PairCtx<'a> {
    grain: usize,
    x: &'a [DVec2],
    vh: &'a [DVec2],
    vp: &'a [DVec2],
    wh: &'a [f64],
    r: &'a [f64],
    p: Prepared,
    dt: f64,
    periodic: Periodic,
    walls: &'a [Wall],
    nb_start: &'a [u32],
    wl_start: &'a [u32],
}

/// Pair and wall forces of particles `i0..i1`; the slices start at those particles' first
/// pair, wall slot and particle. Splits in halves with `rayon::join` down to `ctx.grain`.
#[allow(clippy::too_many_arguments)] // the disjoint output slices are split together
fn pair_range(
    ctx: &PairCtx<'_>,
    i0: usize,
    i1: usize,
    nb: &mut [PairSlot],
    loads: &mut [PairLoad],
    own_f: &mut [DVec2],
    own_t: &mut [f64],
    wl: &mut [WallSlot],
) {
    if i1 - i0 > ctx.grain {
        let mid = i0 + (i1 - i0) / 2;
        let kp = (ctx.nb_start[mid] - ctx.nb_start[i0]) as usize;
        let kw = (ctx.wl_start[mid] - ctx.wl_start[i0]) as usize;
        let (nb_a, nb_b) = nb.split_at_mut(kp);
        let (ld_a, ld_b) = loads.split_at_mut(kp);
        let (of_a, of_b) = own_f.split_at_mut(mid - i0);
        let (ot_a, ot_b) = own_t.split_at_mut(mid - i0);
        let (wl_a, wl_b) = wl.split_at_mut(kw);
        rayon::join(
            || pair_range(ctx, i0, mid, nb_a, ld_a, of_a, ot_a, wl_a),
            || pair_range(ctx, mid, i1, nb_b, ld_b, of_b, ot_b, wl_b),
        );
        return;
    }
    let base = ctx.nb_start[i0] as usize;
    let wbase = ctx.wl_start[i0] as usize;
    let kin = |k: usize| Kin {
        x: ctx.x[k],
        vh: ctx.vh[k],
        vp: ctx.vp[k],
        wh: ctx.wh[k],
        r: ctx.r[k],
    };
    let (dt, p) = (ctx.dt, &ctx.p);
    for (o, (of, ot)) in own_f.iter_mut().zip(own_t.iter_mut()).enumerate() {
        let i = i0 + o;
        let a = kin(i);
        let mut f = DVec2::ZERO;
        let mut tq = 0.0;
        let (s, e) = (
            ctx.nb_start[i] as usize - base,
            ctx.nb_start[i + 1] as usize - base,
        );
        for (slot, load) in nb[s..e].iter_mut().zip(loads[s..e].iter_mut()) {
            if slot.bond != NO_BOND {
                *load = PairLoad::default();
                continue;
            }
            let b = &kin(slot.j as usize);
            let d = ctx.periodic.image(b.x - a.x);
            let dist2 = d.length_squared();
            let rs = a.r + b.r;
            if dist2 > rs * rs {
                if slot.hist != History::default() {
                    slot.hist = History::default();
                }
                *load = PairLoad::default();
                continue;
            }
            let dist = dist2.sqrt();
            let n = d * dist.recip();
            let delta = rs - dist;
            let l = lsd::evaluate(
                p,
                &mut slot.hist,
                n,
                delta,
                a.r - 0.5 * delta,
                b.r - 0.5 * delta,
                slot.damp,
                a.r * b.r / rs,
                dt,
                b.vh - a.vh,
                (a.wh, b.wh),
                b.vp - a.vp,
            );
            f += l.force;
            tq += l.torque_1;
            *load = l;
        }
        let (s, e) = (
            ctx.wl_start[i] as usize - wbase,
            ctx.wl_start[i + 1] as usize - wbase,
        );
        for slot in wl[s..e].iter_mut() {
            let q = ctx.walls[slot.wall as usize].nearest_point(a.x);
            let d = q - a.x;
            let dist2 = d.length_squared();
            if dist2 > a.r * a.r {
                slot.hist = History::default();
                continue;
            }
            let dist = dist2.sqrt();
            let n = d * dist.recip();
            let delta = a.r - dist;
            let l = lsd::evaluate(
                p,
                &mut slot.hist,
                n,
                delta,
                a.r - delta,
                0.0,
                slot.damp,
                a.r,
                dt,
                -a.vh,
                (a.wh, 0.0),
                -a.vp,
            );
            f += l.force;
            tq += l.torque_1;
        }
        *of = f;
        *ot = tq;
    }
}
