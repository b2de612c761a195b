//! Collision operators. Which one should I use?
//!
//! - [`Collision::Trt`] (the default): two relaxation times, as cheap as BGK. With the magic
//!   parameter Λ = 3/16 half-way bounce-back is exact for Poiseuille flow; τ⁻ is capped at
//!   `tau_minus_max` (default 10) so that it stays accurate as τ⁺ → ½ (docs/model.md §1).
//! - [`Collision::Mrt`]: Lallemand & Luo (2000) moments; the bulk (energy) rate is free, and
//!   s_bulk ≈ 1 damps the start-up acoustics that TRT leaves undamped at τ → ½. With its defaults
//!   (s_bulk = s_ε = 1, τ⁻ ≤ 1) it is the only operator here that keeps the under-resolved
//!   shear layer bounded at τ = 0.50001; it costs about twice TRT.
//! - [`Collision::Bgk`]: single relaxation time, the paper's operator; fine for τ well above ½,
//!   its wall slip depends on τ, and it becomes unstable as τ → ½ at finite grid Reynolds number.
//!
//! Every operator applies Guo forcing ([`crate::forcing::guo`]) with the velocity
//! ρu = Σ f c + F/2, and conserves mass and (without force) momentum exactly.
//!
//! The hot loop is generic over the operators (through the crate's `relax` module, which adds
//! their f32 form and the instruction-set level's choice of fused multiply-adds to
//! [`CollisionOperator`]); [`Collision`] is the configuration enum that picks a monomorphised
//! kernel.

pub mod bgk;
pub mod mrt;
pub(crate) mod relax;
pub mod trt;

pub use bgk::Bgk;
pub use mrt::Mrt;
pub use trt::Trt;

use crate::error::{LbmError, finite, tau_ok};
use crate::stencil::{CX, CY, W};
use serde::{Deserialize, Serialize};

/// Default TRT magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½): 3/16 makes half-way bounce-back exact for
/// Poiseuille flow.
pub const MAGIC_POISEUILLE: f64 = 3.0 / 16.0;

/// Default cap on τ⁻ of TRT (docs/model.md §1).
pub const TAU_MINUS_MAX_DEFAULT: f64 = 10.0;

/// Default cap on τ⁻ of MRT (the q-moment rate s_q = 1/τ⁻ ≥ 1). With the e and ε moments relaxed
/// at 1, a larger τ⁻ destabilises under-resolved shear: the Minion–Brown shear layer (N = 128)
/// diverges within 600 steps at τ = 0.50001–0.501 with τ⁻ = 10, and stays bounded for a turnover
/// at τ = 0.50001 with τ⁻ = 1 (measured with this crate; the Taylor–Green rate error at grid
/// Reynolds 30 is then 2e-4).
pub const MRT_TAU_MINUS_MAX_DEFAULT: f64 = 1.0;

/// The collision operator of a lattice (a configuration choice; see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[non_exhaustive]
pub enum Collision {
    /// Single relaxation time τ (Bhatnagar–Gross–Krook).
    Bgk,
    /// Two relaxation times: τ⁺ = τ (viscosity), τ⁻ = min(½ + Λ/(τ⁺ − ½), τ⁻_max).
    Trt {
        /// Magic parameter Λ (dimensionless, > 0). Default 3/16.
        magic: f64,
        /// Upper bound on τ⁻ (> ½). Default 10.
        tau_minus_max: f64,
    },
    /// Multiple relaxation times in the Lallemand & Luo (2000) basis
    /// (ρ, e, ε, j_x, q_x, j_y, q_y, p_xx, p_xy). The shear moments relax with 1/τ, the energy-flux
    /// moments q with 1/τ⁻, τ⁻ from Λ as for TRT but capped (by default at 1); the wall slip then
    /// follows the effective Λ that [`crate::Lattice::effective_magic`] reports.
    Mrt {
        /// Relaxation rate s_e of the energy moment e, which sets the bulk viscosity
        /// ν_bulk = (1/s_e − ½)/3 (0 < s_e < 2). Default 1: damps acoustic waves in one step.
        s_bulk: f64,
        /// Relaxation rate s_ε of the energy-square moment ε (0 < s_ε < 2). Default 1.
        s_epsilon: f64,
        /// Magic parameter Λ that sets the q-moment rate s_q = 1/τ⁻. Default 3/16.
        magic: f64,
        /// Upper bound on τ⁻ (> ½). Default 1 ([`MRT_TAU_MINUS_MAX_DEFAULT`]).
        tau_minus_max: f64,
    },
}

impl Default for Collision {
    fn default() -> Self {
        Collision::trt()
    }
}

impl Collision {
    /// TRT with Λ = 3/16 and τ⁻ ≤ 10.
    pub fn trt() -> Self {
        Collision::Trt {
            magic: MAGIC_POISEUILLE,
            tau_minus_max: TAU_MINUS_MAX_DEFAULT,
        }
    }

    /// MRT with s_bulk = s_ε = 1, Λ = 3/16 and τ⁻ ≤ 1.
    pub fn mrt() -> Self {
        Collision::Mrt {
            s_bulk: 1.0,
            s_epsilon: 1.0,
            magic: MAGIC_POISEUILLE,
            tau_minus_max: MRT_TAU_MINUS_MAX_DEFAULT,
        }
    }

    /// A short lowercase name (`bgk`, `trt`, `mrt`).
    pub fn name(&self) -> &'static str {
        match self {
            Collision::Bgk => "bgk",
            Collision::Trt { .. } => "trt",
            Collision::Mrt { .. } => "mrt",
        }
    }

    /// Checks the parameters and resolves the relaxation times for viscous relaxation time `tau`.
    pub fn relaxation(&self, tau: f64) -> Result<Relaxation, LbmError> {
        let tau = tau_ok("tau", tau)?;
        let minus = |magic: f64, cap: f64| -> Result<f64, LbmError> {
            let magic = finite("magic", magic)?;
            if magic <= 0.0 {
                return Err(LbmError::InvalidParameter {
                    name: "magic",
                    value: magic,
                    hint: "the TRT magic parameter Λ must be > 0 (3/16 is the usual choice)",
                });
            }
            let cap = tau_ok("tau_minus_max", cap)?;
            Ok((0.5 + magic / (tau - 0.5)).min(cap))
        };
        let rate = |name: &'static str, s: f64| -> Result<f64, LbmError> {
            if s.is_finite() && s > 0.0 && s < 2.0 {
                Ok(s)
            } else {
                Err(LbmError::InvalidParameter {
                    name,
                    value: s,
                    hint: "an MRT relaxation rate must lie in (0, 2); 1 is the usual choice",
                })
            }
        };
        let (tau_minus, s_bulk, s_epsilon) = match *self {
            Collision::Bgk => (tau, 1.0 / tau, 1.0 / tau),
            Collision::Trt {
                magic,
                tau_minus_max,
            } => {
                let tm = minus(magic, tau_minus_max)?;
                (tm, 1.0 / tau, 1.0 / tau)
            }
            Collision::Mrt {
                s_bulk,
                s_epsilon,
                magic,
                tau_minus_max,
            } => (
                minus(magic, tau_minus_max)?,
                rate("s_bulk", s_bulk)?,
                rate("s_epsilon", s_epsilon)?,
            ),
        };
        Ok(Relaxation {
            tau_plus: tau,
            tau_minus,
            s_bulk,
            s_epsilon,
        })
    }
}

/// Resolved relaxation times of a configured operator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Relaxation {
    /// τ⁺ (or BGK's τ): sets ν_lattice = (τ⁺ − ½)/3.
    pub tau_plus: f64,
    /// τ⁻ after the cap (BGK: τ).
    pub tau_minus: f64,
    /// MRT energy (bulk) rate (TRT/BGK: 1/τ⁺).
    pub s_bulk: f64,
    /// MRT energy-square rate (TRT/BGK: 1/τ⁺).
    pub s_epsilon: f64,
}

impl Relaxation {
    /// The effective magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½) (BGK: (τ − ½)²).
    pub fn effective_magic(&self) -> f64 {
        (self.tau_plus - 0.5) * (self.tau_minus - 0.5)
    }

    /// Kinematic viscosity in lattice units, ν = (τ⁺ − ½)/3.
    pub fn nu_lattice(&self) -> f64 {
        (self.tau_plus - 0.5) / 3.0
    }
}

/// One collision operator, applied to one cell's pulled populations in place (D2Q9).
///
/// `collide` computes ρ and u = (Σ f c + F/2)/ρ itself, relaxes toward f^eq(ρ, u) and adds the
/// Guo source of the force density `(fx, fy)`. With `FORCED = false` the force is taken as zero
/// and its terms are not computed.
pub trait CollisionOperator: Copy + Send + Sync {
    /// Relaxes `f` (pre-collision) into its post-collision state.
    fn collide<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64);
}

/// Density and half-force-shifted velocity of one cell's populations (D2Q9).
#[inline(always)]
pub fn density_velocity(f: &[f64; 9], fx: f64, fy: f64) -> (f64, f64, f64) {
    let rho = f[0] + f[1] + f[2] + f[3] + f[4] + f[5] + f[6] + f[7] + f[8];
    let jx = f[1] - f[3] + f[5] - f[6] - f[7] + f[8];
    let jy = f[2] - f[4] + f[5] + f[6] - f[7] - f[8];
    let inv = 1.0 / rho;
    ((rho), (jx + 0.5 * fx) * inv, (jy + 0.5 * fy) * inv)
}

/// Sets the rest population so that the cell's post-collision mass equals `rho` to the last bit
/// of one sum: algebraically a no-op (every operator conserves mass), numerically it stops the
/// per-step rounding of Σ f^eq from drifting the total mass (a bias that would otherwise reach
/// ~1e-12 over 1e4 steps).
#[inline(always)]
pub(crate) fn close_mass(f: &mut [f64; 9], rho: f64) {
    f[0] = rho - (((f[1] + f[3]) + (f[2] + f[4])) + ((f[5] + f[7]) + (f[6] + f[8])));
}

/// Whether this build targets FMA: a·b + c then fuses at every level of the run-time dispatch
/// (the baseline's code is compiled for the host too), as it does at the dispatch's v3 and v4
/// levels of any build ([`relax::Fused`]).
pub(crate) const BUILD_FMA: bool = cfg!(target_feature = "fma");

/// a·b + c, fused (one rounding, and faster where the code is compiled for FMA) when `FUSED`,
/// plain otherwise, so that code compiled without FMA does not call the slow software `fma`.
///
/// [`CollisionOperator::collide`] fuses where the build targets FMA ([`BUILD_FMA`]); the fluid
/// kernel's x86-64-v3 and v4 code fuses in every build, its baseline code as `collide` does
/// ([`relax`]). So a portable build's baseline level differs in the last bits from its v3 and
/// v4 levels, which give the bits of a `-C target-cpu=native` build on the same CPU.
#[inline(always)]
pub(crate) fn fma<const FUSED: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FUSED { a.mul_add(b, c) } else { a * b + c }
}

/// The f32 twin of [`close_mass`] on deviations g_q = f_q − w_q: sets g_0 so that the nine
/// deviations sum to `drho` = ρ − 1 in one sum (Σ w_q = 1).
#[inline(always)]
pub(crate) fn close_mass_shifted(g: &mut [f32; 9], drho: f32) {
    g[0] = drho - (((g[1] + g[3]) + (g[2] + g[4])) + ((g[5] + g[7]) + (g[6] + g[8])));
}

/// The axis and diagonal lattice weights in f32, w_1 and w_5 (rounded: they scale only the even
/// parts, whose rounding conserves what the mass closure and the odd parts conserve).
pub(crate) const W32: [f32; 2] = [W[1] as f32, W[5] as f32];

/// 3 w_1 and 3 w_5 in f32, chosen so that 2 (3 w_1) + 4 (3 w_5) = 1 exactly: 3 w_5 is 1/12
/// rounded and its last bit cleared, 3 w_1 = ½ − 2 (3 w_5), exact in f32. The odd part of the
/// equilibrium, 3 w (c·j), then carries exactly the momentum j. With the rounded 3 w_q instead
/// (sum 1 + 6e-8), every collision scaled the momentum by 1 + 6e-8 ω⁻: at τ − ½ = 1e-5 a growth
/// of 1 % of the viscous decay rate.
pub(crate) const W3_32: [f32; 2] = {
    let w5 = f32::from_bits((1.0f32 / 12.0).to_bits() & !1);
    [0.5 - 2.0 * w5, w5]
};

/// c_q·v for D2Q9 direction q.
#[inline(always)]
pub(crate) fn dot(q: usize, vx: f64, vy: f64) -> f64 {
    f64::from(CX[q]) * vx + f64::from(CY[q]) * vy
}

#[cfg(test)]
mod tests;
