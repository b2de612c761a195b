//! Seeded packing generation, deposition under gravity, and the paper's skeletons.
//!
//! [`generate`] draws radii uniformly in a range (seeded PCG stream), scatters the centres in a
//! rectangle and then removes every overlap by collective rearrangement: each sweep moves both
//! disks of each overlapping pair apart by half their overlap (radii inflated by the requested
//! gap, applied at once: Gauss–Seidel), pushes disks out of obstacles (e.g. the bubble) and back
//! inside the region, until no inflated overlap is left. The region's edges (on the axes that
//! are not periodic) keep the same gap from the disks as the disks keep from each other: a disk
//! generated in contact with a wall is an artefact of the generator (the fluid between it and
//! the wall would be sealed off from the start). It reaches area fractions up to about
//! 0.8 (2D random close packing of polydisperse disks is ≈ 0.84); beyond that it reports
//! [`DemError::Packing`].
//!
//! [`deposit`] lets a packing fall under gravity in a box until it is at rest.
//!
//! ```
//! use ebullition_dem::packing::{generate, PackingSpec, PackingTarget};
//! use glam::DVec2;
//! let spec = PackingSpec {
//!     target: PackingTarget::AreaFraction { fraction: 0.5 },
//!     ..PackingSpec::new(DVec2::ZERO, DVec2::splat(0.02), 1e-3, 1.5e-3, 2650.0, 7)
//! };
//! let disks = generate(&spec)?;
//! assert!(disks.len() > 20);
//! # Ok::<(), ebullition_dem::DemError>(())
//! ```

use crate::contact::ContactLaw;
use crate::error::DemError;
use crate::force::GravityBuoyancy;
use crate::neighbour::CellList;
use crate::particles::Particles;
use crate::system::{BondCreation, Dem, DemConfig, Domain, TimeStep};
use crate::wall::Wall;
use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// How many disks a packing has.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum PackingTarget {
    /// Disks are added until their area reaches this fraction of the free region.
    AreaFraction {
        /// Solid area / (region area − obstacle area).
        fraction: f64,
    },
    /// Exactly this many disks.
    Count {
        /// The number of disks.
        count: usize,
    },
}

/// A circular region kept free of disks (a bubble), with its own gap.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre (m).
    pub centre: DVec2,
    /// Radius (m), the gap included.
    pub radius_m: f64,
}

/// What to generate.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PackingSpec {
    /// Lower-left corner of the region (m).
    pub region_min: DVec2,
    /// Upper-right corner of the region (m).
    pub region_max: DVec2,
    /// Smallest radius (m).
    pub radius_min_m: f64,
    /// Largest radius (m).
    pub radius_max_m: f64,
    /// Grain density (kg/m³). Default in the presets: `2650.0` (quartz).
    pub density_kg_m3: f64,
    /// How many disks.
    pub target: PackingTarget,
    /// The smallest surface gap left between disks, and between a disk and the region's
    /// edges, as a fraction of the smallest radius of the range (`radius_min_m`).
    /// Default: `1e-3`.
    #[serde(default = "default_gap")]
    pub gap_fraction: f64,
    /// Regions kept free (bubbles). Default: none.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Out-of-plane thickness b (m). Default: `1.0`.
    #[serde(default = "default_thickness")]
    pub thickness_m: f64,
    /// Seed of the PCG stream.
    pub seed: u64,
}

fn default_gap() -> f64 {
    1e-3
}
fn default_thickness() -> f64 {
    1.0
}

impl PackingSpec {
    /// A spec with area fraction 0.5, gap 1e-3, no obstacles, b = 1 m.
    pub fn new(min: DVec2, max: DVec2, r_min: f64, r_max: f64, density: f64, seed: u64) -> Self {
        Self {
            region_min: min,
            region_max: max,
            radius_min_m: r_min,
            radius_max_m: r_max,
            density_kg_m3: density,
            target: PackingTarget::AreaFraction { fraction: 0.5 },
            gap_fraction: default_gap(),
            obstacles: Vec::new(),
            thickness_m: default_thickness(),
            seed,
        }
    }
}

/// The paper's sand skeleton (§4.2a): 527 grains, R uniform in 1.5–2.5 mm, in 0.1 × 0.1 m
/// (area fraction ≈ 0.68), quartz.
pub fn sand_skeleton(seed: u64) -> PackingSpec {
    PackingSpec {
        target: PackingTarget::Count { count: 527 },
        ..PackingSpec::new(DVec2::ZERO, DVec2::splat(0.1), 1.5e-3, 2.5e-3, 2650.0, seed)
    }
}

/// The paper's silt skeleton (§4.2b): 823 grains, R uniform in 15–25 µm, in 1 × 2 mm
/// (area fraction ≈ 0.53), quartz.
pub fn silt_skeleton(seed: u64) -> PackingSpec {
    PackingSpec {
        target: PackingTarget::Count { count: 823 },
        ..PackingSpec::new(
            DVec2::ZERO,
            DVec2::new(1e-3, 2e-3),
            15e-6,
            25e-6,
            2650.0,
            seed,
        )
    }
}

/// The sweep limit of the rearrangement.
const MAX_SWEEPS: usize = 20_000;

/// Generates a non-overlapping packing (see the module docs). Disks are returned at rest,
/// ordered by cell (rows of cells from the bottom), which keeps neighbours close in memory.
pub fn generate(spec: &PackingSpec) -> Result<Particles, DemError> {
    let (min, max) = (spec.region_min, spec.region_max);
    let size = max - min;
    let (r0, r1) = (spec.radius_min_m, spec.radius_max_m);
    if !(r0 > 0.0 && r1 >= r0 && r1.is_finite()) {
        return Err(DemError::Packing {
            reason: format!("radius range [{r0}, {r1}] m must satisfy 0 < min ≤ max"),
        });
    }
    let gap = spec.gap_fraction * r0;
    if !(size.x > 2.0 * (r1 + gap) && size.y > 2.0 * (r1 + gap)) {
        return Err(DemError::Packing {
            reason: format!(
                "region {size:?} m is smaller than the largest disk with its gap from the edges"
            ),
        });
    }
    crate::contact::linear_spring_dashpot::positive("density (kg/m^3)", spec.density_kg_m3)?;
    let mut rng = Pcg64::seed_from_u64(spec.seed);
    let free_area = size.x * size.y
        - spec
            .obstacles
            .iter()
            .map(|o| std::f64::consts::PI * o.radius_m.powi(2))
            .sum::<f64>();
    let mut radii = Vec::new();
    match spec.target {
        PackingTarget::Count { count } => {
            radii.extend((0..count).map(|_| rng.random_range(r0..=r1)));
        }
        PackingTarget::AreaFraction { fraction } => {
            if !(fraction > 0.0 && fraction < 1.0) {
                return Err(DemError::Packing {
                    reason: format!("area fraction {fraction} must lie in (0, 1)"),
                });
            }
            let mut area = 0.0;
            while area < fraction * free_area {
                let r = rng.random_range(r0..=r1);
                area += std::f64::consts::PI * r * r;
                radii.push(r);
            }
        }
    }
    let solid: f64 = radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
    if solid > 0.86 * free_area {
        return Err(DemError::Packing {
            reason: format!(
                "area fraction {:.3} is above what disks can reach without overlap",
                solid / free_area
            ),
        });
    }
    let mut pos: Vec<DVec2> = radii
        .iter()
        .map(|&r| {
            DVec2::new(
                rng.random_range(min.x + r + gap..=max.x - r - gap),
                rng.random_range(min.y + r + gap..=max.y - r - gap),
            )
        })
        .collect();
    relax(&mut pos, &radii, min, max, gap, &spec.obstacles, [false; 2])?;
    // Order by cell so that neighbours are close in memory.
    let mut order: Vec<usize> = (0..pos.len()).collect();
    let cell = 2.0 * r1;
    let key = |p: DVec2| {
        let cy = ((p.y - min.y) / cell) as u64;
        let cx = ((p.x - min.x) / cell) as u64;
        (
            cy,
            if cy.is_multiple_of(2) {
                cx
            } else {
                u64::MAX - cx
            },
        )
    };
    order.sort_by_key(|&i| key(pos[i]));
    let mut out = Particles::new(spec.thickness_m);
    for i in order {
        out.push_disk(pos[i], radii[i], spec.density_kg_m3);
    }
    Ok(out)
}

/// Collective rearrangement: pushes overlapping disks apart until every surface gap is at least
/// `gap` (m), keeping centres inside [min + r + gap, max − r − gap] on non-periodic axes (the
/// same gap from the region's edges).
fn relax(
    pos: &mut [DVec2],
    radii: &[f64],
    min: DVec2,
    max: DVec2,
    gap: f64,
    obstacles: &[Obstacle],
    periodic: [bool; 2],
) -> Result<(), DemError> {
    let n = pos.len();
    if n == 0 {
        return Ok(());
    }
    let r_max = radii.iter().copied().fold(0.0, f64::max);
    let len = max - min;
    let image = |mut d: DVec2| {
        if periodic[0] {
            d.x -= len.x * (d.x / len.x).round();
        }
        if periodic[1] {
            d.y -= len.y * (d.y / len.y).round();
        }
        d
    };
    let mut cells = CellList::new(min, max, 2.0 * r_max + gap, periodic);
    let mut shift_idx: Vec<usize> = Vec::new();
    // Over-push by a little so that pairs do not creep towards contact forever.
    let target_gap = 1.5 * gap + 1e-12 * r_max;
    for _sweep in 0..MAX_SWEEPS {
        cells.build(pos);
        let mut worst = 0.0f64;
        // Gauss–Seidel: each push is applied at once (converges where Jacobi sweeps oscillate
        // against the region's edges).
        let clamp = |p: &mut DVec2, r: f64| {
            for axis in 0..2 {
                let (lo, hi) = (min[axis], max[axis]);
                if periodic[axis] {
                    if p[axis] < lo {
                        p[axis] += hi - lo;
                    } else if p[axis] >= hi {
                        p[axis] -= hi - lo;
                    }
                } else {
                    p[axis] = p[axis].clamp(lo + r + gap, hi - r - gap);
                }
            }
        };
        for i in 0..n {
            let ri = radii[i];
            let mut neighbours = std::mem::take(&mut shift_idx);
            neighbours.clear();
            cells.for_each_near(pos[i], |j| {
                if j != i {
                    neighbours.push(j);
                }
            });
            for &j in &neighbours {
                let d = image(pos[j] - pos[i]);
                let need = ri + radii[j] + gap;
                let dist2 = d.length_squared();
                if dist2 < need * need {
                    let dist = dist2.sqrt();
                    let nrm = if dist > 0.0 {
                        d / dist
                    } else {
                        DVec2::from_angle(i as f64 * 2.399_963)
                    };
                    let push = 0.5 * (ri + radii[j] + target_gap - dist);
                    worst = worst.max(need - dist);
                    pos[i] -= push * nrm;
                    pos[j] += push * nrm;
                    clamp(&mut pos[i], ri);
                    clamp(&mut pos[j], radii[j]);
                }
            }
            shift_idx = neighbours;
            for o in obstacles {
                let d = pos[i] - o.centre;
                let need = o.radius_m + ri + gap;
                if d.length_squared() < need * need {
                    let dist = d.length();
                    let nrm = if dist > 0.0 { d / dist } else { DVec2::Y };
                    worst = worst.max(need - dist);
                    pos[i] += (o.radius_m + ri + target_gap - dist) * nrm;
                    clamp(&mut pos[i], ri);
                }
            }
        }
        if worst <= 0.0 {
            return Ok(());
        }
    }
    Err(DemError::Packing {
        reason: format!(
            "overlaps remain after {MAX_SWEEPS} rearrangement sweeps (the region is too tight for these disks)"
        ),
    })
}

/// The result of a deposition.
#[derive(Clone, Debug)]
pub struct Deposition {
    /// The settled system.
    pub dem: Dem,
    /// Potential energy released, (m − ρ_f V) g · Δy summed (J).
    pub potential_released_j: f64,
    /// Kinetic energy at the end (J).
    pub kinetic_j: f64,
    /// Simulated time (s).
    pub time_s: f64,
}

/// Lets `particles` fall under `gravity` inside the box [min, max] (its four walls) until the
/// kinetic energy is below `rest_ratio` times the potential energy released (checked every
/// 100 steps), or `max_time_s` has passed. `global_damping_per_s` helps the bed come to rest.
pub fn deposit(
    particles: Particles,
    min: DVec2,
    max: DVec2,
    contact: ContactLaw,
    gravity: GravityBuoyancy,
    global_damping_per_s: f64,
    rest_ratio: f64,
    max_time_s: f64,
) -> Result<Deposition, DemError> {
    let mut config = DemConfig::new(Domain::new(min, max));
    config.contact = contact;
    config.global_damping_per_s = global_damping_per_s;
    config.time_step = TimeStep::FractionOfCritical { fraction: 0.1 };
    let walls = Wall::axis_aligned_box(min, max).to_vec();
    let mut dem = Dem::new(config, particles, walls, BondCreation::None)?;
    let y0: Vec<f64> = dem.particles().position.iter().map(|p| p.y).collect();
    let (g, rho_f, volume) = (gravity.gravity, gravity.fluid_density, gravity.volume);
    let mut gravity = gravity;
    let released = |dem: &Dem| -> f64 {
        let p = dem.particles();
        (0..p.len())
            .map(|i| {
                let w = (p.mass[i] - rho_f * volume.of_radius(p.radius[i])) * g;
                w.dot(p.position[i] - DVec2::new(p.position[i].x, y0[i]))
            })
            .sum()
    };
    loop {
        for _ in 0..100 {
            dem.step(&mut gravity)?;
        }
        let pe = released(&dem);
        let ke = dem.particles().kinetic_energy();
        if (pe > 0.0 && ke < rest_ratio * pe) || dem.time_s() >= max_time_s {
            return Ok(Deposition {
                time_s: dem.time_s(),
                potential_released_j: pe,
                kinetic_j: ke,
                dem,
            });
        }
    }
}

/// A dense bed for benchmarks: `n` disks with radii uniform in [1.5, 2.5] (m; "any unit"),
/// about 31 mean diameters deep, in a strip periodic in x with a wall below; density 1 kg/m³,
/// g = 1 m/s², restitution 0.5, μ = 0.5, k_n = 2e5 N/m (bottom overlaps ≈ 1e-3 R),
/// k_t = 2/7 k_n, Δt = 1/50 of the shortest contact duration.
///
/// Fast geometric construction (not timed in the benchmark, O(N)): [`sequential_bed`] builds
/// it layer by layer, each disk rolled over its left neighbour until it rests on the layer
/// below, so every disk starts with two touching supports; then `settle_steps` steps under
/// gravity with global damping let the contacts take up the bed's weight.
pub fn bench_bed(n: usize, seed: u64, settle_steps: usize) -> Result<Dem, DemError> {
    let mean_area = std::f64::consts::PI * (2.5f64.powi(3) - 1.5f64.powi(3)) / 3.0;
    let depth = 31.0 * 4.0;
    let width = (n as f64 * mean_area / (0.8 * depth)).max(40.0);
    let (pos, radii) = sequential_bed(n, width, 1.5, 2.5, seed);
    let top = pos
        .iter()
        .zip(&radii)
        .map(|(p, r)| p.y + r)
        .fold(0.0, f64::max);
    let (min, max) = (DVec2::ZERO, DVec2::new(width, 1.5 * top + 10.0));
    let mut particles = Particles::new(1.0);
    for (p, r) in pos.iter().zip(&radii) {
        particles.push_disk(*p, *r, 1.0);
    }
    let contact = ContactLaw {
        normal_stiffness_n_per_m: 2e5,
        tangential_stiffness_n_per_m: 2e5 * 2.0 / 7.0,
        restitution: 0.5,
        friction: 0.5,
        ..ContactLaw::default()
    };
    let m_min = std::f64::consts::PI * 1.5 * 1.5;
    let omega0 = (contact.normal_stiffness_n_per_m / (0.5 * m_min)).sqrt();
    let tc = crate::contact::linear_spring_dashpot::restitution_from_damping_ratio(
        contact.damping_ratio(),
    )
    .overlap_duration
        / omega0;
    let mut config = DemConfig::new(Domain {
        min,
        max,
        periodic_x: true,
        periodic_y: false,
    });
    config.contact = contact;
    config.time_step = TimeStep::Fixed { dt_s: tc / 50.0 };
    let walls = vec![Wall::Segment {
        a: DVec2::new(min.x - 10.0, 0.0),
        b: DVec2::new(max.x + 10.0, 0.0),
    }];
    let mut dem = Dem::new(config, particles, walls, BondCreation::None)?;
    let mut gravity = GravityBuoyancy::dry(DVec2::new(0.0, -1.0));
    if settle_steps > 0 {
        // α Δt = 0.01: the start-up waves decay as e^(−0.02 k) over k steps.
        dem.set_global_damping_per_s(0.01 / dem.dt_s())?;
        for _ in 0..settle_steps {
            dem.step(&mut gravity)?;
        }
        dem.set_global_damping_per_s(0.0)?;
    }
    Ok(dem)
}

/// What a rolling disk meets first.
enum Contact {
    Floor(DVec2),
    Disk(usize, DVec2),
}

/// Builds a bed of `n` disks (radii uniform in [r_min, r_max], seeded) on the floor y = 0 in a
/// strip of width `width` periodic in x, layer by layer from left to right: each disk starts on
/// top of its left neighbour and rolls clockwise over it until it touches another disk (or
/// the floor). No two disks overlap; most disks touch two earlier ones. Returns centres and
/// radii, in placement order (rows from the bottom: neighbours are close in memory).
pub fn sequential_bed(
    n: usize,
    width: f64,
    r_min: f64,
    r_max: f64,
    seed: u64,
) -> (Vec<DVec2>, Vec<f64>) {
    let mut rng = Pcg64::seed_from_u64(seed);
    let cell = 2.0 * (2.0 * r_max);
    let nx = ((width / cell).floor() as usize).max(1);
    let cell_w = width / nx as f64;
    let mut grid: Vec<Vec<u32>> = Vec::new(); // rows of nx cells, grown upwards
    let mut pos: Vec<DVec2> = Vec::with_capacity(n);
    let mut rad: Vec<f64> = Vec::with_capacity(n);
    let wrap = |x: f64| x.rem_euclid(width);
    let image = |d: DVec2| DVec2::new(d.x - width * (d.x / width).round(), d.y);
    let cell_of = |p: DVec2| {
        (
            ((wrap(p.x) / cell_w) as usize).min(nx - 1),
            (p.y.max(0.0) / cell) as usize,
        )
    };
    // Calls f(j) for every placed disk near p.
    let near = |grid: &Vec<Vec<u32>>, p: DVec2, f: &mut dyn FnMut(usize)| {
        let (cx, cy) = cell_of(p);
        for dy in -1isize..=1 {
            let y = cy as isize + dy;
            if y < 0 || y as usize * nx >= grid.len() {
                continue;
            }
            for dx in -1isize..=1 {
                let x = (cx as isize + dx).rem_euclid(nx as isize) as usize;
                for &j in &grid[y as usize * nx + x] {
                    f(j as usize);
                }
            }
        }
    };
    let overlaps = |grid: &Vec<Vec<u32>>, pos: &[DVec2], rad: &[f64], p: DVec2, r: f64| {
        if p.y < r * (1.0 - 1e-12) {
            return true;
        }
        let mut hit = false;
        near(grid, p, &mut |j| {
            if (image(pos[j] - p)).length() < (r + rad[j]) * (1.0 - 1e-12) {
                hit = true;
            }
        });
        hit
    };
    // Vertical drop at x onto the highest support (or the floor).
    let drop = |grid: &Vec<Vec<u32>>, pos: &[DVec2], rad: &[f64], x: f64, r: f64, top: f64| {
        let mut y = r;
        let mut probe = DVec2::new(x, top);
        // Scan the column from the top of the bed down, cell row by cell row.
        while probe.y >= -cell {
            let mut best = f64::NEG_INFINITY;
            near(grid, probe, &mut |j| {
                let dx = image(pos[j] - DVec2::new(x, 0.0)).x;
                let reach = r + rad[j];
                if dx.abs() < reach {
                    best = best.max(pos[j].y + (reach * reach - dx * dx).sqrt());
                }
            });
            if best > f64::NEG_INFINITY {
                y = y.max(best);
                break;
            }
            probe.y -= cell;
        }
        DVec2::new(wrap(x), y)
    };
    // Rolls a disk of radius r clockwise around `pivot` from angle `theta0` (rad) and returns the
    // first contact: another disk (entry point of its exclusion circle) or the floor.
    let roll =
        |grid: &Vec<Vec<u32>>, pos: &[DVec2], rad: &[f64], pivot: usize, theta0: f64, r: f64| {
            let (lp, lr) = (pos[pivot], rad[pivot]);
            let reach = r + lr;
            let lo = -std::f64::consts::FRAC_PI_2;
            // Intervals (exit, entry) of the arc inside each neighbour's exclusion circle.
            let mut arcs: Vec<(f64, f64, usize)> = Vec::new();
            near(grid, lp, &mut |k| {
                if k == pivot {
                    return;
                }
                let d = image(pos[k] - lp);
                let (dist, rk) = (d.length(), r + rad[k]);
                if dist >= reach + rk || dist <= (reach - rk).abs() {
                    return;
                }
                let a = (reach * reach + dist * dist - rk * rk) / (2.0 * reach * dist);
                let phi = d.y.atan2(d.x);
                let half = a.clamp(-1.0, 1.0).acos();
                arcs.push((phi - half, phi + half, k));
            });
            // Move the start out of any circle it lies in.
            let inside = |t: f64, (ex, en, _): (f64, f64, usize)| {
                let m = |x: f64| (x - ex).rem_euclid(std::f64::consts::TAU);
                m(t) < m(en) && m(t) > 0.0
            };
            let mut t0 = theta0;
            for _ in 0..arcs.len() + 1 {
                match arcs.iter().find(|&&c| inside(t0, c)) {
                    Some(&(ex, _, _)) => {
                        t0 = ex;
                        while t0 > theta0 {
                            t0 -= std::f64::consts::TAU;
                        }
                    }
                    None => break,
                }
            }
            if t0 < lo {
                return None;
            }
            // First entry below t0.
            let mut best: Option<(f64, Option<usize>)> = None;
            for &(_, en, k) in &arcs {
                let mut e = en;
                while e > t0 {
                    e -= std::f64::consts::TAU;
                }
                if e >= lo && best.is_none_or(|b| e > b.0) {
                    best = Some((e, Some(k)));
                }
            }
            let s = (r - lp.y) / reach;
            if s.abs() <= 1.0 {
                let e = s.asin();
                if e <= t0 && e >= lo && best.is_none_or(|b| e > b.0) {
                    best = Some((e, None));
                }
            }
            best.map(|(t, k)| {
                let q = lp + reach * DVec2::from_angle(t);
                match k {
                    Some(k) => Contact::Disk(k, q),
                    None => Contact::Floor(q),
                }
            })
        };
    let mut top = 0.0f64;
    let mut layer_first: Option<usize> = None;
    let mut last: Option<usize> = None;
    let mut layer_start_x = 0.0;
    let mut layer = 0usize;
    while pos.len() < n {
        let r = rng.random_range(r_min..=r_max);
        let mut p = None;
        if let (Some(l), Some(_)) = (last, layer_first) {
            // Start on top of l and roll clockwise (Visscher–Bolsterli): over each disk met,
            // until resting on a support to the right of the centre, or the floor.
            let mut pivot = l;
            let mut theta_start = std::f64::consts::FRAC_PI_2;
            let mut placed = None;
            for _ in 0..12 {
                match roll(&grid, &pos, &rad, pivot, theta_start, r) {
                    Some(Contact::Floor(q)) => {
                        placed = Some(q);
                        break;
                    }
                    Some(Contact::Disk(k, q)) => {
                        let dk = image(pos[k] - q);
                        if dk.x >= 0.0 {
                            // Supports on both sides: stable.
                            placed = Some(q);
                            break;
                        }
                        // Both supports on the left: roll on over k.
                        let d = image(q - pos[k]);
                        theta_start = d.y.atan2(d.x);
                        pivot = k;
                    }
                    None => break,
                }
            }
            if let Some(cand) = placed {
                let run = (cand.x - layer_start_x).rem_euclid(width);
                if run + r < width - 2.0 * r_max && !overlaps(&grid, &pos, &rad, cand, r) {
                    p = Some(DVec2::new(wrap(cand.x), cand.y));
                }
            }
        }
        let p = match p {
            Some(p) => p,
            None => {
                // Start a new layer with a drop at a shifted x.
                layer += 1;
                layer_start_x = wrap(layer as f64 * 0.382 * width);
                let mut p = drop(&grid, &pos, &rad, layer_start_x, r, top + 2.0 * r_max);
                while overlaps(&grid, &pos, &rad, p, r) {
                    p.y += 0.05 * r;
                }
                layer_first = Some(pos.len());
                p
            }
        };
        let (cx, cy) = cell_of(p);
        while grid.len() <= cy * nx + cx {
            grid.extend((0..nx).map(|_| Vec::new()));
        }
        grid[cy * nx + cx].push(pos.len() as u32);
        top = top.max(p.y);
        last = Some(pos.len());
        pos.push(p);
        rad.push(r);
    }
    (pos, rad)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The smallest surface gap of each disk to the region's four edges, and between any two
    /// disks (m).
    fn gaps(p: &Particles, min: DVec2, max: DVec2) -> (f64, f64) {
        let n = p.position.len();
        let mut wall = f64::INFINITY;
        let mut pair = f64::INFINITY;
        for i in 0..n {
            let (c, r) = (p.position[i], p.radius[i]);
            wall = wall
                .min(c.x - r - min.x)
                .min(max.x - c.x - r)
                .min(c.y - r - min.y)
                .min(max.y - c.y - r);
            for j in i + 1..n {
                pair = pair.min((p.position[j] - c).length() - r - p.radius[j]);
            }
        }
        (wall, pair)
    }

    #[test]
    fn the_walls_keep_the_same_gap_as_the_disks() {
        // The silt skeleton (823 disks at an area fraction of 0.53, gap 1 % of the smallest
        // radius as in the silt presets) and a denser sand-like packing (0.7) that pushes many
        // disks against the edges; the edges of the second region are away from the origin.
        let mut silt = silt_skeleton(2023);
        silt.gap_fraction = 0.01;
        let mut dense = PackingSpec {
            target: PackingTarget::AreaFraction { fraction: 0.7 },
            ..PackingSpec::new(
                DVec2::new(0.01, 0.02),
                DVec2::new(0.04, 0.05),
                1.5e-3,
                2.5e-3,
                2650.0,
                7,
            )
        };
        dense.gap_fraction = 0.01;
        for spec in [silt, dense] {
            let p = generate(&spec).unwrap();
            let gap = spec.gap_fraction * spec.radius_min_m;
            let (wall, pair) = gaps(&p, spec.region_min, spec.region_max);
            // Round-off of the clamp: a few ulps of the region's coordinates.
            let eps = 1e-12 * spec.region_max.max_element();
            assert!(wall >= gap - eps, "wall gap {wall:e} m < {gap:e} m");
            assert!(pair >= gap - eps, "pair gap {pair:e} m < {gap:e} m");
            // The generator used the edges: some disk sits at the gap (not far inside).
            assert!(wall < 1.01 * gap + eps, "no disk near an edge: {wall:e} m");
        }
    }
}
