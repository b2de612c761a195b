//! The divergence guard: the stability check and stepping with it.

use super::Lattice;
use crate::error::{LbmError, Quantity};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

impl Lattice {
    /// The divergence guard: scans every fluid cell and returns [`LbmError::Unstable`] for the
    /// first one (in index order) whose density or velocity is not finite, whose density is not
    /// positive, or whose Mach number |u|/c_s exceeds `mach_limit`.
    pub fn check_stability(&self, mach_limit: f64) -> Result<(), LbmError> {
        let nx = self.nx();
        let cs = (1.0f64 / 3.0).sqrt();
        let (rho, ux, uy) = self.fields();
        let bad: Option<(usize, Quantity)> = (0..self.ny())
            .into_par_iter()
            .map(|j| {
                for cell in j * nx..(j + 1) * nx {
                    if self.solid[cell] {
                        continue;
                    }
                    let (r, a, b) = (rho[cell], ux[cell], uy[cell]);
                    if !(r.is_finite() && a.is_finite() && b.is_finite()) {
                        return Some((cell, Quantity::NotFinite));
                    }
                    if r <= 0.0 {
                        return Some((cell, Quantity::NonPositiveDensity { rho: r }));
                    }
                    let mach = (a * a + b * b).sqrt() / cs;
                    if mach > mach_limit {
                        return Some((
                            cell,
                            Quantity::Mach {
                                mach,
                                limit: mach_limit,
                            },
                        ));
                    }
                }
                None
            })
            .find_first(|r| r.is_some())
            .flatten();
        match bad {
            None => Ok(()),
            Some((cell, quantity)) => Err(LbmError::Unstable {
                step: self.step,
                i: cell % nx,
                j: cell / nx,
                quantity,
            }),
        }
    }

    /// Takes `steps` steps, running the divergence guard every `guard.every` steps and after the
    /// last one. Stops with [`LbmError::Unstable`] at the first failed check.
    pub fn advance(&mut self, steps: u64, guard: Guard) -> Result<(), LbmError> {
        let every = guard.every.max(1);
        for s in 1..=steps {
            self.step();
            if s % every == 0 || s == steps {
                self.check_stability(guard.mach_limit)?;
            }
        }
        Ok(())
    }
}

/// How often and how strictly [`Lattice::advance`] checks for divergence.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Guard {
    /// Steps between checks (≥ 1; the check costs about one macroscopic pass). Default 100.
    pub every: u64,
    /// Largest Mach number |u|/c_s accepted. Default 0.5 (the method is accurate only well
    /// below that; above it the state is taken as diverging).
    pub mach_limit: f64,
}

impl Default for Guard {
    fn default() -> Self {
        Self {
            every: 100,
            mach_limit: 0.5,
        }
    }
}
