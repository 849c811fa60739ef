//! The reward's constants (Sec. V-A of the paper).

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
        }
    }
}

impl RewardConfig {
    /// Checks every field (finite, and the signs documented on each).
    ///
    /// # Errors
    /// [`RewardError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let checks: [(&'static str, f64, bool, &'static str); 9] = [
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
        ];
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

    /// Footprint clearance from a distance measured from the robot centre
    /// (the paper's `||p_t^o - p_t||`): `centre_distance_m - robot_radius_m`.
    #[must_use]
    pub fn clearance_from_centre_distance(&self, centre_distance_m: f64) -> f64 {
        centre_distance_m - self.robot_radius_m
    }
}
