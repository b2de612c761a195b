//! Measuring a study: each setting's errors against the reference, the reference's own
//! (Richardson) error, the Pareto front and the result rows.

use super::plan::ibm_text;
use super::{
    Axis, Outcome, Plan, Row, Run, Samples, StudyResult, kernel_name, operator_name, rms_distance,
};

/// Relative errors (fractions, not %) of one setting against the reference. The measures of
/// driven bubbles and of grains and bonds are `None` where the scene has none (the tube), or,
/// for the grains, where the setting's packing is not the reference's.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Errors {
    /// Largest height error over bubbles and times, relative to the distance risen (at least
    /// the radius).
    pub height: f64,
    /// Largest radius error, relative to the radius.
    pub radius: f64,
    /// Largest rise-velocity error, relative to the reference's velocity.
    pub velocity: f64,
    /// Largest horizontal-position error of a driven bubble over the times, relative to the
    /// reference's horizontal displacement (at least the radius).
    pub x_position: Option<f64>,
    /// Largest error of a driven bubble's mean and RMS vertical hydrodynamic force, relative to
    /// the reference's RMS force.
    pub force: Option<f64>,
    /// Largest RMS over the grains of the distance to the reference's grain, relative to the
    /// reference's RMS displacement at that time.
    pub displacement: Option<f64>,
    /// Largest error of the band's solid fraction over the times, relative to the reference's
    /// largest change of it from the start (at least [`SOLID_FRACTION_FLOOR`]).
    pub solid_fraction: Option<f64>,
    /// Largest error of the broken-bond count over the times, relative to the reference's count
    /// at the window's end (at least one bond).
    pub bonds: Option<f64>,
}

impl Errors {
    /// The largest of all measures that exist: the setting's `error`.
    pub fn max(&self) -> f64 {
        [
            self.x_position,
            self.force,
            self.displacement,
            self.solid_fraction,
            self.bonds,
        ]
        .into_iter()
        .flatten()
        .fold(self.height.max(self.radius).max(self.velocity), f64::max)
    }

    /// The largest of the bubble's three tube measures (height, radius, rise velocity).
    pub fn bubble(&self) -> f64 {
        self.height.max(self.radius).max(self.velocity)
    }
}

/// The reference's own error, estimated by Richardson extrapolation (fractions, like
/// [`Errors`]), and the convergence orders observed for height, radius and velocity (`None`
/// where the three levels do not converge monotonically and order 1 was assumed).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ReferenceError {
    /// The estimated error of the reference against the extrapolated value.
    pub errors: Errors,
    /// The smallest and largest observed orders over the quantities that converge
    /// monotonically (`None` if none does).
    pub observed_order: Option<(f64, f64)>,
    /// How many quantities fell back to order 1.
    pub assumed_order_one: usize,
    /// How many quantities were extrapolated.
    pub quantities: usize,
}

/// The floor of the band solid fraction's error scale: one point of solid fraction (a grain
/// of the largest radius in the band is 0.1–0.2 of it in sand and silt), so that a band whose
/// fraction hardly changes in the window does not divide by almost nothing.
pub const SOLID_FRACTION_FLOOR: f64 = 0.01;

/// The errors of `s` against the reference `r` (the module documentation defines them).
pub fn errors(s: &Samples, r: &Samples) -> Errors {
    let mut e = Errors {
        height: 0.0,
        radius: 0.0,
        velocity: 0.0,
        x_position: None,
        force: None,
        displacement: None,
        solid_fraction: None,
        bonds: None,
    };
    let bigger = |acc: Option<f64>, v: f64| Some(acc.map_or(v, |a: f64| a.max(v)));
    for b in 0..r.height.len().min(s.height.len()) {
        for k in 0..r.height[b].len().min(s.height[b].len()) {
            let risen = (r.height[b][k] - r.height0[b]).abs().max(r.radius0[b]);
            e.height = e
                .height
                .max((s.height[b][k] - r.height[b][k]).abs() / risen);
            e.radius = e
                .radius
                .max((s.radius[b][k] - r.radius[b][k]).abs() / r.radius[b][k]);
        }
        let v = r.rise_velocity[b];
        let scale = v.abs().max(1e-12);
        e.velocity = e.velocity.max((s.rise_velocity[b] - v).abs() / scale);
        // A driven bubble: its horizontal position and its vertical force.
        if !(r.driven.get(b) == Some(&true) && s.driven.get(b) == Some(&true)) {
            continue;
        }
        for k in 0..r.x[b].len().min(s.x[b].len()) {
            let moved = (r.x[b][k] - r.x0[b]).abs().max(r.radius0[b]);
            e.x_position = bigger(e.x_position, (s.x[b][k] - r.x[b][k]).abs() / moved);
        }
        if r.force_rms[b] > 0.0 {
            let d = (s.force_mean[b] - r.force_mean[b])
                .abs()
                .max((s.force_rms[b] - r.force_rms[b]).abs());
            e.force = bigger(e.force, d / r.force_rms[b]);
        }
    }
    if same_packing(s, r) {
        let nt = r.grains.len().min(s.grains.len());
        for k in 0..nt {
            let moved = rms_distance(&r.grains[k], &r.grains0);
            if moved > 0.0 {
                e.displacement = bigger(
                    e.displacement,
                    rms_distance(&s.grains[k], &r.grains[k]) / moved,
                );
            }
        }
        let change = r
            .solid_fraction
            .iter()
            .map(|f| (f - r.solid_fraction0).abs())
            .fold(SOLID_FRACTION_FLOOR, f64::max);
        for k in 0..r.solid_fraction.len().min(s.solid_fraction.len()) {
            e.solid_fraction = bigger(
                e.solid_fraction,
                (s.solid_fraction[k] - r.solid_fraction[k]).abs() / change,
            );
        }
    }
    if r.bonds0 > 0 && s.bonds0 == r.bonds0 {
        let scale = r.broken_bonds.last().copied().unwrap_or(0.0).max(1.0);
        for k in 0..r.broken_bonds.len().min(s.broken_bonds.len()) {
            e.bonds = bigger(
                e.bonds,
                (s.broken_bonds[k] - r.broken_bonds[k]).abs() / scale,
            );
        }
    }
    e
}

/// Whether two runs started from the same grains (same count, centres within 1 nm): only then
/// are their grain measures compared. Runs without grains have none to compare.
pub fn same_packing(a: &Samples, b: &Samples) -> bool {
    !a.grains0.is_empty()
        && a.grains0.len() == b.grains0.len()
        && a.grains0
            .iter()
            .zip(&b.grains0)
            .all(|(p, q)| (p[0] - q[0]).abs() <= 1e-9 && (p[1] - q[1]).abs() <= 1e-9)
}

/// Richardson extrapolation of one quantity from levels at spacings 2h, h, h/2: the
/// extrapolated value and the observed order (`None`: not monotonically converging, order 1
/// assumed).
pub fn richardson(coarse: f64, middle: f64, fine: f64) -> (f64, Option<f64>) {
    let (d1, d2) = (middle - coarse, fine - middle);
    let observed = (d1 * d2 > 0.0 && d2.abs() < d1.abs()).then(|| (d1 / d2).log2().clamp(0.5, 4.0));
    let p = observed.unwrap_or(1.0);
    (fine + d2 / (2f64.powf(p) - 1.0), observed)
}

/// The observed orders and the quantities of a Richardson estimate.
#[derive(Default)]
struct Tally {
    orders: Vec<f64>,
    assumed: usize,
    quantities: usize,
}

impl Tally {
    /// Extrapolates one scalar quantity; without a coarse level, order 1.
    fn take(&mut self, c: Option<f64>, m: f64, f: f64) -> f64 {
        // Without a coarse level, a "coarse" value that gives order 1 exactly.
        let (x, p) = richardson(c.unwrap_or(m - 2.0 * (f - m)), m, f);
        self.count(p.filter(|_| c.is_some()));
        x
    }

    /// Counts one quantity with its observed order (`None`: order 1 assumed).
    fn count(&mut self, p: Option<f64>) {
        self.quantities += 1;
        match p {
            Some(p) => self.orders.push(p),
            None => self.assumed += 1,
        }
    }
}

/// The reference's estimated error from the levels' samples; without the coarse level (it
/// diverged, or there is none) every quantity takes order 1. The grain field at each time is
/// one quantity: every grain is extrapolated with the order observed from the RMS differences
/// of the levels' fields (2h to h against h to h/2).
pub fn reference_error(
    coarse: Option<&Samples>,
    middle: &Samples,
    fine: &Samples,
) -> ReferenceError {
    let mut t = Tally::default();
    let mut extrapolated = fine.clone();
    let pick = |v: &[f64], k: usize| v.get(k).copied();
    for b in 0..fine.height.len() {
        for k in 0..fine.height[b].len() {
            extrapolated.height[b][k] = t.take(
                coarse.map(|c| c.height[b][k]),
                middle.height[b][k],
                fine.height[b][k],
            );
            extrapolated.radius[b][k] = t.take(
                coarse.map(|c| c.radius[b][k]),
                middle.radius[b][k],
                fine.radius[b][k],
            );
        }
        extrapolated.rise_velocity[b] = t.take(
            coarse.map(|c| c.rise_velocity[b]),
            middle.rise_velocity[b],
            fine.rise_velocity[b],
        );
        if fine.driven.get(b) != Some(&true) {
            continue;
        }
        for k in 0..fine.x[b].len() {
            extrapolated.x[b][k] = t.take(
                coarse.and_then(|c| pick(&c.x[b], k)),
                middle.x[b][k],
                fine.x[b][k],
            );
        }
        extrapolated.force_mean[b] = t.take(
            coarse.map(|c| c.force_mean[b]),
            middle.force_mean[b],
            fine.force_mean[b],
        );
        extrapolated.force_rms[b] = t.take(
            coarse.map(|c| c.force_rms[b]),
            middle.force_rms[b],
            fine.force_rms[b],
        );
    }
    if same_packing(middle, fine) {
        let coarse = coarse.filter(|c| same_packing(c, fine));
        for k in 0..fine.grains.len() {
            let d2 = rms_distance(&fine.grains[k], &middle.grains[k]);
            let d1 = coarse.map(|c| rms_distance(&middle.grains[k], &c.grains[k]));
            let p = d1
                .filter(|&d1| d2 > 0.0 && d1 > d2)
                .map(|d1| (d1 / d2).log2().clamp(0.5, 4.0));
            t.count(p);
            let w = 1.0 / (2f64.powf(p.unwrap_or(1.0)) - 1.0);
            for (x, (f, m)) in extrapolated.grains[k]
                .iter_mut()
                .zip(fine.grains[k].iter().zip(&middle.grains[k]))
            {
                *x = [f[0] + w * (f[0] - m[0]), f[1] + w * (f[1] - m[1])];
            }
        }
        for k in 0..fine.solid_fraction.len() {
            extrapolated.solid_fraction[k] = t.take(
                coarse.and_then(|c| pick(&c.solid_fraction, k)),
                middle.solid_fraction[k],
                fine.solid_fraction[k],
            );
        }
    }
    if fine.bonds0 > 0 && middle.bonds0 == fine.bonds0 {
        let coarse = coarse.filter(|c| c.bonds0 == fine.bonds0);
        for k in 0..fine.broken_bonds.len() {
            extrapolated.broken_bonds[k] = t.take(
                coarse.and_then(|c| pick(&c.broken_bonds, k)),
                middle.broken_bonds[k],
                fine.broken_bonds[k],
            );
        }
    }
    let observed_order = (!t.orders.is_empty()).then(|| {
        t.orders
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            })
    });
    ReferenceError {
        errors: errors(fine, &extrapolated),
        observed_order,
        assumed_order_one: t.assumed,
        quantities: t.quantities,
    }
}

/// The indices of the Pareto front of (cost, error) points (both minimised; `None` points are
/// left out): those that no other point matches or beats in both with one strictly better.
pub fn pareto_front(points: &[Option<(f64, f64)>]) -> Vec<usize> {
    (0..points.len())
        .filter(|&i| {
            let Some((c, e)) = points[i] else {
                return false;
            };
            !points.iter().enumerate().any(|(j, p)| {
                j != i && p.is_some_and(|(cj, ej)| cj <= c && ej <= e && (cj < c || ej < e))
            })
        })
        .collect()
}

/// The row of setting `k` from its run, with its errors against the reference's samples and
/// the paper's wall time, where they exist.
pub(super) fn row(
    plan: &Plan,
    k: usize,
    run: &Run,
    reference: Option<&Samples>,
    paper_cost: Option<(f64, Option<f64>)>,
) -> Row {
    let (outcome, wall, cpu) = run;
    let s = &plan.settings[k];
    let l = s
        .scene
        .lattice
        .as_ref()
        .expect("a study scene has a lattice");
    let errors = match (outcome, reference) {
        (Outcome::Ok { samples }, Some(r)) => Some(errors(samples, r)),
        _ => None,
    };
    Row {
        label: s.label.clone(),
        axis: s.axis,
        tau: l.tau,
        dt: l.dt,
        spacing: l.spacing,
        collision: operator_name(l.collision).into(),
        tau_minus_max: l.tau_minus_max,
        markers: match s.scene.ibm.markers {
            Some(n) => n.to_string(),
            None => format!(
                "{}h",
                ebullition_io::output::plot::format_sig(s.scene.ibm.marker_spacing, 3)
            ),
        },
        ibm: ibm_text(&s.scene),
        kernel: kernel_name(s.scene.ibm.kernel).into(),
        steps: planned_steps(plan, k),
        wall_s: *wall,
        cpu_s: *cpu,
        outcome: outcome.clone(),
        errors,
        cost_vs_paper: match (outcome, paper_cost) {
            (Outcome::Ok { .. }, Some((p, _))) => Some(p / wall.max(1e-9)),
            _ => None,
        },
        cost_vs_paper_cpu: match (outcome, paper_cost.and_then(|(_, c)| c), cpu) {
            (Outcome::Ok { .. }, Some(p), Some(c)) => Some(p / c.max(1e-9)),
            _ => None,
        },
        pareto: false,
        reference: k == plan.reference,
    }
}

/// The fluid steps of setting `k` to the window's end.
fn planned_steps(plan: &Plan, k: usize) -> u64 {
    (plan.window / plan.settings[k].scene.dt() - 1e-9)
        .ceil()
        .max(1.0) as u64
}

/// Builds the result rows from the runs (in plan order).
pub(super) fn assemble(plan: &Plan, runs: Vec<Run>) -> StudyResult {
    let samples = |k: usize| match &runs[k].0 {
        Outcome::Ok { samples } => Some(&**samples),
        _ => None,
    };
    let reference = samples(plan.reference);
    // The paper's cost to the window's end (wall and CPU time): its times, or where it
    // diverged its rate up to the divergence times the planned steps.
    let paper_cost = plan
        .settings
        .iter()
        .position(|s| s.axis == Axis::Paper)
        .and_then(|k| {
            let planned = planned_steps(plan, k) as f64;
            let scale = match &runs[k].0 {
                Outcome::Ok { .. } => 1.0,
                Outcome::Diverged { step, .. } if *step > 0 => planned / *step as f64,
                _ => return None,
            };
            Some((runs[k].1 * scale, runs[k].2.map(|c| c * scale)))
        });
    let reference_error = plan
        .levels
        .and_then(|[c, m, f]| Some(reference_error(samples(c), samples(m)?, samples(f)?)));
    let mut rows: Vec<Row> = (0..runs.len())
        .map(|k| row(plan, k, &runs[k], reference, paper_cost))
        .collect();
    let points: Vec<Option<(f64, f64)>> = rows
        .iter()
        .map(|r| {
            r.errors
                .filter(|_| !r.reference)
                .map(|e| (r.wall_s, e.max()))
        })
        .collect();
    for i in pareto_front(&points) {
        rows[i].pareto = true;
    }
    let outcomes: Vec<&Outcome> = runs.iter().map(|r| &r.0).collect();
    StudyResult {
        observables: super::observables::observables(plan, &outcomes),
        seed_statistics: super::observables::seed_statistics(plan, &outcomes),
        scene: plan.scene_name.clone(),
        description: plan.description.clone(),
        window_s: plan.window,
        times_s: plan.times.clone(),
        reference: plan.settings[plan.reference].label.clone(),
        reference_error,
        rows,
    }
}
