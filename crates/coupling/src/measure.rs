//! Measured checks of the paper's scenarios (docs/scenarios.md), in SI, from a
//! [`Simulation`](crate::Simulation)'s read-outs: the solid area fraction of the grains in a
//! rectangular band, the deepest grain–grain overlap, the pressure and the isothermal radius a
//! bubble should have at its depth, and the mirror error of a pair of bodies placed
//! symmetrically about the domain's vertical centre line.
//!
//! Everything here is a pure function of records and scene values: nothing steps, nothing is
//! cached, and the areas are exact (closed-form disk–rectangle intersections, no sampling).
//!
//! ```
//! use ebullition_coupling::GrainRecord;
//! use ebullition_coupling::Half;
//! use ebullition_coupling::measure::{Band, deepest_overlap, solid_fraction};
//!
//! let grain = |x: f64, y: f64| GrainRecord { x, y, radius: 1.0e-3, region: Half::Lower };
//! let grains = [grain(0.0, 0.0), grain(1.99e-3, 0.0)];
//! // The band holds the left half of the first disk and all of the second but a sliver.
//! let band = Band { x_min: 0.0, x_max: 4.0e-3, y_min: -1.0e-3, y_max: 1.0e-3 };
//! let phi = solid_fraction(&grains, &band);
//! assert!(phi > 0.5 && phi < 0.6);
//! let o = deepest_overlap(&grains).unwrap();
//! assert!((o.relative - 0.01).abs() < 1e-9); // 10 µm of a 1 mm radius
//! ```

use crate::readout::GrainRecord;
use crate::scene::Scene;
use std::f64::consts::PI;

/// An axis-aligned rectangle of the domain (m, from the lower-left corner, y up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Band {
    /// Left edge (m).
    pub x_min: f64,
    /// Right edge (m).
    pub x_max: f64,
    /// Bottom edge (m).
    pub y_min: f64,
    /// Top edge (m).
    pub y_max: f64,
}

impl Band {
    /// The band of half-width `half_width` about the vertical line `x = x_centre`, between
    /// heights `y_min` and `y_max`.
    pub fn vertical(x_centre: f64, half_width: f64, y_min: f64, y_max: f64) -> Self {
        Band {
            x_min: x_centre - half_width,
            x_max: x_centre + half_width,
            y_min,
            y_max,
        }
    }

    /// Its area (m²); zero for an empty or inverted band.
    pub fn area(&self) -> f64 {
        (self.x_max - self.x_min).max(0.0) * (self.y_max - self.y_min).max(0.0)
    }
}

/// ∫ √(r² − x²) dx from −r to `x` (clamped to [−r, r]).
fn half_chord_integral(r: f64, x: f64) -> f64 {
    let x = x.clamp(-r, r);
    let s = (r * r - x * x).max(0.0).sqrt();
    0.5 * (x * s + r * r * (x / r).asin()) + 0.25 * PI * r * r
}

/// The area of the disk of radius `r` centred at the origin that lies in the quadrant
/// x ≤ `qx`, y ≤ `qy`, in closed form.
fn quadrant_area(r: f64, qx: f64, qy: f64) -> f64 {
    if qy <= -r || qx <= -r {
        return 0.0;
    }
    let xe = qx.min(r);
    // ∫ (2 s) dx over [a, b] ∩ [−r, xe], and ∫ (qy + s) dx likewise.
    let full = |a: f64, b: f64| {
        let (a, b) = (a.max(-r), b.min(xe));
        if b <= a {
            0.0
        } else {
            2.0 * (half_chord_integral(r, b) - half_chord_integral(r, a))
        }
    };
    let cut = |a: f64, b: f64| {
        let (a, b) = (a.max(-r), b.min(xe));
        if b <= a {
            0.0
        } else {
            qy * (b - a) + half_chord_integral(r, b) - half_chord_integral(r, a)
        }
    };
    if qy >= r {
        return full(-r, r);
    }
    // |qy| < r: the line y = qy crosses the circle at x = ±c. Inside |x| ≤ c the chord is cut
    // at qy (length qy + s); outside, the whole chord counts above the centre line (qy ≥ 0)
    // and nothing below it.
    let c = (r * r - qy * qy).sqrt();
    let middle = cut(-c, c);
    if qy >= 0.0 {
        full(-r, -c) + middle + full(c, r)
    } else {
        middle
    }
}

/// The area (m²) of the disk of radius `r` centred at (`x`, `y`) that lies inside `band`, exact.
pub fn disk_area_in_band(x: f64, y: f64, r: f64, band: &Band) -> f64 {
    if r <= 0.0 || band.area() == 0.0 {
        return 0.0;
    }
    let (x0, x1) = (band.x_min - x, band.x_max - x);
    let (y0, y1) = (band.y_min - y, band.y_max - y);
    let a = quadrant_area(r, x1, y1) - quadrant_area(r, x0, y1) - quadrant_area(r, x1, y0)
        + quadrant_area(r, x0, y0);
    a.clamp(0.0, PI * r * r)
}

/// The solid area fraction of `band`: the grains' disk area (contact radius R) inside it over
/// the band's area. Overlapping grains count their overlap twice (at the 2 % overlaps a packing
/// in contact carries, below 1e-3 of the fraction).
pub fn solid_fraction(grains: &[GrainRecord], band: &Band) -> f64 {
    let area = band.area();
    if area == 0.0 {
        return 0.0;
    }
    grains
        .iter()
        .map(|g| disk_area_in_band(g.x, g.y, g.radius, band))
        .sum::<f64>()
        / area
}

/// The deepest overlap between two grains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Overlap {
    /// The first grain (the lower index).
    pub i: usize,
    /// The second grain.
    pub j: usize,
    /// Overlap depth R_i + R_j − |x_i − x_j| (m).
    pub depth_m: f64,
    /// The depth over the smaller of the two radii.
    pub relative: f64,
}

/// The grain pair with the largest overlap relative to the smaller radius, `None` when no two
/// grains overlap. A sweep along x, so O(N log N + N k) for k neighbours within the largest
/// diameter.
pub fn deepest_overlap(grains: &[GrainRecord]) -> Option<Overlap> {
    deepest_overlap_where(grains, |_, _| true)
}

/// [`deepest_overlap`] over the pairs (i < j) for which `counts(i, j)` holds: e.g. the unbonded
/// ones, whose overlap is a contact's penetration, where a bonded pair's is its bond's
/// compression (bonds are softer than contacts in silt).
pub fn deepest_overlap_where(
    grains: &[GrainRecord],
    counts: impl Fn(usize, usize) -> bool,
) -> Option<Overlap> {
    let r_max = grains.iter().map(|g| g.radius).fold(0.0, f64::max);
    let mut order: Vec<usize> = (0..grains.len()).collect();
    order.sort_by(|&a, &b| grains[a].x.total_cmp(&grains[b].x).then(a.cmp(&b)));
    let mut best: Option<Overlap> = None;
    for (k, &a) in order.iter().enumerate() {
        let ga = &grains[a];
        for &b in &order[k + 1..] {
            let gb = &grains[b];
            if gb.x - ga.x > ga.radius + r_max {
                break;
            }
            let d = ((gb.x - ga.x).powi(2) + (gb.y - ga.y).powi(2)).sqrt();
            let depth = ga.radius + gb.radius - d;
            if depth <= 0.0 || !counts(a.min(b), a.max(b)) {
                continue;
            }
            let relative = depth / ga.radius.min(gb.radius);
            if best.is_none_or(|o| relative > o.relative) {
                best = Some(Overlap {
                    i: a.min(b),
                    j: a.max(b),
                    depth_m: depth,
                    relative,
                });
            }
        }
    }
    best
}

/// The scene's hydrostatic pressure (Pa) at height `y` (m): P = P_top + ρ_f g (H − y), with
/// P_top = `environment.surface_pressure` at the domain's top y = H.
pub fn hydrostatic_pressure(scene: &Scene, y: f64) -> f64 {
    scene.environment.surface_pressure
        + scene.fluid.density * scene.environment.gravity * (scene.domain.height - y)
}

/// The radius (m) of a disk bubble of fixed gas mass, isothermal (P V = const, V = π R² b):
/// R = R₀ (P₀ / P)^(1/2), from radius `r0` at pressure `p0` to pressure `p`.
pub fn isothermal_radius(r0: f64, p0: f64, p: f64) -> f64 {
    r0 * (p0 / p).sqrt()
}

/// How far two x-positions are from mirror images about the centre line of a domain of width
/// `width` (m): |x_a + x_b − W|.
pub fn mirror_error(x_a: f64, x_b: f64, width: f64) -> f64 {
    (x_a + x_b - width).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::readout::Half;

    /// The same area by the midpoint rule over `n` vertical slices of the clipped chord: an
    /// independent reference, accurate to O(n^(−3/2)) (the chord's square-root ends).
    fn sliced(x: f64, y: f64, r: f64, band: &Band, n: usize) -> f64 {
        let (a, b) = (band.x_min.max(x - r), band.x_max.min(x + r));
        if b <= a {
            return 0.0;
        }
        let dx = (b - a) / n as f64;
        (0..n)
            .map(|k| {
                let px = a + (k as f64 + 0.5) * dx;
                let s = (r * r - (px - x).powi(2)).max(0.0).sqrt();
                ((y + s).min(band.y_max) - (y - s).max(band.y_min)).max(0.0) * dx
            })
            .sum()
    }

    #[test]
    fn whole_half_and_quarter_disks() {
        let big = Band::vertical(0.0, 10.0, -10.0, 10.0);
        assert!((disk_area_in_band(0.3, -0.2, 1.0, &big) - PI).abs() < 1e-12);
        let right = Band {
            x_min: 0.0,
            x_max: 5.0,
            y_min: -5.0,
            y_max: 5.0,
        };
        assert!((disk_area_in_band(0.0, 0.0, 1.0, &right) - PI / 2.0).abs() < 1e-12);
        let quarter = Band {
            x_min: 0.0,
            x_max: 5.0,
            y_min: 0.0,
            y_max: 5.0,
        };
        assert!((disk_area_in_band(0.0, 0.0, 2.0, &quarter) - PI).abs() < 1e-12);
        let away = Band::vertical(10.0, 1.0, 0.0, 1.0);
        assert_eq!(disk_area_in_band(0.0, 0.0, 1.0, &away), 0.0);
    }

    #[test]
    fn partial_overlaps_match_slicing() {
        // 200 000 slices: the reference is good to ≈ 1e-8 of the disk's area.
        let band = Band {
            x_min: -0.4,
            x_max: 1.3,
            y_min: -0.7,
            y_max: 0.55,
        };
        for &(x, y, r) in &[
            (0.0, 0.0, 1.0),
            (1.2, 0.5, 0.6),
            (-0.5, -0.8, 0.9),
            (0.4, -0.1, 0.3),
        ] {
            let exact = disk_area_in_band(x, y, r, &band);
            let s = sliced(x, y, r, &band, 200_000);
            assert!(
                exact > 0.0 && (exact - s).abs() < 1e-7 * PI * r * r,
                "{exact} {s}"
            );
        }
    }

    #[test]
    fn overlap_is_relative_to_the_smaller_radius() {
        let g = |x: f64, radius: f64| GrainRecord {
            x,
            y: 0.0,
            radius,
            region: Half::Upper,
        };
        let grains = [g(0.0, 2.0), g(2.9, 1.0), g(10.0, 1.0)];
        let o = deepest_overlap(&grains).unwrap();
        assert_eq!((o.i, o.j), (0, 1));
        assert!((o.depth_m - 0.1).abs() < 1e-12 && (o.relative - 0.1).abs() < 1e-12);
        assert!(deepest_overlap(&[g(0.0, 1.0), g(2.5, 1.0)]).is_none());
        // Leaving out the deepest pair finds the next (0 and 3: depth 0.05 of radius 1).
        let grains = [g(0.0, 2.0), g(2.9, 1.0), g(10.0, 1.0), g(-2.95, 1.0)];
        let o = deepest_overlap_where(&grains, |i, j| (i, j) != (0, 1)).unwrap();
        assert_eq!((o.i, o.j), (0, 3));
        assert!((o.relative - 0.05).abs() < 1e-12);
        assert!(deepest_overlap_where(&grains, |_, _| false).is_none());
    }

    #[test]
    fn isothermal_radius_and_pressure() {
        assert!((isothermal_radius(1.0, 4.0, 1.0) - 2.0).abs() < 1e-15);
        assert!((mirror_error(0.01, 0.0201, 0.03) - 1e-4).abs() < 1e-15);
        assert!((mirror_error(0.0201, 0.01, 0.03) - 1e-4).abs() < 1e-15);
    }
}
