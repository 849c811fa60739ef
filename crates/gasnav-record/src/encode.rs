//! Conversion of recording types into Foxglove / gasnav messages (the inverse is in `decode`).

use nalgebra::{Point2, Point3};

use crate::episode::{EpisodeMeta, Event, GasReadings, StepRecord};
use crate::foxglove::{
    ArrowPrimitive, Color, CylinderPrimitive, EpisodeMetaMsg, FLOAT32, FrameTransform, GasMsg,
    Grid, LinePrimitive, Log, PackedElementField, PlanarPose, PointCloud, Pose, RewardMsg,
    RingSampleMsg, SceneEntity, SceneEntityDeletion, SceneUpdate, SizedPrimitive, Time, Vector2,
    Vector3,
};
use crate::scene::{ConcentrationGrid, Obstacle};
use crate::{BASE_LINK_FRAME, MAP_FRAME, VELODYNE_FRAME, base64};

/// Colours used in Foxglove (and, as RGB, in the plots): documented in the README.
pub(crate) const OBSTACLE_COLOR: Color = Color::rgba(0.45, 0.45, 0.5, 0.9);
pub(crate) const SOURCE_COLOR: Color = Color::rgba(0.85, 0.1, 0.1, 1.0);
pub(crate) const GOAL_COLOR: Color = Color::rgba(0.1, 0.7, 0.2, 1.0);
pub(crate) const TRAJECTORY_COLOR: Color = Color::rgba(0.1, 0.3, 0.9, 1.0);
pub(crate) const ROBOT_COLOR: Color = Color::rgba(0.95, 0.6, 0.1, 0.9);

pub(crate) const OBSTACLE_ID_PREFIX: &str = "obstacle/";
pub(crate) const SOURCE_ID: &str = "source";
pub(crate) const GOAL_ID: &str = "local_goal";
pub(crate) const TRAJECTORY_ID: &str = "trajectory";
pub(crate) const ROBOT_ID: &str = "robot";

pub(crate) fn meta_msg(t: Time, meta: &EpisodeMeta) -> EpisodeMetaMsg {
    let iso = &meta.base_link_from_velodyne;
    let v = iso.translation.vector;
    EpisodeMetaMsg {
        timestamp: t,
        episode: meta.episode,
        seed: meta.seed.to_string(),
        scene: meta.scene.clone(),
        dt_s: meta.dt_s,
        source: vec3(meta.source_m),
        base_link_from_velodyne: Pose {
            position: Vector3 {
                x: v.x,
                y: v.y,
                z: v.z,
            },
            orientation: crate::foxglove::Quaternion::from_unit(&iso.rotation),
        },
        robot_radius_m: meta.robot_radius_m,
        attributes: meta.attributes.clone(),
    }
}

/// `map -> base_link` and `base_link -> velodyne`.
pub(crate) fn transforms(t: Time, meta: &EpisodeMeta, step: &StepRecord) -> [FrameTransform; 2] {
    [
        FrameTransform::from_isometry(t, MAP_FRAME, BASE_LINK_FRAME, &step.pose.to_isometry3()),
        FrameTransform::from_isometry(
            t,
            BASE_LINK_FRAME,
            VELODYNE_FRAME,
            &meta.base_link_from_velodyne,
        ),
    ]
}

/// Packs every `keep_every`-th point as little-endian FLOAT32 x, y, z (stride 12) into `bytes`
/// and base64 into `text`; both buffers are reused across calls.
pub(crate) fn point_cloud(
    t: Time,
    points: &[Point3<f32>],
    keep_every: usize,
    bytes: &mut Vec<u8>,
    text: &mut String,
) -> PointCloud {
    bytes.clear();
    text.clear();
    for p in points.iter().step_by(keep_every.max(1)) {
        bytes.extend_from_slice(&p.x.to_le_bytes());
        bytes.extend_from_slice(&p.y.to_le_bytes());
        bytes.extend_from_slice(&p.z.to_le_bytes());
    }
    base64::encode_into(bytes, text);
    PointCloud {
        timestamp: t,
        frame_id: VELODYNE_FRAME.to_owned(),
        pose: Pose::IDENTITY,
        point_stride: 12,
        fields: xyz_fields(),
        data: std::mem::take(text),
    }
}

pub(crate) fn xyz_fields() -> Vec<PackedElementField> {
    ["x", "y", "z"]
        .iter()
        .zip([0u32, 4, 8])
        .map(|(name, offset)| PackedElementField {
            name: (*name).to_owned(),
            offset,
            numeric_type: FLOAT32,
        })
        .collect()
}

pub(crate) fn grid(t: Time, g: &ConcentrationGrid, bytes: &mut Vec<u8>) -> Grid {
    bytes.clear();
    for v in &g.values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let mut data = String::new();
    base64::encode_into(bytes, &mut data);
    Grid {
        timestamp: t,
        frame_id: MAP_FRAME.to_owned(),
        pose: Pose::at(g.origin_m.x, g.origin_m.y, 0.0, 0.0),
        column_count: g.width,
        cell_size: Vector2 {
            x: g.resolution_m,
            y: g.resolution_m,
        },
        row_stride: g.width.saturating_mul(4),
        cell_stride: 4,
        fields: vec![PackedElementField {
            name: "concentration".to_owned(),
            offset: 0,
            numeric_type: FLOAT32,
        }],
        data,
    }
}

fn vec3(p: Point3<f64>) -> Vector3 {
    Vector3 {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

fn obstacle_entity(t: Time, index: usize, o: &Obstacle) -> SceneEntity {
    let mut e = SceneEntity::new(t, format!("{OBSTACLE_ID_PREFIX}{index}"));
    match o {
        Obstacle::Box {
            centre_m,
            size_m,
            yaw_rad,
        } => e.cubes.push(SizedPrimitive {
            pose: Pose::at(centre_m.x, centre_m.y, centre_m.z, *yaw_rad),
            size: Vector3 {
                x: size_m.x,
                y: size_m.y,
                z: size_m.z,
            },
            color: OBSTACLE_COLOR,
        }),
        Obstacle::Cylinder {
            centre_m,
            radius_m,
            height_m,
        } => e.cylinders.push(CylinderPrimitive {
            pose: Pose::at(centre_m.x, centre_m.y, centre_m.z, 0.0),
            size: Vector3 {
                x: 2.0 * radius_m,
                y: 2.0 * radius_m,
                z: *height_m,
            },
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: OBSTACLE_COLOR,
        }),
    }
    e
}

fn sphere_entity(t: Time, id: &str, p: Point3<f64>, diameter_m: f64, color: Color) -> SceneEntity {
    let mut e = SceneEntity::new(t, id.to_owned());
    e.spheres.push(SizedPrimitive {
        pose: Pose::at(p.x, p.y, p.z, 0.0),
        size: Vector3 {
            x: diameter_m,
            y: diameter_m,
            z: diameter_m,
        },
        color,
    });
    e
}

/// The scene of one step. `previous_obstacles` is the obstacle count of the previous step (its
/// surplus entities are deleted); `trajectory` holds the positions so far, this step included.
pub(crate) fn scene_update(
    t: Time,
    meta: &EpisodeMeta,
    step: &StepRecord,
    previous_obstacles: usize,
    trajectory: &[Point2<f64>],
) -> SceneUpdate {
    let mut deletions = Vec::new();
    let mut entities: Vec<SceneEntity> = step
        .obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| obstacle_entity(t, i, o))
        .collect();
    for i in step.obstacles.len()..previous_obstacles {
        deletions.push(SceneEntityDeletion {
            timestamp: t,
            deletion_type: 0,
            id: format!("{OBSTACLE_ID_PREFIX}{i}"),
        });
    }
    entities.push(sphere_entity(
        t,
        SOURCE_ID,
        meta.source_m,
        0.15,
        SOURCE_COLOR,
    ));
    match step.local_goal_m {
        Some(g) => entities.push(sphere_entity(
            t,
            GOAL_ID,
            Point3::new(g.x, g.y, 0.05),
            0.1,
            GOAL_COLOR,
        )),
        None => deletions.push(SceneEntityDeletion {
            timestamp: t,
            deletion_type: 0,
            id: GOAL_ID.to_owned(),
        }),
    }
    let mut traj = SceneEntity::new(t, TRAJECTORY_ID.to_owned());
    traj.lines.push(LinePrimitive {
        line_type: 0,
        pose: Pose::IDENTITY,
        thickness: 0.02,
        scale_invariant: false,
        points: trajectory
            .iter()
            .map(|p| Vector3 {
                x: p.x,
                y: p.y,
                z: 0.01,
            })
            .collect(),
        color: TRAJECTORY_COLOR,
        colors: Vec::new(),
        indices: Vec::new(),
    });
    entities.push(traj);
    let r = meta.robot_radius_m;
    let mut robot = SceneEntity::new(t, ROBOT_ID.to_owned());
    robot.frame_id = BASE_LINK_FRAME.to_owned();
    robot.frame_locked = true;
    robot.cylinders.push(CylinderPrimitive {
        pose: Pose::at(0.0, 0.0, 0.05, 0.0),
        size: Vector3 {
            x: 2.0 * r,
            y: 2.0 * r,
            z: 0.1,
        },
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: ROBOT_COLOR,
    });
    robot.arrows.push(ArrowPrimitive {
        pose: Pose::at(0.0, 0.0, 0.12, 0.0),
        shaft_length: 1.5 * r,
        shaft_diameter: 0.2 * r,
        head_length: 0.5 * r,
        head_diameter: 0.5 * r,
        color: ROBOT_COLOR,
    });
    entities.push(robot);
    SceneUpdate {
        deletions,
        entities,
    }
}

pub(crate) fn gas_msg(t: Time, episode: u32, step: &StepRecord) -> GasMsg {
    let GasReadings {
        at_robot,
        ring,
        wind_m_s,
    } = &step.gas;
    GasMsg {
        timestamp: t,
        episode,
        step: step.step,
        time_s: step.time_s,
        pose: PlanarPose {
            x: step.pose.x_m,
            y: step.pose.y_m,
            yaw: step.pose.yaw_rad,
        },
        at_robot: *at_robot,
        ring: ring
            .iter()
            .map(|s| RingSampleMsg {
                x: s.position_m.x,
                y: s.position_m.y,
                concentration: s.concentration,
            })
            .collect(),
        wind: wind_m_s.map(|w| Vector2 { x: w.x, y: w.y }),
    }
}

pub(crate) fn reward_msg(t: Time, episode: u32, step: &StepRecord) -> RewardMsg {
    RewardMsg {
        timestamp: t,
        episode,
        step: step.step,
        terms: step.reward.clone(),
    }
}

pub(crate) fn log_msg(t: Time, episode: u32, step: u32, event: &Event) -> Log {
    Log {
        timestamp: t,
        level: event.level.to_foxglove(),
        message: format!("{}: {}", event.kind.tag(), event.message),
        name: format!("gasnav/episode/{episode}/step/{step}"),
        file: String::new(),
        line: 0,
    }
}
