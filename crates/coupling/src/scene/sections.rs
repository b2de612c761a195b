//! The optional sections of a scene, each with its keys' units and defaults.

use super::defaults::*;
pub use ebullition_lbm::{Storage, Streaming};
use serde::{Deserialize, Serialize};

/// The collision operator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Operator {
    /// Single relaxation time (the paper's).
    Bgk,
    /// Two relaxation times, τ− capped (stable as τ → ½).
    Trt,
    /// Multiple relaxation times (Lallemand & Luo 2000).
    Mrt,
}

/// The lattice: resolution, time step, relaxation and operator. Its presence makes a fluid phase.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSection {
    /// Lattice spacing h, m.
    pub spacing: f64,
    /// Fluid time step Δt, s.
    pub dt: f64,
    /// Relaxation time τ (of the symmetric moments for TRT), lattice units; must exceed ½. The
    /// viscosity it implies, (τ − ½) h²/(3 Δt), should match `fluid.viscosity` (`check` says).
    pub tau: f64,
    /// Collision operator. Default `"trt"`.
    #[serde(default = "default_operator")]
    pub collision: Operator,
    /// TRT magic parameter Λ. Default `0.1875` (3/16: exact half-way bounce-back for Poiseuille).
    #[serde(default = "default_magic")]
    pub trt_magic: f64,
    /// Cap on TRT's antisymmetric relaxation time τ−. Default `10`.
    #[serde(default = "default_tau_minus_max")]
    pub tau_minus_max: f64,
    /// MRT relaxation rate of the energy and bulk moments (e, ε). Default `1.0` (damps start-up
    /// acoustics).
    #[serde(default = "one")]
    pub mrt_bulk_rate: f64,
    /// Let gravity act on the fluid (only valid where g H/c_s² ≤ 0.01). Default `false`: the fluid
    /// carries the reduced pressure, the bodies get (ρ − ρ_f) V g.
    #[serde(default)]
    pub gravity_in_fluid: bool,
    /// Largest Mach number the divergence guard accepts during a run. Default `0.3`.
    #[serde(default = "default_mach_limit")]
    pub mach_limit: f64,
    /// How the fluid step streams: `"in-place"` (one population array, the AA pattern) or
    /// `"two-lattice"` (the yardstick). The same results to the bit. Default `"in-place"`.
    #[serde(default)]
    pub streaming: Streaming,
    /// How the populations are stored: `"f64"`, or `"f32"` shifted by the lattice weights (half
    /// the memory traffic; in place only). Default `"f64"`.
    #[serde(default)]
    pub storage: Storage,
}

/// The pore fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Density ρ_f, kg/m³. Default `1000`.
    #[serde(default = "default_water_density")]
    pub density: f64,
    /// Kinematic viscosity ν, m²/s. Default `1e-6` (water).
    #[serde(default = "default_water_viscosity")]
    pub viscosity: f64,
}

impl Default for Fluid {
    fn default() -> Self {
        Fluid {
            density: default_water_density(),
            viscosity: default_water_viscosity(),
        }
    }
}

/// Gravity and the pressure at the domain's top.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// Gravitational acceleration, m/s², pointing down (−y). Default `9.81`.
    #[serde(default = "default_gravity")]
    pub gravity: f64,
    /// Absolute pressure at the domain's top, Pa (P_top). Default `1.0e7` (about 1000 m of water).
    #[serde(default = "default_surface_pressure")]
    pub surface_pressure: f64,
}

impl Default for Environment {
    fn default() -> Self {
        Environment {
            gravity: default_gravity(),
            surface_pressure: default_surface_pressure(),
        }
    }
}

/// Regularised delta kernel of the immersed boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KernelChoice {
    /// Peskin's 4-point cosine-free kernel (support 4 h).
    Peskin4,
    /// Roma's 3-point kernel (support 3 h).
    Roma3,
    /// The 2-point hat (support 2 h).
    Hat2,
}

impl KernelChoice {
    /// Width of the kernel's support, in lattice spacings.
    pub fn support_h(self) -> f64 {
        match self {
            KernelChoice::Peskin4 => 4.0,
            KernelChoice::Roma3 => 3.0,
            KernelChoice::Hat2 => 2.0,
        }
    }
}

/// How the immersed boundary enforces no-slip each fluid step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum IbmMethod {
    /// The paper's unrelaxed multi-direct forcing passes, capped at `passes`.
    Passes,
    /// Implicit correction by conjugate gradients on interpolation∘spreading, to `tolerance`.
    Cg,
}

/// Immersed-boundary settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ibm {
    /// Delta kernel. Default `"roma3"`.
    #[serde(default = "default_kernel")]
    pub kernel: KernelChoice,
    /// Multi-direct forcing method. Default `"passes"`.
    #[serde(default = "default_ibm_method")]
    pub method: IbmMethod,
    /// Number of forcing passes N_s (method `passes`), or the cap on CG iterations. Default `3`.
    #[serde(default = "default_passes")]
    pub passes: u32,
    /// Relative slip tolerance of the CG correction. Default `1e-6`.
    #[serde(default = "default_ibm_tolerance")]
    pub tolerance: f64,
    /// Markers per body; absent: placed at `marker_spacing`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub markers: Option<u32>,
    /// Target marker spacing in lattice spacings, when `markers` is absent. Default `1.0`.
    #[serde(default = "one")]
    pub marker_spacing: f64,
    /// Hydraulic radius factor κ: the fluid sees grains of radius κR (contacts use R). Default `1.0`.
    #[serde(default = "one")]
    pub hydraulic_radius_factor: f64,
    /// Virtual-mass coefficient C_V (Schwarz, Kempe & Fröhlich 2015): of the grains, and of the
    /// bubbles when `implicit_added_mass` is off; `0` switches it off. Default `1.0`.
    #[serde(default = "one")]
    pub virtual_mass: f64,
    /// Light bodies (bubbles) take the immersed boundary's instantaneous response to their
    /// change of motion implicitly, as an added mass, and the fluid is corrected within the
    /// step (`ebullition_ibm::RigidResponse`). Default `true`.
    #[serde(default = "yes")]
    pub implicit_added_mass: bool,
}

impl Default for Ibm {
    fn default() -> Self {
        Ibm {
            kernel: default_kernel(),
            method: default_ibm_method(),
            passes: default_passes(),
            tolerance: default_ibm_tolerance(),
            markers: None,
            marker_spacing: 1.0,
            hydraulic_radius_factor: 1.0,
            virtual_mass: 1.0,
            implicit_added_mass: true,
        }
    }
}

/// How the grains meet the fluid.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GrainCoupling {
    /// A diffuse immersed boundary at κR, as the bubbles (the paper's method).
    #[default]
    Ibm,
    /// Partially saturated cells (Noble & Torczynski 1998): each cell carries the solid
    /// fraction of the disks of radius κR that cover it, and collides towards their velocity.
    Psm,
}

/// How the fluid meets the bodies.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupling {
    /// How the grains meet the fluid: `"ibm"` or `"psm"`. Default `"ibm"`. Bubbles are always
    /// on the immersed boundary.
    #[serde(default)]
    pub grains: GrainCoupling,
    /// With `grains = "psm"`: how a cell's solid fraction ε becomes its weight B,
    /// `"fraction"` (B = ε) or `"noble-torczynski"` (B = ε(τ − ½)/((1 − ε) + τ − ½), which
    /// tends to 0 for ε < 1 as τ → ½). Default `"fraction"`.
    #[serde(default)]
    pub solid_weighting: ebullition_lbm::SolidWeighting,
}

impl Coupling {
    /// Whether every key is at its default (the section is then left out when written).
    pub fn is_default(&self) -> bool {
        *self == Coupling::default()
    }
}

/// Grain material and DEM numerics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dem {
    /// Grain density ρ_s, kg/m³. Default `2650` (quartz).
    #[serde(default = "default_grain_density")]
    pub density: f64,
    /// Unbonded normal stiffness k_n, N/m.
    pub normal_stiffness: f64,
    /// Unbonded tangential stiffness k_t, N/m.
    pub tangential_stiffness: f64,
    /// Coulomb friction coefficient μ. Default `0.5`.
    #[serde(default = "half")]
    pub friction: f64,
    /// Normal restitution coefficient e (sets the contact damping). Default `0.5`.
    #[serde(default = "half")]
    pub restitution: f64,
    /// Global (mass-proportional) damping c, 1/s. Default `0`.
    #[serde(default)]
    pub global_damping: f64,
    /// DEM step as a fraction C of the critical step 2/ω_max. Default `0.1`.
    #[serde(default = "default_safety")]
    pub safety_factor: f64,
    /// Sub-cycle the DEM inside each fluid step when its stable step is smaller. Default `true`.
    #[serde(default = "yes")]
    pub substepping: bool,
}

/// One grain of an explicit list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grain {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Radius, m.
    pub radius: f64,
    /// The grain's own density, kg/m³; absent: `dem.density`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Initial velocity [v_x, v_y], m/s. Default `[0, 0]`.
    #[serde(default, skip_serializing_if = "is_zero_vector")]
    pub velocity: [f64; 2],
    /// Initial spin ω, rad/s (counter-clockwise). Default `0`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub spin: f64,
    /// Held in place: the grain neither moves nor turns (its contacts and the fluid still act
    /// on others). Default `false`.
    #[serde(default, skip_serializing_if = "is_false")]
    pub fixed: bool,
}

/// A seeded random packing of grains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Packing {
    /// Seed of the random stream (the same seed gives the same packing).
    pub seed: u64,
    /// Number of grains.
    pub count: u32,
    /// Smallest radius, m.
    pub radius_min: f64,
    /// Largest radius, m.
    pub radius_max: f64,
    /// Region filled, `[x_min, y_min, x_max, y_max]`, m. Default: the whole domain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub region: Option<[f64; 4]>,
    /// Gap kept between grains and around bubbles, as a fraction of the radius. Default `0.01`.
    #[serde(default = "default_gap")]
    pub gap: f64,
    /// How the generated packing is settled before the run. Default `"none"`.
    #[serde(default, skip_serializing_if = "Settle::is_none")]
    pub settle: Settle,
}

/// How a generated packing is settled before the run (`packing.settle`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Settle {
    /// The generated packing as it is: every grain a gap apart, none touching.
    #[default]
    None,
    /// Settled dry under the grains' buoyant weight (ρ_s − ρ_f) V g, with global damping and
    /// the bubbles and explicit grains held fixed, until the fastest grain is below
    /// 1e-3 of √(g' R_min) (g' the buoyancy-reduced gravity); bonds are then made
    /// between the grains that touch. The run's steps and time count from the settled state.
    Dry,
}

impl Settle {
    /// Whether this is [`Settle::None`].
    pub fn is_none(&self) -> bool {
        *self == Settle::None
    }
}

/// How a bond behaves past its tensile strength.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BondLaw {
    /// Breaks at the peak (the sand preset).
    Brittle,
    /// Softens linearly to zero with stiffness `softening_stiffness` (the silt preset).
    Softening,
}

/// Bonds between initially close grains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bonds {
    /// Bond grains whose gap is below this fraction of the smaller radius. Default `0.02`.
    #[serde(default = "default_bond_gap")]
    pub gap_tolerance: f64,
    /// Tensile strength F_bn, N.
    pub tensile_strength: f64,
    /// Shear strength F_bt, N.
    pub shear_strength: f64,
    /// Bonded normal stiffness K_n^b, N/m.
    pub normal_stiffness: f64,
    /// Bonded tangential stiffness K_t^b, N/m.
    pub tangential_stiffness: f64,
    /// Post-peak behaviour. Default `"brittle"`.
    #[serde(default = "default_bond_law")]
    pub law: BondLaw,
    /// Softening stiffness k_sf > 0, N/m (law `softening`). Default: equal to `normal_stiffness`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub softening_stiffness: Option<f64>,
    /// Damping ratio ζ ≥ 0 of the bonds' normal and tangential dashpots (1: critical, for the
    /// pair's reduced mass). Default `0` (elastic bonds, as the paper's).
    #[serde(default)]
    pub damping_ratio: f64,
}

/// How a bubble is driven, beyond buoyancy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DriveKind {
    /// Free: buoyancy, fluid and contacts only. Default.
    #[default]
    None,
    /// Starts with vertical velocity `drive_value` (m/s), free after.
    InitialVelocity,
    /// Vertical velocity held at `drive_value` (m/s); horizontal motion free.
    VerticalVelocity,
    /// An extra upward acceleration `drive_value` (m/s²).
    Acceleration,
}

/// One gas bubble.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BubbleEntry {
    /// Centre x, m.
    pub x: f64,
    /// Centre y, m.
    pub y: f64,
    /// Radius at the start, m.
    pub radius: f64,
    /// Gas density at the start, kg/m³ (the gas mass is fixed after). Default `100`.
    #[serde(default = "default_bubble_density")]
    pub density: f64,
    /// Drive. Default `"none"`.
    #[serde(default)]
    pub drive: DriveKind,
    /// Value of the drive: m/s for velocities, m/s² for an acceleration. Default `0`.
    #[serde(default)]
    pub drive_value: f64,
    /// Time over which a `vertical-velocity` or `acceleration` drive rises linearly from 0 to
    /// `drive_value` (s); the bubble then starts at rest. Default `0`: the full value from the
    /// first step (a velocity drive starts the bubble at `drive_value`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub drive_ramp: f64,
}

/// Bubble–grain interaction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Capillary {
    /// Surface tension T_s, N/m. Default `0.0756`.
    #[serde(default = "default_surface_tension")]
    pub surface_tension: f64,
    /// Contact angle θ, degrees, in (0, 180). Default `30` (water on quartz).
    #[serde(default = "default_contact_angle")]
    pub contact_angle_deg: f64,
    /// Reduction factor α of the bubble–grain contact F = α k_n δ (eq. 26). Default `0.1`.
    #[serde(default = "default_alpha")]
    pub contact_reduction: f64,
}

impl Default for Capillary {
    fn default() -> Self {
        Capillary {
            surface_tension: default_surface_tension(),
            contact_angle_deg: default_contact_angle(),
            contact_reduction: default_alpha(),
        }
    }
}

impl LatticeSection {
    /// A lattice of spacing `spacing` (m), step `dt` (s) and relaxation time `tau`, every
    /// other key at its default (TRT, Λ = 3/16, τ− ≤ 10, Mach limit 0.3).
    pub fn new(spacing: f64, dt: f64, tau: f64) -> Self {
        LatticeSection {
            spacing,
            dt,
            tau,
            collision: default_operator(),
            trt_magic: default_magic(),
            tau_minus_max: default_tau_minus_max(),
            mrt_bulk_rate: one(),
            gravity_in_fluid: false,
            mach_limit: default_mach_limit(),
            streaming: Streaming::InPlace,
            storage: Storage::F64,
        }
    }

    /// The same lattice with this collision operator.
    pub fn with_collision(mut self, collision: Operator) -> Self {
        self.collision = collision;
        self
    }
}

impl Dem {
    /// Quartz grains with these unbonded contact stiffnesses (N/m), every other key at its
    /// default.
    pub fn new(normal_stiffness: f64, tangential_stiffness: f64) -> Self {
        Dem {
            density: default_grain_density(),
            normal_stiffness,
            tangential_stiffness,
            friction: half(),
            restitution: half(),
            global_damping: 0.0,
            safety_factor: default_safety(),
            substepping: yes(),
        }
    }
}

impl Grain {
    /// A grain of `radius` (m) centred at (`x`, `y`) (m).
    pub fn new(x: f64, y: f64, radius: f64) -> Self {
        Grain {
            x,
            y,
            radius,
            density: None,
            velocity: [0.0; 2],
            spin: 0.0,
            fixed: false,
        }
    }
}

impl BubbleEntry {
    /// A free bubble of `radius` (m) centred at (`x`, `y`) (m), at the default gas density.
    pub fn new(x: f64, y: f64, radius: f64) -> Self {
        BubbleEntry {
            x,
            y,
            radius,
            density: default_bubble_density(),
            drive: DriveKind::None,
            drive_value: 0.0,
            drive_ramp: 0.0,
        }
    }

    /// The same bubble with its vertical velocity held at `velocity` (m/s).
    pub fn driven_up(mut self, velocity: f64) -> Self {
        self.drive = DriveKind::VerticalVelocity;
        self.drive_value = velocity;
        self
    }
}
