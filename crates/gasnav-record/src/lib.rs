#![doc = include_str!("../README.md")]
//!
//! # Contents
//! - Recording types: [`Episode`], [`EpisodeMeta`], [`StepRecord`], [`Pose2`], [`Obstacle`],
//!   [`ConcentrationGrid`], [`GasReadings`], [`Event`].
//! - [`RecordWriter`] (MCAP, zstd, Foxglove JSON schemas) configured by [`RecordConfig`];
//!   [`Recording`] reads a file back (and [`Recording::recover`] a damaged one).
//! - The embedded schemas and topic names: [`schemas`].
//! - Plots: [`plot_trajectory`] and [`plot_learning_curves`] from a [`MetricsTable`].

mod base64;
mod config;
mod curves;
mod encode;
mod episode;
mod error;
mod foxglove;
mod metrics;
mod plot;
mod reader;
mod scene;
pub mod schemas;
mod writer;

pub use config::{ChunkCompression, RecordConfig};
pub use curves::{
    ALPHA_RGB, COLLISION_RGB, ENTROPY_RGB, LOSS_ACTOR_RGB, LOSS_CRITIC_RGB, LearningCurvesStyle,
    RETURN_MEAN_RGB, RETURN_RGB, SUCCESS_RGB, plot_learning_curves,
};
pub use episode::{
    Episode, EpisodeMeta, Event, EventKind, EventLevel, GasReadings, Pose2, RingSample, StepRecord,
};
pub use error::{RecordError, Result};
pub use metrics::MetricsTable;
pub use plot::{
    GOAL_RGB, ImageFormat, OBSTACLE_RGB, SOURCE_RGB, TRAJECTORY_RGB, TrajectoryPlotStyle,
    plot_trajectory, render_trajectory_rgb,
};
pub use reader::Recording;
pub use scene::{ConcentrationGrid, Obstacle};
pub use writer::{RecordSummary, RecordWriter};

/// Name of the world frame (REP-105).
pub const MAP_FRAME: &str = "map";
/// Name of the robot frame.
pub const BASE_LINK_FRAME: &str = "base_link";
/// Name of the LiDAR frame.
pub const VELODYNE_FRAME: &str = "velodyne";

/// Wraps an angle to (-pi, pi], rad.
pub(crate) fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI { w + TAU } else { w }
}
