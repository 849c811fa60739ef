//! Surge-cast (moth-inspired): the expert and its config.

use nalgebra::{Point2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ExpertError, Result, check_positive, check_range};
use crate::expert::Expert;
use crate::observation::GasObservation;

/// Tunables of [`SurgeCast`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurgeCastConfig {
    /// Reading at or above which the robot counts as in the plume, field unit (>= 0); set it to
    /// the sensor's detection limit.
    pub detection_threshold: f64,
    /// Upwind distance of a surge goal, m.
    pub surge_length_m: f64,
    /// Crosswind length of the first cast leg, m.
    pub cast_width_m: f64,
    /// Factor by which each cast leg is longer than the previous one (>= 1).
    pub cast_growth: f64,
    /// Longest cast leg, m (>= `cast_width_m`).
    pub max_cast_m: f64,
    /// Downwind drift of each cast leg, m (>= 0).
    pub cast_downwind_m: f64,
    /// Slowest wind that still defines an upwind direction, m/s.
    pub min_wind_mps: f64,
    /// Relative loss criterion, in [0, 1): the plume also counts as lost when C(t) falls below
    /// `loss_ratio` times the highest reading of the current track (e.g. after passing the
    /// source upwind); 0 keeps the pure threshold test.
    pub loss_ratio: f64,
    /// Factor in (0, 1] applied to that highest reading after every cast leg, so a long-lost
    /// plume can be re-acquired at lower concentrations.
    pub reference_decay: f64,
    /// Schedule hint: control steps per goal at most, steps (>= 1).
    pub max_steps_per_goal: u32,
}

impl Default for SurgeCastConfig {
    fn default() -> Self {
        Self {
            detection_threshold: 1e-3,
            surge_length_m: 0.25,
            cast_width_m: 0.4,
            cast_growth: 1.5,
            max_cast_m: 3.0,
            cast_downwind_m: 0.3,
            min_wind_mps: 0.01,
            loss_ratio: 0.5,
            reference_decay: 0.8,
            max_steps_per_goal: 40,
        }
    }
}

impl SurgeCastConfig {
    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        check_range(
            "detection_threshold",
            self.detection_threshold,
            0.0,
            f64::MAX,
            "must be finite and >= 0",
        )?;
        check_positive("surge_length_m", self.surge_length_m)?;
        check_positive("cast_width_m", self.cast_width_m)?;
        check_range(
            "cast_growth",
            self.cast_growth,
            1.0,
            f64::MAX,
            "must be finite and >= 1",
        )?;
        check_range(
            "max_cast_m",
            self.max_cast_m,
            self.cast_width_m,
            f64::MAX,
            "must be finite and >= cast_width_m",
        )?;
        check_range(
            "cast_downwind_m",
            self.cast_downwind_m,
            0.0,
            f64::MAX,
            "must be finite and >= 0",
        )?;
        check_positive("min_wind_mps", self.min_wind_mps)?;
        check_range(
            "loss_ratio",
            self.loss_ratio,
            0.0,
            1.0 - f64::EPSILON,
            "must be in [0, 1)",
        )?;
        check_positive("reference_decay", self.reference_decay)?;
        check_range(
            "reference_decay",
            self.reference_decay,
            0.0,
            1.0,
            "must be in (0, 1]",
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

/// Phase of the surge-cast state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum SurgeCastPhase {
    /// In the plume: moving upwind.
    Surge,
    /// Plume lost: the given cast leg (0-based) is under way.
    Cast {
        /// Index of the current cast leg since the plume was lost.
        leg: u32,
    },
}

/// Surge-cast, the moth-inspired plume tracker: surge upwind while in the plume, cast crosswind
/// with widening legs when it is lost.
///
/// Source: Kennedy & Marsh (1974), "Pheromone-regulated anemotaxis in flying moths", Science
/// 184(4140):999–1001; as robot algorithms: Ishida, Kagawa, Nakamoto & Moriizumi (1996),
/// "Odor-source localization in the clean room by an autonomous mobile sensing system", Sensors
/// and Actuators B 33:115–121, and Lochmatter & Martinoli (2009), "Tracking odor plumes in a
/// laminar wind field with bio-inspired algorithms", Experimental Robotics (ISER 2008), Springer
/// STAR 54:473–482 (surge-cast; the silkworm-moth algorithm is the paper's ref. \[14\]).
///
/// Upwind is `-wind / |wind|` ([`GasObservation::wind_mps`] is where the air moves to). In the
/// plume (C(t) >= `detection_threshold` and C(t) >= `loss_ratio` times the highest reading of the
/// track, which decays by `reference_decay` per cast leg) the goal is `surge_length_m` upwind.
/// The relative test detects passing the source (readings fall upwind of it) and the plume edge
/// (readings fall as the plume narrows), which the pure threshold of the classic algorithm cannot;
/// on intermittent (filament-like) readings it mistakes every gap for a loss, so set
/// `loss_ratio = 0` there (docs/experts.md has both). After losing it, the
/// k-th cast leg (k = 0, 1, ...) goes `cast_width_m * cast_growth^k` (at most `max_cast_m`)
/// crosswind, alternating sides (the first side drawn from the seed), plus `cast_downwind_m`
/// downwind so an overshoot past the source is recovered. A new detection ends the cast.
/// Needs wind: [`ExpertError::MissingWind`] without it. In a calm (a measured wind below
/// `min_wind_mps`, e.g. while a meandering draught turns) it keeps the last upwind direction it
/// measured in the episode, and before it has measured one it proposes its own position (it
/// waits for the wind) and keeps its phase. Ring samples are not used.
#[derive(Debug, Clone)]
pub struct SurgeCast {
    config: SurgeCastConfig,
    rng: ChaCha8Rng,
    phase: Option<SurgeCastPhase>,
    /// +1 (left of upwind) or -1 (right) for the next cast leg.
    side: f64,
    /// Highest reading of the current track (decayed while casting), field unit.
    reference: f64,
    /// Last upwind unit vector measured at or above `min_wind_mps` in this episode.
    upwind: Option<Vector2<f64>>,
}

impl SurgeCast {
    /// A surge-cast expert with `config`, seeded with `seed` (picks the first cast side).
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`] from validation.
    pub fn new(config: SurgeCastConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        let mut s = Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            phase: None,
            side: 1.0,
            reference: 0.0,
            upwind: None,
        };
        s.reset(seed);
        Ok(s)
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &SurgeCastConfig {
        &self.config
    }

    /// Phase after the last proposal; `None` before the first.
    #[must_use]
    pub const fn phase(&self) -> Option<SurgeCastPhase> {
        self.phase
    }
}

impl Expert for SurgeCast {
    fn name(&self) -> &'static str {
        "surge-cast"
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.phase = None;
        self.reference = 0.0;
        self.upwind = None;
        self.side = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
    }

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        obs.validate()?;
        let wind = obs.wind_mps.ok_or(ExpertError::MissingWind)?;
        let speed = wind.norm();
        if speed >= self.config.min_wind_mps {
            self.upwind = Some(-wind / speed);
        }
        let Some(upwind) = self.upwind else {
            return Ok(obs.clamp_goal(obs.position));
        };
        let crosswind = Vector2::new(-upwind.y, upwind.x);
        let cfg = self.config;
        let c = obs.concentration;
        let in_plume = c >= cfg.detection_threshold && c >= cfg.loss_ratio * self.reference;
        let (step, phase) = if in_plume {
            self.reference = self.reference.max(c);
            (upwind * cfg.surge_length_m, SurgeCastPhase::Surge)
        } else {
            let leg = match self.phase {
                Some(SurgeCastPhase::Cast { leg }) => leg.saturating_add(1),
                _ => 0,
            };
            let exponent = i32::try_from(leg).unwrap_or(i32::MAX);
            let length = (cfg.cast_width_m * cfg.cast_growth.powi(exponent)).min(cfg.max_cast_m);
            // The first leg goes one width to a side; later legs cross back over the start.
            let step = crosswind * (self.side * length) - upwind * cfg.cast_downwind_m;
            self.side = -self.side;
            self.reference *= cfg.reference_decay;
            (step, SurgeCastPhase::Cast { leg })
        };
        self.phase = Some(phase);
        Ok(obs.clamp_goal(obs.position + step))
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
    fn surges_upwind_then_casts_with_growing_alternating_legs() {
        let mut s = SurgeCast::new(SurgeCastConfig::default(), 4).unwrap();
        let p = Point2::new(0.0, 0.0);
        let wind = Vector2::new(1.0, 0.0); // air moves to +x: upwind is -x.
        let g = s
            .propose(&GasObservation::new(p, 0.0, 1.0, &[]).with_wind(wind))
            .unwrap();
        assert_relative_eq!(g, Point2::new(-0.25, 0.0), epsilon = 1e-12);
        assert_eq!(s.phase(), Some(SurgeCastPhase::Surge));
        let g0 = s
            .propose(&GasObservation::new(p, 0.0, 0.0, &[]).with_wind(wind))
            .unwrap();
        let g1 = s
            .propose(&GasObservation::new(p, 0.0, 0.0, &[]).with_wind(wind))
            .unwrap();
        assert_eq!(s.phase(), Some(SurgeCastPhase::Cast { leg: 1 }));
        assert!(g0.y * g1.y < 0.0, "legs alternate sides");
        assert_relative_eq!(g0.y.abs(), 0.4, epsilon = 1e-12);
        assert_relative_eq!(g1.y.abs(), 0.6, epsilon = 1e-12);
        assert_relative_eq!(g0.x, 0.3, epsilon = 1e-12);
    }

    #[test]
    fn missing_wind_is_an_error_and_a_calm_keeps_the_last_upwind() {
        let mut s = SurgeCast::new(SurgeCastConfig::default(), 4).unwrap();
        let p = Point2::new(1.0, 2.0);
        let obs = GasObservation::new(p, 0.0, 1.0, &[]);
        assert_eq!(s.propose(&obs), Err(ExpertError::MissingWind));
        let calm = obs.with_wind(Vector2::new(0.001, 0.0));
        // No upwind measured yet: wait where it is, in no phase.
        assert_eq!(s.propose(&calm), Ok(p));
        assert_eq!(s.phase(), None);
        let wind = obs.with_wind(Vector2::new(0.0, 0.5)); // upwind is -y.
        assert_relative_eq!(
            s.propose(&wind).unwrap(),
            Point2::new(1.0, 1.75),
            epsilon = 1e-12
        );
        // Calm again, same reading: it still surges, along the direction it last measured.
        assert_relative_eq!(
            s.propose(&calm).unwrap(),
            Point2::new(1.0, 1.75),
            epsilon = 1e-12
        );
        s.reset(4);
        assert_eq!(s.propose(&calm), Ok(p));
    }
}
