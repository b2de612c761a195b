//! The paper's scenarios (docs/scenarios.md) as measured checks, on short or coarse forms of the
//! `tube-fast`, `sand-fast`, `silt-fast` and `silt-bed` presets (each test a few seconds on 2
//! cores, `silt-bed`'s 480 000 steps about four minutes).
//!
//! The same measurements on the whole presets are the ignored tests `full_*`, which print
//! their figures (the ones docs/scenarios.md quotes):
//!
//! ```sh
//! cargo test --release -p ebullition-suite --test scenarios -- --ignored --nocapture --test-threads 1
//! ```

use ebullition_coupling::measure::{
    Band, deepest_overlap, deepest_overlap_where, hydrostatic_pressure, isothermal_radius,
    mirror_error, solid_fraction,
};
use ebullition_coupling::scene::Scene;
use ebullition_coupling::{BubbleRecord, GrainRecord, Simulation, SimulationError};

fn preset(name: &str) -> Scene {
    ebullition_io::scene::load(name).expect("a built-in preset")
}

fn fluid_steps(scene: &Scene, seconds: f64) -> u64 {
    let dt = scene.lattice.as_ref().expect("a lattice").dt;
    (seconds / dt).round() as u64
}

// ---------------------------------------------------------------------------------------------
// Tube: two bubbles rising from rest.

/// What the tube's checks measure over a run.
#[derive(Debug, Default)]
struct TubeMeasures {
    steps: u64,
    /// Rise of each bubble from its start (m).
    rise: [f64; 2],
    /// Largest |x₀ + x₁ − W| while both bubbles are in the lower half, and after (m).
    mirror_lower: f64,
    mirror_upper: f64,
    /// Steps with both bubbles in the lower half, and after.
    steps_lower: u64,
    steps_upper: u64,
    /// Largest |R₀ − R₁| / R₀.
    radius_difference: f64,
    /// Largest |ΔR − ΔR_pred| / |ΔR_pred| over the steps where ΔR_pred ≥ 1e-3 of its final value.
    growth_error: f64,
    /// Final ΔR and the isothermal prediction from the depth (m).
    growth: f64,
    growth_predicted: f64,
    /// Largest |vx₀ + vx₁| and largest |vx₀| (m/s).
    vx_mirror: f64,
    vx_max: f64,
}

fn measure_tube(scene: &Scene, steps: u64) -> Result<TubeMeasures, SimulationError> {
    let (w, h) = (scene.domain.width, scene.domain.height);
    let mut sim = Simulation::from_scene(scene)?;
    let start = sim.bubble_records();
    assert_eq!(start.len(), 2, "the tube has two bubbles");
    assert!(
        mirror_error(start[0].x, start[1].x, w) < 1e-15 * w,
        "the bubbles start as mirror images"
    );
    let r0 = start[0].radius;
    let p0 = [0, 1].map(|k| hydrostatic_pressure(scene, start[k].y));
    let predicted_end = isothermal_radius(r0, p0[0], hydrostatic_pressure(scene, 0.5 * h)) - r0;
    let mut m = TubeMeasures::default();
    for _ in 0..steps {
        sim.step()?;
        let b: Vec<BubbleRecord> = sim.bubble_records();
        let mirror = mirror_error(b[0].x, b[1].x, w);
        if b[0].y < 0.5 * h && b[1].y < 0.5 * h {
            m.mirror_lower = m.mirror_lower.max(mirror);
            m.steps_lower += 1;
        } else {
            m.mirror_upper = m.mirror_upper.max(mirror);
            m.steps_upper += 1;
        }
        m.radius_difference = m
            .radius_difference
            .max((b[0].radius - b[1].radius).abs() / b[0].radius);
        for k in 0..2 {
            let dr = b[k].radius - start[k].radius;
            let dr_pred =
                isothermal_radius(start[k].radius, p0[k], hydrostatic_pressure(scene, b[k].y))
                    - start[k].radius;
            // Skip the first steps, where ΔR is round-off of R (ΔR/R < 1e-10).
            if dr_pred.abs() >= 1e-3 * predicted_end.abs() {
                m.growth_error = m.growth_error.max((dr - dr_pred).abs() / dr_pred.abs());
            }
            m.growth = dr;
            m.growth_predicted = dr_pred;
            m.rise[k] = b[k].y - start[k].y;
        }
        m.vx_mirror = m.vx_mirror.max((b[0].vx + b[1].vx).abs());
        m.vx_max = m.vx_max.max(b[0].vx.abs());
    }
    m.steps = steps;
    Ok(m)
}

fn assert_tube(m: &TubeMeasures, width: f64) {
    for k in 0..2 {
        assert!(m.rise[k] >= 5e-3, "bubble {k} rose {} m: {m:?}", m.rise[k]);
    }
    assert!(m.steps_lower > 0, "{m:?}");
    assert!(m.mirror_lower <= 1e-6 * width, "{m:?}");
    assert!(m.mirror_upper <= 1e-3 * width, "{m:?}");
    assert!(m.radius_difference <= 1e-9, "{m:?}");
    assert!(
        m.growth > 0.0 && m.growth_error <= 1e-3,
        "growth against the isothermal prediction: {m:?}"
    );
    // The horizontal motion is not trivial (the bubbles veer apart), and mirrored: to the
    // positions' 1e-3 (of the largest |vx|, as the positions' of the width).
    assert!(m.vx_max > 1e-3, "{m:?}");
    assert!(m.vx_mirror <= 1e-3 * m.vx_max, "{m:?}");
}

fn print_tube(m: &TubeMeasures, width: f64) {
    println!(
        "tube: {} steps; rise {:.4e} / {:.4e} m; mirror {:.2e} m ({:.1e} W) over {} steps in the \
         lower half, {:.2e} m ({:.1e} W) over {} after; |R0 − R1|/R0 ≤ {:.1e}; ΔR {:.6e} m, \
         predicted {:.6e} m, worst relative error {:.1e}; |vx0 + vx1| ≤ {:.2e} m/s of |vx| ≤ \
         {:.3e} m/s",
        m.steps,
        m.rise[0],
        m.rise[1],
        m.mirror_lower,
        m.mirror_lower / width,
        m.steps_lower,
        m.mirror_upper,
        m.mirror_upper / width,
        m.steps_upper,
        m.radius_difference,
        m.growth,
        m.growth_predicted,
        m.growth_error,
        m.vx_mirror,
        m.vx_max
    );
}

/// `tube-fast` for 0.25 s of its 3.17 s (9375 steps at τ = 0.502): from rest through the tube's middle
/// (both bubbles are in the upper half from 0.2 s) and before the side walls (0.28 s).
#[test]
fn tube_bubbles_rise_as_mirror_images_and_grow_as_their_depth_predicts() {
    let scene = preset("tube-fast");
    let m = measure_tube(&scene, fluid_steps(&scene, 0.25)).expect("the tube runs 0.25 s");
    print_tube(&m, scene.domain.width);
    assert!(m.steps_upper > 0, "both halves visited: {m:?}");
    assert_tube(&m, scene.domain.width);
}

/// The whole `tube-fast` preset (118 874 steps, about a minute).
#[test]
#[ignore = "the whole preset: about a minute"]
fn full_tube_fast() {
    let scene = preset("tube-fast");
    let m = measure_tube(&scene, fluid_steps(&scene, scene.run.end_time)).expect("tube-fast runs");
    print_tube(&m, scene.domain.width);
    assert_tube(&m, scene.domain.width);
}

// ---------------------------------------------------------------------------------------------
// Sand: a bubble driven up through a packing.

/// What the sand's checks measure over a run.
#[derive(Debug, Default)]
struct SandMeasures {
    steps: u64,
    /// How far the run went before an error, if it stopped (the error's text).
    stopped: Option<String>,
    /// Bubble start and end height (m).
    y_start: f64,
    y_end: f64,
    /// The band along the path: its solid fraction at the start, its lowest while the bubble's
    /// centre is inside it, and at the end (the bubble's bottom above the band's top by R).
    band: Option<Band>,
    phi_before: f64,
    phi_passing: f64,
    phi_after: f64,
    /// The same band a quarter of the domain's width to the side of the path (the bed's own
    /// compaction), at the same three moments.
    control: [f64; 3],
    /// Mean distance from the path's centre line of the grains that started in the band's
    /// upper part (above the bubble's start), at the start and its largest while the bubble
    /// passes (m).
    aside_before: f64,
    aside_passing: f64,
    /// Deepest grain–grain overlap over the run, relative to the smaller radius.
    overlap: f64,
    /// Vertical hydrodynamic force on the bubble: mean, min, max (N, per 1 m thickness), and how
    /// many times it crosses its mean.
    fy_mean: f64,
    fy_min: f64,
    fy_max: f64,
    fy_mean_crossings: usize,
    /// The 5 % and 95 % quantiles of the vertical force (N), and the step of its minimum.
    fy_quantiles: [f64; 2],
    fy_min_step: u64,
    /// Largest bubble speed horizontally (m/s).
    vx_max: f64,
}

/// The band on the bubble's path: two grain radii on each side of it, one grain diameter
/// tall, its bottom a bubble diameter above the bubble's start; `side` (±1) points to the wider
/// half of the domain, where a control band beside the path fits.
struct PathBand {
    band: Band,
    side: f64,
}

impl PathBand {
    /// The same band moved `dx` (m) aside, towards the wider half.
    fn beside(&self, dx: f64) -> Band {
        let shift = self.side * dx;
        Band {
            x_min: self.band.x_min + shift,
            x_max: self.band.x_max + shift,
            ..self.band
        }
    }

    /// Whether a point at height `y` is within the band's height.
    fn spans(&self, y: f64) -> bool {
        y > self.band.y_min && y < self.band.y_max
    }
}

/// The scene's simulation, its bubble's starting record, and the band on its path.
fn start_on_path(scene: &Scene) -> Result<(Simulation, BubbleRecord, PathBand), SimulationError> {
    let sim = Simulation::from_scene(scene)?;
    let b0 = sim.bubble_records()[0];
    let r_max = scene.packing.as_ref().map_or(0.0, |p| p.radius_max);
    let y_lo = b0.y + 2.0 * b0.radius;
    let side = if b0.x < 0.5 * scene.domain.width {
        1.0
    } else {
        -1.0
    };
    let band = Band::vertical(b0.x, b0.radius + 2.0 * r_max, y_lo, y_lo + 2.0 * r_max);
    Ok((sim, b0, PathBand { band, side }))
}

fn measure_sand(scene: &Scene, steps: u64) -> Result<SandMeasures, SimulationError> {
    let (mut sim, b0, path_band) = start_on_path(scene)?;
    let band = path_band.band;
    let control = path_band.beside(0.25 * scene.domain.width);
    let grains0: Vec<GrainRecord> = sim.grain_records();
    let tracked: Vec<usize> = (0..grains0.len())
        .filter(|&i| {
            let g = &grains0[i];
            g.x > band.x_min && g.x < band.x_max && path_band.spans(g.y)
        })
        .collect();
    let aside = |g: &[GrainRecord]| {
        tracked.iter().map(|&i| (g[i].x - b0.x).abs()).sum::<f64>() / tracked.len().max(1) as f64
    };
    let mut m = SandMeasures {
        y_start: b0.y,
        y_end: b0.y,
        band: Some(band),
        phi_before: solid_fraction(&grains0, &band),
        phi_passing: f64::INFINITY,
        control: [solid_fraction(&grains0, &control), 0.0, 0.0],
        aside_before: aside(&grains0),
        overlap: deepest_overlap(&grains0).map_or(0.0, |o| o.relative),
        fy_min: f64::INFINITY,
        fy_max: f64::NEG_INFINITY,
        ..SandMeasures::default()
    };
    let mut fy = Vec::with_capacity(steps as usize);
    for _ in 0..steps {
        if let Err(e) = sim.step() {
            m.stopped = Some(e.to_string());
            break;
        }
        m.steps += 1;
        let b = sim.bubble_records()[0];
        let grains = sim.grain_records();
        if let Some(o) = deepest_overlap(&grains) {
            m.overlap = m.overlap.max(o.relative);
        }
        if path_band.spans(b.y) {
            let phi = solid_fraction(&grains, &band);
            if phi < m.phi_passing {
                m.phi_passing = phi;
                m.control[1] = solid_fraction(&grains, &control);
            }
            m.aside_passing = m.aside_passing.max(aside(&grains));
        }
        if b.y - b.radius > band.y_max + b.radius {
            m.phi_after = solid_fraction(&grains, &band);
            m.control[2] = solid_fraction(&grains, &control);
        }
        m.y_end = b.y;
        m.vx_max = m.vx_max.max(b.vx.abs());
        fy.push(b.fy_hydro);
    }
    if !fy.is_empty() {
        m.fy_mean = fy.iter().sum::<f64>() / fy.len() as f64;
        m.fy_min = fy.iter().copied().fold(f64::INFINITY, f64::min);
        m.fy_max = fy.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mut sorted = fy.clone();
        sorted.sort_by(f64::total_cmp);
        let q = |p: f64| sorted[((sorted.len() - 1) as f64 * p).round() as usize];
        m.fy_quantiles = [q(0.05), q(0.95)];
        m.fy_min_step = fy
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |(k, _)| k as u64 + 1);
        m.fy_mean_crossings = fy
            .windows(2)
            .filter(|w| (w[0] - m.fy_mean) * (w[1] - m.fy_mean) < 0.0)
            .count();
    }
    Ok(m)
}

fn print_sand(label: &str, m: &SandMeasures) {
    println!(
        "{label}: {} steps{}; bubble y {:.4e} → {:.4e} m, |vx| ≤ {:.3e} m/s; band {:?}: solid \
         fraction {:.3} before, {:.3} passing, {:.3} after (beside the path {:.3}, {:.3}, {:.3}); tracked grains' mean |x − x_path| \
         {:.3e} → {:.3e} m; deepest overlap {:.2e} R; fy_hydro mean {:.4e} N, min {:.4e} (at step \
         {}), max {:.4e}, 5–95 % {:.4e} to {:.4e}, {} mean crossings",
        m.steps,
        m.stopped
            .as_ref()
            .map_or(String::new(), |e| format!(" (stopped: {e})")),
        m.y_start,
        m.y_end,
        m.vx_max,
        m.band,
        m.phi_before,
        m.phi_passing,
        m.phi_after,
        m.control[0],
        m.control[1],
        m.control[2],
        m.aside_before,
        m.aside_passing,
        m.overlap,
        m.fy_mean,
        m.fy_min,
        m.fy_min_step,
        m.fy_max,
        m.fy_quantiles[0],
        m.fy_quantiles[1],
        m.fy_mean_crossings
    );
}

fn assert_sand(m: &SandMeasures) {
    assert!(m.stopped.is_none(), "{m:?}");
    // Driven at 0.2 m/s: it moves up by most of the drive's distance.
    assert!(m.y_end > m.y_start, "{m:?}");
    // Pushed aside: while the bubble is in the band, the band holds at least 15 % less solid
    // than before and than the undisturbed bed beside the path at the same moment, and the
    // grains that were above the bubble have moved away from its path. Refilled: after it has
    // passed, the band has regained more than half of what the passage took, and is back
    // within 20 % of the bed beside it (which compacts meanwhile). The bed's compaction differs
    // from packing to packing: the coarse box's control band ended at 0.722 and 0.783, and the
    // path at 0.96 and 0.83 of it, for the packings without and with the gap from the walls
    // (8bc8053), so 15 % was inside that spread.
    assert!(
        m.phi_passing < 0.85 * m.phi_before.min(m.control[1]),
        "{m:?}"
    );
    assert!(m.aside_passing > m.aside_before, "{m:?}");
    assert!(
        m.phi_after - m.phi_passing > 0.5 * (m.phi_before - m.phi_passing),
        "{m:?}"
    );
    assert!(m.phi_after > 0.8 * m.control[2], "{m:?}");
    assert!(
        m.overlap <= 0.02,
        "grain overlap beyond 2 % of the radius: {m:?}"
    );
    assert!(m.fy_min.is_finite() && m.fy_max.is_finite(), "{m:?}");
}

/// The whole `sand-fast` preset (4988 steps, a few minutes).
#[test]
#[ignore = "the whole preset: a few minutes"]
fn full_sand_fast() {
    let scene = preset("sand-fast");
    let m = measure_sand(&scene, fluid_steps(&scene, scene.run.end_time)).expect("builds");
    print_sand("sand-fast", &m);
    assert_sand(&m);
    assert!(
        m.y_end - m.y_start > 0.5 * 0.2 * scene.run.end_time,
        "{m:?}"
    );
}

/// `scene` with its grains on partially saturated cells at κ = 0.85 (the throat rule of
/// docs/model.md §2b for the preset's smallest grain, 1.5 mm = 7.5 cells: κ ≤ 0.87).
fn on_psm(mut scene: Scene) -> Scene {
    scene.coupling.grains = ebullition_coupling::scene::GrainCoupling::Psm;
    scene.ibm.hydraulic_radius_factor = 0.85;
    scene
}

/// The whole `sand-psm` preset: `sand-fast` with the grains on partially saturated cells.
#[test]
#[ignore = "the whole preset: about a minute"]
fn full_sand_fast_psm() {
    let scene = preset("sand-psm");
    assert_eq!(
        scene,
        Scene {
            name: "sand-psm".into(),
            description: scene.description.clone(),
            ..on_psm(preset("sand-fast"))
        },
        "sand-psm is sand-fast on partially saturated cells"
    );
    let t = std::time::Instant::now();
    let m = measure_sand(&scene, fluid_steps(&scene, scene.run.end_time)).expect("builds");
    println!("wall {:.1} s", t.elapsed().as_secs_f64());
    print_sand("sand-fast, grains on partially saturated cells", &m);
    assert_sand(&m);
    assert!(
        m.y_end - m.y_start > 0.5 * 0.2 * scene.run.end_time,
        "{m:?}"
    );
}

/// A hydrostatic start (`lattice.gravity_in_fluid = true`: gravity in the lattice, which starts
/// in its discrete hydrostatic state). At the preset's step the lattice refuses it (g H/c_s² =
/// 0.052 > 0.01; `check` reports `hydrostatic-compressibility`), so both starts are compared at
/// Δt = 1e-5 s (τ = 0.50075, c_s = 11.5 m/s, g H/c_s² = 0.0074) over the first 0.03 s.
#[test]
#[ignore = "two runs of 3000 steps: a few minutes"]
fn full_sand_hydrostatic_start() {
    let mut refused = preset("sand-fast");
    refused
        .lattice
        .as_mut()
        .expect("a lattice")
        .gravity_in_fluid = true;
    let e = Simulation::from_scene(&refused).expect_err("g H/c_s² = 0.052 is refused");
    println!("sand-fast with gravity in the fluid: {e}");
    for gravity_in_fluid in [false, true] {
        let mut scene = preset("sand-fast");
        let l = scene.lattice.as_mut().expect("a lattice");
        l.dt = 1.0e-5;
        l.tau = 0.5 + 3.0 * scene.fluid.viscosity * l.dt / (l.spacing * l.spacing);
        l.gravity_in_fluid = gravity_in_fluid;
        let m = measure_sand(&scene, fluid_steps(&scene, 0.03)).expect("builds");
        print_sand(
            &format!("sand-fast at dt 1e-5 s, gravity in the fluid {gravity_in_fluid}"),
            &m,
        );
        assert!(m.stopped.is_none(), "{m:?}");
        assert!(m.overlap <= 0.02, "{m:?}");
    }
}

/// A preset on a box of `nx` × `ny` of its cells with its packing density (the grain count
/// scaled by the area), the bubble at mid-width and `bubble_y` (m), run to `end_time` (s). A
/// packing confined to a bed (a region from the bottom, across the width) keeps its area
/// fraction about the bubble instead: its top moves to hold the scaled count.
fn shrunk(
    name: &str,
    nx: f64,
    ny: f64,
    bubble_y: impl Fn(f64, f64) -> f64,
    end_time: f64,
) -> Scene {
    let mut scene = preset(name);
    let h = scene.lattice.as_ref().expect("a lattice").spacing;
    let (w, t) = (nx * h, ny * h);
    let full = scene.domain.width * scene.domain.height;
    scene.domain.width = w;
    scene.domain.height = t;
    let hole = std::f64::consts::PI * scene.bubble[0].radius.powi(2);
    let packing = scene.packing.as_mut().expect("a packing");
    let count = (f64::from(packing.count) * w * t / full).round() as u32;
    if let Some([x0, y0, x1, y1]) = packing.region {
        let (r0, r1) = (packing.radius_min, packing.radius_max);
        // The mean disk area of radii uniform in [r0, r1], and the bubble's hole with its gap.
        let disk = std::f64::consts::PI * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0;
        let hole = hole * (1.0 + packing.gap).powi(2);
        let fraction = f64::from(packing.count) * disk / ((x1 - x0) * (y1 - y0) - hole);
        let top = y0 + (f64::from(count) * disk / fraction + hole) / w;
        packing.region = Some([0.0, y0, w, top]);
    }
    packing.count = count;
    scene.bubble[0].x = 0.5 * w;
    scene.bubble[0].y = bubble_y(w, t);
    scene.run.end_time = end_time;
    scene.run.snapshot_times.retain(|&t| t <= end_time);
    scene
}

/// `sand-fast` on a 3 × 4.5 cm box (150 × 225 cells) with the preset's packing density (71
/// grains for 527 on 10 × 10 cm), the bubble at (1.5, 0.75) cm driven up at 0.2 m/s for 0.09 s:
/// it passes a band one grain diameter tall above its start.
fn coarse_sand() -> Scene {
    shrunk("sand-fast", 150.0, 225.0, |w, _| 0.25 * w, 0.09)
}

#[test]
fn sand_bubble_pushes_grains_aside_and_they_refill_its_path() {
    let scene = coarse_sand();
    let m = measure_sand(&scene, fluid_steps(&scene, scene.run.end_time)).expect("builds");
    print_sand("sand, 150 × 150", &m);
    assert_sand(&m);
}

/// The same on partially saturated cells: the grains are pushed aside and refill the path.
#[test]
fn sand_bubble_on_psm_pushes_grains_aside_and_they_refill_its_path() {
    let scene = on_psm(coarse_sand());
    let m = measure_sand(&scene, fluid_steps(&scene, scene.run.end_time)).expect("builds");
    print_sand("sand, 150 × 225, grains on partially saturated cells", &m);
    assert_sand(&m);
}

// ---------------------------------------------------------------------------------------------
// Silt: a bubble driven up through bonded grains.

/// What the silt checks measure over a run.
#[derive(Debug, Default)]
struct SiltMeasures {
    steps: u64,
    stopped: Option<String>,
    /// The bubble's height at the start and the end (m).
    y_start: f64,
    y_end: f64,
    bonds: usize,
    broken: usize,
    /// Broken bonds by the angle θ of their position from the vertical through the bubble's
    /// centre at the step they broke (degrees, + to the right): below (|θ| > 90), then six
    /// 30° bins, [−90, −60), [−60, −30), [−30, 0) up-left, [0, 30), [30, 60), [60, 90] up-right.
    at_bubble: [usize; 7],
    /// The same about the bubble's starting point (where the paper's cracks start).
    at_start: [usize; 7],
    /// Broken bonds above the bubble's centre at breakage, and their mean |θ| (degrees).
    above: usize,
    above_mean_angle: f64,
    /// The path band (sand's definition): solid fraction before, lowest while the bubble's
    /// centre is in it, and after the bubble has left it (its bottom a bubble radius above the
    /// band's top); the same band beside the path, adjacent to it, at the same three moments.
    band: Option<Band>,
    phi: [f64; 3],
    control: [f64; 3],
    /// Deepest overlap of an unbonded pair of grains (a contact's penetration) over the run,
    /// relative to the smaller radius (sampled as the band, every step in runs of up to 10 000
    /// steps).
    overlap: f64,
    /// The same for the pairs whose bond is intact: the bond's compression (silt's bonds are
    /// 10× softer than its contacts).
    bond_compression: f64,
    /// Fluid density range (kg/m³) and largest speed (m/s), sampled every 50 grain samples and at
    /// the end.
    rho_range: [f64; 2],
    speed_max: f64,
}

fn angle_bin(theta: f64) -> usize {
    if theta.abs() > 90.0 {
        0
    } else {
        1 + (((theta + 90.0) / 30.0) as usize).min(5)
    }
}

fn measure_silt(scene: &Scene, steps: u64) -> Result<SiltMeasures, SimulationError> {
    let (mut sim, b0, path_band) = start_on_path(scene)?;
    let band = path_band.band;
    // The control band beside the path, adjacent to it (silt's domain is too narrow for
    // sand's quarter width: the two bands would overlap).
    let control = path_band.beside(band.x_max - band.x_min);
    let grains0 = sim.grain_records();
    let mut m = SiltMeasures {
        y_start: b0.y,
        y_end: b0.y,
        bonds: sim.intact_bonds().len(),
        band: Some(band),
        phi: [solid_fraction(&grains0, &band), f64::INFINITY, f64::NAN],
        control: [solid_fraction(&grains0, &control), f64::NAN, f64::NAN],
        rho_range: [f64::INFINITY, 0.0],
        ..SiltMeasures::default()
    };
    let overlaps = |sim: &Simulation, grains: &[GrainRecord], m: &mut SiltMeasures| {
        let bonded: std::collections::HashSet<(usize, usize)> = sim
            .intact_bonds()
            .into_iter()
            .map(|(i, j)| (i.min(j), i.max(j)))
            .collect();
        let depth = |bond: bool| {
            deepest_overlap_where(grains, |i, j| bonded.contains(&(i, j)) == bond)
                .map_or(0.0, |o| o.relative)
        };
        m.overlap = m.overlap.max(depth(false));
        m.bond_compression = m.bond_compression.max(depth(true));
    };
    overlaps(&sim, &grains0, &mut m);
    let mut path = vec![(b0.x, b0.y)];
    let sample = |sim: &Simulation, m: &mut SiltMeasures| {
        if let Some(f) = sim.fluid_fields() {
            for (&r, s) in f.density.iter().zip(f.speed()) {
                m.rho_range = [m.rho_range[0].min(r), m.rho_range[1].max(r)];
                m.speed_max = m.speed_max.max(s);
            }
        }
    };
    // The grains are measured every `stride` steps, about 10 000 times a run (the stiff-fluid
    // scenes take hundreds of thousands of steps; the bubble moves 0.01 of a grain radius
    // between samples), and at the last step.
    let stride = (steps / 10_000).max(1);
    for _ in 0..steps {
        if let Err(e) = sim.step() {
            m.stopped = Some(e.to_string());
            break;
        }
        m.steps += 1;
        let b = sim.bubble_records()[0];
        path.push((b.x, b.y));
        m.y_end = b.y;
        if !(m.steps.is_multiple_of(stride) || m.steps == steps) {
            continue;
        }
        let grains = sim.grain_records();
        overlaps(&sim, &grains, &mut m);
        if path_band.spans(b.y) {
            let phi = solid_fraction(&grains, &band);
            if phi < m.phi[1] {
                m.phi[1] = phi;
                m.control[1] = solid_fraction(&grains, &control);
            }
        }
        if b.y - b.radius > band.y_max + b.radius {
            m.phi[2] = solid_fraction(&grains, &band);
            m.control[2] = solid_fraction(&grains, &control);
        }
        if m.steps.is_multiple_of(50 * stride) {
            sample(&sim, &mut m);
        }
    }
    sample(&sim, &mut m);
    let mut angles = Vec::new();
    for br in sim.breakages() {
        let (bx, by) = path[(br.step as usize).min(path.len() - 1)];
        let theta = (br.x - bx).atan2(br.y - by).to_degrees();
        m.at_bubble[angle_bin(theta)] += 1;
        m.at_start[angle_bin((br.x - b0.x).atan2(br.y - b0.y).to_degrees())] += 1;
        if theta.abs() <= 90.0 {
            angles.push(theta.abs());
        }
    }
    m.broken = sim.breakages().len();
    m.above = angles.len();
    m.above_mean_angle = angles.iter().sum::<f64>() / angles.len().max(1) as f64;
    Ok(m)
}

fn print_silt(label: &str, m: &SiltMeasures) {
    println!(
        "{label}: {} steps{}; bubble y {:.4e} → {:.4e} m; bonds {}, broken {}: about the bubble \
         below {} | −90…−60 {} −60…−30 {} −30…0 {} | 0…30 {} 30…60 {} 60…90 {}; about its start \
         below {} | {} {} {} | {} {} {}; above the bubble {} (mean |θ| {:.1}°); path band {:?}: \
         solid fraction {:.3} before, {:.3} passing, {:.3} after (beside the path {:.3}, {:.3}, \
         {:.3}); deepest contact overlap {:.2e} R, bond compression {:.2e} R; fluid density {:.1}–{:.1} kg/m³, speed ≤ {:.3e} m/s",
        m.steps,
        m.stopped
            .as_ref()
            .map_or(String::new(), |e| format!(" (stopped: {e})")),
        m.y_start,
        m.y_end,
        m.bonds,
        m.broken,
        m.at_bubble[0],
        m.at_bubble[1],
        m.at_bubble[2],
        m.at_bubble[3],
        m.at_bubble[4],
        m.at_bubble[5],
        m.at_bubble[6],
        m.at_start[0],
        m.at_start[1],
        m.at_start[2],
        m.at_start[3],
        m.at_start[4],
        m.at_start[5],
        m.at_start[6],
        m.above,
        m.above_mean_angle,
        m.band,
        m.phi[0],
        m.phi[1],
        m.phi[2],
        m.control[0],
        m.control[1],
        m.control[2],
        m.overlap,
        m.bond_compression,
        m.rho_range[0],
        m.rho_range[1],
        m.speed_max,
    );
}

/// A whole silt preset, as far as it runs: where it stops, the bubble's rise, the broken bonds
/// and where they lie relative to the bubble (the paper's cracks run up-left and up-right), and
/// the path band's solid fraction.
fn full_silt(name: &str) {
    let t0 = std::time::Instant::now();
    let m = silt_run(name, &preset(name));
    println!("wall {:.1} s", t0.elapsed().as_secs_f64());
    assert!(
        m.steps > 0 && m.y_end > m.y_start,
        "the bubble moves up while it runs"
    );
}

#[test]
#[ignore = "the whole preset, as far as it runs: a few minutes"]
fn full_silt_fast() {
    full_silt("silt-fast");
}

#[test]
#[ignore = "the whole preset: 1.6 M steps, about 40 minutes on one core"]
fn full_silt_bed() {
    full_silt("silt-bed");
}

/// A silt scene measured to its end (or its stop) and printed, checked to have kept its
/// contacts less than 2 % of a radius deep.
fn silt_run(label: &str, scene: &Scene) -> SiltMeasures {
    let m = measure_silt(scene, fluid_steps(scene, scene.run.end_time)).expect("builds");
    print_silt(label, &m);
    assert!(
        m.overlap <= 0.02,
        "contact overlap {} R (bond compression {} R)",
        m.overlap,
        m.bond_compression
    );
    m
}

/// [`silt_run`] on a coarse scene, which must run every step.
fn coarse_silt_run(label: &str, scene: &Scene) -> SiltMeasures {
    let m = silt_run(label, scene);
    assert!(m.stopped.is_none(), "{:?}", m.stopped);
    m
}

/// `silt-fast` on a 0.8 × 0.8 mm box (80 × 80 cells) with the preset's packing density (263
/// grains for 823 on 1 × 2 mm), the bubble at (0.4, 0.2) mm driven up at 5 mm/s for 0.045 s:
/// it rises 0.225 mm, its centre through the path band above its start (the band's "after"
/// needs 0.08 s: `full_silt_fast` measures it).
fn coarse_silt() -> Scene {
    shrunk("silt-fast", 80.0, 80.0, |_, t| 0.25 * t, 0.045)
}

#[test]
fn silt_bubble_breaks_bonds_above_it_and_opens_its_path() {
    let m = coarse_silt_run("silt, 80 × 80", &coarse_silt());
    assert!(m.y_end > m.y_start, "the bubble rises");
    // Bonds break, most of them above the bubble, on both sides of its path.
    let (left, right) = (
        m.at_bubble[1] + m.at_bubble[2] + m.at_bubble[3],
        m.at_bubble[4] + m.at_bubble[5] + m.at_bubble[6],
    );
    assert!(
        m.above > m.at_bubble[0],
        "above {}, below {}",
        m.above,
        m.at_bubble[0]
    );
    assert!(left > 0 && right > 0, "up-left {left}, up-right {right}");
    // The bubble opens the band it passes (sand's criterion).
    assert!(
        m.phi[1] < 0.85 * m.phi[0],
        "passing {} before {}",
        m.phi[1],
        m.phi[0]
    );
}

/// `silt-bed` on the same 0.8 × 0.8 mm box (80 × 80 cells; 263 grains in a bed 0.57 mm deep at
/// the preset's area fraction, 0.78), the bubble from (0.4, 0.2) mm driven up at 5 mm/s for
/// 0.08 s (480 000 steps of its stiff fluid): it rises 0.4 mm, through the path band and a bubble
/// radius past it.
fn coarse_silt_bed() -> Scene {
    shrunk("silt-bed", 80.0, 80.0, |_, t| 0.25 * t, 0.08)
}

#[test]
fn silt_bed_cracks_up_left_and_up_right_and_leaves_its_path_open() {
    let m = coarse_silt_run("silt-bed, 80 × 80", &coarse_silt_bed());
    // The bed is not lifted as a piston: the bubble rises through it, breaking its bonds.
    assert!(m.y_end > m.y_start + 0.35e-3, "the bubble rises 0.4 mm");
    assert!(
        m.broken > m.bonds / 10,
        "{} of {} bonds broken",
        m.broken,
        m.bonds
    );
    // 1. Most break above the bubble's centre.
    assert!(
        m.above > 2 * m.at_bubble[0],
        "above {}, below {}",
        m.above,
        m.at_bubble[0]
    );
    // 2. Two bands, up-left and up-right: on each side more broken bonds lie 30–60° from the
    // vertical than within 30° of it, about the bubble's centre when they broke and about its
    // start (a channel cut straight up the path, as in silt-fast, puts them within 30°).
    for (about, bins) in [("bubble", m.at_bubble), ("start", m.at_start)] {
        let (up_left, near_left) = (bins[2], bins[3]);
        let (near_right, up_right) = (bins[4], bins[5]);
        assert!(
            up_left > near_left && up_right > near_right,
            "about the {about}: left {up_left} at 30–60° against {near_left} within 30°, \
             right {up_right} against {near_right}"
        );
    }
    // 3. The path stays open: the band the bubble passed regains less than half of what its
    // passage took (sand's criterion for a refilled path is more than half) and ends below the
    // bed beside it, where sand's paths end at 1.00–1.03 of theirs (docs/scenarios.md).
    assert!(
        m.phi[1] < 0.85 * m.phi[0],
        "passing {} before {}",
        m.phi[1],
        m.phi[0]
    );
    let regained = (m.phi[2] - m.phi[1]) / (m.phi[0] - m.phi[1]);
    assert!(
        regained < 0.5 && m.phi[2] < 0.9 * m.control[2],
        "after {} (regained {regained:.2} of the passage) beside {}",
        m.phi[2],
        m.control[2]
    );
}

/// The hypothesis of issue 8 that the paper's unrelaxed forcing passes amplify the slip of
/// silt's small IBM circles (κR = 1–1.6 h, 7–11 markers inside one kernel support), above all
/// at the walls, where the clipped kernels concentrate the weights: a pass multiplies the slip
/// by I − A with A = interpolation ∘ spreading (Δs weights), so it grows where an eigenvalue of
/// A exceeds 2. Measured on `silt-fast`'s stencils after one step: A's largest eigenvalue over
/// all markers (power iteration; A is similar to a symmetric positive semi-definite matrix, so
/// its eigenvalues are real and ≥ 0), each body's own block, and what three passes leave of a
/// uniform slip. All below 1: the passes contract, at the walls too.
#[test]
fn silt_forcing_passes_contract_the_slip_of_its_small_circles() {
    use std::collections::HashMap;
    let scene = preset("silt-fast");
    let mut sim = Simulation::from_scene(&scene).expect("builds");
    sim.step().expect("one step");
    let ibm = sim.immersed_boundary().expect("bodies");
    let (st, m, grid) = (ibm.stencils(), ibm.markers(), *ibm.grid());
    // The bodies' IBM circles in lattice units, in the immersed boundary's order: the grains at
    // κR, then the bubbles at R.
    let h = sim.units().h_si;
    let kappa = scene.ibm.hydraulic_radius_factor;
    let circles: Vec<(f64, f64, f64)> = sim
        .grain_records()
        .iter()
        .map(|g| (g.x / h, g.y / h, kappa * g.radius / h))
        .chain(
            sim.bubble_records()
                .iter()
                .map(|b| (b.x / h, b.y / h, b.radius / h)),
        )
        .collect();
    let n = m.len();
    let mut field = (vec![0.0; grid.cells()], vec![0.0; grid.cells()]);
    // A x (x component only; the y component is the same operator).
    let mut apply = |x: &[f64]| -> Vec<f64> {
        let s: Vec<f64> = x.iter().zip(&m.ds).map(|(a, d)| a * d).collect();
        let zero = vec![0.0; n];
        st.spread2(&s, &zero, &mut field.0, &mut field.1);
        let (mut ox, mut oy) = (vec![0.0; n], vec![0.0; n]);
        st.interpolate2(&field.0, &field.1, &mut ox, &mut oy);
        st.clear2(&mut field.0, &mut field.1);
        ox
    };
    let norm = |v: &[f64]| v.iter().map(|a| a * a).sum::<f64>().sqrt();
    let mut x: Vec<f64> = (0..n).map(|k| 1.0 + ((k * 7919) % 13) as f64).collect();
    let mut lambda = 0.0;
    for _ in 0..300 {
        let ax = apply(&x);
        lambda = norm(&ax) / norm(&x);
        let scale = norm(&ax);
        x = ax.iter().map(|a| a / scale).collect();
    }
    // Three unrelaxed passes on a uniform slip.
    let mut slip = vec![1.0; n];
    for _ in 0..3 {
        let a = apply(&slip);
        for (s, a) in slip.iter_mut().zip(a) {
            *s -= a;
        }
    }
    // Each body's own block: dense, power iteration.
    let (nx, ny) = (grid.nx as f64, grid.ny as f64);
    let (mut own_max, mut own_wall_max, mut wall_bodies, mut residual_max) =
        (0.0f64, 0.0f64, 0, 0.0f64);
    for (b, range) in m.ranges.iter().enumerate() {
        let ks: Vec<usize> = range.clone().collect();
        let maps: Vec<HashMap<usize, f64>> = ks.iter().map(|&k| st.entries(k).collect()).collect();
        let a: Vec<Vec<f64>> = (0..ks.len())
            .map(|i| {
                (0..ks.len())
                    .map(|j| {
                        let w: f64 = maps[i]
                            .iter()
                            .filter_map(|(c, w)| maps[j].get(c).map(|w2| w * w2))
                            .sum();
                        w * m.ds[ks[j]]
                    })
                    .collect()
            })
            .collect();
        let mut v: Vec<f64> = (0..ks.len()).map(|i| 1.0 + 0.1 * i as f64).collect();
        let mut l = 0.0;
        for _ in 0..300 {
            let av: Vec<f64> = a
                .iter()
                .map(|row| row.iter().zip(&v).map(|(p, q)| p * q).sum())
                .collect();
            l = norm(&av) / norm(&v);
            let scale = norm(&av);
            v = av.iter().map(|q| q / scale).collect();
        }
        own_max = own_max.max(l);
        let (cx, cy, radius) = circles[b];
        let wall = (cx - radius)
            .min(nx - cx - radius)
            .min(cy - radius)
            .min(ny - cy - radius);
        if wall < 1.0 {
            wall_bodies += 1;
            own_wall_max = own_wall_max.max(l);
        }
        let r = (ks.iter().map(|&k| slip[k] * slip[k]).sum::<f64>() / ks.len() as f64).sqrt();
        residual_max = residual_max.max(r);
    }
    println!(
        "silt-fast after one step: {n} markers on {} bodies; largest eigenvalue of A {lambda:.3} \
         (all markers), {own_max:.3} (one body's own block), {own_wall_max:.3} (the {wall_bodies} \
         bodies whose IBM circle is within 1 h of a wall); a uniform slip keeps at most \
         {residual_max:.3} of itself after 3 passes (rms per body)",
        m.ranges.len()
    );
    // |1 − λ| < 1 for every eigenvalue λ ∈ [0, λ_max] when λ_max < 2; the measured values are
    // below 1, where no mode even changes sign.
    assert!(lambda > 0.0 && lambda < 1.0, "λ_max = {lambda}");
    assert!(own_wall_max < 1.0 && own_max < 1.0);
    // docs/model.md §2: a Roma 3 pass leaves ≈ 0.51 of a large body's rigid slip, 0.13 after three;
    // the small circles contract faster (λ ≈ 0.57), so 0.2 bounds every body, the bubble
    // included.
    assert!(
        residual_max < 0.2,
        "uniform slip left after 3 passes: {residual_max}"
    );
}

/// The scene files of docs/scenes (silt-fast refined to h/4, docs/scenarios.md, "At h/4") still
/// read, build, and are what the page says: h a quarter of silt-fast's and Δt a sixteenth (the
/// same τ, so water's ν), with its packing and bonds.
#[test]
fn docs_scene_files_are_silt_fast_at_a_quarter_of_its_spacing() {
    let fast = preset("silt-fast");
    let (h, dt) = {
        let l = fast.lattice.as_ref().expect("a lattice");
        (l.spacing, l.dt)
    };
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenes");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).expect("docs/scenes") {
        let path = entry.expect("an entry").path();
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let scene = ebullition_io::scene::read(&path).unwrap_or_else(|e| panic!("{e}"));
        let l = scene.lattice.as_ref().expect("a lattice");
        let name = path.display();
        assert!(
            (l.spacing / h - 0.25).abs() < 1e-12,
            "{name}: h {}",
            l.spacing
        );
        assert!((l.dt / dt - 1.0 / 16.0).abs() < 1e-4, "{name}: dt {}", l.dt);
        assert_eq!(
            l.tau,
            fast.lattice.as_ref().expect("a lattice").tau,
            "{name}"
        );
        assert_eq!(scene.bonds, fast.bonds, "{name}");
        Simulation::from_scene(&scene).unwrap_or_else(|e| panic!("{name}: {e}"));
        n += 1;
    }
    assert_eq!(n, 2, "the two files the page names");
}
