//! VFH+ reactive local planner over the 3D LiDAR scan (the navigator of the "Tradition" baseline).
//!
//! Vector Field Histogram+ (Ulrich & Borenstein, "VFH+: Reliable obstacle avoidance for fast
//! mobile robots", ICRA 1998), over the points of one scan instead of a certainty grid:
//!
//! 1. **Horizontal band.** Points of the scan (in the `velodyne` frame) are moved to `base_link`
//!    with the LiDAR mount offset; only points whose height above the floor lies in
//!    `[band_min_m, band_max_m]` (the robot's own height band) and whose horizontal distance is
//!    inside the active window `window_radius_m` are kept. Floor and ceiling returns fall out.
//! 2. **Per-azimuth minimum range.** The kept points are binned by azimuth into
//!    `azimuth_bins` bins; each bin keeps its nearest horizontal distance `d`.
//! 3. **Primary polar histogram.** Each bin with an obstacle at distance `d` adds the magnitude
//!    `m = 1 - (d / window_radius_m)^2` to every sector within the enlargement angle
//!    `gamma = asin(min(1, r_rs / d))`, with `r_rs = robot_radius_m + safety_distance_m`. The
//!    sector value is the **maximum** magnitude (a dense LiDAR scan would make a sum depend on
//!    the point density).
//! 4. **Binary histogram with hysteresis.** A sector is blocked above `threshold_high`, free
//!    below `threshold_low`, and keeps its previous state in between.
//! 5. **Direction selection.** The target direction is kept whenever its sector is free: the
//!    navigator follows the expert's waypoint *strictly* and deviates only when that direction
//!    is blocked. Otherwise the candidates are the valley borders (wide valleys: `s_max / 2`
//!    sectors inside each border; narrow valleys: the centre) and the cost
//!    `mu_target*|c - k_t| + mu_heading*|c| + mu_previous*|c - k_prev|` picks one.
//!
//! VFH+'s masked histogram (blocked turning circles) is not applied: the turning actions pivot
//! about one wheel, a circle of radius `wheel_separation / 2 = 0.08 m` lying inside the
//! enlarged robot radius.

use crate::error::{Result, TaskError};
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Parameters of the VFH+ navigator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VfhConfig {
    /// Number of polar sectors over 360°, count (72 = 5° sectors, the VFH+ paper's value).
    pub sectors: usize,
    /// Number of azimuth bins for the per-azimuth minimum range, count.
    pub azimuth_bins: usize,
    /// Radius of the active window around the robot, m; farther points are ignored.
    pub window_radius_m: f64,
    /// Robot radius (circle enclosing the footprint), m.
    pub robot_radius_m: f64,
    /// Extra safety distance added to the robot radius for the enlargement angle, m.
    pub safety_distance_m: f64,
    /// Lowest point height above the floor that counts as an obstacle, m.
    pub band_min_m: f64,
    /// Highest point height above the floor that counts as an obstacle, m.
    pub band_max_m: f64,
    /// A sector above this magnitude is blocked (dimensionless, in (0, 1]).
    pub threshold_high: f64,
    /// A sector below this magnitude is free (dimensionless, `<= threshold_high`).
    pub threshold_low: f64,
    /// Width above which a valley is "wide", sectors.
    pub wide_valley_sectors: usize,
    /// Cost weight of the distance to the target direction.
    pub mu_target: f64,
    /// Cost weight of the distance to the current heading.
    pub mu_heading: f64,
    /// Cost weight of the distance to the previously chosen direction.
    pub mu_previous: f64,
    /// Look-ahead of the swept-footprint check of the Tradition navigator, s: an action is
    /// unsafe when the footprint, moved by it for this long, comes within `safety_margin_m` of
    /// a scan point in the band.
    pub safety_horizon_s: f64,
    /// Margin added around the footprint in the swept-footprint check, m.
    pub safety_margin_m: f64,
    /// Look-ahead of the swept-footprint check for `Forward`, s: longer than for the turns, so
    /// the robot stops early enough to still turn away (turning swings the front corners
    /// forward by up to ~0.15 m).
    pub forward_horizon_s: f64,
    /// `Forward` is taken only if, after one control period of it, a turn in one direction
    /// sustained for this long stays contact-free, s (3 s turns about 1.5 rad).
    pub escape_turn_s: f64,
    /// When no action passes the check even without a margin, take the first moving one whose
    /// next control period alone (`safety_horizon_s`, no margin, no escape look-ahead) is
    /// contact-free instead of stopping (not in the paper; docs/decisions.md, "Trapped
    /// robots"). `false` = stop, as before session 5.
    pub step_fallback: bool,
    /// Decisions in a row with nothing passing the check (the robot parked) before the step
    /// fallback turns (count; 4 = 2 s): a box driving past unblocks a waiting robot by itself,
    /// and a robot that turns instead can turn into it.
    pub step_fallback_wait_steps: u32,
    /// When the robot has waited `step_fallback_wait_steps` parked decisions, search this many
    /// control periods deep for a sequence of moving actions (each step clear of the scan by
    /// [`STEP_FALLBACK_MARGIN_M`](crate::STEP_FALLBACK_MARGIN_M)) to a pose where an action
    /// passes the full check, and take its first action, before the step fallback (not in the
    /// paper; docs/decisions.md, "Planned escape"; count, 0 = no search, the shield of
    /// sessions 5–14).
    pub escape_plan_steps: u32,
}

impl Default for VfhConfig {
    fn default() -> Self {
        Self {
            sectors: 72,
            azimuth_bins: 360,
            window_radius_m: 0.4,
            robot_radius_m: 0.1,
            safety_distance_m: 0.03,
            band_min_m: 0.05,
            band_max_m: 0.5,
            threshold_high: 0.5,
            threshold_low: 0.4,
            wide_valley_sectors: 16,
            mu_target: 5.0,
            mu_heading: 2.0,
            mu_previous: 2.0,
            safety_horizon_s: 0.5,
            safety_margin_m: 0.03,
            forward_horizon_s: 1.0,
            escape_turn_s: 3.0,
            step_fallback: true,
            step_fallback_wait_steps: 4,
            escape_plan_steps: 6,
        }
    }
}

impl VfhConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] naming the first offending field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &'static str, reason: &str| {
            Err(TaskError::InvalidConfig {
                field,
                reason: reason.to_owned(),
            })
        };
        if self.sectors < 8 {
            return bad("vfh.sectors", "must be at least 8");
        }
        if self.azimuth_bins < self.sectors {
            return bad("vfh.azimuth_bins", "must be at least `sectors`");
        }
        for (field, v) in [
            ("vfh.window_radius_m", self.window_radius_m),
            ("vfh.robot_radius_m", self.robot_radius_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, "must be finite and positive");
            }
        }
        for (field, v) in [
            ("vfh.safety_distance_m", self.safety_distance_m),
            ("vfh.mu_target", self.mu_target),
            ("vfh.mu_heading", self.mu_heading),
            ("vfh.mu_previous", self.mu_previous),
            ("vfh.safety_horizon_s", self.safety_horizon_s),
            ("vfh.safety_margin_m", self.safety_margin_m),
            ("vfh.forward_horizon_s", self.forward_horizon_s),
            ("vfh.escape_turn_s", self.escape_turn_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, "must be finite and non-negative");
            }
        }
        if !(self.band_min_m.is_finite() && self.band_max_m.is_finite())
            || self.band_min_m >= self.band_max_m
        {
            return bad(
                "vfh.band_max_m",
                "band must be finite with band_min_m < band_max_m",
            );
        }
        if !(self.threshold_low > 0.0
            && self.threshold_low <= self.threshold_high
            && self.threshold_high <= 1.0)
        {
            return bad(
                "vfh.threshold_low",
                "need 0 < threshold_low <= threshold_high <= 1",
            );
        }
        if self.wide_valley_sectors == 0 || self.wide_valley_sectors >= self.sectors {
            return bad("vfh.wide_valley_sectors", "must be in 1..sectors");
        }
        Ok(())
    }
}

/// The direction VFH+ chose, relative to the robot heading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VfhDecision {
    /// Chosen direction in the robot frame, rad in (-pi, pi]; `None` when every sector is
    /// blocked.
    pub direction_rad: Option<f64>,
    /// `true` when the sector straight ahead is free.
    pub ahead_free: bool,
    /// `true` when the target direction was blocked and VFH+ deviated from it.
    pub deviated: bool,
    /// Nearest obstacle distance in the horizontal band within the window, m (`inf` if none).
    pub nearest_m: f64,
}

/// A VFH+ navigator with its reusable buffers and hysteresis state.
#[derive(Debug, Clone)]
pub struct Vfh {
    config: VfhConfig,
    min_range_m: Vec<f64>,
    magnitude: Vec<f64>,
    blocked: Vec<bool>,
    previous_sector: Option<usize>,
}

/// Wraps an angle to (-pi, pi].
pub(crate) fn wrap_angle(a: f64) -> f64 {
    let mut w = a.rem_euclid(TAU);
    if w > PI {
        w -= TAU;
    }
    w
}

impl Vfh {
    /// A navigator with `config`.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] when `config` does not validate.
    pub fn new(config: VfhConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            min_range_m: vec![f64::INFINITY; config.azimuth_bins],
            magnitude: vec![0.0; config.sectors],
            blocked: vec![false; config.sectors],
            previous_sector: None,
            config,
        })
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &VfhConfig {
        &self.config
    }

    /// Forgets the hysteresis state and the previous direction (call at episode start).
    pub fn reset(&mut self) {
        self.blocked.fill(false);
        self.previous_sector = None;
    }

    fn sector_of(&self, angle_rad: f64) -> usize {
        let n = self.config.sectors;
        let width = TAU / n as f64;
        // Sector k is centred on k * width (sector 0 straight ahead).
        let k = ((wrap_angle(angle_rad) + 0.5 * width).rem_euclid(TAU) / width).floor() as usize;
        k % n
    }

    fn sector_angle(&self, k: usize) -> f64 {
        wrap_angle(k as f64 * TAU / self.config.sectors as f64)
    }

    fn sector_distance(&self, a: usize, b: usize) -> usize {
        let n = self.config.sectors;
        let d = a.abs_diff(b) % n;
        d.min(n - d)
    }

    /// Builds the histograms from `points_velodyne` (the scan, in the `velodyne` frame) and
    /// chooses a direction toward `target_rad` (target bearing relative to the heading, rad).
    ///
    /// `lidar_in_base_m` is the LiDAR origin in `base_link` (x, y) and its height above the
    /// floor (z). Non-finite points are skipped.
    pub fn decide(
        &mut self,
        points_velodyne: &[Point3<f32>],
        lidar_in_base_m: Vector3<f64>,
        target_rad: f64,
    ) -> VfhDecision {
        let c = &self.config;
        let window2 = c.window_radius_m * c.window_radius_m;
        let (band_min_m, band_max_m) = (c.band_min_m, c.band_max_m);
        self.min_range_m.fill(f64::INFINITY);
        let mut nearest_m = f64::INFINITY;
        for p in points_velodyne {
            let (x, y, z) = (
                f64::from(p.x) + lidar_in_base_m.x,
                f64::from(p.y) + lidar_in_base_m.y,
                f64::from(p.z) + lidar_in_base_m.z,
            );
            if !(x.is_finite() && y.is_finite() && z.is_finite()) {
                continue;
            }
            if z < band_min_m || z > band_max_m {
                continue;
            }
            let d2 = x * x + y * y;
            if d2 >= window2 {
                continue;
            }
            self.add_point(x, y, d2, &mut nearest_m);
        }
        self.choose(target_rad, nearest_m)
    }

    /// [`decide`](Self::decide) from points already moved to `base_link` and kept in the
    /// height band, as `(x, y, x^2 + y^2)` (finite): the same decision as `decide` on the scan
    /// they came from when they include every band point inside the window (the Tradition
    /// navigator's one pass over the scan feeds both this and its swept-footprint check).
    pub(crate) fn decide_from_band(
        &mut self,
        band_points: &[(f64, f64, f64)],
        target_rad: f64,
    ) -> VfhDecision {
        let window2 = self.config.window_radius_m * self.config.window_radius_m;
        self.min_range_m.fill(f64::INFINITY);
        let mut nearest_m = f64::INFINITY;
        for &(x, y, d2) in band_points {
            if d2 < window2 {
                self.add_point(x, y, d2, &mut nearest_m);
            }
        }
        self.choose(target_rad, nearest_m)
    }

    /// Adds one band point inside the window to the per-azimuth minimum range.
    fn add_point(&mut self, x: f64, y: f64, d2: f64, nearest_m: &mut f64) {
        let bins = self.config.azimuth_bins;
        let d = d2.sqrt();
        *nearest_m = nearest_m.min(d);
        let bin = (((y.atan2(x) + PI) / TAU) * bins as f64).floor() as usize % bins;
        if let Some(slot) = self.min_range_m.get_mut(bin)
            && d < *slot
        {
            *slot = d;
        }
    }

    /// Histograms from the per-azimuth minimum range, then the direction toward `target_rad`.
    fn choose(&mut self, target_rad: f64, nearest_m: f64) -> VfhDecision {
        let c = &self.config;
        let bins = c.azimuth_bins;
        let window2 = c.window_radius_m * c.window_radius_m;
        // Primary polar histogram (max of magnitudes over enlarged obstacle bins).
        self.magnitude.fill(0.0);
        let r_rs = c.robot_radius_m + c.safety_distance_m;
        let n = c.sectors;
        let sector_width = TAU / n as f64;
        for (bin, &d) in self.min_range_m.iter().enumerate() {
            if !d.is_finite() {
                continue;
            }
            let beta = (bin as f64 + 0.5) / bins as f64 * TAU - PI;
            let m = 1.0 - d * d / window2;
            let gamma = (r_rs / d.max(1e-9)).min(1.0).asin();
            let centre = self.sector_of(beta);
            let span = (gamma / sector_width).ceil() as usize;
            for offset in 0..=span.min(n / 2) {
                for k in [(centre + offset) % n, (centre + n - offset) % n] {
                    let delta = wrap_angle(self.sector_angle(k) - beta).abs();
                    if delta <= gamma + 0.5 * sector_width
                        && let Some(v) = self.magnitude.get_mut(k)
                        && m > *v
                    {
                        *v = m;
                    }
                }
            }
        }
        // Binary histogram with hysteresis.
        for (b, &m) in self.blocked.iter_mut().zip(&self.magnitude) {
            if m > c.threshold_high {
                *b = true;
            } else if m < c.threshold_low {
                *b = false;
            }
        }
        let is_blocked = |k: usize| self.blocked.get(k).copied().unwrap_or(true);
        let target_sector = self.sector_of(target_rad);
        let ahead_free = !is_blocked(0);
        if !is_blocked(target_sector) {
            self.previous_sector = Some(target_sector);
            return VfhDecision {
                direction_rad: Some(wrap_angle(target_rad)),
                ahead_free,
                deviated: false,
                nearest_m,
            };
        }
        // Valleys: maximal runs of free sectors on the circle.
        let Some(start) = (0..n).find(|&k| is_blocked(k)) else {
            // Unreachable: the target sector is blocked, so some sector is.
            return VfhDecision {
                direction_rad: None,
                ahead_free,
                deviated: true,
                nearest_m,
            };
        };
        let mut best: Option<(f64, usize)> = None;
        let previous = self.previous_sector.unwrap_or(0);
        let consider = |candidate: usize, best: &mut Option<(f64, usize)>| {
            let cost = c.mu_target * self.sector_distance(candidate, target_sector) as f64
                + c.mu_heading * self.sector_distance(candidate, 0) as f64
                + c.mu_previous * self.sector_distance(candidate, previous) as f64;
            if best.is_none_or(|(b, _)| cost < b) {
                *best = Some((cost, candidate));
            }
        };
        let mut k = 0;
        while k < n {
            let idx = (start + k) % n;
            if is_blocked(idx) {
                k += 1;
                continue;
            }
            let first = k;
            while k < n && !is_blocked((start + k) % n) {
                k += 1;
            }
            let len = k - first;
            let right = (start + first) % n; // lowest angle border (clockwise-most)
            let left = (start + k - 1) % n;
            if len > c.wide_valley_sectors {
                let half = c.wide_valley_sectors / 2;
                consider((right + half) % n, &mut best);
                consider((left + n - half) % n, &mut best);
            } else {
                consider((right + len / 2) % n, &mut best);
            }
        }
        let direction_rad = best.map(|(_, s)| {
            self.previous_sector = Some(s);
            self.sector_angle(s)
        });
        VfhDecision {
            direction_rad,
            ahead_free,
            deviated: true,
            nearest_m,
        }
    }

    /// `true` when sector `k` is currently blocked (for inspection and tests).
    #[must_use]
    pub fn sector_blocked(&self, k: usize) -> bool {
        self.blocked.get(k).copied().unwrap_or(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wall segment of points at `x = distance` from y0 to y1, at heights 0.1..0.3 m.
    fn wall_points(distance: f32, y0: f32, y1: f32) -> Vec<Point3<f32>> {
        let mut v = Vec::new();
        let mut y = y0;
        while y <= y1 {
            for z in [0.1_f32, 0.2, 0.3] {
                v.push(Point3::new(distance, y, z));
            }
            y += 0.01;
        }
        v
    }

    #[test]
    fn free_space_follows_target_strictly() {
        let mut vfh = Vfh::new(VfhConfig::default()).unwrap();
        let d = vfh.decide(&[], Vector3::zeros(), 0.7);
        assert_eq!(d.direction_rad, Some(0.7));
        assert!(!d.deviated);
        assert!(d.ahead_free);
    }

    #[test]
    fn wall_ahead_blocks_and_deviates() {
        let mut vfh = Vfh::new(VfhConfig::default()).unwrap();
        // A wall 0.2 m ahead, 1 m wide, centred: straight ahead is blocked.
        let pts = wall_points(0.2, -0.5, 0.5);
        let d = vfh.decide(&pts, Vector3::zeros(), 0.0);
        assert!(!d.ahead_free);
        assert!(d.deviated);
        let dir = d.direction_rad.unwrap();
        assert!(
            dir.abs() > 0.8,
            "must turn well away from the wall, got {dir}"
        );
        assert!((d.nearest_m - 0.2).abs() < 1e-3);
    }

    #[test]
    fn floor_and_far_points_are_ignored() {
        let mut vfh = Vfh::new(VfhConfig::default()).unwrap();
        // Floor returns (z = 0) right in front and a wall beyond the window.
        let mut pts: Vec<Point3<f32>> = (0..50)
            .map(|i| Point3::new(0.2 + i as f32 * 0.01, 0.0, 0.0))
            .collect();
        pts.extend(wall_points(1.5, -0.5, 0.5));
        let d = vfh.decide(&pts, Vector3::zeros(), 0.0);
        assert!(d.ahead_free);
        assert_eq!(d.direction_rad, Some(0.0));
        assert!(d.nearest_m.is_infinite());
    }

    #[test]
    fn obstacle_on_the_right_prefers_left_gap() {
        let mut vfh = Vfh::new(VfhConfig::default()).unwrap();
        // Wall ahead from y = -0.8 to y = 0.1: the free side is the left (+y).
        let pts = wall_points(0.2, -0.8, 0.1);
        let d = vfh.decide(&pts, Vector3::zeros(), 0.0);
        assert!(d.direction_rad.unwrap() > 0.0, "{d:?}");
    }

    #[test]
    fn mount_offset_moves_points_into_the_band() {
        let mut vfh = Vfh::new(VfhConfig::default()).unwrap();
        // Points at z = -0.05 in the velodyne frame: with the LiDAR 0.17 m above the floor they
        // sit at 0.12 m, inside the band.
        let pts: Vec<Point3<f32>> = (-30..=30)
            .map(|i| Point3::new(0.2, i as f32 * 0.01, -0.05))
            .collect();
        let d = vfh.decide(&pts, Vector3::new(0.0, 0.0, 0.17), 0.0);
        assert!(!d.ahead_free);
        let d =
            Vfh::new(VfhConfig::default())
                .unwrap()
                .decide(&pts, Vector3::new(0.0, 0.0, 0.0), 0.0);
        assert!(d.ahead_free, "below the band without the mount height");
    }

    #[test]
    fn decide_from_band_matches_decide_on_the_scan() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
        let mount = Vector3::new(-0.03, 0.0, 0.18);
        let config = VfhConfig::default();
        let (mut a, mut b) = (
            Vfh::new(config.clone()).unwrap(),
            Vfh::new(config.clone()).unwrap(),
        );
        for case in 0..200 {
            let pts: Vec<Point3<f32>> = (0..rng.random_range(0..400))
                .map(|i| match i % 50 {
                    0 => Point3::new(f32::NAN, 0.1, 0.0),
                    1 => Point3::new(0.2, f32::INFINITY, 0.0),
                    _ => Point3::new(
                        rng.random_range(-0.6..0.6),
                        rng.random_range(-0.6..0.6),
                        rng.random_range(-0.25..0.4),
                    ),
                })
                .collect();
            let band: Vec<(f64, f64, f64)> = pts
                .iter()
                .filter_map(|p| {
                    let (x, y, z) = (
                        f64::from(p.x) + mount.x,
                        f64::from(p.y) + mount.y,
                        f64::from(p.z) + mount.z,
                    );
                    let d2 = x * x + y * y;
                    (z >= config.band_min_m && z <= config.band_max_m && d2 <= 0.25)
                        .then_some((x, y, d2))
                })
                .collect();
            let target = rng.random_range(-3.1..3.1);
            let da = a.decide(&pts, mount, target);
            let db = b.decide_from_band(&band, target);
            assert_eq!(da, db, "case {case}");
            for k in 0..config.sectors {
                assert_eq!(
                    a.sector_blocked(k),
                    b.sector_blocked(k),
                    "case {case} sector {k}"
                );
            }
        }
    }

    #[test]
    fn invalid_config_is_rejected() {
        let c = VfhConfig {
            threshold_low: 0.9,
            threshold_high: 0.5,
            ..VfhConfig::default()
        };
        assert!(matches!(c.validate(), Err(TaskError::InvalidConfig { .. })));
        assert!(
            Vfh::new(VfhConfig {
                sectors: 2,
                ..VfhConfig::default()
            })
            .is_err()
        );
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-12);
    }
}
