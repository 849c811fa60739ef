//! Test fixtures shared by the crate's unit tests.

use crate::info::StepInfo;
use crate::policy::PolicyInput;
use gasnav_sac::ObservationSpec;
use gasnav_sim::{LidarConfig, Pose2, RobotModel};
use std::sync::LazyLock;

/// The default LiDAR (VLP-16) every test input sees.
static LIDAR: LazyLock<LidarConfig> = LazyLock::new(LidarConfig::default);
use nalgebra::{Isometry3, Point3};

/// A policy input with an empty frame, for policies that read only the step record and scan.
pub(crate) fn input<'a>(
    info: &'a StepInfo,
    scan: &'a [Point3<f32>],
    mount: &'a Isometry3<f64>,
    robot: &'a RobotModel,
) -> PolicyInput<'a> {
    PolicyInput {
        frame: &[],
        spec: ObservationSpec {
            channels: 2,
            height: 1,
            width: 1,
            history: 1,
        },
        info,
        scan,
        lidar_mount: mount,
        robot,
        lidar: &LIDAR,
    }
}

/// A wall across the robot's path at `x` (base frame), as LiDAR points at 0.1–0.3 m height.
pub(crate) fn wall(x: f32, mount: &Isometry3<f64>) -> Vec<Point3<f32>> {
    let t = mount.translation.vector;
    let mut v = Vec::new();
    for i in -60..=60 {
        for z in [0.1_f32, 0.2, 0.3] {
            v.push(Point3::new(x - t.x as f32, i as f32 * 0.01, z - t.z as f32));
        }
    }
    v
}

/// The step record of step `step` of an episode (0.5 s control periods) with the robot at `pose`.
pub(crate) fn step_info(step: u32, pose: Pose2) -> StepInfo {
    let mut info = StepInfo::empty();
    info.step = step;
    info.time_s = 0.5 * f64::from(step);
    info.pose = pose;
    info
}
