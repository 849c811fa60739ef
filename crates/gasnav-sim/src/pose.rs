//! Planar robot pose in the `map` frame and angle wrapping.

use nalgebra::{Isometry2, Isometry3, Point2, Translation3, UnitQuaternion, Vector2};
use serde::{Deserialize, Serialize};

/// Wraps an angle (rad) to (-pi, pi].
#[must_use]
pub fn wrap_angle(angle_rad: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut a = angle_rad.rem_euclid(two_pi); // [0, 2pi)
    if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

/// Pose of the robot's `base_footprint` in the `map` frame: position on the floor and heading.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose2 {
    /// x position in `map` (m).
    pub x_m: f64,
    /// y position in `map` (m).
    pub y_m: f64,
    /// Heading about z, counter-clockwise from the map x axis (rad, wrapped to (-pi, pi]).
    pub yaw_rad: f64,
}

/// Position cell of [`Pose2::search_cell`], m.
const SEARCH_CELL_M: f64 = 0.01;
/// Heading cell of [`Pose2::search_cell`], rad (3 degrees).
const SEARCH_CELL_RAD: f64 = 3.0 * std::f64::consts::PI / 180.0;

impl Pose2 {
    /// The cell of a 1 cm x 1 cm x 3 degree lattice holding this pose: searches over action
    /// sequences (gasnav-sim's `EscapeCheck`, gasnav-task's planned escape) merge the poses of
    /// one cell.
    #[must_use]
    pub fn search_cell(&self) -> (i64, i64, i64) {
        (
            (self.x_m / SEARCH_CELL_M).round() as i64,
            (self.y_m / SEARCH_CELL_M).round() as i64,
            (self.yaw_rad / SEARCH_CELL_RAD).round() as i64,
        )
    }

    /// Creates a pose; the heading is wrapped to (-pi, pi].
    #[must_use]
    pub fn new(x_m: f64, y_m: f64, yaw_rad: f64) -> Self {
        Self {
            x_m,
            y_m,
            yaw_rad: wrap_angle(yaw_rad),
        }
    }

    /// Position as a point in `map` (m).
    #[must_use]
    pub fn position(&self) -> Point2<f64> {
        Point2::new(self.x_m, self.y_m)
    }

    /// Unit heading vector in `map`.
    #[must_use]
    pub fn heading(&self) -> Vector2<f64> {
        Vector2::new(self.yaw_rad.cos(), self.yaw_rad.sin())
    }

    /// `map_from_base` as a 2D isometry.
    #[must_use]
    pub fn to_isometry2(&self) -> Isometry2<f64> {
        Isometry2::new(Vector2::new(self.x_m, self.y_m), self.yaw_rad)
    }

    /// `map_from_base_footprint` as a 3D isometry (z = 0, rotation about z only).
    #[must_use]
    pub fn to_isometry3(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x_m, self.y_m, 0.0),
            UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), self.yaw_rad),
        )
    }

    /// Pose from a 2D isometry (heading wrapped).
    #[must_use]
    pub fn from_isometry2(iso: &Isometry2<f64>) -> Self {
        Self::new(iso.translation.x, iso.translation.y, iso.rotation.angle())
    }

    /// Whether all components are finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite() && self.yaw_rad.is_finite()
    }

    /// A point given in the robot's `base_footprint` frame, expressed in `map`.
    #[must_use]
    pub fn transform_point(&self, p_base: &Point2<f64>) -> Point2<f64> {
        let (s, c) = self.yaw_rad.sin_cos();
        Point2::new(
            self.x_m + c * p_base.x - s * p_base.y,
            self.y_m + s * p_base.x + c * p_base.y,
        )
    }
}

impl From<Pose2> for Isometry2<f64> {
    fn from(p: Pose2) -> Self {
        p.to_isometry2()
    }
}

impl From<Pose2> for Isometry3<f64> {
    fn from(p: Pose2) -> Self {
        p.to_isometry3()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_is_half_open_at_minus_pi() {
        assert_relative_eq!(wrap_angle(PI), PI);
        assert_relative_eq!(wrap_angle(-PI), PI);
        assert_relative_eq!(wrap_angle(3.0 * PI / 2.0), -PI / 2.0, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(-7.0), -7.0 + 2.0 * PI, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(0.3), 0.3);
    }

    #[test]
    fn isometry_conversions_agree() {
        let p = Pose2::new(1.0, -2.0, 0.7);
        let q = Point2::new(0.5, 0.25);
        let via_iso = p.to_isometry2() * q;
        let direct = p.transform_point(&q);
        assert_relative_eq!(via_iso, direct, epsilon = 1e-12);
        let iso3 = p.to_isometry3() * nalgebra::Point3::new(q.x, q.y, 0.3);
        assert_relative_eq!(iso3.x, direct.x, epsilon = 1e-12);
        assert_relative_eq!(iso3.y, direct.y, epsilon = 1e-12);
        assert_relative_eq!(iso3.z, 0.3, epsilon = 1e-12);
        let back = Pose2::from_isometry2(&p.to_isometry2());
        assert_relative_eq!(back.yaw_rad, 0.7, epsilon = 1e-12);
    }
}
