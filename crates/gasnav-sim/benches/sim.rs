//! Criterion benchmarks: LiDAR casters per full 16 x 1800 scan, clearance, world step, scene generation.
#![allow(clippy::unwrap_used, reason = "benchmark setup")]

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_sim::{
    Action, FastCaster, LidarCaster, LidarConfig, LidarScan, ParryCaster, RobotModel, Scene,
    SceneConfig, World, WorldConfig,
};
use std::hint::black_box;

fn scenes() -> Vec<(&'static str, Scene)> {
    vec![
        (
            "4x4_30",
            Scene::generate(&SceneConfig::random(4.0, 30), 1).unwrap(),
        ),
        (
            "8x8_120",
            Scene::generate(&SceneConfig::random(8.0, 120), 1).unwrap(),
        ),
        (
            "mixed_30",
            Scene::generate(&SceneConfig::mixed(), 1).unwrap(),
        ),
    ]
}

fn casters(c: &mut Criterion) {
    let robot = RobotModel::burger().unwrap();
    let mut scan = LidarScan::new(&LidarConfig::default()).unwrap();
    for (name, scene) in scenes() {
        let tf = scene.start.to_isometry3() * robot.lidar_mount;
        let mut fast = FastCaster::new();
        c.bench_function(&format!("fast_scan_16x1800/{name}"), |b| {
            b.iter(|| {
                fast.cast(&scene.room, &scene.obstacles, black_box(&tf), &mut scan)
                    .unwrap()
            });
        });
        let mut parry = ParryCaster::new();
        c.bench_function(&format!("parry_scan_16x1800/{name}"), |b| {
            b.iter(|| {
                parry
                    .cast(&scene.room, &scene.obstacles, black_box(&tf), &mut scan)
                    .unwrap()
            });
        });
    }
}

fn queries(c: &mut Criterion) {
    for (name, scene) in scenes() {
        let world = World::new(
            RobotModel::burger().unwrap(),
            scene.clone(),
            WorldConfig::default(),
        )
        .unwrap();
        c.bench_function(&format!("clearance/{name}"), |b| {
            b.iter(|| black_box(&world).clearance_m())
        });
        let mut w = world.clone();
        c.bench_function(&format!("world_step/{name}"), |b| {
            b.iter(|| {
                w.set_pose(scene.start).unwrap();
                w.step(black_box(Action::TurnLeft))
            });
        });
    }
    let dyn_scene = Scene::generate(&SceneConfig::dynamic(), 1).unwrap();
    let mut w = World::new(
        RobotModel::burger().unwrap(),
        dyn_scene.clone(),
        WorldConfig::default(),
    )
    .unwrap();
    c.bench_function("world_step/dynamic_10", |b| {
        b.iter(|| {
            w.set_pose(dyn_scene.start).unwrap();
            w.step(black_box(Action::Stop))
        });
    });
}

fn generation(c: &mut Criterion) {
    for (name, cfg) in [
        ("4x4_30", SceneConfig::random(4.0, 30)),
        ("8x8_120", SceneConfig::random(8.0, 120)),
        ("dynamic_10", SceneConfig::dynamic()),
        ("mixed_30", SceneConfig::mixed()),
    ] {
        let mut seed = 0u64;
        c.bench_function(&format!("scene_generate/{name}"), |b| {
            b.iter(|| {
                seed += 1;
                Scene::generate(&cfg, black_box(seed)).unwrap()
            });
        });
    }
}

criterion_group!(benches, casters, queries, generation);
criterion_main!(benches);
