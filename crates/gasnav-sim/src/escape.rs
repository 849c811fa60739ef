//! Whether a robot can leave a start pose with the paper's actions ([`EscapeCheck`]).
//!
//! None of the paper's actions reverses, and each turn pivots the robot about a wheel, so its
//! back sweeps a circle about twice its half-width: a start on a free cell of the generator's grid (inflated by the
//! half-width, [`SceneConfig::robot_radius_m`](crate::SceneConfig::robot_radius_m)) can still be
//! a pocket that no sequence of actions leaves. [`EscapeCheck::can_leave`] searches breadth
//! first over whole control periods of `Forward`, `TurnLeft` and `TurnRight`, each checked for
//! contact at the world's collision sub-steps exactly as [`World::step`](crate::World::step)
//! checks it, with the obstacles where they are at the start. The robot has left when it
//! reaches a pose [`LEAVE_DISTANCE_M`] from the start, or one where it can turn a full circle
//! about a wheel. Poses are merged on a 1 cm x 1 cm x 3 degree lattice
//! ([`Pose2::search_cell`](crate::Pose2::search_cell)) and the search visits at most
//! [`MAX_POSES`] of them, so every check is bounded; a search that runs out answers "cannot
//! leave".

use std::collections::{HashSet, VecDeque};

use crate::action::Action;
use crate::drive::{BodyVelocity, integrate_unicycle};
use crate::error::{Result, SimError};
use crate::geometry;
use crate::obstacle::{Obstacle, Room};
use crate::pose::Pose2;
use crate::robot::{Footprint, RobotModel};
use crate::world::WorldConfig;

/// Distance from the start at which the robot has left it, m.
pub const LEAVE_DISTANCE_M: f64 = 0.5;

/// Most distinct poses one search visits.
pub const MAX_POSES: usize = 20_000;

/// The moving actions the search tries, in this order.
const MOVES: [Action; 3] = [Action::Forward, Action::TurnLeft, Action::TurnRight];

/// Decides whether a robot can leave a start pose (see the module docs).
#[derive(Debug, Clone)]
pub struct EscapeCheck {
    footprint: Footprint,
    /// Body velocities of [`MOVES`].
    moves: [BodyVelocity; 3],
    period_s: f64,
    substeps: usize,
    max_steps: usize,
}

impl EscapeCheck {
    /// A check for `robot` stepped as `world` steps it, searching at most `max_steps` control
    /// periods deep.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a bad `world` or `max_steps = 0`.
    pub fn new(robot: &RobotModel, world: &WorldConfig, max_steps: usize) -> Result<Self> {
        world.validate()?;
        if max_steps == 0 {
            return Err(SimError::InvalidConfig {
                field: "max_steps",
                value: 0.0,
                reason: "the escape search needs at least one step",
            });
        }
        Ok(Self {
            footprint: robot.footprint,
            moves: MOVES.map(|a| BodyVelocity::from_wheels(robot, a.wheel_speeds())),
            period_s: world.control_period_s,
            substeps: world.collision_substeps,
            max_steps,
        })
    }

    /// Whether some sequence of at most `max_steps` moving actions takes the robot from `start`
    /// to a pose [`LEAVE_DISTANCE_M`] away, or to one where it can turn a full circle, without
    /// touching a wall or one of `obstacles` (held where they are). A start that already allows
    /// a full circle can be left.
    #[must_use]
    pub fn can_leave(&self, room: &Room, obstacles: &[Obstacle], start: &Pose2) -> bool {
        if geometry::in_contact(&self.footprint, start, room, obstacles) {
            return false;
        }
        if self.can_turn_full_circle(room, obstacles, start) {
            return true;
        }
        let mut seen = HashSet::from([start.search_cell()]);
        let mut queue = VecDeque::from([(*start, 0usize)]);
        while let Some((pose, depth)) = queue.pop_front() {
            if depth >= self.max_steps {
                continue;
            }
            for vel in self.moves {
                let Some(next) = self.step(room, obstacles, &pose, vel) else {
                    continue;
                };
                if (next.position() - start.position()).norm() >= LEAVE_DISTANCE_M
                    || self.can_turn_full_circle(room, obstacles, &next)
                {
                    return true;
                }
                if seen.len() < MAX_POSES && seen.insert(next.search_cell()) {
                    queue.push_back((next, depth + 1));
                }
            }
        }
        false
    }

    /// Whether one of the turns can sweep a full circle from `pose` without contact, checked
    /// at the world's sub-step spacing.
    #[must_use]
    pub fn can_turn_full_circle(&self, room: &Room, obstacles: &[Obstacle], pose: &Pose2) -> bool {
        let dt = self.period_s / self.substeps as f64;
        self.moves
            .iter()
            .filter(|v| v.angular_rad_s != 0.0)
            .any(|&vel| {
                let full_s = std::f64::consts::TAU / vel.angular_rad_s.abs();
                let n = (full_s / dt).ceil() as usize;
                (1..=n).all(|k| {
                    let at = integrate_unicycle(pose, vel, full_s * k as f64 / n as f64);
                    !geometry::in_contact(&self.footprint, &at, room, obstacles)
                })
            })
    }

    /// The pose after one control period of `vel` from `pose`, if no sub-step touches anything.
    fn step(
        &self,
        room: &Room,
        obstacles: &[Obstacle],
        pose: &Pose2,
        vel: BodyVelocity,
    ) -> Option<Pose2> {
        let dt = self.period_s / self.substeps as f64;
        let mut at = *pose;
        for _ in 0..self.substeps {
            at = integrate_unicycle(&at, vel, dt);
            if geometry::in_contact(&self.footprint, &at, room, obstacles) {
                return None;
            }
        }
        Some(at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::ObstacleKind;

    fn check() -> EscapeCheck {
        EscapeCheck::new(&RobotModel::burger().unwrap(), &WorldConfig::default(), 30).unwrap()
    }

    fn boxed(x: f64, y: f64, sx: f64, sy: f64) -> Obstacle {
        Obstacle::new_box(ObstacleKind::WoodenBox, Pose2::new(x, y, 0.0), sx, sy, 0.3).unwrap()
    }

    #[test]
    fn an_open_room_and_a_wall_alongside_can_be_left_but_not_a_wall_ahead() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let c = check();
        let start = Pose2::new(0.0, 0.0, 0.0);
        assert!(c.can_turn_full_circle(&room, &[], &start));
        assert!(c.can_leave(&room, &[], &start));
        let fp = RobotModel::burger().unwrap().footprint;
        // A long wall 2 cm to the right: no full circle about either wheel, but driving along it
        // leaves.
        let alongside = [boxed(0.0, fp.min_y_m - 0.02 - 0.1, 3.0, 0.2)];
        assert!(!c.can_turn_full_circle(&room, &alongside, &start));
        assert!(c.can_leave(&room, &alongside, &start));
        // A long wall 11 cm ahead: each pivot swings a front corner ~0.17 m forward before the
        // robot is parallel, and every forward step brings it closer: a trap without reversing.
        let ahead = [boxed(fp.max_x_m + 0.11 + 0.1, 0.0, 0.2, 1.5)];
        assert!(!c.can_leave(&room, &ahead, &start));
    }

    #[test]
    fn a_pocket_that_fits_the_robot_but_not_its_pivot_cannot_be_left() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let c = check();
        let start = Pose2::new(0.0, 0.0, 0.0);
        let fp = RobotModel::burger().unwrap().footprint;
        // Walls of boxes 2 cm beyond the footprint on all four sides.
        let gap = 0.02;
        let pocket = [
            boxed(fp.max_x_m + gap + 0.1, 0.0, 0.2, 1.0),
            boxed(fp.min_x_m - gap - 0.1, 0.0, 0.2, 1.0),
            boxed(0.0, fp.max_y_m + gap + 0.1, 0.4, 0.2),
            boxed(0.0, fp.min_y_m - gap - 0.1, 0.4, 0.2),
        ];
        assert!(!geometry::in_contact(&fp, &start, &room, &pocket));
        assert!(!c.can_leave(&room, &pocket, &start));
        // Opened at the front, it can be left by driving out.
        assert!(c.can_leave(&room, &pocket[1..], &start));
        // A start in contact cannot be left.
        let on_box = [boxed(0.0, 0.0, 0.2, 0.2)];
        assert!(!c.can_leave(&room, &on_box, &start));
    }

    #[test]
    fn zero_steps_is_an_error() {
        let err = EscapeCheck::new(&RobotModel::burger().unwrap(), &WorldConfig::default(), 0)
            .unwrap_err();
        assert!(
            matches!(
                err,
                SimError::InvalidConfig {
                    field: "max_steps",
                    ..
                }
            ),
            "{err}"
        );
    }
}
