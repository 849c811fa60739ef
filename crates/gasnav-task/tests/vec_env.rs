//! The vectorised wrapper: per-environment seeds, automatic reset, parallel == sequential.
#![allow(clippy::unwrap_used, reason = "test helpers outside #[test] functions")]

use gasnav_sac::{Environment, StepOutcome};
use gasnav_task::{VecEnv, is_evaluation_seed, preset_config, training_seed};

fn run(parallel: bool) -> (Vec<u32>, Vec<u64>, usize) {
    let mut config = preset_config("sd-4x4-10").unwrap();
    config.episode.max_steps = 7;
    config.lidar.columns = 360;
    let mut envs = VecEnv::new(&config, 3, 5, parallel).unwrap();
    assert_eq!(envs.len(), 3);
    let first_seeds: Vec<u64> = (0..3)
        .map(|i| envs.env(i).unwrap().info().episode_seed)
        .collect();
    assert_eq!(
        first_seeds,
        vec![
            training_seed(5, 0).unwrap(),
            training_seed(6, 0).unwrap(),
            training_seed(7, 0).unwrap()
        ]
    );
    let mut outcomes = vec![
        StepOutcome {
            reward: 0.0,
            terminated: false,
            truncated: false
        };
        3
    ];
    let mut bits = Vec::new();
    let mut seeds = Vec::new();
    let mut dones = 0;
    for k in 0..20usize {
        let actions = [k % 4, (k + 1) % 4, 3];
        envs.step(&actions, &mut outcomes).unwrap();
        for (i, o) in outcomes.iter().enumerate() {
            bits.push(o.reward.to_bits());
            bits.extend(
                envs.frame(i)
                    .unwrap()
                    .iter()
                    .step_by(97)
                    .map(|v| v.to_bits()),
            );
            if o.done() {
                dones += 1;
                let env = envs.env(i).unwrap();
                // Auto-reset: the env already runs its next episode.
                assert_eq!(env.info().step, 0);
                assert!(!is_evaluation_seed(env.info().episode_seed));
                seeds.push(env.info().episode_seed);
                assert_eq!(env.frame().len(), env.spec().frame_len());
            }
        }
    }
    (bits, seeds, dones)
}

#[test]
fn parallel_equals_sequential_and_resets_automatically() {
    let a = run(true);
    let b = run(false);
    assert_eq!(a, b);
    // Env 2 always stops: it times out every 7 steps, so in 20 steps it is reset twice.
    assert!(a.2 >= 2);
    assert!(a.1.contains(&training_seed(7, 1).unwrap()));
    let mut envs = VecEnv::new(&preset_config("sr-4x4-10").unwrap(), 1, 0, false).unwrap();
    let mut out = vec![
        StepOutcome {
            reward: 0.0,
            terminated: false,
            truncated: false
        };
        2
    ];
    assert!(
        envs.step(&[0], &mut out).is_err(),
        "slice lengths must match"
    );
}
