//! The plan of a study: its settings around the base point, the window and the sample times.

use ebullition_io::scene::{
    self, IbmMethod, KernelChoice, Operator, Scene, Storage, Streaming, presets,
};
use std::f64::consts::PI;

/// Which setting of the base point a study setting changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Axis {
    /// The base point itself.
    Base,
    /// The relaxation time τ (Δt follows at fixed h and ν).
    Tau,
    /// τ as [`Axis::Tau`], at one magic parameter Λ for every τ of the axis ([`tau_lambda`]):
    /// the odd rates no longer change with Δt.
    TauLambda,
    /// The lattice spacing h (Δt follows at fixed τ and ν).
    Spacing,
    /// The number of markers per body.
    Markers,
    /// The IBM iterations: forcing passes or CG to tolerance.
    Ibm,
    /// The collision operator.
    Collision,
    /// The delta kernel.
    Kernel,
    /// The storage precision of the populations (f64 or f32).
    Storage,
    /// The base point with another packing seed ([`SEEDS`] in all): what the packing's chaos
    /// alone moves.
    Seed,
    /// Two settings changed together.
    Combo,
    /// The paper's own parameters (the paper preset as it is).
    Paper,
}

impl Axis {
    /// The name used in the table's `axis` column.
    pub fn name(self) -> &'static str {
        match self {
            Axis::Base => "base",
            Axis::Tau => "tau",
            Axis::TauLambda => "tau-lambda",
            Axis::Spacing => "h",
            Axis::Markers => "markers",
            Axis::Ibm => "ibm",
            Axis::Collision => "collision",
            Axis::Kernel => "kernel",
            Axis::Storage => "storage",
            Axis::Seed => "seed",
            Axis::Combo => "combo",
            Axis::Paper => "paper",
        }
    }
}

/// One setting of a study: a label (no commas), the axis it varies, and the scene it runs.
#[derive(Clone, Debug)]
pub struct Setting {
    /// Short label, e.g. `tau=0.51` (used in the table and the plot).
    pub label: String,
    /// What it changes relative to the base point.
    pub axis: Axis,
    /// The scene as run (its `run.end_time` is ignored: the plan's window applies).
    pub scene: Scene,
}

/// A study: the settings, the window and the sample times, which setting is the reference and
/// which three form the h levels of the Richardson estimate.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The scene's name as given on the command line.
    pub scene_name: String,
    /// One line on the base point and what is varied.
    pub description: String,
    /// Every run goes to this simulated time (s).
    pub window: f64,
    /// The times (s) at which heights and radii are compared, increasing, inside the window.
    pub times: Vec<f64>,
    /// The settings, in table order.
    pub settings: Vec<Setting>,
    /// Index of the reference setting in `settings`.
    pub reference: usize,
    /// Indices of the h levels (coarse 2h, middle h, fine h/2 = the reference), if present.
    pub levels: Option<[usize; 3]>,
}

/// The packing seeds a study with a packing runs its base point with: the base's own and
/// `SEEDS − 1` more (the next ones), so that what depends on the packing's chaos has a mean and
/// a confidence interval ([`super::observables::seed_statistics`]).
pub const SEEDS: u64 = 5;

/// The τ of the tube study's base point (tube-fast's before the study chose 0.502 for it).
pub const TUBE_BASE_TAU: f64 = 0.505;

/// The paper scenes that have a fast variant.
const PAPER_SCENES: [&str; 3] = ["tube", "sand", "silt"];

/// The study of a preset or a scene file: for `tube`, `sand`, `silt` and their `-fast`
/// variants the base point is the fast preset and `paper` is the paper preset; a scene file is
/// its own base point. Windows: tube 0.5 s (quick 0.2 s), sand and silt 5 ms (quick 1 ms), a
/// file its `run.end_time`.
pub fn plan_for(name: &str, quick: bool) -> Result<Plan, String> {
    let family = PAPER_SCENES
        .iter()
        .find(|&&p| name == p || name.strip_suffix("-fast") == Some(p));
    let load = |n: &str| -> Result<Scene, String> {
        let p = presets::find(n).ok_or_else(|| format!("no preset `{n}`"))?;
        scene::parse(p.toml, p.name).map_err(|e| e.to_string())
    };
    let (base, paper, window, times) = match family {
        Some(&f) => {
            let mut base = load(&format!("{f}-fast"))?;
            if f == "tube" {
                // The tube study is centred where it was first run, so that it reproduces:
                // tube-fast then had τ = 0.505; the study chose its present τ (a row here).
                base = with_tau(&base, TUBE_BASE_TAU);
                base.run.output_interval = 150;
            }
            let paper = load(f)?;
            let (window, times) = match (f, quick) {
                // The tube's bubbles reach the lid from 0.39 s: the samples stay below.
                ("tube", false) => (0.5, vec![0.1, 0.2, 0.3]),
                ("tube", true) => (0.2, vec![0.2 / 3.0, 0.4 / 3.0, 0.2]),
                (_, false) => (5e-3, vec![5e-3 / 3.0, 1e-2 / 3.0, 5e-3]),
                (_, true) => (1e-3, vec![1e-3 / 3.0, 2e-3 / 3.0, 1e-3]),
            };
            (base, Some(paper), window, times)
        }
        None => {
            let base = scene::load(name).map_err(|e| e.to_string())?;
            let w = base.run.end_time;
            (base, None, w, vec![w / 3.0, 2.0 * w / 3.0, w])
        }
    };
    if base.lattice.is_none() || base.bubble.is_empty() {
        return Err(format!(
            "scene `{name}`: a study needs a lattice and at least one bubble (it measures the \
             bubbles)"
        ));
    }
    Ok(standard_plan(name, base, paper, window, times, quick))
}

/// The kinematic viscosity ν (m²/s) of a scene's fluid.
fn viscosity(scene: &Scene) -> f64 {
    scene.fluid.viscosity
}

/// The scene at relaxation time `tau`, Δt = (τ − ½) h²/(3ν) at its h and ν.
pub fn with_tau(scene: &Scene, tau: f64) -> Scene {
    let mut s = scene.clone();
    let nu = viscosity(scene);
    let l = s.lattice.as_mut().expect("a study scene has a lattice");
    l.tau = tau;
    l.dt = (tau - 0.5) * l.spacing * l.spacing / (3.0 * nu);
    s
}

/// The scene at lattice spacing `h` (the domain and the bodies kept in metres), τ kept, Δt
/// following from τ, a marker count scaled so the marker spacing stays the same in h.
pub fn with_spacing(scene: &Scene, h: f64) -> Scene {
    let mut s = scene.clone();
    let old = s
        .lattice
        .as_ref()
        .expect("a study scene has a lattice")
        .spacing;
    if let Some(n) = s.ibm.markers {
        s.ibm.markers = Some(((n as f64) * old / h).round().max(3.0) as u32);
    }
    let l = s.lattice.as_mut().expect("a study scene has a lattice");
    l.spacing = h;
    let tau = l.tau;
    with_tau(&s, tau)
}

/// The standard set of settings around `base` (see the module documentation).
pub fn standard_plan(
    name: &str,
    base: Scene,
    paper: Option<Scene>,
    window: f64,
    times: Vec<f64>,
    quick: bool,
) -> Plan {
    let lat = base.lattice.clone().expect("a study scene has a lattice");
    let (h, tau) = (lat.spacing, lat.tau);
    let r = base.bubble[0].radius;
    let mut settings = Vec::new();
    let mut push = |label: String, axis: Axis, scene: Scene| -> usize {
        settings.push(Setting { label, axis, scene });
        settings.len() - 1
    };
    push("base".into(), Axis::Base, base.clone());

    // τ at fixed h and ν.
    for &t in tau_values(tau, quick)
        .iter()
        .filter(|&&t| (t - tau).abs() > 1e-12)
    {
        push(format!("tau={t}"), Axis::Tau, with_tau(&base, t));
    }

    // τ at fixed h, ν and Λ (TRT and MRT).
    if let Some((lambda, taus)) = tau_lambda(&lat, quick) {
        for t in taus {
            let mut s = with_tau(&base, t);
            s.lattice.as_mut().expect("a lattice").trt_magic = lambda;
            let lambda = ebullition_io::output::plot::format_sig(lambda, 3);
            push(format!("tau={t} lambda={lambda}"), Axis::TauLambda, s);
        }
    }

    // h: 2h, (h = base), h/2 = the reference.
    let mm = |h: f64| ebullition_io::output::plot::format_sig(h * 1e3, 3);
    let coarse = push(
        format!("h={}mm", mm(2.0 * h)),
        Axis::Spacing,
        with_spacing(&base, 2.0 * h),
    );
    let reference = push(
        format!("h={}mm", mm(0.5 * h)),
        Axis::Spacing,
        with_spacing(&base, 0.5 * h),
    );

    // Markers: 20, ≈ 2πR/h, ≈ 4πR/h (counts for bubble-only scenes; as spacings in h with
    // grains, so that the grains keep theirs in proportion).
    let circumference = 2.0 * PI * r / h;
    let marker_counts: &[f64] = if quick { &[20.0] } else { &[20.0, 1.0, 0.5] };
    for &m in marker_counts {
        let mut s = base.clone();
        let count = if m >= 2.0 {
            m
        } else {
            (circumference / m).round()
        };
        let label = if base.has_grains() {
            let spacing = circumference / count;
            s.ibm.markers = None;
            s.ibm.marker_spacing = spacing;
            format!(
                "markers={count:.0}(spacing {}h)",
                ebullition_io::output::plot::format_sig(spacing, 3)
            )
        } else {
            s.ibm.markers = Some(count as u32);
            format!("markers={count:.0}")
        };
        push(label, Axis::Markers, s);
    }

    // IBM iterations: 1, 2, 3 passes, CG to tolerance.
    let passes: &[u32] = if quick { &[1] } else { &[1, 2, 3] };
    for &p in passes {
        if base.ibm.method == IbmMethod::Passes && base.ibm.passes == p {
            continue;
        }
        let mut s = base.clone();
        s.ibm.method = IbmMethod::Passes;
        s.ibm.passes = p;
        push(format!("ibm=passes {p}"), Axis::Ibm, s);
    }
    if !quick {
        let mut s = base.clone();
        s.ibm.method = IbmMethod::Cg;
        s.ibm.passes = 100;
        s.ibm.tolerance = 1e-6;
        push("ibm=cg 1e-6".into(), Axis::Ibm, s);
    }

    // Collision operators (TRT also with the paper preset's τ−_max = 10).
    let ops: &[(Operator, Option<f64>)] = if quick {
        &[(Operator::Trt, None)]
    } else {
        &[
            (Operator::Bgk, None),
            (Operator::Trt, None),
            (Operator::Trt, Some(10.0)),
            (Operator::Mrt, None),
        ]
    };
    for &(op, tmax) in ops {
        if op == lat.collision && tmax.is_none_or(|t| t == lat.tau_minus_max) {
            continue;
        }
        let mut s = base.clone();
        let l = s.lattice.as_mut().expect("a lattice");
        l.collision = op;
        if let Some(t) = tmax {
            l.tau_minus_max = t;
        }
        let label = match (op, tmax) {
            (Operator::Bgk, _) => "collision=bgk".to_string(),
            (Operator::Trt, None) => format!("collision=trt(tau-max {})", l.tau_minus_max),
            (Operator::Trt, Some(t)) => format!("collision=trt(tau-max {t})"),
            (Operator::Mrt, _) => format!("collision=mrt(tau-max {})", l.tau_minus_max),
        };
        push(label, Axis::Collision, s);
    }

    // Kernels.
    for k in [KernelChoice::Peskin4, KernelChoice::Roma3] {
        if k == base.ibm.kernel {
            continue;
        }
        let mut s = base.clone();
        s.ibm.kernel = k;
        push(format!("kernel={}", kernel_name(k)), Axis::Kernel, s);
    }

    // Storage precision: f32 (shifted by the lattice weights) against the base's f64.
    if lat.storage == Storage::F64 && lat.streaming == Streaming::InPlace {
        let mut s = base.clone();
        s.lattice.as_mut().expect("a lattice").storage = Storage::F32;
        push("storage=f32".into(), Axis::Storage, s);
    }

    // Two at a time: the finer markers with CG, and the finer markers with the wider kernel.
    if !quick {
        let fine = (2.0 * circumference).round();
        let mut s = base.clone();
        set_marker_count(&mut s, fine, circumference);
        s.ibm.method = IbmMethod::Cg;
        s.ibm.passes = 100;
        s.ibm.tolerance = 1e-6;
        push(format!("markers={fine:.0}+cg"), Axis::Combo, s);
        let mut s = base.clone();
        set_marker_count(&mut s, fine, circumference);
        s.ibm.kernel = KernelChoice::Peskin4;
        push(format!("markers={fine:.0}+peskin4"), Axis::Combo, s);
    }

    // The base point with other packings.
    if let Some(seed) = base.packing.as_ref().map(|p| p.seed) {
        for k in 1..SEEDS {
            let mut s = base.clone();
            s.packing.as_mut().expect("a packing").seed = seed + k;
            push(format!("seed={}", seed + k), Axis::Seed, s);
        }
    }

    if let Some(p) = paper {
        push("paper".into(), Axis::Paper, p);
    }

    let description = format!(
        "base point: h = {} mm, tau = {tau}, dt = {:.4e} s, {}, {}, {}, {}; one setting changed \
         at a time (two for `combo`); reference: the base point at h = {} mm; window 0..{} s, \
         samples at {} s",
        mm(h),
        lat.dt,
        operator_name(lat.collision),
        markers_text(&base),
        ibm_text(&base),
        kernel_name(base.ibm.kernel),
        mm(0.5 * h),
        window,
        times
            .iter()
            .map(|t| ebullition_io::output::plot::format_sig(*t, 3))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Plan {
        scene_name: name.to_string(),
        description,
        window,
        times,
        settings,
        reference,
        levels: Some([coarse, 0, reference]),
    }
}

/// The τ axis of a study around a base point at `base_tau`. Near ½ (the tube and sand, base
/// τ < 0.55) the set with 0.502 and 0.503 (the τ a fast preset can afford): 0.5001,
/// 0.501, 0.502, 0.503, 0.505, 0.51, 0.52 (quick: 0.503, 0.51). Far from ½ (silt-fast, τ = 1)
/// the set spans both sides of the base: 0.505, 0.51, 0.52, 0.6 (the paper's Δt with water's
/// ν), 0.8, 1.5 (quick: 0.6, 1.5); τ < 0.505 is left out there, for its cost: at silt's
/// h = 10 µm, Δt = (τ − ½) · 3.3e-5 s, so 0.5001 is 1.5 million steps for 5 ms (0.503 already
/// 50 000).
pub fn tau_values(base_tau: f64, quick: bool) -> &'static [f64] {
    match (base_tau < 0.55, quick) {
        (true, true) => &[0.503, 0.51],
        (true, false) => &[0.5001, 0.501, 0.502, 0.503, 0.505, 0.51, 0.52],
        (false, true) => &[0.6, 1.5],
        (false, false) => &[0.505, 0.51, 0.52, 0.6, 0.8, 1.5],
    }
}

/// The [`Axis::TauLambda`] settings of a TRT or MRT base lattice (`None` for BGK, which has no
/// odd rates): its τ values ([`tau_values`] and the base's own τ, ascending) and one magic
/// parameter Λ = (τ_min − ½)(τ⁻_max − ½), the largest that keeps τ⁻ = ½ + Λ/(τ − ½) at or under
/// its cap `tau_minus_max` at every τ of the axis. Along [`Axis::Tau`] the cap holds τ⁻ at
/// τ⁻_max and the effective Λ = (τ − ½)(τ⁻_max − ½) moves with τ (100× over the tube's axis);
/// here it does not. What still changes with Δt at fixed h and ν: the Mach number and the
/// compressibility error (the lattice velocity grows as τ − ½), and MRT's bulk-to-shear
/// viscosity ratio (its energy and bulk rates are fixed in lattice units while ν_lattice =
/// (τ − ½)/3).
pub fn tau_lambda(lat: &scene::LatticeSection, quick: bool) -> Option<(f64, Vec<f64>)> {
    if lat.collision == Operator::Bgk {
        return None;
    }
    let mut taus: Vec<f64> = tau_values(lat.tau, quick).to_vec();
    taus.push(lat.tau);
    taus.sort_by(f64::total_cmp);
    taus.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
    let lambda = (taus[0] - 0.5) * (lat.tau_minus_max - 0.5);
    Some((lambda, taus))
}

/// Sets the marker count (bubble-only scenes) or the equivalent spacing (scenes with grains).
fn set_marker_count(s: &mut Scene, count: f64, circumference: f64) {
    if s.has_grains() {
        s.ibm.markers = None;
        s.ibm.marker_spacing = circumference / count;
    } else {
        s.ibm.markers = Some(count as u32);
    }
}

/// The scene key value of a kernel.
pub fn kernel_name(k: KernelChoice) -> &'static str {
    match k {
        KernelChoice::Peskin4 => "peskin4",
        KernelChoice::Roma3 => "roma3",
        KernelChoice::Hat2 => "hat2",
    }
}

/// The scene key value of an operator.
pub fn operator_name(o: Operator) -> &'static str {
    match o {
        Operator::Bgk => "bgk",
        Operator::Trt => "trt",
        Operator::Mrt => "mrt",
    }
}

/// The markers of a scene: the count, or the spacing in h.
fn markers_text(s: &Scene) -> String {
    match s.ibm.markers {
        Some(n) => format!("{n} markers"),
        None => format!(
            "markers {}h apart",
            ebullition_io::output::plot::format_sig(s.ibm.marker_spacing, 3)
        ),
    }
}

/// The IBM iterations of a scene.
pub(super) fn ibm_text(s: &Scene) -> String {
    match s.ibm.method {
        IbmMethod::Passes => format!("passes {}", s.ibm.passes),
        IbmMethod::Cg => format!("cg {:e}", s.ibm.tolerance),
    }
}
