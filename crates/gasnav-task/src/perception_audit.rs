//! Perception audits: how well a policy's shield sees the moving obstacles at its decisions.
//!
//! Not in the paper. The safety shield evades the *movers* it tracks in the LiDAR's scans
//! (gasnav-task's `scan_memory.rs`): moved points that pass its tests against false motion, each
//! with a velocity from its nearest point in the previous scan. [`PerceptionAudit`] compares
//! them with the simulator's obstacles at every decision, which no policy can see:
//!
//! - **seen**: a moving obstacle whose footprint lies within [`AUDIT_NEAR_M`] of the robot's
//!   position counts as seen when one of the movers lies within [`AUDIT_ON_BODY_M`] of its
//!   footprint; counted per speed band ([`AUDIT_SPEED_BANDS_M_S`]), since the shield's
//!   minimum speed hides slow movers;
//! - **velocity**: for each mover on a moving obstacle, the error of its velocity against the
//!   obstacle's, split into the part along the estimate's own direction and the obstacle's
//!   motion across it (a point's velocity is its face's normal velocity, so the motion along a
//!   face is missed);
//! - **false**: movers on no moving obstacle (a still face that looked moved).
//!
//! A policy without a shield that tracks movers ([`Policy::tracked_movers`] `None`) adds only
//! to the decision count.

use crate::env::GasSearchEnv;
use crate::policy::Policy;
use crate::scan_memory::Mover;
use gasnav_sim::{Obstacle, World};
use nalgebra::Point2;
use std::fmt::Write as _;

/// A moving obstacle counts for [`PerceptionAudit`]'s *seen* rate while its footprint lies
/// this close to the robot's position, m (the distance a mover at 0.15 m/s closes in 4 s,
/// the shield's evasion horizon).
pub const AUDIT_NEAR_M: f64 = 0.6;

/// A mover lies on an obstacle when it is this close to the obstacle's footprint, m (the
/// LiDAR's hits are exact to rounding; a moved point is one scan old at most by its velocity).
pub const AUDIT_ON_BODY_M: f64 = 0.03;

/// Upper edges of [`PerceptionAudit`]'s speed bands, m/s (the last band is open): S_d's movers
/// drive at 0.05–0.15 m/s, in four bands of 0.025 m/s.
pub const AUDIT_SPEED_BANDS_M_S: [f64; 3] = [0.075, 0.1, 0.125];

/// Number of [`PerceptionAudit`]'s speed bands.
const BANDS: usize = AUDIT_SPEED_BANDS_M_S.len() + 1;

/// What a policy's shield saw of the moving obstacles, summed over decisions (see the module
/// docs). Audits of several seeds add with [`PerceptionAudit::merge`].
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PerceptionAudit {
    /// Decisions audited.
    pub decisions: u64,
    /// Decisions at which the policy reported its movers.
    pub tracked_decisions: u64,
    /// Per speed band: (moving obstacle, decision) pairs within [`AUDIT_NEAR_M`] of the robot.
    pub near: [u64; BANDS],
    /// Per speed band: those of `near` with a mover on the obstacle.
    pub seen: [u64; BANDS],
    /// Movers on a moving obstacle (summed over decisions).
    pub on_movers: u64,
    /// Sum over `on_movers` of |estimated − true velocity|, m/s.
    pub error_sum_m_s: f64,
    /// Sum over `on_movers` of the error along the estimate's direction, |speed − true
    /// velocity along it|, m/s.
    pub along_sum_m_s: f64,
    /// Sum over `on_movers` of the true velocity's part across the estimate, m/s.
    pub across_sum_m_s: f64,
    /// Movers on no moving obstacle (summed over decisions).
    pub false_movers: u64,
    /// Decisions with at least one false mover.
    pub false_decisions: u64,
}

impl PerceptionAudit {
    /// An empty audit.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `other`'s counts and sums.
    pub fn merge(&mut self, other: &Self) {
        self.decisions += other.decisions;
        self.tracked_decisions += other.tracked_decisions;
        for b in 0..BANDS {
            self.near[b] += other.near[b];
            self.seen[b] += other.seen[b];
        }
        self.on_movers += other.on_movers;
        self.error_sum_m_s += other.error_sum_m_s;
        self.along_sum_m_s += other.along_sum_m_s;
        self.across_sum_m_s += other.across_sum_m_s;
        self.false_movers += other.false_movers;
        self.false_decisions += other.false_decisions;
    }

    /// Call after `policy` decided on `env`'s current scan and before the step runs: compares
    /// the policy's [`tracked_movers`](Policy::tracked_movers) with the world's obstacles.
    /// Before a reset there is no world, and nothing is counted.
    pub fn observe_decision(&mut self, env: &GasSearchEnv, policy: &dyn Policy) {
        if let Some(world) = env.world() {
            self.observe(world, policy.tracked_movers());
        }
    }

    /// [`PerceptionAudit::observe_decision`] with the world and the movers (`base_footprint`
    /// frame of the world's current pose, m and m/s; `None` when the policy tracks none).
    pub fn observe(&mut self, world: &World, movers: Option<&[Mover]>) {
        self.decisions += 1;
        let Some(movers) = movers else {
            return;
        };
        self.tracked_decisions += 1;
        let pose = world.pose();
        let map_from_base = pose.to_isometry2();
        let in_map: Vec<Mover> = movers
            .iter()
            .map(|(p, v)| (map_from_base * p, map_from_base.rotation * v))
            .collect();
        let robot = pose.position();
        for o in world.obstacles().iter().filter(|o| o.is_moving()) {
            if o.signed_distance_m(&robot) >= AUDIT_NEAR_M {
                continue;
            }
            let speed = o.velocity_m_s().norm();
            let band = AUDIT_SPEED_BANDS_M_S
                .iter()
                .take_while(|&&edge| speed >= edge)
                .count();
            self.near[band] += 1;
            if in_map.iter().any(|(p, _)| on_body(o, p)) {
                self.seen[band] += 1;
            }
        }
        let mut any_false = false;
        for (p, v) in &in_map {
            let body = world
                .obstacles()
                .iter()
                .filter(|o| o.is_moving() && on_body(o, p))
                .min_by(|a, b| {
                    let (da, db) = (a.signed_distance_m(p).abs(), b.signed_distance_m(p).abs());
                    da.total_cmp(&db)
                });
            let Some(o) = body else {
                self.false_movers += 1;
                any_false = true;
                continue;
            };
            let truth = o.velocity_m_s();
            self.on_movers += 1;
            self.error_sum_m_s += (v - truth).norm();
            let speed = v.norm();
            if speed > 0.0 {
                let u = v / speed;
                let along = truth.dot(&u);
                self.along_sum_m_s += (speed - along).abs();
                self.across_sum_m_s += (truth - u * along).norm();
            }
        }
        self.false_decisions += u64::from(any_false);
    }

    /// Share of the near (moving obstacle, decision) pairs in speed band `band` that were
    /// seen, or over all bands with `None`; `None` when there were none.
    #[must_use]
    pub fn seen_rate(&self, band: Option<usize>) -> Option<f64> {
        let (seen, near) = match band {
            Some(b) => (*self.seen.get(b)?, *self.near.get(b)?),
            None => (self.seen.iter().sum(), self.near.iter().sum()),
        };
        (near > 0).then(|| seen as f64 / near as f64)
    }

    /// Mean velocity error of the movers on moving obstacles, m/s: (total, along the
    /// estimate, the true motion across it); `None` without any.
    #[must_use]
    pub fn velocity_errors_m_s(&self) -> Option<(f64, f64, f64)> {
        (self.on_movers > 0).then(|| {
            let n = self.on_movers as f64;
            (
                self.error_sum_m_s / n,
                self.along_sum_m_s / n,
                self.across_sum_m_s / n,
            )
        })
    }
}

/// `true` when `p` lies within [`AUDIT_ON_BODY_M`] of `o`'s footprint.
fn on_body(o: &Obstacle, p: &Point2<f64>) -> bool {
    o.signed_distance_m(p).abs() < AUDIT_ON_BODY_M
}

/// A markdown table of labelled perception audits (e.g. one per preset and method): decisions
/// and those with tracked movers, the seen rate per speed band and over all, the movers'
/// velocity errors and the false movers.
#[must_use]
pub fn perception_audit_table(audits: &[(String, String, PerceptionAudit)]) -> String {
    let percent =
        |r: Option<f64>| r.map_or_else(|| "—".to_owned(), |r| format!("{:.1}", 100.0 * r));
    let mut bands: Vec<String> = Vec::with_capacity(BANDS);
    let mut lower = 0.0;
    for edge in AUDIT_SPEED_BANDS_M_S {
        bands.push(format!("{lower}–{edge}"));
        lower = edge;
    }
    bands.push(format!("≥ {lower}"));
    let mut out = format!(
        "| preset | method | decisions | tracked | near movers | seen % by speed (m/s): {} | seen % | movers on a body | velocity error (m/s): mean / along / across | false movers | decisions with one |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
        bands.join(" / ")
    );
    for (preset, method, a) in audits {
        let by_band: Vec<String> = (0..BANDS).map(|b| percent(a.seen_rate(Some(b)))).collect();
        let errors = a.velocity_errors_m_s().map_or_else(
            || "—".to_owned(),
            |(e, al, ac)| format!("{e:.3} / {al:.3} / {ac:.3}"),
        );
        let _ = writeln!(
            out,
            "| {preset} | {method} | {} | {} | {} | {} | {} | {} | {errors} | {} | {} |",
            a.decisions,
            a.tracked_decisions,
            a.near.iter().sum::<u64>(),
            by_band.join(" / "),
            percent(a.seen_rate(None)),
            a.on_movers,
            a.false_movers,
            a.false_decisions
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::{EvaluationConfig, evaluate};
    use crate::policy::GreedyPolicy;
    use crate::preset::preset_config;
    use crate::shield::Shielded;
    use gasnav_sim::{
        Motion, ObstacleKind, Pose2, RobotModel, Room, Scene, SceneKind, WorldConfig,
    };
    use nalgebra::Vector2;

    /// A 4 x 4 m room with the robot at the origin facing +x, a 0.2 m box driving at
    /// `velocity` with its centre 0.4 m ahead, and a still box far off.
    fn world(velocity: Vector2<f64>) -> World {
        let mover = Obstacle::new_box(
            ObstacleKind::Mover,
            Pose2::new(0.4, 0.0, 0.0),
            0.2,
            0.2,
            0.3,
        )
        .unwrap()
        .with_motion(Motion::ConstantVelocity {
            velocity_m_s: velocity,
        })
        .unwrap();
        let still = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(-1.2, 1.2, 0.0),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        let scene = Scene {
            kind: SceneKind::Dynamic,
            room: Room::new(4.0, 4.0, 2.5).unwrap(),
            obstacles: vec![mover, still],
            start: Pose2::new(0.0, 0.0, 0.0),
            source: Point2::new(1.5, 1.5),
        };
        World::new(RobotModel::burger().unwrap(), scene, WorldConfig::default()).unwrap()
    }

    #[test]
    fn a_seen_mover_counts_in_its_band_with_its_velocity_error() {
        // The box drives at -x at 0.06 m/s and slides along +y at 0.09 m/s (0.108 m/s in
        // all): its near face (x = 0.3) carries the normal velocity (-0.06, 0).
        let w = world(Vector2::new(-0.06, 0.09));
        let face: Vec<_> = (-2..=2)
            .map(|k| {
                (
                    Point2::new(0.3, 0.02 * f64::from(k)),
                    Vector2::new(-0.06, 0.0),
                )
            })
            .collect();
        let mut a = PerceptionAudit::new();
        a.observe(&w, Some(&face));
        assert_eq!((a.decisions, a.tracked_decisions), (1, 1));
        // The third band: 0.1–0.125 m/s.
        assert_eq!(a.near, [0, 0, 1, 0]);
        assert_eq!(a.seen, [0, 0, 1, 0]);
        assert_eq!((a.on_movers, a.false_movers, a.false_decisions), (5, 0, 0));
        let (e, along, across) = a.velocity_errors_m_s().unwrap();
        approx::assert_relative_eq!(e, 0.09, epsilon = 1e-12);
        approx::assert_relative_eq!(along, 0.0, epsilon = 1e-12);
        approx::assert_relative_eq!(across, 0.09, epsilon = 1e-12);
        assert_eq!(a.seen_rate(None), Some(1.0));
    }

    #[test]
    fn an_evaluation_audits_what_the_shield_saw_in_the_dynamic_scene() {
        let mut config = preset_config("sd-4x4-10").unwrap();
        config.lidar.columns = 360;
        config.episode.max_steps = 40;
        let run = |audit_perception| {
            let run = EvaluationConfig {
                seeds: 1,
                episodes_per_seed: 3,
                parallel: false,
                audit_perception,
                ..EvaluationConfig::default()
            };
            let make = || Shielded::new(GreedyPolicy::default(), &config.vfh);
            evaluate(&config, make, &run, &|_| {}).unwrap()
        };
        let (result, plain) = (run(true), run(false));
        // The audit only reads: the episodes are the same without it.
        assert_eq!(result.episodes, plain.episodes);
        assert!(plain.perception.is_none());
        let a = result.perception.unwrap();
        let steps: u64 = result.episodes.iter().map(|e| u64::from(e.steps)).sum();
        assert_eq!((a.decisions, a.tracked_decisions), (steps, steps));
        // Movers came near and were seen, with velocity errors below their speeds.
        assert!(a.near.iter().sum::<u64>() > 0, "{a:?}");
        assert!(a.seen_rate(None).is_some_and(|r| r > 0.0), "{a:?}");
        let (e, along, across) = a.velocity_errors_m_s().unwrap();
        assert!(
            e < 0.15 && along <= e + 1e-12 && across <= e + 1e-12,
            "{a:?}"
        );
    }

    #[test]
    fn a_missed_mover_and_a_false_one_are_counted_as_such() {
        let w = world(Vector2::new(-0.05, 0.0));
        // A mover point on the still box, none on the moving one.
        let false_one = [(Point2::new(-1.3, 1.2), Vector2::new(0.1, 0.0))];
        let mut a = PerceptionAudit::new();
        a.observe(&w, Some(&false_one));
        assert_eq!((a.near, a.seen), ([1, 0, 0, 0], [0, 0, 0, 0]));
        assert_eq!((a.on_movers, a.false_movers, a.false_decisions), (0, 1, 1));
        assert_eq!(a.velocity_errors_m_s(), None);
        assert_eq!(a.seen_rate(Some(0)), Some(0.0));
        assert_eq!(a.seen_rate(Some(1)), None);
        // A policy that tracks no movers is counted as a decision only.
        let mut b = PerceptionAudit::new();
        b.observe(&w, None);
        assert_eq!(
            (b.decisions, b.tracked_decisions, b.near),
            (1, 0, [0; BANDS])
        );
        b.merge(&a);
        assert_eq!(
            (b.decisions, b.tracked_decisions, b.false_movers),
            (2, 1, 1)
        );
        let table = perception_audit_table(&[("sd".into(), "x".into(), b)]);
        assert!(
            table.contains("| sd | x | 2 | 1 | 1 | 0.0 / — / — / — | 0.0 | 0 | — | 1 | 1 |"),
            "{table}"
        );
    }
}
