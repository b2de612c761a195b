//! One coupled fluid step, in the order of ARCHITECTURE.md: moments → IBM passes → collide and stream
//! with the force field → body update.

use crate::CouplingError;
use crate::adapter::{FluidBuffers, rows_near_bodies};
use crate::bodies::{BodySet, FluidLoad};
use ebullition_ibm::{
    BodyKinematics, ForcingReport, IbmConfig, ImmersedBoundary, InternalFluid, internal_moments,
};
use ebullition_lbm::Lattice;

/// Whether the body equation includes the internal-fluid term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum InternalFluidTerm {
    /// ρ_f d/dt Σ α_c u_c h² b (and its torque) on the right-hand side. The default; without
    /// it the added mass is wrong (docs/model.md §2).
    #[default]
    Included,
    /// Left out, as in the paper's step list (for demonstrating the error).
    Omitted,
}

/// The immersed-boundary coupling of one lattice and one set of bodies.
#[derive(Clone, Debug)]
pub struct ImmersedStep {
    ibm: ImmersedBoundary,
    buffers: FluidBuffers,
    internal: Vec<InternalFluid>,
    internal_term: InternalFluidTerm,
    internal_radius_offset: f64,
    rho_fluid: f64,
    kinematics: Vec<BodyKinematics>,
    /// The bodies' larger circles (marker or internal-fluid radius), for the moments' rows.
    circles: Vec<BodyKinematics>,
    loads: Vec<FluidLoad>,
    last: ForcingReport,
}

impl ImmersedStep {
    /// Sets up the coupling of `lattice` with `bodies`; fails, naming the body, if one is bad.
    /// `rho_fluid` is the ρ_f of the internal-fluid term (the lattice's reference density).
    pub fn new<B: BodySet>(
        config: IbmConfig,
        internal_term: InternalFluidTerm,
        rho_fluid: f64,
        lattice: &Lattice,
        bodies: &B,
    ) -> Result<Self, CouplingError> {
        let buffers = FluidBuffers::new(lattice);
        let mut ibm = ImmersedBoundary::new(config, buffers.grid)?;
        let mut kinematics = Vec::with_capacity(bodies.len());
        bodies.gather(&mut kinematics);
        for (i, k) in kinematics.iter().enumerate() {
            ibm.add_body(k, bodies.marker_spacing(i))?;
        }
        Ok(ImmersedStep {
            ibm,
            buffers,
            internal: vec![InternalFluid::new(); kinematics.len()],
            internal_term,
            internal_radius_offset: 0.0,
            rho_fluid,
            loads: vec![FluidLoad::default(); kinematics.len()],
            kinematics,
            circles: Vec::new(),
            last: ForcingReport::default(),
        })
    }

    /// Takes the internal-fluid term over circles of the marker radius plus `offset` cells: the
    /// diffuse boundary moves the fluid rigidly out to an effective radius somewhat beyond the
    /// markers (measured by the cylinder drag, `scenarios::schafer_turek`), and the fluid in
    /// that shell belongs to the body's inertia as much as the fluid inside. Default 0.
    pub fn with_internal_radius_offset(mut self, offset: f64) -> Self {
        self.internal_radius_offset = offset;
        self
    }

    /// The immersed boundary (markers, stencils, loads).
    pub fn ibm(&self) -> &ImmersedBoundary {
        &self.ibm
    }

    /// The fluid buffers: ρ and the corrected u of the last step, on the rows near the bodies
    /// that the step read ([`rows_near_bodies`]: the markers' stencils and the internal-fluid
    /// circles); the other rows hold what an earlier step read there, or zero.
    pub fn buffers(&self) -> &FluidBuffers {
        &self.buffers
    }

    /// The loads of the last step, per body.
    pub fn loads(&self) -> &[FluidLoad] {
        &self.loads
    }

    /// The forcing report of the last step.
    pub fn last_report(&self) -> &ForcingReport {
        &self.last
    }

    /// One coupled step: clear the IBM share of the force field, read the moments (u* with the
    /// half-force shift of the uniform force; only on the rows near the bodies), correct them
    /// with the IBM into the force field, take the internal-fluid term from the corrected
    /// velocity, collide and stream, then advance the bodies.
    pub fn step<B: BodySet>(
        &mut self,
        lattice: &mut Lattice,
        bodies: &mut B,
    ) -> Result<ForcingReport, CouplingError> {
        {
            let (fx, fy) = lattice.force_field_mut();
            self.ibm.clear_spread(fx, fy);
        }
        self.kinematics.clear();
        bodies.gather(&mut self.kinematics);
        // The moments only on the rows the IBM and the internal-fluid term read: the stencils
        // (kernel half-width + 1 beyond the marker circle) and the internal-fluid circles.
        let offset = self.internal_radius_offset.max(0.0);
        self.circles.clear();
        self.circles
            .extend(self.kinematics.iter().map(|k| BodyKinematics {
                radius: k.radius + offset,
                ..*k
            }));
        let reach = self.ibm.config().kernel.half_width() + 1.0;
        let rows = rows_near_bodies(&self.buffers.grid, &self.circles, reach);
        self.buffers.read_moments_rows(lattice, &rows);
        let report = {
            let (fx, fy) = lattice.force_field_mut();
            let mut view = self.buffers.view_mut(fx, fy);
            self.ibm.step(&mut view, &self.kinematics)?
        };
        let b = self.ibm.config().thickness_lattice;
        let view = self.buffers.view();
        for (i, (k, load)) in self.kinematics.iter().zip(&mut self.loads).enumerate() {
            let (lin, ang) = match self.internal_term {
                InternalFluidTerm::Included => {
                    let circle = BodyKinematics {
                        radius: k.radius + self.internal_radius_offset,
                        ..*k
                    };
                    self.internal[i].rate(internal_moments(&view, &circle, b))
                }
                InternalFluidTerm::Omitted => (glam::DVec2::ZERO, 0.0),
            };
            *load = FluidLoad {
                hydro: self.ibm.loads()[i],
                internal_force: self.rho_fluid * lin,
                internal_torque: self.rho_fluid * ang,
            };
        }
        lattice.step();
        bodies.advance(&self.loads, lattice.step_count())?;
        self.last = report;
        Ok(report)
    }
}
