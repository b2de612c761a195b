//! Scenes: the description of one simulation, in SI units, as plain data.
//!
//! A scene says which phases exist (a [`LatticeSection`] makes a fluid; grains, explicit or a
//! [`Packing`], make a DEM skeleton; [`BubbleEntry`]s make gas bubbles), the domain, the fluid,
//! the collision operator, the immersed-boundary settings, the run length and the outputs. It
//! derives serde with `deny_unknown_fields` on every table, so a file format (the CLI reads
//! TOML) rejects misspelt keys; [`Scene::validate`] checks every value against its domain and
//! names the dotted key (`lattice.tau`, `bubble[1].radius`) of the first one outside it.
//!
//! A scene written in code starts from [`Scene::new`] (a domain and a run, every optional
//! section at its default) and adds what it needs; each section has a constructor that takes
//! its required values and sets the rest to the defaults a scene file gets:
//!
//! ```
//! use ebullition_coupling::scene::*;
//! // A 1 × 2 cm water box with one bubble and no fluid solver, 1 s at Δt = 1 ms.
//! let scene = Scene::new("box", Domain::new(0.01, 0.02), Run::new(1.0).with_dt(1e-3))
//!     .with_bubble(BubbleEntry::new(0.005, 0.005, 1e-3));
//! assert!(scene.validate().is_ok());
//! assert_eq!(scene.steps(), 1000);
//! // The same box with a lattice of 0.2 mm spacing at τ = 0.53.
//! let fluid = scene.clone().with_lattice(LatticeSection::new(2e-4, 4e-4, 0.53));
//! assert_eq!(fluid.lattice_size(), Some((50, 100)));
//! ```
//!
//! # Files
//!
//! - `sections.rs`: the optional sections (lattice, fluid, environment, IBM, DEM, grains,
//!   packing, bonds, bubbles, capillary);
//! - `validate.rs`: [`Scene::validate`];
//! - `defaults.rs`: the defaults of the optional keys, shared by serde and the constructors.

mod defaults;
mod output;
mod sections;
mod validate;

pub use output::*;
pub use sections::*;
pub(crate) use validate::shown;
pub use validate::{
    MAX_CELLS, MAX_IBM_PASSES, MAX_MARKERS_PER_BODY, MAX_STEPS, MIN_MARKER_SPACING_H,
};

use defaults::*;
use serde::{Deserialize, Serialize};

/// Boundary condition of a pair of opposite domain edges.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum EdgePair {
    /// No-slip walls (half-way bounce-back for the fluid, contact walls for the bodies). Default.
    #[default]
    Wall,
    /// Periodic: what leaves one edge enters the other.
    Periodic,
    /// Open to the fluid: an inflow at the first edge (left of `x_edges`, bottom of
    /// `y_edges`) with the velocity of `[domain.inflow]`, and an outflow at the second at the
    /// pressure of `[domain.outflow]`. The bodies see contact walls at both, as at `"wall"`:
    /// the fluid passes, the grains and bubbles stay in the box.
    Flow,
}

impl EdgePair {
    /// True for [`EdgePair::Periodic`]; the other kinds bound the bodies with contact walls.
    pub fn is_periodic(self) -> bool {
        self == EdgePair::Periodic
    }
}

/// The velocity profile of an inflow edge (`[domain.inflow] profile`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum InflowProfile {
    /// A parabola across the edge, zero at its two ends and `speed` in the middle (the mean
    /// is ⅔ of it): the developed flow of a channel between walls. Default.
    #[default]
    Parabolic,
    /// The same speed all along the edge.
    Uniform,
}

/// The inflow edge of a `"flow"` pair (`[domain.inflow]`): the fluid enters normal to the
/// edge.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inflow {
    /// The profile along the edge. Default `"parabolic"`.
    #[serde(default)]
    pub profile: InflowProfile,
    /// The speed into the box, m/s: everywhere on a uniform edge, the centre line's on a
    /// parabolic one.
    pub speed: f64,
}

/// The outflow edge of a `"flow"` pair (`[domain.outflow]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Outflow {
    /// The pressure held along the edge, Pa, relative to the fluid's reference (the lattice
    /// density ρ = 1 + p/(ρ₀ c_s²)); uniform along the edge. Default 0.
    #[serde(default)]
    pub pressure: f64,
}

/// The domain: a rectangle with its lower-left corner at the origin, y up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Width in x, m.
    pub width: f64,
    /// Height in y, m.
    pub height: f64,
    /// Out-of-plane thickness b of every disk, m. Default `1.0` (docs/model.md: the paper's forces
    /// in newtons only make sense per 1 m of depth).
    #[serde(default = "one")]
    pub thickness: f64,
    /// The left and right edges. Default `"wall"`.
    #[serde(default)]
    pub x_edges: EdgePair,
    /// The bottom and top edges. Default `"wall"`.
    #[serde(default)]
    pub y_edges: EdgePair,
    /// The inflow of the `"flow"` pair; required with one, refused without.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inflow: Option<Inflow>,
    /// The outflow of the `"flow"` pair (default: pressure 0); refused without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outflow: Option<Outflow>,
}

/// Run length and outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// Simulated time at the end, s.
    pub end_time: f64,
    /// Steps between rows of the CSV outputs. Default `1000`.
    #[serde(default = "default_output_interval")]
    pub output_interval: u64,
    /// Simulated times of the PNG snapshots, s. Default: none.
    #[serde(default)]
    pub snapshot_times: Vec<f64>,
    /// Fluid step for a scene without a lattice (DEM and bubbles only), s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
}

/// A whole scene, as read from TOML.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name, used for the default output folder.
    pub name: String,
    /// One line on what the scene is.
    #[serde(default)]
    pub description: String,
    /// The domain.
    pub domain: Domain,
    /// The fluid's properties (also needed without a lattice: buoyancy).
    #[serde(default)]
    pub fluid: Fluid,
    /// Gravity and the top pressure.
    #[serde(default)]
    pub environment: Environment,
    /// The lattice; absent: no fluid phase is built.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lattice: Option<LatticeSection>,
    /// Immersed-boundary settings (used when a lattice and bodies exist).
    #[serde(default)]
    pub ibm: Ibm,
    /// How the grains meet the fluid (immersed boundary or partially saturated cells).
    #[serde(default, skip_serializing_if = "Coupling::is_default")]
    pub coupling: Coupling,
    /// Grain material and DEM numerics (required when grains exist).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dem: Option<Dem>,
    /// Explicit grains.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub grain: Vec<Grain>,
    /// A generated packing (in addition to explicit grains).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub packing: Option<Packing>,
    /// Bonds between initially close grains; absent: no bonds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bonds: Option<Bonds>,
    /// Bubble–grain interaction.
    #[serde(default)]
    pub capillary: Capillary,
    /// The bubbles.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bubble: Vec<BubbleEntry>,
    /// Run length and outputs.
    pub run: Run,
    /// What `run` writes besides the rows and snapshots of `run` (frames, fields, precision,
    /// `grains.csv`); all defaults: not written.
    #[serde(default, skip_serializing_if = "Output::is_default")]
    pub output: Output,
}

impl Domain {
    /// A `width` × `height` box (m) with walls on every edge and the default thickness.
    pub fn new(width: f64, height: f64) -> Self {
        Domain {
            width,
            height,
            thickness: one(),
            x_edges: EdgePair::Wall,
            y_edges: EdgePair::Wall,
            inflow: None,
            outflow: None,
        }
    }

    /// The same domain with these edges.
    pub fn with_edges(mut self, x_edges: EdgePair, y_edges: EdgePair) -> Self {
        self.x_edges = x_edges;
        self.y_edges = y_edges;
        self
    }
}

impl Run {
    /// A run to `end_time` (s) with the default output interval and no snapshots.
    pub fn new(end_time: f64) -> Self {
        Run {
            end_time,
            output_interval: default_output_interval(),
            snapshot_times: Vec::new(),
            dt: None,
        }
    }

    /// The same run with the fluid step of a scene without a lattice (s).
    pub fn with_dt(mut self, dt: f64) -> Self {
        self.dt = Some(dt);
        self
    }
}

impl Scene {
    /// A scene of `domain` and `run` with every optional section at its default: no lattice,
    /// no grains, no bubbles, water, standard gravity.
    pub fn new(name: &str, domain: Domain, run: Run) -> Self {
        Scene {
            name: name.into(),
            description: String::new(),
            domain,
            fluid: Fluid::default(),
            environment: Environment::default(),
            lattice: None,
            ibm: Ibm::default(),
            coupling: Coupling::default(),
            dem: None,
            grain: Vec::new(),
            packing: None,
            bonds: None,
            capillary: Capillary::default(),
            bubble: Vec::new(),
            run,
            output: Output::default(),
        }
    }

    /// The same scene with a lattice (a fluid phase).
    pub fn with_lattice(mut self, lattice: LatticeSection) -> Self {
        self.lattice = Some(lattice);
        self
    }

    /// The same scene with grain material and DEM numerics.
    pub fn with_dem(mut self, dem: Dem) -> Self {
        self.dem = Some(dem);
        self
    }

    /// The same scene with one more explicit grain.
    pub fn with_grain(mut self, grain: Grain) -> Self {
        self.grain.push(grain);
        self
    }

    /// The same scene with one more bubble.
    pub fn with_bubble(mut self, bubble: BubbleEntry) -> Self {
        self.bubble.push(bubble);
        self
    }

    /// True when the scene has grains (explicit or generated).
    pub fn has_grains(&self) -> bool {
        !self.grain.is_empty() || self.packing.as_ref().is_some_and(|p| p.count > 0)
    }

    /// Lattice size (nx, ny), when the scene has a lattice.
    pub fn lattice_size(&self) -> Option<(usize, usize)> {
        self.lattice.as_ref().map(|l| {
            (
                (self.domain.width / l.spacing).round() as usize,
                (self.domain.height / l.spacing).round() as usize,
            )
        })
    }

    /// The fluid step: the lattice's Δt, or `run.dt` without a lattice.
    pub fn dt(&self) -> f64 {
        self.lattice
            .as_ref()
            .map_or_else(|| self.run.dt.unwrap_or(f64::NAN), |l| l.dt)
    }

    /// Number of fluid steps to `run.end_time`.
    pub fn steps(&self) -> u64 {
        (self.run.end_time / self.dt()).ceil() as u64
    }
}
