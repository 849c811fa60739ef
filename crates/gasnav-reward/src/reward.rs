//! The dense reward of Eq. 9–12, every term reported separately.
//!
//! `r_t = s_r + d_r + g_r + p_r` (Eq. 9) with, in gasnav's sign conventions
//! (docs/decisions.md; the paper's printed signs would reward approaching
//! obstacles and turning away from the goal):
//!
//! - obstacle term d_r (Eq. 10), from the footprint clearance `c`:
//!   `r_collision` on a collision (the simulator's flag, or `c <= 0`),
//!   else `-beta_d (L_d - c)` while `c < L_d`, else 0;
//! - yaw term s_r (Eq. 11): `beta_s (|e_{t-1}| - |e_t|)`, where `e` is the
//!   bearing of the goal relative to the heading, wrapped to (-pi, pi]:
//!   positive when the robot turns toward the goal;
//! - guide term g_r (Eq. 12): `r_goal` when the robot centre is within L_g of
//!   the goal, else `beta_g (||g - p_{t-1}|| - ||g - p_t||)`: positive when
//!   approaching;
//! - step term p_r: a constant;
//! - wait term (not in the paper; 0 by default): `wait_reward` on a step where the robot
//!   neither moved nor turned ([`RewardConfig::is_wait`]), else 0.
//!
//! [`Reward::evaluate_along`] (not in the paper) measures the guide and yaw terms along a path
//! instead: progress is the decrease of the path length to the goal ([`PathProgress`], e.g. the
//! shortest free path of gasnav-sim's `PathField`), and the heading error is to a point on the
//! path ahead of the robot, so a detour around an obstacle is paid as it is driven.
//!
//! When the expert moves the local goal between two steps, both distances
//! and both heading errors are measured to the **new** goal `g_t`, so the
//! dense terms measure the robot's motion only, not the expert's jump. A goal
//! within L_g of the robot has no meaningful bearing: its heading error is 0.

use nalgebra::{Isometry2, Point2};
use serde::{Deserialize, Serialize};

use crate::config::RewardConfig;
use crate::error::{Result, RewardError};

/// What happened in one control step, in the map frame (metres, radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardInput {
    /// Robot pose `map_from_robot` at the start of the step (t - 1).
    pub pose_before: Isometry2<f64>,
    /// Robot pose at the end of the step (t).
    pub pose_after: Isometry2<f64>,
    /// Local goal the robot was heading for at t - 1 (only reported: see the module doc).
    pub goal_before: Point2<f64>,
    /// Local goal at t; both distances and heading errors are measured to it.
    pub goal_after: Point2<f64>,
    /// Distance from the robot footprint to the nearest obstacle at t, metres
    /// (`+inf` when none is known; negative values mean penetration).
    pub clearance_m: f64,
    /// The simulator reported a collision during the step.
    pub collided: bool,
}

/// The guide and yaw terms' quantities measured along a path to the goal (not in the paper):
/// the input of [`Reward::evaluate_along`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathProgress {
    /// Path length from the robot centre to the goal at t - 1, metres.
    pub length_before_m: f64,
    /// Path length from the robot centre to the goal at t, metres.
    pub length_after_m: f64,
    /// The point on the path the heading error is measured to at t - 1 (map frame).
    pub heading_target_before: Point2<f64>,
    /// The point on the path the heading error is measured to at t.
    pub heading_target_after: Point2<f64>,
}

/// Every term of one step's reward, plus the quantities they came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RewardTerms {
    /// Yaw term s_r (Eq. 11).
    pub yaw: f64,
    /// Obstacle term d_r (Eq. 10).
    pub obstacle: f64,
    /// Guide term g_r (Eq. 12).
    pub guide: f64,
    /// Step term p_r.
    pub step: f64,
    /// Wait term (not in the paper): `wait_reward` when [`RewardTerms::waited`], else 0.
    pub wait: f64,
    /// `yaw + obstacle + guide + step + wait` (Eq. 9 plus the wait term).
    pub total: f64,
    /// Heading error to the goal (along a path: to its heading target) at t - 1, radians in
    /// (-pi, pi].
    pub yaw_error_before_rad: f64,
    /// Heading error to the goal (along a path: to its heading target) at t, radians in (-pi, pi].
    pub yaw_error_after_rad: f64,
    /// Distance from the robot centre to the goal at t - 1 (along a path: the path length),
    /// metres.
    pub goal_distance_before_m: f64,
    /// Distance from the robot centre to the goal at t (along a path: the path length), metres.
    pub goal_distance_after_m: f64,
    /// The robot arrived within L_g of the goal during the step (outside at t - 1, inside at
    /// t; the guide term is r_goal).
    pub goal_reached: bool,
    /// The step ended in a collision (the obstacle term is r_collision).
    pub collision: bool,
    /// The expert moved the goal during the step (`goal_before != goal_after`).
    pub goal_changed: bool,
    /// The robot neither moved nor turned during the step ([`RewardConfig::is_wait`]).
    pub waited: bool,
}

/// The reward function, holding a validated [`RewardConfig`].
#[derive(Debug, Clone, PartialEq)]
pub struct Reward {
    config: RewardConfig,
}

fn wrap(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut a = angle_rad % TAU;
    if a <= -PI {
        a += TAU;
    } else if a > PI {
        a -= TAU;
    }
    a
}

fn check_pose(what: &'static str, pose: &Isometry2<f64>) -> Result<()> {
    let t = &pose.translation.vector;
    let r = &pose.rotation;
    for value in [t.x, t.y, r.re, r.im] {
        if !value.is_finite() {
            return Err(RewardError::InvalidInput {
                what,
                value,
                extra: "",
            });
        }
    }
    Ok(())
}

fn check_point(what: &'static str, point: &Point2<f64>) -> Result<()> {
    for &value in point.coords.iter() {
        if !value.is_finite() {
            return Err(RewardError::InvalidInput {
                what,
                value,
                extra: "",
            });
        }
    }
    Ok(())
}

impl Reward {
    /// A reward with a validated configuration.
    ///
    /// # Errors
    /// [`RewardError::InvalidConfig`] from [`RewardConfig::validate`].
    pub fn new(config: RewardConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &RewardConfig {
        &self.config
    }

    /// Heading error of `pose` to `goal`, radians in (-pi, pi]; 0 within L_g.
    #[must_use]
    pub fn yaw_error_rad(&self, pose: &Isometry2<f64>, goal: &Point2<f64>) -> f64 {
        let delta = goal - Point2::from(pose.translation.vector);
        if delta.norm() < self.config.goal_tolerance_m {
            return 0.0;
        }
        wrap(delta.y.atan2(delta.x) - pose.rotation.angle())
    }

    /// Evaluates Eq. 9–12 (and the wait term) for one step.
    ///
    /// # Errors
    /// [`RewardError::InvalidInput`] for a non-finite pose or goal, or a NaN / `-inf` clearance.
    pub fn evaluate(&self, input: &RewardInput) -> Result<RewardTerms> {
        self.evaluate_inner(input, None)
    }

    /// Evaluates Eq. 9–12 (and the wait term) with the guide term's distances and the yaw
    /// term's heading errors taken along `path` (not in the paper). Reaching the goal (r_goal)
    /// is still the straight distance within L_g, as in [`Self::evaluate`].
    ///
    /// # Errors
    /// As [`Self::evaluate`], and [`RewardError::InvalidInput`] for a non-finite or negative
    /// path length or a non-finite heading target.
    pub fn evaluate_along(&self, input: &RewardInput, path: &PathProgress) -> Result<RewardTerms> {
        for (what, length) in [
            ("path length_before_m", path.length_before_m),
            ("path length_after_m", path.length_after_m),
        ] {
            if !(length.is_finite() && length >= 0.0) {
                return Err(RewardError::InvalidInput {
                    what,
                    value: length,
                    extra: " or negative",
                });
            }
        }
        check_point("path heading_target_before", &path.heading_target_before)?;
        check_point("path heading_target_after", &path.heading_target_after)?;
        self.evaluate_inner(input, Some(path))
    }

    fn evaluate_inner(
        &self,
        input: &RewardInput,
        path: Option<&PathProgress>,
    ) -> Result<RewardTerms> {
        check_pose("pose_before", &input.pose_before)?;
        check_pose("pose_after", &input.pose_after)?;
        check_point("goal_before", &input.goal_before)?;
        check_point("goal_after", &input.goal_after)?;
        let clearance = input.clearance_m;
        if clearance.is_nan() || clearance == f64::NEG_INFINITY {
            return Err(RewardError::InvalidInput {
                what: "clearance_m",
                value: clearance,
                extra: " or +inf",
            });
        }
        let c = &self.config;
        let goal = input.goal_after;
        let position_before = Point2::from(input.pose_before.translation.vector);
        let position_after = Point2::from(input.pose_after.translation.vector);
        let straight_before = (goal - position_before).norm();
        let straight_after = (goal - position_after).norm();
        let (distance_before, distance_after, target_before, target_after) = match path {
            Some(p) => (
                p.length_before_m,
                p.length_after_m,
                p.heading_target_before,
                p.heading_target_after,
            ),
            None => (straight_before, straight_after, goal, goal),
        };

        let collision = input.collided || clearance <= 0.0;
        let obstacle = if collision {
            c.collision_reward
        } else if clearance < c.safe_distance_m {
            -c.obstacle_gain * (c.safe_distance_m - clearance)
        } else {
            0.0
        };

        let yaw_error_before = self.yaw_error_rad(&input.pose_before, &target_before);
        let yaw_error_after = self.yaw_error_rad(&input.pose_after, &target_after);
        let yaw = c.yaw_gain * (yaw_error_before.abs() - yaw_error_after.abs());

        // Reaching is arriving: a goal that was already within L_g before the step (e.g. one
        // just proposed next to the robot) pays no r_goal, or standing still would farm it.
        let goal_reached =
            straight_after < c.goal_tolerance_m && straight_before >= c.goal_tolerance_m;
        let guide = if goal_reached {
            c.goal_reward
        } else {
            c.guide_gain * (distance_before - distance_after)
        };
        let step = c.step_reward;
        let waited = c.is_wait(&input.pose_before, &input.pose_after);
        let wait = if waited { c.wait_reward } else { 0.0 };
        let mut total = yaw + obstacle + guide + step;
        // Skipped when 0 so the paper's configuration keeps its exact bits (-0.0 + 0.0 = +0.0).
        if wait != 0.0 {
            total += wait;
        }
        Ok(RewardTerms {
            yaw,
            obstacle,
            guide,
            step,
            wait,
            total,
            yaw_error_before_rad: yaw_error_before,
            yaw_error_after_rad: yaw_error_after,
            goal_distance_before_m: distance_before,
            goal_distance_after_m: distance_after,
            goal_reached,
            collision,
            goal_changed: input.goal_before != input.goal_after,
            waited,
        })
    }
}
