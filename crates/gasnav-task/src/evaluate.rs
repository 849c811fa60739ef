//! Evaluation: run a policy over a preset for E episodes x S seeds and compute SNR, CR, NT.
//!
//! Episode `e` of evaluation seed `s` is reset with
//! [`evaluation_seed(first_seed_index + s, e)`](crate::evaluation_seed), which never collides
//! with a training seed (see [`crate::seeds`]). Seeds run in parallel (rayon, one environment
//! and one policy per seed) or sequentially; the results are identical either way and sorted by
//! (seed, episode). With [`EvaluationConfig::audit_collisions`] every collision is also audited
//! ([`crate::collision_audit`]); with [`EvaluationConfig::audit_perception`], what the policy
//! saw of the moving obstacles ([`crate::perception_audit`]).

use crate::collision_audit::{CollisionRecord, EpisodeAuditor};
use crate::config::TaskConfig;
use crate::env::GasSearchEnv;
use crate::error::{Result, TaskError};
use crate::metrics::{EpisodeSummary, Metrics};
use crate::perception_audit::PerceptionAudit;
use crate::policy::{Policy, PolicyInput};
use crate::seeds::{Component, component_seed, evaluation_seed};
use gasnav_sac::Environment;
use rayon::prelude::*;

/// How many episodes and seeds an evaluation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvaluationConfig {
    /// Independent seeds; SNR/CR/NT are mean ± std over them (count).
    pub seeds: u32,
    /// Episodes per seed (count).
    pub episodes_per_seed: u32,
    /// Index of the first evaluation seed (shift it to draw fresh scenes).
    pub first_seed_index: u32,
    /// Run the seeds in parallel with rayon.
    pub parallel: bool,
    /// Audit every collision ([`crate::collision_audit`]; slower: it copies the world every
    /// step and searches action sequences at each collision).
    pub audit_collisions: bool,
    /// Compare the policy's tracked movers with the simulator's moving obstacles at every
    /// decision ([`crate::perception_audit`]).
    pub audit_perception: bool,
}

impl Default for EvaluationConfig {
    /// 5 seeds x 100 episodes.
    fn default() -> Self {
        Self {
            seeds: 5,
            episodes_per_seed: 100,
            first_seed_index: 0,
            parallel: true,
            audit_collisions: false,
            audit_perception: false,
        }
    }
}

/// The episodes of one (preset, method) evaluation and their metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// Every episode, sorted by (seed, episode).
    pub episodes: Vec<EpisodeSummary>,
    /// SNR, CR, NT over the seeds.
    pub metrics: Metrics,
    /// The audited collisions in episode order (empty unless
    /// [`EvaluationConfig::audit_collisions`]).
    pub collisions: Vec<CollisionRecord>,
    /// What the policy saw of the moving obstacles, over every seed (`None` unless
    /// [`EvaluationConfig::audit_perception`]).
    pub perception: Option<PerceptionAudit>,
}

/// Runs one episode from `seed` with `policy`, calling `observe` after the reset and after
/// every step, and returns its summary labelled with the given names and indices.
///
/// # Errors
/// Environment and policy errors.
pub fn run_episode(
    env: &mut GasSearchEnv,
    policy: &mut dyn Policy,
    seed: u64,
    labels: (&str, u32, u32),
    observe: &mut dyn FnMut(&GasSearchEnv),
) -> Result<EpisodeSummary> {
    run_episode_observed(env, policy, seed, labels, observe, &mut |_, _| {})
}

/// [`run_episode`], also calling `decided` after each of the policy's decisions and before its
/// step runs, with the environment as the policy saw it and the policy (e.g. for a
/// [`PerceptionAudit`](crate::PerceptionAudit)).
///
/// # Errors
/// Environment and policy errors.
pub fn run_episode_observed(
    env: &mut GasSearchEnv,
    policy: &mut dyn Policy,
    seed: u64,
    labels: (&str, u32, u32),
    observe: &mut dyn FnMut(&GasSearchEnv),
    decided: &mut dyn FnMut(&GasSearchEnv, &dyn Policy),
) -> Result<EpisodeSummary> {
    let (preset, seed_index, episode) = labels;
    env.reset(seed)?;
    policy.reset(component_seed(seed, Component::Policy));
    observe(env);
    loop {
        let action = policy.act(&PolicyInput::from_env(env)?)?;
        decided(env, &*policy);
        let outcome = env.step_action(action)?;
        observe(env);
        if outcome.done() {
            break;
        }
    }
    env.episode_summary(preset, policy.name(), seed_index, episode)
        .ok_or(TaskError::NotReset)
}

/// The episodes of one seed and, when audited, their collisions and what the policy saw.
type SeedRun = (
    Vec<EpisodeSummary>,
    Vec<CollisionRecord>,
    Option<PerceptionAudit>,
);

fn run_seed(
    config: &TaskConfig,
    policy: &mut dyn Policy,
    seed_index: u32,
    episodes: u32,
    evaluation: &EvaluationConfig,
) -> Result<SeedRun> {
    let mut env = GasSearchEnv::new(config.clone())?;
    let mut summaries = Vec::with_capacity(episodes as usize);
    let mut records = Vec::new();
    let mut auditor = EpisodeAuditor::new();
    let audit = evaluation.audit_collisions;
    let mut perception = evaluation.audit_perception.then(PerceptionAudit::new);
    for e in 0..episodes {
        let mut audit_error = None;
        let summary = run_episode_observed(
            &mut env,
            policy,
            evaluation_seed(seed_index, e),
            (&config.name, seed_index, e),
            &mut |env| {
                if audit
                    && audit_error.is_none()
                    && let Err(err) = auditor.observe(env)
                {
                    audit_error = Some(err);
                }
            },
            &mut |env, policy| {
                if let Some(p) = perception.as_mut() {
                    p.observe_decision(env, policy);
                }
            },
        )?;
        if let Some(err) = audit_error {
            return Err(err);
        }
        records.extend(auditor.take(&summary.preset, &summary.method, seed_index, e));
        summaries.push(summary);
    }
    Ok((summaries, records, perception))
}

/// Evaluates the policies made by `make_policy` (one per seed) on `config`.
///
/// `progress` is called with the number of finished seeds after each seed.
///
/// # Errors
/// [`TaskError::InvalidConfig`] for zero seeds or episodes; environment and policy errors.
pub fn evaluate<P, F>(
    config: &TaskConfig,
    make_policy: F,
    evaluation: &EvaluationConfig,
    progress: &(dyn Fn(u32) + Sync),
) -> Result<Evaluation>
where
    P: Policy,
    F: Fn() -> Result<P> + Sync,
{
    if evaluation.seeds == 0 || evaluation.episodes_per_seed == 0 {
        return Err(TaskError::InvalidConfig {
            field: "evaluation",
            reason: "needs at least one seed and one episode".into(),
        });
    }
    config.validate()?;
    let first = evaluation.first_seed_index;
    let seeds: Vec<u32> = (0..evaluation.seeds)
        .map(|s| first.saturating_add(s))
        .collect();
    let done = std::sync::atomic::AtomicU32::new(0);
    let one = |s: u32| -> Result<SeedRun> {
        let mut policy = make_policy()?;
        let r = run_seed(
            config,
            &mut policy,
            s,
            evaluation.episodes_per_seed,
            evaluation,
        );
        progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
        r
    };
    let per_seed: Vec<Result<SeedRun>> = if evaluation.parallel {
        seeds.par_iter().map(|&s| one(s)).collect()
    } else {
        seeds.iter().map(|&s| one(s)).collect()
    };
    let mut episodes = Vec::new();
    let mut collisions = Vec::new();
    let mut perception: Option<PerceptionAudit> = None;
    for r in per_seed {
        let (e, c, p) = r?;
        episodes.extend(e);
        collisions.extend(c);
        if let Some(p) = p {
            perception
                .get_or_insert_with(PerceptionAudit::new)
                .merge(&p);
        }
    }
    let metrics = Metrics::from_episodes(&episodes).ok_or_else(|| TaskError::InvalidConfig {
        field: "evaluation",
        reason: "no episodes ran".into(),
    })?;
    Ok(Evaluation {
        episodes,
        metrics,
        collisions,
        perception,
    })
}
