//! [`OrganizedRangeEncoder`]: the organised-scan encoder with its beam-to-pixel plan built once.
//!
//! [`RangeImageEncoder::encode_organized`] works out, on every call, which image row each
//! channel and which image column each scan column lands in. For a fixed scan geometry (a
//! simulator or a driver that always delivers the same layout) that map never changes, so this
//! type computes it once, at construction, as
//!
//! * the image row of every channel (or none, outside the elevation window), and
//! * the scan columns as **runs**: maximal groups of consecutive scan columns that land in the
//!   same image column (at M = 360 and 1800 scan columns, 360 runs of five), plus a per-column
//!   lower range limit that is `+inf` for columns outside the azimuth window;
//!
//! and then encodes each channel in two passes over its contiguous ranges: a branch-free filter
//! (dropped beams become `+inf`; the farthest kept range and the number of kept beams are
//! gathered in vector lanes) and one minimum per run, written with one read-compare-store per
//! run instead of one per beam. The bins are the ones `encode_organized` computes (the same code
//! makes them), a minimum does not depend on the order of its operands, and the kept beams are
//! the same, so the image and the stats are **bit for bit** those of `encode_organized` (tested).
//! Encoding allocates nothing: the filtered row lives in a scratch buffer owned by the encoder.

use crate::error::{EncodeError, Result};
use crate::organized::{ColumnMap, OUTSIDE, OrganizedScanGeometry};
use crate::range_image::{RangeImageEncoder, RangeImageStats};

/// Lanes of the vectorised filter's running maximum and count.
const LANES: usize = 8;

/// Consecutive scan columns `start..start + len` that land in image column `column`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Run {
    start: u32,
    len: u32,
    column: u32,
}

/// `runs` consecutive runs of `len` scan columns each, from scan column `start`, landing in
/// the consecutive image columns `column..column + runs` (a whole uniform stretch of the map,
/// encoded with one tight loop).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Segment {
    start: usize,
    runs: usize,
    len: usize,
    column: usize,
}

/// Merges consecutive runs of equal length and consecutive image columns into segments.
fn segments_of(runs: &[Run]) -> Vec<Segment> {
    let mut segments: Vec<Segment> = Vec::new();
    for run in runs {
        let (start, len, column) = (run.start as usize, run.len as usize, run.column as usize);
        match segments.last_mut() {
            Some(s)
                if s.len == len
                    && s.start + s.runs * s.len == start
                    && s.column + s.runs == column =>
            {
                s.runs += 1;
            }
            _ => segments.push(Segment {
                start,
                runs: 1,
                len,
                column,
            }),
        }
    }
    segments
}

/// `pixels[i] = min(pixels[i], min(values[i R .. (i + 1) R]))` with `R` known at compile time
/// (the inner minimum unrolls).
#[inline]
fn segment_min_fixed<const R: usize>(pixels: &mut [f32], values: &[f32]) {
    for (pixel, chunk) in pixels.iter_mut().zip(values.chunks_exact(R)) {
        let nearest = chunk
            .iter()
            .fold(f32::INFINITY, |a, &b| if b < a { b } else { a });
        *pixel = if nearest < *pixel { nearest } else { *pixel };
    }
}

/// [`segment_min_fixed`] for any run length `len >= 1`.
#[inline]
fn segment_min(pixels: &mut [f32], values: &[f32], len: usize) {
    match len {
        1 => {
            for (pixel, &v) in pixels.iter_mut().zip(values) {
                *pixel = if v < *pixel { v } else { *pixel };
            }
        }
        2 => segment_min_fixed::<2>(pixels, values),
        3 => segment_min_fixed::<3>(pixels, values),
        4 => segment_min_fixed::<4>(pixels, values),
        5 => segment_min_fixed::<5>(pixels, values),
        8 => segment_min_fixed::<8>(pixels, values),
        10 => segment_min_fixed::<10>(pixels, values),
        _ => {
            for (pixel, chunk) in pixels.iter_mut().zip(values.chunks_exact(len.max(1))) {
                let nearest = chunk
                    .iter()
                    .fold(f32::INFINITY, |a, &b| if b < a { b } else { a });
                *pixel = if nearest < *pixel { nearest } else { *pixel };
            }
        }
    }
}

/// Range image E from organised scans of one fixed geometry, with the beam-to-pixel plan
/// precomputed (see the module docs); the same image as
/// [`RangeImageEncoder::encode_organized`], faster.
///
/// ```
/// use gasnav_encode::{OrganizedRangeEncoder, OrganizedScanGeometry, RangeImageConfig, RangeImageEncoder};
///
/// let encoder = RangeImageEncoder::new(RangeImageConfig { columns: 360, ..RangeImageConfig::default() })?;
/// let geometry = OrganizedScanGeometry::vlp16(1800);
/// let mut organised = OrganizedRangeEncoder::new(&encoder, &geometry)?;
/// let ranges = vec![2.5_f32; geometry.beams()];
/// let mut image = vec![0.0; organised.image_len()];
/// let stats = organised.encode(&ranges, &mut image)?;
/// assert_eq!(stats.points_used, 16 * 1800);
/// assert!(image.iter().all(|&v| v == 2.5)); // metres (`normalise` is off by default)
/// # Ok::<(), gasnav_encode::EncodeError>(())
/// ```
#[derive(Debug, Clone)]
pub struct OrganizedRangeEncoder {
    encoder: RangeImageEncoder,
    geometry: OrganizedScanGeometry,
    /// Image row of each channel, [`OUTSIDE`] when out of the elevation window.
    rows: Vec<u32>,
    /// Runs of scan columns sharing an image column, merged into uniform segments.
    segments: Vec<Segment>,
    /// Lower range limit per scan column (m): `min_range_m`, or `+inf` outside the window.
    lower_m: Vec<f32>,
    /// Filtered ranges of one channel (scratch).
    values: Vec<f32>,
}

impl OrganizedRangeEncoder {
    /// The plan for `encoder`'s image and scans laid out as `geometry`.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] for an invalid `geometry`, or one with more than
    /// `u32::MAX` columns.
    pub fn new(encoder: &RangeImageEncoder, geometry: &OrganizedScanGeometry) -> Result<Self> {
        geometry.validate()?;
        let columns = u32::try_from(geometry.columns).map_err(|_| {
            crate::error::invalid("columns", geometry.columns, "must fit in 32 bits")
        })?;
        let rows = (0..geometry.channels)
            .map(|k| encoder.organized_row(geometry, k))
            .collect();
        let mut bins = vec![OUTSIDE; geometry.columns];
        ColumnMap::new(encoder, geometry).fill(encoder, geometry, 0, &mut bins);
        let (min_range, _) = encoder.range_limits();
        let lower_m = bins
            .iter()
            .map(|&b| {
                if b == OUTSIDE {
                    f32::INFINITY
                } else {
                    min_range
                }
            })
            .collect();
        let mut runs: Vec<Run> = Vec::new();
        for (j, &bin) in (0..columns).zip(&bins) {
            if bin == OUTSIDE {
                continue;
            }
            match runs.last_mut() {
                Some(run) if run.column == bin && run.start + run.len == j => run.len += 1,
                _ => runs.push(Run {
                    start: j,
                    len: 1,
                    column: bin,
                }),
            }
        }
        Ok(Self {
            encoder: encoder.clone(),
            geometry: *geometry,
            rows,
            segments: segments_of(&runs),
            lower_m,
            values: vec![f32::INFINITY; geometry.columns],
        })
    }

    /// The image encoder (its configuration: window, size, range limits, normalisation).
    #[must_use]
    pub fn encoder(&self) -> &RangeImageEncoder {
        &self.encoder
    }

    /// The scan geometry the plan was built for.
    #[must_use]
    pub fn geometry(&self) -> &OrganizedScanGeometry {
        &self.geometry
    }

    /// Length of the image buffer `encode` fills (`rows * columns`).
    #[must_use]
    pub fn image_len(&self) -> usize {
        self.encoder.image_len()
    }

    /// Encodes one organised scan into `image`, overwriting all of it: bit for bit the image
    /// and stats of [`RangeImageEncoder::encode_organized`] with this plan's geometry.
    ///
    /// `ranges_m` holds one range per beam in metres, `[channel][column]`; NaN, infinite and
    /// out-of-range values mean "no return".
    ///
    /// # Errors
    /// [`EncodeError::BufferLength`] if `ranges_m` does not hold `geometry().beams()` values
    /// or `image` has the wrong length.
    pub fn encode(&mut self, ranges_m: &[f32], image: &mut [f32]) -> Result<RangeImageStats> {
        let scan_columns = self.geometry.columns;
        if ranges_m.len() != self.geometry.beams() {
            return Err(EncodeError::BufferLength {
                what: "organised scan ranges",
                expected: self.geometry.beams(),
                actual: ranges_m.len(),
            });
        }
        if image.len() != self.encoder.image_len() {
            return Err(EncodeError::BufferLength {
                what: "range image",
                expected: self.encoder.image_len(),
                actual: image.len(),
            });
        }
        image.fill(f32::INFINITY);
        let image_columns = self.encoder.config().columns;
        let (_, max_range) = self.encoder.range_limits();
        let mut farthest_lanes = [f32::NEG_INFINITY; LANES];
        let mut used_lanes = [0_u32; LANES];
        for (channel, &row) in ranges_m.chunks_exact(scan_columns).zip(&self.rows) {
            let start = row as usize * image_columns;
            let Some(image_row) = image.get_mut(start..start + image_columns) else {
                continue; // channel outside the elevation window
            };
            filter(
                channel,
                &self.lower_m,
                max_range,
                &mut self.values,
                &mut farthest_lanes,
                &mut used_lanes,
            );
            for segment in &self.segments {
                let first = segment.start;
                let (Some(values), Some(pixels)) = (
                    self.values.get(first..first + segment.runs * segment.len),
                    image_row.get_mut(segment.column..segment.column + segment.runs),
                ) else {
                    continue;
                };
                segment_min(pixels, values, segment.len);
            }
        }
        let farthest = farthest_lanes
            .iter()
            .fold(f32::NEG_INFINITY, |a, &b| a.max(b));
        let used = used_lanes.iter().map(|&u| u as usize).sum();
        Ok(self.encoder.finish(image, ranges_m.len(), used, farthest))
    }
}

/// `values[j] = ranges[j]` if `lower[j] < ranges[j] <= max`, else `+inf`; the farthest kept
/// range and the kept count accumulate per lane (a float max vectorises only spelled out by
/// lanes).
#[inline]
fn filter(
    ranges: &[f32],
    lower: &[f32],
    max: f32,
    values: &mut [f32],
    farthest: &mut [f32; LANES],
    used: &mut [u32; LANES],
) {
    let mut step = |value: &mut f32, range: f32, lower: f32, lane: usize| {
        let keep = (range > lower) & (range <= max);
        *value = if keep { range } else { f32::INFINITY };
        let far = if keep { range } else { f32::NEG_INFINITY };
        if let (Some(best), Some(count)) = (farthest.get_mut(lane), used.get_mut(lane)) {
            *best = if far > *best { far } else { *best };
            *count += u32::from(keep);
        }
    };
    let mut v = values.chunks_exact_mut(LANES);
    let mut r = ranges.chunks_exact(LANES);
    let mut l = lower.chunks_exact(LANES);
    for ((value, range), lower) in (&mut v).zip(&mut r).zip(&mut l) {
        for lane in 0..LANES {
            step(&mut value[lane], range[lane], lower[lane], lane);
        }
    }
    for (lane, ((value, &range), &lower)) in v
        .into_remainder()
        .iter_mut()
        .zip(r.remainder())
        .zip(l.remainder())
        .enumerate()
    {
        step(value, range, lower, lane);
    }
}
