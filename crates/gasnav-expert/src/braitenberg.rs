//! Braitenberg vehicle 2b: the expert and its config.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::error::{Result, check_positive, check_range};
use crate::expert::Expert;
use crate::geometry::{bearing, unit, wrap_angle};
use crate::observation::GasObservation;

/// Tunables of [`Braitenberg`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BraitenbergConfig {
    /// Bearing of the left sensor from the heading (the right one is its mirror), rad in (0, pi).
    pub sensor_angle_rad: f64,
    /// Turn per unit normalised difference (C_L - C_R)/(C_L + C_R), rad.
    pub gain_rad: f64,
    /// Largest turn per proposal, rad in (0, pi].
    pub max_turn_rad: f64,
    /// Distance from the robot to the goal, m.
    pub step_m: f64,
    /// Schedule hint: control steps per goal at most, steps (>= 1).
    pub max_steps_per_goal: u32,
}

impl Default for BraitenbergConfig {
    fn default() -> Self {
        Self {
            sensor_angle_rad: std::f64::consts::FRAC_PI_4,
            gain_rad: 8.0,
            max_turn_rad: std::f64::consts::FRAC_PI_2,
            step_m: 0.25,
            max_steps_per_goal: 10,
        }
    }
}

impl BraitenbergConfig {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        check_positive("sensor_angle_rad", self.sensor_angle_rad)?;
        check_range(
            "sensor_angle_rad",
            self.sensor_angle_rad,
            0.0,
            std::f64::consts::PI - 1e-9,
            "must be in (0, pi)",
        )?;
        check_positive("gain_rad", self.gain_rad)?;
        check_positive("max_turn_rad", self.max_turn_rad)?;
        check_range(
            "max_turn_rad",
            self.max_turn_rad,
            0.0,
            std::f64::consts::PI,
            "must be in (0, pi]",
        )?;
        check_positive("step_m", self.step_m)?;
        check_range(
            "max_steps_per_goal",
            f64::from(self.max_steps_per_goal),
            1.0,
            f64::INFINITY,
            "must be >= 1",
        )
    }
}

/// Braitenberg vehicle 2b ("aggression"): crossed excitatory sensor–motor links steer toward the
/// stronger side.
///
/// Source: Braitenberg (1984), *Vehicles: Experiments in Synthetic Psychology*, MIT Press (vehicle
/// 2b); as a gas-seeking robot: Lilienthal & Duckett (2004), "Experimental analysis of
/// gas-sensitive Braitenberg vehicles", Advanced Robotics 18(8):817–834 (the paper's ref. \[16\]).
///
/// Two "sensors" are the ring samples nearest to bearings `+sensor_angle_rad` (left) and
/// `-sensor_angle_rad` (right) from the robot heading. The vehicle turns by
/// `gain_rad * (C_L - C_R) / (C_L + C_R)` (bounded by `max_turn_rad`) and sets the goal
/// `step_m` ahead along the new heading. Normalising by C_L + C_R makes the steering independent
/// of the field's unit (the sensors' log response in Lilienthal & Duckett has the same effect).
/// Degenerate readings: C_L + C_R = 0 (no gas) or C_L = C_R gives a straight-ahead goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Braitenberg {
    config: BraitenbergConfig,
}

impl Braitenberg {
    /// A Braitenberg expert with `config` (deterministic: no random generator).
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) from validation.
    pub fn new(config: BraitenbergConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &BraitenbergConfig {
        &self.config
    }

    /// Reading of the ring sample whose bearing (relative to the heading) is nearest `target_rad`.
    fn sensor(obs: &GasObservation<'_>, target_rad: f64) -> f64 {
        let mut best = (f64::INFINITY, 0.0);
        for s in obs.ring {
            let rel = wrap_angle(bearing(&obs.position, &s.position) - obs.heading_rad);
            let err = wrap_angle(rel - target_rad).abs();
            if err < best.0 {
                best = (err, s.concentration);
            }
        }
        best.1
    }
}

impl Expert for Braitenberg {
    fn name(&self) -> &'static str {
        "braitenberg"
    }

    fn reset(&mut self, _seed: u64) {}

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        obs.validate_with_ring(2)?;
        let left = Self::sensor(obs, self.config.sensor_angle_rad);
        let right = Self::sensor(obs, -self.config.sensor_angle_rad);
        let sum = left + right;
        let turn = if sum > 0.0 {
            (self.config.gain_rad * (left - right) / sum)
                .clamp(-self.config.max_turn_rad, self.config.max_turn_rad)
        } else {
            0.0
        };
        let heading = wrap_angle(obs.heading_rad + turn);
        Ok(obs.clamp_goal(obs.position + unit(heading) * self.config.step_m))
    }

    fn max_steps_per_goal(&self) -> Option<u32> {
        Some(self.config.max_steps_per_goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::RingSample;

    fn ring(p: Point2<f64>, heading: f64, left: f64, right: f64) -> Vec<RingSample> {
        vec![
            RingSample::new(p + unit(heading + 0.8) * 0.1, left),
            RingSample::new(p + unit(heading - 0.8) * 0.1, right),
            RingSample::new(p + unit(heading + 3.0) * 0.1, 0.0),
        ]
    }

    #[test]
    fn turns_toward_stronger_side() {
        let mut b = Braitenberg::new(BraitenbergConfig::default()).unwrap();
        let p = Point2::new(1.0, 1.0);
        let r = ring(p, 0.3, 2.0, 1.0);
        let g = b.propose(&GasObservation::new(p, 0.3, 1.0, &r)).unwrap();
        assert!(bearing(&p, &g) > 0.3, "left stronger must turn left");
        let r = ring(p, 0.3, 1.0, 2.0);
        let g = b.propose(&GasObservation::new(p, 0.3, 1.0, &r)).unwrap();
        assert!(bearing(&p, &g) < 0.3, "right stronger must turn right");
        let r = ring(p, 0.3, 0.0, 0.0);
        let g = b.propose(&GasObservation::new(p, 0.3, 0.0, &r)).unwrap();
        approx::assert_relative_eq!(bearing(&p, &g), 0.3, epsilon = 1e-12);
    }
}
