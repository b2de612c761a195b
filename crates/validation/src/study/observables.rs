//! Each observable of a study at its three h levels (2h, h, h/2), with the observed order, the
//! Richardson-extrapolated value and an error bar by Roache's grid convergence index.
//!
//! For three solutions f₃ (coarse), f₂, f₁ (fine) at a refinement ratio r (2 here):
//! ε₃₂ = f₃ − f₂ and ε₂₁ = f₂ − f₁. Where they have the same sign the convergence is monotone:
//! p = ln(ε₃₂/ε₂₁)/ln r, f_ext = f₁ + (f₁ − f₂)/(r^p − 1), and the error bar of the finest
//! value is the GCI, F_s |f₁ − f₂|/(r^p − 1) with the safety factor F_s = 1.25 of a three-grid
//! study (Roache 1998; Celik et al. 2008, J. Fluids Eng. 130, 078001). Where they differ in sign
//! the convergence is oscillatory (a 2D bubble's wake sheds vortices), and where they have the
//! same sign but |ε₂₁| ≥ |ε₃₂| the levels move apart (not yet in the asymptotic range): in both
//! cases no order and no extrapolation, and the error bar is the three values' spread,
//! max − min, which is then a lower bound. Where ε₂₁ = 0 the finest two agree and the error
//! bar is 0. Without all three levels only the finest value is
//! reported.

use super::{Outcome, Plan, Samples};
use serde::Serialize;

/// The GCI's safety factor for a study of three grids (Roache).
pub const SAFETY_FACTOR: f64 = 1.25;

/// The refinement ratio of the study's h levels (2h, h, h/2).
pub const REFINEMENT_RATIO: f64 = 2.0;

/// How the three levels converge.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Convergence {
    /// The differences have the same sign: an order, an extrapolation and a GCI.
    Monotone,
    /// The differences change sign: the spread is the error bar.
    Oscillatory,
    /// The differences have the same sign but do not shrink: the spread is the error bar.
    Diverging,
    /// The finest two agree exactly.
    Converged,
    /// A level is missing (it diverged or failed): the finest value only.
    Incomplete,
}

/// One observable at the three h levels.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Observable {
    /// Its name, e.g. `bubble 0 rise velocity` or `band solid fraction at 0.005 s`.
    pub name: String,
    /// Its unit (`m/s`, `N`, `1` for a fraction or a count).
    pub unit: &'static str,
    /// The values at 2h, h and h/2 (`null` where a level did not finish).
    pub levels: [Option<f64>; 3],
    /// The finest level's value.
    pub value: f64,
    /// How the levels converge.
    pub convergence: Convergence,
    /// The observed order p (monotone only).
    pub observed_order: Option<f64>,
    /// The Richardson-extrapolated value (monotone and converged).
    pub extrapolated: Option<f64>,
    /// The error bar of the finest value (same unit): the GCI, or the spread when oscillatory.
    pub error_bar: Option<f64>,
}

/// The grid convergence of one quantity from its values at 2h, h and h/2.
pub fn grid_convergence(coarse: f64, middle: f64, fine: f64) -> Observable {
    let (e32, e21) = (coarse - middle, middle - fine);
    let mut o = Observable {
        name: String::new(),
        unit: "",
        levels: [Some(coarse), Some(middle), Some(fine)],
        value: fine,
        convergence: Convergence::Monotone,
        observed_order: None,
        extrapolated: None,
        error_bar: None,
    };
    if e21 == 0.0 {
        o.convergence = Convergence::Converged;
        o.extrapolated = Some(fine);
        o.error_bar = Some(0.0);
    } else if e32 * e21 > 0.0 && e21.abs() < e32.abs() {
        let p = (e32 / e21).ln() / REFINEMENT_RATIO.ln();
        let gain = REFINEMENT_RATIO.powf(p) - 1.0;
        o.observed_order = Some(p);
        o.extrapolated = Some(fine + (fine - middle) / gain);
        o.error_bar = Some(SAFETY_FACTOR * (fine - middle).abs() / gain);
    } else {
        o.convergence = if e32 * e21 > 0.0 {
            Convergence::Diverging
        } else {
            Convergence::Oscillatory
        };
        let hi = coarse.max(middle).max(fine);
        let lo = coarse.min(middle).min(fine);
        o.error_bar = Some(hi - lo);
    }
    o
}

/// The named scalars of one setting's samples: per bubble the rise velocity, the height and
/// radius at the window's end, the lateral drift from the start and the lid arrival (where it
/// arrived); for a driven bubble the mean and RMS of its vertical hydrodynamic force; with
/// grains the band's solid fraction and the grains' RMS displacement at each time; with bonds
/// the broken bonds at each time; and the fluid's largest |Δρ/ρ|.
pub fn scalars(s: &Samples, times: &[f64]) -> Vec<(String, &'static str, f64)> {
    let mut v = Vec::new();
    let last = |xs: &[f64]| xs.last().copied().unwrap_or(f64::NAN);
    for b in 0..s.height.len() {
        if s.driven.get(b) == Some(&true) {
            v.push((
                format!("bubble {b} mean vertical force"),
                "N",
                s.force_mean[b],
            ));
            v.push((
                format!("bubble {b} RMS vertical force"),
                "N",
                s.force_rms[b],
            ));
        } else {
            v.push((
                format!("bubble {b} rise velocity"),
                "m/s",
                s.rise_velocity[b],
            ));
            v.push((
                format!("bubble {b} height at the end"),
                "m",
                last(&s.height[b]),
            ));
        }
        if let Some(Some(t)) = s.lid_arrival_s.get(b) {
            v.push((format!("bubble {b} lid arrival"), "s", *t));
        }
        v.push((
            format!("bubble {b} radius at the end"),
            "m",
            last(&s.radius[b]),
        ));
        v.push((
            format!("bubble {b} lateral drift at the end"),
            "m",
            last(&s.x[b]) - s.x0[b],
        ));
    }
    let at = |k: usize| {
        times.get(k).map_or(String::new(), |t| {
            format!(" at {} s", ebullition_io::output::plot::format_sig(*t, 3))
        })
    };
    for (k, f) in s.solid_fraction.iter().enumerate() {
        v.push((format!("band solid fraction{}", at(k)), "1", *f));
    }
    for (k, d) in s.grain_rms_displacement.iter().enumerate() {
        v.push((format!("grain RMS displacement{}", at(k)), "m", *d));
    }
    for (k, n) in s.broken_bonds.iter().enumerate() {
        v.push((format!("broken bonds{}", at(k)), "1", *n));
    }
    v.push((
        "largest |Δρ/ρ| of the fluid".into(),
        "1",
        s.max_density_deviation,
    ));
    v
}

/// Every observable of a study at its h levels (empty without levels, or when the finest
/// level did not finish). A quantity the coarser levels do not have (a level with a different
/// packing, bubbles or bonds) takes them as missing.
pub fn observables(plan: &Plan, outcomes: &[&Outcome]) -> Vec<Observable> {
    let Some(levels) = plan.levels else {
        return Vec::new();
    };
    let samples = |k: usize| match outcomes.get(k) {
        Some(Outcome::Ok { samples }) => Some(&**samples),
        _ => None,
    };
    let Some(fine) = samples(levels[2]) else {
        return Vec::new();
    };
    let named: Vec<Vec<(String, &'static str, f64)>> = levels
        .iter()
        .map(|&k| samples(k).map_or_else(Vec::new, |s| scalars(s, &plan.times)))
        .collect();
    scalars(fine, &plan.times)
        .into_iter()
        .map(|(name, unit, f)| {
            let find = |l: usize| {
                named[l]
                    .iter()
                    .find(|(n, ..)| *n == name)
                    .map(|(.., x)| *x)
                    .filter(|x| x.is_finite())
            };
            let mut o = match (find(0), find(1)) {
                (Some(c), Some(m)) if f.is_finite() => grid_convergence(c, m, f),
                (c, m) => Observable {
                    name: String::new(),
                    unit: "",
                    levels: [c, m, Some(f)],
                    value: f,
                    convergence: Convergence::Incomplete,
                    observed_order: None,
                    extrapolated: None,
                    error_bar: None,
                },
            };
            o.name = name;
            o.unit = unit;
            o
        })
        .collect()
}

/// One observable over the packing seeds of the base point: its mean and a 95 % confidence
/// interval of the mean, t₀.₉₇₅(n − 1) s/√n (Student's t, s the sample standard deviation).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SeedStatistic {
    /// The observable's name, as in [`Observable::name`].
    pub name: String,
    /// Its unit.
    pub unit: &'static str,
    /// The seeds it was measured with, in plan order (the base's first).
    pub seeds: Vec<u64>,
    /// Its value at each seed.
    pub values: Vec<f64>,
    /// The mean over the seeds.
    pub mean: f64,
    /// The sample standard deviation over the seeds.
    pub std: f64,
    /// The half-width of the 95 % confidence interval of the mean.
    pub ci95: f64,
}

/// Student's t at 0.975 for 1 … 10 degrees of freedom.
const T_975: [f64; 10] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
];

/// The mean and 95 % confidence interval of `values` (at least two).
pub fn mean_ci95(values: &[f64]) -> Option<(f64, f64, f64)> {
    let n = values.len();
    if n < 2 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    let std = var.sqrt();
    let t = T_975.get(n - 2).copied().unwrap_or(1.96);
    Some((mean, std, t * std / (n as f64).sqrt()))
}

/// Every observable of the base point over its packing seeds (the base and the [`Axis::Seed`]
/// settings that finished); empty without seed settings. The grains' observables count only
/// in the aggregate (the band's solid fraction, the RMS displacement, the broken bonds), which
/// every packing has.
///
/// [`Axis::Seed`]: super::Axis::Seed
pub fn seed_statistics(plan: &Plan, outcomes: &[&Outcome]) -> Vec<SeedStatistic> {
    let runs: Vec<(u64, &Samples)> = plan
        .settings
        .iter()
        .zip(outcomes)
        .filter(|(s, _)| matches!(s.axis, super::Axis::Base | super::Axis::Seed))
        .filter_map(|(s, o)| match o {
            Outcome::Ok { samples } => Some((s.scene.packing.as_ref()?.seed, &**samples)),
            _ => None,
        })
        .collect();
    if runs.len() < 2 || !plan.settings.iter().any(|s| s.axis == super::Axis::Seed) {
        return Vec::new();
    }
    let named: Vec<Vec<(String, &'static str, f64)>> =
        runs.iter().map(|(_, s)| scalars(s, &plan.times)).collect();
    named[0]
        .iter()
        .filter_map(|(name, unit, _)| {
            let (seeds, values): (Vec<u64>, Vec<f64>) = runs
                .iter()
                .zip(&named)
                .filter_map(|((seed, _), n)| {
                    n.iter()
                        .find(|(m, ..)| m == name)
                        .map(|(.., v)| (*seed, *v))
                        .filter(|(_, v)| v.is_finite())
                })
                .unzip();
            let (mean, std, ci95) = mean_ci95(&values)?;
            Some(SeedStatistic {
                name: name.clone(),
                unit,
                seeds,
                values,
                mean,
                std,
                ci95,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f = 1 + h²: order 2, the exact limit, and a GCI of 1.25 |f₁ − f₂|/3.
    #[test]
    fn a_second_order_sequence_extrapolates_to_its_limit() {
        let f = |h: f64| 1.0 + h * h;
        let o = grid_convergence(f(0.4), f(0.2), f(0.1));
        assert_eq!(o.convergence, Convergence::Monotone);
        assert!((o.observed_order.unwrap() - 2.0).abs() < 1e-12);
        assert!((o.extrapolated.unwrap() - 1.0).abs() < 1e-12);
        let gci = 1.25 * (f(0.1) - f(0.2)).abs() / 3.0;
        assert!((o.error_bar.unwrap() - gci).abs() < 1e-15);
        // The error bar covers the true error of the finest value.
        assert!(o.error_bar.unwrap() >= (f(0.1) - 1.0).abs());
    }

    /// Values that go up and down, or move apart: no order, no extrapolation, the spread as error
    /// bar.
    #[test]
    fn an_oscillating_sequence_takes_its_spread() {
        let o = grid_convergence(0.148, 0.116, 0.148);
        assert_eq!(o.convergence, Convergence::Oscillatory);
        assert_eq!((o.observed_order, o.extrapolated), (None, None));
        assert!((o.error_bar.unwrap() - 0.032).abs() < 1e-15);
        let apart = grid_convergence(5.0, 4.0, 3.0);
        assert_eq!(apart.convergence, Convergence::Diverging);
        assert_eq!((apart.observed_order, apart.error_bar), (None, Some(2.0)));
        let same = grid_convergence(2.0, 1.0, 1.0);
        assert_eq!(same.convergence, Convergence::Converged);
        assert_eq!(same.error_bar, Some(0.0));
    }

    /// Five values: the mean, the sample standard deviation and t(4) = 2.776 of it over √5.
    #[test]
    fn the_confidence_interval_is_students() {
        let (mean, std, ci) = mean_ci95(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!(mean, 3.0);
        assert!((std - 2.5f64.sqrt()).abs() < 1e-15);
        assert!((ci - 2.776 * 2.5f64.sqrt() / 5f64.sqrt()).abs() < 1e-12);
        assert!(mean_ci95(&[1.0]).is_none());
    }

    /// A first-order sequence (the tube's early acceleration, 0.1277, 0.1347, 0.1382 m/s at
    /// R = 5, 10, 20 h): order ≈ 1 and the limit about 0.1417.
    #[test]
    fn the_tubes_first_order_acceleration() {
        let o = grid_convergence(0.1277, 0.1347, 0.1382);
        let p = o.observed_order.unwrap();
        assert!((p - 1.0).abs() < 0.01, "{p}");
        let x = o.extrapolated.unwrap();
        assert!((x - 0.1417).abs() < 2e-4, "{x}");
    }
}
