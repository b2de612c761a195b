//! `ebullition study`: a tiny study on a shrunk tube (one bubble, 20 × 40 cells, a few hundred
//! steps in all) writes a CSV, a Markdown table, JSON and a PNG that parse; its Pareto front is
//! non-dominated and complete; a setting that diverges is reported as diverged, with its step.

use ebullition_io::scene::{self, Scene};
use ebullition_validation::study::{self, Axis, Plan, Samples, Setting, report};
use std::path::Path;

/// A shrunk tube: 8 × 16 mm of water, h = 0.4 mm, one light bubble of R = 1 mm.
const SMALL_TUBE: &str = r#"
name = "small-tube"
description = "a shrunk tube for the study test"

[domain]
width = 0.008
height = 0.016
thickness = 1.0
x_edges = "wall"
y_edges = "wall"

[fluid]
density = 1000.0
viscosity = 1.0e-6

[lattice]
spacing = 4.0e-4
dt = 5.3333e-4     # (τ − ½) h²/(3ν) at τ = 0.51
tau = 0.51
collision = "mrt"
tau_minus_max = 1.0

[ibm]
kernel = "roma3"
passes = 3
marker_spacing = 1.0
implicit_added_mass = true

[[bubble]]
x = 0.004
y = 0.003
radius = 0.001
density = 100.0

[run]
end_time = 0.016
output_interval = 10
"#;

fn setting(label: &str, axis: Axis, scene: Scene) -> Setting {
    Setting {
        label: label.into(),
        axis,
        scene,
    }
}

/// A plan over `window` (s) sampled at its thirds: the base, the base at 2h and at h/2 (the
/// reference; with the base, the three levels of the Richardson estimate), labelled `levels`,
/// then `more` settings.
fn three_level_plan(
    name: &str,
    base: &Scene,
    window: f64,
    levels: [&str; 2],
    more: Vec<Setting>,
) -> Plan {
    let h = base.lattice.as_ref().unwrap().spacing;
    let mut settings = vec![
        setting("base", Axis::Base, base.clone()),
        setting(levels[0], Axis::Spacing, study::with_spacing(base, 2.0 * h)),
        setting(levels[1], Axis::Spacing, study::with_spacing(base, 0.5 * h)),
    ];
    settings.extend(more);
    Plan {
        scene_name: name.into(),
        description: "test plan".into(),
        window,
        times: vec![window / 3.0, 2.0 * window / 3.0, window],
        settings,
        reference: 2,
        levels: Some([1, 0, 2]),
    }
}

fn small_plan() -> Plan {
    let base = scene::parse(SMALL_TUBE, "small-tube").expect("the test scene parses");
    // The divergence guard at Mach 1e-6: the rising bubble trips it within its first steps.
    // (Δt 40 times too large, the earlier form, is now refused at the build: its bubble would
    // need more than 10 000 contact sub-steps per step.)
    let mut unstable = base.clone();
    unstable.lattice.as_mut().unwrap().mach_limit = 1e-6;
    let more = vec![
        setting("tau=0.52", Axis::Tau, study::with_tau(&base, 0.52)),
        setting("guard 1e-6", Axis::Tau, unstable),
    ];
    three_level_plan("small-tube", &base, 0.016, ["h=0.8mm", "h=0.2mm"], more)
}

/// The CSV's rows as maps from column to field.
fn read_csv(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let text = std::fs::read_to_string(path).expect("study.csv exists");
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    assert_eq!(header.join(","), report::CSV_HEADER);
    lines
        .map(|l| {
            let fields: Vec<&str> = l.split(',').collect();
            assert_eq!(fields.len(), header.len(), "row `{l}`");
            header
                .iter()
                .cloned()
                .zip(fields.into_iter().map(String::from))
                .collect()
        })
        .collect()
}

#[test]
fn a_tiny_study_writes_its_table_and_plot() {
    let plan = small_plan();
    let result = study::run_plan(&plan, &());
    let dir = std::env::temp_dir().join(format!("ebullition-study-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    report::write_all(&dir, &result).expect("the study's files are written");

    // CSV: one row per setting, in plan order.
    let rows = read_csv(&dir.join("study.csv"));
    assert_eq!(rows.len(), plan.settings.len());
    for (row, s) in rows.iter().zip(&plan.settings) {
        assert_eq!(row["setting"], s.label);
    }
    let reference = &rows[plan.reference];
    assert_eq!(reference["status"], "ok", "the reference finishes");
    assert_eq!(reference["reference"], "true");
    assert_eq!(reference["error_pct"].parse::<f64>().unwrap(), 0.0);

    // The diverged setting: status, error and step.
    let diverged = &rows[4];
    assert_eq!(diverged["status"], "diverged");
    assert_eq!(diverged["error_pct"], "diverged");
    let step: u64 = diverged["diverged_step"].parse().expect("a step number");
    assert!((1..40).contains(&step), "diverged at step {step}");
    assert_eq!(diverged["pareto"], "false");

    // The finished settings have errors, all finite and non-negative; the base is not exact.
    let finished: Vec<(f64, f64, bool)> = rows
        .iter()
        .filter(|r| r["status"] == "ok" && r["reference"] == "false")
        .map(|r| {
            let e: f64 = r["error_pct"].parse().unwrap();
            assert!(e.is_finite() && e >= 0.0);
            (r["wall_s"].parse().unwrap(), e, r["pareto"] == "true")
        })
        .collect();
    assert!(finished.len() >= 2, "base and the coarse level finish");
    assert!(finished.iter().any(|&(_, e, _)| e > 0.0));

    // The front: no point on it is dominated, every point off it is.
    let dominated = |&(c, e, _): &(f64, f64, bool)| {
        finished
            .iter()
            .any(|&(c2, e2, _)| c2 <= c && e2 <= e && (c2 < c || e2 < e))
    };
    assert!(finished.iter().any(|p| p.2), "a front exists");
    for p in &finished {
        assert_eq!(p.2, !dominated(p), "point {p:?}");
    }

    // Richardson estimate of the reference's own error from the three levels.
    let re = result.reference_error.expect("the three h levels finish");
    // The fluid's density swing is sampled: that of a weakly compressible run (under 5 %), not 0.
    let swing = json_swing(&result);
    assert!(swing > 0.0 && swing < 0.05, "{swing}");
    assert!(re.errors.max().is_finite() && re.quantities > 0);

    // Markdown: the header and one table row per setting.
    let md = std::fs::read_to_string(dir.join("study.md")).expect("study.md exists");
    let table: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
    assert!(!result.observables.is_empty());
    assert_eq!(
        table.len(),
        plan.settings.len() + 2 + result.observables.len() + 2
    );
    assert!(table.iter().any(|l| l.contains("diverged (step")));

    // JSON parses, and the PNG decodes at the plot's size.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("study.json")).unwrap())
            .expect("study.json parses");
    assert_eq!(json["rows"].as_array().unwrap().len(), plan.settings.len());
    assert_eq!(json["rows"][4]["outcome"]["status"], "diverged");
    // Each observable: its three levels (2h, h, h/2 = the reference) and the grid convergence
    // of them, with the keys an interface promises even where they are null.
    let rise = &json["observables"][0];
    assert_eq!(rise["name"], "bubble 0 rise velocity");
    let levels: Vec<f64> = rise["levels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let rise_of = |row: usize| json["rows"][row]["outcome"]["samples"]["rise_velocity"][0].as_f64();
    assert_eq!(
        levels.iter().map(|&v| Some(v)).collect::<Vec<_>>(),
        vec![rise_of(1), rise_of(0), rise_of(2)]
    );
    for o in json["observables"].as_array().unwrap() {
        for key in [
            "observed_order",
            "extrapolated",
            "error_bar",
            "convergence",
            "value",
        ] {
            assert!(o.get(key).is_some(), "{key} in {o}");
        }
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(dir.join("study.png")).unwrap(),
    ));
    let mut reader = decoder.read_info().expect("study.png is a PNG");
    let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut pixels).expect("study.png decodes");
    assert_eq!(
        (info.width as usize, info.height as usize),
        (study::plot::WIDTH, study::plot::HEIGHT)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_tube_plans_vary_one_setting_around_the_fast_preset() {
    for quick in [true, false] {
        let plan = study::plan_for("tube", quick).expect("the tube study plans");
        let base = &plan.settings[0];
        assert_eq!(base.axis, Axis::Base);
        let h = base.scene.lattice.as_ref().unwrap().spacing;
        let reference = &plan.settings[plan.reference].scene;
        let l = reference.lattice.as_ref().unwrap();
        approx::assert_abs_diff_eq!(l.spacing, 0.5 * h, epsilon = 1e-15);
        // Δt from τ at fixed ν: (τ − ½) h²/(3ν).
        let dt = (l.tau - 0.5) * l.spacing * l.spacing / (3.0 * reference.fluid.viscosity);
        approx::assert_relative_eq!(l.dt, dt, max_relative = 1e-12, epsilon = 0.0);
        assert!(plan.settings.iter().any(|s| s.axis == Axis::Paper));
        let labels: Vec<&str> = plan.settings.iter().map(|s| s.label.as_str()).collect();
        assert!(labels.iter().all(|l| !l.contains(',')), "{labels:?}");
        // τ at one Λ: the base's τ among them, τ⁻ = ½ + Λ/(τ − ½) never above its cap and at
        // it for the smallest τ.
        let fixed: Vec<_> = plan
            .settings
            .iter()
            .filter(|s| s.axis == Axis::TauLambda)
            .map(|s| s.scene.lattice.clone().unwrap())
            .collect();
        assert!(fixed.len() >= 3, "{labels:?}");
        assert!(fixed.iter().any(|l| l.tau == study::TUBE_BASE_TAU));
        let lambda = fixed[0].trt_magic;
        for l in &fixed {
            assert_eq!(l.trt_magic, lambda);
            let tau_minus = 0.5 + lambda / (l.tau - 0.5);
            assert!(tau_minus <= l.tau_minus_max * (1.0 + 1e-12), "{tau_minus}");
        }
        approx::assert_relative_eq!(
            0.5 + lambda / (fixed[0].tau - 0.5),
            fixed[0].tau_minus_max,
            max_relative = 1e-12
        );
        if !quick {
            for want in [
                "tau=0.5001",
                "h=0.4mm",
                "markers=20",
                "ibm=cg 1e-6",
                "collision=bgk",
            ] {
                assert!(labels.contains(&want), "{want} in {labels:?}");
            }
        }
    }
    // A scene with a packing runs its base point at SEEDS seeds, the base's and the next ones;
    // the tube has no packing and no seed settings.
    let sand = study::plan_for("sand", true).expect("the sand study plans");
    let base_seed = sand.settings[0].scene.packing.as_ref().unwrap().seed;
    let seeds: Vec<u64> = sand
        .settings
        .iter()
        .filter(|s| s.axis == Axis::Seed)
        .map(|s| s.scene.packing.as_ref().unwrap().seed)
        .collect();
    assert_eq!(
        seeds,
        (1..study::SEEDS).map(|k| base_seed + k).collect::<Vec<_>>()
    );
    for s in sand.settings.iter().filter(|s| s.axis == Axis::Seed) {
        let mut same = s.scene.clone();
        same.packing.as_mut().unwrap().seed = base_seed;
        assert_eq!(format!("{same:?}"), format!("{:?}", sand.settings[0].scene));
    }
    let tube = study::plan_for("tube", true).unwrap();
    assert!(tube.settings.iter().all(|s| s.axis != Axis::Seed));
    // The other paper scenes plan too; silt-fast (τ = 1) takes τ on both sides of its own and
    // none below 0.505 (0.5001 would be 1.5 million steps); a scene without bubbles is refused.
    assert!(study::plan_for("sand-fast", true).is_ok());
    let silt = study::plan_for("silt", false).expect("the silt study plans");
    let labels: Vec<&str> = silt.settings.iter().map(|s| s.label.as_str()).collect();
    for want in ["tau=0.505", "tau=0.6", "tau=1.5", "paper"] {
        assert!(labels.contains(&want), "{want} in {labels:?}");
    }
    assert!(!labels.contains(&"tau=0.5001"), "{labels:?}");
    assert!(study::plan_for("no-such-scene", true).is_err());
}

#[test]
fn richardson_recovers_a_second_order_limit() {
    // q(h) = 1 + h²: levels at h = 0.4, 0.2, 0.1.
    let q = |h: f64| 1.0 + h * h;
    let (x, p) = study::richardson(q(0.4), q(0.2), q(0.1));
    approx::assert_abs_diff_eq!(x, 1.0, epsilon = 1e-12);
    approx::assert_abs_diff_eq!(p.unwrap(), 2.0, epsilon = 1e-9);
    // Not converging monotonically: order 1 assumed, no observed order.
    let (_, p) = study::richardson(1.0, 2.0, 1.5);
    assert!(p.is_none());
    // The front of three points, one dominated.
    let front = study::pareto_front(&[Some((1.0, 5.0)), Some((2.0, 6.0)), Some((3.0, 1.0)), None]);
    assert_eq!(front, vec![0, 2]);
}

/// Samples of one driven bubble and two grains at one time (`Samples` fields in the module
/// documentation's notation).
fn body_samples(x: f64, f: (f64, f64), grains: [[f64; 2]; 2], phi: f64, broken: f64) -> Samples {
    Samples {
        height: vec![vec![0.1]],
        radius: vec![vec![0.01]],
        height0: vec![0.0],
        radius0: vec![0.01],
        rise_velocity: vec![0.2],
        driven: vec![true],
        x: vec![vec![x]],
        x0: vec![0.5],
        force_mean: vec![f.0],
        force_rms: vec![f.1],
        grains0: vec![[0.0, 0.0], [1.0, 0.0]],
        grains: vec![grains.to_vec()],
        grain_rms_displacement: vec![0.1],
        solid_fraction0: 0.5,
        solid_fraction: vec![phi],
        bonds0: 10,
        broken_bonds: vec![broken],
        lid_arrival_s: vec![None],
        max_density_deviation: 0.01,
    }
}

/// The observables of a setting name the lid arrival where the bubble arrived, and the fluid's
/// largest density deviation.
#[test]
fn the_observables_include_the_lid_arrival_and_the_density_swing() {
    let mut s = body_samples(0.5, (-1.0, 2.0), [[0.0, 0.1], [1.0, 0.1]], 0.45, 4.0);
    let find = |s: &Samples, name: &str| {
        study::observables::scalars(s, &[0.1])
            .into_iter()
            .find(|(n, ..)| n == name)
            .map(|(.., v)| v)
    };
    assert_eq!(find(&s, "bubble 0 lid arrival"), None);
    assert_eq!(find(&s, "largest |Δρ/ρ| of the fluid"), Some(0.01));
    s.lid_arrival_s = vec![Some(0.39)];
    assert_eq!(find(&s, "bubble 0 lid arrival"), Some(0.39));
}

#[test]
fn the_body_measures_are_as_defined() {
    let r = body_samples(0.501, (-1.0, 2.0), [[0.0, 0.1], [1.0, 0.1]], 0.45, 4.0);
    let s = body_samples(0.5025, (-1.5, 2.2), [[0.0, 0.13], [1.0, 0.07]], 0.46, 5.0);
    let e = study::errors(&s, &r);
    let close = |a: Option<f64>, b: f64| a.is_some_and(|a| (a - b).abs() < 1e-12);
    // x: 1.5 mm off, over the larger of the reference's 1 mm shift and R = 10 mm.
    assert!(close(e.x_position, 0.15), "{e:?}");
    // Force: the mean is 0.5 N off, the RMS 0.2 N, over the reference's RMS of 2 N.
    assert!(close(e.force, 0.25), "{e:?}");
    // Grains: 30 mm RMS off the reference's grains, which moved 100 mm RMS.
    assert!(close(e.displacement, 0.3), "{e:?}");
    // Band: 0.01 off, over the reference's change of 0.05.
    assert!(close(e.solid_fraction, 0.2), "{e:?}");
    // Bonds: 5 broken against 4.
    assert!(close(e.bonds, 0.25), "{e:?}");
    approx::assert_abs_diff_eq!(e.max(), 0.3, epsilon = 1e-12);
    assert_eq!(e.bubble(), 0.0);
    // A band that hardly changes is measured against the floor, not its change.
    let r2 = body_samples(0.501, (-1.0, 2.0), [[0.0, 0.1], [1.0, 0.1]], 0.499, 4.0);
    let s2 = body_samples(0.501, (-1.0, 2.0), [[0.0, 0.1], [1.0, 0.1]], 0.498, 4.0);
    let e2 = study::errors(&s2, &r2);
    assert!(close(
        e2.solid_fraction,
        0.001 / study::SOLID_FRACTION_FLOOR
    ));
    assert!(close(e2.displacement, 0.0));
    // Other grains: no grain measures. A free bubble: no bubble measures.
    let mut other = s.clone();
    other.grains0[1][0] += 1e-6;
    let e3 = study::errors(&other, &r);
    assert_eq!((e3.displacement, e3.solid_fraction), (None, None));
    assert!(e3.bonds.is_some());
    let mut free = s.clone();
    free.driven = vec![false];
    let e4 = study::errors(&free, &r);
    assert_eq!((e4.x_position, e4.force), (None, None));
}

#[test]
fn the_grain_field_extrapolates_with_its_observed_order() {
    // Grain g at h: x*_g + c_g h² (second order), at h = 0.4, 0.2, 0.1; x*_g = x_g(0) + 1.
    let level = |h: f64| {
        let g = |x0: f64, c: f64| [x0, 1.0 + c * h * h];
        let mut s = body_samples(0.5, (-1.0, 2.0), [g(0.0, 1.0), g(1.0, -2.0)], 0.45, 4.0);
        s.driven = vec![false];
        s.bonds0 = 0;
        s.broken_bonds.clear();
        s.solid_fraction.clear();
        s
    };
    let (c, m, f) = (level(0.4), level(0.2), level(0.1));
    let re = study::reference_error(Some(&c), &m, &f);
    let (lo, hi) = re.observed_order.expect("the field converges");
    assert!(
        (lo - 2.0).abs() < 1e-9 && (hi - 2.0).abs() < 1e-9,
        "{lo}–{hi}"
    );
    // The fine level is off the limit by (0.01, 0.02) against a displacement of 1.
    let want = ((0.01f64.powi(2) + 0.02f64.powi(2)) / 2.0).sqrt() / 1.0;
    let got = re.errors.displacement.expect("a grain field");
    assert!((got - want).abs() < 1e-9, "{got} against {want}");
}

/// A shrunk sand box: 8 × 8 mm, h = 0.25 mm, a bubble R = 1 mm driven up at 0.02 m/s through
/// a seeded packing of 8 grains (R 0.8–1.0 mm) with bonds.
const SMALL_SAND: &str = r#"
name = "small-sand"
description = "a shrunk sand box for the study test"

[domain]
width = 0.008
height = 0.008
thickness = 1.0
x_edges = "wall"
y_edges = "wall"

[fluid]
density = 1000.0
viscosity = 1.0e-6

[environment]
gravity = 9.81
surface_pressure = 1.0e7

[lattice]
spacing = 2.5e-4
dt = 1.0417e-4     # (τ − ½) h²/(3ν) at τ = 0.505
tau = 0.505
collision = "mrt"
tau_minus_max = 1.0

[ibm]
kernel = "roma3"
passes = 3
marker_spacing = 1.0
hydraulic_radius_factor = 0.65
virtual_mass = 1.0
implicit_added_mass = true

[dem]
density = 2650.0
normal_stiffness = 5.0e7
tangential_stiffness = 2.0e5
friction = 0.5
restitution = 0.5
safety_factor = 0.1
substepping = true

[packing]
seed = 7
count = 8
radius_min = 8.0e-4
radius_max = 1.0e-3
gap = 0.01

[bonds]
gap_tolerance = 0.02
tensile_strength = 5.0
shear_strength = 2.5
normal_stiffness = 5.0e7
tangential_stiffness = 2.0e5
law = "brittle"

[[bubble]]
x = 0.004
y = 0.002
radius = 1.0e-3
density = 100.0
drive = "vertical-velocity"
drive_value = 0.02

[run]
end_time = 0.002
output_interval = 10
"#;

#[test]
fn a_sand_box_has_the_same_grains_at_every_spacing_and_measures_them() {
    let base = scene::parse(SMALL_SAND, "small-sand").expect("the test scene parses");
    let plan = three_level_plan(
        "small-sand",
        &base,
        2.0e-3,
        ["h=0.5mm", "h=0.125mm"],
        vec![],
    );
    let result = study::run_plan(&plan, &());
    let samples: Vec<&Samples> = result
        .rows
        .iter()
        .map(|r| match &r.outcome {
            study::Outcome::Ok { samples } => &**samples,
            other => panic!("{}: {other:?}", r.label),
        })
        .collect();
    // The packing is generated in metres: the same 8 grains at every h.
    assert_eq!(samples[0].grains0.len(), 8);
    assert!(study::same_packing(samples[0], samples[1]));
    assert!(study::same_packing(samples[0], samples[2]));
    assert!(samples[0].bonds0 > 0, "the packing is bonded");
    // The grains fall and the bubble is driven: every body measure exists, finite, ≥ 0.
    for s in &samples {
        assert!(s.grain_rms_displacement.iter().all(|&d| d > 0.0));
    }
    let e = result.rows[0].errors.expect("the base has errors");
    for v in [
        e.x_position,
        e.force,
        e.displacement,
        e.solid_fraction,
        e.bonds,
    ] {
        let v = v.expect("measured");
        assert!(v.is_finite() && v >= 0.0, "{e:?}");
    }
    assert!(e.displacement.unwrap() > 0.0, "h moves the grains: {e:?}");
    assert!(e.bubble() < 1e-6, "the drive prescribes the height: {e:?}");
    let re = result.reference_error.expect("the three levels finish");
    assert!(re.errors.displacement.is_some());
    // The grain table and the new CSV columns.
    let md = report::markdown(&result);
    assert!(md.contains("| grains (%) |"), "{md}");
    let csv = report::csv(&result);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let at = |name: &str| row[header.iter().position(|&h| h == name).unwrap()];
    assert!(at("displacement_error_pct").parse::<f64>().unwrap() > 0.0);
    assert_eq!(
        at("broken_bonds").parse::<f64>().unwrap(),
        samples[0].broken_bonds[2]
    );
}

/// The reference's largest |Δρ/ρ|.
fn json_swing(result: &study::StudyResult) -> f64 {
    let row = result.rows.iter().find(|r| r.reference).unwrap();
    match &row.outcome {
        study::Outcome::Ok { samples } => samples.max_density_deviation,
        other => panic!("the reference did not finish: {other:?}"),
    }
}
