//! The paper's "Method of Tradition" (Sec. V-C): expert waypoints followed strictly by an
//! independent reactive navigator, here VFH+ ([`crate::Vfh`]) over the 3D LiDAR.
//!
//! Each decision: the bearing of the point the guidance image K shows
//! ([`StepInfo::guide_point`](crate::StepInfo::guide_point): the expert's goal, or with path
//! guidance a waypoint on the way round the boxes seen so far, so the same point the learned
//! policy is shown) relative to the heading is the VFH+ target; if its sector is
//! free the robot turns toward it and drives forward once aligned (within
//! `align_tolerance_rad`); if it is blocked VFH+ picks the cheapest free valley direction and
//! the robot steers there instead. With every sector blocked the robot turns left in place
//! until a direction opens.
//!
//! **Swept-footprint check.** Before an action is taken, [`FootprintGuard`] moves the robot's
//! footprint (grown by `safety_margin_m`) along that action's arc and tests it against the
//! scan's band points; an unsafe action is replaced by the next preference (the chosen turn, the
//! other turn, forward), first with the margin and then without it, and by `Stop` when none is
//! safe. The same check is the safety shield of [`Shielded`](crate::Shielded).

use crate::error::Result;
use crate::policy::{Policy, PolicyInput, steer_toward};
use crate::scan_memory::ShieldConfig;
use crate::shield::{FootprintGuard, band_point};
use crate::vfh::{Vfh, VfhConfig, VfhDecision};
use gasnav_sim::Action;
use nalgebra::Point2;

/// A chosen direction farther than this from the heading counts as "behind", rad.
const BEHIND_RAD: f64 = 2.6;

/// VFH+ navigator following the local goal (the Tradition baseline).
#[derive(Debug, Clone)]
pub struct TraditionPolicy {
    vfh: Vfh,
    /// Largest heading error at which the robot drives forward, rad.
    align_tolerance_rad: f64,
    last: Option<VfhDecision>,
    near_points: Vec<Point2<f64>>,
    /// Band points within reach or inside the VFH+ window, `(x, y, x^2 + y^2)`.
    band_points: Vec<(f64, f64, f64)>,
    /// The swept-footprint check over `near_points`.
    guard: FootprintGuard,
    /// The turn of the previous decision, kept while turning toward a direction near ±pi (the
    /// sign of such a direction flips from one scan to the next).
    last_turn: Option<Action>,
}

impl TraditionPolicy {
    /// A Tradition navigator with `config` and the default 0.15 rad alignment tolerance.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`](crate::TaskError::InvalidConfig) for a bad `config`.
    pub fn new(config: VfhConfig) -> Result<Self> {
        Ok(Self {
            // The paper's baseline checks the current scan only.
            guard: FootprintGuard::new(&config)?.with_shield(ShieldConfig::STILL_SCAN)?,
            vfh: Vfh::new(config)?,
            align_tolerance_rad: 0.15,
            last: None,
            near_points: Vec::new(),
            band_points: Vec::new(),
            last_turn: None,
        })
    }

    /// The latest VFH+ decision (for logging).
    #[must_use]
    pub const fn last_decision(&self) -> Option<&VfhDecision> {
        self.last.as_ref()
    }

    /// One pass over the scan: the band points within reach of the swept footprint
    /// (`near_points`, bucketed into the grid) and those within reach or inside the VFH+
    /// window (`band_points`, as `(x, y, x^2 + y^2)`), `base_footprint` frame.
    fn collect_band_points(&mut self, input: &PolicyInput<'_>, reach_m: f64) {
        let c = self.vfh.config();
        let band = (c.band_min_m, c.band_max_m);
        let t = input.lidar_mount.translation.vector;
        let reach2 = reach_m * reach_m;
        let keep2 = reach2.max(c.window_radius_m * c.window_radius_m);
        self.near_points.clear();
        self.band_points.clear();
        for (x, y, _) in input.scan.iter().filter_map(|p| band_point(p, &t, band)) {
            let d2 = x * x + y * y;
            if d2 <= keep2 {
                self.band_points.push((x, y, d2));
                if d2 <= reach2 {
                    self.near_points.push(Point2::new(x, y));
                }
            }
        }
        self.guard.observe_near_points(&self.near_points, reach_m);
    }
}

impl Policy for TraditionPolicy {
    fn name(&self) -> &str {
        "tradition"
    }

    fn reset(&mut self, _seed: u64) {
        self.vfh.reset();
        self.guard.reset();
        self.last = None;
        self.last_turn = None;
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        let reach = self.guard.reach_m(input.robot);
        // One pass over the scan feeds VFH+ (the band points inside its window: the same
        // decision as `Vfh::decide` on the whole scan) and the swept-footprint check.
        self.collect_band_points(input, reach);
        let decision = self
            .vfh
            .decide_from_band(&self.band_points, input.guide_bearing_rad());
        self.last = Some(decision);
        let turn_toward = |d: f64| {
            if d >= 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            }
        };
        let preferred = match decision.direction_rad {
            None => Action::TurnLeft,
            Some(d) => {
                let a = steer_toward(d, self.align_tolerance_rad);
                if a == Action::Forward && !decision.ahead_free {
                    // Aligned with a free direction but the sector straight ahead is blocked:
                    // keep turning toward the chosen side instead of driving into it.
                    turn_toward(d)
                } else {
                    a
                }
            }
        };
        let behind = decision.direction_rad.is_none_or(|d| d.abs() > BEHIND_RAD);
        let preferred = match (preferred, self.last_turn) {
            (Action::TurnLeft | Action::TurnRight, Some(last)) if behind => last,
            _ => preferred,
        };
        let first_turn = match preferred {
            Action::TurnLeft | Action::TurnRight => preferred,
            _ => turn_toward(decision.direction_rad.unwrap_or(1.0)),
        };
        let other_turn = if first_turn == Action::TurnLeft {
            Action::TurnRight
        } else {
            Action::TurnLeft
        };
        let chosen = self.guard.first_safe(
            &[preferred, first_turn, other_turn, Action::Forward],
            input.robot,
        );
        self.last_turn = match chosen {
            Action::TurnLeft | Action::TurnRight => Some(chosen),
            _ => None,
        };
        Ok(chosen)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::info::StepInfo;
    use crate::test_support::{input, wall};
    use gasnav_sim::RobotModel;

    #[test]
    fn drives_forward_to_a_free_goal_and_not_into_a_wall() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let mut info = StepInfo::empty();
        info.goal = Point2::new(2.0, 0.0);
        info.guide_point = info.goal;
        let mut policy = TraditionPolicy::new(VfhConfig::default()).unwrap();
        let free = policy.act(&input(&info, &[], &mount, &robot)).unwrap();
        assert_eq!(free, Action::Forward);
        // The footprint's front is 0.038 m ahead of the axle: a wall 0.1 m ahead leaves 6 cm.
        let pts = wall(0.1, &mount);
        policy.reset(0);
        let near = policy.act(&input(&info, &pts, &mount, &robot)).unwrap();
        assert_ne!(near, Action::Forward);
        let far = wall(1.5, &mount);
        policy.reset(0);
        assert_eq!(
            policy.act(&input(&info, &far, &mount, &robot)).unwrap(),
            Action::Forward
        );
    }

    #[test]
    fn goal_behind_turns_one_way_consistently() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let mut info = StepInfo::empty();
        info.goal = Point2::new(-2.0, 0.001);
        info.guide_point = info.goal;
        let mut policy = TraditionPolicy::new(VfhConfig::default()).unwrap();
        let first = policy.act(&input(&info, &[], &mount, &robot)).unwrap();
        assert!(matches!(first, Action::TurnLeft | Action::TurnRight));
        info.goal = Point2::new(-2.0, -0.001);
        info.guide_point = info.goal;
        let second = policy.act(&input(&info, &[], &mount, &robot)).unwrap();
        assert_eq!(
            first, second,
            "no dithering between turns for a goal behind"
        );
    }

    #[test]
    fn steers_at_the_guide_point_not_the_goal() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let mut info = StepInfo::empty();
        // The goal straight ahead, the path guide's waypoint to the left.
        info.goal = Point2::new(2.0, 0.0);
        info.guide_point = Point2::new(0.0, 2.0);
        let mut policy = TraditionPolicy::new(VfhConfig::default()).unwrap();
        let a = policy.act(&input(&info, &[], &mount, &robot)).unwrap();
        assert_eq!(a, Action::TurnLeft);
        info.guide_point = Point2::new(0.0, -2.0);
        policy.reset(0);
        let b = policy.act(&input(&info, &[], &mount, &robot)).unwrap();
        assert_eq!(b, Action::TurnRight);
    }
}
