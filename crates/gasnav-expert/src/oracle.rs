//! The oracle: the true source as the goal (phase-1 training and navigation-only tables).

use nalgebra::Point2;

use crate::error::{ExpertError, Result};
use crate::expert::Expert;
use crate::observation::GasObservation;

/// Proposes the true source position, Sec. V-B ("accurate gas source location information as
/// guidance", phase 1 of training) and the navigation-only experiment of Table II.
///
/// The source comes from [`GasObservation::true_source`] or, when that is `None`, from a fixed
/// source given to [`Oracle::with_source`]. The goal is clamped into the search area, if any.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Oracle {
    fixed_source: Option<Point2<f64>>,
}

impl Oracle {
    /// An oracle that reads the source from each observation.
    #[must_use]
    pub const fn new() -> Self {
        Self { fixed_source: None }
    }

    /// An oracle with a fixed source, `map` frame, m (used when the observation has none).
    ///
    /// # Errors
    /// [`ExpertError::NonFiniteObservation`] when `source` is not finite.
    pub fn with_source(source: Point2<f64>) -> Result<Self> {
        if source.x.is_finite() && source.y.is_finite() {
            Ok(Self {
                fixed_source: Some(source),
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
        "oracle"
    }

    fn reset(&mut self, _seed: u64) {}

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        obs.validate()?;
        let source = obs
            .true_source
            .or(self.fixed_source)
            .ok_or(ExpertError::MissingTrueSource)?;
        Ok(obs.clamp_goal(source))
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
    }
}
