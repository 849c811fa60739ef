//! The simulated world: a robot in a scene, stepped with actions over the control period.
//!
//! One [`World::step`] lasts `control_period_s` and is split into `collision_substeps` equal
//! sub-steps; in each, moving obstacles advance (bouncing off walls and each other), then the robot
//! pose is integrated exactly ([`integrate_unicycle`]) and checked for contact. On the first
//! contact the robot stays at its last contact-free pose and the step reports the collision and
//! what it touched ([`Contact`]).
//!
//! [`World::keeps_clear`] answers the counterfactual question a collision audit asks: could some
//! sequence of actions from this state have kept the robot clear for the next steps? It searches
//! the action sequences depth first on copies of the world, movers included, so its answer is
//! exact for the simulator.

use nalgebra::{Isometry3, Point2, Point3};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::action::{Action, WheelSpeeds};
use crate::drive::{BodyVelocity, integrate_unicycle};
use crate::error::{Result, SimError};
use crate::geometry;
use crate::grid::OccupancyGrid;
use crate::lidar::{LidarCaster, LidarScan, scan_with};
use crate::obstacle::{Motion, Obstacle, Room};
use crate::pose::Pose2;
use crate::robot::RobotModel;
use crate::scene::Scene;

/// World stepping parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldConfig {
    /// Duration of one action (s; DESIGN.md: 0.5).
    pub control_period_s: f64,
    /// Collision-check sub-steps per control period (count; 10 -> at most 8.25 mm of travel each).
    pub collision_substeps: usize,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            control_period_s: 0.5,
            collision_substeps: 10,
        }
    }
}

impl WorldConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if !(self.control_period_s.is_finite() && self.control_period_s > 0.0) {
            return Err(SimError::InvalidConfig {
                field: "control_period_s",
                value: self.control_period_s,
                reason: "must be positive and finite",
            });
        }
        if self.collision_substeps == 0 || self.collision_substeps > 10_000 {
            return Err(SimError::InvalidConfig {
                field: "collision_substeps",
                value: self.collision_substeps as f64,
                reason: "must be in 1..=10000",
            });
        }
        Ok(())
    }
}

/// Most steps [`World::keeps_clear`] looks ahead (its search grows as actions^steps).
pub const MAX_KEEP_CLEAR_STEPS: usize = 12;

/// What the robot touched in a step that collided ([`StepReport::contact`]).
///
/// Within a collision sub-step the movers advance before the robot, so a head-on closing whose
/// last sub-step gap the mover closes reads [`Contact::StruckByMover`]; a mover that moves away
/// more slowly than the robot follows reads [`Contact::IntoMover`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Contact {
    /// The robot's own motion took a footprint corner onto a wall.
    Wall,
    /// The robot's own motion took it onto a still obstacle (index into [`World::obstacles`]).
    Obstacle {
        /// Index of the obstacle.
        index: usize,
    },
    /// The robot's own motion took it onto a moving obstacle.
    IntoMover {
        /// Index of the obstacle.
        index: usize,
    },
    /// A moving obstacle's motion ran it into the robot.
    StruckByMover {
        /// Index of the obstacle.
        index: usize,
    },
}

impl Contact {
    /// Lower-case name of the variant, without the index (`wall`, `obstacle`, `into_mover`,
    /// `struck_by_mover`), as in CSV files.
    #[must_use]
    pub const fn kind_str(self) -> &'static str {
        match self {
            Self::Wall => "wall",
            Self::Obstacle { .. } => "obstacle",
            Self::IntoMover { .. } => "into_mover",
            Self::StruckByMover { .. } => "struck_by_mover",
        }
    }

    /// Reads the text [`Contact`]'s `Display` writes; `None` when it is not such a text.
    #[must_use]
    pub fn parse(text: &str) -> Option<Self> {
        if text == "wall" {
            return Some(Self::Wall);
        }
        let (kind, index) = text.split_once(':')?;
        let index = index.parse().ok()?;
        match kind {
            "obstacle" => Some(Self::Obstacle { index }),
            "into_mover" => Some(Self::IntoMover { index }),
            "struck_by_mover" => Some(Self::StruckByMover { index }),
            _ => None,
        }
    }
}

/// `wall`, or the kind and the obstacle index: `obstacle:3`, `into_mover:0`,
/// `struck_by_mover:1` (the text [`Contact::parse`] reads back).
impl std::fmt::Display for Contact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Wall => f.write_str("wall"),
            Self::Obstacle { index }
            | Self::IntoMover { index }
            | Self::StruckByMover { index } => {
                write!(f, "{}:{index}", self.kind_str())
            }
        }
    }
}

/// Outcome of one [`World::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Robot pose after the step (the last contact-free pose on collision).
    pub pose: Pose2,
    /// Whether the robot footprint touched an obstacle or wall during the step.
    pub collided: bool,
    /// What it touched first (`Some` exactly when `collided`).
    pub contact: Option<Contact>,
    /// Simulated time after the step (s).
    pub time_s: f64,
}

/// A robot in a room with (possibly moving) obstacles.
#[derive(Debug, Clone)]
pub struct World {
    robot: RobotModel,
    config: WorldConfig,
    room: Room,
    obstacles: Vec<Obstacle>,
    source: Point2<f64>,
    pose: Pose2,
    time_s: f64,
}

impl World {
    /// A world holding `scene` with the robot at the scene's start pose.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a bad config, [`SimError::InvalidObstacle`] for a bad
    /// obstacle, [`SimError::NonFinite`] for a non-finite start pose.
    pub fn new(robot: RobotModel, scene: Scene, config: WorldConfig) -> Result<Self> {
        config.validate()?;
        for o in &scene.obstacles {
            o.validate()?;
        }
        if !scene.start.is_finite() {
            return Err(SimError::NonFinite { what: "start pose" });
        }
        Ok(Self {
            robot,
            config,
            room: scene.room,
            obstacles: scene.obstacles,
            source: scene.source,
            pose: scene.start,
            time_s: 0.0,
        })
    }

    /// The robot model.
    #[must_use]
    pub fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// The stepping configuration.
    #[must_use]
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// The room.
    #[must_use]
    pub fn room(&self) -> &Room {
        &self.room
    }

    /// Obstacles at the current time.
    #[must_use]
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The gas-source position (m).
    #[must_use]
    pub fn source(&self) -> Point2<f64> {
        self.source
    }

    /// Current robot pose.
    #[must_use]
    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// Teleports the robot (no collision check).
    ///
    /// # Errors
    /// [`SimError::NonFinite`] for a non-finite pose.
    pub fn set_pose(&mut self, pose: Pose2) -> Result<()> {
        if !pose.is_finite() {
            return Err(SimError::NonFinite { what: "pose" });
        }
        self.pose = Pose2::new(pose.x_m, pose.y_m, pose.yaw_rad);
        Ok(())
    }

    /// Simulated time since the world was created (s).
    #[must_use]
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Applies `action` for one control period.
    pub fn step(&mut self, action: Action) -> StepReport {
        self.step_wheels(action.wheel_speeds())
    }

    /// Applies constant `wheels` for one control period (non-finite speeds act as stop).
    pub fn step_wheels(&mut self, wheels: WheelSpeeds) -> StepReport {
        let wheels = if wheels.left_rad_s.is_finite() && wheels.right_rad_s.is_finite() {
            wheels
        } else {
            WheelSpeeds::new(0.0, 0.0)
        };
        let vel = BodyVelocity::from_wheels(&self.robot, wheels);
        let n = self.config.collision_substeps;
        let dt = self.config.control_period_s / n as f64;
        let mut contact = None;
        for _ in 0..n {
            if let Some(index) = self.advance_movers(dt) {
                contact = Some(Contact::StruckByMover { index });
                break;
            }
            let next = integrate_unicycle(&self.pose, vel, dt);
            let touch =
                geometry::first_contact(&self.robot.footprint, &next, &self.room, &self.obstacles);
            if let Some(touch) = touch {
                contact = Some(match touch {
                    geometry::Touch::Wall => Contact::Wall,
                    geometry::Touch::Obstacle(index) => {
                        let moving = self.obstacles.get(index).is_some_and(Obstacle::is_moving);
                        if moving {
                            Contact::IntoMover { index }
                        } else {
                            Contact::Obstacle { index }
                        }
                    }
                });
                break;
            }
            self.pose = next;
        }
        self.time_s += self.config.control_period_s;
        StepReport {
            pose: self.pose,
            collided: contact.is_some(),
            contact,
            time_s: self.time_s,
        }
    }

    /// Whether some sequence of `steps` actions drawn from `actions` keeps the robot clear of
    /// contact in every one of its steps, from the current state (movers move as they would).
    ///
    /// A depth-first search over copies of the world, trying `actions` in order and stopping at
    /// the first clear sequence: at most `actions.len()^steps` steps are simulated, fewer when
    /// branches collide early or a clear one is found. `steps = 0` is `true`; no actions and
    /// `steps > 0` is `false`. The world itself is not changed.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for `steps` above [`MAX_KEEP_CLEAR_STEPS`].
    pub fn keeps_clear(&self, actions: &[Action], steps: usize) -> Result<bool> {
        if steps > MAX_KEEP_CLEAR_STEPS {
            return Err(SimError::InvalidConfig {
                field: "steps",
                value: steps as f64,
                reason: "keeps_clear looks at most MAX_KEEP_CLEAR_STEPS ahead",
            });
        }
        Ok(self.keeps_clear_from(actions, steps))
    }

    fn keeps_clear_from(&self, actions: &[Action], steps: usize) -> bool {
        if steps == 0 {
            return true;
        }
        actions.iter().any(|&a| {
            let mut next = self.clone();
            !next.step(a).collided && next.keeps_clear_from(actions, steps - 1)
        })
    }

    /// Moves every moving obstacle by `dt_s` in place, reflecting velocities on contact.
    ///
    /// Returns whether a mover ran into the robot. A mover does not yield to the robot (the
    /// paper's movers are non-cooperative), so its contact is the robot's collision, whoever
    /// moved: the mover stays at its last pose clear of the robot, and [`World::step`] reports
    /// `collided` with the robot at its pose before the sub-step.
    #[must_use = "a mover that ran into the robot is a collision"]
    pub fn advance_obstacles(&mut self, dt_s: f64) -> bool {
        self.advance_movers(dt_s).is_some()
    }

    /// [`World::advance_obstacles`], returning the index of the first mover that ran into the
    /// robot.
    fn advance_movers(&mut self, dt_s: f64) -> Option<usize> {
        let mut hit_robot = None;
        for i in 0..self.obstacles.len() {
            let Some(o) = self.obstacles.get(i) else {
                continue;
            };
            let target = match &o.motion {
                Motion::Static => continue,
                Motion::ConstantVelocity { velocity_m_s } => {
                    o.pose.position() + velocity_m_s * dt_s
                }
                Motion::Waypoints {
                    points,
                    speed_m_s,
                    next,
                } => {
                    let Some(goal) = points.get(*next) else {
                        continue;
                    };
                    let to_goal = goal - o.pose.position();
                    let dist = to_goal.norm();
                    let travel = speed_m_s * dt_s;
                    if dist <= travel {
                        *goal
                    } else {
                        o.pose.position() + to_goal * (travel / dist)
                    }
                }
            };
            let candidate = Obstacle {
                kind: o.kind,
                shape: o.shape,
                pose: Pose2::new(target.x, target.y, o.pose.yaw_rad),
                height_m: o.height_m,
                motion: Motion::Static,
            };
            let wall_gap = geometry::obstacle_wall_distance_m(&candidate, &self.room);
            let blocker = self
                .obstacles
                .iter()
                .enumerate()
                .find(|(j, other)| *j != i && geometry::obstacles_overlap(&candidate, other))
                .map(|(_, other)| other.pose.position());
            let hits_robot = self.robot_overlaps(&candidate);
            let Some(o) = self.obstacles.get_mut(i) else {
                continue;
            };
            if wall_gap >= 0.0 && blocker.is_none() && !hits_robot {
                o.pose = candidate.pose;
                if let Motion::Waypoints { points, next, .. } = &mut o.motion
                    && points
                        .get(*next)
                        .is_some_and(|g| (g - target).norm() < 1e-12)
                {
                    *next = (*next + 1) % points.len();
                }
                continue;
            }
            if let Motion::ConstantVelocity { velocity_m_s } = &mut o.motion {
                if wall_gap < 0.0 {
                    let (gap_x, gap_y) = geometry::obstacle_wall_gaps(&candidate, &self.room);
                    let p = candidate.pose.position();
                    if gap_x < 0.0 && p.x * velocity_m_s.x > 0.0 {
                        velocity_m_s.x = -velocity_m_s.x;
                    }
                    if gap_y < 0.0 && p.y * velocity_m_s.y > 0.0 {
                        velocity_m_s.y = -velocity_m_s.y;
                    }
                } else if let Some(b) = blocker {
                    let n = o.pose.position() - b;
                    let len = n.norm();
                    if len > 1e-12 {
                        let n = n / len;
                        let vn = velocity_m_s.dot(&n);
                        if vn < 0.0 {
                            *velocity_m_s -= n * (2.0 * vn);
                        }
                    }
                }
            }
            if hits_robot && hit_robot.is_none() {
                hit_robot = Some(i);
            }
        }
        hit_robot
    }

    fn robot_overlaps(&self, o: &Obstacle) -> bool {
        geometry::robot_touches_obstacle(&self.robot.footprint, &self.pose, o)
    }

    /// Distance from the robot footprint to the nearest obstacle or wall (m); 0 on contact.
    #[must_use]
    pub fn clearance_m(&self) -> f64 {
        geometry::clearance_m(
            &self.robot.footprint,
            &self.pose,
            &self.room,
            &self.obstacles,
        )
    }

    /// Whether the robot footprint currently touches an obstacle or wall.
    #[must_use]
    pub fn in_collision(&self) -> bool {
        geometry::in_contact(
            &self.robot.footprint,
            &self.pose,
            &self.room,
            &self.obstacles,
        )
    }

    /// Whether `p` is inside the room and outside every obstacle footprint (current time).
    #[must_use]
    pub fn is_free(&self, p: &Point2<f64>) -> bool {
        self.room.wall_distance_m(p) > 0.0
            && self.obstacles.iter().all(|o| o.signed_distance_m(p) > 0.0)
    }

    /// Occupancy of the room at the current time, obstacles grown by `inflation_m`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a bad resolution or inflation.
    pub fn occupancy(&self, resolution_m: f64, inflation_m: f64) -> Result<OccupancyGrid> {
        OccupancyGrid::build(&self.room, &self.obstacles, resolution_m, inflation_m)
    }

    /// Pose of the LiDAR in `map` (`map_from_velodyne`).
    #[must_use]
    pub fn map_from_velodyne(&self) -> Isometry3<f64> {
        self.pose.to_isometry3() * self.robot.lidar_mount
    }

    /// Scans the LiDAR with `caster` into `scan` and returns its points (`velodyne` frame).
    ///
    /// `rng` drives the range noise (unused when the noise is 0).
    ///
    /// # Errors
    /// Whatever the caster returns (e.g. [`SimError::TiltedLidarMount`]).
    pub fn scan<'s>(
        &self,
        caster: &mut impl LidarCaster,
        scan: &'s mut LidarScan,
        rng: &mut impl Rng,
    ) -> Result<&'s [Point3<f32>]> {
        scan_with(
            caster,
            &self.room,
            &self.obstacles,
            &self.map_from_velodyne(),
            scan,
            rng,
        )?;
        Ok(scan.points())
    }
}
