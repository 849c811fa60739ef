//! Plain scene types of a recording: obstacle shapes and the concentration grid.

use nalgebra::{Point2, Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{RecordError, Result};

/// An obstacle as a shape in the `map` frame (REP-103: x forward, y left, z up; metres, radians).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Obstacle {
    /// A box (rectangular prism) rotated about the vertical axis.
    Box {
        /// Centre of the box in `map`, m (z is half the height for a box standing on the floor).
        centre_m: Point3<f64>,
        /// Full edge lengths along the box's own x, y, z axes, m.
        size_m: Vector3<f64>,
        /// Rotation about z, rad, wrapped to (-pi, pi].
        yaw_rad: f64,
    },
    /// An upright cylinder (e.g. an oil drum).
    Cylinder {
        /// Centre of the cylinder in `map`, m.
        centre_m: Point3<f64>,
        /// Radius, m.
        radius_m: f64,
        /// Full height, m.
        height_m: f64,
    },
}

impl Obstacle {
    /// A box standing on the floor (z = 0) with footprint centre `(x_m, y_m)`.
    #[must_use]
    pub fn floor_box(centre_xy_m: Point2<f64>, size_m: Vector3<f64>, yaw_rad: f64) -> Self {
        Self::Box {
            centre_m: Point3::new(centre_xy_m.x, centre_xy_m.y, 0.5 * size_m.z),
            size_m,
            yaw_rad,
        }
    }

    /// A cylinder standing on the floor (z = 0) with axis through `(x_m, y_m)`.
    #[must_use]
    pub fn floor_cylinder(centre_xy_m: Point2<f64>, radius_m: f64, height_m: f64) -> Self {
        Self::Cylinder {
            centre_m: Point3::new(centre_xy_m.x, centre_xy_m.y, 0.5 * height_m),
            radius_m,
            height_m,
        }
    }

    /// Centre of the shape in `map`, m.
    #[must_use]
    pub fn centre_m(&self) -> Point3<f64> {
        match self {
            Self::Box { centre_m, .. } | Self::Cylinder { centre_m, .. } => *centre_m,
        }
    }

    /// Footprint corners (box) or a 24-gon (cylinder) in the x–y plane, counter-clockwise, m.
    #[must_use]
    pub fn footprint_m(&self) -> Vec<Point2<f64>> {
        match self {
            Self::Box {
                centre_m,
                size_m,
                yaw_rad,
            } => {
                let (s, c) = yaw_rad.sin_cos();
                let (hx, hy) = (0.5 * size_m.x, 0.5 * size_m.y);
                [(hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy)]
                    .iter()
                    .map(|&(dx, dy)| {
                        Point2::new(centre_m.x + c * dx - s * dy, centre_m.y + s * dx + c * dy)
                    })
                    .collect()
            }
            Self::Cylinder {
                centre_m, radius_m, ..
            } => (0..24)
                .map(|i| {
                    let a = f64::from(i) * std::f64::consts::TAU / 24.0;
                    Point2::new(
                        centre_m.x + radius_m * a.cos(),
                        centre_m.y + radius_m * a.sin(),
                    )
                })
                .collect(),
        }
    }

    pub(crate) fn validate(&self, what: &str) -> Result<()> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let ok = match self {
            Self::Box {
                centre_m,
                size_m,
                yaw_rad,
            } => {
                finite(centre_m.coords.as_slice())
                    && finite(size_m.as_slice())
                    && yaw_rad.is_finite()
                    && size_m.iter().all(|&s| s > 0.0)
            }
            Self::Cylinder {
                centre_m,
                radius_m,
                height_m,
            } => {
                finite(centre_m.coords.as_slice())
                    && radius_m.is_finite()
                    && height_m.is_finite()
                    && *radius_m > 0.0
                    && *height_m > 0.0
            }
        };
        if ok {
            Ok(())
        } else {
            Err(RecordError::invalid(
                what,
                format!("coordinates must be finite and sizes positive, got {self:?}"),
            ))
        }
    }
}

/// A 2D concentration map on a regular grid in the `map` frame's x–y plane.
///
/// Cell `(column i, row j)` covers `[origin.x + i*res, origin.x + (i+1)*res) x
/// [origin.y + j*res, origin.y + (j+1)*res)`; `values` is row-major (`values[j * width + i]`),
/// row 0 at the smallest y, as `foxglove.Grid` lays out its data. Units of the values are those
/// of the plume model (e.g. ppm).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConcentrationGrid {
    /// Corner of cell (0, 0) closest to the origin, in `map`, m.
    pub origin_m: Point2<f64>,
    /// Edge length of a square cell, m.
    pub resolution_m: f64,
    /// Number of columns (cells along x).
    pub width: u32,
    /// Number of rows (cells along y).
    pub height: u32,
    /// Row-major cell values, `width * height` of them.
    pub values: Vec<f32>,
}

impl ConcentrationGrid {
    /// Builds a grid, checking that `values.len() == width * height` and the geometry is finite.
    ///
    /// # Errors
    /// [`RecordError::InvalidData`] on a size mismatch, a non-positive resolution or
    /// non-finite numbers.
    pub fn new(
        origin_m: Point2<f64>,
        resolution_m: f64,
        width: u32,
        height: u32,
        values: Vec<f32>,
    ) -> Result<Self> {
        let grid = Self {
            origin_m,
            resolution_m,
            width,
            height,
            values,
        };
        grid.validate("concentration grid")?;
        Ok(grid)
    }

    /// Builds a grid from `f64` values (converted to `f32`, as recorded).
    ///
    /// # Errors
    /// As [`ConcentrationGrid::new`].
    pub fn from_f64(
        origin_m: Point2<f64>,
        resolution_m: f64,
        width: u32,
        height: u32,
        values: &[f64],
    ) -> Result<Self> {
        let values = values.iter().map(|&v| v as f32).collect();
        Self::new(origin_m, resolution_m, width, height, values)
    }

    /// Samples `f(point)` at every cell centre (row-major), a convenience for plume models.
    ///
    /// # Errors
    /// As [`ConcentrationGrid::new`] (e.g. non-finite geometry).
    pub fn sample(
        origin_m: Point2<f64>,
        resolution_m: f64,
        width: u32,
        height: u32,
        mut f: impl FnMut(Point2<f64>) -> f64,
    ) -> Result<Self> {
        let mut values = Vec::with_capacity(width as usize * height as usize);
        for j in 0..height {
            for i in 0..width {
                let p = Point2::new(
                    origin_m.x + (f64::from(i) + 0.5) * resolution_m,
                    origin_m.y + (f64::from(j) + 0.5) * resolution_m,
                );
                values.push(f(p) as f32);
            }
        }
        Self::new(origin_m, resolution_m, width, height, values)
    }

    /// The value of cell (`column`, `row`), `None` outside the grid.
    #[must_use]
    pub fn get(&self, column: u32, row: u32) -> Option<f32> {
        if column >= self.width || row >= self.height {
            return None;
        }
        self.values
            .get(row as usize * self.width as usize + column as usize)
            .copied()
    }

    /// Smallest and largest finite value, `None` when there is none.
    #[must_use]
    pub fn finite_range(&self) -> Option<(f32, f32)> {
        self.values
            .iter()
            .filter(|v| v.is_finite())
            .fold(None, |acc, &v| match acc {
                None => Some((v, v)),
                Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
            })
    }

    pub(crate) fn validate(&self, what: &str) -> Result<()> {
        let expected = u64::from(self.width) * u64::from(self.height);
        if self.values.len() as u64 != expected {
            return Err(RecordError::invalid(
                what,
                format!(
                    "{} values for a {}x{} grid (expected {expected})",
                    self.values.len(),
                    self.width,
                    self.height
                ),
            ));
        }
        if !(self.resolution_m.is_finite() && self.resolution_m > 0.0) {
            return Err(RecordError::invalid(
                what,
                format!(
                    "resolution_m must be finite and > 0, got {}",
                    self.resolution_m
                ),
            ));
        }
        if !(self.origin_m.x.is_finite() && self.origin_m.y.is_finite()) {
            return Err(RecordError::invalid(what, "origin must be finite"));
        }
        Ok(())
    }
}
