//! Collision audits: for every collision of an evaluation, what the robot touched, who moved,
//! and how many steps before it the robot could still have kept clear.
//!
//! Not in the paper. The audit answers a question the collision rate alone cannot: is a
//! collision a choice the policy could have avoided, or was the robot already doomed, and would
//! a fifth action (backing away, [`Action::Reverse`]) have saved it? For a collision in step `t`
//! it takes the world as it was before step `t - j`, for `j = 0, 1, ...`
//! [`AUDIT_LOOKBACK_STEPS`], and asks gasnav-sim's [`World::keeps_clear`] whether some sequence
//! of `j + 1 + AUDIT_CLEAR_AFTER_STEPS` actions keeps the robot clear: through the colliding step
//! and [`AUDIT_CLEAR_AFTER_STEPS`] beyond it. The smallest such `j` is the collision's *lead*:
//! 0 means another last action would have kept clear; `None` means no action sequence from any
//! of the states examined did (the robot was doomed at least `AUDIT_LOOKBACK_STEPS + 1` steps
//! before). The search is exact for the simulator, movers included, and ignores what the
//! policy could have known: it bounds what any policy with these actions could do.
//!
//! Collisions with still obstacles and walls nearly always have lead 0 (stopping keeps clear);
//! the audit is meant for moving obstacles.
//!
//! Who moved: gasnav-sim's [`Contact`] says whose sub-step closed the last gap, which for a
//! head-on closing is mostly the mover's (movers advance first in a sub-step). The record also
//! holds both closing speeds at the start of the colliding step, along the line from the robot
//! to the touched body's centre (to a wall: along the nearest wall's outward normal): the
//! robot's base ([`Action`]'s body velocity) and the mover's
//! ([`gasnav_sim::Obstacle::velocity_m_s`]). The table counts a side as closing above
//! [`CLOSING_M_S`].
//!
//! Blind collisions: the record counts the returns of the last scan before the colliding step
//! (the scan the policy decided on) that lie on the touched obstacle, within
//! [`RETURN_ON_OBSTACLE_M`] of its footprint and below its top. The VLP-16's lowest beam
//! points 15 degrees down from 0.18 m, so a box lower than the LiDAR drops out of the scan as
//! the robot closes in (a 0.1 m box within about 0.3 m): a collision with no return on its
//! obstacle is one the policy could not see at that moment.

use crate::env::GasSearchEnv;
use crate::error::{Result, TaskError};
use crate::metrics::EpisodeOutcome;
use gasnav_sim::{Action, BodyVelocity, Contact, Obstacle, ObstacleKind, World};
use nalgebra::{Isometry3, Point2, Point3, Vector2};
use std::collections::VecDeque;
use std::fmt::Write as _;
use std::path::Path;

/// How far back the audit looks: the states before steps `t - 0` to `t - 4` of a collision in
/// step `t` (steps; 4 = 2 s at the 0.5 s control period).
pub const AUDIT_LOOKBACK_STEPS: usize = 4;

/// Steps past the colliding one that an escape must keep clear (1 s).
pub const AUDIT_CLEAR_AFTER_STEPS: usize = 2;

/// A closing speed above this counts as closing in [`collision_audit_table`] (m/s; the slowest
/// S_d mover drives at 0.05 m/s, a pivoting robot's base at 0.041 m/s).
pub const CLOSING_M_S: f64 = 0.01;

/// A return this close to an obstacle's footprint (and not above its top by more) lies on it
/// (m; the casters' hits are exact to rounding).
pub const RETURN_ON_OBSTACLE_M: f64 = 0.02;

/// One audited collision.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CollisionRecord {
    /// Preset name.
    pub preset: String,
    /// Method (policy) name.
    pub method: String,
    /// Evaluation seed index.
    pub seed_index: u32,
    /// Episode index within its seed.
    pub episode: u32,
    /// The colliding step (1 = the first step of the episode).
    pub step: u32,
    /// The action executed in the colliding step.
    pub action: Action,
    /// What the robot touched, and who moved.
    pub contact: Contact,
    /// What kind of obstacle it touched (`None` for a wall of the room).
    pub obstacle_kind: Option<ObstacleKind>,
    /// The touched obstacle's height, m (`None` for a wall of the room).
    pub obstacle_height_m: Option<f64>,
    /// Returns of the last scan before the step on the touched obstacle (module docs; `None`
    /// for a wall of the room).
    pub returns_on_obstacle: Option<u32>,
    /// The robot base's speed towards what it touched at the start of the step, m/s.
    pub robot_closing_m_s: f64,
    /// The touched mover's speed towards the robot then, m/s (0 for still bodies and walls).
    pub mover_closing_m_s: f64,
    /// The lead (module docs) with the paper's four actions.
    pub lead_four: Option<u32>,
    /// The lead with the four and [`Action::Reverse`].
    pub lead_with_reverse: Option<u32>,
}

/// The lead (module docs) of a collision after the pre-step states `history` (oldest first,
/// the last one the state before the colliding step) with `actions`.
///
/// # Errors
/// gasnav-sim's look-ahead limit (not reached with this module's constants).
pub fn collision_lead(history: &[World], actions: &[Action]) -> Result<Option<u32>> {
    for (j, world) in history
        .iter()
        .rev()
        .enumerate()
        .take(AUDIT_LOOKBACK_STEPS + 1)
    {
        if world.keeps_clear(actions, j + 1 + AUDIT_CLEAR_AFTER_STEPS)? {
            return Ok(Some(u32::try_from(j).unwrap_or(u32::MAX)));
        }
    }
    Ok(None)
}

/// The robot's and the touched body's closing speeds (m/s) in `world` (the state before the
/// colliding step) when the robot executes `action` (module docs).
#[must_use]
pub fn closing_speeds(world: &World, action: Action, contact: Contact) -> (f64, f64) {
    let pose = world.pose();
    let robot = pose.position();
    let body = BodyVelocity::from_wheels(world.robot(), action.wheel_speeds());
    let v_robot = Vector2::new(pose.yaw_rad.cos(), pose.yaw_rad.sin()) * body.linear_m_s;
    let (normal, v_body) = match contact {
        Contact::Wall => {
            let room = world.room();
            let (lo, hi) = (room.min(), room.max());
            let gaps = [
                (robot.x - lo.x, Vector2::new(-1.0, 0.0)),
                (hi.x - robot.x, Vector2::new(1.0, 0.0)),
                (robot.y - lo.y, Vector2::new(0.0, -1.0)),
                (hi.y - robot.y, Vector2::new(0.0, 1.0)),
            ];
            let nearest = gaps
                .iter()
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map_or_else(Vector2::zeros, |g| g.1);
            (nearest, Vector2::zeros())
        }
        Contact::Obstacle { index }
        | Contact::IntoMover { index }
        | Contact::StruckByMover { index } => match world.obstacles().get(index) {
            Some(o) => {
                let d = o.pose.position() - robot;
                let len = d.norm();
                let n = if len > 1e-12 {
                    d / len
                } else {
                    Vector2::zeros()
                };
                (n, o.velocity_m_s())
            }
            None => (Vector2::zeros(), Vector2::zeros()),
        },
    };
    (v_robot.dot(&normal), -v_body.dot(&normal))
}

/// How many of `points` (`velodyne` frame, LiDAR at `map_from_velodyne`) lie on `obstacle`:
/// above the floor, at most [`RETURN_ON_OBSTACLE_M`] above its top and from its footprint.
#[must_use]
pub fn returns_on(
    points: &[Point3<f32>],
    map_from_velodyne: &Isometry3<f64>,
    obstacle: &Obstacle,
) -> u32 {
    let on = points
        .iter()
        .map(|p| map_from_velodyne * p.cast::<f64>())
        .filter(|p| {
            p.z > RETURN_ON_OBSTACLE_M
                && p.z <= obstacle.height_m + RETURN_ON_OBSTACLE_M
                && obstacle.signed_distance_m(&Point2::new(p.x, p.y)) <= RETURN_ON_OBSTACLE_M
        })
        .count();
    u32::try_from(on).unwrap_or(u32::MAX)
}

/// Watches one episode step by step and audits its collision ([`EpisodeAuditor::observe`]).
#[derive(Debug, Default)]
pub struct EpisodeAuditor {
    history: VecDeque<World>,
    /// The latest scan's points (`velodyne` frame), the scan of the state `history` ends with.
    scan: Vec<Point3<f32>>,
    record: Option<CollisionRecord>,
}

impl EpisodeAuditor {
    /// A fresh auditor (one per episode, or call [`EpisodeAuditor::clear`] between them).
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Forgets the states and the record of the previous episode.
    pub fn clear(&mut self) {
        self.history.clear();
        self.scan.clear();
        self.record = None;
    }

    /// Call after the reset and after every step (as `run_episode`'s `observe`): keeps the
    /// last [`AUDIT_LOOKBACK_STEPS`] + 1 states and audits the step that ends in a collision.
    /// The record's names and indices are left empty; [`EpisodeAuditor::take`] fills them.
    ///
    /// # Errors
    /// [`TaskError::NotReset`] before a reset; see [`collision_lead`].
    pub fn observe(&mut self, env: &GasSearchEnv) -> Result<()> {
        let info = env.info();
        if info.step == 0 {
            self.clear();
        }
        if info.outcome == Some(EpisodeOutcome::Collision) {
            let (Some(action), Some(contact)) = (info.action, info.contact) else {
                return Err(TaskError::InvalidConfig {
                    field: "collision audit",
                    reason: "a collision step without its action or contact".into(),
                });
            };
            let history = self.history.make_contiguous();
            let before = history.last();
            let (robot_closing_m_s, mover_closing_m_s) =
                before.map_or((0.0, 0.0), |w| closing_speeds(w, action, contact));
            let touched = match contact {
                Contact::Wall => None,
                Contact::Obstacle { index }
                | Contact::IntoMover { index }
                | Contact::StruckByMover { index } => {
                    before.and_then(|w| w.obstacles().get(index).map(|o| (w, o)))
                }
            };
            let obstacle_kind = touched.map(|(_, o)| o.kind);
            let obstacle_height_m = touched.map(|(_, o)| o.height_m);
            let returns_on_obstacle =
                touched.map(|(w, o)| returns_on(&self.scan, &w.map_from_velodyne(), o));
            self.record = Some(CollisionRecord {
                preset: String::new(),
                method: String::new(),
                seed_index: 0,
                episode: 0,
                step: info.step,
                action,
                contact,
                obstacle_kind,
                obstacle_height_m,
                returns_on_obstacle,
                robot_closing_m_s,
                mover_closing_m_s,
                lead_four: collision_lead(history, &Action::ALL)?,
                lead_with_reverse: collision_lead(history, &Action::WITH_REVERSE)?,
            });
            return Ok(());
        }
        let world = env.world().ok_or(TaskError::NotReset)?;
        if self.history.len() > AUDIT_LOOKBACK_STEPS {
            self.history.pop_front();
        }
        self.history.push_back(world.clone());
        self.scan.clear();
        self.scan.extend_from_slice(env.scan_points());
        Ok(())
    }

    /// The episode's collision record, labelled, if it ended in one.
    pub fn take(
        &mut self,
        preset: &str,
        method: &str,
        seed_index: u32,
        episode: u32,
    ) -> Option<CollisionRecord> {
        let mut r = self.record.take()?;
        r.preset = preset.to_owned();
        r.method = method.to_owned();
        r.seed_index = seed_index;
        r.episode = episode;
        Some(r)
    }
}

/// The header line of [`collisions_to_csv`] (without the line break).
pub const COLLISION_CSV_HEADER: &str = "preset,method,seed_index,episode,step,action,contact,obstacle_kind,obstacle_height_m,returns_on_obstacle,robot_closing_m_s,mover_closing_m_s,lead_four,lead_with_reverse";

/// Renders `records` as CSV: [`COLLISION_CSV_HEADER`], then one line per record; a lead of
/// `None` is an empty field.
#[must_use]
pub fn collisions_to_csv(records: &[CollisionRecord]) -> String {
    let lead = |l: Option<u32>| l.map(|l| l.to_string()).unwrap_or_default();
    let mut out = String::with_capacity(64 + 64 * records.len());
    out.push_str(COLLISION_CSV_HEADER);
    out.push('\n');
    for r in records {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.preset,
            r.method,
            r.seed_index,
            r.episode,
            r.step,
            r.action.as_str(),
            r.contact,
            r.obstacle_kind.map_or("", ObstacleKind::as_str),
            r.obstacle_height_m
                .map(|h| h.to_string())
                .unwrap_or_default(),
            r.returns_on_obstacle
                .map(|n| n.to_string())
                .unwrap_or_default(),
            r.robot_closing_m_s,
            r.mover_closing_m_s,
            lead(r.lead_four),
            lead(r.lead_with_reverse)
        );
    }
    out
}

/// Writes [`collisions_to_csv`] to `path` (created or truncated).
///
/// # Errors
/// [`TaskError::Io`] when the file cannot be written.
pub fn write_collisions_csv(path: &Path, records: &[CollisionRecord]) -> Result<()> {
    std::fs::write(path, collisions_to_csv(records)).map_err(|source| TaskError::Io {
        path: path.to_owned(),
        source,
    })
}

/// A markdown table of `records` per (preset, method), in first-seen order: collisions by
/// contact; how many touched an obstacle with no return on it in the last scan (blind); those with a mover by who was closing (both, the robot only, the mover only or
/// neither, above [`CLOSING_M_S`]); and how many had lead 0, 1, ... [`AUDIT_LOOKBACK_STEPS`] or none, with the
/// four actions and with [`Action::Reverse`] added.
#[must_use]
pub fn collision_audit_table(records: &[CollisionRecord]) -> String {
    let mut cells: Vec<((&str, &str), Vec<&CollisionRecord>)> = Vec::new();
    for r in records {
        let key = (r.preset.as_str(), r.method.as_str());
        match cells.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r),
            None => cells.push((key, vec![r])),
        }
    }
    let leads: Vec<String> = (0..=AUDIT_LOOKBACK_STEPS).map(|j| j.to_string()).collect();
    let mut out = format!(
        "| preset | method | collisions | wall | obstacle | into mover | struck by mover | blind | mover closings: both / robot / mover / neither | lead (four): {} / none | lead (with reverse): {} / none |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
        leads.join(" / "),
        leads.join(" / ")
    );
    let kinds = ["wall", "obstacle", "into_mover", "struck_by_mover"];
    for ((preset, method), rs) in &cells {
        let by_kind: Vec<String> = kinds
            .iter()
            .map(|k| {
                rs.iter()
                    .filter(|r| r.contact.kind_str() == *k)
                    .count()
                    .to_string()
            })
            .collect();
        let blind = rs
            .iter()
            .filter(|r| r.returns_on_obstacle == Some(0))
            .count();
        let movers: Vec<&&CollisionRecord> = rs
            .iter()
            .filter(|r| {
                matches!(
                    r.contact,
                    Contact::IntoMover { .. } | Contact::StruckByMover { .. }
                )
            })
            .collect();
        let closing = |robot: bool, mover: bool| {
            movers
                .iter()
                .filter(|r| {
                    (r.robot_closing_m_s > CLOSING_M_S) == robot
                        && (r.mover_closing_m_s > CLOSING_M_S) == mover
                })
                .count()
        };
        let closings = format!(
            "{} / {} / {} / {}",
            closing(true, true),
            closing(true, false),
            closing(false, true),
            closing(false, false)
        );
        let histogram = |lead: fn(&CollisionRecord) -> Option<u32>| -> String {
            let mut counts = [0usize; AUDIT_LOOKBACK_STEPS + 2];
            for r in rs {
                let bin = lead(r).map_or(AUDIT_LOOKBACK_STEPS + 1, |l| {
                    (l as usize).min(AUDIT_LOOKBACK_STEPS)
                });
                if let Some(c) = counts.get_mut(bin) {
                    *c += 1;
                }
            }
            counts
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(" / ")
        };
        let _ = writeln!(
            out,
            "| {preset} | {method} | {} | {} | {blind} | {closings} | {} | {} |",
            rs.len(),
            by_kind.join(" | "),
            histogram(|r| r.lead_four),
            histogram(|r| r.lead_with_reverse)
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::{EvaluationConfig, evaluate};
    use crate::metrics::EpisodeSummary;
    use crate::policy::GreedyPolicy;
    use crate::preset::preset_config;
    use gasnav_sim::{
        Motion, Obstacle, ObstacleKind, Pose2, RobotModel, Room, Scene, SceneKind, WorldConfig,
    };
    use nalgebra::Point2;

    /// A 4 x 4 m room with the robot at the origin facing +x and `obstacles`.
    fn world(obstacles: Vec<Obstacle>) -> World {
        let scene = Scene {
            kind: SceneKind::Dynamic,
            room: Room::new(4.0, 4.0, 2.5).unwrap(),
            obstacles,
            start: Pose2::new(0.0, 0.0, 0.0),
            source: Point2::new(1.5, 1.5),
        };
        World::new(RobotModel::burger().unwrap(), scene, WorldConfig::default()).unwrap()
    }

    /// A wide box at `x` closing on the robot's front at `speed`.
    fn closing_box(x: f64, speed: f64) -> Obstacle {
        Obstacle::new_box(ObstacleKind::Mover, Pose2::new(x, 0.0, 0.0), 0.2, 0.8, 0.3)
            .unwrap()
            .with_motion(Motion::ConstantVelocity {
                velocity_m_s: Vector2::new(-speed, 0.0),
            })
            .unwrap()
    }

    /// The pre-step states of a robot that stops until the closing box strikes it.
    fn stopped_until_struck(x: f64) -> (Vec<World>, Contact) {
        let mut w = world(vec![closing_box(x, 0.15)]);
        let mut history = vec![w.clone()];
        loop {
            let report = w.step(Action::Stop);
            if let Some(contact) = report.contact {
                history.pop();
                return (history, contact);
            }
            history.push(w.clone());
        }
    }

    #[test]
    fn the_lead_counts_back_to_the_last_state_that_could_keep_clear() {
        // Struck while stopped: the four actions never escape the wide box, backing away does
        // at the last step.
        let (history, contact) = stopped_until_struck(1.2);
        assert_eq!(contact, Contact::StruckByMover { index: 0 });
        assert!(history.len() > AUDIT_LOOKBACK_STEPS);
        assert_eq!(collision_lead(&history, &Action::ALL).unwrap(), None);
        assert_eq!(
            collision_lead(&history, &Action::WITH_REVERSE).unwrap(),
            Some(0)
        );
        // Only the states the look-back reaches count, newest last.
        let last = &history[history.len() - 1..];
        assert_eq!(
            collision_lead(last, &Action::WITH_REVERSE).unwrap(),
            Some(0)
        );
        assert_eq!(collision_lead(&[], &Action::WITH_REVERSE).unwrap(), None);
        let (v_robot, v_mover) = closing_speeds(&history[history.len() - 1], Action::Stop, contact);
        assert_eq!(v_robot, 0.0);
        assert!((v_mover - 0.15).abs() < 1e-12, "{v_mover}");
        let (v_robot, _) = closing_speeds(&history[0], Action::Forward, contact);
        assert!((v_robot - 0.165).abs() < 1e-9, "{v_robot}");
    }

    #[test]
    fn a_still_obstacle_is_avoidable_at_the_last_step() {
        let still = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(0.3, 0.0, 0.0),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        let w = world(vec![still]);
        assert_eq!(
            collision_lead(std::slice::from_ref(&w), &Action::ALL).unwrap(),
            Some(0)
        );
        let (v_robot, v_mover) =
            closing_speeds(&w, Action::Forward, Contact::Obstacle { index: 0 });
        assert!(v_robot > 0.16 && v_mover == 0.0);
        // Facing the +x wall from near it.
        let mut near = w;
        near.set_pose(Pose2::new(1.8, 0.0, 0.0)).unwrap();
        let (v_robot, _) = closing_speeds(&near, Action::Forward, Contact::Wall);
        assert!((v_robot - 0.165).abs() < 1e-9, "{v_robot}");
    }

    #[test]
    fn a_low_box_close_in_front_has_no_return_and_a_tall_one_has() {
        use gasnav_sim::{FastCaster, LidarConfig, LidarScan};
        use rand::SeedableRng;
        let count = |height: f64, x: f64| {
            let b = Obstacle::new_box(
                ObstacleKind::CardboardBox,
                Pose2::new(x, 0.0, 0.0),
                0.15,
                0.3,
                height,
            )
            .unwrap();
            let w = world(vec![b.clone()]);
            let config = LidarConfig {
                columns: 360,
                ..LidarConfig::default()
            };
            let mut scan = LidarScan::new(&config).unwrap();
            let mut caster = FastCaster::new();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
            let points = w.scan(&mut caster, &mut scan, &mut rng).unwrap().to_vec();
            returns_on(&points, &w.map_from_velodyne(), &b)
        };
        // Faces 0.1 and 0.25 m ahead of the LiDAR (at x = -0.032): the lowest beam (15 degrees
        // down from 0.18 m) is still 0.11 m above the floor at the far face, over a 0.1 m box.
        assert_eq!(count(0.1, 0.143), 0);
        assert!(count(0.4, 0.143) > 10);
        // Farther away the same low box is seen.
        assert!(count(0.1, 1.0) > 0);
    }

    fn record(
        preset: &str,
        contact: Contact,
        closing: (f64, f64),
        leads: (Option<u32>, Option<u32>),
    ) -> CollisionRecord {
        CollisionRecord {
            preset: preset.into(),
            method: "m".into(),
            seed_index: 1,
            episode: 2,
            step: 3,
            action: Action::TurnLeft,
            contact,
            obstacle_kind: match contact {
                Contact::Wall => None,
                _ => Some(ObstacleKind::Mover),
            },
            obstacle_height_m: (contact != Contact::Wall).then_some(0.3),
            returns_on_obstacle: match contact {
                Contact::Wall => None,
                Contact::IntoMover { .. } => Some(0),
                _ => Some(7),
            },
            robot_closing_m_s: closing.0,
            mover_closing_m_s: closing.1,
            lead_four: leads.0,
            lead_with_reverse: leads.1,
        }
    }

    #[test]
    fn csv_and_table_count_what_they_are_given() {
        let rs = vec![
            record(
                "a",
                Contact::StruckByMover { index: 1 },
                (0.1, 0.1),
                (Some(2), Some(0)),
            ),
            record(
                "a",
                Contact::StruckByMover { index: 0 },
                (0.0, 0.1),
                (None, Some(1)),
            ),
            record(
                "a",
                Contact::IntoMover { index: 0 },
                (0.1, -0.05),
                (Some(0), Some(0)),
            ),
            record("b", Contact::Wall, (0.04, 0.0), (Some(0), Some(0))),
        ];
        let csv = collisions_to_csv(&rs);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], COLLISION_CSV_HEADER);
        assert_eq!(
            lines[2],
            "a,m,1,2,3,turn_left,struck_by_mover:0,mover,0.3,7,0,0.1,,1"
        );
        assert_eq!(lines.len(), 5);
        let table = collision_audit_table(&rs);
        let rows: Vec<&str> = table.lines().collect();
        assert_eq!(rows.len(), 4, "{table}");
        assert_eq!(
            rows[2],
            "| a | m | 3 | 0 | 0 | 1 | 2 | 1 | 1 / 1 / 1 / 0 | 1 / 0 / 1 / 0 / 0 / 1 | 2 / 1 / 0 / 0 / 0 / 0 |"
        );
        assert_eq!(
            rows[3],
            "| b | m | 1 | 1 | 0 | 0 | 0 | 0 | 0 / 0 / 0 / 0 | 1 / 0 / 0 / 0 / 0 / 0 | 1 / 0 / 0 / 0 / 0 / 0 |"
        );
    }

    #[test]
    fn an_audited_evaluation_records_every_collision_and_changes_no_episode() {
        let mut config = preset_config("sd-4x4-10").unwrap();
        config.lidar.columns = 90;
        config.episode.max_steps = 60;
        let run = |audit_collisions| {
            let run = EvaluationConfig {
                seeds: 1,
                episodes_per_seed: 12,
                first_seed_index: 3,
                parallel: false,
                audit_collisions,
                audit_perception: false,
            };
            evaluate(&config, || Ok(GreedyPolicy::default()), &run, &|_| {}).unwrap()
        };
        let (plain, audited) = (run(false), run(true));
        assert!(plain.collisions.is_empty());
        assert_eq!(plain.episodes, audited.episodes);
        let collided: Vec<&EpisodeSummary> = audited
            .episodes
            .iter()
            .filter(|e| e.outcome == EpisodeOutcome::Collision)
            .collect();
        assert!(
            collided.len() >= 3,
            "greedy collides in S_d: {}",
            collided.len()
        );
        assert_eq!(audited.collisions.len(), collided.len());
        for (e, r) in collided.iter().zip(&audited.collisions) {
            assert_eq!(
                (r.episode, r.step, Some(r.contact)),
                (e.episode, e.steps, e.contact)
            );
            assert_eq!(
                (r.preset.as_str(), r.method.as_str()),
                ("sd-4x4-10", "greedy")
            );
            let kind = (r.contact != Contact::Wall).then_some(ObstacleKind::Mover);
            assert_eq!(r.obstacle_kind, kind, "S_d has movers only");
            assert_eq!(r.returns_on_obstacle.is_some(), kind.is_some());
            // A reverse never hurts: the four actions' sequences are among the five's.
            assert!(r.lead_with_reverse.unwrap_or(u32::MAX) <= r.lead_four.unwrap_or(u32::MAX));
        }
        assert!(
            audited
                .episodes
                .iter()
                .all(|e| (e.outcome == EpisodeOutcome::Collision) == e.contact.is_some())
        );
    }
}
