//! The unrelaxed multi-direct forcing passes (the paper's steps 3–7, capped as in Breugem 2012).

use crate::boundary::Workspace;
use crate::field::FluidViewMut;

/// Runs `count` passes; the strengths g_k = Σ δU_k Δs_k accumulate in `ws.gx`, `ws.gy`. On
/// entry `ws.ux_m`, `ws.uy_m` hold u interpolated from `view` (the first pass reuses them).
///
/// Each pass spreads its slip into the velocity only; the force density gains 2 ρ_c S g once,
/// in the last pass's traversal. Since ρ is held fixed over the passes this equals the sum of
/// the passes' 2 ρ_c S δU Δs (to round-off), at half the scattered writes.
pub(crate) fn passes(ws: &mut Workspace, view: &mut FluidViewMut<'_>, count: usize) -> usize {
    for pass in 0..count {
        if pass > 0 {
            ws.stencils
                .interpolate2(view.ux, view.uy, &mut ws.ux_m, &mut ws.uy_m);
        }
        let n = ws.ux_m.len();
        let m = &ws.markers;
        for (k, (((sx, sy), gx), gy)) in ws.sx[..n]
            .iter_mut()
            .zip(&mut ws.sy[..n])
            .zip(&mut ws.gx[..n])
            .zip(&mut ws.gy[..n])
            .enumerate()
        {
            let ds = m.ds[k];
            *sx = (m.vx[k] - ws.ux_m[k]) * ds;
            *sy = (m.vy[k] - ws.uy_m[k]) * ds;
            *gx += *sx;
            *gy += *sy;
        }
        if pass + 1 < count {
            ws.stencils
                .spread2(&ws.sx, &ws.sy, &mut *view.ux, &mut *view.uy);
        } else {
            ws.stencils.spread_velocity_and_force(
                (&ws.sx, &ws.sy),
                (&ws.gx, &ws.gy),
                view.density,
                &mut *view.ux,
                &mut *view.uy,
                &mut *view.fx,
                &mut *view.fy,
            );
        }
    }
    count
}

/// Spreads the accumulated strengths g into the fluid: u_c += Σ w_kc g_k,
/// f_c += 2 ρ_c Σ w_kc g_k.
pub(crate) fn apply_total(ws: &Workspace, view: &mut FluidViewMut<'_>) {
    ws.stencils.spread_velocity_and_force(
        (&ws.gx, &ws.gy),
        (&ws.gx, &ws.gy),
        view.density,
        &mut *view.ux,
        &mut *view.uy,
        &mut *view.fx,
        &mut *view.fy,
    );
}
