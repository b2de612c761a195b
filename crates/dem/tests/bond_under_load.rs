//! `BondCreation::ExplicitUnderLoad`: a bond made between overlapping grains keeps its
//! contact's compression; one made across a gap starts unloaded, as `Explicit` makes both.

use approx::assert_relative_eq;
use ebullition_dem::{
    BondCreation, BondLaw, ConstantForce, Dem, DemConfig, Domain, Particles, TimeStep,
};
use glam::DVec2;

/// Three disks of radius r on the x axis: 0 and 1 overlapping by `overlap`, 1 and 2 a gap
/// `gap` apart, both pairs bonded by `creation`; returns the system after one step.
fn pair(creation: fn(Vec<(usize, usize)>) -> BondCreation, overlap: f64, gap: f64) -> Dem {
    let r = 1e-3;
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::new(0.0, 0.0), r, 2650.0);
    p.push_disk(DVec2::new(2.0 * r - overlap, 0.0), r, 2650.0);
    p.push_disk(DVec2::new(4.0 * r - overlap + gap, 0.0), r, 2650.0);
    let law = BondLaw {
        normal_stiffness_n_per_m: 5e7,
        tangential_stiffness_n_per_m: 2e5,
        tensile_strength_n: 1e6,
        shear_strength_n: 1e6,
        ..BondLaw::default()
    };
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.01), DVec2::splat(0.01)));
    config.bond = Some(law);
    config.time_step = TimeStep::Fixed { dt_s: 1e-9 };
    let mut dem = Dem::new(config, p, Vec::new(), creation(vec![(0, 1), (1, 2)])).unwrap();
    dem.step(&mut ConstantForce::default()).unwrap();
    dem
}

#[test]
fn a_bond_under_load_keeps_its_contacts_compression() {
    let (overlap, gap) = (2e-6, 1e-5);
    let loaded = pair(
        |pairs| BondCreation::ExplicitUnderLoad { pairs },
        overlap,
        gap,
    );
    let b = loaded.bonds();
    // The overlapped pair: rest distance R₁ + R₂, so it pushes with K_n^b δ (one step of
    // 1 ns moves nothing measurable); the gapped pair: unloaded at its distance.
    assert_relative_eq!(b[0].rest_distance_m, 2e-3, max_relative = 1e-15);
    assert_relative_eq!(b[0].normal_force_n, 5e7 * overlap, max_relative = 1e-6);
    assert_relative_eq!(b[1].rest_distance_m, 2e-3 + gap, max_relative = 1e-12);
    assert!(b[1].normal_force_n.abs() < 1e-6 * 5e7 * overlap);
    // `Explicit` bonds both unloaded at their distances.
    let plain = pair(|pairs| BondCreation::Explicit { pairs }, overlap, gap);
    let b = plain.bonds();
    assert_relative_eq!(b[0].rest_distance_m, 2e-3 - overlap, max_relative = 1e-12);
    assert!(b[0].normal_force_n.abs() < 1e-6 * 5e7 * overlap);
}
