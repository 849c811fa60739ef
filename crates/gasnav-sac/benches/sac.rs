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
        (0..SPEC.frame_len()).map(|_| rng.random_range(0.0f32..1.0)).collect()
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
    let mut cases = vec![("default", NetworkConfig::default())];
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

fn bench_inference(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut g = c.benchmark_group("actor_inference");
    for (name, cfg) in [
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

criterion_group!(benches, bench_update, bench_inference);
criterion_main!(benches);
