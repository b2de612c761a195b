//! Body-force models. Use [`guo`]: it is the one every collision operator here applies, and the
//! only one whose velocity moment and viscous stress are both right to second order.

pub mod guo;
