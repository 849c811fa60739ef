//! Policies: anything that maps the current observation and step record to an action.
//!
//! [`Policy`] is what the evaluation runs; implementations here are the sanity floors
//! [`RandomPolicy`] (uniform over the four actions) and [`GreedyPolicy`] (turn toward the local
//! goal, then drive forward; no obstacle avoidance). The Tradition baseline is
//! [`TraditionPolicy`](crate::TraditionPolicy); a trained gasnav-sac actor is
//! [`SacPolicy`](crate::SacPolicy).

use crate::env::GasSearchEnv;
use crate::error::{Result, TaskError};
use crate::info::StepInfo;
use crate::scan_memory::Mover;
use crate::vfh::wrap_angle;
use gasnav_sac::{Environment, ObservationSpec};
use gasnav_sim::{Action, LidarConfig, RobotModel};
use nalgebra::{Isometry3, Point2, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What a policy sees at one decision.
#[derive(Debug, Clone, Copy)]
pub struct PolicyInput<'a> {
    /// The newest frame, `[channel][row][column]` (`spec.frame_len()` values).
    pub frame: &'a [f32],
    /// Frame shape.
    pub spec: ObservationSpec,
    /// The step record (pose, goal, readings, reward terms). `info.step == 0` marks the first
    /// decision of an episode.
    pub info: &'a StepInfo,
    /// The latest LiDAR points, `velodyne` frame.
    pub scan: &'a [Point3<f32>],
    /// The LiDAR mount `base_footprint_from_velodyne` (z = height above the floor).
    pub lidar_mount: &'a Isometry3<f64>,
    /// The robot (footprint, wheels).
    pub robot: &'a RobotModel,
    /// The LiDAR (beam elevations; what it cannot see).
    pub lidar: &'a LidarConfig,
}

impl<'a> PolicyInput<'a> {
    /// The input for `env`'s current state.
    ///
    /// # Errors
    /// [`TaskError::NotReset`] before the first reset.
    pub fn from_env(env: &'a GasSearchEnv) -> Result<Self> {
        if env.world().is_none() {
            return Err(TaskError::NotReset);
        }
        Ok(Self {
            frame: env.frame(),
            spec: env.spec(),
            info: env.info(),
            scan: env.scan_points(),
            lidar_mount: env.lidar_mount(),
            robot: env.robot(),
            lidar: &env.config().lidar,
        })
    }

    /// Bearing of the local goal relative to the robot heading, rad in (-pi, pi].
    #[must_use]
    pub fn goal_bearing_rad(&self) -> f64 {
        self.bearing_rad(&self.info.goal)
    }

    /// Bearing of what the guidance image K shows ([`StepInfo::guide_point`]: the local goal,
    /// or with path guidance a waypoint on the way round what the LiDAR has seen) relative to
    /// the robot heading, rad in (-pi, pi].
    #[must_use]
    pub fn guide_bearing_rad(&self) -> f64 {
        self.bearing_rad(&self.info.guide_point)
    }

    fn bearing_rad(&self, target: &Point2<f64>) -> f64 {
        let d = target - self.info.pose.position();
        wrap_angle(d.y.atan2(d.x) - self.info.pose.yaw_rad)
    }
}

/// A decision rule over [`PolicyInput`]s.
pub trait Policy {
    /// Short name for logs, tables and CSV files (no commas).
    fn name(&self) -> &str;

    /// Starts an episode; stochastic policies reseed from `seed`.
    fn reset(&mut self, seed: u64);

    /// The action for `input`.
    ///
    /// # Errors
    /// [`TaskError::Policy`] (or a leaf-crate error) when no action can be computed.
    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action>;

    /// Every action, most preferred first, for a caller that may veto the first choice (the
    /// safety shield [`Shielded`](crate::Shielded)). It is this step's decision: call it
    /// instead of [`Policy::act`], not beside it. The default puts [`Policy::act`]'s choice
    /// first and the other actions after it in index order.
    ///
    /// # Errors
    /// As [`Policy::act`].
    fn rank(&mut self, input: &PolicyInput<'_>) -> Result<[Action; Action::COUNT]> {
        let first = self.act(input)?;
        Ok(first_then_index_order(first))
    }

    /// The moving obstacles this policy tracked at its last decision, for audits
    /// ([`PerceptionAudit`](crate::PerceptionAudit)): points and velocities, m and m/s, in the
    /// `base_footprint` frame of that decision's pose. `None` (the default) for a policy that
    /// tracks none; the safety shield ([`Shielded`](crate::Shielded)) reports its movers.
    fn tracked_movers(&self) -> Option<&[Mover]> {
        None
    }
}

/// `first`, then the other actions in index order.
#[must_use]
pub(crate) fn first_then_index_order(first: Action) -> [Action; Action::COUNT] {
    let mut ranked = [first; Action::COUNT];
    for (slot, a) in ranked
        .iter_mut()
        .skip(1)
        .zip(Action::ALL.into_iter().filter(|&a| a != first))
    {
        *slot = a;
    }
    ranked
}

impl<P: Policy + ?Sized> Policy for Box<P> {
    fn name(&self) -> &str {
        (**self).name()
    }
    fn reset(&mut self, seed: u64) {
        (**self).reset(seed);
    }
    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        (**self).act(input)
    }
    fn rank(&mut self, input: &PolicyInput<'_>) -> Result<[Action; Action::COUNT]> {
        (**self).rank(input)
    }
    fn tracked_movers(&self) -> Option<&[Mover]> {
        (**self).tracked_movers()
    }
}

/// Uniformly random actions (seeded per episode): the floor of Table III.
#[derive(Debug, Clone)]
pub struct RandomPolicy {
    rng: ChaCha8Rng,
}

impl RandomPolicy {
    /// A random policy; [`Policy::reset`] reseeds it.
    #[must_use]
    pub fn new() -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }
}

impl Default for RandomPolicy {
    fn default() -> Self {
        Self::new()
    }
}

impl Policy for RandomPolicy {
    fn name(&self) -> &str {
        "random"
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    fn act(&mut self, _input: &PolicyInput<'_>) -> Result<Action> {
        let i = self.rng.random_range(0..Action::COUNT);
        Action::from_index(i).ok_or_else(|| TaskError::Policy {
            policy: "random".into(),
            reason: format!("drew action {i}"),
        })
    }
}

/// Turn toward the local goal until within `align_tolerance_rad`, then drive forward; never
/// avoids obstacles (a floor for collision rates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GreedyPolicy {
    /// Largest heading error at which the policy drives forward, rad.
    pub align_tolerance_rad: f64,
}

impl Default for GreedyPolicy {
    /// 0.15 rad: a little more than half of one turning step (0.258 rad), so alignment converges.
    fn default() -> Self {
        Self {
            align_tolerance_rad: 0.15,
        }
    }
}

/// Forward when `bearing_rad` is within `tolerance`, else the turn toward it.
pub(crate) fn steer_toward(bearing_rad: f64, tolerance: f64) -> Action {
    if bearing_rad.abs() <= tolerance {
        Action::Forward
    } else if bearing_rad > 0.0 {
        Action::TurnLeft
    } else {
        Action::TurnRight
    }
}

impl Policy for GreedyPolicy {
    fn name(&self) -> &str {
        "greedy"
    }

    fn reset(&mut self, _seed: u64) {}

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        Ok(steer_toward(
            input.goal_bearing_rad(),
            self.align_tolerance_rad,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steering_signs() {
        assert_eq!(steer_toward(0.1, 0.15), Action::Forward);
        assert_eq!(steer_toward(0.5, 0.15), Action::TurnLeft);
        assert_eq!(steer_toward(-0.5, 0.15), Action::TurnRight);
        assert_eq!(steer_toward(std::f64::consts::PI, 0.15), Action::TurnLeft);
    }

    #[test]
    fn default_ranking_is_the_choice_then_index_order() {
        use Action::{Forward, Stop, TurnLeft, TurnRight};
        assert_eq!(
            first_then_index_order(TurnRight),
            [TurnRight, Forward, TurnLeft, Stop]
        );
        assert_eq!(
            first_then_index_order(Forward),
            [Forward, TurnLeft, TurnRight, Stop]
        );
        assert_eq!(
            first_then_index_order(Stop),
            [Stop, Forward, TurnLeft, TurnRight]
        );
    }
}
