//! Checkpoints of a [`Simulation`]: everything its next step reads, in one versioned,
//! checksummed file, from which the run continues bit for bit.
//!
//! ```
//! # use ebullition_coupling::scene::*;
//! # use ebullition_coupling::Simulation;
//! # use ebullition_coupling::checkpoint::Checkpoint;
//! # let mut scene = Scene {
//! #     name: "box".into(), description: String::new(),
//! #     domain: Domain::new(0.004, 0.004),
//! #     fluid: Fluid::default(), environment: Environment::default(),
//! #     lattice: Some(LatticeSection {
//! #         spacing: 2e-4, dt: 4e-5 * 0.01, tau: 0.53, collision: Operator::Trt,
//! #         trt_magic: 0.1875, tau_minus_max: 10.0, mrt_bulk_rate: 1.0,
//! #         gravity_in_fluid: false, mach_limit: 0.3, streaming: Streaming::InPlace,
//! #         storage: Storage::F64,
//! #     }),
//! #     ibm: Ibm::default(), coupling: Coupling::default(), dem: None, grain: vec![], packing: None, bonds: None,
//! #     capillary: Capillary::default(),
//! #     bubble: vec![BubbleEntry { x: 0.002, y: 0.0015, radius: 5e-4, density: 100.0,
//! #         drive: DriveKind::VerticalVelocity, drive_value: 0.01, drive_ramp: 0.0 }],
//! #     run: Run { end_time: 1e-2, output_interval: 10, snapshot_times: vec![], dt: None },
//! #     output: Default::default(),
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
//! checks the sizes against the scene before it builds it, and the phases against the
//! simulation built from the scene before it decodes anything else. The rest of the payload
//! is the state (module `state`) encoded with serde and [`postcard`]: the fluid (lattice
//! populations, step counter and force field, moment buffers, and with bodies the immersed
//! boundary's kinematics of the last step, internal-fluid history, loads and report), the
//! grains ([`ebullition_dem::DemState`], then
//! the held, marker, previous and virtual loads, acceleration histories, breakage steps,
//! implicit response masses and the implicit load carried into the next step) and the bubbles
//! (states, integrator added masses and extra loads, contact, held, marker and previous loads,
//! acceleration histories, wall damping, implicit response masses and loads, contact-dashpot
//! masses). postcard writes each `f64` as its IEEE bits, so values come back exactly.
//!
//! # Limits: what a file can make the reader allocate
//!
//! [`Checkpoint::open`] refuses anything but a regular file (a directory, `/dev/zero`, a
//! pipe), reads the 32-byte header and refuses a payload length over [`MAX_CHECKPOINT_BYTES`]
//! or other than the file's size, then reads the scene length, refusing one over
//! [`MAX_SCENE_BYTES`], and the scene text. The caller parses the scene and hands
//! [`Checkpoint::state_limit`] of it to [`OpenedCheckpoint::finish`], which refuses a longer
//! state before it reads the rest ([`Checkpoint::read`] finishes with the absolute cap
//! only). Every refusal ([`CheckpointError::TooLarge`], [`CheckpointError::Format`]) names
//! the file, the byte offset and the figures, and comes before anything of the announced
//! length is allocated. [`Checkpoint::decode`] checks the same of bytes in memory, and
//! [`Checkpoint::restore`] checks the sizes and the state's length against its scene before
//! the build.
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
mod opened;
mod state;

pub use error::CheckpointError;
pub use opened::OpenedCheckpoint;

use crate::derived::{grain_count, grain_radius_range};
use crate::scene::Scene;
use crate::simulation::Simulation;
use fixed::{FIXED_AFTER_SCENE, Header, Reader, Sizes, fnv1a};
use state::{Failure, State};
use std::io::Read;
use std::path::Path;

/// The file's first eight bytes.
pub const MAGIC: [u8; 8] = *b"EBULCKPT";

/// The layout version this build writes and reads; a file of another version is refused
/// ([`CheckpointError::Version`]).
pub const FORMAT_VERSION: u32 = 5;

/// Bytes before the payload.
pub const HEADER_LEN: usize = 32;

/// The most bytes a checkpoint file may hold (16 GiB), whatever its scene: a header that
/// announces a longer payload is refused before anything more is read
/// ([`CheckpointError::TooLarge`]). [`Checkpoint::state_limit`] is the tighter limit its scene
/// sets.
pub const MAX_CHECKPOINT_BYTES: u64 = 16 << 30;

/// The longest scene text a checkpoint may hold (1 MiB, the limit of a scene file).
pub const MAX_SCENE_BYTES: u64 = 1 << 20;

/// What [`Checkpoint::state_limit`] is, for messages.
const STATE_LIMIT_IS: &str = "what its scene can need (Checkpoint::state_limit: twice the \
                              build's buffers, 2 KiB per body, the contact lists, plus 1 MiB)";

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

    /// Reads a checkpoint file with [`MAX_CHECKPOINT_BYTES`] as the only limit on its state:
    /// [`Checkpoint::open`], then [`OpenedCheckpoint::finish`]. Where the scene can be parsed
    /// (the CLI parses its TOML), open the file, parse [`OpenedCheckpoint::scene`] and finish
    /// with [`Checkpoint::state_limit`] of the scene instead: then the file cannot make the
    /// reader allocate beyond what the scene needs.
    pub fn read(path: &Path) -> Result<Self, CheckpointError> {
        Self::open(path)?.finish(MAX_CHECKPOINT_BYTES)
    }

    /// Opens a checkpoint file and reads it up to the end of its scene text, bounded: it
    /// refuses anything but a regular file, reads the header and checks it (magic, version,
    /// reserved bytes, the payload length against [`MAX_CHECKPOINT_BYTES`] and against the
    /// file's size), then the scene length (at most [`MAX_SCENE_BYTES`]) and the scene text.
    /// Nothing of an announced length is read or allocated before that length is checked; the
    /// rest of the payload is left for [`OpenedCheckpoint::finish`]. The scene text is not
    /// checked against the checksum yet (a corrupt one may fail to parse).
    pub fn open(path: &Path) -> Result<OpenedCheckpoint, CheckpointError> {
        let file = path.display().to_string();
        let io = |source| CheckpointError::Io {
            file: file.clone(),
            source,
        };
        let mut reader = std::fs::File::open(path).map_err(io)?;
        let meta = reader.metadata().map_err(io)?;
        if !meta.is_file() {
            return Err(CheckpointError::format(
                &file,
                0,
                "not a regular file (a directory, device or pipe): a checkpoint is the file \
                 `checkpoint.bin` a run wrote"
                    .into(),
            ));
        }
        let mut head = Vec::with_capacity(HEADER_LEN);
        (&mut reader)
            .take(HEADER_LEN as u64)
            .read_to_end(&mut head)
            .map_err(io)?;
        let header = Header::parse(&head, &file)?;
        header.extent(meta.len(), &file)?;
        let mut payload = Vec::with_capacity(8);
        let word = header.len.min(8);
        (&mut reader)
            .take(word)
            .read_to_end(&mut payload)
            .map_err(io)?;
        if (payload.len() as u64) < word {
            return Err(header.truncated((HEADER_LEN + payload.len()) as u64, &file));
        }
        let n = header.scene_length(&payload, &file)?;
        payload
            .try_reserve_exact(n as usize)
            .map_err(|e| io(std::io::Error::new(std::io::ErrorKind::OutOfMemory, e)))?;
        (&mut reader)
            .take(n)
            .read_to_end(&mut payload)
            .map_err(io)?;
        if (payload.len() as u64) < 8 + n {
            return Err(header.truncated((HEADER_LEN + payload.len()) as u64, &file));
        }
        let scene = std::str::from_utf8(&payload[8..])
            .map_err(|e| {
                CheckpointError::format(
                    &file,
                    (HEADER_LEN + 8) as u64,
                    format!("the scene text is not UTF-8: {e}"),
                )
            })?
            .to_string();
        Ok(OpenedCheckpoint {
            file,
            reader,
            header,
            payload,
            scene,
        })
    }

    /// The most bytes the state of a checkpoint of `scene` can take (the state: the payload
    /// after the scene text and the fixed part), at most [`MAX_CHECKPOINT_BYTES`]: twice the
    /// buffers the build allocates ([`crate::derived::Derived::memory_bytes`]), plus 2 KiB per
    /// grain and bubble (their per-body arrays), plus per grain the contact candidates and bonds
    /// it can have (each pair counted at its smaller grain, which sees at most (4 + g/r_min)²
    /// partners with a gap under g: the Verlet skin, 0.2 r_max, at 40 bytes each, and the bond
    /// tolerance at 136 bytes each with the breakage records), plus 1 MiB. The three `-fast`
    /// presets' states take under half their `memory_bytes`; a dense bed of grains without a
    /// lattice nearly twice, as its contact lists are not among the build's buffers.
    pub fn state_limit(scene: &Scene) -> u64 {
        const SLACK: u64 = 1 << 20;
        const PER_BODY: u64 = 2048;
        const PER_PAIR: u64 = 40;
        const PER_BOND: u64 = 136;
        let cells = scene
            .lattice_size()
            .map_or(0.0, |(nx, ny)| nx as f64 * ny as f64);
        if cells > u32::MAX as f64 {
            // No lattice of this size builds (cell numbers are 32-bit): the cap stands.
            return MAX_CHECKPOINT_BYTES;
        }
        let memory = crate::derived::derived(scene).memory_bytes as u64;
        let grains = grain_count(scene) as u64;
        let bodies = grains.saturating_add(scene.bubble.len() as u64);
        let (r_min, r_max) = grain_radius_range(scene);
        let within = |gap_over_r_min: f64| -> u64 {
            let k = (4.0 + gap_over_r_min).powi(2).ceil();
            if k.is_finite() && k >= 0.0 {
                (k as u64).min(grains)
            } else {
                grains
            }
        };
        let skin = crate::phases::grains::dem_config(scene).map_or(0.2, |c| c.skin_fraction);
        let (partners, bonded) = if grains > 0 {
            let bonded = scene.bonds.as_ref().map_or(0, |b| within(b.gap_tolerance));
            (within(skin * r_max / r_min), bonded)
        } else {
            (0, 0)
        };
        let per_grain = partners
            .saturating_mul(PER_PAIR)
            .saturating_add(bonded.saturating_mul(PER_BOND));
        memory
            .saturating_mul(2)
            .saturating_add(SLACK)
            .saturating_add(bodies.saturating_mul(PER_BODY))
            .saturating_add(grains.saturating_mul(per_grain))
            .min(MAX_CHECKPOINT_BYTES)
    }

    /// Checks the header (magic, version, payload length against [`MAX_CHECKPOINT_BYTES`] and
    /// the bytes there are, checksum), the scene length (at most [`MAX_SCENE_BYTES`]) and reads
    /// the fixed part (scene text, step, time, sizes); `file` names the source in errors. The
    /// state itself is decoded by [`Checkpoint::restore`], which checks its length against the
    /// scene's [`Checkpoint::state_limit`].
    pub fn decode(bytes: &[u8], file: &str) -> Result<Self, CheckpointError> {
        let header = Header::parse(&bytes[..bytes.len().min(HEADER_LEN)], file)?;
        header.extent(bytes.len() as u64, file)?;
        Self::from_payload(header, bytes[HEADER_LEN..].to_vec(), file)
    }

    /// Checks the payload (the whole of it, as the header announced) against the checksum,
    /// then reads its fixed part.
    fn from_payload(header: Header, payload: Vec<u8>, file: &str) -> Result<Self, CheckpointError> {
        let format =
            |offset: usize, message: String| CheckpointError::format(file, offset as u64, message);
        let sum = fnv1a(&payload);
        if sum != header.checksum {
            return Err(format(
                24,
                format!(
                    "the payload (bytes {HEADER_LEN}–{}) has checksum {sum:#018x}, the header \
                     says {:#018x}: corrupt",
                    HEADER_LEN + payload.len(),
                    header.checksum
                ),
            ));
        }
        header.scene_length(&payload, file)?;
        let mut r = Reader {
            bytes: &payload,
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
        let state_at = r.pos;
        Ok(Checkpoint {
            file: file.to_string(),
            scene,
            step,
            time_s,
            dt_s,
            state_hash,
            sizes,
            state_at,
            payload,
        })
    }

    /// Checks the checkpoint's sizes (lattice, grains, bubbles) against `scene` (which must be
    /// the checkpoint's scene, parsed) and its state's length against the scene's
    /// [`Checkpoint::state_limit`], then builds the simulation of the scene, checks the
    /// phases and step against it, and puts the saved state into it. The result steps bit for
    /// bit as the simulation that was saved; its [`Simulation::state_hash`] is checked against
    /// the saved one. A checkpoint of a simulation with rigid disks is refused first
    /// ([`CheckpointError::RigidDisks`]): a scene cannot describe them yet.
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
        // The sizes against the scene's, before anything is built: a checkpoint of another
        // lattice, grains or bubbles is refused without the build's allocations.
        let expected = Sizes::of_scene(scene, self.sizes.phases);
        if let Some(message) = self.sizes.differences(&expected) {
            return Err(mismatch(message));
        }
        // Its values are checked before its limit is figured (as the build would first).
        scene.validate().map_err(|(key, message)| {
            let e = crate::SimulationError::Scene { key, message };
            mismatch(format!("its scene does not build: {e}"))
        })?;
        let state = (self.payload.len() - self.state_at) as u64;
        let limit = Self::state_limit(scene);
        if state > limit {
            return Err(CheckpointError::TooLarge {
                file: self.file.clone(),
                offset: 16,
                what: "the header announces a state".into(),
                announced: state,
                limit,
                limit_is: STATE_LIMIT_IS.into(),
            });
        }
        let mut sim = Simulation::from_scene(scene)
            .map_err(|e| mismatch(format!("its scene does not build: {e}")))?;
        // The build settled a `packing.settle` packing again (deterministically: the bonds
        // match the checkpoint's); the state below replaces it, and the run did not settle now.
        if let Some(g) = sim.grains.as_mut() {
            g.settled = None;
        }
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
