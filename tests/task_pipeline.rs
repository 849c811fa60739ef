//! Cross-crate tests: gasnav-sac trains on gasnav-task's environment; a trained actor drives
//! the evaluation; the evaluation is reproducible and parallel == sequential.
#![allow(clippy::unwrap_used, reason = "test helpers")]

use gasnav::sac::{ActionSelection, Environment, NetworkConfig, SacConfig, Trainer, TrainerConfig};
use gasnav::task::{
    EpisodeOutcome, EvaluationConfig, GasSearchEnv, SacPolicy, SeedRole, TraditionPolicy, evaluate,
    is_evaluation_seed, preset_config,
};

fn small_config() -> gasnav::task::TaskConfig {
    let mut config = preset_config("sr-4x4-10").unwrap();
    config.episode.max_steps = 30;
    config.lidar.columns = 360;
    config.image.range.columns = 36;
    config
}

#[test]
fn sac_trains_on_the_task_and_its_actor_evaluates() {
    let config = small_config();
    let mut env = GasSearchEnv::new(config.clone()).unwrap();
    env.set_seed_role(SeedRole::Training);
    let spec = env.spec();
    let trainer_config = TrainerConfig {
        sac: SacConfig {
            network: NetworkConfig::flat(8, vec![16]),
            batch_size: 8,
            ..SacConfig::default()
        },
        replay_capacity: 200,
        warmup_steps: 40,
        seed: 3,
        ..TrainerConfig::default()
    };
    let mut trainer = Trainer::new(trainer_config.clone(), env).unwrap();
    trainer.run(80, &mut ()).unwrap();
    assert_eq!(trainer.env_steps(), 80);
    assert!(
        trainer.episodes() >= 2,
        "30-step episodes: at least 2 in 80 steps"
    );
    // The trainer's episodes are training seeds, whatever its own seed scheme draws.
    assert!(!is_evaluation_seed(trainer.env().info().episode_seed));
    let actor = trainer.agent().actor().clone();
    assert_eq!(actor.spec(), spec);
    let run = EvaluationConfig {
        seeds: 1,
        episodes_per_seed: 2,
        parallel: false,
        ..EvaluationConfig::default()
    };
    let result = evaluate(
        &config,
        || {
            Ok(SacPolicy::new(
                "sac-tiny",
                actor.clone(),
                ActionSelection::Greedy,
            ))
        },
        &run,
        &|_| {},
    )
    .unwrap();
    assert_eq!(result.episodes.len(), 2);
    assert!(
        result
            .episodes
            .iter()
            .all(|e| e.method == "sac-tiny" && e.steps <= 30)
    );
}

#[test]
fn evaluation_is_reproducible_and_parallel_equals_sequential() {
    let config = small_config();
    let make = || TraditionPolicy::new(config.vfh.clone());
    let mut run = EvaluationConfig {
        seeds: 2,
        episodes_per_seed: 3,
        first_seed_index: 10,
        parallel: true,
        audit_collisions: true,
        audit_perception: true,
    };
    let a = evaluate(&config, make, &run, &|_| {}).unwrap();
    run.parallel = false;
    let b = evaluate(&config, make, &run, &|_| {}).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.episodes.len(), 6);
    assert_eq!(a.metrics.per_seed.len(), 2);
    assert!(
        a.episodes
            .iter()
            .all(|e| is_evaluation_seed(e.episode_seed))
    );
    assert!(a.episodes.iter().all(|e| e.seed_index >= 10));
    // Every decision was audited; Tradition tracks no movers.
    let perception = a.perception.as_ref().unwrap();
    let steps: u64 = a.episodes.iter().map(|e| u64::from(e.steps)).sum();
    assert_eq!(
        (perception.decisions, perception.tracked_decisions),
        (steps, 0)
    );
    // The metrics are the episodes' rates.
    let successes = a
        .episodes
        .iter()
        .filter(|e| e.outcome == EpisodeOutcome::Success)
        .count();
    let mean_snr = a.metrics.per_seed.iter().map(|s| s.snr).sum::<f64>() / 2.0;
    assert!((mean_snr - successes as f64 / 6.0).abs() < 1e-12);
}
