//! A single bubble rising under buoyancy through a still water column, with no fluid solver:
//! gravity and buoyancy (ρ_b − ρ_f) V g, the added mass C_V ρ_f V of a cylinder (C_V = 1) as
//! the only fluid closure, no drag. On its way up the hydrostatic pressure
//! P(y) = P_top + ρ_f g (H − y) falls and the bubble grows isothermally, P V = P₀ V₀, so that a
//! disk's radius follows R = R₀ (P₀ / P)^(1/2).
//!
//! Run with `cargo run -p ebullition-bubble --release --example free_rise`.

use ebullition_bubble::{
    BubbleError, BubbleSpec, Bubbles, Hydrostatic, HydrostaticConfig, Integrator, Volume,
};
use glam::DVec2;

fn main() -> Result<(), BubbleError> {
    // A 10 m water column under one atmosphere: the pressure halves from bottom to top.
    let water = Hydrostatic::new(&HydrostaticConfig {
        top_pressure: 1.0e5,
        top_height: 10.0,
        fluid_density: 1000.0,
        gravity: 9.81,
    })?;
    let volume = Volume::Disk { thickness_m: 1.0 };
    // A 1 mm air bubble 0.5 m above the bottom, at the density of air at about 2 bar.
    let spec = BubbleSpec {
        density: 2.4,
        ..BubbleSpec::new(DVec2::new(0.05, 0.5), 1e-3)
    };
    let mut warnings = Vec::new();
    let mut bubbles = Bubbles::new(volume, &water, &[spec], &mut warnings)?;
    assert!(warnings.is_empty(), "{warnings:?}");

    let (y0, r0) = (spec.position.y, spec.radius);
    let p0 = water.pressure(y0);
    let mut gravity = water.gravity_buoyancy(volume);
    let mut integrator = Integrator::new(1);
    let dt = 1e-4;
    let mut t = 0.0;
    let mut next_print = 0.0;
    let mut worst: f64 = 0.0;
    println!("    t (s)    y (m)  v (m/s)     R (mm)  R_law (mm)  P (kPa)");
    loop {
        let y = bubbles.positions()[0].y;
        let r = bubbles.radii()[0];
        let r_law = r0 * (p0 / water.pressure(y)).sqrt();
        worst = worst.max((r - r_law).abs() / r_law);
        let at_top = y > 9.5;
        if t >= next_print || at_top {
            println!(
                "{t:9.3} {y:8.3} {:8.3} {:10.6} {:11.6} {:8.2}",
                bubbles.velocities()[0].y,
                1e3 * r,
                1e3 * r_law,
                1e-3 * water.pressure(y),
            );
            next_print += 0.25;
        }
        if at_top {
            break;
        }
        // The added mass follows the growing volume.
        integrator.set_added_mass(&[water.fluid_density() * bubbles.volume_of(0)])?;
        integrator.step(&mut bubbles, t, dt, &mut gravity);
        bubbles.grow(&water, dt);
        t += dt;
    }
    println!(
        "radius grew by {:.4} (isothermal law (P0/P)^(1/2) = {:.4}); largest relative \
         difference from the law on the way up {worst:.1e}",
        bubbles.radii()[0] / r0,
        (p0 / water.pressure(bubbles.positions()[0].y)).sqrt(),
    );
    Ok(())
}
