//! Errors of the reward.

/// Everything that can go wrong while configuring or evaluating the reward.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RewardError {
    /// A configuration field holds a value the reward cannot work with.
    #[error("invalid reward configuration: `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Name of the offending field.
        field: &'static str,
        /// The value it held.
        value: f64,
        /// Why it was rejected.
        reason: &'static str,
    },
    /// An input is NaN (or infinite where that makes no sense).
    #[error("reward input `{what}` is {value}; it must be finite{extra}")]
    InvalidInput {
        /// Which input.
        what: &'static str,
        /// Its value (one offending component for poses and points).
        value: f64,
        /// Extra condition, e.g. " or +inf".
        extra: &'static str,
    },
}

/// Result type of this crate.
pub type Result<T> = std::result::Result<T, RewardError>;
