//! Gradient ascent on a least-squares gradient estimated from the ring samples.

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
}

impl Default for GradientConfig {
    fn default() -> Self {
        Self {
            step_m: 0.25,
            max_steps_per_goal: 10,
        }
    }
}

impl GradientConfig {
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
    let det = a.determinant();
    let scale = a.trace();
    if det.is_nan() || det <= 1e-12 * scale * scale {
        return Err(ExpertError::DegenerateRing {
            reason: "ring sample offsets are collinear",
        });
    }
    let inv = Matrix2::new(a.m22, -a.m12, -a.m21, a.m11) / det;
    Ok(inv * b)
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
#[derive(Debug, Clone)]
pub struct GradientAscent {
    config: GradientConfig,
    rng: ChaCha8Rng,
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
        })
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &GradientConfig {
        &self.config
    }
}

impl Expert for GradientAscent {
    fn name(&self) -> &'static str {
        "gradient"
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        let gradient = ring_gradient(obs)?;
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
}
