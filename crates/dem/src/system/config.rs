//! The system's settings: the domain, the time-step choice, [`DemConfig`] and how bonds are
//! created ([`BondCreation`]), with the checks [`Dem::new`](super::Dem::new) makes on them.

use crate::bond::BondLaw;
use crate::contact::ContactLaw;
use crate::contact::linear_spring_dashpot as lsd;
use crate::error::DemError;
use crate::particles::Particles;
use glam::DVec2;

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
#[non_exhaustive]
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
#[non_exhaustive]
pub enum BondCreation {
    /// No bonds. The default.
    #[default]
    None,
    /// Bond every pair whose surfaces are closer than `gap_m` (m) (the silt set-up).
    ///
    /// **Limit: 0 ≤ `gap_m` ≤ R_max**, the largest radius of the particles; a larger gap is
    /// refused with [`DemError::OutOfRange`] (its `hi` is R_max). Why: a bond stands for a
    /// cement bridge between grains that touch or nearly touch (its width is 2 min(R₁, R₂),
    /// see [`crate::bond::strain_softening`]); across a gap wider than a grain it would be a
    /// beam, which the law does not describe. The limit also bounds the cost: bonded centres
    /// are then at most 3 R_max apart, so each grain has a bounded number of bond partners
    /// (at most ⌊(π/√12)((3R_max + R_min)/R_min)²⌋ − 1 for non-overlapping disks) and the bond
    /// search's cells stay at most 3 R_max wide. Without it, a gap of the domain's size
    /// bonded every pair (≈ 245 000 bonds for 700 grains): an O(N²) search, and O(N²) bond
    /// forces and Verlet candidates every step (bonded pairs always are candidates).
    GapTolerance {
        /// The largest surface gap bonded (m, in [0, R_max]).
        gap_m: f64,
    },
    /// Bond exactly these pairs (their cost is linear in their number; no gap limit).
    Explicit {
        /// Particle index pairs.
        pairs: Vec<(usize, usize)>,
    },
    /// Bond exactly these pairs, as [`BondCreation::Explicit`], but a pair that overlaps keeps
    /// the compression its contact carried: its bond's rest distance is R_i + R_j, not the
    /// centre distance, as a cement bridge formed under load does. A packing settled under its
    /// weight and then bonded so keeps carrying that weight; bonded at their distances, its
    /// overlapped pairs would start unloaded and the packing would drop onto its bonds.
    /// Pairs with a gap start unloaded at their distance.
    ExplicitUnderLoad {
        /// Particle index pairs.
        pairs: Vec<(usize, usize)>,
    },
}

/// Checks a global damping rate (1/s): finite and not negative.
pub(super) fn check_global_damping(rate: f64) -> Result<(), DemError> {
    if !(rate >= 0.0 && rate.is_finite()) {
        return Err(DemError::OutOfRange {
            what: "global damping rate (1/s)",
            value: rate,
            lo: 0.0,
            hi: f64::INFINITY,
            fix: "use 0 for none",
        });
    }
    Ok(())
}

/// The checks of the laws, the particles and the settings that do not need the neighbour
/// range: the laws' parameters, the particles, the global damping, the skin, the overlap
/// tolerance, the domain, and every particle inside it (in this order: the first failure is
/// reported).
pub(super) fn check(config: &DemConfig, particles: &Particles) -> Result<(), DemError> {
    config.contact.validate()?;
    if let Some(b) = &config.bond {
        b.validate()?;
    }
    particles.validate()?;
    check_global_damping(config.global_damping_per_s)?;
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
    for i in 0..particles.len() {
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
    Ok(())
}
