use super::*;
use std::f64::consts::PI;

#[test]
fn a_disks_fractions_add_up_to_its_area() {
    for (c, r) in [
        ([10.3, 7.9], 3.7),
        ([5.0, 5.0], 2.0),
        ([8.5, 8.5], 0.3),
        ([9.123, 4.71], 0.5),
        ([20.0, 20.0], 12.25),
    ] {
        let mut total = 0.0;
        for j in -20..60 {
            for i in -20..60 {
                let a = disk_cell_area(c, r, i, j);
                assert!((0.0..=1.0).contains(&a));
                total += a;
            }
        }
        assert!(
            (total - PI * r * r).abs() < 1e-12 * (PI * r * r).max(1.0),
            "r = {r}: {total} against {}",
            PI * r * r
        );
    }
}

proptest::proptest! {
    /// Any disk's fractions lie in [0, 1] and add up to its area.
    #[test]
    fn fractions_add_up_for_any_disk(cx in 0.0f64..1.0, cy in 0.0f64..1.0, r in 0.05f64..15.0) {
        let c = [20.0 + cx, 20.0 + cy];
        let mut total = 0.0;
        for j in 0..42 {
            for i in 0..42 {
                let a = disk_cell_area(c, r, i, j);
                proptest::prop_assert!((0.0..=1.0).contains(&a));
                total += a;
            }
        }
        let exact = PI * r * r;
        proptest::prop_assert!((total - exact).abs() < 1e-12 * exact.max(1.0), "{total} against {exact}");
    }
}

#[test]
fn simple_pieces_have_their_known_areas() {
    // A quarter disk in the positive quadrant.
    let r = 1.3;
    let q = disk_rectangle_area(r, [0.0, 5.0], [0.0, 5.0]);
    assert!((q - PI * r * r / 4.0).abs() < 1e-14);
    // A half disk.
    let h = disk_rectangle_area(r, [-5.0, 5.0], [0.0, 5.0]);
    assert!((h - PI * r * r / 2.0).abs() < 1e-14);
    // A circular segment beyond x = d: r² acos(d/r) − d √(r² − d²).
    let d = 0.4;
    let seg = disk_rectangle_area(r, [d, 5.0], [-5.0, 5.0]);
    let exact = r * r * (d / r).acos() - d * (r * r - d * d).sqrt();
    assert!((seg - exact).abs() < 1e-14);
    // A square well inside the disk, and one well outside it.
    assert_eq!(disk_cell_area([0.0, 0.0], 5.0, 1, 1), 1.0);
    assert_eq!(disk_cell_area([0.0, 0.0], 1.0, 3, 3), 0.0);
}

#[test]
fn the_area_converges_to_sub_sampling() {
    // Against a 400 × 400 sub-sampling of a cut cell: error of order 1/400.
    let (c, r) = ([0.3, 0.8], 0.9);
    let exact = disk_cell_area(c, r, 0, 0);
    let m = 400;
    let mut hits = 0;
    for a in 0..m {
        for b in 0..m {
            let x = (a as f64 + 0.5) / m as f64 - c[0];
            let y = (b as f64 + 0.5) / m as f64 - c[1];
            hits += usize::from(x * x + y * y <= r * r);
        }
    }
    let sampled = hits as f64 / (m * m) as f64;
    assert!(exact > 0.1 && exact < 0.99);
    assert!((exact - sampled).abs() < 2.0 / m as f64);
}

#[test]
fn overlapping_disks_share_cells_up_to_one_and_wrap_periodic_edges() {
    let disks = [
        LatticeDisk {
            centre: [1.0, 5.0],
            radius: 3.0,
            velocity: [0.01, 0.0],
            spin: 0.001,
        },
        LatticeDisk {
            centre: [5.5, 5.0],
            radius: 3.0,
            velocity: [0.0, -0.01],
            spin: 0.0,
        },
    ];
    let mut entries = Vec::new();
    disk_cover(&disks, 12, 10, [true, false], &mut entries);
    let mut per_cell = std::collections::BTreeMap::new();
    for e in &entries {
        *per_cell.entry(e.cell).or_insert(0.0) += e.fraction;
        assert!(e.cell < 120);
    }
    assert!(per_cell.values().all(|&s| s <= 1.0 + 1e-15));
    // Disk 0 reaches over the left edge: cells at i = 10, 11 carry it.
    assert!(entries.iter().any(|e| e.body == 0 && e.cell % 12 >= 10));
    // The rigid motion at a cell centre: (i + ½, j + ½) = (1.5, 6.5) of disk 0.
    let e = entries
        .iter()
        .find(|e| e.body == 0 && e.cell == 1 + 12 * 6)
        .unwrap();
    assert!((e.velocity[0] - (0.01 - 0.001 * 1.5)).abs() < 1e-15);
    assert!((e.velocity[1] - 0.001 * 0.5).abs() < 1e-15);
    // The per-cell read-out adds the same fractions up, to the bit.
    let dense = disk_fractions(&disks, 12, 10, [true, false]);
    let mut summed = vec![0.0; 120];
    for e in &entries {
        summed[e.cell] += e.fraction;
    }
    for (c, (&a, &b)) in dense.iter().zip(&summed).enumerate() {
        assert!(
            a == b.min(1.0) || (a - b.min(1.0)).abs() < 1e-15,
            "cell {c}: {a} against {b}"
        );
    }
    // Without periodic x, nothing lands outside.
    disk_cover(&disks, 12, 10, [false, false], &mut entries);
    assert!(entries.iter().all(|e| e.cell % 12 <= 8));
}
