//! The environment contract the trainer and the policies speak.
//!
//! An [`Environment`] is an episodic MDP with a discrete action set and an
//! observation made of *frames*: each frame is a `channels x height x width`
//! `f32` image in row-major (channel, row, column) order. Flat observations
//! are frames of shape `1 x 1 x n`. The environment hands out only its newest
//! frame; history (the paper's "current, previous and the one before") is
//! kept by the consumer — the replay buffer stores each frame once and
//! rebuilds sequences of [`ObservationSpec::history`] frames, repeating the
//! first frame of an episode where the history reaches before it.

/// Shape of one observation frame and how many consecutive frames a policy reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub struct ObservationSpec {
    /// Channels per frame (the paper: 2, the range image E and the guidance image K).
    pub channels: usize,
    /// Rows per frame (the paper: LiDAR channels L).
    pub height: usize,
    /// Columns per frame (the paper: azimuth bins M).
    pub width: usize,
    /// Consecutive frames a policy reads per decision (the paper: 3).
    pub history: usize,
}

impl ObservationSpec {
    /// Number of `f32` values in one frame.
    #[must_use]
    pub const fn frame_len(&self) -> usize {
        self.channels * self.height * self.width
    }

    /// Number of `f32` values in one full observation (`history` frames).
    #[must_use]
    pub const fn observation_len(&self) -> usize {
        self.frame_len() * self.history
    }
}

/// What one [`Environment::step`] returned besides the new frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOutcome {
    /// Reward for the transition just taken.
    pub reward: f32,
    /// The episode reached a terminal state of the MDP (success, collision):
    /// the value of the next state is zero and is not bootstrapped.
    pub terminated: bool,
    /// The episode was cut short for a reason outside the MDP (step limit):
    /// the next state's value is still bootstrapped.
    pub truncated: bool,
}

impl StepOutcome {
    /// `true` when the episode is over for either reason.
    #[must_use]
    pub const fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// An episodic environment with discrete actions and image-sequence observations.
///
/// Contract (Gymnasium-style): call [`reset`](Environment::reset) before the
/// first [`step`](Environment::step) and after every step whose outcome is
/// [`done`](StepOutcome::done); stepping otherwise is an error of the
/// implementation's own type. [`frame`](Environment::frame) returns the frame
/// observed after the latest `reset` or `step` and always has
/// [`ObservationSpec::frame_len`] values. The same `seed` passed to `reset`
/// must give a bitwise-identical episode for the same actions.
pub trait Environment {
    /// Error type of this environment.
    type Error: std::error::Error + Send + Sync + 'static;

    /// Shape of the frames this environment produces; constant over its life.
    fn spec(&self) -> ObservationSpec;

    /// Number of discrete actions; actions are `0..num_actions()`.
    fn num_actions(&self) -> usize;

    /// Starts a new episode drawn from `seed`.
    ///
    /// # Errors
    /// Implementation-defined, e.g. a scene that cannot be generated.
    fn reset(&mut self, seed: u64) -> Result<(), Self::Error>;

    /// Applies `action` and advances one control period.
    ///
    /// # Errors
    /// Implementation-defined; at least: an action out of range, a step
    /// before `reset`, or a step after the episode ended.
    fn step(&mut self, action: usize) -> Result<StepOutcome, Self::Error>;

    /// The newest frame (`spec().frame_len()` values).
    fn frame(&self) -> &[f32];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_lengths() {
        let spec = ObservationSpec {
            channels: 2,
            height: 16,
            width: 180,
            history: 3,
        };
        assert_eq!(spec.frame_len(), 5760);
        assert_eq!(spec.observation_len(), 17280);
    }

    #[test]
    fn done_means_either_flag() {
        let base = StepOutcome {
            reward: 0.0,
            terminated: false,
            truncated: false,
        };
        assert!(!base.done());
        assert!(
            StepOutcome {
                terminated: true,
                ..base
            }
            .done()
        );
        assert!(
            StepOutcome {
                truncated: true,
                ..base
            }
            .done()
        );
    }
}
