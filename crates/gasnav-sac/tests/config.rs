//! Configs load from TOML, default to the paper, and reject nonsense.

use gasnav_sac::{NetworkConfig, Residual, SacConfig, SacError, SacVariant, TrainerConfig};

#[test]
fn defaults_are_the_papers_values() {
    let c = SacConfig::default();
    assert_eq!(c.variant, SacVariant::Paper);
    assert_eq!((c.gamma, c.alpha, c.batch_size), (0.99, 0.02, 32));
    assert_eq!((c.lr_actor, c.lr_q, c.lr_v), (5e-6, 1e-6, 5e-4));
    assert_eq!(TrainerConfig::default().replay_capacity, 3000);
    let p = NetworkConfig::paper();
    assert_eq!(
        (p.lstm_hidden, p.head_hidden.clone()),
        (1024, vec![512, 256])
    );
    assert!(
        matches!(p.residual, Residual::Projection(s) if s.kernel == [16, 9] && s.stride == [3, 9])
    );
}

#[test]
fn toml_round_trip_and_partial_files() {
    let c = TrainerConfig {
        sac: SacConfig::modern(),
        ..TrainerConfig::default()
    };
    let text = toml::to_string(&c).unwrap();
    let back: TrainerConfig = toml::from_str(&text).unwrap();
    assert_eq!(c, back);
    let partial: TrainerConfig = toml::from_str(
        "warmup_steps = 2000\ngradient_steps = 2\n[sac]\nvariant = \"modern\"\nthreads = 2\n[sac.network]\nlstm_hidden = 256\n",
    )
    .unwrap();
    assert_eq!(partial.warmup_steps, 2000);
    assert_eq!(partial.sac.variant, SacVariant::Modern);
    assert_eq!(partial.sac.network.lstm_hidden, 256);
    assert_eq!(partial.sac.network.convs, NetworkConfig::default().convs);
    assert!(toml::from_str::<TrainerConfig>("warmup = 3").is_err());
}

#[test]
fn validate_names_the_bad_field() {
    let bad = |f: fn(&mut SacConfig)| {
        let mut c = SacConfig::default();
        f(&mut c);
        match c.validate() {
            Err(SacError::InvalidConfig { field, .. }) => field,
            other => panic!("expected an error, got {other:?}"),
        }
    };
    assert_eq!(bad(|c| c.gamma = 1.5), "gamma");
    assert_eq!(bad(|c| c.alpha = 0.0), "alpha");
    assert_eq!(
        bad(|c| c.target_entropy_ratio = 1.0),
        "target_entropy_ratio"
    );
    assert_eq!(bad(|c| c.tau = 0.0), "tau");
    assert_eq!(bad(|c| c.batch_size = 0), "batch_size");
    assert_eq!(bad(|c| c.lr_q = f32::NAN), "lr_q");
    assert_eq!(bad(|c| c.threads = 0), "threads");
    assert_eq!(bad(|c| c.adam.beta1 = 1.0), "adam.beta1");
    let t = TrainerConfig {
        update_every: 0,
        ..TrainerConfig::default()
    };
    assert!(
        matches!(t.validate(), Err(SacError::InvalidConfig { field, .. }) if field == "update_every")
    );
}

#[test]
fn configs_written_before_the_shared_encoder_field_still_load() {
    // A checkpoint's `trainer_config` JSON from before `shared_encoder` existed.
    let mut json = serde_json::to_value(TrainerConfig::default()).unwrap();
    let removed = json["sac"]
        .as_object_mut()
        .unwrap()
        .remove("shared_encoder");
    assert_eq!(removed, Some(serde_json::Value::Bool(false)));
    let back: TrainerConfig = serde_json::from_value(json).unwrap();
    assert_eq!(back, TrainerConfig::default());
    assert!(!back.sac.shared_encoder);
    let on: SacConfig = toml::from_str("shared_encoder = true").unwrap();
    assert!(on.shared_encoder);
}
