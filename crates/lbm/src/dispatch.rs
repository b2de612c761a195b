//! Run-time CPU-feature dispatch of the fluid kernel: the one module of the crate with `unsafe`.
//!
//! The repository builds with `-C target-cpu=native` (its `.cargo/config.toml`), but a crate
//! that depends on `ebullition-lbm` does not inherit that flag and gets the x86-64 baseline
//! (SSE2): its fluid kernel ran at about half the speed. So the hot per-row functions of the
//! kernel (the fused collide-and-stream row of both streamings, the moments rows, the partially
//! saturated rows of [`crate::solids`]) are compiled three times, from one `#[inline(always)]`
//! body each:
//!
//! - **x86-64-v4**: a wrapper with the v3 features and `avx512f,avx512bw,avx512cd,avx512dq,
//!   avx512vl` (module `v4`), taken when the CPU reports every one of them: 512-bit vectors and
//!   32 registers, where the v3 code reached 0.38–0.44 of a native AVX-512 build of the in-place
//!   kernel (docs/performance.md);
//! - **x86-64-v3**: a wrapper with `#[target_feature(enable = "avx2,bmi1,bmi2,f16c,fma,lzcnt,
//!   movbe")]` (AVX implied), taken when the CPU reports every one of these features;
//! - **baseline**: a plain wrapper, compiled for whatever the build targets (the only level on
//!   other architectures, and the one a `target-cpu=native` build already compiles for the host).
//!
//! The level is detected once per process ([`std::is_x86_feature_detected`], cached in a
//! [`LazyLock`]) and picked once per sweep by the caller's thread; each row (or run of covered
//! cells) then goes through a `match` on it, inside the parallel tasks (rayon's closures do not
//! inherit target features, so the dispatch cannot happen outside them).
//!
//! Every level runs the same source with the same operations in the same order. Rust contracts
//! no `a * b + c` into an FMA unless the code asks for it (`mul_add`): the v3 and v4 wrappers
//! collide through [`crate::collision::relax::Fused`], whose BGK and TRT multiply-adds always
//! fuse, and the baseline wrappers as [`crate::CollisionOperator::collide`] does, fused only
//! where the build targets FMA. So a `-C target-cpu=native` build gives the same bits at every
//! level, and a portable build gives the native build's bits at its v3 and v4 levels and
//! differs from them in the last bits at its baseline level (a test checks both). The fused
//! code is what a portable build needed to run the compute-bound in-place kernel at the native
//! build's speed.
//!
//! The hot loops must be functions, not closures, to get a wrapper's features: a closure's
//! body is compiled on its own, at the build's level (the in-place sweep as a closure ran the
//! dispatched kernel at the baseline's speed).
//!
//! ## Safety
//!
//! Calling a `#[target_feature]` function is `unsafe`: it is undefined behaviour on a CPU
//! without those features. The invariant of this module is that **a [`Level`] holding
//! `Isa::V3` exists only after [`detect`] has seen every feature of the v3 wrappers at run
//! time** (AVX2, BMI1, BMI2, F16C, FMA, LZCNT, MOVBE; AVX and SSE4.2 and below are implied by
//! AVX2), **and one holding `Isa::V4` only after it has seen those and every AVX-512 feature
//! of the v4 wrappers**: [`Level`]'s field is private to this module, [`detect`] is the only
//! place that builds `Isa::V3` or `Isa::V4`, and the overrides (the environment variable,
//! [`with_baseline`], [`with_v3`]) can only lower the level. Every `unsafe` block below calls
//! a v3 (v4) wrapper in the `Isa::V3` (`Isa::V4`) arm of a `match` on a [`Level`], and
//! carries a `// SAFETY:` note saying so.
//!
//! ## Choosing the level
//!
//! [`cpu_level`] reports the level the kernel runs at. `EBULLITION_CPU=baseline` or
//! `EBULLITION_CPU=x86-64-v3` in the environment (read once, at the first step) lowers it, to
//! measure what each level buys or to rule one out; any other value is ignored.

#![allow(unsafe_code)]

use crate::boundary::rules::Links;
use crate::collision::relax::Relax;
use crate::inplace;
use crate::kernel::{self, Planes, SolidOut, StepInput};
use std::cell::Cell;

mod cover;
#[cfg(target_arch = "x86_64")]
mod v4;
use cover::DenseRow;
pub(crate) use cover::{add_row, dense_row};
use std::sync::LazyLock;

/// An instruction-set level the kernel has code for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Isa {
    /// What the build targets (SSE2 for a plain x86-64 build).
    Baseline,
    /// x86-64-v3: AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE.
    #[cfg(target_arch = "x86_64")]
    V3,
    /// x86-64-v4: x86-64-v3 and AVX-512 F, BW, CD, DQ, VL.
    #[cfg(target_arch = "x86_64")]
    V4,
}

impl Isa {
    /// The lower of two levels.
    fn min(self, other: Isa) -> Isa {
        let rank = |i: Isa| match i {
            Isa::Baseline => 0,
            #[cfg(target_arch = "x86_64")]
            Isa::V3 => 1,
            #[cfg(target_arch = "x86_64")]
            Isa::V4 => 2,
        };
        if rank(other) < rank(self) {
            other
        } else {
            self
        }
    }

    fn name(self) -> &'static str {
        match self {
            Isa::Baseline => "baseline",
            #[cfg(target_arch = "x86_64")]
            Isa::V3 => "x86-64-v3",
            #[cfg(target_arch = "x86_64")]
            Isa::V4 => "x86-64-v4",
        }
    }
}

/// The level a sweep runs at. Only this module builds one (see the module's safety note): a
/// `Level` holding [`Isa::V3`] ([`Isa::V4`]) proves that the CPU has the features of the v3
/// (v4) wrappers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Level(Isa);

/// Whether the CPU has every feature of the v3 level.
#[cfg(target_arch = "x86_64")]
fn has_v3() -> bool {
    // Keep in step with the `target_feature` attributes of the v3 wrappers below.
    std::is_x86_feature_detected!("avx2")
        && std::is_x86_feature_detected!("bmi1")
        && std::is_x86_feature_detected!("bmi2")
        && std::is_x86_feature_detected!("f16c")
        && std::is_x86_feature_detected!("fma")
        && std::is_x86_feature_detected!("lzcnt")
        && std::is_x86_feature_detected!("movbe")
}

/// Whether the CPU has the AVX-512 features the v4 level adds to v3.
#[cfg(target_arch = "x86_64")]
fn has_v4() -> bool {
    // Keep in step with the `target_feature` attributes of the wrappers in `v4`.
    std::is_x86_feature_detected!("avx512f")
        && std::is_x86_feature_detected!("avx512bw")
        && std::is_x86_feature_detected!("avx512cd")
        && std::is_x86_feature_detected!("avx512dq")
        && std::is_x86_feature_detected!("avx512vl")
}

/// The detected level, lowered by `EBULLITION_CPU=baseline` or `EBULLITION_CPU=x86-64-v3`.
fn detect() -> Isa {
    let cap = std::env::var_os("EBULLITION_CPU");
    if cap.as_ref().is_some_and(|v| v == "baseline") {
        return Isa::Baseline;
    }
    #[cfg(target_arch = "x86_64")]
    if has_v3() {
        if has_v4() && cap.is_none_or(|v| v != "x86-64-v3") {
            return Isa::V4;
        }
        return Isa::V3;
    }
    Isa::Baseline
}

/// The level of this process, detected once.
static DETECTED: LazyLock<Isa> = LazyLock::new(detect);

thread_local! {
    /// A lower level forced on this thread by [`with_baseline`] or [`with_v3`].
    static FORCED: Cell<Option<Isa>> = const { Cell::new(None) };
}

impl Level {
    /// The level for a sweep started on this thread: the detected one, unless [`with_baseline`]
    /// or [`with_v3`] lowers it here.
    pub(crate) fn current() -> Level {
        match FORCED.with(Cell::get) {
            Some(cap) => Level(DETECTED.min(cap)),
            None => Level(*DETECTED),
        }
    }

    /// The level's name: `"x86-64-v4"`, `"x86-64-v3"` or `"baseline"`.
    pub(crate) fn name(self) -> &'static str {
        self.0.name()
    }
}

/// Runs `f` with the kernel's sweeps started on this thread at the baseline level (the
/// tasks they spread to other threads included, since the level is picked by the thread
/// that starts the sweep). For tests that compare the levels.
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn with_baseline<T>(f: impl FnOnce() -> T) -> T {
    with_cap(Isa::Baseline, f)
}

/// [`with_baseline`] at the x86-64-v3 level at most (the baseline elsewhere).
#[cfg_attr(not(test), allow(dead_code))]
pub(crate) fn with_v3<T>(f: impl FnOnce() -> T) -> T {
    #[cfg(target_arch = "x86_64")]
    return with_cap(Isa::V3, f);
    #[cfg(not(target_arch = "x86_64"))]
    with_cap(Isa::Baseline, f)
}

/// Runs `f` with the level of this thread's sweeps at most `cap` (nested calls keep the
/// lowest).
fn with_cap<T>(cap: Isa, f: impl FnOnce() -> T) -> T {
    struct Restore(Option<Isa>);
    impl Drop for Restore {
        fn drop(&mut self) {
            FORCED.with(|c| c.set(self.0));
        }
    }
    let before = FORCED.with(Cell::get);
    let _restore = Restore(before);
    FORCED.with(|c| c.set(Some(before.map_or(cap, |b| b.min(cap)))));
    f()
}

/// The instruction-set level the fluid kernel of this process runs at: `"x86-64-v4"` (v3 and
/// AVX-512 F, BW, CD, DQ, VL), `"x86-64-v3"` (AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE), each
/// detected at run time on x86-64, or `"baseline"` (what the build targets: SSE2 for a plain
/// x86-64 build, the host's own features for a `-C target-cpu=native` build, the only level on
/// other architectures).
///
/// The level is detected once per process; `EBULLITION_CPU=baseline` or `x86-64-v3` in the
/// environment lowers it. The v3 and v4 levels give the same results to the bit; the baseline
/// gives them too in a build that targets FMA, and differs in the last bits (the collision's
/// multiply-adds, unfused) in one that does not.
pub fn cpu_level() -> &'static str {
    Level(*DETECTED).name()
}

// --- The fused collide-and-stream row ([`kernel::row_kernel_body`]). ---

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe")]
#[inline(never)]
fn row_kernel_v3<O: Relax, const FORCED: bool, const FIELD: bool>(
    level: Level,
    op: O,
    input: &StepInput<'_>,
    j: usize,
    d: [&mut [f64]; 9],
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    kernel::row_kernel_body::<O::Fused, FORCED, FIELD>(
        level,
        op.fused(),
        input,
        j,
        d,
        solid,
        scratch,
    );
}

#[inline(never)]
fn row_kernel_baseline<O: Relax, const FORCED: bool, const FIELD: bool>(
    level: Level,
    op: O,
    input: &StepInput<'_>,
    j: usize,
    d: [&mut [f64]; 9],
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    kernel::row_kernel_body::<O, FORCED, FIELD>(level, op, input, j, d, solid, scratch);
}

/// [`kernel::row_kernel_body`] at `level`.
#[inline(always)]
pub(crate) fn row_kernel<O: Relax, const FORCED: bool, const FIELD: bool>(
    level: Level,
    op: O,
    input: &StepInput<'_>,
    j: usize,
    d: [&mut [f64]; 9],
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    match level.0 {
        Isa::Baseline => {
            row_kernel_baseline::<O, FORCED, FIELD>(level, op, input, j, d, solid, scratch)
        }
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V3`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V3 => unsafe {
            row_kernel_v3::<O, FORCED, FIELD>(level, op, input, j, d, solid, scratch)
        },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V4`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V4 => unsafe {
            v4::row_kernel_v4::<O, FORCED, FIELD>(level, op, input, j, d, solid, scratch)
        },
    }
}

// --- The in-place row ([`inplace::row_body`]). ---

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe")]
#[inline(never)]
fn inplace_row_v3<
    S: inplace::Slot,
    O: Relax,
    const FORCED: bool,
    const FIELD: bool,
    const ODD: bool,
>(
    level: Level,
    op: O,
    input: &inplace::RowInput<'_>,
    rows: &mut inplace::Rows<'_, S>,
    j: usize,
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    inplace::row_body::<S, O::Fused, FORCED, FIELD, ODD>(
        level,
        op.fused(),
        input,
        rows,
        j,
        solid,
        scratch,
    );
}

#[inline(never)]
fn inplace_row_baseline<
    S: inplace::Slot,
    O: Relax,
    const FORCED: bool,
    const FIELD: bool,
    const ODD: bool,
>(
    level: Level,
    op: O,
    input: &inplace::RowInput<'_>,
    rows: &mut inplace::Rows<'_, S>,
    j: usize,
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    inplace::row_body::<S, O, FORCED, FIELD, ODD>(level, op, input, rows, j, solid, scratch);
}

/// [`inplace::row_body`] at `level`.
#[inline(always)]
pub(crate) fn inplace_row<
    S: inplace::Slot,
    O: Relax,
    const FORCED: bool,
    const FIELD: bool,
    const ODD: bool,
>(
    level: Level,
    op: O,
    input: &inplace::RowInput<'_>,
    rows: &mut inplace::Rows<'_, S>,
    j: usize,
    solid: SolidOut<'_>,
    scratch: &mut [f64],
) {
    match level.0 {
        Isa::Baseline => inplace_row_baseline::<S, O, FORCED, FIELD, ODD>(
            level, op, input, rows, j, solid, scratch,
        ),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V3`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V3 => unsafe {
            inplace_row_v3::<S, O, FORCED, FIELD, ODD>(level, op, input, rows, j, solid, scratch)
        },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V4`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V4 => unsafe {
            v4::inplace_row_v4::<S, O, FORCED, FIELD, ODD>(
                level, op, input, rows, j, solid, scratch,
            )
        },
    }
}

// --- The in-place moments row ([`inplace::moments_row`]). ---

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe")]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn inplace_moments_row_v3<S: inplace::Slot>(
    planes: &impl inplace::Slots<S>,
    links: &Links,
    phase: inplace::Phase,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    inplace::moments_row(planes, links, phase, g, field, j, r, a, b);
}

#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn inplace_moments_row_baseline<S: inplace::Slot>(
    planes: &impl inplace::Slots<S>,
    links: &Links,
    phase: inplace::Phase,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    inplace::moments_row(planes, links, phase, g, field, j, r, a, b);
}

/// [`inplace::moments_row`] at `level`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn inplace_moments_row<S: inplace::Slot>(
    level: Level,
    planes: &impl inplace::Slots<S>,
    links: &Links,
    phase: inplace::Phase,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    match level.0 {
        Isa::Baseline => inplace_moments_row_baseline(planes, links, phase, g, field, j, r, a, b),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V3`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V3 => unsafe { inplace_moments_row_v3(planes, links, phase, g, field, j, r, a, b) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V4`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V4 => unsafe {
            v4::inplace_moments_row_v4(planes, links, phase, g, field, j, r, a, b)
        },
    }
}

// --- The moments row ([`kernel::moments_row_body`]). ---

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe")]
#[inline(never)]
fn moments_row_v3<P: Planes>(
    planes: &P,
    links: &Links,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    kernel::moments_row_body(planes, links, g, field, j, r, a, b);
}

#[inline(never)]
fn moments_row_baseline<P: Planes>(
    planes: &P,
    links: &Links,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    kernel::moments_row_body(planes, links, g, field, j, r, a, b);
}

/// [`kernel::moments_row_body`] at `level`.
#[inline(always)]
pub(crate) fn moments_row<P: Planes>(
    level: Level,
    planes: &P,
    links: &Links,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    j: usize,
    r: &mut [f64],
    a: &mut [f64],
    b: &mut [f64],
) {
    match level.0 {
        Isa::Baseline => moments_row_baseline(planes, links, g, field, j, r, a, b),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V3`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V3 => unsafe { moments_row_v3(planes, links, g, field, j, r, a, b) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V4`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V4 => unsafe { v4::moments_row_v4(planes, links, g, field, j, r, a, b) },
    }
}

#[cfg(test)]
mod tests;
