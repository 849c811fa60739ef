//! The paper's sensing assumption (Sec. III): the robot reads `C(t)` at its position `p(t)`
//! and `C_e(t) = [C_e1 .. C_eN]` at `N` points within `L_c` of it.
//!
//! [`SensorRing`] places the `N` points evenly on a circle of radius `L_c` around the robot
//! centre, at `bearing_k = heading + phase + 2 pi k / N` (map frame, wrapped to (-pi, pi]),
//! so with phase 0 sample 0 is straight ahead and the samples go counter-clockwise (to the
//! left, REP-103).

use nalgebra::{Point2, Point3};
use serde::{Deserialize, Serialize};

use crate::error::{PlumeError, Result, check_finite, check_positive};
use crate::field::ConcentrationField;

/// Parameters of a [`SensorRing`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorRingConfig {
    /// Number of samples `N` (>= 1). Default 8 (the paper gives no value; its real robot
    /// carries 4 TGS2620 sensors, 8 halves the angular gap of GFOA's Eq. 2 argmax).
    pub count: usize,
    /// Ring radius `L_c` (m). Default 0.1 m (the paper's `L_c`).
    pub radius_m: f64,
    /// Bearing of sample 0 relative to the robot heading (rad). Default 0.
    pub phase_rad: f64,
    /// Height of the samples above the ground plane (m). Default 0.15 m (a sensor on a
    /// TurtleBot3 Burger).
    pub height_m: f64,
}

impl Default for SensorRingConfig {
    fn default() -> Self {
        Self {
            count: 8,
            radius_m: 0.1,
            phase_rad: 0.0,
            height_m: 0.15,
        }
    }
}

impl SensorRingConfig {
    /// Checks the count and the geometry.
    ///
    /// # Errors
    /// [`PlumeError::InvalidConfig`] for `count == 0` or more than 4096,
    /// [`PlumeError::NotPositive`] for a non-positive radius, [`PlumeError::NotFinite`] for a
    /// non-finite phase or height.
    pub fn validate(&self) -> Result<()> {
        if self.count == 0 || self.count > 4096 {
            return Err(PlumeError::InvalidConfig(format!(
                "ring count must be in 1..=4096, got {}",
                self.count
            )));
        }
        check_positive("radius_m", self.radius_m)?;
        check_finite("phase_rad", self.phase_rad)?;
        check_finite("height_m", self.height_m)
    }
}

/// One ring sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RingSample {
    /// Where it was read (map frame, m).
    pub position_m: Point3<f64>,
    /// Bearing from the robot centre (map frame, rad, in (-pi, pi]).
    pub bearing_rad: f64,
    /// Concentration read there (field units).
    pub concentration: f64,
}

/// `N` sample points on a circle of radius `L_c` around the robot.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorRing {
    config: SensorRingConfig,
}

/// Wraps an angle to (-pi, pi].
#[must_use]
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = a - TAU * ((a + PI) / TAU).floor();
    if w <= -PI { w + TAU } else { w }
}

impl SensorRing {
    /// Builds a ring.
    ///
    /// # Errors
    /// The config's [`validate`](SensorRingConfig::validate) errors.
    pub fn new(config: SensorRingConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &SensorRingConfig {
        &self.config
    }

    /// Position (map frame, m) and bearing (rad) of sample `k` around a robot at `center_m`
    /// heading `heading_rad`.
    #[must_use]
    pub fn sample_position(
        &self,
        center_m: &Point2<f64>,
        heading_rad: f64,
        k: usize,
    ) -> (Point3<f64>, f64) {
        let n = self.config.count as f64;
        let bearing =
            wrap_angle(heading_rad + self.config.phase_rad + std::f64::consts::TAU * k as f64 / n);
        let (s, c) = bearing.sin_cos();
        (
            Point3::new(
                center_m.x + self.config.radius_m * c,
                center_m.y + self.config.radius_m * s,
                self.config.height_m,
            ),
            bearing,
        )
    }

    /// `C(t)`: the field at the robot centre, at the ring's height.
    #[must_use]
    pub fn read_center<F: ConcentrationField + ?Sized>(
        &self,
        field: &F,
        center_m: &Point2<f64>,
    ) -> f64 {
        field.concentration(&Point3::new(center_m.x, center_m.y, self.config.height_m))
    }

    /// `C_e(t)`: reads the `N` ring samples into `out` (cleared first; no allocation once
    /// `out` has held `N` samples).
    ///
    /// # Errors
    /// [`PlumeError::NotFinite`] for a non-finite centre or heading.
    pub fn sample<F: ConcentrationField + ?Sized>(
        &self,
        field: &F,
        center_m: &Point2<f64>,
        heading_rad: f64,
        out: &mut Vec<RingSample>,
    ) -> Result<()> {
        check_finite("center_m.x", center_m.x)?;
        check_finite("center_m.y", center_m.y)?;
        check_finite("heading_rad", heading_rad)?;
        out.clear();
        for k in 0..self.config.count {
            let (position_m, bearing_rad) = self.sample_position(center_m, heading_rad, k);
            out.push(RingSample {
                position_m,
                bearing_rad,
                concentration: field.concentration(&position_m),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{GaussianSourceConfig, IsotropicGaussian};
    use approx::assert_relative_eq;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn wrap_angle_range() {
        assert_relative_eq!(wrap_angle(3.0 * PI), PI, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(-PI), PI, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(-3.0 * FRAC_PI_2), FRAC_PI_2, epsilon = 1e-12);
        assert_eq!(wrap_angle(0.5), 0.5);
    }

    #[test]
    fn ring_geometry_and_readings() {
        let ring = SensorRing::new(SensorRingConfig {
            count: 4,
            radius_m: 0.5,
            ..Default::default()
        })
        .unwrap();
        let field =
            IsotropicGaussian::new(GaussianSourceConfig::default(), Point3::new(3.0, 1.0, 0.0))
                .unwrap();
        let mut out = Vec::new();
        ring.sample(&field, &Point2::new(1.0, 1.0), FRAC_PI_2, &mut out)
            .unwrap();
        assert_eq!(out.len(), 4);
        // Sample 0 is ahead (+y for heading pi/2), sample 1 to the left (-x), sample 3 right (+x).
        assert_relative_eq!(
            out[0].position_m,
            Point3::new(1.0, 1.5, 0.15),
            epsilon = 1e-12
        );
        assert_relative_eq!(
            out[1].position_m,
            Point3::new(0.5, 1.0, 0.15),
            epsilon = 1e-12
        );
        assert_relative_eq!(out[3].bearing_rad, 0.0, epsilon = 1e-12);
        // The sample nearest the source (to +x) reads the most.
        let best = out
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.concentration.total_cmp(&b.1.concentration))
            .unwrap()
            .0;
        assert_eq!(best, 3);
        for s in &out {
            assert_eq!(s.concentration, field.concentration(&s.position_m));
        }
        let cap = out.capacity();
        ring.sample(&field, &Point2::new(0.0, 0.0), 0.0, &mut out)
            .unwrap();
        assert_eq!(out.capacity(), cap);
        assert!(ring.read_center(&field, &Point2::new(3.0, 1.0)) > out[0].concentration);
        assert!(
            ring.sample(&field, &Point2::new(f64::NAN, 0.0), 0.0, &mut out)
                .is_err()
        );
    }

    #[test]
    fn rejects_bad_ring() {
        assert!(
            SensorRing::new(SensorRingConfig {
                count: 0,
                ..Default::default()
            })
            .is_err()
        );
        assert!(
            SensorRing::new(SensorRingConfig {
                radius_m: -0.1,
                ..Default::default()
            })
            .is_err()
        );
    }
}
