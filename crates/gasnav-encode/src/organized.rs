//! Range image E straight from an organised scan: ranges per (ring, azimuth column).
//!
//! Real VLP-16 drivers and gasnav-sim's `LidarScan::ranges_m()` deliver one range per beam,
//! laid out `[channel][column]` with NaN for "no return". Every beam's direction is then known
//! from the scan geometry ([`OrganizedScanGeometry`]): channel `k` has elevation
//! `e_k = e_min + k (e_max - e_min) / (channels - 1)` and column `j` azimuth
//! `a_j = a_start + (j + 1/2) 2 pi / columns` (counter-clockwise, seen from above). So the pixel
//! of a beam needs no arctangent and no square root: the row of each channel and the column of
//! each azimuth are computed once per call (Eq. 4–5 applied to `e_k` and `a_j`), and the per-beam
//! work is a range test and a nearest-wins minimum.
//!
//! The result is the image [`RangeImageEncoder::encode`] makes from the same scan's points:
//! the same nearest-wins rule, fill rule and normalisation, and each beam lands in the pixel its
//! point does. Two differences, both at the level of `f32` rounding: a pixel holds the delivered
//! range `r` where the point path recomputes `||(x, y, z)||` from rounded coordinates (equal to
//! within a few ulps), and the bins come from the exact beam angles where the point path uses
//! [`fast_atan2`](crate::fast_atan2) (error < 1.5e-5 rad) on the point, so a beam whose
//! direction lies on a bin edge or within that error of one may fall on the other side of it
//! there (either side is a valid reading of Eq. 5). For a 1800-column VLP-16 scan every beam
//! is at least 2.4e-4 rad from an edge for image widths such as M = 7, 90, 180, 360, 450, 700,
//! 900, 1000 and 1800 (1e-3 rad for most), and the tests check that both paths agree pixel for
//! pixel there; widths like M = 720 or 1200 put some beam centres exactly on edges.

use serde::{Deserialize, Serialize};

use crate::error::{EncodeError, Result, invalid};
use crate::range_image::{RangeImageEncoder, RangeImageStats};

/// Most channels [`RangeImageEncoder::encode_organized`] accepts (their rows live on the stack).
pub const MAX_ORGANIZED_CHANNELS: usize = 256;

/// Beams per column block: the block's column bins and filtered ranges live on the stack.
const BLOCK: usize = 64;
/// Marks a column or channel outside the image window.
pub(crate) const OUTSIDE: u32 = u32::MAX;
/// Lanes of the vectorised filter (`BLOCK` is a multiple of it).
const LANES: usize = 8;

/// Beam layout of an organised scan: `channels x columns` ranges, `[channel][column]`.
///
/// `Default` is a VLP-16 at 0.2 deg (gasnav-sim's `LidarConfig::default()`): 16 channels
/// evenly spaced from -15 deg to +15 deg, 1800 columns, column 0 starting at -pi.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OrganizedScanGeometry {
    /// Laser channels (rows of the scan), ordered from the lowest elevation (count, 1..=256).
    pub channels: usize,
    /// Azimuth columns over the full circle (count, >= 1).
    pub columns: usize,
    /// Elevation of channel 0, radians in (-pi/2, pi/2).
    pub min_elevation_rad: f64,
    /// Elevation of the last channel, radians in (-pi/2, pi/2), >= `min_elevation_rad`
    /// (ignored for one channel).
    pub max_elevation_rad: f64,
    /// Azimuth of the clockwise edge of column 0, radians (finite); column `j` is centred at
    /// `azimuth_start_rad + (j + 1/2) 2 pi / columns`, counter-clockwise.
    pub azimuth_start_rad: f64,
}

impl Default for OrganizedScanGeometry {
    fn default() -> Self {
        Self::vlp16(1800)
    }
}

impl OrganizedScanGeometry {
    /// A VLP-16 (16 channels at -15..+15 deg, 2 deg apart) with `columns` azimuth columns from -pi.
    #[must_use]
    pub fn vlp16(columns: usize) -> Self {
        Self {
            channels: 16,
            columns,
            min_elevation_rad: (-15.0_f64).to_radians(),
            max_elevation_rad: 15.0_f64.to_radians(),
            azimuth_start_rad: -std::f64::consts::PI,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        use std::f64::consts::FRAC_PI_2;
        if !(1..=MAX_ORGANIZED_CHANNELS).contains(&self.channels) {
            return Err(invalid("channels", self.channels, "must be in 1..=256"));
        }
        if self.columns == 0 {
            return Err(invalid("columns", self.columns, "must be at least 1"));
        }
        for (field, value) in [
            ("min_elevation_rad", self.min_elevation_rad),
            ("max_elevation_rad", self.max_elevation_rad),
        ] {
            if !(value.is_finite() && value.abs() < FRAC_PI_2) {
                return Err(invalid(field, value, "must be finite and in (-pi/2, pi/2)"));
            }
        }
        if self.channels > 1 && self.max_elevation_rad < self.min_elevation_rad {
            return Err(invalid(
                "max_elevation_rad",
                self.max_elevation_rad,
                "must be >= min_elevation_rad",
            ));
        }
        if !self.azimuth_start_rad.is_finite() {
            return Err(invalid(
                "azimuth_start_rad",
                self.azimuth_start_rad,
                "must be finite",
            ));
        }
        Ok(())
    }

    /// Ranges in one scan: `channels * columns`.
    #[must_use]
    pub const fn beams(&self) -> usize {
        self.channels * self.columns
    }

    /// Elevation of channel `k`, radians.
    #[must_use]
    pub fn elevation_rad(&self, k: usize) -> f64 {
        if self.channels <= 1 {
            return self.min_elevation_rad;
        }
        self.min_elevation_rad
            + k as f64 * (self.max_elevation_rad - self.min_elevation_rad)
                / (self.channels - 1) as f64
    }

    /// Azimuth of the centre of column `j`, radians (not wrapped).
    #[must_use]
    pub fn azimuth_rad(&self, j: usize) -> f64 {
        self.azimuth_start_rad + (j as f64 + 0.5) * std::f64::consts::TAU / self.columns as f64
    }
}

impl RangeImageEncoder {
    /// Image row of channel `k` of `geometry`, or [`OUTSIDE`].
    pub(crate) fn organized_row(&self, geometry: &OrganizedScanGeometry, k: usize) -> u32 {
        let config = self.config();
        let v = ((geometry.elevation_rad(k) - config.elevation_min_rad)
            / config.elevation_step_rad())
        .floor();
        if v >= 0.0 && v < config.rows as f64 {
            v as u32
        } else {
            OUTSIDE
        }
    }

    /// Image column of scan column `j` of `geometry`, or [`OUTSIDE`] (Eq. 5 on the column's
    /// centre azimuth; the general form, used for windows that do not wrap).
    fn organized_column(&self, geometry: &OrganizedScanGeometry, j: usize) -> u32 {
        let config = self.config();
        let columns = config.columns as f64;
        let offset = geometry.azimuth_rad(j) - config.azimuth_min_rad;
        let h = if config.azimuth_wraps() {
            let h = (offset.rem_euclid(std::f64::consts::TAU) / config.azimuth_step_rad()).floor();
            if h >= columns { h - columns } else { h }
        } else {
            ((crate::angle::wrap_angle_rad(offset + config.azimuth_min_rad)
                - config.azimuth_min_rad)
                / config.azimuth_step_rad())
            .floor()
        };
        if h >= 0.0 && h < columns {
            h as u32
        } else {
            OUTSIDE
        }
    }

    /// Encodes an organised scan into `image` (`rows * columns` values, `[row][column]`),
    /// overwriting all of it: the image [`encode`](Self::encode) makes from the same scan's
    /// points (see the module docs for the rounding-level differences), about ten times faster.
    ///
    /// `ranges_m` holds one range per beam in metres, `[channel][column]` as described by
    /// `geometry`; NaN, infinite and out-of-range values (outside `(min_range_m, max_range_m]`)
    /// mean "no return" and are dropped. In the returned stats `points_in` counts beams
    /// (`ranges_m.len()`), returns or not.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] for an invalid `geometry`;
    /// [`EncodeError::BufferLength`] if `ranges_m` does not hold `geometry.beams()` values or
    /// `image` has the wrong length.
    pub fn encode_organized(
        &self,
        ranges_m: &[f32],
        geometry: &OrganizedScanGeometry,
        image: &mut [f32],
    ) -> Result<RangeImageStats> {
        geometry.validate()?;
        if ranges_m.len() != geometry.beams() {
            return Err(EncodeError::BufferLength {
                what: "organised scan ranges",
                expected: geometry.beams(),
                actual: ranges_m.len(),
            });
        }
        if image.len() != self.image_len() {
            return Err(EncodeError::BufferLength {
                what: "range image",
                expected: self.image_len(),
                actual: image.len(),
            });
        }
        image.fill(f32::INFINITY);
        let image_columns = self.config().columns;
        let (min_range, max_range) = self.range_limits();
        let mut rows = [OUTSIDE; MAX_ORGANIZED_CHANNELS];
        for (k, row) in rows.iter_mut().take(geometry.channels).enumerate() {
            *row = self.organized_row(geometry, k);
        }
        let scan_columns = geometry.columns;
        let columns_map = ColumnMap::new(self, geometry);
        let mut bins = [OUTSIDE; BLOCK];
        let mut beams = [f32::NAN; BLOCK];
        let mut values = [f32::INFINITY; BLOCK];
        // Per-lane running maxima: a float max reduction vectorises only spelled out by lanes.
        let mut farthest_lanes = [f32::NEG_INFINITY; LANES];
        let mut used_lanes = [0_u32; LANES];
        for block_start in (0..scan_columns).step_by(BLOCK) {
            let n = BLOCK.min(scan_columns - block_start);
            bins.fill(OUTSIDE);
            columns_map.fill(self, geometry, block_start, &mut bins[..n]);
            for (k, &row) in rows.iter().enumerate().take(geometry.channels) {
                let start = row as usize * image_columns;
                let Some(image_row) = image.get_mut(start..start + image_columns) else {
                    continue; // channel outside the elevation window
                };
                let first = k * scan_columns + block_start;
                let Some(block) = ranges_m.get(first..first + n) else {
                    continue;
                };
                // A full, fixed-size block (the last one NaN-padded) so the filter below has no
                // remainder loop.
                let full: &[f32; BLOCK] = match block.try_into() {
                    Ok(full) => full,
                    Err(_) => {
                        beams.fill(f32::NAN);
                        if let Some(head) = beams.get_mut(..n) {
                            head.copy_from_slice(block);
                        }
                        &beams
                    }
                };
                // Branch-free filter: dropped beams become +inf, which no pixel minimum sees.
                for ((value, beam), bin) in values
                    .chunks_exact_mut(LANES)
                    .zip(full.chunks_exact(LANES))
                    .zip(bins.chunks_exact(LANES))
                {
                    for lane in 0..LANES {
                        let range = beam[lane];
                        let keep =
                            (range > min_range) & (range <= max_range) & (bin[lane] != OUTSIDE);
                        value[lane] = if keep { range } else { f32::INFINITY };
                        let far = if keep { range } else { f32::NEG_INFINITY };
                        let best = farthest_lanes[lane];
                        farthest_lanes[lane] = if far > best { far } else { best };
                        used_lanes[lane] += u32::from(keep);
                    }
                }
                scatter_min(image_row, &bins[..n], &values[..n]);
            }
        }
        let farthest = farthest_lanes
            .iter()
            .fold(f32::NEG_INFINITY, |a, &b| a.max(b));
        let used = used_lanes.iter().map(|&u| u as usize).sum();
        Ok(self.finish(image, ranges_m.len(), used, farthest))
    }
}

/// Scan column to image column for one call: with a full-circle window the image column of
/// scan column `j` is `floor(u0 + j * ratio) mod M` with `u0` reduced to `[0, M)` once, so no
/// per-column `fmod` or `floor` call; other windows use the general form.
pub(crate) struct ColumnMap {
    /// `Some((u0, ratio))` for a full-circle window.
    wrapping: Option<(f64, f64)>,
    /// Image columns M.
    columns: usize,
}

impl ColumnMap {
    pub(crate) fn new(encoder: &RangeImageEncoder, geometry: &OrganizedScanGeometry) -> Self {
        let config = encoder.config();
        let columns = config.columns;
        let wrapping = config.azimuth_wraps().then(|| {
            let m = columns as f64;
            let step = config.azimuth_step_rad();
            let first = geometry.azimuth_rad(0) - config.azimuth_min_rad;
            let u0 = (first / step).rem_euclid(m);
            (
                if u0 >= m { u0 - m } else { u0 },
                m / geometry.columns as f64,
            )
        });
        Self { wrapping, columns }
    }

    /// Image columns of scan columns `block_start..block_start + bins.len()`.
    pub(crate) fn fill(
        &self,
        encoder: &RangeImageEncoder,
        geometry: &OrganizedScanGeometry,
        block_start: usize,
        bins: &mut [u32],
    ) {
        match self.wrapping {
            Some((u0, ratio)) => {
                for (i, bin) in bins.iter_mut().enumerate() {
                    // u in [0, 2M): truncation is floor, one subtraction wraps.
                    let u = u0 + (block_start + i) as f64 * ratio;
                    let h = u as usize;
                    let h = if h >= self.columns {
                        h - self.columns
                    } else {
                        h
                    };
                    *bin = if h < self.columns { h as u32 } else { OUTSIDE };
                }
            }
            None => {
                for (i, bin) in bins.iter_mut().enumerate() {
                    *bin = encoder.organized_column(geometry, block_start + i);
                }
            }
        }
    }
}

/// `row[bins[i]] = min(row[bins[i]], values[i])`, merging runs of equal bins in a register
/// first (neighbouring scan columns usually share an image column) so consecutive beams do not
/// wait on each other's store. Bins outside `row` ([`OUTSIDE`]) are skipped.
#[inline]
fn scatter_min(row: &mut [f32], bins: &[u32], values: &[f32]) {
    let mut pairs = bins.iter().zip(values);
    let Some((&first_bin, &first_value)) = pairs.next() else {
        return;
    };
    let (mut bin, mut nearest) = (first_bin, first_value);
    for (&b, &v) in pairs {
        if b == bin {
            nearest = if v < nearest { v } else { nearest };
        } else {
            if let Some(pixel) = row.get_mut(bin as usize) {
                *pixel = if nearest < *pixel { nearest } else { *pixel };
            }
            (bin, nearest) = (b, v);
        }
    }
    if let Some(pixel) = row.get_mut(bin as usize) {
        *pixel = if nearest < *pixel { nearest } else { *pixel };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::range_image::RangeImageConfig;

    #[test]
    fn scatter_min_merges_runs_and_skips_outside() {
        let mut row = [5.0_f32; 4];
        scatter_min(
            &mut row,
            &[0, 0, 1, OUTSIDE, 3, 3, 0],
            &[4.0, 2.0, 6.0, 0.5, f32::INFINITY, 1.0, 3.0],
        );
        assert_eq!(row, [2.0, 5.0, 5.0, 1.0]);
    }

    #[test]
    fn vlp16_channels_and_columns_map_to_their_bins() {
        let enc = RangeImageEncoder::new(RangeImageConfig {
            columns: 360,
            ..RangeImageConfig::default()
        })
        .unwrap();
        let g = OrganizedScanGeometry::default();
        for k in 0..16 {
            assert_eq!(enc.organized_row(&g, k), k as u32);
        }
        // Five 0.2 deg scan columns per 1 deg image column.
        for j in 0..1800 {
            assert_eq!(enc.organized_column(&g, j), (j / 5) as u32, "column {j}");
        }
        // A scan starting at 0 rad: column 0 is straight ahead, image column 180.
        let ahead = OrganizedScanGeometry {
            azimuth_start_rad: 0.0,
            ..g
        };
        assert_eq!(enc.organized_column(&ahead, 0), 180);
        // The per-call map agrees with the general form.
        for geometry in [
            g,
            ahead,
            OrganizedScanGeometry {
                azimuth_start_rad: 2.9,
                columns: 1000,
                ..g
            },
        ] {
            let map = ColumnMap::new(&enc, &geometry);
            let mut bins = vec![0; geometry.columns];
            map.fill(&enc, &geometry, 0, &mut bins);
            for (j, &bin) in bins.iter().enumerate() {
                assert_eq!(
                    bin,
                    enc.organized_column(&geometry, j),
                    "{geometry:?} column {j}"
                );
            }
        }
        assert_eq!(enc.organized_column(&ahead, 1799), 179);
    }
}
