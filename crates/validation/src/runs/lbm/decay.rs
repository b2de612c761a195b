//! Decaying and unsteady periodic flows: the Taylor–Green vortex and the doubly periodic shear
//! layer.

use ebullition_lbm::collision::Collision;
use ebullition_lbm::error::LbmError;
use ebullition_lbm::lattice::{Guard, Lattice, LatticeConfig, NonEquilibrium, Storage};
use std::f64::consts::PI;

/// Settings of a Taylor–Green vortex decay.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaylorGreen {
    /// Cells per side (the box is one wavelength, k = 2π/n).
    pub n: usize,
    /// Relaxation time τ (τ⁺).
    pub tau: f64,
    /// Collision operator.
    pub collision: Collision,
    /// Initial velocity amplitude U₀, lattice units.
    pub u0: f64,
    /// Start of the fit window, steps.
    pub fit_from: u64,
    /// End of the fit window (the run's length), steps.
    pub fit_to: u64,
    /// Number of samples over the fit window (≥ 2).
    pub samples: usize,
    /// Initialise the non-equilibrium part from the velocity gradient.
    pub neq: NonEquilibrium,
    /// How the populations are stored (in place).
    pub storage: Storage,
}

impl TaylorGreen {
    /// The decay time 1/(2νk²) of the velocity amplitude, steps.
    pub fn decay_time(n: usize, tau: f64) -> f64 {
        let k = 2.0 * PI / n as f64;
        1.0 / (2.0 * (tau - 0.5) / 3.0 * k * k)
    }
}

/// Result of a Taylor–Green run.
#[derive(Clone, Debug, PartialEq)]
pub struct DecayResult {
    /// Fitted decay rate of the velocity amplitude, 1/step (NaN if the run diverged).
    pub rate: f64,
    /// Exact rate 2νk².
    pub rate_exact: f64,
    /// Largest |u| seen at the samples, over U₀.
    pub max_speed_ratio: f64,
    /// `None` when the run stayed bounded; the divergence error otherwise.
    pub diverged: Option<LbmError>,
    /// Effective magic parameter.
    pub magic: f64,
}

impl DecayResult {
    /// |rate − exact| / exact.
    pub fn relative_error(&self) -> f64 {
        (self.rate - self.rate_exact).abs() / self.rate_exact
    }
}

/// A doubly periodic Taylor–Green vortex, u = U₀ (−cos kx sin ky, sin kx cos ky), with its
/// pressure p = −ρ₀U₀²/4 (cos 2kx + cos 2ky) in the initial density. The amplitude (projection of
/// u on the mode) decays as e^{−2νk²t}; the rate is fitted by least squares to ln A over the
/// window. Divergence is reported, not raised.
pub fn taylor_green(s: TaylorGreen) -> Result<DecayResult, LbmError> {
    let n = s.n;
    let config = LatticeConfig::new(n, n, s.tau)
        .with_collision(s.collision)
        .with_storage(s.storage);
    let mut lattice = Lattice::new(config)?;
    let k = 2.0 * PI / n as f64;
    let cells = n * n;
    let mut rho = vec![0.0; cells];
    let mut ux = vec![0.0; cells];
    let mut uy = vec![0.0; cells];
    let mut mode_x = vec![0.0; cells];
    let mut mode_y = vec![0.0; cells];
    for j in 0..n {
        for i in 0..n {
            let c = i + n * j;
            let (x, y) = (k * (i as f64 + 0.5), k * (j as f64 + 0.5));
            mode_x[c] = -x.cos() * y.sin();
            mode_y[c] = x.sin() * y.cos();
            ux[c] = s.u0 * mode_x[c];
            uy[c] = s.u0 * mode_y[c];
            rho[c] = 1.0 - 3.0 * s.u0 * s.u0 / 4.0 * ((2.0 * x).cos() + (2.0 * y).cos());
        }
    }
    lattice.initialise(&rho, &ux, &uy, s.neq)?;
    let norm: f64 = mode_x.iter().zip(&mode_y).map(|(a, b)| a * a + b * b).sum();
    let samples = s.samples.max(2);
    let times: Vec<u64> = (0..samples)
        .map(|m| s.fit_from + (s.fit_to - s.fit_from) * m as u64 / (samples as u64 - 1))
        .collect();
    let mut logs = Vec::with_capacity(samples);
    let mut max_ratio: f64 = 0.0;
    let guard = Guard {
        every: 500,
        mach_limit: 0.5,
    };
    let mut diverged = None;
    for &t in &times {
        let todo = t - lattice.step_count();
        if let Err(e) = lattice.advance(todo, guard) {
            diverged = Some(e);
            break;
        }
        lattice.macroscopic(&mut rho, &mut ux, &mut uy);
        let amp: f64 = (0..cells)
            .map(|c| ux[c] * mode_x[c] + uy[c] * mode_y[c])
            .sum::<f64>()
            / norm;
        let vmax = ux
            .iter()
            .zip(&uy)
            .map(|(a, b)| (a * a + b * b).sqrt())
            .fold(0.0, f64::max);
        max_ratio = max_ratio.max(vmax / s.u0);
        if !amp.is_finite() || amp <= 0.0 {
            diverged = Some(LbmError::Unstable {
                step: lattice.step_count(),
                i: 0,
                j: 0,
                quantity: ebullition_lbm::error::Quantity::NotFinite,
            });
            break;
        }
        logs.push((t as f64, amp.ln()));
    }
    let rate = if diverged.is_some() {
        f64::NAN
    } else {
        -least_squares_slope(&logs)
    };
    let nu = lattice.nu_lattice();
    Ok(DecayResult {
        rate,
        rate_exact: 2.0 * nu * k * k,
        max_speed_ratio: max_ratio,
        diverged,
        magic: lattice.effective_magic(),
    })
}

/// Slope of the least-squares line through (t, y).
fn least_squares_slope(points: &[(f64, f64)]) -> f64 {
    let m = points.len() as f64;
    let (st, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (t, y)| (a + t, b + y));
    let (mt, my) = (st / m, sy / m);
    let (num, den) = points.iter().fold((0.0, 0.0), |(a, b), (t, y)| {
        (a + (t - mt) * (y - my), b + (t - mt) * (t - mt))
    });
    num / den
}

/// Result of a doubly periodic shear layer.
#[derive(Clone, Debug, PartialEq)]
pub struct ShearLayerResult {
    /// Steps run (fewer than asked if it diverged).
    pub steps: u64,
    /// Largest |u| at the end over U (NaN if diverged).
    pub max_speed_ratio: f64,
    /// `None` if bounded; the divergence error otherwise.
    pub diverged: Option<LbmError>,
}

/// The doubly periodic shear layer of Minion & Brown (1997): u_x = U tanh(κ(y/L − ¼)) for
/// y ≤ L/2 and U tanh(κ(¾ − y/L)) above, u_y = U δ sin(2π(x/L + ¼)), on n × n cells, run for
/// `turnovers` times L/U. Bounded or not is the result; divergence is reported, not raised.
pub fn shear_layer(
    n: usize,
    tau: f64,
    collision: Collision,
    kappa: f64,
    delta: f64,
    u: f64,
    turnovers: f64,
) -> Result<ShearLayerResult, LbmError> {
    let mut lattice = Lattice::new(LatticeConfig::new(n, n, tau).with_collision(collision))?;
    let l = n as f64;
    let cells = n * n;
    let rho = vec![1.0; cells];
    let mut ux = vec![0.0; cells];
    let mut uy = vec![0.0; cells];
    for j in 0..n {
        for i in 0..n {
            let (x, y) = ((i as f64 + 0.5) / l, (j as f64 + 0.5) / l);
            let c = i + n * j;
            ux[c] = if y <= 0.5 {
                u * (kappa * (y - 0.25)).tanh()
            } else {
                u * (kappa * (0.75 - y)).tanh()
            };
            uy[c] = u * delta * (2.0 * PI * (x + 0.25)).sin();
        }
    }
    lattice.initialise(&rho, &ux, &uy, NonEquilibrium::FromVelocityGradient)?;
    let steps = (turnovers * l / u).ceil() as u64;
    let guard = Guard {
        every: 200,
        mach_limit: 0.5,
    };
    let outcome = lattice.advance(steps, guard);
    let (_, ux, uy) = lattice.fields();
    let vmax = ux
        .iter()
        .zip(&uy)
        .map(|(a, b)| (a * a + b * b).sqrt())
        .fold(0.0, f64::max);
    Ok(ShearLayerResult {
        steps: lattice.step_count(),
        max_speed_ratio: if outcome.is_ok() { vmax / u } else { f64::NAN },
        diverged: outcome.err(),
    })
}
