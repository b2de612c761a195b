//! A faster exact area of a disk inside one lattice cell: the cell clipped against the disk, as
//! a polygon plus circular segments whose areas come from a power series (no trigonometry).

use super::disk_cell_area;

/// Coefficients a_k, k = 1, 2, …, 24, of θ − sin θ = 2 Σ_k a_k s^(2k+1) with s = sin(θ/2):
/// a_k = C(2k, k) / 4^k · 4k / (4k² − 1), the difference of the series of asin s and of
/// s √(1 − s²) (θ − sin θ = 2 asin s − 2 s √(1 − s²)); a_1 = 2/3, a_2 = 1/5, a_3 = 3/28.
/// Computed as exact fractions of integers; in lowest terms both stay below 2⁵³ for k ≤ 24, so
/// each coefficient is correctly rounded.
const SEGMENT_SERIES: [f64; 24] = {
    const fn gcd(mut a: u64, mut b: u64) -> u64 {
        while b != 0 {
            (a, b) = (b, a % b);
        }
        a
    }
    let (mut series, mut central, mut k) = ([0.0; 24], 1u64, 1u64);
    while k <= 24 {
        central = central * (2 * k) * (2 * k - 1) / (k * k); // C(2k, k), below 2⁴⁶
        let (numerator, denominator) = (central * 4 * k, (1u64 << (2 * k)) * (4 * k * k - 1));
        let g = gcd(numerator, denominator);
        series[k as usize - 1] = (numerator / g) as f64 / (denominator / g) as f64;
        k += 1;
    }
    series
};

/// The number of terms summed where s² ≤ [`SHORT_BOUND`].
const SHORT_TERMS: usize = 12;

/// The largest s² (s = chord / diameter) for which the first [`SHORT_TERMS`] terms leave a
/// relative truncation error below 2⁻⁵⁴: every arc of a disk of radius r ≥ 2.9 cells (chords in
/// a unit cell are at most √2 long, so s² ≤ 1 / (2r²)).
const SHORT_BOUND: f64 = 0.06;

/// The largest s² for which all 24 terms leave a relative truncation error below 2⁻⁵⁴ (arcs up
/// to 60°; every arc of a radius r ≥ √2 cells). Above it the cell falls back to the exact
/// integral [`disk_cell_area`].
const SERIES_BOUND: f64 = 0.25;

/// Radii (cells) below which the exact integral is used: a smaller disk can lie wholly inside
/// the cell, or leave an arc of more than 180° there, which its chord alone does not determine.
const MIN_RADIUS: f64 = 1.0;

/// Σ coeffs[k] t^k, for a length a multiple of 4, as four interleaved Horner chains in t⁴
/// (a quarter of the plain chain's latency; plain products and sums, no FMA, so the same in
/// portable builds). All terms are positive for t ≥ 0: the sum keeps its relative accuracy.
#[inline(always)]
fn polynomial(coeffs: &[f64], t: f64) -> f64 {
    let t2 = t * t;
    let t4 = t2 * t2;
    let mut acc = [0.0; 4];
    for chunk in coeffs.chunks_exact(4).rev() {
        for (a, &c) in acc.iter_mut().zip(chunk) {
            *a = *a * t4 + c;
        }
    }
    (acc[0] + acc[1] * t) + (acc[2] + acc[3] * t) * t2
}

/// The area ½ r² (θ − sin θ) of the circular segment of a disk of radius r (`rr` = r²,
/// cells²) cut off by a chord of length L, from t = s² = (L / 2r)² ≤ [`SERIES_BOUND`]:
/// r² s³ Σ_k a_k t^(k−1), to a few units of round-off relative to the segment.
fn segment_area(rr: f64, t: f64) -> f64 {
    let sum = if t <= SHORT_BOUND {
        polynomial(&SEGMENT_SERIES[..SHORT_TERMS], t)
    } else {
        polynomial(&SEGMENT_SERIES, t)
    };
    rr * t * t.sqrt() * sum
}

/// The exact area (cells², in [0, 1]) of the disk of centre `c` and radius `r` (cells) inside
/// the unit cell [i, i + 1] × [j, j + 1]: the contract of [`disk_cell_area`], without its
/// atan2 (about twice as fast on cut cells).
///
/// Cells whose four corners lie in the disk give exactly 1, cells that miss it 0. On a cut
/// cell the convex region disk ∩ cell is bounded by the parts of the cell's edges inside the
/// disk (one interval per edge) and by arcs, each from one interval's exit to the next one's
/// entry. Its area is the shoelace area of the polygon of those intervals' end points (arcs
/// replaced by chords; counter-clockwise, relative to the corner (i, j)) plus, per arc, the
/// circular segment ½ r² (θ − sin θ) = r² Σ_k a_k s^(2k+1), s = chord / 2r, from
/// [`SEGMENT_SERIES`]. That is exact to the round-off of the centre's coordinates (about r ε
/// absolute: 1e-15 at r = 10 cells, 9e-15 seen at r = 100), where the integral of
/// [`disk_cell_area`] loses a few r² ε (2e-13 at r = 100). Radii below [`MIN_RADIUS`], arcs above
/// [`SERIES_BOUND`] and non-finite input go to [`disk_cell_area`] itself.
pub(crate) fn cell_area(c: [f64; 2], r: f64, i: i64, j: i64) -> f64 {
    let (x0, y0) = (i as f64 - c[0], j as f64 - c[1]);
    let (x1, y1) = (x0 + 1.0, y0 + 1.0);
    if !(r >= MIN_RADIUS && r.is_finite() && x0.is_finite() && y0.is_finite()) {
        return disk_cell_area(c, r, i, j);
    }
    let rr = r * r;
    // The cell's point nearest to the centre.
    let (nx, ny) = (x0.max(0.0).min(x1), y0.max(0.0).min(y1));
    if nx * nx + ny * ny >= rr {
        return 0.0;
    }
    let inside = |x: f64, y: f64| x * x + y * y <= rr;
    if inside(x0, y0) && inside(x1, y0) && inside(x0, y1) && inside(x1, y1) {
        return 1.0;
    }
    // The edges counter-clockwise from (x0, y0): bottom, right, top, left, as the signed
    // distance of their line from the centre and their range along it. The part of a line at
    // distance f inside the disk is [−√((r − f)(r + f)), +√(…)] (accurate next to tangency);
    // `live` marks the edges that meet the disk, over [a, b]. No branches: which edges are cut
    // changes from cell to cell.
    let line = [y0, x1, y1, x0];
    let range = [[x0, x1], [y0, y1], [x0, x1], [y0, y1]];
    let (mut a, mut b, mut live) = ([0.0; 4], [0.0; 4], [false; 4]);
    for k in 0..4 {
        let half = ((r - line[k]) * (r + line[k])).max(0.0).sqrt();
        a[k] = range[k][0].max(-half);
        b[k] = range[k][1].min(half);
        live[k] = (line[k].abs() <= r) & (a[k] <= b[k]);
    }
    if !live.contains(&true) {
        return disk_cell_area(c, r, i, j);
    }
    // Where the boundary enters and leaves each edge, relative to (x0, y0): the bottom and
    // right edges run up, the top and left ones down.
    let (w, h) = (x1 - x0, y1 - y0);
    let entry = [
        [a[0] - x0, 0.0],
        [w, a[1] - y0],
        [b[2] - x0, h],
        [0.0, b[3] - y0],
    ];
    let exit = [
        [b[0] - x0, 0.0],
        [w, b[1] - y0],
        [a[2] - x0, h],
        [0.0, a[3] - y0],
    ];
    // Twice the polygon's area: of the pieces along edges only the right and top ones count
    // (the others lie on u = 0 or v = 0), then the chords below.
    let mut twice_polygon = if live[1] { w * (b[1] - a[1]) } else { 0.0 };
    twice_polygon += if live[2] { h * (b[2] - a[2]) } else { 0.0 };
    // The entry that follows each edge's exit: the next live edge's, cyclically (a backward
    // scan, twice round so that it wraps).
    let mut following = [[0.0; 2]; 4];
    let mut next = entry[0];
    for k in (0..8).rev() {
        following[k % 4] = next;
        next = if live[k % 4] { entry[k % 4] } else { next };
    }
    // Each chord exit → following entry: its shoelace term and s² = (length / 2r)², zero where
    // two edges meet at a corner inside the disk.
    let quarter_over_rr = 0.25 / rr;
    let mut arc_t = [0.0; 4];
    for k in 0..4 {
        let ([u0, v0], [u1, v1]) = (exit[k], following[k]);
        let t = ((u1 - u0) * (u1 - u0) + (v1 - v0) * (v1 - v0)) * quarter_over_rr;
        twice_polygon += if live[k] { u0 * v1 - u1 * v0 } else { 0.0 };
        arc_t[k] = if live[k] { t } else { 0.0 };
    }
    let t_max = arc_t.iter().fold(0.0, |m: f64, &t| m.max(t));
    if t_max > SERIES_BOUND {
        return disk_cell_area(c, r, i, j);
    }
    let segments: f64 = arc_t
        .iter()
        .filter(|&&t| t > 0.0)
        .map(|&t| segment_area(rr, t))
        .sum();
    (0.5 * twice_polygon + segments).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cover::disk_rectangle_area;
    use std::f64::consts::PI;

    /// A deterministic uniform number in [0, 1) (64-bit LCG, top 53 bits).
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The cells (i, j) whose boxes meet the bounding box of the disk (c, r).
    fn cells_around(c: [f64; 2], r: f64) -> impl Iterator<Item = (i64, i64)> {
        let range = move |k: usize| (c[k] - r).floor() as i64..=(c[k] + r).floor() as i64;
        range(1).flat_map(move |j| range(0).map(move |i| (i, j)))
    }

    /// Checks every cell around the disk (c, r) against `reference` to 1e-13 (cells²) and
    /// their sum against π r² to 1e-12 relative.
    fn check_disk(c: [f64; 2], r: f64, reference: fn([f64; 2], f64, i64, i64) -> f64) {
        let mut total = 0.0;
        for (i, j) in cells_around(c, r) {
            let (new, old) = (cell_area(c, r, i, j), reference(c, r, i, j));
            assert!(
                (new - old).abs() <= 1e-13,
                "{c:?} {r} {i} {j}: {new}, {old}"
            );
            total += new;
        }
        assert!(
            (total - PI * r * r).abs() <= 1e-12 * PI * r * r,
            "{c:?} {r}: {total}"
        );
    }

    proptest::proptest! {
        /// Against the exact integral to 1e-13 absolute. Both areas are ≤ 1, but the
        /// integral's terms (t √(r² − t²), r² times an angle) reach r² = 400 cells² before they
        /// cancel: its round-off is a few r² ε ≈ 4e-14 at r = 20 (3e-14 seen). The polygon's
        /// terms are ≤ 1 and its points err by r ε: the new areas are good to about 1e-15.
        #[test]
        fn agrees_with_the_exact_integral_and_adds_up(
            base in -500i64..500, cx in 0.0f64..1.0, cy in 0.0f64..1.0, r in 0.05f64..20.0,
        ) {
            check_disk([base as f64 + cx, cy - base as f64], r, disk_cell_area);
        }
    }

    /// The exact integral split at the centre's abscissa. [`disk_rectangle_area`] decides
    /// each piece by its midpoint, and takes a horizontal edge tangent to the circle right at
    /// that midpoint as covered (area 1 instead of 0.957 for centre (½, 0), r = 1, cell
    /// (0, −1)); split there, the tangent points end the pieces instead.
    fn split_integral(c: [f64; 2], r: f64, i: i64, j: i64) -> f64 {
        let (x0, y0) = (i as f64 - c[0], j as f64 - c[1]);
        let (x1, y1) = (x0 + 1.0, y0 + 1.0);
        let xm = x0.max(0.0).min(x1);
        disk_rectangle_area(r, [x0, xm], [y0, y1]) + disk_rectangle_area(r, [xm, x1], [y0, y1])
    }

    #[test]
    fn corners_on_the_circle_and_tangent_edges_agree_with_the_integral() {
        // Radii 5, 13, 25 put corners exactly on the circle; integer and half-integer centres
        // make edges tangent to it.
        for c in [[0.0, 0.0], [0.5, 0.0], [0.0, 0.5], [0.5, 0.5]] {
            for r in [1.0, 1.5, 2.0, 2.5, 3.0, 5.0, 13.0, 25.0] {
                check_disk(c, r, split_integral);
            }
        }
    }

    #[test]
    fn known_pieces_have_their_exact_areas() {
        // The segment beyond a chord at distance d: r² acos(d/r) − d √(r² − d²), with acos(d/r)
        // written asin(√(r² − d²)/r), well-conditioned for d next to r.
        let segment = |r: f64, half_chord: f64| {
            let d = ((r - half_chord) * (r + half_chord)).sqrt();
            r * r * (half_chord / r).asin() - d * half_chord
        };
        // A circle r = 40 through the middle of cell (0, 0), centre below: the rectangle under
        // the chord from (0, y) to (1, y), y = ½ − (r − d), plus the segment on it.
        let r = 40.0f64;
        let exact = 0.5 - 0.25 / (r + (r * r - 0.25).sqrt()) + segment(r, 0.5);
        let area = cell_area([0.5, 0.5 - r], r, 0, 0);
        assert!(
            (area - exact).abs() < 1e-14 && (area - 0.5).abs() < 2e-3,
            "{area}, {exact}"
        );
        // A disk bulging through the left edge alone (both its corners outside): a segment.
        let d = (4.0f64 - 0.45 * 0.45).sqrt();
        assert!((cell_area([-d, 0.5], 2.0, 0, 0) - segment(2.0, 0.45)).abs() < 1e-15);
        // Corners (4, 3) and (3, 4) on the circle r = 5: a triangle plus the segment on the
        // chord √2; beyond the corner (3, 4) the cell touches the disk in a point.
        let exact = 0.5 + segment(5.0, 0.5 * 2f64.sqrt());
        for (i, j) in [(3, 3), (-4, -4), (3, -4), (-4, 3)] {
            assert!((cell_area([0.0, 0.0], 5.0, i, j) - exact).abs() < 1e-15);
        }
        assert_eq!(cell_area([0.0, 0.0], 5.0, 3, 4), 0.0);
        assert_eq!(cell_area([0.0, 0.0], 5.0, 2, 3), 1.0);
        // A circle r = 5 tangent to an edge at its middle, from inside: the cell less the area
        // between edge and arc, −4 + ∫ √(25 − u²) du over |u| ≤ ½. From outside: 0.
        let exact = -4.0 + 0.5 * 24.75f64.sqrt() + 25.0 * 0.1f64.asin();
        assert!((cell_area([0.5, 5.0], 5.0, 0, 0) - exact).abs() < 1e-14);
        assert!((cell_area([-5.0, 0.5], 5.0, -1, 0) - exact).abs() < 1e-14);
        assert_eq!(cell_area([0.5, 5.0], 5.0, 0, -1), 0.0);
        assert_eq!(cell_area([-5.0, 0.5], 5.0, 0, 0), 0.0);
    }

    #[test]
    fn the_series_gives_the_segment_to_round_off() {
        // Against ½ (θ − sin θ), θ = 2 asin s, for s ∈ [0.4, 0.5] where its cancellation stays
        // small (θ − sin θ ≥ θ / 7): the 24 terms.
        for k in 0..=100 {
            let s = 0.4 + 0.1 * f64::from(k) / 100.0;
            let theta = 2.0 * s.asin();
            let exact = 0.5 * (theta - theta.sin());
            let series = segment_area(1.0, s * s);
            assert!(
                (series - exact).abs() <= 1e-15 * exact,
                "s = {s}: {series}, {exact}"
            );
        }
        assert_eq!(SEGMENT_SERIES[..3], [2.0 / 3.0, 1.0 / 5.0, 3.0 / 28.0]);
        assert_eq!(SEGMENT_SERIES[23], 514589420475.0 / 107752139522048.0);
        // Smaller s, where θ − sin θ cancels: against its values from 40-digit arithmetic
        // (mpmath, at these s as f64), rounded; the short series up to s² = 0.06. The radius
        // enters as r².
        for (s, exact) in [
            (0.01, 1.3333733354763294e-06),
            (0.05, 0.00016679183434913477),
            (0.125, 0.002616476923825426),
            (0.244, 0.019726470481279883),
            (0.25, 0.021237592008230197),
            (0.375, 0.07352494082605976),
        ] {
            let series = segment_area(1.0, s * s);
            assert!(
                (series - 0.5 * exact).abs() <= 0.5e-15 * exact,
                "s = {s}: {series}"
            );
            assert!((segment_area(9.0, s * s) - 9.0 * series).abs() <= 1e-15 * 9.0 * series);
        }
    }

    #[test]
    fn odd_input_stays_finite_and_in_range() {
        for r in [0.0, 1e-300, 1e-9, 1.0, 1e9] {
            for c in [[0.5, 0.5], [0.3, 0.7], [1e9 + 0.3, -1e9]] {
                for (i, j) in [(0, 0), (-1, 0), (0, -1), (1, 1), (1 << 30, -(1 << 30))] {
                    let a = cell_area(c, r, i, j);
                    assert!((0.0..=1.0).contains(&a), "{c:?}, {r}, ({i}, {j}): {a}");
                }
            }
        }
    }

    /// Nanoseconds per cut cell of both functions over the cut cells of 2000 random disks with
    /// r ∈ [3, 8] cells, the best of 20 passes: a printout, not a check.
    #[test]
    #[ignore = "timing printout: run in release with --include-ignored --nocapture"]
    fn cell_area_speed() {
        use std::hint::black_box;
        let (mut seed, mut cells) = (7, Vec::new());
        for _ in 0..2000 {
            let c = [100.0 + uniform(&mut seed), 100.0 + uniform(&mut seed)];
            let r = 3.0 + 5.0 * uniform(&mut seed);
            let cut = |&(i, j): &(i64, i64)| {
                (f64::MIN_POSITIVE..1.0).contains(&disk_cell_area(c, r, i, j))
            };
            cells.extend(cells_around(c, r).filter(cut).map(|(i, j)| (c, r, i, j)));
        }
        let ns_per_cell = |area: fn([f64; 2], f64, i64, i64) -> f64| {
            let pass = |_| {
                let start = std::time::Instant::now();
                for &(c, r, i, j) in &cells {
                    black_box(area(black_box(c), black_box(r), black_box(i), black_box(j)));
                }
                start.elapsed().as_secs_f64()
            };
            1e9 * (0..20).map(pass).fold(f64::INFINITY, f64::min) / cells.len() as f64
        };
        let (old, new) = (ns_per_cell(disk_cell_area), ns_per_cell(cell_area));
        let n = cells.len();
        println!("{n} cut cells: disk_cell_area {old:.1} ns, cell_area {new:.1} ns per cell");
    }
}
