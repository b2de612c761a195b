//! The quantities a scene implies, computed once: relaxation and viscosity, Mach and grid
//! Reynolds numbers, the hydrostatic density contrast, the marker spacing, the DEM's critical
//! step and sub-steps, the memory the build allocates and the work of the run. `ebullition
//! check` prints and judges these; nothing else re-derives them.
//!
//! Every lattice ↔ SI conversion goes through [`crate::units`]. The units are in the field
//! names: `_si`/`_m2_s`/`_s`/`_m`/`_n`/`_pa` SI, `_lattice` lattice units, `_h` lattice
//! spacings, `_bytes` bytes.
//!
//! ```
//! use ebullition_coupling::derived;
//! use ebullition_coupling::scene::*;
//! let scene = Scene {
//!     name: "box".into(),
//!     description: String::new(),
//!     domain: Domain::new(0.004, 0.002).with_edges(EdgePair::Periodic, EdgePair::Wall),
//!     fluid: Fluid::default(),
//!     environment: Environment::default(),
//!     lattice: Some(LatticeSection {
//!         spacing: 1e-4, dt: 1e-3, tau: 0.53, collision: Operator::Trt,
//!         trt_magic: 0.1875, tau_minus_max: 10.0, mrt_bulk_rate: 1.0,
//!         gravity_in_fluid: false, mach_limit: 0.3, streaming: Streaming::InPlace,
//!         storage: Storage::F64,
//!     }),
//!     ibm: Ibm::default(),
//!     coupling: Coupling::default(),
//!     dem: None,
//!     grain: vec![],
//!     packing: None,
//!     bonds: None,
//!     capillary: Capillary::default(),
//!     bubble: vec![],
//!     run: Run { end_time: 1.0, output_interval: 10, snapshot_times: vec![], dt: None },
//!     output: Default::default(),
//! };
//! let d = derived(&scene);
//! assert_eq!((d.nx, d.ny), (Some(40), Some(20)));
//! // ν = (τ − ½)/3 h²/Δt = 0.01 · (1e-4 m)²/(1e-3 s) = 1e-7 m²/s.
//! assert!((d.nu_si.unwrap() / 1e-7 - 1.0).abs() < 1e-12);
//! assert_eq!(d.cell_updates, 800.0 * 1000.0);
//! ```

use crate::scene::{DriveKind, GrainCoupling, Scene};
use crate::units::{self, CS_LATTICE, SceneUnits};
use std::f64::consts::PI;

/// Every derived quantity of a scene (`None` where the scene lacks the phase it needs).
#[derive(Clone, Debug, PartialEq)]
pub struct Derived {
    /// Fluid steps to the end time.
    pub steps: u64,
    /// The fluid step Δt (s).
    pub dt_s: f64,
    /// The velocity scale of Mach and Reynolds ([`velocity_scale`], m/s).
    pub velocity_scale_m_s: f64,
    /// The fastest grain's estimated settling (or initial) speed ([`settling_speed`], m/s);
    /// `None` without a fluid or without grains that can move.
    pub settling_speed_m_s: Option<f64>,
    /// The fastest any body is expected to move (m/s): the larger of `velocity_scale_m_s` and
    /// `settling_speed_m_s`. Mach and the grid Reynolds number are taken at this speed.
    pub body_speed_m_s: f64,

    /// Lattice cells in x.
    pub nx: Option<usize>,
    /// Lattice cells in y.
    pub ny: Option<usize>,
    /// Relaxation time τ.
    pub tau: Option<f64>,
    /// Lattice viscosity ν = (τ − ½)/3 (h²/Δt).
    pub nu_lattice: Option<f64>,
    /// The viscosity τ, h and Δt imply (m²/s).
    pub nu_si: Option<f64>,
    /// The fluid's viscosity (m²/s), as the scene gives it.
    pub nu_fluid_m2_s: f64,
    /// `nu_si` over the fluid's viscosity, minus 1.
    pub viscosity_mismatch: Option<f64>,
    /// The τ that would give the fluid's viscosity at this h and Δt.
    pub tau_for_fluid: Option<f64>,
    /// Mach number at `body_speed_m_s`.
    pub mach: Option<f64>,
    /// Grid Reynolds number u h/ν at `body_speed_m_s`.
    pub grid_reynolds: Option<f64>,
    /// g H/c_s², the density contrast over the domain (only with gravity in the fluid).
    pub hydrostatic_density_contrast: Option<f64>,

    /// Smallest immersed-boundary radius (κR for grains, R for bubbles), in h.
    pub min_body_radius_h: Option<f64>,
    /// Largest immersed-boundary radius, in h.
    pub max_body_radius_h: Option<f64>,
    /// Marker spacing on the largest body (h).
    pub marker_spacing_h: Option<f64>,
    /// Markers of all bodies together.
    pub markers: Option<usize>,
    /// Hydraulic radius κR of the smallest grain (h).
    pub grain_hydraulic_radius_h: Option<f64>,
    /// Throat between touching smallest grains, 2R(1 − κ) (h).
    pub pore_throat_h: Option<f64>,
    /// The throat the fluid needs to pass (h): on the immersed boundary two kernel half-widths
    /// plus a cell, on partially saturated cells [`PSM_THROAT_CELLS`].
    pub pore_throat_needed_h: Option<f64>,
    /// How the grains meet the fluid (with grains and a lattice).
    pub grain_coupling: Option<GrainCoupling>,
    /// The smallest grain's hydraulic diameter 2κR in cells: the resolution per grain.
    pub grain_cells_per_diameter: Option<f64>,

    /// Largest stress a bond carries before it fails: strength over its width 2 R_min b (Pa).
    pub bond_stress_pa: Option<f64>,
    /// The lattice fluid's pressure scale ρ c_s² (Pa).
    pub fluid_pressure_pa: Option<f64>,
    /// The lattice's sound speed c_s h/Δt (m/s).
    pub sound_speed_m_s: Option<f64>,
    /// `bond_stress_pa` over `fluid_pressure_pa`.
    pub bond_stress_over_fluid_pressure: Option<f64>,

    /// Solid area fraction of the packing in its region (bubbles excluded).
    pub packing_area_fraction: Option<f64>,
    /// The packing's skeleton against the lattice fluid's bulk modulus ρ c_s² (with a lattice,
    /// a packing and a `[dem]` section).
    pub skeleton: Option<Skeleton>,

    /// The DEM's step (only with grains and a `[dem]` section).
    pub dem: Option<DemStep>,
    /// The stiffest contact or bond mode with the fluid's added mass, in fluid steps (only
    /// with moving grains and a `[dem]` section).
    pub contact_period: Option<ContactPeriod>,
    /// Particle steps the DEM takes over the run.
    pub dem_particle_steps: f64,

    /// The largest capillary force 2 R_p T_s sin²(θ/2) (N per body).
    pub capillary_force_n: Option<f64>,
    /// The smallest bubble buoyancy |ρ_f − ρ_b| π R² b g (N).
    pub bubble_buoyancy_n: Option<f64>,
    /// `capillary_force_n` over `bubble_buoyancy_n`.
    pub capillary_to_buoyancy: Option<f64>,

    /// Fluid cell updates over the run.
    pub cell_updates: f64,
    /// What the build allocates, buffer by buffer.
    pub memory: Memory,
    /// `memory.total_bytes()`.
    pub memory_bytes: usize,
}

/// The DEM's critical step and sub-steps (docs/model.md §3).
#[derive(Clone, Debug, PartialEq)]
pub struct DemStep {
    /// Critical step 2/ω of the stiffest mode (s).
    pub critical_step_s: f64,
    /// Which mode sets it: `normal`, `tangential`, `bond-*`, `bubble-grain`.
    pub critical_mode: &'static str,
    /// The step taken, safety factor × critical (s).
    pub step_s: f64,
    /// Sub-steps per fluid step the step needs, ⌈Δt/step⌉ ≥ 1.
    pub substeps_needed: u64,
    /// Sub-steps per fluid step taken: `substeps_needed`, or 1 without sub-cycling.
    pub substeps: u64,
    /// Grains (explicit plus packed).
    pub grains: usize,
    /// The smallest grain radius (m).
    pub smallest_radius_m: f64,
}

/// The units of a scene, as [`crate::Simulation::from_scene`] sets them (h = 1 m without a
/// lattice).
pub fn scene_units(scene: &Scene) -> SceneUnits {
    SceneUnits {
        h_si: scene.lattice.as_ref().map_or(1.0, |l| l.spacing),
        dt_si: scene.dt(),
        rho_si: scene.fluid.density,
        thickness_si: scene.domain.thickness,
    }
}

/// Grains of the scene: explicit plus packed.
pub fn grain_count(scene: &Scene) -> usize {
    scene.grain.len() + scene.packing.as_ref().map_or(0, |p| p.count as usize)
}

/// Smallest and largest grain radius of the scene (m; zeros without grains).
pub fn grain_radius_range(s: &Scene) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = 0.0f64;
    for g in &s.grain {
        lo = lo.min(g.radius);
        hi = hi.max(g.radius);
    }
    if let Some(p) = s.packing.as_ref().filter(|p| p.count > 0) {
        lo = lo.min(p.radius_min);
        hi = hi.max(p.radius_max);
    }
    if hi == 0.0 { (0.0, 0.0) } else { (lo, hi) }
}

/// Σ `per_disk`(R) over the radii R (m) of the scene's packed grains, as the build will draw
/// them (`ebullition_dem::packing::drawn_radii`), so that the sizes that scale with each
/// grain are counted at its own radius, not the largest; `count` × `per_disk`(R_max) where
/// they cannot be drawn. 0 without a packing. `per_disk` gives `N` quantities, summed in one
/// pass over the radii.
pub(crate) fn packed_sum<const N: usize>(
    s: &Scene,
    per_disk: impl Fn(f64) -> [f64; N],
) -> [f64; N] {
    let Some(p) = s.packing.as_ref().filter(|p| p.count > 0) else {
        return [0.0; N];
    };
    let add = |mut acc: [f64; N], v: [f64; N]| {
        acc.iter_mut().zip(v).for_each(|(a, v)| *a += v);
        acc
    };
    let drawn = crate::phases::grains::packing_spec(s, 1.0)
        .filter(|_| p.count as usize <= ebullition_dem::packing::MAX_DISKS)
        .and_then(|spec| {
            ebullition_dem::packing::drawn_radii(&spec)
                .map(|r| r.map(&per_disk).fold([0.0; N], add))
        });
    drawn.unwrap_or_else(|| per_disk(p.radius_max).map(|v| p.count as f64 * v))
}

/// The drag coefficient of the grains' settling estimate ([`settling_speed`]). A circular
/// cylinder's C_D is about 1 or more at every Reynolds number below the drag crisis (≈ 1.0–1.5
/// for 10² < Re < 2·10⁵, larger below; Tritton 1959, Wieselsberger 1921): with C_D = 1 the
/// estimate bounds the terminal speed from above; a bed's hindered settling is slower still.
pub const SETTLING_DRAG_COEFFICIENT: f64 = 1.0;

/// The fastest speed a grain that can move will reach (m/s), or `None` without a fluid or
/// without such grains: over the packing (at its largest radius) and the explicit grains that
/// are not fixed, the larger of the grain's initial speed and its terminal settling speed, from
/// (ρ_s − ρ_f) g π R² = ½ ρ_f U² C_D 2R per unit thickness:
/// U = √(π R g |ρ_s/ρ_f − 1| / C_D) with C_D = [`SETTLING_DRAG_COEFFICIENT`].
///
/// Quartz in water at R = 1.25 mm settles at ≤ 0.25 m/s by this estimate; `sand-psm`'s bed was
/// seen falling at up to 0.3 m/s, pushed by the grains above it.
pub fn settling_speed(s: &Scene) -> Option<f64> {
    let dem = s.dem.as_ref()?;
    s.lattice.as_ref()?;
    let (g, rho_f) = (s.environment.gravity.abs(), s.fluid.density);
    let terminal = |radius: f64, density: f64| {
        (std::f64::consts::PI * radius * g * (density / rho_f - 1.0).abs()
            / SETTLING_DRAG_COEFFICIENT)
            .sqrt()
    };
    let packed = s
        .packing
        .as_ref()
        .filter(|p| p.count > 0)
        .map(|p| terminal(p.radius_max, dem.density));
    let explicit = s.grain.iter().filter(|gr| !gr.fixed).map(|gr| {
        let speed = (gr.velocity[0] * gr.velocity[0] + gr.velocity[1] * gr.velocity[1]).sqrt();
        terminal(gr.radius, gr.density.unwrap_or(dem.density)).max(speed)
    });
    packed.into_iter().chain(explicit).reduce(f64::max)
}

/// A velocity scale for Mach and Reynolds (m/s): the largest over the bubbles of the buoyant
/// scale √(2 R g |1 − ρ_b/ρ_f|), or of the drive where one sets the speed, and the inflow's
/// speed where an edge pair is `"flow"`.
pub fn velocity_scale(s: &Scene) -> f64 {
    let g = s.environment.gravity;
    s.bubble
        .iter()
        .map(|b| {
            let buoyant = (2.0 * b.radius * g * (1.0 - b.density / s.fluid.density).abs()).sqrt();
            match b.drive {
                DriveKind::None => buoyant,
                DriveKind::InitialVelocity => buoyant.max(b.drive_value.abs()),
                // The vertical velocity is held: the drive, not buoyancy, sets the speed.
                DriveKind::VerticalVelocity => b.drive_value.abs(),
                DriveKind::Acceleration => (2.0 * b.radius * (g + b.drive_value.abs()))
                    .sqrt()
                    .max(buoyant),
            }
        })
        .fold(s.domain.inflow.map_or(0.0, |i| i.speed.abs()), f64::max)
}

/// The derived quantities of `scene` (see [`Derived`]).
pub fn derived(scene: &Scene) -> Derived {
    let s = scene;
    let units = scene_units(s);
    let steps = s.steps();
    let u_scale = velocity_scale(s);
    let settling = settling_speed(s);
    let mut d = Derived {
        steps,
        dt_s: s.dt(),
        velocity_scale_m_s: u_scale,
        settling_speed_m_s: settling,
        body_speed_m_s: settling.map_or(u_scale, |v| v.max(u_scale)),
        nx: None,
        ny: None,
        tau: None,
        nu_lattice: None,
        nu_si: None,
        nu_fluid_m2_s: s.fluid.viscosity,
        viscosity_mismatch: None,
        tau_for_fluid: None,
        mach: None,
        grid_reynolds: None,
        hydrostatic_density_contrast: None,
        min_body_radius_h: None,
        max_body_radius_h: None,
        marker_spacing_h: None,
        markers: None,
        grain_hydraulic_radius_h: None,
        pore_throat_h: None,
        pore_throat_needed_h: None,
        grain_coupling: None,
        grain_cells_per_diameter: None,
        bond_stress_pa: None,
        fluid_pressure_pa: None,
        sound_speed_m_s: None,
        bond_stress_over_fluid_pressure: None,
        packing_area_fraction: packing_area_fraction(s),
        skeleton: None,
        dem: dem_step(s),
        contact_period: contact::contact_period(s),
        dem_particle_steps: 0.0,
        capillary_force_n: None,
        bubble_buoyancy_n: None,
        capillary_to_buoyancy: None,
        cell_updates: 0.0,
        memory: Memory::default(),
        memory_bytes: 0,
    };
    if let Some(dem) = &d.dem {
        d.dem_particle_steps = dem.grains as f64 * dem.substeps as f64 * steps as f64;
    }
    if let (Some(l), Some((nx, ny))) = (&s.lattice, s.lattice_size()) {
        let nu_lattice = units::nu_lattice_of_tau(l.tau);
        let nu_si = units.viscosity_si(nu_lattice);
        // Mach and the grid Reynolds number at the fastest any body will move: the bubbles and
        // the inflow (`velocity_scale`), or the grains settling.
        let u_lattice = units.speed_lattice(d.body_speed_m_s);
        d.nx = Some(nx);
        d.ny = Some(ny);
        d.tau = Some(l.tau);
        d.nu_lattice = Some(nu_lattice);
        d.nu_si = Some(nu_si);
        d.viscosity_mismatch = Some(nu_si / s.fluid.viscosity - 1.0);
        d.tau_for_fluid = Some(units::tau_of_nu_lattice(
            units.viscosity_lattice(s.fluid.viscosity),
        ));
        // u/c_s with c_s = CS_LATTICE = 1/√3, as u √3: the figures `check` has always printed,
        // bit for bit.
        d.mach = Some(u_lattice * 3f64.sqrt());
        d.grid_reynolds = Some(u_lattice / nu_lattice);
        if l.gravity_in_fluid {
            let g = units.acceleration_lattice(s.environment.gravity);
            let height = units.length_lattice(s.domain.height);
            d.hydrostatic_density_contrast = Some(g * height / (CS_LATTICE * CS_LATTICE));
        }
        d.cell_updates = (nx * ny) as f64 * steps as f64;
        // c_s = CS_LATTICE h/Δt, as (h/Δt)/√3 (bit for bit what `check` has always printed),
        // and the lattice fluid's pressure scale (its bulk modulus) ρ c_s².
        let c_s = units.speed_si(1.0) / 3f64.sqrt();
        let fluid_pressure = s.fluid.density * c_s * c_s;
        d.skeleton = skeleton::skeleton(s, fluid_pressure);
        immersed_boundary(s, &units, &mut d);
        bond_stress(s, c_s, fluid_pressure, &mut d);
    }
    capillary(s, &mut d);
    d.memory = memory(s, d.markers.unwrap_or(0));
    d.memory_bytes = d.memory.total_bytes();
    d
}

/// Radii, marker spacing and count, hydraulic radius and pore throat.
fn immersed_boundary(s: &Scene, units: &SceneUnits, d: &mut Derived) {
    let ibm = &s.ibm;
    let kappa = ibm.hydraulic_radius_factor;
    let (grain_min, grain_max) = grain_radius_range(s);
    if grain_max == 0.0 && s.bubble.is_empty() {
        return;
    }
    let psm = s.coupling.grains == GrainCoupling::Psm;
    if grain_max > 0.0 {
        d.grain_coupling = Some(s.coupling.grains);
        d.grain_cells_per_diameter = Some(units.length_lattice(2.0 * kappa * grain_min));
        d.grain_hydraulic_radius_h = Some(units.length_lattice(kappa * grain_min));
        d.pore_throat_h = Some(units.length_lattice(2.0 * grain_min * (1.0 - kappa)));
        d.pore_throat_needed_h = Some(if psm {
            PSM_THROAT_CELLS
        } else {
            2.0 * (ibm.kernel.support_h() / 2.0 + 1.0)
        });
    }
    // IBM radii: κR for grains (unless they are on partially saturated cells), R for bubbles.
    let mut radii: Vec<f64> = s.bubble.iter().map(|b| b.radius).collect();
    if grain_max > 0.0 && !psm {
        radii.push(kappa * grain_min);
        radii.push(kappa * grain_max);
    }
    if radii.is_empty() {
        return;
    }
    let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    d.min_body_radius_h = Some(units.length_lattice(r_min));
    d.max_body_radius_h = Some(units.length_lattice(r_max));
    d.marker_spacing_h = Some(match ibm.markers {
        Some(n) => units.length_lattice(2.0 * PI * r_max / n as f64),
        None => ibm.marker_spacing,
    });
    d.markers = Some(marker_count(s, units));
}

/// The fluid a throat between touching grains on partially saturated cells needs, cells: a cut
/// cell on either side and about one cell of fluid between (docs/model.md §2b).
pub const PSM_THROAT_CELLS: f64 = 2.0;

/// Markers of every body as the immersed boundary places them (`MarkerSpacing::count` on κR
/// for grains, R for bubbles; packed grains at the top of their radius range, so that the
/// count bounds the build's), saturating at `usize::MAX`.
fn marker_count(s: &Scene, units: &SceneUnits) -> usize {
    let per_body = |radius_m: f64| match s.ibm.markers {
        Some(n) => n as usize,
        None => ((std::f64::consts::TAU * units.length_lattice(radius_m) / s.ibm.marker_spacing)
            .ceil() as usize)
            .max(3),
    };
    let kappa = s.ibm.hydraulic_radius_factor;
    let (grains, packed) = if s.coupling.grains == GrainCoupling::Psm {
        (0, 0)
    } else {
        (
            s.grain
                .iter()
                .map(|g| per_body(kappa * g.radius))
                .fold(0, usize::saturating_add),
            // f64 to usize saturates: an absurd count reads as usize::MAX.
            packed_sum(s, |r| [per_body(kappa * r) as f64])[0] as usize,
        )
    };
    let bubbles = s
        .bubble
        .iter()
        .map(|b| per_body(b.radius))
        .fold(0, usize::saturating_add);
    grains.saturating_add(packed).saturating_add(bubbles)
}

/// The stress a bond carries before it fails against the lattice fluid's pressure scale
/// `pressure` = ρ c_s² (sound speed `c_s`, m/s; see `ebullition check`'s
/// `fluid-softer-than-bonds`).
fn bond_stress(s: &Scene, c_s: f64, pressure: f64, d: &mut Derived) {
    let (r_min, r_max) = grain_radius_range(s);
    let Some(bonds) = s.bonds.as_ref().filter(|_| r_max > 0.0) else {
        return;
    };
    // The dem crate's bond width, w = 2 min(R₁, R₂) (λ = 1), over the thickness b.
    let stress =
        bonds.tensile_strength.max(bonds.shear_strength) / (2.0 * r_min * s.domain.thickness);
    d.bond_stress_pa = Some(stress);
    d.sound_speed_m_s = Some(c_s);
    d.fluid_pressure_pa = Some(pressure);
    d.bond_stress_over_fluid_pressure = Some(stress / pressure);
}

/// Solid area fraction of the packing: mean disk area for radii uniform in [a, b],
/// π (a² + ab + b²)/3, over the region less the bubbles.
fn packing_area_fraction(s: &Scene) -> Option<f64> {
    let p = s.packing.as_ref()?;
    let [x0, y0, x1, y1] = p
        .region
        .unwrap_or([0.0, 0.0, s.domain.width, s.domain.height]);
    let (a, b) = (p.radius_min, p.radius_max);
    let solid = p.count as f64 * PI * (a * a + a * b + b * b) / 3.0;
    let bubbles: f64 = s.bubble.iter().map(|b| PI * b.radius * b.radius).sum();
    Some(solid / ((x1 - x0) * (y1 - y0) - bubbles))
}

/// DEM critical step and sub-steps (docs/model.md §3), bounding those of the simulation from
/// above: grains of the smallest radius everywhere.
fn dem_step(s: &Scene) -> Option<DemStep> {
    let dem = s.dem.as_ref()?;
    let (r_min, r_max) = grain_radius_range(s);
    if r_max == 0.0 {
        return None;
    }
    let dt = s.dt();
    let b = s.domain.thickness;
    // The lightest grain that moves bounds the mass from below: the smallest radius at the
    // smallest density. Fixed grains alone have no modes of their own (infinite mass), only
    // those of a bubble against them.
    let rho_min = crate::phases::grains::lightest_grain_density(s).unwrap_or(f64::INFINITY);
    let m_min = rho_min * PI * r_min * r_min * b;
    let i_min = 0.5 * m_min * r_min * r_min;
    // Two of the smallest grains bound m* of a pair (m/2); a lone grain meets only walls (m).
    let grains = grain_count(s);
    let m_star = if grains >= 2 { 0.5 * m_min } else { m_min };
    let mut w2 = vec![
        (dem.normal_stiffness / m_star, "normal"),
        (3.0 * dem.tangential_stiffness / m_star, "tangential"),
    ];
    if let Some(bonds) = &s.bonds {
        let pair = 0.5 * m_min;
        // k_r = K_n^b w²/12 with w = 2 min(R₁, R₂) (the dem crate's bond width, λ = 1).
        let k_r = bonds.normal_stiffness * (2.0 * r_min).powi(2) / 12.0;
        // A dashpot of ratio ζ lowers the limit to 2(√(1 + ζ²) − ζ)/ω (as the dem crate).
        let z = bonds.damping_ratio;
        let damped = ((1.0 + z * z).sqrt() - z).powi(-2);
        w2.push((bonds.normal_stiffness / pair * damped, "bond-normal"));
        w2.push((
            3.0 * bonds.tangential_stiffness / pair * damped,
            "bond-tangential",
        ));
        w2.push((k_r * 2.0 / i_min, "bond-rotation"));
    }
    for bub in &s.bubble {
        // Bubble–grain contact α k_n against the bubble's mass with its virtual mass (none
        // with the implicit added mass, whose mass is known only once the solver runs: the
        // gas mass alone bounds it, as the simulation's sub-step does).
        let v = PI * bub.radius * bub.radius * b;
        let c_v = if s.ibm.implicit_added_mass {
            0.0
        } else {
            s.ibm.virtual_mass
        };
        let m_b = bub.density * v + c_v * s.fluid.density * v;
        let m = 1.0 / (1.0 / m_b + 1.0 / m_min);
        w2.push((
            s.capillary.contact_reduction * dem.normal_stiffness / m,
            "bubble-grain",
        ));
    }
    let (omega2, mode) = stiffest(w2);
    let critical = 2.0 / omega2.sqrt();
    if !critical.is_finite() {
        // Nothing moves: no step to resolve.
        return None;
    }
    let step = dem.safety_factor * critical;
    let needed = (dt / step).ceil().max(1.0) as u64;
    Some(DemStep {
        critical_step_s: critical,
        critical_mode: mode,
        step_s: step,
        substeps_needed: needed,
        substeps: if dem.substepping { needed } else { 1 },
        grains,
        smallest_radius_m: r_min,
    })
}

/// The mode of largest ω² among `(ω², name)` pairs, the first of equals (`(0, "normal")` for
/// none).
fn stiffest(modes: Vec<(f64, &'static str)>) -> (f64, &'static str) {
    modes
        .into_iter()
        .fold((0.0, "normal"), |a, b| if b.0 > a.0 { b } else { a })
}

/// The largest capillary force against the smallest bubble buoyancy (only with grains and
/// bubbles).
fn capillary(s: &Scene, d: &mut Derived) {
    let (_, r_max) = grain_radius_range(s);
    if r_max == 0.0 || s.bubble.is_empty() {
        return;
    }
    let c = &s.capillary;
    let theta = c.contact_angle_deg.to_radians();
    // 2D closure (eq. 3): max 2 R_p T_s sin²(θ/2), per body (not scaled by thickness).
    let f_cap = 2.0 * r_max * c.surface_tension * (theta / 2.0).sin().powi(2);
    let buoyancy = s
        .bubble
        .iter()
        .map(|b| {
            (s.fluid.density - b.density).abs()
                * PI
                * b.radius
                * b.radius
                * s.domain.thickness
                * s.environment.gravity
        })
        .fold(f64::INFINITY, f64::min);
    d.capillary_force_n = Some(f_cap);
    d.bubble_buoyancy_n = Some(buoyancy);
    d.capillary_to_buoyancy = Some(f_cap / buoyancy);
}

mod contact;
mod memory;
mod skeleton;

pub use contact::ContactPeriod;
pub use memory::Memory;
use memory::memory;
pub use skeleton::{COORDINATION, Skeleton, WATER_BULK_MODULUS_PA};

#[cfg(test)]
mod tests;
