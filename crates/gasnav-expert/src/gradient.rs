//! Gradient ascent on a least-squares gradient estimated from the ring samples, optionally
//! pooled over the readings of the last few proposals, optionally stopping at the peak of a
//! fitted paraboloid near the source.

use std::collections::VecDeque;

use nalgebra::{Matrix2, Matrix4, Point2, Vector2, Vector4};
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
    /// Put the goal at the peak of the paraboloid fitted through the same readings
    /// ([`fitted_peak`]) when that peak is nearer than `step_m` (not in the paper; default
    /// off). See [`GradientAscent`].
    pub peak_goal: bool,
}

impl Default for GradientConfig {
    fn default() -> Self {
        Self {
            step_m: 0.25,
            max_steps_per_goal: 10,
            window_proposals: 1,
            peak_goal: false,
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
            peak_goal: false,
        }
    }

    /// [`GradientConfig::pooled`] with its goal stopped at the fitted peak near the source
    /// (`peak_goal`; session 21, `configs/expert-pooled-peak.toml`).
    #[must_use]
    pub const fn pooled_peak() -> Self {
        Self {
            peak_goal: true,
            ..Self::pooled()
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

/// Standard errors by which [`fitted_peak`]'s curvature must lie below 0.
pub const PEAK_MIN_T: f64 = 3.0;

/// Peak of the isotropic paraboloid `C ≈ a + g·d + (k/2)|d|²`, `d = p - origin`, fitted by least
/// squares through `samples` (position, reading): `origin - g / k` when the fit is concave
/// (`k < 0`).
///
/// A smooth single-peaked field is concave near its peak (an isotropic Gaussian of width sigma
/// within sqrt(2) sigma of it, where its Laplacian is negative), and there the fitted peak is a
/// Newton step toward the source: for that Gaussian, readings about a point r from the source
/// put the peak 2r / (2 - r²/sigma²) away, 3 % beyond the source at r = sigma / 4 and 14 % at
/// sigma / 2.
///
/// The curvature must be told apart from the readings' scatter about the fit: `k` at least
/// [`PEAK_MIN_T`] standard errors below 0 (the least-squares standard error, from the residuals
/// over `n - 4` degrees of freedom). Filament-like readings (gaps and spikes) give a concave fit
/// somewhere as often as not; without this test its "peak" pulls the goal to a spot beside the
/// robot, and the pooled expert's success on docs/experts.md's intermittent plume falls from
/// 54 % to 0.4 %.
///
/// `None` when the fit is convex, flat (curvature below 1e-9 of the largest reading over the
/// samples' spread) or not significantly concave, or when the positions do not determine the
/// four coefficients with a residual to spare (five samples or fewer, all on one line, or all
/// on one circle about `origin`).
#[must_use]
pub fn fitted_peak(samples: &[(Point2<f64>, f64)], origin: &Point2<f64>) -> Option<Point2<f64>> {
    let (a, b) = paraboloid_normal_equations(samples, origin);
    let (mut spread, mut largest) = (0.0_f64, 0.0_f64);
    for (p, c) in samples {
        spread = spread.max((p - origin).norm_squared());
        largest = largest.max(c.abs());
    }
    let cholesky = a.cholesky()?;
    let pivots = cholesky.l_dirty().diagonal();
    let (lo, hi) = pivots
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &v| {
            (lo.min(v * v), hi.max(v * v))
        });
    // False for a NaN pivot too.
    let determined = lo > 1e-12 * hi;
    if !determined {
        return None;
    }
    let coef = cholesky.solve(&b);
    let k = coef[3];
    let concave = -k * spread > 1e-9 * largest;
    let dof = samples.len().saturating_sub(4);
    if !concave || dof == 0 {
        return None;
    }
    let rss: f64 = samples
        .iter()
        .map(|(p, c)| (c - paraboloid_features(p - origin).dot(&coef)).powi(2))
        .sum();
    let k_variance = rss / dof as f64 * cholesky.solve(&Vector4::new(0.0, 0.0, 0.0, 1.0))[3];
    let significant = k * k >= PEAK_MIN_T * PEAK_MIN_T * k_variance;
    if !significant {
        return None;
    }
    let peak = origin - Vector2::new(coef[1], coef[2]) / k;
    (peak.x.is_finite() && peak.y.is_finite()).then_some(peak)
}

/// The regressors `(1, d.x, d.y, |d|²/2)` of [`fitted_peak`]'s paraboloid at offset `d`.
fn paraboloid_features(d: Vector2<f64>) -> Vector4<f64> {
    Vector4::new(1.0, d.x, d.y, 0.5 * d.norm_squared())
}

/// The least-squares normal equations `(Σ x xᵀ, Σ x c)` of [`fitted_peak`]'s paraboloid through
/// `samples`, offsets from `origin`.
fn paraboloid_normal_equations(
    samples: &[(Point2<f64>, f64)],
    origin: &Point2<f64>,
) -> (Matrix4<f64>, Vector4<f64>) {
    let mut a = Matrix4::zeros();
    let mut b = Vector4::zeros();
    for (p, c) in samples {
        let x = paraboloid_features(p - origin);
        a += x * x.transpose();
        b += x * *c;
    }
    (a, b)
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
///
/// # Stopping at the peak (`peak_goal`; not in the paper)
/// A goal always `step_m` ahead overshoots near the source: 0.3 m from it, a 1 m step puts the
/// goal 0.7 m beyond, and a policy reading the goal's distance is told the source is still 1 m
/// away. With `peak_goal` the expert also fits a paraboloid through the same readings (the
/// pooled ones, or the current ring and robot reading) and, when that fit is concave and its
/// peak nearer than `step_m`, the goal is the peak ([`fitted_peak`]); otherwise the step above.
/// docs/training.md ("Session 21") has the measured reason.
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

    /// The peak of the paraboloid through this proposal's readings ([`fitted_peak`]), after
    /// [`Self::gradient`] stored them.
    fn peak(&mut self, obs: &GasObservation<'_>) -> Option<Point2<f64>> {
        if self.config.window_proposals <= 1 {
            self.pooled.clear();
            self.pooled.push((obs.position, obs.concentration));
            self.pooled
                .extend(obs.ring.iter().map(|s| (s.position, s.concentration)));
        }
        fitted_peak(&self.pooled, &obs.position)
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &GradientConfig {
        &self.config
    }
}

impl Expert for GradientAscent {
    fn name(&self) -> &'static str {
        match (self.config.window_proposals > 1, self.config.peak_goal) {
            (true, true) => "gradient-pooled-peak",
            (true, false) => "gradient-pooled",
            (false, true) => "gradient-peak",
            (false, false) => "gradient",
        }
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.history.clear();
    }

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        let gradient = self.gradient(obs)?;
        if self.config.peak_goal
            && let Some(peak) = self.peak(obs)
            && (peak - obs.position).norm() < self.config.step_m
        {
            return Ok(obs.clamp_goal(peak));
        }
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

    #[test]
    fn fitted_peak_recovers_a_concave_paraboloid_and_refuses_the_rest() {
        let source = Point2::new(1.5, -2.0);
        let bowl = |q: Point2<f64>| 2.0 - 0.8 * (q - source).norm_squared();
        let walk = |c: &dyn Fn(Point2<f64>) -> f64| -> Vec<(Point2<f64>, f64)> {
            (0..3)
                .flat_map(|t| {
                    let p = Point2::new(0.6 + 0.08 * f64::from(t), -1.7);
                    std::iter::once((p, c(p))).chain(
                        ring_at(p, c)
                            .into_iter()
                            .map(|s| (s.position, s.concentration)),
                    )
                })
                .collect()
        };
        let robot = Point2::new(0.76, -1.7);
        let peak = fitted_peak(&walk(&bowl), &robot).unwrap();
        assert_relative_eq!(peak, source, epsilon = 1e-9);
        let dome = |q: Point2<f64>| 1.0 + (q - source).norm_squared();
        assert_eq!(fitted_peak(&walk(&dome), &robot), None, "convex");
        assert_eq!(fitted_peak(&walk(&|_| 0.7), &robot), None, "flat");
        assert_eq!(fitted_peak(&walk(&|_| 0.0), &robot), None, "no gas");
        let circle: Vec<(Point2<f64>, f64)> = ring_at(robot, bowl)
            .into_iter()
            .map(|s| (s.position, s.concentration))
            .collect();
        assert_eq!(
            fitted_peak(&circle, &robot),
            None,
            "one circle about the robot"
        );
        assert_eq!(fitted_peak(&circle[..3], &robot), None, "three samples");
        assert_eq!(fitted_peak(&[], &robot), None);
    }

    /// The goals of two pooled experts, with and without `peak_goal`, after a walk of eight
    /// proposals 8 cm apart along x that ends `end_m` short of a Gaussian source (sigma 2 m).
    fn goals_after_a_walk(end_m: f64) -> (Point2<f64>, Point2<f64>, Point2<f64>) {
        let source = Point2::new(3.0, 1.0);
        let c = |q: Point2<f64>| (-(q - source).norm_squared() / 8.0).exp();
        let mut plain = GradientAscent::new(GradientConfig::pooled(), 4).unwrap();
        let mut peaked = GradientAscent::new(GradientConfig::pooled_peak(), 4).unwrap();
        let mut goals = (Point2::origin(), Point2::origin());
        for t in 0..8 {
            let p = source - Vector2::new(end_m + 0.08 * f64::from(7 - t), 0.0);
            let ring = ring_at(p, c);
            let obs = GasObservation::new(p, 0.0, c(p), &ring);
            goals = (plain.propose(&obs).unwrap(), peaked.propose(&obs).unwrap());
        }
        (goals.0, goals.1, source)
    }

    #[test]
    fn a_peak_goal_stops_at_a_gaussian_source_and_leaves_far_goals_alone() {
        let (plain, peaked, source) = goals_after_a_walk(0.3);
        assert!((plain - source).norm() > 0.6, "the 1 m step overshoots");
        // The readings span 0.3-0.9 m from the source, where the fitted peak lies a few
        // per cent of that distance beyond it (5 cm here): well inside the 0.2 m tolerance.
        let miss = (peaked - source).norm();
        assert!(miss < 0.08, "{miss}");
        // 3.5 m out the Gaussian (sigma 2 m) is convex: the step is the plain one.
        let (plain, peaked, _) = goals_after_a_walk(3.5);
        assert_eq!(plain, peaked);
    }

    #[test]
    fn fitted_peak_ignores_the_concave_fits_of_scattered_readings() {
        // A gentle slope read through filament-like noise (30 % gaps, the rest scaled by a
        // factor in 0.5-1.5): the fit is concave in about half the windows, never significantly.
        let mut noise = ChaCha8Rng::seed_from_u64(5);
        let (mut concave, mut peaks) = (0, 0);
        for _ in 0..200 {
            let mut c = |q: Point2<f64>| {
                let mean = 1.0 + 0.05 * q.x;
                if noise.random_bool(0.3) {
                    0.0
                } else {
                    mean * noise.random_range(0.5..1.5)
                }
            };
            let samples: Vec<(Point2<f64>, f64)> = (0..8)
                .flat_map(|t| {
                    let p = Point2::new(0.08 * f64::from(t), 0.0);
                    let here = c(p);
                    std::iter::once((p, here))
                        .chain(
                            ring_at(p, &mut c)
                                .into_iter()
                                .map(|s| (s.position, s.concentration)),
                        )
                        .collect::<Vec<_>>()
                })
                .collect();
            let robot = Point2::new(0.56, 0.0);
            peaks += usize::from(fitted_peak(&samples, &robot).is_some());
            concave += usize::from(paraboloid_curvature(&samples, &robot) < 0.0);
        }
        assert!(concave > 50, "{concave}");
        assert!(peaks <= 4, "{peaks} of 200");
    }

    /// The curvature `k` of the least-squares paraboloid, without [`fitted_peak`]'s tests.
    fn paraboloid_curvature(samples: &[(Point2<f64>, f64)], origin: &Point2<f64>) -> f64 {
        let (a, b) = paraboloid_normal_equations(samples, origin);
        a.cholesky().unwrap().solve(&b)[3]
    }
}
