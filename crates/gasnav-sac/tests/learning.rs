//! Both SAC forms learn two small tasks within a fixed budget for most seeds.
#![allow(clippy::unwrap_used, reason = "test helpers outside #[test] functions")]

mod common;

use common::{Blob, Chain};
use gasnav_sac::{
    ActionSelection, ConvSpec, Environment, NetworkConfig, Residual, SacConfig, SacVariant,
    Trainer, TrainerConfig, evaluate,
};

/// The paper's form with learning rates raised for a budget of a few
/// thousand steps (the paper's 1e-6..5e-4 are for ~400k steps), alpha 0.02.
fn paper_form(network: NetworkConfig) -> SacConfig {
    SacConfig {
        variant: SacVariant::Paper,
        network,
        lr_actor: 3e-3,
        lr_q: 3e-3,
        lr_v: 3e-3,
        tau: 0.02,
        gamma: 0.95,
        ..SacConfig::default()
    }
}

fn modern_form(network: NetworkConfig) -> SacConfig {
    SacConfig {
        network,
        lr_actor: 3e-3,
        lr_q: 3e-3,
        lr_alpha: 3e-3,
        tau: 0.02,
        gamma: 0.95,
        ..SacConfig::modern()
    }
}

fn train_and_eval<E: Environment>(
    env: E,
    sac: SacConfig,
    steps: u64,
    seed: u64,
    eval_env: &mut E,
    eval_episodes: u64,
    max_steps: u32,
) -> f32 {
    let config = TrainerConfig {
        sac,
        replay_capacity: 5000,
        warmup_steps: 200,
        seed,
        ..TrainerConfig::default()
    };
    let mut trainer = Trainer::new(config, env).unwrap();
    trainer.run(steps, &mut ()).unwrap();
    let mut policy = trainer.agent().policy();
    evaluate(
        eval_env,
        &mut policy,
        eval_episodes,
        seed + 1000,
        ActionSelection::Greedy,
        max_steps,
    )
    .unwrap()
    .mean_return()
}

fn chain_net() -> NetworkConfig {
    NetworkConfig::flat(16, vec![32])
}

fn blob_net() -> NetworkConfig {
    NetworkConfig {
        convs: vec![
            ConvSpec {
                out_channels: 4,
                kernel: [3, 3],
                stride: [1, 1],
                padding: [1, 1],
            },
            ConvSpec {
                out_channels: 4,
                kernel: [3, 3],
                stride: [1, 1],
                padding: [1, 1],
            },
        ],
        residual: Residual::Identity { from: 0 },
        lstm_hidden: 16,
        lstm_output_relu: false,
        head_hidden: vec![32],
    }
}

/// Corridor of 6 cells, 20-step limit: the best return is 0.96; random play
/// averages well below 0. Pass: greedy return >= 0.9 after 2000 steps, for
/// at least 2 of 3 seeds.
fn chain_case(make: impl Fn(NetworkConfig) -> SacConfig) {
    let mut passed = Vec::new();
    for seed in 0..3 {
        let mut eval_env = Chain::new(6, 20, 2);
        let ret = train_and_eval(
            Chain::new(6, 20, 2),
            make(chain_net()),
            2000,
            seed,
            &mut eval_env,
            1,
            20,
        );
        passed.push((seed, ret));
    }
    let ok = passed.iter().filter(|(_, r)| *r >= 0.9).count();
    eprintln!("chain returns per seed: {passed:?}");
    assert!(ok >= 2, "chain returns per seed: {passed:?}");
}

/// Blob bands: random play returns 1/3. Pass: greedy mean return >= 0.9 over
/// 60 evaluation episodes after 800 steps, for at least 2 of 3 seeds.
fn blob_case(make: impl Fn(NetworkConfig) -> SacConfig) {
    let mut passed = Vec::new();
    for seed in 0..3 {
        let mut eval_env = Blob::new(2);
        let ret = train_and_eval(
            Blob::new(2),
            make(blob_net()),
            800,
            seed,
            &mut eval_env,
            60,
            1,
        );
        passed.push((seed, ret));
    }
    let ok = passed.iter().filter(|(_, r)| *r >= 0.9).count();
    eprintln!("blob returns per seed: {passed:?}");
    assert!(ok >= 2, "blob returns per seed: {passed:?}");
}

fn shared(make: fn(NetworkConfig) -> SacConfig) -> impl Fn(NetworkConfig) -> SacConfig {
    move |n| SacConfig {
        shared_encoder: true,
        ..make(n)
    }
}

#[test]
fn paper_form_learns_the_chain() {
    chain_case(paper_form);
}

#[test]
fn modern_form_learns_the_chain() {
    chain_case(modern_form);
}

#[test]
fn paper_form_reads_the_image() {
    blob_case(paper_form);
}

#[test]
fn modern_form_reads_the_image() {
    blob_case(modern_form);
}

#[test]
fn shared_encoder_paper_form_learns_the_chain() {
    chain_case(shared(paper_form));
}

#[test]
fn shared_encoder_modern_form_learns_the_chain() {
    chain_case(shared(modern_form));
}

#[test]
fn shared_encoder_paper_form_reads_the_image() {
    blob_case(shared(paper_form));
}

#[test]
fn shared_encoder_modern_form_reads_the_image() {
    blob_case(shared(modern_form));
}
