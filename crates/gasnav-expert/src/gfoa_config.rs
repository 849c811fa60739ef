//! Configuration of [`Gfoa`](crate::Gfoa).

use serde::{Deserialize, Serialize};

use crate::error::{Result, check_positive, check_range};

/// How the Cauchy variate of Eq. 1 scales the step toward the best ring neighbour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CauchyStep {
    /// `|cauchy(0, 1)|`: the goal always lies on the side of the best neighbour, with a
    /// heavy-tailed length. The default; see docs/decisions.md for the measurement.
    #[default]
    HalfCauchy,
    /// The literal signed `cauchy(0, 1)` of Eq. 1: half of all goals point *away* from the best
    /// neighbour, so the goal has no drift toward the source (measured in the crate tests).
    Signed,
}

/// Tunables of GFOA (Eq. 1–2) and of the two additions against local optima.
///
/// The paper gives no numbers for GFOA; the defaults are chosen for a TurtleBot3-Burger-class
/// robot (0.165 m/s, 0.5 s control period) and a sampling ring of L_c = 0.1 m, and are justified in
/// docs/decisions.md. Every length is in the `map` frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GfoaConfig {
    /// Sign convention of the Cauchy factor of Eq. 1.
    pub cauchy_step: CauchyStep,
    /// Upper bound on the Eq. 1 step length |g - p|, m (bounds the heavy Cauchy tail).
    pub max_step_m: f64,
    /// Lower bound on the Eq. 1 step length, m; 0 keeps the paper's step (which can be far
    /// below the goal tolerance L_g). Must not exceed `max_step_m`.
    pub min_step_m: f64,
    /// Enables reverse (opposition-based) learning when the search stalls.
    pub reverse_learning: bool,
    /// Enables Cauchy random learning when the search stalls.
    pub cauchy_learning: bool,
    /// Consecutive proposals without a new best reading after which the search counts as
    /// trapped in a local optimum, proposals (>= 1).
    pub stall_proposals: u32,
    /// Relative gain over the best reading that counts as progress, dimensionless (>= 0):
    /// C(t) > (1 + ratio) * C_best.
    pub improvement_ratio: f64,
    /// Scale of the Cauchy random-learning jump length, m.
    pub cauchy_jump_scale_m: f64,
    /// Largest angle by which a reverse-learning jump is turned away from the exact opposite
    /// direction, rad in [0, pi] (drawn uniformly in [-spread, spread]).
    pub reverse_spread_rad: f64,
    /// Shortest escape jump (reverse or Cauchy learning), m.
    pub min_jump_m: f64,
    /// Longest escape jump (reverse or Cauchy learning), m. Must be >= `min_jump_m`.
    pub max_jump_m: f64,
    /// Schedule hint: control steps the caller should spend on one goal at most, steps (>= 1).
    pub max_steps_per_goal: u32,
}

impl Default for GfoaConfig {
    fn default() -> Self {
        Self {
            cauchy_step: CauchyStep::HalfCauchy,
            max_step_m: 1.0,
            min_step_m: 0.0,
            reverse_learning: true,
            cauchy_learning: true,
            stall_proposals: 8,
            improvement_ratio: 0.01,
            cauchy_jump_scale_m: 1.0,
            reverse_spread_rad: std::f64::consts::FRAC_PI_4,
            min_jump_m: 0.5,
            max_jump_m: 3.0,
            max_steps_per_goal: 40,
        }
    }
}

impl GfoaConfig {
    /// Plain GFOA, Eq. 1–2 only: both learning additions off, everything else default.
    #[must_use]
    pub fn plain() -> Self {
        Self {
            reverse_learning: false,
            cauchy_learning: false,
            ..Self::default()
        }
    }

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        check_positive("max_step_m", self.max_step_m)?;
        check_range(
            "min_step_m",
            self.min_step_m,
            0.0,
            self.max_step_m,
            "must be in [0, max_step_m]",
        )?;
        check_range(
            "stall_proposals",
            f64::from(self.stall_proposals),
            1.0,
            f64::INFINITY,
            "must be >= 1",
        )?;
        check_range(
            "improvement_ratio",
            self.improvement_ratio,
            0.0,
            f64::MAX,
            "must be finite and >= 0",
        )?;
        check_positive("cauchy_jump_scale_m", self.cauchy_jump_scale_m)?;
        check_range(
            "reverse_spread_rad",
            self.reverse_spread_rad,
            0.0,
            std::f64::consts::PI,
            "must be in [0, pi]",
        )?;
        check_positive("min_jump_m", self.min_jump_m)?;
        check_range(
            "max_jump_m",
            self.max_jump_m,
            self.min_jump_m,
            f64::MAX,
            "must be finite and >= min_jump_m",
        )?;
        check_range(
            "max_steps_per_goal",
            f64::from(self.max_steps_per_goal),
            1.0,
            f64::INFINITY,
            "must be >= 1",
        )?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_and_plain_are_valid() {
        assert!(GfoaConfig::default().validate().is_ok());
        let p = GfoaConfig::plain();
        assert!(p.validate().is_ok());
        assert!(!p.reverse_learning && !p.cauchy_learning);
    }

    #[test]
    fn rejects_bad_fields() {
        let bad = GfoaConfig {
            min_step_m: 2.0,
            ..GfoaConfig::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(crate::ExpertError::InvalidConfig {
                field: "min_step_m",
                ..
            })
        ));
        let bad = GfoaConfig {
            max_jump_m: 0.1,
            ..GfoaConfig::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(crate::ExpertError::InvalidConfig {
                field: "max_jump_m",
                ..
            })
        ));
        let bad = GfoaConfig {
            max_step_m: f64::NAN,
            ..GfoaConfig::default()
        };
        assert!(bad.validate().is_err());
        let bad = GfoaConfig {
            stall_proposals: 0,
            ..GfoaConfig::default()
        };
        assert!(bad.validate().is_err());
    }
}
