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
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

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
