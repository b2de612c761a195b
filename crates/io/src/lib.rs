//! Scenes and outputs of ebullition as a library, for every front end (the `ebullition`
//! command line, scripts, other programs): no command-line parsing, progress bars or signal
//! handlers here.
//!
//! - [`scene`]: scene files (TOML, SI units) with file:line:key errors, the built-in presets
//!   ([`scene::presets`]), and `check`'s derived quantities and verdicts ([`scene::check`]).
//! - [`output`]: the files a run writes (CSV series, PNG snapshots and plots, VTK for
//!   ParaView), as pure writers over plain data, each written atomically
//!   ([`output::write_atomically`]).
//! - [`state`]: the CSV rows of a simulation's current step and the checkpoint reader, which
//!   every front end shares.
//!
//! ```
//! use ebullition_io::scene::{self, presets};
//! let text = presets::find("tube-fast").unwrap().toml;
//! let scene = scene::parse(text, "tube-fast").unwrap();
//! assert_eq!(scene.bubble.len(), 2);
//! ```

pub mod output;
pub mod scene;
pub mod state;
