//! Whole-network gradients, cached inference, and preset shapes.
#![allow(
    clippy::unwrap_used,
    clippy::needless_range_loop,
    reason = "test helpers outside #[test] functions"
)]

use gasnav_sac::{
    ConvSpec, Network, NetworkConfig, ObservationSpec, Policy, Residual, SacError, softmax_rows,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn conv(o: usize, k: [usize; 2], s: [usize; 2], p: [usize; 2]) -> ConvSpec {
    ConvSpec {
        out_channels: o,
        kernel: k,
        stride: s,
        padding: p,
    }
}

fn spec(h: usize, w: usize) -> ObservationSpec {
    ObservationSpec {
        channels: 2,
        height: h,
        width: w,
        history: 3,
    }
}

fn random(rng: &mut impl Rng, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect()
}

fn loss(net: &mut Network, obs: &[f32], batch: usize, w: &[f32]) -> f64 {
    let y = net.forward(obs, batch).unwrap();
    y.iter()
        .zip(w)
        .map(|(a, b)| f64::from(*a) * f64::from(*b))
        .sum()
}

/// Central differences (h = 1e-2, f32 network, f64 loss) on every 3rd
/// scalar of every tensor. Tolerance `2e-3 + 3e-2 |fd|`: f32 rounding of a
/// loss of order 1 over 2h is ~1e-5, curvature error O(h^2) ~1e-4 relative;
/// the margin covers the rare ReLU kink crossed by a perturbation.
fn check_network(config: &NetworkConfig, s: ObservationSpec, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut net = Network::new(config, s, 3, "net", &mut rng).unwrap();
    let batch = 2;
    let obs = random(&mut rng, batch * s.observation_len());
    let w = random(&mut rng, batch * 3);
    net.forward(&obs, batch).unwrap();
    net.backward(&w).unwrap();
    let grads: Vec<Vec<f32>> = net.params().iter().map(|p| p.grad().to_vec()).collect();
    let h = 1e-2f32;
    let mut checked = 0;
    let mut bad = Vec::new();
    for pi in 0..net.params().len() {
        for i in (0..net.params()[pi].len()).step_by(3) {
            let v = net.params()[pi].value()[i];
            net.params_mut()[pi].value_mut()[i] = v + h;
            let lp = loss(&mut net, &obs, batch, &w);
            net.params_mut()[pi].value_mut()[i] = v - h;
            let lm = loss(&mut net, &obs, batch, &w);
            net.params_mut()[pi].value_mut()[i] = v;
            let fd = (lp - lm) / (2.0 * f64::from(h));
            let an = f64::from(grads[pi][i]);
            checked += 1;
            if (fd - an).abs() > 2e-3 + 3e-2 * fd.abs() {
                bad.push((net.params()[pi].name().to_string(), i, fd, an));
            }
        }
    }
    // Allow at most 0.5 % of the checked scalars to sit on a ReLU kink.
    assert!(
        bad.len() * 200 <= checked,
        "{} of {checked} mismatched: {bad:?}",
        bad.len()
    );
    assert!(checked > 100);
}

#[test]
fn whole_network_gradient_with_identity_residual() {
    let config = NetworkConfig {
        convs: vec![
            conv(3, [3, 3], [2, 2], [1, 0]),
            conv(4, [3, 3], [1, 1], [1, 1]),
            conv(4, [3, 3], [1, 1], [1, 1]),
        ],
        residual: Residual::Identity { from: 1 },
        lstm_hidden: 5,
        lstm_output_relu: false,
        head_hidden: vec![6, 5],
    };
    check_network(&config, spec(5, 9), 42);
}

#[test]
fn whole_network_gradient_with_projection_shortcut_and_lstm_relu() {
    // A scaled-down Table I: two strided convs plus a (rows, 9)/(3, 9) shortcut.
    let config = NetworkConfig {
        convs: vec![
            conv(3, [3, 3], [3, 3], [0, 0]),
            conv(4, [2, 3], [1, 3], [0, 0]),
        ],
        residual: Residual::Projection(conv(4, [6, 9], [3, 9], [0, 0])),
        lstm_hidden: 6,
        lstm_output_relu: true,
        head_hidden: vec![7],
    };
    // With the output ReLU, seed 42 puts an LSTM output within the step of
    // the kink (analytic and central-difference slopes then differ); these do not.
    for seed in [1, 2, 3] {
        check_network(&config, spec(6, 18), seed);
    }
    let no_relu = NetworkConfig {
        lstm_output_relu: false,
        ..config
    };
    check_network(&no_relu, spec(6, 18), 42);
}

#[test]
fn paper_preset_fits_16_rows_and_rejects_what_table_i_cannot_fit() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    for (w, feat) in [(180, 32 * 20), (360, 32 * 40)] {
        let net = Network::new(&NetworkConfig::paper(), spec(16, w), 4, "actor", &mut rng).unwrap();
        assert_eq!(net.feature_len(), feat);
        let names: Vec<&str> = net.params().iter().map(|p| p.name()).collect();
        assert!(names.contains(&"actor.shortcut.weight"));
        assert!(names.contains(&"actor.lstm.weight_hh_l0"));
        let ih = net
            .params()
            .iter()
            .find(|p| p.name() == "actor.lstm.weight_ih_l0")
            .unwrap();
        assert_eq!(ih.shape(), [4096, feat]);
        let c0 = &net.params()[0];
        assert_eq!(
            (c0.name(), c0.shape()),
            ("actor.conv0.weight", &[16, 2, 3, 3][..])
        );
    }
    let err = Network::new(&NetworkConfig::paper(), spec(8, 180), 4, "a", &mut rng).unwrap_err();
    assert!(matches!(err, SacError::InvalidShape(_)), "{err}");
    let net = Network::new(&NetworkConfig::default(), spec(16, 180), 4, "a", &mut rng).unwrap();
    assert_eq!(net.feature_len(), 2880);
    let net = Network::new(&NetworkConfig::lite(), spec(16, 180), 4, "a", &mut rng).unwrap();
    assert_eq!(net.feature_len(), 1440);
}

#[test]
fn cached_inference_equals_the_full_forward() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let config = NetworkConfig::paper();
    let s = spec(16, 36);
    let mut net = Network::new(&config, s, 4, "actor", &mut rng).unwrap();
    let frames: Vec<Vec<f32>> = (0..6).map(|_| random(&mut rng, s.frame_len())).collect();
    let mut policy = Policy::new(net.clone());
    let mut window: Vec<usize> = vec![0, 0, 0];
    for (k, f) in frames.iter().enumerate() {
        let cached = if k == 0 {
            policy.reset(f).unwrap().to_vec()
        } else {
            window.remove(0);
            window.push(k);
            policy.observe(f).unwrap().to_vec()
        };
        let obs: Vec<f32> = window.iter().flat_map(|&i| frames[i].clone()).collect();
        let logits = net.forward(&obs, 1).unwrap().to_vec();
        let mut full = vec![0.0; 4];
        softmax_rows(&logits, 4, &mut full);
        for (a, b) in cached.iter().zip(&full) {
            assert!((a - b).abs() < 1e-5, "step {k}: {cached:?} vs {full:?}");
        }
        assert!((cached.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
    assert!(matches!(
        policy.observe(&[0.0; 3]),
        Err(SacError::LengthMismatch { .. })
    ));
}

#[test]
fn wrong_lengths_are_typed_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut net = Network::new(
        &NetworkConfig::flat(4, vec![4]),
        spec(1, 3),
        2,
        "n",
        &mut rng,
    )
    .unwrap();
    assert!(matches!(
        net.forward(&[0.0; 5], 1),
        Err(SacError::LengthMismatch { .. })
    ));
    net.forward(&[0.0; 18], 1).unwrap();
    assert!(matches!(
        net.backward(&[0.0; 3]),
        Err(SacError::LengthMismatch { .. })
    ));
    let bad = NetworkConfig {
        lstm_hidden: 0,
        ..NetworkConfig::default()
    };
    assert!(matches!(
        bad.validate(),
        Err(SacError::InvalidConfig { .. })
    ));
}
