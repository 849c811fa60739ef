//! The paper's "Method of Tradition" (Sec. V-C): expert waypoints followed strictly by an
//! independent reactive navigator, here VFH+ ([`crate::Vfh`]) over the 3D LiDAR.
//!
//! Each decision: the goal bearing relative to the heading is the VFH+ target; if its sector is
//! free the robot turns toward it and drives forward once aligned (within
//! `align_tolerance_rad`); if it is blocked VFH+ picks the cheapest free valley direction and
//! the robot steers there instead. With every sector blocked the robot turns left in place
//! until a direction opens.
//!
//! **Swept-footprint check.** Turning pivots about a wheel, so the back of the Burger's
//! footprint sweeps up to ~0.28 m from the axle centre; VFH+'s circular robot does not see
//! that. Before an action is taken, the footprint (from the robot model, grown by
//! `safety_margin_m`) is moved along that action's unicycle arc for `safety_horizon_s` and
//! tested against the scan's band points; an unsafe action is replaced by the next preference
//! (the chosen turn, the other turn, forward), first with the margin and then without it, and
//! by `Stop` when none is safe.

use crate::error::Result;
use crate::policy::{Policy, PolicyInput, steer_toward};
use crate::vfh::{Vfh, VfhConfig, VfhDecision};
use gasnav_sim::{Action, BodyVelocity, Pose2, RobotModel, integrate_unicycle};
use nalgebra::Point2;

/// A chosen direction farther than this from the heading counts as "behind", rad.
const BEHIND_RAD: f64 = 2.6;

/// Checked poses per second of look-ahead in the swept-footprint check.
const SWEEP_STEPS_PER_S: f64 = 12.0;

/// Cell size of the grid that buckets the near points for the swept-footprint check, m.
const GRID_CELL_M: f64 = 0.04;

/// Most grid cells per side (bounds the scratch for very large reaches).
const GRID_MAX_CELLS: usize = 128;

/// Slack added around a footprint's bounding box before looking up grid cells, m: covers the
/// rounding difference between the box (from rotated corners) and the exact in-footprint
/// test, so no point that passes the test is missed.
const GRID_SLACK_M: f64 = 1e-6;

/// The near points bucketed by a uniform grid over `[-reach, reach]^2` (a counting sort), so a
/// footprint test visits only the points in the cells its bounding box overlaps. Which points
/// are tested changes, the test does not: a point outside the box cannot be inside the
/// footprint, so every sweep answers as if it tested all points.
#[derive(Debug, Clone, Default)]
struct PointGrid {
    origin_m: f64,
    cells: usize,
    /// `starts[c]..starts[c + 1]` index `points` of cell `c` (row-major, y then x).
    starts: Vec<usize>,
    cursor: Vec<usize>,
    points: Vec<Point2<f64>>,
}

impl PointGrid {
    fn cell_of(&self, v: f64) -> usize {
        let c = ((v - self.origin_m) / GRID_CELL_M).floor();
        if c > 0.0 {
            (c as usize).min(self.cells - 1)
        } else {
            0
        }
    }

    fn build(&mut self, points: &[Point2<f64>], reach_m: f64) {
        self.origin_m = -reach_m;
        self.cells = ((2.0 * reach_m / GRID_CELL_M).ceil() as usize).clamp(1, GRID_MAX_CELLS);
        let n = self.cells * self.cells;
        self.starts.clear();
        self.starts.resize(n + 1, 0);
        for p in points {
            let c = self.cell_of(p.y) * self.cells + self.cell_of(p.x);
            if let Some(count) = self.starts.get_mut(c + 1) {
                *count += 1;
            }
        }
        for c in 0..n {
            let before = self.starts.get(c).copied().unwrap_or(0);
            if let Some(next) = self.starts.get_mut(c + 1) {
                *next += before;
            }
        }
        self.cursor.clear();
        self.cursor
            .extend_from_slice(self.starts.get(..n).unwrap_or(&[]));
        self.points.clear();
        self.points.resize(points.len(), Point2::origin());
        for p in points {
            let c = self.cell_of(p.y) * self.cells + self.cell_of(p.x);
            if let Some(at) = self.cursor.get_mut(c) {
                if let Some(slot) = self.points.get_mut(*at) {
                    *slot = *p;
                }
                *at += 1;
            }
        }
    }

    /// `true` when `hit` holds for a point in a cell overlapping `[x0, x1] x [y0, y1]`.
    fn any_in(
        &self,
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        mut hit: impl FnMut(&Point2<f64>) -> bool,
    ) -> bool {
        if self.points.is_empty() {
            return false;
        }
        let (cx0, cx1) = (self.cell_of(x0), self.cell_of(x1));
        for cy in self.cell_of(y0)..=self.cell_of(y1) {
            let row = cy * self.cells;
            let (Some(&from), Some(&to)) =
                (self.starts.get(row + cx0), self.starts.get(row + cx1 + 1))
            else {
                continue;
            };
            if self
                .points
                .get(from..to)
                .is_some_and(|ps| ps.iter().any(&mut hit))
            {
                return true;
            }
        }
        false
    }
}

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
    /// `near_points` bucketed for the swept-footprint check.
    grid: PointGrid,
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
            vfh: Vfh::new(config)?,
            align_tolerance_rad: 0.15,
            last: None,
            near_points: Vec::new(),
            band_points: Vec::new(),
            grid: PointGrid::default(),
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
        let (band_min_m, band_max_m) = (c.band_min_m, c.band_max_m);
        let t = input.lidar_mount.translation.vector;
        let reach2 = reach_m * reach_m;
        let keep2 = reach2.max(c.window_radius_m * c.window_radius_m);
        self.near_points.clear();
        self.band_points.clear();
        for p in input.scan {
            let (x, y, z) = (
                f64::from(p.x) + t.x,
                f64::from(p.y) + t.y,
                f64::from(p.z) + t.z,
            );
            if !(z >= band_min_m && z <= band_max_m) {
                continue;
            }
            let d2 = x * x + y * y;
            if d2 <= keep2 {
                self.band_points.push((x, y, d2));
                if d2 <= reach2 {
                    self.near_points.push(Point2::new(x, y));
                }
            }
        }
        self.grid.build(&self.near_points, reach_m);
    }

    /// `true` when the footprint grown by `m`, driven from `start` with `wheels` for
    /// `horizon_s`, stays clear of every near point.
    fn sweep_clear(
        &self,
        robot: &RobotModel,
        start: &Pose2,
        action: Action,
        horizon_s: f64,
        m: f64,
    ) -> bool {
        let f = &robot.footprint;
        let vel = BodyVelocity::from_wheels(robot, action.wheel_speeds());
        let steps = if action == Action::Stop || horizon_s <= 0.0 {
            0
        } else {
            // About 0.04 rad (turns) or 7 mm (forward) between checked poses.
            ((horizon_s * SWEEP_STEPS_PER_S).ceil() as usize).max(1)
        };
        for k in 0..=steps {
            let t = horizon_s * k as f64 / steps.max(1) as f64;
            let pose = integrate_unicycle(start, vel, t);
            let (s, co) = pose.yaw_rad.sin_cos();
            // Bounding box of the grown footprint at this pose (map of the decision).
            let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for (cx, cy) in [
                (f.min_x_m - m, f.min_y_m - m),
                (f.max_x_m + m, f.min_y_m - m),
                (f.max_x_m + m, f.max_y_m + m),
                (f.min_x_m - m, f.max_y_m + m),
            ] {
                let (wx, wy) = (pose.x_m + co * cx - s * cy, pose.y_m + s * cx + co * cy);
                (x_lo, x_hi) = (x_lo.min(wx), x_hi.max(wx));
                (y_lo, y_hi) = (y_lo.min(wy), y_hi.max(wy));
            }
            let inside = |p: &Point2<f64>| {
                let (dx, dy) = (p.x - pose.x_m, p.y - pose.y_m);
                let (qx, qy) = (co * dx + s * dy, -s * dx + co * dy);
                qx >= f.min_x_m - m
                    && qx <= f.max_x_m + m
                    && qy >= f.min_y_m - m
                    && qy <= f.max_y_m + m
            };
            if self.grid.any_in(
                (x_lo - GRID_SLACK_M, x_hi + GRID_SLACK_M),
                (y_lo - GRID_SLACK_M, y_hi + GRID_SLACK_M),
                inside,
            ) {
                return false;
            }
        }
        true
    }

    /// `true` when `action` keeps the footprint grown by `m` clear of every near point; for
    /// `Forward` also: from where it ends, one of the turns can still sweep `escape_turn_s`
    /// without contact (the robot cannot reverse, so it must not drive into a pocket).
    fn is_safe(&self, action: Action, robot: &RobotModel, m: f64) -> bool {
        let c = self.vfh.config();
        let start = Pose2::new(0.0, 0.0, 0.0);
        if action == Action::Stop {
            return self.sweep_clear(robot, &start, action, 0.0, m);
        }
        if action != Action::Forward {
            // A turn must also be continuable: the same arc for `escape_turn_s` more.
            return self.sweep_clear(robot, &start, action, c.safety_horizon_s, m)
                && self.sweep_clear(
                    robot,
                    &start,
                    action,
                    c.safety_horizon_s + c.escape_turn_s,
                    0.0,
                );
        }
        if !self.sweep_clear(robot, &start, action, c.forward_horizon_s, m) {
            return false;
        }
        let vel = BodyVelocity::from_wheels(robot, action.wheel_speeds());
        let end = integrate_unicycle(&start, vel, c.safety_horizon_s);
        [Action::TurnLeft, Action::TurnRight]
            .into_iter()
            .any(|turn| self.sweep_clear(robot, &end, turn, c.escape_turn_s, 0.0))
    }
}

impl Policy for TraditionPolicy {
    fn name(&self) -> &str {
        "tradition"
    }

    fn reset(&mut self, _seed: u64) {
        self.vfh.reset();
        self.last = None;
        self.last_turn = None;
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        // Farthest a footprint point can travel in the look-ahead: its radius plus the arc.
        let f = &input.robot.footprint;
        let c = self.vfh.config();
        let v_max = input.robot.wheel_radius_m * 5.0;
        let reach = 2.0 * f.circumscribed_radius_m()
            + v_max * c.safety_horizon_s.max(c.forward_horizon_s)
            + c.safety_margin_m;
        // One pass over the scan feeds VFH+ (the band points inside its window: the same
        // decision as `Vfh::decide` on the whole scan) and the swept-footprint check.
        self.collect_band_points(input, reach);
        let decision = self
            .vfh
            .decide_from_band(&self.band_points, input.goal_bearing_rad());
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
        // First with the safety margin, then touching-free only (a robot parked next to a box
        // must still be able to turn away from it).
        let margin0 = self.vfh.config().safety_margin_m;
        let mut chosen = Action::Stop;
        'search: for margin in [margin0, 0.0] {
            for action in [preferred, first_turn, other_turn, Action::Forward] {
                if self.is_safe(action, input.robot, margin) {
                    chosen = action;
                    break 'search;
                }
            }
        }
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
    use gasnav_sac::ObservationSpec;
    use nalgebra::{Isometry3, Point3};

    fn input<'a>(
        info: &'a StepInfo,
        scan: &'a [Point3<f32>],
        mount: &'a Isometry3<f64>,
        robot: &'a RobotModel,
    ) -> PolicyInput<'a> {
        PolicyInput {
            frame: &[],
            spec: ObservationSpec {
                channels: 2,
                height: 1,
                width: 1,
                history: 1,
            },
            info,
            scan,
            lidar_mount: mount,
            robot,
        }
    }

    /// A wall across the robot's path at `x` (base frame), as LiDAR points at 0.1–0.3 m height.
    fn wall(x: f32, mount: &Isometry3<f64>) -> Vec<Point3<f32>> {
        let t = mount.translation.vector;
        let mut v = Vec::new();
        for i in -60..=60 {
            for z in [0.1_f32, 0.2, 0.3] {
                v.push(Point3::new(x - t.x as f32, i as f32 * 0.01, z - t.z as f32));
            }
        }
        v
    }

    #[test]
    fn drives_forward_to_a_free_goal_and_not_into_a_wall() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let mut info = StepInfo::empty();
        info.goal = Point2::new(2.0, 0.0);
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

    /// The swept-footprint check before the grid: every pose against every near point.
    fn reference_sweep_clear(
        points: &[Point2<f64>],
        robot: &RobotModel,
        start: &Pose2,
        action: Action,
        horizon_s: f64,
        m: f64,
    ) -> bool {
        let f = &robot.footprint;
        let vel = BodyVelocity::from_wheels(robot, action.wheel_speeds());
        let steps = if action == Action::Stop || horizon_s <= 0.0 {
            0
        } else {
            ((horizon_s * SWEEP_STEPS_PER_S).ceil() as usize).max(1)
        };
        for k in 0..=steps {
            let t = horizon_s * k as f64 / steps.max(1) as f64;
            let pose = integrate_unicycle(start, vel, t);
            let (s, co) = pose.yaw_rad.sin_cos();
            for p in points {
                let (dx, dy) = (p.x - pose.x_m, p.y - pose.y_m);
                let (qx, qy) = (co * dx + s * dy, -s * dx + co * dy);
                if qx >= f.min_x_m - m
                    && qx <= f.max_x_m + m
                    && qy >= f.min_y_m - m
                    && qy <= f.max_y_m + m
                {
                    return false;
                }
            }
        }
        true
    }

    #[test]
    fn grid_sweep_answers_like_the_brute_force_sweep() {
        use rand::{Rng, SeedableRng};
        let robot = RobotModel::burger().unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut policy = TraditionPolicy::new(VfhConfig::default()).unwrap();
        let reach = 0.48;
        let (mut clear, mut blocked) = (0, 0);
        for case in 0..400 {
            // A few clusters (walls, box corners) plus scattered points, some right at the
            // footprint's edges.
            let n = rng.random_range(0..12);
            let mut points: Vec<Point2<f64>> = (0..n)
                .map(|_| {
                    let r: f64 = rng.random_range(0.15..reach);
                    let a: f64 = rng.random_range(-3.2..3.2);
                    Point2::new(r * a.cos(), r * a.sin())
                })
                .collect();
            let f = &robot.footprint;
            if case % 2 == 0 {
                points.push(Point2::new(f.max_x_m + 0.03, rng.random_range(-0.1..0.1)));
                points.push(Point2::new(f.min_x_m - 0.03 - 1e-12, 0.0));
            }
            policy.near_points.clone_from(&points);
            policy.grid.build(&points, reach);
            let start = if case % 3 == 0 {
                Pose2::new(0.0, 0.0, 0.0)
            } else {
                Pose2::new(
                    rng.random_range(-0.1..0.1),
                    rng.random_range(-0.1..0.1),
                    0.4,
                )
            };
            for action in Action::ALL {
                for (horizon, m) in [(0.5, 0.03), (3.5, 0.0), (1.0, 0.03), (0.0, 0.0)] {
                    let fast = policy.sweep_clear(&robot, &start, action, horizon, m);
                    let slow = reference_sweep_clear(&points, &robot, &start, action, horizon, m);
                    assert_eq!(fast, slow, "case {case} {action:?} {horizon} {m}");
                    if slow { clear += 1 } else { blocked += 1 }
                }
            }
        }
        // Both answers occur often enough for the comparison to mean something.
        assert!(
            clear > 500 && blocked > 500,
            "clear {clear} blocked {blocked}"
        );
    }

    #[test]
    fn goal_behind_turns_one_way_consistently() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let mut info = StepInfo::empty();
        info.goal = Point2::new(-2.0, 0.001);
        let mut policy = TraditionPolicy::new(VfhConfig::default()).unwrap();
        let first = policy.act(&input(&info, &[], &mount, &robot)).unwrap();
        assert!(matches!(first, Action::TurnLeft | Action::TurnRight));
        info.goal = Point2::new(-2.0, -0.001);
        let second = policy.act(&input(&info, &[], &mount, &robot)).unwrap();
        assert_eq!(
            first, second,
            "no dithering between turns for a goal behind"
        );
    }
}
