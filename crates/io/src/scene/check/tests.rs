//! The findings of `check` on the presets and on scenes changed one value at a time.

use super::*;
use crate::scene::{self, presets};

/// The Δt a finding's message names ("lower lattice.dt to … s").
fn named_step(f: &Finding) -> f64 {
    f.message
        .split("lower lattice.dt to ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .and_then(|t| t.parse().ok())
        .expect("a step in the message")
}

/// Preset `name` at fluid step `dt`, its viscosity kept (τ − ½ scaled with Δt).
fn at_step(name: &str, dt: f64) -> Scene {
    let p = presets::find(name).unwrap();
    let mut s = scene::parse(p.toml, p.name).unwrap();
    let l = s.lattice.as_mut().unwrap();
    l.tau = 0.5 + (l.tau - 0.5) * dt / l.dt;
    l.dt = dt;
    s
}

fn report(name: &str) -> Report {
    let p = presets::find(name).unwrap();
    check(
        &scene::parse(p.toml, p.name).unwrap(),
        BUILT_IN_THROUGHPUT,
        "built-in",
    )
}

#[test]
fn paper_presets_raise_the_findings_physics_md_lists() {
    let tube = report("tube");
    for code in ["tau-near-half", "light-body", "marker-spacing"] {
        assert!(tube.has(code), "tube lacks {code}: {:#?}", tube.findings);
    }
    let sand = report("sand");
    for code in ["tau-near-half", "marker-spacing", "light-body"] {
        assert!(sand.has(code), "sand lacks {code}: {:#?}", sand.findings);
    }
    let silt = report("silt");
    assert!(
        silt.findings
            .iter()
            .any(|f| f.code == "viscosity-mismatch" && f.severity == Severity::Error)
    );
    assert!(silt.has("grain-underresolved"));
    assert!(silt.has("dem-substeps") || silt.has("dem-unstable"));
    assert!(silt.has_errors());
}

#[test]
fn bonds_stronger_than_the_lattice_fluid_are_found() {
    // silt-fast: 0.01 N over 2 R_min = 30 µm is 333 Pa, against ρ c_s² = 1000 (h/Δt)²/3 =
    // 120 Pa (docs/scenarios.md: its bonded packing lifts as a piston at 5 N, 0.05 N and
    // 0.1 N); sand's 5 N over 3 mm against the fluid's 7.5e8 Pa (sand-fast: 0.09 of it);
    // silt-bed's 1 N, 33 kPa, against 1.2 MPa.
    let fast = report("silt-fast");
    assert!(fast.has("fluid-softer-than-bonds"), "{:#?}", fast.findings);
    let ratio = fast.derived["bond_stress_over_fluid_pressure"]
        .as_f64()
        .unwrap();
    assert!((ratio / (1000.0 / 360.0) - 1.0).abs() < 1e-3, "{ratio}");
    for name in ["silt-bed", "sand", "sand-fast"] {
        let r = report(name);
        assert!(
            !r.has("fluid-softer-than-bonds"),
            "{name}: {:#?}",
            r.findings
        );
    }
}

#[test]
fn tube_derived_numbers_match_physics_md() {
    let r = report("tube");
    let d = &r.derived;
    // docs/model.md §5: ν = 1.0e-6, 2.38 M steps × 45 k cells = 1.1e11 cell updates, 1.57 h markers.
    assert!((d["nu_implied_m2_s"].as_f64().unwrap() / 1e-6 - 1.0).abs() < 1e-3);
    assert!((d["cell_updates"].as_f64().unwrap() / 1.07e11 - 1.0).abs() < 0.01);
    // 20 markers on R = 5 h: 2π·5/20 = π/2 lattice spacings apart.
    let spacing = d["marker_spacing_h"].as_f64().unwrap();
    assert!((spacing - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert!(!r.has_errors(), "{:#?}", r.findings);
}

#[test]
fn silt_needs_about_a_hundred_substeps() {
    // docs/model.md §5: ≈ 120 sub-steps with C = 0.1 and m* = m/2 of the smallest grains.
    let n = report("silt").derived["dem_substeps"].as_u64().unwrap();
    assert!((115..=125).contains(&n), "{n}");
}

#[test]
fn fast_presets_have_no_errors() {
    for name in ["tube-fast", "sand-fast", "silt-fast"] {
        let r = report(name);
        assert!(!r.has_errors(), "{name}: {:#?}", r.findings);
        assert!(!r.has("viscosity-mismatch"), "{name}: {:#?}", r.findings);
    }
}

/// `check` bounds the sub-steps the simulation takes (bubble contacts and bond dashpots
/// included) from above: it assumes grains of the packing's smallest radius, where the
/// drawn packing's smallest grain is a little larger (the step ∝ √m ∝ R; measured:
/// sand-fast 12 and 12, silt-fast 305 and 260, silt 122 and 104).
#[test]
fn dem_substeps_bound_those_of_the_simulation() {
    for name in ["sand-fast", "silt-fast", "silt"] {
        let n = report(name).derived["dem_substeps"].as_u64().unwrap();
        let scene = crate::scene::load(name).unwrap();
        let sim = ebullition_coupling::Simulation::from_scene(&scene).unwrap();
        let m = sim.substeps() as u64;
        assert!(
            n >= m && n as f64 <= 1.25 * m as f64,
            "{name}: check {n}, simulation {m}"
        );
    }
}

/// `pore-sealed` needs two grains that face each other: a lone grain seals no pore, two
/// touching ones do.
#[test]
fn pore_sealed_needs_two_grains_that_face_each_other() {
    let mut scene = crate::scene::load("sand-fast").unwrap();
    scene.packing = None;
    scene.ibm.hydraulic_radius_factor = 1.0;
    let g = crate::scene::Grain::new(0.05, 0.05, 1.5e-3);
    scene.grain = vec![g.clone()];
    assert!(!check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("pore-sealed"));
    scene
        .grain
        .push(crate::scene::Grain::new(0.05 + 3.0e-3, 0.05, 1.5e-3));
    assert!(check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("pore-sealed"));
    scene.grain[1].x = 0.06;
    assert!(
        !check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("pore-sealed"),
        "far apart"
    );
}

/// Markers far denser than the perimeter's cells are found (a spacing typed in metres
/// is refused outright; 0.2 h passes validation and is found here).
#[test]
fn markers_denser_than_the_kernel_uses_are_found() {
    let mut scene = crate::scene::load("tube-fast").unwrap();
    assert!(!check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("marker-spacing"));
    scene.ibm.marker_spacing = 0.2;
    assert!(check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("marker-spacing"));
}

/// On partially saturated cells the coupling and the resolution per grain are reported, a
/// grain under 4 cells per diameter is found, and the throat is judged against 2 cells.
#[test]
fn psm_grains_report_their_coupling_and_resolution() {
    let p = presets::find("sand-fast").unwrap();
    let mut scene = scene::parse(p.toml, p.name).unwrap();
    scene.coupling.grains = GrainCoupling::Psm;
    scene.ibm.hydraulic_radius_factor = 0.85;
    let r = check(&scene, BUILT_IN_THROUGHPUT, "built-in");
    assert_eq!(r.derived["grain_coupling"], "psm");
    // The smallest grain, 1.5 mm at κ = 0.85 on 0.2 mm cells: 12.75 cells.
    let cells = r.derived["grain_cells_per_diameter"].as_f64().unwrap();
    assert!((cells - 12.75).abs() < 1e-9, "{cells}");
    assert!(!r.has("grain-underresolved") && !r.has("pore-sealed"));
    // 2.25 cells of throat on the immersed boundary's rule (Roma 3: 5 cells) is sealed.
    scene.coupling.grains = GrainCoupling::Ibm;
    assert!(check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("pore-sealed"));
    // κ = 0.95 leaves 0.75 cells: sealed on psm too.
    scene.coupling.grains = GrainCoupling::Psm;
    scene.ibm.hydraulic_radius_factor = 0.95;
    assert!(check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("pore-sealed"));
    // Cells of 0.8 mm: 3.2 cells per diameter.
    let l = scene.lattice.as_mut().unwrap();
    l.spacing *= 4.0;
    l.dt *= 16.0;
    scene.ibm.hydraulic_radius_factor = 0.85;
    let r = check(&scene, BUILT_IN_THROUGHPUT, "built-in");
    assert!(r.has("grain-underresolved"), "{:#?}", r.findings);
}

#[test]
fn a_flow_pair_and_fixed_grains_get_their_own_findings() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../docs/scenes/benchmarks/cylinder-channel.toml");
    let mut scene = crate::scene::read(&path).unwrap();
    let r = check(&scene, BUILT_IN_THROUGHPUT, "built-in");
    // A single fixed cylinder meets nothing and sub-cycles nothing; the inflow sets Mach.
    assert!(r.findings.is_empty(), "{:#?}", r.findings);
    assert_eq!(r.derived["dem_substeps"], serde_json::Value::Null);
    let mach = r.derived["mach"].as_f64().unwrap();
    assert!(
        (mach - 0.3 * 8.3333e-4 / 5e-3 * 3f64.sqrt()).abs() < 1e-9,
        "{mach}"
    );
    // Gravity on the lattice fluid against the outflow's uniform pressure.
    scene.environment.gravity = 9.81;
    scene.lattice.as_mut().unwrap().gravity_in_fluid = true;
    assert!(check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("outflow-not-hydrostatic"));
    // A grain that moves can meet the walls and the cylinder.
    scene.environment.gravity = 0.0;
    scene.grain[0].fixed = false;
    assert!(check(&scene, BUILT_IN_THROUGHPUT, "built-in").has("odd-rates-loose"));
}

#[test]
fn capillary_is_negligible_in_sand() {
    assert!(report("sand").has("capillary-negligible"));
}

/// A bed of quartz settling in water, no bubble: `check` takes Mach at the grains' settling
/// speed, √(π R g (ρ_s/ρ_f − 1)/C_D) with C_D = 1, where it used to see no motion at all.
fn settling_bed(dt: f64) -> Scene {
    let (h, nu) = (2e-4, 1e-6);
    let tau = 0.5 + 3.0 * nu * dt / (h * h);
    let mut s = Scene::new(
        "bed",
        scene::Domain::new(0.02, 0.02),
        scene::Run::new(1000.0 * dt),
    )
    .with_lattice(scene::LatticeSection::new(h, dt, tau))
    .with_dem(scene::Dem::new(5e7, 2e5));
    s.packing = Some(scene::Packing {
        seed: 1,
        count: 40,
        radius_min: 5e-4,
        radius_max: 1e-3,
        region: Some([0.0, 0.0, 0.02, 0.01]),
        gap: 0.01,
        settle: Default::default(),
    });
    s
}

#[test]
fn settling_grains_set_the_mach_number() {
    let dt = 2.6667e-5;
    let r = check(&settling_bed(dt), BUILT_IN_THROUGHPUT, "built-in");
    let u = (PI * 1e-3 * 9.81 * (2650.0 / 1000.0 - 1.0)).sqrt(); // 0.2256 m/s
    let settle = r.derived["settling_speed_m_s"].as_f64().unwrap();
    assert!((settle - u).abs() < 1e-12 * u, "{settle} against {u}");
    assert_eq!(r.derived["velocity_scale_m_s"].as_f64(), Some(0.0));
    let mach = r.derived["mach"].as_f64().unwrap();
    let expected = u * dt / 2e-4 * 3f64.sqrt();
    assert!(
        (mach - expected).abs() < 1e-12 * expected,
        "{mach} against {expected}"
    );
    assert!(!r.has("mach-high"), "Mach {mach}: {:#?}", r.findings);

    // Five times the step: Mach 0.26, a warning that names the settling and the step to take.
    let slow = check(&settling_bed(5.0 * dt), BUILT_IN_THROUGHPUT, "built-in");
    let f = slow
        .findings
        .iter()
        .find(|f| f.code == "mach-high")
        .expect("mach-high");
    assert!(f.message.contains("settling speed"), "{}", f.message);
    let suggested: f64 = f
        .message
        .split("Δt below ")
        .nth(1)
        .unwrap()
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let at = check(&settling_bed(suggested), BUILT_IN_THROUGHPUT, "built-in");
    let m = at.derived["mach"].as_f64().unwrap();
    assert!(
        (m - 0.1).abs() < 1e-3,
        "Δt = {suggested:e} s gives Mach {m}"
    );

    // Fixed grains do not settle.
    let mut fixed = settling_bed(5.0 * dt);
    fixed.packing = None;
    fixed.grain.push(scene::Grain {
        fixed: true,
        ..scene::Grain::new(0.01, 0.01, 1e-3)
    });
    let r = check(&fixed, BUILT_IN_THROUGHPUT, "built-in");
    assert!(r.derived["settling_speed_m_s"].is_null() && r.derived["mach"].as_f64() == Some(0.0));
}

#[test]
fn contact_periods_count_the_added_mass_and_name_a_step_that_resolves_them() {
    // sand-fast: two of the smallest quartz grains (R = 1.5 mm, b = 1 m) on a 5e7 N/m
    // contact, each with its added mass ρ_f π R² b: m* = (2650 + 1000) π R² b / 2.
    let r = report("sand-fast");
    let m_star = 0.5 * (2650.0 + 1000.0) * PI * 1.5e-3 * 1.5e-3;
    let period = std::f64::consts::TAU * (m_star / 5.0e7).sqrt();
    let steps = r.derived["fluid_steps_per_contact_period"]
        .as_f64()
        .unwrap();
    assert!(
        (steps - period / 2.6667e-5).abs() < 1e-9 * steps,
        "{steps} against {}",
        period / 2.6667e-5
    );
    let f = r
        .findings
        .iter()
        .find(|f| f.code == "contact-period-unresolved")
        .expect("contact-period-unresolved");
    assert_eq!(f.severity, Severity::Warning);
    // The step it names resolves the period, and the paper's own sand (Δt/200) is resolved.
    let dt = named_step(f);
    assert!(period / dt >= CONTACT_PERIOD_STEPS * (1.0 - 1e-3), "{dt}");
    let resolved = check(&at_step("sand-fast", dt), BUILT_IN_THROUGHPUT, "built-in");
    assert!(
        !resolved.has("contact-period-unresolved"),
        "{:#?}",
        resolved.findings
    );
    assert!(!report("sand").has("contact-period-unresolved"));
    // Without moving grains there is no period: null, as every derived key is when absent.
    assert!(report("tube").derived["fluid_steps_per_contact_period"].is_null());
}

#[test]
fn a_fluid_softer_than_the_skeleton_is_found_and_the_named_step_passes() {
    // sand-fast: 527 grains of 1.5–2.5 mm in 0.1 × 0.1 m, φ = 527 π (a² + ab + b²)/3 over the
    // area less the bubble; k_n = 5e7 N/m over b = 1 m; ρ c_s² = 1000 (h/Δt)²/3.
    let r = report("sand-fast");
    let (a, b) = (1.5e-3f64, 2.5e-3f64);
    let solid = 527.0 * PI * (a * a + a * b + b * b) / 3.0;
    let phi = solid / (0.1 * 0.1 - PI * 1.5e-3 * 1.5e-3);
    let modulus = 4.0 * phi * 5.0e7 / (2.0 * PI);
    let fluid = 1000.0 * (2.0e-4f64 / 2.6667e-5).powi(2) / 3.0;
    let skempton = 1.0 / (1.0 + (1.0 - phi) * modulus / fluid);
    let got = r.derived["skempton_b"].as_f64().unwrap();
    assert!(
        (got / skempton - 1.0).abs() < 1e-9,
        "{got} against {skempton}"
    );
    assert!((r.derived["skeleton_modulus_pa"].as_f64().unwrap() / modulus - 1.0).abs() < 1e-9);
    let f = r
        .findings
        .iter()
        .find(|f| f.code == "fluid-softer-than-skeleton")
        .expect("fluid-softer-than-skeleton");
    assert_eq!(f.severity, Severity::Warning);
    // The step it names reaches the limit (and no further than round-off).
    let dt = named_step(f);
    let passed = check(
        &at_step("sand-fast", dt * (1.0 - 1e-3)),
        BUILT_IN_THROUGHPUT,
        "built-in",
    );
    assert!(
        !passed.has("fluid-softer-than-skeleton"),
        "{:#?}",
        passed.findings
    );
    let b_passed = passed.derived["skempton_b"].as_f64().unwrap();
    assert!(
        (SKEMPTON_B_LIMIT..SKEMPTON_B_LIMIT + 1e-2).contains(&b_passed),
        "{b_passed}"
    );
    // The paper's sand (Δt/200) passes; water would give B ≈ 1; a scene without a packing has
    // no skeleton.
    let sand = report("sand");
    assert!(
        !sand.has("fluid-softer-than-skeleton"),
        "{:#?}",
        sand.findings
    );
    assert!(sand.derived["skempton_b_water"].as_f64().unwrap() > 0.99);
    assert!(report("tube").derived.get("skempton_b").is_none());
}

/// The stability map's limits: BGK and TRT with moving bodies below its τ − ½ warn and the τ the
/// finding names passes; MRT does not warn; light grains on the immersed boundary warn.
#[test]
fn the_stability_maps_limits_are_found() {
    let silt = report("silt");
    let f = silt
        .findings
        .iter()
        .find(|f| f.code == "collision-unstable")
        .expect("silt (TRT at τ − ½ = 1e-5) warns");
    assert_eq!(f.severity, Severity::Warning);
    assert!(
        f.message.contains(&format!("τ − ½ ≥ {TAU_HALF_HELD:e}")),
        "{}",
        f.message
    );
    let p = presets::find("silt").unwrap();
    let mut s = scene::parse(p.toml, p.name).unwrap();
    s.lattice.as_mut().unwrap().tau = 0.5 + TAU_HALF_HELD;
    let raised = check(&s, BUILT_IN_THROUGHPUT, "built-in");
    assert!(!raised.has("collision-unstable"), "{:#?}", raised.findings);
    s.lattice.as_mut().unwrap().tau = 0.5 + 0.999 * TAU_HALF_HELD;
    assert!(check(&s, BUILT_IN_THROUGHPUT, "built-in").has("collision-unstable"));
    // The same silt on MRT does not warn; the presets on MRT, or on TRT at τ = 1, do not.
    s.lattice.as_mut().unwrap().collision = crate::scene::Operator::Mrt;
    assert!(!check(&s, BUILT_IN_THROUGHPUT, "built-in").has("collision-unstable"));
    for name in [
        "tube",
        "sand",
        "tube-fast",
        "sand-fast",
        "silt-fast",
        "silt-bed",
    ] {
        assert!(!report(name).has("collision-unstable"), "{name}");
    }
    // Grains on the immersed boundary at the fluid's density warn; quartz does not; on
    // partially saturated cells the rule does not apply (the build refuses them).
    let light = |name: &str, rho: f64| {
        let p = presets::find(name).unwrap();
        let mut s = scene::parse(p.toml, p.name).unwrap();
        s.dem.as_mut().unwrap().density = rho;
        check(&s, BUILT_IN_THROUGHPUT, "built-in")
            .findings
            .iter()
            .any(|f| f.code == "light-body" && f.message.contains("grain"))
    };
    assert!(light("sand-fast", 1000.0));
    assert!(!light("sand-fast", 2650.0));
    assert!(!light("sand-psm", 1000.0));
}

/// Every warning and error `check` raises on a preset is named, with its reason, on a
/// `# check:` line of the preset's file: a preset that does not pass a rule says why.
#[test]
fn every_presets_findings_are_explained_in_its_file() {
    for p in presets::PRESETS {
        let r = report(p.name);
        let explained: Vec<&str> = p
            .toml
            .lines()
            .filter_map(|l| l.trim_start().strip_prefix("# check:"))
            .collect();
        for f in r
            .findings
            .iter()
            .filter(|f| f.severity >= Severity::Warning)
        {
            assert!(
                explained.iter().any(|l| l
                    .split(|c: char| !(c.is_ascii_alphanumeric() || c == '-'))
                    .any(|w| w == f.code)),
                "{}: `{}` is not explained on a `# check:` line",
                p.name,
                f.code
            );
        }
    }
}

/// A channel past a fixed grain on BGK below the map's τ − ½ does not get `collision-unstable`
/// (the map measured bodies that move); the same grain free does.
#[test]
fn the_collision_rule_needs_moving_bodies() {
    let channel = |fixed: bool| {
        let text = format!(
            r#"
name = "channel"
[domain]
width = 0.01
height = 0.004
thickness = 1.0
x_edges = "flow"
[domain.inflow]
speed = 0.05
[fluid]
viscosity = 1.0e-6
[lattice]
spacing = 1.0e-4
dt = 3.3333333e-5
tau = 0.51
collision = "bgk"
[dem]
normal_stiffness = 1.0e4
tangential_stiffness = 2.5e3
[[grain]]
x = 0.003
y = 0.002
radius = 5.0e-4
fixed = {fixed}
[run]
end_time = 0.01
"#
        );
        check(
            &scene::parse(&text, "channel").unwrap(),
            BUILT_IN_THROUGHPUT,
            "built-in",
        )
    };
    let r = channel(true);
    assert!(!r.has("collision-unstable"), "{:#?}", r.findings);
    assert!(channel(false).has("collision-unstable"));
}
