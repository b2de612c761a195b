//! The immersed boundary's momentum balance on a synthetic flow, for every kernel and forcing.

use ebullition_ibm::{DeltaKernel, Forcing};
use ebullition_validation::runs::ibm::momentum_balance;

#[test]
fn momentum_balance_to_round_off_for_every_kernel_and_scheme() {
    for k in DeltaKernel::ALL {
        for forcing in [
            Forcing::Passes { passes: 3 },
            Forcing::Implicit {
                tolerance: 1e-8,
                reference_speed: 0.02,
                max_iterations: 300,
            },
        ] {
            let mb = momentum_balance(k, forcing).unwrap();
            // Both sums are the same products Σ_k 2 ρ_k g_k in different orders.
            assert!(mb.relative_error < 1e-12, "{k:?} {forcing:?}: {mb:?}");
        }
    }
}
