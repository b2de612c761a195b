//! How the fluid kernel collides: the operators of [`super`] with the choice of fused
//! multiply-adds made by the kernel's instruction-set level, and their f32 form for the
//! in-place kernel's f32 storage.
//!
//! [`CollisionOperator::collide`] fuses a·b + c where the build targets FMA. The kernel's
//! run-time dispatch ([`crate::cpu_level`]) compiles its x86-64-v3 and v4 code with FMA in any
//! build, so there it collides through [`Fused`], which always fuses; its baseline code
//! collides as `collide` does. A `-C target-cpu=native` build thus gives one set of bits at
//! every level, and a portable build gives those bits at its v3 and v4 levels (on the same
//! CPU) and differs from them in the last bits at its baseline level.

use super::{BUILD_FMA, Bgk, CollisionOperator, Mrt, Trt};
use crate::stencil::W;

/// An operator as the kernel applies it.
pub(crate) trait Relax: Copy + Send + Sync {
    /// The same operator with its multiply-adds fused.
    type Fused: Relax;

    /// This operator, its multiply-adds fused.
    fn fused(self) -> Self::Fused;

    /// Relaxes `f` (pre-collision) into its post-collision state, as
    /// [`CollisionOperator::collide`] does.
    fn relax<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64);

    /// Relaxes one cell held as its f32 deviations from the lattice weights, g_q = f_q − w_q
    /// (the in-place kernel's f32 storage), into its post-collision deviations.
    ///
    /// BGK and TRT collide on the deviations in f32 arithmetic (the shifted form FluidX3D
    /// uses): every quantity they form (ρ − 1, the pair sums' deviations, f^eq − f) is of the
    /// size of the deviations, so f32 keeps about seven significant digits of each, and a
    /// vector holds twice as many cells as in f64. MRT widens to f64, collides, and rounds the
    /// deviations back ([`widened`]).
    fn relax_shifted_f32<const FORCED: bool>(&self, g: &mut [f32; 9], fx: f64, fy: f64);
}

/// An operator whose multiply-adds always fuse: what the dispatch's v3 and v4 code collides
/// with.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fused<O>(O);

/// The f32 deviations `g` collided by `op` in f64: widened exactly, collided, rounded back.
#[inline(always)]
fn widened<O: CollisionOperator, const FORCED: bool>(op: &O, g: &mut [f32; 9], fx: f64, fy: f64) {
    let mut f: [f64; 9] = std::array::from_fn(|q| f64::from(g[q]) + W[q]);
    op.collide::<FORCED>(&mut f, fx, fy);
    *g = std::array::from_fn(|q| (f[q] - W[q]) as f32);
}

/// [`Relax`] for BGK or TRT (`collide_as` and `collide_shifted_f32`), unfused as the build
/// chooses and fused.
macro_rules! relax_with_fma {
    ($op:ty) => {
        impl Relax for $op {
            type Fused = Fused<$op>;
            #[inline(always)]
            fn fused(self) -> Fused<$op> {
                Fused(self)
            }
            #[inline(always)]
            fn relax<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
                self.collide_as::<FORCED, BUILD_FMA>(f, fx, fy);
            }
            #[inline(always)]
            fn relax_shifted_f32<const FORCED: bool>(&self, g: &mut [f32; 9], fx: f64, fy: f64) {
                self.collide_shifted_f32::<FORCED>(g, fx, fy);
            }
        }

        impl Relax for Fused<$op> {
            type Fused = Self;
            #[inline(always)]
            fn fused(self) -> Self {
                self
            }
            #[inline(always)]
            fn relax<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
                self.0.collide_as::<FORCED, true>(f, fx, fy);
            }
            #[inline(always)]
            fn relax_shifted_f32<const FORCED: bool>(&self, g: &mut [f32; 9], fx: f64, fy: f64) {
                self.0.collide_shifted_f32::<FORCED>(g, fx, fy);
            }
        }
    };
}

relax_with_fma!(Bgk);
relax_with_fma!(Trt);

/// MRT forms no multiply-add through the helper: it is the same operator fused or not.
impl Relax for Mrt {
    type Fused = Self;
    #[inline(always)]
    fn fused(self) -> Self {
        self
    }
    #[inline(always)]
    fn relax<const FORCED: bool>(&self, f: &mut [f64; 9], fx: f64, fy: f64) {
        self.collide::<FORCED>(f, fx, fy);
    }
    #[inline(always)]
    fn relax_shifted_f32<const FORCED: bool>(&self, g: &mut [f32; 9], fx: f64, fy: f64) {
        widened::<Mrt, FORCED>(self, g, fx, fy);
    }
}
