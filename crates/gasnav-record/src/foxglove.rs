//! Serde mirrors of the Foxglove JSON-schema messages this crate writes, and gasnav's own
//! plottable messages. Field names follow the schemas in `schemas/` exactly.

use std::collections::BTreeMap;

use nalgebra::{Isometry3, Quaternion as NaQuaternion, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// `time`: seconds and nanoseconds since the recording's epoch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Time {
    pub(crate) sec: u32,
    pub(crate) nsec: u32,
}

impl Time {
    pub(crate) fn from_ns(ns: u64) -> Self {
        Self {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Duration {
    pub(crate) sec: i32,
    pub(crate) nsec: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Vector3 {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Vector2 {
    pub(crate) x: f64,
    pub(crate) y: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Quaternion {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
    pub(crate) w: f64,
}

impl Quaternion {
    pub(crate) const IDENTITY: Self = Self {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    pub(crate) fn from_yaw(yaw_rad: f64) -> Self {
        let (s, c) = (0.5 * yaw_rad).sin_cos();
        Self {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// Heading of a rotation about z, wrapped to (-pi, pi].
    pub(crate) fn yaw(&self) -> f64 {
        let siny = 2.0 * (self.w * self.z + self.x * self.y);
        let cosy = 1.0 - 2.0 * (self.y * self.y + self.z * self.z);
        crate::wrap_angle(siny.atan2(cosy))
    }

    pub(crate) fn to_unit(self) -> UnitQuaternion<f64> {
        UnitQuaternion::from_quaternion(NaQuaternion::new(self.w, self.x, self.y, self.z))
    }

    pub(crate) fn from_unit(q: &UnitQuaternion<f64>) -> Self {
        Self {
            x: q.i,
            y: q.j,
            z: q.k,
            w: q.w,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Pose {
    pub(crate) position: Vector3,
    pub(crate) orientation: Quaternion,
}

impl Pose {
    pub(crate) const IDENTITY: Self = Self {
        position: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 0.0,
        },
        orientation: Quaternion::IDENTITY,
    };

    pub(crate) fn at(x: f64, y: f64, z: f64, yaw_rad: f64) -> Self {
        Self {
            position: Vector3 { x, y, z },
            orientation: Quaternion::from_yaw(yaw_rad),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct Color {
    pub(crate) r: f64,
    pub(crate) g: f64,
    pub(crate) b: f64,
    pub(crate) a: f64,
}

impl Color {
    pub(crate) const fn rgba(r: f64, g: f64, b: f64, a: f64) -> Self {
        Self { r, g, b, a }
    }
}

/// `foxglove.FrameTransform`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct FrameTransform {
    pub(crate) timestamp: Time,
    pub(crate) parent_frame_id: String,
    pub(crate) child_frame_id: String,
    pub(crate) translation: Vector3,
    pub(crate) rotation: Quaternion,
}

impl FrameTransform {
    pub(crate) fn from_isometry(t: Time, parent: &str, child: &str, iso: &Isometry3<f64>) -> Self {
        let v = iso.translation.vector;
        Self {
            timestamp: t,
            parent_frame_id: parent.to_owned(),
            child_frame_id: child.to_owned(),
            translation: Vector3 {
                x: v.x,
                y: v.y,
                z: v.z,
            },
            rotation: Quaternion::from_unit(&iso.rotation),
        }
    }
}

/// `foxglove.PackedElementField`; `type` 7 = FLOAT32.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct PackedElementField {
    pub(crate) name: String,
    pub(crate) offset: u32,
    #[serde(rename = "type")]
    pub(crate) numeric_type: u8,
}

pub(crate) const FLOAT32: u8 = 7;

/// `foxglove.PointCloud`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct PointCloud {
    pub(crate) timestamp: Time,
    pub(crate) frame_id: String,
    pub(crate) pose: Pose,
    pub(crate) point_stride: u32,
    pub(crate) fields: Vec<PackedElementField>,
    /// base64 of the packed little-endian points.
    pub(crate) data: String,
}

/// `foxglove.Grid`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct Grid {
    pub(crate) timestamp: Time,
    pub(crate) frame_id: String,
    pub(crate) pose: Pose,
    pub(crate) column_count: u32,
    pub(crate) cell_size: Vector2,
    pub(crate) row_stride: u32,
    pub(crate) cell_stride: u32,
    pub(crate) fields: Vec<PackedElementField>,
    pub(crate) data: String,
}

/// `foxglove.Log`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct Log {
    pub(crate) timestamp: Time,
    pub(crate) level: u8,
    pub(crate) message: String,
    pub(crate) name: String,
    pub(crate) file: String,
    pub(crate) line: u32,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct KeyValuePair {
    pub(crate) key: String,
    pub(crate) value: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct ArrowPrimitive {
    pub(crate) pose: Pose,
    pub(crate) shaft_length: f64,
    pub(crate) shaft_diameter: f64,
    pub(crate) head_length: f64,
    pub(crate) head_diameter: f64,
    pub(crate) color: Color,
}

/// `foxglove.CubePrimitive` and `foxglove.SpherePrimitive` share this shape.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SizedPrimitive {
    pub(crate) pose: Pose,
    pub(crate) size: Vector3,
    pub(crate) color: Color,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct CylinderPrimitive {
    pub(crate) pose: Pose,
    pub(crate) size: Vector3,
    pub(crate) bottom_scale: f64,
    pub(crate) top_scale: f64,
    pub(crate) color: Color,
}

/// `foxglove.LinePrimitive`; `type` 0 = LINE_STRIP.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct LinePrimitive {
    #[serde(rename = "type")]
    pub(crate) line_type: u8,
    pub(crate) pose: Pose,
    pub(crate) thickness: f64,
    pub(crate) scale_invariant: bool,
    pub(crate) points: Vec<Vector3>,
    pub(crate) color: Color,
    pub(crate) colors: Vec<Color>,
    pub(crate) indices: Vec<u32>,
}

/// `foxglove.SceneEntity` (text, triangle and model primitives are never written by gasnav and
/// are kept as raw JSON when read).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SceneEntity {
    pub(crate) timestamp: Time,
    pub(crate) frame_id: String,
    pub(crate) id: String,
    pub(crate) lifetime: Duration,
    pub(crate) frame_locked: bool,
    pub(crate) metadata: Vec<KeyValuePair>,
    pub(crate) arrows: Vec<ArrowPrimitive>,
    pub(crate) cubes: Vec<SizedPrimitive>,
    pub(crate) spheres: Vec<SizedPrimitive>,
    pub(crate) cylinders: Vec<CylinderPrimitive>,
    pub(crate) lines: Vec<LinePrimitive>,
    pub(crate) triangles: Vec<serde_json::Value>,
    pub(crate) texts: Vec<serde_json::Value>,
    pub(crate) models: Vec<serde_json::Value>,
}

impl SceneEntity {
    pub(crate) fn new(timestamp: Time, id: String) -> Self {
        Self {
            timestamp,
            frame_id: crate::MAP_FRAME.to_owned(),
            id,
            lifetime: Duration { sec: 0, nsec: 0 },
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: Vec::new(),
            spheres: Vec::new(),
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: Vec::new(),
            texts: Vec::new(),
            models: Vec::new(),
        }
    }
}

/// `foxglove.SceneEntityDeletion`; `type` 0 = MATCHING_ID.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct SceneEntityDeletion {
    pub(crate) timestamp: Time,
    #[serde(rename = "type")]
    pub(crate) deletion_type: u8,
    pub(crate) id: String,
}

/// `foxglove.SceneUpdate`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct SceneUpdate {
    pub(crate) deletions: Vec<SceneEntityDeletion>,
    pub(crate) entities: Vec<SceneEntity>,
}

/// `gasnav.Pose2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct PlanarPose {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) yaw: f64,
}

/// `gasnav.EpisodeMeta`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct EpisodeMetaMsg {
    pub(crate) timestamp: Time,
    pub(crate) episode: u32,
    /// The seed as a decimal string: JSON numbers lose precision above 2^53.
    pub(crate) seed: String,
    pub(crate) scene: String,
    pub(crate) dt_s: f64,
    pub(crate) source: Vector3,
    pub(crate) base_link_from_velodyne: Pose,
    pub(crate) robot_radius_m: f64,
    pub(crate) attributes: BTreeMap<String, String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct RingSampleMsg {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) concentration: f64,
}

/// `gasnav.GasReadings`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct GasMsg {
    pub(crate) timestamp: Time,
    pub(crate) episode: u32,
    pub(crate) step: u32,
    pub(crate) time_s: f64,
    pub(crate) pose: PlanarPose,
    pub(crate) at_robot: f64,
    pub(crate) ring: Vec<RingSampleMsg>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) wind: Option<Vector2>,
}

/// `gasnav.RewardTerms`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RewardMsg {
    pub(crate) timestamp: Time,
    pub(crate) episode: u32,
    pub(crate) step: u32,
    pub(crate) terms: BTreeMap<String, f64>,
}
