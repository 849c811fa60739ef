//! What an expert sees: the robot pose, C(t), the ring samples C_e(t), optionally wind.
//!
//! Everything is in the `map` frame (REP-103: x forward, y left, z up), metres, radians. The paper
//! (Sec. III) assumes the robot reads the concentration C(t) at its position p(t) and the
//! concentrations C_e(t) = [C_e1, ..., C_eN] at N locations within L_c of it; the gas does not vary
//! with height, so the experts work in the plane.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::{ExpertError, Result};

/// One concentration sample C_ei taken at a known position near the robot (the paper's ring).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RingSample {
    /// Where the sample was taken, `map` frame, m.
    pub position: Point2<f64>,
    /// Concentration read there, in the field's unit (>= 0).
    pub concentration: f64,
}

impl RingSample {
    /// A sample at `position` (m, `map`) reading `concentration`.
    #[must_use]
    pub const fn new(position: Point2<f64>, concentration: f64) -> Self {
        Self {
            position,
            concentration,
        }
    }
}

/// Axis-aligned rectangle, `map` frame, that goals are clamped into (e.g. a room inside its walls).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchArea {
    min: Point2<f64>,
    max: Point2<f64>,
}

impl SearchArea {
    /// The rectangle `[min.x, max.x] x [min.y, max.y]`, m.
    ///
    /// # Errors
    /// [`ExpertError::InvalidSearchArea`] unless both corners are finite and `min < max` on both axes.
    pub fn new(min: Point2<f64>, max: Point2<f64>) -> Result<Self> {
        let ok = min
            .coords
            .iter()
            .chain(max.coords.iter())
            .all(|v| v.is_finite())
            && min.x < max.x
            && min.y < max.y;
        if ok {
            Ok(Self { min, max })
        } else {
            Err(ExpertError::InvalidSearchArea {
                min_x: min.x,
                min_y: min.y,
                max_x: max.x,
                max_y: max.y,
            })
        }
    }

    /// Minimum corner, m.
    #[must_use]
    pub const fn min(&self) -> Point2<f64> {
        self.min
    }

    /// Maximum corner, m.
    #[must_use]
    pub const fn max(&self) -> Point2<f64> {
        self.max
    }

    /// Centre of the rectangle, m.
    #[must_use]
    pub fn center(&self) -> Point2<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// Whether `point` lies inside or on the border.
    #[must_use]
    pub fn contains(&self, point: &Point2<f64>) -> bool {
        point.x >= self.min.x
            && point.x <= self.max.x
            && point.y >= self.min.y
            && point.y <= self.max.y
    }

    /// The nearest point of the rectangle to `point` (component-wise clamp).
    #[must_use]
    pub fn clamp(&self, point: &Point2<f64>) -> Point2<f64> {
        Point2::new(
            point.x.clamp(self.min.x, self.max.x),
            point.y.clamp(self.min.y, self.max.y),
        )
    }
}

/// One observation handed to [`Expert::propose`](crate::Expert::propose).
///
/// Borrowing the ring keeps proposing allocation-free: the caller owns a reusable
/// `Vec<RingSample>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GasObservation<'a> {
    /// Robot position p(t), `map` frame, m.
    pub position: Point2<f64>,
    /// Robot heading (yaw of `base_link` in `map`), rad, in (-pi, pi].
    pub heading_rad: f64,
    /// Concentration C(t) at the robot, field unit, >= 0.
    pub concentration: f64,
    /// Ring samples C_e(t) with their positions (the paper's N locations within L_c).
    pub ring: &'a [RingSample],
    /// Wind velocity (where the air moves to), `map` frame, m/s; `None` without an anemometer.
    pub wind_mps: Option<Vector2<f64>>,
    /// Rectangle that goals are clamped into; `None` leaves goals unclamped.
    pub search_area: Option<SearchArea>,
    /// Ground-truth source position, `map` frame, m. Only [`Oracle`](crate::Oracle) reads it;
    /// the gas experts ignore it.
    pub true_source: Option<Point2<f64>>,
}

impl<'a> GasObservation<'a> {
    /// An observation without wind, search area or true source.
    #[must_use]
    pub const fn new(
        position: Point2<f64>,
        heading_rad: f64,
        concentration: f64,
        ring: &'a [RingSample],
    ) -> Self {
        Self {
            position,
            heading_rad,
            concentration,
            ring,
            wind_mps: None,
            search_area: None,
            true_source: None,
        }
    }

    /// The same observation with a wind velocity (m/s, `map`).
    #[must_use]
    pub const fn with_wind(mut self, wind_mps: Vector2<f64>) -> Self {
        self.wind_mps = Some(wind_mps);
        self
    }

    /// The same observation with a search area goals are clamped into.
    #[must_use]
    pub const fn with_search_area(mut self, area: SearchArea) -> Self {
        self.search_area = Some(area);
        self
    }

    /// The same observation with the ground-truth source (for [`Oracle`](crate::Oracle)).
    #[must_use]
    pub const fn with_true_source(mut self, source: Point2<f64>) -> Self {
        self.true_source = Some(source);
        self
    }

    /// Checks every number: positions, heading, wind and true source finite; concentrations
    /// finite and >= 0; no ring sample on the robot position.
    ///
    /// # Errors
    /// [`ExpertError::NonFiniteObservation`], [`ExpertError::NegativeConcentration`] or
    /// [`ExpertError::DegenerateRing`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let non_finite = |field, index| ExpertError::NonFiniteObservation { field, index };
        if !finite2(&self.position.coords) {
            return Err(non_finite("position", None));
        }
        if !self.heading_rad.is_finite() {
            return Err(non_finite("heading_rad", None));
        }
        check_concentration("concentration", None, self.concentration)?;
        for (i, s) in self.ring.iter().enumerate() {
            if !finite2(&s.position.coords) {
                return Err(non_finite("ring.position", Some(i)));
            }
            check_concentration("ring.concentration", Some(i), s.concentration)?;
            if s.position == self.position {
                return Err(ExpertError::DegenerateRing {
                    reason: "a ring sample sits on the robot position",
                });
            }
        }
        if self.wind_mps.is_some_and(|w| !finite2(&w)) {
            return Err(non_finite("wind_mps", None));
        }
        if self.true_source.is_some_and(|s| !finite2(&s.coords)) {
            return Err(non_finite("true_source", None));
        }
        Ok(())
    }

    /// [`validate`](Self::validate) plus at least `needed` ring samples.
    pub(crate) fn validate_with_ring(&self, needed: usize) -> Result<()> {
        self.validate()?;
        if self.ring.len() < needed {
            return Err(ExpertError::TooFewRingSamples {
                needed,
                got: self.ring.len(),
            });
        }
        Ok(())
    }

    /// Clamps a goal into the search area, if any.
    pub(crate) fn clamp_goal(&self, goal: Point2<f64>) -> Point2<f64> {
        self.search_area.map_or(goal, |a| a.clamp(&goal))
    }
}

fn finite2(v: &Vector2<f64>) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

fn check_concentration(field: &'static str, index: Option<usize>, value: f64) -> Result<()> {
    if !value.is_finite() {
        Err(ExpertError::NonFiniteObservation { field, index })
    } else if value < 0.0 {
        Err(ExpertError::NegativeConcentration {
            field,
            index,
            value,
        })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring() -> Vec<RingSample> {
        vec![
            RingSample::new(Point2::new(0.1, 0.0), 1.0),
            RingSample::new(Point2::new(-0.1, 0.0), 0.5),
        ]
    }

    #[test]
    fn valid_observation_passes() {
        let r = ring();
        assert!(
            GasObservation::new(Point2::origin(), 0.0, 0.7, &r)
                .validate()
                .is_ok()
        );
    }

    #[test]
    fn nan_ring_concentration_is_named() {
        let mut r = ring();
        r[1].concentration = f64::NAN;
        let err = GasObservation::new(Point2::origin(), 0.0, 0.7, &r)
            .validate()
            .unwrap_err();
        assert_eq!(
            err,
            ExpertError::NonFiniteObservation {
                field: "ring.concentration",
                index: Some(1)
            }
        );
    }

    #[test]
    fn negative_reading_is_rejected() {
        let r = ring();
        let err = GasObservation::new(Point2::origin(), 0.0, -1.0, &r)
            .validate()
            .unwrap_err();
        assert!(matches!(err, ExpertError::NegativeConcentration { value, .. } if value == -1.0));
    }

    #[test]
    fn sample_on_robot_is_degenerate() {
        let r = [RingSample::new(Point2::new(1.0, 2.0), 1.0)];
        let err = GasObservation::new(Point2::new(1.0, 2.0), 0.0, 0.0, &r)
            .validate()
            .unwrap_err();
        assert!(matches!(err, ExpertError::DegenerateRing { .. }));
    }

    #[test]
    fn search_area_clamps_and_rejects_inverted() {
        let a = SearchArea::new(Point2::new(0.0, 0.0), Point2::new(4.0, 2.0)).unwrap();
        assert_eq!(a.clamp(&Point2::new(5.0, -1.0)), Point2::new(4.0, 0.0));
        assert!(a.contains(&Point2::new(4.0, 2.0)));
        assert_eq!(a.center(), Point2::new(2.0, 1.0));
        assert!(SearchArea::new(Point2::new(1.0, 0.0), Point2::new(0.0, 1.0)).is_err());
        assert!(SearchArea::new(Point2::new(0.0, f64::NAN), Point2::new(1.0, 1.0)).is_err());
    }
}
