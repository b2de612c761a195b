//! The step: one fused collide-and-stream pass, optionally with the moments of the new
//! populations.

use super::moments::moments_of_rows;
use super::{Lattice, Operator, Storage};
use crate::inplace::{self, Phase};
use crate::kernel::{self, StepInput};

impl Lattice {
    /// One fused collide-and-stream step, with F = uniform force + force field.
    pub fn step(&mut self) {
        self.collide_and_stream(None);
    }

    /// The fused step, by the lattice's streaming; with `moments`, the kernel's moments of the
    /// new populations (see [`Lattice::step_with_moments`]). Returns the rows the kernel left
    /// for the caller (the seams of its row blocks; none without `moments`).
    fn collide_and_stream(&mut self, moments: Option<kernel::MomentsOut<'_>>) -> Vec<usize> {
        // The exchange buffers are moved out of the cover for the step (the kernel reads the
        // cover and writes the buffers).
        let (mut exchanged, mut mx, mut my) = self
            .solids
            .as_mut()
            .map(|c| {
                (
                    std::mem::take(&mut c.exchanged),
                    std::mem::take(&mut c.dense.mx),
                    std::mem::take(&mut c.dense.my),
                )
            })
            .unwrap_or_default();
        let e = (&mut exchanged[..], [&mut mx[..], &mut my[..]]);
        let left = if self.in_place() {
            self.step_in_place(moments, e)
        } else {
            self.step_two_lattice(moments, e)
        };
        if let Some(c) = &mut self.solids {
            c.exchanged = exchanged;
            (c.dense.mx, c.dense.my) = (mx, my);
        }
        self.step += 1;
        left
    }

    /// The two-lattice step into the other buffer, then the swap.
    fn step_two_lattice(
        &mut self,
        moments: Option<kernel::MomentsOut<'_>>,
        e: kernel::Exchanged<'_>,
    ) -> Vec<usize> {
        let input = StepInput {
            src: &self.f,
            links: &self.links,
            g: self.config.force,
            field: self
                .force_field_active
                .then_some((&self.force_x[..], &self.force_y[..])),
            solids: self.solids.as_ref().filter(|c| !c.is_empty()),
            in_place: None,
            src32: &[],
        };
        let left = match self.op {
            Operator::Bgk(op) => kernel::step(op, input, &mut self.f_next, moments, e),
            Operator::Trt(op) => kernel::step(op, input, &mut self.f_next, moments, e),
            Operator::Mrt(op) => kernel::step(op, input, &mut self.f_next, moments, e),
        };
        std::mem::swap(&mut self.f, &mut self.f_next);
        left
    }

    /// One in-place step ([`crate::inplace`]): the even or odd step of the AA pattern, by the
    /// phase the array is in; with `moments`, as [`crate::inplace::step`].
    fn step_in_place(
        &mut self,
        m: Option<kernel::MomentsOut<'_>>,
        e: kernel::Exchanged<'_>,
    ) -> Vec<usize> {
        let input = inplace::RowInput {
            links: &self.links,
            g: self.config.force,
            field: self
                .force_field_active
                .then_some((&self.force_x[..], &self.force_y[..])),
            solids: self.solids.as_ref().filter(|c| !c.is_empty()),
        };
        let odd = self.phase() == Phase::Swapped;
        match (self.op, self.config.storage == Storage::F32) {
            (Operator::Bgk(op), false) => inplace::step(op, input, &mut self.f, odd, e, m),
            (Operator::Trt(op), false) => inplace::step(op, input, &mut self.f, odd, e, m),
            (Operator::Mrt(op), false) => inplace::step(op, input, &mut self.f, odd, e, m),
            (Operator::Bgk(op), true) => inplace::step(op, input, &mut self.f32, odd, e, m),
            (Operator::Trt(op), true) => inplace::step(op, input, &mut self.f32, odd, e, m),
            (Operator::Mrt(op), true) => inplace::step(op, input, &mut self.f32, odd, e, m),
        }
    }

    /// [`Lattice::step`], then ρ, u_x, u_y of the new populations in `rho`, `ux`, `uy` (every
    /// cell), bit for bit what [`Lattice::macroscopic`] would give right after the step **with
    /// the force field zero** (u = (Σ f c + G/2)/ρ with the uniform force G alone, computed as
    /// G + 0). For a coupling that zeroes its share of the force field before reading the
    /// moments: it then needs no separate moments pass.
    ///
    /// The moments are taken inside the step, one row behind it while the rows just written
    /// are in cache (a separate pass reads all nine populations again from memory); the first
    /// and last row of each block of the step's rows are filled afterwards from the new buffer.
    /// Every value depends only on the populations, so the result does not depend on the number
    /// of threads.
    ///
    /// # Panics
    /// If a slice does not have [`Lattice::len`] elements.
    pub fn step_with_moments(&mut self, rho: &mut [f64], ux: &mut [f64], uy: &mut [f64]) {
        let n = self.len();
        assert!(
            rho.len() == n && ux.len() == n && uy.len() == n,
            "step_with_moments: each output needs nx * ny = {n} values"
        );
        let [gx, gy] = self.config.force;
        // G + 0, as `macroscopic` forms G + f with f = 0.
        let g = [gx + 0.0, gy + 0.0];
        let left = self.collide_and_stream(Some(kernel::MomentsOut {
            rho: &mut *rho,
            ux: &mut *ux,
            uy: &mut *uy,
            g,
        }));
        // The rows at the blocks' seams, from the new buffer.
        let (nx, ny) = (self.nx(), self.ny());
        let mut wanted = vec![false; ny];
        for j in left {
            wanted[j] = true;
        }
        let input = StepInput {
            field: None,
            g,
            ..self.step_input()
        };
        moments_of_rows(&input, nx, &wanted, rho, ux, uy);
    }
}
