//! Checkpoints: bit-exact round trip, exact resume, rejection of bad files, determinism.
#![allow(clippy::unwrap_used, reason = "test helpers outside #[test] functions")]

mod common;

use common::Chain;
use gasnav_sac::{
    EpisodeStats, NetworkConfig, SacConfig, SacError, TrainCallback, Trainer, TrainerConfig,
    UpdateStats, load_actor, save_actor,
};

#[derive(Default)]
struct Curve {
    returns: Vec<u32>,
    losses: Vec<u32>,
}

impl TrainCallback for Curve {
    fn on_episode(&mut self, s: &EpisodeStats) {
        self.returns.push(s.episode_return.to_bits());
    }
    fn on_update(&mut self, _n: u64, s: &UpdateStats) {
        self.losses.push(s.q_loss.to_bits());
        self.losses.push(s.actor_loss.to_bits());
        self.losses.push(s.alpha.to_bits());
    }
}

fn config(modern: bool, threads: usize) -> TrainerConfig {
    let base = if modern {
        SacConfig::modern()
    } else {
        SacConfig::default()
    };
    TrainerConfig {
        sac: SacConfig {
            network: NetworkConfig::flat(8, vec![16]),
            threads,
            batch_size: 8,
            lr_actor: 1e-3,
            lr_q: 1e-3,
            ..base
        },
        replay_capacity: 500,
        warmup_steps: 50,
        seed: 3,
        ..TrainerConfig::default()
    }
}

fn bits(t: &Trainer<Chain>) -> Vec<Vec<u32>> {
    t.agent()
        .networks()
        .iter()
        .flat_map(|(_, n)| {
            n.params()
                .iter()
                .map(|p| p.value().iter().map(|v| v.to_bits()).collect())
        })
        .collect()
}

fn env() -> Chain {
    Chain::new(5, 13, 3)
}

#[test]
fn round_trip_is_bit_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ckpt.safetensors");
    for modern in [false, true] {
        let mut t = Trainer::new(config(modern, 1), env()).unwrap();
        t.run(137, &mut ()).unwrap();
        t.save(&path, true).unwrap();
        let back = Trainer::load(&path, env()).unwrap();
        assert_eq!(bits(&t), bits(&back));
        assert_eq!(t.agent().alpha().to_bits(), back.agent().alpha().to_bits());
        assert_eq!(t.agent().updates(), back.agent().updates());
        assert_eq!(t.env_steps(), back.env_steps());
        assert_eq!(t.replay(), back.replay());
        assert_eq!(t.config(), back.config());
    }
}

#[test]
fn resume_equals_an_uninterrupted_run() {
    // Both forms, with and without the shared encoder.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mid.safetensors");
    for (modern, shared) in [(false, false), (true, false), (false, true), (true, true)] {
        let mut c = config(modern, 1);
        c.sac.shared_encoder = shared;
        let mut straight = Trainer::new(c.clone(), env()).unwrap();
        let mut curve_a = Curve::default();
        straight.run(400, &mut curve_a).unwrap();

        let mut first = Trainer::new(c, env()).unwrap();
        let mut curve_b = Curve::default();
        // 207 steps ends mid-episode (13-step limit): resume must replay it.
        first.run(207, &mut curve_b).unwrap();
        first.save(&path, true).unwrap();
        drop(first);
        let mut resumed = Trainer::load(&path, env()).unwrap();
        resumed.run(193, &mut curve_b).unwrap();
        assert_eq!(curve_a.returns, curve_b.returns);
        assert_eq!(curve_a.losses, curve_b.losses);
        assert_eq!(bits(&straight), bits(&resumed));
    }
}

#[test]
fn same_seed_same_curve_and_threads_do_not_change_results() {
    let run = |threads| {
        let mut t = Trainer::new(config(true, threads), env()).unwrap();
        let mut c = Curve::default();
        t.run(300, &mut c).unwrap();
        (c.returns, c.losses, bits(&t))
    };
    let a = run(1);
    assert!(!a.1.is_empty());
    assert_eq!(a, run(1));
    assert_eq!(a, run(2));
    let mut other = config(true, 1);
    other.seed = 4;
    let mut t = Trainer::new(other, env()).unwrap();
    let mut c = Curve::default();
    t.run(300, &mut c).unwrap();
    assert_ne!(a.1, c.losses);
}

#[test]
fn truncated_corrupt_and_mismatched_files_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.safetensors");
    let mut t = Trainer::new(config(false, 1), env()).unwrap();
    t.run(60, &mut ()).unwrap();
    t.save(&path, false).unwrap();
    let bytes = std::fs::read(&path).unwrap();

    let cut = dir.path().join("cut.safetensors");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    assert!(matches!(
        Trainer::load(&cut, env()),
        Err(SacError::CheckpointFormat(_))
    ));
    std::fs::write(&cut, &bytes[..5]).unwrap();
    assert!(matches!(
        Trainer::load(&cut, env()),
        Err(SacError::CheckpointFormat(_))
    ));

    let mut garbled = bytes.clone();
    for b in &mut garbled[8..40] {
        *b = b'#';
    }
    std::fs::write(&cut, &garbled).unwrap();
    assert!(Trainer::load(&cut, env()).is_err());

    // Another architecture: the error names the first tensor that differs.
    let other = NetworkConfig::flat(9, vec![16]);
    let spec = gasnav_sac::Environment::spec(&env());
    match load_actor(&path, &other, spec, 2) {
        Err(SacError::TensorMismatch { name, .. }) => assert_eq!(name, "actor.lstm.weight_ih_l0"),
        other => panic!("expected a mismatch, got {other:?}"),
    }
    // An actor-only file lacks the critics and the trainer metadata.
    let actor = dir.path().join("actor.safetensors");
    save_actor(&actor, t.agent().actor()).unwrap();
    assert!(matches!(
        Trainer::load(&actor, env()),
        Err(SacError::Metadata { .. })
    ));
    let net = load_actor(&actor, &config(false, 1).sac.network, spec, 2).unwrap();
    for (a, b) in net.params().iter().zip(t.agent().actor().params()) {
        assert_eq!(a.name(), b.name());
        assert_eq!(a.value(), b.value());
    }
    // Missing tensor: a file whose network was saved under another prefix.
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let critic =
        gasnav_sac::Network::new(&config(false, 1).sac.network, spec, 2, "critic", &mut rng)
            .unwrap();
    let missing = dir.path().join("missing.safetensors");
    save_actor(&missing, &critic).unwrap();
    match load_actor(&missing, &config(false, 1).sac.network, spec, 2) {
        Err(SacError::MissingTensor(name)) => assert_eq!(name, "actor.lstm.weight_ih_l0"),
        other => panic!("expected a missing tensor, got {other:?}"),
    }
    assert!(matches!(
        Trainer::load(dir.path().join("nope"), env()),
        Err(SacError::Io { .. })
    ));
}
