//! The isotropic Gaussian source: the field of the paper's Table III (Sec. VI-B).
//!
//! ```text
//! C(p) = C_peak * exp(-|p - p_s|^2 / (2 sigma^2))
//! ```
//!
//! with `p_s` the source. By default the distance is horizontal (xy only), following the
//! paper's assumption (Sec. III) that the concentration does not change along z; set
//! [`GaussianSourceConfig::planar`] to `false` for a 3D blob. `C > 0` everywhere (up to f64
//! underflow far away) and the source is the unique global maximum, the paper's condition
//! `C_s >= C`.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::error::{Result, check_point, check_positive};
use crate::field::{ConcentrationField, check_dt};

/// Parameters of an [`IsotropicGaussian`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaussianSourceConfig {
    /// Concentration at the source (arbitrary concentration units, e.g. ppm). Default 1.0:
    /// the paper gives no value; the search only uses relative readings.
    pub peak_concentration: f64,
    /// Spread sigma (m). Default 2.0 m: the paper gives no value; 2 m keeps the field above
    /// 3e-4 of its peak across an 8 x 8 m room so every ring sample carries a usable gradient.
    pub sigma_m: f64,
    /// `true` (default): distance measured in the xy plane only, the concentration does not
    /// change with z (paper, Sec. III). `false`: full 3D distance.
    pub planar: bool,
}

impl Default for GaussianSourceConfig {
    fn default() -> Self {
        Self {
            peak_concentration: 1.0,
            sigma_m: 2.0,
            planar: true,
        }
    }
}

impl GaussianSourceConfig {
    /// Checks the peak and the spread are finite and positive.
    ///
    /// # Errors
    /// [`PlumeError::NotPositive`](crate::PlumeError::NotPositive) for a non-positive or
    /// non-finite `peak_concentration` or `sigma_m`.
    pub fn validate(&self) -> Result<()> {
        check_positive("peak_concentration", self.peak_concentration)?;
        check_positive("sigma_m", self.sigma_m)
    }
}

/// An isotropic Gaussian concentration blob centred on the source (steady).
#[derive(Debug, Clone, PartialEq)]
pub struct IsotropicGaussian {
    config: GaussianSourceConfig,
    source_m: Point3<f64>,
    inv_two_sigma_sq: f64,
    time_s: f64,
}

impl IsotropicGaussian {
    /// Builds the field around `source_m` (map frame, m).
    ///
    /// # Errors
    /// The config's [`validate`](GaussianSourceConfig::validate) errors, and
    /// [`PlumeError::NotFinite`](crate::PlumeError::NotFinite) for a non-finite source.
    pub fn new(config: GaussianSourceConfig, source_m: Point3<f64>) -> Result<Self> {
        config.validate()?;
        check_point("source_m", &source_m)?;
        Ok(Self {
            config,
            source_m,
            inv_two_sigma_sq: 1.0 / (2.0 * config.sigma_m * config.sigma_m),
            time_s: 0.0,
        })
    }

    /// The configuration this field was built from.
    #[must_use]
    pub fn config(&self) -> &GaussianSourceConfig {
        &self.config
    }
}

impl ConcentrationField for IsotropicGaussian {
    #[inline]
    fn concentration(&self, point_m: &Point3<f64>) -> f64 {
        let d = point_m - self.source_m;
        let r2 = if self.config.planar {
            d.x * d.x + d.y * d.y
        } else {
            d.norm_squared()
        };
        let c = self.config.peak_concentration * (-r2 * self.inv_two_sigma_sq).exp();
        if c.is_nan() { 0.0 } else { c }
    }

    fn advance(&mut self, dt_s: f64) -> Result<()> {
        check_dt(dt_s)?;
        self.time_s += dt_s;
        Ok(())
    }

    fn time_s(&self) -> f64 {
        self.time_s
    }

    fn source_position(&self) -> Point3<f64> {
        self.source_m
    }

    fn peak_concentration(&self) -> Option<f64> {
        Some(self.config.peak_concentration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn closed_form_at_hand_picked_points() {
        let cfg = GaussianSourceConfig {
            peak_concentration: 10.0,
            sigma_m: 0.5,
            planar: true,
        };
        let g = IsotropicGaussian::new(cfg, Point3::new(1.0, 2.0, 0.3)).unwrap();
        // r = 0.5 m = 1 sigma -> 10 * e^-0.5
        assert_relative_eq!(
            g.concentration(&Point3::new(1.5, 2.0, 0.0)),
            6.065_306_597_126_334,
            max_relative = 1e-14
        );
        // r = 1 m = 2 sigma -> 10 * e^-2
        assert_relative_eq!(
            g.concentration(&Point3::new(1.0, 1.0, 5.0)),
            1.353_352_832_366_127,
            max_relative = 1e-14
        );
        assert_eq!(g.concentration(&Point3::new(1.0, 2.0, -3.0)), 10.0);
    }

    #[test]
    fn non_planar_uses_z() {
        let cfg = GaussianSourceConfig {
            planar: false,
            sigma_m: 1.0,
            ..Default::default()
        };
        let g = IsotropicGaussian::new(cfg, Point3::origin()).unwrap();
        assert_relative_eq!(
            g.concentration(&Point3::new(0.0, 0.0, 1.0)),
            (-0.5f64).exp(),
            max_relative = 1e-14
        );
    }

    #[test]
    fn rejects_bad_spread_and_source() {
        let bad = GaussianSourceConfig {
            sigma_m: -1.0,
            ..Default::default()
        };
        assert!(IsotropicGaussian::new(bad, Point3::origin()).is_err());
        let zero = GaussianSourceConfig {
            sigma_m: 0.0,
            ..Default::default()
        };
        assert!(zero.validate().is_err());
        let nan_source = Point3::new(f64::NAN, 0.0, 0.0);
        assert!(IsotropicGaussian::new(GaussianSourceConfig::default(), nan_source).is_err());
    }

    #[test]
    fn nan_query_returns_zero() {
        let g = IsotropicGaussian::new(GaussianSourceConfig::default(), Point3::origin()).unwrap();
        assert_eq!(g.concentration(&Point3::new(f64::NAN, 0.0, 0.0)), 0.0);
    }
}
