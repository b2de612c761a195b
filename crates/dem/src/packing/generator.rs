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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::packing::silt_skeleton;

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
