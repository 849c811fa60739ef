//! Timing probes of one update (ignored tests, run by hand; docs/benchmarks.md).

use super::*;
use crate::network::NetworkConfig;
use crate::replay::ReplayBuffer;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub(crate) const SPEC: ObservationSpec = ObservationSpec {
    channels: 2,
    height: 16,
    width: 180,
    history: 3,
};

/// A batch of 32 from 4 random episodes of 50 steps (the benchmark's).
pub(crate) fn bench_batch(rng: &mut ChaCha8Rng) -> Batch {
    random_batch(SPEC, 400, (4, 50, 4), 32, rng)
}

/// `batch` transitions sampled from a buffer of `capacity` frames filled with `episodes`
/// episodes of `steps` uniform-random frames, actions below `actions` and rewards in [-1, 1).
fn random_batch(
    spec: ObservationSpec,
    capacity: usize,
    (episodes, steps, actions): (usize, usize, usize),
    batch: usize,
    rng: &mut ChaCha8Rng,
) -> Batch {
    let mut rb = ReplayBuffer::new(spec, capacity).unwrap();
    let frame = |rng: &mut ChaCha8Rng| -> Vec<f32> {
        (0..spec.frame_len())
            .map(|_| rng.random_range(0.0f32..1.0))
            .collect()
    };
    for _ in 0..episodes {
        rb.start_episode(&frame(rng)).unwrap();
        for t in 0..steps {
            let a = rng.random_range(0..actions);
            rb.push(
                a,
                rng.random_range(-1.0..1.0),
                t + 1 == steps,
                false,
                &frame(rng),
            )
            .unwrap();
        }
    }
    let mut b = Batch::default();
    rb.sample_into(batch, rng, &mut b).unwrap();
    b
}

pub(crate) const SMALL: ObservationSpec = ObservationSpec {
    channels: 2,
    height: 6,
    width: 12,
    history: 3,
};

/// A small CNN + LSTM network for [`SMALL`] frames.
pub(crate) fn small_net() -> NetworkConfig {
    let conv = |o| crate::conv::ConvSpec {
        out_channels: o,
        kernel: [3, 3],
        stride: [1, 1],
        padding: [1, 1],
    };
    NetworkConfig {
        convs: vec![conv(3), conv(3)],
        residual: crate::cnn::Residual::Identity { from: 0 },
        lstm_hidden: 6,
        lstm_output_relu: true,
        head_hidden: vec![8],
    }
}

/// 16 transitions of [`SMALL`] frames from episodes of 5 steps.
pub(crate) fn small_batch(rng: &mut ChaCha8Rng) -> Batch {
    random_batch(SMALL, 100, (6, 5, 3), 16, rng)
}

/// A default-preset agent of `variant` on `SPEC` with four actions (the probes' subject).
fn default_agent(variant: SacVariant, rng: &mut ChaCha8Rng) -> SacAgent {
    let config = SacConfig {
        variant,
        network: NetworkConfig::default(),
        ..SacConfig::default()
    };
    SacAgent::new(config, SPEC, 4, rng).unwrap()
}

/// Profiling driver: `GASNAV_SAC_PROBE=modern cargo test -p gasnav-sac --lib
/// perf::updates -- --ignored --nocapture` (run under `perf record`).
#[test]
#[ignore = "profiling driver, not a test"]
fn updates() {
    let variant = match std::env::var("GASNAV_SAC_PROBE").as_deref() {
        Ok("modern") => SacVariant::Modern,
        _ => SacVariant::Paper,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let b = bench_batch(&mut rng);
    let mut agent = default_agent(variant, &mut rng);
    agent.update(&b).unwrap();
    let t0 = std::time::Instant::now();
    for _ in 0..20 {
        agent.update(&b).unwrap();
    }
    eprintln!("{:.1} ms/update", t0.elapsed().as_secs_f64() * 50.0);
}

/// Per-stage breakdown of one update of the default preset: each stage's
/// wall time and the update's thread CPU time, the minimum of each over
/// 15 updates (so other processes' load inflates them less): `cargo test -p gasnav-sac --lib perf::breakdown --
/// --ignored --nocapture`.
#[test]
#[ignore = "timing probe, not a test"]
fn breakdown() {
    for variant in [SacVariant::Paper, SacVariant::Modern] {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let b = bench_batch(&mut rng);
        let mut rb = ReplayBuffer::new(SPEC, 400).unwrap();
        let frame: Vec<f32> = (0..SPEC.frame_len()).map(|i| (i % 7) as f32).collect();
        rb.start_episode(&frame).unwrap();
        for t in 0..300 {
            rb.push(t % 4, 0.0, false, false, &frame).unwrap();
        }
        let mut agent = default_agent(variant, &mut rng);
        agent.update(&b).unwrap();
        let mut best: Vec<(&'static str, f64)> = Vec::new();
        let mut best_total = f64::INFINITY;
        let mut sample = f64::INFINITY;
        let mut scratch = Batch::default();
        for _ in 0..15 {
            let t0 = std::time::Instant::now();
            rb.sample_into(32, &mut rng, &mut scratch).unwrap();
            sample = sample.min(t0.elapsed().as_secs_f64());
            crate::prof::record(true);
            let t0 = crate::prof::thread_cpu_s();
            agent.update(&b).unwrap();
            best_total = best_total.min(crate::prof::thread_cpu_s() - t0);
            for (k, v) in crate::prof::totals() {
                match best.iter_mut().find(|(l, _)| *l == k) {
                    Some(e) => e.1 = e.1.min(v),
                    None => best.push((k, v)),
                }
            }
            crate::prof::record(false);
        }
        let listed: f64 = best.iter().map(|(_, v)| v).sum();
        eprintln!(
            "== {variant:?}: update {:.1} ms CPU, timed stages {:.1} ms wall (min of 15 each)",
            best_total * 1e3,
            listed * 1e3
        );
        for (k, v) in &best {
            eprintln!("| {k} | {:.2} ms | {:.1} % |", v * 1e3, 100.0 * v / listed);
        }
        eprintln!(
            "| replay sample_into(32) (outside update) | {:.2} ms | |",
            sample * 1e3
        );
    }
}
