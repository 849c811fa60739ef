//! A uniform 2D cell grid over the map's xy plane, an obstacle mask on it, and masked
//! bilinear interpolation of cell-centred values.
//!
//! Cell `(i, j)` covers `[x0 + i h, x0 + (i + 1) h] x [y0 + j h, y0 + (j + 1) h]` with
//! `(x0, y0)` the grid origin (lower-left corner, m) and `h` the cell size (m). Flat arrays
//! are row-major with `i` (x) fastest: `index = j * nx + i`.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::error::{PlumeError, Result, check_finite, check_positive};
use crate::field::Bounds2;

/// Geometry of a uniform square-cell grid in the map's xy plane.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Grid2 {
    origin_m: Point2<f64>,
    cell_size_m: f64,
    nx: usize,
    ny: usize,
}

impl Grid2 {
    /// A grid of `nx x ny` cells of side `cell_size_m` (m) whose lower-left corner is `origin_m`.
    ///
    /// # Errors
    /// [`PlumeError::NotPositive`] for a non-positive cell size, [`PlumeError::NotFinite`]
    /// for a non-finite origin, [`PlumeError::InvalidConfig`] for fewer than 2 cells per axis.
    pub fn new(origin_m: Point2<f64>, cell_size_m: f64, nx: usize, ny: usize) -> Result<Self> {
        check_positive("cell_size_m", cell_size_m)?;
        check_finite("grid origin x (m)", origin_m.x)?;
        check_finite("grid origin y (m)", origin_m.y)?;
        if nx < 2 || ny < 2 {
            return Err(PlumeError::InvalidConfig(format!(
                "a grid needs at least 2 x 2 cells, got {nx} x {ny}"
            )));
        }
        if nx.checked_mul(ny).is_none_or(|n| n > 50_000_000) {
            return Err(PlumeError::InvalidConfig(format!(
                "grid of {nx} x {ny} cells is too large"
            )));
        }
        Ok(Self {
            origin_m,
            cell_size_m,
            nx,
            ny,
        })
    }

    /// The smallest grid of `cell_size_m` cells starting at `bounds.min_m` that covers `bounds`.
    ///
    /// # Errors
    /// As [`Grid2::new`], plus the bounds' own validation.
    pub fn covering(bounds: &Bounds2, cell_size_m: f64) -> Result<Self> {
        bounds.validate()?;
        check_positive("cell_size_m", cell_size_m)?;
        let n = |len: f64| -> Result<usize> {
            let cells = (len / cell_size_m - 1e-9).ceil();
            if cells.is_finite() && cells < 1e8 {
                Ok((cells as usize).max(2))
            } else {
                Err(PlumeError::InvalidConfig(format!(
                    "{len} m at {cell_size_m} m per cell is too many cells"
                )))
            }
        };
        Self::new(
            bounds.min_m,
            cell_size_m,
            n(bounds.width_m())?,
            n(bounds.height_m())?,
        )
    }

    /// Lower-left corner of the grid (m).
    #[must_use]
    pub fn origin_m(&self) -> Point2<f64> {
        self.origin_m
    }

    /// Cell side (m).
    #[must_use]
    pub fn cell_size_m(&self) -> f64 {
        self.cell_size_m
    }

    /// Cells along x.
    #[must_use]
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Cells along y.
    #[must_use]
    pub fn ny(&self) -> usize {
        self.ny
    }

    /// Number of cells, `nx * ny`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Always `false`: a grid has at least 2 x 2 cells.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The grid's extent as bounds (m).
    #[must_use]
    pub fn bounds(&self) -> Bounds2 {
        Bounds2 {
            min_m: self.origin_m,
            max_m: Point2::new(
                self.origin_m.x + self.nx as f64 * self.cell_size_m,
                self.origin_m.y + self.ny as f64 * self.cell_size_m,
            ),
        }
    }

    /// Flat index of cell `(i, j)`; `None` outside the grid.
    #[must_use]
    pub fn index(&self, i: usize, j: usize) -> Option<usize> {
        (i < self.nx && j < self.ny).then(|| j * self.nx + i)
    }

    /// Centre of cell `(i, j)` (m); cells outside the grid extrapolate linearly.
    #[must_use]
    pub fn cell_center_m(&self, i: usize, j: usize) -> Point2<f64> {
        Point2::new(
            self.origin_m.x + (i as f64 + 0.5) * self.cell_size_m,
            self.origin_m.y + (j as f64 + 0.5) * self.cell_size_m,
        )
    }

    /// The cell containing `(x_m, y_m)`; `None` outside the grid or for NaN.
    #[must_use]
    pub fn cell_of(&self, x_m: f64, y_m: f64) -> Option<(usize, usize)> {
        let fx = (x_m - self.origin_m.x) / self.cell_size_m;
        let fy = (y_m - self.origin_m.y) / self.cell_size_m;
        if !(fx >= 0.0 && fy >= 0.0 && fx <= self.nx as f64 && fy <= self.ny as f64) {
            return None;
        }
        Some((
            (fx as usize).min(self.nx - 1),
            (fy as usize).min(self.ny - 1),
        ))
    }

    /// Bilinear interpolation of cell-centred `values` at `(x_m, y_m)`, using only cells where
    /// `usable` is true (weights renormalised over those). Between the outermost cell centres
    /// and the grid edge the edge cells are used (constant extrapolation). Returns 0 outside
    /// the grid, for NaN, or when no usable cell surrounds the point.
    ///
    /// `values` and `usable` must have [`len`](Self::len) entries (checked by the callers that
    /// own them); shorter slices read as 0 / unusable.
    #[must_use]
    pub fn interpolate(&self, values: &[f64], usable: &[bool], x_m: f64, y_m: f64) -> f64 {
        let h = self.cell_size_m;
        let fx = (x_m - self.origin_m.x) / h;
        let fy = (y_m - self.origin_m.y) / h;
        if !(fx >= 0.0 && fy >= 0.0 && fx <= self.nx as f64 && fy <= self.ny as f64) {
            return 0.0;
        }
        let gx = (fx - 0.5).clamp(0.0, (self.nx - 1) as f64);
        let gy = (fy - 0.5).clamp(0.0, (self.ny - 1) as f64);
        let i0 = (gx as usize).min(self.nx - 2);
        let j0 = (gy as usize).min(self.ny - 2);
        let tx = gx - i0 as f64;
        let ty = gy - j0 as f64;
        let mut acc = 0.0;
        let mut wsum = 0.0;
        for (di, dj, w) in [
            (0, 0, (1.0 - tx) * (1.0 - ty)),
            (1, 0, tx * (1.0 - ty)),
            (0, 1, (1.0 - tx) * ty),
            (1, 1, tx * ty),
        ] {
            let k = (j0 + dj) * self.nx + i0 + di;
            if w > 0.0 && usable.get(k).copied().unwrap_or(false) {
                acc += w * values.get(k).copied().unwrap_or(0.0);
                wsum += w;
            }
        }
        if wsum > 1e-12 { acc / wsum } else { 0.0 }
    }
}

/// Which cells of a [`Grid2`] are blocked by obstacles (`true` = obstacle).
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleMask {
    grid: Grid2,
    occupied: Vec<bool>,
}

impl ObstacleMask {
    /// No obstacles.
    #[must_use]
    pub fn empty(grid: Grid2) -> Self {
        Self {
            grid,
            occupied: vec![false; grid.len()],
        }
    }

    /// From a flat row-major array (`index = j * nx + i`, `true` = obstacle), e.g. the
    /// rasterised occupancy of a simulator at the same resolution.
    ///
    /// # Errors
    /// [`PlumeError::GridSize`] when `occupied.len() != grid.len()`.
    pub fn from_vec(grid: Grid2, occupied: Vec<bool>) -> Result<Self> {
        if occupied.len() != grid.len() {
            return Err(PlumeError::GridSize {
                what: "obstacle mask",
                expected: grid.len(),
                actual: occupied.len(),
            });
        }
        Ok(Self { grid, occupied })
    }

    /// By testing every cell centre (m): `is_obstacle(centre)` true marks the cell blocked.
    #[must_use]
    pub fn from_fn(grid: Grid2, mut is_obstacle: impl FnMut(Point2<f64>) -> bool) -> Self {
        let mut occupied = Vec::with_capacity(grid.len());
        for j in 0..grid.ny() {
            for i in 0..grid.nx() {
                occupied.push(is_obstacle(grid.cell_center_m(i, j)));
            }
        }
        Self { grid, occupied }
    }

    /// The grid this mask lives on.
    #[must_use]
    pub fn grid(&self) -> &Grid2 {
        &self.grid
    }

    /// The flat occupancy array (`true` = obstacle).
    #[must_use]
    pub fn occupied(&self) -> &[bool] {
        &self.occupied
    }

    /// `true` when cell `(i, j)` is an obstacle; cells outside the grid count as free.
    #[must_use]
    pub fn is_obstacle(&self, i: usize, j: usize) -> bool {
        self.grid
            .index(i, j)
            .and_then(|k| self.occupied.get(k).copied())
            .unwrap_or(false)
    }

    /// Number of obstacle cells.
    #[must_use]
    pub fn obstacle_count(&self) -> usize {
        self.occupied.iter().filter(|&&o| o).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn grid() -> Grid2 {
        Grid2::new(Point2::new(-1.0, 0.0), 0.5, 4, 3).unwrap()
    }

    #[test]
    fn indexing_and_centres() {
        let g = grid();
        assert_eq!(g.len(), 12);
        assert_eq!(g.index(3, 2), Some(11));
        assert_eq!(g.index(4, 0), None);
        assert_eq!(g.cell_center_m(0, 0), Point2::new(-0.75, 0.25));
        assert_eq!(g.cell_of(0.99, 1.49), Some((3, 2)));
        assert_eq!(g.cell_of(1.01, 0.0), None);
        assert_eq!(g.cell_of(f64::NAN, 0.0), None);
        let b = g.bounds();
        assert_eq!(b.max_m, Point2::new(1.0, 1.5));
    }

    #[test]
    fn covering_rounds_up() {
        let b = Bounds2::new(Point2::new(0.0, 0.0), Point2::new(4.0, 3.9)).unwrap();
        let g = Grid2::covering(&b, 0.1).unwrap();
        assert_eq!((g.nx(), g.ny()), (40, 39));
    }

    #[test]
    fn bilinear_reproduces_linear_function() {
        let g = grid();
        let f = |p: Point2<f64>| 2.0 * p.x - 3.0 * p.y + 1.0;
        let mut v = Vec::new();
        for j in 0..g.ny() {
            for i in 0..g.nx() {
                v.push(f(g.cell_center_m(i, j)));
            }
        }
        let usable = vec![true; g.len()];
        for &(x, y) in &[(-0.7, 0.3), (0.1, 0.9), (0.7, 1.2), (0.0, 0.25)] {
            assert_relative_eq!(
                g.interpolate(&v, &usable, x, y),
                f(Point2::new(x, y)),
                epsilon = 1e-12
            );
        }
        assert_eq!(g.interpolate(&v, &usable, 5.0, 0.0), 0.0);
    }

    #[test]
    fn masked_interpolation_ignores_blocked_cells() {
        let g = grid();
        let mut v = vec![1.0; g.len()];
        let mut usable = vec![true; g.len()];
        v[1] = 100.0;
        usable[1] = false;
        // Between cells 0 and 1 on row 0: only cell 0 (value 1) is usable.
        assert_relative_eq!(g.interpolate(&v, &usable, -0.5, 0.25), 1.0);
    }

    #[test]
    fn mask_constructors() {
        let g = grid();
        assert!(ObstacleMask::from_vec(g, vec![false; 11]).is_err());
        let m = ObstacleMask::from_fn(g, |p| p.x > 0.0);
        assert_eq!(m.obstacle_count(), 6);
        assert!(m.is_obstacle(2, 0) && !m.is_obstacle(1, 0));
    }
}
