//! The `ibm/*` validation cases at `Mode::Quick`, through the same code path as
//! `ebullition validate`.

use ebullition::Mode;
use ebullition::validate::assert_passes;

#[test]
fn ibm_momentum_balance() {
    assert_passes("ibm/momentum-balance", Mode::Quick);
}
