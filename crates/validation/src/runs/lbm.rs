//! The lattice Boltzmann validation runs: each builds a lattice, runs it and returns the measured
//! figures together with the reference they are compared with; tolerances are the caller's.

use ebullition_lbm::boundary::{EdgeKind, Edges, InflowProfile};
use ebullition_lbm::collision::Collision;
use ebullition_lbm::error::LbmError;
use ebullition_lbm::lattice::{Guard, Lattice, LatticeConfig, NonEquilibrium, Streaming};
use std::f64::consts::PI;

mod decay;

pub use decay::{DecayResult, ShearLayerResult, TaylorGreen, shear_layer, taylor_green};

/// Steps for the slowest diffusive mode of a channel of `n` cells across to decay by e^{−40}
/// (40 e-folds take any start-up error far below round-off).
fn steady_steps(n: usize, nu: f64) -> u64 {
    (40.0 * (n * n) as f64 / (PI * PI * nu)).ceil() as u64 + 100
}

/// Result of a channel flow: the measured profile across and the reference profile.
#[derive(Clone, Debug, PartialEq)]
pub struct ProfileResult {
    /// Measured u_x at the cell centres y = j + ½.
    pub measured: Vec<f64>,
    /// Reference u_x at the same points.
    pub reference: Vec<f64>,
    /// Scale used to make errors relative (wall speed, or centre-line speed).
    pub scale: f64,
    /// Steps taken (0 for a direct stationary solve).
    pub steps: u64,
    /// The effective magic parameter Λ of the run.
    pub magic: f64,
}

impl ProfileResult {
    /// max_j |measured − reference| / scale.
    pub fn max_relative_error(&self) -> f64 {
        self.measured
            .iter()
            .zip(&self.reference)
            .map(|(m, r)| (m - r).abs())
            .fold(0.0, f64::max)
            / self.scale
    }
}

/// Plane Couette flow: periodic in x, wall at rest at y = 0, wall moving with `u_wall` (lattice
/// units) at y = n, run from rest to steady state. Reference: u = u_wall y/n, which half-way
/// bounce-back reproduces exactly for every operator and τ.
pub fn couette(
    n: usize,
    tau: f64,
    collision: Collision,
    u_wall: f64,
) -> Result<ProfileResult, LbmError> {
    let edges = Edges {
        top: EdgeKind::MovingWall {
            velocity: [u_wall, 0.0],
        },
        ..Edges::channel_x()
    };
    let mut lattice = Lattice::new(
        LatticeConfig::new(1, n, tau)
            .with_collision(collision)
            .with_edges(edges),
    )?;
    let steps = steady_steps(n, lattice.nu_lattice());
    lattice.advance(steps, Guard::default())?;
    let (_, ux, _) = lattice.fields();
    Ok(ProfileResult {
        reference: (0..n)
            .map(|j| u_wall * (j as f64 + 0.5) / n as f64)
            .collect(),
        measured: ux,
        scale: u_wall.abs(),
        steps,
        magic: lattice.effective_magic(),
    })
}

/// How [`poiseuille`] reaches the steady state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SteadyMethod {
    /// Step from rest until the slowest mode has decayed by e^{−40}.
    FromRest,
    /// Step from rest for this many steps.
    Steps(u64),
    /// Solve the stationary lattice equations f* = Φ(f*) directly (Newton, with the total mass
    /// fixed), Φ being one step of this crate's kernel. For τ → ½, where stepping from rest
    /// would take ~1e7 steps.
    Direct,
}

/// The discrete steady state of a force-driven channel with half-way bounce-back walls at y = 0
/// and y = n (He et al. 1997; Ginzburg & d'Humières 2003): the exact parabola
/// u(y) = g y (n − y)/(2ν) plus a uniform slip g (16Λ − 3)/(24ν), Λ the effective magic parameter
/// (BGK: (τ − ½)²). Zero slip at Λ = 3/16.
pub fn poiseuille_discrete(n: usize, nu: f64, g: f64, magic: f64) -> Vec<f64> {
    let h = n as f64;
    let slip = g * (16.0 * magic - 3.0) / (24.0 * nu);
    (0..n)
        .map(|j| {
            let y = j as f64 + 0.5;
            g * y * (h - y) / (2.0 * nu) + slip
        })
        .collect()
}

/// Force-driven Poiseuille flow between walls at y = 0 and y = n (periodic in x, one cell long),
/// acceleration `g` (force density g ρ₀), compared with [`poiseuille_discrete`]. The scale of the
/// result is the centre-line speed g n²/(8ν).
pub fn poiseuille(
    n: usize,
    tau: f64,
    collision: Collision,
    g: f64,
    method: SteadyMethod,
) -> Result<ProfileResult, LbmError> {
    let config = LatticeConfig::new(1, n, tau)
        .with_collision(collision)
        .with_edges(Edges::channel_x())
        .with_force([g, 0.0]);
    // The direct solve needs a step that maps the stored populations into the same layout:
    // the two-lattice kernel's (in place, each step changes the layout; the bits are the same).
    let config = match method {
        SteadyMethod::Direct => config.with_streaming(Streaming::TwoLattice),
        _ => config,
    };
    let mut lattice = Lattice::new(config)?;
    let nu = lattice.nu_lattice();
    let steps = match method {
        SteadyMethod::FromRest | SteadyMethod::Steps(_) => {
            let s = match method {
                SteadyMethod::Steps(s) => s,
                _ => steady_steps(n, nu),
            };
            lattice.advance(s, Guard::default())?;
            s
        }
        SteadyMethod::Direct => {
            solve_stationary(&mut lattice)?;
            0
        }
    };
    let (_, ux, _) = lattice.fields();
    let magic = lattice.effective_magic();
    Ok(ProfileResult {
        measured: ux,
        reference: poiseuille_discrete(n, nu, g, magic),
        scale: g * (n * n) as f64 / (8.0 * nu),
        steps,
        magic,
    })
}

/// Solves the stationary lattice equations f* = Φ(f*) of a small lattice by Newton's method, Φ
/// being one step of the kernel. The Jacobian is formed by central differences of Φ (which is
/// close to affine, so they are accurate to round-off); the mass direction, along which the
/// fixed point is not unique, is pinned by keeping Σ f* fixed (a bordered system). Returns the
/// final residual max |Φ(f*) − f*|.
///
/// Meant for lattices of at most a few hundred cells (the system is dense, 9n unknowns), on
/// the two-lattice kernel ([`Streaming::TwoLattice`]), whose step maps its stored populations
/// into the same layout.
pub fn solve_stationary(lattice: &mut Lattice) -> Result<f64, LbmError> {
    let m = lattice.stored_populations().len();
    let step = lattice.step_count();
    // One fused step from the stored populations `x`, the step counter held (a non-finite
    // iterate is refused: the solve diverged).
    let phi = |lat: &mut Lattice, x: &[f64]| -> Result<Vec<f64>, LbmError> {
        lat.restore_populations(x, step)?;
        lat.step();
        Ok(lat.stored_populations().to_vec())
    };
    let mut x = lattice.stored_populations().to_vec();
    let mut residual = f64::INFINITY;
    for _ in 0..12 {
        let fx = phi(lattice, &x)?;
        let r: Vec<f64> = fx.iter().zip(&x).map(|(a, b)| a - b).collect();
        residual = r.iter().fold(0.0, |a, v| a.max(v.abs()));
        if residual < 1e-17 {
            break;
        }
        // Bordered system [[I − J, 1], [1ᵀ, 0]] [δ; λ] = [r; 0].
        let dim = m + 1;
        let mut a = vec![0.0; dim * dim];
        let eps = 1e-6;
        let mut xp = x.clone();
        for c in 0..m {
            xp[c] = x[c] + eps;
            let plus = phi(lattice, &xp)?;
            xp[c] = x[c] - eps;
            let minus = phi(lattice, &xp)?;
            xp[c] = x[c];
            for row in 0..m {
                let jac = (plus[row] - minus[row]) / (2.0 * eps);
                a[row * dim + c] = if row == c { 1.0 - jac } else { -jac };
            }
        }
        for k in 0..m {
            a[k * dim + m] = 1.0;
            a[m * dim + k] = 1.0;
        }
        let mut b: Vec<f64> = r.clone();
        b.push(0.0);
        gauss_solve(&mut a, &mut b, dim);
        for k in 0..m {
            x[k] += b[k];
        }
    }
    if !residual.is_finite() {
        return Err(LbmError::Unstable {
            step: lattice.step_count(),
            i: 0,
            j: 0,
            quantity: ebullition_lbm::error::Quantity::NotFinite,
        });
    }
    lattice.restore_populations(&x, step)?;
    Ok(residual)
}

/// Gaussian elimination with partial pivoting on a dense row-major `dim × dim` system; the
/// solution replaces `b`.
fn gauss_solve(a: &mut [f64], b: &mut [f64], dim: usize) {
    for col in 0..dim {
        let piv = (col..dim)
            .max_by(|&p, &q| a[p * dim + col].abs().total_cmp(&a[q * dim + col].abs()))
            .unwrap_or(col);
        if piv != col {
            for k in 0..dim {
                a.swap(col * dim + k, piv * dim + k);
            }
            b.swap(col, piv);
        }
        let d = a[col * dim + col];
        if d == 0.0 {
            continue;
        }
        for row in col + 1..dim {
            let factor = a[row * dim + col] / d;
            if factor != 0.0 {
                for k in col..dim {
                    a[row * dim + k] -= factor * a[col * dim + k];
                }
                b[row] -= factor * b[col];
            }
        }
    }
    for col in (0..dim).rev() {
        let mut s = b[col];
        for k in col + 1..dim {
            s -= a[col * dim + k] * b[k];
        }
        let d = a[col * dim + col];
        b[col] = if d == 0.0 { 0.0 } else { s / d };
    }
}

/// A closed box of nx × ny cells in the gravity-in-fluid mode, started from the exact discrete
/// hydrostatic state ([`Lattice::initialise_hydrostatic`]) and run `steps` steps. Returns the
/// largest |u| at the end (lattice units).
pub fn hydrostatic_box(
    nx: usize,
    ny: usize,
    tau: f64,
    collision: Collision,
    g: [f64; 2],
    steps: u64,
) -> Result<f64, LbmError> {
    let config = LatticeConfig::new(nx, ny, tau)
        .with_collision(collision)
        .with_edges(Edges::closed());
    let mut lattice = Lattice::new(config)?;
    lattice.initialise_hydrostatic(g)?;
    lattice.advance(steps, Guard::default())?;
    let (_, ux, uy) = lattice.fields();
    Ok(ux
        .iter()
        .zip(&uy)
        .map(|(a, b)| (a * a + b * b).sqrt())
        .fold(0.0, f64::max))
}

/// Result of the conservation runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConservationResult {
    /// |M(t) − M(0)| / M(0) in a channel with walls and a solid obstacle, force field on.
    pub mass_relative_change: f64,
    /// |P(t) − P(0) − t ΣF| / |t ΣF| in a fully periodic box with uniform force and force field.
    pub momentum_relative_error: f64,
    /// Steps run in each.
    pub steps: u64,
}

/// Mass and momentum bookkeeping over `steps` steps: (a) a 32 × 32 channel (periodic x, walls in
/// y) with a solid block, a swirling start and a non-uniform force field: mass must not change;
/// (b) a 32 × 32 periodic box with a uniform force and a non-uniform force field: total momentum
/// must change by exactly t Σ F.
pub fn conservation(
    tau: f64,
    collision: Collision,
    steps: u64,
) -> Result<ConservationResult, LbmError> {
    let n = 32;
    let cells = n * n;
    let swirl = |lattice: &mut Lattice| -> Result<(), LbmError> {
        let mut ux = vec![0.0; cells];
        let mut uy = vec![0.0; cells];
        let mut rho = vec![1.0; cells];
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (i as f64 + 0.5, j as f64 + 0.5);
                let c = i + n * j;
                ux[c] = 0.02 * (2.0 * PI * y / n as f64).sin();
                uy[c] = 0.01 * (2.0 * PI * x / n as f64).cos();
                rho[c] = 1.0 + 0.01 * (2.0 * PI * (x + 2.0 * y) / n as f64).sin();
            }
        }
        lattice.initialise(&rho, &ux, &uy, NonEquilibrium::None)
    };
    let field = |lattice: &mut Lattice| {
        let (fx, fy) = lattice.force_field_mut();
        for c in 0..cells {
            let (i, j) = ((c % n) as f64, (c / n) as f64);
            fx[c] = 1e-5 * (0.3 * i).sin() * (0.2 * j).cos();
            fy[c] = -2e-5 * (0.1 * i + 0.4 * j).cos();
        }
    };
    // (a) mass.
    let mut a = Lattice::new(
        LatticeConfig::new(n, n, tau)
            .with_collision(collision)
            .with_edges(Edges::channel_x()),
    )?;
    let mut mask = vec![false; cells];
    for j in 12..20 {
        for i in 8..14 {
            mask[i + n * j] = true;
        }
    }
    a.set_solid_mask(&mask)?;
    field(&mut a);
    swirl(&mut a)?;
    let m0 = a.total_mass();
    a.advance(steps, Guard::default())?;
    let mass_relative_change = (a.total_mass() - m0).abs() / m0;
    // (b) momentum.
    let mut b = Lattice::new(
        LatticeConfig::new(n, n, tau)
            .with_collision(collision)
            .with_force([3e-6, -1e-6]),
    )?;
    field(&mut b);
    swirl(&mut b)?;
    let p0 = b.total_momentum();
    let (fx, fy) = b.force_field();
    let fsum = [
        fx.iter().map(|v| v + 3e-6).sum::<f64>(),
        fy.iter().map(|v| v - 1e-6).sum::<f64>(),
    ];
    b.advance(steps, Guard::default())?;
    let p1 = b.total_momentum();
    let t = steps as f64;
    let err =
        ((p1[0] - p0[0] - t * fsum[0]).powi(2) + (p1[1] - p0[1] - t * fsum[1]).powi(2)).sqrt();
    let scale = t * (fsum[0] * fsum[0] + fsum[1] * fsum[1]).sqrt();
    Ok(ConservationResult {
        mass_relative_change,
        momentum_relative_error: err / scale,
        steps,
    })
}

/// Result of the inflow/outflow channel.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelResult {
    /// u_x across the channel at the middle column.
    pub measured: Vec<f64>,
    /// The inflow parabola at the same points.
    pub reference: Vec<f64>,
    /// Centre-line inflow speed.
    pub u_max: f64,
    /// Mass flux through the middle column over the inflow's flux.
    pub flux_ratio: f64,
}

/// A channel with a parabolic velocity inflow at x = 0, a pressure (ρ = 1) outflow at x = nx and
/// walls at y = 0, ny, run `steps` steps from rest. The developed flow in the middle should be
/// the inflow parabola.
pub fn inflow_outflow_channel(
    nx: usize,
    ny: usize,
    tau: f64,
    collision: Collision,
    u_max: f64,
    steps: u64,
) -> Result<ChannelResult, LbmError> {
    let edges = Edges {
        left: EdgeKind::Velocity {
            profile: InflowProfile::Parabolic { u_max },
        },
        right: EdgeKind::Pressure { rho: 1.0 },
        bottom: EdgeKind::Wall,
        top: EdgeKind::Wall,
    };
    let mut lattice = Lattice::new(
        LatticeConfig::new(nx, ny, tau)
            .with_collision(collision)
            .with_edges(edges),
    )?;
    lattice.advance(steps, Guard::default())?;
    let (rho, ux, _) = lattice.fields();
    let i = nx / 2;
    let measured: Vec<f64> = (0..ny).map(|j| ux[i + nx * j]).collect();
    let reference: Vec<f64> = (0..ny)
        .map(|j| {
            lattice
                .edges()
                .velocity_at(ebullition_lbm::Edge::Left, j, ny)[0]
        })
        .collect();
    let flux: f64 = (0..ny).map(|j| rho[i + nx * j] * ux[i + nx * j]).sum();
    let flux_in: f64 = reference.iter().sum();
    Ok(ChannelResult {
        measured,
        reference,
        u_max,
        flux_ratio: flux / flux_in,
    })
}
