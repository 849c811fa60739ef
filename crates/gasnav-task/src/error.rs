//! The error type of gasnav-task.

use std::path::PathBuf;

/// Everything that can go wrong while configuring, stepping or evaluating the task.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TaskError {
    /// A configuration field is out of range or inconsistent.
    #[error("invalid task config field `{field}`: {reason}")]
    InvalidConfig {
        /// Dotted path of the field (e.g. `episode.max_steps`).
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// No preset has this name.
    #[error("unknown preset `{name}`; known presets: {known}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// Comma-separated list of the known names.
        known: String,
    },
    /// A TOML configuration could not be parsed.
    #[error("cannot parse task config TOML: {0}")]
    ParseToml(#[from] toml::de::Error),
    /// A configuration could not be written as TOML.
    #[error("cannot serialise task config to TOML: {0}")]
    WriteToml(#[from] toml::ser::Error),
    /// `step` was called before the first `reset`.
    #[error("step called before reset")]
    NotReset,
    /// `step` was called after the episode ended (terminated or truncated) without a `reset`.
    #[error("step called after the episode ended at step {steps}; call reset first")]
    EpisodeOver {
        /// Steps the finished episode took.
        steps: u32,
    },
    /// An action index outside `0..num_actions`.
    #[error("action {action} out of range 0..{num_actions}")]
    InvalidAction {
        /// The index given.
        action: usize,
        /// Number of actions.
        num_actions: usize,
    },
    /// A policy could not produce an action.
    #[error("policy `{policy}` failed: {reason}")]
    Policy {
        /// Policy name.
        policy: String,
        /// Why.
        reason: String,
    },
    /// The simulator rejected a request (scene generation, robot model, LiDAR).
    #[error("simulator: {0}")]
    Sim(#[from] gasnav_sim::SimError),
    /// The plume model or sensors rejected a request.
    #[error("plume: {0}")]
    Plume(#[from] gasnav_plume::PlumeError),
    /// The expert could not propose a goal.
    #[error("expert: {0}")]
    Expert(#[from] gasnav_expert::ExpertError),
    /// The encoders rejected their input.
    #[error("encode: {0}")]
    Encode(#[from] gasnav_encode::EncodeError),
    /// The reward rejected its input.
    #[error("reward: {0}")]
    Reward(#[from] gasnav_reward::RewardError),
    /// gasnav-sac failed (loading a checkpoint, running the actor).
    #[error("sac: {0}")]
    Sac(#[from] gasnav_sac::SacError),
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Result with [`TaskError`].
pub type Result<T> = std::result::Result<T, TaskError>;
