//! A swept-footprint safety check over the LiDAR scan, and [`Shielded`]: any policy with that
//! check between its choice and the robot (a "safety shield").
//!
//! [`FootprintGuard`] answers "does this action keep the robot clear of the scan?": the
//! footprint (from the robot model, grown by a margin) is moved along the action's unicycle arc
//! for a look-ahead and tested against the scan's points in the obstacle height band. Turning
//! pivots about a wheel, so the back of the Burger's footprint sweeps up to ~0.28 m from the axle
//! centre, which a circular-robot check would miss. `Forward` must also leave a way out: from
//! where it ends one of the turns must sweep `escape_turn_s` without contact, since none of the
//! policies' actions reverses. The Tradition baseline
//! ([`TraditionPolicy`](crate::TraditionPolicy)) and the shield use the same check, with the
//! swept-footprint fields of [`VfhConfig`].
//!
//! [`Shielded`] is not part of the paper: the paper's integrated policy has no safety layer. It
//! lets a learned policy be compared with and without one (docs/decisions.md): the shield takes
//! the wrapped policy's ranking of the four actions ([`Policy::rank`]) and executes the first
//! that is safe with the margin, else the first that is safe with a 5 mm margin, else with
//! none, else, after four parked decisions, the shortest plan of a few steps out of the pocket
//! (the planned escape), else the first turn whose next step alone is clear (the step
//! fallback, [`FootprintGuard::first_safe`]), else `Stop`. `Stop` is tried only when the policy
//! itself chose it. The shield follows its plan to the end, each step re-checked, before the
//! policy drives again, and the plan may back away ([`Action::Reverse`]) where the moving
//! actions have none ([`ShieldConfig::escape_follow`], [`ShieldConfig::escape_reverse`]; since
//! session 32): a robot wedged between boxes too low for the LiDAR otherwise backs out one
//! step and is driven straight back in. Tradition's check replans at every decision and never
//! backs away. With [`ShieldConfig::evade_horizon_s`], an answer
//! that a moving obstacle is predicted to strike (a parked robot in a mover's way, say) gives
//! way to the action it strikes latest when held ([`FootprintGuard::evade`]), or, with
//! [`ShieldConfig::evade_plan_steps`] (the default since session 33), to the first action of
//! the short sequence that keeps farthest from the movers' predicted paths, backing away
//! ([`Action::Reverse`], which no policy outputs) with [`ShieldConfig::evade_reverse`]. The
//! shield's check also sees what its [`ShieldConfig`] remembers between scans (moving
//! obstacles extrapolated, low ones below the lowest beam; `scan_memory.rs`); Tradition's sees
//! the current scan ([`ShieldConfig::STILL_SCAN`]).

use crate::error::Result;
use crate::policy::{Policy, PolicyInput};
use crate::scan_memory::{LidarView, Mover, ScanMemory, ShieldConfig};
use crate::vfh::VfhConfig;
use gasnav_sim::{Action, BodyVelocity, Footprint, Pose2, RobotModel, integrate_unicycle};
use nalgebra::{Point2, Point3, Vector3};
use std::collections::{HashSet, VecDeque};

/// Largest wheel speed of the four actions, rad/s (`Forward`'s 5 rad/s per wheel).
const MAX_WHEEL_SPEED_RAD_S: f64 = 5.0;

/// Margin of the step fallback's check, m ([`FootprintGuard::is_step_clear`]): the scan samples
/// a surface every few millimetres, and a pivot that clears the samples by less can touch the
/// surface between them.
pub const STEP_FALLBACK_MARGIN_M: f64 = 0.005;

/// Most poses one escape-plan search visits ([`FootprintGuard::first_safe`]'s planned escape).
pub const ESCAPE_PLAN_MAX_POSES: usize = 2_000;

/// Predicted clearance from the movers beyond which the planned evasion ranks sequences alike,
/// m ([`ShieldConfig::evade_plan_steps`]): the 3 cm safety margin plus 0.1 m. A mover's points
/// carry their faces' normal velocities, which differ along a face and from scan to scan, so a
/// sequence that clears the prediction narrowly is often struck by the next one.
pub const EVADE_PLAN_CLEARANCE_M: f64 = 0.13;

/// Distance from the parked pose at which an escape plan has left the pocket, m.
pub const ESCAPE_PLAN_DISTANCE_M: f64 = 0.25;

/// The moving actions.
const MOVING: [Action; 3] = [Action::Forward, Action::TurnLeft, Action::TurnRight];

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
pub(crate) struct PointGrid {
    origin_m: f64,
    cells: usize,
    /// `starts[c]..starts[c + 1]` index `points` of cell `c` (row-major, y then x).
    starts: Vec<usize>,
    cursor: Vec<usize>,
    points: Vec<Point2<f64>>,
    /// Scratch: each input point's cell, from the counting pass to the placing one.
    cell_index: Vec<usize>,
}

impl PointGrid {
    fn cell_of(&self, v: f64) -> usize {
        // For a positive `c` the cast truncates to its floor; everything else (NaN included)
        // is cell 0. No `floor` call: without SSE4.1 it is a libm call, and this runs for every
        // point of every grid (docs/benchmarks.md).
        let c = (v - self.origin_m) / GRID_CELL_M;
        if c > 0.0 {
            (c as usize).min(self.cells - 1)
        } else {
            0
        }
    }

    pub(crate) fn build(&mut self, points: &[Point2<f64>], reach_m: f64) {
        self.origin_m = -reach_m;
        self.cells = ((2.0 * reach_m / GRID_CELL_M).ceil() as usize).clamp(1, GRID_MAX_CELLS);
        let n = self.cells * self.cells;
        self.starts.clear();
        self.starts.resize(n + 1, 0);
        let mut cell_index = std::mem::take(&mut self.cell_index);
        cell_index.clear();
        cell_index.extend(
            points
                .iter()
                .map(|p| self.cell_of(p.y) * self.cells + self.cell_of(p.x)),
        );
        for &c in &cell_index {
            if let Some(count) = self.starts.get_mut(c + 1) {
                *count += 1;
            }
        }
        let mut total = 0;
        for start in &mut self.starts {
            total += *start;
            *start = total;
        }
        self.cursor.clear();
        self.cursor
            .extend_from_slice(self.starts.get(..n).unwrap_or(&[]));
        self.points.clear();
        self.points.resize(points.len(), Point2::origin());
        for (p, &c) in points.iter().zip(&cell_index) {
            if let Some(at) = self.cursor.get_mut(c) {
                if let Some(slot) = self.points.get_mut(*at) {
                    *slot = *p;
                }
                *at += 1;
            }
        }
        self.cell_index = cell_index;
    }

    /// `true` when `hit` holds for a point in a cell overlapping `[x0, x1] x [y0, y1]` (the
    /// points are visited until `hit` holds).
    pub(crate) fn any_in(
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

/// The poses at which a sweep of `action` from `start` for `horizon_s` is checked: about
/// 0.04 rad (turns) or 7 mm (forward) apart, both ends included; only `start` for `Stop` or no
/// look-ahead.
fn sweep_poses(
    robot: &RobotModel,
    start: &Pose2,
    action: Action,
    horizon_s: f64,
) -> impl Iterator<Item = Pose2> {
    let vel = BodyVelocity::from_wheels(robot, action.wheel_speeds());
    let steps = if action == Action::Stop || horizon_s <= 0.0 {
        0
    } else {
        ((horizon_s * SWEEP_STEPS_PER_S).ceil() as usize).max(1)
    };
    let start = *start;
    (0..=steps).map(move |k| {
        let t = horizon_s * k as f64 / steps.max(1) as f64;
        integrate_unicycle(&start, vel, t)
    })
}

/// The first of `candidates` that passes `safe` with the first margin that any passes with.
fn first_passing(
    candidates: &[Action],
    margins: &[f64],
    safe: impl Fn(Action, f64) -> bool,
) -> Option<Action> {
    margins
        .iter()
        .find_map(|&m| candidates.iter().copied().find(|&a| safe(a, m)))
}

/// A scan point (`velodyne` frame) in the `base_footprint` frame of a LiDAR mounted at
/// `mount_m`, `(x, y, z)`, if its height lies in `[band_min_m, band_max_m]`.
pub(crate) fn band_point(
    p: &Point3<f32>,
    mount_m: &Vector3<f64>,
    (band_min_m, band_max_m): (f64, f64),
) -> Option<(f64, f64, f64)> {
    let (x, y, z) = (
        f64::from(p.x) + mount_m.x,
        f64::from(p.y) + mount_m.y,
        f64::from(p.z) + mount_m.z,
    );
    (z >= band_min_m && z <= band_max_m).then_some((x, y, z))
}

/// The swept-footprint safety check over one scan (see the module docs).
#[derive(Debug, Clone)]
pub struct FootprintGuard {
    config: VfhConfig,
    /// Band points within reach, `base_footprint` frame (scratch of [`FootprintGuard::observe`]).
    near_points: Vec<Point2<f64>>,
    /// The near points bucketed for the sweeps.
    grid: PointGrid,
    /// Heights of the measured near points, m (scratch of [`FootprintGuard::observe`]).
    near_heights: Vec<f64>,
    /// What the shield adds to the check: its scan memory and second-pass margin.
    shield: ShieldConfig,
    memory: ScanMemory,
    /// The near points without the predicted positions of moved points, bucketed: what an
    /// evasive action must clear (built only when `evading`).
    still_grid: PointGrid,
    /// The shield evades and points moved since the previous scan.
    evading: bool,
    /// Scratch of the still grid.
    still_points: Vec<Point2<f64>>,
    /// Decisions in a row in which no action passed the check.
    parked: u32,
    /// The rest of the planned escape being followed ([`ShieldConfig::escape_follow`]), in
    /// the frame of the robot's next decision.
    escape: VecDeque<Action>,
}

/// Where a planned escape ends ([`FootprintGuard::first_safe`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EscapeGoal {
    /// [`ESCAPE_PLAN_DISTANCE_M`] from the parked pose: out of the pocket.
    Leave,
    /// That, or a pose where some moving action passes the full check without margin.
    LeaveOrPass,
}

impl FootprintGuard {
    /// A guard with the swept-footprint fields of `config` (`band_min_m`, `band_max_m`,
    /// `safety_horizon_s`, `safety_margin_m`, `forward_horizon_s`, `escape_turn_s`) and the
    /// default [`ShieldConfig`] (motion prediction and blind-spot memory on).
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`](crate::TaskError::InvalidConfig) for a bad `config`.
    pub fn new(config: &VfhConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config: config.clone(),
            near_points: Vec::new(),
            grid: PointGrid::default(),
            near_heights: Vec::new(),
            shield: ShieldConfig::default(),
            memory: ScanMemory::default(),
            still_grid: PointGrid::default(),
            evading: false,
            still_points: Vec::new(),
            parked: 0,
            escape: VecDeque::new(),
        })
    }

    /// This guard with `shield` ([`ShieldConfig::STILL_SCAN`] for Tradition's check: the current
    /// scan only, no second-pass margin).
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`](crate::TaskError::InvalidConfig) for a bad `shield`.
    pub fn with_shield(mut self, shield: ShieldConfig) -> Result<Self> {
        shield.validate()?;
        self.shield = shield;
        self.memory.forget();
        self.escape.clear();
        Ok(self)
    }

    /// What the shield adds to the check (scan memory, second-pass margin).
    #[must_use]
    pub const fn shield(&self) -> &ShieldConfig {
        &self.shield
    }

    /// Forgets earlier scans (call at a new episode; a scan that does not follow the previous
    /// one by one step of the same episode is never compared with it anyway).
    pub fn reset(&mut self) {
        self.memory.forget();
        self.evading = false;
        self.parked = 0;
        self.escape.clear();
    }

    /// Farthest a footprint point of `robot` can travel in the look-ahead, plus the margin, m:
    /// scan points beyond it cannot make any action unsafe.
    #[must_use]
    pub fn reach_m(&self, robot: &RobotModel) -> f64 {
        let c = &self.config;
        let v_max = robot.wheel_radius_m * MAX_WHEEL_SPEED_RAD_S;
        2.0 * robot.footprint.circumscribed_radius_m()
            + v_max * c.safety_horizon_s.max(c.forward_horizon_s)
            + c.safety_margin_m
    }

    /// Takes the scan of `input`: its points in the height band and within reach, plus what
    /// the [`ShieldConfig`] remembers (the predicted positions of points that moved since the
    /// previous observed scan, and still points now below the lowest beam).
    pub fn observe(&mut self, input: &PolicyInput<'_>) {
        let band = (self.config.band_min_m, self.config.band_max_m);
        // Points a little beyond reach can move into it: the memory sees those too.
        let check_reach_m = self.reach_m(input.robot);
        let reach_m = check_reach_m + self.shield.max_extrapolation_m();
        let reach2 = reach_m * reach_m;
        let t = input.lidar_mount.translation.vector;
        self.near_points.clear();
        self.near_heights.clear();
        for (x, y, z) in input.scan.iter().filter_map(|p| band_point(p, &t, band)) {
            if x * x + y * y <= reach2 {
                self.near_points.push(Point2::new(x, y));
                self.near_heights.push(z);
            }
        }
        let measured = self.near_points.len();
        let c = &self.shield;
        if c.predicts_motion() || c.remembers_blind_spot() {
            let view = LidarView {
                mount_m: t,
                tan_lowest: input.lidar.min_elevation_rad.tan(),
            };
            self.memory.update(
                c,
                input.info,
                &view,
                &mut self.near_points,
                &self.near_heights,
                reach_m,
            );
        }
        let check2 = check_reach_m * check_reach_m;
        self.evading = self.shield.evades() && !self.memory.movers().is_empty();
        if self.evading {
            let predicted = measured..measured + self.memory.predicted_len();
            self.still_points.clear();
            self.still_points.extend(
                self.near_points
                    .iter()
                    .enumerate()
                    .filter(|(i, p)| !predicted.contains(i) && p.coords.norm_squared() <= check2)
                    .map(|(_, p)| *p),
            );
            self.still_grid.build(&self.still_points, check_reach_m);
        }
        if reach_m > check_reach_m {
            self.near_points
                .retain(|p| p.coords.norm_squared() <= check2);
        }
        self.grid.build(&self.near_points, check_reach_m);
    }

    /// What to execute instead of `wanted` in the state of `input` (its scan is observed): the
    /// first of `wanted`, the turn toward the local goal, the other turn and `Forward` that
    /// [`FootprintGuard::first_safe`] passes, else `Stop`. This is the shield for a caller that
    /// has no ranking of the actions, such as training with the shield in the loop (the agent's
    /// own choice is what it learns from; the caller may charge it for the replacement).
    pub fn safe_action(&mut self, input: &PolicyInput<'_>, wanted: Action) -> Action {
        self.observe(input);
        let toward = if input.goal_bearing_rad() >= 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        };
        let other = if toward == Action::TurnLeft {
            Action::TurnRight
        } else {
            Action::TurnLeft
        };
        self.first_safe(&[wanted, toward, other, Action::Forward], input.robot)
    }

    /// Whether the shield's check passes `wanted` in the state of `input` (its scan is
    /// observed): `true` when `wanted` is safe at the first of [`FootprintGuard::first_safe`]'s
    /// margins at which any action of [`Action::ALL`] is, or when none is at any margin (the scan
    /// then offers nothing better). It is the first pass of the shield alone: no escape plan and
    /// no evasion, so one to twelve swept checks. For a caller that charges an action the shield
    /// would replace but leaves the choice to the agent (training without a veto).
    pub fn passes(&mut self, input: &PolicyInput<'_>, wanted: Action) -> bool {
        self.observe(input);
        let mut candidates = [wanted; Action::COUNT + 1];
        candidates[1..].copy_from_slice(&Action::ALL);
        first_passing(&candidates, &self.margins(), |a, m| {
            self.is_safe(a, input.robot, m)
        })
        .is_none_or(|a| a == wanted)
    }

    /// The margins of the shield's passes, m: the safety margin, the fallback margin, none.
    fn margins(&self) -> [f64; 3] {
        [
            self.config.safety_margin_m,
            self.shield.fallback_margin_m,
            0.0,
        ]
    }

    /// Takes band points already filtered to `reach_m` (`base_footprint` frame), for callers
    /// that make their own pass over the scan.
    pub(crate) fn observe_near_points(&mut self, near_points: &[Point2<f64>], reach_m: f64) {
        self.grid.build(near_points, reach_m);
        self.evading = false;
    }

    /// The first of `candidates` that is safe with the margin, else the first that is safe
    /// with [`ShieldConfig::fallback_margin_m`], else the first that is safe with none (a robot
    /// parked next to a box must still be able to turn away), else (with
    /// [`VfhConfig::step_fallback`]) the first action of the shortest escape plan
    /// ([`VfhConfig::escape_plan_steps`]), else the first turn whose next step alone is clear
    /// ([`FootprintGuard::is_step_clear`]), else `Stop`.
    ///
    /// The step fallback is for a robot boxed in so tightly that no turn can sweep its escape
    /// look-ahead: without it the robot stops, sees the same scan, and stays stopped until the
    /// episode times out (docs/decisions.md, "Trapped robots"). It waits
    /// [`VfhConfig::step_fallback_wait_steps`] parked decisions first, and it never drives
    /// forward, which would take the robot deeper into the pocket without the escape check.
    /// The step fallback alone can also pivot the robot deeper into a pocket (each pivot moves
    /// it, and the other turn pivots about the other wheel, so it does not undo the first); the
    /// planned escape looks a few steps ahead for a pose where the full check passes again.
    ///
    /// With [`ShieldConfig::evade_horizon_s`], that answer then passes
    /// [`FootprintGuard::evade`]: an action a moved point is predicted to strike is replaced
    /// by the one it strikes latest.
    ///
    /// With [`ShieldConfig::escape_follow`], a found plan is followed to its end: its next
    /// step comes before everything above while its control period stays clear of the new
    /// scan by [`STEP_FALLBACK_MARGIN_M`], and a step that is not clear replans.
    #[must_use = "the action to execute"]
    pub fn first_safe(&mut self, candidates: &[Action], robot: &RobotModel) -> Action {
        let chosen = self.first_safe_of_scan(candidates, robot);
        let executed = self.evade(chosen, candidates, robot);
        if executed != chosen {
            self.escape.clear();
        }
        executed
    }

    /// [`FootprintGuard::first_safe`] before the evasion.
    fn first_safe_of_scan(&mut self, candidates: &[Action], robot: &RobotModel) -> Action {
        if let Some(next) = self.escape.pop_front() {
            if self.is_step_clear(next, robot) {
                return next;
            }
            self.escape.clear();
            if let Some(first) = self.follow_escape(candidates, robot) {
                return first;
            }
        }
        if let Some(a) = first_passing(candidates, &self.margins(), |a, m| {
            self.is_safe(a, robot, m)
        }) {
            self.parked = 0;
            return a;
        }
        let waited = self.parked >= self.config.step_fallback_wait_steps;
        self.parked = self.parked.saturating_add(1);
        if !(self.config.step_fallback && waited) {
            return Action::Stop;
        }
        let planned = if self.shield.escape_follow {
            self.follow_escape(candidates, robot)
        } else {
            self.plan_escape(candidates, robot)
        };
        if let Some(first) = planned {
            return first;
        }
        candidates
            .iter()
            .copied()
            .filter(|&a| matches!(a, Action::TurnLeft | Action::TurnRight))
            .find(|&a| self.is_step_clear(a, robot))
            .unwrap_or(Action::Stop)
    }

    /// The first action of the shortest sequence of at most [`VfhConfig::escape_plan_steps`]
    /// moving actions (with [`ShieldConfig::escape_reverse`], backing away too, tried last)
    /// whose every control period is clear of the near points by
    /// [`STEP_FALLBACK_MARGIN_M`] and that ends [`ESCAPE_PLAN_DISTANCE_M`] from here or where
    /// some moving action passes the full check without margin ([`FootprintGuard::is_safe`]),
    /// if there is one. A breadth-first search in the decision's frame over the scan it has
    /// seen: the actions are tried in the order of `candidates` (so equally short plans follow
    /// the caller's preference), poses are merged on a 1 cm x 1 cm x 3 degree lattice
    /// (`Pose2::search_cell`), and at most [`ESCAPE_PLAN_MAX_POSES`] are visited.
    /// Points beyond [`FootprintGuard::reach_m`] are not seen, so a plan is replanned at every
    /// decision from the new scan.
    fn plan_escape(&self, candidates: &[Action], robot: &RobotModel) -> Option<Action> {
        let backing = self.shield.escape_reverse.then_some(Action::Reverse);
        self.search_escape(candidates, backing, EscapeGoal::LeaveOrPass, robot)?
            .first()
            .copied()
    }

    /// [`ShieldConfig::escape_follow`]'s plan: the first found of the searches of
    /// [`FootprintGuard::plan_escape`] over the moving actions of `candidates` to
    /// [`EscapeGoal::Leave`], then to [`EscapeGoal::LeaveOrPass`], then the same two with
    /// backing away added (with [`ShieldConfig::escape_reverse`]). Its first action is
    /// returned and the rest kept, to be followed at the next decisions.
    fn follow_escape(&mut self, candidates: &[Action], robot: &RobotModel) -> Option<Action> {
        use EscapeGoal::{Leave, LeaveOrPass};
        let backing = self.shield.escape_reverse.then_some(Action::Reverse);
        let searches = [
            (None, Leave),
            (None, LeaveOrPass),
            (backing, Leave),
            (backing, LeaveOrPass),
        ];
        let plan = searches
            .into_iter()
            .take(if backing.is_some() { 4 } else { 2 })
            .find_map(|(b, goal)| self.search_escape(candidates, b, goal, robot))?;
        let (&first, rest) = plan.split_first()?;
        self.escape.clear();
        self.escape.extend(rest);
        Some(first)
    }

    /// The shortest plan of [`FootprintGuard::plan_escape`]'s search over the moving actions
    /// of `candidates`, then `backing` if given, to `goal`.
    fn search_escape(
        &self,
        candidates: &[Action],
        backing: Option<Action>,
        goal: EscapeGoal,
        robot: &RobotModel,
    ) -> Option<Vec<Action>> {
        let c = &self.config;
        let depth_limit = c.escape_plan_steps as usize;
        if depth_limit == 0 {
            return None;
        }
        let moves: Vec<(Action, BodyVelocity)> = candidates
            .iter()
            .copied()
            .filter(|&a| !matches!(a, Action::Stop | Action::Reverse))
            .chain(backing)
            .map(|a| (a, BodyVelocity::from_wheels(robot, a.wheel_speeds())))
            .collect();
        // Every visited pose, with the index of the pose it was reached from and the action.
        let origin = Pose2::new(0.0, 0.0, 0.0);
        let mut nodes: Vec<(Pose2, usize, Action)> = vec![(origin, 0, Action::Stop)];
        let mut seen = HashSet::from([origin.search_cell()]);
        let mut queue = VecDeque::from([(0usize, 0usize)]);
        while let Some((at, depth)) = queue.pop_front() {
            let pose = nodes.get(at)?.0;
            for &(action, vel) in &moves {
                if !self.sweep_clear(
                    robot,
                    &pose,
                    action,
                    c.safety_horizon_s,
                    STEP_FALLBACK_MARGIN_M,
                ) {
                    continue;
                }
                let next = integrate_unicycle(&pose, vel, c.safety_horizon_s);
                if next.position().coords.norm() >= ESCAPE_PLAN_DISTANCE_M
                    || (goal == EscapeGoal::LeaveOrPass
                        && MOVING
                            .iter()
                            .any(|&a| self.is_safe_at(&next, a, robot, 0.0)))
                {
                    return Some(plan_to(&nodes, at, action));
                }
                if depth + 1 < depth_limit
                    && seen.len() < ESCAPE_PLAN_MAX_POSES
                    && seen.insert(next.search_cell())
                {
                    nodes.push((next, at, action));
                    queue.push_back((nodes.len() - 1, depth + 1));
                }
            }
        }
        None
    }

    /// `chosen`, unless a mover (a point that moved since the previous scan and passes the
    /// tests of gasnav-task's `scan_memory.rs`: clustered, tracked from the scan before, fast
    /// enough, fully looked up and seen before; [`MOVER_TRACK_GATE_M`](crate::MOVER_TRACK_GATE_M)
    /// and its siblings), extrapolated along its
    /// velocity, is predicted to come within the safety margin of the robot's footprint within
    /// [`ShieldConfig::evade_horizon_s`] while the robot executes it (and goes on executing it
    /// past the control period). Then the action predicted to be struck latest (never, best),
    /// if later than `chosen`: tried in the order `chosen`, `candidates`, the moving actions,
    /// `Stop`, then `Reverse` with [`ShieldConfig::evade_reverse`], each other than `chosen`
    /// only if its next control step keeps the footprint grown by [`STEP_FALLBACK_MARGIN_M`]
    /// clear of the still points (the near points without the predicted ones, which the time
    /// check replaces); ties go to the earlier. Without moved points, or without
    /// [`ShieldConfig::evades`], `chosen`.
    #[must_use = "the action to execute"]
    pub fn evade(&self, chosen: Action, candidates: &[Action], robot: &RobotModel) -> Action {
        if !self.evading {
            return chosen;
        }
        let still = &self.still_grid;
        let struck = |a: Action| self.mover_contact_s(a, robot).unwrap_or(f64::INFINITY);
        let mut best = (chosen, struck(chosen));
        if best.1.is_infinite() {
            return chosen;
        }
        if self.shield.evade_plan_steps > 0 {
            return self.plan_evasion(chosen, candidates, robot);
        }
        let start = Pose2::new(0.0, 0.0, 0.0);
        // The paper's four, then `Reverse` (index `Action::COUNT`).
        let mut tried = [false; Action::COUNT + 1];
        tried[chosen.index()] = true;
        let reverse = self.shield.evade_reverse.then_some(Action::Reverse);
        let order = candidates
            .iter()
            .copied()
            .chain(MOVING)
            .chain([Action::Stop])
            .chain(reverse);
        for a in order {
            if std::mem::replace(&mut tried[a.index()], true) {
                continue;
            }
            let clear = sweep_clear_in(
                still,
                robot,
                &start,
                a,
                self.config.safety_horizon_s,
                STEP_FALLBACK_MARGIN_M,
            );
            if !clear {
                continue;
            }
            let t = struck(a);
            if t > best.1 {
                best = (a, t);
            }
        }
        best.0
    }

    /// [`ShieldConfig::evade_plan_steps`]'s evasion: the first action of the best sequence of
    /// that many control steps made of one action held for one to all of them and then another
    /// for the rest (up to [`ShieldConfig::evade_horizon_s`], then parked to it). A sequence is
    /// as good as the least predicted clearance between the movers
    /// ([`FootprintGuard::movers`], extrapolated) and the footprint over the horizon, capped at
    /// [`EVADE_PLAN_CLEARANCE_M`]; one with predicted contact ranks below every clear one, by
    /// the contact's time. The sequences are scored in the order of when their first action is
    /// struck held to the horizon, latest first (the held evasion's answer leads; ties in
    /// `evade`'s order), each first action held longest first, and the first of equally good
    /// ones is kept: the held answer stays unless a sequence led by another keeps farther from
    /// the movers. Every step but `chosen` as the first from the start must keep the footprint
    /// grown by [`STEP_FALLBACK_MARGIN_M`] clear of the still points. The search stops at the
    /// first sequence that keeps the capped clearance; at most `5 x 21` two-segment sequences
    /// of six steps otherwise.
    fn plan_evasion(&self, chosen: Action, candidates: &[Action], robot: &RobotModel) -> Action {
        let reverse = self.shield.evade_reverse.then_some(Action::Reverse);
        let mut order: Vec<(Action, BodyVelocity)> = Vec::with_capacity(Action::COUNT + 1);
        for a in [chosen]
            .into_iter()
            .chain(candidates.iter().copied())
            .chain(MOVING)
            .chain([Action::Stop])
            .chain(reverse)
        {
            if order.iter().all(|&(b, _)| b != a) {
                order.push((a, BodyVelocity::from_wheels(robot, a.wheel_speeds())));
            }
        }
        // The held evasion's answer first: the action struck latest when held to the horizon.
        let held = |a: Action| self.mover_contact_s(a, robot).unwrap_or(f64::INFINITY);
        let mut keyed: Vec<(f64, (Action, BodyVelocity))> =
            order.iter().map(|&o| (held(o.0), o)).collect();
        keyed.sort_by(|x, y| y.0.total_cmp(&x.0));
        let order: Vec<(Action, BodyVelocity)> = keyed.into_iter().map(|(_, o)| o).collect();
        // Steps past the horizon are never driven.
        let horizon_steps = (self.shield.evade_horizon_s / self.config.safety_horizon_s).ceil();
        let k = self.shield.evade_plan_steps.min(horizon_steps as u32);
        let start = Roll {
            pose: Pose2::new(0.0, 0.0, 0.0),
            t_s: 0.0,
            clear_m: EVADE_PLAN_CLEARANCE_M,
        };
        let mut best: Option<(Action, Evasion)> = None;
        let mut prefixes = Vec::with_capacity(k as usize);
        for &(first, first_vel) in &order {
            // `first` held for 1 to k steps, each one step on from the one before.
            prefixes.clear();
            let mut at = Some(Ok(start));
            for _ in 0..k {
                if let Some(Ok(r)) = at {
                    at = self.roll(robot, r, (first, first_vel), 1, chosen);
                }
                prefixes.push(at);
            }
            for (first_steps, &prefix) in (1..k + 1).zip(&prefixes).rev() {
                let Some(after) = prefix else {
                    continue;
                };
                let after = match after {
                    Ok(r) => r,
                    Err(contact) => {
                        offer(&mut best, first, contact);
                        continue;
                    }
                };
                offer(&mut best, first, self.park(robot, after));
                // Then another moving action for the rest (`Stop` is the parking above).
                let rest = k - first_steps;
                for &(then, then_vel) in order
                    .iter()
                    .filter(|&&(a, _)| rest > 0 && a != first && a != Action::Stop)
                {
                    let e = match self.roll(robot, after, (then, then_vel), rest, chosen) {
                        Some(Ok(r)) => self.park(robot, r),
                        Some(Err(contact)) => contact,
                        None => continue,
                    };
                    offer(&mut best, first, e);
                }
                if best.is_some_and(|(_, e)| e == Evasion::Clear(EVADE_PLAN_CLEARANCE_M)) {
                    return first;
                }
            }
        }
        best.map_or(chosen, |(a, _)| a)
    }

    /// `action` driven from `from` for `steps` control steps (up to the evasion's horizon):
    /// where it ends, how far it kept from the movers, or `Err` with its predicted contact;
    /// `None` when a step comes within [`STEP_FALLBACK_MARGIN_M`] of the still points (`chosen`
    /// is exempt as the first step from the start: it passed the full check).
    fn roll(
        &self,
        robot: &RobotModel,
        from: Roll,
        (action, vel): (Action, BodyVelocity),
        steps: u32,
        chosen: Action,
    ) -> Option<std::result::Result<Roll, Evasion>> {
        let (period_s, horizon_s) = (self.config.safety_horizon_s, self.shield.evade_horizon_s);
        let mut r = from;
        for _ in 0..steps {
            if r.t_s >= horizon_s {
                break;
            }
            let at_start = r.t_s == 0.0;
            let checked = at_start && action == chosen;
            if !checked
                && !sweep_clear_in(
                    &self.still_grid,
                    robot,
                    &r.pose,
                    action,
                    period_s,
                    STEP_FALLBACK_MARGIN_M,
                )
            {
                return None;
            }
            let step_s = period_s.min(horizon_s - r.t_s);
            match self.mover_clearance(robot, &r.pose, vel, (r.t_s, step_s), at_start) {
                Ok(c) => r.clear_m = r.clear_m.min(c),
                Err(t) => return Some(Err(Evasion::Contact(t))),
            }
            r.pose = integrate_unicycle(&r.pose, vel, step_s);
            r.t_s += step_s;
        }
        Some(Ok(r))
    }

    /// How good a sequence that ended at `r` is once the robot stays parked there to the
    /// evasion's horizon.
    fn park(&self, robot: &RobotModel, r: Roll) -> Evasion {
        let parked = BodyVelocity::from_wheels(robot, Action::Stop.wheel_speeds());
        let rest_s = self.shield.evade_horizon_s - r.t_s;
        match self.mover_clearance(robot, &r.pose, parked, (r.t_s, rest_s), r.t_s == 0.0) {
            Ok(c) => Evasion::Clear(r.clear_m.min(c)),
            Err(t) => Evasion::Contact(t),
        }
    }

    /// The movers of the last observed scan and their velocities, m/s (`base_footprint` frame):
    /// what [`FootprintGuard::evade`] extrapolates; empty unless the shield evades.
    #[must_use]
    pub fn movers(&self) -> &[Mover] {
        self.memory.movers()
    }

    /// When a mover ([`FootprintGuard::movers`]), at its position now plus its velocity times
    /// `t`, first lies in the footprint grown by the safety margin while the robot drives
    /// `action` for `t`, s, for `t` within [`ShieldConfig::evade_horizon_s`]
    /// (12 times a second, both ends included); `None` when it never does.
    #[must_use]
    pub fn mover_contact_s(&self, action: Action, robot: &RobotModel) -> Option<f64> {
        let movers = self.memory.movers();
        let horizon_s = self.shield.evade_horizon_s;
        if movers.is_empty() || horizon_s <= 0.0 {
            return None;
        }
        let f = &robot.footprint;
        let m = self.config.safety_margin_m;
        let vel = BodyVelocity::from_wheels(robot, action.wheel_speeds());
        let start = Pose2::new(0.0, 0.0, 0.0);
        let steps = ((horizon_s * SWEEP_STEPS_PER_S).ceil() as usize).max(1);
        (0..=steps).find_map(|k| {
            let t = horizon_s * k as f64 / steps as f64;
            let pose = integrate_unicycle(&start, vel, t);
            let sin_cos = pose.yaw_rad.sin_cos();
            movers
                .iter()
                .any(|(p, v)| in_grown_footprint(f, m, &pose, sin_cos, &(p + v * t)))
                .then_some(t)
        })
    }

    /// The least distance (m, capped at [`EVADE_PLAN_CLEARANCE_M`]) between a mover
    /// ([`FootprintGuard::movers`]) at its position now plus its velocity times `t` and the
    /// robot's footprint while the robot drives `vel` from `start`, which it leaves at `t0_s`,
    /// for `t` in `(t0_s, t0_s + duration_s]` (12 times a second; `t0_s` itself too with
    /// `from_start`), or `Err` with the first `t` at which a mover lies in the footprint.
    fn mover_clearance(
        &self,
        robot: &RobotModel,
        start: &Pose2,
        vel: BodyVelocity,
        (t0_s, duration_s): (f64, f64),
        from_start: bool,
    ) -> std::result::Result<f64, f64> {
        let movers = self.memory.movers();
        let mut clear_m = EVADE_PLAN_CLEARANCE_M;
        if movers.is_empty() || duration_s <= 0.0 {
            return Ok(clear_m);
        }
        let f = &robot.footprint;
        let steps = ((duration_s * SWEEP_STEPS_PER_S).ceil() as usize).max(1);
        for k in usize::from(!from_start)..=steps {
            let tau = duration_s * k as f64 / steps as f64;
            let pose = integrate_unicycle(start, vel, tau);
            let (s, co) = pose.yaw_rad.sin_cos();
            let t = t0_s + tau;
            for (p, v) in movers {
                let q = p + v * t;
                let (dx, dy) = (q.x - pose.x_m, q.y - pose.y_m);
                let (qx, qy) = (co * dx + s * dy, -s * dx + co * dy);
                let gx = (f.min_x_m - qx).max(qx - f.max_x_m);
                let gy = (f.min_y_m - qy).max(qy - f.max_y_m);
                if gx <= 0.0 && gy <= 0.0 {
                    return Err(t);
                }
                clear_m = clear_m.min(gx.max(0.0).hypot(gy.max(0.0)));
            }
        }
        Ok(clear_m)
    }

    /// `true` when one control step of `action` (its `safety_horizon_s` sweep, no look-ahead
    /// beyond it) keeps the footprint grown by [`STEP_FALLBACK_MARGIN_M`] clear of every near
    /// point.
    #[must_use]
    pub fn is_step_clear(&self, action: Action, robot: &RobotModel) -> bool {
        let start = Pose2::new(0.0, 0.0, 0.0);
        self.sweep_clear(
            robot,
            &start,
            action,
            self.config.safety_horizon_s,
            STEP_FALLBACK_MARGIN_M,
        )
    }

    /// `true` when the footprint grown by `m`, driven by `action` from `start` for `horizon_s`,
    /// stays clear of every near point.
    fn sweep_clear(
        &self,
        robot: &RobotModel,
        start: &Pose2,
        action: Action,
        horizon_s: f64,
        m: f64,
    ) -> bool {
        sweep_clear_in(&self.grid, robot, start, action, horizon_s, m)
    }

    /// `true` when `action` keeps the footprint grown by `m` (m) clear of every near point of the
    /// last observed scan for its look-ahead. A turn must also stay clear for `escape_turn_s`
    /// more; `Forward` must leave one turn that can sweep `escape_turn_s` without contact from
    /// where it ends (no policy action reverses, so it must not drive into a pocket).
    #[must_use]
    pub fn is_safe(&self, action: Action, robot: &RobotModel, m: f64) -> bool {
        self.is_safe_at(&Pose2::new(0.0, 0.0, 0.0), action, robot, m)
    }

    /// [`FootprintGuard::is_safe`] for the robot at `start` (the decision's frame) instead of
    /// where it is.
    fn is_safe_at(&self, start: &Pose2, action: Action, robot: &RobotModel, m: f64) -> bool {
        let c = &self.config;
        if action == Action::Stop {
            return self.sweep_clear(robot, start, action, 0.0, m);
        }
        if action != Action::Forward {
            // A turn must also be continuable: the same arc for `escape_turn_s` more.
            return self.sweep_clear(robot, start, action, c.safety_horizon_s, m)
                && self.sweep_clear(
                    robot,
                    start,
                    action,
                    c.safety_horizon_s + c.escape_turn_s,
                    0.0,
                );
        }
        if !self.sweep_clear(robot, start, action, c.forward_horizon_s, m) {
            return false;
        }
        let vel = BodyVelocity::from_wheels(robot, action.wheel_speeds());
        let end = integrate_unicycle(start, vel, c.safety_horizon_s);
        [Action::TurnLeft, Action::TurnRight]
            .into_iter()
            .any(|turn| self.sweep_clear(robot, &end, turn, c.escape_turn_s, 0.0))
    }
}

/// The actions from the search's origin (node 0) to node `at` of `nodes`, then `last`.
fn plan_to(nodes: &[(Pose2, usize, Action)], mut at: usize, last: Action) -> Vec<Action> {
    let mut plan = vec![last];
    while at != 0 {
        let Some(&(_, parent, action)) = nodes.get(at) else {
            break;
        };
        plan.push(action);
        at = parent;
    }
    plan.reverse();
    plan
}

/// `true` when `p` lies in the footprint `f` grown by `m` at `pose` (`sin_cos` of its yaw).
fn in_grown_footprint(
    f: &Footprint,
    m: f64,
    pose: &Pose2,
    (s, co): (f64, f64),
    p: &Point2<f64>,
) -> bool {
    let (dx, dy) = (p.x - pose.x_m, p.y - pose.y_m);
    let (qx, qy) = (co * dx + s * dy, -s * dx + co * dy);
    qx >= f.min_x_m - m && qx <= f.max_x_m + m && qy >= f.min_y_m - m && qy <= f.max_y_m + m
}

/// `true` when the footprint grown by `m`, driven by `action` from `start` for `horizon_s`,
/// stays clear of every point of `grid`.
fn sweep_clear_in(
    grid: &PointGrid,
    robot: &RobotModel,
    start: &Pose2,
    action: Action,
    horizon_s: f64,
    m: f64,
) -> bool {
    let f = &robot.footprint;
    for pose in sweep_poses(robot, start, action, horizon_s) {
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
        let inside = |p: &Point2<f64>| in_grown_footprint(f, m, &pose, (s, co), p);
        if grid.any_in(
            (x_lo - GRID_SLACK_M, x_hi + GRID_SLACK_M),
            (y_lo - GRID_SLACK_M, y_hi + GRID_SLACK_M),
            inside,
        ) {
            return false;
        }
    }
    true
}

/// How good an evasive sequence is: predicted contact with a mover at a time (s), or the
/// least predicted clearance (m) between the movers and the footprint over the horizon, capped
/// at [`EVADE_PLAN_CLEARANCE_M`]. Any clearance beats any contact, a later contact an earlier
/// one, a larger clearance a smaller one.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Evasion {
    Contact(f64),
    Clear(f64),
}

impl Evasion {
    fn beats(self, other: Self) -> bool {
        match (self, other) {
            (Self::Clear(a), Self::Clear(b)) | (Self::Contact(a), Self::Contact(b)) => a > b,
            (Self::Clear(_), Self::Contact(_)) => true,
            (Self::Contact(_), Self::Clear(_)) => false,
        }
    }
}

/// Where a sequence of the planned evasion has brought the robot: its pose (decision frame),
/// the time (s) and the least clearance from the movers so far (m).
#[derive(Debug, Clone, Copy)]
struct Roll {
    pose: Pose2,
    t_s: f64,
    clear_m: f64,
}

/// Keeps `(lead, e)` in `best` if `e` beats what `best` holds (the first found stays on a tie).
fn offer(best: &mut Option<(Action, Evasion)>, lead: Action, e: Evasion) {
    if best.is_none_or(|(_, b)| e.beats(b)) {
        *best = Some((lead, e));
    }
}

/// A policy whose every action passes a [`FootprintGuard`] first (see the module docs).
#[derive(Debug, Clone)]
pub struct Shielded<P> {
    inner: P,
    guard: FootprintGuard,
    name: String,
    overrides: u64,
    decisions: u64,
}

impl<P: Policy> Shielded<P> {
    /// `inner` behind a guard with the swept-footprint fields of `config` and the default
    /// [`ShieldConfig`]; named `"<inner>+shield"`.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`](crate::TaskError::InvalidConfig) for a bad `config`.
    pub fn new(inner: P, config: &VfhConfig) -> Result<Self> {
        Ok(Self::with_guard(inner, FootprintGuard::new(config)?))
    }

    /// `inner` behind `guard` (e.g. one [`with_shield`](FootprintGuard::with_shield) set);
    /// named `"<inner>+shield"`.
    #[must_use]
    pub fn with_guard(inner: P, mut guard: FootprintGuard) -> Self {
        let name = format!("{}+shield", inner.name());
        guard.reset();
        Self {
            inner,
            guard,
            name,
            overrides: 0,
            decisions: 0,
        }
    }

    /// The wrapped policy.
    #[must_use]
    pub const fn inner(&self) -> &P {
        &self.inner
    }

    /// The shield's guard: what it saw in the last observed scan (e.g. its
    /// [`movers`](FootprintGuard::movers)).
    #[must_use]
    pub const fn guard(&self) -> &FootprintGuard {
        &self.guard
    }

    /// Decisions since construction, and how many of them replaced the policy's first choice.
    #[must_use]
    pub const fn overrides(&self) -> (u64, u64) {
        (self.overrides, self.decisions)
    }
}

impl<P: Policy> Policy for Shielded<P> {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.inner.reset(seed);
        self.guard.reset();
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        let ranked = self.inner.rank(input)?;
        self.guard.observe(input);
        let (order, n) = fallback_order(ranked);
        let chosen = self
            .guard
            .first_safe(order.get(..n).unwrap_or(&order), input.robot);
        self.decisions += 1;
        self.overrides += u64::from(chosen != ranked[0]);
        Ok(chosen)
    }

    /// The guard's [`movers`](FootprintGuard::movers) (empty unless its shield evades).
    fn tracked_movers(&self) -> Option<&[Mover]> {
        Some(self.guard.movers())
    }
}

/// The order in which the shield tries actions, given the policy's `ranked` actions: the
/// policy's choice, then, unless that choice was `Stop`, its other *moving* actions in its
/// order. `Stop` is not a fallback (it stays [`FootprintGuard::first_safe`]'s answer when nothing
/// moving is safe): a stopped robot sees the same scan next step, its policy asks for the same
/// vetoed action, and the robot stays parked until the episode times out (docs/decisions.md has
/// the measurement).
fn fallback_order(ranked: [Action; Action::COUNT]) -> ([Action; Action::COUNT], usize) {
    if ranked[0] == Action::Stop {
        return (ranked, Action::COUNT);
    }
    let mut order = ranked;
    let mut n = 0;
    for a in ranked.into_iter().filter(|&a| a != Action::Stop) {
        if let Some(slot) = order.get_mut(n) {
            *slot = a;
            n += 1;
        }
    }
    (order, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::{EvaluationConfig, evaluate};
    use crate::info::StepInfo;
    use crate::metrics::EpisodeOutcome;
    use crate::policy::GreedyPolicy;
    use crate::preset::preset_config;
    use crate::test_support::{input, wall};
    use nalgebra::Isometry3;

    /// Always asks for `first`, then index order.
    struct Fixed(Action);

    impl Policy for Fixed {
        fn name(&self) -> &str {
            "fixed"
        }
        fn reset(&mut self, _seed: u64) {}
        fn act(&mut self, _input: &PolicyInput<'_>) -> Result<Action> {
            Ok(self.0)
        }
    }

    /// A guard with the shield's parked-robot escape of sessions 15–31 (and Tradition's): the
    /// plan replanned at every decision, never backing away. What the step-fallback tests pin.
    fn replanning(config: &VfhConfig) -> FootprintGuard {
        let shield = ShieldConfig {
            escape_reverse: false,
            escape_follow: false,
            ..ShieldConfig::default()
        };
        FootprintGuard::new(config)
            .unwrap()
            .with_shield(shield)
            .unwrap()
    }

    #[test]
    fn a_safe_choice_passes_and_an_unsafe_one_is_replaced_by_the_next_safe_preference() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let mut info = StepInfo::empty();
        info.goal = Point2::new(2.0, 0.0);
        let mut shield =
            Shielded::with_guard(Fixed(Action::Forward), replanning(&VfhConfig::default()));
        assert_eq!(shield.name(), "fixed+shield");
        assert_eq!(
            shield.act(&input(&info, &[], &mount, &robot)).unwrap(),
            Action::Forward
        );
        assert_eq!(shield.overrides(), (0, 1));
        // A wall 0.1 m ahead: forward hits it, and so do the turns' look-aheads (a pivot swings
        // the front corners forward): nothing passes the check, and the step fallback takes
        // the first turn whose next step alone stays clear.
        let near = wall(0.1, &mount);
        let mut guard = replanning(&VfhConfig::default());
        guard.observe(&input(&info, &near, &mount, &robot));
        for a in [Action::Forward, Action::TurnLeft, Action::TurnRight] {
            assert!(!guard.is_safe(a, &robot, 0.0), "{a:?}");
        }
        assert!(guard.is_step_clear(Action::TurnLeft, &robot));
        // (after `step_fallback_wait_steps` parked decisions)
        let wait = VfhConfig::default().step_fallback_wait_steps;
        for _ in 0..wait {
            assert_eq!(
                shield.act(&input(&info, &near, &mount, &robot)).unwrap(),
                Action::Stop
            );
        }
        assert_eq!(
            shield.act(&input(&info, &near, &mount, &robot)).unwrap(),
            Action::TurnLeft
        );
        // The default shield plans its way out of the pocket and follows the plan: here it backs
        // away from the wall, since no plan of the four leaves within its few steps.
        let mut default = Shielded::new(Fixed(Action::Forward), &VfhConfig::default()).unwrap();
        // (The test's scan does not move with the robot; the plan is four steps back.)
        let taken: Vec<Action> = (0..wait + 4)
            .map(|_| default.act(&input(&info, &near, &mount, &robot)).unwrap())
            .collect();
        let mut expected = vec![Action::Stop; wait as usize];
        expected.extend([Action::Reverse; 4]);
        assert_eq!(taken, expected);
        // A thin post 0.2 m ahead: forward would reach it within the look-ahead, a turn
        // (the next preference) clears it.
        let t = mount.translation.vector;
        let post: Vec<Point3<f32>> = (-3..=3)
            .flat_map(|i| {
                [0.1_f32, 0.2]
                    .map(|z| Point3::new(0.2 - t.x as f32, i as f32 * 0.01, z - t.z as f32))
            })
            .collect();
        guard.observe(&input(&info, &post, &mount, &robot));
        assert!(!guard.is_safe(Action::Forward, &robot, 0.03));
        assert!(guard.is_safe(Action::TurnLeft, &robot, 0.03));
        assert_eq!(
            shield.act(&input(&info, &post, &mount, &robot)).unwrap(),
            Action::TurnLeft
        );
        assert_eq!(
            shield.overrides(),
            (2 + u64::from(wait), 3 + u64::from(wait))
        );
        // Points above the band (a table top at 0.8 m) do not block.
        let high: Vec<_> = near
            .iter()
            .map(|p| Point3::new(p.x, p.y, p.z + 0.7))
            .collect();
        guard.observe(&input(&info, &high, &mount, &robot));
        assert!(guard.is_safe(Action::Forward, &robot, 0.03));
    }

    #[test]
    fn safe_action_keeps_a_safe_wish_and_otherwise_turns_toward_the_goal_first() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let mut info = StepInfo::empty();
        let mut guard = FootprintGuard::new(&VfhConfig::default()).unwrap();
        let t = mount.translation.vector;
        let post: Vec<Point3<f32>> = (-3..=3)
            .map(|i| Point3::new(0.2 - t.x as f32, i as f32 * 0.01, 0.15 - t.z as f32))
            .collect();
        info.goal = Point2::new(1.0, -1.0);
        assert_eq!(
            guard.safe_action(&input(&info, &[], &mount, &robot), Action::Forward),
            Action::Forward
        );
        assert_eq!(
            guard.safe_action(&input(&info, &post, &mount, &robot), Action::Forward),
            Action::TurnRight
        );
        info.goal = Point2::new(1.0, 1.0);
        assert_eq!(
            guard.safe_action(&input(&info, &post, &mount, &robot), Action::Forward),
            Action::TurnLeft
        );
        assert_eq!(
            guard.safe_action(&input(&info, &post, &mount, &robot), Action::Stop),
            Action::Stop
        );
    }

    #[test]
    fn passes_flags_what_the_shield_would_replace_and_replaces_nothing() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let info = StepInfo::empty();
        let mut guard = FootprintGuard::new(&VfhConfig::default()).unwrap();
        let t = mount.translation.vector;
        let post: Vec<Point3<f32>> = (-3..=3)
            .map(|i| Point3::new(0.2 - t.x as f32, i as f32 * 0.01, 0.15 - t.z as f32))
            .collect();
        assert!(guard.passes(&input(&info, &[], &mount, &robot), Action::Forward));
        // A post 0.2 m ahead: driving on would be replaced, turning or stopping would not.
        let near = input(&info, &post, &mount, &robot);
        assert!(!guard.passes(&near, Action::Forward));
        for a in [Action::Stop, Action::TurnLeft, Action::TurnRight] {
            assert!(guard.passes(&near, a), "{a:?}");
        }
        assert_eq!(guard.safe_action(&near, Action::TurnLeft), Action::TurnLeft);
        // A ring of points touching the footprint: nothing passes at any margin, so nothing
        // is flagged (the scan offers nothing better).
        let ring: Vec<Point3<f32>> = (0..720)
            .map(|i| {
                let a = f64::from(i) * std::f64::consts::TAU / 720.0;
                let r = 0.09;
                Point3::new(
                    (r * a.cos() - t.x) as f32,
                    (r * a.sin()) as f32,
                    (0.15 - t.z) as f32,
                )
            })
            .collect();
        let boxed = input(&info, &ring, &mount, &robot);
        guard.observe(&near);
        assert!(guard.is_safe(Action::Stop, &robot, 0.0));
        guard.observe(&boxed);
        for a in Action::ALL {
            assert!(!guard.is_safe(a, &robot, 0.0), "{a:?}");
            assert!(guard.passes(&boxed, a), "{a:?}");
        }
    }

    #[test]
    fn the_fallback_margin_prefers_an_action_that_keeps_a_few_millimetres() {
        use Action::{Forward, Stop, TurnLeft};
        // Forward clears the scan only with no margin, TurnLeft with up to 5 mm, nothing with
        // the full 3 cm.
        let safe = |a: Action, m: f64| match a {
            Forward => m <= 0.0,
            TurnLeft => m <= 0.005,
            _ => false,
        };
        assert_eq!(
            first_passing(&[Forward, TurnLeft], &[0.03, 0.0], safe),
            Some(Forward)
        );
        assert_eq!(
            first_passing(&[Forward, TurnLeft], &[0.03, 0.005, 0.0], safe),
            Some(TurnLeft)
        );
        assert_eq!(
            first_passing(&[Forward], &[0.03, 0.005, 0.0], safe),
            Some(Forward)
        );
        assert_eq!(first_passing(&[Stop], &[0.03, 0.005, 0.0], safe), None);
        assert_eq!(first_passing(&[TurnLeft], &[0.03], safe), None);
    }

    #[test]
    fn stop_is_never_a_fallback_for_a_moving_choice() {
        use Action::{Forward, Stop, TurnLeft, TurnRight};
        let fallback_order = |ranked| {
            let (order, n) = super::fallback_order(ranked);
            order[..n].to_vec()
        };
        assert_eq!(
            fallback_order([Forward, Stop, TurnLeft, TurnRight]),
            [Forward, TurnLeft, TurnRight]
        );
        assert_eq!(
            fallback_order([TurnRight, TurnLeft, Forward, Stop]),
            [TurnRight, TurnLeft, Forward]
        );
        assert_eq!(
            fallback_order([Stop, Forward, TurnLeft, TurnRight]),
            [Stop, Forward, TurnLeft, TurnRight]
        );
    }

    #[test]
    fn boxed_in_the_shield_stops() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let info = StepInfo::empty();
        // A ring of points 5 mm outside the footprint's corners' circle: every motion's
        // look-ahead hits (a turn's first step does not: without the step fallback).
        let r = robot.footprint.circumscribed_radius_m() as f32 + 0.005;
        let t = mount.translation.vector;
        let ring: Vec<Point3<f32>> = (0..720)
            .map(|k| {
                let a = k as f32 * std::f32::consts::TAU / 720.0;
                Point3::new(
                    r * a.cos() - t.x as f32,
                    r * a.sin() - t.y as f32,
                    0.2 - t.z as f32,
                )
            })
            .collect();
        let before = VfhConfig {
            step_fallback: false,
            ..VfhConfig::default()
        };
        let mut shield = Shielded::new(Fixed(Action::TurnRight), &before).unwrap();
        let chosen = shield.act(&input(&info, &ring, &mount, &robot)).unwrap();
        assert_eq!(chosen, Action::Stop);
        // Points all around the footprint, 3 mm out: no motion's next step is clear either.
        let f = robot.footprint;
        let (m, k) = (0.003, 40);
        let lerp = |a: f64, b: f64, i: usize| a + (b - a) * i as f64 / k as f64;
        let tight: Vec<Point3<f32>> = (0..=k)
            .flat_map(|i| {
                let (x, y) = (
                    lerp(f.min_x_m - m, f.max_x_m + m, i),
                    lerp(f.min_y_m - m, f.max_y_m + m, i),
                );
                [
                    (x, f.min_y_m - m),
                    (x, f.max_y_m + m),
                    (f.min_x_m - m, y),
                    (f.max_x_m + m, y),
                ]
            })
            .map(|(x, y)| Point3::new((x - t.x) as f32, (y - t.y) as f32, (0.2 - t.z) as f32))
            .collect();
        let mut shield = Shielded::new(Fixed(Action::TurnRight), &VfhConfig::default()).unwrap();
        let chosen = shield.act(&input(&info, &tight, &mount, &robot)).unwrap();
        assert_eq!(chosen, Action::Stop);
    }

    #[test]
    fn a_trapped_robot_takes_a_turn_whose_next_step_is_clear_instead_of_stopping() {
        use Action::{Forward, Stop, TurnLeft, TurnRight};
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let info = StepInfo::empty();
        let f = robot.footprint;
        let start = Pose2::new(0.0, 0.0, 0.0);
        // A point just inside the footprint's corner `(cx, cy)` at the end of `t` s of `action`.
        let corner_at = |action: Action, t: f64, cx: f64, cy: f64| {
            let p = sweep_poses(&robot, &start, action, t).last().unwrap();
            let (s, c) = p.yaw_rad.sin_cos();
            let (cx, cy) = (cx - 0.002 * cx.signum(), cy - 0.002 * cy.signum());
            let (x, y) = (p.x_m + c * cx - s * cy, p.y_m + s * cx + c * cy);
            let t = mount.translation.vector;
            Point3::new((x - t.x) as f32, (y - t.y) as f32, (0.2 - t.z) as f32)
        };
        let scan = [
            // reached by the left turn's leading corner after 1.5 s (beyond its first step),
            corner_at(TurnLeft, 1.5, f.max_x_m, f.min_y_m),
            // by the right turn's within its first step, and by Forward's beyond its first.
            corner_at(TurnRight, 0.2, f.max_x_m, f.max_y_m),
            corner_at(Forward, 0.7, f.max_x_m, 0.0),
        ];
        let observed = |config: &VfhConfig, scan: &[Point3<f32>]| {
            let mut guard = replanning(config);
            guard.observe(&input(&info, scan, &mount, &robot));
            guard
        };
        let mut guard = observed(&VfhConfig::default(), &scan);
        for a in [Forward, TurnLeft, TurnRight] {
            assert!(
                !guard.is_safe(a, &robot, 0.0),
                "{a:?} passes the full check"
            );
        }
        assert!(guard.is_step_clear(TurnLeft, &robot));
        assert!(!guard.is_step_clear(TurnRight, &robot));
        // Parked for `step_fallback_wait_steps` decisions first (a mover may clear the way).
        let wait = VfhConfig::default().step_fallback_wait_steps;
        assert!(wait > 0);
        for _ in 0..wait {
            assert_eq!(
                guard.first_safe(&[TurnRight, Forward, TurnLeft], &robot),
                Stop
            );
        }
        assert_eq!(
            guard.first_safe(&[TurnRight, Forward, TurnLeft], &robot),
            TurnLeft
        );
        // A decision with a safe action ends the wait; the next trap waits again.
        let mut free = observed(&VfhConfig::default(), &[]);
        let _ = free.first_safe(&[TurnRight], &robot);
        assert_eq!(free.first_safe(&[TurnRight], &robot), TurnRight);
        let no_wait = VfhConfig {
            step_fallback_wait_steps: 0,
            ..VfhConfig::default()
        };
        // Without the right turn's blocker every next step is clear, and the first turn of the
        // ranking is taken; the fallback never drives forward.
        let open = [scan[0], scan[2]];
        let mut guard = observed(&no_wait, &open);
        for a in [Forward, TurnLeft, TurnRight] {
            assert!(
                !guard.is_safe(a, &robot, 0.0),
                "{a:?} passes the full check"
            );
            assert!(
                guard.is_step_clear(a, &robot),
                "{a:?}'s next step is blocked"
            );
        }
        assert_eq!(
            guard.first_safe(&[Forward, TurnRight, TurnLeft], &robot),
            TurnRight
        );
        // Without the fallback, as before session 5: parked.
        let before = VfhConfig {
            step_fallback: false,
            ..VfhConfig::default()
        };
        assert_eq!(
            observed(&before, &scan).first_safe(&[TurnRight, Forward, TurnLeft], &robot),
            Stop
        );
    }

    /// The base-frame point (x, y) at height z, as a point of the LiDAR on `mount`.
    fn lidar_point(mount: &Isometry3<f64>, x: f64, y: f64, z: f32) -> Point3<f32> {
        let t = mount.translation.vector;
        Point3::new((x - t.x) as f32, (y - t.y) as f32, z - t.z as f32)
    }

    /// `world` (base-frame points of the decision at the origin, as LiDAR points of
    /// `mount`) seen from `pose`.
    fn seen_from(world: &[Point3<f32>], pose: &Pose2, mount: &Isometry3<f64>) -> Vec<Point3<f32>> {
        let t = mount.translation.vector;
        let (s, c) = pose.yaw_rad.sin_cos();
        world
            .iter()
            .map(|p| {
                let (wx, wy) = (
                    f64::from(p.x) + t.x - pose.x_m,
                    f64::from(p.y) + t.y - pose.y_m,
                );
                let (bx, by) = (c * wx + s * wy, -s * wx + c * wy);
                Point3::new((bx - t.x) as f32, (by - t.y) as f32, p.z)
            })
            .collect()
    }

    /// A robot parked in a corner: a wall 9 cm ahead across its right half and beyond, another
    /// 5 cm to its right. Nothing passes the full check, and the caller prefers the right
    /// turn, which the step fallback takes; the planned escape finds the way out to the left.
    #[test]
    fn a_parked_robot_follows_a_planned_escape_out_of_a_corner() {
        use Action::{Forward, TurnLeft, TurnRight};
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let info = StepInfo::empty();
        let f = robot.footprint;
        let at = |x, y, z| lidar_point(&mount, x, y, z);
        let mut world = Vec::new();
        for i in 0..=110 {
            let y = -0.6 + f64::from(i) * 0.005;
            world.extend([0.1_f32, 0.2].map(|z| at(f.max_x_m + 0.09, y, z)));
        }
        for i in 0..=240 {
            let x = -0.6 + f64::from(i) * 0.005;
            world.extend([0.1_f32, 0.2].map(|z| at(x, f.min_y_m - 0.05, z)));
        }
        let prefer_right = [Forward, TurnRight, TurnLeft];
        let no_wait = VfhConfig {
            step_fallback_wait_steps: 0,
            ..VfhConfig::default()
        };
        let observed = |config: &VfhConfig, pose: &Pose2| {
            let mut guard = replanning(config);
            guard.observe(&input(
                &info,
                &seen_from(&world, pose, &mount),
                &mount,
                &robot,
            ));
            guard
        };
        let origin = Pose2::new(0.0, 0.0, 0.0);
        let guard = observed(&no_wait, &origin);
        for a in MOVING {
            assert!(
                !guard.is_safe(a, &robot, 0.0),
                "{a:?} passes the full check"
            );
        }
        assert_eq!(guard.plan_escape(&prefer_right, &robot), Some(TurnLeft));
        // Without the search, the step fallback takes the preferred turn, toward the wall.
        let without = VfhConfig {
            escape_plan_steps: 0,
            ..no_wait.clone()
        };
        assert_eq!(
            observed(&without, &origin).first_safe(&prefer_right, &robot),
            TurnRight
        );
        // Following the shield's answers (a new scan every step) leaves the corner within the
        // plan's few steps: some action passes the full check again.
        let mut pose = origin;
        let mut left = false;
        for _ in 0..no_wait.escape_plan_steps {
            let mut guard = observed(&no_wait, &pose);
            if MOVING.iter().any(|&a| guard.is_safe(a, &robot, 0.0)) {
                left = true;
                break;
            }
            let a = guard.first_safe(&prefer_right, &robot);
            assert!(guard.is_step_clear(a, &robot), "{a:?}");
            let vel = BodyVelocity::from_wheels(&robot, a.wheel_speeds());
            pose = integrate_unicycle(&pose, vel, no_wait.safety_horizon_s);
        }
        assert!(left, "still parked at {pose:?}");
        // A closed pocket has no plan, and the search is bounded.
        let mut closed = world.clone();
        for i in 0..=240 {
            let v = -0.6 + f64::from(i) * 0.005;
            closed.extend([0.1_f32, 0.2].map(|z| at(f.max_x_m + 0.03, v, z)));
            closed.extend([0.1_f32, 0.2].map(|z| at(v, f.max_y_m + 0.02, z)));
            closed.extend([0.1_f32, 0.2].map(|z| at(f.min_x_m - 0.02, v, z)));
        }
        let mut guard = FootprintGuard::new(&no_wait).unwrap();
        guard.observe(&input(&info, &closed, &mount, &robot));
        assert_eq!(guard.plan_escape(&prefer_right, &robot), None);
    }

    /// A robot wedged in a pocket as deep as it is long: a wall 1 cm ahead and walls 1.5 cm
    /// from each side along its whole length. Every turn sweeps a rear corner into a side wall
    /// and going forward hits the front, so the four actions have no escape; backing away
    /// does, and the shield takes it only with `escape_reverse`. The side walls start
    /// `side_from` x 5 mm ahead of the robot's rear.
    fn wedged_world(robot: &RobotModel, side_from: i32) -> Vec<Point3<f32>> {
        let mount = robot.lidar_mount;
        let f = robot.footprint;
        let at = |x, y, z| lidar_point(&mount, x, y, z);
        let mut world = Vec::new();
        for i in 0..=60 {
            let y = f.min_y_m - 0.02 + f64::from(i) * 0.005;
            world.extend([0.1_f32, 0.2].map(|z| at(f.max_x_m + 0.01, y, z)));
        }
        for i in side_from..=30 {
            let x = f.min_x_m + f64::from(i) * 0.005;
            for y in [f.min_y_m - 0.015, f.max_y_m + 0.015] {
                world.extend([0.1_f32, 0.2].map(|z| at(x, y, z)));
            }
        }
        world
    }

    /// A guard without the parked wait, with `shield`, that has observed `world` from `pose`.
    fn wedged_guard(world: &[Point3<f32>], pose: &Pose2, shield: ShieldConfig) -> FootprintGuard {
        let robot = RobotModel::burger().unwrap();
        let no_wait = VfhConfig {
            step_fallback_wait_steps: 0,
            ..VfhConfig::default()
        };
        let mut guard = FootprintGuard::new(&no_wait)
            .unwrap()
            .with_shield(shield)
            .unwrap();
        let mount = robot.lidar_mount;
        guard.observe(&input(
            &StepInfo::empty(),
            &seen_from(world, pose, &mount),
            &mount,
            &robot,
        ));
        guard
    }

    #[test]
    fn a_wedged_robot_backs_out_only_with_escape_reverse() {
        use Action::{Forward, Reverse, Stop, TurnLeft, TurnRight};
        let robot = RobotModel::burger().unwrap();
        let world = wedged_world(&robot, 0);
        let origin = Pose2::new(0.0, 0.0, 0.0);
        let guard = |escape_reverse: bool| {
            let shield = ShieldConfig {
                escape_reverse,
                ..ShieldConfig::default()
            };
            wedged_guard(&world, &origin, shield)
        };
        let policy = [Forward, TurnLeft, TurnRight];
        let mut without = guard(false);
        for a in MOVING {
            assert!(!without.is_step_clear(a, &robot), "{a:?} is clear");
        }
        assert!(without.is_step_clear(Reverse, &robot));
        assert_eq!(without.plan_escape(&policy, &robot), None);
        assert_eq!(without.first_safe(&policy, &robot), Stop);
        let mut with = guard(true);
        assert_eq!(with.plan_escape(&policy, &robot), Some(Reverse));
        assert_eq!(with.first_safe(&policy, &robot), Reverse);
    }

    /// The wedge with side walls that start 2 cm ahead of the robot's rear: one step back, a
    /// turn passes the full check, the replanning shield hands control back, and the turn
    /// pivots the robot back into the wedge; with `escape_follow` the shield backs out of the
    /// pocket first, one re-checked step at a time, and only then obeys the policy.
    #[test]
    fn escape_follow_backs_a_wedged_robot_out_of_the_pocket_before_obeying() {
        use Action::{Forward, Reverse, TurnLeft, TurnRight};
        let robot = RobotModel::burger().unwrap();
        let world = wedged_world(&robot, 4);
        let policy = [TurnLeft, Forward, TurnRight];
        let period_s = VfhConfig::default().safety_horizon_s;
        // The guard is kept across decisions (it holds the plan); each step brings a new scan.
        let drive = |escape_follow: bool| {
            let shield = ShieldConfig {
                escape_reverse: true,
                escape_follow,
                ..ShieldConfig::default()
            };
            let mut pose = Pose2::new(0.0, 0.0, 0.0);
            let mut guard = wedged_guard(&world, &pose, shield);
            let mut taken = Vec::new();
            for _ in 0..6 {
                let mount = robot.lidar_mount;
                guard.observe(&input(
                    &StepInfo::empty(),
                    &seen_from(&world, &pose, &mount),
                    &mount,
                    &robot,
                ));
                let a = guard.first_safe(&policy, &robot);
                assert!(guard.is_step_clear(a, &robot), "{a:?} at {pose:?}");
                let vel = BodyVelocity::from_wheels(&robot, a.wheel_speeds());
                pose = integrate_unicycle(&pose, vel, period_s);
                taken.push(a);
            }
            (taken, pose)
        };
        let (replanned, _) = drive(false);
        assert_eq!(replanned.get(..3), Some(&[Reverse, TurnLeft, Reverse][..]));
        let (followed, pose) = drive(true);
        assert_eq!(
            followed,
            [Reverse, Reverse, Reverse, Reverse, TurnLeft, TurnLeft]
        );
        assert!(
            pose.position().coords.norm() >= ESCAPE_PLAN_DISTANCE_M,
            "{pose:?}"
        );
    }

    #[test]
    fn the_shield_turns_collisions_of_a_policy_without_avoidance_into_other_outcomes() {
        // GreedyPolicy never avoids obstacles; behind the shield it keeps its goal-seeking but
        // should collide far less on the paper's training scene.
        let mut config = preset_config("sr-4x4-20").unwrap();
        config.lidar.columns = 360;
        let run = EvaluationConfig {
            seeds: 1,
            episodes_per_seed: 16,
            first_seed_index: 7,
            parallel: false,
            audit_collisions: false,
            audit_perception: false,
        };
        let collisions = |shielded: bool| {
            let vfh = config.vfh.clone();
            let eval = evaluate(
                &config,
                move || -> Result<Box<dyn Policy + Send>> {
                    Ok(if shielded {
                        Box::new(Shielded::new(GreedyPolicy::default(), &vfh)?)
                    } else {
                        Box::new(GreedyPolicy::default())
                    })
                },
                &run,
                &|_| {},
            )
            .unwrap();
            eval.episodes
                .iter()
                .filter(|e| e.outcome == EpisodeOutcome::Collision)
                .count()
        };
        let (bare, shielded) = (collisions(false), collisions(true));
        assert!(bare >= 6, "greedy alone collides often: {bare} of 16");
        assert!(
            shielded * 4 <= bare,
            "shielded {shielded} vs bare {bare} collisions of 16"
        );
    }

    /// The swept-footprint check before the grid: every pose against every near point (the
    /// poses are the same; the grid is what is under test).
    fn reference_sweep_clear(
        points: &[Point2<f64>],
        robot: &RobotModel,
        start: &Pose2,
        action: Action,
        horizon_s: f64,
        m: f64,
    ) -> bool {
        let f = &robot.footprint;
        sweep_poses(robot, start, action, horizon_s).all(|pose| {
            let sin_cos = pose.yaw_rad.sin_cos();
            !points
                .iter()
                .any(|p| in_grown_footprint(f, m, &pose, sin_cos, p))
        })
    }

    #[test]
    fn grid_sweep_answers_like_the_brute_force_sweep() {
        use rand::{Rng, SeedableRng};
        let robot = RobotModel::burger().unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mut guard = FootprintGuard::new(&VfhConfig::default()).unwrap();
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
            guard.observe_near_points(&points, reach);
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
                    let fast = guard.sweep_clear(&robot, &start, action, horizon, m);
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
}
