//! The paper's "Method of Tradition" (Sec. V-C): expert waypoints followed strictly by an
//! independent reactive navigator, here VFH+ ([`crate::Vfh`]) over the 3D LiDAR.
//!
//! Each decision: the goal bearing relative to the heading is the VFH+ target; if its sector is
//! free the robot turns toward it and drives forward once aligned (within
//! `align_tolerance_rad`); if it is blocked VFH+ picks the cheapest free valley direction and
//! the robot steers there instead. With every sector blocked the robot turns left in place
//! until a direction opens. The four actions are the only outputs.

use crate::error::Result;
use crate::policy::{Policy, PolicyInput, steer_toward};
use crate::vfh::{Vfh, VfhConfig, VfhDecision};
use gasnav_sim::Action;
use nalgebra::Vector3;

/// VFH+ navigator following the local goal (the Tradition baseline).
#[derive(Debug, Clone)]
pub struct TraditionPolicy {
    vfh: Vfh,
    /// Largest heading error at which the robot drives forward, rad.
    align_tolerance_rad: f64,
    last: Option<VfhDecision>,
}

impl TraditionPolicy {
    /// A Tradition navigator with `config` and the default 0.15 rad alignment tolerance.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`](crate::TaskError::InvalidConfig) for a bad `config`.
    pub fn new(config: VfhConfig) -> Result<Self> {
        Ok(Self {
            vfh: Vfh::new(config)?,
            align_tolerance_rad: 0.15,
            last: None,
        })
    }

    /// The latest VFH+ decision (for logging).
    #[must_use]
    pub const fn last_decision(&self) -> Option<&VfhDecision> {
        self.last.as_ref()
    }
}

impl Policy for TraditionPolicy {
    fn name(&self) -> &str {
        "tradition"
    }

    fn reset(&mut self, _seed: u64) {
        self.vfh.reset();
        self.last = None;
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        let mount = input.lidar_mount.translation.vector;
        let decision = self.vfh.decide(
            input.scan,
            Vector3::new(mount.x, mount.y, mount.z),
            input.goal_bearing_rad(),
        );
        self.last = Some(decision);
        Ok(match decision.direction_rad {
            None => Action::TurnLeft,
            Some(d) => {
                let a = steer_toward(d, self.align_tolerance_rad);
                if a == Action::Forward && !decision.ahead_free {
                    // Aligned with a free direction but the sector straight ahead is blocked:
                    // keep turning toward the chosen side instead of driving into it.
                    if d >= 0.0 {
                        Action::TurnLeft
                    } else {
                        Action::TurnRight
                    }
                } else {
                    a
                }
            }
        })
    }
}
