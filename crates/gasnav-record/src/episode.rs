//! Plain, serde-able recording types: an [`Episode`] is an [`EpisodeMeta`] plus [`StepRecord`]s.
//!
//! These types deliberately depend on nothing but nalgebra, so a task or simulator converts its
//! own state into them (one struct literal per step) and this crate needs no other gasnav crate.

use std::collections::BTreeMap;

use nalgebra::{Isometry2, Isometry3, Point2, Point3, Translation3, UnitQuaternion, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::{RecordError, Result};
use crate::scene::{ConcentrationGrid, Obstacle};

/// A planar robot pose of `base_link` in `map`: position in m, heading in rad (REP-103).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Pose2 {
    /// x position, m.
    pub x_m: f64,
    /// y position, m.
    pub y_m: f64,
    /// Heading about z, rad, wrapped to (-pi, pi].
    pub yaw_rad: f64,
}

impl Pose2 {
    /// A pose from position (m) and heading (rad).
    #[must_use]
    pub const fn new(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        Self { x_m, y_m, yaw_rad }
    }

    /// The position as a point, m.
    #[must_use]
    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x_m, self.y_m)
    }

    /// `map_from_base_link` as a 2D isometry.
    #[must_use]
    pub fn to_isometry2(&self) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(self.x_m, self.y_m), self.yaw_rad)
    }

    /// `map_from_base_link` as a 3D isometry (z = 0, rotation about z).
    #[must_use]
    pub fn to_isometry3(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x_m, self.y_m, 0.0),
            UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), self.yaw_rad),
        )
    }

    fn is_finite(&self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite() && self.yaw_rad.is_finite()
    }
}

impl From<Isometry2<f64>> for Pose2 {
    fn from(iso: Isometry2<f64>) -> Self {
        Self::new(iso.translation.x, iso.translation.y, iso.rotation.angle())
    }
}

/// One gas sample at a position (on the sampling ring around the robot), concentration in the
/// plume model's unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RingSample {
    /// Sample position in `map`, m.
    pub position_m: Point2<f64>,
    /// Measured concentration.
    pub concentration: f64,
}

/// Gas readings of one step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct GasReadings {
    /// Concentration C(t) at the robot.
    pub at_robot: f64,
    /// Ring samples, in the sampler's order (may be empty).
    pub ring: Vec<RingSample>,
    /// Wind velocity in `map`, m/s, when measured.
    pub wind_m_s: Option<Vector2<f64>>,
}

/// Severity of an [`Event`] (maps onto `foxglove.LogLevel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum EventLevel {
    /// Debug detail.
    Debug,
    /// Normal progress (goal changes, success).
    #[default]
    Info,
    /// Something went wrong in the episode (collision, timeout).
    Warning,
    /// The run itself failed.
    Error,
}

impl EventLevel {
    pub(crate) const fn to_foxglove(self) -> u8 {
        match self {
            Self::Debug => 1,
            Self::Info => 2,
            Self::Warning => 3,
            Self::Error => 4,
        }
    }

    pub(crate) const fn from_foxglove(level: u8) -> Self {
        match level {
            1 => Self::Debug,
            3 => Self::Warning,
            4 | 5 => Self::Error,
            _ => Self::Info,
        }
    }
}

/// What happened in an [`Event`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum EventKind {
    /// The robot footprint touched an obstacle.
    Collision,
    /// The robot reached the source.
    Success,
    /// The expert proposed a new local goal.
    GoalChange,
    /// The episode hit its step limit.
    Timeout,
    /// Anything else worth a line in the log.
    Note,
}

impl EventKind {
    /// Every kind, in declaration order.
    pub const ALL: [Self; 5] = [
        Self::Collision,
        Self::Success,
        Self::GoalChange,
        Self::Timeout,
        Self::Note,
    ];

    /// The tag written in front of the log line (`"collision"`, `"goal_change"`, ...).
    #[must_use]
    pub const fn tag(self) -> &'static str {
        match self {
            Self::Collision => "collision",
            Self::Success => "success",
            Self::GoalChange => "goal_change",
            Self::Timeout => "timeout",
            Self::Note => "note",
        }
    }

    /// Parses a tag written by [`EventKind::tag`].
    #[must_use]
    pub fn from_tag(tag: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.tag() == tag)
    }
}

/// An episode event, recorded as one `foxglove.Log` line `"<tag>: <message>"`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Event {
    /// What happened.
    pub kind: EventKind,
    /// Severity.
    pub level: EventLevel,
    /// Free text (may be empty).
    pub message: String,
}

impl Event {
    /// An event with the level usual for its kind (warning for collision and timeout, else info).
    #[must_use]
    pub fn new(kind: EventKind, message: impl Into<String>) -> Self {
        let level = match kind {
            EventKind::Collision | EventKind::Timeout => EventLevel::Warning,
            _ => EventLevel::Info,
        };
        Self {
            kind,
            level,
            message: message.into(),
        }
    }
}

/// Static facts of one episode, written once at its start on `/gasnav/episode`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeMeta {
    /// Episode number within the run.
    pub episode: u32,
    /// Seed the episode was generated from.
    pub seed: u64,
    /// Scene name or kind (e.g. `"S_r 4x4, 30 boxes"`).
    pub scene: String,
    /// Control period, s.
    pub dt_s: f64,
    /// Gas source position in `map`, m (z is the release height).
    pub source_m: Point3<f64>,
    /// Pose of the `velodyne` frame in `base_link` (`base_link_from_velodyne`).
    pub base_link_from_velodyne: Isometry3<f64>,
    /// Robot radius used to draw the robot, m.
    pub robot_radius_m: f64,
    /// Free-form key/value annotations (expert, policy checkpoint, ...).
    pub attributes: BTreeMap<String, String>,
}

impl EpisodeMeta {
    /// Metadata with the TurtleBot3 Burger's LiDAR mount (velodyne 0.172 m above `base_link`,
    /// 0.032 m behind it, as in the project's URDF), a 0.1 m robot radius and no attributes.
    #[must_use]
    pub fn new(
        episode: u32,
        seed: u64,
        scene: impl Into<String>,
        dt_s: f64,
        source_m: Point3<f64>,
    ) -> Self {
        Self {
            episode,
            seed,
            scene: scene.into(),
            dt_s,
            source_m,
            base_link_from_velodyne: Isometry3::translation(-0.032, 0.0, 0.172),
            robot_radius_m: 0.1,
            attributes: BTreeMap::new(),
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        let what = format!("episode {} metadata", self.episode);
        let t = &self.base_link_from_velodyne;
        let finite = self.dt_s.is_finite()
            && self.source_m.coords.iter().all(|v| v.is_finite())
            && t.translation.vector.iter().all(|v| v.is_finite())
            && t.rotation.coords.iter().all(|v| v.is_finite())
            && self.robot_radius_m.is_finite();
        if !finite {
            return Err(RecordError::invalid(what, "all numbers must be finite"));
        }
        if self.dt_s <= 0.0 || self.robot_radius_m <= 0.0 {
            return Err(RecordError::invalid(
                what,
                format!(
                    "dt_s ({}) and robot_radius_m ({}) must be > 0",
                    self.dt_s, self.robot_radius_m
                ),
            ));
        }
        Ok(())
    }
}

/// Everything recorded at one control step.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StepRecord {
    /// Step index within the episode (0 = the state after reset).
    pub step: u32,
    /// Time since the episode start, s; strictly increasing within an episode.
    pub time_s: f64,
    /// Robot pose `map_from_base_link`.
    pub pose: Pose2,
    /// LiDAR points in the `velodyne` frame, m (may be empty).
    pub cloud_velodyne: Vec<Point3<f32>>,
    /// Obstacles in `map` at this step (moving obstacles change between steps).
    pub obstacles: Vec<Obstacle>,
    /// The local goal proposed by the expert, in `map`, m.
    pub local_goal_m: Option<Point2<f64>>,
    /// Gas readings.
    pub gas: GasReadings,
    /// Reward terms by name (e.g. `yaw`, `obstacle`, `guide`, `step`, `total`).
    pub reward: BTreeMap<String, f64>,
    /// Events of this step, in order.
    pub events: Vec<Event>,
    /// A concentration map to publish at this step (e.g. only at step 0 for a static field).
    pub concentration: Option<ConcentrationGrid>,
}

impl StepRecord {
    /// A step with a time and pose and nothing else; fill the other fields directly.
    #[must_use]
    pub fn new(step: u32, time_s: f64, pose: Pose2) -> Self {
        Self {
            step,
            time_s,
            pose,
            ..Self::default()
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        let what = |part: &str| format!("step {} {part}", self.step);
        if !(self.time_s.is_finite() && self.time_s >= 0.0) {
            return Err(RecordError::invalid(
                what("time"),
                format!("time_s must be finite and >= 0, got {}", self.time_s),
            ));
        }
        if !self.pose.is_finite() {
            return Err(RecordError::invalid(
                what("pose"),
                format!("{:?}", self.pose),
            ));
        }
        if let Some(g) = self.local_goal_m
            && !(g.x.is_finite() && g.y.is_finite())
        {
            return Err(RecordError::invalid(what("local goal"), format!("{g:?}")));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            o.validate(&what(&format!("obstacle {i}")))?;
        }
        let gas_finite = self.gas.at_robot.is_finite()
            && self.gas.ring.iter().all(|s| {
                s.concentration.is_finite()
                    && s.position_m.x.is_finite()
                    && s.position_m.y.is_finite()
            })
            && self
                .gas
                .wind_m_s
                .is_none_or(|w| w.x.is_finite() && w.y.is_finite());
        if !gas_finite {
            return Err(RecordError::invalid(
                what("gas readings"),
                "values must be finite",
            ));
        }
        if let Some((name, v)) = self.reward.iter().find(|(_, v)| !v.is_finite()) {
            return Err(RecordError::invalid(
                what("reward"),
                format!("term `{name}` is {v}"),
            ));
        }
        if let Some(grid) = &self.concentration {
            grid.validate(&what("concentration grid"))?;
        }
        Ok(())
    }
}

/// One recorded episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Static facts.
    pub meta: EpisodeMeta,
    /// Steps in time order.
    pub steps: Vec<StepRecord>,
}

impl Episode {
    /// The robot positions of all steps, m (the trajectory).
    #[must_use]
    pub fn trajectory_m(&self) -> Vec<Point2<f64>> {
        self.steps.iter().map(|s| s.pose.position()).collect()
    }

    /// The distinct local goals in order of first appearance (consecutive repeats collapsed), m.
    #[must_use]
    pub fn local_goals_m(&self) -> Vec<Point2<f64>> {
        let mut goals: Vec<Point2<f64>> = Vec::new();
        for g in self.steps.iter().filter_map(|s| s.local_goal_m) {
            if goals.last() != Some(&g) {
                goals.push(g);
            }
        }
        goals
    }

    /// The last concentration grid recorded in the episode, if any.
    #[must_use]
    pub fn last_concentration(&self) -> Option<&ConcentrationGrid> {
        self.steps
            .iter()
            .rev()
            .find_map(|s| s.concentration.as_ref())
    }
}
