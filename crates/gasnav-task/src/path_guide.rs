//! Path guidance (not in the paper; [`TaskGuidanceConfig::path_inflation_m`]): the guidance
//! image K shows a waypoint on the way to the expert's goal instead of the goal itself where
//! the straight way is blocked.
//!
//! The paper's K marks the local goal wherever it lies, behind a box or beyond a gap too narrow
//! for the robot, and the policy, which sees only the range image's 90 degrees, is left to find
//! the way round. In cluttered rows the shielded failures are timeouts, and the ones looked at in
//! session 36 were of that kind: the robot pushes at a gap the shield will not let it through,
//! circles a box, or takes a long way round.
//!
//! [`PathGuide`] keeps a grid of what the LiDAR has seen over the episode (`map` frame, over the
//! room's extent, which the expert's search area already gives):
//! - a cell is **occupied** where a point of the scan's obstacle height band
//!   ([`VfhConfig::band_min_m`](crate::VfhConfig::band_min_m) to `band_max_m`) fell in it, and
//!   **free** again where a later beam below the band's top passed through it (a mover's trail
//!   is cleared as the robot looks there); unseen cells count as free;
//! - the occupied cells, grown by `path_inflation_m` (the robot's half-width plus a margin),
//!   bound where the robot's centre may go.
//!
//! Where the straight segment from the robot to the goal crosses a grown cell, the waypoint is
//! the farthest point along the shortest path to the goal over the free cells
//! ([`gasnav_sim::PathField`]) that the robot sees in a straight line, which is the goal itself
//! where the path's end is in sight; where the way is clear or no path leads to the goal, K
//! shows the goal as in the paper. A waypoint is held while it stays in sight, farther than
//! [`PATH_WAYPOINT_REACHED_M`] and on a way at most [`PATH_WAYPOINT_HOLD_M`] longer than the
//! shortest. Cells at either end of a segment that are grown over (a robot already within
//! the margin of a box, a goal beside one) do not block it. The goal schedule and the reward
//! still use the expert's goal.
//!
//! [`TaskGuidanceConfig::path_inflation_m`]: crate::TaskGuidanceConfig::path_inflation_m

use crate::config::PATH_CELL_M;
use gasnav_encode::{FAST_ATAN2_MAX_ERROR_RAD, fast_atan2};
use gasnav_sim::{OccupancyGrid, PathField};
use nalgebra::{Isometry3, Point2, Point3};

/// The seen-occupancy grid and the waypoint search of path guidance (see the module docs).
#[derive(Debug, Clone)]
pub(crate) struct PathGuide {
    /// The obstacle height band, m above the floor.
    band: (f64, f64),
    /// Per cell of `grown`'s extent, row-major: the LiDAR's latest word was a band point in
    /// it (unseen and seen-through cells are free).
    occupied: Vec<bool>,
    /// The occupied cells grown by the inflation, over the room: what the path search runs on.
    grown: OccupancyGrid,
    /// Cell offsets within the inflation radius.
    disk: Vec<(isize, isize)>,
    /// Scratch: per 1-degree bearing bin, the farthest clearing beam's end (`map`).
    clearing: Vec<Option<(f64, Point2<f64>)>>,
    /// Scratch: the cells hit by band points this scan.
    hits: Vec<usize>,
    /// The waypoint shown last, kept while it stays on a short way to the goal.
    held: Option<Point2<f64>>,
}

/// The path guidance the `search` example runs with the shipped policy, m
/// ([`TaskGuidanceConfig::path_inflation_m`](crate::TaskGuidanceConfig::path_inflation_m),
/// whose default stays 0, the paper's K): session 36's rule on selection seed indices
/// 1000–1004 (+8.8 ± 4.6 successes per seed index, short of its two standard errors) and its
/// pre-registered replication on 11000–11009 (+9.3 ± 2.0, passed), docs/decisions.md.
pub const SHIPPED_PATH_INFLATION_M: f64 = 0.10;

/// A held waypoint is given up within this distance of the robot, m: the next one lies past it.
pub const PATH_WAYPOINT_REACHED_M: f64 = 0.2;

/// A held waypoint is kept while the way through it is at most this much longer than the
/// shortest, m: two ways round a box about as long swap at every step as the expert's goal
/// moves, and the robot, sent left and right by turns, circles.
pub const PATH_WAYPOINT_HOLD_M: f64 = 0.25;

/// Bearing bins of the clearing beams.
const CLEARING_BINS: usize = 360;

impl PathGuide {
    /// A guide growing obstacles by `inflation_m` (> 0) over the height band `band` (m).
    pub(crate) fn new(inflation_m: f64, band: (f64, f64)) -> Self {
        let r = (inflation_m / PATH_CELL_M).ceil() as isize;
        let mut disk = Vec::new();
        for dy in -r..=r {
            for dx in -r..=r {
                let d = (dx as f64).hypot(dy as f64) * PATH_CELL_M;
                if d <= inflation_m {
                    disk.push((dx, dy));
                }
            }
        }
        Self {
            band,
            occupied: Vec::new(),
            grown: OccupancyGrid {
                origin_m: Point2::origin(),
                resolution_m: PATH_CELL_M,
                width: 0,
                height: 0,
                cells: Vec::new(),
            },
            disk,
            clearing: vec![None; CLEARING_BINS],
            hits: Vec::new(),
            held: None,
        }
    }

    /// Forgets everything seen and covers the rectangle `min`–`max` (`map`, m): a new episode.
    pub(crate) fn reset(&mut self, min: Point2<f64>, max: Point2<f64>) {
        self.held = None;
        let g = &mut self.grown;
        g.origin_m = min;
        g.width = (((max.x - min.x) / PATH_CELL_M).ceil() as usize).max(1);
        g.height = (((max.y - min.y) / PATH_CELL_M).ceil() as usize).max(1);
        g.cells.clear();
        g.cells.resize(g.width * g.height, false);
        self.occupied.clear();
        self.occupied.resize(g.width * g.height, false);
    }

    /// The row-major index of the cell holding `p`, `None` outside the room.
    fn cell_of(&self, p: &Point2<f64>) -> Option<usize> {
        self.grown
            .cell_of(p)
            .map(|(ix, iy)| iy * self.grown.width + ix)
    }

    /// Takes in one scan, `points` in the `velodyne` frame at `map_from_velodyne`: clears the
    /// cells that beams below the band's top passed through, then marks the cells of the band
    /// points occupied, and regrows the occupied cells.
    pub(crate) fn observe(&mut self, map_from_velodyne: &Isometry3<f64>, points: &[Point3<f32>]) {
        let sensor = map_from_velodyne.translation.vector;
        let from = Point2::new(sensor.x, sensor.y);
        self.clearing.fill(None);
        self.hits.clear();
        for p in points {
            let q = map_from_velodyne * Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z));
            if !(q.x.is_finite() && q.y.is_finite() && q.z.is_finite()) {
                continue;
            }
            let end = Point2::new(q.x, q.y);
            if q.z >= self.band.0
                && q.z <= self.band.1
                && let Some(c) = self.cell_of(&end)
            {
                self.hits.push(c);
            }
            // A beam from the LiDAR to a point below the band's top ran below it all the way.
            if q.z <= self.band.1 {
                let d = end - from;
                let bin = clearing_bin(d.x, d.y);
                let reach = d.norm();
                if self.clearing[bin].is_none_or(|(r, _)| reach > r) {
                    self.clearing[bin] = Some((reach, end));
                }
            }
        }
        for i in 0..CLEARING_BINS {
            let Some((reach, end)) = self.clearing[i] else {
                continue;
            };
            // Up to half a cell short of the end, whose cell the point may occupy.
            let n = (reach / (0.5 * PATH_CELL_M)).floor() as usize;
            for k in 0..n {
                let q = from + (end - from) * (k as f64 / n as f64);
                if let Some(c) = self.cell_of(&q) {
                    self.occupied[c] = false;
                }
            }
        }
        for &c in &self.hits {
            self.occupied[c] = true;
        }
        self.regrow();
    }

    fn regrow(&mut self) {
        let width = self.grown.width;
        let (w, h) = (width as isize, self.grown.height as isize);
        self.grown.cells.fill(false);
        for (i, _) in self.occupied.iter().enumerate().filter(|(_, o)| **o) {
            let (x, y) = ((i % width) as isize, (i / width) as isize);
            for &(dx, dy) in &self.disk {
                let (nx, ny) = (x + dx, y + dy);
                if (0..w).contains(&nx) && (0..h).contains(&ny) {
                    self.grown.cells[(ny * w + nx) as usize] = true;
                }
            }
        }
    }

    /// What K shows for the robot at `robot` and the expert's `goal` (`map`): the goal where it
    /// is in sight or unreachable, else the farthest point in sight along the shortest path.
    pub(crate) fn waypoint(&mut self, robot: &Point2<f64>, goal: &Point2<f64>) -> Point2<f64> {
        if self.occupied.is_empty() || in_sight(&self.grown, robot, goal) {
            self.held = None;
            return *goal;
        }
        let empty = OccupancyGrid {
            cells: Vec::new(),
            ..self.grown
        };
        let Ok(field) = PathField::new(std::mem::replace(&mut self.grown, empty), goal) else {
            return *goal;
        };
        let length_m = field.length_m(robot).unwrap_or(0.0);
        if let Some(h) = self.held
            && (h - robot).norm() > PATH_WAYPOINT_REACHED_M
            && in_sight(field.grid(), robot, &h)
            && field
                .length_m(&h)
                .is_some_and(|l| (h - robot).norm() + l <= length_m + PATH_WAYPOINT_HOLD_M)
        {
            self.grown = field.into_grid();
            return h;
        }
        // The farthest point along the path in sight: a path that hugs a grown box dips out
        // of sight by a cell's corner and back, so the walk goes on to the goal.
        let mut best = None;
        let mut along_m = PATH_CELL_M;
        while along_m < length_m + PATH_CELL_M {
            let Some(w) = field.lookahead(robot, along_m) else {
                break;
            };
            if best != Some(w) && in_sight(field.grid(), robot, &w) {
                best = Some(w);
            }
            if w == *goal {
                break;
            }
            along_m += PATH_CELL_M;
        }
        self.grown = field.into_grid();
        self.held = best;
        best.unwrap_or(*goal)
    }
}

/// The bearing bin of a beam going `(dx, dy)` (`map`): `floor` of its bearing in `[0, 2π)` in
/// units of `2π / CLEARING_BINS`, bit for bit [`clearing_bin_exact`]'s. The bearing comes from
/// [`fast_atan2`] instead of `atan2`, which took a third of a path-guided step
/// (docs/benchmarks.md); where it lies within [`CLEARING_BIN_MARGIN`] of a bin's edge, where
/// its error could put `atan2`'s on the other side, it is `atan2`'s.
fn clearing_bin(dx: f64, dy: f64) -> usize {
    use std::f64::consts::TAU;
    let bearing = f64::from(fast_atan2(dy as f32, dx as f32));
    let turn = if bearing < 0.0 {
        bearing + TAU
    } else {
        bearing
    };
    // `as` truncates, which is `floor` here (`scaled` >= 0) without its libm call.
    let scaled = turn / TAU * CLEARING_BINS as f64;
    let bin = scaled as usize;
    let within = scaled - bin as f64;
    if !(CLEARING_BIN_MARGIN..=1.0 - CLEARING_BIN_MARGIN).contains(&within) {
        return clearing_bin_exact(dx, dy);
    }
    bin.min(CLEARING_BINS - 1)
}

/// [`clearing_bin`] by `atan2`: the definition.
fn clearing_bin_exact(dx: f64, dy: f64) -> usize {
    let turn = dy.atan2(dx).rem_euclid(std::f64::consts::TAU);
    ((turn / std::f64::consts::TAU * CLEARING_BINS as f64) as usize).min(CLEARING_BINS - 1)
}

/// Within this fraction of a bin of its edge [`clearing_bin`] asks `atan2`: four times
/// [`FAST_ATAN2_MAX_ERROR_RAD`] (6e-5 rad), which covers the f32 rounding of the beam's
/// direction (about 1e-7 rad) besides.
const CLEARING_BIN_MARGIN: f64 =
    4.0 * FAST_ATAN2_MAX_ERROR_RAD as f64 * CLEARING_BINS as f64 / std::f64::consts::TAU;

/// `true` when the segment `a`–`b` crosses no occupied cell of `grid` (outside it counts as
/// occupied) between the occupied runs at its ends.
fn in_sight(grid: &OccupancyGrid, a: &Point2<f64>, b: &Point2<f64>) -> bool {
    let n = (((b - a).norm() / (0.5 * PATH_CELL_M)).ceil() as usize).max(1);
    let blocked = |k: usize| {
        let q = a + (b - a) * (k as f64 / n as f64);
        grid.cell_of(&q).is_none_or(|(x, y)| grid.is_occupied(x, y))
    };
    let Some(first_free) = (0..=n).find(|&k| !blocked(k)) else {
        return true;
    };
    let last_free = (0..=n).rev().find(|&k| !blocked(k)).unwrap_or(first_free);
    (first_free..=last_free).all(|k| !blocked(k))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Translation3;
    use proptest::prelude::*;

    /// Directions on and next to every bin edge, the axes and the diagonals, at several ranges.
    #[test]
    fn clearing_bin_is_atan2s_on_the_bin_edges() {
        let mut checked = 0;
        for edge in 0..CLEARING_BINS * 8 {
            let angle = edge as f64 * std::f64::consts::TAU / (CLEARING_BINS * 8) as f64;
            for nudge in [-1e-9, -1e-12, 0.0, 1e-12, 1e-9] {
                for r in [1e-3, 0.7, 3.0, 40.0] {
                    let (dx, dy) = (r * (angle + nudge).cos(), r * (angle + nudge).sin());
                    assert_eq!(
                        clearing_bin(dx, dy),
                        clearing_bin_exact(dx, dy),
                        "{dx} {dy}"
                    );
                    checked += 1;
                }
            }
        }
        for (dx, dy) in [
            (0.0, 0.0),
            (-0.0, 0.0),
            (0.0, -0.0),
            (-0.0, -0.0),
            (-1.0, 0.0),
            (-1.0, -0.0),
        ] {
            assert_eq!(
                clearing_bin(dx, dy),
                clearing_bin_exact(dx, dy),
                "{dx} {dy}"
            );
        }
        assert_eq!(checked, CLEARING_BINS * 8 * 5 * 4);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        #[test]
        fn clearing_bin_is_atan2s(dx in -50.0..50.0f64, dy in -50.0..50.0f64) {
            prop_assert_eq!(clearing_bin(dx, dy), clearing_bin_exact(dx, dy));
        }

        #[test]
        fn clearing_bin_is_atan2s_for_f32_points(x in -5.0..5.0f32, y in -5.0..5.0f32, yaw in -4.0..4.0f64) {
            // Scan points as observe gets them: f32 coordinates, rotated into `map` by an f64 yaw.
            let (s, c) = yaw.sin_cos();
            let (px, py) = (f64::from(x), f64::from(y));
            let (dx, dy) = (c * px - s * py, s * px + c * py);
            prop_assert_eq!(clearing_bin(dx, dy), clearing_bin_exact(dx, dy));
        }
    }

    /// The LiDAR 0.2 m above the map origin, looking along +x.
    fn lidar() -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.2),
            nalgebra::UnitQuaternion::identity(),
        )
    }

    /// Points (`velodyne` frame of [`lidar`]) of a vertical face from `a` to `b` (`map`), 0.1
    /// to 0.3 m high, every centimetre.
    fn face(a: Point2<f64>, b: Point2<f64>) -> Vec<Point3<f32>> {
        let n = ((b - a).norm() / 0.01).ceil() as usize;
        let mut points = Vec::new();
        for k in 0..=n {
            let p = a + (b - a) * (k as f64 / n as f64);
            for z in [0.1, 0.2, 0.3] {
                points.push(Point3::new(p.x as f32, p.y as f32, (z - 0.2) as f32));
            }
        }
        points
    }

    fn guide() -> PathGuide {
        let mut g = PathGuide::new(0.12, (0.05, 0.5));
        g.reset(Point2::new(-2.0, -2.0), Point2::new(2.0, 2.0));
        g
    }

    #[test]
    fn a_clear_way_shows_the_goal() {
        let mut g = guide();
        g.observe(
            &lidar(),
            &face(Point2::new(1.0, 1.0), Point2::new(1.5, 1.0)),
        );
        let goal = Point2::new(1.5, 0.0);
        assert_eq!(g.waypoint(&Point2::origin(), &goal), goal);
    }

    #[test]
    fn a_wall_across_the_way_shows_a_waypoint_past_its_end_in_sight() {
        let mut g = guide();
        // A wall at x = 0.8 from y = -1.5 to 0.5: the way round passes its upper end.
        g.observe(
            &lidar(),
            &face(Point2::new(0.8, -1.5), Point2::new(0.8, 0.5)),
        );
        let (robot, goal) = (Point2::origin(), Point2::new(1.6, 0.0));
        let w = g.waypoint(&robot, &goal);
        assert_ne!(w, goal);
        assert!(w.y > 0.5 && w.y < 0.9, "{w}");
        assert!(in_sight(&g.grown, &robot, &w));
        // From past the end the goal is in sight again.
        assert_eq!(g.waypoint(&Point2::new(0.8, 0.8), &goal), goal);
    }

    #[test]
    fn a_beam_through_a_cell_seen_occupied_frees_it() {
        let mut g = guide();
        let (robot, goal) = (Point2::origin(), Point2::new(1.6, 0.0));
        // A mover's face at x = 0.8 ...
        g.observe(
            &lidar(),
            &face(Point2::new(0.8, -0.3), Point2::new(0.8, 0.3)),
        );
        assert_ne!(g.waypoint(&robot, &goal), goal);
        // ... gone by the next scan, which sees a face beyond it through the same cells.
        g.observe(
            &lidar(),
            &face(Point2::new(1.9, -0.4), Point2::new(1.9, 0.4)),
        );
        assert_eq!(g.waypoint(&robot, &goal), goal);
    }

    #[test]
    fn non_finite_points_are_skipped_and_a_goal_beyond_reach_is_shown_as_is() {
        let mut g = guide();
        let mut points = face(Point2::new(0.8, -2.0), Point2::new(0.8, 2.0));
        points.push(Point3::new(f32::NAN, 0.0, 0.0));
        points.push(Point3::new(f32::INFINITY, 1.0, 0.0));
        g.observe(&lidar(), &points);
        // The wall spans the room: no path, so K keeps the goal.
        let goal = Point2::new(1.6, 0.0);
        assert_eq!(g.waypoint(&Point2::origin(), &goal), goal);
        // Before any reset the guide has no grid and shows the goal.
        let mut fresh = PathGuide::new(0.12, (0.05, 0.5));
        fresh.observe(&lidar(), &points);
        assert_eq!(fresh.waypoint(&Point2::origin(), &goal), goal);
    }
}
