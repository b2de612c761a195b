//! The x86-64-v4 wrappers (AVX-512 F, BW, CD, DQ, VL on top of x86-64-v3): the same bodies as
//! the v3 wrappers of the parent module, compiled with 512-bit vectors and 32 vector registers.
//! Calling one is `unsafe` (see the parent module's safety note): [`super::Isa::V4`] exists
//! only after [`super::detect`] has seen every one of these features.

use super::{DenseRow, Level};
use crate::boundary::rules::Links;
use crate::collision::relax::Relax;
use crate::inplace;
use crate::kernel::{self, Planes, SolidOut, StepInput};
use crate::solids::{self, SolidCover};

#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe"
)]
#[inline(never)]
pub(super) fn row_kernel_v4<O: Relax, const FORCED: bool, const FIELD: bool>(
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

#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe"
)]
#[inline(never)]
pub(super) fn inplace_row_v4<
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

#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe"
)]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(super) fn inplace_moments_row_v4<S: inplace::Slot>(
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

#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe"
)]
#[inline(never)]
pub(super) fn moments_row_v4<P: Planes>(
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

#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe"
)]
#[inline(never)]
pub(super) fn add_row_v4(
    cover: &SolidCover,
    links: &Links,
    j: usize,
    force_at: impl Fn(usize) -> (f64, f64),
    d: &mut [&mut [f64]; 9],
    exchanged: &mut [[f64; 2]],
) {
    cover.add_row_body(links, j, force_at, d, exchanged);
}

#[target_feature(
    enable = "avx512f,avx512bw,avx512cd,avx512dq,avx512vl,avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe"
)]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
pub(super) fn dense_row_v4(
    d: &mut [&mut [f64]; 9],
    lo: usize,
    hi: usize,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    [w, vx, vy]: DenseRow<'_>,
    mx: &mut [f64],
    my: &mut [f64],
) {
    solids::dense::dense_row_body(d, lo, hi, g, field, w, vx, vy, mx, my);
}
