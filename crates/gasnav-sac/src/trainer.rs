//! The training loop, generic over [`Environment`], and policy evaluation.
//!
//! Per environment step: pick an action (uniformly at random during the
//! warm-up, else sampled from the actor), step, store the transition, and
//! every `update_every` steps after the warm-up run `gradient_steps` SAC
//! updates on uniformly sampled batches (update-to-data ratio =
//! `gradient_steps / update_every`). Episode `k` is reset with a seed derived
//! from `(seed, k)`, so a run is reproducible and resumable from a checkpoint.

use crate::config::SacConfig;
use crate::environment::Environment;
use crate::error::{Result, SacError, invalid};
use crate::policy::Policy;
use crate::replay::{Batch, FrameStack, ReplayBuffer};
use crate::sac::{ActionSelection, SacAgent, UpdateStats, select_action};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Training-loop settings; `Default` follows the paper where it says something.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainerConfig {
    /// The learner.
    pub sac: SacConfig,
    /// Replay frame slots (the paper: 3,000).
    pub replay_capacity: usize,
    /// Environment steps with uniformly random actions and no updates.
    pub warmup_steps: u64,
    /// Run updates every this many environment steps.
    pub update_every: u64,
    /// Updates per `update_every` steps.
    pub gradient_steps: u32,
    /// Master seed: network init, action sampling, replay sampling, episode seeds.
    pub seed: u64,
}

impl Default for TrainerConfig {
    fn default() -> Self {
        Self {
            sac: SacConfig::default(),
            replay_capacity: 3000,
            warmup_steps: 500,
            update_every: 1,
            gradient_steps: 1,
            seed: 0,
        }
    }
}

impl TrainerConfig {
    /// # Errors
    /// [`SacError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        self.sac.validate()?;
        if self.update_every == 0 {
            return Err(invalid("update_every", "must be >= 1"));
        }
        if self.replay_capacity < self.sac.batch_size {
            return Err(invalid("replay_capacity", "must be >= batch_size"));
        }
        Ok(())
    }
}

/// Summary of one finished training episode.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeStats {
    /// 0-based episode index.
    pub episode: u64,
    /// Seed the environment was reset with.
    pub seed: u64,
    /// Undiscounted sum of rewards.
    pub episode_return: f32,
    /// Steps taken.
    pub length: u32,
    /// Ended in a terminal state.
    pub terminated: bool,
    /// Cut short (step limit).
    pub truncated: bool,
    /// Environment steps so far, this episode included.
    pub env_steps: u64,
}

/// Hooks called by [`Trainer::run`]; every method defaults to doing nothing.
pub trait TrainCallback {
    /// After each finished episode.
    fn on_episode(&mut self, _stats: &EpisodeStats) {}
    /// After each SAC update (`updates` counts from 1).
    fn on_update(&mut self, _updates: u64, _stats: &UpdateStats) {}
    /// After each environment step of a `run` of `target` steps (`done` so far).
    fn on_progress(&mut self, _done: u64, _target: u64) {}
}

impl TrainCallback for () {}

/// Where the loop stands; saved in checkpoints.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct LoopState {
    pub(crate) env_steps: u64,
    pub(crate) episodes: u64,
    pub(crate) in_episode: bool,
    pub(crate) episode_seed: u64,
    pub(crate) episode_actions: Vec<u32>,
    pub(crate) episode_return: f32,
}

/// SplitMix64 of `seed` and the episode index: decorrelated episode seeds.
#[must_use]
pub fn episode_seed(seed: u64, episode: u64) -> u64 {
    let mut z = seed ^ episode.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn env_err<E: std::error::Error + Send + Sync + 'static>(e: E) -> SacError {
    SacError::Environment(Box::new(e))
}

/// Discrete SAC on an [`Environment`].
#[derive(Debug)]
pub struct Trainer<E: Environment> {
    pub(crate) config: TrainerConfig,
    pub(crate) env: E,
    pub(crate) agent: SacAgent,
    pub(crate) replay: ReplayBuffer,
    pub(crate) rng: ChaCha8Rng,
    pub(crate) state: LoopState,
    stack: FrameStack,
    batch: Batch,
}

impl<E: Environment> Trainer<E> {
    /// A fresh learner for `env`.
    ///
    /// # Errors
    /// Invalid config or a network that does not fit the environment's frames.
    pub fn new(config: TrainerConfig, env: E) -> Result<Self> {
        config.validate()?;
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let spec = env.spec();
        let agent = SacAgent::new(config.sac.clone(), spec, env.num_actions(), &mut rng)?;
        let replay = ReplayBuffer::new(spec, config.replay_capacity)?;
        Ok(Self::assemble(
            config,
            env,
            agent,
            replay,
            rng,
            LoopState::default(),
        ))
    }

    pub(crate) fn assemble(
        config: TrainerConfig,
        env: E,
        agent: SacAgent,
        replay: ReplayBuffer,
        rng: ChaCha8Rng,
        state: LoopState,
    ) -> Self {
        let spec = env.spec();
        Self {
            config,
            env,
            agent,
            replay,
            rng,
            state,
            stack: FrameStack::new(spec),
            batch: Batch::default(),
        }
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &TrainerConfig {
        &self.config
    }

    /// The learner.
    #[must_use]
    pub fn agent(&self) -> &SacAgent {
        &self.agent
    }

    /// The environment.
    #[must_use]
    pub fn env(&self) -> &E {
        &self.env
    }

    /// Mutable environment (e.g. to switch a curriculum phase between runs).
    pub fn env_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The replay buffer.
    #[must_use]
    pub fn replay(&self) -> &ReplayBuffer {
        &self.replay
    }

    /// Environment steps so far.
    #[must_use]
    pub fn env_steps(&self) -> u64 {
        self.state.env_steps
    }

    /// Finished episodes so far.
    #[must_use]
    pub fn episodes(&self) -> u64 {
        self.state.episodes
    }

    /// Re-creates the environment state of an interrupted episode by
    /// resetting with its seed and replaying its actions (the environment
    /// contract makes this exact).
    pub(crate) fn restore_episode(&mut self) -> Result<()> {
        if !self.state.in_episode {
            return Ok(());
        }
        self.env.reset(self.state.episode_seed).map_err(env_err)?;
        self.stack.reset(self.env.frame())?;
        for &a in &self.state.episode_actions {
            self.env.step(a as usize).map_err(env_err)?;
            self.stack.push(self.env.frame())?;
        }
        Ok(())
    }

    fn begin_episode(&mut self) -> Result<()> {
        let seed = episode_seed(self.config.seed, self.state.episodes);
        self.env.reset(seed).map_err(env_err)?;
        let frame = self.env.frame();
        self.replay.start_episode(frame)?;
        self.stack.reset(frame)?;
        self.state.in_episode = true;
        self.state.episode_seed = seed;
        self.state.episode_actions.clear();
        self.state.episode_return = 0.0;
        Ok(())
    }

    /// Runs `steps` environment steps (with their updates).
    ///
    /// # Errors
    /// Environment errors, non-finite losses, or a frame of the wrong size.
    pub fn run(&mut self, steps: u64, callback: &mut impl TrainCallback) -> Result<()> {
        let num_actions = self.env.num_actions();
        for done in 1..=steps {
            if !self.state.in_episode {
                self.begin_episode()?;
            }
            let action = if self.state.env_steps < self.config.warmup_steps {
                self.rng.random_range(0..num_actions)
            } else {
                let probs = self.agent.action_probs(self.stack.as_slice())?;
                select_action(probs, ActionSelection::Sample, &mut self.rng)
            };
            let out = self.env.step(action).map_err(env_err)?;
            let frame = self.env.frame();
            self.replay
                .push(action, out.reward, out.terminated, out.truncated, frame)?;
            self.stack.push(frame)?;
            self.state.env_steps += 1;
            self.state.episode_return += out.reward;
            self.state.episode_actions.push(action as u32);
            if out.done() {
                let stats = EpisodeStats {
                    episode: self.state.episodes,
                    seed: self.state.episode_seed,
                    episode_return: self.state.episode_return,
                    length: self.state.episode_actions.len() as u32,
                    terminated: out.terminated,
                    truncated: out.truncated,
                    env_steps: self.state.env_steps,
                };
                self.state.episodes += 1;
                self.state.in_episode = false;
                tracing::debug!(
                    episode = stats.episode,
                    ret = stats.episode_return,
                    "episode"
                );
                callback.on_episode(&stats);
            }
            if self.state.env_steps >= self.config.warmup_steps
                && self
                    .state
                    .env_steps
                    .is_multiple_of(self.config.update_every)
            {
                for _ in 0..self.config.gradient_steps {
                    self.replay.sample_into(
                        self.config.sac.batch_size,
                        &mut self.rng,
                        &mut self.batch,
                    )?;
                    let stats = self.agent.update(&self.batch)?;
                    callback.on_update(self.agent.updates(), &stats);
                }
            }
            callback.on_progress(done, steps);
        }
        Ok(())
    }
}

/// Results of [`evaluate`].
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct EvalStats {
    /// Return of each episode.
    pub returns: Vec<f32>,
    /// Length of each episode.
    pub lengths: Vec<u32>,
    /// Episodes that ended terminated (vs truncated or cut at `max_steps`).
    pub terminated: u32,
}

impl EvalStats {
    /// Mean return (0 for no episodes).
    #[must_use]
    pub fn mean_return(&self) -> f32 {
        if self.returns.is_empty() {
            0.0
        } else {
            self.returns.iter().sum::<f32>() / self.returns.len() as f32
        }
    }
}

/// Runs `episodes` episodes with `policy` (cached inference) and no learning.
/// Episode `k` is reset with [`episode_seed`]`(seed, k)`; `Sample` draws come
/// from a generator seeded with `seed`. Each episode stops after `max_steps`
/// at the latest.
///
/// # Errors
/// Environment errors or a frame of the wrong size.
pub fn evaluate<E: Environment>(
    env: &mut E,
    policy: &mut Policy,
    episodes: u64,
    seed: u64,
    mode: ActionSelection,
    max_steps: u32,
) -> Result<EvalStats> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut stats = EvalStats::default();
    for k in 0..episodes {
        env.reset(episode_seed(seed, k)).map_err(env_err)?;
        policy.reset(env.frame())?;
        let (mut ret, mut len, mut term) = (0.0f32, 0u32, false);
        while len < max_steps {
            let a = policy.choose(mode, &mut rng);
            let out = env.step(a).map_err(env_err)?;
            ret += out.reward;
            len += 1;
            if out.done() {
                term = out.terminated;
                break;
            }
            policy.observe(env.frame())?;
        }
        stats.returns.push(ret);
        stats.lengths.push(len);
        stats.terminated += u32::from(term);
    }
    Ok(stats)
}
