//! The fluid phase: the lattice, the moment buffers, and the immersed boundary of every body.
//!
//! Stages 1–3 of a coupled step (ARCHITECTURE.md): clear the IBM's share of the force field (only
//! the cells the last step's stencils wrote), read the moments ρ, u*, correct them with the
//! immersed boundary (markers of the grains at κR, then of the bubbles at R with Ṙ n̂), take
//! each body's reaction and internal-fluid term, collide and stream.

use crate::InternalFluidTerm;
use crate::adapter::FluidBuffers;
use crate::divergence::{CauseHints, Place, SimulationError, fluid_cause};
use crate::scene::Scene;
use crate::units::{CS_LATTICE, SceneUnits};
use ebullition_ibm::{
    BodyKinematics, ForcingReport, IbmConfig, ImmersedBoundary, InternalMoments, MarkerSpacing,
    internal_moments, internal_moments_all, rows_near_bodies,
};
use ebullition_lbm::{Edges, Lattice};
use glam::DVec2;
use rayon::prelude::*;

mod setup;
pub use setup::{ibm_config, lattice_config, marker_spacing};

/// Cells per task of the parallel divergence check.
const CHECK_CHUNK: usize = 16 * 1024;

/// The loads of one body from one fluid step, in lattice units (per lattice depth).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LatticeLoad {
    /// The markers' reaction force.
    pub force: DVec2,
    /// The markers' reaction torque.
    pub torque: f64,
    /// ρ_f d/dt Σ α u h² (internal-fluid force).
    pub internal_force: DVec2,
    /// ρ_f d/dt Σ α r × u h² (internal-fluid torque).
    pub internal_torque: f64,
}

/// The immersed boundary of all bodies of a scene (grains first, then bubbles).
#[derive(Clone, Debug)]
pub struct Immersed {
    /// The markers, stencils and forcing.
    pub ibm: ImmersedBoundary,
    /// The kinematics of this step, lattice units, in the IBM's body order.
    pub kinematics: Vec<BodyKinematics>,
    /// The internal moments of the last step per body (`None` before the first step).
    pub internal_previous: Vec<Option<InternalMoments>>,
    /// The loads of the last step per body.
    pub loads: Vec<LatticeLoad>,
    /// The forcing report of the last step.
    pub report: ForcingReport,
    /// Whether the bodies get the internal-fluid term (default: included, docs/model.md §2).
    pub internal_term: InternalFluidTerm,
    /// The correction of the bodies that take the implicit added mass; `None` without any.
    pub correction: Option<Correction>,
    /// The rows whose moments this step read (those the stencils and the internal-fluid
    /// circles touch): the other rows of the buffers are stale until a full read.
    pub rows: Vec<std::ops::Range<usize>>,
    /// This step's internal moments per body (scratch of the parallel sum).
    pub moments: Vec<InternalMoments>,
    /// How far beyond the markers the internal-fluid term reaches, cells (default 0: over the
    /// markers' circle). The diffuse boundary moves the fluid rigidly out somewhat beyond the
    /// markers, and a body whose markers are retracted inside its contact radius has that
    /// shell's fluid in its inertia.
    pub internal_radius_offset: f64,
    /// The internal-fluid circles of this step (scratch, with a non-zero offset only).
    pub circles: Vec<BodyKinematics>,
}

impl Immersed {
    /// The immersed boundary of `bodies` (lattice units) on `grid`, each with markers at its
    /// radius by `spacing`, the internal-fluid term included; `implicit[b]` marks the bodies
    /// that take the implicit added mass (a missing entry: not implicit), which then share one
    /// [`Correction`]. Fails, naming the body, if the immersed boundary rejects one.
    pub fn new(
        config: IbmConfig,
        grid: ebullition_ibm::Grid,
        spacing: MarkerSpacing,
        bodies: &[BodyKinematics],
        implicit: &[bool],
    ) -> Result<Self, ebullition_ibm::IbmError> {
        let mut ibm = ImmersedBoundary::new(config, grid)?;
        ibm.add_bodies(bodies, spacing)?;
        let chosen: Vec<usize> = (0..bodies.len())
            .filter(|&b| implicit.get(b).copied().unwrap_or(false))
            .collect();
        let correction = if chosen.is_empty() {
            None
        } else {
            let mut c = ImmersedBoundary::new(config, grid)?;
            let kinematics: Vec<BodyKinematics> = chosen.iter().map(|&b| bodies[b]).collect();
            c.add_bodies(&kinematics, spacing)?;
            let n = grid.cells();
            Some(Correction {
                ibm: c,
                kinematics,
                bodies: chosen,
                ux: vec![0.0; n],
                uy: vec![0.0; n],
                fx: vec![0.0; n],
                fy: vec![0.0; n],
            })
        };
        Ok(Immersed {
            ibm,
            kinematics: bodies.to_vec(),
            internal_previous: vec![None; bodies.len()],
            loads: vec![LatticeLoad::default(); bodies.len()],
            report: ForcingReport::default(),
            internal_term: InternalFluidTerm::Included,
            correction,
            rows: Vec::new(),
            moments: Vec::new(),
            internal_radius_offset: 0.0,
            circles: Vec::new(),
        })
    }
}

/// The within-step correction of the bodies with an implicit added mass: a second immersed
/// boundary holding only those bodies, run on zero fields with each body's velocity change
/// over the step as its marker velocity. Forcing is linear, so what it spreads is the
/// correction that takes the fluid at the markers from the old velocities to the new ones —
/// for all those bodies together, so where their kernels overlap (a packing) nothing is
/// counted twice — and its loads are exactly minus the force it gives the fluid.
#[derive(Clone, Debug)]
pub struct Correction {
    /// The immersed boundary of the implicit bodies (the main one's configuration).
    pub ibm: ImmersedBoundary,
    /// Their indices in the main immersed boundary's order.
    pub bodies: Vec<usize>,
    /// Their kinematics in the correction: centre and radius of the step, velocity change.
    pub kinematics: Vec<BodyKinematics>,
    /// Scratch velocity and force fields, zero between corrections.
    pub ux: Vec<f64>,
    /// See `ux`.
    pub uy: Vec<f64>,
    /// See `ux`.
    pub fx: Vec<f64>,
    /// See `ux`.
    pub fy: Vec<f64>,
}

/// What a correction gave one implicit body (lattice units, per lattice depth): the markers'
/// reaction and the internal-fluid term's change.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CorrectionLoad {
    /// The markers' reaction force.
    pub force: DVec2,
    /// The markers' reaction torque.
    pub torque: f64,
    /// ρ_f Σ α δu h² over the body's circle.
    pub internal_force: DVec2,
    /// ρ_f Σ α r × δu h².
    pub internal_torque: f64,
}

/// The fluid: lattice, buffers and (when the scene has bodies) the immersed boundary.
#[derive(Clone, Debug)]
pub struct FluidPhase {
    /// The D2Q9 lattice (populations, force field, step counter).
    pub lattice: Lattice,
    /// ρ and u of the last step (u corrected by the IBM: the velocity the collision used).
    pub buffers: FluidBuffers,
    /// The immersed boundary; `None` without bodies.
    pub immersed: Option<Immersed>,
    /// The divergence guard's Mach limit.
    pub mach_limit: f64,
    /// What the divergence messages may name: only what the scene has.
    pub hints: CauseHints,
    /// Gravity's force density on the fluid (lattice units; zero unless the scene lets
    /// gravity act on the fluid).
    pub gravity_force: [f64; 2],
}

/// What a simulation's builder sets on the fluid beyond its scene (all lattice units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FluidOptions {
    /// The lattice's edges instead of the scene's wall or periodic pairs (velocity inflow,
    /// pressure outflow).
    pub edges: Option<Edges>,
    /// A uniform force density on the fluid, added to gravity in the fluid if any.
    pub force: [f64; 2],
    /// Whether the bodies get the internal-fluid term.
    pub internal_term: InternalFluidTerm,
    /// See [`Immersed::internal_radius_offset`].
    pub internal_radius_offset: f64,
    /// The immersed boundary's configuration instead of the scene's.
    pub ibm: Option<IbmConfig>,
}

impl FluidPhase {
    /// Builds the lattice of `scene` at rest (in the exact discrete hydrostatic state when
    /// gravity acts in the fluid) and, when `bodies` is not empty, the immersed boundary;
    /// `implicit[b]` marks the bodies that take the implicit added mass (see [`Correction`]).
    pub fn new(
        scene: &Scene,
        units: &SceneUnits,
        bodies: &[BodyKinematics],
        implicit: &[bool],
        options: &FluidOptions,
    ) -> Result<Option<Self>, SimulationError> {
        let Some(mut config) = lattice_config(scene, units) else {
            return Ok(None);
        };
        let gravity = config.force;
        if let Some(edges) = options.edges {
            config = config.with_edges(edges);
        }
        let force = [gravity[0] + options.force[0], gravity[1] + options.force[1]];
        let mut lattice = Lattice::new(config.with_force(force))?;
        if scene.lattice.as_ref().is_some_and(|l| l.gravity_in_fluid) {
            lattice.initialise_hydrostatic(gravity)?;
        }
        let buffers = FluidBuffers::new(&lattice);
        let immersed = if bodies.is_empty() {
            None
        } else {
            let mut im = Immersed::new(
                options.ibm.unwrap_or_else(|| ibm_config(scene)),
                buffers.grid,
                marker_spacing(scene),
                bodies,
                implicit,
            )?;
            im.internal_term = options.internal_term;
            im.internal_radius_offset = options.internal_radius_offset;
            Some(im)
        };
        let mach_limit = scene.lattice.as_ref().map_or(0.3, |l| l.mach_limit);
        let hints = CauseHints::of(scene);
        Ok(Some(FluidPhase {
            lattice,
            buffers,
            immersed,
            mach_limit,
            hints,
            gravity_force: gravity,
        }))
    }

    /// Stages 1–2: clear the IBM's cells of the force field, read the moments, force, and
    /// take each body's loads (the markers' reaction and the internal-fluid term). Nothing
    /// to do without an immersed boundary. The force field and the corrected velocity may
    /// still be amended (an implicit body response) before [`FluidPhase::stream`]. With
    /// `moments_ready` the buffers already hold the moments of the
    /// current populations on every row (the last step was [`FluidPhase::stream_with_moments`]
    /// and nothing has written them since), so the moments pass is skipped. They equal the
    /// moments read here bit for bit: those are read after the IBM's share of the force field
    /// is cleared, and the field holds nothing else (the correction spreads on the same
    /// stencils), so it is zero then, as the fused read takes it. Returns the wall time of the
    /// moments pass (s) when it ran.
    pub fn force_with(
        &mut self,
        kinematics: &[BodyKinematics],
        moments_ready: bool,
    ) -> Result<Option<f64>, SimulationError> {
        let mut moments_s = None;
        if let Some(im) = &mut self.immersed {
            {
                let (fx, fy) = self.lattice.force_field_mut();
                im.ibm.clear_spread(fx, fy);
            }
            im.kinematics.clear();
            im.kinematics.extend_from_slice(kinematics);
            // Only the rows the stencils (the kernel's half-width around each marker circle)
            // and the internal-fluid circles touch: the moments pass scales with the bodies.
            let offset = im.internal_radius_offset.max(0.0);
            let reach = im.ibm.config().kernel.half_width() + 1.0 + offset;
            im.rows = rows_near_bodies(&self.buffers.grid, &im.kinematics, reach);
            if !moments_ready {
                let t = std::time::Instant::now();
                self.buffers.read_moments_rows(&self.lattice, &im.rows);
                moments_s = Some(t.elapsed().as_secs_f64());
            }
            im.report = {
                let (fx, fy) = self.lattice.force_field_mut();
                let mut view = self.buffers.view_mut(fx, fy);
                im.ibm.step(&mut view, &im.kinematics)?
            };
            let view = self.buffers.view();
            let rho_f = 1.0; // the lattice's reference density is the fluid's
            // Every body's internal moments at once, in parallel (each body's sum is serial:
            // the same bits whatever the thread count).
            im.moments
                .resize(im.kinematics.len(), InternalMoments::default());
            let circles =
                internal_circles(&im.kinematics, im.internal_radius_offset, &mut im.circles);
            internal_moments_all(&view, circles, 1.0, &mut im.moments);
            for (b, &now) in im.moments.iter().enumerate() {
                let (lin, ang) = match (im.internal_term, im.internal_previous[b]) {
                    (InternalFluidTerm::Included, Some(p)) => {
                        (now.linear - p.linear, now.angular - p.angular)
                    }
                    _ => (DVec2::ZERO, 0.0),
                };
                im.internal_previous[b] = Some(now);
                let h = im.ibm.loads()[b];
                im.loads[b] = LatticeLoad {
                    force: h.force,
                    torque: h.torque,
                    internal_force: rho_f * lin,
                    internal_torque: rho_f * ang,
                };
            }
        }
        Ok(moments_s)
    }

    /// The implicit bodies' correction (see [`Correction`]): `change[k]` is the velocity and
    /// angular-velocity change over this step of the correction's body k (lattice units).
    /// Adds the correction to the force field and to the velocity the collision uses, moves
    /// the internal-fluid history of each body by the same correction, and returns what each
    /// body got. Nothing happens (an empty list) without implicit bodies.
    pub fn correct(
        &mut self,
        change: &[(DVec2, f64)],
    ) -> Result<Vec<CorrectionLoad>, SimulationError> {
        let Some(im) = &mut self.immersed else {
            return Ok(Vec::new());
        };
        let Some(c) = &mut im.correction else {
            return Ok(Vec::new());
        };
        for ((k, &b), &(du, dw)) in c.kinematics.iter_mut().zip(&c.bodies).zip(change) {
            *k = BodyKinematics {
                velocity: du,
                angular_velocity: dw,
                growth_rate: 0.0,
                ..im.kinematics[b]
            };
        }
        let grid = self.buffers.grid;
        let mask = self.buffers.fluid.as_deref();
        {
            let mut view = ebullition_ibm::FluidViewMut {
                grid,
                density: &self.buffers.rho,
                ux: &mut c.ux,
                uy: &mut c.uy,
                fx: &mut c.fx,
                fy: &mut c.fy,
                fluid: mask,
            };
            c.ibm.step(&mut view, &c.kinematics)?;
        }
        let view = ebullition_ibm::FluidView {
            grid,
            density: &self.buffers.rho,
            ux: &c.ux,
            uy: &c.uy,
            fluid: mask,
        };
        let rho_f = 1.0;
        let mut out = Vec::with_capacity(c.bodies.len());
        for (k, &b) in c.bodies.iter().enumerate() {
            let circle = BodyKinematics {
                radius: c.kinematics[k].radius + im.internal_radius_offset,
                ..c.kinematics[k]
            };
            let d = internal_moments(&view, &circle, 1.0);
            if im.internal_term == InternalFluidTerm::Included
                && let Some(p) = &mut im.internal_previous[b]
            {
                p.linear += d.linear;
                p.angular += d.angular;
            }
            let included = im.internal_term == InternalFluidTerm::Included;
            let l = c.ibm.loads()[k];
            out.push(CorrectionLoad {
                force: l.force,
                torque: l.torque,
                internal_force: if included {
                    rho_f * d.linear
                } else {
                    DVec2::ZERO
                },
                internal_torque: if included { rho_f * d.angular } else { 0.0 },
            });
        }
        // Into the fluid, cell by cell of the correction's stencils, and the scratch back to
        // zero (a cell that several markers touch is moved once: it is zero the second time).
        let (fx, fy) = self.lattice.force_field_mut();
        let (ux, uy) = (&mut self.buffers.ux, &mut self.buffers.uy);
        let st = c.ibm.stencils();
        for m in 0..st.len() {
            for (cell, _) in st.entries(m) {
                fx[cell] += std::mem::take(&mut c.fx[cell]);
                fy[cell] += std::mem::take(&mut c.fy[cell]);
                ux[cell] += std::mem::take(&mut c.ux[cell]);
                uy[cell] += std::mem::take(&mut c.uy[cell]);
            }
        }
        Ok(out)
    }

    /// Stage 3: the fused collide-and-stream with the force field.
    pub fn stream(&mut self) {
        self.lattice.step();
    }

    /// [`FluidPhase::stream`], and with an immersed boundary the moments of the new
    /// populations into the buffers on every row, taken inside the step
    /// ([`Lattice::step_with_moments`]), for the next [`FluidPhase::force_with`] with
    /// `moments_ready`. Returns whether it read them (false without bodies). The buffers then no
    /// longer hold the velocity this step's collision used: check that before.
    pub fn stream_with_moments(&mut self) -> bool {
        if self.immersed.is_none() {
            self.lattice.step();
            return false;
        }
        let b = &mut self.buffers;
        self.lattice
            .step_with_moments(&mut b.rho, &mut b.ux, &mut b.uy);
        true
    }

    /// The divergence check on ρ and u. With bodies it reads the buffers of this step (what
    /// the collision used, no extra pass); without, it reads the moments afresh when
    /// `fresh` is true and does nothing otherwise.
    pub(crate) fn check(
        &mut self,
        fresh: bool,
        units: &SceneUnits,
        step: u64,
        time_s: f64,
    ) -> Result<(), SimulationError> {
        let nx = self.lattice.nx();
        // With bodies: every step the rows this step read (the velocity the collision used
        // there), and every check interval the whole lattice afresh; without: only the latter.
        let cells: Vec<std::ops::Range<usize>> = match &self.immersed {
            Some(im) if !fresh => im.rows.iter().map(|r| r.start * nx..r.end * nx).collect(),
            _ if fresh => {
                self.buffers.read_moments(&self.lattice);
                std::iter::once(0..self.buffers.rho.len()).collect()
            }
            _ => return Ok(()),
        };
        let limit = self.mach_limit * CS_LATTICE;
        let limit2 = limit * limit;
        let b = &self.buffers;
        let mask = b.fluid.as_deref();
        // First whether any cell fails, in parallel over chunks and without branches; only
        // then, rarely, which one comes first (the same cell as a serial scan).
        let chunks: Vec<std::ops::Range<usize>> = cells
            .iter()
            .flat_map(|r| {
                (r.start..r.end)
                    .step_by(CHECK_CHUNK)
                    .map(move |c| c..(c + CHECK_CHUNK).min(r.end))
            })
            .collect();
        let any_bad = chunks.par_iter().any(|r| {
            let (rho, ux, uy) = (&b.rho[r.clone()], &b.ux[r.clone()], &b.uy[r.clone()]);
            let fails = |(&r, (&x, &y)): (&f64, (&f64, &f64))| {
                // NaN fails every comparison, so `!(… & …)` catches it.
                !((r > 0.0) & (x * x + y * y <= limit2))
            };
            let cells = rho.iter().zip(ux.iter().zip(uy.iter()));
            match mask {
                Some(m) => cells
                    .zip(&m[r.clone()])
                    .fold(false, |bad, (c, &fluid)| bad | (fluid & fails(c))),
                None => cells.fold(false, |bad, c| bad | fails(c)),
            }
        });
        if !any_bad {
            return Ok(());
        }
        let bad = cells.into_iter().flatten().find(|&cell| {
            let (r, x, y) = (b.rho[cell], b.ux[cell], b.uy[cell]);
            let u2 = x * x + y * y;
            // NaN fails every comparison, so `!(… <= …)` catches it.
            mask.is_none_or(|m| m[cell]) && !(r > 0.0 && u2 <= limit2)
        });
        if let Some(cell) = bad {
            let (r, x, y) = (b.rho[cell], b.ux[cell], b.uy[cell]);
            let (i, j) = (cell % nx, cell / nx);
            let c = units.cell_centre_si(i, j);
            let (quantity, cause) =
                fluid_cause(r, (x * x + y * y).sqrt(), self.mach_limit, self.hints);
            return Err(SimulationError::Diverged {
                step,
                time_s,
                place: Place::Cell {
                    i,
                    j,
                    x: c.x,
                    y: c.y,
                },
                quantity,
                cause,
            });
        }
        Ok(())
    }
}

/// The internal-fluid circles: the markers' circles, widened by `offset` cells when it is not
/// zero (into `scratch`).
fn internal_circles<'a>(
    kinematics: &'a [BodyKinematics],
    offset: f64,
    scratch: &'a mut Vec<BodyKinematics>,
) -> &'a [BodyKinematics] {
    if offset == 0.0 {
        return kinematics;
    }
    scratch.clear();
    scratch.extend(kinematics.iter().map(|k| BodyKinematics {
        radius: k.radius + offset,
        ..*k
    }));
    scratch
}
