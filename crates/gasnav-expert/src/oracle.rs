//! The oracle: the true source as the goal (phase-1 training and navigation-only tables), or
//! a goal a fixed step toward it.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::error::{ExpertError, Result, check_positive};
use crate::expert::Expert;
use crate::geometry::bound_length;
use crate::observation::GasObservation;

/// Proposes the true source position, Sec. V-B ("accurate gas source location information as
/// guidance", phase 1 of training) and the navigation-only experiment of Table II.
///
/// The source comes from [`GasObservation::true_source`] or, when that is `None`, from a fixed
/// source given to [`Oracle::with_source`]. The goal is clamped into the search area, if any.
///
/// [`Oracle::ahead`] caps the goal at a fixed distance from the robot along the straight line to
/// the source (the source itself once it is that close) and asks for a new goal every control
/// step. Not in the paper: it gives phase-1 training a K that looks like a local expert's,
/// one step ahead, e.g. [`GradientConfig::pooled`](crate::GradientConfig::pooled)'s 1 m.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Oracle {
    fixed_source: Option<Point2<f64>>,
    step_m: Option<f64>,
}

/// Tunables of [`Oracle::ahead`] (`ExpertConfig::OracleAhead`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OracleAheadConfig {
    /// Distance from the robot to each goal at most, m.
    pub step_m: f64,
}

impl Default for OracleAheadConfig {
    /// 1 m, the step of [`GradientConfig::pooled`](crate::GradientConfig::pooled).
    fn default() -> Self {
        Self { step_m: 1.0 }
    }
}

impl OracleAheadConfig {
    /// Checks `step_m` (finite, positive).
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`] naming `step_m`.
    pub fn validate(&self) -> Result<()> {
        check_positive("step_m", self.step_m)
    }
}

impl Oracle {
    /// An oracle that reads the source from each observation.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            fixed_source: None,
            step_m: None,
        }
    }

    /// An oracle whose goal is at most `config.step_m` from the robot, toward the source; it
    /// asks for a new goal every control step ([`Expert::max_steps_per_goal`] = 1).
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`] when `step_m` is not finite and positive.
    pub fn ahead(config: OracleAheadConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            fixed_source: None,
            step_m: Some(config.step_m),
        })
    }

    /// An oracle with a fixed source, `map` frame, m (used when the observation has none).
    ///
    /// # Errors
    /// [`ExpertError::NonFiniteObservation`] when `source` is not finite.
    pub fn with_source(source: Point2<f64>) -> Result<Self> {
        if source.x.is_finite() && source.y.is_finite() {
            Ok(Self {
                fixed_source: Some(source),
                step_m: None,
            })
        } else {
            Err(ExpertError::NonFiniteObservation {
                field: "true_source",
                index: None,
            })
        }
    }
}

impl Expert for Oracle {
    fn name(&self) -> &'static str {
        if self.step_m.is_some() {
            "oracle-ahead"
        } else {
            "oracle"
        }
    }

    fn reset(&mut self, _seed: u64) {}

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        obs.validate()?;
        let source = obs
            .true_source
            .or(self.fixed_source)
            .ok_or(ExpertError::MissingTrueSource)?;
        let to_source = source - obs.position;
        let goal = match self.step_m {
            Some(step) if to_source.norm() > step => {
                obs.position + bound_length(to_source, 0.0, step)
            }
            _ => source,
        };
        Ok(obs.clamp_goal(goal))
    }

    fn max_steps_per_goal(&self) -> Option<u32> {
        self.step_m.map(|_| 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn returns_observation_source_then_fixed_then_errors() {
        let obs = GasObservation::new(Point2::origin(), 0.0, 0.0, &[]);
        let mut o = Oracle::new();
        assert_eq!(o.propose(&obs), Err(ExpertError::MissingTrueSource));
        let s = Point2::new(2.0, 1.0);
        assert_eq!(o.propose(&obs.with_true_source(s)), Ok(s));
        let mut f = Oracle::with_source(Point2::new(-1.0, 0.5)).unwrap();
        assert_eq!(f.propose(&obs), Ok(Point2::new(-1.0, 0.5)));
        assert_eq!(f.propose(&obs.with_true_source(s)), Ok(s));
        assert!(Oracle::with_source(Point2::new(f64::NAN, 0.0)).is_err());
        assert_eq!(o.max_steps_per_goal(), None);
    }

    #[test]
    fn ahead_steps_toward_the_source_and_stops_on_it() {
        let mut o = Oracle::ahead(OracleAheadConfig { step_m: 1.0 }).unwrap();
        assert_eq!(o.name(), "oracle-ahead");
        assert_eq!(o.max_steps_per_goal(), Some(1));
        let s = Point2::new(3.0, 4.0);
        let far = GasObservation::new(Point2::origin(), 0.0, 0.0, &[]).with_true_source(s);
        let g = o.propose(&far).unwrap();
        assert!((g - Point2::new(0.6, 0.8)).norm() < 1e-12);
        let near = GasObservation::new(Point2::new(2.5, 4.0), 0.0, 0.0, &[]).with_true_source(s);
        assert_eq!(o.propose(&near), Ok(s));
        let none = GasObservation::new(Point2::origin(), 0.0, 0.0, &[]);
        assert_eq!(o.propose(&none), Err(ExpertError::MissingTrueSource));
        for step_m in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(Oracle::ahead(OracleAheadConfig { step_m }).is_err());
        }
    }
}
