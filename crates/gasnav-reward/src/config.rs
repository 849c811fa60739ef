//! The reward's constants (Sec. V-A of the paper).

use nalgebra::Isometry2;
use serde::{Deserialize, Serialize};

use crate::error::{Result, RewardError};

/// Constants of Eq. 9–12. `Default` is the paper's Sec. V-A.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// r_collision: obstacle term on a collision (reward units, <= 0). Paper: -5.
    pub collision_reward: f64,
    /// r_goal: guide term when the local goal is reached (reward units, >= 0). Paper: 5.
    pub goal_reward: f64,
    /// p_r: reward added every step (reward units, <= 0). Paper: -0.01.
    pub step_reward: f64,
    /// beta_s: yaw gain (reward per radian of heading error removed, >= 0). Paper: 0.5.
    pub yaw_gain: f64,
    /// beta_d: obstacle gain (penalty per metre inside the safe distance, >= 0). Paper: 0.35.
    pub obstacle_gain: f64,
    /// beta_g: guide gain (reward per metre of approach, >= 0). Paper: 0.07 (listed as beta_t).
    pub guide_gain: f64,
    /// L_d: safe distance, metres of footprint clearance below which the obstacle penalty acts (> 0). Paper: 0.6.
    pub safe_distance_m: f64,
    /// L_c: the paper's collision distance from the robot centre, metres (>= 0). Paper: 0.1, the
    /// Burger's radius. gasnav measures clearance from the footprint (a collision is clearance
    /// <= 0 or the simulator's flag), so L_c only converts a centre distance into a clearance in
    /// [`RewardConfig::clearance_from_centre_distance`].
    pub robot_radius_m: f64,
    /// L_g: the local goal counts as reached within this distance of the robot centre, metres (> 0). Paper: 0.2.
    pub goal_tolerance_m: f64,
    /// Wait term (not in the paper): reward added on a step where the robot neither moved nor
    /// turned (reward units, <= 0; see [`RewardConfig::is_wait`]). 0 = the paper, which charges
    /// waiting only its p_r like any other step.
    pub wait_reward: f64,
    /// A step that moves the robot centre less than this is a wait if it also turns less than
    /// `wait_rotation_rad`, metres (> 0). Default 1 mm, with the default `wait_rotation_rad`:
    /// only standing still is a wait. gasnav-sim's turns pivot on one wheel and move the centre
    /// 2.1 cm per 0.5 s step, so 0.03 with `wait_rotation_rad = inf` charges every step but a
    /// forward one (8.3 cm).
    pub wait_translation_m: f64,
    /// A step that turns the robot less than this is a wait if it also moves less than
    /// `wait_translation_m`, radians (> 0; `inf` counts every turn in place as a wait). Default
    /// 1 mrad.
    pub wait_rotation_rad: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self {
            collision_reward: -5.0,
            goal_reward: 5.0,
            step_reward: -0.01,
            yaw_gain: 0.5,
            obstacle_gain: 0.35,
            guide_gain: 0.07,
            safe_distance_m: 0.6,
            robot_radius_m: 0.1,
            goal_tolerance_m: 0.2,
            wait_reward: 0.0,
            wait_translation_m: 1e-3,
            wait_rotation_rad: 1e-3,
        }
    }
}

impl RewardConfig {
    /// Checks every field (finite, and the signs documented on each).
    ///
    /// # Errors
    /// [`RewardError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let checks: [(&'static str, f64, bool, &'static str); 11] = [
            (
                "collision_reward",
                self.collision_reward,
                self.collision_reward <= 0.0,
                "must be <= 0",
            ),
            (
                "goal_reward",
                self.goal_reward,
                self.goal_reward >= 0.0,
                "must be >= 0",
            ),
            (
                "step_reward",
                self.step_reward,
                self.step_reward <= 0.0,
                "must be <= 0",
            ),
            (
                "yaw_gain",
                self.yaw_gain,
                self.yaw_gain >= 0.0,
                "must be >= 0",
            ),
            (
                "obstacle_gain",
                self.obstacle_gain,
                self.obstacle_gain >= 0.0,
                "must be >= 0",
            ),
            (
                "guide_gain",
                self.guide_gain,
                self.guide_gain >= 0.0,
                "must be >= 0",
            ),
            (
                "safe_distance_m",
                self.safe_distance_m,
                self.safe_distance_m > 0.0,
                "must be > 0",
            ),
            (
                "robot_radius_m",
                self.robot_radius_m,
                self.robot_radius_m >= 0.0,
                "must be >= 0",
            ),
            (
                "goal_tolerance_m",
                self.goal_tolerance_m,
                self.goal_tolerance_m > 0.0,
                "must be > 0",
            ),
            (
                "wait_reward",
                self.wait_reward,
                self.wait_reward <= 0.0,
                "must be <= 0",
            ),
            (
                "wait_translation_m",
                self.wait_translation_m,
                self.wait_translation_m > 0.0,
                "must be > 0",
            ),
        ];
        // The one field where +inf is meaningful (every turn in place is a wait).
        if self.wait_rotation_rad.is_nan() || self.wait_rotation_rad <= 0.0 {
            return Err(RewardError::InvalidConfig {
                field: "wait_rotation_rad",
                value: self.wait_rotation_rad,
                reason: "must be > 0 (inf allowed)",
            });
        }
        for (field, value, ok, reason) in checks {
            if !value.is_finite() {
                return Err(RewardError::InvalidConfig {
                    field,
                    value,
                    reason: "must be finite",
                });
            }
            if !ok {
                return Err(RewardError::InvalidConfig {
                    field,
                    value,
                    reason,
                });
            }
        }
        Ok(())
    }

    /// Whether a step from `before` to `after` is a wait: the robot centre moved less than
    /// `wait_translation_m` and the heading turned less than `wait_rotation_rad`.
    #[must_use]
    pub fn is_wait(&self, before: &Isometry2<f64>, after: &Isometry2<f64>) -> bool {
        let moved = (after.translation.vector - before.translation.vector).norm();
        let turned = after.rotation.angle_to(&before.rotation).abs();
        moved < self.wait_translation_m && turned < self.wait_rotation_rad
    }

    /// Footprint clearance from a distance measured from the robot centre
    /// (the paper's `||p_t^o - p_t||`): `centre_distance_m - robot_radius_m`.
    #[must_use]
    pub fn clearance_from_centre_distance(&self, centre_distance_m: f64) -> f64 {
        centre_distance_m - self.robot_radius_m
    }
}
