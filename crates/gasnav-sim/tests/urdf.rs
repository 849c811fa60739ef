//! Robot model from URDF: the original ROBOTIS file, namespace handling and typed errors.

use approx::assert_relative_eq;
use gasnav_sim::{BURGER_URDF, RobotModel, SimError};

const ROBOTIS_URDF: &str =
    include_str!("../../../../shared/data/turtlebot3/turtlebot3_burger.urdf");

#[test]
fn parses_original_robotis_burger_with_namespace_prefix() {
    assert!(ROBOTIS_URDF.contains("${namespace}wheel_left_joint"));
    let r = RobotModel::from_urdf_str(ROBOTIS_URDF).unwrap();
    assert_relative_eq!(r.wheel_separation_m, 0.160, epsilon = 1e-12);
    assert_relative_eq!(r.wheel_radius_m, 0.033, epsilon = 1e-12);
    // base_scan: scan joint (-0.032, 0, 0.172) on base_link, base_link 0.010 above base_footprint.
    assert_relative_eq!(r.lidar_mount.translation.x, -0.032, epsilon = 1e-12);
    assert_relative_eq!(r.lidar_height_m(), 0.182, epsilon = 1e-12);
    assert_relative_eq!(r.footprint.min_x_m, -0.102, epsilon = 1e-9);
    assert_relative_eq!(r.footprint.max_x_m, 0.038, epsilon = 1e-9);
}

#[test]
fn shipped_model_matches_the_original_kinematics() {
    let ours = RobotModel::burger().unwrap();
    let theirs = RobotModel::from_urdf_str(ROBOTIS_URDF).unwrap();
    assert_relative_eq!(ours.wheel_radius_m, theirs.wheel_radius_m);
    assert_relative_eq!(
        ours.wheel_separation_m,
        theirs.wheel_separation_m,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        ours.lidar_mount.translation.vector,
        theirs.lidar_mount.translation.vector,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        ours.footprint.max_y_m,
        theirs.footprint.max_y_m,
        epsilon = 1e-3
    );
}

#[test]
fn malformed_xml_is_a_typed_error() {
    let err = RobotModel::from_urdf_str("<robot name=\"x\"><link name=\"a\"></robot>").unwrap_err();
    assert!(matches!(err, SimError::MalformedUrdf(_)), "{err}");
}

#[test]
fn missing_wheel_is_a_typed_error() {
    let no_left = BURGER_URDF.replace("wheel_left_joint", "some_joint");
    assert!(matches!(
        RobotModel::from_urdf_str(&no_left),
        Err(SimError::MissingWheel { side: "left" })
    ));
    let no_right = BURGER_URDF.replace("wheel_right_joint", "other_joint");
    assert!(matches!(
        RobotModel::from_urdf_str(&no_right),
        Err(SimError::MissingWheel { side: "right" })
    ));
}

#[test]
fn missing_scan_link_is_a_typed_error() {
    let no_scan = BURGER_URDF.replace("\"velodyne\"", "\"camera\"");
    assert!(matches!(
        RobotModel::from_urdf_str(&no_scan),
        Err(SimError::MissingScanLink)
    ));
}
