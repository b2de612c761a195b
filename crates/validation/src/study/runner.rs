//! Running a study: each setting to the window's end, sampling its bodies on the way.

use super::errors::{assemble, row};
use super::{Outcome, Plan, Row, Run, Samples, Setting, StudyResult};
use ebullition_coupling::{BubbleRecord, GrainRecord, Simulation, SimulationError, measure};
use ebullition_io::scene::{self, Scene};
use std::time::Instant;

/// What a study reports while it runs: a front end's progress display (`()` shows nothing).
pub trait StudyObserver {
    /// Setting `k` of `n` (counted in run order) starts.
    fn start(&self, _k: usize, _n: usize, _label: &str) {}
    /// `done` of `total` work units (cell updates to the window's end) are done.
    fn update(&self, _done: f64, _total: f64) {}
    /// Setting `k` of `n` finished with `outcome` after `wall_s` seconds.
    fn finished(&self, _k: usize, _n: usize, _label: &str, _outcome: &Outcome, _wall_s: f64) {}
}

impl StudyObserver for () {}

/// Runs every setting of `plan` (on the current rayon pool) and measures them, telling
/// `progress` how far it is. The settings run cheapest first (by cell updates
/// to the window's end), so a study cut short has its cheap settings; the rows keep plan order.
pub fn run_plan(plan: &Plan, progress: &dyn StudyObserver) -> StudyResult {
    run_plan_with(plan, progress, |_, _| {})
}

/// [`run_plan`], calling `done(k, row)` with the index and the finished row (without errors
/// and front, which need the other runs) of each setting as soon as it has run.
pub fn run_plan_with(
    plan: &Plan,
    bar: &dyn StudyObserver,
    mut done_one: impl FnMut(usize, &Row),
) -> StudyResult {
    let work: Vec<f64> = plan
        .settings
        .iter()
        .map(|s| work_units(s, plan.window))
        .collect();
    let total: f64 = work.iter().sum();
    let mut order: Vec<usize> = (0..plan.settings.len()).collect();
    order.sort_by(|&a, &b| work[a].total_cmp(&work[b]));
    let mut done = 0.0;
    let mut runs: Vec<Option<Run>> = vec![None; plan.settings.len()];
    for (n, &k) in order.iter().enumerate() {
        let s = &plan.settings[k];
        bar.start(n, plan.settings.len(), &s.label);
        let cpu0 = process_cpu_s();
        let (outcome, wall) = run_setting(s, plan, |fraction| {
            bar.update(done + fraction * work[k], total);
        });
        let cpu = process_cpu_s().zip(cpu0).map(|(b, a)| b - a);
        done += work[k];
        bar.update(done, total);
        bar.finished(n, plan.settings.len(), &s.label, &outcome, wall);
        let run = (outcome, wall, cpu);
        done_one(k, &row(plan, k, &run, None, None));
        runs[k] = Some(run);
    }
    assemble(
        plan,
        runs.into_iter()
            .map(|r| r.expect("every setting ran"))
            .collect(),
    )
}

/// The relative cost of a setting, for the progress bar: cell updates to the window's end.
fn work_units(s: &Setting, window: f64) -> f64 {
    let (nx, ny) = s.scene.lattice_size().unwrap_or((1, 1));
    (nx * ny) as f64 * (window / s.scene.dt()).ceil()
}

/// Runs one setting to the window's end, sampling the bodies ([`Samples`]); returns the outcome
/// and the wall time. `tick` gets the fraction of the steps done, now and then.
pub fn run_setting(s: &Setting, plan: &Plan, mut tick: impl FnMut(f64)) -> (Outcome, f64) {
    let t0 = Instant::now();
    let mut sim = match Simulation::from_scene(&s.scene) {
        Ok(sim) => sim,
        Err(e) => {
            return (
                Outcome::Failed {
                    message: e.to_string(),
                },
                t0.elapsed().as_secs_f64(),
            );
        }
    };
    let dt = sim.dt_s();
    let end = (plan.window / dt - 1e-9).ceil().max(1.0) as u64;
    let nt = plan.times.len();
    let first = sim.bubble_records();
    let nb = first.len();
    let driven: Vec<bool> = (0..nb)
        .map(|b| {
            s.scene
                .bubble
                .get(b)
                .is_some_and(|e| e.drive == scene::DriveKind::VerticalVelocity)
        })
        .collect();
    let any_driven = driven.iter().any(|&d| d);
    let grains_first = sim.grain_records();
    let band = path_band(&s.scene, &grains_first);
    let bonds0 = sim.intact_bonds().len();
    let mut height = vec![Vec::with_capacity(nt); nb];
    let mut radius = vec![Vec::with_capacity(nt); nb];
    let mut xs = vec![Vec::with_capacity(nt); nb];
    let mut grains: Vec<Vec<[f64; 2]>> = Vec::with_capacity(nt);
    let mut prev: Vec<BubbleRecord> = first.clone();
    let mut prev_grains: Vec<GrainRecord> = grains_first.clone();
    let mut prev_t = sim.time_s();
    // ∫ fy dt, ∫ fy² dt and the time they cover, per bubble, over [first time, last time].
    let (f_lo, f_hi) = (plan.times[0], plan.times[nt - 1]);
    let mut f_int = vec![0.0; nb];
    let mut f2_int = vec![0.0; nb];
    let mut f_time = 0.0;
    let mut next = 0;
    let lid = s.scene.domain.height;
    let mut lid_arrival: Vec<Option<f64>> = vec![None; nb];
    let mut max_density_deviation: f64 = 0.0;
    let rho_f = s.scene.fluid.density;
    while sim.step_count() < end {
        if let Err(e) = sim.step() {
            let wall = t0.elapsed().as_secs_f64();
            return match e {
                SimulationError::Diverged { step, time_s, .. } => (
                    Outcome::Diverged {
                        step,
                        time_s,
                        message: e.to_string(),
                    },
                    wall,
                ),
                other => (
                    Outcome::Failed {
                        message: other.to_string(),
                    },
                    wall,
                ),
            };
        }
        let t = sim.time_s();
        // The bubbles' records, once a step where the lid or the force needs them.
        let w = (t.min(f_hi) - prev_t.max(f_lo)).max(0.0);
        let lid_pending = lid_arrival.iter().any(Option::is_none);
        if lid_pending || (any_driven && w > 0.0) {
            let records = sim.bubble_records();
            for (b, r) in records.iter().enumerate() {
                if lid_arrival[b].is_none() && r.y + 2.0 * r.radius >= lid {
                    lid_arrival[b] = Some(t);
                }
                // The force held over the step (prev_t, t], weighted by its overlap with the
                // interval.
                if any_driven && w > 0.0 {
                    f_int[b] += w * r.fy_hydro;
                    f2_int[b] += w * r.fy_hydro * r.fy_hydro;
                }
            }
            if any_driven && w > 0.0 {
                f_time += w;
            }
        }
        if (sim.step_count().is_multiple_of(super::DENSITY_SAMPLE_STEPS) || sim.step_count() == end)
            && let Some(f) = sim.fluid_fields()
        {
            max_density_deviation = max_density_deviation.max(f.max_density_deviation(rho_f));
        }
        if next < nt && t + dt >= plan.times[next] {
            let cur = sim.bubble_records();
            let cur_grains = sim.grain_records();
            while next < nt && t >= plan.times[next] - 1e-12 * dt {
                let w = ((plan.times[next] - prev_t) / (t - prev_t)).clamp(0.0, 1.0);
                let lerp = |a: f64, b: f64| a + w * (b - a);
                for b in 0..nb {
                    height[b].push(lerp(prev[b].y, cur[b].y));
                    radius[b].push(lerp(prev[b].radius, cur[b].radius));
                    xs[b].push(lerp(prev[b].x, cur[b].x));
                }
                grains.push(
                    prev_grains
                        .iter()
                        .zip(&cur_grains)
                        .map(|(p, c)| [lerp(p.x, c.x), lerp(p.y, c.y)])
                        .collect(),
                );
                next += 1;
            }
            prev = cur;
            prev_grains = cur_grains;
        }
        prev_t = t;
        if sim.step_count().is_multiple_of(64) {
            tick(sim.step_count() as f64 / end as f64);
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    // Times at or past the last step (rounding) take the last state.
    if next < nt {
        let cur = sim.bubble_records();
        for b in 0..nb {
            while height[b].len() < nt {
                height[b].push(cur[b].y);
                radius[b].push(cur[b].radius);
                xs[b].push(cur[b].x);
            }
        }
        let cur_grains: Vec<[f64; 2]> = sim.grain_records().iter().map(|g| [g.x, g.y]).collect();
        while grains.len() < nt {
            grains.push(cur_grains.clone());
        }
    }
    let span = plan.times[nt - 1] - plan.times[0];
    let rise_velocity = (0..nb)
        .map(|b| {
            if span > 0.0 {
                (height[b][nt - 1] - height[b][0]) / span
            } else {
                0.0
            }
        })
        .collect();
    let grains0: Vec<[f64; 2]> = grains_first.iter().map(|g| [g.x, g.y]).collect();
    let has_grains = !grains0.is_empty();
    let at = |pos: &[[f64; 2]]| -> Vec<GrainRecord> {
        grains_first
            .iter()
            .zip(pos)
            .map(|(g, p)| GrainRecord {
                x: p[0],
                y: p[1],
                ..*g
            })
            .collect()
    };
    let breakages = sim.breakages();
    let samples = Samples {
        height,
        radius,
        height0: first.iter().map(|b| b.y).collect(),
        radius0: first.iter().map(|b| b.radius).collect(),
        rise_velocity,
        driven,
        x: xs,
        x0: first.iter().map(|b| b.x).collect(),
        force_mean: f_int
            .iter()
            .map(|f| if f_time > 0.0 { f / f_time } else { 0.0 })
            .collect(),
        force_rms: f2_int
            .iter()
            .map(|f| {
                if f_time > 0.0 {
                    (f / f_time).sqrt()
                } else {
                    0.0
                }
            })
            .collect(),
        grain_rms_displacement: if has_grains {
            grains.iter().map(|g| rms_distance(g, &grains0)).collect()
        } else {
            Vec::new()
        },
        solid_fraction0: band.map_or(0.0, |b| measure::solid_fraction(&grains_first, &b)),
        solid_fraction: match band {
            Some(b) => grains
                .iter()
                .map(|g| measure::solid_fraction(&at(g), &b))
                .collect(),
            None => Vec::new(),
        },
        bonds0,
        broken_bonds: if bonds0 > 0 {
            plan.times
                .iter()
                .map(|&t| breakages.iter().filter(|b| b.time_s <= t).count() as f64)
                .collect()
        } else {
            Vec::new()
        },
        grains: if has_grains { grains } else { Vec::new() },
        grains0,
        lid_arrival_s: lid_arrival,
        max_density_deviation,
    };
    (
        Outcome::Ok {
            samples: Box::new(samples),
        },
        wall,
    )
}

/// The band ahead of the scene's first bubble in which the solid fraction is measured: from the
/// bubble's top at the start up to twice the largest grain radius above it, the bubble's
/// radius plus twice the largest grain radius either side of its centre line (the path band of
/// docs/scenarios.md, started at the bubble). `None` without grains or bubbles.
pub fn path_band(scene: &Scene, grains: &[GrainRecord]) -> Option<measure::Band> {
    let b = scene.bubble.first()?;
    let r_max = grains.iter().map(|g| g.radius).fold(0.0, f64::max);
    (r_max > 0.0).then(|| {
        measure::Band::vertical(
            b.x,
            b.radius + 2.0 * r_max,
            b.y + b.radius,
            b.y + b.radius + 2.0 * r_max,
        )
    })
}

/// The RMS over the points of the distance between `a[g]` and `b[g]` (m); 0 for none.
pub fn rms_distance(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    let n = a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let sum: f64 = a
        .iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
        .sum();
    (sum / n as f64).sqrt()
}

/// The CPU time (s, user + system, all threads) this process has used so far, from
/// `/proc/self/stat` (Linux; clock ticks of 10 ms, the kernel's `USER_HZ`); `None` elsewhere.
pub fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name, which is in parentheses and may contain spaces.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the whole line: 12 and 13 after the name.
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}
