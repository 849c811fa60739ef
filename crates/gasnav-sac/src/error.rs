//! Errors of this crate.

/// Everything that can go wrong in gasnav-sac.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SacError {
    /// A configuration value is out of its valid range.
    #[error("invalid config `{field}`: {reason}")]
    InvalidConfig {
        /// Dotted path of the offending field.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A layer stack does not fit its input shape (e.g. a kernel larger than the padded input).
    #[error("invalid network shape: {0}")]
    InvalidShape(String),
    /// An input slice has the wrong length.
    #[error("length mismatch for {what}: expected {expected}, got {actual}")]
    LengthMismatch {
        /// Which input.
        what: &'static str,
        /// Expected number of values.
        expected: usize,
        /// Number of values received.
        actual: usize,
    },
    /// An action index outside `0..num_actions`.
    #[error("action {action} out of range (num_actions = {num_actions})")]
    InvalidAction {
        /// The action received.
        action: usize,
        /// Number of actions.
        num_actions: usize,
    },
    /// A value that must be finite is NaN or infinite.
    #[error("non-finite value in {0}")]
    NonFinite(&'static str),
    /// The replay buffer holds too few sampleable transitions.
    #[error("replay buffer has {available} sampleable transitions, {required} required")]
    NotEnoughData {
        /// Transitions that can be sampled now.
        available: usize,
        /// Transitions requested.
        required: usize,
    },
    /// Replay buffer misuse (push before `start_episode`, frames of the wrong shape, ...).
    #[error("replay buffer: {0}")]
    Replay(String),
    /// The environment returned an error.
    #[error("environment error: {0}")]
    Environment(#[source] Box<dyn std::error::Error + Send + Sync + 'static>),
    /// Reading or writing a checkpoint failed at the file-system level.
    #[error("checkpoint i/o on {path}: {source}")]
    Io {
        /// File involved.
        path: std::path::PathBuf,
        /// Underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The checkpoint file is not valid safetensors (truncated, corrupt header, ...).
    #[error("checkpoint format: {0}")]
    CheckpointFormat(String),
    /// A tensor is missing from a checkpoint.
    #[error("checkpoint is missing tensor `{0}`")]
    MissingTensor(String),
    /// A tensor in a checkpoint has the wrong shape or dtype.
    #[error("checkpoint tensor `{name}`: expected {expected}, found {found}")]
    TensorMismatch {
        /// Tensor name.
        name: String,
        /// What the network needs.
        expected: String,
        /// What the file holds.
        found: String,
    },
    /// A metadata entry of a checkpoint is missing or unreadable.
    #[error("checkpoint metadata `{key}`: {reason}")]
    Metadata {
        /// Metadata key.
        key: String,
        /// What is wrong.
        reason: String,
    },
}

/// Result with [`SacError`].
pub type Result<T> = std::result::Result<T, SacError>;

pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> SacError {
    SacError::InvalidConfig {
        field: field.into(),
        reason: reason.into(),
    }
}

pub(crate) fn check_len(what: &'static str, expected: usize, actual: usize) -> Result<()> {
    if expected == actual {
        Ok(())
    } else {
        Err(SacError::LengthMismatch {
            what,
            expected,
            actual,
        })
    }
}
