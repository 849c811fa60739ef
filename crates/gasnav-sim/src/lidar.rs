//! VLP-16-class LiDAR: configuration, the reusable scan buffer and the caster trait.
//!
//! Beam (channel k, column j) leaves the `velodyne` origin with elevation
//! e_k = e_min + k (e_max - e_min) / (channels - 1) and azimuth a_j = -pi + (j + 1/2) 2 pi / columns
//! (counter-clockwise from the `velodyne` x axis), i.e. direction
//! (cos e cos a, cos e sin a, sin e). Column centres sit half a column off +-pi, so
//! `floor((atan2(y, x) + pi) / (2 pi / columns))` recovers the column of a point.
//! A beam with no return within `max_range_m` yields no point.

use std::sync::{Mutex, OnceLock};

use nalgebra::{Isometry3, Point3};
use rand::Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::obstacle::{Obstacle, Room};

/// LiDAR parameters; `Default` is a Velodyne VLP-16 at its native 0.2 deg azimuth resolution.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LidarConfig {
    /// Number of laser channels (rows) (count; VLP-16: 16).
    pub channels: usize,
    /// Elevation of the lowest channel (rad; VLP-16: -15 deg).
    pub min_elevation_rad: f64,
    /// Elevation of the highest channel (rad; VLP-16: +15 deg).
    pub max_elevation_rad: f64,
    /// Azimuth columns over 360 deg (count; VLP-16 at 0.2 deg: 1800).
    pub columns: usize,
    /// Maximum range; farther surfaces give no return (m; VLP-16: 100).
    pub max_range_m: f64,
    /// Standard deviation of additive Gaussian range noise (m; 0 = exact; VLP-16 spec: 0.03).
    pub range_noise_std_m: f64,
}

impl Default for LidarConfig {
    fn default() -> Self {
        Self {
            channels: 16,
            min_elevation_rad: (-15.0f64).to_radians(),
            max_elevation_rad: 15.0f64.to_radians(),
            columns: 1800,
            max_range_m: 100.0,
            range_noise_std_m: 0.0,
        }
    }
}

impl LidarConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: f64, reason| {
            Err(SimError::InvalidConfig {
                field,
                value,
                reason,
            })
        };
        if self.channels == 0 || self.channels > 1024 {
            return bad("channels", self.channels as f64, "must be in 1..=1024");
        }
        if self.columns == 0 || self.columns > 36_000 {
            return bad("columns", self.columns as f64, "must be in 1..=36000");
        }
        let half_pi = std::f64::consts::FRAC_PI_2;
        for (field, v) in [
            ("min_elevation_rad", self.min_elevation_rad),
            ("max_elevation_rad", self.max_elevation_rad),
        ] {
            if !(v.is_finite() && v.abs() < half_pi) {
                return bad(field, v, "must be finite and within (-pi/2, pi/2)");
            }
        }
        if self.max_elevation_rad < self.min_elevation_rad
            || (self.channels == 1 && self.max_elevation_rad != self.min_elevation_rad)
        {
            return bad(
                "max_elevation_rad",
                self.max_elevation_rad,
                "must be >= min_elevation_rad (equal for one channel)",
            );
        }
        if !(self.max_range_m.is_finite() && self.max_range_m > 0.0) {
            return bad(
                "max_range_m",
                self.max_range_m,
                "must be positive and finite",
            );
        }
        if !(self.range_noise_std_m.is_finite() && self.range_noise_std_m >= 0.0) {
            return bad(
                "range_noise_std_m",
                self.range_noise_std_m,
                "must be >= 0 and finite",
            );
        }
        Ok(())
    }

    /// Elevation of channel `k` (rad).
    #[must_use]
    pub fn elevation_rad(&self, k: usize) -> f64 {
        if self.channels <= 1 {
            return self.min_elevation_rad;
        }
        self.min_elevation_rad
            + k as f64 * (self.max_elevation_rad - self.min_elevation_rad)
                / (self.channels - 1) as f64
    }

    /// Azimuth of column `j` in the `velodyne` frame (rad, in (-pi, pi)).
    #[must_use]
    pub fn azimuth_rad(&self, j: usize) -> f64 {
        -std::f64::consts::PI + (j as f64 + 0.5) * std::f64::consts::TAU / self.columns as f64
    }
}

/// A reusable scan buffer: ranges per beam and the returned points in the `velodyne` frame.
///
/// Create it once per LiDAR configuration; casting into it allocates nothing. The points are
/// built from the ranges on the first [`points`](Self::points) call after each scan, so a
/// caller that only reads [`ranges_m`](Self::ranges_m) (a range-image encoder) does not pay
/// for them.
#[derive(Debug)]
pub struct LidarScan {
    config: LidarConfig,
    /// (sin, cos, tan) of each channel's elevation.
    pub(crate) elevation: Vec<(f64, f64, f64)>,
    /// (sin, cos) of each column's azimuth.
    pub(crate) azimuth: Vec<(f64, f64)>,
    /// Range per beam, `[channel][column]` (m); NaN = no return.
    pub(crate) ranges_m: Vec<f32>,
    /// The returned points of the latest scan, once built.
    points: OnceLock<Vec<Point3<f32>>>,
    /// The point buffer while `points` is empty, kept so rebuilding allocates nothing.
    spare: Mutex<Vec<Point3<f32>>>,
}

impl Clone for LidarScan {
    fn clone(&self) -> Self {
        Self {
            config: self.config.clone(),
            elevation: self.elevation.clone(),
            azimuth: self.azimuth.clone(),
            ranges_m: self.ranges_m.clone(),
            points: self.points.clone(),
            spare: Mutex::new(Vec::new()),
        }
    }
}

impl LidarScan {
    /// A buffer for `config`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] when `config` is invalid.
    pub fn new(config: &LidarConfig) -> Result<Self> {
        config.validate()?;
        let elevation = (0..config.channels)
            .map(|k| {
                let e = config.elevation_rad(k);
                (e.sin(), e.cos(), e.tan())
            })
            .collect();
        let azimuth = (0..config.columns)
            .map(|j| config.azimuth_rad(j).sin_cos())
            .collect();
        let n = config.channels * config.columns;
        let points = OnceLock::new();
        // A fresh buffer has no returns (every range NaN): no points.
        let _ = points.set(Vec::with_capacity(n));
        Ok(Self {
            config: config.clone(),
            elevation,
            azimuth,
            ranges_m: vec![f32::NAN; n],
            points,
            spare: Mutex::new(Vec::new()),
        })
    }

    /// The configuration this buffer was made for.
    #[must_use]
    pub fn config(&self) -> &LidarConfig {
        &self.config
    }

    /// Returned points in the `velodyne` frame (m), channel-major, NaN-free.
    #[must_use]
    ///
    /// Built from the ranges on the first call after each scan (same values as building them
    /// in the scan: `f64` products `r cos(e) cos(a)`, `r cos(e) sin(a)`, `r sin(e)` rounded
    /// to `f32`); later calls return the same slice.
    pub fn points(&self) -> &[Point3<f32>] {
        self.points.get_or_init(|| {
            let mut points = match self.spare.lock() {
                Ok(mut spare) => std::mem::take(&mut *spare),
                Err(poisoned) => std::mem::take(&mut *poisoned.into_inner()),
            };
            self.build_points(&mut points);
            points
        })
    }

    /// Range per beam laid out `[channel][column]` (m); NaN where there was no return.
    #[must_use]
    pub fn ranges_m(&self) -> &[f32] {
        &self.ranges_m
    }

    /// Range of beam (`channel`, `column`) (m), `None` without a return or out of bounds.
    #[must_use]
    pub fn range_m(&self, channel: usize, column: usize) -> Option<f32> {
        if column >= self.config.columns {
            return None;
        }
        self.ranges_m
            .get(channel * self.config.columns + column)
            .copied()
            .filter(|r| r.is_finite())
    }

    /// Applies range noise and the range limit, and drops the previous scan's points (the next
    /// [`points`](Self::points) call rebuilds them). Called by the world after a caster filled
    /// the exact ranges.
    ///
    /// Noise is drawn beam by beam in `[channel][column]` order, one draw per finite range (as
    /// before the performance pass); then beams without a return (non-finite or beyond
    /// `max_range_m`) become NaN.
    pub(crate) fn finish(&mut self, rng: &mut impl Rng) {
        if let Some(noise) = (self.config.range_noise_std_m > 0.0)
            .then(|| Normal::new(0.0, self.config.range_noise_std_m))
            .and_then(|n| n.ok())
        {
            for r in &mut self.ranges_m {
                if r.is_finite() {
                    *r = (*r + noise.sample(rng) as f32).max(0.0);
                }
            }
        }
        let max = self.config.max_range_m as f32;
        for r in &mut self.ranges_m {
            let keep = r.is_finite() && *r <= max;
            *r = if keep { *r } else { f32::NAN };
        }
        if let Some(points) = self.points.take() {
            match self.spare.get_mut() {
                Ok(spare) => *spare = points,
                Err(poisoned) => *poisoned.into_inner() = points,
            }
        }
    }

    /// Fills `points` with the returned points of the current ranges: one branch-free pass
    /// writes every beam's point into its own slot, and only a scan with dropped beams is
    /// compacted afterwards (in a walled room every beam returns).
    fn build_points(&self, points: &mut Vec<Point3<f32>>) {
        let m = self.config.columns;
        let n = self.ranges_m.len();
        points.resize(n, Point3::origin());
        let mut dropped = 0_usize;
        for ((row, slots), &(se, ce, _)) in self
            .ranges_m
            .chunks_exact(m)
            .zip(points.chunks_exact_mut(m))
            .zip(&self.elevation)
        {
            for ((&r, point), &(sa, ca)) in row.iter().zip(slots).zip(&self.azimuth) {
                let rr = f64::from(r);
                *point = Point3::new(
                    (rr * ce * ca) as f32,
                    (rr * ce * sa) as f32,
                    (rr * se) as f32,
                );
                dropped += usize::from(r.is_nan());
            }
        }
        if dropped > 0 {
            let mut kept = 0;
            for beam in 0..n {
                let returned = self.ranges_m.get(beam).is_some_and(|r| !r.is_nan());
                if returned {
                    if let Some(&p) = points.get(beam)
                        && let Some(slot) = points.get_mut(kept)
                    {
                        *slot = p;
                    }
                    kept += 1;
                }
            }
        }
        points.truncate(n - dropped);
    }
}

/// Something that fills a scan's exact beam ranges from the world geometry.
///
/// Implementations write `scan`'s ranges (`[channel][column]`, m, `NaN` or anything above the
/// configured maximum = no return) for the sensor at `map_from_velodyne`; the world then applies
/// noise and builds the points. Walls, floor and ceiling of `room` return like obstacles.
pub trait LidarCaster {
    /// Casts every beam of `scan`.
    ///
    /// # Errors
    /// Implementation-specific, e.g. [`SimError::TiltedLidarMount`] for the fast caster.
    fn cast(
        &mut self,
        room: &Room,
        obstacles: &[Obstacle],
        map_from_velodyne: &Isometry3<f64>,
        scan: &mut LidarScan,
    ) -> Result<()>;
}

/// Casts with `caster` and finishes `scan` (noise, range limit, points).
///
/// # Errors
/// Whatever the caster returns.
pub fn scan_with(
    caster: &mut impl LidarCaster,
    room: &Room,
    obstacles: &[Obstacle],
    map_from_velodyne: &Isometry3<f64>,
    scan: &mut LidarScan,
    rng: &mut impl Rng,
) -> Result<()> {
    caster.cast(room, obstacles, map_from_velodyne, scan)?;
    scan.finish(rng);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `finish` before its performance pass (one push per returned beam).
    fn reference_finish(scan: &mut LidarScan, rng: &mut impl Rng) -> Vec<Point3<f32>> {
        let noise = (scan.config.range_noise_std_m > 0.0)
            .then(|| Normal::new(0.0, scan.config.range_noise_std_m).unwrap());
        let max = scan.config.max_range_m as f32;
        let m = scan.config.columns;
        let mut points = Vec::new();
        for (k, &(se, ce, _)) in scan.elevation.iter().enumerate() {
            for (j, &(sa, ca)) in scan.azimuth.iter().enumerate() {
                let r = &mut scan.ranges_m[k * m + j];
                if let Some(n) = &noise
                    && r.is_finite()
                {
                    *r = (*r + n.sample(rng) as f32).max(0.0);
                }
                if !(r.is_finite() && *r <= max) {
                    *r = f32::NAN;
                    continue;
                }
                let rr = f64::from(*r);
                points.push(Point3::new(
                    (rr * ce * ca) as f32,
                    (rr * ce * sa) as f32,
                    (rr * se) as f32,
                ));
            }
        }
        points
    }

    #[test]
    fn finish_reproduces_the_reference_bit_for_bit() {
        use rand::SeedableRng;
        let bits = |p: &[Point3<f32>]| -> Vec<[u32; 3]> {
            p.iter()
                .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
                .collect()
        };
        let mut draw = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for (case, (columns, noise, max_range_m)) in [
            (1800, 0.0, 100.0),
            (1800, 0.03, 100.0),
            (360, 0.0, 6.0),
            (7, 0.05, 3.0),
        ]
        .into_iter()
        .enumerate()
        {
            let config = LidarConfig {
                columns,
                range_noise_std_m: noise,
                max_range_m,
                ..LidarConfig::default()
            };
            let mut a = LidarScan::new(&config).unwrap();
            // Two scans into the same buffer: the second must not see the first's points.
            for frame in 0..2 {
                let ranges: Vec<f32> = (0..a.ranges_m.len())
                    .map(|i| match (i + frame) % 17 {
                        0 => f32::NAN,
                        1 => f32::INFINITY,
                        _ => draw.random_range(0.0..10.0),
                    })
                    .collect();
                a.ranges_m.copy_from_slice(&ranges);
                let mut b = a.clone();
                let mut rng_a = rand_chacha::ChaCha8Rng::seed_from_u64(case as u64);
                let mut rng_b = rng_a.clone();
                a.finish(&mut rng_a);
                let expected = reference_finish(&mut b, &mut rng_b);
                assert_eq!(
                    bits(a.points()),
                    bits(&expected),
                    "case {case} frame {frame}"
                );
                let range_bits = |s: &LidarScan| -> Vec<u32> {
                    s.ranges_m.iter().map(|r| r.to_bits()).collect()
                };
                assert_eq!(range_bits(&a), range_bits(&b), "case {case} frame {frame}");
            }
            // Every beam returning: no compaction pass, all points kept.
            a.ranges_m.fill(2.0);
            a.finish(&mut rand_chacha::ChaCha8Rng::seed_from_u64(0));
            assert_eq!(a.points().len(), a.ranges_m.len());
        }
    }

    #[test]
    fn default_is_vlp16() {
        let c = LidarConfig::default();
        c.validate().unwrap();
        assert!((c.elevation_rad(0).to_degrees() + 15.0).abs() < 1e-12);
        assert!((c.elevation_rad(1).to_degrees() + 13.0).abs() < 1e-12);
        assert!((c.elevation_rad(15).to_degrees() - 15.0).abs() < 1e-12);
        assert!((c.azimuth_rad(0).to_degrees() + 179.9).abs() < 1e-9);
        assert!((c.azimuth_rad(1799).to_degrees() - 179.9).abs() < 1e-9);
    }

    #[test]
    fn invalid_configs_are_rejected() {
        assert!(
            LidarConfig {
                channels: 0,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
        assert!(
            LidarConfig {
                max_range_m: -1.0,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
        assert!(
            LidarConfig {
                range_noise_std_m: f64::NAN,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
        assert!(
            LidarConfig {
                min_elevation_rad: 0.5,
                max_elevation_rad: 0.1,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn toml_round_trip() {
        let c: LidarConfig = toml::from_str("columns = 360\nrange_noise_std_m = 0.03").unwrap();
        assert_eq!(c.columns, 360);
        assert_eq!(c.channels, 16);
    }
}
