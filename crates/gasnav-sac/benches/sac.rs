//! One SAC update at batch 32 and actor inference latency.
//!
//! `cargo bench -p gasnav-sac --bench sac -- --warm-up-time 1 --measurement-time 3`
#![allow(clippy::unwrap_used, missing_docs, reason = "benchmark binary")]

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_sac::{
    Batch, NetworkConfig, ObservationSpec, Policy, ReplayBuffer, SacAgent, SacConfig, SacVariant,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const SPEC: ObservationSpec = ObservationSpec {
    channels: 2,
    height: 16,
    width: 180,
    history: 3,
};

fn batch(rng: &mut ChaCha8Rng) -> Batch {
    let mut rb = ReplayBuffer::new(SPEC, 400).unwrap();
    let frame = |rng: &mut ChaCha8Rng| -> Vec<f32> {
        (0..SPEC.frame_len())
            .map(|_| rng.random_range(0.0f32..1.0))
            .collect()
    };
    for _ in 0..4 {
        rb.start_episode(&frame(rng)).unwrap();
        for t in 0..50 {
            let a = rng.random_range(0..4);
            rb.push(a, rng.random_range(-1.0..1.0), t == 49, false, &frame(rng))
                .unwrap();
        }
    }
    let mut b = Batch::default();
    rb.sample_into(32, rng, &mut b).unwrap();
    b
}

fn bench_update(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let b = batch(&mut rng);
    let threads: usize = std::env::var("GASNAV_SAC_THREADS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2);
    let mut cases = vec![
        ("lite", NetworkConfig::lite()),
        ("default", NetworkConfig::default()),
    ];
    for h in [128, 256, 1024] {
        cases.push((
            match h {
                128 => "reference_h128",
                256 => "reference_h256",
                _ => "reference_h1024",
            },
            NetworkConfig::reference(h),
        ));
    }
    let mut g = c.benchmark_group("sac_update_b32");
    g.sample_size(10);
    for (name, net) in cases {
        for variant in [SacVariant::Paper, SacVariant::Modern] {
            let config = SacConfig {
                variant,
                network: net.clone(),
                threads,
                ..SacConfig::default()
            };
            let mut agent = SacAgent::new(config, SPEC, 4, &mut rng).unwrap();
            let macs = agent.actor().macs_per_sample();
            tracing::info!(name, macs, "per-sample forward MACs");
            g.bench_function(format!("{name}/{variant:?}/threads{threads}"), |bn| {
                bn.iter(|| black_box(agent.update(&b).unwrap()));
            });
        }
    }
    g.finish();
}

/// Process CPU seconds (user + system) from /proc/self/stat, Linux only.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// FLOP of one update at batch `b`: 2 x multiply-adds, a backward pass
/// counted as two forwards. Per sample, with `T` frames, `F` the per-frame
/// part (CNN + LSTM input projection), `R` the recurrence of one window
/// (`(T - 1) 4H^2`) and `M` one head: separate encoders, paper form
/// 10 (TF + R + M), modern 12 (TF + R + M) - 2F (the actor encodes the 4
/// distinct frames of s and s' once); shared encoder, paper 4TF + 4R + 10M
/// (encoder on s, target encoder on s', encoder backward, 4 heads forward,
/// 3 backward), modern (4T + 1)F + 5R + 12M (encoder on s and s', target
/// encoder on s', encoder backward, 6 heads forward, 3 backward).
fn update_flop(agent: &SacAgent, hidden: usize, variant: SacVariant, shared: bool, b: f64) -> f64 {
    let a = agent.actor();
    let t = a.spec().history as f64;
    let f = a.macs_per_frame() as f64;
    let r = (t - 1.0) * 4.0 * (hidden * hidden) as f64;
    let m = a.macs_per_sample() as f64 - t * f - r;
    let macs = match (variant, shared) {
        (SacVariant::Paper, false) => 10.0 * (t * f + r + m),
        (SacVariant::Modern, false) => 12.0 * (t * f + r + m) - 2.0 * f,
        (SacVariant::Paper, true) => 4.0 * t * f + 4.0 * r + 10.0 * m,
        (SacVariant::Modern, true) => (4.0 * t + 1.0) * f + 5.0 * r + 12.0 * m,
    };
    2.0 * macs * b
}

/// CPU time per update with `threads = 1`: independent of other processes'
/// load (unlike criterion's wall time). Set `GASNAV_SAC_CPU_PROBE=1` to run;
/// `GASNAV_SAC_CPU_PROBE=default` (or another preset name) runs one preset.
fn cpu_probe(_c: &mut Criterion) {
    let Ok(which) = std::env::var("GASNAV_SAC_CPU_PROBE") else {
        return;
    };
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let b = batch(&mut rng);
    for (name, net) in [
        ("lite", NetworkConfig::lite()),
        ("default", NetworkConfig::default()),
        ("reference_h128", NetworkConfig::reference(128)),
        ("reference_h256", NetworkConfig::reference(256)),
        ("reference_h1024", NetworkConfig::reference(1024)),
        ("paper", NetworkConfig::paper()),
    ] {
        if which != "1" && which != name {
            continue;
        }
        for shared in [false, true] {
            for variant in [SacVariant::Paper, SacVariant::Modern] {
                let config = SacConfig {
                    variant,
                    network: net.clone(),
                    shared_encoder: shared,
                    ..SacConfig::default()
                };
                let mut agent = SacAgent::new(config, SPEC, 4, &mut rng).unwrap();
                agent.update(&b).unwrap();
                let reps = if name.ends_with("1024") || name == "paper" {
                    6
                } else {
                    20
                };
                let (t0, w0) = (cpu_seconds().unwrap_or(0.0), std::time::Instant::now());
                for _ in 0..reps {
                    black_box(agent.update(&b).unwrap());
                }
                let cpu = (cpu_seconds().unwrap_or(0.0) - t0) / f64::from(reps);
                let wall = w0.elapsed().as_secs_f64() / f64::from(reps);
                let flop = update_flop(&agent, net.lstm_hidden, variant, shared, 32.0);
                let enc = if shared { "shared" } else { "separate" };
                eprintln!(
                    "cpu_probe {name}/{variant:?}/{enc}: {:.1} ms CPU/update ({:.1} ms wall), {:.2} GFLOP, {:.1} GFLOP/s per CPU-second",
                    cpu * 1e3,
                    wall * 1e3,
                    flop / 1e9,
                    flop / cpu / 1e9
                );
            }
        }
    }
}

/// CPU time per decision (cached and 3-frame), `GASNAV_SAC_CPU_PROBE` set.
fn cpu_probe_inference(_c: &mut Criterion) {
    if std::env::var("GASNAV_SAC_CPU_PROBE").is_err() {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for (name, net) in [
        ("lite", NetworkConfig::lite()),
        ("default", NetworkConfig::default()),
        ("paper", NetworkConfig::paper()),
    ] {
        let cfg = SacConfig {
            network: net,
            ..SacConfig::default()
        };
        let agent = SacAgent::new(cfg, SPEC, 4, &mut rng).unwrap();
        let bytes = 4 * agent.actor().num_params();
        let mut policy: Policy = agent.policy();
        let frames: Vec<Vec<f32>> = (0..8)
            .map(|_| {
                (0..SPEC.frame_len())
                    .map(|_| rng.random_range(0.0f32..1.0))
                    .collect()
            })
            .collect();
        let obs = frames[..3].concat();
        policy.reset(&frames[0]).unwrap();
        let reps = 400;
        let t0 = cpu_seconds().unwrap_or(0.0);
        for i in 0..reps {
            black_box(policy.observe(&frames[i % 8]).unwrap()[0]);
        }
        let cached = (cpu_seconds().unwrap_or(0.0) - t0) / reps as f64;
        let t0 = cpu_seconds().unwrap_or(0.0);
        for _ in 0..reps / 4 {
            black_box(policy.probs(&obs).unwrap()[0]);
        }
        let full = (cpu_seconds().unwrap_or(0.0) - t0) / (reps / 4) as f64;
        eprintln!(
            "cpu_probe inference {name}: cached {:.3} ms CPU, 3-frame {:.3} ms CPU, actor weights {:.1} MB",
            cached * 1e3,
            full * 1e3,
            bytes as f64 / 1e6
        );
    }
}

fn bench_inference(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut g = c.benchmark_group("actor_inference");
    for (name, cfg) in [
        (
            "lite",
            SacConfig {
                network: NetworkConfig::lite(),
                ..SacConfig::default()
            },
        ),
        ("default", SacConfig::default()),
        ("paper", SacConfig::paper()),
    ] {
        let agent = SacAgent::new(cfg, SPEC, 4, &mut rng).unwrap();
        let mut policy: Policy = agent.policy();
        let obs: Vec<f32> = (0..SPEC.observation_len())
            .map(|_| rng.random_range(0.0f32..1.0))
            .collect();
        let frame = obs[..SPEC.frame_len()].to_vec();
        policy.reset(&frame).unwrap();
        g.bench_function(format!("{name}/full_3_frames"), |bn| {
            bn.iter(|| black_box(policy.probs(&obs).unwrap()[0]));
        });
        g.bench_function(format!("{name}/cached_1_frame"), |bn| {
            bn.iter(|| black_box(policy.observe(&frame).unwrap()[0]));
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    cpu_probe,
    cpu_probe_inference,
    bench_update,
    bench_inference
);
criterion_main!(benches);
