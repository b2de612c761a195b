//! Settles a small bed of quartz disks under gravity and buoyancy in a water-filled box.
//!
//! Run with `cargo run -p ebullition-dem --release --example settle_bed`. Prints the bed's
//! height (the highest disk top) and kinetic energy as the disks fall and come to rest, then
//! the final number of disk–disk contacts and the largest overlap.

use ebullition_dem::packing::{PackingSpec, PackingTarget, generate};
use ebullition_dem::{BondCreation, Dem, DemConfig, DemError, Domain, GravityBuoyancy, Wall};
use glam::DVec2;

fn main() -> Result<(), DemError> {
    // A 3 cm × 4 cm box; 120 disks of radius 0.8–1.2 mm scattered in its upper part.
    let (min, max) = (DVec2::ZERO, DVec2::new(0.03, 0.04));
    let spec = PackingSpec {
        target: PackingTarget::Count { count: 120 },
        ..PackingSpec::new(DVec2::new(0.0, 0.01), max, 0.8e-3, 1.2e-3, 2650.0, 42)
    };
    let disks = generate(&spec)?;

    // A soft contact (k_n = 1e5 N/m per metre of thickness) keeps the step large.
    let mut config = DemConfig::new(Domain::new(min, max));
    config.contact.normal_stiffness_n_per_m = 1e5;
    config.contact.tangential_stiffness_n_per_m = 4e4;
    let walls = Wall::axis_aligned_box(min, max).to_vec();
    let mut dem = Dem::new(config, disks, walls, BondCreation::None)?;
    // Gravity with the buoyancy of water.
    let mut gravity = GravityBuoyancy::default();

    println!(
        "{} disks, dt = {:.3e} s ({} limited)",
        dem.particles().len(),
        dem.dt_s(),
        dem.critical_step().mode
    );
    println!("    t (s)   height (mm)   kinetic (J)   contacts");
    let report = |dem: &Dem| {
        let p = dem.particles();
        let height = (0..p.len())
            .map(|i| p.position[i].y + p.radius[i])
            .fold(0.0, f64::max);
        println!(
            "{:9.3} {:13.2} {:13.3e} {:10}",
            dem.time_s(),
            1e3 * height,
            p.kinetic_energy(),
            dem.contact_count()
        );
    };
    report(&dem);
    let report_every = 0.1;
    let mut next = report_every;
    while dem.time_s() < 1.0 - 1e-9 {
        dem.step(&mut gravity)?;
        if dem.time_s() >= next {
            report(&dem);
            next += report_every;
        }
    }
    println!(
        "final: {} contacts between disks, largest overlap {:.2} % of a radius, {} list rebuilds",
        dem.contact_count(),
        100.0 * dem.max_overlap_ratio(),
        dem.rebuilds()
    );
    Ok(())
}
