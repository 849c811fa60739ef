//! Shared test fixtures: concentration fields written from their closed forms, a ring sampler and
//! an idealised point-robot loop (no obstacles). Used by the integration tests and by the
//! `expert_table` example (which includes this file by path).

#![allow(
    dead_code,
    reason = "each test binary uses a different subset of the fixtures"
)]
#![allow(unreachable_pub, reason = "test fixture module")]
#![allow(missing_docs, reason = "test fixture module")]
#![allow(
    clippy::expect_used,
    reason = "test fixture: a failed expect is a failed test"
)]

use gasnav_expert::{Expert, GasObservation, RingSample, SearchArea};
use nalgebra::{Point2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A 2D concentration field the point robot samples.
pub trait Field {
    /// Concentration at `p` at the current time (may draw noise from the field's own RNG).
    fn sample(&mut self, p: Point2<f64>) -> f64;
    /// Advances time by `dt_s`.
    fn advance(&mut self, _dt_s: f64) {}
    /// The wind (where the air moves to), m/s, if the field has one.
    fn wind(&self, _p: Point2<f64>) -> Option<Vector2<f64>> {
        None
    }
}

/// Isotropic Gaussian `amplitude * exp(-|p - source|^2 / (2 sigma^2))` (the paper's field).
#[derive(Debug, Clone, Copy)]
pub struct Gaussian {
    pub source: Point2<f64>,
    pub amplitude: f64,
    pub sigma_m: f64,
}

impl Gaussian {
    pub fn value(&self, p: Point2<f64>) -> f64 {
        self.amplitude
            * (-(p - self.source).norm_squared() / (2.0 * self.sigma_m * self.sigma_m)).exp()
    }
}

impl Field for Gaussian {
    fn sample(&mut self, p: Point2<f64>) -> f64 {
        self.value(p)
    }
    /// An idealised anemometer for a diffusing source without mean flow: air moves away from the
    /// source (radial outflow), 0.5 m/s.
    fn wind(&self, p: Point2<f64>) -> Option<Vector2<f64>> {
        let d = p - self.source;
        let n = d.norm();
        (n > 0.0).then(|| d / n * 0.5)
    }
}

/// Sum of two Gaussians: a local optimum (weak) and the true source (strong).
#[derive(Debug, Clone, Copy)]
pub struct TwoGaussians {
    pub weak: Gaussian,
    pub strong: Gaussian,
}

impl Field for TwoGaussians {
    fn sample(&mut self, p: Point2<f64>) -> f64 {
        self.weak.value(p) + self.strong.value(p)
    }
}

/// Time-averaged Gaussian plume (closed form) with wind along `wind_dir`, crosswind spread
/// `sigma_y = sigma0 + spread * x_downwind`, times intermittent multiplicative noise that mimics
/// filaments: each reading is 0 with probability `intermittency`, otherwise the mean times a
/// log-normal factor (sigma `noise_sigma`, mean 1).
#[derive(Debug, Clone)]
pub struct NoisyPlume {
    pub source: Point2<f64>,
    /// Unit vector the air moves to.
    pub wind_dir: Vector2<f64>,
    pub wind_speed_mps: f64,
    pub amplitude: f64,
    pub sigma0_m: f64,
    pub spread: f64,
    pub intermittency: f64,
    pub noise_sigma: f64,
    pub rng: ChaCha8Rng,
}

impl NoisyPlume {
    pub fn new(source: Point2<f64>, wind_angle_rad: f64, seed: u64) -> Self {
        Self {
            source,
            wind_dir: Vector2::new(wind_angle_rad.cos(), wind_angle_rad.sin()),
            wind_speed_mps: 0.5,
            amplitude: 1.0,
            sigma0_m: 0.3,
            spread: 0.3,
            intermittency: 0.3,
            noise_sigma: 0.5,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// Mean concentration: downwind `A sigma0/sigma_y exp(-y^2/2 sigma_y^2)`; upwind an isotropic
    /// Gaussian of width sigma0 (continuous at the source).
    pub fn mean(&self, p: Point2<f64>) -> f64 {
        let d = p - self.source;
        let x = d.dot(&self.wind_dir);
        let y = d.x * -self.wind_dir.y + d.y * self.wind_dir.x;
        if x > 0.0 {
            let sy = self.sigma0_m + self.spread * x;
            self.amplitude * self.sigma0_m / sy * (-(y * y) / (2.0 * sy * sy)).exp()
        } else {
            self.amplitude * (-(x * x + y * y) / (2.0 * self.sigma0_m * self.sigma0_m)).exp()
        }
    }
}

impl Field for NoisyPlume {
    fn sample(&mut self, p: Point2<f64>) -> f64 {
        let mean = self.mean(p);
        if self.rng.random::<f64>() < self.intermittency {
            return 0.0;
        }
        // Box–Muller normal, log-normal factor with unit mean.
        let u1 = self.rng.random::<f64>().max(f64::MIN_POSITIVE);
        let u2 = self.rng.random::<f64>();
        let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        let s = self.noise_sigma;
        mean * (s * z - 0.5 * s * s).exp()
    }
    fn wind(&self, _p: Point2<f64>) -> Option<Vector2<f64>> {
        Some(self.wind_dir * self.wind_speed_mps)
    }
}

/// Idealised point robot: holonomic, moves `step_m` per control step toward the current goal.
#[derive(Debug, Clone, Copy)]
pub struct PointRobotConfig {
    /// Distance per control step, m (Burger forward speed 0.165 m/s x 0.5 s).
    pub step_m: f64,
    /// Goal counts as reached within this distance (the paper's L_g), m.
    pub goal_tolerance_m: f64,
    /// Success within this distance of the source (L_g), m.
    pub success_radius_m: f64,
    /// Step budget (the paper: 200).
    pub max_steps: u32,
    /// Ring: number of samples N and radius L_c, m.
    pub ring_samples: usize,
    pub ring_radius_m: f64,
    /// Control period, s (time the field advances per step).
    pub dt_s: f64,
}

impl Default for PointRobotConfig {
    fn default() -> Self {
        Self {
            step_m: 0.0825,
            goal_tolerance_m: 0.2,
            success_radius_m: 0.2,
            max_steps: 200,
            ring_samples: 8,
            ring_radius_m: 0.1,
            dt_s: 0.5,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeOutcome {
    pub success: bool,
    /// Steps taken (to success, or the budget).
    pub steps: u32,
    pub final_distance_m: f64,
    pub proposals: u32,
}

/// Fills `ring` with `n` samples on a circle of `radius_m` around `p`.
pub fn sample_ring(
    field: &mut impl Field,
    p: Point2<f64>,
    n: usize,
    radius_m: f64,
    ring: &mut Vec<RingSample>,
) {
    ring.clear();
    for k in 0..n {
        let a = std::f64::consts::TAU * k as f64 / n as f64;
        let q = p + Vector2::new(a.cos(), a.sin()) * radius_m;
        let c = field.sample(q);
        ring.push(RingSample::new(q, c));
    }
}

/// One episode's set-up: the field, where the robot starts and where the source is.
#[derive(Debug, Clone)]
pub struct Scenario<F> {
    pub field: F,
    pub start: Point2<f64>,
    pub start_heading_rad: f64,
    /// Success is reaching this point.
    pub source: Point2<f64>,
    pub area: Option<SearchArea>,
}

impl<F: Field> Scenario<F> {
    /// Runs one episode of `expert` (reset with `seed`); `on_proposal` sees every (position, goal).
    pub fn run(
        &mut self,
        expert: &mut dyn Expert,
        cfg: &PointRobotConfig,
        seed: u64,
        mut on_proposal: impl FnMut(Point2<f64>, Point2<f64>),
    ) -> EpisodeOutcome {
        let (source, area, field) = (self.source, self.area, &mut self.field);
        expert.reset(seed);
        let mut p = self.start;
        let mut heading = self.start_heading_rad;
        let mut goal: Option<Point2<f64>> = None;
        let mut steps_on_goal = 0;
        let mut ring = Vec::with_capacity(cfg.ring_samples);
        let mut proposals = 0;
        let max_per_goal = expert.max_steps_per_goal().unwrap_or(u32::MAX);
        for step in 0..cfg.max_steps {
            if (p - source).norm() < cfg.success_radius_m {
                return EpisodeOutcome {
                    success: true,
                    steps: step,
                    final_distance_m: (p - source).norm(),
                    proposals,
                };
            }
            let need = match goal {
                None => true,
                Some(g) => (g - p).norm() < cfg.goal_tolerance_m || steps_on_goal >= max_per_goal,
            };
            if need {
                sample_ring(field, p, cfg.ring_samples, cfg.ring_radius_m, &mut ring);
                let c = field.sample(p);
                let mut obs = GasObservation::new(p, heading, c, &ring).with_true_source(source);
                obs.wind_mps = field.wind(p);
                obs.search_area = area;
                let g = expert.propose(&obs).expect("valid observation");
                assert!(
                    g.x.is_finite() && g.y.is_finite(),
                    "{} proposed a non-finite goal",
                    expert.name()
                );
                on_proposal(p, g);
                goal = Some(g);
                steps_on_goal = 0;
                proposals += 1;
            }
            if let Some(g) = goal {
                let d = g - p;
                let n = d.norm();
                if n > 0.0 {
                    p += d * (cfg.step_m.min(n) / n);
                    heading = d.y.atan2(d.x);
                }
            }
            steps_on_goal += 1;
            field.advance(cfg.dt_s);
        }
        let success = (p - source).norm() < cfg.success_radius_m;
        EpisodeOutcome {
            success,
            steps: cfg.max_steps,
            final_distance_m: (p - source).norm(),
            proposals,
        }
    }
}

/// A start at a uniform distance in `[d_min, d_max]` from `source`, bearing uniform within
/// `half_width_rad` of `center_bearing_rad` (as seen from the source).
pub fn start_around(
    rng: &mut ChaCha8Rng,
    source: Point2<f64>,
    d_min: f64,
    d_max: f64,
    center_bearing_rad: f64,
    half_width_rad: f64,
) -> Point2<f64> {
    let d = rng.random_range(d_min..=d_max);
    let a = center_bearing_rad + rng.random_range(-half_width_rad..=half_width_rad);
    source + Vector2::new(a.cos(), a.sin()) * d
}

/// The AABB of `a` and `b`, grown by a random margin in [1, 2] m per side.
pub fn area_around(rng: &mut ChaCha8Rng, a: Point2<f64>, b: Point2<f64>) -> SearchArea {
    let mut m = || rng.random_range(1.0..=2.0);
    let min = Point2::new(a.x.min(b.x) - m(), a.y.min(b.y) - m());
    let max = Point2::new(a.x.max(b.x) + m(), a.y.max(b.y) + m());
    SearchArea::new(min, max).expect("finite corners")
}

/// Gaussian-field scenario of seed `seed`: source in a 4 x 4 m room, start 1.5–3.5 m away.
pub fn gaussian_scenario(seed: u64) -> Scenario<Gaussian> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6a09_e667_f3bc_c908);
    let source = Point2::new(rng.random_range(-2.0..=2.0), rng.random_range(-2.0..=2.0));
    let start = start_around(&mut rng, source, 1.5, 3.5, 0.0, std::f64::consts::PI);
    let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let area = area_around(&mut rng, start, source);
    Scenario {
        field: Gaussian {
            source,
            amplitude: 1.0,
            sigma_m: 1.0,
        },
        start,
        start_heading_rad: heading,
        source,
        area: Some(area),
    }
}

/// Plume scenario of seed `seed`: random wind direction, start 1.5–3.5 m downwind within
/// +-40 deg of the plume axis.
pub fn plume_scenario(seed: u64) -> Scenario<NoisyPlume> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0xbb67_ae85_84ca_a73b);
    let source = Point2::new(rng.random_range(-2.0..=2.0), rng.random_range(-2.0..=2.0));
    let wind = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let start = start_around(&mut rng, source, 1.5, 3.5, wind, 40f64.to_radians());
    let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let area = area_around(&mut rng, start, source);
    Scenario {
        field: NoisyPlume::new(source, wind, seed),
        start,
        start_heading_rad: heading,
        source,
        area: Some(area),
    }
}

/// Two-Gaussian scenario of seed `seed`: start at the origin; the weak optimum 1.0 m away in a
/// random direction; the strong source 3.0 m from the start, within +-`strong_half_angle_rad` of
/// the weak one's bearing.
pub fn two_gaussian_scenario(seed: u64, strong_half_angle_rad: f64) -> Scenario<TwoGaussians> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x3c6e_f372_fe94_f82b);
    let start = Point2::origin();
    let phi = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    let weak = start + Vector2::new(phi.cos(), phi.sin()) * 1.0;
    let psi = phi + rng.random_range(-strong_half_angle_rad..=strong_half_angle_rad);
    let strong = start + Vector2::new(psi.cos(), psi.sin()) * 3.0;
    let area = SearchArea::new(Point2::new(-4.0, -4.0), Point2::new(4.0, 4.0)).expect("area");
    let field = TwoGaussians {
        weak: Gaussian {
            source: weak,
            amplitude: 0.5,
            sigma_m: 0.4,
        },
        strong: Gaussian {
            source: strong,
            amplitude: 1.0,
            sigma_m: 0.6,
        },
    };
    Scenario {
        field,
        start,
        start_heading_rad: phi,
        source: strong,
        area: Some(area),
    }
}
