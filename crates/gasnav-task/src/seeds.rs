//! The seed scheme: training and evaluation episodes never share a seed.
//!
//! Every episode of a [`GasSearchEnv`](crate::GasSearchEnv) is drawn from one `u64` passed to
//! `reset`. The scheme splits the `u64` space by its top bit:
//!
//! - **training** seeds have the top bit clear: `training_seed(run, episode)` =
//!   `(run << 40) | episode` with `run < 2^23` and `episode < 2^40`;
//! - **evaluation** seeds have the top bit set: `evaluation_seed(seed_index, episode)` =
//!   `2^63 | (seed_index << 32) | episode` with `seed_index < 2^31` and `episode < 2^32`.
//!
//! The two sets are disjoint by construction, so a policy is never evaluated on a scene it was
//! trained on. Inside one episode the seed is expanded into independent streams, one per
//! stochastic component (scene, expert, sensor noise, LiDAR noise, policy), with
//! [`component_rng`]: ChaCha8 keyed by the episode seed, one ChaCha stream per component.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Top bit of the `u64` seed: set for evaluation seeds, clear for training seeds.
pub const EVALUATION_SEED_BIT: u64 = 1 << 63;

/// Largest training run index accepted by [`training_seed`] (exclusive).
pub const MAX_TRAINING_RUNS: u64 = 1 << 23;

/// Largest training episode index accepted by [`training_seed`] (exclusive).
pub const MAX_TRAINING_EPISODES: u64 = 1 << 40;

/// The episode seed of training episode `episode` of training run `run`.
///
/// Returns `None` when `run >= 2^23` or `episode >= 2^40` (the seed would leave the
/// training half of the seed space).
#[must_use]
pub const fn training_seed(run: u64, episode: u64) -> Option<u64> {
    if run >= MAX_TRAINING_RUNS || episode >= MAX_TRAINING_EPISODES {
        return None;
    }
    Some((run << 40) | episode)
}

/// The episode seed of evaluation episode `episode` of independent evaluation seed `seed_index`.
///
/// `seed_index` selects one of the independent repetitions whose SNR/CR/NT are averaged into
/// mean ± std; `episode` selects the episode within it.
#[must_use]
pub const fn evaluation_seed(seed_index: u32, episode: u32) -> u64 {
    // `seed_index` is masked to 31 bits so the top bit stays the evaluation marker.
    EVALUATION_SEED_BIT | (((seed_index as u64) & 0x7fff_ffff) << 32) | episode as u64
}

/// `true` when `seed` lies in the evaluation half of the seed space.
#[must_use]
pub const fn is_evaluation_seed(seed: u64) -> bool {
    seed & EVALUATION_SEED_BIT != 0
}

/// Independent random streams derived from one episode seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Component {
    /// Scene generation (obstacles, start pose, source position).
    Scene,
    /// The expert's own randomness (GFOA's Cauchy draws, tumbles).
    Expert,
    /// The gas field's own randomness (filament plumes).
    Gas,
    /// LiDAR range noise.
    Lidar,
    /// A stochastic policy (random baseline, sampled SAC actions).
    Policy,
    /// Gas-sensor noise ([`SensorNoiseConfig`](crate::SensorNoiseConfig)).
    SensorNoise,
}

impl Component {
    const fn stream(self) -> u64 {
        match self {
            Self::Scene => 1,
            Self::Expert => 2,
            Self::Gas => 3,
            Self::Lidar => 4,
            Self::Policy => 5,
            Self::SensorNoise => 6,
        }
    }
}

/// A ChaCha8 generator for `component` of the episode drawn from `episode_seed`.
#[must_use]
pub fn component_rng(episode_seed: u64, component: Component) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(episode_seed);
    rng.set_stream(component.stream());
    rng
}

/// A `u64` seed for `component` (for leaf crates whose API takes a seed instead of an RNG).
#[must_use]
pub fn component_seed(episode_seed: u64, component: Component) -> u64 {
    use rand::RngCore;
    component_rng(episode_seed, component).next_u64()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngCore;

    #[test]
    fn training_and_evaluation_are_disjoint() {
        for run in [0, 1, 7, MAX_TRAINING_RUNS - 1] {
            for episode in [0, 1, 99, MAX_TRAINING_EPISODES - 1] {
                let s = training_seed(run, episode).unwrap();
                assert!(!is_evaluation_seed(s));
            }
        }
        for seed_index in [0, 1, 4, u32::MAX] {
            for episode in [0, 1, 99, u32::MAX] {
                assert!(is_evaluation_seed(evaluation_seed(seed_index, episode)));
            }
        }
        assert_eq!(training_seed(MAX_TRAINING_RUNS, 0), None);
        assert_eq!(training_seed(0, MAX_TRAINING_EPISODES), None);
    }

    #[test]
    fn evaluation_seeds_are_distinct() {
        let mut seen = std::collections::HashSet::new();
        for s in 0..5 {
            for e in 0..100 {
                assert!(seen.insert(evaluation_seed(s, e)));
            }
        }
    }

    #[test]
    fn components_draw_different_streams() {
        let a = component_rng(42, Component::Scene).next_u64();
        let b = component_rng(42, Component::Expert).next_u64();
        let c = component_rng(42, Component::Scene).next_u64();
        assert_ne!(a, b);
        assert_eq!(a, c);
    }
}
