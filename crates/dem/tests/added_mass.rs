//! `Dem::set_added_masses`: the added mass takes effect on the next step, without a rebuild.

use approx::{assert_abs_diff_eq, assert_relative_eq};
use ebullition_dem::{
    BondCreation, ConstantForce, Dem, DemConfig, DemError, Domain, Particles, TimeStep,
};
use glam::DVec2;

fn lone_disk() -> Dem {
    let mut p = Particles::new(1.0);
    p.push_disk(DVec2::ZERO, 1e-3, 2650.0);
    let mut config = DemConfig::new(Domain::new(DVec2::splat(-0.1), DVec2::splat(0.1)));
    config.time_step = TimeStep::Fixed { dt_s: 1e-6 };
    Dem::new(config, p, Vec::new(), BondCreation::None).unwrap()
}

#[test]
fn added_mass_set_between_steps_scales_the_acceleration() {
    let mut dem = lone_disk();
    let (m, inertia) = (dem.particles().mass[0], dem.particles().inertia[0]);
    // Three times the body's mass and inertia added: a = F/(4m), α = T/(4I).
    dem.set_added_masses(&[3.0 * m], &[3.0 * inertia]).unwrap();
    let mut push = ConstantForce {
        force: DVec2::new(2e-3, -1e-3),
        torque: 4e-9,
    };
    let steps = 50;
    for _ in 0..steps {
        dem.step(&mut push).unwrap();
    }
    let t = steps as f64 * dem.dt_s();
    let v = dem.particles().velocity[0];
    let w = dem.particles().angular_velocity[0];
    // Velocity Verlet is exact for a constant force: only round-off.
    let a = push.force / (4.0 * m);
    assert_abs_diff_eq!(
        (v - a * t).length(),
        0.0,
        epsilon = 1e-12 * (a * t).length()
    );
    let alpha = push.torque / (4.0 * inertia);
    assert_relative_eq!(w, alpha * t, max_relative = 1e-12);
    assert_eq!(dem.particles().added_mass, vec![3.0 * m]);
}

#[test]
fn negative_or_nan_added_mass_is_refused_and_changes_nothing() {
    let mut dem = lone_disk();
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let e = dem.set_added_masses(&[bad], &[0.0]).unwrap_err();
        assert!(matches!(e, DemError::OutOfRange { .. }), "{e}");
        let e = dem.set_added_masses(&[0.0], &[bad]).unwrap_err();
        assert!(e.to_string().contains("added inertia"), "{e}");
    }
    assert_eq!(dem.particles().added_mass, vec![0.0]);
}
