//! Scenes shared by the simulation tests: the three presets' values (as in
//! crates/io/presets/*-fast.toml), with the domain and packing shrinkable.

use crate::scene::*;

/// A scene with the common defaults and no phase.
pub fn empty(name: &str, width: f64, height: f64) -> Scene {
    Scene {
        name: name.into(),
        description: String::new(),
        domain: Domain {
            width,
            height,
            thickness: 1.0,
            x_edges: EdgePair::Wall,
            y_edges: EdgePair::Wall,
            inflow: None,
            outflow: None,
        },
        fluid: Fluid::default(),
        environment: Environment::default(),
        lattice: None,
        ibm: Ibm::default(),
        coupling: Coupling::default(),
        dem: None,
        grain: vec![],
        packing: None,
        bonds: None,
        capillary: Capillary::default(),
        bubble: vec![],
        run: Run {
            end_time: 1.0,
            output_interval: 100,
            snapshot_times: vec![],
            dt: None,
        },
        output: Default::default(),
    }
}

/// A lattice section with spacing `h`, step `dt`, relaxation `tau`, TRT.
pub fn lattice(h: f64, dt: f64, tau: f64) -> LatticeSection {
    LatticeSection {
        spacing: h,
        dt,
        tau,
        collision: Operator::Trt,
        trt_magic: 0.1875,
        tau_minus_max: 10.0,
        mrt_bulk_rate: 1.0,
        gravity_in_fluid: false,
        mach_limit: 0.3,
        streaming: Default::default(),
        storage: Default::default(),
    }
}

/// The sand material of the presets.
pub fn sand_dem() -> Dem {
    Dem {
        density: 2650.0,
        normal_stiffness: 5.0e7,
        tangential_stiffness: 2.0e5,
        friction: 0.5,
        restitution: 0.5,
        global_damping: 0.0,
        safety_factor: 0.1,
        substepping: true,
    }
}

/// A free bubble.
pub fn bubble(x: f64, y: f64, radius: f64) -> BubbleEntry {
    BubbleEntry {
        x,
        y,
        radius,
        density: 100.0,
        drive: DriveKind::None,
        drive_value: 0.0,
        drive_ramp: 0.0,
    }
}

/// `tube-fast` as it was at τ = 0.505 (the preset is now at 0.502; the tests keep the cheaper
/// step): 150 × 300 cells of 0.2 mm, MRT, two bubbles R = 1 mm, Roma 3, 3 passes, the implicit
/// added mass, bubble–wall contact α = 0.1.
/// `scale` < 1 shrinks the domain (cells) and keeps h, Δt, τ and the bubbles' size.
pub fn tube_fast(scale: f64) -> Scene {
    let h = 2.0e-4;
    let (nx, ny) = ((150.0 * scale).round(), (300.0 * scale).round());
    let mut s = empty("tube-fast", nx * h, ny * h);
    s.lattice = Some(LatticeSection {
        collision: Operator::Mrt,
        tau_minus_max: 1.0,
        ..lattice(h, 6.6667e-5, 0.505)
    });
    s.capillary.contact_reduction = 0.1;
    s.bubble = vec![
        bubble(nx * h / 3.0, 0.003, 0.001),
        bubble(2.0 * nx * h / 3.0, 0.003, 0.001),
    ];
    s.run.end_time = 3.17;
    s
}

/// `sand-fast` with the domain shrunk to `cells` × `cells` cells of 0.2 mm and the packing to
/// `count` grains (the paper: 500 cells, 527 grains), one bubble driven up at 0.2 m/s.
pub fn sand_fast(cells: f64, count: u32) -> Scene {
    let h = 2.0e-4;
    let l = cells * h;
    let mut s = empty("sand-fast", l, l);
    s.lattice = Some(lattice(h, 4.0e-5, 0.503));
    s.ibm.hydraulic_radius_factor = 0.65;
    s.dem = Some(sand_dem());
    s.packing = Some(Packing {
        seed: 2023,
        count,
        radius_min: 1.5e-3,
        radius_max: 2.5e-3,
        region: None,
        gap: 0.01,
        settle: Default::default(),
    });
    s.bonds = Some(Bonds {
        gap_tolerance: 0.02,
        tensile_strength: 5.0,
        shear_strength: 2.5,
        normal_stiffness: 5.0e7,
        tangential_stiffness: 2.0e5,
        law: BondLaw::Brittle,
        softening_stiffness: None,
        damping_ratio: 0.0,
    });
    s.bubble = vec![BubbleEntry {
        drive: DriveKind::VerticalVelocity,
        drive_value: 0.2,
        ..bubble(0.5 * l, 0.25 * l, 1.5e-3)
    }];
    s.run.end_time = 0.133;
    s
}

/// `silt-fast` shrunk to `cells_x` × 2 `cells_x` cells of 10 µm and `count` grains (the paper:
/// 100 × 200, 823), τ = 1, κ = 0.65, bonded, the DEM at 0.2 of its critical step, the bubble
/// driven at 5e-3 m/s.
pub fn silt_fast(cells_x: f64, count: u32) -> Scene {
    let h = 1.0e-5;
    let (w, hgt) = (cells_x * h, 2.0 * cells_x * h);
    let mut s = empty("silt-fast", w, hgt);
    s.lattice = Some(lattice(h, 1.6667e-5, 1.0));
    s.ibm.hydraulic_radius_factor = 0.65;
    s.dem = Some(Dem {
        safety_factor: 0.2,
        ..sand_dem()
    });
    s.packing = Some(Packing {
        seed: 7,
        count,
        radius_min: 15e-6,
        radius_max: 25e-6,
        region: None,
        gap: 0.01,
        settle: Default::default(),
    });
    s.bonds = Some(Bonds {
        gap_tolerance: 0.02,
        tensile_strength: 5.0,
        shear_strength: 2.5,
        normal_stiffness: 5.0e6,
        tangential_stiffness: 1.0e5,
        law: BondLaw::Softening,
        softening_stiffness: None,
        damping_ratio: 1.0,
    });
    s.bubble = vec![BubbleEntry {
        drive: DriveKind::VerticalVelocity,
        drive_value: 5e-3,
        ..bubble(0.5 * w, 0.2 * hgt, 8e-5)
    }];
    s.run.end_time = 2.67;
    s
}
