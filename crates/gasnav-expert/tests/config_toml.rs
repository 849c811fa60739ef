//! Configs load from TOML, default to the documented values, and reject unknown fields.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test code: a failed unwrap is a failed test"
)]

use gasnav_expert::{CauchyStep, ExpertConfig, GfoaConfig, SurgeCastConfig};

#[test]
fn expert_config_round_trips_through_toml() {
    let text = r#"
kind = "gfoa"
max_step_m = 0.8
cauchy_step = "signed"
reverse_learning = false
"#;
    let cfg: ExpertConfig = toml::from_str(text).unwrap();
    let ExpertConfig::Gfoa(g) = cfg else {
        panic!("wrong kind: {cfg:?}")
    };
    assert_eq!(g.max_step_m, 0.8);
    assert_eq!(g.cauchy_step, CauchyStep::Signed);
    assert!(!g.reverse_learning);
    assert_eq!(g.stall_proposals, GfoaConfig::default().stall_proposals);
    let back: ExpertConfig = toml::from_str(&toml::to_string(&cfg).unwrap()).unwrap();
    assert_eq!(back, cfg);
}

#[test]
fn every_kind_parses_and_unknown_fields_fail() {
    for kind in [
        "oracle",
        "run_and_tumble",
        "braitenberg",
        "surge_cast",
        "gradient",
    ] {
        let cfg: ExpertConfig = toml::from_str(&format!("kind = \"{kind}\"")).unwrap();
        assert!(cfg.validate().is_ok());
    }
    assert!(toml::from_str::<ExpertConfig>("kind = \"gfoa\"\nmax_stepp_m = 1.0").is_err());
    let s: SurgeCastConfig = toml::from_str("detection_threshold = 0.05").unwrap();
    assert_eq!(s.detection_threshold, 0.05);
    let bad: ExpertConfig = toml::from_str("kind = \"surge_cast\"\ncast_growth = 0.5").unwrap();
    assert!(bad.validate().is_err());
}
