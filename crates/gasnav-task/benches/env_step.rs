//! Environment steps per second and the cost of each stage of a step.
//!
//! `env_step/<preset>`: one `GasSearchEnv::step` (world + plume + sensors + reward + goal
//! schedule + 16 x 1800 scan + encoding), resets excluded from the timing. The robot alternates
//! left and right turns so episodes rarely end; `env_step/sc-4x4-30_path_guidance` is S_c's
//! step with path guidance (`guidance.path_inflation_m` = 0.12). `stage/*`: each stage alone on the same
//! scene: LiDAR scan (with points, and ranges only as the environment runs it), E + K encoding
//! (from points, from the organised ranges, and with the precomputed plan the environment
//! uses), plume (ring + centre read + advance), GFOA proposal,
//! reward, the Tradition (VFH+) decision, and the safety shield over a greedy policy.
//! `policy_decision/sac_lite_<n>`: one decision of a trained-policy ensemble of `n` actors of
//! the shipped lite network on the shipped frame (2 x 16 x 180 x 4 frames, 360 LiDAR
//! columns); `n` = 1, 3, 4 and 8, the sizes of the shipped single actors and ensembles.
//!
//! `GASNAV_CPU_PROBE=1` first prints the **CPU time** of a step and of each stage for S_r 4x4/30,
//! S_r 8x8/120 and S_d 4x4/10 (this thread's run time from `/proc/thread-self/schedstat`, ns
//! resolution; resets excluded): unlike criterion's wall time it does not count the time other
//! processes hold the core, so it stays meaningful on a shared machine. The shield is also
//! timed over consecutive scans of one episode, with and without its scan memory.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stderr,
    reason = "benchmark setup and report"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_encode::{
    GuidanceEncoder, OrganizedRangeEncoder, OrganizedScanGeometry, RangeImageEncoder,
};
use gasnav_expert::{ExpertConfig, GasObservation, RingSample};
use gasnav_plume::{ConcentrationField, GaussianSourceConfig, IsotropicGaussian, SensorRing};
use gasnav_reward::{Reward, RewardInput};
use gasnav_sac::{ActionSelection, Environment, Network, NetworkConfig};
use gasnav_sim::{FastCaster, LidarCaster, LidarScan, RobotModel, Scene, World};
use gasnav_task::{
    FootprintGuard, GasSearchEnv, GreedyPolicy, Policy, PolicyInput, SacPolicy, ShieldConfig,
    Shielded, TaskConfig, TraditionPolicy, evaluation_seed, preset_config,
};
use nalgebra::{Point2, Point3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::{Duration, Instant};

fn env_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_step");
    // Path guidance's cost: the same S_c steps with and without it.
    for (name, label, path_m) in [
        ("sr-4x4-30", "sr-4x4-30", 0.0),
        ("sr-8x8-120", "sr-8x8-120", 0.0),
        ("sc-4x4-30", "sc-4x4-30", 0.0),
        ("sc-4x4-30", "sc-4x4-30_path_guidance", 0.12),
    ] {
        let mut config = preset_config(name).unwrap();
        config.guidance.path_inflation_m = path_m;
        let mut env = GasSearchEnv::new(config).unwrap();
        let mut episode = 0;
        env.reset(evaluation_seed(0, episode)).unwrap();
        let mut k = 0usize;
        group.bench_function(label, |b| {
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                for _ in 0..iters {
                    let action = if k.is_multiple_of(2) { 1 } else { 2 };
                    k += 1;
                    let t = Instant::now();
                    let out = env.step(action).unwrap();
                    total += t.elapsed();
                    if out.done() {
                        episode += 1;
                        env.reset(evaluation_seed(0, episode)).unwrap();
                    }
                }
                total
            });
        });
    }
    group.finish();
}

fn stages(c: &mut Criterion) {
    let config = preset_config("sr-4x4-30").unwrap();
    let scene = Scene::generate(&config.scene, 7).unwrap();
    let robot = RobotModel::burger().unwrap();
    let world = World::new(robot, scene.clone(), config.world.clone()).unwrap();
    let mut caster = FastCaster::new();
    let mut scan = LidarScan::new(&config.lidar).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut group = c.benchmark_group("stage");
    group.bench_function("scan_16x1800", |b| {
        b.iter(|| {
            black_box(world.scan(&mut caster, &mut scan, &mut rng).unwrap().len());
        });
    });
    group.bench_function("scan_16x1800_ranges_only", |b| {
        b.iter(|| {
            gasnav_sim::scan_with(
                &mut caster,
                world.room(),
                world.obstacles(),
                black_box(&world.map_from_velodyne()),
                &mut scan,
                &mut rng,
            )
            .unwrap();
        });
    });
    let points = world
        .scan(&mut caster, &mut scan, &mut rng)
        .unwrap()
        .to_vec();
    let range = RangeImageEncoder::new(config.image.range.clone()).unwrap();
    let guidance =
        GuidanceEncoder::new(config.image.guidance.clone(), &config.image.range).unwrap();
    let n = range.image_len();
    let mut frame = vec![0.0_f32; 2 * n];
    let pose = world.pose().to_isometry2();
    let goal = Point2::new(1.0, 0.5);
    group.bench_function("encode_e_and_k", |b| {
        b.iter(|| {
            let (e, k) = frame.split_at_mut(n);
            range.encode(black_box(&points), e).unwrap();
            guidance.encode(&pose, &goal, k).unwrap();
        });
    });
    let geometry = OrganizedScanGeometry {
        channels: config.lidar.channels,
        columns: config.lidar.columns,
        min_elevation_rad: config.lidar.min_elevation_rad,
        max_elevation_rad: config.lidar.max_elevation_rad,
        azimuth_start_rad: -std::f64::consts::PI,
    };
    let ranges = scan.ranges_m().to_vec();
    group.bench_function("encode_e_organized_and_k", |b| {
        b.iter(|| {
            let (e, k) = frame.split_at_mut(n);
            range
                .encode_organized(black_box(&ranges), &geometry, e)
                .unwrap();
            guidance.encode(&pose, &goal, k).unwrap();
        });
    });
    let mut planned = OrganizedRangeEncoder::new(&range, &geometry).unwrap();
    group.bench_function("encode_e_planned_and_k", |b| {
        b.iter(|| {
            let (e, k) = frame.split_at_mut(n);
            planned.encode(black_box(&ranges), e).unwrap();
            guidance.encode(&pose, &goal, k).unwrap();
        });
    });
    let gaussian = GaussianSourceConfig {
        sigma_m: 2.0,
        ..GaussianSourceConfig::default()
    };
    let mut field = IsotropicGaussian::new(
        gaussian,
        Point3::new(scene.source.x, scene.source.y, config.sensors.height_m),
    )
    .unwrap();
    let ring = SensorRing::new(config.sensors).unwrap();
    let mut samples = Vec::with_capacity(config.sensors.count);
    let centre = world.pose().position();
    group.bench_function("plume_ring_and_advance", |b| {
        b.iter(|| {
            field.advance(0.5).unwrap();
            let c0 = ring.read_center(&field, &centre);
            ring.sample(&field, &centre, 0.3, &mut samples).unwrap();
            black_box((c0, samples.len()));
        });
    });
    let c0 = ring.read_center(&field, &centre);
    let expert_ring: Vec<RingSample> = samples
        .iter()
        .map(|s| RingSample::new(Point2::new(s.position_m.x, s.position_m.y), s.concentration))
        .collect();
    let mut expert = ExpertConfig::default().build(3).unwrap();
    group.bench_function("expert_gfoa_propose", |b| {
        b.iter(|| {
            let obs = GasObservation::new(centre, 0.3, c0, &expert_ring);
            black_box(expert.propose(&obs).unwrap());
        });
    });
    let reward = Reward::new(config.reward.clone()).unwrap();
    let input = RewardInput {
        pose_before: pose,
        pose_after: pose,
        goal_before: goal,
        goal_after: goal,
        clearance_m: 0.4,
        collided: false,
    };
    group.bench_function("reward", |b| {
        b.iter(|| black_box(reward.evaluate(black_box(&input)).unwrap()));
    });
    let mut env = GasSearchEnv::new(config.clone()).unwrap();
    env.reset(evaluation_seed(0, 1)).unwrap();
    let mut tradition = TraditionPolicy::new(config.vfh.clone()).unwrap();
    group.bench_function("tradition_vfh_decision", |b| {
        b.iter(|| {
            let input = PolicyInput::from_env(&env).unwrap();
            black_box(tradition.act(&input).unwrap());
        });
    });
    let mut shield = Shielded::new(GreedyPolicy::default(), &config.vfh).unwrap();
    group.bench_function("shield_decision", |b| {
        b.iter(|| {
            let input = PolicyInput::from_env(&env).unwrap();
            black_box(shield.act(&input).unwrap());
        });
    });
    group.finish();
}

/// The shield's evasion alone, held and planned, in a state where it acts: a robot with a wall
/// 4 cm behind its back, after four scans of a 0.2 m face crossing its path from its right at
/// 0.13 m/s (gasnav-task's closed-loop unit test of the planned evasion, at t = 2 s).
fn evasion_decisions(c: &mut Criterion) {
    let robot = RobotModel::burger().unwrap();
    let mount = robot.lidar_mount;
    let lidar = gasnav_sim::LidarConfig::default();
    let t = mount.translation.vector;
    // A wall behind the robot and a 0.2 m box closing on it from the side at 0.13 m/s: its near
    // face closes along its normal, its side face slides along itself.
    let scan_at = |step: u32| -> Vec<Point3<f32>> {
        let y_face = -0.4 + 0.13 * 0.5 * f64::from(step);
        (-40..=40)
            .map(|i| (-0.145, f64::from(i) * 0.01))
            .chain((-10..=10).map(|i| (f64::from(i) * 0.01, y_face)))
            .chain((1..=20).map(|i| (0.1, y_face - f64::from(i) * 0.01)))
            .map(|(x, y)| Point3::new((x - t.x) as f32, y as f32, (0.25 - t.z) as f32))
            .collect()
    };
    let observe = |guard: &mut FootprintGuard, step: u32, scan: &[Point3<f32>]| {
        let mut info = gasnav_task::StepInfo::empty();
        info.step = step;
        info.time_s = 0.5 * f64::from(step);
        info.episode_seed = 1;
        guard.observe(&PolicyInput {
            frame: &[],
            spec: gasnav_sac::ObservationSpec {
                channels: 2,
                height: 1,
                width: 1,
                history: 1,
            },
            info: &info,
            scan,
            lidar_mount: &mount,
            robot: &robot,
            lidar: &lidar,
        });
    };
    let mut group = c.benchmark_group("evasion_decision");
    let mut scan_update = Vec::new();
    for (label, plan_steps, objects) in [
        ("held_4s", 0, false),
        ("planned_4s_6_steps", 6, false),
        ("planned_4s_6_steps_objects", 6, true),
    ] {
        let shield = ShieldConfig {
            evade_horizon_s: 4.0,
            evade_plan_steps: plan_steps,
            mover_extent_m: if objects { 0.25 } else { 0.0 },
            mover_fit_velocity: objects,
            ..ShieldConfig::default()
        };
        let mut guard = FootprintGuard::new(&TaskConfig::default().vfh)
            .unwrap()
            .with_shield(shield)
            .unwrap();
        for step in 0..=4_u32 {
            observe(&mut guard, step, &scan_at(step));
        }
        let stop = gasnav_sim::Action::Stop;
        assert!(
            guard.mover_contact_s(stop, &robot).is_some(),
            "the evasion must act"
        );
        group.bench_function(label, |b| {
            b.iter(|| black_box(guard.evade(black_box(stop), &[stop], &robot)));
        });
        if plan_steps > 0 {
            scan_update.push((label, guard));
        }
    }
    group.finish();
    // The scan pass (the memory's motion tests, and the objects) per scan, over a cycle of
    // eight scans in which the box closes in for 0.5 s steps and then starts over: the memory
    // loses the box at each restart, and tracks it again two scans later.
    let mut group = c.benchmark_group("mover_scan_update");
    let cycle: Vec<Vec<Point3<f32>>> = (0..8).map(scan_at).collect();
    for (label, mut guard) in scan_update {
        let mut step = 100_u32;
        group.bench_function(label, |b| {
            b.iter(|| {
                step += 1;
                let scan = &cycle[(step % 8) as usize];
                observe(&mut guard, step, scan);
            });
        });
    }
    group.finish();
}

/// One decision of an ensemble of `n` randomly initialised lite actors (the cost does not
/// depend on the weights), mid-episode so that every call advances the LSTM state.
fn policy_decisions(c: &mut Criterion) {
    let mut config = preset_config("sr-4x4-20").unwrap();
    config.lidar.columns = 360;
    let mut env = GasSearchEnv::new(config).unwrap();
    env.reset(evaluation_seed(0, 0)).unwrap();
    for _ in 0..3 {
        env.step(1).unwrap();
    }
    let spec = env.spec();
    let mut group = c.benchmark_group("policy_decision");
    for n in [1u64, 3, 4, 8] {
        let actors = (0..n)
            .map(|seed| {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                Network::new(&NetworkConfig::lite(), spec, 4, "actor", &mut rng).unwrap()
            })
            .collect();
        let mut policy = SacPolicy::ensemble("bench", actors, ActionSelection::Greedy).unwrap();
        group.bench_function(format!("sac_lite_{n}"), |b| {
            b.iter(|| {
                let input = PolicyInput::from_env(&env).unwrap();
                black_box(policy.act(&input).unwrap());
            });
        });
    }
    group.finish();
}

/// This thread's CPU time in ns (`/proc/thread-self/schedstat`, field 1; Linux).
fn thread_cpu_ns() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    stat.split_whitespace().next()?.parse().ok()
}

/// CPU µs per call of `f` over at least `min_cpu_s` CPU seconds (calls in batches of 50).
fn cpu_us_per_call(min_cpu_s: f64, mut f: impl FnMut()) -> Option<f64> {
    let start = thread_cpu_ns()?;
    let mut calls = 0_u64;
    loop {
        for _ in 0..50 {
            f();
        }
        calls += 50;
        let spent = thread_cpu_ns()?.saturating_sub(start);
        if spent as f64 >= min_cpu_s * 1e9 {
            return Some(spent as f64 / 1e3 / calls as f64);
        }
    }
}

/// FNV-1a over 64-bit words.
fn fnv(hash: &mut u64, word: u64) {
    for byte in word.to_le_bytes() {
        *hash ^= u64::from(byte);
        *hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
}

/// `GASNAV_FINGERPRINT=1`: prints a hash of every observation, reward, pose, scan point and
/// Tradition action of fixed episodes, so two builds (before and after a performance change)
/// can be compared for bit-identical behaviour. Uses only API that predates the performance
/// pass, so the same file runs against the old code.
fn fingerprint(_c: &mut Criterion) {
    if std::env::var("GASNAV_FINGERPRINT").is_err() {
        return;
    }
    for name in [
        "sr-4x4-30",
        "sr-8x8-120",
        "sd-4x4-10",
        "sm-4x4-30",
        "sc-4x4-30",
    ] {
        let config = preset_config(name).unwrap();
        let mut env = GasSearchEnv::new(config.clone()).unwrap();
        let mut tradition = TraditionPolicy::new(config.vfh.clone()).unwrap();
        let mut hash = 0xcbf2_9ce4_8422_2325_u64;
        let mut steps = 0_u32;
        for episode in 0..4_u32 {
            env.reset(evaluation_seed(3, episode)).unwrap();
            tradition.reset(u64::from(episode));
            for t in 0..200_u32 {
                for v in env.frame() {
                    fnv(&mut hash, u64::from(v.to_bits()));
                }
                for p in env.scan_points() {
                    fnv(&mut hash, u64::from(p.x.to_bits()));
                    fnv(&mut hash, u64::from(p.y.to_bits()));
                    fnv(&mut hash, u64::from(p.z.to_bits()));
                }
                let pose = env.info().pose;
                fnv(&mut hash, pose.x_m.to_bits());
                fnv(&mut hash, pose.y_m.to_bits());
                fnv(&mut hash, pose.yaw_rad.to_bits());
                fnv(&mut hash, env.info().clearance_m.to_bits());
                // Tradition in even episodes, a fixed action cycle in odd ones.
                let action = if episode % 2 == 0 {
                    let input = PolicyInput::from_env(&env).unwrap();
                    tradition.act(&input).unwrap().index()
                } else {
                    [0, 0, 1, 0, 2, 0, 0, 3][(t % 8) as usize]
                };
                fnv(&mut hash, action as u64);
                let out = env.step(action).unwrap();
                steps += 1;
                fnv(&mut hash, u64::from(out.reward.to_bits()));
                fnv(&mut hash, u64::from(env.info().collided));
                if out.done() {
                    break;
                }
            }
        }
        eprintln!("fingerprint {name}: {hash:016x} ({steps} steps)");
    }
}

/// `GASNAV_CPU_PROBE=1`: CPU µs per env step and per stage (see the module docs).
fn cpu_probe(_c: &mut Criterion) {
    if std::env::var("GASNAV_CPU_PROBE").is_err() {
        return;
    }
    let report = |preset: &str, stage: &str, us: Option<f64>| match us {
        Some(us) => eprintln!("cpu_probe {preset} {stage}: {us:.1} µs CPU/call"),
        None => eprintln!("cpu_probe {preset} {stage}: no /proc/thread-self/schedstat"),
    };
    for name in ["sr-4x4-30", "sr-8x8-120", "sd-4x4-10"] {
        let config = preset_config(name).unwrap();
        // Whole steps; the CPU time of resets is measured and taken out.
        let mut env = GasSearchEnv::new(config.clone()).unwrap();
        let mut episode = 0;
        env.reset(evaluation_seed(0, episode)).unwrap();
        let mut k = 0_usize;
        let mut reset_ns = 0_u64;
        let mut steps = 0_u64;
        let start = thread_cpu_ns();
        while thread_cpu_ns().zip(start).map(|(t, s)| t - s - reset_ns) < Some(2_000_000_000) {
            for _ in 0..50 {
                let action = if k.is_multiple_of(2) { 1 } else { 2 };
                k += 1;
                let out = env.step(action).unwrap();
                steps += 1;
                if out.done() {
                    episode += 1;
                    let t0 = thread_cpu_ns().unwrap_or(0);
                    env.reset(evaluation_seed(0, episode)).unwrap();
                    reset_ns += thread_cpu_ns().unwrap_or(0).saturating_sub(t0);
                }
            }
        }
        let step_us = thread_cpu_ns()
            .zip(start)
            .map(|(t, s)| (t - s - reset_ns) as f64 / 1e3 / steps as f64);
        report(name, "env_step", step_us);
        if let Some(us) = step_us {
            eprintln!(
                "cpu_probe {name} env_step: {:.0} steps/s per core ({steps} steps, {episode} resets excluded)",
                1e6 / us
            );
        }

        // Stages on the preset's scene for seed 7, robot at its start pose.
        let scene = Scene::generate(&config.scene, 7).unwrap();
        let robot = RobotModel::burger().unwrap();
        let world = World::new(robot.clone(), scene.clone(), config.world.clone()).unwrap();
        let mut moving = world.clone();
        report(
            name,
            "world_step (turn, 10 sub-steps)",
            cpu_us_per_call(0.5, || {
                moving.set_pose(scene.start).unwrap();
                black_box(moving.step(gasnav_sim::Action::TurnLeft));
            }),
        );
        let mut caster = FastCaster::new();
        let mut scan = LidarScan::new(&config.lidar).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let tf = world.map_from_velodyne();
        report(
            name,
            "scan cast (fast caster, ranges)",
            cpu_us_per_call(0.5, || {
                caster
                    .cast(world.room(), world.obstacles(), black_box(&tf), &mut scan)
                    .unwrap();
            }),
        );
        report(
            name,
            "scan cast + points (World::scan)",
            cpu_us_per_call(0.5, || {
                black_box(world.scan(&mut caster, &mut scan, &mut rng).unwrap().len());
            }),
        );
        let range = RangeImageEncoder::new(config.image.range.clone()).unwrap();
        let guidance =
            GuidanceEncoder::new(config.image.guidance.clone(), &config.image.range).unwrap();
        let n = range.image_len();
        let mut frame = vec![0.0_f32; 2 * n];
        let geometry = OrganizedScanGeometry {
            channels: config.lidar.channels,
            columns: config.lidar.columns,
            min_elevation_rad: config.lidar.min_elevation_rad,
            max_elevation_rad: config.lidar.max_elevation_rad,
            azimuth_start_rad: -std::f64::consts::PI,
        };
        let ranges = scan.ranges_m().to_vec();
        let pose = world.pose().to_isometry2();
        let goal = Point2::new(1.0, 0.5);
        report(
            name,
            "encode E (encode_organized, per-call plan)",
            cpu_us_per_call(0.5, || {
                let (e, _) = frame.split_at_mut(n);
                range
                    .encode_organized(black_box(&ranges), &geometry, e)
                    .unwrap();
            }),
        );
        let mut planned = OrganizedRangeEncoder::new(&range, &geometry).unwrap();
        report(
            name,
            "encode E (planned: OrganizedRangeEncoder, what the env runs)",
            cpu_us_per_call(0.5, || {
                let (e, _) = frame.split_at_mut(n);
                planned.encode(black_box(&ranges), e).unwrap();
            }),
        );
        report(
            name,
            "encode K",
            cpu_us_per_call(0.5, || {
                let (_, k) = frame.split_at_mut(n);
                guidance.encode(&pose, black_box(&goal), k).unwrap();
            }),
        );
        let mut field = IsotropicGaussian::new(
            GaussianSourceConfig::default(),
            Point3::new(scene.source.x, scene.source.y, config.sensors.height_m),
        )
        .unwrap();
        let ring = SensorRing::new(config.sensors).unwrap();
        let mut samples = Vec::with_capacity(config.sensors.count);
        let centre = world.pose().position();
        report(
            name,
            "plume (advance + centre + ring)",
            cpu_us_per_call(0.2, || {
                field.advance(0.5).unwrap();
                let c0 = ring.read_center(&field, &centre);
                ring.sample(&field, &centre, 0.3, &mut samples).unwrap();
                black_box((c0, samples.len()));
            }),
        );
        let c0 = ring.read_center(&field, &centre);
        let expert_ring: Vec<RingSample> = samples
            .iter()
            .map(|s| RingSample::new(Point2::new(s.position_m.x, s.position_m.y), s.concentration))
            .collect();
        let mut expert = ExpertConfig::default().build(3).unwrap();
        report(
            name,
            "GFOA proposal",
            cpu_us_per_call(0.2, || {
                let obs = GasObservation::new(centre, 0.3, c0, &expert_ring);
                black_box(expert.propose(&obs).unwrap());
            }),
        );
        let reward = Reward::new(config.reward.clone()).unwrap();
        let input = RewardInput {
            pose_before: pose,
            pose_after: pose,
            goal_before: goal,
            goal_after: goal,
            clearance_m: 0.4,
            collided: false,
        };
        report(
            name,
            "reward",
            cpu_us_per_call(0.2, || {
                black_box(reward.evaluate(black_box(&input)).unwrap());
            }),
        );
        report(
            name,
            "clearance query",
            cpu_us_per_call(0.2, || {
                black_box(black_box(&world).clearance_m());
            }),
        );
        let mut env = GasSearchEnv::new(config.clone()).unwrap();
        env.reset(evaluation_seed(0, 1)).unwrap();
        let mut tradition = TraditionPolicy::new(config.vfh.clone()).unwrap();
        report(
            name,
            "Tradition decision (VFH+ + sweep; not part of a step)",
            cpu_us_per_call(0.5, || {
                let input = PolicyInput::from_env(&env).unwrap();
                black_box(tradition.act(&input).unwrap());
            }),
        );
        let mut shield = Shielded::new(GreedyPolicy::default(), &config.vfh).unwrap();
        report(
            name,
            "safety shield over a greedy policy (scan pass + sweeps; not part of a step)",
            cpu_us_per_call(0.5, || {
                let input = PolicyInput::from_env(&env).unwrap();
                black_box(shield.act(&input).unwrap());
            }),
        );
        // The shield on up to 40 consecutive states of one Tradition-driven episode, replayed
        // in order (so the scan memory compares each scan with the one before), with and
        // without its memory, at the preset's 1800 columns and the evaluations' 360.
        for columns in [config.lidar.columns, 360] {
            let mut config = config.clone();
            config.lidar.columns = columns;
            shield_replay_probe(name, &config, &report);
        }
    }
}

/// `cpu_probe`'s shield lines over consecutive states of one episode of `config`.
fn shield_replay_probe(name: &str, config: &TaskConfig, report: &impl Fn(&str, &str, Option<f64>)) {
    let mut env = GasSearchEnv::new(config.clone()).unwrap();
    let mut states = Vec::new();
    let mut driver = TraditionPolicy::new(config.vfh.clone()).unwrap();
    env.reset(evaluation_seed(0, 2)).unwrap();
    for _ in 0..40 {
        states.push((env.info().clone(), env.scan_points().to_vec()));
        let action = driver.act(&PolicyInput::from_env(&env).unwrap()).unwrap();
        if env.step(action.index()).unwrap().done() {
            break;
        }
    }
    for (label, memory) in [
        ("still scan", ShieldConfig::STILL_SCAN),
        (
            "motion prediction only",
            ShieldConfig {
                blind_memory_s: 0.0,
                evade_horizon_s: 0.0,
                ..ShieldConfig::default()
            },
        ),
        (
            "blind-spot memory only",
            ShieldConfig {
                lookahead_s: 0.0,
                ..ShieldConfig::default()
            },
        ),
        (
            "scan memory without evasion",
            ShieldConfig {
                evade_horizon_s: 0.0,
                ..ShieldConfig::default()
            },
        ),
        (
            "scan memory and evasion (3 s, held), no backing away",
            ShieldConfig {
                evade_horizon_s: 3.0,
                evade_plan_steps: 0,
                evade_reverse: false,
                ..ShieldConfig::default()
            },
        ),
        (
            "scan memory and evasion (3 s, held, backing away; sessions 23-32)",
            ShieldConfig {
                evade_horizon_s: 3.0,
                evade_plan_steps: 0,
                ..ShieldConfig::default()
            },
        ),
        (
            "scan memory and evasion (4 s, held, backing away)",
            ShieldConfig {
                evade_plan_steps: 0,
                ..ShieldConfig::default()
            },
        ),
        (
            "scan memory and evasion (4 s, planned 6 steps, backing away; default)",
            ShieldConfig::default(),
        ),
    ] {
        let guard = FootprintGuard::new(&config.vfh)
            .unwrap()
            .with_shield(memory)
            .unwrap();
        let mut shield = Shielded::with_guard(GreedyPolicy::default(), guard);
        let mut replay = states.iter().cycle();
        report(
            name,
            &format!(
                "safety shield, consecutive scans, {} columns, {label}",
                config.lidar.columns
            ),
            cpu_us_per_call(0.5, || {
                let (info, scan) = replay.next().unwrap();
                let input = PolicyInput {
                    frame: env.frame(),
                    spec: env.spec(),
                    info,
                    scan,
                    lidar_mount: env.lidar_mount(),
                    robot: env.robot(),
                    lidar: &config.lidar,
                };
                black_box(shield.act(&input).unwrap());
            }),
        );
    }
}

criterion_group!(
    benches,
    evasion_decisions,
    fingerprint,
    cpu_probe,
    env_steps,
    stages,
    policy_decisions
);
criterion_main!(benches);
