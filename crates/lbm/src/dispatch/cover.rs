//! The dispatched rows of the partially saturated cells ([`crate::solids`]): the sparse
//! cells of a row and the dense cover's sweep, under the safety invariant of
//! [`crate::dispatch`].

#![allow(unsafe_code)]

#[cfg(target_arch = "x86_64")]
use super::v4;
use super::{Isa, Level};
use crate::boundary::rules::Links;
use crate::solids::{self, SolidCover};

// --- The partially saturated cells of a row ([`solids`]). ---

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe")]
#[inline(never)]
fn add_row_v3(
    cover: &SolidCover,
    links: &Links,
    j: usize,
    force_at: impl Fn(usize) -> (f64, f64),
    d: &mut [&mut [f64]; 9],
    exchanged: &mut [[f64; 2]],
) {
    cover.add_row_body(links, j, force_at, d, exchanged);
}

#[inline(never)]
fn add_row_baseline(
    cover: &SolidCover,
    links: &Links,
    j: usize,
    force_at: impl Fn(usize) -> (f64, f64),
    d: &mut [&mut [f64]; 9],
    exchanged: &mut [[f64; 2]],
) {
    cover.add_row_body(links, j, force_at, d, exchanged);
}

/// [`SolidCover::add_row_body`] at `level`.
#[inline(always)]
pub(crate) fn add_row(
    level: Level,
    cover: &SolidCover,
    links: &Links,
    j: usize,
    force_at: impl Fn(usize) -> (f64, f64),
    d: &mut [&mut [f64]; 9],
    exchanged: &mut [[f64; 2]],
) {
    match level.0 {
        Isa::Baseline => add_row_baseline(cover, links, j, force_at, d, exchanged),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V3`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V3 => unsafe { add_row_v3(cover, links, j, force_at, d, exchanged) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V4`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V4 => unsafe { v4::add_row_v4(cover, links, j, force_at, d, exchanged) },
    }
}

/// The row's dense cover: weight, u_s,x, u_s,y (nx values each).
pub(super) type DenseRow<'a> = [&'a [f64]; 3];

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,bmi1,bmi2,f16c,fma,lzcnt,movbe")]
#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn dense_row_v3(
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

#[inline(never)]
#[allow(clippy::too_many_arguments)]
fn dense_row_baseline(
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

/// [`solids::dense::dense_row_body`] at `level`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn dense_row(
    level: Level,
    d: &mut [&mut [f64]; 9],
    lo: usize,
    hi: usize,
    g: [f64; 2],
    field: Option<(&[f64], &[f64])>,
    cover: DenseRow<'_>,
    mx: &mut [f64],
    my: &mut [f64],
) {
    match level.0 {
        Isa::Baseline => dense_row_baseline(d, lo, hi, g, field, cover, mx, my),
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V3`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V3 => unsafe { dense_row_v3(d, lo, hi, g, field, cover, mx, my) },
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `level` holds `Isa::V4`, which only `detect` builds, after it has seen every
        // feature the wrapper enables on this CPU.
        Isa::V4 => unsafe { v4::dense_row_v4(d, lo, hi, g, field, cover, mx, my) },
    }
}
