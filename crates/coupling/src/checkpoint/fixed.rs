//! The header and the payload's fixed part: the header's checks, the limits on the lengths
//! they announce, the phases and array sizes a reader checks against the scene before it
//! builds the scene or decodes the state, the reader of the fixed part, and the payload
//! checksum.

use super::{
    CheckpointError, FORMAT_VERSION, HEADER_LEN, MAGIC, MAX_CHECKPOINT_BYTES, MAX_SCENE_BYTES,
};
use crate::derived::grain_count;
use crate::scene::Scene;
use crate::simulation::Simulation;

/// Bytes of the fixed part after the scene text: step, time, Δt, state hash (u64 each), the
/// phase flags (u8) and five sizes (u64 each).
pub(super) const FIXED_AFTER_SCENE: u64 = 4 * 8 + 1 + 5 * 8;

/// The header's payload length and checksum, once magic, version, reserved bytes and the
/// length's absolute limit are checked.
#[derive(Clone, Copy, Debug)]
pub(super) struct Header {
    /// The payload length (bytes, at most [`MAX_CHECKPOINT_BYTES`]).
    pub(super) len: u64,
    /// FNV-1a 64 of the payload.
    pub(super) checksum: u64,
}

impl Header {
    /// Checks the file's first bytes (`bytes`: up to [`HEADER_LEN`] of them, fewer when the
    /// file is shorter): the magic, a whole header, the version, the reserved bytes, and the
    /// payload length against [`MAX_CHECKPOINT_BYTES`].
    pub(super) fn parse(bytes: &[u8], file: &str) -> Result<Self, CheckpointError> {
        if !bytes.starts_with(&MAGIC[..bytes.len().min(MAGIC.len())]) {
            return Err(CheckpointError::format(
                file,
                0,
                "not an ebullition checkpoint (no EBULCKPT magic)".into(),
            ));
        }
        if bytes.len() < HEADER_LEN {
            return Err(CheckpointError::format(
                file,
                bytes.len() as u64,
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
            return Err(CheckpointError::format(
                file,
                12,
                "reserved header bytes are not zero: corrupt".into(),
            ));
        }
        let len = long(16);
        if len > MAX_CHECKPOINT_BYTES {
            return Err(CheckpointError::TooLarge {
                file: file.to_string(),
                offset: 16,
                what: "the header announces a payload".into(),
                announced: len,
                limit: MAX_CHECKPOINT_BYTES,
                limit_is: "MAX_CHECKPOINT_BYTES, 16 GiB".into(),
            });
        }
        Ok(Header {
            len,
            checksum: long(24),
        })
    }

    /// Checks the file's size (`size` bytes) against the header's: a shorter file is
    /// truncated, a longer one corrupt.
    pub(super) fn extent(&self, size: u64, file: &str) -> Result<(), CheckpointError> {
        let end = HEADER_LEN as u64 + self.len;
        if size < end {
            return Err(self.truncated(size, file));
        }
        if size > end {
            return Err(CheckpointError::format(
                file,
                end,
                format!(
                    "{} bytes follow the end of the payload that the header announces: corrupt",
                    size - end
                ),
            ));
        }
        Ok(())
    }

    /// The error of a file that ends after `size` bytes, short of the header's length.
    pub(super) fn truncated(&self, size: u64, file: &str) -> CheckpointError {
        CheckpointError::format(
            file,
            size,
            format!(
                "the file ends after {size} bytes, but its header announces {} \
                 ({HEADER_LEN} + {}): truncated",
                HEADER_LEN as u64 + self.len,
                self.len
            ),
        )
    }

    /// The scene length the payload's first eight bytes announce (`head`: the payload's start,
    /// at least its first eight bytes or the whole payload if it is shorter), checked against
    /// [`MAX_SCENE_BYTES`] and against the payload: the scene text and the rest of the fixed
    /// part lie within it.
    pub(super) fn scene_length(&self, head: &[u8], file: &str) -> Result<u64, CheckpointError> {
        let at = HEADER_LEN as u64;
        let Some(word) = head.get(..8) else {
            return Err(CheckpointError::format(
                file,
                at,
                format!(
                    "the payload ends inside the scene length (8 bytes needed, {} left)",
                    self.len
                ),
            ));
        };
        let n = u64::from_le_bytes(word.try_into().expect("8 bytes"));
        if n > MAX_SCENE_BYTES {
            return Err(CheckpointError::TooLarge {
                file: file.to_string(),
                offset: at,
                what: "the payload announces a scene text".into(),
                announced: n,
                limit: MAX_SCENE_BYTES,
                limit_is: "1 MiB, the limit of a scene file".into(),
            });
        }
        if 8 + n > self.len {
            return Err(CheckpointError::format(
                file,
                at + 8,
                format!(
                    "the payload ends inside the scene ({n} bytes needed, {} left)",
                    self.len - 8
                ),
            ));
        }
        Ok(n)
    }
}

/// The phase bits of the fixed part.
const FLUID: u8 = 1;
const IMMERSED: u8 = 2;
const GRAINS: u8 = 4;
const BUBBLES: u8 = 8;

/// The fixed part's phases and array sizes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Sizes {
    pub(super) phases: u8,
    pub(super) nx: u64,
    pub(super) ny: u64,
    pub(super) grains: u64,
    pub(super) bubbles: u64,
    /// Rigid disks ([`crate::SimulationBuilder::rigid_disks`]): a scene cannot describe them
    /// yet, so a checkpoint with any is refused on restore.
    pub(super) rigid: u64,
}

impl Sizes {
    pub(super) fn of(sim: &Simulation) -> Self {
        let fluid = sim.fluid.as_ref();
        let immersed = fluid.is_some_and(|f| f.immersed.is_some());
        Sizes {
            phases: [
                (fluid.is_some(), FLUID),
                (immersed, IMMERSED),
                (sim.grains.is_some(), GRAINS),
                (sim.bubbles.is_some(), BUBBLES),
            ]
            .into_iter()
            .filter(|&(present, _)| present)
            .fold(0, |phases, (_, bit)| phases | bit),
            nx: fluid.map_or(0, |f| f.lattice.nx() as u64),
            ny: fluid.map_or(0, |f| f.lattice.ny() as u64),
            grains: sim
                .grains
                .as_ref()
                .map_or(0, |g| g.dem.particles().len() as u64),
            bubbles: sim.bubbles.as_ref().map_or(0, |b| b.bubbles.len() as u64),
            rigid: sim.rigid.as_ref().map_or(0, |r| r.disks.len() as u64),
        }
    }

    /// The phases and sizes the simulation built from `scene` has, without building it: a
    /// fluid and its lattice ([`Scene::lattice_size`]) with a `[lattice]`, the grains
    /// ([`grain_count`]) and the bubbles of the scene, no rigid disks. Whether the build has
    /// an immersed boundary takes the build to know; `immersed` is taken from the checkpoint
    /// (its phase flags), and the build checks it.
    pub(super) fn of_scene(scene: &Scene, immersed: u8) -> Self {
        let (nx, ny) = scene.lattice_size().unwrap_or((0, 0));
        let grains = grain_count(scene);
        Sizes {
            phases: [
                (scene.lattice.is_some(), FLUID),
                (immersed & IMMERSED != 0, IMMERSED),
                (scene.has_grains(), GRAINS),
                (!scene.bubble.is_empty(), BUBBLES),
            ]
            .into_iter()
            .filter(|&(present, _)| present)
            .fold(0, |phases, (_, bit)| phases | bit),
            nx: nx as u64,
            ny: ny as u64,
            grains: grains as u64,
            bubbles: scene.bubble.len() as u64,
            rigid: 0,
        }
    }

    /// Whether `phases` names known phases only, and an immersed boundary only with a fluid.
    pub(super) fn valid_phases(phases: u8) -> bool {
        phases <= FLUID | IMMERSED | GRAINS | BUBBLES && phases & (FLUID | IMMERSED) != IMMERSED
    }

    /// What differs between the checkpoint's sizes (`self`) and the scene's.
    pub(super) fn differences(&self, scene: &Sizes) -> Option<String> {
        let phase = |bit: u8, name: &str| {
            let (saved, built) = (self.phases & bit != 0, scene.phases & bit != 0);
            (saved != built).then(|| {
                let has = |b: bool| if b { "has" } else { "has no" };
                format!(
                    "the checkpoint {} {name}, the scene {}",
                    has(saved),
                    has(built)
                )
            })
        };
        phase(FLUID, "fluid phase")
            .or_else(|| phase(IMMERSED, "immersed boundary"))
            .or_else(|| phase(GRAINS, "grain phase"))
            .or_else(|| phase(BUBBLES, "bubble phase"))
            .or_else(|| {
                ((self.nx, self.ny) != (scene.nx, scene.ny)).then(|| {
                    format!(
                        "the checkpoint's lattice is {} × {}, the scene's {} × {}",
                        self.nx, self.ny, scene.nx, scene.ny
                    )
                })
            })
            .or_else(|| {
                (self.grains != scene.grains).then(|| {
                    format!(
                        "the checkpoint has {} grains, the scene {}",
                        self.grains, scene.grains
                    )
                })
            })
            .or_else(|| {
                (self.bubbles != scene.bubbles).then(|| {
                    format!(
                        "the checkpoint has {} bubbles, the scene {}",
                        self.bubbles, scene.bubbles
                    )
                })
            })
            .or_else(|| {
                (self.rigid != scene.rigid).then(|| {
                    format!(
                        "the checkpoint has {} rigid disks, the scene {}",
                        self.rigid, scene.rigid
                    )
                })
            })
    }
}

/// FNV-1a, 64 bit, over the payload.
pub(super) fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The fixed part's reader; a failure names the payload offset and what was being read.
pub(super) struct Reader<'a> {
    pub(super) bytes: &'a [u8],
    pub(super) pos: usize,
}

impl<'a> Reader<'a> {
    pub(super) fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], (usize, String)> {
        let left = self.bytes.len() - self.pos;
        if left < n {
            return Err((
                self.pos,
                format!("the payload ends inside the {what} ({n} bytes needed, {left} left)"),
            ));
        }
        self.pos += n;
        Ok(&self.bytes[self.pos - n..self.pos])
    }

    pub(super) fn u64(&mut self, what: &str) -> Result<u64, (usize, String)> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().expect("8 bytes"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Checkpoint, CheckpointError, FORMAT_VERSION, HEADER_LEN, MAGIC};
    use super::fnv1a;

    #[test]
    fn damaged_headers_are_refused_with_their_offset() {
        let payload = b"\x00\x00\x00\x00\x00\x00\x00\x00".to_vec();
        let mut file = MAGIC.to_vec();
        file.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        file.extend_from_slice(&0u32.to_le_bytes());
        file.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        file.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        file.extend_from_slice(&payload);
        // A payload of one empty scene text, then the end: the step is missing.
        let err = Checkpoint::decode(&file, "f.bin").unwrap_err().to_string();
        assert!(
            err.contains("f.bin: byte 40") && err.contains("step"),
            "{err}"
        );
        let err = Checkpoint::decode(&file[..20], "f.bin")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("byte 20") && err.contains("truncated"),
            "{err}"
        );
        let err = Checkpoint::decode(b"PNG\x89....", "f.bin")
            .unwrap_err()
            .to_string();
        assert!(err.contains("byte 0") && err.contains("not an ebullition checkpoint"));
        let mut flipped = file.clone();
        flipped[HEADER_LEN + 3] ^= 1;
        let err = Checkpoint::decode(&flipped, "f.bin")
            .unwrap_err()
            .to_string();
        assert!(err.contains("checksum") && err.contains("corrupt"), "{err}");
        let mut other = file.clone();
        other[8] = 9;
        let err = Checkpoint::decode(&other, "f.bin").unwrap_err();
        assert!(
            matches!(err, CheckpointError::Version { found: 9, .. }),
            "{err}"
        );
        assert!(err.to_string().contains("version 9"), "{err}");
    }
}
