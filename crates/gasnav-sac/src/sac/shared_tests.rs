//! Shared-encoder invariants: one encoder everywhere, actor gradients detached.

use super::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn agent(variant: SacVariant, lr_actor: f32) -> (SacAgent, Batch) {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let b = perf::small_batch(&mut rng);
    let config = SacConfig {
        variant,
        network: perf::small_net(),
        shared_encoder: true,
        lr_actor,
        lr_q: 1e-2,
        lr_v: 1e-2,
        ..SacConfig::default()
    };
    let agent = SacAgent::new(config, perf::SMALL, 3, &mut rng).unwrap();
    (agent, b)
}

fn encoder_bits(net: &Network) -> Vec<u32> {
    net.params()[..net.head_start()]
        .iter()
        .flat_map(|p| p.value().iter().map(|v| v.to_bits()))
        .collect()
}

fn head_bits(net: &Network) -> Vec<u32> {
    net.params()[net.head_start()..]
        .iter()
        .flat_map(|p| p.value().iter().map(|v| v.to_bits()))
        .collect()
}

#[test]
fn every_network_carries_the_one_encoder() {
    for variant in [SacVariant::Paper, SacVariant::Modern] {
        let (mut a, b) = agent(variant, 1e-2);
        for _ in 0..3 {
            a.update(&b).unwrap();
        }
        let nets = a.networks();
        let main = encoder_bits(nets[1].1);
        // actor, q / q1 and v / q2 share the online encoder ...
        for (role, net) in [nets[0], nets[2]] {
            assert_eq!(encoder_bits(net), main, "{role}");
        }
        // ... the targets one target encoder, which lags behind it.
        let target = encoder_bits(nets[3].1);
        assert_ne!(target, main);
        if variant == SacVariant::Modern {
            assert_eq!(encoder_bits(nets[4].1), target);
        }
    }
}

#[test]
fn actor_gradients_do_not_reach_the_encoder() {
    for variant in [SacVariant::Paper, SacVariant::Modern] {
        let (mut still, b) = agent(variant, 0.0);
        let (mut moving, _) = agent(variant, 1e-2);
        still.update(&b).unwrap();
        moving.update(&b).unwrap();
        assert_ne!(head_bits(still.actor()), head_bits(moving.actor()));
        for (x, y) in still.networks().iter().zip(moving.networks()).skip(1) {
            assert_eq!(encoder_bits(x.1), encoder_bits(y.1), "{}", x.0);
            assert_eq!(head_bits(x.1), head_bits(y.1), "{}", x.0);
        }
    }
}
