//! Why a checkpoint cannot be read or restored.

/// Why a checkpoint cannot be read or restored. Each message names the file and, for a
/// damaged file, the byte offset.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error(
        "{file}: {source} (check the path, and that its folder exists and can be read and \
         written)"
    )]
    Io {
        /// The file.
        file: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is not a checkpoint, or is truncated or corrupt at `offset`.
    #[error(
        "{file}: byte {offset}: {message}; the checkpoint cannot be used (resume from an \
         intact checkpoint, or start the run afresh)"
    )]
    Format {
        /// The file.
        file: String,
        /// Where the problem was found.
        offset: u64,
        /// What is wrong.
        message: String,
    },
    /// A length the file announces is over its limit: the payload over
    /// [`super::MAX_CHECKPOINT_BYTES`], the scene text over [`super::MAX_SCENE_BYTES`], or the
    /// state over what its scene can need ([`super::Checkpoint::state_limit`]). Refused before
    /// anything of that length is read or allocated.
    #[error(
        "{file}: byte {offset}: {what} of {announced} bytes, over the limit of {limit} bytes \
         ({limit_is}); the checkpoint cannot be used (resume from an intact checkpoint, or \
         start the run afresh)"
    )]
    TooLarge {
        /// The file.
        file: String,
        /// Where the length was announced (the header's payload length, the scene length).
        offset: u64,
        /// What announced which length.
        what: String,
        /// The announced length (bytes).
        announced: u64,
        /// The limit (bytes).
        limit: u64,
        /// What the limit is.
        limit_is: String,
    },
    /// The file was written in another format version.
    #[error(
        "{file}: checkpoint format version {found}, but this build of ebullition reads version \
         {expected}; resume it with the ebullition version that wrote it, or start the run afresh"
    )]
    Version {
        /// The file.
        file: String,
        /// The version in the file.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// The checkpoint is of a simulation with rigid disks
    /// ([`crate::SimulationBuilder::rigid_disks`]), which a scene cannot describe yet, so the
    /// simulation built from its scene would lack them.
    #[error(
        "{file}: the checkpoint holds {count} rigid disks, which a scene cannot describe yet; \
         it cannot be restored from its scene (rerun the simulation from its builder instead \
         of resuming it)"
    )]
    RigidDisks {
        /// The file.
        file: String,
        /// The rigid disks in the checkpoint.
        count: u64,
    },
    /// The checkpoint does not fit the scene it is restored into (another scene, or a build
    /// whose stepper keeps state this format does not hold).
    #[error("{file}: the checkpoint does not fit its scene: {message}")]
    Mismatch {
        /// The file.
        file: String,
        /// What differs.
        message: String,
    },
}

impl CheckpointError {
    /// A [`CheckpointError::Format`] of `file` at `offset`.
    pub(super) fn format(file: &str, offset: u64, message: String) -> Self {
        CheckpointError::Format {
            file: file.to_string(),
            offset,
            message,
        }
    }
}
