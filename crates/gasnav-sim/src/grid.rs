//! Rasterised occupancy of a room and breadth-first path checks.
//!
//! Cell (ix, iy) covers `[origin.x + ix res, origin.x + (ix+1) res) x [origin.y + iy res, ...)` and
//! is occupied when its centre lies within `inflation_m` of an obstacle footprint or of a wall.
//! With `inflation_m` = the robot's turning radius a free cell is one where the robot can stand
//! and turn; 4-connected free cells are a (conservative) free path.

use std::collections::VecDeque;

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::obstacle::{Obstacle, Room};

/// A row-major occupancy grid over a room (`cells[iy * width + ix]`, true = occupied).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OccupancyGrid {
    /// Map position of the grid's minimum corner (m).
    pub origin_m: Point2<f64>,
    /// Cell side (m).
    pub resolution_m: f64,
    /// Cells along x.
    pub width: usize,
    /// Cells along y.
    pub height: usize,
    /// Occupancy, row-major by y then x; true = occupied.
    pub cells: Vec<bool>,
}

impl OccupancyGrid {
    /// Rasterises `room` and `obstacles`, each grown by `inflation_m`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a non-positive resolution, a negative inflation, or more
    /// than 2^26 cells.
    pub fn build(
        room: &Room,
        obstacles: &[Obstacle],
        resolution_m: f64,
        inflation_m: f64,
    ) -> Result<Self> {
        if !(resolution_m.is_finite() && resolution_m > 0.0) {
            return Err(SimError::InvalidConfig {
                field: "resolution_m",
                value: resolution_m,
                reason: "must be positive",
            });
        }
        if !(inflation_m.is_finite() && inflation_m >= 0.0) {
            return Err(SimError::InvalidConfig {
                field: "inflation_m",
                value: inflation_m,
                reason: "must be >= 0",
            });
        }
        let width = (room.size_x_m / resolution_m).ceil() as usize;
        let height = (room.size_y_m / resolution_m).ceil() as usize;
        if width.saturating_mul(height) > 1 << 26 {
            return Err(SimError::InvalidConfig {
                field: "resolution_m",
                value: resolution_m,
                reason: "grid too large",
            });
        }
        let origin_m = room.min();
        let mut grid = Self {
            origin_m,
            resolution_m,
            width,
            height,
            cells: vec![false; width * height],
        };
        for iy in 0..height {
            for ix in 0..width {
                let c = grid.center_of(ix, iy);
                if room.wall_distance_m(&c) <= inflation_m {
                    grid.cells[iy * width + ix] = true;
                }
            }
        }
        for o in obstacles {
            let reach = o.bounding_radius_m() + inflation_m;
            let p = o.pose.position();
            let ix0 = (((p.x - reach - origin_m.x) / resolution_m).floor().max(0.0)) as usize;
            let iy0 = (((p.y - reach - origin_m.y) / resolution_m).floor().max(0.0)) as usize;
            let ix1 =
                ((((p.x + reach - origin_m.x) / resolution_m).ceil()).max(0.0) as usize).min(width);
            let iy1 = ((((p.y + reach - origin_m.y) / resolution_m).ceil()).max(0.0) as usize)
                .min(height);
            for iy in iy0..iy1 {
                for ix in ix0..ix1 {
                    if o.signed_distance_m(&grid.center_of(ix, iy)) <= inflation_m
                        && let Some(cell) = grid.cells.get_mut(iy * width + ix)
                    {
                        *cell = true;
                    }
                }
            }
        }
        Ok(grid)
    }

    /// Centre of cell (`ix`, `iy`) in `map` (m).
    #[must_use]
    pub fn center_of(&self, ix: usize, iy: usize) -> Point2<f64> {
        Point2::new(
            self.origin_m.x + (ix as f64 + 0.5) * self.resolution_m,
            self.origin_m.y + (iy as f64 + 0.5) * self.resolution_m,
        )
    }

    /// Cell containing `p`, `None` outside the grid.
    #[must_use]
    pub fn cell_of(&self, p: &Point2<f64>) -> Option<(usize, usize)> {
        let fx = (p.x - self.origin_m.x) / self.resolution_m;
        let fy = (p.y - self.origin_m.y) / self.resolution_m;
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        (ix < self.width && iy < self.height).then_some((ix, iy))
    }

    /// Whether cell (`ix`, `iy`) is occupied (out of the grid counts as occupied).
    #[must_use]
    pub fn is_occupied(&self, ix: usize, iy: usize) -> bool {
        ix >= self.width
            || self
                .cells
                .get(iy * self.width + ix)
                .copied()
                .unwrap_or(true)
    }

    /// Whether the cell containing `p` is free.
    #[must_use]
    pub fn is_free_at(&self, p: &Point2<f64>) -> bool {
        self.cell_of(p)
            .is_some_and(|(ix, iy)| !self.is_occupied(ix, iy))
    }

    /// Whether free cells 4-connect the cells containing `a` and `b`.
    #[must_use]
    pub fn connected(&self, a: &Point2<f64>, b: &Point2<f64>) -> bool {
        let (Some(ca), Some(cb)) = (self.cell_of(a), self.cell_of(b)) else {
            return false;
        };
        if self.is_occupied(ca.0, ca.1) || self.is_occupied(cb.0, cb.1) {
            return false;
        }
        let mut seen = vec![false; self.cells.len()];
        let mut queue = VecDeque::new();
        let idx = |c: (usize, usize)| c.1 * self.width + c.0;
        if let Some(s) = seen.get_mut(idx(ca)) {
            *s = true;
        }
        queue.push_back(ca);
        while let Some((x, y)) = queue.pop_front() {
            if (x, y) == cb {
                return true;
            }
            let neighbours = [
                (x.wrapping_sub(1), y),
                (x + 1, y),
                (x, y.wrapping_sub(1)),
                (x, y + 1),
            ];
            for n in neighbours {
                if n.0 >= self.width || n.1 >= self.height || self.is_occupied(n.0, n.1) {
                    continue;
                }
                if let Some(s) = seen.get_mut(idx(n))
                    && !*s
                {
                    *s = true;
                    queue.push_back(n);
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::ObstacleKind;
    use crate::pose::Pose2;

    #[test]
    fn wall_across_room_disconnects() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let wall = Obstacle::new_box(ObstacleKind::Wall, Pose2::new(0.0, 0.0, 0.0), 0.1, 4.0, 1.0)
            .unwrap();
        let g = OccupancyGrid::build(&room, std::slice::from_ref(&wall), 0.05, 0.1).unwrap();
        assert!(!g.connected(&Point2::new(-1.0, 0.0), &Point2::new(1.0, 0.0)));
        assert!(g.connected(&Point2::new(-1.0, 1.0), &Point2::new(-1.0, -1.0)));
        // A shorter wall leaves a gap of 1 m at the top: connected again.
        let short = Obstacle::new_box(
            ObstacleKind::Wall,
            Pose2::new(0.0, -0.5, 0.0),
            0.1,
            3.0,
            1.0,
        )
        .unwrap();
        let g = OccupancyGrid::build(&room, &[short], 0.05, 0.1).unwrap();
        assert!(g.connected(&Point2::new(-1.0, 0.0), &Point2::new(1.0, 0.0)));
        assert!(!g.is_free_at(&Point2::new(0.0, -0.5)));
        assert!(!g.is_free_at(&Point2::new(1.95, 0.0)));
    }
}
