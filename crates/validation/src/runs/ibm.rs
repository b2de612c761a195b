//! The immersed boundary's momentum balance on a synthetic flow.

use ebullition_ibm::setup::SyntheticFluid;
use ebullition_ibm::{
    BodyKinematics, DeltaKernel, Forcing, ForcingReport, Grid, IbmConfig, IbmError,
    ImmersedBoundary, MarkerSpacing,
};
use glam::DVec2;

/// The outcome of [`momentum_balance`].
#[derive(Clone, Copy, Debug)]
pub struct MomentumBalance {
    /// Σ_c f_c h² b: the force spread to the fluid.
    pub on_fluid: DVec2,
    /// Σ_b F_b: the force on all bodies from their markers.
    pub on_bodies: DVec2,
    /// Σ_c (x_c − X_0) × f_c h² b about the origin X_0 = 0.
    pub torque_on_fluid: f64,
    /// Σ_b (T_b + (X_b − X_0) × F_b): the torque on all bodies about the origin (no body
    /// straddles the periodic seam).
    pub torque_on_bodies: f64,
    /// |on_fluid + on_bodies| / |on_fluid|.
    pub relative_error: f64,
    /// The same for the torque.
    pub relative_torque_error: f64,
    /// The forcing report.
    pub report: ForcingReport,
}

/// Several moving, rotating and growing bodies (one touching the bottom wall, so its kernel is
/// clipped) in a synthetic flow on a 96 × 64 grid, periodic in x, walls at the bottom and top
/// rows. One forcing step; returns the force and torque balance between fluid and bodies.
///
/// The force balances to round-off by construction (ρ_k is the interpolated density). The
/// torque does not quite: the fluid feels each marker's force at the kernel's ρ-weighted
/// centroid, which departs from X_k where the density varies or the kernel is clipped, so its
/// error is O(|∇ρ| w²) plus the clipped share, a report-only figure.
pub fn momentum_balance(
    kernel: DeltaKernel,
    forcing: Forcing,
) -> Result<MomentumBalance, IbmError> {
    let grid = Grid::new(96, 64, [true, false]);
    let mut fluid = SyntheticFluid::new(grid, 0.02, true);
    let config = IbmConfig {
        kernel,
        forcing,
        thickness_lattice: 1.0,
    };
    let mut ibm = ImmersedBoundary::new(config, grid)?;
    let bodies = [
        BodyKinematics {
            centre: DVec2::new(20.3, 30.7),
            radius: 8.0,
            velocity: DVec2::new(0.01, -0.004),
            angular_velocity: 1e-3,
            growth_rate: 0.0,
        },
        BodyKinematics {
            centre: DVec2::new(60.1, 6.2),
            radius: 6.5,
            velocity: DVec2::new(-0.003, 0.0),
            angular_velocity: -2e-3,
            growth_rate: 1e-4,
        },
        BodyKinematics {
            centre: DVec2::new(80.0, 45.5),
            radius: 5.0,
            velocity: DVec2::ZERO,
            angular_velocity: 0.0,
            growth_rate: 0.0,
        },
    ];
    for b in &bodies {
        ibm.add_body(b, MarkerSpacing::default())?;
    }
    let report = ibm.step(&mut fluid.view(), &bodies)?;
    // Sums in a fixed order (cell order, body order).
    let mut on_fluid = DVec2::ZERO;
    let mut torque_on_fluid = 0.0;
    for c in 0..grid.cells() {
        let f = DVec2::new(fluid.fx[c], fluid.fy[c]);
        on_fluid += f;
        torque_on_fluid += grid.centre(c).perp_dot(f);
    }
    let mut on_bodies = DVec2::ZERO;
    let mut torque_on_bodies = 0.0;
    for (b, l) in bodies.iter().zip(ibm.loads()) {
        on_bodies += l.force;
        torque_on_bodies += l.torque + b.centre.perp_dot(l.force);
    }
    let relative_error = (on_fluid + on_bodies).length() / on_fluid.length();
    let relative_torque_error = (torque_on_fluid + torque_on_bodies).abs() / torque_on_fluid.abs();
    Ok(MomentumBalance {
        on_fluid,
        on_bodies,
        torque_on_fluid,
        torque_on_bodies,
        relative_error,
        relative_torque_error,
        report,
    })
}
