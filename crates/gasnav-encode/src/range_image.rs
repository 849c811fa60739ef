//! Range image E from a LiDAR point cloud (Eq. 3–5, Algorithm 1 lines 1–4).
//!
//! Each point `(x, y, z)` of the cloud, in the `velodyne` frame (REP-103:
//! x forward, y left, z up), gets an azimuth `eta = atan2(y, x)` (Eq. 3)
//! and an elevation `theta = atan2(z, sqrt(x^2 + y^2))`. The paper's Eq. 3
//! writes the pitch as `atan2(z, x)`, which equals the elevation only
//! straight ahead: at the sides (`x ~ 0`) it tends to +-pi/2 and behind the
//! sensor (`x < 0`) to +-pi, so most of a 360 deg scan would leave the image
//! (the tests show it). The true elevation puts each VLP-16 ring in one row.
//!
//! Binning follows Eq. 4–5: `h = floor((eta - eta_min) / d_eta)`,
//! `v = floor((theta - theta_min) / d_theta)` with `d_eta = (eta_max -
//! eta_min) / M`, `d_theta = (theta_max - theta_min) / L`. The image is
//! stored row-major as `[row v][column h]`, `L x M` `f32` values: row 0 is the
//! lowest elevation, column 0 starts at `eta_min` and columns grow
//! counter-clockwise (seen from above). When `[eta_min, eta_max]` spans the
//! whole circle the column index wraps, so a point at `eta = pi` lands in
//! column 0 together with `eta = -pi` (the same direction).
//!
//! The value of a pixel is the range `d = ||(x, y, z)||` of the nearest point
//! that falls in it (the paper's loop keeps the last one written; the nearest
//! is order-independent and errs on the safe side). Pixels no point reached
//! take the farthest range of the scan (paper, Sec. IV-B); if the scan has no
//! usable point at all they take `max_range_m`. Non-finite points and points
//! outside `(min_range_m, max_range_m]` are dropped. With `normalise` every
//! value is divided by `max_range_m`, giving `[0, 1]`.

use nalgebra::Point3;
use serde::{Deserialize, Serialize};

use crate::angle::{fast_atan2, fast_atan2_right_half};
use crate::error::{EncodeError, Result, invalid};

/// Layout and limits of the range image E.
///
/// `Default` is a VLP-16 at its native 0.2 deg azimuth resolution: 16 rows
/// for the rings at -15..+15 deg (2 deg apart) with the elevation window
/// -16..+16 deg so each ring centre falls mid-row, 1800 columns over
/// (-pi, pi], 100 m range, no normalisation (the paper feeds raw ranges).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RangeImageConfig {
    /// Rows L of the image: LiDAR rings (count).
    pub rows: usize,
    /// Columns M of the image: azimuth bins (count).
    pub columns: usize,
    /// Azimuth `eta_min` of the left edge of column 0, radians in [-pi, pi).
    pub azimuth_min_rad: f64,
    /// Azimuth `eta_max` of the right edge of the last column, radians in (-pi, pi].
    pub azimuth_max_rad: f64,
    /// Elevation `theta_min` of the bottom edge of row 0, radians in [-pi/2, pi/2).
    pub elevation_min_rad: f64,
    /// Elevation `theta_max` of the top edge of the last row, radians in (-pi/2, pi/2].
    pub elevation_max_rad: f64,
    /// Points at or nearer than this range are dropped, metres (>= 0).
    pub min_range_m: f64,
    /// Points beyond this range are dropped; the fill value of an empty scan
    /// and the normalisation divisor, metres (> `min_range_m`).
    pub max_range_m: f64,
    /// Divide every pixel by `max_range_m` so the image lies in [0, 1].
    pub normalise: bool,
}

impl Default for RangeImageConfig {
    fn default() -> Self {
        Self {
            rows: 16,
            columns: 1800,
            azimuth_min_rad: -std::f64::consts::PI,
            azimuth_max_rad: std::f64::consts::PI,
            elevation_min_rad: (-16.0_f64).to_radians(),
            elevation_max_rad: 16.0_f64.to_radians(),
            min_range_m: 0.0,
            max_range_m: 100.0,
            normalise: false,
        }
    }
}

impl RangeImageConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        use std::f64::consts::{FRAC_PI_2, PI};
        if self.rows == 0 {
            return Err(invalid("rows", self.rows, "must be at least 1"));
        }
        if self.columns == 0 {
            return Err(invalid("columns", self.columns, "must be at least 1"));
        }
        if self
            .rows
            .checked_mul(self.columns)
            .is_none_or(|n| n > 1 << 24)
        {
            return Err(invalid(
                "columns",
                self.columns,
                "rows * columns must be at most 2^24 (exact f32 pixel indices)",
            ));
        }
        let (a0, a1) = (self.azimuth_min_rad, self.azimuth_max_rad);
        if !(-PI..PI).contains(&a0) {
            return Err(invalid(
                "azimuth_min_rad",
                a0,
                "must be finite and in [-pi, pi)",
            ));
        }
        if !(a1.is_finite() && a1 > a0 && a1 <= PI) {
            return Err(invalid(
                "azimuth_max_rad",
                a1,
                "must be in (azimuth_min_rad, pi]",
            ));
        }
        let (e0, e1) = (self.elevation_min_rad, self.elevation_max_rad);
        if !(-FRAC_PI_2..FRAC_PI_2).contains(&e0) {
            return Err(invalid(
                "elevation_min_rad",
                e0,
                "must be finite and in [-pi/2, pi/2)",
            ));
        }
        if !(e1.is_finite() && e1 > e0 && e1 <= FRAC_PI_2) {
            return Err(invalid(
                "elevation_max_rad",
                e1,
                "must be in (elevation_min_rad, pi/2]",
            ));
        }
        if !(self.min_range_m.is_finite() && self.min_range_m >= 0.0) {
            return Err(invalid(
                "min_range_m",
                self.min_range_m,
                "must be finite and >= 0",
            ));
        }
        if !(self.max_range_m.is_finite() && self.max_range_m > self.min_range_m) {
            return Err(invalid(
                "max_range_m",
                self.max_range_m,
                "must be finite and > min_range_m",
            ));
        }
        Ok(())
    }

    /// Values in one image: `rows * columns`.
    #[must_use]
    pub const fn image_len(&self) -> usize {
        self.rows * self.columns
    }

    /// `true` when the azimuth window covers the whole circle, so columns wrap around +-pi.
    #[must_use]
    pub fn azimuth_wraps(&self) -> bool {
        (self.azimuth_max_rad - self.azimuth_min_rad - std::f64::consts::TAU).abs() < 1e-9
    }

    /// Azimuth bin width `d_eta` of Eq. 4, radians.
    #[must_use]
    pub fn azimuth_step_rad(&self) -> f64 {
        (self.azimuth_max_rad - self.azimuth_min_rad) / self.columns as f64
    }

    /// Elevation bin width `d_theta` of Eq. 4, radians.
    #[must_use]
    pub fn elevation_step_rad(&self) -> f64 {
        (self.elevation_max_rad - self.elevation_min_rad) / self.rows as f64
    }
}

/// A pixel of an `L x M` image: `row` (elevation bin v) and `column` (azimuth bin h).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Pixel {
    /// Row v, 0 = lowest elevation.
    pub row: usize,
    /// Column h, 0 = `azimuth_min_rad`.
    pub column: usize,
}

/// What one [`RangeImageEncoder::encode`] call saw.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RangeImageStats {
    /// Points in the input cloud.
    pub points_in: usize,
    /// Points written to a pixel (finite, within range, inside the angular window).
    pub points_used: usize,
    /// Pixels that no point reached and were filled.
    pub empty_pixels: usize,
    /// Range given to the empty pixels, metres (before normalisation): the
    /// farthest used point, or `max_range_m` when no point was used.
    pub fill_range_m: f32,
}

/// Encodes point clouds into range images; holds only precomputed constants,
/// so encoding allocates nothing.
#[derive(Debug, Clone)]
pub struct RangeImageEncoder {
    config: RangeImageConfig,
    wraps: bool,
    azimuth_min: f32,
    columns_per_rad: f32,
    elevation_min: f32,
    rows_per_rad: f32,
    min_range: f32,
    max_range: f32,
}

/// `floor(x)` for `|x| < 2^22` without a libm call (baseline x86-64 has no
/// vector floor): round to an integer by adding and removing 1.5 * 2^23, then step
/// down if that rounded up. Larger or non-finite `x` come back unchanged
/// (or NaN) and are rejected by the caller's range checks.
#[inline(always)]
fn floor_small(x: f32) -> f32 {
    const SHIFT: f32 = 12_582_912.0; // 1.5 * 2^23: sums stay in [2^23, 2^24), where the f32 step is 1
    let rounded = (x + SHIFT) - SHIFT;
    let rounded = if x.abs() < 4_194_304.0 { rounded } else { x };
    if rounded > x { rounded - 1.0 } else { rounded }
}

/// `x as u32` for an integer-valued `x` in `[0, 2^24)` from its bit pattern: vectorises with
/// baseline SSE2, where Rust's saturating float-to-int `as` stays a scalar conversion per lane.
/// Below 2^23, `x + 2^23` has exponent 23 and `x` as its mantissa; in `[2^23, 2^24)` `x` itself
/// has exponent 23 and `x - 2^23` as its mantissa.
#[inline(always)]
fn exact_index(x: f32) -> u32 {
    const TWO_23: f32 = 8_388_608.0;
    const TWO_23_BITS: u32 = 0x4B00_0000; // bits of 2^23
    let low = (x + TWO_23).to_bits().wrapping_sub(TWO_23_BITS);
    let high = x.to_bits().wrapping_sub(TWO_23_BITS).wrapping_add(1 << 23);
    if x < TWO_23 { low } else { high }
}

/// Points binned per batch: small enough for the stack, big enough to vectorise.
const BATCH: usize = 64;
/// Marks a dropped point in a batch.
const DROPPED: u32 = u32::MAX;

impl RangeImageEncoder {
    /// Builds an encoder for a validated `config`.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] from [`RangeImageConfig::validate`].
    pub fn new(config: RangeImageConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            wraps: config.azimuth_wraps(),
            azimuth_min: config.azimuth_min_rad as f32,
            columns_per_rad: (1.0 / config.azimuth_step_rad()) as f32,
            elevation_min: config.elevation_min_rad as f32,
            rows_per_rad: (1.0 / config.elevation_step_rad()) as f32,
            min_range: config.min_range_m as f32,
            max_range: config.max_range_m as f32,
            config,
        })
    }

    /// The configuration this encoder was built from.
    #[must_use]
    pub fn config(&self) -> &RangeImageConfig {
        &self.config
    }

    /// Values in one image (`rows * columns`).
    #[must_use]
    pub fn image_len(&self) -> usize {
        self.config.image_len()
    }

    /// The pixel a point falls in, or `None` if it is dropped (non-finite,
    /// out of range, or outside the angular window). Uses exactly the
    /// arithmetic of [`encode`](Self::encode).
    #[must_use]
    pub fn pixel_of(&self, point: &Point3<f32>) -> Option<Pixel> {
        let (index, _) = self.bin(point.x, point.y, point.z);
        (index != DROPPED).then(|| Pixel {
            row: index as usize / self.config.columns,
            column: index as usize % self.config.columns,
        })
    }

    /// Writes `point` (`velodyne` frame), which may lie below the image's elevation window, into
    /// the lowest row of an encoded `image` at its azimuth: the pixel keeps the nearer of its
    /// value and the point's range (normalised as the image is). For what a sensor cannot see
    /// but remembers, such as obstacles that dropped below the lowest beam as the robot drew
    /// near. Returns whether a pixel was written: a point that [`encode`](Self::encode) would
    /// drop for its range or its azimuth is not.
    ///
    /// # Errors
    /// [`EncodeError::BufferLength`] if `image` has the wrong length.
    pub fn mark_lowest_row(&self, point: &Point3<f32>, image: &mut [f32]) -> Result<bool> {
        if image.len() != self.image_len() {
            return Err(EncodeError::BufferLength {
                what: "range image",
                expected: self.image_len(),
                actual: image.len(),
            });
        }
        let range = point.coords.norm();
        if !(range > self.min_range && range <= self.max_range) {
            return Ok(false);
        }
        // The column with `encode`'s arithmetic: a point of the same azimuth in the middle of
        // the lowest row, halfway through the range window.
        let horizontal = point.x.hypot(point.y);
        if horizontal <= 0.0 {
            return Ok(false);
        }
        let elevation = self.elevation_min + 0.5 / self.rows_per_rad;
        let along = 0.5 * (self.min_range + self.max_range) * elevation.cos() / horizontal;
        let (index, _) = self.bin(
            point.x * along,
            point.y * along,
            horizontal * along * elevation.tan(),
        );
        if index == DROPPED {
            return Ok(false);
        }
        let column = index as usize % self.config.columns;
        let value = if self.config.normalise {
            range / self.max_range
        } else {
            range
        };
        let Some(pixel) = image.get_mut(column) else {
            return Ok(false);
        };
        *pixel = pixel.min(value);
        Ok(true)
    }

    /// Flat index `row * columns + column` (or [`DROPPED`]) and range of one point.
    #[inline(always)]
    fn bin(&self, x: f32, y: f32, z: f32) -> (u32, f32) {
        if self.wraps {
            self.bin_with::<true>(x, y, z)
        } else {
            self.bin_with::<false>(x, y, z)
        }
    }

    /// [`bin`](Self::bin) with the wrap decision hoisted out of the loop;
    /// branch-free so the batch loop vectorises.
    #[inline(always)]
    fn bin_with<const WRAPS: bool>(&self, x: f32, y: f32, z: f32) -> (u32, f32) {
        let columns = self.config.columns as f32;
        let rows = self.config.rows as f32;
        let planar_sq = x * x + y * y;
        let planar = planar_sq.sqrt();
        let range = (planar_sq + z * z).sqrt();
        let azimuth = fast_atan2(y, x);
        let elevation = fast_atan2_right_half(z, planar);
        // Eq. 5, in the float domain (exact: all values are integers below 2^24)
        // so the loop vectorises; one float-to-int conversion per point.
        let mut h = floor_small((azimuth - self.azimuth_min) * self.columns_per_rad);
        let v = floor_small((elevation - self.elevation_min) * self.rows_per_rad);
        if WRAPS {
            // The window is the whole circle: -pi and pi are one direction, and
            // the approximate atan2 may step a hair outside [-pi, pi].
            h = if h >= columns { h - columns } else { h };
            h = if h < 0.0 { h + columns } else { h };
        }
        // NaN and +inf ranges fail the range comparisons, so no separate finiteness test.
        let keep = (range > self.min_range)
            & (range <= self.max_range)
            & (h >= 0.0)
            & (h < columns)
            & (v >= 0.0)
            & (v < rows);
        let index = if keep {
            exact_index(v * columns + h)
        } else {
            DROPPED
        };
        (index, range)
    }

    /// Bins one batch of points into `indices` and `ranges`.
    #[inline(always)]
    fn bin_batch<const WRAPS: bool>(
        &self,
        chunk: &[Point3<f32>],
        indices: &mut [u32; BATCH],
        ranges: &mut [f32; BATCH],
    ) {
        let mut xs = [f32::NAN; BATCH];
        let mut ys = [f32::NAN; BATCH];
        let mut zs = [f32::NAN; BATCH];
        for (k, p) in chunk.iter().take(BATCH).enumerate() {
            xs[k] = p.x;
            ys[k] = p.y;
            zs[k] = p.z;
        }
        for k in 0..BATCH {
            (indices[k], ranges[k]) = self.bin_with::<WRAPS>(xs[k], ys[k], zs[k]);
        }
    }

    /// Encodes `points` (velodyne frame, metres) into `image` (`rows * columns`
    /// values, `[row][column]`), overwriting all of it.
    ///
    /// # Errors
    /// [`EncodeError::BufferLength`] if `image` has the wrong length.
    pub fn encode(&self, points: &[Point3<f32>], image: &mut [f32]) -> Result<RangeImageStats> {
        if image.len() != self.image_len() {
            return Err(EncodeError::BufferLength {
                what: "range image",
                expected: self.image_len(),
                actual: image.len(),
            });
        }
        image.fill(f32::INFINITY);
        let mut farthest = f32::NEG_INFINITY;
        let mut used = 0_usize;
        let mut indices = [DROPPED; BATCH];
        let mut ranges = [0.0_f32; BATCH];
        for chunk in points.chunks(BATCH) {
            if self.wraps {
                self.bin_batch::<true>(chunk, &mut indices, &mut ranges);
            } else {
                self.bin_batch::<false>(chunk, &mut indices, &mut ranges);
            }
            for (&index, &range) in indices.iter().zip(ranges.iter()).take(chunk.len()) {
                if let Some(pixel) = image.get_mut(index as usize) {
                    // Branch-free: which point is nearer is unpredictable.
                    *pixel = pixel.min(range);
                    farthest = farthest.max(range);
                    used += 1;
                }
            }
        }
        Ok(self.finish(image, points.len(), used, farthest))
    }

    /// Fill rule and normalisation shared by every encoding path: pixels still
    /// at `+inf` take the farthest used range (or `max_range_m` when `used == 0`),
    /// then everything is divided by `max_range_m` if the config says so.
    pub(crate) fn finish(
        &self,
        image: &mut [f32],
        points_in: usize,
        used: usize,
        farthest: f32,
    ) -> RangeImageStats {
        let fill = if used > 0 { farthest } else { self.max_range };
        let mut empty = 0_usize;
        for pixel in image.iter_mut() {
            let is_empty = *pixel == f32::INFINITY;
            *pixel = if is_empty { fill } else { *pixel };
            empty += usize::from(is_empty);
        }
        if self.config.normalise {
            let scale = 1.0 / self.max_range;
            for pixel in image.iter_mut() {
                *pixel *= scale;
            }
        }
        RangeImageStats {
            points_in,
            points_used: used,
            empty_pixels: empty,
            fill_range_m: fill,
        }
    }

    /// Lower and upper range limits in metres, as the point path compares them.
    pub(crate) fn range_limits(&self) -> (f32, f32) {
        (self.min_range, self.max_range)
    }
}

#[cfg(test)]
mod tests {
    use super::floor_small;

    #[test]
    fn exact_index_matches_as_cast() {
        let samples = (0..200_000_u32)
            .chain((0..200_000).map(|k| 8_388_608 - 100_000 + k))
            .chain((0..100_000).map(|k| 16_777_215 - k));
        for n in samples {
            assert_eq!(super::exact_index(n as f32), n, "n = {n}");
        }
    }

    #[test]
    fn floor_small_matches_floor() {
        for k in -200_000..200_000 {
            let x = k as f32 * 0.037_f32;
            assert_eq!(floor_small(x), x.floor(), "x = {x}");
        }
        for x in [
            0.0_f32,
            -0.0,
            1.0,
            -1.0,
            2.5,
            -2.5,
            4_194_303.5,
            -4_194_303.5,
            1e9,
            -1e9,
        ] {
            assert_eq!(floor_small(x), x.floor(), "x = {x}");
        }
        assert!(floor_small(f32::NAN).is_nan());
    }
}
