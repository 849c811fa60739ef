//! Obstacles (upright boxes with any yaw, upright cylinders, wall segments) and their motion,
//! plus the walled room every scene lives in.
//!
//! Every obstacle is an upright prism standing on the floor: a 2D footprint (rectangle or disc)
//! extruded from z = 0 to `height_m`. Moving obstacles follow a [`Motion`]; the world advances them
//! in place and makes them bounce off the walls and each other.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::pose::Pose2;

/// Footprint shape of an upright obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum ObstacleShape {
    /// Rectangle with half extents along the obstacle's own x and y axes (m).
    Box {
        /// Half length along the obstacle x axis (m).
        half_x_m: f64,
        /// Half width along the obstacle y axis (m).
        half_y_m: f64,
    },
    /// Disc (an upright cylinder, e.g. an oil drum).
    Cylinder {
        /// Radius (m).
        radius_m: f64,
    },
}

/// What an obstacle is; used for rendering and scene statistics, not for physics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ObstacleKind {
    /// Wooden box (S_r, S_c, S_m).
    WoodenBox,
    /// Cardboard box (S_m).
    CardboardBox,
    /// Oil drum (S_m).
    OilDrum,
    /// Interior wall segment (a thin, tall box).
    Wall,
    /// A moving object (S_d).
    Mover,
}

impl ObstacleKind {
    /// Lower-case name (`wooden_box`, `cardboard_box`, `oil_drum`, `wall`, `mover`), as in CSV
    /// files.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::WoodenBox => "wooden_box",
            Self::CardboardBox => "cardboard_box",
            Self::OilDrum => "oil_drum",
            Self::Wall => "wall",
            Self::Mover => "mover",
        }
    }
}

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Motion {
    /// Does not move.
    Static,
    /// Constant velocity in `map` (m/s); reflected on contact with walls or other obstacles.
    ConstantVelocity {
        /// Velocity in `map` (m/s).
        velocity_m_s: Vector2<f64>,
    },
    /// Drives through `points` in order at `speed_m_s`, looping; waits while blocked.
    Waypoints {
        /// Waypoints in `map` (m); at least one.
        points: Vec<Point2<f64>>,
        /// Travel speed (m/s).
        speed_m_s: f64,
        /// Index of the waypoint currently driven to.
        next: usize,
    },
}

/// An upright prism obstacle standing on the floor.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// What the obstacle is.
    pub kind: ObstacleKind,
    /// Footprint shape.
    pub shape: ObstacleShape,
    /// Pose of the footprint centre in `map` (yaw rotates boxes; ignored by cylinders).
    pub pose: Pose2,
    /// Height of the top face above the floor (m).
    pub height_m: f64,
    /// Motion model.
    pub motion: Motion,
}

impl Obstacle {
    /// A static upright box of full size `size_x_m` x `size_y_m` x `height_m`.
    ///
    /// # Errors
    /// [`SimError::InvalidObstacle`] for non-positive or non-finite sizes or a non-finite pose.
    pub fn new_box(
        kind: ObstacleKind,
        pose: Pose2,
        size_x_m: f64,
        size_y_m: f64,
        height_m: f64,
    ) -> Result<Self> {
        let o = Self {
            kind,
            shape: ObstacleShape::Box {
                half_x_m: 0.5 * size_x_m,
                half_y_m: 0.5 * size_y_m,
            },
            pose,
            height_m,
            motion: Motion::Static,
        };
        o.validate()?;
        Ok(o)
    }

    /// A static upright cylinder.
    ///
    /// # Errors
    /// [`SimError::InvalidObstacle`] for non-positive or non-finite sizes or a non-finite centre.
    pub fn new_cylinder(
        kind: ObstacleKind,
        center: Point2<f64>,
        radius_m: f64,
        height_m: f64,
    ) -> Result<Self> {
        let o = Self {
            kind,
            shape: ObstacleShape::Cylinder { radius_m },
            pose: Pose2::new(center.x, center.y, 0.0),
            height_m,
            motion: Motion::Static,
        };
        o.validate()?;
        Ok(o)
    }

    /// Returns the obstacle with motion model `motion`.
    ///
    /// # Errors
    /// [`SimError::InvalidObstacle`] for a non-finite velocity, empty waypoints or a bad speed.
    pub fn with_motion(mut self, motion: Motion) -> Result<Self> {
        self.motion = motion;
        self.validate()?;
        Ok(self)
    }

    /// Checks sizes, pose and motion.
    ///
    /// # Errors
    /// [`SimError::InvalidObstacle`] describing the first problem found.
    pub fn validate(&self) -> Result<()> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        let sizes_ok = match self.shape {
            ObstacleShape::Box { half_x_m, half_y_m } => ok(half_x_m) && ok(half_y_m),
            ObstacleShape::Cylinder { radius_m } => ok(radius_m),
        };
        if !sizes_ok || !ok(self.height_m) {
            return Err(SimError::InvalidObstacle(format!(
                "sizes must be positive and finite: {:?}, height {}",
                self.shape, self.height_m
            )));
        }
        if !self.pose.is_finite() {
            return Err(SimError::InvalidObstacle("non-finite pose".into()));
        }
        match &self.motion {
            Motion::Static => {}
            Motion::ConstantVelocity { velocity_m_s } => {
                if !(velocity_m_s.x.is_finite() && velocity_m_s.y.is_finite()) {
                    return Err(SimError::InvalidObstacle("non-finite velocity".into()));
                }
            }
            Motion::Waypoints {
                points,
                speed_m_s,
                next,
            } => {
                if points.is_empty() || *next >= points.len() {
                    return Err(SimError::InvalidObstacle(
                        "waypoints must be non-empty and `next` in range".into(),
                    ));
                }
                if !ok(*speed_m_s) || points.iter().any(|p| !(p.x.is_finite() && p.y.is_finite())) {
                    return Err(SimError::InvalidObstacle(
                        "waypoint speed must be positive, points finite".into(),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Whether the obstacle moves.
    #[must_use]
    pub fn is_moving(&self) -> bool {
        !matches!(self.motion, Motion::Static)
    }

    /// The velocity the obstacle is driving at now (m/s, `map`): its constant velocity, the
    /// speed towards its next waypoint (zero on it), or zero when still. A mover blocked by
    /// another body keeps its velocity here; the world holds it in place.
    #[must_use]
    pub fn velocity_m_s(&self) -> Vector2<f64> {
        match &self.motion {
            Motion::Static => Vector2::zeros(),
            Motion::ConstantVelocity { velocity_m_s } => *velocity_m_s,
            Motion::Waypoints {
                points,
                speed_m_s,
                next,
            } => {
                let to_goal = points
                    .get(*next)
                    .map_or_else(Vector2::zeros, |g| g - self.pose.position());
                let dist = to_goal.norm();
                if dist > 1e-12 {
                    to_goal * (speed_m_s / dist)
                } else {
                    Vector2::zeros()
                }
            }
        }
    }

    /// Radius of the footprint's circumscribed circle about its centre (m).
    #[must_use]
    pub fn bounding_radius_m(&self) -> f64 {
        match self.shape {
            ObstacleShape::Box { half_x_m, half_y_m } => half_x_m.hypot(half_y_m),
            ObstacleShape::Cylinder { radius_m } => radius_m,
        }
    }

    /// Footprint area (m^2).
    #[must_use]
    pub fn footprint_area_m2(&self) -> f64 {
        match self.shape {
            ObstacleShape::Box { half_x_m, half_y_m } => 4.0 * half_x_m * half_y_m,
            ObstacleShape::Cylinder { radius_m } => std::f64::consts::PI * radius_m * radius_m,
        }
    }

    /// Signed 2D distance from `p` (map, m) to the footprint: negative inside.
    #[must_use]
    pub fn signed_distance_m(&self, p: &Point2<f64>) -> f64 {
        let d = p - self.pose.position();
        match self.shape {
            ObstacleShape::Cylinder { radius_m } => d.norm() - radius_m,
            ObstacleShape::Box { half_x_m, half_y_m } => {
                let (s, c) = self.pose.yaw_rad.sin_cos();
                let lx = (c * d.x + s * d.y).abs() - half_x_m;
                let ly = (-s * d.x + c * d.y).abs() - half_y_m;
                let outside = Vector2::new(lx.max(0.0), ly.max(0.0)).norm();
                outside + lx.max(ly).min(0.0)
            }
        }
    }

    /// Entry and exit distances of the 2D ray `origin + t dir` (`dir` a unit vector) through the
    /// footprint, with `t_exit > max(t_entry, 0)`, or `None` when the ray misses.
    #[must_use]
    #[cfg(test)]
    pub(crate) fn ray_interval(
        &self,
        origin: &Point2<f64>,
        dir: &Vector2<f64>,
    ) -> Option<(f64, f64)> {
        self.ray_interval_with(self.pose.yaw_rad.sin_cos(), origin, dir)
    }

    /// [`Obstacle::ray_interval`] with the yaw's `(sin, cos)` precomputed.
    #[cfg(test)]
    pub(crate) fn ray_interval_with(
        &self,
        yaw_sin_cos: (f64, f64),
        origin: &Point2<f64>,
        dir: &Vector2<f64>,
    ) -> Option<(f64, f64)> {
        self.rays_from(yaw_sin_cos, origin).interval(dir)
    }

    /// The per-origin constants of [`Obstacle::ray_interval`] for many rays from `origin`
    /// (the yaw's `(sin, cos)` given): [`FootprintRays::interval`] then gives the same bits
    /// as `ray_interval` for each direction.
    pub(crate) fn rays_from(&self, (s, c): (f64, f64), origin: &Point2<f64>) -> FootprintRays {
        let d = origin - self.pose.position();
        match self.shape {
            ObstacleShape::Cylinder { radius_m } => FootprintRays::Cylinder {
                d,
                c: d.norm_squared() - radius_m * radius_m,
            },
            ObstacleShape::Box { half_x_m, half_y_m } => FootprintRays::Box {
                sin_cos: (s, c),
                o: [c * d.x + s * d.y, -s * d.x + c * d.y],
                h: [half_x_m, half_y_m],
            },
        }
    }
}

/// Rays from one origin against one footprint: the direction-independent part of the 2D
/// ray-footprint intersection, computed once per obstacle and scan.
#[derive(Debug, Clone, Copy)]
pub(crate) enum FootprintRays {
    /// Cylinder: origin minus centre `d` and `|d|^2 - radius^2`.
    Cylinder { d: Vector2<f64>, c: f64 },
    /// Box: the yaw's `(sin, cos)`, the origin in the box frame and the half extents.
    Box {
        sin_cos: (f64, f64),
        o: [f64; 2],
        h: [f64; 2],
    },
}

impl FootprintRays {
    /// Entry and exit distances of the ray along the unit vector `dir`, with
    /// `t_exit > max(t_entry, 0)`, or `None` when it misses.
    #[inline]
    pub(crate) fn interval(&self, dir: &Vector2<f64>) -> Option<(f64, f64)> {
        match *self {
            Self::Cylinder { d, c } => {
                let b = d.dot(dir);
                let disc = b * b - c;
                if disc < 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                let (t0, t1) = (-b - sq, -b + sq);
                (t1 > 0.0).then_some((t0, t1))
            }
            Self::Box {
                sin_cos: (s, c),
                o,
                h,
            } => {
                let v = [c * dir.x + s * dir.y, -s * dir.x + c * dir.y];
                let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
                for k in 0..2 {
                    if v[k].abs() < 1e-15 {
                        if o[k].abs() > h[k] {
                            return None;
                        }
                    } else {
                        let inv = 1.0 / v[k];
                        let (a, b) = ((-h[k] - o[k]) * inv, (h[k] - o[k]) * inv);
                        let (a, b) = if a < b { (a, b) } else { (b, a) };
                        t0 = t0.max(a);
                        t1 = t1.min(b);
                    }
                }
                (t1 >= t0 && t1 > 0.0).then_some((t0, t1))
            }
        }
    }
}

/// A rectangular walled room centred on the `map` origin, walls from the floor to the ceiling.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Room {
    /// Inner size along map x (m).
    pub size_x_m: f64,
    /// Inner size along map y (m).
    pub size_y_m: f64,
    /// Height of walls and ceiling above the floor (m).
    pub height_m: f64,
}

impl Room {
    /// A room of inner size `size_x_m` x `size_y_m` and height `height_m`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for non-positive or non-finite sizes.
    pub fn new(size_x_m: f64, size_y_m: f64, height_m: f64) -> Result<Self> {
        for (field, value) in [
            ("size_x_m", size_x_m),
            ("size_y_m", size_y_m),
            ("height_m", height_m),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(SimError::InvalidConfig {
                    field,
                    value,
                    reason: "room sizes must be positive and finite",
                });
            }
        }
        Ok(Self {
            size_x_m,
            size_y_m,
            height_m,
        })
    }

    /// Minimum inner corner (m).
    #[must_use]
    pub fn min(&self) -> Point2<f64> {
        Point2::new(-0.5 * self.size_x_m, -0.5 * self.size_y_m)
    }

    /// Maximum inner corner (m).
    #[must_use]
    pub fn max(&self) -> Point2<f64> {
        Point2::new(0.5 * self.size_x_m, 0.5 * self.size_y_m)
    }

    /// Distance from `p` to the nearest wall; negative outside the room (m).
    #[must_use]
    pub fn wall_distance_m(&self, p: &Point2<f64>) -> f64 {
        let hx = 0.5 * self.size_x_m;
        let hy = 0.5 * self.size_y_m;
        (hx - p.x.abs()).min(hy - p.y.abs())
    }

    /// Distance along the unit 2D ray from `origin` (inside) to the wall it exits through (m).
    #[must_use]
    pub(crate) fn exit_distance_m(&self, origin: &Point2<f64>, dir: &Vector2<f64>) -> f64 {
        let (lo, hi) = (self.min(), self.max());
        let tx = if dir.x > 1e-15 {
            (hi.x - origin.x) / dir.x
        } else if dir.x < -1e-15 {
            (lo.x - origin.x) / dir.x
        } else {
            f64::INFINITY
        };
        let ty = if dir.y > 1e-15 {
            (hi.y - origin.y) / dir.y
        } else if dir.y < -1e-15 {
            (lo.y - origin.y) / dir.y
        } else {
            f64::INFINITY
        };
        tx.min(ty).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn signed_distance_of_rotated_box() {
        let b = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(1.0, 0.0, std::f64::consts::FRAC_PI_4),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        // Corner of the rotated square points along +x at distance 0.1*sqrt(2).
        assert_relative_eq!(
            b.signed_distance_m(&Point2::new(1.5, 0.0)),
            0.5 - 0.1 * 2f64.sqrt(),
            epsilon = 1e-12
        );
        assert_relative_eq!(
            b.signed_distance_m(&Point2::new(1.0, 0.0)),
            -0.1,
            epsilon = 1e-12
        );
    }

    #[test]
    fn ray_hits_box_and_cylinder_at_hand_computed_distances() {
        let b = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(2.0, 0.0, 0.0),
            0.2,
            0.4,
            0.3,
        )
        .unwrap();
        let (t0, t1) = b.ray_interval(&Point2::origin(), &Vector2::x()).unwrap();
        assert_relative_eq!(t0, 1.9, epsilon = 1e-12);
        assert_relative_eq!(t1, 2.1, epsilon = 1e-12);
        assert!(b.ray_interval(&Point2::origin(), &Vector2::y()).is_none());
        let c =
            Obstacle::new_cylinder(ObstacleKind::OilDrum, Point2::new(0.0, 3.0), 0.3, 0.9).unwrap();
        let (t0, _) = c.ray_interval(&Point2::origin(), &Vector2::y()).unwrap();
        assert_relative_eq!(t0, 2.7, epsilon = 1e-12);
        assert!(c.ray_interval(&Point2::origin(), &-Vector2::y()).is_none());
    }

    #[test]
    fn invalid_obstacles_are_rejected() {
        assert!(
            Obstacle::new_box(
                ObstacleKind::WoodenBox,
                Pose2::new(0.0, 0.0, 0.0),
                -0.2,
                0.2,
                0.3
            )
            .is_err()
        );
        assert!(
            Obstacle::new_cylinder(ObstacleKind::OilDrum, Point2::new(f64::NAN, 0.0), 0.2, 0.3)
                .is_err()
        );
        let o = Obstacle::new_cylinder(ObstacleKind::OilDrum, Point2::origin(), 0.2, 0.3).unwrap();
        assert!(
            o.with_motion(Motion::Waypoints {
                points: vec![],
                speed_m_s: 1.0,
                next: 0
            })
            .is_err()
        );
    }

    #[test]
    fn kind_names_are_distinct() {
        let kinds = [
            ObstacleKind::WoodenBox,
            ObstacleKind::CardboardBox,
            ObstacleKind::OilDrum,
            ObstacleKind::Wall,
            ObstacleKind::Mover,
        ];
        let names: std::collections::HashSet<&str> = kinds.iter().map(|k| k.as_str()).collect();
        assert_eq!(names.len(), kinds.len());
        assert_eq!(ObstacleKind::OilDrum.as_str(), "oil_drum");
    }

    #[test]
    fn velocity_is_the_motion_now() {
        let still =
            Obstacle::new_cylinder(ObstacleKind::OilDrum, Point2::origin(), 0.2, 0.3).unwrap();
        assert_eq!(still.velocity_m_s(), Vector2::zeros());
        let v = Vector2::new(0.1, -0.05);
        let cv = still
            .clone()
            .with_motion(Motion::ConstantVelocity { velocity_m_s: v })
            .unwrap();
        assert_eq!(cv.velocity_m_s(), v);
        let wp = still
            .with_motion(Motion::Waypoints {
                points: vec![Point2::new(0.0, 2.0), Point2::origin()],
                speed_m_s: 0.3,
                next: 0,
            })
            .unwrap();
        assert_relative_eq!(wp.velocity_m_s(), Vector2::new(0.0, 0.3), epsilon = 1e-12);
        let on_goal = wp
            .with_motion(Motion::Waypoints {
                points: vec![Point2::origin()],
                speed_m_s: 0.3,
                next: 0,
            })
            .unwrap();
        assert_eq!(on_goal.velocity_m_s(), Vector2::zeros());
    }

    #[test]
    fn room_exit_distance() {
        let r = Room::new(4.0, 4.0, 2.5).unwrap();
        assert_relative_eq!(
            r.exit_distance_m(&Point2::new(1.0, 0.0), &Vector2::x()),
            1.0
        );
        let d = Vector2::new(1.0, 1.0).normalize();
        assert_relative_eq!(
            r.exit_distance_m(&Point2::origin(), &d),
            2.0 * 2f64.sqrt(),
            epsilon = 1e-12
        );
        assert!(Room::new(0.0, 1.0, 1.0).is_err());
    }
}
