//! The fast caster against the parry caster and against hand-computed ranges.

use approx::assert_relative_eq;
use gasnav_sim::{
    FastCaster, LidarCaster, LidarConfig, LidarScan, Obstacle, ObstacleKind, ObstacleShape,
    ParryCaster, Pose2, RobotModel, Room, Scene, SceneConfig, SimError,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn sensor_at(x: f64, y: f64, z: f64, yaw: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

#[test]
fn empty_room_ranges_are_hand_computed() {
    let cfg = LidarConfig {
        columns: 4,
        ..Default::default()
    };
    let mut scan = LidarScan::new(&cfg).unwrap();
    let room = Room::new(4.0, 4.0, 2.5).unwrap();
    let z0 = 0.2;
    // Column azimuths: -135, -45, 45, 135 deg; at the centre the wall along each diagonal is
    // 2 sqrt(2) m away horizontally.
    FastCaster::new()
        .cast(&room, &[], &sensor_at(0.0, 0.0, z0, 0.0), &mut scan)
        .unwrap();
    let s_wall = 2.0 * 2f64.sqrt();
    for k in 0..16 {
        let e = cfg.elevation_rad(k);
        let s = if e < 0.0 {
            s_wall.min(z0 / -e.tan())
        } else {
            s_wall.min((2.5 - z0) / e.tan())
        };
        for j in 0..4 {
            assert_relative_eq!(
                f64::from(scan.ranges_m()[k * 4 + j]),
                s / e.cos(),
                epsilon = 1e-5
            );
        }
    }
    // The lowest channel hits the floor at z0 / tan(15 deg) = 0.746 m: below the 2.83 m wall.
    assert_relative_eq!(
        f64::from(scan.ranges_m()[0]),
        z0 / (15f64.to_radians().sin()),
        epsilon = 1e-5
    );
}

#[test]
fn box_side_and_top_are_hand_computed() {
    let cfg = LidarConfig {
        columns: 2,
        ..Default::default()
    }; // azimuths -90 deg and +90 deg
    let mut scan = LidarScan::new(&cfg).unwrap();
    let room = Room::new(10.0, 10.0, 2.5).unwrap();
    // A low box (0.1 m tall) 1 m to the left (+y): the -1 deg channel clears its side at 0.2 m above
    // the box? z(0.9) = 0.2 - 0.9 tan(1 deg) = 0.184 > 0.1, so it descends onto the top only if
    // the top is reached before the far side; the -15 deg channel hits the floor first.
    let low = Obstacle::new_box(
        ObstacleKind::CardboardBox,
        Pose2::new(0.0, 1.0, 0.0),
        0.2,
        0.2,
        0.1,
    )
    .unwrap();
    // A tall box 2 m to the right (-y): every channel that reaches y = -1.9 below 0.3 m hits its side.
    let tall = Obstacle::new_box(
        ObstacleKind::WoodenBox,
        Pose2::new(0.0, -2.0, 0.0),
        0.2,
        0.2,
        0.3,
    )
    .unwrap();
    let obstacles = [low, tall];
    let z0 = 0.2;
    FastCaster::new()
        .cast(&room, &obstacles, &sensor_at(0.0, 0.0, z0, 0.0), &mut scan)
        .unwrap();
    let mut parry = LidarScan::new(&cfg).unwrap();
    ParryCaster::new()
        .cast(&room, &obstacles, &sensor_at(0.0, 0.0, z0, 0.0), &mut parry)
        .unwrap();
    for k in 0..16 {
        let e = cfg.elevation_rad(k);
        let t = e.tan();
        // Column 1 (+90 deg): low box spans y in [0.9, 1.1], height 0.1.
        let z_in = z0 + 0.9 * t;
        let floor = if t < 0.0 { z0 / -t } else { f64::INFINITY };
        let ceiling = if t > 0.0 {
            (2.5 - z0) / t
        } else {
            f64::INFINITY
        };
        let background = 5.0f64.min(floor).min(ceiling);
        let s_left = if (0.0..=0.1).contains(&z_in) {
            0.9
        } else if z_in > 0.1 && t < 0.0 && (0.1 - z0) / t <= 1.1 {
            (0.1 - z0) / t
        } else {
            background
        };
        let s_left = s_left.min(background);
        assert_relative_eq!(
            f64::from(scan.ranges_m()[k * 2 + 1]),
            s_left / e.cos(),
            epsilon = 1e-5
        );
        // Column 0 (-90 deg): tall box side at 1.9 m if 0 <= z <= 0.3 there.
        let z_side = z0 + 1.9 * t;
        let s_right = if (0.0..=0.3).contains(&z_side) {
            1.9f64.min(background)
        } else if z_side > 0.3 && t < 0.0 {
            ((0.3 - z0) / t).min(background)
        } else {
            background
        };
        assert_relative_eq!(
            f64::from(scan.ranges_m()[k * 2]),
            s_right / e.cos(),
            epsilon = 1e-5
        );
        for j in 0..2 {
            assert_relative_eq!(
                scan.ranges_m()[k * 2 + j],
                parry.ranges_m()[k * 2 + j],
                epsilon = 1e-3
            );
        }
    }
}

#[test]
fn tilted_mount_is_rejected_by_the_fast_caster() {
    let mut scan = LidarScan::new(&LidarConfig {
        columns: 8,
        ..Default::default()
    })
    .unwrap();
    let room = Room::new(4.0, 4.0, 2.5).unwrap();
    let tilted = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.2),
        UnitQuaternion::from_euler_angles(0.1, 0.0, 0.0),
    );
    assert!(matches!(
        FastCaster::new().cast(&room, &[], &tilted, &mut scan),
        Err(SimError::TiltedLidarMount { .. })
    ));
    // The parry caster handles it.
    ParryCaster::new()
        .cast(&room, &[], &tilted, &mut scan)
        .unwrap();
    assert!(scan.ranges_m().iter().all(|r| r.is_finite()));
}

#[test]
fn parry_caster_sees_a_triangle_mesh() {
    let cfg = LidarConfig {
        columns: 4,
        ..Default::default()
    };
    let mut scan = LidarScan::new(&cfg).unwrap();
    let room = Room::new(10.0, 10.0, 2.5).unwrap();
    // A vertical square plate facing the sensor, 1 m away along the 45 deg diagonal.
    let d = 1.0 / 2f64.sqrt();
    let n = Vector3::new(-d, d, 0.0); // along the plate, horizontal
    let c = Point3::new(d, d, 0.0);
    let v = [c - n, c + n, c + n + Vector3::z(), c - n + Vector3::z()];
    let mut caster = ParryCaster::new();
    caster
        .add_mesh(&v, &[[0, 1, 2], [0, 2, 3]], Isometry3::identity())
        .unwrap();
    assert!(
        caster
            .add_mesh(&v, &[[0, 1, 9]], Isometry3::identity())
            .is_err()
    );
    caster
        .cast(&room, &[], &sensor_at(0.0, 0.0, 0.2, 0.0), &mut scan)
        .unwrap();
    // Column 2 (45 deg), channel 7 (-1 deg): plate at horizontal 1 m.
    assert_relative_eq!(
        f64::from(scan.ranges_m()[7 * 4 + 2]),
        1.0 / 1f64.to_radians().cos(),
        epsilon = 1e-4
    );
}

/// Regression for the caster proptest case `(which, seed, yaw) = (2, 3667642966375302153,
/// -0.48952444019398583)`: beam 5647 (channel 12, column 247 of 450) hits the side of oil drum 10
/// of that S_m scene at 2.5934 m, where the parry caster's faceted drum mesh let it through a
/// crack between two side triangles to the far side at 2.7170 m.
#[test]
fn fast_and_parry_casters_agree_within_1mm_on_beam_5647_through_a_drum_facet_edge() {
    let scene = Scene::generate(&SceneConfig::mixed(), 3_667_642_966_375_302_153).unwrap();
    let robot = RobotModel::burger().unwrap();
    let pose = Pose2::new(scene.start.x_m, scene.start.y_m, -0.489_524_440_193_985_83);
    let tf = pose.to_isometry3() * robot.lidar_mount;
    let lidar = LidarConfig {
        columns: 450,
        ..Default::default()
    };
    // The inputs of the hand computation, as the scene generator produces them.
    let o = &scene.obstacles[10];
    assert_eq!(o.kind, ObstacleKind::OilDrum);
    let ObstacleShape::Cylinder { radius_m } = o.shape else {
        panic!("obstacle 10 is not a drum: {o:?}");
    };
    let (cx, cy, r, h) = (
        1.658_497_137_666_113_7,
        1.048_281_902_580_702_9,
        0.179_135_282_022_628_18,
        0.898_324_185_973_031_3,
    );
    assert_relative_eq!(o.pose.x_m, cx, epsilon = 1e-12);
    assert_relative_eq!(o.pose.y_m, cy, epsilon = 1e-12);
    assert_relative_eq!(radius_m, r, epsilon = 1e-12);
    assert_relative_eq!(o.height_m, h, epsilon = 1e-12);
    let (sx, sy, sz) = (-0.953_241_810_226_714_8, 1.340_046_599_453_638_4, 0.182);
    let s = tf.translation.vector;
    assert_relative_eq!(s.x, sx, epsilon = 1e-12);
    assert_relative_eq!(s.y, sy, epsilon = 1e-12);
    assert_relative_eq!(s.z, sz, epsilon = 1e-12);
    // Beam: elevation -15 + 12 x 2 = 9 deg, azimuth -pi + 247.5 x 2 pi / 450 = 18 deg in the sensor
    // frame, yaw added: map direction (cos 9 cos(18 deg + yaw), cos 9 sin(18 deg + yaw), sin 9).
    let (k, j) = (12, 247);
    assert_relative_eq!(lidar.elevation_rad(k), 9f64.to_radians(), epsilon = 1e-12);
    assert_relative_eq!(lidar.azimuth_rad(j), 18f64.to_radians(), epsilon = 1e-12);
    let (e, a) = (9f64.to_radians(), 18f64.to_radians() + pose.yaw_rad);
    let d = Vector3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
    // Side of the infinite cylinder: |(s - c) + t d_xy|^2 = r^2, i.e.
    // (dx^2 + dy^2) t^2 + 2 ((s - c) . d_xy) t + |s - c|^2 - r^2 = 0, nearer root.
    let (ox, oy) = (sx - cx, sy - cy);
    let qa = d.x * d.x + d.y * d.y;
    let qb = ox * d.x + oy * d.y;
    let qc = ox * ox + oy * oy - r * r;
    let t_side = (-qb - (qb * qb - qa * qc).sqrt()) / qa;
    let t_far = (-qb + (qb * qb - qa * qc).sqrt()) / qa;
    // Hand-computed: entry 2.593363 m at height 0.5877 m (between floor and top 0.898 m, so the
    // side is hit), exit 2.717191 m.
    assert_relative_eq!(t_side, 2.593_362_673_6, epsilon = 1e-9);
    assert_relative_eq!(t_far, 2.717_190_956_9, epsilon = 1e-9);
    let z_hit = sz + t_side * d.z;
    assert!((0.0..h).contains(&z_hit), "{z_hit}");
    let expected = 2.593_362_673_6;
    let mut scan = LidarScan::new(&lidar).unwrap();
    FastCaster::new()
        .cast(&scene.room, &scene.obstacles, &tf, &mut scan)
        .unwrap();
    assert_eq!(k * lidar.columns + j, 5647);
    assert_relative_eq!(f64::from(scan.ranges_m()[5647]), expected, epsilon = 1e-5);
    ParryCaster::new()
        .cast(&scene.room, &scene.obstacles, &tf, &mut scan)
        .unwrap();
    assert_relative_eq!(f64::from(scan.ranges_m()[5647]), expected, epsilon = 1e-5);
}

/// Whether `p` (map) lies within `tol_m` of a silhouette edge of an obstacle (the top rim, or a
/// vertical box corner, or a drum side the beam meets tangentially): there a beam's range jumps,
/// and a sub-millimetre difference in where the two casters put the edge flips the hit.
fn near_silhouette_edge(
    obstacles: &[Obstacle],
    origin: &Point3<f64>,
    p: &Point3<f64>,
    tol_m: f64,
) -> bool {
    let xy = nalgebra::Point2::new(p.x, p.y);
    obstacles.iter().any(|o| {
        let sd = o.signed_distance_m(&xy);
        let rim = sd.abs() < tol_m && (p.z - o.height_m).abs() < tol_m;
        let corner = match o.shape {
            ObstacleShape::Box { half_x_m, half_y_m } => {
                [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .any(|(sx, sy)| {
                        let c = o
                            .pose
                            .transform_point(&nalgebra::Point2::new(sx * half_x_m, sy * half_y_m));
                        (c - xy).norm() < tol_m && p.z <= o.height_m + tol_m
                    })
            }
            ObstacleShape::Cylinder { radius_m } => {
                // Perpendicular distance of the drum axis from the beam's floor projection.
                let d = (xy - nalgebra::Point2::new(origin.x, origin.y)).normalize();
                let c = o.pose.position() - nalgebra::Point2::new(origin.x, origin.y);
                let miss = (c.x * d.y - c.y * d.x).abs();
                sd.abs() < tol_m && (miss - radius_m).abs() < tol_m
            }
        };
        rim || corner
    })
}

fn scene_strategy() -> impl Strategy<Value = (usize, u64, f64)> {
    (0usize..3, any::<u64>(), -3.1f64..3.1)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a5_0001),
        ..ProptestConfig::default()
    })]

    /// The exact fast caster and the general parry caster agree within 1 mm on random
    /// S_r / S_c / S_m scenes, with the robot at the scene's start.
    #[test]
    fn fast_and_parry_casters_agree_within_1mm((which, seed, yaw) in scene_strategy()) {
        let cfg = [SceneConfig::random(4.0, 30), SceneConfig::complex(), SceneConfig::mixed()][which].clone();
        let scene = Scene::generate(&cfg, seed).unwrap();
        let robot = RobotModel::burger().unwrap();
        let pose = Pose2::new(scene.start.x_m, scene.start.y_m, yaw);
        let map_from_velodyne = pose.to_isometry3() * robot.lidar_mount;
        let lidar = LidarConfig { columns: 450, ..Default::default() };
        let (mut a, mut b) = (LidarScan::new(&lidar).unwrap(), LidarScan::new(&lidar).unwrap());
        FastCaster::new().cast(&scene.room, &scene.obstacles, &map_from_velodyne, &mut a).unwrap();
        ParryCaster::new().cast(&scene.room, &scene.obstacles, &map_from_velodyne, &mut b).unwrap();
        let mut grazing = 0usize;
        for (i, (ra, rb)) in a.ranges_m().iter().zip(b.ranges_m()).enumerate() {
            if (ra - rb).abs() <= 1e-3 {
                continue;
            }
            // A larger difference is allowed only for a beam grazing a silhouette edge: the nearer
            // of the two hits must lie within 1 mm of an obstacle's top rim or vertical corner.
            let (k, j) = (i / lidar.columns, i % lidar.columns);
            let (e, az) = (lidar.elevation_rad(k), lidar.azimuth_rad(j));
            let dir = Vector3::new(e.cos() * az.cos(), e.cos() * az.sin(), e.sin());
            let near = f64::from(ra.min(*rb));
            let hit = map_from_velodyne * Point3::from(dir * near);
            let origin = Point3::from(map_from_velodyne.translation.vector);
            prop_assert!(near_silhouette_edge(&scene.obstacles, &origin, &hit, 1e-3), "beam {i}: fast {ra} parry {rb}, hit {hit:?}");
            grazing += 1;
        }
        prop_assert!(grazing * 100 <= a.ranges_m().len(), "{grazing} grazing beams");
    }
}
