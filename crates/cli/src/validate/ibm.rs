//! Validation cases of the `ebullition-ibm` crate (and the fluid-coupled ones of the first
//! slice of `ebullition-coupling`).

use super::{Case, Check, ErrorKind, Mode};
use ebullition_ibm::scenarios::momentum_balance;
use ebullition_ibm::{DeltaKernel, Forcing};

/// The `ibm/*` cases.
pub(crate) fn cases() -> Vec<Case> {
    vec![Case {
        id: "ibm/momentum-balance",
        summary: "the force spread to the fluid equals minus the force on the markers",
        run: momentum_balance_case,
    }]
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
                Check::report("torque_balance_relative_error", mb.relative_torque_error, None)
                    .param("kernel", kernel.name())
                    .param("forcing", name),
            );
        }
    }
    Ok(checks)
}
