//! The per-step record an environment exposes for logging and recording.

use crate::metrics::EpisodeOutcome;
use gasnav_reward::RewardTerms;
use gasnav_sim::{Action, Contact, Pose2};
use nalgebra::Point2;
use serde::{Deserialize, Serialize};

/// One gas reading of the sensor ring.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RingReading {
    /// Sample position, `map` frame, m.
    pub position: Point2<f64>,
    /// Bearing of the sample from the robot centre, `map` frame, rad in (-pi, pi].
    pub bearing_rad: f64,
    /// Concentration read there (field unit; 0 in navigation-only mode).
    pub concentration: f64,
}

/// Everything that happened in the latest `reset` or `step` (map frame, SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepInfo {
    /// Steps taken in this episode (0 right after `reset`).
    pub step: u32,
    /// Simulated time since the episode start, s.
    pub time_s: f64,
    /// The episode seed passed to `reset` (after the seed role was applied).
    pub episode_seed: u64,
    /// The action of this step (`None` after `reset`).
    pub action: Option<Action>,
    /// Robot pose `map_from_base_link` after the step.
    pub pose: Pose2,
    /// Distance from the robot footprint to the nearest obstacle or wall, m (0 on contact).
    pub clearance_m: f64,
    /// The step ended in contact with an obstacle or wall.
    pub collided: bool,
    /// What the robot touched, and who moved (`Some` exactly when `collided`).
    pub contact: Option<Contact>,
    /// Concentration C(t) at the robot centre.
    pub concentration: f64,
    /// The ring samples C_e(t).
    pub ring: Vec<RingReading>,
    /// The local goal the next action should head for, `map` frame, m.
    pub goal: Point2<f64>,
    /// What the guidance image K shows, `map` frame, m: the goal, or with path guidance
    /// ([`TaskGuidanceConfig::path_inflation_m`](crate::TaskGuidanceConfig::path_inflation_m))
    /// a waypoint on the way to it.
    pub guide_point: Point2<f64>,
    /// A new goal was proposed in this step (or at reset).
    pub goal_changed: bool,
    /// Goals proposed so far in this episode, including the one at reset.
    pub goals_proposed: u32,
    /// The true source position, `map` frame, m.
    pub source: Point2<f64>,
    /// Distance from the robot centre to the source, m.
    pub distance_to_source_m: f64,
    /// Every reward term of this step (`None` after `reset`).
    pub reward: Option<RewardTerms>,
    /// The episode ended in this step, and how (`None` while running).
    pub outcome: Option<EpisodeOutcome>,
}

impl StepInfo {
    /// A record of nothing yet: step 0 at time 0, the robot at the origin, no readings, no
    /// goal, clearance unknown (infinite). For callers that build a policy's input themselves
    /// (tests, benchmarks) and set the fields they need.
    #[must_use]
    pub fn empty() -> Self {
        Self {
            step: 0,
            time_s: 0.0,
            episode_seed: 0,
            action: None,
            pose: Pose2::new(0.0, 0.0, 0.0),
            clearance_m: f64::INFINITY,
            collided: false,
            contact: None,
            concentration: 0.0,
            ring: Vec::new(),
            goal: Point2::origin(),
            guide_point: Point2::origin(),
            goal_changed: false,
            goals_proposed: 0,
            source: Point2::origin(),
            distance_to_source_m: 0.0,
            reward: None,
            outcome: None,
        }
    }
}
