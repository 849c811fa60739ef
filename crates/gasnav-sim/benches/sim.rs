//! Criterion benchmarks: LiDAR casters per full 16 x 1800 scan, clearance, world step, scene
//! generation, the start escape check, the shortest-free-path field of the geodesic reward, and
//! `World::keeps_clear` (the collision audit's look-ahead).
#![allow(clippy::unwrap_used, reason = "benchmark setup")]

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_sim::{
    Action, EscapeCheck, FastCaster, LidarCaster, LidarConfig, LidarScan, Motion, Obstacle,
    ObstacleKind, OccupancyGrid, ParryCaster, PathField, Pose2, RobotModel, Room, Scene,
    SceneConfig, SceneKind, World, WorldConfig, scan_with,
};
use nalgebra::{Point2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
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
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        c.bench_function(&format!("fast_scan_and_points_16x1800/{name}"), |b| {
            b.iter(|| {
                scan_with(
                    &mut fast,
                    &scene.room,
                    &scene.obstacles,
                    black_box(&tf),
                    &mut scan,
                    &mut rng,
                )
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

/// `keeps_clear` at the collision audit's shortest and longest look-aheads (3 and 7 steps):
/// from S_d's start (a clear sequence is found early) and in front of a wide box closing at
/// 0.15 m/s, where the four actions are doomed and every sequence is searched to its collision.
fn keeps_clear(c: &mut Criterion) {
    let robot = RobotModel::burger().unwrap();
    let dyn_scene = Scene::generate(&SceneConfig::dynamic(), 1).unwrap();
    let start = World::new(robot.clone(), dyn_scene, WorldConfig::default()).unwrap();
    let wide = Obstacle::new_box(
        ObstacleKind::Mover,
        Pose2::new(0.35, 0.0, 0.0),
        0.2,
        0.8,
        0.3,
    )
    .unwrap()
    .with_motion(Motion::ConstantVelocity {
        velocity_m_s: Vector2::new(-0.15, 0.0),
    })
    .unwrap();
    let doomed_scene = Scene {
        kind: SceneKind::Dynamic,
        room: Room::new(4.0, 4.0, 2.5).unwrap(),
        obstacles: vec![wide],
        start: Pose2::new(0.0, 0.0, 0.0),
        source: Point2::new(1.5, 1.5),
    };
    let doomed = World::new(robot, doomed_scene, WorldConfig::default()).unwrap();
    assert!(!doomed.keeps_clear(&Action::ALL, 3).unwrap());
    for (name, world) in [("dynamic_start", &start), ("doomed", &doomed)] {
        for steps in [3, 7] {
            c.bench_function(&format!("keeps_clear/{name}_{steps}_four"), |b| {
                b.iter(|| world.keeps_clear(black_box(&Action::ALL), steps).unwrap());
            });
        }
    }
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

/// The start escape check: an open start (one full-circle test), a wall alongside (a short
/// search) and a pocket with no way out (the whole bounded search).
fn escape(c: &mut Criterion) {
    let robot = RobotModel::burger().unwrap();
    let check = EscapeCheck::new(&robot, &WorldConfig::default(), 30).unwrap();
    let room = Room::new(4.0, 4.0, 2.5).unwrap();
    let wall = |x: f64, y: f64, sx: f64, sy: f64| {
        Obstacle::new_box(ObstacleKind::WoodenBox, Pose2::new(x, y, 0.0), sx, sy, 0.3).unwrap()
    };
    let fp = robot.footprint;
    let gap = 0.02;
    let pocket = vec![
        wall(fp.max_x_m + gap + 0.1, 0.0, 0.2, 1.0),
        wall(fp.min_x_m - gap - 0.1, 0.0, 0.2, 1.0),
        wall(0.0, fp.max_y_m + gap + 0.1, 0.4, 0.2),
        wall(0.0, fp.min_y_m - gap - 0.1, 0.4, 0.2),
    ];
    let alongside = vec![wall(0.0, fp.min_y_m - 0.02 - 0.1, 3.0, 0.2)];
    let start = Pose2::new(0.0, 0.0, 0.0);
    for (name, obstacles) in [
        ("open", Vec::new()),
        ("wall_alongside", alongside),
        ("pocket", pocket),
    ] {
        c.bench_function(&format!("escape_check/{name}"), |b| {
            b.iter(|| check.can_leave(&room, black_box(&obstacles), &start));
        });
    }
}

/// The geodesic reward's per-goal cost: rasterise at 5 cm with the robot radius, then Dijkstra
/// from the source; and one step's queries (two lengths and two lookaheads).
fn path_field(c: &mut Criterion) {
    for (name, scene) in scenes() {
        c.bench_function(&format!("path_field_build/{name}"), |b| {
            b.iter(|| {
                let grid =
                    OccupancyGrid::build(&scene.room, black_box(&scene.obstacles), 0.05, 0.1)
                        .unwrap();
                PathField::new(grid, &scene.source).unwrap()
            });
        });
        let grid = OccupancyGrid::build(&scene.room, &scene.obstacles, 0.05, 0.1).unwrap();
        let field = PathField::new(grid, &scene.source).unwrap();
        let start = scene.start.position();
        c.bench_function(&format!("path_field_step_queries/{name}"), |b| {
            b.iter(|| {
                let p = black_box(start);
                (
                    field.length_m(&p),
                    field.length_m(&p),
                    field.lookahead(&p, 0.5),
                    field.lookahead(&p, 0.5),
                )
            });
        });
    }
}

/// Process CPU seconds (user + system) from /proc/self/stat (Linux; clock ticks of 10 ms).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// `GASNAV_CPU_PROBE=1`: CPU µs per fast scan over at least one CPU second (load-independent,
/// unlike criterion's wall time, which counts the time other processes hold the core).
fn cpu_probe(_c: &mut Criterion) {
    if std::env::var("GASNAV_CPU_PROBE").is_err() {
        return;
    }
    let robot = RobotModel::burger().unwrap();
    let mut scan = LidarScan::new(&LidarConfig::default()).unwrap();
    for (name, scene) in scenes() {
        let tf = scene.start.to_isometry3() * robot.lidar_mount;
        let mut fast = FastCaster::new();
        let cast = cpu_per_call(|| {
            fast.cast(&scene.room, &scene.obstacles, black_box(&tf), &mut scan)
                .unwrap();
        });
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let with_points = cpu_per_call(|| {
            scan_with(
                &mut fast,
                &scene.room,
                &scene.obstacles,
                black_box(&tf),
                &mut scan,
                &mut rng,
            )
            .unwrap();
        });
        if let (Some((c, cn)), Some((p, pn))) = (cast, with_points) {
            eprintln!(
                "cpu_probe fast_scan_16x1800/{name}: {:.1} µs CPU/scan ({cn} scans); with points {:.1} µs ({pn} scans)",
                c * 1e6,
                p * 1e6
            );
        }
    }
    let dyn_scene = Scene::generate(&SceneConfig::dynamic(), 1).unwrap();
    let mut w = World::new(robot, dyn_scene.clone(), WorldConfig::default()).unwrap();
    if let Some((s, n)) = cpu_per_call(|| {
        w.set_pose(dyn_scene.start).unwrap();
        black_box(w.step(black_box(Action::Stop)));
    }) {
        eprintln!(
            "cpu_probe world_step/dynamic_10: {:.1} µs CPU/step ({n} steps)",
            s * 1e6
        );
    }
}

/// CPU seconds per call of `f` and the number of calls, over at least one CPU second.
fn cpu_per_call(mut f: impl FnMut()) -> Option<(f64, u32)> {
    let start = cpu_seconds()?;
    let mut calls = 0_u32;
    loop {
        for _ in 0..100 {
            f();
        }
        calls += 100;
        let spent = cpu_seconds()? - start;
        if spent >= 1.0 {
            return Some((spent / f64::from(calls), calls));
        }
    }
}

criterion_group!(
    benches,
    cpu_probe,
    casters,
    queries,
    keeps_clear,
    generation,
    escape,
    path_field
);
criterion_main!(benches);
