#![doc = include_str!("../README.md")]
//!
//! # Contents
//! - [`Action`], [`WheelSpeeds`]: the paper's four discrete actions (Sec. III).
//! - [`RobotModel`], [`Footprint`]: robot read from a URDF ([`RobotModel::burger`] ships one).
//! - [`Pose2`], [`integrate_unicycle`], [`BodyVelocity`]: differential drive.
//! - [`Obstacle`], [`ObstacleShape`], [`Motion`], [`Room`]: upright prisms, static or moving.
//! - [`Scene`], [`SceneConfig`], [`SceneKind`]: the paper's S_r, S_d, S_c, S_m generators.
//! - [`EscapeCheck`]: whether the robot can leave a start pose (no reversing, pivoting turns).
//! - [`World`], [`WorldConfig`], [`StepReport`], [`Contact`]: stepping, clearance, contact (and
//!   what was touched), occupancy, and [`World::keeps_clear`]'s counterfactual look-ahead.
//! - [`LidarConfig`], [`LidarScan`], [`LidarCaster`], [`FastCaster`], [`ParryCaster`]: VLP-16 casting.
//! - [`OccupancyGrid`]: rasterised occupancy and free-path checks.
//!
//! Frames follow REP-103 (`map`, `base_footprint`, `velodyne`; x forward, y left, z up), units are
//! SI, angles are radians wrapped to (-pi, pi].

mod action;
mod drive;
mod error;
mod escape;
mod fast_caster;
mod geometry;
mod grid;
mod lidar;
mod obstacle;
mod parry_caster;
mod path_field;
mod pose;
mod robot;
mod scene;
mod world;

pub use action::{Action, WheelSpeeds};
pub use drive::{BodyVelocity, integrate_unicycle};
pub use error::{Result, SimError};
pub use escape::{EscapeCheck, LEAVE_DISTANCE_M, MAX_POSES};
pub use fast_caster::FastCaster;
pub use grid::OccupancyGrid;
pub use lidar::{LidarCaster, LidarConfig, LidarScan, scan_with};
pub use obstacle::{Motion, Obstacle, ObstacleKind, ObstacleShape, Room};
pub use parry_caster::ParryCaster;
pub use path_field::PathField;
pub use pose::{Pose2, wrap_angle};
pub use robot::{BURGER_URDF, Footprint, RobotModel};
pub use scene::{Scene, SceneConfig, SceneKind};
pub use world::{Contact, MAX_KEEP_CLEAR_STEPS, StepReport, World, WorldConfig};
