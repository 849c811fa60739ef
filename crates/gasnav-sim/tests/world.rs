//! World stepping: collisions, moving obstacles, clearance, occupancy and determinism.

use approx::assert_relative_eq;
use gasnav_sim::{
    Action, Contact, FastCaster, LidarConfig, LidarScan, MAX_KEEP_CLEAR_STEPS, Motion, Obstacle,
    ObstacleKind, Pose2, RobotModel, Room, Scene, SceneConfig, SceneKind, SimError, World,
    WorldConfig,
};
use nalgebra::{Point2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[allow(clippy::unwrap_used, reason = "test helper; a bad room is a test bug")]
fn empty_scene(start: Pose2, obstacles: Vec<Obstacle>) -> Scene {
    Scene {
        kind: SceneKind::Random,
        room: Room::new(4.0, 4.0, 2.5).unwrap(),
        obstacles,
        start,
        source: Point2::new(1.5, 1.5),
    }
}

/// S_d's mover: a 0.2 x 0.2 x 0.3 m box at `pose` driving at `velocity_m_s`.
#[allow(clippy::unwrap_used, reason = "test helper; a bad box is a test bug")]
fn moving_box(pose: Pose2, velocity_m_s: Vector2<f64>) -> Obstacle {
    Obstacle::new_box(ObstacleKind::Mover, pose, 0.2, 0.2, 0.3)
        .unwrap()
        .with_motion(Motion::ConstantVelocity { velocity_m_s })
        .unwrap()
}

#[test]
fn driving_into_a_wall_collides_and_stops_at_the_last_free_pose() {
    let robot = RobotModel::burger().unwrap();
    // Front edge 0.038 m ahead of the wheel axis: from x = 1.8 the wall at x = 2 is 0.162 m away,
    // so the first forward step (0.0825 m) is free and the second (to 0.165 m) collides.
    let mut world = World::new(
        robot,
        empty_scene(Pose2::new(1.8, 0.0, 0.0), vec![]),
        WorldConfig::default(),
    )
    .unwrap();
    let first = world.step(Action::Forward);
    assert!(!first.collided);
    assert_relative_eq!(first.pose.x_m, 1.8825, epsilon = 1e-12);
    assert_eq!(first.contact, None);
    let second = world.step(Action::Forward);
    assert!(second.collided);
    assert_eq!(second.contact, Some(Contact::Wall));
    // Sub-steps of 8.25 mm: the last free pose has the front edge within one sub-step of the wall.
    let front = second.pose.x_m + 0.038;
    assert!(
        front < 2.0 && front > 2.0 - 0.00826,
        "front edge at {front}"
    );
    assert_relative_eq!(second.time_s, 1.0, epsilon = 1e-12);
    assert!(world.clearance_m() < 0.00826);
}

#[test]
fn turning_in_place_keeps_the_position_of_the_pivot_wheel() {
    let robot = RobotModel::burger().unwrap();
    let mut world = World::new(
        robot,
        empty_scene(Pose2::new(0.0, 0.0, 0.0), vec![]),
        WorldConfig::default(),
    )
    .unwrap();
    let r = world.step(Action::TurnRight);
    // Right turn pivots about the right wheel at y = -0.08.
    let w = -0.033 * 2.5 / 0.16;
    assert_relative_eq!(r.pose.yaw_rad, w * 0.5, epsilon = 1e-12);
    let wheel = r.pose.transform_point(&Point2::new(0.0, -0.08));
    assert_relative_eq!(wheel, Point2::new(0.0, -0.08), epsilon = 1e-12);
    let s = world.step(Action::Stop);
    assert_eq!(s.pose, r.pose);
}

#[test]
fn clearance_and_free_space_are_hand_computed() {
    let robot = RobotModel::burger().unwrap();
    let b = Obstacle::new_box(
        ObstacleKind::WoodenBox,
        Pose2::new(0.5, 0.0, 0.0),
        0.2,
        0.2,
        0.3,
    )
    .unwrap();
    let world = World::new(
        robot,
        empty_scene(Pose2::new(0.0, 0.0, 0.0), vec![b]),
        WorldConfig::default(),
    )
    .unwrap();
    // Box face at x = 0.4, robot front at x = 0.038.
    assert_relative_eq!(world.clearance_m(), 0.362, epsilon = 1e-12);
    assert!(!world.in_collision());
    assert!(!world.is_free(&Point2::new(0.5, 0.05)));
    assert!(world.is_free(&Point2::new(0.7, 0.05)));
    assert!(!world.is_free(&Point2::new(2.1, 0.0)));
    let grid = world.occupancy(0.05, 0.0).unwrap();
    assert!(!grid.is_free_at(&Point2::new(0.5, 0.0)));
    assert!(grid.is_free_at(&Point2::new(-1.0, 0.0)));
}

#[test]
fn a_mover_that_runs_into_a_parked_robot_is_a_collision() {
    let robot = RobotModel::burger().unwrap();
    // Box face at x = 0.2 closing at 0.15 m/s on the robot's front edge at x = 0.038: contact
    // after 1.08 s, so in the third 0.5 s step, whatever the robot does.
    let mover = moving_box(Pose2::new(0.3, 0.0, 0.0), Vector2::new(-0.15, 0.0));
    let start = Pose2::new(0.0, 0.0, 0.0);
    let mut world = World::new(
        robot,
        empty_scene(start, vec![mover]),
        WorldConfig::default(),
    )
    .unwrap();
    assert!(!world.step(Action::Stop).collided);
    assert!(!world.step(Action::Stop).collided);
    let hit = world.step(Action::Stop);
    assert!(hit.collided);
    assert_eq!(hit.contact, Some(Contact::StruckByMover { index: 0 }));
    assert_eq!(hit.pose, start);
    // The mover stops at its last pose clear of the robot, within one sub-step (7.5 mm) of it.
    let face = world.obstacles()[0].pose.x_m - 0.1;
    assert!(
        face > 0.038 && face < 0.038 + 0.0076,
        "mover face at {face}"
    );
    assert!(!world.in_collision());
}

#[test]
fn a_contact_names_what_the_robot_touched_and_who_moved() {
    let robot = RobotModel::burger().unwrap();
    let far = Obstacle::new_box(
        ObstacleKind::WoodenBox,
        Pose2::new(-1.5, -1.5, 0.0),
        0.2,
        0.2,
        0.3,
    )
    .unwrap();
    // A still box whose face is 0.162 m ahead of the front edge: the second forward step hits it.
    let ahead = Obstacle::new_box(
        ObstacleKind::WoodenBox,
        Pose2::new(0.3, 0.0, 0.0),
        0.2,
        0.2,
        0.3,
    )
    .unwrap();
    let mut world = World::new(
        robot.clone(),
        empty_scene(Pose2::new(0.0, 0.0, 0.0), vec![far.clone(), ahead]),
        WorldConfig::default(),
    )
    .unwrap();
    assert_eq!(world.step(Action::Forward).contact, None);
    assert_eq!(
        world.step(Action::Forward).contact,
        Some(Contact::Obstacle { index: 1 })
    );
    // The same box leaving at 0.05 m/s: the robot (0.165 m/s) catches it up and drives into it.
    let leaving = moving_box(Pose2::new(0.3, 0.0, 0.0), Vector2::new(0.05, 0.0));
    let mut world = World::new(
        robot,
        empty_scene(Pose2::new(0.0, 0.0, 0.0), vec![far, leaving]),
        WorldConfig::default(),
    )
    .unwrap();
    let contacts: Vec<_> = (0..4)
        .map(|_| world.step(Action::Forward).contact)
        .collect();
    assert_eq!(contacts[..2], [None, None]);
    assert_eq!(contacts[2], Some(Contact::IntoMover { index: 1 }));
    assert_eq!(Contact::IntoMover { index: 1 }.kind_str(), "into_mover");
    assert_eq!(
        Contact::StruckByMover { index: 0 }.kind_str(),
        "struck_by_mover"
    );
    for c in [
        Contact::Wall,
        Contact::Obstacle { index: 3 },
        Contact::IntoMover { index: 0 },
        Contact::StruckByMover { index: 12 },
    ] {
        assert_eq!(Contact::parse(&c.to_string()), Some(c));
    }
    assert_eq!(
        Contact::StruckByMover { index: 12 }.to_string(),
        "struck_by_mover:12"
    );
    for bad in [
        "",
        "obstacle",
        "obstacle:",
        "obstacle:-1",
        "mover:1",
        "wall:0",
    ] {
        assert_eq!(Contact::parse(bad), None, "{bad}");
    }
}

#[test]
fn keeps_clear_searches_action_sequences_without_changing_the_world() {
    let robot = RobotModel::burger().unwrap();
    // The wall setup above: one forward step is clear, two are not; stopping always is.
    let wall = World::new(
        robot.clone(),
        empty_scene(Pose2::new(1.8, 0.0, 0.0), vec![]),
        WorldConfig::default(),
    )
    .unwrap();
    assert!(wall.keeps_clear(&[Action::Forward], 1).unwrap());
    assert!(!wall.keeps_clear(&[Action::Forward], 2).unwrap());
    assert!(wall.keeps_clear(&Action::ALL, 6).unwrap());
    assert!(wall.keeps_clear(&[], 0).unwrap());
    assert!(!wall.keeps_clear(&[], 1).unwrap());
    assert!(matches!(
        wall.keeps_clear(&Action::ALL, MAX_KEEP_CLEAR_STEPS + 1),
        Err(SimError::InvalidConfig { field: "steps", .. })
    ));
    assert_eq!(wall.pose(), Pose2::new(1.8, 0.0, 0.0));
    assert_eq!(wall.time_s(), 0.0);
    // A wide mover closing head-on at 0.15 m/s: none of the paper's four actions escapes it
    // (turns pivot about a wheel and swing the front into it), backing away does.
    let wide = Obstacle::new_box(
        ObstacleKind::Mover,
        Pose2::new(0.4, 0.0, 0.0),
        0.2,
        0.8,
        0.3,
    )
    .unwrap()
    .with_motion(Motion::ConstantVelocity {
        velocity_m_s: Vector2::new(-0.15, 0.0),
    })
    .unwrap();
    let closing = World::new(
        robot,
        empty_scene(Pose2::new(0.0, 0.0, 0.0), vec![wide]),
        WorldConfig::default(),
    )
    .unwrap();
    let obstacles_before = closing.obstacles().to_vec();
    assert!(!closing.keeps_clear(&Action::ALL, 4).unwrap());
    assert!(closing.keeps_clear(&Action::WITH_REVERSE, 4).unwrap());
    assert_eq!(closing.obstacles(), obstacles_before.as_slice());
}

#[test]
fn a_mover_that_passes_the_robot_is_no_collision() {
    let robot = RobotModel::burger().unwrap();
    // Moving along y at x = 0.3: its face at x = 0.2 never reaches the robot's front edge.
    let mover = moving_box(Pose2::new(0.3, -1.0, 0.0), Vector2::new(0.0, 0.15));
    let mut world = World::new(
        robot,
        empty_scene(Pose2::new(0.0, 0.0, 0.0), vec![mover]),
        WorldConfig::default(),
    )
    .unwrap();
    for _ in 0..30 {
        assert!(!world.step(Action::Stop).collided);
    }
    assert!(world.obstacles()[0].pose.y_m > 1.0);
}

#[test]
fn movers_bounce_off_walls_and_each_other_and_stay_inside() {
    let robot = RobotModel::burger().unwrap();
    let a = moving_box(Pose2::new(1.5, 0.0, 0.0), Vector2::new(0.4, 0.0));
    let b = Obstacle::new_cylinder(ObstacleKind::Mover, Point2::new(-1.0, 1.0), 0.1, 0.3)
        .unwrap()
        .with_motion(Motion::ConstantVelocity {
            velocity_m_s: Vector2::new(0.3, 0.0),
        })
        .unwrap();
    let c = Obstacle::new_cylinder(ObstacleKind::Mover, Point2::new(-0.4, 1.0), 0.1, 0.3)
        .unwrap()
        .with_motion(Motion::ConstantVelocity {
            velocity_m_s: Vector2::new(-0.3, 0.0),
        })
        .unwrap();
    let w = Obstacle::new_cylinder(ObstacleKind::Mover, Point2::new(0.0, -1.0), 0.1, 0.3)
        .unwrap()
        .with_motion(Motion::Waypoints {
            points: vec![Point2::new(1.0, -1.0), Point2::new(0.0, -1.0)],
            speed_m_s: 0.5,
            next: 0,
        })
        .unwrap();
    let mut world = World::new(
        robot,
        empty_scene(Pose2::new(-1.5, -1.5, 0.0), vec![a, b, c, w]),
        WorldConfig::default(),
    )
    .unwrap();
    world.step(Action::Stop); // 0.5 s: the box moves 0.2 m toward the wall at x = 2 (face reaches 1.8)
    assert_relative_eq!(world.obstacles()[0].pose.x_m, 1.7, epsilon = 1e-9);
    for _ in 0..3 {
        world.step(Action::Stop);
    }
    match world.obstacles()[0].motion {
        Motion::ConstantVelocity { velocity_m_s } => {
            assert!(velocity_m_s.x < 0.0, "box did not bounce off the wall")
        }
        _ => unreachable!(),
    }
    // The two discs approached head-on (gap 0.4 m at 0.6 m/s closing): they must have reversed.
    match (&world.obstacles()[1].motion, &world.obstacles()[2].motion) {
        (
            Motion::ConstantVelocity { velocity_m_s: vb },
            Motion::ConstantVelocity { velocity_m_s: vc },
        ) => {
            assert!(
                vb.x < 0.0 && vc.x > 0.0,
                "discs did not bounce: {vb:?} {vc:?}"
            );
        }
        _ => unreachable!(),
    }
    // Waypoint mover reached (1, -1) after 2 s and heads back.
    assert_relative_eq!(world.obstacles()[3].pose.x_m, 1.0, epsilon = 1e-9);
    for _ in 0..200 {
        world.step(Action::Stop);
        for o in world.obstacles() {
            // Every mover here is at least 0.1 m wide in every direction.
            assert!(
                world.room().wall_distance_m(&o.pose.position()) >= 0.1 - 1e-9,
                "{o:?} left the room"
            );
        }
        let obs = world.obstacles();
        for i in 0..obs.len() {
            for j in i + 1..obs.len() {
                let gap = (obs[i].pose.position() - obs[j].pose.position()).norm();
                assert!(gap > 0.19, "obstacles {i} and {j} interpenetrate: {gap}");
            }
        }
    }
}

#[test]
fn same_seed_gives_bitwise_identical_scenes_trajectories_and_noisy_scans() {
    let run = |seed: u64| {
        let scene = Scene::generate(&SceneConfig::dynamic(), seed).unwrap();
        let mut world = World::new(
            RobotModel::burger().unwrap(),
            scene.clone(),
            WorldConfig::default(),
        )
        .unwrap();
        let lidar = LidarConfig {
            columns: 360,
            range_noise_std_m: 0.03,
            ..Default::default()
        };
        let mut scan = LidarScan::new(&lidar).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut bits = Vec::new();
        for i in 0..20 {
            let r = world.step(Action::ALL[i % 4]);
            bits.extend([
                r.pose.x_m.to_bits(),
                r.pose.y_m.to_bits(),
                r.pose.yaw_rad.to_bits(),
                world.clearance_m().to_bits(),
            ]);
            bits.extend(world.obstacles().iter().map(|o| o.pose.x_m.to_bits()));
            let pts = world
                .scan(&mut FastCaster::new(), &mut scan, &mut rng)
                .unwrap();
            bits.extend(
                pts.iter()
                    .map(|p| u64::from(p.x.to_bits()) << 32 | u64::from(p.z.to_bits())),
            );
        }
        (scene, bits)
    };
    let (s1, b1) = run(42);
    let (s2, b2) = run(42);
    let (s3, b3) = run(43);
    assert_eq!(s1, s2);
    assert_eq!(b1, b2);
    assert_ne!(s1, s3);
    assert_ne!(b1, b3);
    for (a, b) in s1.obstacles.iter().zip(&s2.obstacles) {
        assert_eq!(a.pose.x_m.to_bits(), b.pose.x_m.to_bits());
    }
    assert_eq!(s1.source.x.to_bits(), s2.source.x.to_bits());
}

#[test]
fn noise_changes_ranges_by_about_its_sigma() {
    let scene = Scene::generate(&SceneConfig::random(4.0, 10), 3).unwrap();
    let world = World::new(RobotModel::burger().unwrap(), scene, WorldConfig::default()).unwrap();
    let exact_cfg = LidarConfig::default();
    let noisy_cfg = LidarConfig {
        range_noise_std_m: 0.03,
        ..Default::default()
    };
    let (mut exact, mut noisy) = (
        LidarScan::new(&exact_cfg).unwrap(),
        LidarScan::new(&noisy_cfg).unwrap(),
    );
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    world
        .scan(&mut FastCaster::new(), &mut exact, &mut rng)
        .unwrap();
    world
        .scan(&mut FastCaster::new(), &mut noisy, &mut rng)
        .unwrap();
    let diffs: Vec<f64> = exact
        .ranges_m()
        .iter()
        .zip(noisy.ranges_m())
        .map(|(a, b)| f64::from(b - a))
        .collect();
    let n = diffs.len() as f64;
    let mean = diffs.iter().sum::<f64>() / n;
    let std = (diffs.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n).sqrt();
    assert!(mean.abs() < 0.002, "mean {mean}");
    assert!((std - 0.03).abs() < 0.002, "std {std}");
    // Every point of the exact scan lies inside the room (in map coordinates).
    let tf = world.map_from_velodyne();
    for p in exact.points() {
        let q = tf * nalgebra::Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z));
        assert!(
            q.x.abs() <= 2.0 + 1e-4 && q.y.abs() <= 2.0 + 1e-4 && q.z >= -1e-4 && q.z <= 2.5 + 1e-4,
            "{q:?}"
        );
    }
    assert_eq!(exact.points().len(), 16 * 1800);
}
