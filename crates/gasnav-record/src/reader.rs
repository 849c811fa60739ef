//! [`Recording`]: an MCAP file written by [`RecordWriter`](crate::RecordWriter) read back into
//! typed [`Episode`]s.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Point2, Point3, Translation3, Vector2, Vector3};

use crate::base64;
use crate::encode::{GOAL_ID, OBSTACLE_ID_PREFIX};
use crate::episode::{
    Episode, EpisodeMeta, Event, EventKind, EventLevel, GasReadings, Pose2, RingSample, StepRecord,
};
use crate::error::{RecordError, Result};
use crate::foxglove::{
    EpisodeMetaMsg, FLOAT32, FrameTransform, GasMsg, Grid, Log, PointCloud, RewardMsg, SceneUpdate,
};
use crate::scene::{ConcentrationGrid, Obstacle};
use crate::schemas::topics;
use crate::{BASE_LINK_FRAME, MAP_FRAME};

/// Episodes loaded from a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The episodes in recording order.
    pub episodes: Vec<Episode>,
    /// `Some(reason)` when [`Recording::recover`] stopped early at a damaged or missing end of
    /// file (the episodes hold everything before it); `None` for a complete file.
    pub truncated: Option<String>,
}

#[derive(Default)]
struct StepParts {
    gas: Option<GasMsg>,
    cloud: Vec<Point3<f32>>,
    obstacles: Vec<(usize, Obstacle)>,
    goal: Option<Point2<f64>>,
    reward: BTreeMap<String, f64>,
    events: Vec<Event>,
    concentration: Option<ConcentrationGrid>,
}

struct EpisodeParts {
    meta: EpisodeMeta,
    steps: BTreeMap<u64, StepParts>,
}

impl Recording {
    /// Reads a complete recording from `path`.
    ///
    /// # Errors
    /// [`RecordError::Io`] if the file cannot be read; [`RecordError::Mcap`] if it is not a
    /// complete MCAP file; [`RecordError::Json`] / [`RecordError::Malformed`] if its messages
    /// are not what gasnav writes.
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| RecordError::io(path, e))?;
        Self::from_bytes(&bytes)
    }

    /// Reads whatever a damaged or unfinished recording still holds (a crash, a write error,
    /// a writer that was killed): every message up to the first unreadable record. Steps whose
    /// messages were cut off are dropped.
    ///
    /// # Errors
    /// [`RecordError::Io`] if the file cannot be read; [`RecordError::Mcap`] if it does not
    /// even start like an MCAP file; [`RecordError::Json`] / [`RecordError::Malformed`] for
    /// messages gasnav did not write.
    pub fn recover(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| RecordError::io(path, e))?;
        Self::recover_bytes(&bytes)
    }

    /// [`Recording::read`] from memory.
    ///
    /// # Errors
    /// As [`Recording::read`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self> {
        Self::parse(bytes, false)
    }

    /// [`Recording::recover`] from memory.
    ///
    /// # Errors
    /// As [`Recording::recover`].
    pub fn recover_bytes(bytes: &[u8]) -> Result<Self> {
        Self::parse(bytes, true)
    }

    /// Every step of every episode, in order.
    pub fn steps(&self) -> impl Iterator<Item = &StepRecord> {
        self.episodes.iter().flat_map(|e| e.steps.iter())
    }

    fn parse(bytes: &[u8], lenient: bool) -> Result<Self> {
        let stream = mcap::MessageStream::new(bytes)?;
        let mut episodes: Vec<EpisodeParts> = Vec::new();
        let mut truncated = None;
        for message in stream {
            let message = match message {
                Ok(m) => m,
                Err(e) if lenient => {
                    truncated = Some(e.to_string());
                    break;
                }
                Err(e) => return Err(e.into()),
            };
            let topic = message.channel.topic.as_str();
            let data: &[u8] = &message.data;
            if topic == topics::EPISODE {
                let msg: EpisodeMetaMsg = decode(topic, data)?;
                episodes.push(EpisodeParts {
                    meta: meta_from_msg(&msg)?,
                    steps: BTreeMap::new(),
                });
                continue;
            }
            let Some(ep) = episodes.last_mut() else {
                return Err(RecordError::Malformed(format!(
                    "message on {topic} before any {} message",
                    topics::EPISODE
                )));
            };
            let step = ep.steps.entry(message.log_time).or_default();
            match topic {
                topics::TF => {
                    // The planar pose is read exactly from /gas; /tf is checked for frames only.
                    let tf: FrameTransform = decode(topic, data)?;
                    if tf.parent_frame_id != MAP_FRAME && tf.parent_frame_id != BASE_LINK_FRAME {
                        return Err(RecordError::Malformed(format!(
                            "unexpected transform parent frame {}",
                            tf.parent_frame_id
                        )));
                    }
                }
                topics::CLOUD => step.cloud = cloud_from_msg(&decode(topic, data)?)?,
                topics::SCENE => read_scene(&decode(topic, data)?, step)?,
                topics::CONCENTRATION => {
                    step.concentration = Some(grid_from_msg(&decode(topic, data)?)?);
                }
                topics::GAS => step.gas = Some(decode(topic, data)?),
                topics::REWARD => {
                    let r: RewardMsg = decode(topic, data)?;
                    step.reward = r.terms;
                }
                topics::EVENTS => step.events.push(event_from_msg(&decode(topic, data)?)),
                other => {
                    tracing::debug!(topic = other, "skipping a topic gasnav does not write");
                }
            }
        }
        let mut out = Vec::with_capacity(episodes.len());
        for ep in episodes {
            let mut steps = Vec::with_capacity(ep.steps.len());
            for (log_ns, parts) in ep.steps {
                match assemble(parts) {
                    Some(s) => steps.push(s),
                    None if lenient => {}
                    None => {
                        return Err(RecordError::Malformed(format!(
                            "episode {}: messages at {log_ns} ns have no {} message",
                            ep.meta.episode,
                            topics::GAS
                        )));
                    }
                }
            }
            out.push(Episode {
                meta: ep.meta,
                steps,
            });
        }
        Ok(Self {
            episodes: out,
            truncated,
        })
    }
}

fn decode<T: serde::de::DeserializeOwned>(topic: &str, data: &[u8]) -> Result<T> {
    serde_json::from_slice(data).map_err(|e| RecordError::json(topic, e))
}

fn assemble(parts: StepParts) -> Option<StepRecord> {
    let gas = parts.gas?;
    let mut obstacles = parts.obstacles;
    obstacles.sort_by_key(|(i, _)| *i);
    Some(StepRecord {
        step: gas.step,
        time_s: gas.time_s,
        pose: Pose2::new(gas.pose.x, gas.pose.y, gas.pose.yaw),
        cloud_velodyne: parts.cloud,
        obstacles: obstacles.into_iter().map(|(_, o)| o).collect(),
        local_goal_m: parts.goal,
        gas: GasReadings {
            at_robot: gas.at_robot,
            ring: gas
                .ring
                .iter()
                .map(|s| RingSample {
                    position_m: Point2::new(s.x, s.y),
                    concentration: s.concentration,
                })
                .collect(),
            wind_m_s: gas.wind.map(|w| Vector2::new(w.x, w.y)),
        },
        reward: parts.reward,
        events: parts.events,
        concentration: parts.concentration,
    })
}

fn meta_from_msg(msg: &EpisodeMetaMsg) -> Result<EpisodeMeta> {
    let seed = msg.seed.parse::<u64>().map_err(|e| {
        RecordError::Malformed(format!("episode seed {:?} is not a u64: {e}", msg.seed))
    })?;
    let p = msg.base_link_from_velodyne.position;
    Ok(EpisodeMeta {
        episode: msg.episode,
        seed,
        scene: msg.scene.clone(),
        dt_s: msg.dt_s,
        source_m: Point3::new(msg.source.x, msg.source.y, msg.source.z),
        base_link_from_velodyne: Isometry3::from_parts(
            Translation3::new(p.x, p.y, p.z),
            msg.base_link_from_velodyne.orientation.to_unit(),
        ),
        robot_radius_m: msg.robot_radius_m,
        attributes: msg.attributes.clone(),
    })
}

fn float32_xyz_offsets(msg: &PointCloud) -> Option<[usize; 3]> {
    let find = |name: &str| {
        msg.fields
            .iter()
            .find(|f| f.name == name && f.numeric_type == FLOAT32)
            .map(|f| f.offset as usize)
    };
    Some([find("x")?, find("y")?, find("z")?])
}

fn cloud_from_msg(msg: &PointCloud) -> Result<Vec<Point3<f32>>> {
    let bytes = base64::decode(&msg.data)
        .ok_or_else(|| RecordError::Malformed("point cloud data is not base64".to_owned()))?;
    let offsets = float32_xyz_offsets(msg).ok_or_else(|| {
        RecordError::Malformed("point cloud lacks FLOAT32 x, y, z fields".to_owned())
    })?;
    let stride = msg.point_stride as usize;
    if stride == 0 || offsets.iter().any(|&o| o + 4 > stride) || bytes.len() % stride != 0 {
        return Err(RecordError::Malformed(format!(
            "point cloud of {} bytes does not fit stride {stride} and offsets {offsets:?}",
            bytes.len()
        )));
    }
    let f32_at = |chunk: &[u8], o: usize| -> f32 {
        let mut b = [0u8; 4];
        if let Some(src) = chunk.get(o..o + 4) {
            b.copy_from_slice(src);
        }
        f32::from_le_bytes(b)
    };
    Ok(bytes
        .chunks_exact(stride)
        .map(|c| {
            Point3::new(
                f32_at(c, offsets[0]),
                f32_at(c, offsets[1]),
                f32_at(c, offsets[2]),
            )
        })
        .collect())
}

fn grid_from_msg(msg: &Grid) -> Result<ConcentrationGrid> {
    let bytes = base64::decode(&msg.data)
        .ok_or_else(|| RecordError::Malformed("grid data is not base64".to_owned()))?;
    let ok_layout = msg.cell_stride == 4
        && msg.row_stride == msg.column_count.saturating_mul(4)
        && msg.fields.len() == 1
        && msg
            .fields
            .first()
            .is_some_and(|f| f.offset == 0 && f.numeric_type == FLOAT32)
        && (msg.cell_size.x - msg.cell_size.y).abs() <= f64::EPSILON * msg.cell_size.x.abs()
        && msg.row_stride > 0
        && bytes.len() % msg.row_stride as usize == 0;
    if !ok_layout {
        return Err(RecordError::Malformed(
            "grid is not a single FLOAT32 field on square cells, as gasnav writes".to_owned(),
        ));
    }
    let values: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    let height = u32::try_from(bytes.len() / msg.row_stride as usize)
        .map_err(|_| RecordError::Malformed("grid has too many rows".to_owned()))?;
    ConcentrationGrid::new(
        Point2::new(msg.pose.position.x, msg.pose.position.y),
        msg.cell_size.x,
        msg.column_count,
        height,
        values,
    )
}

fn read_scene(update: &SceneUpdate, step: &mut StepParts) -> Result<()> {
    for entity in &update.entities {
        if let Some(index) = entity.id.strip_prefix(OBSTACLE_ID_PREFIX) {
            let index: usize = index.parse().map_err(|_| {
                RecordError::Malformed(format!("bad obstacle entity id {}", entity.id))
            })?;
            let obstacle = if let Some(c) = entity.cubes.first() {
                let p = c.pose.position;
                Obstacle::Box {
                    centre_m: Point3::new(p.x, p.y, p.z),
                    size_m: Vector3::new(c.size.x, c.size.y, c.size.z),
                    yaw_rad: c.pose.orientation.yaw(),
                }
            } else if let Some(c) = entity.cylinders.first() {
                let p = c.pose.position;
                Obstacle::Cylinder {
                    centre_m: Point3::new(p.x, p.y, p.z),
                    radius_m: 0.5 * c.size.x,
                    height_m: c.size.z,
                }
            } else {
                return Err(RecordError::Malformed(format!(
                    "obstacle entity {} has neither a cube nor a cylinder",
                    entity.id
                )));
            };
            step.obstacles.push((index, obstacle));
        } else if entity.id == GOAL_ID
            && let Some(s) = entity.spheres.first()
        {
            step.goal = Some(Point2::new(s.pose.position.x, s.pose.position.y));
        }
    }
    Ok(())
}

fn event_from_msg(log: &Log) -> Event {
    let (kind, message) = match log.message.split_once(": ") {
        Some((tag, rest)) => match EventKind::from_tag(tag) {
            Some(kind) => (kind, rest.to_owned()),
            None => (EventKind::Note, log.message.clone()),
        },
        None => match EventKind::from_tag(log.message.trim_end_matches(':')) {
            Some(kind) => (kind, String::new()),
            None => (EventKind::Note, log.message.clone()),
        },
    };
    Event {
        kind,
        level: EventLevel::from_foxglove(log.level),
        message,
    }
}
