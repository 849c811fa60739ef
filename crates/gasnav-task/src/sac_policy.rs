//! A trained gasnav-sac actor as a [`Policy`].
//!
//! The actor reads the newest frame each decision; [`gasnav_sac::Policy`] caches the per-frame
//! CNN features of the last `history` frames (the first frame of an episode fills the whole
//! history, as the replay buffer does) and recomputes the short LSTM over them.

use crate::error::{Result, TaskError};
use crate::policy::{Policy, PolicyInput, first_then_index_order};
use gasnav_sac::{ActionSelection, Network, NetworkConfig, ObservationSpec};
use gasnav_sim::Action;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// A gasnav-sac actor network driving the robot.
#[derive(Debug, Clone)]
pub struct SacPolicy {
    name: String,
    policy: gasnav_sac::Policy,
    selection: ActionSelection,
    rng: ChaCha8Rng,
}

impl SacPolicy {
    /// Wraps an actor network; `selection` picks the argmax (evaluation) or samples.
    #[must_use]
    pub fn new(name: &str, actor: Network, selection: ActionSelection) -> Self {
        Self {
            name: name.to_owned(),
            policy: gasnav_sac::Policy::new(actor),
            selection,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// Loads the actor of a gasnav-sac checkpoint (`config` = the architecture it was trained
    /// with, `spec` = the task's frame shape).
    ///
    /// # Errors
    /// [`TaskError::Sac`] naming the missing or mismatched tensor.
    pub fn load(
        name: &str,
        path: &Path,
        config: &NetworkConfig,
        spec: ObservationSpec,
        selection: ActionSelection,
    ) -> Result<Self> {
        let actor = gasnav_sac::load_actor(path, config, spec, Action::COUNT)?;
        Ok(Self::new(name, actor, selection))
    }
}

/// Index of the largest probability (lowest index on ties), or an inverse-CDF draw.
fn choose(probs: &[f32], selection: ActionSelection, rng: &mut ChaCha8Rng) -> usize {
    match selection {
        ActionSelection::Greedy => {
            let mut best = 0;
            let mut best_p = f32::NEG_INFINITY;
            for (i, &p) in probs.iter().enumerate() {
                if p > best_p {
                    best = i;
                    best_p = p;
                }
            }
            best
        }
        ActionSelection::Sample => {
            let u: f32 = rng.random();
            let mut acc = 0.0;
            for (i, &p) in probs.iter().enumerate() {
                acc += p;
                if u < acc {
                    return i;
                }
            }
            probs.len().saturating_sub(1)
        }
    }
}

/// `first`, then the other actions by falling `probs` (lower index first on ties; the sort is
/// stable and total, so NaN cannot panic it, and it sorts in place: no allocation per decision).
fn by_probability_after(first: Action, probs: &[f32]) -> [Action; Action::COUNT] {
    let p = |a: Action| probs.get(a.index()).copied().unwrap_or(f32::NEG_INFINITY);
    let mut ranked = first_then_index_order(first);
    if let Some(rest) = ranked.get_mut(1..) {
        rest.sort_by(|&a, &b| p(b).total_cmp(&p(a)));
    }
    ranked
}

impl Policy for SacPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        Ok(self.rank(input)?[0])
    }

    /// The chosen action (argmax or draw, as [`Policy::act`]), then the others by falling
    /// probability (lower index first on ties).
    fn rank(&mut self, input: &PolicyInput<'_>) -> Result<[Action; Action::COUNT]> {
        let probs = if input.info.step == 0 {
            self.policy.reset(input.frame)?
        } else {
            self.policy.observe(input.frame)?
        };
        let i = choose(probs, self.selection, &mut self.rng);
        let first = Action::from_index(i).ok_or_else(|| TaskError::Policy {
            policy: self.name.clone(),
            reason: format!("actor has {} outputs, chose {i}", probs.len()),
        })?;
        Ok(by_probability_after(first, probs))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn greedy_picks_the_first_maximum() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert_eq!(
            choose(&[0.1, 0.4, 0.4, 0.1], ActionSelection::Greedy, &mut rng),
            1
        );
    }

    #[test]
    fn ranking_follows_the_probabilities_after_the_choice() {
        use Action::{Forward, Stop, TurnLeft, TurnRight};
        let probs = [0.1, 0.4, 0.4, 0.1];
        assert_eq!(
            by_probability_after(TurnLeft, &probs),
            [TurnLeft, TurnRight, Forward, Stop]
        );
        // A sampled action that is not the likeliest comes first all the same.
        assert_eq!(
            by_probability_after(Stop, &probs),
            [Stop, TurnLeft, TurnRight, Forward]
        );
        assert_eq!(
            by_probability_after(Forward, &[0.0, f32::NAN, 0.2, 0.3]),
            [Forward, TurnLeft, Stop, TurnRight]
        );
    }

    #[test]
    fn sampling_follows_the_distribution() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let probs = [0.7, 0.1, 0.2, 0.0];
        let mut counts = [0usize; 4];
        for _ in 0..10_000 {
            counts[choose(&probs, ActionSelection::Sample, &mut rng)] += 1;
        }
        assert_eq!(counts[3], 0);
        assert!(
            (counts[0] as f64 / 10_000.0 - 0.7).abs() < 0.02,
            "{counts:?}"
        );
    }
}
