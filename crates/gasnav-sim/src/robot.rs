//! Robot model read from a URDF: wheel radius and separation, floor footprint, LiDAR mount.
//!
//! Link poses are composed along the joint tree from the root link (`base_footprint` for
//! TurtleBot3) with each joint's `origin` (URDF `rpy` = fixed-axis roll, pitch, yaw). ROBOTIS's
//! xacro-style `${namespace}` prefix, which urdf-rs leaves in names, is stripped before matching.
//!
//! * wheel separation = distance in y between the `wheel_left_joint` and `wheel_right_joint` origins,
//! * wheel radius = radius of the left wheel link's collision cylinder,
//! * footprint = the axis-aligned (in `base_footprint`) rectangle bounding the floor projection of
//!   every collision geometry of the robot (base box, wheels, caster, scanner),
//! * LiDAR mount = pose of the `velodyne` link (or ROBOTIS's `base_scan`) in `base_footprint`.

use std::collections::HashMap;

use nalgebra::{Isometry3, Point2, Point3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};

/// gasnav's shipped TurtleBot3-Burger-class URDF with a `velodyne` link.
pub const BURGER_URDF: &str = include_str!("../assets/burger_vlp16.urdf");

/// Floor footprint of the robot: an axis-aligned rectangle in the `base_footprint` frame (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Footprint {
    /// Rear edge, x in `base_footprint` (m).
    pub min_x_m: f64,
    /// Front edge, x in `base_footprint` (m).
    pub max_x_m: f64,
    /// Right edge, y in `base_footprint` (m).
    pub min_y_m: f64,
    /// Left edge, y in `base_footprint` (m).
    pub max_y_m: f64,
    /// Height of the robot's top above the floor (m).
    pub height_m: f64,
}

impl Footprint {
    /// Half extents (x, y) of the rectangle (m).
    #[must_use]
    pub fn half_extents_m(&self) -> (f64, f64) {
        (
            0.5 * (self.max_x_m - self.min_x_m),
            0.5 * (self.max_y_m - self.min_y_m),
        )
    }

    /// Centre of the rectangle in `base_footprint` (m).
    #[must_use]
    pub fn center_m(&self) -> Point2<f64> {
        Point2::new(
            0.5 * (self.max_x_m + self.min_x_m),
            0.5 * (self.max_y_m + self.min_y_m),
        )
    }

    /// Radius of the smallest circle about the `base_footprint` origin (the turning centre)
    /// containing the footprint (m): the room the robot needs to turn on the spot.
    #[must_use]
    pub fn circumscribed_radius_m(&self) -> f64 {
        let x = self.min_x_m.abs().max(self.max_x_m.abs());
        let y = self.min_y_m.abs().max(self.max_y_m.abs());
        x.hypot(y)
    }

    /// Corners in `base_footprint`, counter-clockwise from rear-right (m).
    #[must_use]
    pub fn corners_m(&self) -> [Point2<f64>; 4] {
        [
            Point2::new(self.min_x_m, self.min_y_m),
            Point2::new(self.max_x_m, self.min_y_m),
            Point2::new(self.max_x_m, self.max_y_m),
            Point2::new(self.min_x_m, self.max_y_m),
        ]
    }
}

/// Kinematic and geometric model of a differential-drive robot with a LiDAR.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotModel {
    /// Robot name from the URDF.
    pub name: String,
    /// Wheel radius (m).
    pub wheel_radius_m: f64,
    /// Distance between the wheel contact points (m).
    pub wheel_separation_m: f64,
    /// Floor footprint in `base_footprint`.
    pub footprint: Footprint,
    /// Pose of the LiDAR (`velodyne`) frame in `base_footprint` (`base_footprint_from_velodyne`).
    pub lidar_mount: Isometry3<f64>,
}

impl RobotModel {
    /// The shipped TurtleBot3-Burger-class robot with a VLP-16 on its scan joint.
    ///
    /// # Errors
    /// Never in practice (the URDF is part of the crate and tested); the `Result` keeps the
    /// signature honest about parsing.
    pub fn burger() -> Result<Self> {
        Self::from_urdf_str(BURGER_URDF)
    }

    /// Reads a robot model from URDF text.
    ///
    /// # Errors
    /// [`SimError::MalformedUrdf`] for invalid XML/URDF, [`SimError::MissingWheel`],
    /// [`SimError::MissingWheelGeometry`], [`SimError::MissingScanLink`],
    /// [`SimError::MissingFootprint`] or [`SimError::InvalidLinkTree`] when required parts are absent.
    pub fn from_urdf_str(urdf: &str) -> Result<Self> {
        let robot =
            urdf_rs::read_from_string(urdf).map_err(|e| SimError::MalformedUrdf(e.to_string()))?;
        let tree = LinkTree::new(&robot)?;

        let left = find_joint(&robot, "wheel_left_joint")
            .ok_or(SimError::MissingWheel { side: "left" })?;
        let right = find_joint(&robot, "wheel_right_joint")
            .ok_or(SimError::MissingWheel { side: "right" })?;
        let left_pose = tree.pose_of(&strip_ns(&left.child.link))?;
        let right_pose = tree.pose_of(&strip_ns(&right.child.link))?;
        let wheel_separation_m = (left_pose.translation.y - right_pose.translation.y).abs();

        let left_link_name = strip_ns(&left.child.link);
        let left_link = robot
            .links
            .iter()
            .find(|l| strip_ns(&l.name) == left_link_name)
            .ok_or_else(|| {
                SimError::InvalidLinkTree(format!(
                    "joint child link `{left_link_name}` not defined"
                ))
            })?;
        let wheel_radius_m = left_link
            .collision
            .iter()
            .find_map(|c| match c.geometry {
                urdf_rs::Geometry::Cylinder { radius, .. } => Some(radius),
                _ => None,
            })
            .ok_or(SimError::MissingWheelGeometry {
                link: left_link_name.clone(),
            })?;

        let scan_name = ["velodyne", "base_scan"]
            .into_iter()
            .find(|n| tree.contains(n))
            .ok_or(SimError::MissingScanLink)?;
        let lidar_mount = tree.pose_of(scan_name)?;

        let footprint = footprint_of(&robot, &tree)?;
        if !(wheel_radius_m.is_finite() && wheel_radius_m > 0.0) {
            return Err(SimError::InvalidConfig {
                field: "wheel_radius_m",
                value: wheel_radius_m,
                reason: "wheel radius must be positive",
            });
        }
        if !(wheel_separation_m.is_finite() && wheel_separation_m > 0.0) {
            return Err(SimError::InvalidConfig {
                field: "wheel_separation_m",
                value: wheel_separation_m,
                reason: "wheels must be apart in y",
            });
        }
        Ok(Self {
            name: robot.name.clone(),
            wheel_radius_m,
            wheel_separation_m,
            footprint,
            lidar_mount,
        })
    }

    /// Height of the LiDAR's optical centre above the floor (m).
    #[must_use]
    pub fn lidar_height_m(&self) -> f64 {
        self.lidar_mount.translation.z
    }
}

/// Removes a leading `${...}` prefix (ROBOTIS's `${namespace}`), which urdf-rs leaves verbatim.
pub(crate) fn strip_ns(name: &str) -> String {
    let mut s = name;
    while let Some(rest) = s.strip_prefix("${") {
        match rest.find('}') {
            Some(end) => s = &rest[end + 1..],
            None => break,
        }
    }
    s.to_string()
}

fn find_joint<'a>(robot: &'a urdf_rs::Robot, name: &str) -> Option<&'a urdf_rs::Joint> {
    robot.joints.iter().find(|j| strip_ns(&j.name) == name)
}

fn iso_from_urdf(pose: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = *pose.xyz;
    let [r, p, yw] = *pose.rpy;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(r, p, yw),
    )
}

/// Pose of every link in the root link's frame.
struct LinkTree {
    poses: HashMap<String, Isometry3<f64>>,
}

impl LinkTree {
    fn new(robot: &urdf_rs::Robot) -> Result<Self> {
        let mut parent_of: HashMap<String, (String, Isometry3<f64>)> = HashMap::new();
        for j in &robot.joints {
            parent_of.insert(
                strip_ns(&j.child.link),
                (strip_ns(&j.parent.link), iso_from_urdf(&j.origin)),
            );
        }
        let mut poses = HashMap::new();
        let limit = robot.links.len() + robot.joints.len() + 1;
        for link in &robot.links {
            let name = strip_ns(&link.name);
            let mut pose = Isometry3::identity();
            let mut cur = name.clone();
            let mut steps = 0;
            while let Some((parent, origin)) = parent_of.get(&cur) {
                pose = origin * pose;
                cur = parent.clone();
                steps += 1;
                if steps > limit {
                    return Err(SimError::InvalidLinkTree(format!(
                        "joint cycle through link `{name}`"
                    )));
                }
            }
            poses.insert(name, pose);
        }
        if poses.is_empty() {
            return Err(SimError::InvalidLinkTree("no links".into()));
        }
        Ok(Self { poses })
    }

    fn contains(&self, name: &str) -> bool {
        self.poses.contains_key(name)
    }

    fn pose_of(&self, name: &str) -> Result<Isometry3<f64>> {
        self.poses
            .get(name)
            .copied()
            .ok_or_else(|| SimError::InvalidLinkTree(format!("link `{name}` is not defined")))
    }
}

fn footprint_of(robot: &urdf_rs::Robot, tree: &LinkTree) -> Result<Footprint> {
    let (mut min_x, mut max_x, mut min_y, mut max_y, mut max_z) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    );
    let mut any = false;
    for link in &robot.links {
        let link_pose = tree.pose_of(&strip_ns(&link.name))?;
        for c in &link.collision {
            let half = match c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    Vector3::new(0.5 * size[0], 0.5 * size[1], 0.5 * size[2])
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    Vector3::new(radius, radius, 0.5 * length)
                }
                urdf_rs::Geometry::Capsule { radius, length } => {
                    Vector3::new(radius, radius, 0.5 * length + radius)
                }
                urdf_rs::Geometry::Sphere { radius } => Vector3::new(radius, radius, radius),
                urdf_rs::Geometry::Mesh { .. } => continue,
            };
            let pose = link_pose * iso_from_urdf(&c.origin);
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        let p = pose * Point3::new(sx * half.x, sy * half.y, sz * half.z);
                        min_x = min_x.min(p.x);
                        max_x = max_x.max(p.x);
                        min_y = min_y.min(p.y);
                        max_y = max_y.max(p.y);
                        max_z = max_z.max(p.z);
                        any = true;
                    }
                }
            }
        }
    }
    if !(any && min_x < max_x && min_y < max_y) {
        let link = robot
            .links
            .first()
            .map(|l| strip_ns(&l.name))
            .unwrap_or_default();
        return Err(SimError::MissingFootprint { link });
    }
    Ok(Footprint {
        min_x_m: min_x,
        max_x_m: max_x,
        min_y_m: min_y,
        max_y_m: max_y,
        height_m: max_z,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn strips_namespace_prefix() {
        assert_eq!(strip_ns("${namespace}base_link"), "base_link");
        assert_eq!(strip_ns("base_link"), "base_link");
        assert_eq!(strip_ns("${a}${b}x"), "x");
    }

    #[test]
    fn burger_has_published_figures() {
        let r = RobotModel::burger().unwrap();
        assert_relative_eq!(r.wheel_radius_m, 0.033, epsilon = 1e-12);
        assert_relative_eq!(r.wheel_separation_m, 0.160, epsilon = 1e-12);
        // base box x in [-0.102, 0.038]; wheels reach y = +-(0.080 + 0.009).
        assert_relative_eq!(r.footprint.min_x_m, -0.102, epsilon = 1e-9);
        assert_relative_eq!(r.footprint.max_x_m, 0.038, epsilon = 1e-9);
        assert_relative_eq!(r.footprint.max_y_m, 0.089, epsilon = 1e-9);
        assert_relative_eq!(r.footprint.min_y_m, -0.089, epsilon = 1e-9);
        assert_relative_eq!(r.lidar_height_m(), 0.182, epsilon = 1e-12);
        assert_relative_eq!(r.lidar_mount.translation.x, -0.032, epsilon = 1e-12);
    }
}
