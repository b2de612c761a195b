//! Bonds: their creation when the system is built ([`BondCreation`]) and their forces every
//! step (the strain-softening law of [`crate::bond::strain_softening`], with its dashpots, and
//! breakage in tension or shear).

use super::contacts::Kin;
use super::verlet::{NO_BOND, Periodic};
use super::{BondCreation, Dem, DemConfig};
use crate::bond::{Bond, BondLaw, BreakMode, Breakage};
use crate::contact::linear_spring_dashpot::History;
use crate::error::DemError;
use crate::neighbour::CellList;
use crate::particles::Particles;

/// The bonds of a system and what is derived from them.
#[derive(Clone, Debug)]
pub(super) struct Bonds {
    /// The bond law (`DemConfig::bond`).
    pub(super) law: Option<BondLaw>,
    /// The bonds, sorted by (i, j), broken ones flagged.
    pub(super) list: Vec<Bond>,
    /// Each bond's slot in the Verlet list's pairs, or [`NO_BOND`].
    pub(super) slot: Vec<u32>,
    /// Each bond's rotational stiffness k_r (N·m/rad).
    pub(super) kr: Vec<f64>,
    /// Every breakage so far, in order.
    pub(super) breakages: Vec<Breakage>,
}

impl Bonds {
    /// The bonds `creation` asks for (checked: a bond law is needed, indices in range, no
    /// bond of a particle with itself, a gap tolerance in [0, R_max]), each starting unloaded
    /// at its current distance and relative rotation (an overlapped pair of
    /// [`BondCreation::ExplicitUnderLoad`] at its contact's compression). `r_max` is the
    /// largest radius (m).
    ///
    /// The vectors are allocated at their final length (the gap search counts before it
    /// collects), and the breakage record has room for every bond (each breaks at most once),
    /// so none of them grows later: see [`memory_bound_bytes`](super::memory_bound_bytes).
    pub(super) fn create(
        creation: &BondCreation,
        config: &DemConfig,
        particles: &Particles,
        periodic: Periodic,
        r_max: f64,
    ) -> Result<Self, DemError> {
        let d = config.domain;
        let n = particles.len();
        let mut pairs: Vec<(usize, usize)> = match creation {
            BondCreation::None => Vec::new(),
            BondCreation::Explicit { pairs } | BondCreation::ExplicitUnderLoad { pairs } => {
                pairs.clone()
            }
            BondCreation::GapTolerance { gap_m } => {
                let gap_m = *gap_m;
                // See `BondCreation::GapTolerance` for why the limit is the largest radius.
                if !(gap_m >= 0.0 && (gap_m <= r_max || n == 0)) {
                    return Err(DemError::OutOfRange {
                        what: "bond gap tolerance (m)",
                        value: gap_m,
                        lo: 0.0,
                        hi: r_max,
                        fix: "a bond bridges grains that touch or nearly touch (its width is 2 min(R1, R2)); across a gap wider than the largest radius it is a beam, not a bond, and it bonds each grain to ever more others (all of them: O(N^2) work every step); use a gap of a few per cent of the radius",
                    });
                }
                let mut cl = CellList::new(
                    d.min,
                    d.max,
                    (2.0 * r_max + gap_m).max(f64::MIN_POSITIVE),
                    periodic.on,
                    n,
                );
                cl.build(&particles.position);
                // Every pair (i < j) with a surface gap below `gap_m`, in order.
                let each = |f: &mut dyn FnMut(usize, usize)| {
                    for i in 0..n {
                        cl.for_each_near(particles.position[i], |j| {
                            if j > i {
                                let dist = periodic
                                    .image(particles.position[j] - particles.position[i])
                                    .length();
                                if dist < particles.radius[i] + particles.radius[j] + gap_m {
                                    f(i, j);
                                }
                            }
                        });
                    }
                };
                let mut count = 0;
                each(&mut |_, _| count += 1);
                let mut out = Vec::with_capacity(count);
                each(&mut |i, j| out.push((i, j)));
                out
            }
        };
        if !pairs.is_empty() && config.bond.is_none() {
            return Err(DemError::NoBondLaw);
        }
        for p in pairs.iter_mut() {
            if p.0 == p.1 || p.0 >= n || p.1 >= n {
                return Err(DemError::BadBond { a: p.0, b: p.1, n });
            }
            if p.0 > p.1 {
                *p = (p.1, p.0);
            }
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut bond_list = Vec::with_capacity(pairs.len());
        let under_load = matches!(creation, BondCreation::ExplicitUnderLoad { .. });
        for &(i, j) in &pairs {
            let dist = periodic
                .image(particles.position[j] - particles.position[i])
                .length();
            let rest = if under_load {
                dist.max(particles.radius[i] + particles.radius[j])
            } else {
                dist
            };
            bond_list.push(Bond::new(
                i,
                j,
                rest,
                particles.angle[j] - particles.angle[i],
            ));
        }
        let bond_kr = bond_list
            .iter()
            .map(|b| {
                config.bond.as_ref().map_or(0.0, |l| {
                    l.rotational_stiffness(particles.radius[b.i], particles.radius[b.j])
                })
            })
            .collect();
        let bond_list_len = bond_list.len();
        Ok(Self {
            law: config.bond,
            slot: vec![NO_BOND; bond_list.len()],
            list: bond_list,
            kr: bond_kr,
            breakages: Vec::with_capacity(bond_list_len),
        })
    }
}

impl Dem {
    /// Bond forces at the current positions into `own_force`/`own_torque`, growing the
    /// tangential springs by the drift over `dt`; a bond that breaks is recorded and its pair
    /// becomes an ordinary contact with fresh history.
    pub(super) fn compute_bonds(&mut self, dt: f64) {
        let Some(law) = self.bonds.law else { return };
        for b in 0..self.bonds.list.len() {
            let bond = &mut self.bonds.list[b];
            if bond.broken {
                continue;
            }
            let (i, j) = (bond.i, bond.j);
            let p = &self.particles;
            let kin = |k: usize| Kin {
                x: p.position[k],
                vh: p.velocity[k],
                vp: self.integ.vel_pred[k],
                wh: p.angular_velocity[k],
                r: p.radius[k],
            };
            let (ki, kj) = (kin(i), kin(j));
            let d = self.settings.periodic.image(kj.x - ki.x);
            let dist = d.length();
            let nrm = d / dist;
            let t = nrm.perp();
            let delta = bond.rest_distance_m - dist;
            let li = ki.r * dist / (ki.r + kj.r);
            let lj = dist - li;
            let mut broke = None;
            let mut min_overlap = bond.min_overlap_m;
            let fn_ = law.normal_force(delta, &mut min_overlap);
            let vt = (kj.vh - ki.vh).dot(t) - (ki.wh * li + kj.wh * lj);
            let xi = bond.tangential_m + vt * dt;
            let ft = law.tangential_stiffness_n_per_m * xi;
            match fn_ {
                None => broke = Some(BreakMode::Tension),
                Some(f) => {
                    if ft.abs() > law.shear_strength_n + law.friction * f.max(0.0) {
                        broke = Some(BreakMode::Shear);
                    }
                }
            }
            if let Some(mode) = broke {
                bond.broken = true;
                bond.normal_force_n = 0.0;
                bond.tangential_force_n = 0.0;
                self.bonds.breakages.push(Breakage {
                    time_s: self.integ.time + dt,
                    particles: (i, j),
                    position: ki.x + li * nrm,
                    mode,
                });
                let slot = self.bonds.slot[b];
                if slot != NO_BOND {
                    self.verlet.nb[slot as usize].bond = NO_BOND;
                    self.verlet.nb[slot as usize].hist = History::default();
                }
                continue;
            }
            let f = fn_.unwrap_or(0.0);
            bond.min_overlap_m = min_overlap;
            bond.tangential_m = xi;
            bond.normal_force_n = f;
            bond.tangential_force_n = ft;
            let rot = (self.particles.angle[j] - self.particles.angle[i]) - bond.rest_rotation_rad;
            let tr = self.bonds.kr[b] * rot;
            // The dashpots on the relative velocity at this time (the predicted velocities, as
            // the contacts' dashpots), normal, tangential and rotational; not counted towards
            // breaking. The rotational one, c = 2ζ√(k_r I*), damps the mode in which a pair
            // counter-rotates without slip at the bond: there the normal and tangential
            // dashpots see nothing, and the undamped k_r spring (a period far below the fluid
            // step for silt's grains) let such pairs spin up to thousands of rad/s.
            let trd = if law.damping_ratio > 0.0 {
                let ii = p.inertia[i] + p.added_inertia[i];
                let ij = p.inertia[j] + p.added_inertia[j];
                let i_star = ii * ij / (ii + ij);
                2.0 * law.damping_ratio
                    * (self.bonds.kr[b] * i_star).sqrt()
                    * (self.integ.angvel_pred[j] - self.integ.angvel_pred[i])
            } else {
                0.0
            };
            let tr = tr + trd;
            let (fd, ftd) = if law.damping_ratio > 0.0 {
                let (mi, mj) = (p.mass[i] + p.added_mass[i], p.mass[j] + p.added_mass[j]);
                let m_star = mi * mj / (mi + mj);
                let dv = kj.vp - ki.vp;
                let (wi, wj) = (self.integ.angvel_pred[i], self.integ.angvel_pred[j]);
                let vn = dv.dot(nrm);
                let vtp = dv.dot(t) - (wi * li + wj * lj);
                let c = |k: f64| 2.0 * law.damping_ratio * (k * m_star).sqrt();
                (
                    c(law.normal_stiffness_n_per_m) * vn,
                    c(law.tangential_stiffness_n_per_m) * vtp,
                )
            } else {
                (0.0, 0.0)
            };
            let force = (fd - f) * nrm + (ft + ftd) * t;
            self.integ.own_force[i] += force;
            self.integ.own_force[j] -= force;
            self.integ.own_torque[i] += li * (ft + ftd) + tr;
            self.integ.own_torque[j] += lj * (ft + ftd) - tr;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::packing::{PackingSpec, PackingTarget, generate};
    use crate::{BondCreation, Dem, DemConfig, DemError, Domain};
    use glam::DVec2;

    #[test]
    fn the_gap_tolerance_is_at_most_the_largest_radius() {
        // 300 grains of 1.5–2.5 mm: a gap as wide as the box used to bond all 44 850 pairs.
        let side = 0.07;
        let spec = PackingSpec {
            target: PackingTarget::Count { count: 300 },
            ..PackingSpec::new(DVec2::ZERO, DVec2::splat(side), 1.5e-3, 2.5e-3, 2650.0, 5)
        };
        let p = generate(&spec).unwrap();
        let r_max = p.radius.iter().copied().fold(0.0, f64::max);
        let mut config = DemConfig::new(Domain::new(DVec2::ZERO, DVec2::splat(side)));
        config.bond = Some(Default::default());
        let build = |gap_m: f64| {
            Dem::new(
                config.clone(),
                p.clone(),
                Vec::new(),
                BondCreation::GapTolerance { gap_m },
            )
        };
        for gap in [side, 1.0001 * r_max, f64::INFINITY, f64::NAN, -1e-9] {
            match build(gap) {
                Err(DemError::OutOfRange { hi, what, .. }) => {
                    assert_eq!(hi, r_max);
                    assert!(what.contains("gap"));
                }
                other => panic!("gap {gap}: {other:?}"),
            }
        }
        // At the limit each grain has a bounded number of bonds: at most
        // ⌊(π/√12)((3 R_max + R_min)/R_min)²⌋ − 1 partners (about 31 here).
        let dem = build(r_max).unwrap();
        let mut partners = vec![0usize; p.len()];
        for b in dem.bonds() {
            partners[b.i] += 1;
            partners[b.j] += 1;
        }
        let r_min = p.radius.iter().copied().fold(f64::INFINITY, f64::min);
        let most = (std::f64::consts::PI / 12f64.sqrt() * ((3.0 * r_max + r_min) / r_min).powi(2))
            .floor() as usize
            - 1;
        assert!(partners.iter().all(|&k| k <= most), "{most}");
        assert!(dem.bonds().len() < 300 * most / 2);
        assert!(build(0.0).is_ok());
    }
}
