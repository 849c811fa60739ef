//! Errors of the encoders.

/// Everything that can go wrong while configuring or running an encoder.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EncodeError {
    /// A configuration field holds a value the encoder cannot work with.
    #[error("invalid configuration: `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Name of the offending field.
        field: &'static str,
        /// The value it held, formatted.
        value: String,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// An output or input buffer has the wrong number of values.
    #[error("buffer `{what}` has {actual} values, expected {expected}")]
    BufferLength {
        /// Which buffer.
        what: &'static str,
        /// Values it must hold.
        expected: usize,
        /// Values it holds.
        actual: usize,
    },
    /// A geometric or sensor input is NaN or infinite where a finite value is required.
    #[error("input `{what}` is not finite")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A concentration sample is negative or not finite.
    #[error("concentration sample {index} is {value}; concentrations must be finite and >= 0")]
    InvalidConcentration {
        /// Index of the sample.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// [`FrameStack::push`](crate::FrameStack::push) was called before
    /// [`FrameStack::reset`](crate::FrameStack::reset).
    #[error("frame stack used before `reset` gave it the episode's first frame")]
    StackNotReset,
}

/// Result type of this crate.
pub type Result<T> = std::result::Result<T, EncodeError>;

/// Shorthand for an [`EncodeError::InvalidConfig`].
pub(crate) fn invalid(
    field: &'static str,
    value: impl std::fmt::Display,
    reason: &'static str,
) -> EncodeError {
    EncodeError::InvalidConfig {
        field,
        value: value.to_string(),
        reason,
    }
}
