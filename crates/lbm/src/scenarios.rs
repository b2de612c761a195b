//! Reusable set-ups (lbmpy's `scenarios`): the validation suite, the tests and the benchmarks
//! build their lattices here.
