//! Public-API tests of the environment: success, collision, determinism, the Gymnasium contract.
#![allow(clippy::unwrap_used, reason = "test helpers outside #[test] functions")]

use gasnav_expert::ExpertConfig;
use gasnav_sac::Environment;
use gasnav_sim::{Action, Pose2, SceneConfig};
use gasnav_task::{
    EpisodeOutcome, GasSearchEnv, GuidanceMode, Policy, PolicyInput, SensorNoiseConfig, TaskConfig,
    TaskError, TraditionPolicy, VfhConfig, run_episode,
};

/// An empty 4 x 4 m room with the oracle as the expert.
fn empty_room_oracle() -> TaskConfig {
    TaskConfig {
        name: "empty-4x4".into(),
        scene: SceneConfig {
            obstacle_count: 0,
            min_start_source_distance_m: 2.0,
            ..SceneConfig::random(4.0, 0)
        },
        ..TaskConfig::default()
    }
    .with_expert(ExpertConfig::Oracle)
}

#[test]
fn oracle_and_tradition_succeed_in_an_empty_room() {
    let mut env = GasSearchEnv::new(empty_room_oracle()).unwrap();
    let mut policy = TraditionPolicy::new(VfhConfig::default()).unwrap();
    for seed in 0..5 {
        let summary =
            run_episode(&mut env, &mut policy, seed, ("empty", 0, 0), &mut |_| {}).unwrap();
        assert_eq!(
            summary.outcome,
            EpisodeOutcome::Success,
            "seed {seed}: {summary:?}"
        );
        assert!(summary.final_distance_m < 0.2);
        assert!(summary.initial_distance_m >= 2.0);
        // 0.0825 m per forward step: at least the straight-line distance in steps.
        assert!(f64::from(summary.steps) >= summary.initial_distance_m / 0.0826);
        assert!(summary.episode_return > 0.0, "{summary:?}");
    }
}

#[test]
fn success_reward_is_added_to_the_step_that_reaches_the_source_only() {
    let rewards = |bonus: f64| {
        let mut config = empty_room_oracle();
        config.episode.success_reward = bonus;
        let mut env = GasSearchEnv::new(config).unwrap();
        let mut policy = TraditionPolicy::new(VfhConfig::default()).unwrap();
        env.reset(2).unwrap();
        policy.reset(2);
        let mut out = Vec::new();
        while env.is_running() {
            let action = policy.act(&PolicyInput::from_env(&env).unwrap()).unwrap();
            out.push(env.step(action.index()).unwrap().reward);
        }
        assert_eq!(env.info().outcome, Some(EpisodeOutcome::Success));
        out
    };
    let (plain, paid) = (rewards(0.0), rewards(7.0));
    assert_eq!(plain.len(), paid.len());
    let (last_plain, last_paid) = (plain[plain.len() - 1], paid[paid.len() - 1]);
    assert_eq!(plain[..plain.len() - 1], paid[..paid.len() - 1]);
    assert!(
        (last_paid - last_plain - 7.0).abs() < 1e-5,
        "{last_plain} {last_paid}"
    );
    let mut bad = empty_room_oracle();
    bad.episode.success_reward = f64::NAN;
    assert!(GasSearchEnv::new(bad).is_err());
}

#[test]
fn wait_reward_charges_stop_steps_only() {
    // Stop, turn, stop, drive: the wait term is paid on the two Stop steps and nowhere else.
    let actions = [
        Action::Stop,
        Action::TurnLeft,
        Action::Stop,
        Action::Forward,
    ];
    let terms = |wait_reward: f64| {
        let mut config = empty_room_oracle();
        config.reward.wait_reward = wait_reward;
        let mut env = GasSearchEnv::new(config).unwrap();
        env.reset(3).unwrap();
        actions
            .iter()
            .map(|a| {
                env.step(a.index()).unwrap();
                env.info().reward.unwrap()
            })
            .collect::<Vec<_>>()
    };
    let (plain, charged) = (terms(0.0), terms(-0.25));
    for ((action, p), c) in actions.iter().zip(&plain).zip(&charged) {
        let stop = *action == Action::Stop;
        assert_eq!((p.waited, c.waited), (stop, stop), "{action:?}");
        assert_eq!(p.wait, 0.0);
        assert_eq!(c.wait, if stop { -0.25 } else { 0.0 });
        assert_eq!(c.total, if stop { p.total - 0.25 } else { p.total });
    }
    let mut bad = empty_room_oracle();
    bad.reward.wait_reward = 0.5;
    assert!(GasSearchEnv::new(bad).is_err());
}

#[test]
fn driving_into_a_wall_collides_with_r_collision() {
    let config = empty_room_oracle();
    let r_collision = config.reward.collision_reward;
    let mut env = GasSearchEnv::new(config).unwrap();
    // Face the +x wall from 0.5 m away: 2 m room half-width minus 1.5 m.
    env.reset_with_start(3, Pose2::new(1.5, 0.0, 0.0)).unwrap();
    let mut last = None;
    for _ in 0..40 {
        let out = env.step(Action::Forward.index()).unwrap();
        last = Some(out);
        if out.done() {
            break;
        }
    }
    let out = last.unwrap();
    assert!(out.terminated && !out.truncated, "{out:?}");
    let info = env.info();
    assert_eq!(info.outcome, Some(EpisodeOutcome::Collision));
    assert!(info.collided);
    let terms = info.reward.unwrap();
    assert!(terms.collision);
    assert_eq!(terms.obstacle, r_collision);
    assert!(out.reward < -4.0, "{out:?}");
    // The wall is 0.5 m away minus the footprint's front: about 5 forward steps of 0.0825 m.
    assert!(info.step <= 6, "collided after {} steps", info.step);
    assert!(matches!(env.step(0), Err(TaskError::EpisodeOver { .. })));
}

#[test]
fn reverse_is_executed_by_action_but_has_no_agent_index() {
    let mut env = GasSearchEnv::new(empty_room_oracle()).unwrap();
    env.reset_with_start(3, Pose2::new(0.0, 0.0, 0.0)).unwrap();
    assert!(matches!(
        env.step(Action::Reverse.index()),
        Err(TaskError::InvalidAction {
            action: 4,
            num_actions: 4
        })
    ));
    env.step_action(Action::Reverse).unwrap();
    let info = env.info();
    // Forward's 0.0825 m per step, backwards.
    assert!((info.pose.x_m + 0.0825).abs() < 1e-6, "{:?}", info.pose);
    assert!(info.pose.y_m.abs() < 1e-9 && info.pose.yaw_rad.abs() < 1e-9);
    assert_eq!(info.action, Some(Action::Reverse));
    assert_eq!(info.step, 1);
}

fn run_actions(seed: u64, config: &TaskConfig) -> (Vec<u64>, Vec<u32>, Vec<u32>) {
    let mut env = GasSearchEnv::new(config.clone()).unwrap();
    env.reset(seed).unwrap();
    let mut traj = Vec::new();
    let mut rewards = Vec::new();
    let mut frames = Vec::new();
    let push_frame = |env: &GasSearchEnv, frames: &mut Vec<u32>| {
        frames.extend(env.frame().iter().map(|v| v.to_bits()));
    };
    push_frame(&env, &mut frames);
    for k in 0..60usize {
        // A fixed, varied action sequence.
        let a = [0, 0, 1, 0, 2, 0, 0, 3][k % 8];
        let out = env.step(a).unwrap();
        let p = env.info().pose;
        traj.extend([p.x_m.to_bits(), p.y_m.to_bits(), p.yaw_rad.to_bits()]);
        let g = env.info().goal;
        traj.extend([g.x.to_bits(), g.y.to_bits()]);
        rewards.push(out.reward.to_bits());
        push_frame(&env, &mut frames);
        if out.done() {
            break;
        }
    }
    (traj, rewards, frames)
}

#[test]
fn same_seed_gives_a_bitwise_identical_episode() {
    // GFOA (stochastic) in the dynamic scene (moving obstacles).
    let config = gasnav_task::preset_config("sd-4x4-10").unwrap();
    let a = run_actions(11, &config);
    let b = run_actions(11, &config);
    assert_eq!(a, b);
    let c = run_actions(12, &config);
    assert_ne!(a.0, c.0, "another seed must give another episode");
}

#[test]
fn gymnasium_contract() {
    let config = empty_room_oracle();
    let mut env = GasSearchEnv::new(config).unwrap();
    assert!(matches!(env.step(0), Err(TaskError::NotReset)));
    env.reset(1).unwrap();
    let spec = env.spec();
    assert_eq!(
        (spec.channels, spec.height, spec.width, spec.history),
        (2, 16, 180, 3)
    );
    assert_eq!(env.frame().len(), spec.frame_len());
    assert!(matches!(
        env.step(4),
        Err(TaskError::InvalidAction {
            action: 4,
            num_actions: 4
        })
    ));
    let mut steps = 0;
    loop {
        let out = env.step(Action::Stop.index()).unwrap();
        steps += 1;
        assert_eq!(env.frame().len(), spec.frame_len());
        assert!(
            env.frame()
                .iter()
                .all(|v| v.is_finite() && (0.0..=1.0).contains(v))
        );
        if out.done() {
            assert!(out.truncated && !out.terminated);
            break;
        }
    }
    assert_eq!(steps, 200);
    assert_eq!(env.info().outcome, Some(EpisodeOutcome::Timeout));
    assert!(matches!(
        env.step(0),
        Err(TaskError::EpisodeOver { steps: 200 })
    ));
    env.reset(2).unwrap();
    assert_eq!(env.frame().len(), spec.frame_len());
    env.step(0).unwrap();
}

#[test]
fn raw_data_and_navigation_modes_run() {
    for mode in [GuidanceMode::RawData, GuidanceMode::NavigationOnly] {
        let config = gasnav_task::preset_config("sr-4x4-10")
            .unwrap()
            .with_mode(mode);
        let mut env = GasSearchEnv::new(config).unwrap();
        env.reset(5).unwrap();
        assert_eq!(env.info().goal, env.info().source);
        let n = env.spec().height * env.spec().width;
        let second = &env.frame()[n..];
        if mode == GuidanceMode::RawData {
            assert!(
                second.iter().any(|&v| v > 0.0),
                "concentration image is blank"
            );
            assert!(env.info().concentration > 0.0);
        } else {
            assert_eq!(env.info().concentration, 0.0);
        }
        env.step(0).unwrap();
    }
}

/// Expert-and-raw frames are the expert frame's E and K followed by the Raw Data frame's
/// concentration image, step for step; the source as reward goal changes the reward only.
#[test]
fn expert_and_raw_frames_stack_k_and_the_concentration_image() {
    let base = gasnav_task::preset_config("sr-4x4-10").unwrap();
    let envs = [
        GuidanceMode::Expert,
        GuidanceMode::RawData,
        GuidanceMode::ExpertAndRaw,
    ]
    .map(|mode| GasSearchEnv::new(base.clone().with_mode(mode)).unwrap());
    let [mut expert, mut raw, mut both] = envs;
    let mut source_paid = GasSearchEnv::new({
        let mut c = base.with_mode(GuidanceMode::ExpertAndRaw);
        c.guidance.reward_goal = gasnav_task::RewardGoal::Source;
        c
    })
    .unwrap();
    assert_eq!(both.spec().channels, 3);
    assert_eq!(both.frame().len(), 3 * expert.frame().len() / 2);
    let n = both.spec().height * both.spec().width;
    let mut rewards_differ = false;
    for env in [&mut expert, &mut raw, &mut both, &mut source_paid] {
        env.reset(7).unwrap();
    }
    for t in 0..12 {
        assert_eq!(&both.frame()[..2 * n], expert.frame(), "E and K, step {t}");
        assert_eq!(
            &both.frame()[2 * n..],
            &raw.frame()[n..],
            "ring image, step {t}"
        );
        assert_eq!(source_paid.frame(), both.frame(), "step {t}");
        assert_eq!(both.info().goal, expert.info().goal, "step {t}");
        let action = [0, 0, 1, 0, 2, 0][t % 6];
        let r = both.step(action).unwrap();
        let r_source = source_paid.step(action).unwrap();
        expert.step(action).unwrap();
        raw.step(action).unwrap();
        rewards_differ |= r.reward != r_source.reward;
        if r.terminated || r.truncated {
            break;
        }
    }
    assert!(rewards_differ, "the reward goal made no difference");
}

#[test]
fn policy_input_requires_reset() {
    let env = GasSearchEnv::new(empty_room_oracle()).unwrap();
    assert!(matches!(
        PolicyInput::from_env(&env),
        Err(TaskError::NotReset)
    ));
    let mut p = TraditionPolicy::new(VfhConfig::default()).unwrap();
    p.reset(0);
    assert_eq!(p.name(), "tradition");
}

#[test]
fn every_plume_model_runs_in_the_environment() {
    use gasnav_plume::{FilamentConfig, WindPlumeConfig};
    use gasnav_task::{GridModelConfig, PlumeModelConfig};
    let models = [
        PlumeModelConfig::WindPlume(WindPlumeConfig::default()),
        PlumeModelConfig::Filament(FilamentConfig::default()),
        PlumeModelConfig::Grid(GridModelConfig {
            cell_size_m: 0.1,
            ..GridModelConfig::default()
        }),
    ];
    for plume in models {
        let mut config = gasnav_task::preset_config("sr-4x4-10").unwrap();
        config.plume = plume.clone();
        config.lidar.columns = 360;
        let mut env = GasSearchEnv::new(config).unwrap();
        env.reset(21).unwrap();
        let mut readings = 0.0;
        for _ in 0..10 {
            let out = env.step(Action::TurnLeft.index()).unwrap();
            let info = env.info();
            assert!(info.concentration.is_finite() && info.concentration >= 0.0);
            assert!(info.ring.iter().all(|r| r.concentration.is_finite()));
            readings += info.concentration + info.ring.iter().map(|r| r.concentration).sum::<f64>();
            assert!(info.goal.x.is_finite() && info.goal.y.is_finite());
            if out.done() {
                break;
            }
        }
        let field = env.field().expect("a gas field in expert mode");
        // The plume advanced with the control period.
        let steps = f64::from(env.info().step);
        assert!((field.time_s() - 0.5 * steps).abs() < 1e-9, "{plume:?}");
        let source = env.info().source;
        let z = env.config().sensors.height_m;
        match plume {
            // The default wind blows along +x: 0.3 m downwind of the source there is gas.
            PlumeModelConfig::WindPlume(_) => {
                let p = nalgebra::Point3::new(source.x + 0.3, source.y, z);
                assert!(field.concentration(&p) > 0.0);
            }
            // Diffusion reaches every free cell: the source cell and the robot read gas.
            PlumeModelConfig::Grid(_) => {
                let p = nalgebra::Point3::new(source.x, source.y, z);
                assert!(field.concentration(&p) > 0.0);
                assert!(readings > 0.0);
            }
            _ => {}
        }
    }
}

#[test]
fn sensor_noise_is_seeded_non_negative_and_off_by_default() {
    let readings = |noise: SensorNoiseConfig, seed: u64| {
        let mut config = gasnav_task::preset_config("sr-4x4-10").unwrap();
        config.sensor_noise = noise;
        let mut env = GasSearchEnv::new(config).unwrap();
        env.reset(seed).unwrap();
        let mut out = vec![env.info().source.x, env.info().source.y];
        for _ in 0..5 {
            let info = env.info();
            out.push(info.concentration);
            out.extend(info.ring.iter().map(|r| r.concentration));
            if !env.is_running() {
                break;
            }
            env.step(Action::TurnLeft.index()).unwrap();
        }
        out
    };
    let ideal = readings(SensorNoiseConfig::default(), 3);
    let noise = SensorNoiseConfig {
        std: 0.05,
        relative_std: 0.1,
    };
    let noisy = readings(noise, 3);
    assert_eq!(noisy, readings(noise, 3), "same seed, same noise");
    assert_ne!(noisy, readings(noise, 4));
    assert_eq!(ideal.len(), noisy.len());
    assert!(noisy[2..].iter().all(|&c| c.is_finite() && c >= 0.0));
    let differ = ideal.iter().zip(&noisy).filter(|(a, b)| a != b).count();
    assert!(
        differ > ideal.len() / 2,
        "{differ} of {} readings noisy",
        ideal.len()
    );
    // The noise has its own stream: the scene, the pose and the exact field are untouched.
    let mean_abs = ideal
        .iter()
        .zip(&noisy)
        .map(|(a, b)| (a - b).abs())
        .sum::<f64>()
        / ideal.len() as f64;
    assert!(mean_abs < 0.2, "{mean_abs}");
    for bad in [-0.1, f64::NAN, f64::INFINITY] {
        for noise in [
            SensorNoiseConfig {
                std: bad,
                relative_std: 0.0,
            },
            SensorNoiseConfig {
                std: 0.0,
                relative_std: bad,
            },
        ] {
            let config = TaskConfig {
                sensor_noise: noise,
                ..TaskConfig::default()
            };
            assert!(matches!(
                GasSearchEnv::new(config),
                Err(TaskError::InvalidConfig { .. })
            ));
        }
    }
}

/// Test episode 1 of seed index 1 on S_r 4x4/30 starts, on the old scenes, in a pocket that no
/// sequence of actions leaves (the robot cannot reverse and pivots about a wheel; it parks
/// there for 200 steps behind the shield). With `start_escape_steps` (the default) that start
/// is redrawn and the rest of the scene is kept; with 0 it is the old scene.
#[test]
fn a_start_the_robot_cannot_leave_is_redrawn() {
    use gasnav_sim::EscapeCheck;
    use gasnav_task::{START_ESCAPE_STEPS, evaluation_seed, preset_config};
    let seed = evaluation_seed(1, 1);
    let mut kept = preset_config("sr-4x4-30").unwrap();
    kept.episode.start_escape_steps = 0;
    let redrawn = preset_config("sr-4x4-30").unwrap();
    assert_eq!(redrawn.episode.start_escape_steps, START_ESCAPE_STEPS);
    let mut old = GasSearchEnv::new(kept).unwrap();
    let mut new = GasSearchEnv::new(redrawn).unwrap();
    old.reset(seed).unwrap();
    new.reset(seed).unwrap();
    let (old_world, new_world) = (old.world().unwrap(), new.world().unwrap());
    let check = EscapeCheck::new(
        old_world.robot(),
        old_world.config(),
        START_ESCAPE_STEPS as usize,
    )
    .unwrap();
    let leaves = |w: &gasnav_sim::World| check.can_leave(w.room(), w.obstacles(), &w.pose());
    assert!(!leaves(old_world), "{:?}", old_world.pose());
    assert!(leaves(new_world), "{:?}", new_world.pose());
    assert_ne!(old_world.pose(), new_world.pose());
    assert_eq!(old_world.obstacles(), new_world.obstacles());
    // Every other scene is the old one, bit for bit: episode 0 starts where it always did.
    for e in [0, 2] {
        old.reset(evaluation_seed(1, e)).unwrap();
        new.reset(evaluation_seed(1, e)).unwrap();
        assert_eq!(
            old.world().unwrap().pose(),
            new.world().unwrap().pose(),
            "episode {e}"
        );
    }
}

/// With `reward_distance = "geodesic"` the frames and the episode are those of the straight
/// reward, step for step; the guide terms add up to the decrease of the shortest free path to
/// the source over the episode (the terms telescope), which the straight terms do not.
#[test]
fn geodesic_reward_changes_the_reward_only_and_telescopes_along_the_path() {
    use gasnav_sim::PathField;
    use gasnav_task::{PATH_CELL_M, RewardDistance, RewardGoal};
    let mut base = gasnav_task::preset_config("sr-4x4-30").unwrap();
    base.guidance.reward_goal = RewardGoal::Source;
    let mut geodesic_config = base.clone();
    geodesic_config.guidance.reward_distance = RewardDistance::Geodesic;
    let mut straight = GasSearchEnv::new(base).unwrap();
    let mut geodesic = GasSearchEnv::new(geodesic_config.clone()).unwrap();
    let mut rewards_differ = false;
    let mut telescoped = 0;
    for seed in 0..4 {
        straight.reset(seed).unwrap();
        geodesic.reset(seed).unwrap();
        let world = geodesic.world().unwrap();
        let grid = world
            .occupancy(PATH_CELL_M, geodesic_config.reward.robot_radius_m)
            .unwrap();
        let field = PathField::new(grid, &world.source()).unwrap();
        let start = field.length_m(&geodesic.info().pose.position());
        let mut guide_sum = 0.0;
        let mut every_step_along_the_path = true;
        for t in 0..40 {
            assert_eq!(straight.frame(), geodesic.frame(), "seed {seed}, step {t}");
            let action = [0, 0, 0, 1, 0, 0, 2, 0][t % 8];
            let a = straight.step(action).unwrap();
            let b = geodesic.step(action).unwrap();
            assert_eq!(
                (a.terminated, a.truncated),
                (b.terminated, b.truncated),
                "seed {seed}, step {t}"
            );
            rewards_differ |= a.reward != b.reward;
            let terms = geodesic.info().reward.unwrap();
            guide_sum += terms.guide;
            every_step_along_the_path &=
                !terms.goal_reached && field.length_m(&geodesic.info().pose.position()).is_some();
            if b.terminated || b.truncated {
                break;
            }
        }
        let end = field.length_m(&geodesic.info().pose.position());
        if let (Some(start), Some(end), true) = (start, end, every_step_along_the_path) {
            let gain = geodesic_config.reward.guide_gain;
            approx::assert_abs_diff_eq!(guide_sum, gain * (start - end), epsilon = 1e-9);
            telescoped += 1;
        }
    }
    assert!(telescoped >= 2, "only {telescoped} episodes checked");
    assert!(rewards_differ, "the path reward made no difference");
}
