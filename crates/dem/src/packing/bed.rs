//! The benchmark bed: a dense bed built geometrically, layer by layer ([`sequential_bed`]),
//! then settled under gravity ([`bench_bed`]).

use crate::contact::ContactLaw;
use crate::error::DemError;
use crate::force::GravityBuoyancy;
use crate::particles::Particles;
use crate::system::{BondCreation, Dem, DemConfig, Domain, TimeStep};
use crate::wall::Wall;
use glam::DVec2;
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64;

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
    let (pos, radii) = sequential_bed(n, width, 1.5, 2.5, seed)?;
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

/// The most tries to lift a dropped disk clear of its neighbours (each by 5 % of its radius).
const MAX_LIFTS: usize = 10_000;

/// Builds a bed of `n` disks (radii uniform in [r_min, r_max], seeded) on the floor y = 0 in a
/// strip of width `width` periodic in x, layer by layer from left to right: each disk starts on
/// top of its left neighbour and rolls clockwise over it until it touches another disk (or
/// the floor). No two disks overlap; most disks touch two earlier ones. Returns centres and
/// radii, in placement order (rows from the bottom: neighbours are close in memory).
///
/// Bounded for any input: the width and radii must be finite and positive
/// ([`DemError::Packing`] otherwise); the search grid has at most n columns and at most
/// 64 (n + 1) cells (a bed that would need more, which a bed of n disks never does, is
/// refused), and every loop has a fixed cap.
pub fn sequential_bed(
    n: usize,
    width: f64,
    r_min: f64,
    r_max: f64,
    seed: u64,
) -> Result<(Vec<DVec2>, Vec<f64>), DemError> {
    if !(width > 0.0 && width.is_finite() && r_min > 0.0 && r_max >= r_min && r_max.is_finite()) {
        return Err(DemError::Packing {
            reason: format!(
                "bed of width {width} m with radii in [{r_min}, {r_max}] m: give a finite positive width and 0 < r_min ≤ r_max, finite"
            ),
        });
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    let cell = 2.0 * (2.0 * r_max);
    // Columns at least `cell` wide, at most one per disk.
    let nx = ((width / cell).floor().min(n as f64) as usize).max(1);
    let cell_w = width / nx as f64;
    let max_cells = 64usize.saturating_mul(n.saturating_add(1));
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
        // Scan the column from the top of the bed down, cell row by cell row (at most every
        // row, the one above and the floor's).
        for _ in 0..grid.len() / nx + 3 {
            if probe.y < -cell {
                break;
            }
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
                let mut lifts = 0;
                while overlaps(&grid, &pos, &rad, p, r) {
                    lifts += 1;
                    if lifts > MAX_LIFTS {
                        return Err(DemError::Packing {
                            reason: format!(
                                "disk {} (radius {r:.3e} m) still overlaps after {MAX_LIFTS} lifts of 5 % of its radius",
                                pos.len()
                            ),
                        });
                    }
                    p.y += 0.05 * r;
                }
                layer_first = Some(pos.len());
                p
            }
        };
        let (cx, cy) = cell_of(p);
        let cells = cy.checked_add(1).and_then(|rows| rows.checked_mul(nx));
        if cells.is_none_or(|c| c > max_cells) {
            return Err(DemError::Packing {
                reason: format!(
                    "disk {} at height {:.3e} m would need more than {max_cells} grid cells ({nx} columns): the bed grew taller than its disks can fill",
                    pos.len(),
                    p.y
                ),
            });
        }
        while grid.len() <= cy * nx + cx {
            grid.extend((0..nx).map(|_| Vec::new()));
        }
        grid[cy * nx + cx].push(pos.len() as u32);
        top = top.max(p.y);
        last = Some(pos.len());
        pos.push(p);
        rad.push(r);
    }
    Ok((pos, rad))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bed_is_bounded_for_any_input() {
        let (pos, rad) = sequential_bed(300, 60.0, 1.5, 2.5, 1).unwrap();
        assert_eq!((pos.len(), rad.len()), (300, 300));
        // Tiny radii in a wide strip: at most n columns, not width / radius of them.
        for r in [1e-9, 1e-300] {
            let (pos, _) = sequential_bed(50, 1.0, r, r, 1).unwrap();
            assert_eq!(pos.len(), 50);
        }
        for (width, r_min, r_max) in [
            (f64::NAN, 1.0, 1.0),
            (f64::INFINITY, 1.0, 1.0),
            (0.0, 1.0, 1.0),
            (10.0, 0.0, 1.0),
            (10.0, 2.0, 1.0),
            (10.0, 1.0, f64::INFINITY),
            (10.0, f64::NAN, 1.0),
        ] {
            assert!(
                matches!(
                    sequential_bed(10, width, r_min, r_max, 1),
                    Err(DemError::Packing { .. })
                ),
                "{width} {r_min} {r_max}"
            );
        }
        assert!(sequential_bed(0, 10.0, 1.0, 1.0, 1).unwrap().0.is_empty());
    }
}
