//! Validation cases of the `ebullition-ibm` crate, and the fluid-coupled ones that live in the
//! first slice of `ebullition-coupling`. The physics is in the library set-ups
//! (`ebullition_ibm::scenarios`, `crate::runs::coupled`); this file turns their
//! results into checks.

use super::{Case, Check, ErrorKind, Mode};
use crate::runs::ibm::momentum_balance;
use ebullition_ibm::{DeltaKernel, Forcing};

mod light;
mod rigid;

use light::{
    light_body_added_mass, light_body_convergence, light_body_explicit_virtual_mass,
    light_body_no_virtual_mass,
};
use rigid::{no_slip, no_slip_passes, schafer_turek_case, settling_case};

/// The `ibm/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![
        Case {
            id: "ibm/momentum-balance",
            summary: "the force spread to the fluid equals minus the force on the markers",
            run: momentum_balance_case,
        },
        Case {
            id: "ibm/no-slip",
            summary: "implicit correction: marker slip below 1e-3 of the speed of a moving cylinder",
            run: no_slip,
        },
        Case {
            id: "ibm/no-slip-passes",
            summary: "report: the slip left after N_s = 3 unrelaxed passes, per kernel",
            run: no_slip_passes,
        },
        Case {
            id: "ibm/schafer-turek-2d1",
            summary: "cylinder in a channel at Re = 20: drag within 3 % of 5.58 at D = 40, lift in range",
            run: schafer_turek_case,
        },
        Case {
            id: "ibm/settling-disk",
            summary: "disk settling in a channel: particle Reynolds number ρ_s U d/μ within 3 % of 17.3",
            run: settling_case,
        },
        Case {
            id: "ibm/light-body-added-mass",
            summary: "released disk, density ratio 1.5 to 0.001: early acceleration against a0",
            run: light_body_added_mass,
        },
        Case {
            id: "ibm/light-body-convergence",
            summary: "bubble-like disk (0.1): rise velocity at 3 D/U_T within 2 % between the two finest grids",
            run: light_body_convergence,
        },
        Case {
            id: "ibm/light-body-explicit-virtual-mass",
            summary: "report: the added-mass sweep with the explicit virtual mass (C_V = 2)",
            run: light_body_explicit_virtual_mass,
        },
        Case {
            id: "ibm/light-body-no-virtual-mass",
            summary: "report: the same sweep with C_V = 0, showing where it fails",
            run: light_body_no_virtual_mass,
        },
    ]
}

fn momentum_balance_case(_mode: Mode) -> anyhow::Result<Vec<Check>> {
    let mut checks = Vec::new();
    for kernel in DeltaKernel::ALL {
        for (name, forcing) in [
            ("passes-3", Forcing::Passes { passes: 3 }),
            (
                "implicit",
                Forcing::Implicit {
                    tolerance: 1e-8,
                    reference_speed: 0.02,
                    max_iterations: 300,
                },
            ),
        ] {
            let mb = momentum_balance(kernel, forcing)?;
            // Both sides are the same products 2 ρ_k g_k b (ρ_k the interpolated density, with
            // the clipped, renormalised kernel at the wall) summed in different orders: the
            // difference is round-off, ~1e-16 per term, far below 1e-12.
            checks.push(
                Check::at_most(
                    "force_balance_relative_error",
                    mb.relative_error,
                    1e-12,
                    ErrorKind::Relative,
                )
                .param("kernel", kernel.name())
                .param("forcing", name),
            );
            // Report only: the fluid feels each marker force at the ρ-weighted kernel centroid,
            // which departs from the marker where ρ varies (2 % here) or the kernel is clipped.
            checks.push(
                Check::report(
                    "torque_balance_relative_error",
                    mb.relative_torque_error,
                    None,
                )
                .param("kernel", kernel.name())
                .param("forcing", name),
            );
        }
    }
    Ok(checks)
}

/// The kernel of the fluid-coupled cases: the sand preset's Roma 3-point kernel.
const KERNEL: DeltaKernel = DeltaKernel::Roma3;
