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
use crate::inplace::{self, Phase};
use crate::lattice::Storage;
use serde::{Deserialize, Serialize};

/// What a [`LatticeState`]'s populations are: which kernel wrote them, and for the in-place
/// kernel the phase of its pattern ([`crate::lattice::Streaming`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PopulationLayout {
    /// The two-lattice kernel's post-collision buffer.
    PostCollision,
    /// The in-place array after an even number of steps: each cell's pre-collision
    /// populations in its own slots.
    InPlaceLocal,
    /// The in-place array after an odd number of steps: the post-collision populations
    /// stored reversed.
    InPlaceSwapped,
}

/// What a [`Lattice`] must get back to step on bit for bit (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LatticeState {
    /// The stored populations `f[q * n + cell]` ([`Lattice::stored_populations`]).
    pub populations: Vec<f64>,
    /// What they are ([`Lattice::population_layout`]).
    pub layout: PopulationLayout,
    /// How the lattice stored them: with [`Storage::F32`] the populations are the stored f32
    /// values (f − w_q), widened exactly.
    pub storage: Storage,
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
    /// With in-place streaming: the one array, in the layout [`Lattice::population_layout`]
    /// names.
    ///
    /// # Panics
    /// With f32 storage ([`Storage::F32`]): there is no f64 array; [`Lattice::state`] holds
    /// the stored values, widened.
    pub fn stored_populations(&self) -> &[f64] {
        assert!(
            !self.narrow(),
            "stored_populations: the lattice stores f32; read Lattice::state instead"
        );
        &self.f
    }

    /// What [`Lattice::stored_populations`] holds now.
    pub fn population_layout(&self) -> PopulationLayout {
        match (self.in_place(), self.phase()) {
            (false, _) => PopulationLayout::PostCollision,
            (true, Phase::Local) => PopulationLayout::InPlaceLocal,
            (true, Phase::Swapped) => PopulationLayout::InPlaceSwapped,
        }
    }

    /// Restores the stored populations (as [`Lattice::stored_populations`] returned them) and
    /// the step counter, e.g. from a checkpoint. With in-place streaming they are taken in the
    /// layout of `step` (see [`Lattice::population_layout`]). Fails, changing nothing, unless
    /// there are 9 · nx · ny values, all finite. With f32 storage they are the stored f32
    /// values, widened, as [`Lattice::state`] gives them, and are narrowed back.
    pub fn restore_populations(&mut self, populations: &[f64], step: u64) -> Result<(), LbmError> {
        let expected = 9 * self.len();
        if populations.len() != expected {
            return Err(LbmError::FieldLength {
                name: "stored populations (9 per cell)",
                got: populations.len(),
                expected,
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
        if self.narrow() {
            self.f32 = populations.iter().map(|&v| v as f32).collect();
        } else {
            self.f.copy_from_slice(populations);
        }
        self.step = step;
        Ok(())
    }

    /// The state a checkpoint keeps (a copy; see [`LatticeState`]).
    pub fn state(&self) -> LatticeState {
        LatticeState {
            populations: if self.narrow() {
                self.f32.iter().map(|&v| f64::from(v)).collect()
            } else {
                self.f.clone()
            },
            layout: self.population_layout(),
            storage: self.config.storage,
            step: self.step,
            force_field_active: self.force_field_active,
            force_x: self.force_x.clone(),
            force_y: self.force_y.clone(),
        }
    }

    /// Puts back a state from [`Lattice::state`] of a lattice built like this one, or of one
    /// that differs only in streaming two-lattice where this one streams in place (the state
    /// is then converted, and steps on to the same bits). Fails, changing nothing, unless every
    /// array has its length (9 · nx · ny populations, nx · ny force values), the populations
    /// are finite and their layout fits this lattice and the state's step count.
    pub fn restore_state(&mut self, mut state: LatticeState) -> Result<(), LbmError> {
        let expected = match (self.in_place(), Phase::after(state.step)) {
            (false, _) => PopulationLayout::PostCollision,
            (true, Phase::Local) => PopulationLayout::InPlaceLocal,
            (true, Phase::Swapped) => PopulationLayout::InPlaceSwapped,
        };
        let converts = state.layout == PopulationLayout::PostCollision && expected != state.layout;
        if state.storage != self.config.storage && !converts {
            return Err(LbmError::Unsupported {
                what: "restoring these populations",
                with: "on this lattice",
                hint: "the state was stored in another precision: resume with the storage that \
                       wrote it",
            });
        }
        if state.layout != expected {
            if state.layout != PopulationLayout::PostCollision {
                return Err(LbmError::Unsupported {
                    what: "restoring these populations",
                    with: "on this lattice",
                    hint: "the state's population layout does not fit this lattice's streaming \
                           and the state's step count: resume with the streaming that wrote it",
                });
            }
            if state.populations.len() == 9 * self.len() {
                let phase = Phase::after(state.step);
                inplace::into_in_place(&mut state.populations, &self.links, phase);
                if self.narrow() {
                    inplace::shift(&mut state.populations, self.len());
                }
            }
        }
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
