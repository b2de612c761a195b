//! The unrelaxed multi-direct forcing passes (the paper's steps 3–7, capped as in Breugem 2012).

use crate::boundary::Workspace;
use crate::field::FluidViewMut;

/// Runs `count` passes; the strengths g_k = Σ δU_k Δs_k accumulate in `ws.gx`, `ws.gy`. On
/// entry `ws.ux_m`, `ws.uy_m` hold u interpolated from `view` (the first pass reuses them).
pub(crate) fn passes(ws: &mut Workspace, view: &mut FluidViewMut<'_>, count: usize) -> usize {
    for pass in 0..count {
        if pass > 0 {
            ws.stencils
                .interpolate2(view.ux, view.uy, &mut ws.ux_m, &mut ws.uy_m);
        }
        for k in 0..ws.ux_m.len() {
            let ds = ws.markers.ds[k];
            let sx = (ws.markers.vx[k] - ws.ux_m[k]) * ds;
            let sy = (ws.markers.vy[k] - ws.uy_m[k]) * ds;
            ws.sx[k] = sx;
            ws.sy[k] = sy;
            ws.gx[k] += sx;
            ws.gy[k] += sy;
        }
        apply(ws, view, Strength::Slip);
    }
    count
}

/// Which marker vector [`apply`] spreads.
pub(crate) enum Strength {
    /// `ws.sx`, `ws.sy`: one pass's slip times Δs.
    Slip,
    /// `ws.gx`, `ws.gy`: the accumulated strengths.
    Total,
}

/// Spreads a marker vector v into the fluid: u_c += Σ w_kc v_k, f_c += 2 ρ_c Σ w_kc v_k.
pub(crate) fn apply(ws: &Workspace, view: &mut FluidViewMut<'_>, which: Strength) {
    let (vx, vy) = match which {
        Strength::Slip => (&ws.sx, &ws.sy),
        Strength::Total => (&ws.gx, &ws.gy),
    };
    let rho = view.density;
    ws.stencils.for_each_band(
        [&mut *view.ux, &mut *view.uy, &mut *view.fx, &mut *view.fy],
        |out, local, k, w, cell| {
            let dx = w * vx[k];
            let dy = w * vy[k];
            let two_rho = 2.0 * rho[cell];
            out[0][local] += dx;
            out[1][local] += dy;
            out[2][local] += two_rho * dx;
            out[3][local] += two_rho * dy;
        },
    );
}
