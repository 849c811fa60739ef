//! Filament (puff) dispersion after Farrell et al. (2002) and GADEN (Monroy et al., 2017).
//!
//! Farrell, Murlis, Long, Li, Cardé, "Filament-based atmospheric dispersion model to
//! achieve short time-scale structure of odor plumes", *Environmental Fluid Mechanics* 2,
//! 2002; Monroy, Hernandez-Bennets, Fan, Lilienthal, Gonzalez-Jimenez, "GADEN: a 3D gas
//! dispersion simulator for mobile robot olfaction in realistic environments", *Sensors* 17,
//! 2017.
//!
//! # Model
//! - The source releases `release_rate_hz` filaments per second, each carrying
//!   `Q / release_rate_hz` of gas (`Q` = `emission_rate`, concentration units x m^3/s).
//! - The wind is uniform in space: `w(t) = U + m(t)` where `m` is a 2D Ornstein–Uhlenbeck
//!   (coloured-noise) meander of standard deviation `meander_std_mps` per axis and
//!   correlation time `meander_correlation_s`, updated exactly:
//!   `m <- m e^(-dt/tau) + sigma sqrt(1 - e^(-2 dt/tau)) N(0, I)`. Filaments released at
//!   different times leave in different directions, which makes the plume meander.
//! - Each filament moves with the wind plus a small-scale random walk of diffusivity `K`
//!   (`filament_diffusivity_m2ps`): `x <- x + w dt + sqrt(2 K dt) N(0, I3)`; it reflects at
//!   the ground `z = 0`. Because the wind is uniform in space, one `advance` moves every
//!   filament by the shared wind path integral plus a single random-walk increment of
//!   variance `2 K dt_total` (exact in distribution; one draw per filament per call).
//! - Each filament is an isotropic 3D Gaussian whose variance grows linearly with age
//!   (GADEN): `sigma^2(a) = sigma_0^2 + gamma a`; it contributes
//!   `q_f / ((2 pi)^(3/2) sigma^3) exp(-r^2 / (2 sigma^2))` within `cutoff_sigmas * sigma`
//!   (0 beyond).
//! - Filaments leave the model when older than `max_age_s` or outside the domain bounds.
//!
//! # Cost
//! After each [`advance`](ConcentrationField::advance) the filaments are binned on a 2D grid
//! of `bin_size_m` cells: each filament is listed in every bin its cut-off disk touches, so
//! a query reads one bin instead of every filament. Buffers are reused between steps (no
//! allocation per step once the filament count has peaked). All randomness comes from one
//! `ChaCha8Rng` seeded at construction or [`FilamentModel::reset`]: the same seed and the
//! same sequence of `advance` calls give bitwise-identical fields.

use nalgebra::{Point3, Vector2, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::error::{PlumeError, Result, check_non_negative, check_point, check_positive};
use crate::field::{Bounds2, ConcentrationField, check_dt};

/// Parameters of a [`FilamentModel`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilamentConfig {
    /// Source rate `Q` (concentration units x m^3/s). Default 1.0.
    pub emission_rate: f64,
    /// Filaments released per second (1/s). Default 10 (GADEN's default rate order).
    pub release_rate_hz: f64,
    /// Mean wind `U` (m/s, map frame, horizontal). Default (0.5, 0.0). Zero is allowed
    /// (pure meander and diffusion).
    pub wind_mps: Vector2<f64>,
    /// Standard deviation of the coloured-noise meander per axis (m/s). Default 0.15 m/s.
    pub meander_std_mps: f64,
    /// Correlation time of the meander (s). Default 5 s.
    pub meander_correlation_s: f64,
    /// Filament radius (Gaussian sigma) at release (m). Default 0.05 m.
    pub initial_sigma_m: f64,
    /// Growth rate `gamma` of the filament variance (m^2/s). Default 0.005 m^2/s.
    pub growth_m2ps: f64,
    /// Small-scale random-walk diffusivity `K` of filament centres (m^2/s). Default 0.002.
    pub filament_diffusivity_m2ps: f64,
    /// Filaments older than this are removed (s). Default 40 s.
    pub max_age_s: f64,
    /// At most this many filaments exist; releases beyond it are skipped (logged). Default 20000.
    pub max_filaments: usize,
    /// Internal integration step (s); `advance(dt)` takes `ceil(dt / time_step_s)` equal
    /// sub-steps. Default 0.1 s.
    pub time_step_s: f64,
    /// A filament contributes only within this many sigmas of its centre. Default 3.
    pub cutoff_sigmas: f64,
    /// Side of the query bins (m). Default 0.5 m.
    pub bin_size_m: f64,
    /// Seconds of release and transport run at construction and at every
    /// [`reset`](FilamentModel::reset), so the plume is established when a search starts
    /// (s, >= 0; at most 10^7 sub-steps). Default 0: an empty room, the source just opened.
    pub spin_up_s: f64,
}

impl Default for FilamentConfig {
    fn default() -> Self {
        Self {
            emission_rate: 1.0,
            release_rate_hz: 10.0,
            wind_mps: Vector2::new(0.5, 0.0),
            meander_std_mps: 0.15,
            meander_correlation_s: 5.0,
            initial_sigma_m: 0.05,
            growth_m2ps: 0.005,
            filament_diffusivity_m2ps: 0.002,
            max_age_s: 40.0,
            max_filaments: 20_000,
            time_step_s: 0.1,
            cutoff_sigmas: 3.0,
            bin_size_m: 0.5,
            spin_up_s: 0.0,
        }
    }
}

impl FilamentConfig {
    /// Checks every parameter.
    ///
    /// # Errors
    /// [`PlumeError::NotPositive`], [`PlumeError::Negative`] for out-of-range numbers,
    /// [`PlumeError::InvalidWind`] for a non-finite wind, [`PlumeError::InvalidConfig`] for
    /// `max_filaments == 0`.
    pub fn validate(&self) -> Result<()> {
        check_positive("emission_rate", self.emission_rate)?;
        check_positive("release_rate_hz", self.release_rate_hz)?;
        if !(self.wind_mps.x.is_finite() && self.wind_mps.y.is_finite()) {
            return Err(PlumeError::InvalidWind {
                x_mps: self.wind_mps.x,
                y_mps: self.wind_mps.y,
            });
        }
        check_non_negative("meander_std_mps", self.meander_std_mps)?;
        check_positive("meander_correlation_s", self.meander_correlation_s)?;
        check_positive("initial_sigma_m", self.initial_sigma_m)?;
        check_non_negative("growth_m2ps", self.growth_m2ps)?;
        check_non_negative("filament_diffusivity_m2ps", self.filament_diffusivity_m2ps)?;
        check_positive("max_age_s", self.max_age_s)?;
        check_positive("time_step_s", self.time_step_s)?;
        check_positive("cutoff_sigmas", self.cutoff_sigmas)?;
        check_positive("bin_size_m", self.bin_size_m)?;
        check_non_negative("spin_up_s", self.spin_up_s)?;
        if self.spin_up_s / self.time_step_s > 1.0e7 {
            return Err(PlumeError::InvalidConfig(format!(
                "spin_up_s = {} s would take more than 10^7 sub-steps of {} s",
                self.spin_up_s, self.time_step_s
            )));
        }
        if self.max_filaments == 0 {
            return Err(PlumeError::InvalidConfig(
                "max_filaments must be >= 1".into(),
            ));
        }
        Ok(())
    }
}

/// One puff: centre and age.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Filament {
    position_m: Point3<f64>,
    age_s: f64,
}

/// Precomputed query form of a filament.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kernel {
    x: f64,
    y: f64,
    z: f64,
    inv_two_sigma_sq: f64,
    cutoff_sq: f64,
    amplitude: f64,
}

/// A time-varying filament plume (see the module docs for the equations).
#[derive(Debug, Clone)]
pub struct FilamentModel {
    config: FilamentConfig,
    source_m: Point3<f64>,
    bounds: Bounds2,
    rng: ChaCha8Rng,
    filaments: Vec<Filament>,
    meander_mps: Vector2<f64>,
    release_accumulator: f64,
    time_s: f64,
    skipped_releases: u64,
    /// Cumulative wind displacement after each sub-step of the current advance (m).
    wind_path: Vec<Vector2<f64>>,
    // Query index.
    nbx: usize,
    nby: usize,
    kernels: Vec<Kernel>,
    bin_start: Vec<u32>,
    bin_items: Vec<u32>,
}

impl FilamentModel {
    /// A model whose source at `source_m` (map frame, m) has released for `spin_up_s` (no
    /// filaments yet by default), filaments kept while inside `bounds` (xy), randomness drawn
    /// from `seed`.
    ///
    /// # Errors
    /// Config and bounds validation errors; [`PlumeError::SourceOutsideDomain`] when the
    /// source lies outside `bounds`; [`PlumeError::InvalidConfig`] when the bins would be
    /// more than 4 million.
    pub fn new(
        config: FilamentConfig,
        source_m: Point3<f64>,
        bounds: Bounds2,
        seed: u64,
    ) -> Result<Self> {
        config.validate()?;
        bounds.validate()?;
        check_point("source_m", &source_m)?;
        if !bounds.contains(source_m.x, source_m.y) {
            return Err(PlumeError::SourceOutsideDomain {
                x_m: source_m.x,
                y_m: source_m.y,
            });
        }
        let nbx = (bounds.width_m() / config.bin_size_m).ceil().max(1.0);
        let nby = (bounds.height_m() / config.bin_size_m).ceil().max(1.0);
        if nbx * nby > 4.0e6 {
            return Err(PlumeError::InvalidConfig(format!(
                "{nbx} x {nby} query bins: raise bin_size_m"
            )));
        }
        let (nbx, nby) = (nbx as usize, nby as usize);
        let mut model = Self {
            config,
            source_m,
            bounds,
            rng: ChaCha8Rng::seed_from_u64(seed),
            filaments: Vec::new(),
            meander_mps: Vector2::zeros(),
            release_accumulator: 0.0,
            time_s: 0.0,
            skipped_releases: 0,
            wind_path: Vec::new(),
            nbx,
            nby,
            kernels: Vec::new(),
            bin_start: vec![0; nbx * nby + 1],
            bin_items: Vec::new(),
        };
        model.spin_up();
        Ok(model)
    }

    /// Empties the plume, restarts time and randomness from `seed`, and runs the spin-up
    /// (`spin_up_s`; the model's time then starts at `spin_up_s`).
    pub fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.filaments.clear();
        self.meander_mps = Vector2::zeros();
        self.release_accumulator = 0.0;
        self.time_s = 0.0;
        self.skipped_releases = 0;
        self.spin_up();
    }

    /// Runs `spin_up_s` of release and transport from the current (empty) state, in sub-steps
    /// of at most `time_step_s` (validated to be at most 10^7 of them), and rebuilds the index.
    fn spin_up(&mut self) {
        let spin_s = self.config.spin_up_s;
        if spin_s > 0.0 {
            let n = (spin_s / self.config.time_step_s).ceil().max(1.0);
            self.evolve(n as usize, spin_s / n);
            self.time_s = spin_s;
        }
        self.rebuild_index();
    }

    /// Moves the source (e.g. per episode) without clearing filaments; call
    /// [`reset`](Self::reset) for a clean start.
    ///
    /// # Errors
    /// [`PlumeError::NotFinite`] / [`PlumeError::SourceOutsideDomain`] for a bad source.
    pub fn set_source(&mut self, source_m: Point3<f64>) -> Result<()> {
        check_point("source_m", &source_m)?;
        if !self.bounds.contains(source_m.x, source_m.y) {
            return Err(PlumeError::SourceOutsideDomain {
                x_m: source_m.x,
                y_m: source_m.y,
            });
        }
        self.source_m = source_m;
        Ok(())
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &FilamentConfig {
        &self.config
    }

    /// Number of live filaments.
    #[must_use]
    pub fn filament_count(&self) -> usize {
        self.filaments.len()
    }

    /// Releases skipped because `max_filaments` was reached (since the last reset).
    #[must_use]
    pub fn skipped_releases(&self) -> u64 {
        self.skipped_releases
    }

    /// Current wind `U + m(t)` (m/s).
    #[must_use]
    pub fn current_wind_mps(&self) -> Vector2<f64> {
        self.config.wind_mps + self.meander_mps
    }

    /// Centres (m) of the live filaments, oldest first.
    pub fn filament_positions(&self) -> impl Iterator<Item = Point3<f64>> + '_ {
        self.filaments.iter().map(|f| f.position_m)
    }

    fn normal(&mut self) -> f64 {
        StandardNormal.sample(&mut self.rng)
    }

    /// Evolves the plume over `n` sub-steps of `dt` seconds.
    ///
    /// The wind is uniform in space, so a filament's displacement over the whole call is the
    /// wind path integral (shared by all filaments, from the meander sub-steps) plus one
    /// Gaussian random-walk increment of variance `2 K t`: the same distribution as stepping
    /// each filament per sub-step, with one draw per filament per call. Reflection at
    /// `z = 0` is applied to the end position (reflected Brownian motion is `|W|`).
    fn evolve(&mut self, n: usize, dt: f64) {
        let cfg = self.config;
        let total_s = n as f64 * dt;
        // Meander path (exact OU update) and cumulative wind displacement after each sub-step.
        let a = (-dt / cfg.meander_correlation_s).exp();
        let b = cfg.meander_std_mps * (1.0 - a * a).max(0.0).sqrt();
        self.wind_path.clear();
        let mut d = Vector2::zeros();
        for _ in 0..n {
            let (n1, n2) = (self.normal(), self.normal());
            self.meander_mps = self.meander_mps * a + Vector2::new(n1, n2) * b;
            d += (cfg.wind_mps + self.meander_mps) * dt;
            self.wind_path.push(d);
        }
        let total = d;
        let k2 = 2.0 * cfg.filament_diffusivity_m2ps;
        // Move and age the existing filaments.
        let step = (k2 * total_s).sqrt();
        for k in 0..self.filaments.len() {
            let (nx, ny, nz) = (self.normal(), self.normal(), self.normal());
            if let Some(f) = self.filaments.get_mut(k) {
                f.position_m.x += total.x + step * nx;
                f.position_m.y += total.y + step * ny;
                f.position_m.z = (f.position_m.z + step * nz).abs();
                f.age_s += total_s;
            }
        }
        // Releases at the end of each sub-step, carried by the rest of the wind path.
        for i in 0..n {
            self.release_accumulator += cfg.release_rate_hz * dt;
            while self.release_accumulator >= 1.0 {
                self.release_accumulator -= 1.0;
                if self.filaments.len() >= cfg.max_filaments {
                    self.skipped_releases += 1;
                    continue;
                }
                let done = self.wind_path.get(i).copied().unwrap_or(total);
                let rest_s = (n - 1 - i) as f64 * dt;
                let step = (k2 * rest_s).sqrt();
                let (nx, ny, nz) = (self.normal(), self.normal(), self.normal());
                let s = self.source_m;
                self.filaments.push(Filament {
                    position_m: Point3::new(
                        s.x + (total.x - done.x) + step * nx,
                        s.y + (total.y - done.y) + step * ny,
                        (s.z + step * nz).abs(),
                    ),
                    age_s: rest_s,
                });
            }
        }
        let bounds = self.bounds;
        let max_age = cfg.max_age_s;
        self.filaments
            .retain(|f| f.age_s <= max_age && bounds.contains(f.position_m.x, f.position_m.y));
    }

    fn rebuild_index(&mut self) {
        let cfg = &self.config;
        let amount = cfg.emission_rate / cfg.release_rate_hz;
        let norm = (2.0 * std::f64::consts::PI).powf(1.5);
        self.kernels.clear();
        self.kernels.extend(self.filaments.iter().map(|f| {
            let s2 = cfg.initial_sigma_m * cfg.initial_sigma_m + cfg.growth_m2ps * f.age_s;
            Kernel {
                x: f.position_m.x,
                y: f.position_m.y,
                z: f.position_m.z,
                inv_two_sigma_sq: 0.5 / s2,
                cutoff_sq: cfg.cutoff_sigmas * cfg.cutoff_sigmas * s2,
                amplitude: amount / (norm * s2 * s2.sqrt()),
            }
        }));
        let (nbx, nby) = (self.nbx, self.nby);
        let inv_bin = 1.0 / cfg.bin_size_m;
        let (x0, y0) = (self.bounds.min_m.x, self.bounds.min_m.y);
        let bin_range = |k: &Kernel| {
            let r = k.cutoff_sq.sqrt();
            let clampi = |v: f64, n: usize| (v.max(0.0) as usize).min(n - 1);
            (
                clampi(((k.x - r) - x0) * inv_bin, nbx),
                clampi(((k.x + r) - x0) * inv_bin, nbx),
                clampi(((k.y - r) - y0) * inv_bin, nby),
                clampi(((k.y + r) - y0) * inv_bin, nby),
            )
        };
        // Counting sort into CSR: count, prefix sum, fill.
        self.bin_start.clear();
        self.bin_start.resize(nbx * nby + 1, 0);
        for k in &self.kernels {
            let (i0, i1, j0, j1) = bin_range(k);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    if let Some(c) = self.bin_start.get_mut(j * nbx + i + 1) {
                        *c += 1;
                    }
                }
            }
        }
        for b in 1..self.bin_start.len() {
            self.bin_start[b] += self.bin_start[b - 1];
        }
        let total = self.bin_start.last().copied().unwrap_or(0) as usize;
        self.bin_items.clear();
        self.bin_items.resize(total, 0);
        // Reuse bin_start[b] as the write cursor of bin b, then shift back.
        for (idx, k) in self.kernels.iter().enumerate() {
            let (i0, i1, j0, j1) = bin_range(k);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    let b = j * nbx + i;
                    if let Some(cursor) = self.bin_start.get_mut(b) {
                        if let Some(slot) = self.bin_items.get_mut(*cursor as usize) {
                            *slot = idx as u32;
                        }
                        *cursor += 1;
                    }
                }
            }
        }
        for b in (1..self.bin_start.len()).rev() {
            self.bin_start[b] = self.bin_start[b - 1];
        }
        if let Some(first) = self.bin_start.first_mut() {
            *first = 0;
        }
    }
}

impl ConcentrationField for FilamentModel {
    fn concentration(&self, point_m: &Point3<f64>) -> f64 {
        let inv_bin = 1.0 / self.config.bin_size_m;
        let fx = (point_m.x - self.bounds.min_m.x) * inv_bin;
        let fy = (point_m.y - self.bounds.min_m.y) * inv_bin;
        if !(fx >= 0.0 && fy >= 0.0 && point_m.z.is_finite()) {
            return 0.0;
        }
        let (i, j) = (fx as usize, fy as usize);
        if i >= self.nbx || j >= self.nby {
            return 0.0;
        }
        let b = j * self.nbx + i;
        let (Some(&s), Some(&e)) = (self.bin_start.get(b), self.bin_start.get(b + 1)) else {
            return 0.0;
        };
        let items = self.bin_items.get(s as usize..e as usize).unwrap_or(&[]);
        let mut c = 0.0;
        for &idx in items {
            if let Some(k) = self.kernels.get(idx as usize) {
                let (dx, dy, dz) = (point_m.x - k.x, point_m.y - k.y, point_m.z - k.z);
                let r2 = dx * dx + dy * dy + dz * dz;
                if r2 < k.cutoff_sq {
                    c += k.amplitude * (-r2 * k.inv_two_sigma_sq).exp();
                }
            }
        }
        c
    }

    fn advance(&mut self, dt_s: f64) -> Result<()> {
        check_dt(dt_s)?;
        if dt_s == 0.0 {
            return Ok(());
        }
        let n = (dt_s / self.config.time_step_s).ceil().max(1.0);
        if n > 1.0e7 {
            return Err(PlumeError::InvalidConfig(format!(
                "advance({dt_s} s) would take {n} sub-steps"
            )));
        }
        let dt = dt_s / n;
        let before = self.skipped_releases;
        self.evolve(n as usize, dt);
        if self.skipped_releases > before {
            tracing::warn!(
                skipped = self.skipped_releases - before,
                max = self.config.max_filaments,
                "filament releases skipped at max_filaments"
            );
        }
        self.time_s += dt_s;
        self.rebuild_index();
        Ok(())
    }

    fn time_s(&self) -> f64 {
        self.time_s
    }

    fn source_position(&self) -> Point3<f64> {
        self.source_m
    }

    fn wind_at(&self, _point_m: &Point3<f64>) -> Option<Vector3<f64>> {
        let w = self.current_wind_mps();
        Some(Vector3::new(w.x, w.y, 0.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    fn bounds() -> Bounds2 {
        Bounds2::new(Point2::new(-2.0, -4.0), Point2::new(12.0, 4.0)).unwrap()
    }

    /// Brute force: sum over every filament, no bins.
    fn brute(m: &FilamentModel, p: &Point3<f64>) -> f64 {
        m.kernels
            .iter()
            .map(|k| {
                let r2 = (p.x - k.x).powi(2) + (p.y - k.y).powi(2) + (p.z - k.z).powi(2);
                if r2 < k.cutoff_sq {
                    k.amplitude * (-r2 * k.inv_two_sigma_sq).exp()
                } else {
                    0.0
                }
            })
            .sum()
    }

    #[test]
    fn binned_query_equals_brute_force() {
        let mut m = FilamentModel::new(
            FilamentConfig::default(),
            Point3::new(0.0, 0.0, 0.2),
            bounds(),
            7,
        )
        .unwrap();
        m.advance(20.0).unwrap();
        assert!(m.filament_count() > 150, "{}", m.filament_count());
        for k in 0..200 {
            let p = Point3::new(-1.0 + 0.06 * k as f64, -1.0 + 0.01 * k as f64, 0.2);
            let (a, b) = (m.concentration(&p), brute(&m, &p));
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1e-300),
                "{a} vs {b} at {p}"
            );
        }
    }

    #[test]
    fn release_count_matches_rate() {
        let cfg = FilamentConfig {
            max_age_s: 1000.0,
            wind_mps: Vector2::new(0.1, 0.0),
            meander_std_mps: 0.0,
            ..Default::default()
        };
        let mut m = FilamentModel::new(cfg, Point3::new(0.0, 0.0, 0.2), bounds(), 1).unwrap();
        m.advance(10.0).unwrap();
        // 10 Hz for 10 s, allowing for accumulator round-off at the last sub-step.
        assert!(
            (99..=100).contains(&m.filament_count()),
            "{}",
            m.filament_count()
        );
    }

    #[test]
    fn spin_up_equals_advancing_an_empty_model_and_repeats_after_reset() {
        let spun = FilamentConfig {
            spin_up_s: 12.0,
            ..Default::default()
        };
        let source = Point3::new(-2.0, 0.0, 0.2);
        let mut a = FilamentModel::new(spun, source, bounds(), 7).unwrap();
        let mut b = FilamentModel::new(FilamentConfig::default(), source, bounds(), 7).unwrap();
        assert_eq!(b.filament_count(), 0);
        b.advance(12.0).unwrap();
        assert!(a.filament_count() > 50, "{}", a.filament_count());
        assert_eq!(a.filament_count(), b.filament_count());
        assert_eq!(a.time_s(), 12.0);
        let probe = Point3::new(-1.0, 0.0, 0.2);
        assert_eq!(a.concentration(&probe), b.concentration(&probe));
        let before: Vec<_> = a.filament_positions().collect();
        a.advance(1.0).unwrap();
        a.reset(7);
        assert_eq!(a.filament_positions().collect::<Vec<_>>(), before);
        for spin_up_s in [-1.0, f64::NAN, 1.0e9] {
            let bad = FilamentConfig {
                spin_up_s,
                ..Default::default()
            };
            assert!(FilamentModel::new(bad, source, bounds(), 0).is_err());
        }
    }

    #[test]
    fn max_filaments_caps_releases() {
        let cfg = FilamentConfig {
            max_filaments: 5,
            ..Default::default()
        };
        let mut m = FilamentModel::new(cfg, Point3::new(0.0, 0.0, 0.2), bounds(), 1).unwrap();
        m.advance(2.0).unwrap();
        assert_eq!(m.filament_count(), 5);
        assert!(m.skipped_releases() > 0);
    }

    #[test]
    fn rejects_bad_config_and_source() {
        let cfg = FilamentConfig {
            initial_sigma_m: -0.1,
            ..Default::default()
        };
        assert!(FilamentModel::new(cfg, Point3::origin(), bounds(), 0).is_err());
        let cfg = FilamentConfig {
            wind_mps: Vector2::new(f64::NAN, 0.0),
            ..Default::default()
        };
        assert!(matches!(
            cfg.validate(),
            Err(PlumeError::InvalidWind { .. })
        ));
        assert!(matches!(
            FilamentModel::new(
                FilamentConfig::default(),
                Point3::new(50.0, 0.0, 0.0),
                bounds(),
                0
            ),
            Err(PlumeError::SourceOutsideDomain { .. })
        ));
    }
}
