//! Run-and-tumble chemotaxis (the E. coli algorithm).

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Result, check_positive, check_range};
use crate::expert::Expert;
use crate::geometry::{unit, wrap_angle};
use crate::observation::GasObservation;

/// Tunables of [`RunAndTumble`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunAndTumbleConfig {
    /// Distance from the robot to each goal along the run direction, m.
    pub run_length_m: f64,
    /// Probability of tumbling although the reading rose, in [0, 1].
    pub tumble_probability_improving: f64,
    /// Probability of tumbling when the reading did not rise, in [0, 1].
    pub tumble_probability_worsening: f64,
    /// Largest turn of one tumble, rad in (0, pi] (pi: a uniformly random new direction).
    pub max_tumble_rad: f64,
    /// Schedule hint: control steps per goal at most, steps (>= 1).
    pub max_steps_per_goal: u32,
}

impl Default for RunAndTumbleConfig {
    fn default() -> Self {
        Self {
            run_length_m: 0.25,
            tumble_probability_improving: 0.05,
            tumble_probability_worsening: 1.0,
            max_tumble_rad: std::f64::consts::PI,
            max_steps_per_goal: 10,
        }
    }
}

impl RunAndTumbleConfig {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        check_positive("run_length_m", self.run_length_m)?;
        check_range(
            "tumble_probability_improving",
            self.tumble_probability_improving,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        check_range(
            "tumble_probability_worsening",
            self.tumble_probability_worsening,
            0.0,
            1.0,
            "must be in [0, 1]",
        )?;
        check_positive("max_tumble_rad", self.max_tumble_rad)?;
        check_range(
            "max_tumble_rad",
            self.max_tumble_rad,
            0.0,
            std::f64::consts::PI,
            "must be in (0, pi]",
        )?;
        check_range(
            "max_steps_per_goal",
            f64::from(self.max_steps_per_goal),
            1.0,
            f64::INFINITY,
            "must be >= 1",
        )
    }
}

/// Run-and-tumble chemotaxis (the E. coli algorithm).
///
/// Source: Berg & Brown (1972), "Chemotaxis in *Escherichia coli* analysed by three-dimensional
/// tracking", Nature 239:500–504; as a robot GSL strategy: Russell, Bab-Hadiashar, Shepherd &
/// Wallace (2003), "A comparison of reactive robot chemotaxis algorithms", Robotics and
/// Autonomous Systems 45(2):83–97, and Marques, Nunes & de Almeida (2002), "Olfaction-based mobile
/// robot navigation", Thin Solid Films 418(1):51–58 (the paper's ref. \[15\]).
///
/// The bacterium compares its reading with the one at the previous decision. If the
/// concentration rose it keeps running in the same direction (tumbling only with the small
/// probability `tumble_probability_improving`); otherwise it tumbles with probability
/// `tumble_probability_worsening` to a new direction turned uniformly within
/// `[-max_tumble_rad, max_tumble_rad]`. Each goal lies `run_length_m` ahead along the run
/// direction. Ring samples are not used (the bacterium has a single sensor), so an empty ring is
/// fine. Degenerate readings: equal readings count as "not improving" (tumble), so the search
/// never freezes.
#[derive(Debug, Clone)]
pub struct RunAndTumble {
    config: RunAndTumbleConfig,
    rng: ChaCha8Rng,
    /// (previous reading, run direction rad).
    memory: Option<(f64, f64)>,
}

impl RunAndTumble {
    /// A run-and-tumble expert with `config`, seeded with `seed`.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) from validation.
    pub fn new(config: RunAndTumbleConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            memory: None,
        })
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &RunAndTumbleConfig {
        &self.config
    }
}

impl Expert for RunAndTumble {
    fn name(&self) -> &'static str {
        "run-and-tumble"
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.memory = None;
    }

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        obs.validate()?;
        let c = obs.concentration;
        let direction = match self.memory {
            // First decision: run along the robot heading.
            None => obs.heading_rad,
            Some((previous, direction)) => {
                let p_tumble = if c > previous {
                    self.config.tumble_probability_improving
                } else {
                    self.config.tumble_probability_worsening
                };
                if self.rng.random::<f64>() < p_tumble {
                    let m = self.config.max_tumble_rad;
                    wrap_angle(direction + self.rng.random_range(-m..=m))
                } else {
                    direction
                }
            }
        };
        self.memory = Some((c, direction));
        Ok(obs.clamp_goal(obs.position + unit(direction) * self.config.run_length_m))
    }

    fn max_steps_per_goal(&self) -> Option<u32> {
        Some(self.config.max_steps_per_goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn keeps_running_while_improving_and_tumbles_otherwise() {
        let cfg = RunAndTumbleConfig {
            tumble_probability_improving: 0.0,
            ..RunAndTumbleConfig::default()
        };
        let mut e = RunAndTumble::new(cfg, 2).unwrap();
        let g0 = e
            .propose(&GasObservation::new(Point2::origin(), 0.5, 1.0, &[]))
            .unwrap();
        assert_relative_eq!(g0, Point2::origin() + unit(0.5) * 0.25, epsilon = 1e-12);
        let g1 = e
            .propose(&GasObservation::new(Point2::origin(), 0.0, 2.0, &[]))
            .unwrap();
        assert_relative_eq!(g1, g0, epsilon = 1e-12);
        // Falling reading: tumble with probability 1 to a new direction.
        let g2 = e
            .propose(&GasObservation::new(Point2::origin(), 0.0, 1.0, &[]))
            .unwrap();
        assert!((g2 - g0).norm() > 1e-9);
        assert_relative_eq!((g2 - Point2::origin()).norm(), 0.25, epsilon = 1e-12);
    }
}
