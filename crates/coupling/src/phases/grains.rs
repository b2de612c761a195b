//! The grain phase: the DEM skeleton built from a scene (explicit grains and a seeded packing,
//! bonds between initially close grains, contact walls at the domain's wall edges), and what
//! the coupling holds for it over a fluid step.

use super::settle::{SettleReport, settle_packing};
use crate::divergence::SimulationError;
use crate::scene::{BondLaw as SceneBondLaw, EdgePair, Scene, Settle};
use ebullition_dem::packing::{Obstacle, PackingSpec, PackingTarget, generate};
use ebullition_dem::{
    Bond, BondCreation, BondLaw, ContactLaw, Dem, DemConfig, Domain, GravityBuoyancy, Loads,
    Particles, RollingResistance, Softening, TimeStep, Volume, Wall, critical_step,
};
use ebullition_ibm::AccelerationHistory;
use glam::DVec2;

/// Bodies lighter than this many times the fluid are "light" (docs/model.md §2: explicit coupling
/// fails below about 1.2); the divergence check names the virtual mass for them.
pub const LIGHT_BODY_RATIO: f64 = 1.2;

/// The grains and their coupling state (SI units).
#[derive(Clone, Debug)]
pub struct GrainPhase {
    /// The DEM system (particles, contacts with history, bonds, breakages).
    pub dem: Dem,
    /// (ρ_s − ρ_f) V g on every grain, evaluated every sub-step.
    pub gravity: GravityBuoyancy,
    /// The fluid load held over the sub-steps of this fluid step (N, N·m): the filtered marker
    /// reaction plus the internal-fluid term.
    pub held: Loads,
    /// The filtered marker reaction alone (N, N·m): the part the fluid gave.
    pub marker: Loads,
    /// The unfiltered marker reaction and internal term of the previous step (for the
    /// two-step mean); `None` before the first step.
    pub previous: Option<(Loads, Loads)>,
    /// Whether the grains carry the virtual mass (with a fluid and C_V > 0: every immersed
    /// grain, heavy ones too; see docs/journal/2026-12-coupling.md, "Virtual mass on every body").
    pub virtual_mass: bool,
    /// The explicit virtual-mass force and torque m_V a_ex, I_V α_ex held over the coming fluid
    /// step (N, N·m).
    pub virtual_load: Loads,
    /// Acceleration history per grain (for the virtual mass).
    pub history: Vec<AccelerationHistory>,
    /// Whether each grain started in the lower half of the domain.
    pub initial_lower: Vec<bool>,
    /// The fluid step of each DEM breakage (parallel to `dem.breakages()`).
    pub breakage_steps: Vec<u64>,
    /// Hydraulic radius factor κ (the markers sit at κR).
    pub kappa: f64,
    /// Velocities and angular velocities at the start of the fluid step (scratch for the
    /// acceleration history of the virtual mass).
    pub start_velocity: Vec<(DVec2, f64)>,
    /// Whether the grains take the fluid's instantaneous response implicitly: with a fluid,
    /// `ibm.implicit_added_mass` and grains lighter than [`LIGHT_BODY_RATIO`] ρ_f (heavier
    /// grains are stable with the explicit coupling and the virtual mass, and a packing's
    /// responses overlap: see docs/journal/2026-12-coupling.md); see [`ebullition_ibm::RigidResponse`].
    pub implicit: bool,
    /// The virtual mass's added mass and inertia per grain (kg, kg·m²; zero without it): the
    /// part of the added mass that does not change from step to step.
    pub base_added: Vec<(f64, f64)>,
    /// The implicit added mass K = −J Δt of this step per grain, SI, `[row][mode]` (see
    /// `BubblePhase::response_mass`).
    pub response_mass: Vec<[[f64; 3]; 3]>,
    /// The part of −K δV the sub-cycle's diagonal added mass did not give (cross terms, and
    /// K_xx ≠ K_yy near a wall), as a load over the next fluid step (N, N·m): the fluid got it
    /// in full within the step, the grain one step later.
    pub implicit_carry: Loads,
    /// Whether the grains are on partially saturated cells (`[coupling] grains = "psm"`; the
    /// simulation's `SolidBodies`) rather than on the immersed boundary.
    pub on_cells: bool,
    /// What the packing's settling did before the run (`packing.settle = "dry"`).
    pub settled: Option<SettleReport>,
}

/// The grains of a scene: the explicit ones first, then the packing (which keeps the explicit
/// grains and every bubble, with the packing's gap, free).
pub fn grain_particles(scene: &Scene) -> Result<Particles, SimulationError> {
    let dem = scene.dem.as_ref().ok_or_else(|| SimulationError::Scene {
        key: "dem".into(),
        message: "is required when the scene has grains".into(),
    })?;
    let b = scene.domain.thickness;
    let mut particles = Particles::new(b);
    for g in &scene.grain {
        particles.push_disk(
            DVec2::new(g.x, g.y),
            g.radius,
            g.density.unwrap_or(dem.density),
        );
        let k = particles.len() - 1;
        particles.velocity[k] = DVec2::from(g.velocity);
        particles.angular_velocity[k] = g.spin;
        particles.fixed[k] = g.fixed;
    }
    if let Some(spec) = packing_spec(scene, dem.density) {
        let packed = generate(&spec)?;
        for k in 0..packed.len() {
            particles.push_disk(packed.position[k], packed.radius[k], dem.density);
        }
    }
    Ok(particles)
}

/// The packing spec of a scene's `[packing]` (none without one, or with a count of 0): the
/// region (the whole domain by default), the count, the gap, and every bubble and explicit
/// grain as an obstacle with the packing's gap; `density` is the grains' (kg/m³).
pub fn packing_spec(scene: &Scene, density: f64) -> Option<PackingSpec> {
    let p = scene.packing.as_ref().filter(|p| p.count > 0)?;
    let b = scene.domain.thickness;
    let [x0, y0, x1, y1] = p
        .region
        .unwrap_or([0.0, 0.0, scene.domain.width, scene.domain.height]);
    let mut obstacles: Vec<Obstacle> = scene
        .bubble
        .iter()
        .map(|bb| Obstacle {
            centre: DVec2::new(bb.x, bb.y),
            radius_m: bb.radius * (1.0 + p.gap),
        })
        .collect();
    obstacles.extend(scene.grain.iter().map(|g| Obstacle {
        centre: DVec2::new(g.x, g.y),
        radius_m: g.radius * (1.0 + p.gap),
    }));
    Some(PackingSpec {
        target: PackingTarget::Count {
            count: p.count as usize,
        },
        gap_fraction: p.gap,
        obstacles,
        thickness_m: b,
        ..PackingSpec::new(
            DVec2::new(x0, y0),
            DVec2::new(x1, y1),
            p.radius_min,
            p.radius_max,
            density,
            p.seed,
        )
    })
}

/// The bonded pairs: surfaces closer than `gap_tolerance` × the smaller radius, in canonical
/// order (i < j, sorted). O(N²) once at build time (823 silt grains: 0.3 M pair tests).
pub fn bond_pairs(particles: &Particles, gap_tolerance: f64) -> Vec<(usize, usize)> {
    let n = particles.len();
    let mut pairs = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            let (ri, rj) = (particles.radius[i], particles.radius[j]);
            let d = (particles.position[j] - particles.position[i]).length();
            if d - ri - rj < gap_tolerance * ri.min(rj) {
                pairs.push((i, j));
            }
        }
    }
    pairs
}

/// The contact walls of the domain's wall and flow edges (bottom, right, top, left of the
/// box, those of periodic pairs left out).
pub fn domain_walls(scene: &Scene) -> Vec<Wall> {
    let d = &scene.domain;
    let all = Wall::axis_aligned_box(DVec2::ZERO, DVec2::new(d.width, d.height));
    let y_walls = !d.y_edges.is_periodic();
    let x_walls = !d.x_edges.is_periodic();
    [
        (all[0], y_walls),
        (all[1], x_walls),
        (all[2], y_walls),
        (all[3], x_walls),
    ]
    .into_iter()
    .filter_map(|(w, keep)| keep.then_some(w))
    .collect()
}

/// The DEM configuration of a scene, without its time step.
pub fn dem_config(scene: &Scene) -> Option<DemConfig> {
    let d = scene.dem.as_ref()?;
    let mut config = DemConfig::new(Domain {
        min: DVec2::ZERO,
        max: DVec2::new(scene.domain.width, scene.domain.height),
        periodic_x: scene.domain.x_edges == EdgePair::Periodic,
        periodic_y: scene.domain.y_edges == EdgePair::Periodic,
    });
    config.contact = ContactLaw {
        normal_stiffness_n_per_m: d.normal_stiffness,
        tangential_stiffness_n_per_m: d.tangential_stiffness,
        restitution: d.restitution,
        friction: d.friction,
        rolling: RollingResistance::None,
    };
    config.bond = scene.bonds.as_ref().map(|b| BondLaw {
        normal_stiffness_n_per_m: b.normal_stiffness,
        tangential_stiffness_n_per_m: b.tangential_stiffness,
        tensile_strength_n: b.tensile_strength,
        shear_strength_n: b.shear_strength,
        softening: match b.law {
            SceneBondLaw::Brittle => Softening::Brittle,
            SceneBondLaw::Softening => Softening::Linear {
                stiffness_n_per_m: b.softening_stiffness.unwrap_or(b.normal_stiffness),
            },
        },
        friction: d.friction,
        width_factor: 1.0,
        damping_ratio: b.damping_ratio,
    });
    config.global_damping_per_s = d.global_damping;
    Some(config)
}

/// Whether the grains of `scene` take the implicit added mass: with a fluid,
/// `ibm.implicit_added_mass`, and grains lighter than [`LIGHT_BODY_RATIO`] ρ_f.
pub fn implicit_grains(scene: &Scene) -> bool {
    scene.lattice.is_some()
        && scene.ibm.implicit_added_mass
        && lightest_grain_density(scene)
            .is_some_and(|rho| rho / scene.fluid.density < LIGHT_BODY_RATIO)
}

/// The smallest density of the scene's grains that move (kg/m³): `dem.density`, or a grain's
/// own where it is lower; fixed grains are left out, as they never answer a load. `None`
/// without grains that move or without `[dem]`.
pub fn lightest_grain_density(scene: &Scene) -> Option<f64> {
    let dem = scene.dem.as_ref()?;
    let packed = scene.packing.as_ref().is_some_and(|p| p.count > 0);
    let own = scene
        .grain
        .iter()
        .filter(|g| !g.fixed)
        .map(|g| g.density.unwrap_or(dem.density));
    own.chain(packed.then_some(dem.density)).reduce(f64::min)
}

/// What the grain phase needs before the sub-step is known: particles (with the virtual mass's
/// added mass and inertia), bonds, walls, the configuration, and the grains' own critical step (s).
pub struct GrainDraft {
    /// The particles.
    pub particles: Particles,
    /// The bonded pairs.
    pub bonds: Vec<(usize, usize)>,
    /// The walls.
    pub walls: Vec<Wall>,
    /// The configuration (time step still to be set).
    pub config: DemConfig,
    /// Whether the grains carry the virtual mass.
    pub virtual_mass: bool,
    /// 2/ω_max of grain–grain, grain–wall contacts and bonds (s).
    pub critical_s: f64,
    /// What the packing's settling did (`packing.settle = "dry"`), before the bonds were made.
    pub settled: Option<SettleReport>,
}

impl GrainDraft {
    /// Draws the grains of `scene`; `None` without grains.
    pub fn new(scene: &Scene) -> Result<Option<Self>, SimulationError> {
        if !scene.has_grains() {
            return Ok(None);
        }
        let mut particles = grain_particles(scene)?;
        let settled = match scene.packing.as_ref().map(|p| p.settle) {
            Some(Settle::Dry) => Some(settle_packing(scene, &mut particles, scene.grain.len())?),
            _ => None,
        };
        let config = dem_config(scene).ok_or_else(|| SimulationError::Scene {
            key: "dem".into(),
            message: "is required when the scene has grains".into(),
        })?;
        let rho_f = scene.fluid.density;
        let c_v = scene.ibm.virtual_mass;
        // Grains that take the implicit added mass carry no explicit virtual mass (as bubbles:
        // its lagged term would feed on the contacts).
        let virtual_mass = scene.lattice.is_some() && c_v > 0.0 && !implicit_grains(scene);
        if virtual_mass {
            for i in 0..particles.len() {
                let r = particles.radius[i];
                let v = std::f64::consts::PI * r * r * particles.thickness_m;
                particles.added_mass[i] = c_v * rho_f * v;
                particles.added_inertia[i] = 0.5 * c_v * rho_f * v * r * r;
            }
        }
        let bonds = scene
            .bonds
            .as_ref()
            .map(|b| bond_pairs(&particles, b.gap_tolerance))
            .unwrap_or_default();
        let walls = domain_walls(scene);
        let bond_list: Vec<Bond> = bonds
            .iter()
            .map(|&(i, j)| {
                let d = (particles.position[j] - particles.position[i]).length();
                Bond::new(i, j, d, 0.0)
            })
            .collect();
        let critical_s = critical_step(
            &particles,
            &config.contact,
            !walls.is_empty(),
            config.bond.as_ref(),
            &bond_list,
        )
        .dt_s;
        Ok(Some(GrainDraft {
            particles,
            bonds,
            walls,
            config,
            virtual_mass,
            critical_s,
            settled,
        }))
    }

    /// The lightest grain's effective mass (kg, added mass included).
    pub fn lightest_mass(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| p.mass[i] + p.added_mass[i])
            .fold(f64::INFINITY, f64::min)
    }

    /// Builds the phase with DEM sub-step `dt_sub` (s).
    pub fn build(self, scene: &Scene, dt_sub: f64) -> Result<GrainPhase, SimulationError> {
        let GrainDraft {
            particles,
            bonds,
            walls,
            mut config,
            virtual_mass,
            settled,
            ..
        } = self;
        config.time_step = TimeStep::Fixed { dt_s: dt_sub };
        let n = particles.len();
        let half = 0.5 * scene.domain.height;
        let initial_lower = particles.position.iter().map(|p| p.y < half).collect();
        let creation = if bonds.is_empty() {
            BondCreation::None
        } else if settled.is_some() {
            // Bonded where the settled grains rest on each other: the bonds keep the contacts'
            // compression, so the bed keeps carrying its weight.
            BondCreation::ExplicitUnderLoad { pairs: bonds }
        } else {
            BondCreation::Explicit { pairs: bonds }
        };
        let base_added = particles
            .added_mass
            .iter()
            .copied()
            .zip(particles.added_inertia.iter().copied())
            .collect();
        let dem = Dem::new(config, particles, walls, creation)?;
        Ok(GrainPhase {
            dem,
            gravity: GravityBuoyancy::new(
                DVec2::new(0.0, -scene.environment.gravity),
                scene.fluid.density,
                Volume::Disk {
                    thickness_m: scene.domain.thickness,
                },
            ),
            held: Loads::new(n),
            marker: Loads::new(n),
            previous: None,
            virtual_mass,
            virtual_load: Loads::new(n),
            history: vec![AccelerationHistory::new(); n],
            initial_lower,
            breakage_steps: Vec::new(),
            kappa: scene.ibm.hydraulic_radius_factor,
            start_velocity: Vec::with_capacity(n),
            implicit: implicit_grains(scene),
            base_added,
            response_mass: vec![[[0.0; 3]; 3]; n],
            implicit_carry: Loads::new(n),
            on_cells: false,
            settled,
        })
    }
}
