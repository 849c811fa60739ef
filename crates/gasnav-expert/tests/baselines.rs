//! Every expert reaches the source of the paper's Gaussian field (sigma 1 m, 4 x 4 m room,
//! start 1.5–3.5 m away) with an idealised point robot within the paper's 200-step budget, for
//! at least 90% of 80 seeds; and every stochastic expert is bit-identical under the same seed.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test code: a failed unwrap is a failed test"
)]

mod common;

use common::{PointRobotConfig, gaussian_scenario, plume_scenario};
use gasnav_expert::{
    BraitenbergConfig, ExpertConfig, GfoaConfig, GradientConfig, RunAndTumbleConfig,
    SurgeCastConfig,
};

fn all_experts() -> Vec<ExpertConfig> {
    vec![
        ExpertConfig::Oracle,
        ExpertConfig::Gfoa(GfoaConfig::default()),
        ExpertConfig::Gfoa(GfoaConfig::plain()),
        ExpertConfig::RunAndTumble(RunAndTumbleConfig::default()),
        ExpertConfig::Braitenberg(BraitenbergConfig::default()),
        ExpertConfig::SurgeCast(SurgeCastConfig::default()),
        ExpertConfig::Gradient(GradientConfig::default()),
    ]
}

#[test]
fn each_expert_reaches_a_gaussian_source_for_most_seeds() {
    let cfg = PointRobotConfig::default();
    for ec in all_experts() {
        let mut expert = ec.build(0).unwrap();
        let seeds = 80;
        let mut ok = 0;
        for seed in 0..seeds {
            let mut scenario = gaussian_scenario(seed);
            if scenario.run(expert.as_mut(), &cfg, seed, |_, _| {}).success {
                ok += 1;
            }
        }
        let rate = f64::from(ok) / f64::from(seeds as u32);
        assert!(
            rate >= 0.9,
            "{} reached the source in only {rate} of episodes",
            expert.name()
        );
    }
}

#[test]
fn every_expert_is_bit_identical_under_the_same_seed() {
    let cfg = PointRobotConfig::default();
    for ec in all_experts() {
        let run = |seed: u64| {
            let mut expert = ec.build(99).unwrap();
            let mut scenario = plume_scenario(4);
            let mut goals = Vec::new();
            scenario.run(expert.as_mut(), &cfg, seed, |_, g| {
                goals.push((g.x.to_bits(), g.y.to_bits()));
            });
            goals
        };
        assert_eq!(run(1), run(1), "{ec:?}");
    }
}
