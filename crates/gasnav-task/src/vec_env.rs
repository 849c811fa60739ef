//! [`VecEnv`]: K environments stepped together, seeded per environment.
//!
//! Environment `i` of a vector built with run index `run` draws its episodes from
//! [`training_seed(run + i, episode)`](crate::training_seed), `episode` counting its own
//! resets, and is reset automatically when its episode ends (the outcome returned for that step
//! still carries `terminated`/`truncated`; `frame(i)` is then the first frame of the next
//! episode). Stepping is sequential or parallel (rayon); both give identical results.

use crate::config::TaskConfig;
use crate::env::{GasSearchEnv, SeedRole};
use crate::error::{Result, TaskError};
use crate::seeds::training_seed;
use gasnav_sac::{Environment, StepOutcome};
use rayon::prelude::*;

struct Slot {
    env: GasSearchEnv,
    run: u64,
    episode: u64,
}

impl Slot {
    fn reset_next(&mut self) -> Result<()> {
        let seed =
            training_seed(self.run, self.episode).ok_or_else(|| TaskError::InvalidConfig {
                field: "vec_env.run",
                reason: format!(
                    "run {} / episode {} leave the training seed range",
                    self.run, self.episode
                ),
            })?;
        self.episode += 1;
        self.env.reset(seed)
    }

    fn step(&mut self, action: usize) -> Result<StepOutcome> {
        let outcome = self.env.step(action)?;
        if outcome.done() {
            self.reset_next()?;
        }
        Ok(outcome)
    }
}

/// K [`GasSearchEnv`]s with automatic reset.
pub struct VecEnv {
    slots: Vec<Slot>,
    parallel: bool,
}

impl std::fmt::Debug for VecEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VecEnv")
            .field("len", &self.slots.len())
            .field("parallel", &self.parallel)
            .finish_non_exhaustive()
    }
}

impl VecEnv {
    /// `count` environments of `config`, seeded from training runs `run..run + count`, all
    /// reset to their first episode.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] for `count == 0`; environment construction and reset errors.
    pub fn new(config: &TaskConfig, count: usize, run: u64, parallel: bool) -> Result<Self> {
        if count == 0 {
            return Err(TaskError::InvalidConfig {
                field: "vec_env.count",
                reason: "must be at least 1".into(),
            });
        }
        let mut slots = Vec::with_capacity(count);
        for i in 0..count as u64 {
            let mut env = GasSearchEnv::new(config.clone())?;
            env.set_seed_role(SeedRole::Training);
            let mut slot = Slot {
                env,
                run: run + i,
                episode: 0,
            };
            slot.reset_next()?;
            slots.push(slot);
        }
        Ok(Self { slots, parallel })
    }

    /// Number of environments.
    #[must_use]
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Always `false` (a vector holds at least one environment).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Environment `i`.
    #[must_use]
    pub fn env(&self, i: usize) -> Option<&GasSearchEnv> {
        self.slots.get(i).map(|s| &s.env)
    }

    /// The newest frame of environment `i`.
    #[must_use]
    pub fn frame(&self, i: usize) -> Option<&[f32]> {
        self.slots.get(i).map(|s| s.env.frame())
    }

    /// Steps environment `i` with `actions[i]`, writing `outcomes[i]`.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] when the slices are not `len()` long; the first
    /// environment error.
    pub fn step(&mut self, actions: &[usize], outcomes: &mut [StepOutcome]) -> Result<()> {
        if actions.len() != self.slots.len() || outcomes.len() != self.slots.len() {
            return Err(TaskError::InvalidConfig {
                field: "vec_env.step",
                reason: format!(
                    "{} environments, {} actions, {} outcome slots",
                    self.slots.len(),
                    actions.len(),
                    outcomes.len()
                ),
            });
        }
        let work = self.slots.iter_mut().zip(actions).zip(outcomes.iter_mut());
        if self.parallel {
            let items: Vec<_> = work.collect();
            items
                .into_par_iter()
                .try_for_each(|((slot, &a), out)| slot.step(a).map(|o| *out = o))
        } else {
            for ((slot, &a), out) in work {
                *out = slot.step(a)?;
            }
            Ok(())
        }
    }
}
