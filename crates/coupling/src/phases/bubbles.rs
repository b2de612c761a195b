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
use ebullition_dem::{BodyView, ForceSource, GravityBuoyancy, Loads, Volume};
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
    /// Contact with the domain's wall edges (α k_n δ, with a fluid: at the kernel's reach and
    /// critically damped, see [`WallContact`]).
    pub walls: WallContact,
    /// The ramped drives (`bubble.drive_ramp` > 0): bubble, kind, full value, ramp time (s).
    pub ramps: Vec<(usize, DriveKind, f64, f64)>,
    /// Bubble–bubble contact (α k_n δ, no coalescence).
    pub pairs: BubblePairs,
    /// Bubble–grain contact α k_n δ and capillary force.
    pub interaction: GrainInteraction,
    /// The bubble–grain contact's dashpot (with a fluid only).
    pub dashpot: GrainDashpot,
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
    /// The virtual-mass settings (C_V from the scene, constant extrapolation).
    pub virtual_mass: VirtualMass,
    /// Acceleration history per bubble.
    pub history: Vec<AccelerationHistory>,
    /// Warnings from building (a bubble denser than the fluid).
    pub warnings: Vec<BubbleWarning>,
    /// Fluid density ρ_f (kg/m³).
    pub rho_fluid: f64,
    /// Whether the bubbles are immersed in a lattice fluid (virtual mass, wall damping).
    pub immersed: bool,
    /// Whether the bubbles take the fluid's instantaneous response implicitly (scene
    /// `ibm.implicit_added_mass`; only with a fluid): see [`ebullition_ibm::RigidResponse`].
    pub implicit: bool,
    /// The implicit added mass K = −J Δt of this step per bubble, SI: `[row][mode]` with rows
    /// and modes (x, y, rotation): kg, kg·m for the cross terms, kg·m² for rotation. Zero
    /// without the implicit response.
    pub response_mass: Vec<[[f64; 3]; 3]>,
    /// The implicit part of this step's hydrodynamic load, −K δV/Δt (N, N·m): the held load
    /// plus this is what the fluid gave the bubble over the step.
    pub implicit_load: Loads,
    /// The markers' share of `implicit_load` (N, N·m): minus what the correction gave the
    /// fluid (the rest is the internal-fluid term's share).
    pub implicit_marker: Loads,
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

/// The bubbles' contact with the domain's wall edges: the scene's law α k_n δ, and in a scene
/// with a lattice two more terms that the coupled light bubble needs (docs/journal/2026-12-coupling.md, "Light
/// bubbles at a wall"):
///
/// - the walls act at the immersed boundary's reach: the box is shrunk by the delta kernel's
///   half-width (1.5 h for Roma 3), so that no marker stencil is clipped by a wall and the
///   diffuse bubble (whose fluid moves rigidly to about R + 1.2 h, measured) keeps a gap to
///   the wall; without it the sub-cell gap's squeeze flow reached Mach 0.3;
/// - a dashpot, critical for the bubble's effective mass m* = m + C_V ρ_f V: the lattice cannot
///   resolve the film whose drainage dissipates a bubble's approach to a wall, and an undamped
///   spring on a light body whose fluid reaction lags by the acoustic time R/c_s gains energy
///   (a bounce at three times the approach speed, measured).
///
/// Without a lattice: the scene's box and law unchanged, no damping.
#[derive(Clone, Debug, PartialEq)]
pub struct WallContact {
    /// The (shrunk) box's α k_n δ.
    pub walls: Walls,
    /// The lower-left corner of the box the contact acts in (m).
    pub min: DVec2,
    /// The upper-right corner (m).
    pub max: DVec2,
    /// α k_n (N/m).
    pub stiffness: f64,
    /// The dashpot per bubble, 2 √(α k_n m*) (N s/m); zero without a lattice.
    pub damping: Vec<f64>,
}

impl ForceSource for WallContact {
    fn accumulate(&mut self, t: f64, bubbles: &BodyView<'_>, loads: &mut Loads) {
        self.walls.accumulate(t, bubbles, loads);
        for i in 0..bubbles.len() {
            let c = self.damping.get(i).copied().unwrap_or(0.0);
            if c == 0.0 {
                continue;
            }
            let (x, v, r) = (bubbles.position[i], bubbles.velocity[i], bubbles.radius[i]);
            let spring = self.walls.force(x, r);
            // Each wall it touches damps the normal velocity; the total normal force stays
            // repulsive (a dashpot does not pull a separating bubble back).
            let damp = |spring: f64, touching_low: bool, touching_high: bool, v: f64| {
                let d = if touching_low || touching_high {
                    -c * v
                } else {
                    0.0
                };
                if touching_low {
                    d.max(-spring)
                } else if touching_high {
                    d.min(-spring)
                } else {
                    0.0
                }
            };
            let fx = damp(spring.x, x.x - self.min.x < r, self.max.x - x.x < r, v.x);
            let fy = damp(spring.y, x.y - self.min.y < r, self.max.y - x.y < r, v.y);
            loads.add(i, DVec2::new(fx, fy), 0.0);
        }
    }
}

/// A normal dashpot on every bubble–grain contact, critical for the pair's effective mass
/// m* = m_b m_g/(m_b + m_g), m_b the bubble's gas mass plus its added mass: the film between a
/// bubble and a grain drains over a few microns that no lattice resolves, and without that
/// dissipation the stiff contact α k_n on a light bubble rings at a period of a few fluid steps,
/// where the fluid's lagged reaction feeds it (measured at sand-fast: a horizontal oscillation
/// of the driven bubble with a period of 5–8 fluid steps grew ×2 per period until the run
/// diverged at step 25). The normal force of spring and dashpot together stays repulsive.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GrainDashpot {
    /// α k_n (N/m).
    pub stiffness: f64,
    /// Per bubble: its effective mass for the coming fluid step (kg).
    pub bubble_mass: Vec<f64>,
}

impl GrainDashpot {
    /// Adds the dashpot force of every overlapping pair: to `on_bubbles` and, opposite, to
    /// `on_grains`.
    pub fn accumulate(
        &self,
        bubbles: &BodyView<'_>,
        grains: &BodyView<'_>,
        on_bubbles: &mut Loads,
        on_grains: &mut Loads,
    ) {
        if self.stiffness == 0.0 {
            return;
        }
        for b in 0..bubbles.len() {
            let (xb, vb, rb) = (bubbles.position[b], bubbles.velocity[b], bubbles.radius[b]);
            let mb = self.bubble_mass.get(b).copied().unwrap_or(bubbles.mass[b]);
            for g in 0..grains.len() {
                let sep = grains.position[g] - xb;
                let reach = rb + grains.radius[g];
                let d2 = sep.length_squared();
                if d2 >= reach * reach || d2 == 0.0 {
                    continue;
                }
                let d = d2.sqrt();
                let n = sep / d; // bubble → grain
                let overlap = reach - d;
                let mg = grains.mass[g];
                let m_star = mb * mg / (mb + mg);
                let c = 2.0 * (self.stiffness * m_star).sqrt();
                // Approach speed along n (> 0 closing).
                let closing = (vb - grains.velocity[g]).dot(n);
                // The spring pushes the bubble with α k_n δ along −n; the dashpot adds c·closing
                // to that push, and never pulls more than the spring pushes.
                let damp = (c * closing).max(-self.stiffness * overlap);
                let f = -damp * n;
                on_bubbles.add(b, f, 0.0);
                on_grains.add(g, -f, 0.0);
            }
        }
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
                // A ramped drive starts from 0 (and the bubble at rest).
                drive: drive(
                    b.drive,
                    if b.drive_ramp > 0.0 {
                        0.0
                    } else {
                        b.drive_value
                    },
                ),
            })
            .collect();
        let ramps = scene
            .bubble
            .iter()
            .enumerate()
            .filter(|(_, b)| b.drive_ramp > 0.0)
            .map(|(k, b)| (k, b.drive, b.drive_value, b.drive_ramp))
            .collect();
        let mut warnings = Vec::new();
        let bubbles = Bubbles::new(volume, &hydrostatic, &specs, &mut warnings)?;
        let law = contact_law(scene);
        let span = |pair: EdgePair, len: f64| match pair {
            EdgePair::Wall | EdgePair::Flow => (0.0, len),
            EdgePair::Periodic => (f64::NEG_INFINITY, f64::INFINITY),
        };
        // With a fluid the walls act at the kernel's reach (see `WallContact`).
        let reach = scene.lattice.as_ref().map_or(0.0, |l| {
            crate::phases::fluid::ibm_config(scene).kernel.half_width() * l.spacing
        });
        let (x0, x1) = span(d.x_edges, d.width);
        let (y0, y1) = span(d.y_edges, d.height);
        let (min, max) = (
            DVec2::new(x0 + reach, y0 + reach),
            DVec2::new(x1 - reach, y1 - reach),
        );
        let walls = WallContact {
            walls: Walls::new(&WallsConfig {
                min,
                max,
                contact: law,
            })?,
            min,
            max,
            stiffness: law.stiffness(),
            damping: Vec::new(),
        };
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
        let implicit = scene.lattice.is_some() && scene.ibm.implicit_added_mass;
        // With the implicit response the bubbles carry no explicit virtual mass: its lagged
        // term m_V aⁿ feeds a stiff contact's ringing (docs/journal/2026-12-coupling.md, "Light bubbles").
        // Without it, constant extrapolation: the marker reaction of step n answers the
        // acceleration aⁿ that put the markers at Uⁿ, so the explicit virtual-mass force that
        // is to cancel it must be m_V aⁿ, not the linear estimate of aⁿ⁺¹.
        let virtual_mass = if scene.lattice.is_some() && !implicit {
            VirtualMass {
                coefficient: scene.ibm.virtual_mass,
                extrapolation: Extrapolation::Constant,
            }
        } else {
            VirtualMass::off()
        };
        Ok(Some(BubblePhase {
            integrator: Integrator::new(n),
            gravity: hydrostatic.gravity_buoyancy(volume),
            hydrostatic,
            walls,
            ramps,
            pairs: BubblePairs::new(&law)?,
            interaction,
            dashpot: GrainDashpot {
                stiffness: law.stiffness(),
                bubble_mass: Vec::new(),
            },
            contact: Loads::new(n),
            contact_before: Loads::new(n),
            held: Loads::new(n),
            marker: Loads::new(n),
            previous: None,
            virtual_mass,
            history: vec![AccelerationHistory::new(); n],
            warnings,
            rho_fluid: scene.fluid.density,
            immersed: scene.lattice.is_some(),
            implicit,
            response_mass: vec![[[0.0; 3]; 3]; n],
            implicit_load: Loads::new(n),
            implicit_marker: Loads::new(n),
            bubbles,
        }))
    }

    /// Sets the ramped drives for the step that ends at `t_s` (s): `drive_value` times
    /// min(1, t/`drive_ramp`).
    pub fn ramp_drives(&mut self, t_s: f64) {
        for &(k, kind, value, ramp) in &self.ramps {
            let f = (t_s / ramp).min(1.0);
            self.bubbles.set_drive(k, drive(kind, value * f));
        }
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

    /// The added mass of bubble `k` for the coming fluid step (kg): the virtual mass
    /// C_V ρ_f V plus the implicit response's translational mass.
    pub fn added_mass(&self, k: usize) -> f64 {
        self.virtual_mass
            .added_mass(self.rho_fluid, self.bubbles.volume_of(k))
            + super::sub_cycle_added_mass(&self.response_mass[k]).0
    }

    /// Sets the integrator's added mass and extrapolated force for the coming fluid step
    /// (the volume changes as the bubble grows; the implicit response changes every step).
    pub(crate) fn prepare_virtual_mass(&mut self) -> Result<(), SimulationError> {
        let n = self.bubbles.len();
        if self.immersed {
            // The wall dashpot, critical for m* = m + added mass (`WallContact`).
            // The bubble–grain dashpot takes the same effective mass (`GrainDashpot`).
            self.dashpot.bubble_mass = (0..n)
                .map(|k| self.bubbles.masses()[k] + self.added_mass(k))
                .collect();
            let stiffness = self.walls.stiffness;
            self.walls.damping = (self.dashpot.bubble_mass.iter())
                .map(|&m_eff| 2.0 * (stiffness * m_eff).sqrt())
                .collect();
        }
        if self.virtual_mass.coefficient == 0.0 && !self.implicit {
            return Ok(());
        }
        let (mut m, mut i_a) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for k in 0..n {
            let v = self.bubbles.volume_of(k);
            let r = self.bubbles.radii()[k];
            m.push(self.added_mass(k));
            i_a.push(
                self.virtual_mass.added_inertia(self.rho_fluid, v, r)
                    + super::sub_cycle_added_mass(&self.response_mass[k]).1,
            );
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
