//! The validation suite, the benchmarks and the speed–accuracy studies of ebullition, kept out
//! of the libraries they measure (unpublished).
//!
//! - [`runs`]: the measured runs, each built on the libraries' public API;
//! - [`validate`]: the validation registry (`ebullition validate`): each case, its error, its
//!   tolerance, pass or fail;
//! - [`bench`](mod@bench): the benchmark registry (`ebullition bench`): cell updates per
//!   second, particle steps per second, the coupled step against the fluid step;
//! - [`study`]: the speed–accuracy studies (`ebullition study SCENE`);
//! - [`stability`]: the stability map (`ebullition stability`): a small coupled scene over
//!   τ − ½, a body's density and the fluid steps per contact period, each point's outcome and
//!   cause.
//!
//! `validate` and `bench` collect their cases from one registry each ([`validate::registry`],
//! [`bench::registry`]); a new case is one entry in the module of the crate it measures.
//!
//! ```
//! use ebullition_validation::validate::{registry, Mode};
//! let ids: Vec<&str> = registry().iter().map(|c| c.id).collect();
//! assert!(ids.iter().all(|id| id.contains('/')));
//! # let _ = Mode::Quick;
//! ```

pub mod bench;
pub mod runs;
pub mod stability;
pub mod study;
pub mod validate;

/// How thorough a validation or benchmark run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Coarse settings, the same ids: the test suite and `--quick`.
    Quick,
    /// The settings the tolerances were written for.
    Full,
}

impl Mode {
    /// `Quick` when `quick` is set, else `Full`.
    pub fn from_quick(quick: bool) -> Self {
        if quick { Mode::Quick } else { Mode::Full }
    }

    /// Picks `quick` or `full` by mode.
    pub fn pick<T>(self, quick: T, full: T) -> T {
        match self {
            Mode::Quick => quick,
            Mode::Full => full,
        }
    }
}

/// True when `id` is selected by the prefix filter (an empty filter selects everything).
pub(crate) fn selected(id: &str, prefixes: &[String]) -> bool {
    prefixes.is_empty() || prefixes.iter().any(|p| id.starts_with(p.as_str()))
}

/// A pool of `threads` threads (`None`: all cores) and its size; the error says what failed.
pub fn thread_pool(threads: Option<usize>) -> Result<(rayon::ThreadPool, usize), String> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map(|pool| (pool, threads))
        .map_err(|e| format!("cannot start {threads} threads: {e}"))
}
