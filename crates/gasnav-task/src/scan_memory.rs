//! What the safety shield remembers between scans: obstacles that moved since the previous
//! scan, extrapolated, and low obstacles that dropped below the LiDAR's lowest beam.
//!
//! **Motion.** A still scan cannot warn of a box that drives into the robot: the shield's
//! swept-footprint check ([`FootprintGuard`](crate::FootprintGuard)) would pass an action whose
//! footprint the box will cross during the next control period. [`ScanMemory`] keeps the
//! previous scan's band points in the map frame (the robot pose of [`StepInfo`] undoes the
//! robot's own motion) and, for each current point at or above the LiDAR's height, looks up its
//! nearest previous point (lower points are not candidates: a beam pointing down sweeps across
//! the top of a low box as the robot drives, which looks like motion; one pointing up only meets
//! vertical faces):
//!
//! - within `still_tolerance_m`: the point is still;
//! - farther, but within `max_speed_m_s` times the time between the scans: the point moved, with
//!   the velocity from that nearest previous point to it (for a face driving at the robot this is
//!   the face's normal velocity, which is what can close the gap);
//! - farther still: the point was not seen before (it came out from behind something), and no
//!   motion is assumed.
//!
//! Each moved point adds predicted positions along its velocity up to `lookahead_s` ahead, every
//! [`PREDICTION_SPACING_M`].
//!
//! **Movers.** The shield's evasion in time ([`ShieldConfig::evade_horizon_s`]) extrapolates
//! fewer points, and much farther (up to 3 s), so it takes only the moved points that pass
//! five tests against the ways a still scene looks moved:
//!
//! - *clustered* ([`MOVER_CLUSTER_POINTS`]): a moving box shows many points with one velocity;
//! - *tracked* ([`MOVER_TRACK_GATE_M`]): its previous point moved in the scan before with a
//!   like velocity. A still face that the LiDAR samples at other spots as the robot drives past
//!   it looks moved by a fraction of its sample spacing that changes from scan to scan;
//! - *fast enough* ([`ShieldConfig::mover_min_speed_m_s`]): false motion barely clears the
//!   still tolerance;
//! - *fully looked up*: the previous scan kept every point within the largest step of it (a
//!   still point entering the memory's reach has its true previous point beyond it). The
//!   memory keeps points out to `max_speed_m_s` x `evade_horizon_s` beyond the check's reach
//!   ([`ShieldConfig::max_extrapolation_m`]), so a mover is tracked from as far as it could come
//!   from to strike within the horizon;
//! - *seen before* ([`OCCLUSION_MARGIN_M`]): the previous scan saw its spot rather than a
//!   nearer surface in front of it (a face the robot's motion uncovers looks moved along itself).
//!
//! **Blind spot.** The VLP-16's lowest beam (-15 deg) leaves the LiDAR 0.18 m above the floor,
//! so it passes over a 10 cm box closer than about 0.3 m: the box vanishes from the scan as the
//! robot drives up to it. The memory keeps the still band points of earlier scans while they
//! lie below the lowest beam seen from the current pose, for at most `blind_memory_s` of the
//! robot's moving time (a parked robot's memory does not age: the boxes around it do not leave
//! because it waits, and forgetting them is what let it drive into them). There the
//! LiDAR cannot see them, so no fresh scan can contradict them; a point the LiDAR could see again
//! is dropped (the current scan has it if it is still there), and so is one within
//! `MOVER_MARGIN_M` of a point that moved since the previous scan (a mover's low part, which would
//! otherwise stay where the mover was). Only points below the LiDAR can hide there, and those are
//! never motion candidates.
//!
//! **Objects.** With [`ShieldConfig::mover_extent_m`] and [`ShieldConfig::mover_fit_velocity`]
//! (the default since session 35) the movers that pass the five tests are grouped into objects,
//! each grown over the scan's points connected to it and given one velocity fitted to its whole
//! outline (`mover_objects.rs`).
//!
//! The guard treats predicted and remembered points as obstacle points. `ShieldConfig` also holds
//! the shield's second-pass margin (`fallback_margin_m`). Not part of the paper
//! (docs/decisions.md has the measurements).

use crate::error::{Result, TaskError};
use crate::info::StepInfo;
use crate::mover_objects::{ObjectScratch, ObjectSettings, objectify};
use crate::shield::PointGrid;
use gasnav_sim::Pose2;
use nalgebra::{Isometry2, Point2, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Distance between the predicted positions of one moved point, m (half a grid cell of the
/// swept-footprint check, and below its 3 cm margin).
pub const PREDICTION_SPACING_M: f64 = 0.02;

/// A remembered point counts as hidden only this far below the lowest beam, m (a point on the
/// beam's edge is still seen).
const HIDDEN_SLACK_M: f64 = 0.01;

/// Low points this close (m, on the floor plane) to a point that moved since the previous scan
/// are a mover's and are not remembered.
const MOVER_MARGIN_M: f64 = 0.05;

/// A moved point counts as a mover for the shield's evasion only with at least this many moved
/// points, itself included, within [`MOVER_CLUSTER_M`] of it and [`MOVER_CLUSTER_SPEED_M_S`]
/// of its velocity: a moving box shows many points with one velocity. This removes scattered
/// false motion only: a still face that the LiDAR resamples at other spots as the robot drives
/// past it can move coherently too, which the tracker ([`MOVER_TRACK_GATE_M`]) removes
/// (docs/decisions.md, sessions 20 and 22).
pub const MOVER_CLUSTER_POINTS: usize = 5;

/// Radius of a mover's cluster, m ([`MOVER_CLUSTER_POINTS`]).
pub const MOVER_CLUSTER_M: f64 = 0.1;

/// Largest velocity difference within a mover's cluster, m/s ([`MOVER_CLUSTER_POINTS`]).
pub const MOVER_CLUSTER_SPEED_M_S: f64 = 0.05;

/// A moved point counts as a mover for the shield's evasion only when its previous point lies
/// this close (m) to a point that moved in the scan before with a velocity within
/// [`MOVER_CLUSTER_SPEED_M_S`] of its own: a mover keeps its velocity from scan to scan, while
/// a still face resampled at other spots moves by a new fraction of its sample spacing each time
/// (docs/decisions.md, session 22).
pub const MOVER_TRACK_GATE_M: f64 = 0.05;

/// [`ShieldConfig::mover_min_speed_m_s`]'s default, m/s: since session 35, 0.045 (2.25 cm per
/// half-second scan, just above the 2 cm still tolerance), together with the mover objects
/// ([`SHIELD_MOVER_EXTENT_M`], [`ShieldConfig::mover_fit_velocity`]). From session 22 to 34 it
/// was 0.06, 1.5 times that tolerance per scan: the false movers left after the other tests
/// move barely beyond it (0.04–0.06 m/s), and the robot (0.165 m/s) outruns a slower box.
/// But it hid S_d's slowest movers (0.05–0.15 m/s): within 0.6 m of the robot, those under
/// 0.075 m/s were among the movers at 58 % of the decisions, the others at 93–94 % (94 % at
/// 0.045). Alone, 0.045 lifted Raw Data's shielded S_d on held-out episodes but not ours
/// (session 34); with the objects it lifts both (docs/decisions.md, session 35). It doubles
/// the still rows' false movers (S_c: decisions with one 6 → 12 %), which change almost no
/// outcome there.
pub const MOVER_MIN_SPEED_M_S: f64 = 0.045;

/// [`ShieldConfig::mover_extent_m`]'s default since session 35, m: a 0.2 m box's diagonal
/// (0.28 m) from its far corner's nearest mover is rarely needed, and 0.35 m changed no dev
/// episode (docs/decisions.md).
pub const SHIELD_MOVER_EXTENT_M: f64 = 0.25;

/// Bearing bins of the previous scan's depth profile ([`OCCLUSION_MARGIN_M`]): 1 deg each.
const OCCLUSION_BINS: usize = 360;

/// A tracked mover counts for the shield's evasion only when the previous scan saw its spot:
/// when no point of the previous scan within a bearing bin of it (seen from the LiDAR's
/// previous position) lay nearer than it by more than this, m. A box that drives enters space
/// the previous scan saw through or to; the points of a face that the robot's motion uncovers
/// from behind a nearer obstacle are new, and their nearest previous points make them look moved
/// along the face, as steadily as the robot drives.
pub const OCCLUSION_MARGIN_M: f64 = 0.05;

/// Most points the blind-spot memory holds (the newest are kept).
const MAX_REMEMBERED: usize = 8192;

/// A tracked mover: a point of a moving obstacle and its velocity (m and m/s; the frame is the
/// caller's: `base_footprint` of the scan it was seen in, or `map`).
pub type Mover = (Point2<f64>, Vector2<f64>);

/// What the safety shield adds to Tradition's swept-footprint check: what it remembers between
/// scans (see the module docs) and its second-pass margin. [`ShieldConfig::STILL_SCAN`] turns
/// all of it off: the check then sees the current scan only and falls back to no margin, as the
/// Tradition baseline's does.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShieldConfig {
    /// How far ahead moved points are extrapolated, s (0 = no motion prediction).
    pub lookahead_s: f64,
    /// A point with a previous point this close (map frame) is still, m. Must exceed the
    /// LiDAR's range noise and half its sample spacing on surfaces near the robot.
    pub still_tolerance_m: f64,
    /// Fastest obstacle motion assumed, m/s: a point whose nearest previous point is farther
    /// than this times the time between the scans is newly seen, not moving.
    pub max_speed_m_s: f64,
    /// How long a still point that dropped below the lowest beam is remembered, s of the
    /// robot's moving time: steps in which its pose did not change do not count (0 = no
    /// blind-spot memory).
    pub blind_memory_s: f64,
    /// Margin of the check's second pass, m: when no candidate is safe with the full
    /// `safety_margin_m`, the first that is safe with this one is taken (a robot parked next to
    /// a box must still be able to turn away). Above 0 because the scan samples a surface every
    /// few millimetres, and a footprint that passes within a millimetre of the samples can touch
    /// the surface between them.
    pub fallback_margin_m: f64,
    /// How far ahead the shield checks the moved points' predicted paths against the robot's
    /// footprint in time, s (0 = no evasion; needs motion prediction). When the action the
    /// check picks, `Stop` included, would be struck by a moved point within this time, the
    /// shield takes the action struck latest among those whose next control step is clear of
    /// the still points ([`FootprintGuard::first_safe`](crate::FootprintGuard::first_safe)): a
    /// mover does not yield, so a robot parked in its way is hit. The movers are the moved
    /// points that are clustered, tracked, fast enough, fully looked up and seen before (see
    /// the module docs); the memory keeps points out to `max_speed_m_s` times this beyond the
    /// check's reach. [`SHIELD_EVADE_HORIZON_S`] in the default (0 until session 22;
    /// docs/decisions.md).
    pub evade_horizon_s: f64,
    /// The evasion may also back away ([`Action::Reverse`](gasnav_sim::Action::Reverse), not one
    /// of the paper's actions): it is tried after the four, so it is taken only when a mover
    /// strikes it later than every one of them. On in the default since session 23, where
    /// behind the shield it lifts S_d by 7.6–8.8 points on the test seeds and changes one of
    /// 8,000 static episodes (docs/decisions.md).
    pub evade_reverse: bool,
    /// A parked robot's planned escape may also back away
    /// ([`Action::Reverse`](gasnav_sim::Action::Reverse), not one of the paper's actions): the
    /// search of [`FootprintGuard::first_safe`](crate::FootprintGuard::first_safe) tries it
    /// after the policy's moving actions, so a plan takes it only where no plan as short uses
    /// them (with `escape_follow`, only where they have no plan at all), e.g. for a robot
    /// wedged between boxes, where every turn sweeps a corner of its
    /// footprint into one (S_c's and S_m's shielded timeouts, session 31). On in the default
    /// since session 32, together with `escape_follow`; never in Tradition's check. Alone
    /// (session 31) it lowers both learnt methods' successes, since the policy drives back
    /// into the wedge after one step (docs/decisions.md).
    pub escape_reverse: bool,
    /// A parked robot follows its planned escape to the plan's end instead of replanning at
    /// every decision and handing control back after one step: the search of
    /// [`FootprintGuard::first_safe`](crate::FootprintGuard::first_safe) then asks for a plan
    /// that leaves the pocket ([`ESCAPE_PLAN_DISTANCE_M`](crate::ESCAPE_PLAN_DISTANCE_M) from
    /// the parked pose) before one that ends where the full check passes, over the policy's
    /// moving actions first and, with `escape_reverse`, backing away only where they have
    /// none. Each step of the plan is re-checked on the new scan, and a step that fails it
    /// replans. On in the default since session 32, where with `escape_reverse` it lifts both
    /// learnt methods' shielded successes on held-out episodes (docs/decisions.md); never in
    /// Tradition's check.
    pub escape_follow: bool,
    /// How many control steps ahead the evasion plans, count (0 = the evasion of sessions
    /// 22–32: one action held for the whole horizon; [`SHIELD_EVADE_PLAN_STEPS`] in the
    /// default since session 33). With it, an action a mover is predicted
    /// to strike is replaced by the first action of the sequence of this many steps (one
    /// action held, then another, then parked to the horizon; each step clear of the still
    /// points) that keeps farthest from the movers' predicted paths: a robot whose every held
    /// action is struck parks in the mover's way, where driving a little and parking again
    /// would often clear it ([`FootprintGuard::evade`](crate::FootprintGuard::evade)).
    /// Replanned at every decision.
    pub evade_plan_steps: u32,
    /// Slowest a moved point counts as a mover for the evasion, m/s (the *fast enough* test of
    /// the module docs): below it a point's motion may be the LiDAR resampling a still face,
    /// and a slow mover's face is not evaded. [`MOVER_MIN_SPEED_M_S`] in the default (a
    /// constant in sessions 22–33; 0.06 m/s until session 34, 0.045 since session 35).
    pub mover_min_speed_m_s: f64,
    /// How far the shield grows each mover object's outline over the scan's points connected
    /// to it, m (0 = the movers' own points only, as before session 35;
    /// [`SHIELD_MOVER_EXTENT_M`] in the default): the faces of a moving box that slide along
    /// themselves look still, and the motion tests drop a face's ends (`mover_objects.rs`).
    pub mover_extent_m: f64,
    /// Give each mover object one velocity, fitted to its whole outline against the previous
    /// scan, instead of each point its face's normal velocity (`mover_objects.rs`; on in the
    /// default since session 35). Without the outline it makes the evasion worse: a face
    /// sliding sideways is then predicted to slide past while the box's unseen leading face
    /// strikes (docs/decisions.md, sessions 34 and 35).
    pub mover_fit_velocity: bool,
    /// Slowest a mover object's fitted velocity may be, m/s (0 = any; needs
    /// `mover_fit_velocity`): a still face that the LiDAR resamples as the robot drives past
    /// moves its points by a fraction of their spacing, but its whole outline fits to where it
    /// was (`mover_objects.rs`; session 35, off by default).
    pub mover_object_min_speed_m_s: f64,
}

impl ShieldConfig {
    /// No memory: the swept-footprint check sees the current scan only.
    pub const STILL_SCAN: Self = Self {
        lookahead_s: 0.0,
        still_tolerance_m: 0.02,
        max_speed_m_s: 0.3,
        blind_memory_s: 0.0,
        fallback_margin_m: 0.0,
        evade_horizon_s: 0.0,
        evade_reverse: false,
        escape_reverse: false,
        escape_follow: false,
        evade_plan_steps: 0,
        mover_min_speed_m_s: MOVER_MIN_SPEED_M_S,
        mover_extent_m: 0.0,
        mover_fit_velocity: false,
        mover_object_min_speed_m_s: 0.0,
    };

    /// `true` when moved points are extrapolated.
    #[must_use]
    pub fn predicts_motion(&self) -> bool {
        self.lookahead_s > 0.0
    }

    /// `true` when the shield moves out of a predicted mover's way.
    #[must_use]
    pub fn evades(&self) -> bool {
        self.evade_horizon_s > 0.0 && self.predicts_motion()
    }

    /// `true` when points below the lowest beam are remembered.
    #[must_use]
    pub fn remembers_blind_spot(&self) -> bool {
        self.blind_memory_s > 0.0
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] naming the first offending field.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("shield.lookahead_s", self.lookahead_s),
            ("shield.still_tolerance_m", self.still_tolerance_m),
            ("shield.max_speed_m_s", self.max_speed_m_s),
            ("shield.blind_memory_s", self.blind_memory_s),
            ("shield.fallback_margin_m", self.fallback_margin_m),
            ("shield.evade_horizon_s", self.evade_horizon_s),
            ("shield.mover_min_speed_m_s", self.mover_min_speed_m_s),
            ("shield.mover_extent_m", self.mover_extent_m),
            (
                "shield.mover_object_min_speed_m_s",
                self.mover_object_min_speed_m_s,
            ),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(TaskError::InvalidConfig {
                    field,
                    reason: "must be finite and non-negative".to_owned(),
                });
            }
        }
        if self.evade_plan_steps > MAX_EVADE_PLAN_STEPS {
            return Err(TaskError::InvalidConfig {
                field: "shield.evade_plan_steps",
                reason: format!("must be at most {MAX_EVADE_PLAN_STEPS}"),
            });
        }
        Ok(())
    }

    /// Farthest a predicted position lies from its measured point, m: `lookahead_s` ahead, or
    /// `evade_horizon_s` for the evasion's movers. The shield's memory keeps the points this
    /// much beyond its check's reach, since they can move into it.
    #[must_use]
    pub fn max_extrapolation_m(&self) -> f64 {
        if self.evades() {
            self.max_speed_m_s * self.lookahead_s.max(self.evade_horizon_s)
        } else if self.predicts_motion() {
            self.max_speed_m_s * self.lookahead_s
        } else {
            0.0
        }
    }
}

/// [`ShieldConfig::lookahead_s`]'s default, s.
pub const SHIELD_LOOKAHEAD_S: f64 = 0.25;

/// Most control steps [`ShieldConfig::evade_plan_steps`] may plan (a decision where the evasion
/// acts scores up to about 20 times this many sequences of this many steps).
pub const MAX_EVADE_PLAN_STEPS: u32 = 32;

/// [`ShieldConfig::evade_horizon_s`]'s default, s: 3 s from session 22, where behind the shield
/// it lifts S_d by 11.6–16.6 points on the test seeds and changes at most 2 of 500 episodes in
/// a static row; 4 s since session 33, with [`SHIELD_EVADE_PLAN_STEPS`] (docs/decisions.md).
pub const SHIELD_EVADE_HORIZON_S: f64 = 4.0;

/// [`ShieldConfig::evade_plan_steps`]'s default since session 33, count: with the 4 s horizon
/// it lifts both learnt methods' shielded S_d on held-out episodes (ours +8.4 ± 1.5, Raw Data
/// +4.6 ± 1.1 points); of the 4,000 shielded episodes of the other rows it changes 51 and 52
/// (false movers), the outcome of 1 and 2 (docs/decisions.md).
pub const SHIELD_EVADE_PLAN_STEPS: u32 = 6;

impl Default for ShieldConfig {
    /// A quarter second ahead (half a control period; 0.5 s until session 15, which cost S_d
    /// successes on held-out episodes, docs/decisions.md), still within 2 cm, obstacles up to
    /// 0.3 m/s (S_d's movers drive at 0.05–0.15 m/s); blind-spot points remembered for 10 s;
    /// movers from 0.045 m/s, grown into objects with one fitted velocity each, evaded 4 s
    /// ahead by a plan of 6 steps (backing away allowed) that keeps farthest from their
    /// predicted paths; a parked robot's planned escape followed out of the pocket,
    /// backing away where nothing else leads out.
    fn default() -> Self {
        Self {
            lookahead_s: SHIELD_LOOKAHEAD_S,
            blind_memory_s: 10.0,
            fallback_margin_m: 0.005,
            evade_horizon_s: SHIELD_EVADE_HORIZON_S,
            evade_reverse: true,
            escape_reverse: true,
            escape_follow: true,
            evade_plan_steps: SHIELD_EVADE_PLAN_STEPS,
            mover_extent_m: SHIELD_MOVER_EXTENT_M,
            mover_fit_velocity: true,
            ..Self::STILL_SCAN
        }
    }
}

/// Where the LiDAR looks from: its mount in `base_footprint` and the tangent of its lowest
/// beam's elevation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LidarView {
    pub(crate) mount_m: Vector3<f64>,
    pub(crate) tan_lowest: f64,
}

impl LidarView {
    /// `true` when the point `p` (`base_footprint` frame) at height `z_m` lies below the lowest
    /// beam, where the LiDAR cannot see it.
    fn hides(&self, p: &Point2<f64>, z_m: f64) -> bool {
        let d = (p.x - self.mount_m.x).hypot(p.y - self.mount_m.y);
        z_m < self.mount_m.z + d * self.tan_lowest - HIDDEN_SLACK_M
    }
}

/// Where a scan was taken.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ScanStamp {
    episode_seed: u64,
    step: u32,
    time_s: f64,
    pose: Pose2,
}

/// A band point of an earlier scan, below the LiDAR (only those can hide under its lowest
/// beam).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Seen {
    /// Map frame.
    map: Point2<f64>,
    /// Height above the floor, m.
    z_m: f64,
    /// The robot's moving time at the scan that saw it, s ([`ScanMemory::moving_s`]).
    seen_s: f64,
}

/// Side of the cells in which points are merged before the lookups, m: the rings of one
/// LiDAR column put their points on one spot of a vertical face, and the guard needs one. Runs
/// of such points (consecutive in the scan) are merged; the blind-spot memory merges all.
const MERGE_CELL_M: f64 = 0.005;

/// The bearing bin ([`OCCLUSION_BINS`]) and range (m) of `p` (`base_footprint` frame) seen from
/// the LiDAR.
fn bearing_bin(p: &Point2<f64>, view: &LidarView) -> (usize, f64) {
    let (dx, dy) = (p.x - view.mount_m.x, p.y - view.mount_m.y);
    let turn = dy.atan2(dx).rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU;
    let bin = ((turn * OCCLUSION_BINS as f64) as usize).min(OCCLUSION_BINS - 1);
    (bin, dx.hypot(dy))
}

/// A point that moved since the previous scan (current `base_footprint` frame).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Moved {
    at: Point2<f64>,
    /// m/s.
    velocity: Vector2<f64>,
    /// Its nearest point of the previous scan.
    from: Point2<f64>,
}

/// The merge cell of `p`.
fn merge_cell(p: &Point2<f64>) -> (i64, i64) {
    (
        (p.x / MERGE_CELL_M).floor() as i64,
        (p.y / MERGE_CELL_M).floor() as i64,
    )
}

/// The earlier scans and the scratch of the lookups (see the module docs).
#[derive(Debug, Clone, Default)]
pub(crate) struct ScanMemory {
    previous_at: Option<ScanStamp>,
    /// The previous scan's points at or above the LiDAR, merged, map frame (the motion
    /// reference).
    previous_high: Vec<Point2<f64>>,
    /// The previous scan's points below the LiDAR, merged.
    previous_low: Vec<Seen>,
    /// Still points below the lowest beam (blind-spot memory), merged.
    hidden: Vec<Seen>,
    /// Time this episode in which the robot's pose changed between consecutive scans, s: the
    /// blind-spot memory's clock.
    moving_s: f64,
    /// The points that moved since the previous scan, before and after (current
    /// `base_footprint` frame): low points next to them belong to a mover and are not
    /// remembered.
    moved: Vec<Point2<f64>>,
    /// The movers (the moved points that pass the tests of the module docs; current
    /// `base_footprint` frame) and their velocities, m/s: what the shield's evasion
    /// extrapolates in time.
    movers: Vec<Mover>,
    /// Scratch: while the shield evades, every moved point with a complete lookup.
    moved_points: Vec<Moved>,
    /// The previous scan's moved points and their velocities (map frame): the tracks the next
    /// scan's moved points continue. Only kept while the shield evades.
    previous_moved: Vec<Mover>,
    /// The previous scan's nearest point at or above the LiDAR per bearing bin, seen from where
    /// the LiDAR was ([`OCCLUSION_BINS`]), m. Only kept while the shield evades.
    previous_depth: Vec<f64>,
    /// Scratch: `previous_moved` in the current frame.
    previous_here_moved: Vec<Mover>,
    /// How many of the points the last update added are predicted positions (they come first).
    predicted: usize,
    /// Scratch.
    previous_here: Vec<Point2<f64>>,
    grid: PointGrid,
    candidates: Vec<Point2<f64>>,
    added: Vec<Point2<f64>>,
    still_hidden: Vec<Seen>,
    objects: ObjectScratch,
}

impl ScanMemory {
    /// Forgets every earlier scan (a new episode).
    pub(crate) fn forget(&mut self) {
        self.previous_at = None;
        self.previous_high.clear();
        self.previous_low.clear();
        self.hidden.clear();
        self.moving_s = 0.0;
        self.movers.clear();
        self.previous_moved.clear();
        self.predicted = 0;
    }

    /// The movers (the moved points that pass the tests of the module docs) and their
    /// velocities (m/s), current `base_footprint` frame, as of the last update; empty unless
    /// the shield evades.
    pub(crate) fn movers(&self) -> &[Mover] {
        &self.movers
    }

    /// How many of the points the last update appended are predicted positions: the first
    /// ones; the remembered hidden points follow them.
    pub(crate) const fn predicted_len(&self) -> usize {
        self.predicted
    }

    /// The heights (m) of the remembered hidden points the last update appended after the
    /// predicted ones, in their order.
    pub(crate) fn hidden_heights(&self) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.hidden.iter().map(|seen| seen.z_m)
    }

    /// Appends to `points` (band points of the scan of `info`, `base_footprint` frame, within
    /// `reach_m`; `heights_m` are their heights) the predicted positions of those that moved
    /// since the previous call and the remembered points now hidden below the lowest beam, then
    /// remembers the measured points for the next call. Without a previous scan of the same
    /// episode one step earlier nothing is added.
    pub(crate) fn update(
        &mut self,
        config: &ShieldConfig,
        info: &StepInfo,
        view: &LidarView,
        points: &mut Vec<Point2<f64>>,
        heights_m: &[f64],
        reach_m: f64,
    ) {
        let stamp = ScanStamp {
            episode_seed: info.episode_seed,
            step: info.step,
            time_s: info.time_s,
            pose: info.pose,
        };
        let map_from_base = info.pose.to_isometry2();
        let to_base = |q: &Point2<f64>| map_from_base.inverse_transform_point(q);
        let to_map = |p: &Point2<f64>| map_from_base * p;
        let lidar_z = view.mount_m.z;
        self.added.clear();
        self.moved.clear();
        self.movers.clear();
        self.predicted = 0;
        // Time since the previous scan, if it is this episode's previous step.
        let dt_s = self
            .previous_at
            .filter(|before| {
                before.episode_seed == stamp.episode_seed
                    && before.step.checked_add(1) == Some(stamp.step)
                    && stamp.time_s > before.time_s
            })
            .map(|before| stamp.time_s - before.time_s);
        match dt_s {
            Some(dt_s) if self.previous_at.is_some_and(|b| b.pose != stamp.pose) => {
                self.moving_s += dt_s;
            }
            Some(_) => {}
            None => {
                self.hidden.clear();
                self.previous_moved.clear();
                self.moving_s = 0.0;
            }
        }
        // This scan's points at or above the LiDAR, merged: the motion candidates now, the
        // reference next time.
        self.candidates.clear();
        if config.predicts_motion() {
            self.candidates.extend(
                points
                    .iter()
                    .zip(heights_m)
                    .filter(|&(_, &z)| z >= lidar_z)
                    .map(|(p, _)| *p),
            );
            self.candidates.dedup_by_key(|p| merge_cell(p));
        }
        if let (Some(dt_s), Some(before)) = (dt_s, self.previous_at) {
            let previous_from_base = before.pose.to_isometry2().inverse() * map_from_base;
            if config.predicts_motion() {
                self.predict_motion(config, dt_s, reach_m, &map_from_base, &previous_from_base);
            }
            if config.evades() {
                self.track_movers(config, &map_from_base);
                self.drop_occluded(&previous_from_base, view);
                let settings = ObjectSettings {
                    extent_m: config.mover_extent_m,
                    fit_velocity: config.mover_fit_velocity,
                    dt_s,
                    max_speed_m_s: config.max_speed_m_s,
                    object_min_speed_m_s: config.mover_object_min_speed_m_s,
                };
                objectify(
                    &mut self.movers,
                    &self.candidates,
                    &self.grid,
                    &settings,
                    &mut self.objects,
                );
            }
            self.predicted = self.added.len();
            if config.remembers_blind_spot() {
                self.remember_hidden(config, view, reach_m, &to_base);
            }
        }
        // Remember this scan's measured points (not what was added), map frame.
        if config.evades() {
            self.previous_depth.clear();
            self.previous_depth.resize(OCCLUSION_BINS, f64::INFINITY);
            for p in &self.candidates {
                let (bin, range_m) = bearing_bin(p, view);
                if let Some(d) = self.previous_depth.get_mut(bin) {
                    *d = d.min(range_m);
                }
            }
        }
        self.previous_high.clear();
        self.previous_high
            .extend(self.candidates.iter().map(to_map));
        self.previous_low.clear();
        if config.remembers_blind_spot() {
            self.previous_low.extend(
                points
                    .iter()
                    .zip(heights_m)
                    .filter(|&(_, &z)| z < lidar_z)
                    .map(|(p, &z_m)| Seen {
                        map: to_map(p),
                        z_m,
                        seen_s: self.moving_s,
                    }),
            );
            self.previous_low.dedup_by_key(|seen| merge_cell(&seen.map));
        }
        self.previous_at = Some(stamp);
        points.extend_from_slice(&self.added);
    }

    /// Adds to `self.added` the predicted positions of the candidates that moved in the `dt_s`
    /// since the previous scan (see the module docs).
    fn predict_motion(
        &mut self,
        config: &ShieldConfig,
        dt_s: f64,
        reach_m: f64,
        map_from_base: &Isometry2<f64>,
        previous_from_base: &Isometry2<f64>,
    ) {
        let to_base = |q: &Point2<f64>| map_from_base.inverse_transform_point(q);
        self.moved_points.clear();
        let max_step_m = config.max_speed_m_s * dt_s;
        self.previous_here.clear();
        self.previous_here
            .extend(self.previous_high.iter().map(to_base));
        self.grid.build(&self.previous_here, reach_m + max_step_m);
        let still = config.still_tolerance_m;
        let (still2, max2) = (still * still, max_step_m * max_step_m);
        // The previous scan kept its points within `reach_m` of where the robot was: a point
        // nearer that edge than the largest step may have its true previous point beyond it,
        // and its nearest kept one makes it look moved (as steadily as the robot drives).
        let seen_around =
            |p: &Point2<f64>| (previous_from_base * p).coords.norm() + max_step_m <= reach_m;
        for p in &self.candidates {
            // Most points are still: look next to them first, then out to the largest step.
            if self.grid.any_in(
                (p.x - still, p.x + still),
                (p.y - still, p.y + still),
                |q| (p - q).norm_squared() <= still2,
            ) {
                continue;
            }
            let mut nearest: Option<(f64, Point2<f64>)> = None;
            self.grid.any_in(
                (p.x - max_step_m, p.x + max_step_m),
                (p.y - max_step_m, p.y + max_step_m),
                |q| {
                    let d2 = (p - q).norm_squared();
                    if nearest.is_none_or(|(best, _)| d2 < best) {
                        nearest = Some((d2, *q));
                    }
                    false
                },
            );
            let Some((d2, q)) = nearest else { continue };
            if d2 <= still2 || d2 > max2 {
                continue;
            }
            self.moved.extend([*p, q]);
            let velocity = (p - q) / dt_s;
            if config.evades() && seen_around(p) {
                self.moved_points.push(Moved {
                    at: *p,
                    velocity,
                    from: q,
                });
            }
            let ahead_m = velocity.norm() * config.lookahead_s;
            let n = (ahead_m / PREDICTION_SPACING_M).ceil() as usize;
            for k in 1..=n {
                let t = config.lookahead_s * k as f64 / n as f64;
                self.added.push(p + velocity * t);
            }
        }
    }

    /// Sets `self.movers` to the moved points that are fast enough, tracked and in a coherent
    /// cluster ([`ShieldConfig::mover_min_speed_m_s`], [`MOVER_TRACK_GATE_M`],
    /// [`MOVER_CLUSTER_POINTS`]), and
    /// remembers every moved point for the next scan's tracking.
    fn track_movers(&mut self, config: &ShieldConfig, map_from_base: &Isometry2<f64>) {
        let (r2, dv2, g2, min2) = (
            MOVER_CLUSTER_M * MOVER_CLUSTER_M,
            MOVER_CLUSTER_SPEED_M_S * MOVER_CLUSTER_SPEED_M_S,
            MOVER_TRACK_GATE_M * MOVER_TRACK_GATE_M,
            config.mover_min_speed_m_s * config.mover_min_speed_m_s,
        );
        let rotation = map_from_base.rotation;
        self.previous_here_moved.clear();
        self.previous_here_moved
            .extend(self.previous_moved.iter().map(|(r, w)| {
                (
                    map_from_base.inverse_transform_point(r),
                    rotation.inverse_transform_vector(w),
                )
            }));
        let (all, before) = (&self.moved_points, &self.previous_here_moved);
        let tracked = |v: &Vector2<f64>, from: &Point2<f64>| {
            before
                .iter()
                .any(|(r, w)| (r - from).norm_squared() <= g2 && (v - w).norm_squared() <= dv2)
        };
        let clustered = |m: &Moved| {
            all.iter()
                .filter(|o| {
                    (m.at - o.at).norm_squared() <= r2
                        && (m.velocity - o.velocity).norm_squared() <= dv2
                })
                .take(MOVER_CLUSTER_POINTS)
                .count()
                >= MOVER_CLUSTER_POINTS
        };
        self.movers.extend(
            all.iter()
                .filter(|m| {
                    m.velocity.norm_squared() >= min2
                        && tracked(&m.velocity, &m.from)
                        && clustered(m)
                })
                .map(|m| (m.at, m.velocity)),
        );
        self.previous_moved.clear();
        self.previous_moved.extend(
            all.iter()
                .map(|m| (map_from_base * m.at, rotation * m.velocity)),
        );
    }

    /// Drops from `self.movers` those whose spot the previous scan did not see: a point of it
    /// within a bearing bin lay nearer than the mover by more than [`OCCLUSION_MARGIN_M`].
    fn drop_occluded(&mut self, previous_from_base: &Isometry2<f64>, view: &LidarView) {
        let depth = &self.previous_depth;
        self.movers.retain(|(p, _)| {
            let (bin, range_m) = bearing_bin(&(previous_from_base * p), view);
            let nearest_m = [OCCLUSION_BINS - 1, 0, 1]
                .iter()
                .filter_map(|k| depth.get((bin + k) % OCCLUSION_BINS))
                .fold(f64::INFINITY, |a, &b| a.min(b));
            nearest_m >= range_m - OCCLUSION_MARGIN_M
        });
    }

    /// Keeps the previous scan's low points and the remembered ones that are hidden below the
    /// lowest beam from the current pose, within `reach_m` and `blind_memory_s`, merged (the
    /// newest of a cell kept, the newest [`MAX_REMEMBERED`] in all), and adds them to
    /// `self.added`.
    fn remember_hidden(
        &mut self,
        config: &ShieldConfig,
        view: &LidarView,
        reach_m: f64,
        to_base: &impl Fn(&Point2<f64>) -> Point2<f64>,
    ) {
        let reach2 = reach_m * reach_m;
        let now_s = self.moving_s;
        // The movers' low parts: a parked robot's memory does not age, so a mover's would stay
        // where the mover was. (Most scans have no mover: no grid then.)
        let movers = !self.moved.is_empty();
        if movers {
            self.grid.build(&self.moved, reach_m + MOVER_MARGIN_M);
        }
        let (grid, m) = (&self.grid, MOVER_MARGIN_M);
        let near_mover = |p: &Point2<f64>| {
            movers
                && grid.any_in((p.x - m, p.x + m), (p.y - m, p.y + m), |q| {
                    (p - q).norm_squared() <= m * m
                })
        };
        self.still_hidden.clear();
        self.still_hidden
            .extend(
                self.previous_low
                    .iter()
                    .chain(self.hidden.iter())
                    .filter(|seen| {
                        let p = to_base(&seen.map);
                        now_s - seen.seen_s <= config.blind_memory_s
                            && p.coords.norm_squared() <= reach2
                            && view.hides(&p, seen.z_m)
                            && !near_mover(&p)
                    }),
            );
        // Newest first within a cell, then one per cell; newest first overall for the cap.
        self.still_hidden.sort_unstable_by(|a, b| {
            merge_cell(&a.map)
                .cmp(&merge_cell(&b.map))
                .then(b.seen_s.total_cmp(&a.seen_s))
        });
        self.still_hidden.dedup_by_key(|seen| merge_cell(&seen.map));
        if self.still_hidden.len() > MAX_REMEMBERED {
            self.still_hidden
                .sort_unstable_by(|a, b| b.seen_s.total_cmp(&a.seen_s));
            self.still_hidden.truncate(MAX_REMEMBERED);
        }
        std::mem::swap(&mut self.hidden, &mut self.still_hidden);
        self.added
            .extend(self.hidden.iter().map(|seen| to_base(&seen.map)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shield::FootprintGuard;
    use crate::test_support::{input, step_info};
    use crate::vfh::VfhConfig;
    use gasnav_sim::{Action, Pose2, RobotModel};
    use nalgebra::Point3;

    /// Above the Burger's LiDAR (0.18 m): seen by upward beams, a motion candidate.
    const HIGH_M: f64 = 0.25;
    /// Below it: the top of a low box.
    const LOW_M: f64 = 0.08;

    const MOVING_ACTIONS: [Action; 3] = [Action::Forward, Action::TurnLeft, Action::TurnRight];

    fn view() -> LidarView {
        let robot = RobotModel::burger().unwrap();
        LidarView {
            mount_m: robot.lidar_mount.translation.vector,
            tan_lowest: gasnav_sim::LidarConfig::default().min_elevation_rad.tan(),
        }
    }

    /// A 0.2 m wide face across the x axis at `x`, 1 cm apart (map frame).
    fn face(x: f64) -> Vec<Point2<f64>> {
        (-10..=10)
            .map(|i| Point2::new(x, f64::from(i) * 0.01))
            .collect()
    }

    /// What the memory adds to the map-frame `points` (all at height `z_m`) seen at `info`,
    /// `base_footprint` frame.
    fn added(
        memory: &mut ScanMemory,
        info: &StepInfo,
        points: &[Point2<f64>],
        z_m: f64,
    ) -> Vec<Point2<f64>> {
        added_layers(memory, info, &[(points, z_m)])
    }

    /// [`added`] for points at several heights.
    fn added_layers(
        memory: &mut ScanMemory,
        info: &StepInfo,
        layers: &[(&[Point2<f64>], f64)],
    ) -> Vec<Point2<f64>> {
        let map_from_base = info.pose.to_isometry2();
        let (mut all, mut heights) = (Vec::new(), Vec::new());
        for &(points, z_m) in layers {
            all.extend(
                points
                    .iter()
                    .map(|q| map_from_base.inverse_transform_point(q)),
            );
            heights.extend(std::iter::repeat_n(z_m, points.len()));
        }
        let measured = all.len();
        // The arithmetic below is for half a second of look-ahead.
        let config = ShieldConfig {
            lookahead_s: 0.5,
            ..ShieldConfig::default()
        };
        memory.update(&config, info, &view(), &mut all, &heights, 1.0);
        all.split_off(measured)
    }

    #[test]
    fn a_face_driving_at_the_robot_is_extrapolated_along_its_motion() {
        let mut memory = ScanMemory::default();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        assert!(added(&mut memory, &step_info(1, pose), &face(0.42), HIGH_M).is_empty());
        // 8 cm in 0.5 s toward the robot: 0.16 m/s, so 0.08 m in the 0.5 s look-ahead, 2 cm apart.
        let ahead = added(&mut memory, &step_info(2, pose), &face(0.34), HIGH_M);
        assert_eq!(ahead.len(), 21 * 4);
        let nearest = ahead.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
        approx::assert_relative_eq!(nearest, 0.26, epsilon = 1e-9);
        assert!(ahead.iter().all(|p| p.y.abs() <= 0.1 + 1e-9));
    }

    #[test]
    fn points_below_the_lidar_are_not_motion_candidates() {
        // The same motion at the height of a low box's top, where a downward beam's hits slide
        // as the robot drives.
        let mut memory = ScanMemory::default();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        assert!(added(&mut memory, &step_info(1, pose), &face(0.52), LOW_M).is_empty());
        assert!(added(&mut memory, &step_info(2, pose), &face(0.44), LOW_M).is_empty());
    }

    /// The evasion's movers and the first pass's moved points after each of `scans`, seen half a
    /// second apart by the robot at the origin (map frame, at [`HIGH_M`]).
    fn movers_after(scans: &[Vec<Point2<f64>>]) -> Vec<(Vec<Mover>, usize)> {
        let still: Vec<_> = scans
            .iter()
            .map(|points| (Pose2::new(0.0, 0.0, 0.0), points.clone()))
            .collect();
        movers_seen(&still, 1.5)
    }

    /// [`movers_after`] for a robot at each scan's pose, which keeps the points within
    /// `reach_m` of it, as the shield does.
    fn movers_seen(scans: &[(Pose2, Vec<Point2<f64>>)], reach_m: f64) -> Vec<(Vec<Mover>, usize)> {
        let config = ShieldConfig {
            evade_horizon_s: 3.0,
            ..ShieldConfig::default()
        };
        movers_seen_with(&config, scans, reach_m)
    }

    /// [`movers_seen`] with the shield's `config`.
    fn movers_seen_with(
        config: &ShieldConfig,
        scans: &[(Pose2, Vec<Point2<f64>>)],
        reach_m: f64,
    ) -> Vec<(Vec<Mover>, usize)> {
        let mut memory = ScanMemory::default();
        (1..)
            .zip(scans)
            .map(|(step, (pose, points))| {
                let map_from_base = pose.to_isometry2();
                let mut all: Vec<_> = points
                    .iter()
                    .map(|q| map_from_base.inverse_transform_point(q))
                    .filter(|p| p.coords.norm() <= reach_m)
                    .collect();
                let heights = vec![HIGH_M; all.len()];
                memory.update(
                    config,
                    &step_info(step, *pose),
                    &view(),
                    &mut all,
                    &heights,
                    reach_m,
                );
                (memory.movers().to_vec(), memory.moved.len() / 2)
            })
            .collect()
    }

    /// A finely sampled face across the x axis, at each of `xs` in turn (one scan each).
    fn closing_face(xs: &[f64]) -> Vec<Vec<Point2<f64>>> {
        xs.iter().map(|&x| sparse_face(x, -0.5, 0.01)).collect()
    }

    /// After every scan but the first the first pass saw moved points, and the evasion no mover.
    fn assert_moved_but_no_movers(after: &[(Vec<Mover>, usize)]) {
        assert!(
            after.iter().skip(1).all(|(_, moved)| *moved >= 3),
            "{after:?}"
        );
        assert!(
            after.iter().all(|(movers, _)| movers.is_empty()),
            "{after:?}"
        );
    }

    /// A face across the x axis at `x`, sampled every `spacing_m` from `y0` to past 0.5 m.
    fn sparse_face(x: f64, y0: f64, spacing_m: f64) -> Vec<Point2<f64>> {
        (0..)
            .map(|i| Point2::new(x, y0 + f64::from(i) * spacing_m))
            .take_while(|p| p.y <= 0.5)
            .collect()
    }

    #[test]
    fn a_still_face_sampled_at_other_spots_is_no_mover() {
        // The LiDAR's spots on a face shift as the robot drives past it: here by 2.2 cm along a
        // face sampled every 4.6 cm, beyond the 2 cm still tolerance, then back. The nearest
        // previous points make every spot look moved, coherently (the first pass extrapolates
        // them), but each time the other way (no track), and at 0.044 m/s, below
        // MOVER_MIN_SPEED_M_S. A face sampled coarsely enough to look faster has too few spots
        // within MOVER_CLUSTER_M for a cluster.
        let scans: Vec<_> = [0.0, 0.022, 0.0, 0.022]
            .iter()
            .map(|dy| sparse_face(0.6, -0.5 + dy, 0.046))
            .collect();
        let after = movers_after(&scans);
        for (i, (movers, moved)) in after.iter().enumerate().skip(1) {
            assert!(*moved >= 20, "scan {i}: {moved}");
            assert!(movers.is_empty(), "scan {i}: {movers:?}");
        }
    }

    #[test]
    fn a_mover_is_evaded_once_tracked_over_two_scans() {
        // A face closing at 0.1 m/s, finely sampled: its first move is not yet a mover.
        let scans = closing_face(&[0.6, 0.55, 0.5, 0.45]);
        let after = movers_after(&scans);
        assert!(after[1].0.is_empty() && after[1].1 > 90);
        for (movers, moved) in &after[2..] {
            // All but the ends, whose clusters are too small.
            assert!(movers.len() + 4 >= *moved, "{} of {moved}", movers.len());
            for (_, v) in movers {
                approx::assert_relative_eq!(v.x, -0.1, epsilon = 1e-9);
                approx::assert_relative_eq!(v.y, 0.0, epsilon = 1e-9);
            }
        }
        // One that stops, or turns back, loses its track at once.
        let halted = movers_after(&[
            scans[0].clone(),
            scans[1].clone(),
            scans[2].clone(),
            scans[1].clone(),
        ]);
        assert!(!halted[2].0.is_empty() && halted[3].0.is_empty());
    }

    #[test]
    fn a_face_slower_than_the_minimum_speed_is_no_mover() {
        // 2.5 cm a scan (0.05 m/s), beyond the 2 cm still tolerance: the first pass sees it
        // move, tracked and clustered; it is a mover only where the minimum speed lets it be.
        // At 2.125 cm a scan (0.0425 m/s) it is none with either minimum.
        let closing = |speed_m_s: f64| {
            let xs: Vec<f64> = (0..4)
                .map(|k| 0.6 - 0.5 * speed_m_s * f64::from(k))
                .collect();
            closing_face(&xs)
                .into_iter()
                .map(|points| (Pose2::new(0.0, 0.0, 0.0), points))
                .collect::<Vec<_>>()
        };
        for min_speed in [0.045, 0.06] {
            let config = ShieldConfig {
                evade_horizon_s: 3.0,
                mover_min_speed_m_s: min_speed,
                ..ShieldConfig::default()
            };
            assert_moved_but_no_movers(&movers_seen_with(&config, &closing(0.0425), 1.5));
            let after = movers_seen_with(&config, &closing(0.05), 1.5);
            if min_speed > 0.05 {
                assert_moved_but_no_movers(&after);
            } else {
                assert!(after[1].0.is_empty(), "untracked: {:?}", after[1]);
                for (movers, moved) in &after[2..] {
                    assert!(movers.len() + 4 >= *moved, "{} of {moved}", movers.len());
                }
            }
        }
    }

    #[test]
    fn a_box_sliding_along_its_near_face_is_one_object_with_its_velocity() {
        // A 0.2 m box's face across the robot's view at x = 0.6 slides along itself (-y, 0.1
        // m/s; 1 cm samples, so it looks still but for its end), and its leading face at the low
        // y end closes along its normal: only that face's points are movers, with the box's
        // velocity. Grown over the box, the object has the sliding face too; fitted, every
        // point has the box's velocity.
        let box_at = |y0: f64| -> Vec<Point2<f64>> {
            let near = (0..=20).map(|i| Point2::new(0.6, y0 + f64::from(i) * 0.01));
            let leading = (1..=20).map(|i| Point2::new(0.6 + f64::from(i) * 0.01, y0));
            near.chain(leading).collect()
        };
        let scans: Vec<_> = (0..4)
            .map(|k| {
                (
                    Pose2::new(0.0, 0.0, 0.0),
                    box_at(0.25 - 0.05 * f64::from(k)),
                )
            })
            .collect();
        let config = |extent_m: f64, fit: bool| ShieldConfig {
            evade_horizon_s: 3.0,
            mover_extent_m: extent_m,
            mover_fit_velocity: fit,
            ..ShieldConfig::default()
        };
        let near_face = |movers: &[Mover]| movers.iter().filter(|(p, _)| p.x < 0.605).count();
        let points_only = movers_seen_with(&config(0.0, false), &scans, 1.5);
        let grown = movers_seen_with(&config(0.25, true), &scans, 1.5);
        for ((only, _), (object, _)) in points_only.iter().zip(&grown).skip(2) {
            assert!(only.len() >= 10 && near_face(only) <= 4, "{only:?}");
            assert!(near_face(object) >= 20, "{object:?}");
            for (_, v) in object {
                approx::assert_relative_eq!(v.x, 0.0, epsilon = 5e-3);
                approx::assert_relative_eq!(v.y, -0.1, epsilon = 5e-3);
            }
        }
    }

    #[test]
    fn a_still_wall_entering_the_memorys_reach_is_no_mover() {
        // Driving along a wall, the shield keeps its points within reach: each scan's leading
        // points have their true previous points beyond the previous scan's reach, and the
        // nearest kept ones make them look moved, with the robot's speed, scan after scan.
        let wall: Vec<_> = (-200..=200)
            .map(|i| Point2::new(f64::from(i) * 0.01, 0.3))
            .collect();
        let scans: Vec<_> = (0..5)
            .map(|k| (Pose2::new(0.06 * f64::from(k), 0.0, 0.0), wall.clone()))
            .collect();
        let after = movers_seen(&scans, 0.5);
        assert_moved_but_no_movers(&after);
    }

    #[test]
    fn a_wall_uncovered_behind_a_nearer_face_is_no_mover() {
        // A face at y = 0.2 ending at x = 0.1 hides a wall at y = 0.6 left of
        // x = 0.3 - 2 x_robot: driving 4 cm a scan uncovers 8 cm of wall each time, whose
        // points look moved along the wall from the shadow's previous edge, steadily.
        let scans: Vec<_> = (0..5)
            .map(|k| {
                let x_robot = 0.04 * f64::from(k);
                let near = (-100..=10).map(|i| Point2::new(f64::from(i) * 0.01, 0.2));
                let wall = (-150..=150)
                    .map(|i| Point2::new(f64::from(i) * 0.01, 0.6))
                    .filter(|p| p.x > 0.3 - 2.0 * x_robot);
                (Pose2::new(x_robot, 0.0, 0.0), near.chain(wall).collect())
            })
            .collect();
        let after = movers_seen(&scans, 1.5);
        assert_moved_but_no_movers(&after);
    }

    #[test]
    fn a_still_scene_seen_from_a_moving_robot_adds_nothing() {
        let mut memory = ScanMemory::default();
        let wall: Vec<_> = (-30..=30)
            .map(|i| Point2::new(0.6, f64::from(i) * 0.01))
            .collect();
        for (step, pose) in [
            Pose2::new(0.0, 0.0, 0.0),
            Pose2::new(0.08, 0.0, 0.0),
            Pose2::new(0.08, 0.0, 0.3),
            Pose2::new(0.15, 0.04, 0.2),
        ]
        .into_iter()
        .enumerate()
        {
            let step = u32::try_from(step).unwrap();
            assert!(added(&mut memory, &step_info(step, pose), &wall, HIGH_M).is_empty());
        }
    }

    #[test]
    fn newly_seen_points_and_unrelated_scans_predict_nothing() {
        let mut memory = ScanMemory::default();
        let pose = Pose2::new(0.0, 0.0, 0.0);
        assert!(added(&mut memory, &step_info(1, pose), &face(0.42), HIGH_M).is_empty());
        // A face 0.2 m from anything seen before moved faster than 0.3 m/s or was hidden.
        assert!(added(&mut memory, &step_info(2, pose), &face(0.22), HIGH_M).is_empty());
        // Two steps later, a new episode, or after a reset: no comparison.
        assert!(added(&mut memory, &step_info(4, pose), &face(0.18), HIGH_M).is_empty());
        let mut other = step_info(5, pose);
        other.episode_seed = 99;
        assert!(added(&mut memory, &other, &face(0.14), HIGH_M).is_empty());
        memory.forget();
        assert!(added(&mut memory, &step_info(6, pose), &face(0.10), HIGH_M).is_empty());
    }

    #[test]
    fn a_low_box_below_the_lowest_beam_is_remembered_until_seen_again_or_too_old() {
        let mut memory = ScanMemory::default();
        let box_face = face(0.6);
        // The robot at the origin sees the box 0.6 m ahead: nothing to remember.
        let seen_from_origin = |memory: &mut ScanMemory, step: u32| {
            assert!(
                added(
                    memory,
                    &step_info(step, Pose2::new(0.0, 0.0, 0.0)),
                    &box_face,
                    LOW_M
                )
                .is_empty()
            );
        };
        // Seen from 0.6 m; then the robot drives up to 0.25 m, where the lowest beam passes over
        // it and the scan is empty.
        seen_from_origin(&mut memory, 1);
        let close = Pose2::new(0.35, 0.0, 0.0);
        let remembered = added(&mut memory, &step_info(2, close), &[], LOW_M);
        assert_eq!(remembered.len(), box_face.len());
        assert!(remembered.iter().all(|p| (p.x - 0.25).abs() < 1e-9));
        // Turning in place keeps it (still hidden), in the new frame.
        let turned = Pose2::new(0.35, 0.0, std::f64::consts::FRAC_PI_2);
        let remembered = added(&mut memory, &step_info(3, turned), &[], LOW_M);
        assert_eq!(remembered.len(), box_face.len());
        assert!(remembered.iter().all(|p| (p.y + 0.25).abs() < 1e-9));
        // Back where the LiDAR sees it again: dropped (this scan would have it if it were there).
        assert!(
            added(
                &mut memory,
                &step_info(4, Pose2::new(0.0, 0.0, 0.0)),
                &[],
                LOW_M
            )
            .is_empty()
        );
        assert!(added(&mut memory, &step_info(5, close), &[], LOW_M).is_empty());
        // Remembered for `blind_memory_s` (10 s = 20 steps) of moving at most (here the robot
        // keeps turning a little, the box still hidden).
        seen_from_origin(&mut memory, 6);
        let creeping = |step: u32| Pose2::new(0.35, 0.0, 0.001 * f64::from(step));
        let kept: Vec<usize> = (7..=28)
            .map(|step| added(&mut memory, &step_info(step, creeping(step)), &[], LOW_M).len())
            .collect();
        assert_eq!(kept.iter().filter(|&&n| n == box_face.len()).count(), 20);
        assert_eq!(kept.last(), Some(&0));
        // A parked robot's memory does not age: 40 steps (20 s) without a change of pose.
        seen_from_origin(&mut memory, 29);
        let kept: Vec<usize> = (30..=70)
            .map(|step| added(&mut memory, &step_info(step, close), &[], LOW_M).len())
            .collect();
        assert!(kept.iter().all(|&n| n == box_face.len()), "{kept:?}");
    }

    #[test]
    fn a_movers_low_part_is_not_remembered_where_the_mover_was() {
        // A box with faces above and below the LiDAR, seen from 0.6 m; the robot drives 0.3 m
        // toward it while it drives 5 cm away. Its old low points now lie below the lowest
        // beam, where a still box's would be remembered.
        let run = |moves: bool| {
            let mut memory = ScanMemory::default();
            let (before, after) = (face(0.6), face(if moves { 0.65 } else { 0.6 }));
            let origin = Pose2::new(0.0, 0.0, 0.0);
            assert!(
                added_layers(
                    &mut memory,
                    &step_info(1, origin),
                    &[(&before, HIGH_M), (&before, LOW_M)]
                )
                .is_empty()
            );
            // From 0.3-0.35 m the lowest beam passes over the low part: only the high face.
            let closer = Pose2::new(0.3, 0.0, 0.0);
            added_layers(&mut memory, &step_info(2, closer), &[(&after, HIGH_M)])
        };
        let still = run(false);
        assert!(
            still.len() > 10 && still.iter().all(|p| (p.x - 0.3).abs() < 1e-9),
            "a still box's low part is remembered: {still:?}"
        );
        let moving = run(true);
        assert!(
            moving.iter().all(|p| p.x > 0.31),
            "only predictions ahead of the mover, no low points where it was: {moving:?}"
        );
        assert!(!moving.is_empty());
    }

    /// [`face`] at `x` as LiDAR points (`velodyne` frame) at [`HIGH_M`], seen from the origin.
    fn face_scan(x: f64, mount: &nalgebra::Isometry3<f64>) -> Vec<Point3<f32>> {
        let t = mount.translation.vector;
        face(x)
            .iter()
            .map(|p| Point3::new((p.x - t.x) as f32, p.y as f32, (HIGH_M - t.z) as f32))
            .collect()
    }

    #[test]
    fn the_guard_refuses_forward_into_an_approaching_box_only_with_prediction() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let t = mount.translation.vector;
        let scan = |x: f64| face_scan(x, &mount);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let vfh = VfhConfig::default();
        let mut still = FootprintGuard::new(&vfh)
            .unwrap()
            .with_shield(ShieldConfig::STILL_SCAN)
            .unwrap();
        let mut predicting = FootprintGuard::new(&vfh).unwrap();
        // 0.28 m/s toward the robot: 7 cm in the default quarter second of look-ahead.
        for guard in [&mut still, &mut predicting] {
            guard.observe(&input(&step_info(1, pose), &scan(0.42), &mount, &robot));
            guard.observe(&input(&step_info(2, pose), &scan(0.28), &mount, &robot));
        }
        assert!(still.is_safe(Action::Forward, &robot, 0.03));
        assert!(!predicting.is_safe(Action::Forward, &robot, 0.03));
        // A box driving past (parallel to the robot) does not block.
        let beside = |x0: f64| -> Vec<Point3<f32>> {
            (0..=20)
                .map(|i| {
                    let x = x0 + f64::from(i) * 0.01;
                    Point3::new((x - t.x) as f32, 0.3, (HIGH_M - t.z) as f32)
                })
                .collect()
        };
        predicting.reset();
        predicting.observe(&input(&step_info(1, pose), &beside(0.2), &mount, &robot));
        predicting.observe(&input(&step_info(2, pose), &beside(0.25), &mount, &robot));
        assert!(predicting.is_safe(Action::Forward, &robot, 0.03));
    }

    #[test]
    fn an_evading_guard_drives_out_of_the_way_of_a_box_closing_from_behind() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let scan = |x: f64| face_scan(x, &mount);
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let vfh = VfhConfig::default();
        let evading = ShieldConfig {
            evade_horizon_s: 1.0,
            ..ShieldConfig::default()
        };
        let mut guard = FootprintGuard::new(&vfh)
            .unwrap()
            .with_shield(evading)
            .unwrap();
        // 0.1 m/s from behind. The footprint grown by the 3 cm margin starts at x = -0.132 m,
        // which the face, at -0.20 m now, reaches after 0.68 s: the ninth twelfth of a second.
        // Its first move is not yet tracked.
        guard.observe(&input(&step_info(1, pose), &scan(-0.30), &mount, &robot));
        guard.observe(&input(&step_info(2, pose), &scan(-0.25), &mount, &robot));
        assert_eq!(guard.mover_contact_s(Action::Stop, &robot), None);
        guard.observe(&input(&step_info(3, pose), &scan(-0.20), &mount, &robot));
        let stop = guard.mover_contact_s(Action::Stop, &robot).unwrap();
        assert!((stop - 9.0 / 12.0).abs() < 1e-9, "{stop}");
        // Forward (0.165 m/s) outruns it.
        assert_eq!(guard.mover_contact_s(Action::Forward, &robot), None);
        assert_eq!(guard.first_safe(&[Action::Stop], &robot), Action::Forward);
        // Without evasion the same scans leave the parked robot where it is.
        let mut plain = FootprintGuard::new(&vfh)
            .unwrap()
            .with_shield(ShieldConfig {
                evade_horizon_s: 0.0,
                ..ShieldConfig::default()
            })
            .unwrap();
        for (step, x) in [(1, -0.30), (2, -0.25), (3, -0.20)] {
            plain.observe(&input(&step_info(step, pose), &scan(x), &mount, &robot));
        }
        assert_eq!(plain.first_safe(&[Action::Stop], &robot), Action::Stop);
        assert_eq!(plain.mover_contact_s(Action::Stop, &robot), None);
        // Nor does a box driving away.
        guard.reset();
        for (step, x) in [(1, -0.15), (2, -0.20), (3, -0.25)] {
            guard.observe(&input(&step_info(step, pose), &scan(x), &mount, &robot));
        }
        assert_eq!(guard.mover_contact_s(Action::Stop, &robot), None);
        assert_eq!(guard.first_safe(&[Action::Stop], &robot), Action::Stop);
    }

    /// A guard with the default swept-footprint check and `shield`.
    fn guard_with(shield: ShieldConfig) -> FootprintGuard {
        FootprintGuard::new(&VfhConfig::default())
            .unwrap()
            .with_shield(shield)
            .unwrap()
    }

    /// A guard evading 1 s ahead (backing away too with `reverse`) that has tracked a face
    /// closing head-on at 0.1 m/s, now at x = 0.15 m, with the still points `behind` (LiDAR
    /// frame) in every scan.
    fn guard_facing_a_closing_box(reverse: bool, behind: &[Point3<f32>]) -> FootprintGuard {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let pose = Pose2::new(0.0, 0.0, 0.0);
        let mut guard = guard_with(ShieldConfig {
            evade_horizon_s: 1.0,
            evade_reverse: reverse,
            ..ShieldConfig::default()
        });
        for (step, x) in [(1, 0.25), (2, 0.20), (3, 0.15)] {
            let mut scan = face_scan(x, &mount);
            scan.extend_from_slice(behind);
            guard.observe(&input(&step_info(step, pose), &scan, &mount, &robot));
        }
        guard
    }

    #[test]
    fn a_box_closing_head_on_strikes_every_action_no_later_than_stop() {
        // None of the paper's four backs away, and a pivot about one wheel swings the other
        // side forward: against a box closing head-on nothing is struck later than Stop, so
        // Stop stays.
        let robot = RobotModel::burger().unwrap();
        let mut guard = guard_facing_a_closing_box(false, &[]);
        // The grown front (x = 0.068 m) is reached after 0.82 s: the tenth twelfth.
        let stop = guard.mover_contact_s(Action::Stop, &robot).unwrap();
        assert!((stop - 10.0 / 12.0).abs() < 1e-9, "{stop}");
        for a in MOVING_ACTIONS {
            assert!(
                guard.mover_contact_s(a, &robot).is_some_and(|t| t <= stop),
                "{a:?}"
            );
        }
        assert_eq!(guard.first_safe(&[Action::Stop], &robot), Action::Stop);
    }

    #[test]
    fn an_evading_guard_may_back_away_from_a_box_closing_head_on_unless_blocked_behind() {
        let robot = RobotModel::burger().unwrap();
        // Backing away at 0.165 m/s outruns the 0.1 m/s box.
        let mut guard = guard_facing_a_closing_box(true, &[]);
        assert_eq!(guard.mover_contact_s(Action::Reverse, &robot), None);
        assert_eq!(guard.first_safe(&[Action::Stop], &robot), Action::Reverse);
        // A still face 2 cm behind the footprint's back (x = -0.14 m here) blocks the control
        // step back, so Stop stays.
        let t = robot.lidar_mount.translation.vector;
        let wall: Vec<Point3<f32>> = face(robot.footprint.min_x_m - 0.02)
            .iter()
            .map(|p| Point3::new((p.x - t.x) as f32, p.y as f32, (HIGH_M - t.z) as f32))
            .collect();
        let mut blocked = guard_facing_a_closing_box(true, &wall);
        assert!(!blocked.is_step_clear(Action::Reverse, &robot));
        assert_eq!(blocked.first_safe(&[Action::Stop], &robot), Action::Stop);
    }

    /// Drives a robot at the origin, facing +x, that wants to stay where it is (`Stop`), behind
    /// a guard evading 4 s ahead with `plan_steps` (backing away too), for 10 s of 0.5 s
    /// steps, while the still map-frame points `still` stand and the points `mover(t)` move
    /// (all at 0.25 m, above the LiDAR); returns the first time (s) either enters the robot's footprint and the
    /// actions executed.
    fn stay_among(
        plan_steps: u32,
        still: &[Point2<f64>],
        mover: &dyn Fn(f64) -> Vec<Point2<f64>>,
    ) -> (Option<f64>, Vec<Action>) {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let t = mount.translation.vector;
        let mut guard = guard_with(ShieldConfig {
            evade_horizon_s: 4.0,
            evade_plan_steps: plan_steps,
            ..ShieldConfig::default()
        });
        let f = &robot.footprint;
        let inside = |pose: &Pose2, p: &Point2<f64>| {
            let q = pose.to_isometry2().inverse_transform_point(p);
            q.x >= f.min_x_m && q.x <= f.max_x_m && q.y >= f.min_y_m && q.y <= f.max_y_m
        };
        let mut pose = Pose2::new(0.0, 0.0, 0.0);
        let mut actions = Vec::new();
        for step in 0..20_u32 {
            let time_s = 0.5 * f64::from(step);
            let to_base = pose.to_isometry2().inverse();
            let scan: Vec<Point3<f32>> = mover(time_s)
                .iter()
                .chain(still)
                .map(|p| {
                    let b = to_base * p;
                    Point3::new((b.x - t.x) as f32, b.y as f32, (HIGH_M - t.z) as f32)
                })
                .collect();
            guard.observe(&input(&step_info(step, pose), &scan, &mount, &robot));
            let action = guard.first_safe(&[Action::Stop], &robot);
            actions.push(action);
            let vel = gasnav_sim::BodyVelocity::from_wheels(&robot, action.wheel_speeds());
            for k in 1..=12 {
                let tau = 0.5 * f64::from(k) / 12.0;
                let at = gasnav_sim::integrate_unicycle(&pose, vel, tau);
                if mover(time_s + tau)
                    .iter()
                    .chain(still)
                    .any(|p| inside(&at, p))
                {
                    return (Some(time_s + tau), actions);
                }
            }
            pose = gasnav_sim::integrate_unicycle(&pose, vel, 0.5);
        }
        (None, actions)
    }

    #[test]
    fn a_planned_evasion_drives_out_of_a_crossing_movers_way_where_the_held_one_waits() {
        // A wall 4 cm behind the robot's back, and a 0.2 m face crossing the robot's path from
        // its right at 0.13 m/s, starting 0.4 m away.
        let wall: Vec<Point2<f64>> = (-40..=40)
            .map(|i| Point2::new(-0.145, f64::from(i) * 0.01))
            .collect();
        let crossing = |time_s: f64| {
            (-10..=10)
                .map(|i| Point2::new(f64::from(i) * 0.01, -0.4 + 0.13 * time_s))
                .collect()
        };
        // Held to the horizon every action is struck (backing away is blocked; a pivot swings
        // the robot's back into the face), Stop no earlier, so the held evasion waits.
        let (struck, actions) = stay_among(0, &wall, &crossing);
        assert!(struck.is_some(), "{actions:?}");
        assert!(actions.iter().all(|&a| a == Action::Stop), "{actions:?}");
        // Planning, it drives out of the face's way in time, and parks again.
        let (struck, actions) = stay_among(6, &wall, &crossing);
        assert_eq!(struck, None, "{actions:?}");
        assert!(actions.contains(&Action::Forward), "{actions:?}");
        assert_eq!(actions.last(), Some(&Action::Stop), "{actions:?}");
    }

    #[test]
    fn bad_fields_are_named() {
        for bad in [
            ShieldConfig {
                lookahead_s: f64::NAN,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                still_tolerance_m: -0.1,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                max_speed_m_s: f64::INFINITY,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                blind_memory_s: -1.0,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                fallback_margin_m: f64::NAN,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                evade_horizon_s: -0.5,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                evade_plan_steps: MAX_EVADE_PLAN_STEPS + 1,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                mover_min_speed_m_s: f64::NAN,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                mover_extent_m: -0.1,
                ..ShieldConfig::default()
            },
            ShieldConfig {
                mover_object_min_speed_m_s: f64::NAN,
                ..ShieldConfig::default()
            },
        ] {
            assert!(matches!(
                bad.validate(),
                Err(TaskError::InvalidConfig { field, .. }) if field.starts_with("shield.")
            ));
        }
        let vfh = VfhConfig::default();
        assert!(
            FootprintGuard::new(&vfh)
                .unwrap()
                .with_shield(ShieldConfig {
                    lookahead_s: -1.0,
                    ..ShieldConfig::default()
                })
                .is_err()
        );
        let off = ShieldConfig::STILL_SCAN;
        assert!(!off.predicts_motion() && !off.remembers_blind_spot());
        assert_eq!(off.max_extrapolation_m(), 0.0);
        // 0.3 m/s for the evasion's 4 s, or without it for a quarter second.
        approx::assert_relative_eq!(ShieldConfig::default().max_extrapolation_m(), 1.2);
        let not_evading = ShieldConfig {
            evade_horizon_s: 0.0,
            ..ShieldConfig::default()
        };
        approx::assert_relative_eq!(not_evading.max_extrapolation_m(), 0.075);
        let bad_toml = crate::TaskConfig::from_toml_str("[shield]\nlookahead_s = -2.0\n");
        assert!(bad_toml.is_err());
        let off = crate::TaskConfig::from_toml_str("[shield]\nlookahead_s = 0.0\n").unwrap();
        assert!(!off.shield.predicts_motion() && off.shield.remembers_blind_spot());
        assert!(crate::TaskConfig::from_toml_str("[shield]\nlookahead = 1.0\n").is_err());
    }
}
