//! Environment steps per second and the cost of each stage of a step.
//!
//! `env_step/<preset>`: one `GasSearchEnv::step` (world + plume + sensors + reward + goal
//! schedule + 16 x 1800 scan + encoding), resets excluded from the timing. The robot alternates
//! left and right turns so episodes rarely end. `stage/*`: each stage alone on the same
//! scene: LiDAR scan, E + K encoding (from points, and from the organised ranges the
//! environment uses), plume (ring + centre read + advance), GFOA proposal,
//! reward, and the Tradition (VFH+) decision.
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "benchmark setup")]

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_encode::{GuidanceEncoder, OrganizedScanGeometry, RangeImageEncoder};
use gasnav_expert::{ExpertConfig, GasObservation, RingSample};
use gasnav_plume::{ConcentrationField, GaussianSourceConfig, IsotropicGaussian, SensorRing};
use gasnav_reward::{Reward, RewardInput};
use gasnav_sac::Environment;
use gasnav_sim::{FastCaster, LidarScan, RobotModel, Scene, World};
use gasnav_task::{
    GasSearchEnv, Policy, PolicyInput, TraditionPolicy, evaluation_seed, preset_config,
};
use nalgebra::{Point2, Point3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::{Duration, Instant};

fn env_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("env_step");
    for name in ["sr-4x4-30", "sr-8x8-120"] {
        let config = preset_config(name).unwrap();
        let mut env = GasSearchEnv::new(config).unwrap();
        let mut episode = 0;
        env.reset(evaluation_seed(0, episode)).unwrap();
        let mut k = 0usize;
        group.bench_function(name, |b| {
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
    group.finish();
}

criterion_group!(benches, env_steps, stages);
criterion_main!(benches);
