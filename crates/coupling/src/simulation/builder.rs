//! [`SimulationBuilder`]: a [`Simulation`] from a scene, plus what a scene file cannot say
//! yet: rigid disks (fixed, prescribed or free), open edges (velocity inflow, pressure
//! outflow), a uniform force on the fluid, the immersed boundary's configuration and the
//! internal-fluid term. Every fluid–body benchmark of the validation suite is built this way,
//! so it steps through the same code as `ebullition run`.
//!
//! ```
//! use ebullition_coupling::scene::*;
//! use ebullition_coupling::{Motion, RigidDisk, Simulation};
//! use glam::DVec2;
//!
//! // A fixed cylinder (R = 6 cells) in a periodic box with the fluid pushed along x, in
//! // lattice units (h = Δt = ρ = 1, b = 1).
//! let lattice = LatticeSection::new(1.0, 1.0, 0.8);
//! let mut scene = Scene::new("cylinder", Domain::new(48.0, 48.0), Run::new(200.0))
//!     .with_lattice(lattice);
//! scene.fluid.density = 1.0;
//! scene.fluid.viscosity = 0.1;
//! scene.domain.x_edges = EdgePair::Periodic;
//! scene.domain.y_edges = EdgePair::Periodic;
//! let disk = RigidDisk::new(DVec2::new(24.0, 24.0), 6.0, 1.0).with_motion(Motion::FIXED);
//! let mut sim = Simulation::builder(&scene)
//!     .rigid_disks(vec![disk])
//!     .fluid_acceleration(DVec2::new(1e-5, 0.0))
//!     .build()?;
//! for _ in 0..200 {
//!     sim.step()?;
//! }
//! let d = sim.rigid_disk_records()[0];
//! assert!(d.fx_hydro > 0.0); // the flow drags the cylinder along
//! assert_eq!((d.x, d.vx), (24.0, 0.0)); // held in place
//! # Ok::<(), ebullition_coupling::SimulationError>(())
//! ```

use super::Simulation;
use super::loads::gather;
use crate::InternalFluidTerm;
use crate::bodies::LoadFilter;
use crate::divergence::SimulationError;
use crate::phases::fluid::FluidOptions;
use crate::phases::solid::SolidBodies;
use crate::phases::{BubblePhase, FluidPhase, GrainDraft};
use crate::rigid::{Motion, RigidAddedMass, RigidDisk, RigidPhase};
use crate::scene::{EdgePair, GrainCoupling, Scene};
use crate::units::SceneUnits;
use ebullition_ibm::IbmConfig;
use ebullition_lbm::Edges;
use glam::DVec2;

/// Builds a [`Simulation`] from a scene and the settings a scene file cannot say (module docs).
#[derive(Clone, Debug)]
pub struct SimulationBuilder {
    scene: Scene,
    rigid: Vec<RigidDisk>,
    rigid_added_mass: RigidAddedMass,
    rigid_coupling: GrainCoupling,
    edges: Option<Edges>,
    fluid_acceleration: DVec2,
    internal_term: InternalFluidTerm,
    internal_radius_offset_m: f64,
    ibm: Option<IbmConfig>,
}

/// The most sub-steps of the bodies per fluid step: a step stays bounded in time (the silt
/// presets take about a hundred, `check`'s `step-slow` warns long before this).
pub const MAX_SUBSTEPS: usize = 10_000;

impl SimulationBuilder {
    /// A builder of what `scene` enables, and nothing more.
    pub fn new(scene: &Scene) -> Self {
        SimulationBuilder {
            scene: scene.clone(),
            rigid: Vec::new(),
            rigid_added_mass: RigidAddedMass::default(),
            rigid_coupling: GrainCoupling::Ibm,
            edges: None,
            fluid_acceleration: DVec2::ZERO,
            internal_term: InternalFluidTerm::default(),
            internal_radius_offset_m: 0.0,
            ibm: None,
        }
    }

    /// Adds rigid disks (after the grains and bubbles in the immersed boundary's order).
    pub fn rigid_disks(mut self, disks: Vec<RigidDisk>) -> Self {
        self.rigid.extend(disks);
        self
    }

    /// How the rigid disks meet the fluid: on the immersed boundary (the default) or on
    /// partially saturated cells, as the scene's grains may ([`GrainCoupling`]). On cells the
    /// disks take the scene's `coupling.solid_weighting`, the builder's internal-fluid term, and
    /// no implicit added mass.
    pub fn rigid_coupling(mut self, coupling: GrainCoupling) -> Self {
        self.rigid_coupling = coupling;
        self
    }

    /// How the free rigid disks take their added mass. Default: the virtual mass with C_V = 1.
    pub fn rigid_added_mass(mut self, added_mass: RigidAddedMass) -> Self {
        self.rigid_added_mass = added_mass;
        self
    }

    /// The lattice's four edges instead of the scene's wall or periodic pairs (velocity
    /// inflow, pressure outflow). Bubbles still meet the scene's walls.
    pub fn edges(mut self, edges: Edges) -> Self {
        self.edges = Some(edges);
        self
    }

    /// A uniform acceleration of the fluid, m/s² (a pressure gradient that drives a channel,
    /// or the counterweight of a body's buoyant weight in a periodic box).
    pub fn fluid_acceleration(mut self, acceleration: DVec2) -> Self {
        self.fluid_acceleration = acceleration;
        self
    }

    /// Whether the bodies get the internal-fluid term. Default: included.
    pub fn internal_term(mut self, term: InternalFluidTerm) -> Self {
        self.internal_term = term;
        self
    }

    /// Takes the internal-fluid term over the markers' circles widened by `offset` m (bodies
    /// whose markers are retracted inside their contact radius). Default 0.
    pub fn internal_radius_offset(mut self, offset: f64) -> Self {
        self.internal_radius_offset_m = offset;
        self
    }

    /// The immersed boundary's configuration instead of the one the scene's `[ibm]` gives.
    pub fn ibm_config(mut self, config: IbmConfig) -> Self {
        self.ibm = Some(config);
        self
    }

    /// Builds the simulation. Fails with the scene key, or with what the crates rejected.
    pub fn build(self) -> Result<Simulation, SimulationError> {
        let scene = &self.scene;
        for (i, d) in self.rigid.iter().enumerate() {
            let ok = [
                d.centre.x,
                d.centre.y,
                d.velocity.x,
                d.velocity.y,
                d.angular_velocity,
            ]
            .iter()
            .all(|v| v.is_finite())
                && d.radius > 0.0
                && d.radius.is_finite()
                && d.kappa > 0.0
                && d.kappa.is_finite()
                && d.density > 0.0
                && d.density.is_finite();
            if !ok {
                return Err(SimulationError::Setup {
                    what: format!(
                        "rigid disk {i}: radius, density and κ must be positive and finite, \
                         its state finite: {d:?}"
                    ),
                });
            }
        }
        scene
            .validate()
            .map_err(|(key, message)| SimulationError::Scene { key, message })?;
        let dt_s = scene.dt();
        let units = SceneUnits {
            h_si: scene.lattice.as_ref().map_or(1.0, |l| l.spacing),
            dt_si: dt_s,
            rho_si: scene.fluid.density,
            thickness_si: scene.domain.thickness,
        };
        let draft = GrainDraft::new(scene)?;
        let mut bubbles = BubblePhase::new(scene)?;

        // The sub-step: C × the smallest critical step of every contact that can form.
        let safety = scene.dem.as_ref().map_or(0.1, |d| d.safety_factor);
        let substepping = scene.dem.as_ref().is_none_or(|d| d.substepping);
        let mut critical = draft.as_ref().map_or(f64::INFINITY, |g| g.critical_s);
        if let Some(b) = &bubbles {
            let k = crate::phases::bubbles::contact_law(scene).stiffness();
            let m_b = b.lightest_mass();
            let mut omega2 = 0.0f64;
            if k > 0.0 {
                omega2 = omega2.max(k / m_b); // a wall
                if b.bubbles.len() > 1 {
                    omega2 = omega2.max(2.0 * k / m_b);
                }
                if let Some(g) = &draft {
                    let m_g = g.lightest_mass();
                    omega2 = omega2.max(k * (m_b + m_g) / (m_b * m_g));
                }
            }
            if omega2 > 0.0 {
                critical = critical.min(2.0 / omega2.sqrt());
            }
        }
        let has_bodies = draft.is_some() || bubbles.is_some() || !self.rigid.is_empty();
        let substeps = if !has_bodies {
            0
        } else if !critical.is_finite() {
            1
        } else if substepping {
            ((dt_s / (safety * critical)) * (1.0 - 1e-12))
                .ceil()
                .max(1.0) as usize
        } else if dt_s > critical {
            return Err(SimulationError::Setup {
                what: format!(
                    "dem-unstable: the fluid step {dt_s:.3e} s exceeds the contacts' critical \
                     step {critical:.3e} s with sub-cycling off; set dem.substepping = true or \
                     lower the step"
                ),
            });
        } else {
            1
        };
        if substeps > MAX_SUBSTEPS {
            let key = if scene.lattice.is_some() {
                "lattice.dt"
            } else {
                "run.dt"
            };
            return Err(SimulationError::Scene {
                key: key.into(),
                message: format!(
                    "= {dt_s:.3e} s needs {substeps} sub-steps of the bodies per step (their \
                     critical step is {critical:.3e} s, safety factor {}), more than \
                     {MAX_SUBSTEPS}: lower the step, soften the contacts (dem.normal_stiffness, \
                     capillary.contact_reduction) or check the masses (domain.thickness, the \
                     densities)",
                    crate::scene::shown(safety)
                ),
            });
        }
        let dt_sub_s = if substeps > 0 {
            dt_s / substeps as f64
        } else {
            0.0
        };
        let mut grains = match draft {
            Some(d) => Some(d.build(scene, dt_sub_s)?),
            None => None,
        };
        let mut solid_grains = 0;
        if let Some(g) = &mut grains
            && scene.lattice.is_some()
            && scene.coupling.grains == GrainCoupling::Psm
        {
            g.on_cells = true;
            solid_grains = g.dem.particles().len();
        }
        let mut rigid = (!self.rigid.is_empty()).then(|| {
            RigidPhase::new(
                self.rigid.clone(),
                self.rigid_added_mass,
                scene.domain.thickness,
                scene.fluid.density,
                DVec2::new(0.0, -scene.environment.gravity),
            )
        });
        let periodic = [
            scene.domain.x_edges == EdgePair::Periodic,
            scene.domain.y_edges == EdgePair::Periodic,
        ];
        let extent = DVec2::new(scene.domain.width, scene.domain.height);
        let mut solid_rigid = 0;
        if let Some(r) = &mut rigid
            && scene.lattice.is_some()
            && self.rigid_coupling == GrainCoupling::Psm
        {
            if r.implicit() {
                return Err(SimulationError::Setup {
                    what: "rigid disks on partially saturated cells take no implicit added \
                           mass (the solid term is explicit): use RigidAddedMass::Virtual"
                        .into(),
                });
            }
            r.on_cells = true;
            solid_rigid = r.disks.len();
        }
        let solid = (solid_grains + solid_rigid > 0).then(|| {
            SolidBodies::new(
                solid_grains,
                solid_rigid,
                scene.coupling.solid_weighting,
                self.internal_term,
            )
        });
        let mut kinematics = Vec::new();
        gather(
            &units,
            grains.as_mut(),
            bubbles.as_mut(),
            rigid.as_mut().map(|r| (r, periodic, extent)),
            &mut kinematics,
        );
        let mut implicit = Vec::with_capacity(kinematics.len());
        if let Some(g) = grains.as_ref().filter(|g| !g.on_cells) {
            implicit.extend(std::iter::repeat_n(g.implicit, g.dem.particles().len()));
        }
        if let Some(b) = &bubbles {
            implicit.extend(std::iter::repeat_n(b.implicit, b.bubbles.len()));
        }
        if let Some(r) = rigid.as_ref().filter(|r| !r.on_cells) {
            implicit.extend(
                r.disks
                    .iter()
                    .map(|d| r.implicit() && d.motion == Motion::Free),
            );
        }
        let a = self.fluid_acceleration;
        let acceleration = DVec2::new(
            units.acceleration_lattice(a.x),
            units.acceleration_lattice(a.y),
        );
        let options = FluidOptions {
            edges: self.edges,
            force: [acceleration.x, acceleration.y],
            internal_term: self.internal_term,
            internal_radius_offset: units.length_lattice(self.internal_radius_offset_m),
            ibm: self.ibm,
        };
        let fluid = FluidPhase::new(scene, &units, &kinematics, &implicit, &options)?;
        Ok(Simulation {
            units,
            dt_s,
            step: 0,
            substeps,
            dt_sub_s,
            height: scene.domain.height,
            width: scene.domain.width,
            walls: [
                !scene.domain.x_edges.is_periodic(),
                !scene.domain.y_edges.is_periodic(),
            ],
            periodic,
            load_filter: LoadFilter::TwoStepMean,
            fluid,
            grains,
            bubbles,
            rigid,
            solid,
            kinematics,
            moments_ready: false,
            profile: None,
        })
    }
}
