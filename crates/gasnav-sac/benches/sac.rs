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

/// CPU time per update with `threads = 1`: independent of other processes'
/// load (unlike criterion's wall time). Set `GASNAV_SAC_CPU_PROBE=1` to run.
fn cpu_probe(_c: &mut Criterion) {
    if std::env::var("GASNAV_SAC_CPU_PROBE").is_err() {
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let b = batch(&mut rng);
    for (name, net) in [
        ("lite", NetworkConfig::lite()),
        ("default", NetworkConfig::default()),
        ("reference_h128", NetworkConfig::reference(128)),
        ("reference_h256", NetworkConfig::reference(256)),
        ("reference_h1024", NetworkConfig::reference(1024)),
    ] {
        for variant in [SacVariant::Paper, SacVariant::Modern] {
            let config = SacConfig {
                variant,
                network: net.clone(),
                ..SacConfig::default()
            };
            let mut agent = SacAgent::new(config, SPEC, 4, &mut rng).unwrap();
            agent.update(&b).unwrap();
            let reps = 20;
            let (t0, w0) = (cpu_seconds().unwrap_or(0.0), std::time::Instant::now());
            for _ in 0..reps {
                black_box(agent.update(&b).unwrap());
            }
            let cpu = (cpu_seconds().unwrap_or(0.0) - t0) / f64::from(reps);
            let wall = w0.elapsed().as_secs_f64() / f64::from(reps);
            // Forwards: 4 (paper) or 6 (modern); three backward passes at ~2x a forward.
            let passes = if variant == SacVariant::Paper {
                10.0
            } else {
                12.0
            };
            let flop = 2.0 * passes * 32.0 * agent.actor().macs_per_sample() as f64;
            eprintln!(
                "cpu_probe {name}/{variant:?}: {:.1} ms CPU/update ({:.1} ms wall), {:.2} GFLOP, {:.1} GFLOP/s per CPU-second",
                cpu * 1e3,
                wall * 1e3,
                flop / 1e9,
                flop / cpu / 1e9
            );
        }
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

criterion_group!(benches, cpu_probe, bench_update, bench_inference);
criterion_main!(benches);
