//! [`ImmersedBoundary`]: the bodies' markers, their stencils, and one forcing step.

use crate::body::{BodyKinematics, HydroLoad};
use crate::field::{FluidViewMut, Grid};
use crate::forcing::{self, Forcing, ForcingReport};
use crate::markers::{MarkerSpacing, Markers};
use crate::stencil::Stencils;
use crate::{DeltaKernel, IbmError};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Markers per chunk of the parallel slip statistics (fixed, so that the sums of the report do
/// not depend on the thread count).
const CHUNK: usize = 2048;

/// Settings of the immersed boundary.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IbmConfig {
    /// The delta kernel. Default: `Peskin4`.
    pub kernel: DeltaKernel,
    /// How the slip is removed. Default: `Passes { passes: 3 }`.
    pub forcing: Forcing,
    /// Out-of-plane thickness b of every body, lattice units (b / h). Forces, torques and the
    /// internal-fluid moments are per body of this thickness; with b = 1 they are per unit
    /// depth (lattice units of force per lattice unit of depth). Default: `1.0`.
    pub thickness_lattice: f64,
}

impl Default for IbmConfig {
    fn default() -> Self {
        IbmConfig {
            kernel: DeltaKernel::Peskin4,
            forcing: Forcing::default(),
            thickness_lattice: 1.0,
        }
    }
}

impl IbmConfig {
    /// Checks every parameter; [`ImmersedBoundary::new`] calls it.
    pub fn validate(&self) -> Result<(), IbmError> {
        let bad = |what: String| Err(IbmError::BadConfig { what });
        match self.forcing {
            Forcing::Passes { passes: 0 } => {
                return bad("forcing passes = 0; use at least 1 (3 is the default)".into());
            }
            Forcing::Implicit {
                tolerance,
                reference_speed,
                max_iterations,
            } => {
                if !(reference_speed.is_finite() && reference_speed > 0.0) {
                    return bad(format!(
                        "implicit reference_speed {reference_speed} must be positive: the \
                         scene's velocity scale in lattice units"
                    ));
                }
                if !(tolerance > 0.0 && tolerance < 1.0) {
                    return bad(format!(
                        "implicit tolerance {tolerance} must lie in (0, 1); 1e-4 is typical"
                    ));
                }
                if max_iterations == 0 {
                    return bad(
                        "implicit max_iterations = 0; use at least 1 (200 is typical)".into(),
                    );
                }
            }
            Forcing::Passes { .. } => {}
        }
        if !(self.thickness_lattice.is_finite() && self.thickness_lattice > 0.0) {
            return bad(format!(
                "thickness_lattice {} must be positive (1 for per unit depth)",
                self.thickness_lattice
            ));
        }
        Ok(())
    }
}

/// Buffers of one forcing step, reused from step to step.
#[derive(Clone, Debug)]
pub(crate) struct Workspace {
    pub(crate) markers: Markers,
    pub(crate) stencils: Stencils,
    /// Density interpolated at the markers, held fixed over the passes.
    pub(crate) rho_m: Vec<f64>,
    /// Interpolated velocity at the markers.
    pub(crate) ux_m: Vec<f64>,
    pub(crate) uy_m: Vec<f64>,
    /// Slip (times Δs in the passes).
    pub(crate) sx: Vec<f64>,
    pub(crate) sy: Vec<f64>,
    /// Accumulated strengths g_k = Σ δU_k Δs_k.
    pub(crate) gx: Vec<f64>,
    pub(crate) gy: Vec<f64>,
    /// Conjugate-gradient vectors.
    pub(crate) rx: Vec<f64>,
    pub(crate) ry: Vec<f64>,
    pub(crate) px: Vec<f64>,
    pub(crate) py: Vec<f64>,
    pub(crate) qx: Vec<f64>,
    pub(crate) qy: Vec<f64>,
    /// A grid-sized scratch field, zero outside the implicit solve.
    pub(crate) scratch_x: Vec<f64>,
    pub(crate) scratch_y: Vec<f64>,
    /// Scratch of the clustered passes.
    pub(crate) clusters: forcing::ClusterScratch,
}

/// The immersed boundary of a set of circular bodies on one grid.
///
/// Add the bodies once ([`ImmersedBoundary::add_body`]); then each fluid step call
/// [`ImmersedBoundary::step`] with the bodies' current kinematics, in the same order, and read
/// [`ImmersedBoundary::loads`].
#[derive(Clone, Debug)]
pub struct ImmersedBoundary {
    config: IbmConfig,
    grid: Grid,
    ws: Workspace,
    loads: Vec<HydroLoad>,
    /// Run the capped passes task by task (`forcing::clustered`, the default) rather than
    /// pass by pass over all markers; the results are the same bit for bit (tested).
    clustered: bool,
}

impl ImmersedBoundary {
    /// An immersed boundary without bodies. Fails on a bad configuration or a grid smaller than
    /// the kernel's support.
    pub fn new(config: IbmConfig, grid: Grid) -> Result<Self, IbmError> {
        config.validate()?;
        let s = config.kernel.support();
        if grid.nx < s || grid.ny < s {
            return Err(IbmError::BadView {
                what: format!(
                    "grid {} x {} is smaller than the {}-point kernel",
                    grid.nx, grid.ny, s
                ),
            });
        }
        let n = grid.cells();
        Ok(ImmersedBoundary {
            config,
            grid,
            ws: Workspace {
                markers: Markers::default(),
                stencils: Stencils::new(grid),
                rho_m: Vec::new(),
                ux_m: Vec::new(),
                uy_m: Vec::new(),
                sx: Vec::new(),
                sy: Vec::new(),
                gx: Vec::new(),
                gy: Vec::new(),
                rx: Vec::new(),
                ry: Vec::new(),
                px: Vec::new(),
                py: Vec::new(),
                qx: Vec::new(),
                qy: Vec::new(),
                scratch_x: vec![0.0; n],
                scratch_y: vec![0.0; n],
                clusters: forcing::ClusterScratch::default(),
            },
            clustered: true,
            loads: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &IbmConfig {
        &self.config
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The markers, as placed by the last step (or by `add_body`).
    pub fn markers(&self) -> &Markers {
        &self.ws.markers
    }

    /// The stencils of the last step.
    pub fn stencils(&self) -> &Stencils {
        &self.ws.stencils
    }

    /// The marker strengths g_k = Σ_passes δU_k Δs_k of the last step (x, y).
    pub fn strengths(&self) -> (&[f64], &[f64]) {
        (&self.ws.gx, &self.ws.gy)
    }

    /// The density interpolated at each marker in the last step.
    pub fn marker_density(&self) -> &[f64] {
        &self.ws.rho_m
    }

    /// The hydrodynamic load on each body from the last step, in the order added.
    pub fn loads(&self) -> &[HydroLoad] {
        &self.loads
    }

    /// The number of bodies.
    pub fn bodies(&self) -> usize {
        self.ws.markers.bodies()
    }

    /// Removes every body.
    pub fn clear(&mut self) {
        self.ws.markers.clear();
        self.loads.clear();
    }

    /// Zeroes the force density at every cell the last step's markers spread to, so that a
    /// caller can reset the IBM share of a force field at a cost that scales with the markers
    /// (not the lattice). Call it before the next step's moments.
    ///
    /// # Panics
    /// If `fx` or `fy` does not have one entry per cell.
    pub fn clear_spread(&self, fx: &mut [f64], fy: &mut [f64]) {
        assert!(
            fx.len() == self.grid.cells() && fy.len() == self.grid.cells(),
            "clear_spread: force fields need nx * ny entries"
        );
        // Task by task in parallel on the last step's split where there is one (the capped
        // passes made it), else marker by marker.
        if !forcing::clustered_clear(&self.ws.clusters, &self.ws.stencils, fx, fy) {
            self.ws.stencils.clear2(fx, fy);
        }
    }

    /// Adds `bodies` in order, as [`ImmersedBoundary::add_body`] would one by one, with every
    /// marker vector allocated once at its final length (adding one by one grows them by
    /// doubling, up to twice the memory). Fails as `add_body` does, naming the body; the
    /// bodies before it stay added.
    pub fn add_bodies(
        &mut self,
        bodies: &[BodyKinematics],
        spacing: MarkerSpacing,
    ) -> Result<(), IbmError> {
        // A body whose count fails adds nothing here: `add_body` reports it below.
        let markers = bodies
            .iter()
            .map(|b| spacing.count(b.radius).unwrap_or(0))
            .fold(0usize, usize::saturating_add);
        self.ws.markers.reserve_exact(bodies.len(), markers);
        self.loads.reserve_exact(bodies.len());
        for b in bodies {
            self.add_body(b, spacing)?;
        }
        Ok(())
    }

    /// Adds a body and returns its index. Fails (naming the body) if its radius is not
    /// positive, its centre is outside the grid along a bounded axis, it would have fewer than
    /// three markers, or its markers would be further apart than the kernel's support.
    pub fn add_body(
        &mut self,
        body: &BodyKinematics,
        spacing: MarkerSpacing,
    ) -> Result<usize, IbmError> {
        let index = self.bodies();
        check_radius(index, body.radius)?;
        let count = spacing.count(body.radius)?;
        if count < 3 {
            return Err(IbmError::TooFewMarkers { body: index, count });
        }
        self.check_body(index, body, count)?;
        self.ws.markers.push_body(count);
        self.ws.markers.place(index, body);
        self.loads.push(HydroLoad::default());
        Ok(index)
    }

    fn check_body(
        &self,
        index: usize,
        body: &BodyKinematics,
        count: usize,
    ) -> Result<(), IbmError> {
        check_radius(index, body.radius)?;
        let c = body.centre;
        let inside = |v: f64, n: usize, periodic: bool| {
            v.is_finite() && (periodic || (0.0..=n as f64).contains(&v))
        };
        if !inside(c.x, self.grid.nx, self.grid.periodic[0])
            || !inside(c.y, self.grid.ny, self.grid.periodic[1])
        {
            return Err(IbmError::BodyOutsideGrid {
                body: index,
                x: c.x,
                y: c.y,
                nx: self.grid.nx,
                ny: self.grid.ny,
            });
        }
        let spacing = std::f64::consts::TAU * body.radius / count as f64;
        let support = 2.0 * self.config.kernel.half_width();
        if spacing > support {
            return Err(IbmError::SpacingAboveSupport {
                body: index,
                spacing,
                kernel: self.config.kernel.name(),
                support,
            });
        }
        Ok(())
    }

    /// One forcing step. `view` holds u* (the velocity with the half-force shift of the other
    /// body forces) and the force density to add to (usually zero on entry); on return the
    /// velocity is u* + Σ δu and the force density has gained 2ρ Σ δu. `bodies` are the current
    /// kinematics in the order the bodies were added. The loads on the bodies are then in
    /// [`ImmersedBoundary::loads`].
    pub fn step(
        &mut self,
        view: &mut FluidViewMut<'_>,
        bodies: &[BodyKinematics],
    ) -> Result<ForcingReport, IbmError> {
        view.validate()?;
        if view.grid != self.grid {
            return Err(IbmError::BadView {
                what: format!("view grid {:?} differs from {:?}", view.grid, self.grid),
            });
        }
        if bodies.len() != self.bodies() {
            return Err(IbmError::BodyCountChanged {
                expected: self.bodies(),
                given: bodies.len(),
            });
        }
        for (b, body) in bodies.iter().enumerate() {
            let count = self.ws.markers.ranges[b].len();
            self.check_body(b, body, count)?;
            self.ws.markers.place(b, body);
        }
        let n = self.ws.markers.len();
        let ws = &mut self.ws;
        // Every buffer but the strengths is overwritten before it is read.
        for v in [
            &mut ws.rho_m,
            &mut ws.ux_m,
            &mut ws.uy_m,
            &mut ws.sx,
            &mut ws.sy,
            &mut ws.rx,
            &mut ws.ry,
            &mut ws.px,
            &mut ws.py,
            &mut ws.qx,
            &mut ws.qy,
        ] {
            v.resize(n, 0.0);
        }
        for v in [&mut ws.gx, &mut ws.gy] {
            v.clear();
            v.resize(n, 0.0);
        }
        forcing::invalidate_split(&mut ws.clusters);
        ws.stencils
            .build(self.config.kernel, &ws.markers.x, &ws.markers.y, view.fluid);
        // The clustered passes interpolate ρ and u* themselves, task by task (their rows are
        // then read once while in cache), and leave the initial slip in sx, sy; the other
        // forms interpolate here, before the correction.
        let clustered = self.clustered && matches!(self.config.forcing, Forcing::Passes { .. });
        let mut passes_done = 0;
        if clustered {
            if let Forcing::Passes { passes } = self.config.forcing {
                passes_done = forcing::clustered_passes(ws, view, passes);
            }
        } else {
            ws.stencils.interpolate3(
                [view.density, view.ux, view.uy],
                &mut ws.rho_m,
                &mut ws.ux_m,
                &mut ws.uy_m,
            );
        }
        // Maxima of squares, one square root at the end (the same value: √ is monotonic and
        // correctly rounded). Parallel over fixed chunks of markers: a maximum does not depend
        // on the order in which it is taken.
        let (initial_max_slip_sq, max_marker_speed_sq) = {
            let m = &ws.markers;
            let (ux_m, uy_m) = (&ws.ux_m, &ws.uy_m);
            ws.sx[..n]
                .par_chunks_mut(CHUNK)
                .zip(ws.sy[..n].par_chunks_mut(CHUNK))
                .enumerate()
                .map(|(c, (sx, sy))| {
                    let k0 = c * CHUNK;
                    let (mut slip, mut speed) = (0.0f64, 0.0f64);
                    for (i, (sx, sy)) in sx.iter_mut().zip(sy.iter_mut()).enumerate() {
                        let k = k0 + i;
                        let (vx, vy) = (m.vx[k], m.vy[k]);
                        if !clustered {
                            *sx = vx - ux_m[k];
                            *sy = vy - uy_m[k];
                        }
                        slip = slip.max(*sx * *sx + *sy * *sy);
                        speed = speed.max(vx * vx + vy * vy);
                    }
                    (slip, speed)
                })
                .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
        };
        let initial_max_slip = initial_max_slip_sq.sqrt();
        let max_marker_speed = max_marker_speed_sq.sqrt();
        let (passes, cg_iterations) = match self.config.forcing {
            Forcing::Passes { .. } if clustered => (passes_done, 0),
            Forcing::Passes { passes } => (forcing::passes(ws, view, passes), 0),
            Forcing::Implicit {
                tolerance,
                reference_speed,
                max_iterations,
            } => {
                let target = (tolerance * initial_max_slip).max(1e-12 * reference_speed);
                let it = forcing::implicit(ws, view, target, max_iterations);
                (1, it)
            }
        };
        // Final slip from a fresh interpolation (the clustered passes leave it in ux_m, uy_m).
        if !clustered {
            ws.stencils
                .interpolate2(view.ux, view.uy, &mut ws.ux_m, &mut ws.uy_m);
        }
        // The final slip, chunk by chunk in parallel; the chunks' sums are added in chunk
        // order, so the rms does not depend on the thread count.
        let chunks: Vec<(f64, f64, usize)> = {
            let (m, st) = (&ws.markers, &ws.stencils);
            let (ux_m, uy_m) = (&ws.ux_m, &ws.uy_m);
            (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|c| {
                    let (mut max_sq, mut sum, mut unsupported) = (0.0f64, 0.0, 0usize);
                    for k in c * CHUNK..((c + 1) * CHUNK).min(n) {
                        let (dx, dy) = (m.vx[k] - ux_m[k], m.vy[k] - uy_m[k]);
                        let s2 = dx * dx + dy * dy;
                        if st.nodes(k) == 0 {
                            unsupported += 1;
                            continue;
                        }
                        max_sq = max_sq.max(s2);
                        sum += s2;
                    }
                    (max_sq, sum, unsupported)
                })
                .collect()
        };
        let (mut max_slip_sq, mut sum_sq, mut unsupported) = (0.0f64, 0.0, 0usize);
        for &(m, s, u) in &chunks {
            max_slip_sq = max_slip_sq.max(m);
            sum_sq += s;
            unsupported += u;
        }
        let max_slip = max_slip_sq.sqrt();
        // Loads: the reaction of the force spread to the fluid.
        let b = self.config.thickness_lattice;
        let (m, rho_m, gx, gy) = (&ws.markers, &ws.rho_m, &ws.gx, &ws.gy);
        bodies
            .par_iter()
            .zip(m.ranges.par_iter())
            .zip(self.loads.par_iter_mut())
            .with_min_len(16)
            .for_each(|((body, range), load)| {
                let mut force = glam::DVec2::ZERO;
                let mut torque = 0.0;
                for k in range.clone() {
                    let f = -2.0 * b * rho_m[k] * glam::DVec2::new(gx[k], gy[k]);
                    let r = glam::DVec2::new(m.x[k], m.y[k]) - body.centre;
                    force += f;
                    torque += r.perp_dot(f);
                }
                *load = HydroLoad { force, torque };
            });
        Ok(ForcingReport {
            passes,
            cg_iterations,
            initial_max_slip,
            max_slip,
            rms_slip: if n > unsupported {
                (sum_sq / (n - unsupported) as f64).sqrt()
            } else {
                0.0
            },
            max_marker_speed,
            unsupported_markers: unsupported,
        })
    }
}

fn check_radius(body: usize, radius: f64) -> Result<(), IbmError> {
    if !(radius.is_finite() && radius > 0.0) {
        return Err(IbmError::NonPositiveRadius { body, radius });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::{SyntheticFluid, sand_like_bodies};
    use glam::DVec2;

    /// u_x, u_y, f_x, f_y, the loads and the report.
    type Outputs = (
        Vec<f64>,
        Vec<f64>,
        Vec<f64>,
        Vec<f64>,
        Vec<HydroLoad>,
        ForcingReport,
    );

    /// Runs two steps with the clustered or the pass-by-pass form; returns every output.
    fn run(
        clustered: bool,
        kernel: DeltaKernel,
        grid: Grid,
        walls: bool,
        bodies: &[BodyKinematics],
    ) -> Outputs {
        let mut f = SyntheticFluid::new(grid, 0.02, walls);
        let config = IbmConfig {
            kernel,
            forcing: Forcing::Passes { passes: 3 },
            thickness_lattice: 1.0,
        };
        let mut ibm = ImmersedBoundary::new(config, grid).unwrap();
        ibm.clustered = clustered;
        for b in bodies {
            ibm.add_body(b, MarkerSpacing::Target { spacing: 0.7 })
                .unwrap();
        }
        let mut report = ForcingReport::default();
        for _ in 0..2 {
            ibm.clear_spread(&mut f.fx, &mut f.fy);
            report = ibm.step(&mut f.view(), bodies).unwrap();
        }
        (f.ux, f.uy, f.fx, f.fy, ibm.loads().to_vec(), report)
    }

    #[test]
    fn clustered_passes_equal_the_pass_by_pass_form_bit_for_bit() {
        // Sand (many small clusters), crowded bodies (clusters of several bodies, some taller
        // than a task band), walls with a mask and a periodic seam (general stencils).
        let sand = sand_like_bodies(160, 60, 0.65);
        let mut crowded = Vec::new();
        for b in 0..30 {
            crowded.push(BodyKinematics {
                centre: DVec2::new(5.0 + 3.1 * b as f64, 10.0 + 1.7 * (b % 23) as f64),
                radius: 2.0 + 0.5 * (b % 4) as f64,
                velocity: DVec2::new(0.01, -0.001 * b as f64),
                angular_velocity: 1e-3,
                growth_rate: 1e-4 * (b % 2) as f64,
            });
        }
        crowded.push(BodyKinematics {
            centre: DVec2::new(50.0, 40.0),
            radius: 25.0,
            velocity: DVec2::new(0.0, 0.01),
            ..Default::default()
        });
        crowded.push(BodyKinematics {
            centre: DVec2::new(0.5, 2.0),
            radius: 3.0,
            ..Default::default()
        });
        let cases = [
            (Grid::new(160, 160, [false, false]), false, sand),
            (Grid::new(100, 96, [true, false]), true, crowded.clone()),
            (Grid::new(100, 96, [true, true]), false, crowded),
        ];
        for kernel in DeltaKernel::ALL {
            for (grid, walls, bodies) in &cases {
                let a = run(true, kernel, *grid, *walls, bodies);
                let b = run(false, kernel, *grid, *walls, bodies);
                assert!(a.0 == b.0 && a.1 == b.1, "{kernel:?} {grid:?}: velocity");
                assert!(a.2 == b.2 && a.3 == b.3, "{kernel:?} {grid:?}: force");
                assert!(a.4 == b.4, "{kernel:?} {grid:?}: loads");
                assert_eq!(a.5, b.5, "{kernel:?} {grid:?}: report");
            }
        }
    }
}
