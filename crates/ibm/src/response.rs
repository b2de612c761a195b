//! The immersed boundary's linear response to a change of one body's rigid motion: the data
//! an implicit added-mass treatment needs.
//!
//! One forcing step is affine in the marker velocities: with u* held, changing the body's
//! velocity by δV = (δU_x, δU_y, δω) changes the velocity correction of the fluid by
//! Σ_m δV_m φ_m(x) and the body's load by J δV, where φ_m is the correction that the same
//! forcing (the same stencils, passes or conjugate gradients) makes for the unit rigid mode m
//! with u* = 0, and J (3 × 3) is the load that correction puts on the body: the markers'
//! reaction −2 b Σ_k ρ_k g_k (and its torque) plus the change ρ_f Σ_c α_c φ_c of the
//! internal-fluid term over the body's circle.
//!
//! A light body integrated explicitly sees the fluid's reaction to its acceleration one step
//! late; that lag is what makes explicit coupling fail below ρ_b/ρ_f ≈ 1.2. With the response,
//! the body takes −J Δt as an added mass for the step's velocity change, and after the body
//! update the caller adds Σ_m δV_m φ_m to the fluid ([`RigidResponse::apply`]): the fluid then
//! moves with the body's *new* velocity at the markers within the step, and the force the
//! fluid receives is exactly minus the load the body took (J δV), so momentum stays balanced.
//! Only the fluid's instantaneous answer is implicit; what the fluid does over the following
//! steps (pressure waves, vorticity) still reaches the body through the next steps' forcing.
//!
//! The response is that of the body alone (the other bodies' markers are not re-solved), and
//! for the conjugate-gradient forcing it is solved to round-off: both are approximations of
//! the implicitness only, never of the momentum balance, which holds for whatever field is
//! applied because J is computed from that field.

use crate::body::BodyKinematics;
use crate::boundary::ImmersedBoundary;
use crate::field::FluidView;
use crate::forcing::Forcing;
use crate::internal_fluid::for_each_inside;
use glam::DVec2;

/// The rigid modes of a body, in the order of [`RigidResponse`]'s arrays.
pub const MODES: usize = 3;

/// The response of one body's forcing to a unit change of each rigid mode (translation x,
/// translation y, rotation), lattice units (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RigidResponse {
    /// The cells the body's stencils touch (flat indices, ascending).
    pub cells: Vec<usize>,
    /// The velocity correction per unit of each mode, one entry per cell of `cells`.
    pub velocity: [Vec<DVec2>; MODES],
    /// The markers' reaction per unit of each mode: `marker_load[mode] = (F_x, F_y, T)`.
    pub marker_load: [[f64; MODES]; MODES],
    /// The internal-fluid term's change per unit of each mode (ρ_f = 1, per lattice depth).
    pub internal_load: [[f64; MODES]; MODES],
}

impl RigidResponse {
    /// The response of body `body` of `ibm` for the stencils and marker densities of its last
    /// [`ImmersedBoundary::step`]; `kinematics` is the body's state in that step (its centre
    /// is the rotation's axis and the internal-fluid circle's centre) and `view` the fluid of
    /// that step (the mask, for the internal-fluid cells). Rotation is about the centre at
    /// unit rate, ω × r = (−r_y, r_x).
    ///
    /// # Panics
    /// If `body` is not a body of `ibm`.
    pub fn of(
        ibm: &ImmersedBoundary,
        body: usize,
        kinematics: &BodyKinematics,
        view: &FluidView<'_>,
    ) -> Self {
        let markers = ibm.markers();
        let range = markers.ranges[body].clone();
        let stencils = ibm.stencils();
        // The local patch: every cell the body's markers touch.
        let mut cells: Vec<usize> = range
            .clone()
            .flat_map(|k| stencils.entries(k).map(|(c, _)| c))
            .collect();
        cells.sort_unstable();
        cells.dedup();
        let local = |c: usize| cells.binary_search(&c).expect("a stencil cell of the body");
        let entries: Vec<Vec<(usize, f64)>> = range
            .clone()
            .map(|k| stencils.entries(k).map(|(c, w)| (local(c), w)).collect())
            .collect();
        let ds: Vec<f64> = range.clone().map(|k| markers.ds[k]).collect();
        let arm: Vec<DVec2> = range
            .clone()
            .map(|k| DVec2::new(markers.x[k], markers.y[k]) - kinematics.centre)
            .collect();
        let rho: Vec<f64> = range.clone().map(|k| ibm.marker_density()[k]).collect();
        let operator = Local {
            entries: &entries,
            cells: cells.len(),
        };
        let b = ibm.config().thickness_lattice;

        let mut velocity: [Vec<DVec2>; MODES] = Default::default();
        let mut marker_load = [[0.0; MODES]; MODES];
        for (mode, (field, load)) in velocity.iter_mut().zip(&mut marker_load).enumerate() {
            let target: Vec<DVec2> = arm
                .iter()
                .map(|r| match mode {
                    0 => DVec2::X,
                    1 => DVec2::Y,
                    _ => DVec2::new(-r.y, r.x),
                })
                .collect();
            let strength = match ibm.config().forcing {
                Forcing::Passes { passes } => operator.passes(&target, &ds, passes),
                Forcing::Implicit { max_iterations, .. } => {
                    operator.conjugate_gradient(&target, max_iterations.max(4 * target.len()))
                }
            };
            *field = operator.spread(&strength);
            let (mut force, mut torque) = (DVec2::ZERO, 0.0);
            for ((g, r), rho) in strength.iter().zip(&arm).zip(&rho) {
                let f = -2.0 * b * rho * *g;
                force += f;
                torque += r.perp_dot(f);
            }
            *load = [force.x, force.y, torque];
        }

        let mut internal_load = [[0.0; MODES]; MODES];
        for_each_inside(&view.grid, kinematics, view.fluid, |cell, alpha, r| {
            if let Ok(i) = cells.binary_search(&cell) {
                for (load, field) in internal_load.iter_mut().zip(&velocity) {
                    let du = field[i];
                    load[0] += b * alpha * du.x;
                    load[1] += b * alpha * du.y;
                    load[2] += b * alpha * r.perp_dot(du);
                }
            }
        });
        RigidResponse {
            cells,
            velocity,
            marker_load,
            internal_load,
        }
    }

    /// J: the body's load (F_x, F_y, T) per unit of each mode, markers plus internal term:
    /// `jacobian()[row][mode]`.
    pub fn jacobian(&self) -> [[f64; MODES]; MODES] {
        let (m, i) = (self.marker_jacobian(), transpose(&self.internal_load));
        let mut j = m;
        for (jr, ir) in j.iter_mut().zip(&i) {
            for (a, b) in jr.iter_mut().zip(ir) {
                *a += b;
            }
        }
        j
    }

    /// The markers' part of [`RigidResponse::jacobian`]: minus the force and torque the
    /// correction gives the fluid, per unit of each mode, `[row][mode]`.
    pub fn marker_jacobian(&self) -> [[f64; MODES]; MODES] {
        transpose(&self.marker_load)
    }

    /// The velocity correction for a change `dv` = (δU_x, δU_y, δω) of the rigid motion, one
    /// entry per cell of [`RigidResponse::cells`].
    pub fn correction(&self, dv: [f64; MODES]) -> impl Iterator<Item = (usize, DVec2)> + '_ {
        self.cells.iter().enumerate().map(move |(i, &c)| {
            let du = self.velocity[0][i] * dv[0]
                + self.velocity[1][i] * dv[1]
                + self.velocity[2][i] * dv[2];
            (c, du)
        })
    }

    /// Adds the correction for `dv` to the fluid: δu to the velocity and 2 ρ δu (the direct
    /// forcing's force density for a unit step) to the force density, with `density` the
    /// node densities the forcing used. The markers' reaction to what is added is
    /// `marker_load` applied to `dv`, and the internal-fluid term's change `internal_load`.
    ///
    /// # Panics
    /// If a slice is shorter than the highest cell index.
    pub fn apply(
        &self,
        dv: [f64; MODES],
        density: &[f64],
        ux: &mut [f64],
        uy: &mut [f64],
        fx: &mut [f64],
        fy: &mut [f64],
    ) {
        for (c, du) in self.correction(dv) {
            ux[c] += du.x;
            uy[c] += du.y;
            fx[c] += 2.0 * density[c] * du.x;
            fy[c] += 2.0 * density[c] * du.y;
        }
    }
}

fn transpose(a: &[[f64; MODES]; MODES]) -> [[f64; MODES]; MODES] {
    let mut t = [[0.0; MODES]; MODES];
    for (r, row) in a.iter().enumerate() {
        for (c, v) in row.iter().enumerate() {
            t[c][r] = *v;
        }
    }
    t
}

/// Interpolation and spreading restricted to one body's markers and cells.
struct Local<'a> {
    /// Per marker: (local cell, weight).
    entries: &'a [Vec<(usize, f64)>],
    cells: usize,
}

impl Local<'_> {
    fn spread(&self, strength: &[DVec2]) -> Vec<DVec2> {
        let mut field = vec![DVec2::ZERO; self.cells];
        for (e, g) in self.entries.iter().zip(strength) {
            for &(c, w) in e {
                field[c] += w * *g;
            }
        }
        field
    }

    fn interpolate(&self, field: &[DVec2]) -> Vec<DVec2> {
        self.entries
            .iter()
            .map(|e| e.iter().map(|&(c, w)| w * field[c]).sum())
            .collect()
    }

    /// The capped passes with u* = 0: the strengths g_k = Σ_passes (target − I u) Δs.
    fn passes(&self, target: &[DVec2], ds: &[f64], passes: usize) -> Vec<DVec2> {
        let mut g = vec![DVec2::ZERO; target.len()];
        let mut u = vec![DVec2::ZERO; self.cells];
        for pass in 0..passes {
            let at = if pass == 0 {
                vec![DVec2::ZERO; target.len()]
            } else {
                self.interpolate(&u)
            };
            let slip: Vec<DVec2> = target
                .iter()
                .zip(&at)
                .zip(ds)
                .map(|((t, a), ds)| (*t - *a) * *ds)
                .collect();
            for (gk, s) in g.iter_mut().zip(&slip) {
                *gk += *s;
            }
            for (uc, d) in u.iter_mut().zip(self.spread(&slip)) {
                *uc += d;
            }
        }
        g
    }

    /// (I S) g = target by conjugate gradients, to round-off (or `max_iterations`).
    fn conjugate_gradient(&self, target: &[DVec2], max_iterations: usize) -> Vec<DVec2> {
        let dot = |a: &[DVec2], b: &[DVec2]| a.iter().zip(b).map(|(x, y)| x.dot(*y)).sum::<f64>();
        let mut g = vec![DVec2::ZERO; target.len()];
        let mut r = target.to_vec();
        let mut p = r.clone();
        let mut rr = dot(&r, &r);
        let stop = 1e-28 * rr;
        for _ in 0..max_iterations {
            if rr <= stop || rr == 0.0 {
                break;
            }
            let q = self.interpolate(&self.spread(&p));
            let pq = dot(&p, &q);
            if pq <= 0.0 {
                break;
            }
            let alpha = rr / pq;
            for k in 0..g.len() {
                g[k] += alpha * p[k];
                r[k] -= alpha * q[k];
            }
            let rr_new = dot(&r, &r);
            let beta = rr_new / rr;
            rr = rr_new;
            for k in 0..p.len() {
                p[k] = r[k] + beta * p[k];
            }
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::IbmConfig;
    use crate::field::Grid;
    use crate::internal_fluid::internal_moments;
    use crate::kernel::DeltaKernel;
    use crate::markers::MarkerSpacing;
    use crate::setup::SyntheticFluid;

    fn view_of(f: &SyntheticFluid) -> FluidView<'_> {
        FluidView {
            grid: f.grid,
            density: &f.density,
            ux: &f.ux,
            uy: &f.uy,
            fluid: f.fluid.as_deref(),
        }
    }

    /// Steps the forcing twice from the same fluid, with the body's velocity differing by
    /// `dv`; the difference of the outputs must be the response applied to `dv`.
    fn check_linear(forcing: Forcing, walls: bool, centre: DVec2) {
        let grid = Grid::new(40, 36, [true, false]);
        let config = IbmConfig {
            kernel: DeltaKernel::Roma3,
            forcing,
            thickness_lattice: 1.0,
        };
        let base = BodyKinematics {
            centre,
            radius: 5.3,
            velocity: DVec2::new(0.01, -0.004),
            angular_velocity: 2e-3,
            growth_rate: 0.0,
        };
        let dv = [3e-3, -2e-3, 1e-3];
        let moved = BodyKinematics {
            velocity: base.velocity + DVec2::new(dv[0], dv[1]),
            angular_velocity: base.angular_velocity + dv[2],
            ..base
        };
        let run = |body: &BodyKinematics| {
            let mut f = SyntheticFluid::new(grid, 0.02, walls);
            let mut ibm = ImmersedBoundary::new(config, grid).unwrap();
            ibm.add_body(body, MarkerSpacing::Target { spacing: 0.8 })
                .unwrap();
            ibm.step(&mut f.view(), std::slice::from_ref(body)).unwrap();
            let internal = internal_moments(&view_of(&f), body, 1.0);
            (f, ibm, internal)
        };
        let (f0, ibm0, in0) = run(&base);
        let (f1, ibm1, in1) = run(&moved);
        let response = RigidResponse::of(&ibm0, 0, &base, &view_of(&f0));
        // The fluid: the response's correction is the difference of the two steps.
        let mut ux = f0.ux.clone();
        let mut uy = f0.uy.clone();
        let mut fx = f0.fx.clone();
        let mut fy = f0.fy.clone();
        response.apply(dv, &f0.density, &mut ux, &mut uy, &mut fx, &mut fy);
        // The passes are linear to round-off; the CG forcing stops at its slip tolerance
        // (1e-13 of a 0.02 slip: ≈ 2e-15 absolute, times the operator's conditioning).
        let scale = match forcing {
            Forcing::Passes { .. } => 1e-3,
            Forcing::Implicit { .. } => 1e-1,
        };
        for c in 0..grid.cells() {
            for (a, b) in [(ux[c], f1.ux[c]), (uy[c], f1.uy[c])] {
                assert!(
                    (a - b).abs() < 1e-12 * scale,
                    "{forcing:?} cell {c}: u {a} vs {b}"
                );
            }
            for (a, b) in [(fx[c], f1.fx[c]), (fy[c], f1.fy[c])] {
                assert!(
                    (a - b).abs() < 1e-11 * scale,
                    "{forcing:?} cell {c}: f {a} vs {b}"
                );
            }
        }
        // The body: J dv is the difference of the loads and of the internal moments.
        let (l0, l1) = (ibm0.loads()[0], ibm1.loads()[0]);
        let load_change = [
            l1.force.x - l0.force.x,
            l1.force.y - l0.force.y,
            l1.torque - l0.torque,
        ];
        let internal_change = [
            in1.linear.x - in0.linear.x,
            in1.linear.y - in0.linear.y,
            in1.angular - in0.angular,
        ];
        for row in 0..MODES {
            let m: f64 = (0..MODES)
                .map(|k| response.marker_load[k][row] * dv[k])
                .sum();
            let i: f64 = (0..MODES)
                .map(|k| response.internal_load[k][row] * dv[k])
                .sum();
            let tol = 1e-10 * scale * 100.0;
            assert!(
                (m - load_change[row]).abs() < tol,
                "{forcing:?} markers row {row}: {m} vs {}",
                load_change[row]
            );
            assert!(
                (i - internal_change[row]).abs() < tol,
                "{forcing:?} internal row {row}: {i} vs {}",
                internal_change[row]
            );
        }
        // The fluid resists a change of motion: the diagonal of J is negative.
        let j = response.jacobian();
        for (row, jr) in j.iter().enumerate() {
            assert!(jr[row] < 0.0, "{forcing:?}: J[{row}][{row}] = {}", jr[row]);
        }
    }

    #[test]
    fn response_is_the_difference_of_two_forcing_steps_with_passes() {
        check_linear(Forcing::Passes { passes: 3 }, false, DVec2::new(20.3, 17.6));
    }

    #[test]
    fn response_is_the_difference_of_two_forcing_steps_near_a_wall() {
        // Stencils clipped by the solid row j = 0 (renormalised kernels).
        check_linear(Forcing::Passes { passes: 2 }, true, DVec2::new(17.6, 6.4));
    }

    #[test]
    fn response_matches_the_implicit_forcing_to_its_tolerance() {
        check_linear(
            Forcing::Implicit {
                tolerance: 1e-13,
                reference_speed: 1e-2,
                max_iterations: 400,
            },
            false,
            DVec2::new(20.3, 17.6),
        );
    }
}
