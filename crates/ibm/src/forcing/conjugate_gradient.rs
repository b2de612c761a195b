//! The implicit correction: conjugate gradients on M g = s with M = I ∘ S (Wu & Shu 2009, in
//! the symmetric form). M_kl = Σ_c w_kc w_lc is symmetric and positive semi-definite; it is
//! definite unless markers crowd closer than the kernel resolves, and CG converges on the
//! smooth slip that the fluid produces either way.

use super::multi_direct::apply_total;
use crate::boundary::Workspace;
use crate::field::FluidViewMut;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    // Sequential on purpose: a fixed summation order makes the result independent of the
    // thread count.
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn max_norm(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max)
}

/// q = M p, using the workspace's scratch grid (left zero on return).
fn apply_m(ws: &mut Workspace) {
    let Workspace {
        stencils,
        px,
        py,
        qx,
        qy,
        scratch_x,
        scratch_y,
        ..
    } = ws;
    stencils.spread2(px, py, scratch_x, scratch_y);
    stencils.interpolate2(scratch_x, scratch_y, qx, qy);
    stencils.clear2(scratch_x, scratch_y);
}

/// Solves for the strengths until the largest slip is at most `target`, applies them, and
/// returns the iterations used. The initial slip
/// is in `ws.sx`, `ws.sy` (not multiplied by Δs).
pub(crate) fn implicit(
    ws: &mut Workspace,
    view: &mut FluidViewMut<'_>,
    target: f64,
    max_iterations: usize,
) -> usize {
    let n = ws.sx.len();
    // r = s − M g with g = 0.
    ws.rx.copy_from_slice(&ws.sx);
    ws.ry.copy_from_slice(&ws.sy);
    ws.px.copy_from_slice(&ws.sx);
    ws.py.copy_from_slice(&ws.sy);
    ws.gx[..n].fill(0.0);
    ws.gy[..n].fill(0.0);
    let mut rr = dot(&ws.rx, &ws.rx) + dot(&ws.ry, &ws.ry);
    let mut iterations = 0;
    while iterations < max_iterations && max_norm(&ws.rx, &ws.ry) > target && rr > 0.0 {
        apply_m(ws);
        let pq = dot(&ws.px, &ws.qx) + dot(&ws.py, &ws.qy);
        if pq <= 0.0 {
            break;
        }
        let alpha = rr / pq;
        for k in 0..n {
            ws.gx[k] += alpha * ws.px[k];
            ws.gy[k] += alpha * ws.py[k];
            ws.rx[k] -= alpha * ws.qx[k];
            ws.ry[k] -= alpha * ws.qy[k];
        }
        let rr_new = dot(&ws.rx, &ws.rx) + dot(&ws.ry, &ws.ry);
        let beta = rr_new / rr;
        rr = rr_new;
        for k in 0..n {
            ws.px[k] = ws.rx[k] + beta * ws.px[k];
            ws.py[k] = ws.ry[k] + beta * ws.py[k];
        }
        iterations += 1;
    }
    apply_total(ws, view);
    iterations
}
