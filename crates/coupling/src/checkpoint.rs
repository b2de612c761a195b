//! Checkpoints of a [`Simulation`]: everything its next step reads, in one versioned,
//! checksummed file, from which the run continues bit for bit.
//!
//! ```
//! # use ebullition_coupling::scene::*;
//! # use ebullition_coupling::Simulation;
//! # use ebullition_coupling::checkpoint::Checkpoint;
//! # let mut scene = Scene {
//! #     name: "box".into(), description: String::new(),
//! #     domain: Domain { width: 0.004, height: 0.004, thickness: 1.0, x_edges: EdgePair::Wall, y_edges: EdgePair::Wall },
//! #     fluid: Fluid::default(), environment: Environment::default(),
//! #     lattice: Some(LatticeSection {
//! #         spacing: 2e-4, dt: 4e-5 * 0.01, tau: 0.53, collision: Operator::Trt,
//! #         trt_magic: 0.1875, tau_minus_max: 10.0, mrt_bulk_rate: 1.0,
//! #         gravity_in_fluid: false, mach_limit: 0.3,
//! #     }),
//! #     ibm: Ibm::default(), coupling: Coupling::default(), dem: None, grain: vec![], packing: None, bonds: None,
//! #     capillary: Capillary::default(),
//! #     bubble: vec![BubbleEntry { x: 0.002, y: 0.0015, radius: 5e-4, density: 100.0,
//! #         drive: DriveKind::VerticalVelocity, drive_value: 0.01 }],
//! #     run: Run { end_time: 1e-2, output_interval: 10, snapshot_times: vec![], dt: None },
//! # };
//! let mut sim = Simulation::from_scene(&scene)?;
//! for _ in 0..5 {
//!     sim.step()?;
//! }
//! // The scene travels as text (the CLI writes TOML); the caller parses it back.
//! let bytes = Checkpoint::encode(&sim, "name = \"box\"\n");
//! let saved = Checkpoint::decode(&bytes, "in memory")?;
//! assert_eq!((saved.step, saved.scene.as_str()), (5, "name = \"box\"\n"));
//! let mut resumed = saved.restore(&scene)?;
//! assert_eq!(resumed.state_hash(), sim.state_hash());
//! sim.step()?;
//! resumed.step()?;
//! assert_eq!(resumed.state_hash(), sim.state_hash());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # File layout (format version [`FORMAT_VERSION`])
//!
//! | bytes | content |
//! |---|---|
//! | 0–7 | magic `EBULCKPT` |
//! | 8–11 | format version (u32, little-endian) |
//! | 12–15 | zero (reserved) |
//! | 16–23 | payload length in bytes (u64) |
//! | 24–31 | FNV-1a 64 checksum of the payload (u64) |
//! | 32… | payload |
//!
//! The payload starts with a fixed part, little-endian: the scene as text (u64 length +
//! UTF-8), the step (u64), the time (f64), Δt (f64), [`Simulation::state_hash`] at the save
//! (u64), the phases present (u8: 1 fluid, 2 immersed boundary, 4 grains, 8 bubbles) and the
//! sizes: lattice nx and ny, grains, bubbles, rigid disks (u64 each). [`Checkpoint::restore`]
//! checks the phases and sizes against the simulation built from the scene before it decodes
//! anything else. The rest of the payload is the state (module `state`) encoded with serde and
//! [`postcard`]: the fluid (lattice populations, step counter and force field, moment
//! buffers, and with bodies the immersed boundary's kinematics of the last step,
//! internal-fluid history, loads and report), the grains ([`ebullition_dem::DemState`], then
//! the held, marker, previous and virtual loads, acceleration histories, breakage steps,
//! implicit response masses and the implicit load carried into the next step) and the bubbles
//! (states, integrator added masses and extra loads, contact, held, marker and previous loads,
//! acceleration histories, wall damping, implicit response masses and loads, contact-dashpot
//! masses). postcard writes each `f64` as its IEEE bits, so values come back exactly.
//!
//! # What is not saved, and why restoring is still exact
//!
//! [`Checkpoint::restore`] builds the simulation from the scene ([`Simulation::from_scene`])
//! and overwrites its dynamic state. Not saved are values every step writes before it reads
//! them: the body kinematics scratch, the immersed-boundary responses (local to a step), the
//! DEM cell list and pair loads, the bubble integrator's last loads and added inertia, the
//! other population buffer. The immersed boundary rebuilds its stencils every step, but the
//! next step first clears the force field where the *last* step's stencils spread; so the
//! restore replays the last step's stencils from the saved kinematics (one forcing pass on
//! scratch fields, discarded), and the next step clears exactly the cells it would have
//! cleared.
//!
//! A simulation with rigid disks ([`crate::SimulationBuilder::rigid_disks`]) can be saved, but
//! not restored: a scene cannot describe rigid disks yet, so the simulation built from the
//! scene would lack them. [`Checkpoint::restore`] refuses such a checkpoint
//! ([`CheckpointError::RigidDisks`]) before it builds or decodes anything.
//!
//! After the restore, [`Simulation::state_hash`] must equal the hash stored at the save;
//! otherwise the restore is refused ([`CheckpointError::Mismatch`]): a checkpoint never
//! resumes into a state that differs from the one saved.
//!
//! Writing a checkpoint file atomically is the caller's (the CLI writes
//! [`Checkpoint::encode`]'s bytes with `ebullition_io::output::write_atomically`).

mod error;
mod fixed;
mod state;

pub use error::CheckpointError;

use crate::scene::Scene;
use crate::simulation::Simulation;
use fixed::{Reader, Sizes, fnv1a};
use state::{Failure, State};
use std::path::Path;

/// The file's first eight bytes.
pub const MAGIC: [u8; 8] = *b"EBULCKPT";

/// The layout version this build writes and reads; a file of another version is refused
/// ([`CheckpointError::Version`]).
pub const FORMAT_VERSION: u32 = 4;

/// Bytes before the payload.
pub const HEADER_LEN: usize = 32;

/// A checkpoint read back: the scene text, the step and time it was taken at, the sizes, and
/// the state, decoded by [`Checkpoint::restore`] into a simulation built from the scene.
#[derive(Clone)]
pub struct Checkpoint {
    /// The file it came from (for messages).
    pub file: String,
    /// The scene as the writer gave it (the CLI: TOML).
    pub scene: String,
    /// The fluid step it was taken after.
    pub step: u64,
    /// The simulated time (s).
    pub time_s: f64,
    /// Δt (s) of the run.
    pub dt_s: f64,
    /// [`Simulation::state_hash`] at the save.
    pub state_hash: u64,
    sizes: Sizes,
    payload: Vec<u8>,
    state_at: usize,
}

/// The header fields and the payload's size (not its megabytes of populations).
impl std::fmt::Debug for Checkpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Checkpoint")
            .field("file", &self.file)
            .field("step", &self.step)
            .field("time_s", &self.time_s)
            .field("dt_s", &self.dt_s)
            .field("state_hash", &format_args!("{:#018x}", self.state_hash))
            .field("sizes", &self.sizes)
            .field("scene_bytes", &self.scene.len())
            .field("payload_bytes", &self.payload.len())
            .finish()
    }
}

impl Checkpoint {
    /// The file bytes of a checkpoint of `sim`, with `scene` (the scene as text) inside.
    /// Write them with an atomic write (temporary file, sync, rename) so that a crash leaves
    /// the previous checkpoint or the new one, never a mix.
    pub fn encode(sim: &Simulation, scene: &str) -> Vec<u8> {
        let state = postcard::to_allocvec(&State::of(sim))
            .expect("the state holds only sized sequences and plain values");
        let s = Sizes::of(sim);
        let mut p = Vec::with_capacity(81 + scene.len() + state.len());
        p.extend_from_slice(&(scene.len() as u64).to_le_bytes());
        p.extend_from_slice(scene.as_bytes());
        for word in [
            sim.step,
            sim.time_s().to_bits(),
            sim.dt_s.to_bits(),
            sim.state_hash(),
        ] {
            p.extend_from_slice(&word.to_le_bytes());
        }
        p.push(s.phases);
        for size in [s.nx, s.ny, s.grains, s.bubbles, s.rigid] {
            p.extend_from_slice(&size.to_le_bytes());
        }
        p.extend_from_slice(&state);
        let mut out = Vec::with_capacity(HEADER_LEN + p.len());
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&0u32.to_le_bytes());
        out.extend_from_slice(&(p.len() as u64).to_le_bytes());
        out.extend_from_slice(&fnv1a(&p).to_le_bytes());
        out.extend_from_slice(&p);
        out
    }

    /// Reads a checkpoint file (see [`Checkpoint::decode`]).
    pub fn read(path: &Path) -> Result<Self, CheckpointError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
            file: file.clone(),
            source,
        })?;
        Self::decode(&bytes, &file)
    }

    /// Checks the header (magic, version, payload length, checksum) and reads the fixed part
    /// (scene text, step, time, sizes); `file` names the source in errors. The state itself
    /// is decoded by [`Checkpoint::restore`].
    pub fn decode(bytes: &[u8], file: &str) -> Result<Self, CheckpointError> {
        let format = |offset: usize, message: String| CheckpointError::Format {
            file: file.to_string(),
            offset: offset as u64,
            message,
        };
        let foreign = || format(0, "not an ebullition checkpoint (no EBULCKPT magic)".into());
        if !bytes.starts_with(&MAGIC[..bytes.len().min(MAGIC.len())]) {
            return Err(foreign());
        }
        if bytes.len() < HEADER_LEN {
            return Err(format(
                bytes.len(),
                format!(
                    "the file ends inside its {HEADER_LEN}-byte header ({} bytes): truncated",
                    bytes.len()
                ),
            ));
        }
        let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().expect("4 bytes"));
        let long = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"));
        let version = word(8);
        if version != FORMAT_VERSION {
            return Err(CheckpointError::Version {
                file: file.to_string(),
                found: version,
                expected: FORMAT_VERSION,
            });
        }
        if word(12) != 0 {
            return Err(format(
                12,
                "reserved header bytes are not zero: corrupt".into(),
            ));
        }
        let (len, have) = (long(16), (bytes.len() - HEADER_LEN) as u64);
        if have < len {
            return Err(format(
                bytes.len(),
                format!(
                    "the file ends after {} bytes, but its header announces {} \
                     ({HEADER_LEN} + {len}): truncated",
                    bytes.len(),
                    HEADER_LEN as u64 + len
                ),
            ));
        }
        if have > len {
            return Err(format(
                HEADER_LEN + len as usize,
                format!(
                    "{} bytes follow the end of the payload that the header announces: corrupt",
                    have - len
                ),
            ));
        }
        let payload = &bytes[HEADER_LEN..];
        let sum = fnv1a(payload);
        if sum != long(24) {
            return Err(format(
                24,
                format!(
                    "the payload (bytes {HEADER_LEN}–{}) has checksum {sum:#018x}, the header \
                     says {:#018x}: corrupt",
                    bytes.len(),
                    long(24)
                ),
            ));
        }
        let mut r = Reader {
            bytes: payload,
            pos: 0,
        };
        let mut fixed = || -> Result<_, (usize, String)> {
            let n = r.u64("scene length")?;
            let at = r.pos;
            let text = r.take(usize::try_from(n).unwrap_or(usize::MAX), "scene")?;
            let scene = String::from_utf8(text.to_vec())
                .map_err(|e| (at, format!("the scene text is not UTF-8: {e}")))?;
            let (step, time, dt) = (r.u64("step")?, r.u64("time")?, r.u64("dt")?);
            let hash = r.u64("state hash")?;
            let phases = r.take(1, "phase flags")?[0];
            if !Sizes::valid_phases(phases) {
                return Err((
                    r.pos - 1,
                    format!("the phase flags {phases:#04x} are not valid"),
                ));
            }
            let sizes = Sizes {
                phases,
                nx: r.u64("lattice nx")?,
                ny: r.u64("lattice ny")?,
                grains: r.u64("grain count")?,
                bubbles: r.u64("bubble count")?,
                rigid: r.u64("rigid-disk count")?,
            };
            Ok((
                scene,
                step,
                f64::from_bits(time),
                f64::from_bits(dt),
                hash,
                sizes,
            ))
        };
        let (scene, step, time_s, dt_s, state_hash, sizes) =
            fixed().map_err(|(at, m)| format(HEADER_LEN + at, m))?;
        Ok(Checkpoint {
            file: file.to_string(),
            scene,
            step,
            time_s,
            dt_s,
            state_hash,
            sizes,
            state_at: r.pos,
            payload: payload.to_vec(),
        })
    }

    /// Builds the simulation of `scene` (which must be the checkpoint's scene, parsed),
    /// checks the checkpoint's phases, sizes and step against it, and puts the saved state
    /// into it. The result steps bit for bit as the simulation that was saved; its
    /// [`Simulation::state_hash`] is checked against the saved one. A checkpoint of a
    /// simulation with rigid disks is refused first ([`CheckpointError::RigidDisks`]): a
    /// scene cannot describe them yet.
    pub fn restore(&self, scene: &Scene) -> Result<Simulation, CheckpointError> {
        if self.sizes.rigid > 0 {
            return Err(CheckpointError::RigidDisks {
                file: self.file.clone(),
                count: self.sizes.rigid,
            });
        }
        let mismatch = |message: String| CheckpointError::Mismatch {
            file: self.file.clone(),
            message,
        };
        let format = |at: usize, message: String| CheckpointError::Format {
            file: self.file.clone(),
            offset: (HEADER_LEN + at) as u64,
            message,
        };
        let mut sim = Simulation::from_scene(scene)
            .map_err(|e| mismatch(format!("its scene does not build: {e}")))?;
        if let Some(message) = self.sizes.differences(&Sizes::of(&sim)) {
            return Err(mismatch(message));
        }
        if sim.dt_s.to_bits() != self.dt_s.to_bits() {
            return Err(mismatch(format!(
                "the scene's step is {:e} s, the checkpoint's {:e} s",
                sim.dt_s, self.dt_s
            )));
        }
        let bytes = &self.payload[self.state_at..];
        let (state, rest) = postcard::take_from_bytes::<State>(bytes).map_err(|e| {
            let end = HEADER_LEN + self.payload.len();
            format(
                self.state_at,
                format!(
                    "the state (bytes {}–{end}) does not decode: {e}",
                    HEADER_LEN + self.state_at
                ),
            )
        })?;
        if !rest.is_empty() {
            return Err(format(
                self.payload.len() - rest.len(),
                format!("{} bytes left after the state: corrupt", rest.len()),
            ));
        }
        state.restore(&mut sim, self.step).map_err(|f| match f {
            Failure::Format(message) => format(self.state_at, message),
            Failure::Mismatch(message) => mismatch(message),
        })?;
        let hash = sim.state_hash();
        if hash != self.state_hash {
            return Err(mismatch(format!(
                "the restored state hashes to {hash:#018x}, the saved one to {:#018x} (this \
                 build keeps state the checkpoint does not hold)",
                self.state_hash
            )));
        }
        Ok(sim)
    }
}
