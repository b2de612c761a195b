//! The bubble phase: the bubbles of a scene with their drives, the hydrostatic column that
//! sets their growth, their contact laws (grains, walls, each other) and what the coupling
//! holds for them over a fluid step.

use crate::divergence::SimulationError;
use crate::scene::{DriveKind, EdgePair, Scene};
use ebullition_bubble::{
    BubblePairs, BubbleSpec, BubbleWarning, Bubbles, CapillaryConfig, Drive, GrainContact,
    GrainInteraction, GrainInteractionConfig, Hydrostatic, HydrostaticConfig, Integrator,
    LinearContact, Walls, WallsConfig,
};
use ebullition_dem::{GravityBuoyancy, Loads, Volume};
use ebullition_ibm::{AccelerationHistory, Extrapolation, VirtualMass};
use glam::DVec2;

/// The bubbles and their coupling state (SI units).
#[derive(Clone, Debug)]
pub struct BubblePhase {
    /// The bubbles (state, drives, reference pressure–volume pairs).
    pub bubbles: Bubbles,
    /// Newton's law with the virtual mass (added mass and extrapolated force per bubble).
    pub integrator: Integrator,
    /// P = P_top + ρ_f g (H − y): the growth pressure.
    pub hydrostatic: Hydrostatic,
    /// (ρ_b − ρ_f) V g, evaluated every sub-step with the current radius.
    pub gravity: GravityBuoyancy,
    /// Contact with the domain's wall edges (α k_n δ).
    pub walls: Walls,
    /// Bubble–bubble contact (α k_n δ, no coalescence).
    pub pairs: BubblePairs,
    /// Bubble–grain contact α k_n δ and capillary force.
    pub interaction: GrainInteraction,
    /// The bubble side of the bubble–grain forces of the current sub-step (N).
    pub contact: Loads,
    /// The same of the evaluation before (the bubble gets the mean of the two, as velocity
    /// Verlet gives the grain).
    pub contact_before: Loads,
    /// The fluid load held over the sub-steps (N, N·m): filtered marker reaction plus
    /// internal-fluid term.
    pub held: Loads,
    /// The filtered marker reaction alone (N, N·m).
    pub marker: Loads,
    /// The unfiltered marker reaction and internal term of the previous step.
    pub previous: Option<(Loads, Loads)>,
    /// The virtual-mass settings (C_V from the scene, linear extrapolation).
    pub virtual_mass: VirtualMass,
    /// Acceleration history per bubble.
    pub history: Vec<AccelerationHistory>,
    /// Warnings from building (a bubble denser than the fluid).
    pub warnings: Vec<BubbleWarning>,
    /// Fluid density ρ_f (kg/m³).
    pub rho_fluid: f64,
}

/// The bubbles' contact law with grains and walls: α from the scene, k_n of the grains (the
/// bubble crate's default 5e7 N/m without a `[dem]` section).
pub fn contact_law(scene: &Scene) -> LinearContact {
    LinearContact {
        alpha: scene.capillary.contact_reduction,
        normal_stiffness: scene
            .dem
            .as_ref()
            .map_or(LinearContact::default().normal_stiffness, |d| {
                d.normal_stiffness
            }),
    }
}

fn drive(kind: DriveKind, value: f64) -> Drive {
    match kind {
        DriveKind::None => Drive::Free,
        DriveKind::InitialVelocity => Drive::InitialVelocity {
            velocity: DVec2::new(0.0, value),
        },
        DriveKind::VerticalVelocity => Drive::VerticalVelocity { velocity: value },
        DriveKind::Acceleration => Drive::ExtraAcceleration {
            acceleration: DVec2::new(0.0, value),
        },
    }
}

impl BubblePhase {
    /// Builds the bubbles of `scene`; `None` without bubbles. The virtual mass is used only
    /// with a fluid (without one there is no added mass to stabilise).
    pub fn new(scene: &Scene) -> Result<Option<Self>, SimulationError> {
        if scene.bubble.is_empty() {
            return Ok(None);
        }
        let d = &scene.domain;
        let volume = Volume::Disk {
            thickness_m: d.thickness,
        };
        let hydrostatic = Hydrostatic::new(&HydrostaticConfig {
            top_pressure: scene.environment.surface_pressure,
            top_height: d.height,
            fluid_density: scene.fluid.density,
            gravity: scene.environment.gravity,
        })?;
        let specs: Vec<BubbleSpec> = scene
            .bubble
            .iter()
            .map(|b| BubbleSpec {
                position: DVec2::new(b.x, b.y),
                radius: b.radius,
                density: b.density,
                drive: drive(b.drive, b.drive_value),
            })
            .collect();
        let mut warnings = Vec::new();
        let bubbles = Bubbles::new(volume, &hydrostatic, &specs, &mut warnings)?;
        let law = contact_law(scene);
        let span = |pair: EdgePair, len: f64| match pair {
            EdgePair::Wall => (0.0, len),
            EdgePair::Periodic => (f64::NEG_INFINITY, f64::INFINITY),
        };
        let (x0, x1) = span(d.x_edges, d.width);
        let (y0, y1) = span(d.y_edges, d.height);
        let walls = Walls::new(&WallsConfig {
            min: DVec2::new(x0, y0),
            max: DVec2::new(x1, y1),
            contact: law,
        })?;
        let c = &scene.capillary;
        let capillary = (c.surface_tension > 0.0).then(|| CapillaryConfig {
            contact_angle_rad: c.contact_angle_deg.to_radians(),
            surface_tension: c.surface_tension,
        });
        let interaction = GrainInteraction::new(
            &GrainInteractionConfig {
                contact: GrainContact::Linear(law),
                capillary,
            },
            volume,
        )?;
        let n = bubbles.len();
        let virtual_mass = if scene.lattice.is_some() {
            VirtualMass {
                coefficient: scene.ibm.virtual_mass,
                extrapolation: Extrapolation::Linear,
            }
        } else {
            VirtualMass::off()
        };
        Ok(Some(BubblePhase {
            integrator: Integrator::new(n),
            gravity: hydrostatic.gravity_buoyancy(volume),
            hydrostatic,
            walls,
            pairs: BubblePairs::new(&law)?,
            interaction,
            contact: Loads::new(n),
            contact_before: Loads::new(n),
            held: Loads::new(n),
            marker: Loads::new(n),
            previous: None,
            virtual_mass,
            history: vec![AccelerationHistory::new(); n],
            warnings,
            rho_fluid: scene.fluid.density,
            bubbles,
        }))
    }

    /// The lightest bubble's effective mass (kg): gas mass plus C_V ρ_f V.
    pub fn lightest_mass(&self) -> f64 {
        (0..self.bubbles.len())
            .map(|i| {
                self.bubbles.masses()[i]
                    + self
                        .virtual_mass
                        .added_mass(self.rho_fluid, self.bubbles.volume_of(i))
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// Sets the integrator's added mass and extrapolated force for the coming fluid step
    /// (the volume changes as the bubble grows).
    pub(crate) fn prepare_virtual_mass(&mut self) -> Result<(), SimulationError> {
        if self.virtual_mass.coefficient == 0.0 {
            return Ok(());
        }
        let n = self.bubbles.len();
        let (mut m, mut i_a) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let v = self.bubbles.volume_of(k);
            let r = self.bubbles.radii()[k];
            m.push(self.virtual_mass.added_mass(self.rho_fluid, v));
            i_a.push(self.virtual_mass.added_inertia(self.rho_fluid, v, r));
            let (f, t) = self
                .virtual_mass
                .explicit_load(&self.history[k], self.rho_fluid, v, r);
            let extra = self.integrator.extra_mut();
            extra.force[k] = f;
            extra.torque[k] = t;
        }
        self.integrator.set_added_mass(&m)?;
        self.integrator.set_added_inertia(&i_a)?;
        Ok(())
    }
}
