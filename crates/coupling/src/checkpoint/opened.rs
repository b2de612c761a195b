//! [`OpenedCheckpoint`]: a checkpoint read up to its scene, the rest read once the scene is
//! known (and its state's size checked against it).

use super::*;

/// A checkpoint file read up to the end of its scene text ([`Checkpoint::open`]): parse
/// [`OpenedCheckpoint::scene`], then read the rest with [`OpenedCheckpoint::finish`].
pub struct OpenedCheckpoint {
    pub(super) file: String,
    pub(super) reader: std::fs::File,
    pub(super) header: Header,
    /// The payload read so far: the scene length and the scene text.
    pub(super) payload: Vec<u8>,
    pub(super) scene: String,
}

/// The file, the payload length and the scene text's size.
impl std::fmt::Debug for OpenedCheckpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OpenedCheckpoint")
            .field("file", &self.file)
            .field("payload_bytes", &self.header.len)
            .field("scene_bytes", &self.scene.len())
            .finish()
    }
}

impl OpenedCheckpoint {
    /// The scene as the writer gave it (the CLI: TOML), not yet checked against the checksum.
    pub fn scene(&self) -> &str {
        &self.scene
    }

    /// The payload length the header announces (bytes, at most [`MAX_CHECKPOINT_BYTES`]).
    pub fn payload_len(&self) -> u64 {
        self.header.len
    }

    /// Reads the rest of the payload, refusing a state (the payload after the scene text and
    /// the fixed part) longer than `max_state_bytes` ([`Checkpoint::state_limit`] of the
    /// parsed scene, or [`MAX_CHECKPOINT_BYTES`]) before reading or allocating it, and a file
    /// that ends before the announced length or goes on after it; then checks the checksum
    /// and reads the fixed part as [`Checkpoint::decode`] does.
    pub fn finish(mut self, max_state_bytes: u64) -> Result<Checkpoint, CheckpointError> {
        let file = self.file;
        let io = |source| CheckpointError::Io {
            file: file.clone(),
            source,
        };
        let len = self.header.len;
        let read = self.payload.len() as u64;
        let state = len.saturating_sub(read + FIXED_AFTER_SCENE);
        if state > max_state_bytes {
            let limit_is = if max_state_bytes == MAX_CHECKPOINT_BYTES {
                "MAX_CHECKPOINT_BYTES, 16 GiB".to_string()
            } else {
                STATE_LIMIT_IS.to_string()
            };
            return Err(CheckpointError::TooLarge {
                file,
                offset: 16,
                what: format!(
                    "the header announces a payload of {len} bytes: after the scene ({} bytes \
                     of text and its length) and the {FIXED_AFTER_SCENE} bytes of the fixed \
                     part, a state",
                    read - 8
                ),
                announced: state,
                limit: max_state_bytes,
                limit_is,
            });
        }
        let rest = len - read;
        self.payload
            .try_reserve_exact(usize::try_from(rest).unwrap_or(usize::MAX))
            .map_err(|e| io(std::io::Error::new(std::io::ErrorKind::OutOfMemory, e)))?;
        (&mut self.reader)
            .take(rest)
            .read_to_end(&mut self.payload)
            .map_err(io)?;
        if (self.payload.len() as u64) < len {
            let at = (HEADER_LEN + self.payload.len()) as u64;
            return Err(self.header.truncated(at, &file));
        }
        // The size was checked when the file was opened; a file that grew since is refused too.
        let mut more = [0u8; 1];
        if self.reader.read(&mut more).map_err(io)? > 0 {
            let end = HEADER_LEN as u64 + len;
            return Err(CheckpointError::format(
                &file,
                end,
                format!("the file goes on after the {end} bytes its header announces: corrupt"),
            ));
        }
        Checkpoint::from_payload(self.header, self.payload, &file)
    }
}
