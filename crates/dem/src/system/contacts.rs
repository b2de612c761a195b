//! The contact forces of the Verlet list's pairs and wall candidates, computed in parallel
//! over particle ranges (see [`verlet`](super::verlet) for the order that keeps them
//! independent of the thread count), and the measures of the contacts: touching pairs, the
//! largest overlap and the stored elastic energy.

use super::Dem;
use super::integrator::step_grain;
use super::verlet::{NO_BOND, PairSlot, Periodic, WallSlot};
use crate::contact::linear_spring_dashpot::{self as lsd, History, PairLoad, Prepared};
use crate::wall::Wall;
use glam::DVec2;

/// The per-particle data the pair loop reads (gathered from the arrays of one particle).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Kin {
    /// Position.
    pub(super) x: DVec2,
    /// Velocity over the drift (v½).
    pub(super) vh: DVec2,
    /// Predicted velocity at the force time (v*).
    pub(super) vp: DVec2,
    /// Angular velocity over the drift.
    pub(super) wh: f64,
    /// Radius.
    pub(super) r: f64,
}

/// What the pair loop reads, shared by all its tasks.
struct PairCtx<'a> {
    grain: usize,
    x: &'a [DVec2],
    vh: &'a [DVec2],
    vp: &'a [DVec2],
    wh: &'a [f64],
    r: &'a [f64],
    p: Prepared,
    dt: f64,
    periodic: Periodic,
    walls: &'a [Wall],
    nb_start: &'a [u32],
    wl_start: &'a [u32],
}

/// Pair and wall forces of particles `i0..i1`; the slices start at those particles' first
/// pair, wall slot and particle. Splits in halves with `rayon::join` down to `ctx.grain`.
#[allow(clippy::too_many_arguments)] // the disjoint output slices are split together
fn pair_range(
    ctx: &PairCtx<'_>,
    i0: usize,
    i1: usize,
    nb: &mut [PairSlot],
    loads: &mut [PairLoad],
    own_f: &mut [DVec2],
    own_t: &mut [f64],
    wl: &mut [WallSlot],
) {
    if i1 - i0 > ctx.grain {
        let mid = i0 + (i1 - i0) / 2;
        let kp = (ctx.nb_start[mid] - ctx.nb_start[i0]) as usize;
        let kw = (ctx.wl_start[mid] - ctx.wl_start[i0]) as usize;
        let (nb_a, nb_b) = nb.split_at_mut(kp);
        let (ld_a, ld_b) = loads.split_at_mut(kp);
        let (of_a, of_b) = own_f.split_at_mut(mid - i0);
        let (ot_a, ot_b) = own_t.split_at_mut(mid - i0);
        let (wl_a, wl_b) = wl.split_at_mut(kw);
        rayon::join(
            || pair_range(ctx, i0, mid, nb_a, ld_a, of_a, ot_a, wl_a),
            || pair_range(ctx, mid, i1, nb_b, ld_b, of_b, ot_b, wl_b),
        );
        return;
    }
    let base = ctx.nb_start[i0] as usize;
    let wbase = ctx.wl_start[i0] as usize;
    let kin = |k: usize| Kin {
        x: ctx.x[k],
        vh: ctx.vh[k],
        vp: ctx.vp[k],
        wh: ctx.wh[k],
        r: ctx.r[k],
    };
    let (dt, p) = (ctx.dt, &ctx.p);
    for (o, (of, ot)) in own_f.iter_mut().zip(own_t.iter_mut()).enumerate() {
        let i = i0 + o;
        let a = kin(i);
        let mut f = DVec2::ZERO;
        let mut tq = 0.0;
        let (s, e) = (
            ctx.nb_start[i] as usize - base,
            ctx.nb_start[i + 1] as usize - base,
        );
        for (slot, load) in nb[s..e].iter_mut().zip(loads[s..e].iter_mut()) {
            if slot.bond != NO_BOND {
                *load = PairLoad::default();
                continue;
            }
            let b = &kin(slot.j as usize);
            let d = ctx.periodic.image(b.x - a.x);
            let dist2 = d.length_squared();
            let rs = a.r + b.r;
            if dist2 > rs * rs {
                if slot.hist != History::default() {
                    slot.hist = History::default();
                }
                *load = PairLoad::default();
                continue;
            }
            let dist = dist2.sqrt();
            let n = d * dist.recip();
            let delta = rs - dist;
            let l = lsd::evaluate(
                p,
                &mut slot.hist,
                n,
                delta,
                a.r - 0.5 * delta,
                b.r - 0.5 * delta,
                slot.damp,
                a.r * b.r / rs,
                dt,
                b.vh - a.vh,
                (a.wh, b.wh),
                b.vp - a.vp,
            );
            f += l.force;
            tq += l.torque_1;
            *load = l;
        }
        let (s, e) = (
            ctx.wl_start[i] as usize - wbase,
            ctx.wl_start[i + 1] as usize - wbase,
        );
        for slot in wl[s..e].iter_mut() {
            let q = ctx.walls[slot.wall as usize].nearest_point(a.x);
            let d = q - a.x;
            let dist2 = d.length_squared();
            if dist2 > a.r * a.r {
                slot.hist = History::default();
                continue;
            }
            let dist = dist2.sqrt();
            let n = d * dist.recip();
            let delta = a.r - dist;
            let l = lsd::evaluate(
                p,
                &mut slot.hist,
                n,
                delta,
                a.r - delta,
                0.0,
                slot.damp,
                a.r,
                dt,
                -a.vh,
                (a.wh, 0.0),
                -a.vp,
            );
            f += l.force;
            tq += l.torque_1;
        }
        *of = f;
        *ot = tq;
    }
}

impl Dem {
    /// Pair, wall and bond forces at the current positions into `own_force`/`own_torque`
    /// (and `pair_load`), growing the springs by the drift over `dt`.
    pub(super) fn compute_internal(&mut self, dt: f64) {
        let ctx = PairCtx {
            grain: step_grain(self.particles.len()),
            x: &self.particles.position,
            vh: &self.particles.velocity,
            vp: &self.integ.vel_pred,
            wh: &self.particles.angular_velocity,
            r: &self.particles.radius,
            p: self.settings.prepared,
            dt,
            periodic: self.settings.periodic,
            walls: &self.settings.walls,
            nb_start: &self.verlet.nb_start,
            wl_start: &self.verlet.wl_start,
        };
        let n = self.particles.len();
        pair_range(
            &ctx,
            0,
            n,
            &mut self.verlet.nb,
            &mut self.verlet.pair_load,
            &mut self.integ.own_force,
            &mut self.integ.own_torque,
            &mut self.verlet.wl,
        );
        self.compute_bonds(dt);
    }

    /// The touching unbonded pairs (i < j, overlap ≥ 0) in canonical order.
    pub fn touching_pairs(&self) -> Vec<(usize, usize)> {
        let p = &self.particles;
        let mut out = Vec::new();
        for i in 0..p.len() {
            for s in &self.verlet.nb
                [self.verlet.nb_start[i] as usize..self.verlet.nb_start[i + 1] as usize]
            {
                let j = s.j as usize;
                let dist = self
                    .settings
                    .periodic
                    .image(p.position[j] - p.position[i])
                    .length();
                if s.bond == NO_BOND && dist <= p.radius[i] + p.radius[j] {
                    out.push((i, j));
                }
            }
        }
        out
    }

    /// The number of touching unbonded pairs (overlap ≥ 0), wall contacts excluded.
    pub fn contact_count(&self) -> usize {
        let p = &self.particles;
        let mut count = 0;
        for i in 0..p.len() {
            for s in &self.verlet.nb
                [self.verlet.nb_start[i] as usize..self.verlet.nb_start[i + 1] as usize]
            {
                let j = s.j as usize;
                let dist = self
                    .settings
                    .periodic
                    .image(p.position[j] - p.position[i])
                    .length();
                if s.bond == NO_BOND && dist <= p.radius[i] + p.radius[j] {
                    count += 1;
                }
            }
        }
        count
    }

    /// The largest overlap of an unbonded pair or wall contact as a fraction of the smaller
    /// radius.
    pub fn max_overlap_ratio(&self) -> f64 {
        let p = &self.particles;
        let mut worst = 0.0f64;
        for i in 0..p.len() {
            for s in &self.verlet.nb
                [self.verlet.nb_start[i] as usize..self.verlet.nb_start[i + 1] as usize]
            {
                let j = s.j as usize;
                let dist = self
                    .settings
                    .periodic
                    .image(p.position[j] - p.position[i])
                    .length();
                if s.bond == NO_BOND {
                    worst = worst
                        .max((p.radius[i] + p.radius[j] - dist) / p.radius[i].min(p.radius[j]));
                }
            }
            for s in &self.verlet.wl
                [self.verlet.wl_start[i] as usize..self.verlet.wl_start[i + 1] as usize]
            {
                let d = (self.settings.walls[s.wall as usize].nearest_point(p.position[i])
                    - p.position[i])
                    .length();
                worst = worst.max((p.radius[i] - d) / p.radius[i]);
            }
        }
        worst
    }

    /// Elastic energy stored in contacts and bonds at the current positions (J): ½k_nδ² of
    /// touching pairs and walls, ½ξ²k_t and the rolling spring, and for bonds ½K_n^b δ² (the
    /// secant ½Fδ once softened), ½K_t^b ξ², ½k_r Δθ².
    pub fn elastic_energy(&self) -> f64 {
        let p = &self.particles;
        let pr = &self.settings.prepared;
        let mut e = 0.0;
        let spring = |delta: f64, h: &History, r_eff: f64| {
            let mut e = 0.5 * pr.kn * delta * delta + 0.5 * pr.kt * h.tangential_m.powi(2);
            if pr.mu_roll > 0.0 {
                e += 0.5 * pr.kt * r_eff * r_eff * h.rolling_rad.powi(2);
            }
            e
        };
        for i in 0..p.len() {
            for s in &self.verlet.nb
                [self.verlet.nb_start[i] as usize..self.verlet.nb_start[i + 1] as usize]
            {
                let j = s.j as usize;
                let dist = self
                    .settings
                    .periodic
                    .image(p.position[j] - p.position[i])
                    .length();
                let delta = p.radius[i] + p.radius[j] - dist;
                if s.bond == NO_BOND && delta >= 0.0 {
                    let r_eff = p.radius[i] * p.radius[j] / (p.radius[i] + p.radius[j]);
                    e += spring(delta, &s.hist, r_eff);
                }
            }
            for s in &self.verlet.wl
                [self.verlet.wl_start[i] as usize..self.verlet.wl_start[i + 1] as usize]
            {
                let d = (self.settings.walls[s.wall as usize].nearest_point(p.position[i])
                    - p.position[i])
                    .length();
                let delta = p.radius[i] - d;
                if delta >= 0.0 {
                    e += spring(delta, &s.hist, p.radius[i]);
                }
            }
        }
        if let Some(law) = &self.bonds.law {
            for (b, bond) in self
                .bonds
                .list
                .iter()
                .enumerate()
                .filter(|(_, b)| !b.broken)
            {
                let dist = self
                    .settings
                    .periodic
                    .image(p.position[bond.j] - p.position[bond.i])
                    .length();
                let delta = bond.rest_distance_m - dist;
                e += 0.5 * bond.normal_force_n * delta;
                e += 0.5 * law.tangential_stiffness_n_per_m * bond.tangential_m.powi(2);
                let rot = p.angle[bond.j] - p.angle[bond.i] - bond.rest_rotation_rad;
                e += 0.5 * self.bonds.kr[b] * rot * rot;
            }
        }
        e
    }
}
