//! The shipped policies, the integrated one in `policies/default/`, the same method with the
//! pooled-gradient expert in `policies/pooled/`, an actor trained with that expert and a 3 m
//! range image in `policies/pooled-3m/`, its sibling trained on the dynamic scene as well in
//! `policies/pooled-3m-dynamic/`, the weight average of a run with Stop charged in
//! `policies/pooled-3m-wait-avg/`, the Raw Data baseline in `policies/raw/`, the
//! expert-and-raw ablation in `policies/expert-raw/`, and the ensembles of three to eight actors
//! in `policies/pooled-3m-ensemble/`, `policies/pooled-3m-wait-ensemble/`,
//! `policies/pooled-3m-wait-ensemble4/`, `policies/pooled-3m-wait-ensemble8/`,
//! `policies/pooled-3m-shared-ensemble/`, `policies/pooled-3m-paper-schedule-ensemble/`,
//! `policies/pooled-3m-utd2-ensemble/`, its actors behind the peak-goal expert in
//! `policies/pooled-3m-utd2-peak-ensemble/`, three actors trained behind that expert in
//! `policies/pooled-3m-peak-ensemble/`, those six together in
//! `policies/pooled-3m-peak-six-ensemble/` (what `search` runs) and `policies/raw-3m-ensemble/`,
//! load with the public API
//! (gasnav-sac's `load_actor` through gasnav-task's `SacPolicy`), match their recorded tasks'
//! frame shape, and drive a fixed easy episode (S_r 4x4/10; the policy's own expert, raw
//! concentrations or both; the policy's own image settings) deterministically to the source.
#![allow(clippy::unwrap_used, reason = "test helpers")]

use gasnav::expert::{ExpertConfig, GradientConfig};
use gasnav::sac::{ActionSelection, Environment, NetworkConfig, load_actor};
use gasnav::task::{
    EpisodeOutcome, EpisodeSummary, GasSearchEnv, GuidanceMode, SacPolicy, TaskConfig,
    evaluation_seed, preset_config, run_episode,
};
use std::path::{Path, PathBuf};

/// The shipped policies: directory under `policies/` and the guidance mode they read.
const SHIPPED: [(&str, GuidanceMode); 7] = [
    ("default", GuidanceMode::Expert),
    ("pooled", GuidanceMode::Expert),
    ("pooled-3m", GuidanceMode::Expert),
    ("pooled-3m-dynamic", GuidanceMode::Expert),
    ("pooled-3m-wait-avg", GuidanceMode::Expert),
    ("raw", GuidanceMode::RawData),
    ("expert-raw", GuidanceMode::ExpertAndRaw),
];

fn policy_dir(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("policies")
        .join(name)
}

fn network(name: &str) -> NetworkConfig {
    let text = std::fs::read_to_string(policy_dir(name).join("network.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// The evaluation episode the README quotes: `evaluation_seed(SEED_INDEX, EPISODE)` on sr-4x4-10.
const SEED_INDEX: u32 = 0;
const EPISODE: u32 = 0;

/// The sr-4x4-10 preset seen through a shipped policy's images (its `task.toml` `[image]`) and,
/// in a mode with an expert, with the policy's expert (as `evaluate` and `search` run it).
fn easy_config(name: &str, mode: GuidanceMode) -> TaskConfig {
    let mut config = preset_config("sr-4x4-10").unwrap().with_mode(mode);
    let shipped = TaskConfig::from_toml_file(&policy_dir(name).join("task.toml")).unwrap();
    config.image = shipped.image;
    if mode.uses_expert() {
        config.guidance.expert = shipped.guidance.expert;
        config.guidance.max_steps_per_goal = shipped.guidance.max_steps_per_goal;
    }
    config
}

#[test]
fn the_pooled_policies_run_the_pooled_expert_of_configs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/expert-pooled-gradient.toml");
    let file: ExpertConfig = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let pooled = ExpertConfig::Gradient(GradientConfig::pooled());
    assert_eq!(file, pooled);
    for name in [
        "pooled",
        "pooled-3m",
        "pooled-3m-dynamic",
        "pooled-3m-wait-avg",
    ] {
        let shipped = TaskConfig::from_toml_file(&policy_dir(name).join("task.toml")).unwrap();
        assert_eq!(shipped.guidance.expert, pooled, "{name}");
    }
    for name in ["pooled-3m", "pooled-3m-dynamic", "pooled-3m-wait-avg"] {
        let three = TaskConfig::from_toml_file(&policy_dir(name).join("task.toml")).unwrap();
        assert_eq!(three.image.range.max_range_m, 3.0, "{name}");
    }
}

fn run_once(name: &str, mode: GuidanceMode) -> EpisodeSummary {
    let config = easy_config(name, mode);
    let mut env = GasSearchEnv::new(config).unwrap();
    let mut policy = SacPolicy::load(
        name,
        &policy_dir(name).join("actor.safetensors"),
        &network(name),
        env.spec(),
        ActionSelection::Greedy,
    )
    .unwrap();
    run_easy_episode(&mut env, &mut policy)
}

/// The README's easy episode, greedy, with `policy` in `env`.
fn run_easy_episode(env: &mut GasSearchEnv, policy: &mut SacPolicy) -> EpisodeSummary {
    run_episode(
        env,
        policy,
        evaluation_seed(SEED_INDEX, EPISODE),
        ("sr-4x4-10", SEED_INDEX, EPISODE),
        &mut |_| {},
    )
    .unwrap()
}

#[test]
fn shipped_task_config_matches_the_presets_frame_shape() {
    for (name, mode) in SHIPPED {
        check_frame_shape(name, mode);
    }
}

fn check_frame_shape(name: &str, mode: GuidanceMode) {
    let shipped = TaskConfig::from_toml_file(&policy_dir(name).join("task.toml")).unwrap();
    assert_eq!(shipped.guidance.mode, mode, "{name}");
    let shipped_spec = GasSearchEnv::new(shipped).unwrap().spec();
    // Every preset's frame shape (the policy's image settings only rescale values).
    let preset_spec = GasSearchEnv::new(preset_config("sr-4x4-10").unwrap().with_mode(mode))
        .unwrap()
        .spec();
    assert_eq!(shipped_spec, preset_spec);
    assert_eq!(shipped_spec.channels, mode.channels());
    let actor = load_actor(
        policy_dir(name).join("actor.safetensors"),
        &network(name),
        shipped_spec,
        4,
    )
    .unwrap();
    assert_eq!(actor.outputs(), 4);
    // A wrong architecture is a typed error naming the tensor, not a panic.
    let wrong = NetworkConfig::paper();
    assert!(
        load_actor(
            policy_dir(name).join("actor.safetensors"),
            &wrong,
            shipped_spec,
            4
        )
        .is_err()
    );
    // So is a frame with another channel count (a three-channel actor on a two-channel task).
    let other = gasnav::sac::ObservationSpec {
        channels: if shipped_spec.channels == 2 { 3 } else { 2 },
        ..shipped_spec
    };
    assert!(
        load_actor(
            policy_dir(name).join("actor.safetensors"),
            &network(name),
            other,
            4
        )
        .is_err()
    );
}

#[test]
fn shipped_policies_reach_the_source_on_a_fixed_easy_episode_deterministically() {
    for (name, mode) in SHIPPED {
        check_easy_episode(name, mode);
    }
}

fn check_easy_episode(name: &str, mode: GuidanceMode) {
    assert_same_success(name, &run_once(name, mode), &run_once(name, mode));
}

/// Two runs of the easy episode are identical, and they reach the source.
fn assert_same_success(name: &str, a: &EpisodeSummary, b: &EpisodeSummary) {
    assert_eq!(a.outcome, b.outcome);
    assert_eq!(a.steps, b.steps);
    assert_eq!(a.episode_return.to_bits(), b.episode_return.to_bits());
    assert_eq!(a.path_length_m.to_bits(), b.path_length_m.to_bits());
    assert_eq!(
        a.outcome,
        EpisodeOutcome::Success,
        "the shipped policy {name} should find the source of this easy episode: {a:?}"
    );
    assert!(a.final_distance_m < 0.2 + 1e-9, "{a:?}");
    assert!(a.steps < 200);
}

/// The members `policies/<name>/ensemble.toml` names (relative to it), as paths under
/// `policies/`, in voting order.
fn ensemble_members(name: &str) -> Vec<String> {
    #[derive(serde::Deserialize)]
    struct File {
        members: Vec<String>,
    }
    let text = std::fs::read_to_string(policy_dir(name).join("ensemble.toml")).unwrap();
    let file: File = toml::from_str(&text).unwrap();
    file.members
        .iter()
        .map(|m| match m.strip_prefix("../") {
            Some(sibling) => sibling.to_owned(),
            None => format!("{name}/{m}"),
        })
        .collect()
}

/// The expert `policies/<name>/ensemble.toml` runs behind K instead of its members' own, if any.
fn ensemble_expert(name: &str) -> Option<ExpertConfig> {
    #[derive(serde::Deserialize)]
    struct File {
        expert: Option<ExpertConfig>,
    }
    let text = std::fs::read_to_string(policy_dir(name).join("ensemble.toml")).unwrap();
    toml::from_str::<File>(&text).unwrap().expert
}

#[test]
fn the_shipped_peak_ensemble_runs_the_peak_expert_of_configs() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/expert-pooled-peak.toml");
    let file: ExpertConfig = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let peak = ExpertConfig::Gradient(GradientConfig::pooled_peak());
    assert_eq!(file, peak);
    assert_eq!(ensemble_expert("pooled-3m-utd2-peak-ensemble"), Some(peak));
    assert_eq!(ensemble_expert("pooled-3m-peak-six-ensemble"), Some(peak));
    for name in [
        "pooled-3m-utd2-ensemble",
        "pooled-3m-peak-ensemble",
        "raw-3m-ensemble",
    ] {
        assert_eq!(ensemble_expert(name), None, "{name}");
    }
    // The members trained behind it carry it in their own task.
    for member in ["97-peak-avg", "98-peak-avg", "99-peak-avg"] {
        let dir = policy_dir("pooled-3m-peak-ensemble").join(member);
        let task = TaskConfig::from_toml_file(&dir.join("task.toml")).unwrap();
        assert_eq!(task.guidance.expert, peak, "{member}");
    }
}

#[test]
fn the_shipped_ensembles_vote_with_their_members_and_reach_the_source() {
    check_ensemble(
        "pooled-3m-ensemble",
        &["pooled-3m", "pooled-3m-dynamic", "pooled-3m-wait-avg"],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-wait-ensemble",
        &[
            "pooled-3m-wait-avg",
            "pooled-3m-wait-ensemble/66-wait-avg",
            "pooled-3m-wait-ensemble/67-wait-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-wait-ensemble4",
        &[
            "pooled-3m-wait-avg",
            "pooled-3m-wait-ensemble/66-wait-avg",
            "pooled-3m-wait-ensemble/67-wait-avg",
            "pooled-3m-wait-ensemble4/62-wait-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-wait-ensemble8",
        &[
            "pooled-3m-wait-avg",
            "pooled-3m-wait-ensemble/66-wait-avg",
            "pooled-3m-wait-ensemble/67-wait-avg",
            "pooled-3m-wait-ensemble4/62-wait-avg",
            "pooled-3m-wait-ensemble8/68-new-avg",
            "pooled-3m-wait-ensemble8/69-new-avg",
            "pooled-3m-wait-ensemble8/70-new-avg",
            "pooled-3m-wait-ensemble8/71-new-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-shared-ensemble",
        &[
            "pooled-3m-shared-ensemble/75-shared-avg",
            "pooled-3m-shared-ensemble/76-shared-avg",
            "pooled-3m-shared-ensemble/77-shared-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-paper-schedule-ensemble",
        &[
            "pooled-3m-paper-schedule-ensemble/79-sched-avg",
            "pooled-3m-paper-schedule-ensemble/80-sched-avg",
            "pooled-3m-paper-schedule-ensemble/81-sched-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-utd2-ensemble",
        &[
            "pooled-3m-utd2-ensemble/85-utd2-avg",
            "pooled-3m-utd2-ensemble/86-utd2-avg",
            "pooled-3m-utd2-ensemble/87-utd2-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-utd2-peak-ensemble",
        &[
            "pooled-3m-utd2-ensemble/85-utd2-avg",
            "pooled-3m-utd2-ensemble/86-utd2-avg",
            "pooled-3m-utd2-ensemble/87-utd2-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-peak-ensemble",
        &[
            "pooled-3m-peak-ensemble/97-peak-avg",
            "pooled-3m-peak-ensemble/98-peak-avg",
            "pooled-3m-peak-ensemble/99-peak-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "pooled-3m-peak-six-ensemble",
        &[
            "pooled-3m-peak-ensemble/97-peak-avg",
            "pooled-3m-peak-ensemble/98-peak-avg",
            "pooled-3m-peak-ensemble/99-peak-avg",
            "pooled-3m-utd2-ensemble/85-utd2-avg",
            "pooled-3m-utd2-ensemble/86-utd2-avg",
            "pooled-3m-utd2-ensemble/87-utd2-avg",
        ],
        GuidanceMode::Expert,
    );
    check_ensemble(
        "raw-3m-ensemble",
        &[
            "raw-3m-ensemble/34-raw",
            "raw-3m-ensemble/35-raw",
            "raw-3m-ensemble/44-raw",
        ],
        GuidanceMode::RawData,
    );
}

fn check_ensemble(name: &str, want: &[&str], mode: GuidanceMode) {
    let members = ensemble_members(name);
    assert_eq!(members, want, "{name}");
    // The members read the same frame: their tasks' images and guidance agree, but for the
    // experts an ensemble's own expert replaces.
    let deployed = ensemble_expert(name);
    let tasks: Vec<TaskConfig> = members
        .iter()
        .map(|m| {
            let mut task = TaskConfig::from_toml_file(&policy_dir(m).join("task.toml")).unwrap();
            if let Some(expert) = &deployed {
                task.guidance.expert = *expert;
                task.guidance.max_steps_per_goal = None;
            }
            task
        })
        .collect();
    for task in &tasks[1..] {
        assert_eq!(task.image, tasks[0].image, "{name}");
        assert_eq!(task.guidance, tasks[0].guidance, "{name}");
    }
    assert_eq!(tasks[0].guidance.mode, mode, "{name}");
    assert_eq!(tasks[0].image.range.max_range_m, 3.0, "{name}");
    let run = || {
        let mut config = easy_config(&members[0], mode);
        if let Some(expert) = ensemble_expert(name) {
            config.guidance.expert = expert;
            config.guidance.max_steps_per_goal = None;
        }
        let mut env = GasSearchEnv::new(config).unwrap();
        let actors = members
            .iter()
            .map(|m| {
                load_actor(
                    policy_dir(m).join("actor.safetensors"),
                    &network(m),
                    env.spec(),
                    4,
                )
                .unwrap()
            })
            .collect();
        let mut policy = SacPolicy::ensemble(name, actors, ActionSelection::Greedy).unwrap();
        assert_eq!(policy.members(), want.len());
        run_easy_episode(&mut env, &mut policy)
    };
    assert_same_success(name, &run(), &run());
}
