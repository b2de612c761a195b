//! The generator: seeded radii and centres, then collective rearrangement until no disk
//! overlaps another, an obstacle or the region's edges (see the [module docs](super)).

use super::{Obstacle, PackingSpec, PackingTarget};
use crate::error::DemError;
use crate::neighbour::CellList;
use crate::particles::Particles;
use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

/// The sweep limit of the rearrangement.
const MAX_SWEEPS: usize = 20_000;

/// The most disks [`generate`] makes: a region that would take more (a tiny radius in a large
/// region) is refused before anything is drawn or allocated.
pub const MAX_DISKS: usize = 10_000_000;

/// A packing error with this reason.
fn refuse(reason: String) -> DemError {
    DemError::Packing { reason }
}

/// The radii [`generate`] draws for a [`PackingTarget::Count`] spec, in the order drawn (its
/// particles come out reordered by cell: the same radii, in another order), without placing
/// them (a caller can size its buffers to the actual radii, not
/// the largest). `None` for an area-fraction target, whose count depends on the draws, and for
/// an invalid radius range; at most [`MAX_DISKS`] radii.
pub fn drawn_radii(spec: &PackingSpec) -> Option<impl Iterator<Item = f64>> {
    let PackingTarget::Count { count } = spec.target else {
        return None;
    };
    let (r0, r1) = (spec.radius_min_m, spec.radius_max_m);
    if !(r0 > 0.0 && r1 >= r0 && r1.is_finite()) {
        return None;
    }
    let mut rng = Pcg64::seed_from_u64(spec.seed);
    Some((0..count.min(MAX_DISKS)).map(move |_| draw_radius(&mut rng, r0, r1)))
}

/// One radius, uniform in [r0, r1]: the one draw that [`generate`] and [`drawn_radii`] share.
fn draw_radius(rng: &mut Pcg64, r0: f64, r1: f64) -> f64 {
    rng.random_range(r0..=r1)
}

/// Generates a non-overlapping packing (see the module docs). Disks are returned at rest,
/// ordered by cell (rows of cells from the bottom), which keeps neighbours close in memory.
///
/// Bounded for any input: the region, radii, gap and obstacles must be finite (positive
/// where it matters), at most [`MAX_DISKS`] disks are made (checked before they are drawn),
/// and the rearrangement stops after a fixed number of sweeps; each refusal is a
/// [`DemError::Packing`] that names its cause.
pub fn generate(spec: &PackingSpec) -> Result<Particles, DemError> {
    let (min, max) = (spec.region_min, spec.region_max);
    let size = max - min;
    let (r0, r1) = (spec.radius_min_m, spec.radius_max_m);
    if !(r0 > 0.0 && r1 >= r0 && r1.is_finite()) {
        return Err(refuse(format!(
            "radius range [{r0}, {r1}] m must satisfy 0 < min ≤ max, finite"
        )));
    }
    if !(min.is_finite() && max.is_finite() && size.is_finite()) {
        return Err(refuse(format!(
            "region [{min:?}, {max:?}] m must be finite"
        )));
    }
    if !(spec.gap_fraction >= 0.0 && spec.gap_fraction.is_finite()) {
        return Err(refuse(format!(
            "gap fraction {} must be finite and not negative",
            spec.gap_fraction
        )));
    }
    if let Some(o) = spec
        .obstacles
        .iter()
        .find(|o| !(o.centre.is_finite() && o.radius_m >= 0.0 && o.radius_m.is_finite()))
    {
        return Err(refuse(format!(
            "obstacle at {:?} m with radius {} m: give a finite centre and a finite, non-negative radius",
            o.centre, o.radius_m
        )));
    }
    let gap = spec.gap_fraction * r0;
    if !(size.x > 2.0 * (r1 + gap) && size.y > 2.0 * (r1 + gap)) {
        return Err(refuse(format!(
            "region {size:?} m is smaller than the largest disk with its gap from the edges"
        )));
    }
    crate::contact::linear_spring_dashpot::positive("density (kg/m^3)", spec.density_kg_m3)?;
    let mut rng = Pcg64::seed_from_u64(spec.seed);
    let free_area = size.x * size.y
        - spec
            .obstacles
            .iter()
            .map(|o| std::f64::consts::PI * o.radius_m.powi(2))
            .sum::<f64>();
    if !(free_area > 0.0 && free_area.is_finite()) {
        return Err(refuse(format!(
            "the obstacles cover the region (free area {free_area:.3e} m^2)"
        )));
    }
    let too_many = |what: &str, count: f64| {
        refuse(format!(
            "{what} {count:.3e} disks, more than the generator's limit of {MAX_DISKS} (the radii are tiny for the region)"
        ))
    };
    let mut radii = Vec::new();
    match spec.target {
        PackingTarget::Count { count } => {
            if count > MAX_DISKS {
                return Err(too_many("the count asks for", count as f64));
            }
            // Even at the smallest radius these disks must fit (checked again below with
            // the radii drawn).
            let least = count as f64 * std::f64::consts::PI * r0 * r0;
            if least > 0.86 * free_area {
                return Err(refuse(format!(
                    "{count} disks of radius at least {r0:.3e} m cover {:.3} of the free area, above what disks can reach without overlap",
                    least / free_area
                )));
            }
            radii.reserve_exact(count);
            radii.extend((0..count).map(|_| draw_radius(&mut rng, r0, r1)));
        }
        PackingTarget::AreaFraction { fraction } => {
            if !(fraction > 0.0 && fraction < 1.0) {
                return Err(refuse(format!(
                    "area fraction {fraction} must lie in (0, 1)"
                )));
            }
            // The expected count, with the mean of R² over the uniform radius range.
            let mean_area = std::f64::consts::PI * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0;
            let expected = fraction * free_area / mean_area;
            if expected.is_nan() || expected > MAX_DISKS as f64 {
                return Err(too_many("the area fraction needs about", expected));
            }
            let mut area = 0.0;
            while area < fraction * free_area {
                if radii.len() == MAX_DISKS {
                    return Err(too_many(
                        "the area fraction needs more than",
                        MAX_DISKS as f64,
                    ));
                }
                let r = draw_radius(&mut rng, r0, r1);
                area += std::f64::consts::PI * r * r;
                radii.push(r);
            }
        }
    }
    let solid: f64 = radii.iter().map(|r| std::f64::consts::PI * r * r).sum();
    if solid > 0.86 * free_area {
        return Err(refuse(format!(
            "area fraction {:.3} is above what disks can reach without overlap",
            solid / free_area
        )));
    }
    // Uniform in [lo, hi], or lo where rounding left no room (huge coordinates, tiny disks).
    let mut uniform = |lo: f64, hi: f64| {
        if lo < hi {
            rng.random_range(lo..=hi)
        } else {
            lo
        }
    };
    let mut pos: Vec<DVec2> = radii
        .iter()
        .map(|&r| {
            let x = uniform(min.x + r + gap, max.x - r - gap);
            DVec2::new(x, uniform(min.y + r + gap, max.y - r - gap))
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
    let mut cells = CellList::new(min, max, 2.0 * r_max + gap, periodic, n);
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
                    // Not `clamp`, which panics where rounding leaves no room.
                    p[axis] = p[axis].max(lo + r + gap).min(hi - r - gap);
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
    Err(refuse(format!(
        "overlaps remain after {MAX_SWEEPS} rearrangement sweeps (the region is too tight for these disks)"
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::{sand_skeleton, silt_skeleton};

    #[test]
    fn the_drawn_radii_are_the_generated_ones() {
        for spec in [sand_skeleton(3), silt_skeleton(11)] {
            let p = generate(&spec).unwrap();
            let mut drawn: Vec<f64> = drawn_radii(&spec).unwrap().collect();
            let mut made = p.radius.clone();
            drawn.sort_by(f64::total_cmp);
            made.sort_by(f64::total_cmp);
            assert_eq!(drawn, made);
        }
        let fraction = PackingSpec::new(DVec2::ZERO, DVec2::ONE, 0.01, 0.02, 1000.0, 1);
        assert!(drawn_radii(&fraction).is_none());
    }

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

    /// The smallest centre distance minus the radii over all pairs (m).
    fn min_pair_gap(p: &Particles) -> f64 {
        let n = p.len();
        let mut gap = f64::INFINITY;
        for i in 0..n {
            for j in i + 1..n {
                let d = (p.position[j] - p.position[i]).length();
                gap = gap.min(d - p.radius[i] - p.radius[j]);
            }
        }
        gap
    }

    #[test]
    fn tiny_radii_neither_crash_nor_blow_up() {
        // The reported crash: a packing radius of 1e-9 m (and 1e-300 m) in a 1 cm box made the
        // rearrangement's cell list ask for 2.5e13 cells (an allocation failure), or overflow
        // its cell count ("index out of bounds in cell_list.rs").
        for r in [1e-9, 1e-300] {
            let spec = PackingSpec {
                target: PackingTarget::Count { count: 100 },
                ..PackingSpec::new(DVec2::ZERO, DVec2::splat(0.01), r, r, 2650.0, 3)
            };
            let p = generate(&spec).unwrap();
            assert_eq!(p.len(), 100);
            assert!(min_pair_gap(&p) >= 0.0, "radius {r:e}");
        }
        // By area fraction the same radius would take 1.6e13 disks: refused at once.
        let spec = PackingSpec::new(DVec2::ZERO, DVec2::splat(0.01), 1e-9, 1e-9, 2650.0, 3);
        let err = generate(&spec).unwrap_err().to_string();
        assert!(err.contains("limit of 10000000"), "{err}");
        // 1e-300 m: πR² underflows, so the old loop never reached the area; refused too.
        let spec = PackingSpec::new(DVec2::ZERO, DVec2::splat(0.01), 1e-300, 1e-300, 2650.0, 3);
        assert!(matches!(generate(&spec), Err(DemError::Packing { .. })));
    }

    #[test]
    fn bad_specs_are_refused() {
        let good = PackingSpec {
            target: PackingTarget::Count { count: 10 },
            ..PackingSpec::new(DVec2::ZERO, DVec2::splat(0.01), 1e-4, 2e-4, 2650.0, 3)
        };
        assert_eq!(generate(&good).unwrap().len(), 10);
        let mut specs = Vec::new();
        for count in [usize::MAX, MAX_DISKS + 1, 1_000_000] {
            specs.push(PackingSpec {
                target: PackingTarget::Count { count },
                ..good.clone()
            });
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            specs.push(PackingSpec {
                region_max: DVec2::new(x, 0.01),
                ..good.clone()
            });
            specs.push(PackingSpec {
                region_min: DVec2::new(x, 0.0),
                ..good.clone()
            });
            specs.push(PackingSpec {
                gap_fraction: x,
                ..good.clone()
            });
            specs.push(PackingSpec {
                radius_max_m: x,
                ..good.clone()
            });
            specs.push(PackingSpec {
                obstacles: vec![Obstacle {
                    centre: DVec2::splat(0.005),
                    radius_m: x,
                }],
                ..good.clone()
            });
            // An infinite region by area fraction used to loop for ever.
            specs.push(PackingSpec {
                region_max: DVec2::splat(x),
                target: PackingTarget::AreaFraction { fraction: 0.5 },
                ..good.clone()
            });
        }
        specs.push(PackingSpec {
            gap_fraction: -1.0,
            ..good.clone()
        });
        specs.push(PackingSpec {
            obstacles: vec![Obstacle {
                centre: DVec2::splat(0.005),
                radius_m: 1.0,
            }],
            ..good.clone()
        });
        for spec in &specs {
            assert!(
                matches!(generate(spec), Err(DemError::Packing { .. })),
                "{spec:?}"
            );
        }
    }
}
