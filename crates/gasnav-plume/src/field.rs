//! The [`ConcentrationField`] trait every model implements, and the 2D domain bounds type.
//!
//! A field answers `C(p, t)`: the gas concentration at a point `p` of the `map` frame (m,
//! REP-103: x forward, y left, z up) at the field's current time `t` (s). Steady models
//! ignore time; time-varying ones (the filament model) move forward with
//! [`advance`](ConcentrationField::advance). Concentration units are the model's own
//! (arbitrary units unless the model says otherwise) and are always `>= 0`.

use nalgebra::{Point2, Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{PlumeError, Result, check_finite};

/// A gas concentration field `C(p, t) >= 0` over the `map` frame.
///
/// The trait is object safe: store a `Box<dyn ConcentrationField + Send>` to pick the
/// model at run time. Queries take `&self` and never fail: outside a model's domain the
/// model documents what it returns (usually 0 or the nearest value); NaN coordinates
/// return 0.
pub trait ConcentrationField {
    /// Concentration at `point_m` (map frame, m) at the current time [`time_s`](Self::time_s).
    fn concentration(&self, point_m: &Point3<f64>) -> f64;

    /// Moves the field's clock forward by `dt_s` seconds (and evolves time-varying models).
    ///
    /// Steady models only advance their clock. `dt_s` must be finite and `>= 0`.
    ///
    /// # Errors
    /// [`PlumeError::Negative`] when `dt_s` is negative or not finite.
    fn advance(&mut self, dt_s: f64) -> Result<()>;

    /// The field's current time (s since it was built or reset).
    fn time_s(&self) -> f64;

    /// Position of the gas source (map frame, m).
    fn source_position(&self) -> Point3<f64>;

    /// The largest concentration the field can take, when the model knows it in closed form
    /// (e.g. the Gaussian source's peak at the source). `None` when it is not known.
    fn peak_concentration(&self) -> Option<f64> {
        None
    }

    /// Mean wind at `point_m` (map frame, m/s), for models that carry a wind field.
    fn wind_at(&self, point_m: &Point3<f64>) -> Option<Vector3<f64>> {
        let _ = point_m;
        None
    }
}

impl<F: ConcentrationField + ?Sized> ConcentrationField for Box<F> {
    fn concentration(&self, point_m: &Point3<f64>) -> f64 {
        (**self).concentration(point_m)
    }
    fn advance(&mut self, dt_s: f64) -> Result<()> {
        (**self).advance(dt_s)
    }
    fn time_s(&self) -> f64 {
        (**self).time_s()
    }
    fn source_position(&self) -> Point3<f64> {
        (**self).source_position()
    }
    fn peak_concentration(&self) -> Option<f64> {
        (**self).peak_concentration()
    }
    fn wind_at(&self, point_m: &Point3<f64>) -> Option<Vector3<f64>> {
        (**self).wind_at(point_m)
    }
}

/// Validates a time step for [`ConcentrationField::advance`].
pub(crate) fn check_dt(dt_s: f64) -> Result<()> {
    crate::error::check_non_negative("dt_s", dt_s)
}

/// An axis-aligned rectangle of the `map` frame's xy plane (m): the domain of bounded models.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bounds2 {
    /// Lower-left corner (m): smallest x and y.
    pub min_m: Point2<f64>,
    /// Upper-right corner (m): largest x and y.
    pub max_m: Point2<f64>,
}

impl Bounds2 {
    /// Builds bounds from two corners.
    ///
    /// # Errors
    /// [`PlumeError::NotFinite`] for non-finite corners, [`PlumeError::InvalidConfig`] when
    /// `max_m` is not strictly above `min_m` on both axes.
    pub fn new(min_m: Point2<f64>, max_m: Point2<f64>) -> Result<Self> {
        let b = Self { min_m, max_m };
        b.validate()?;
        Ok(b)
    }

    /// Checks the corners are finite and ordered.
    ///
    /// # Errors
    /// As [`Bounds2::new`].
    pub fn validate(&self) -> Result<()> {
        for v in [self.min_m.x, self.min_m.y, self.max_m.x, self.max_m.y] {
            check_finite("bounds corner (m)", v)?;
        }
        if self.max_m.x <= self.min_m.x || self.max_m.y <= self.min_m.y {
            return Err(PlumeError::InvalidConfig(format!(
                "bounds max ({}, {}) must exceed min ({}, {}) on both axes",
                self.max_m.x, self.max_m.y, self.min_m.x, self.min_m.y
            )));
        }
        Ok(())
    }

    /// Width along x (m).
    #[must_use]
    pub fn width_m(&self) -> f64 {
        self.max_m.x - self.min_m.x
    }

    /// Height along y (m).
    #[must_use]
    pub fn height_m(&self) -> f64 {
        self.max_m.y - self.min_m.y
    }

    /// `true` when `(x_m, y_m)` lies inside or on the boundary.
    #[must_use]
    pub fn contains(&self, x_m: f64, y_m: f64) -> bool {
        x_m >= self.min_m.x && x_m <= self.max_m.x && y_m >= self.min_m.y && y_m <= self.max_m.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_reject_inverted_and_nan() {
        assert!(Bounds2::new(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0)).is_ok());
        assert!(Bounds2::new(Point2::new(1.0, 0.0), Point2::new(1.0, 1.0)).is_err());
        assert!(Bounds2::new(Point2::new(f64::NAN, 0.0), Point2::new(1.0, 1.0)).is_err());
        let b = Bounds2::new(Point2::new(-1.0, -2.0), Point2::new(3.0, 2.0)).unwrap();
        assert!(b.contains(0.0, 0.0) && !b.contains(3.1, 0.0));
        assert_eq!(b.width_m(), 4.0);
        assert_eq!(b.height_m(), 4.0);
    }

    #[test]
    fn check_dt_rejects_negative() {
        assert!(check_dt(-0.1).is_err());
        assert!(check_dt(f64::NAN).is_err());
        assert!(check_dt(0.0).is_ok());
    }
}
