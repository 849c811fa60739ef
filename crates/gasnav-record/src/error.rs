//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while recording, reading or plotting.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RecordError {
    /// A file could not be created, opened, read or written.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file the operation was on.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP library reported an error (a write to the sink failed, or a file is malformed).
    #[error("MCAP error: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A message could not be encoded to, or decoded from, JSON.
    #[error("JSON error on topic {topic}: {source}")]
    Json {
        /// The topic of the message.
        topic: String,
        /// The underlying serde_json error.
        #[source]
        source: serde_json::Error,
    },
    /// A recording value is invalid (non-finite, out of range, inconsistent).
    #[error("invalid {what}: {reason}")]
    InvalidData {
        /// What was invalid, e.g. `"step 3 pose"`.
        what: String,
        /// Why it was rejected.
        reason: String,
    },
    /// A configuration field is invalid.
    #[error("invalid config field `{field}`: {reason}")]
    InvalidConfig {
        /// The field name.
        field: &'static str,
        /// Why it was rejected.
        reason: String,
    },
    /// `write_step` was called before `begin_episode`.
    #[error("no episode has been begun: call begin_episode first")]
    NoEpisode,
    /// The writer was used after an earlier write error or after `finish`.
    #[error("the writer is no longer usable: {0}")]
    WriterClosed(&'static str),
    /// A recording could be read but does not have the structure gasnav writes.
    #[error("malformed recording: {0}")]
    Malformed(String),
    /// A metrics CSV file could not be parsed.
    #[error("metrics CSV line {line}: {reason}")]
    Csv {
        /// 1-based line number.
        line: usize,
        /// Why it was rejected.
        reason: String,
    },
    /// A plot could not be drawn.
    #[error("plot error: {0}")]
    Plot(String),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, RecordError>;

impl RecordError {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }

    pub(crate) fn invalid(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Self::InvalidData {
            what: what.into(),
            reason: reason.into(),
        }
    }

    pub(crate) fn json(topic: &str, source: serde_json::Error) -> Self {
        Self::Json {
            topic: topic.to_owned(),
            source,
        }
    }
}
