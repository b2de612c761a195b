//! The payload's fixed part: the phases and array sizes a reader checks against the scene
//! before it decodes the state, the reader of the fixed part, and the payload checksum.

use crate::simulation::Simulation;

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
