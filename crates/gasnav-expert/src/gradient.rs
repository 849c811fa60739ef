//! Gradient ascent on a least-squares gradient estimated from the ring samples, optionally
//! pooled over the readings of the last few proposals.

use std::collections::VecDeque;

use nalgebra::{Matrix2, Point2, Vector2};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{ExpertError, Result, check_positive, check_range};
use crate::expert::Expert;
use crate::geometry::{uniform_angle, unit};
use crate::observation::GasObservation;

/// Tunables of [`GradientAscent`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GradientConfig {
    /// Distance from the robot to each goal, m.
    pub step_m: f64,
    /// Schedule hint: control steps per goal at most, steps (>= 1).
    pub max_steps_per_goal: u32,
    /// Proposals whose readings the fit pools, the current one included (>= 1; 1 = the
    /// current ring only). See [`GradientAscent`].
    pub window_proposals: u32,
}

impl Default for GradientConfig {
    fn default() -> Self {
        Self {
            step_m: 0.25,
            max_steps_per_goal: 10,
            window_proposals: 1,
        }
    }
}

impl GradientConfig {
    /// The pooled setting of the session-8 experiments (docs/decisions.md): one proposal per
    /// control step, the goal 1 m ahead, the fit through the readings of the last 8 proposals.
    #[must_use]
    pub const fn pooled() -> Self {
        Self {
            step_m: 1.0,
            max_steps_per_goal: 1,
            window_proposals: 8,
        }
    }

    /// Checks every field against its documented range.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        check_positive("step_m", self.step_m)?;
        check_range(
            "max_steps_per_goal",
            f64::from(self.max_steps_per_goal),
            1.0,
            f64::INFINITY,
            "must be >= 1",
        )?;
        check_range(
            "window_proposals",
            f64::from(self.window_proposals),
            1.0,
            f64::INFINITY,
            "must be >= 1",
        )
    }
}

/// Least-squares concentration gradient at the robot, field unit per m, from its ring samples.
///
/// # Errors
/// [`ExpertError::TooFewRingSamples`] below two samples, [`ExpertError::DegenerateRing`] when the
/// sample offsets do not span the plane, or any error of [`GasObservation::validate`].
pub fn ring_gradient(obs: &GasObservation<'_>) -> Result<Vector2<f64>> {
    obs.validate_with_ring(2)?;
    let mut a = Matrix2::zeros();
    let mut b = Vector2::zeros();
    for s in obs.ring {
        let d = s.position - obs.position;
        a += d * d.transpose();
        b += d * (s.concentration - obs.concentration);
    }
    solve_normal_equations(&a, &b, "ring sample offsets are collinear")
}

/// `a^-1 b` for the 2 x 2 normal equations of a plane fit; [`ExpertError::DegenerateRing`] with
/// `reason` when `a` is (numerically) singular.
fn solve_normal_equations(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    reason: &'static str,
) -> Result<Vector2<f64>> {
    let det = a.determinant();
    let scale = a.trace();
    if det.is_nan() || det <= 1e-12 * scale * scale {
        return Err(ExpertError::DegenerateRing { reason });
    }
    let inv = Matrix2::new(a.m22, -a.m12, -a.m21, a.m11) / det;
    Ok(inv * b)
}

/// Least-squares concentration gradient, field unit per m, of the plane `C ≈ a + ∇C · p` with a
/// free offset `a` through `samples` (position, reading).
///
/// # Errors
/// [`ExpertError::DegenerateRing`] when the positions do not span the plane (fewer than three,
/// or all on one line).
pub fn pooled_gradient(samples: &[(Point2<f64>, f64)]) -> Result<Vector2<f64>> {
    let reason = "pooled sample positions are collinear";
    let Some(&(origin, _)) = samples.first() else {
        return Err(ExpertError::DegenerateRing { reason });
    };
    // Centre on the first sample first: the offsets, not the map coordinates, set the precision.
    let n = samples.len() as f64;
    let (mut mean_d, mut mean_c) = (Vector2::zeros(), 0.0);
    for (p, c) in samples {
        mean_d += p - origin;
        mean_c += c;
    }
    mean_d /= n;
    mean_c /= n;
    let mut a = Matrix2::zeros();
    let mut b = Vector2::zeros();
    for (p, c) in samples {
        let d = p - origin - mean_d;
        a += d * d.transpose();
        b += d * (c - mean_c);
    }
    solve_normal_equations(&a, &b, reason)
}

/// Gradient ascent on a least-squares gradient estimated from the ring samples.
///
/// Source: gradient-following chemotaxis as compared by Russell, Bab-Hadiashar, Shepherd & Wallace
/// (2003), "A comparison of reactive robot chemotaxis algorithms", Robotics and Autonomous Systems
/// 45(2):83–97; the two-sensor gradient rule goes back to Rozas, Morales & Vega (1991), "Artificial
/// smell detection for robotic navigation", Proc. ICAR.
///
/// With d_i = p_ei - p and Δ_i = C_ei - C, the plane fit `C_ei ≈ C + ∇C · d_i` gives the normal
/// equations `(Σ d_i d_iᵀ) ∇C = Σ d_i Δ_i`, solved in closed form (2 x 2). The goal is `step_m`
/// along ∇C / |∇C|. Needs two ring samples that are not collinear with the robot
/// ([`ExpertError::DegenerateRing`] otherwise). A zero gradient (all readings equal, e.g. all zero)
/// gives a step of `step_m` in a uniformly random direction (seeded), so the search keeps moving.
///
/// # Pooling over proposals (`window_proposals` > 1; not in the paper)
/// With noisy sensors one ring is a poor gradient sensor far from the source: its samples lie
/// 0.2 m apart, and where the field is weak their differences drown in the noise. The expert
/// then remembers the readings (robot and ring) of its last `window_proposals` proposals and
/// fits the plane `C ≈ a + ∇C · p` with a free offset through all of them ([`pooled_gradient`]):
/// the trajectory lengthens the baseline and the sample count averages the noise. The field is
/// assumed to change little over the window; older readings are dropped. A degenerate pooled fit
/// falls back to the current ring's.
#[derive(Debug, Clone)]
pub struct GradientAscent {
    config: GradientConfig,
    rng: ChaCha8Rng,
    /// Readings of the last `window_proposals` proposals, oldest first.
    history: VecDeque<Vec<(Point2<f64>, f64)>>,
    /// Scratch: the pooled readings.
    pooled: Vec<(Point2<f64>, f64)>,
}

impl GradientAscent {
    /// A gradient-ascent expert with `config`, seeded with `seed` (used only for zero gradients).
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`] from validation.
    pub fn new(config: GradientConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            history: VecDeque::new(),
            pooled: Vec::new(),
        })
    }

    /// The gradient of this proposal: the ring's, or the pooled one (see the type docs). A
    /// failed call leaves the history unchanged.
    fn gradient(&mut self, obs: &GasObservation<'_>) -> Result<Vector2<f64>> {
        let ring = ring_gradient(obs)?;
        let window = self.config.window_proposals as usize;
        if window <= 1 {
            return Ok(ring);
        }
        let mut readings = if self.history.len() >= window {
            self.history.pop_front().unwrap_or_default()
        } else {
            Vec::new()
        };
        readings.clear();
        readings.push((obs.position, obs.concentration));
        readings.extend(obs.ring.iter().map(|s| (s.position, s.concentration)));
        self.history.push_back(readings);
        self.pooled.clear();
        self.pooled.extend(self.history.iter().flatten().copied());
        Ok(pooled_gradient(&self.pooled).unwrap_or(ring))
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &GradientConfig {
        &self.config
    }
}

impl Expert for GradientAscent {
    fn name(&self) -> &'static str {
        if self.config.window_proposals > 1 {
            "gradient-pooled"
        } else {
            "gradient"
        }
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.history.clear();
    }

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        let gradient = self.gradient(obs)?;
        let norm = gradient.norm();
        let direction = if norm > 0.0 && norm.is_finite() {
            gradient / norm
        } else {
            unit(uniform_angle(&mut self.rng))
        };
        Ok(obs.clamp_goal(obs.position + direction * self.config.step_m))
    }

    fn max_steps_per_goal(&self) -> Option<u32> {
        Some(self.config.max_steps_per_goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::RingSample;
    use approx::assert_relative_eq;
    use rand::Rng;

    #[test]
    fn recovers_linear_field_gradient_exactly() {
        let grad = Vector2::new(0.7, -1.3);
        let p = Point2::new(2.0, -1.0);
        let c = |q: Point2<f64>| 5.0 + grad.dot(&(q - Point2::origin()));
        let ring: Vec<RingSample> = (0..5)
            .map(|k| {
                let q = p + unit(0.3 + 1.1 * k as f64) * 0.1;
                RingSample::new(q, c(q))
            })
            .collect();
        let g = ring_gradient(&GasObservation::new(p, 0.0, c(p), &ring)).unwrap();
        assert_relative_eq!(g, grad, epsilon = 1e-9);
    }

    #[test]
    fn collinear_ring_is_degenerate() {
        let p = Point2::origin();
        let ring = [
            RingSample::new(Point2::new(0.1, 0.0), 1.0),
            RingSample::new(Point2::new(-0.1, 0.0), 0.0),
        ];
        let err = ring_gradient(&GasObservation::new(p, 0.0, 0.5, &ring)).unwrap_err();
        assert!(matches!(err, ExpertError::DegenerateRing { .. }));
    }

    fn ring_at(p: Point2<f64>, mut c: impl FnMut(Point2<f64>) -> f64) -> Vec<RingSample> {
        (0..8)
            .map(|k| {
                let q = p + unit(std::f64::consts::FRAC_PI_4 * f64::from(k)) * 0.1;
                RingSample::new(q, c(q))
            })
            .collect()
    }

    #[test]
    fn pooled_fit_recovers_a_linear_field_along_a_trajectory() {
        let grad = Vector2::new(-0.4, 0.9);
        let c = |q: Point2<f64>| 3.0 + grad.dot(&q.coords);
        let samples: Vec<(Point2<f64>, f64)> = (0..5)
            .flat_map(|t| {
                let p = Point2::new(10.0 + 0.08 * f64::from(t), -7.0);
                ring_at(p, c)
                    .into_iter()
                    .map(|s| (s.position, s.concentration))
            })
            .collect();
        assert_relative_eq!(pooled_gradient(&samples).unwrap(), grad, epsilon = 1e-9);
        let line: Vec<(Point2<f64>, f64)> = (0..4)
            .map(|k| (Point2::new(f64::from(k), 2.0 * f64::from(k)), 1.0))
            .collect();
        assert!(matches!(
            pooled_gradient(&line),
            Err(ExpertError::DegenerateRing { .. })
        ));
        assert!(pooled_gradient(&[]).is_err());
    }

    /// Mean angle between the proposed step and the true gradient, rad, over `trials` walks of
    /// `window` proposals along x in a weak linear field with uniform reading noise.
    fn mean_heading_error(window: u32, trials: u32) -> f64 {
        let grad = Vector2::new(0.0, 0.05);
        let mut noise = ChaCha8Rng::seed_from_u64(17);
        let config = GradientConfig {
            window_proposals: window,
            ..GradientConfig::default()
        };
        let mut expert = GradientAscent::new(config, 3).unwrap();
        let mut total = 0.0;
        for trial in 0..trials {
            expert.reset(u64::from(trial));
            let mut goal = Point2::origin();
            let mut p = Point2::origin();
            for _ in 0..window {
                let mut c = |q: Point2<f64>| {
                    (1.0 + grad.dot(&q.coords) + noise.random_range(-0.02..=0.02)).max(0.0)
                };
                let here = c(p);
                let ring = ring_at(p, &mut c);
                goal = expert
                    .propose(&GasObservation::new(p, 0.0, here, &ring))
                    .unwrap();
                p.x += 0.08;
            }
            p.x -= 0.08;
            total += (goal - p).angle(&grad);
        }
        total / f64::from(trials)
    }

    #[test]
    fn pooling_over_proposals_averages_reading_noise() {
        // A 0.1 m ring sees differences of 0.01 under noise of +-0.02: its direction is nearly
        // random. Eight proposals 8 cm apart (72 readings over 0.76 m) point the right way.
        let ring_only = mean_heading_error(1, 200);
        let pooled = mean_heading_error(8, 200);
        assert!(ring_only > 0.6, "{ring_only}");
        assert!(pooled < 0.5 * ring_only, "{pooled} vs {ring_only}");
    }

    #[test]
    fn pooling_forgets_at_reset_and_a_window_of_zero_is_invalid() {
        let config = GradientConfig {
            window_proposals: 4,
            ..GradientConfig::default()
        };
        let mut expert = GradientAscent::new(config, 1).unwrap();
        assert_eq!(expert.name(), "gradient-pooled");
        let grad = Vector2::new(1.0, 0.0);
        let p = Point2::new(1.0, 1.0);
        let ring = ring_at(p, |q| 2.0 + grad.dot(&q.coords));
        expert
            .propose(&GasObservation::new(p, 0.0, 3.0, &ring))
            .unwrap();
        assert_eq!(expert.history.len(), 1);
        let bad = ring_at(p, |_| f64::NAN);
        assert!(
            expert
                .propose(&GasObservation::new(p, 0.0, 3.0, &bad))
                .is_err()
        );
        assert_eq!(expert.history.len(), 1, "a failed call keeps the history");
        expert.reset(2);
        assert!(expert.history.is_empty());
        let zero = GradientConfig {
            window_proposals: 0,
            ..GradientConfig::default()
        };
        assert!(matches!(
            GradientAscent::new(zero, 0),
            Err(ExpertError::InvalidConfig { .. })
        ));
    }
}
