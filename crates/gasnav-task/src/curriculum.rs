//! A training schedule of phases as one [`Environment`] for gasnav-sac's `Trainer`.
//!
//! The paper trains in two phases (Sec. V-B): oracle guidance, then GFOA guidance, on the same
//! scene. [`CurriculumEnv`] runs any list of [`CurriculumPhase`]s, each a [`TaskConfig`] for a
//! number of episodes, optionally with a second task interleaved every `every` episodes
//! ([`PhaseMix`]; not in the paper), and optionally with the safety shield in the loop
//! ([`TrainingShield`]; not in the paper): executing its replacement actions, or only charging
//! the agent for the actions it would replace.
//!
//! **Seeds.** The trainer resets episode `k` with `gasnav_sac::episode_seed(trainer_seed, k)`;
//! the env maps that seed back to `k` (a precomputed table: the map is injective), picks the
//! phase of `k` and its env, and resets that env with [`training_seed`]`(run, k)`. Because the
//! episode is a function of the seed alone, a resumed trainer rebuilds an interrupted episode
//! in the right phase, bit for bit.
//!
//! ```
//! use gasnav_expert::ExpertConfig;
//! use gasnav_sac::{Environment, episode_seed};
//! use gasnav_task::{CurriculumEnv, CurriculumPhase, Preset, TableMode};
//!
//! let task = Preset::by_name("sr-4x4-10")?.config(TableMode::GasSearch);
//! let phases = [
//!     CurriculumPhase::new("oracle", task.clone().with_expert(ExpertConfig::Oracle), 2),
//!     CurriculumPhase::new("gfoa", task, 1),
//! ];
//! let mut env = CurriculumEnv::new(&phases, 7, 0, None)?;
//! assert_eq!(env.total_episodes(), 3);
//! env.reset(episode_seed(7, 2))?; // the third episode: phase 1, GFOA
//! assert_eq!(env.phase(), 1);
//! # Ok::<(), gasnav_task::TaskError>(())
//! ```

use std::collections::HashMap;

use gasnav_sac::{Environment, ObservationSpec, StepOutcome, episode_seed};
use gasnav_sim::Action;

use crate::TaskConfig;
use crate::env::{GasSearchEnv, SeedRole};
use crate::error::{Result, TaskError};
use crate::metrics::EpisodeOutcome;
use crate::policy::PolicyInput;
use crate::seeds::training_seed;
use crate::shield::FootprintGuard;

/// One phase of a training schedule: its name, task and episode count.
#[derive(Debug, Clone)]
pub struct CurriculumPhase {
    /// The phase's name, as reported in metrics (e.g. `oracle`, `gfoa`).
    pub name: String,
    /// The task its episodes run.
    pub task: TaskConfig,
    /// How many episodes it lasts (count).
    pub episodes: u64,
    /// A second task interleaved into the phase.
    pub mix: Option<PhaseMix>,
}

impl CurriculumPhase {
    /// A phase of `episodes` episodes of `task`, without a mix.
    #[must_use]
    pub fn new(name: impl Into<String>, task: TaskConfig, episodes: u64) -> Self {
        Self {
            name: name.into(),
            task,
            episodes,
            mix: None,
        }
    }
}

/// A task interleaved into a phase: episode `j` of the phase (counted from the phase's first)
/// runs `task` when `j % every == 0`.
#[derive(Debug, Clone)]
pub struct PhaseMix {
    /// The interleaved task.
    pub task: TaskConfig,
    /// Its period (episodes, at least 1).
    pub every: u64,
}

/// The safety shield in the training loop: the guard and the reward charged per action it
/// replaces (or, without `veto`, would replace).
#[derive(Debug, Clone)]
pub struct TrainingShield {
    /// The shield (gasnav-task's [`FootprintGuard`]), reset with every episode.
    pub guard: FootprintGuard,
    /// Subtracted from the step's reward when the shield replaces (would replace) the action.
    pub penalty: f32,
    /// Execute the shield's action; `false` executes the agent's own and only charges.
    pub veto: bool,
}

/// How a training episode ended, as [`CurriculumEnv::take_finished`] reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FinishedEpisode {
    /// The episode's index in the schedule (from 0).
    pub episode: u64,
    /// The index of its phase.
    pub phase: usize,
    /// Its outcome (`None` if the env ended it without one).
    pub outcome: Option<EpisodeOutcome>,
    /// Actions the shield replaced in it (without a veto: would have replaced; count).
    pub interventions: u32,
}

/// The trainer's environment: one [`GasSearchEnv`] per phase (two for a phase with a
/// [`PhaseMix`]), chosen by the episode index (module docs).
pub struct CurriculumEnv {
    envs: Vec<GasSearchEnv>,
    /// Per phase: its env, and its mixed-in env with the mix period.
    slots: Vec<(usize, Option<(usize, u64)>)>,
    /// Exclusive end episode index of each phase.
    ends: Vec<u64>,
    index_of_seed: HashMap<u64, u64>,
    run: u64,
    /// Index of the env of the current episode in `envs`.
    active: usize,
    /// Phase of the current episode.
    phase: usize,
    episode: u64,
    finished: Vec<FinishedEpisode>,
    shield: Option<TrainingShield>,
    interventions: u32,
}

impl std::fmt::Debug for CurriculumEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CurriculumEnv")
            .field("ends", &self.ends)
            .field("run", &self.run)
            .field("phase", &self.phase)
            .field("episode", &self.episode)
            .finish_non_exhaustive()
    }
}

impl CurriculumEnv {
    /// Builds the envs of `phases` for a trainer seeded `trainer_seed`, on the training
    /// episodes of `run`.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] (`phases`) if there are none, a mix has period 0, or the
    /// phases' tasks produce frames of different shapes; any error of [`GasSearchEnv::new`].
    pub fn new(
        phases: &[CurriculumPhase],
        trainer_seed: u64,
        run: u64,
        shield: Option<TrainingShield>,
    ) -> Result<Self> {
        let invalid = |reason: &str| TaskError::InvalidConfig {
            field: "phases",
            reason: reason.to_owned(),
        };
        if phases.is_empty() {
            return Err(invalid("a curriculum needs at least one phase"));
        }
        if phases
            .iter()
            .any(|p| p.mix.as_ref().is_some_and(|m| m.every == 0))
        {
            return Err(invalid("a phase mix's period `every` must be at least 1"));
        }
        let mut envs = Vec::new();
        let mut add = |task: &TaskConfig| -> Result<usize> {
            let mut env = GasSearchEnv::new(task.clone())?;
            env.set_seed_role(SeedRole::Training);
            envs.push(env);
            Ok(envs.len() - 1)
        };
        let mut slots = Vec::new();
        let mut ends = Vec::new();
        let mut end = 0;
        for p in phases {
            let main = add(&p.task)?;
            let mix = match &p.mix {
                Some(m) => Some((add(&m.task)?, m.every)),
                None => None,
            };
            slots.push((main, mix));
            end += p.episodes;
            ends.push(end);
        }
        let spec = envs[0].spec();
        if envs.iter().any(|e| e.spec() != spec) {
            return Err(invalid(
                "the phases' tasks produce frames of different shapes",
            ));
        }
        let index_of_seed = (0..end)
            .map(|k| (episode_seed(trainer_seed, k), k))
            .collect();
        Ok(Self {
            envs,
            slots,
            ends,
            index_of_seed,
            run,
            active: 0,
            phase: 0,
            episode: 0,
            finished: Vec::new(),
            shield,
            interventions: 0,
        })
    }

    /// The phase that runs `episode` (the last phase past the schedule's end).
    #[must_use]
    pub fn phase_of(&self, episode: u64) -> usize {
        self.ends
            .iter()
            .position(|&e| episode < e)
            .unwrap_or(self.ends.len().saturating_sub(1))
    }

    /// The phase of the current episode.
    #[must_use]
    pub fn phase(&self) -> usize {
        self.phase
    }

    /// The schedule's length (episodes over all phases).
    #[must_use]
    pub fn total_episodes(&self) -> u64 {
        self.ends.last().copied().unwrap_or(0)
    }

    /// The env of the current episode.
    #[must_use]
    pub fn active_env(&self) -> &GasSearchEnv {
        &self.envs[self.active]
    }

    /// The episodes that ended since the last call, oldest first.
    pub fn take_finished(&mut self) -> Vec<FinishedEpisode> {
        std::mem::take(&mut self.finished)
    }

    /// Index in `envs` of the env that runs `episode` of `phase`.
    fn env_of(&self, phase: usize, episode: u64) -> usize {
        let start = phase
            .checked_sub(1)
            .and_then(|p| self.ends.get(p))
            .copied()
            .unwrap_or(0);
        match self.slots.get(phase) {
            Some(&(_, Some((mix, every)))) if (episode.saturating_sub(start)) % every == 0 => mix,
            Some(&(main, _)) => main,
            None => 0,
        }
    }
}

impl Environment for CurriculumEnv {
    type Error = TaskError;

    fn spec(&self) -> ObservationSpec {
        self.envs[0].spec()
    }

    fn num_actions(&self) -> usize {
        self.envs[0].num_actions()
    }

    fn reset(&mut self, seed: u64) -> Result<()> {
        // Past the schedule: continue in the last phase with the seed masked into the
        // training half.
        let (k, s) = match self.index_of_seed.get(&seed) {
            Some(&k) => (k, training_seed(self.run, k).unwrap_or(seed)),
            None => (self.total_episodes(), seed),
        };
        self.episode = k;
        self.phase = self.phase_of(k);
        self.active = self.env_of(self.phase, k);
        self.interventions = 0;
        if let Some(shield) = &mut self.shield {
            shield.guard.reset();
        }
        self.envs[self.active].reset(s)
    }

    fn step(&mut self, action: usize) -> Result<StepOutcome> {
        let env = &self.envs[self.active];
        // The executed action by value: the shield may back away (`Action::Reverse`), which has
        // no agent index.
        let (executed, charge) = match (&mut self.shield, Action::from_index(action)) {
            (Some(shield), Some(wanted)) => {
                let input = PolicyInput::from_env(env)?;
                let (executed, replaced) = if shield.veto {
                    let safe = shield.guard.safe_action(&input, wanted);
                    (safe, safe != wanted)
                } else {
                    (wanted, !shield.guard.passes(&input, wanted))
                };
                (Some(executed), if replaced { shield.penalty } else { 0.0 })
            }
            _ => (None, 0.0),
        };
        if charge > 0.0 {
            self.interventions += 1;
        }
        let env = &mut self.envs[self.active];
        let mut out = match executed {
            Some(safe) => env.step_action(safe)?,
            None => env.step(action)?,
        };
        out.reward -= charge;
        if out.done() {
            self.finished.push(FinishedEpisode {
                episode: self.episode,
                phase: self.phase,
                outcome: env.info().outcome,
                interventions: self.interventions,
            });
        }
        Ok(out)
    }

    fn frame(&self) -> &[f32] {
        self.envs[self.active].frame()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GuidanceMode, Preset, ShieldConfig, TableMode};
    use gasnav_expert::ExpertConfig;

    fn task() -> TaskConfig {
        let mut t = Preset::by_name("sr-4x4-10")
            .unwrap()
            .config(TableMode::GasSearch);
        t.lidar.columns = 90;
        t
    }

    #[test]
    fn episodes_run_in_their_phase_and_mix_with_the_training_seeds() {
        let mut mixed = CurriculumPhase::new("gfoa", task(), 4);
        let mut dynamic = Preset::by_name("sd-4x4-10")
            .unwrap()
            .config(TableMode::GasSearch);
        dynamic.lidar.columns = 90;
        mixed.mix = Some(PhaseMix {
            task: dynamic,
            every: 2,
        });
        let phases = [
            CurriculumPhase::new("oracle", task().with_expert(ExpertConfig::Oracle), 2),
            mixed,
        ];
        let mut env = CurriculumEnv::new(&phases, 11, 3, None).unwrap();
        assert_eq!(env.total_episodes(), 6);
        assert_eq!(
            (0..7).map(|k| env.phase_of(k)).collect::<Vec<_>>(),
            [0, 0, 1, 1, 1, 1, 1]
        );
        // Episodes 2 and 4 are the phase's 0th and 2nd: the mix (S_d's movers).
        for (k, phase, moving) in [(0, 0, false), (2, 1, true), (3, 1, false), (4, 1, true)] {
            env.reset(episode_seed(11, k)).unwrap();
            assert_eq!(env.phase(), phase, "episode {k}");
            let world = env.active_env().world().unwrap();
            let movers = world.obstacles().iter().any(|o| o.is_moving());
            assert_eq!(movers, moving, "episode {k}");
            // The episode is the plain env's on `training_seed(run, k)`, bit for bit.
            let t = if moving {
                phases[1].mix.as_ref().unwrap().task.clone()
            } else {
                phases[phase].task.clone()
            };
            let mut plain = GasSearchEnv::new(t).unwrap();
            plain.set_seed_role(SeedRole::Training);
            plain.reset(training_seed(3, k).unwrap()).unwrap();
            assert_eq!(plain.frame(), env.frame(), "episode {k}");
        }
    }

    #[test]
    fn finished_episodes_are_reported_once_with_their_charge() {
        let mut t = task();
        t.episode.max_steps = 30;
        let guard = FootprintGuard::new(&t.vfh)
            .unwrap()
            .with_shield(ShieldConfig::default())
            .unwrap();
        let shield = TrainingShield {
            guard,
            penalty: 0.5,
            veto: false,
        };
        let phases = [CurriculumPhase::new("gfoa", t, 3)];
        let mut charged = CurriculumEnv::new(&phases, 5, 0, Some(shield)).unwrap();
        let mut plain = CurriculumEnv::new(&phases, 5, 0, None).unwrap();
        let mut all = 0;
        for k in 0..3 {
            charged.reset(episode_seed(5, k)).unwrap();
            plain.reset(episode_seed(5, k)).unwrap();
            let mut charge = 0.0f64;
            loop {
                // Always forward: without a veto both envs execute it, so the episodes are the
                // same and the rewards differ by the charges alone.
                let (a, b) = (charged.step(0).unwrap(), plain.step(0).unwrap());
                assert_eq!(a.done(), b.done());
                charge += f64::from(b.reward - a.reward);
                if a.done() {
                    break;
                }
            }
            let finished = charged.take_finished();
            assert_eq!(finished.len(), 1);
            let f = finished[0];
            assert_eq!((f.episode, f.phase), (k, 0));
            assert!(f.outcome.is_some());
            assert!(
                (charge - 0.5 * f64::from(f.interventions)).abs() < 1e-4,
                "{charge}"
            );
            assert_eq!(plain.take_finished()[0].interventions, 0);
            assert!(charged.take_finished().is_empty());
            all += f.interventions;
        }
        // Driving straight on for 30 steps in 10 boxes, the shield objects somewhere.
        assert!(all > 0);
    }

    #[test]
    fn bad_schedules_are_typed_errors() {
        let none = CurriculumEnv::new(&[], 0, 0, None);
        assert!(matches!(
            none,
            Err(TaskError::InvalidConfig {
                field: "phases",
                ..
            })
        ));
        let mut zero = CurriculumPhase::new("gfoa", task(), 2);
        zero.mix = Some(PhaseMix {
            task: task(),
            every: 0,
        });
        assert!(matches!(
            CurriculumEnv::new(&[zero], 0, 0, None),
            Err(TaskError::InvalidConfig {
                field: "phases",
                ..
            })
        ));
        // Expert and raw guidance has a third channel.
        let shapes = [
            CurriculumPhase::new("a", task(), 1),
            CurriculumPhase::new("b", task().with_mode(GuidanceMode::ExpertAndRaw), 1),
        ];
        assert!(matches!(
            CurriculumEnv::new(&shapes, 0, 0, None),
            Err(TaskError::InvalidConfig {
                field: "phases",
                ..
            })
        ));
    }
}
