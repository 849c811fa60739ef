//! GFOA against Eq. 1–2: drift toward the source, direction statistics, determinism.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test code: a failed unwrap is a failed test"
)]

mod common;

use common::{Gaussian, PointRobotConfig, gaussian_scenario, sample_ring};
use gasnav_expert::{CauchyStep, Expert, GasObservation, Gfoa, GfoaConfig, GfoaMove};
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Mean distance to the source after K = 25 proposals over 100 random starts, relative to the
/// mean start distance. Stated factor: GFOA must cut it at least 4x; the literal signed Cauchy
/// of Eq. 1 has no drift and must not reach even 2x (this pins down why HalfCauchy is default).
#[test]
fn gfoa_moves_toward_source_in_expectation() {
    let cfg = PointRobotConfig {
        success_radius_m: 0.0,
        max_steps: 10_000,
        ..PointRobotConfig::default()
    };
    let measure = |config: GfoaConfig| {
        let mut start_sum = 0.0;
        let mut end_sum = 0.0;
        for seed in 0..100 {
            let mut scenario = gaussian_scenario(seed);
            let (start, source) = (scenario.start, scenario.source);
            let mut gfoa = Gfoa::new(config, seed).unwrap();
            let mut proposals = 0;
            let mut last = start;
            // Stop after 25 proposals by ending the episode from the callback's count.
            let cfg = PointRobotConfig {
                max_steps: 400,
                ..cfg
            };
            scenario.run(&mut gfoa, &cfg, seed, |p, _| {
                proposals += 1;
                if proposals == 26 {
                    last = p;
                }
            });
            assert!(proposals >= 26, "episode too short for K proposals");
            start_sum += (start - source).norm();
            end_sum += (last - source).norm();
        }
        end_sum / start_sum
    };
    let half = measure(GfoaConfig::plain());
    let signed = measure(GfoaConfig {
        cauchy_step: CauchyStep::Signed,
        ..GfoaConfig::plain()
    });
    assert!(half < 0.25, "half-Cauchy GFOA kept {half} of the distance");
    assert!(signed > 0.5, "signed Cauchy unexpectedly drifted: {signed}");
}

/// Eq. 2: the goal direction is the argmax neighbour's, computed here independently; the length
/// over |p_ei - p| e^omega is |cauchy(0,1)| (quartiles tan(pi/8), 1, tan(3pi/8)).
#[test]
fn direction_statistics_match_eq2() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let field = Gaussian {
        source: Point2::new(0.5, -1.0),
        amplitude: 2.0,
        sigma_m: 0.8,
    };
    let mut ring = Vec::new();
    let mut ratios_half = Vec::new();
    let mut same_side_signed = 0usize;
    let n = 4000;
    let mut gfoa = Gfoa::new(
        GfoaConfig {
            max_step_m: 1e6,
            ..GfoaConfig::plain()
        },
        1,
    )
    .unwrap();
    let mut signed = Gfoa::new(
        GfoaConfig {
            max_step_m: 1e6,
            cauchy_step: CauchyStep::Signed,
            ..GfoaConfig::plain()
        },
        2,
    )
    .unwrap();
    for _ in 0..n {
        let p = Point2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
        let mut f = field;
        sample_ring(&mut f, p, 8, 0.1, &mut ring);
        let c = field.value(p);
        let expected = ring
            .iter()
            .enumerate()
            .max_by(|a, b| (a.1.concentration - c).total_cmp(&(b.1.concentration - c)))
            .map(|(i, _)| i)
            .unwrap();
        let obs = GasObservation::new(p, 0.0, c, &ring);
        gfoa.reset(rng.random());
        let goal = gfoa.propose(&obs).unwrap();
        assert_eq!(
            gfoa.last_move(),
            Some(GfoaMove::Eq1 {
                neighbour: expected
            })
        );
        let d = ring[expected].position - p;
        let step = goal - p;
        assert!(
            step.perp(&d).abs() <= 1e-9 * step.norm() * d.norm() + 1e-15,
            "goal off the Eq. 2 ray"
        );
        assert!(step.dot(&d) >= 0.0);
        // First proposal: omega = 0.5.
        ratios_half.push(step.norm() / (d.norm() * 0.5f64.exp()));
        signed.reset(rng.random());
        let g2 = signed.propose(&obs).unwrap();
        if (g2 - p).dot(&d) > 0.0 {
            same_side_signed += 1;
        }
    }
    ratios_half.sort_by(f64::total_cmp);
    let q = |f: f64| ratios_half[(f * n as f64) as usize];
    let pi = std::f64::consts::PI;
    assert!((q(0.25) - (pi / 8.0).tan()).abs() < 0.05, "q25 {}", q(0.25));
    assert!((q(0.5) - 1.0).abs() < 0.08, "median {}", q(0.5));
    assert!(
        (q(0.75) - (3.0 * pi / 8.0).tan()).abs() < 0.25,
        "q75 {}",
        q(0.75)
    );
    let frac = same_side_signed as f64 / n as f64;
    assert!(
        (frac - 0.5).abs() < 0.03,
        "signed Cauchy points toward the best neighbour {frac} of the time"
    );
}

/// Same seed, same goals, bit for bit, over whole episodes on the Gaussian field.
#[test]
fn same_seed_gives_bit_identical_goals() {
    let run = |seed: u64| {
        let mut scenario = gaussian_scenario(3);
        let mut goals = Vec::new();
        let mut gfoa = Gfoa::new(GfoaConfig::default(), 0).unwrap();
        scenario.run(&mut gfoa, &PointRobotConfig::default(), seed, |_, g| {
            goals.push((g.x.to_bits(), g.y.to_bits()));
        });
        goals
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}
