//! Ablation on a field with a local optimum: two Gaussians, the weaker one (0.5, sigma 0.4 m)
//! 1 m from the start, the true source (1.0, sigma 0.6 m) 3 m from it within +-90 deg of the weak
//! one's bearing. Escape = reaching the strong source within 0.2 m in 400 steps. 120 seeds.
//! docs/experts.md has the 500-seed numbers from the `expert_table` example.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test code: a failed unwrap is a failed test"
)]

mod common;

use common::{PointRobotConfig, two_gaussian_scenario};
use gasnav_expert::{Gfoa, GfoaConfig};

fn escape_rate(reverse: bool, cauchy: bool) -> f64 {
    let cfg = PointRobotConfig {
        max_steps: 400,
        ..PointRobotConfig::default()
    };
    let config = GfoaConfig {
        reverse_learning: reverse,
        cauchy_learning: cauchy,
        ..GfoaConfig::default()
    };
    let mut gfoa = Gfoa::new(config, 0).unwrap();
    let seeds = 120;
    let mut escaped = 0;
    for seed in 0..seeds {
        let mut scenario = two_gaussian_scenario(seed, std::f64::consts::FRAC_PI_2);
        if scenario.run(&mut gfoa, &cfg, seed, |_, _| {}).success {
            escaped += 1;
        }
    }
    f64::from(escaped) / seeds as f64
}

#[test]
fn reverse_and_cauchy_learning_each_escape_the_local_optimum_more_often() {
    let plain = escape_rate(false, false);
    let reverse = escape_rate(true, false);
    let cauchy = escape_rate(false, true);
    let both = escape_rate(true, true);
    println!(
        "escape rates: plain {plain:.3}, +reverse {reverse:.3}, +cauchy {cauchy:.3}, both {both:.3}"
    );
    assert!(
        plain < 0.25,
        "plain GFOA should mostly stay trapped: {plain}"
    );
    assert!(reverse > plain + 0.3, "reverse {reverse} vs plain {plain}");
    assert!(cauchy > plain + 0.3, "cauchy {cauchy} vs plain {plain}");
    assert!(both > plain + 0.4, "both {both} vs plain {plain}");
}
