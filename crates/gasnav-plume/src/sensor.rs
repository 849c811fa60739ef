//! Gas sensors: an ideal point sensor and a metal-oxide (MOX) sensor model.
//!
//! # MOX model (TGS2620-like)
//! A MOX sensor's resistance follows the gas slowly and non-linearly. The model has three
//! stages:
//! 1. **First-order dynamics** with different time constants for rising and falling input
//!    (the sensing layer adsorbs fast and desorbs slowly): the internal state `s` tracks the
//!    true concentration `c` as `ds/dt = (c - s) / tau`, `tau = tau_rise` when `c > s`, else
//!    `tau_decay`. The update is exact for an input held over the step:
//!    `s <- s + (1 - e^(-dt/tau)) (c - s)`, so a step reaches 63.2 % (`1 - 1/e`) at
//!    `t = tau_rise` for any time step.
//! 2. **Log-log response** (Figaro TGS2620 datasheet, Rs/R0 against ppm is a straight line in
//!    log-log axes): `Rs/R0 = (1 + s / c_ref)^(-beta)`, i.e. 1 in clean air and slope `-beta`
//!    well above `c_ref`.
//! 3. **Noise and saturation**: additive Gaussian noise of std `noise_std` on `Rs/R0`, then
//!    `Rs/R0` is clamped below at `min_rs_ratio` (the sensor saturates; higher
//!    concentrations read the same).
//!
//! The reading also reports the concentration the calibration curve implies,
//! `c_est = c_ref ((Rs/R0)^(-1/beta) - 1)` (>= 0), so a consumer can use it in place of `C(t)`.

use nalgebra::Point3;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{Result, check_finite, check_non_negative, check_positive};
use crate::field::ConcentrationField;

/// An ideal point sensor: reads the field exactly, instantly, at its position.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IdealSensor;

impl IdealSensor {
    /// The field's concentration at `position_m` (map frame, m).
    #[must_use]
    pub fn read<F: ConcentrationField + ?Sized>(&self, field: &F, position_m: &Point3<f64>) -> f64 {
        field.concentration(position_m)
    }
}

/// Parameters of a [`MoxSensor`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MoxConfig {
    /// Rise time constant (s): 63 % of an upward step after this long. Default 3 s.
    pub rise_time_s: f64,
    /// Decay time constant (s) for falling input. Default 16 s.
    pub decay_time_s: f64,
    /// Concentration where the log-log response bends (field units). Default 0.01.
    pub reference_concentration: f64,
    /// Log-log slope `beta` of Rs/R0 against concentration (dimensionless). Default 0.5
    /// (TGS2620: Rs/R0 drops about tenfold over two decades of ethanol).
    pub sensitivity: f64,
    /// Smallest Rs/R0 the sensor reports (saturation). Default 0.05.
    pub min_rs_ratio: f64,
    /// Standard deviation of additive noise on Rs/R0 (dimensionless). Default 0.002.
    pub noise_std: f64,
}

impl Default for MoxConfig {
    fn default() -> Self {
        Self {
            rise_time_s: 3.0,
            decay_time_s: 16.0,
            reference_concentration: 0.01,
            sensitivity: 0.5,
            min_rs_ratio: 0.05,
            noise_std: 0.002,
        }
    }
}

impl MoxConfig {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`PlumeError::NotPositive`](crate::PlumeError::NotPositive) /
    /// [`PlumeError::Negative`](crate::PlumeError::Negative) for out-of-range values, and
    /// [`PlumeError::InvalidConfig`](crate::PlumeError::InvalidConfig) for `min_rs_ratio >= 1`.
    pub fn validate(&self) -> Result<()> {
        check_positive("rise_time_s", self.rise_time_s)?;
        check_positive("decay_time_s", self.decay_time_s)?;
        check_positive("reference_concentration", self.reference_concentration)?;
        check_positive("sensitivity", self.sensitivity)?;
        check_positive("min_rs_ratio", self.min_rs_ratio)?;
        check_non_negative("noise_std", self.noise_std)?;
        if self.min_rs_ratio >= 1.0 {
            return Err(crate::PlumeError::InvalidConfig(format!(
                "min_rs_ratio {} must be < 1",
                self.min_rs_ratio
            )));
        }
        Ok(())
    }
}

/// One MOX output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoxReading {
    /// Sensor resistance over its clean-air resistance (1 in clean air, falls with gas).
    pub rs_ratio: f64,
    /// Concentration implied by `rs_ratio` through the calibration curve (field units).
    pub concentration_estimate: f64,
}

/// A TGS2620-like metal-oxide gas sensor (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MoxSensor {
    config: MoxConfig,
    state: f64,
}

impl MoxSensor {
    /// A sensor in clean-air equilibrium.
    ///
    /// # Errors
    /// The config's [`validate`](MoxConfig::validate) errors.
    pub fn new(config: MoxConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config, state: 0.0 })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &MoxConfig {
        &self.config
    }

    /// Sets the internal state to equilibrium with `concentration` (e.g. 0 at episode start).
    ///
    /// # Errors
    /// [`PlumeError::Negative`](crate::PlumeError::Negative) for a negative or NaN value.
    pub fn reset(&mut self, concentration: f64) -> Result<()> {
        check_non_negative("concentration", concentration)?;
        self.state = concentration;
        Ok(())
    }

    /// The filtered concentration `s` the sensing layer currently sees (field units).
    #[must_use]
    pub fn state(&self) -> f64 {
        self.state
    }

    /// Noise-free Rs/R0 for a filtered concentration `s`, before saturation.
    #[must_use]
    pub fn response(&self, s: f64) -> f64 {
        (1.0 + s / self.config.reference_concentration).powf(-self.config.sensitivity)
    }

    /// The calibration inverse: the concentration that gives `rs_ratio` (>= 0).
    #[must_use]
    pub fn invert(&self, rs_ratio: f64) -> f64 {
        let c = self.config.reference_concentration
            * (rs_ratio.powf(-1.0 / self.config.sensitivity) - 1.0);
        if c.is_finite() { c.max(0.0) } else { 0.0 }
    }

    /// Exposes the sensor to `concentration` for `dt_s` seconds and reads it.
    ///
    /// # Errors
    /// [`PlumeError::Negative`](crate::PlumeError::Negative) for a negative/NaN concentration
    /// or time step.
    pub fn update<R: Rng + ?Sized>(
        &mut self,
        concentration: f64,
        dt_s: f64,
        rng: &mut R,
    ) -> Result<MoxReading> {
        check_non_negative("concentration", concentration)?;
        check_non_negative("dt_s", dt_s)?;
        let tau = if concentration > self.state {
            self.config.rise_time_s
        } else {
            self.config.decay_time_s
        };
        self.state += (1.0 - (-dt_s / tau).exp()) * (concentration - self.state);
        let noise = if self.config.noise_std > 0.0 {
            let n: f64 = StandardNormal.sample(rng);
            self.config.noise_std * n
        } else {
            0.0
        };
        let rs_ratio = (self.response(self.state) + noise).max(self.config.min_rs_ratio);
        check_finite("rs_ratio", rs_ratio)?;
        Ok(MoxReading {
            rs_ratio,
            concentration_estimate: self.invert(rs_ratio),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn quiet() -> MoxConfig {
        MoxConfig {
            noise_std: 0.0,
            min_rs_ratio: 1e-6,
            ..Default::default()
        }
    }

    #[test]
    fn step_response_reaches_63_percent_at_rise_time() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        for dt in [0.01, 0.1, 0.5] {
            let mut s = MoxSensor::new(quiet()).unwrap();
            let steps = (3.0f64 / dt).round() as usize;
            let mut last = None;
            for _ in 0..steps {
                last = Some(s.update(1.0, dt, &mut rng).unwrap());
            }
            let r = last.unwrap();
            assert_relative_eq!(s.state(), 1.0 - (-1.0f64).exp(), max_relative = 1e-9);
            // The estimate inverts the calibration exactly without noise or saturation.
            assert_relative_eq!(r.concentration_estimate, s.state(), max_relative = 1e-9);
            // Before the rise time it is below 63 %, after it above.
            let mut early = MoxSensor::new(quiet()).unwrap();
            early.update(1.0, 2.5, &mut rng).unwrap();
            assert!(early.state() < 0.6);
        }
    }

    #[test]
    fn decay_is_slower_than_rise() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut s = MoxSensor::new(quiet()).unwrap();
        s.reset(1.0).unwrap();
        s.update(0.0, 16.0, &mut rng).unwrap();
        assert_relative_eq!(s.state(), (-1.0f64).exp(), max_relative = 1e-12);
    }

    #[test]
    fn log_log_slope_and_saturation() {
        let s = MoxSensor::new(quiet()).unwrap();
        // Far above c_ref: log(Rs/R0) vs log(c) has slope -beta.
        let (c1, c2) = (10.0, 1000.0);
        let slope = (s.response(c2).ln() - s.response(c1).ln()) / (c2.ln() - c1.ln());
        assert_relative_eq!(slope, -0.5, epsilon = 1e-3);
        assert_eq!(s.response(0.0), 1.0);
        let mut sat = MoxSensor::new(MoxConfig {
            noise_std: 0.0,
            ..Default::default()
        })
        .unwrap();
        sat.reset(1e9).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let r = sat.update(1e9, 0.1, &mut rng).unwrap();
        assert_eq!(r.rs_ratio, 0.05);
    }

    #[test]
    fn noise_is_seeded() {
        let run = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut s = MoxSensor::new(MoxConfig::default()).unwrap();
            (0..20)
                .map(|_| s.update(0.5, 0.5, &mut rng).unwrap().rs_ratio.to_bits())
                .collect::<Vec<_>>()
        };
        assert_eq!(run(3), run(3));
        assert_ne!(run(3), run(4));
    }

    #[test]
    fn rejects_bad_input() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut s = MoxSensor::new(MoxConfig::default()).unwrap();
        assert!(s.update(-1.0, 0.1, &mut rng).is_err());
        assert!(s.update(f64::NAN, 0.1, &mut rng).is_err());
        assert!(s.update(1.0, -0.1, &mut rng).is_err());
        let bad = MoxConfig {
            rise_time_s: 0.0,
            ..Default::default()
        };
        assert!(MoxSensor::new(bad).is_err());
        let bad = MoxConfig {
            min_rs_ratio: 1.5,
            ..Default::default()
        };
        assert!(bad.validate().is_err());
    }
}
