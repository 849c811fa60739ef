//! Shortest free-path lengths to one goal over an [`OccupancyGrid`] (8-connected Dijkstra).
//!
//! The field holds, for every cell, the length of the shortest path from the cell's centre to
//! the goal through free cells: orthogonal moves cost one cell side, diagonal moves `sqrt(2)`
//! sides and may not cut the corner of an occupied cell. The goal's own cell is the seed (at the
//! distance from its centre to the goal) even when it is occupied, so a goal next to a box still
//! has a field. A point's path length is the best over the free cells near it of the cell's value
//! plus the straight segment to its centre; a point with no reachable cell within
//! [`PathField::QUERY_RADIUS_CELLS`] has none.

use nalgebra::Point2;

use crate::error::{Result, SimError};
use crate::grid::OccupancyGrid;

/// Path lengths to a goal over a rasterised room (the geodesic distance of point-goal
/// navigation).
#[derive(Debug, Clone, PartialEq)]
pub struct PathField {
    grid: OccupancyGrid,
    goal: Point2<f64>,
    goal_cell: Option<(usize, usize)>,
    /// Per cell, row-major like the grid: path length to the goal, m (`+inf`: unreachable).
    lengths_m: Vec<f64>,
}

/// The eight neighbour offsets, orthogonal first (a move is diagonal when both are non-zero).
const NEIGHBOURS: [(isize, isize); 8] = [
    (-1, 0),
    (1, 0),
    (0, -1),
    (0, 1),
    (-1, -1),
    (1, -1),
    (-1, 1),
    (1, 1),
];

impl PathField {
    /// How far (in cells) a query looks for a reachable cell around the point's own.
    pub const QUERY_RADIUS_CELLS: usize = 3;

    /// Runs Dijkstra from `goal` over `grid`'s free cells. A goal outside the grid gives a field
    /// where nothing is reachable.
    ///
    /// # Errors
    /// [`SimError::NonFinite`] for a non-finite goal.
    pub fn new(grid: OccupancyGrid, goal: &Point2<f64>) -> Result<Self> {
        if !(goal.x.is_finite() && goal.y.is_finite()) {
            return Err(SimError::NonFinite { what: "path goal" });
        }
        let goal_cell = grid.cell_of(goal);
        let lengths_m = match goal_cell {
            Some(cell) => dijkstra(&grid, cell, goal),
            None => vec![f64::INFINITY; grid.cells.len()],
        };
        Ok(Self {
            grid,
            goal: *goal,
            goal_cell,
            lengths_m,
        })
    }

    /// The goal the lengths lead to.
    #[must_use]
    pub const fn goal(&self) -> Point2<f64> {
        self.goal
    }

    /// The grid the field was computed on.
    #[must_use]
    pub const fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    /// The grid the field was computed on, given back (to reuse its storage).
    #[must_use]
    pub fn into_grid(self) -> OccupancyGrid {
        self.grid
    }

    /// Path length from cell (`ix`, `iy`)'s centre to the goal, m; `None` when unreachable or
    /// outside the grid.
    #[must_use]
    pub fn cell_length_m(&self, ix: usize, iy: usize) -> Option<f64> {
        if ix >= self.grid.width {
            return None;
        }
        self.lengths_m
            .get(iy * self.grid.width + ix)
            .copied()
            .filter(|l| l.is_finite())
    }

    /// Path length from `p` to the goal, m: the straight distance when `p` shares a cell
    /// neighbourhood with the goal, else the best reachable cell near `p` plus the segment to
    /// its centre. `None` when no cell within [`Self::QUERY_RADIUS_CELLS`] reaches the goal (or
    /// `p` is not finite or outside the grid).
    #[must_use]
    pub fn length_m(&self, p: &Point2<f64>) -> Option<f64> {
        self.nearest(p).map(|(_, length)| length)
    }

    /// The point `lookahead_m` of path ahead of `p` (the goal itself when the path is shorter):
    /// from the best cell near `p`, steepest descent through the field, one cell at a time.
    /// `None` where [`Self::length_m`] is `None`.
    #[must_use]
    pub fn lookahead(&self, p: &Point2<f64>, lookahead_m: f64) -> Option<Point2<f64>> {
        let (cell, length) = self.nearest(p)?;
        if length <= lookahead_m {
            return Some(self.goal);
        }
        let Some((mut x, mut y)) = cell else {
            return Some(self.goal);
        };
        let mut travelled = (self.grid.center_of(x, y) - p).norm();
        while travelled < lookahead_m && Some((x, y)) != self.goal_cell {
            let here = self.cell_length_m(x, y)?;
            let mut best: Option<(usize, usize, f64)> = None;
            for (dx, dy) in NEIGHBOURS {
                let Some((nx, ny)) = offset(x, y, dx, dy) else {
                    continue;
                };
                if let Some(l) = self.cell_length_m(nx, ny)
                    && l < here
                    && best.is_none_or(|(_, _, b)| l < b)
                {
                    best = Some((nx, ny, l));
                }
            }
            let Some((nx, ny, l)) = best else {
                break;
            };
            travelled += here - l;
            (x, y) = (nx, ny);
        }
        if Some((x, y)) == self.goal_cell {
            return Some(self.goal);
        }
        Some(self.grid.center_of(x, y))
    }

    /// The best reachable cell near `p` (`None` for the goal itself) and `p`'s path length.
    fn nearest(&self, p: &Point2<f64>) -> Option<(Option<(usize, usize)>, f64)> {
        let (cx, cy) = self.grid.cell_of(p)?;
        let r = Self::QUERY_RADIUS_CELLS as isize;
        for radius in 1..=r {
            let mut best: Option<(Option<(usize, usize)>, f64)> = None;
            for dy in -radius..=radius {
                for dx in -radius..=radius {
                    let Some((nx, ny)) = offset(cx, cy, dx, dy) else {
                        continue;
                    };
                    if Some((nx, ny)) == self.goal_cell {
                        let straight = (self.goal - p).norm();
                        if best.is_none_or(|(_, b)| straight < b) {
                            best = Some((None, straight));
                        }
                    }
                    if let Some(l) = self.cell_length_m(nx, ny) {
                        let total = l + (self.grid.center_of(nx, ny) - p).norm();
                        if best.is_none_or(|(_, b)| total < b) {
                            best = Some((Some((nx, ny)), total));
                        }
                    }
                }
            }
            if best.is_some() {
                return best;
            }
        }
        None
    }
}

/// Bucket width of [`dijkstra`]'s queue, in cell sides. Any move costs at least one side, two
/// buckets, so no cell popped from a bucket can shorten another cell of the same bucket, and
/// the cells of one bucket may be settled in any order.
const BUCKET_SIDES: f64 = 0.5;

/// Buckets of [`dijkstra`]'s ring: a diagonal move (`sqrt(2)` sides, under three buckets)
/// lands at most three buckets ahead of the one being emptied, and the rest is slack for
/// rounding.
const RING_BUCKETS: usize = 8;

/// Path lengths from every cell of `grid` to `goal`, whose cell (`gx`, `gy`) seeds the search at
/// the distance from its centre, occupied or not; unreachable cells stay `+inf`.
///
/// The queue is a ring of buckets half a cell side wide (Dial's algorithm). Every move is at
/// least two buckets long, so a bucket's cells are final when it is reached and each cell is
/// expanded once; a length lowered later would be queued again all the same. Either way the
/// lengths are the least solution of "a cell's length is the least of its neighbours' lengths
/// plus the move", whatever the order of ties, so they are bit for bit those of a binary-heap
/// Dijkstra (a unit test checks it on random grids), without the heap's cost.
fn dijkstra(grid: &OccupancyGrid, (gx, gy): (usize, usize), goal: &Point2<f64>) -> Vec<f64> {
    let mut lengths_m = vec![f64::INFINITY; grid.cells.len()];
    let seed = gy * grid.width + gx;
    let start = (grid.center_of(gx, gy) - goal).norm();
    let side = grid.resolution_m;
    let Some(l) = lengths_m.get_mut(seed) else {
        return lengths_m;
    };
    if !start.is_finite() {
        return lengths_m;
    }
    *l = start;
    if !(side.is_finite() && side > 0.0) {
        // A degenerate grid (no cell side) reaches only the goal's cell.
        return lengths_m;
    }
    let bucket_m = BUCKET_SIDES * side;
    // Lengths are finite and non-negative here; the cast saturates far beyond any room.
    let bucket_of = |length_m: f64| (length_m / bucket_m) as usize;
    let mut ring: [Vec<(f64, usize)>; RING_BUCKETS] = Default::default();
    let mut current = bucket_of(start);
    ring[current % RING_BUCKETS].push((start, seed));
    let mut queued = 1_usize;
    while queued > 0 {
        let slot = current % RING_BUCKETS;
        while let Some((length_m, index)) = ring[slot].pop() {
            queued -= 1;
            if lengths_m.get(index).is_some_and(|&l| length_m > l) {
                continue;
            }
            for_each_move(grid, index, length_m, |n, candidate| {
                if let Some(l) = lengths_m.get_mut(n)
                    && candidate < *l
                {
                    *l = candidate;
                    // At least one bucket ahead of `current`, at most three (plus rounding).
                    let bucket = bucket_of(candidate).max(current + 1);
                    ring[bucket % RING_BUCKETS].push((candidate, n));
                    queued += 1;
                }
            });
        }
        current += 1;
    }
    lengths_m
}

/// Calls `visit(n, length_m + move)` for each free neighbour `n` of cell `index` (row-major),
/// orthogonal moves costing one side and diagonal ones `sqrt(2)` sides, a diagonal only where it
/// cuts no occupied corner.
#[inline]
fn for_each_move(
    grid: &OccupancyGrid,
    index: usize,
    length_m: f64,
    mut visit: impl FnMut(usize, f64),
) {
    let side = grid.resolution_m;
    let (x, y) = (index % grid.width, index / grid.width);
    for (dx, dy) in NEIGHBOURS {
        let diagonal = dx != 0 && dy != 0;
        let Some((nx, ny)) = free_cell(grid, x, y, dx, dy) else {
            continue;
        };
        if diagonal
            && (free_cell(grid, x, y, dx, 0).is_none() || free_cell(grid, x, y, 0, dy).is_none())
        {
            continue;
        }
        let step = if diagonal {
            side * std::f64::consts::SQRT_2
        } else {
            side
        };
        visit(ny * grid.width + nx, length_m + step);
    }
}

/// Cell (`x + dx`, `y + dy`) when it is free (cells beyond the grid count as occupied).
fn free_cell(
    grid: &OccupancyGrid,
    x: usize,
    y: usize,
    dx: isize,
    dy: isize,
) -> Option<(usize, usize)> {
    offset(x, y, dx, dy).filter(|&(nx, ny)| !grid.is_occupied(nx, ny))
}

/// (`x + dx`, `y + dy`) when both stay non-negative.
fn offset(x: usize, y: usize, dx: isize, dy: isize) -> Option<(usize, usize)> {
    Some((x.checked_add_signed(dx)?, y.checked_add_signed(dy)?))
}

#[cfg(test)]
mod tests {
    use std::cmp::Ordering;
    use std::collections::BinaryHeap;

    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    use super::*;
    use crate::obstacle::{Obstacle, ObstacleKind, Room};
    use crate::pose::Pose2;

    /// A cell on Dijkstra's frontier, ordered so that [`BinaryHeap`] pops the shortest first.
    #[derive(Debug, Clone, Copy, PartialEq)]
    struct Frontier {
        length_m: f64,
        index: usize,
    }

    impl Eq for Frontier {}

    impl Ord for Frontier {
        fn cmp(&self, other: &Self) -> Ordering {
            other
                .length_m
                .total_cmp(&self.length_m)
                .then_with(|| other.index.cmp(&self.index))
        }
    }

    impl PartialOrd for Frontier {
        fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
            Some(self.cmp(other))
        }
    }

    /// The binary-heap Dijkstra the bucket queue replaced (the same moves), as the reference.
    fn heap_dijkstra(
        grid: &OccupancyGrid,
        (gx, gy): (usize, usize),
        goal: &Point2<f64>,
    ) -> Vec<f64> {
        let mut lengths_m = vec![f64::INFINITY; grid.cells.len()];
        let seed = gy * grid.width + gx;
        let start = (grid.center_of(gx, gy) - goal).norm();
        lengths_m[seed] = start;
        let mut heap = BinaryHeap::from([Frontier {
            length_m: start,
            index: seed,
        }]);
        while let Some(Frontier { length_m, index }) = heap.pop() {
            if length_m > lengths_m[index] {
                continue;
            }
            for_each_move(grid, index, length_m, |n, candidate| {
                if candidate < lengths_m[n] {
                    lengths_m[n] = candidate;
                    heap.push(Frontier {
                        length_m: candidate,
                        index: n,
                    });
                }
            });
        }
        lengths_m
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The bucket queue gives the binary heap's lengths bit for bit, on random grids,
        /// resolutions and goals.
        #[test]
        fn bucket_queue_lengths_are_the_heap_s_bit_for_bit(
            width in 1_usize..40,
            height in 1_usize..40,
            resolution_m in 0.01_f64..0.3,
            fill in 0.0_f64..0.5,
            cell_seed in any::<u64>(),
            goal_frac in (0.0_f64..1.0, 0.0_f64..1.0),
        ) {
            let mut state = cell_seed | 1;
            let cells = (0..width * height)
                .map(|_| {
                    // xorshift64: a cheap, deterministic fill.
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    (state % 1000) as f64 / 1000.0 < fill
                })
                .collect();
            let grid = OccupancyGrid {
                origin_m: Point2::new(-1.3, 0.7),
                resolution_m,
                width,
                height,
                cells,
            };
            let goal = Point2::new(
                -1.3 + goal_frac.0 * width as f64 * resolution_m,
                0.7 + goal_frac.1 * height as f64 * resolution_m,
            );
            let Some(cell) = grid.cell_of(&goal) else {
                return Ok(());
            };
            let fast = dijkstra(&grid, cell, &goal);
            let reference = heap_dijkstra(&grid, cell, &goal);
            let bits = |v: &[f64]| v.iter().map(|l| l.to_bits()).collect::<Vec<_>>();
            prop_assert_eq!(bits(&fast), bits(&reference));
        }
    }

    fn open_field(goal: Point2<f64>) -> PathField {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let grid = OccupancyGrid::build(&room, &[], 0.05, 0.1).unwrap();
        PathField::new(grid, &goal).unwrap()
    }

    #[test]
    fn open_room_lengths_are_near_straight_distances() {
        let field = open_field(Point2::new(1.0, 0.5));
        for p in [
            Point2::new(-1.0, 0.5),
            Point2::new(-1.2, -1.3),
            Point2::new(0.9, 0.45),
            Point2::new(1.0, 0.5),
        ] {
            let straight = (field.goal() - p).norm();
            let length = field.length_m(&p).unwrap();
            // 8-connected moves overestimate off-axis distances by at most 8.2 %, plus the
            // half-cell segments at either end.
            assert!(length >= straight - 1e-9, "{p}: {length} < {straight}");
            assert!(
                length <= straight * 1.083 + 0.08,
                "{p}: {length} vs {straight}"
            );
        }
        assert_abs_diff_eq!(field.length_m(&field.goal()).unwrap(), 0.0);
    }

    #[test]
    fn a_wall_makes_the_path_go_around_it() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        // A wall from y = -2 to y = 1 at x = 0: the way from (-1, 0) to (1, 0) passes the gap
        // above y = 1 (grown by 0.1 m).
        let wall = Obstacle::new_box(
            ObstacleKind::Wall,
            Pose2::new(0.0, -0.5, 0.0),
            0.1,
            3.0,
            1.0,
        )
        .unwrap();
        let grid = OccupancyGrid::build(&room, &[wall], 0.05, 0.1).unwrap();
        let field = PathField::new(grid, &Point2::new(1.0, 0.0)).unwrap();
        let from = Point2::new(-1.0, 0.0);
        let length = field.length_m(&from).unwrap();
        // Up to the grown wall's corner (-0.15, 1.1), across its 0.3 m and down:
        // 2 x sqrt(0.85^2 + 1.1^2) + 0.3 = 3.08 m, plus up to 8 % for 8-connected moves.
        assert!(length > 3.0 && length < 3.4, "{length}");
        // The lookahead leads up toward the gap, not straight at the goal through the wall.
        let ahead = field.lookahead(&from, 0.5).unwrap();
        assert!(ahead.y > from.y + 0.25, "{ahead}");
        assert!((ahead - from).norm() < 0.56, "{ahead}");
    }

    #[test]
    fn an_enclosed_goal_is_unreachable_and_queries_say_none() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let walls: Vec<Obstacle> = [
            (0.0, 0.6, 1.2, 0.1),
            (0.0, -0.6, 1.2, 0.1),
            (0.6, 0.0, 0.1, 1.2),
            (-0.6, 0.0, 0.1, 1.2),
        ]
        .iter()
        .map(|&(x, y, sx, sy)| {
            Obstacle::new_box(ObstacleKind::Wall, Pose2::new(x, y, 0.0), sx, sy, 1.0).unwrap()
        })
        .collect();
        let grid = OccupancyGrid::build(&room, &walls, 0.05, 0.1).unwrap();
        let field = PathField::new(grid, &Point2::new(0.0, 0.0)).unwrap();
        assert!(field.length_m(&Point2::new(0.1, 0.1)).is_some());
        assert_eq!(field.length_m(&Point2::new(1.5, 1.5)), None);
        assert_eq!(field.lookahead(&Point2::new(1.5, 1.5), 0.5), None);
        assert_eq!(field.length_m(&Point2::new(f64::NAN, 0.0)), None);
        assert_eq!(field.length_m(&Point2::new(9.0, 0.0)), None);
    }

    #[test]
    fn lookahead_near_the_goal_is_the_goal() {
        let field = open_field(Point2::new(1.0, 0.5));
        assert_eq!(
            field.lookahead(&Point2::new(0.8, 0.5), 0.5),
            Some(field.goal())
        );
        let far = field.lookahead(&Point2::new(-1.0, 0.5), 0.5).unwrap();
        assert_abs_diff_eq!(far.y, 0.5, epsilon = 0.05);
        assert_abs_diff_eq!(far.x, -0.5, epsilon = 0.06);
    }

    #[test]
    fn non_finite_goal_is_an_error_and_an_outside_goal_reaches_nothing() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let grid = OccupancyGrid::build(&room, &[], 0.05, 0.1).unwrap();
        assert!(matches!(
            PathField::new(grid.clone(), &Point2::new(f64::NAN, 0.0)),
            Err(SimError::NonFinite { .. })
        ));
        let outside = PathField::new(grid, &Point2::new(5.0, 0.0)).unwrap();
        assert_eq!(outside.length_m(&Point2::new(0.0, 0.0)), None);
    }
}
