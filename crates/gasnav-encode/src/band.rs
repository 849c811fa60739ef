//! The azimuth axis shared by E, K and the concentration image, and the
//! column bands painted on it (Eq. 8, Algorithm 1 lines 5–9).

use serde::{Deserialize, Serialize};

use crate::range_image::RangeImageConfig;

/// A run of whole columns of an `L x M` image, wrapping from column `M - 1`
/// to column 0 when the azimuth window is the whole circle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct ColumnBand {
    /// First column of the band.
    pub first_column: usize,
    /// Number of columns (>= 1).
    pub width: usize,
    /// Columns M of the image the band lives in.
    pub image_columns: usize,
}

impl ColumnBand {
    /// The band's columns in order, wrapped into `0..image_columns`.
    pub fn columns(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.width).map(|k| (self.first_column + k) % self.image_columns)
    }

    /// `true` if `column` is one of the band's columns.
    #[must_use]
    pub fn contains(&self, column: usize) -> bool {
        column < self.image_columns
            && (column + self.image_columns - self.first_column) % self.image_columns < self.width
    }
}

/// Columns, rows and azimuth window of an image, copied from a [`RangeImageConfig`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AzimuthAxis {
    pub(crate) rows: usize,
    pub(crate) columns: usize,
    azimuth_min_rad: f64,
    azimuth_step_rad: f64,
    wraps: bool,
}

impl AzimuthAxis {
    pub(crate) fn new(image: &RangeImageConfig) -> Self {
        Self {
            rows: image.rows,
            columns: image.columns,
            azimuth_min_rad: image.azimuth_min_rad,
            azimuth_step_rad: image.azimuth_step_rad(),
            wraps: image.azimuth_wraps(),
        }
    }

    pub(crate) fn image_len(&self) -> usize {
        self.rows * self.columns
    }

    /// Fractional column `h_c` of a bearing (Eq. 8); the bearing is in (-pi, pi].
    pub(crate) fn centre_column(&self, bearing_rad: f64) -> f64 {
        (bearing_rad - self.azimuth_min_rad) / self.azimuth_step_rad
    }

    /// The `2 * half_width` columns whose centres lie nearest `h_c`: columns
    /// `round(h_c) - half_width .. round(h_c) + half_width`, wrapped around
    /// +-pi on a full-circle axis and clipped to the image otherwise (then
    /// `None` when nothing is left). A band of `>= M` columns is the whole row.
    pub(crate) fn band(&self, centre_column: f64, half_width: usize) -> Option<ColumnBand> {
        let m = self.columns as i64;
        let width = 2 * half_width as i64;
        let centre = (centre_column + 0.5).floor() as i64;
        let start = centre - half_width as i64;
        if self.wraps {
            if width >= m {
                return Some(ColumnBand {
                    first_column: 0,
                    width: self.columns,
                    image_columns: self.columns,
                });
            }
            return Some(ColumnBand {
                first_column: start.rem_euclid(m) as usize,
                width: width as usize,
                image_columns: self.columns,
            });
        }
        let first = start.max(0);
        let end = (start + width).min(m);
        (end > first).then(|| ColumnBand {
            first_column: first as usize,
            width: (end - first) as usize,
            image_columns: self.columns,
        })
    }

    /// Sets every row of the band's columns to `max(current, value)`.
    pub(crate) fn paint_max(&self, image: &mut [f32], band: &ColumnBand, value: f32) {
        for row in image.chunks_exact_mut(self.columns) {
            for column in band.columns() {
                if let Some(pixel) = row.get_mut(column) {
                    *pixel = pixel.max(value);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(columns: usize, wraps: bool) -> AzimuthAxis {
        let mut config = RangeImageConfig {
            columns,
            ..RangeImageConfig::default()
        };
        if !wraps {
            config.azimuth_min_rad = -std::f64::consts::FRAC_PI_2;
            config.azimuth_max_rad = std::f64::consts::FRAC_PI_2;
        }
        AzimuthAxis::new(&config)
    }

    #[test]
    fn band_wraps_on_a_full_circle() {
        let band = axis(360, true).band(359.6, 10).unwrap();
        assert_eq!(band.first_column, 350);
        assert_eq!(
            band.columns().collect::<Vec<_>>(),
            (350..360).chain(0..10).collect::<Vec<_>>()
        );
        assert!(band.contains(0) && band.contains(9) && !band.contains(10) && !band.contains(349));
    }

    #[test]
    fn band_is_clipped_on_a_partial_window() {
        let a = axis(180, false);
        let band = a.band(3.2, 10).unwrap();
        assert_eq!((band.first_column, band.width), (0, 13));
        assert_eq!(a.band(-40.0, 10), None);
        let band = a.band(185.0, 10).unwrap();
        assert_eq!((band.first_column, band.width), (175, 5));
    }

    #[test]
    fn oversized_band_is_the_whole_row() {
        let band = axis(16, true).band(3.0, 10).unwrap();
        assert_eq!((band.first_column, band.width), (0, 16));
    }
}
