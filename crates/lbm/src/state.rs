//! The raw state of a [`Lattice`] for checkpoints: the stored populations, the step counter
//! and the force field, as one serde type ([`LatticeState`], from [`Lattice::state`], back
//! with [`Lattice::restore_state`]) or piecewise ([`Lattice::stored_populations`],
//! [`Lattice::restore_populations`], [`Lattice::force_field_mut`]).
//!
//! A lattice built from the same configuration (and solid mask) that gets back the stored
//! populations, the force field and the step count steps bit for bit as the one they were
//! taken from: the other buffer and the link rules are rebuilt or overwritten before they are
//! read, so they are not part of the state.

use super::Lattice;
use crate::error::LbmError;
use serde::{Deserialize, Serialize};

/// What a [`Lattice`] must get back to step on bit for bit (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LatticeState {
    /// The stored populations `f[q * n + cell]` ([`Lattice::stored_populations`]).
    pub populations: Vec<f64>,
    /// Steps taken ([`Lattice::step_count`]).
    pub step: u64,
    /// Whether the per-cell force field is active ([`Lattice::force_field_active`]).
    pub force_field_active: bool,
    /// The per-cell force density, x (n = nx · ny values).
    pub force_x: Vec<f64>,
    /// The per-cell force density, y.
    pub force_y: Vec<f64>,
}

impl Lattice {
    /// The stored populations `f[q * n + cell]` (n = nx · ny): the post-collision values of
    /// the last step, from which the next fused step pulls (solid cells: their kept values).
    /// [`Lattice::populations`] gives the pulled, pre-collision view of one cell instead.
    pub fn stored_populations(&self) -> &[f64] {
        &self.f
    }

    /// Restores the stored populations (as [`Lattice::stored_populations`] returned them) and
    /// the step counter, e.g. from a checkpoint. Fails, changing nothing, unless there are
    /// 9 · nx · ny values, all finite.
    pub fn restore_populations(&mut self, populations: &[f64], step: u64) -> Result<(), LbmError> {
        if populations.len() != self.f.len() {
            return Err(LbmError::FieldLength {
                name: "stored populations (9 per cell)",
                got: populations.len(),
                expected: self.f.len(),
            });
        }
        if let Some(k) = populations.iter().position(|v| !v.is_finite()) {
            let n = self.len();
            let cell = k % n;
            return Err(LbmError::BadFieldValue {
                name: "stored populations",
                i: cell % self.nx(),
                j: cell / self.nx(),
                value: populations[k],
            });
        }
        self.f.copy_from_slice(populations);
        self.step = step;
        Ok(())
    }

    /// The state a checkpoint keeps (a copy; see [`LatticeState`]).
    pub fn state(&self) -> LatticeState {
        LatticeState {
            populations: self.f.clone(),
            step: self.step,
            force_field_active: self.force_field_active,
            force_x: self.force_x.clone(),
            force_y: self.force_y.clone(),
        }
    }

    /// Puts back a state from [`Lattice::state`] of a lattice built like this one. Fails,
    /// changing nothing, unless every array has its length (9 · nx · ny populations, nx · ny
    /// force values) and the populations are finite.
    pub fn restore_state(&mut self, state: LatticeState) -> Result<(), LbmError> {
        for (name, got) in [
            ("force field x", state.force_x.len()),
            ("force field y", state.force_y.len()),
        ] {
            if got != self.len() {
                return Err(LbmError::FieldLength {
                    name,
                    got,
                    expected: self.len(),
                });
            }
        }
        self.restore_populations(&state.populations, state.step)?;
        self.force_x = state.force_x;
        self.force_y = state.force_y;
        self.force_field_active = state.force_field_active;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use crate::{Lattice, LatticeConfig};

    #[test]
    fn restored_populations_step_as_the_original() {
        let config = LatticeConfig::new(12, 10, 0.7).with_force([1e-5, 0.0]);
        let mut a = Lattice::new(config.clone()).unwrap();
        a.force_field_mut().1[17] = 3e-4;
        for _ in 0..7 {
            a.step();
        }
        let mut b = Lattice::new(config).unwrap();
        b.restore_populations(a.stored_populations(), a.step_count())
            .unwrap();
        b.force_field_mut().1.copy_from_slice(a.force_field().1);
        for _ in 0..5 {
            a.step();
            b.step();
        }
        assert_eq!(a.stored_populations(), b.stored_populations());
        assert_eq!(b.step_count(), 12);
        assert!(b.restore_populations(&[1.0; 3], 0).is_err());
        let mut bad = a.stored_populations().to_vec();
        bad[200] = f64::NAN;
        assert!(b.restore_populations(&bad, 0).is_err());
        assert_eq!(b.step_count(), 12);
    }

    #[test]
    fn a_restored_state_steps_as_the_original() {
        let config = LatticeConfig::new(8, 6, 0.8);
        let mut a = Lattice::new(config.clone()).unwrap();
        a.force_field_mut().0[5] = -2e-4;
        for _ in 0..4 {
            a.step();
        }
        let mut b = Lattice::new(config).unwrap();
        b.restore_state(a.state()).unwrap();
        assert_eq!(b.state(), a.state());
        a.step();
        b.step();
        assert_eq!(b.state(), a.state());
        let mut short = a.state();
        short.force_y.pop();
        assert!(b.restore_state(short).is_err());
        assert_eq!(b.state(), a.state());
    }
}
