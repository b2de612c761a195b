//! The grains' partially saturated cells (`[coupling] grains = "psm"`): the permeability of a
//! periodic square array of cylinders, and the start of a disk released from rest.

use super::coupled::lattice_scene;
use ebullition_coupling::InternalFluidTerm;
use ebullition_coupling::cover::{LatticeDisk, disk_cover};
use ebullition_coupling::scene::{Dem, EdgePair, GrainCoupling};
use ebullition_coupling::{Simulation, SimulationError};
use ebullition_lbm::{Collision, Lattice, LatticeConfig, LbmError, SolidWeighting};
use std::f64::consts::PI;

/// Table 1 of Sangani & Acrivos (1982): solid fraction c and the dimensionless drag per unit
/// length F/(μU) of a square array of cylinders in Stokes flow, U the superficial velocity.
/// (Their dilute limit is Hasimoto's 4π/(−½ ln c − 0.738 + c − 0.887c² + 2.038c³): 15.55 and
/// 24.82 at c = 0.05 and 0.1.)
pub const SANGANI_ACRIVOS_SQUARE: [(f64, f64); 9] = [
    (0.05, 15.56),
    (0.10, 24.83),
    (0.20, 51.53),
    (0.30, 102.90),
    (0.40, 217.89),
    (0.50, 532.55),
    (0.60, 1.763e3),
    (0.70, 1.352e4),
    (0.75, 1.263e5),
];

/// The table's slope d ln(F/μU)/d ln a at solid fraction `c` (a the cylinder's radius,
/// c ∝ a²), from the neighbouring entries: how far a change of the hydrodynamic radius moves
/// the drag.
pub fn drag_radius_slope(c: f64) -> f64 {
    let t = &SANGANI_ACRIVOS_SQUARE;
    let k = t
        .iter()
        .position(|&(ck, _)| ck >= c)
        .unwrap_or(t.len() - 1)
        .clamp(1, t.len() - 1);
    let (lo, hi) = if k + 1 < t.len() && (t[k].0 - c).abs() < 1e-12 {
        (t[k - 1], t[k + 1])
    } else {
        (t[k - 1], t[k])
    };
    2.0 * (hi.1 / lo.1).ln() / (hi.0 / lo.0).ln()
}

/// The outcome of [`square_array_drag`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArrayDrag {
    /// F/(μU): the drag per unit length over viscosity and superficial velocity.
    pub drag: f64,
    /// The cylinder's radius, cells.
    pub radius_cells: f64,
    /// Steps to the steady state.
    pub steps: u64,
    /// The relative change of U over the last check interval.
    pub residual: f64,
}

/// A fixed cylinder of solid fraction `c` centred in a periodic `side` × `side` cell, on
/// partially saturated cells with the exact disk areas, driven by a uniform force density g
/// along x (Stokes flow: the lattice speed stays below 1e-4). At the steady state the cylinder
/// holds the whole drive, F = g side², and U is the mean velocity of the column of cells
/// farthest from the cylinder (the flux per unit width over the side: the superficial
/// velocity). Steady when U changes by less than 1e-9 relative over `check` steps.
pub fn square_array_drag(
    side: usize,
    c: f64,
    tau: f64,
    collision: Collision,
    weighting: SolidWeighting,
) -> Result<ArrayDrag, LbmError> {
    let l = side as f64;
    let radius = l * (c / PI).sqrt();
    let nu = (tau - 0.5) / 3.0;
    // A speed of 1e-5 for the dilute array: g from the Stokes drag F = (F/μU) μ U.
    let g = 1e-5 * nu * 25.0 / (l * l) * (1.0 / (1.0 - c)).powi(3);
    let mut lattice = Lattice::new(
        LatticeConfig::new(side, side, tau)
            .with_collision(collision)
            .with_force([g, 0.0]),
    )?;
    let disk = LatticeDisk {
        centre: [0.5 * l, 0.5 * l],
        radius,
        velocity: [0.0; 2],
        spin: 0.0,
    };
    let mut entries = Vec::new();
    disk_cover(&[disk], side, side, [true, true], &mut entries);
    lattice.set_solid_cover(weighting, &mut entries)?;
    let check = (side * side / 8).max(200) as u64;
    let superficial = |lattice: &Lattice| {
        let (_, ux, _) = lattice.fields();
        (0..side).map(|j| ux[j * side]).sum::<f64>() / l
    };
    let (mut steps, mut u_old, mut residual) = (0u64, 0.0f64, f64::INFINITY);
    // The slowest mode decays as ν (2π/side)²: 200 of its times bound the run.
    let limit = (200.0 * l * l / (4.0 * PI * PI * nu)) as u64;
    while steps < limit {
        for _ in 0..check {
            lattice.step();
        }
        steps += check;
        let u = superficial(&lattice);
        if !u.is_finite() {
            break;
        }
        residual = ((u - u_old) / u).abs();
        u_old = u;
        if residual < 1e-9 {
            break;
        }
    }
    let mu = nu; // ρ = 1
    Ok(ArrayDrag {
        drag: g * l * l / (mu * u_old),
        radius_cells: radius,
        steps,
        residual,
    })
}

/// The outcome of [`release_start`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReleaseStart {
    /// The measured acceleration: the slope of the grain's velocity over steps
    /// `window.0..window.1` (lattice units).
    pub acceleration: f64,
    /// (ρ_b − ρ_f) g: the buoyant weight per unit of the grain's volume (lattice units, ρ_f = 1),
    /// so that weight/acceleration is the effective mass in units of ρ_f V.
    pub weight: f64,
    /// (ρ_b − ρ_f) g/(ρ_b + ρ_f): the start of a disk from rest in an inviscid fluid at rest
    /// (added mass ρ_f V).
    pub physical: f64,
    /// (ρ_b − ρ_f) g/(ρ_b + 2ρ_f): what the coupling gives without the internal-fluid term.
    pub without_internal: f64,
    /// The fitting window (steps).
    pub window: (u64, u64),
    /// √(ν t₂)/R: the viscous layer at the window's end over the radius.
    pub viscous_depth: f64,
    /// The solid fraction of the box, π R²/side².
    pub confinement: f64,
}

/// Settings of [`release_start`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Release {
    /// The grain's radius, cells.
    pub radius: f64,
    /// Relaxation time (TRT, Λ = 3/16).
    pub tau: f64,
    /// How the cut cells' fractions become weights.
    pub weighting: SolidWeighting,
    /// Whether the grain gets the internal-fluid term.
    pub internal_term: InternalFluidTerm,
    /// The virtual-mass coefficient C_V of the grain.
    pub virtual_mass: f64,
    /// The fitting window, in sound crossings of R (R/c_s steps).
    pub window: (f64, f64),
}

impl Release {
    /// A grain of `radius` cells at τ = 0.503, B = ε, the internal-fluid term, C_V = 1, the
    /// window 4–12 crossings.
    pub fn new(radius: f64) -> Self {
        Release {
            radius,
            tau: 0.503,
            weighting: SolidWeighting::Fraction,
            internal_term: InternalFluidTerm::Included,
            virtual_mass: 1.0,
            window: (4.0, 12.0),
        }
    }
}

/// A quartz grain (ρ_b = 2.65 ρ_f) of `radius` cells released from rest in the middle of a
/// closed box of 20 R × 20 R, gravity on the grain only ((ρ_b − ρ_f) V g, the fluid at rest in
/// its pressure field), the grain on partially saturated cells (κ = 1). The acceleration is the
/// least-squares slope of U(t) over the window: after the sound wave has crossed the grain a
/// few times (the fluid's added mass is set up through it) and while the viscous layer √(ν t)
/// is still thin.
pub fn release_start(settings: &Release) -> Result<ReleaseStart, SimulationError> {
    let Release {
        radius,
        tau,
        weighting,
        internal_term,
        virtual_mass,
        window,
    } = *settings;
    let (rho_b, g) = (2.65, 2e-6);
    let side = (20.0 * radius).round() as usize;
    let mut scene = lattice_scene(
        "psm-release",
        (side, side),
        tau,
        Collision::trt(),
        (EdgePair::Wall, EdgePair::Wall),
    )?;
    scene.environment.gravity = g;
    scene.coupling.grains = GrainCoupling::Psm;
    scene.coupling.solid_weighting = weighting;
    scene.ibm.hydraulic_radius_factor = 1.0;
    scene.ibm.virtual_mass = virtual_mass;
    scene.dem = Some(Dem {
        density: rho_b,
        normal_stiffness: 1.0,
        tangential_stiffness: 0.5,
        friction: 0.5,
        restitution: 0.5,
        global_damping: 0.0,
        safety_factor: 0.2,
        substepping: true,
    });
    let mid = 0.5 * side as f64;
    scene.grain = vec![ebullition_coupling::scene::Grain::new(mid, mid, radius)];
    let mut sim = Simulation::builder(&scene)
        .internal_term(internal_term)
        .build()?;
    let cs = 1.0 / 3f64.sqrt();
    let (t1, t2) = (
        (window.0 * radius / cs) as u64,
        (window.1 * radius / cs) as u64,
    );
    let (mut n, mut st, mut su, mut stt, mut stu) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for step in 1..=t2 {
        sim.step()?;
        if step >= t1 {
            let t = step as f64;
            let u = sim.grain_velocities()[0].y;
            n += 1.0;
            st += t;
            su += u;
            stt += t * t;
            stu += t * u;
        }
    }
    let slope = (n * stu - st * su) / (n * stt - st * st);
    let weight = (rho_b - 1.0) * g;
    let nu = (tau - 0.5) / 3.0;
    Ok(ReleaseStart {
        acceleration: -slope,
        weight,
        physical: weight / (rho_b + 1.0),
        without_internal: weight / (rho_b + 2.0),
        window: (t1, t2),
        viscous_depth: (nu * t2 as f64).sqrt() / radius,
        confinement: PI * radius * radius / (side * side) as f64,
    })
}

/// The outcome of [`lubrication`].
#[derive(Clone, Debug, PartialEq)]
pub struct Lubrication {
    /// (gap δ in cells, the moving disk's fluid force F_x over μU) every `sample` steps, from the
    /// first gap to the end (the disks overlapping by the last gap).
    pub samples: Vec<(f64, f64)>,
    /// The disks' radius, cells.
    pub radius: f64,
    /// The largest |F| over μU at any step after the start (4 R/c_s steps: the impulsive
    /// start's added-mass spike left out), overlap included.
    pub largest_after_start: f64,
}

/// Two equal disks of `radius` cells on partially saturated cells in a periodic box of
/// 16 R × 8 R, one fixed, the other moving towards it along the line of centres at `speed` (lattice
/// units) from a gap of R until they overlap by `overlap` cells; τ = 1 (TRT). Stokes flow when
/// speed R/ν ≪ 1. Lubrication theory for equal cylinders closing at relative speed U gives
/// F = (3π/2) μ U (R/δ)^{3/2} per unit length (Jeffrey & Onishi 1981).
pub fn lubrication(radius: f64, speed: f64, overlap: f64) -> Result<Lubrication, SimulationError> {
    let tau = 1.0;
    let nu = (tau - 0.5) / 3.0;
    let (nx, ny) = (
        (16.0 * radius).round() as usize,
        (8.0 * radius).round() as usize,
    );
    let scene = lattice_scene(
        "psm-lubrication",
        (nx, ny),
        tau,
        Collision::trt(),
        (EdgePair::Periodic, EdgePair::Periodic),
    )?;
    let y = 0.5 * ny as f64;
    let x_fixed = 0.5 * nx as f64 - 1.5 * radius;
    let x_moving = x_fixed + 3.0 * radius;
    let fixed = ebullition_coupling::RigidDisk::new(glam::DVec2::new(x_fixed, y), radius, 2.65)
        .with_motion(ebullition_coupling::Motion::FIXED);
    let moving = ebullition_coupling::RigidDisk::new(glam::DVec2::new(x_moving, y), radius, 2.65)
        .with_motion(ebullition_coupling::Motion::Prescribed {
            velocity: glam::DVec2::new(-speed, 0.0),
            angular_velocity: 0.0,
        });
    let mut sim = Simulation::builder(&scene)
        .rigid_disks(vec![fixed, moving])
        .rigid_coupling(GrainCoupling::Psm)
        .build()?;
    let mu_u = nu * speed;
    let steps = ((radius + overlap) / speed).ceil() as u64;
    let sample = (steps / 400).max(1);
    let mut out = Lubrication {
        samples: Vec::new(),
        radius,
        largest_after_start: 0.0,
    };
    let start = (4.0 * radius * 3f64.sqrt()).ceil() as u64;
    for n in 1..=steps {
        sim.step()?;
        let d = sim.rigid_disk_records()[1];
        let f = d.fx_hydro / mu_u;
        if n > start {
            out.largest_after_start = out
                .largest_after_start
                .max(f.abs().max(d.fy_hydro.abs() / mu_u));
        }
        if n % sample == 0 {
            // The gap of the disks as the fluid saw them in this step's collision.
            let gap = d.x - x_fixed - 2.0 * radius;
            out.samples.push((gap, f));
        }
    }
    Ok(out)
}

/// The outcome of [`random_bed`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RandomBed {
    /// The permeability K = μ U_s/(ρ g) over the grains' mean contact diameter squared.
    pub permeability_over_d2: f64,
    /// The porosity the fluid sees, 1 − Σ π (κR)²/A.
    pub porosity: f64,
    /// Kozeny–Carman's K/d² for the same bed: ε³/(5 S²)/d² with S = Σ 2π κR/A.
    pub kozeny_carman_over_d2: f64,
    /// The hydraulic radius factor (from the throat rule).
    pub kappa: f64,
    /// Grains in the bed.
    pub grains: usize,
    /// Steps to the steady state, and the last relative change of U_s.
    pub steps: u64,
    /// See `steps`.
    pub residual: f64,
}

/// A random bed of fixed grains (radii 5–8 cells at `scale` 1, area fraction 0.45, a surface
/// gap of at least a cell, seed 7) in a periodic box of 100 × 100 cells, every length × `scale`,
/// on partially saturated cells at κ = 1 − 1/R_min (the throat rule: two cells of fluid between
/// touching smallest grains at `scale` 1; the same κ at every scale, so the same bed), driven by a
/// uniform force along x at τ = 1 to the steady state (U_s changing by less than 1e-7 relative
/// over a check). U_s is the mean velocity over the whole box (the flux per unit width).
/// `shift_cells` moves every grain's hydraulic radius by that many cells of the run (to measure
/// how much half a cell of radius moves K).
pub fn random_bed(scale: usize, shift_cells: f64) -> Result<RandomBed, SimulationError> {
    let s = scale as f64;
    let side = 100 * scale;
    let (r_min, r_max) = (5.0, 8.0);
    let mut spec = ebullition_dem::packing::PackingSpec::new(
        glam::DVec2::ZERO,
        glam::DVec2::splat(100.0),
        r_min,
        r_max,
        2.65,
        7,
    );
    spec.target = ebullition_dem::packing::PackingTarget::AreaFraction { fraction: 0.45 };
    spec.gap_fraction = 1.0 / r_min;
    let packed = ebullition_dem::packing::generate(&spec).map_err(|e| SimulationError::Setup {
        what: format!("the random bed's packing: {e}"),
    })?;
    let kappa = 1.0 - 1.0 / r_min;
    let disks: Vec<ebullition_coupling::RigidDisk> = (0..packed.len())
        .map(|k| {
            let radius = packed.radius[k] * s;
            ebullition_coupling::RigidDisk::new(packed.position[k] * s, radius, 2.65)
                .with_motion(ebullition_coupling::Motion::FIXED)
                .with_kappa((kappa * radius + shift_cells) / radius)
        })
        .collect();
    let tau = 1.0;
    let nu = (tau - 0.5) / 3.0;
    let scene = lattice_scene(
        "psm-random-bed",
        (side, side),
        tau,
        Collision::trt(),
        (EdgePair::Periodic, EdgePair::Periodic),
    )?;
    // The same Reynolds number at every scale: g ∝ h³.
    let g = 1e-6 / (s * s * s);
    let mut sim = Simulation::builder(&scene)
        .rigid_disks(disks)
        .rigid_coupling(GrainCoupling::Psm)
        .fluid_acceleration(glam::DVec2::new(g, 0.0))
        .build()?;
    let cells = (side * side) as f64;
    let superficial = |sim: &Simulation| {
        sim.fluid_fields()
            .map_or(f64::NAN, |f| f.ux.iter().sum::<f64>() / cells)
    };
    let check = (500 * scale * scale) as u64;
    let limit = 400 * check;
    let (mut steps, mut u_old, mut residual) = (0u64, 0.0f64, f64::INFINITY);
    while steps < limit {
        for _ in 0..check {
            sim.step()?;
        }
        steps += check;
        let u = superficial(&sim);
        residual = ((u - u_old) / u).abs();
        u_old = u;
        // A NaN ends the run too (the divergence check stops a real one first).
        if residual < 1e-7 || !u.is_finite() {
            break;
        }
    }
    let area = 100.0 * 100.0;
    let solid: f64 = packed
        .radius
        .iter()
        .map(|r| std::f64::consts::PI * (kappa * r).powi(2))
        .sum();
    let surface: f64 = packed
        .radius
        .iter()
        .map(|r| std::f64::consts::TAU * kappa * r)
        .sum::<f64>()
        / area;
    let porosity = 1.0 - solid / area;
    let d_mean = 2.0 * packed.radius.iter().sum::<f64>() / packed.len() as f64;
    let k = nu * u_old / g / (s * s);
    Ok(RandomBed {
        permeability_over_d2: k / (d_mean * d_mean),
        porosity,
        kozeny_carman_over_d2: porosity.powi(3) / (5.0 * surface * surface) / (d_mean * d_mean),
        kappa,
        grains: packed.len(),
        steps,
        residual,
    })
}
