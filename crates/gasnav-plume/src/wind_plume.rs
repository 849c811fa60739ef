//! Steady Gaussian plume in a uniform wind, with ground reflection.
//!
//! In wind-aligned coordinates (`x` downwind of the source, `y` crosswind to the left, `z`
//! height above the ground plane `z = 0`), a continuous point source of rate `Q` at height
//! `H` in a wind of speed `u` gives (Seinfeld & Pandis, *Atmospheric Chemistry and Physics*,
//! Eq. 18.61):
//!
//! ```text
//! C(x, y, z) = Q / (2 pi u sy sz) * exp(-y^2 / (2 sy^2))
//!              * [exp(-(z - H)^2 / (2 sz^2)) + r * exp(-(z + H)^2 / (2 sz^2))],   x > 0
//! C = 0 for x <= 0 (upwind; slender-plume approximation: no along-wind diffusion)
//! ```
//!
//! with `r = 1` with ground reflection (image source at `-H`) and `0` without. The spreads
//! grow with the downwind distance: `sy^2 = s0^2 + sigma_y(x)^2` (same for `z`), where `s0`
//! is the source's own size (keeps the field finite at the source) and `sigma_y(x)`,
//! `sigma_z(x)` follow either Briggs' (1973) open-country formulas for a Pasquill stability
//! class or a user power law `a x^b` ([`SigmaLaw`]). Units: `Q` in concentration units
//! times m^3/s (e.g. g/s gives g/m^3), `u` in m/s, lengths in m.

use nalgebra::{Point3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{PlumeError, Result, check_non_negative, check_point, check_positive};
use crate::field::{ConcentrationField, check_dt};

/// Pasquill–Gifford atmospheric stability class (A very unstable ... F stable).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum StabilityClass {
    /// Very unstable (strong sun, light wind).
    A,
    /// Moderately unstable.
    B,
    /// Slightly unstable.
    C,
    /// Neutral (overcast, or moderate wind); the usual choice indoors.
    D,
    /// Slightly stable.
    E,
    /// Moderately stable (clear night, light wind).
    F,
}

/// How the plume's crosswind and vertical spreads grow with downwind distance `x` (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum SigmaLaw {
    /// Briggs (1973) open-country (rural) formulas, as tabulated by Seinfeld & Pandis
    /// (Table 18.5), e.g. class D: `sigma_y = 0.08 x (1 + 0.0001 x)^-1/2`,
    /// `sigma_z = 0.06 x (1 + 0.0015 x)^-1/2`.
    Briggs {
        /// The stability class.
        class: StabilityClass,
    },
    /// `sigma_y = a_y x^b_y`, `sigma_z = a_z x^b_z` (x in m, sigmas in m).
    PowerLaw {
        /// Crosswind coefficient (m^(1 - b_y)).
        a_y: f64,
        /// Crosswind exponent (dimensionless).
        b_y: f64,
        /// Vertical coefficient (m^(1 - b_z)).
        a_z: f64,
        /// Vertical exponent (dimensionless).
        b_z: f64,
    },
}

impl SigmaLaw {
    /// `(sigma_y, sigma_z)` (m) at downwind distance `x_m > 0` (m), without the source size.
    #[must_use]
    pub fn sigmas_m(&self, x_m: f64) -> (f64, f64) {
        match *self {
            Self::Briggs { class } => {
                let sq = |k: f64| 1.0 / (1.0 + k * x_m).sqrt();
                let lin = |k: f64| 1.0 / (1.0 + k * x_m);
                let sy_coef = match class {
                    StabilityClass::A => 0.22,
                    StabilityClass::B => 0.16,
                    StabilityClass::C => 0.11,
                    StabilityClass::D => 0.08,
                    StabilityClass::E => 0.06,
                    StabilityClass::F => 0.04,
                };
                let sy = sy_coef * x_m * sq(0.0001);
                let sz = match class {
                    StabilityClass::A => 0.20 * x_m,
                    StabilityClass::B => 0.12 * x_m,
                    StabilityClass::C => 0.08 * x_m * sq(0.0002),
                    StabilityClass::D => 0.06 * x_m * sq(0.0015),
                    StabilityClass::E => 0.03 * x_m * lin(0.0003),
                    StabilityClass::F => 0.016 * x_m * lin(0.0003),
                };
                (sy, sz)
            }
            Self::PowerLaw { a_y, b_y, a_z, b_z } => (a_y * x_m.powf(b_y), a_z * x_m.powf(b_z)),
        }
    }

    fn validate(&self) -> Result<()> {
        if let Self::PowerLaw { a_y, b_y, a_z, b_z } = *self {
            check_positive("sigma_law.a_y", a_y)?;
            check_positive("sigma_law.a_z", a_z)?;
            check_non_negative("sigma_law.b_y", b_y)?;
            check_non_negative("sigma_law.b_z", b_z)?;
        }
        Ok(())
    }
}

/// Parameters of a [`GaussianPlume`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WindPlumeConfig {
    /// Source emission rate `Q` (concentration units x m^3/s). Default 1.0.
    pub emission_rate: f64,
    /// Uniform horizontal wind (m/s, map frame); must be finite with speed > 1e-6 m/s.
    /// Default (1.0, 0.0): 1 m/s along +x.
    pub wind_mps: Vector2<f64>,
    /// Spread growth law. Default Briggs class D (neutral).
    pub sigma_law: SigmaLaw,
    /// Source size `s0` (m), added in quadrature to both spreads. Default 0.1 m.
    pub source_sigma_m: f64,
    /// Reflect the plume at the ground plane `z = 0` (image source). Default `true`.
    pub ground_reflection: bool,
}

impl Default for WindPlumeConfig {
    fn default() -> Self {
        Self {
            emission_rate: 1.0,
            wind_mps: Vector2::new(1.0, 0.0),
            sigma_law: SigmaLaw::Briggs {
                class: StabilityClass::D,
            },
            source_sigma_m: 0.1,
            ground_reflection: true,
        }
    }
}

/// Smallest wind speed (m/s) the plume models accept.
pub const MIN_WIND_SPEED_MPS: f64 = 1e-6;

/// Checks a wind vector is finite with speed above [`MIN_WIND_SPEED_MPS`].
pub(crate) fn check_wind(w: &Vector2<f64>) -> Result<()> {
    if w.x.is_finite() && w.y.is_finite() && w.norm() > MIN_WIND_SPEED_MPS {
        Ok(())
    } else {
        Err(PlumeError::InvalidWind {
            x_mps: w.x,
            y_mps: w.y,
        })
    }
}

impl WindPlumeConfig {
    /// Checks rate, wind, spreads.
    ///
    /// # Errors
    /// [`PlumeError::NotPositive`] for a non-positive rate, [`PlumeError::InvalidWind`] for
    /// zero/NaN wind, [`PlumeError::Negative`] for a negative source size or exponent.
    pub fn validate(&self) -> Result<()> {
        check_positive("emission_rate", self.emission_rate)?;
        check_wind(&self.wind_mps)?;
        check_non_negative("source_sigma_m", self.source_sigma_m)?;
        self.sigma_law.validate()
    }
}

/// A steady Gaussian plume from a point source in a uniform wind.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianPlume {
    config: WindPlumeConfig,
    source_m: Point3<f64>,
    speed_mps: f64,
    downwind: Vector2<f64>,
    time_s: f64,
}

impl GaussianPlume {
    /// Builds the plume from a source at `source_m` (map frame, m; `z` is the release height
    /// above the ground plane).
    ///
    /// # Errors
    /// The config's [`validate`](WindPlumeConfig::validate) errors;
    /// [`PlumeError::NotFinite`] for a non-finite source; [`PlumeError::InvalidConfig`] for
    /// a source below the ground with reflection on.
    pub fn new(config: WindPlumeConfig, source_m: Point3<f64>) -> Result<Self> {
        config.validate()?;
        check_point("source_m", &source_m)?;
        if config.ground_reflection && source_m.z < 0.0 {
            return Err(PlumeError::InvalidConfig(format!(
                "source height {} m is below the reflecting ground z = 0",
                source_m.z
            )));
        }
        let speed_mps = config.wind_mps.norm();
        Ok(Self {
            config,
            source_m,
            speed_mps,
            downwind: config.wind_mps / speed_mps,
            time_s: 0.0,
        })
    }

    /// The configuration this plume was built from.
    #[must_use]
    pub fn config(&self) -> &WindPlumeConfig {
        &self.config
    }

    /// `(downwind, crosswind)` coordinates (m) of a map-frame xy point relative to the source.
    #[must_use]
    pub fn plume_coordinates(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let dx = x_m - self.source_m.x;
        let dy = y_m - self.source_m.y;
        let (ux, uy) = (self.downwind.x, self.downwind.y);
        (dx * ux + dy * uy, -dx * uy + dy * ux)
    }
}

impl ConcentrationField for GaussianPlume {
    fn concentration(&self, point_m: &Point3<f64>) -> f64 {
        let (x, y) = self.plume_coordinates(point_m.x, point_m.y);
        let z = point_m.z;
        // NaN coordinates fail the comparisons and return 0.
        let downwind = x > 0.0;
        let above_ground = !self.config.ground_reflection || z >= 0.0;
        if !(downwind && above_ground && z.is_finite()) {
            return 0.0;
        }
        let (sy_x, sz_x) = self.config.sigma_law.sigmas_m(x);
        let s0 = self.config.source_sigma_m * self.config.source_sigma_m;
        let sy2 = s0 + sy_x * sy_x;
        let sz2 = s0 + sz_x * sz_x;
        if sy2 <= 0.0 || sz2 <= 0.0 {
            return 0.0;
        }
        let h = self.source_m.z;
        let vertical = (-(z - h) * (z - h) / (2.0 * sz2)).exp()
            + if self.config.ground_reflection {
                (-(z + h) * (z + h) / (2.0 * sz2)).exp()
            } else {
                0.0
            };
        let c = self.config.emission_rate
            / (2.0 * std::f64::consts::PI * self.speed_mps)
            / (sy2 * sz2).sqrt()
            * (-y * y / (2.0 * sy2)).exp()
            * vertical;
        if c.is_finite() { c } else { 0.0 }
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

    fn wind_at(&self, _point_m: &Point3<f64>) -> Option<Vector3<f64>> {
        Some(Vector3::new(
            self.config.wind_mps.x,
            self.config.wind_mps.y,
            0.0,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn briggs_class_d_sigmas() {
        let law = SigmaLaw::Briggs {
            class: StabilityClass::D,
        };
        let (sy, sz) = law.sigmas_m(1000.0);
        assert_relative_eq!(sy, 80.0 / 1.1f64.sqrt(), max_relative = 1e-12);
        assert_relative_eq!(sz, 60.0 / 2.5f64.sqrt(), max_relative = 1e-12);
    }

    #[test]
    fn rejects_zero_and_nan_wind() {
        for w in [
            Vector2::new(0.0, 0.0),
            Vector2::new(f64::NAN, 1.0),
            Vector2::new(1.0, f64::INFINITY),
        ] {
            let cfg = WindPlumeConfig {
                wind_mps: w,
                ..Default::default()
            };
            assert!(matches!(
                GaussianPlume::new(cfg, Point3::new(0.0, 0.0, 0.2)),
                Err(PlumeError::InvalidWind { .. })
            ));
        }
    }

    #[test]
    fn rejects_negative_spreads() {
        let cfg = WindPlumeConfig {
            source_sigma_m: -0.1,
            ..Default::default()
        };
        assert!(matches!(cfg.validate(), Err(PlumeError::Negative { .. })));
        let cfg = WindPlumeConfig {
            sigma_law: SigmaLaw::PowerLaw {
                a_y: -0.1,
                b_y: 1.0,
                a_z: 0.1,
                b_z: 1.0,
            },
            ..Default::default()
        };
        assert!(cfg.validate().is_err());
    }

    #[test]
    fn upwind_and_below_ground_are_zero() {
        let p = GaussianPlume::new(WindPlumeConfig::default(), Point3::new(0.0, 0.0, 0.2)).unwrap();
        assert_eq!(p.concentration(&Point3::new(-1.0, 0.0, 0.2)), 0.0);
        assert_eq!(p.concentration(&Point3::new(2.0, 0.0, -0.1)), 0.0);
        assert!(p.concentration(&Point3::new(2.0, 0.0, 0.2)) > 0.0);
    }
}
