//! Mover objects: the safety shield's movers ([`ScanMemory`](crate::scan_memory)'s point-level
//! movers) grouped into objects, each grown over the scan's points connected to it and given one
//! velocity fitted to its whole outline.
//!
//! A mover's points carry their faces' normal velocities, and only the points of a face that
//! closes along its normal pass the motion tests: a face sliding along itself looks still, and
//! the tests drop the ends of a face and the faces seen at a grazing angle. Session 34's oracles
//! (docs/decisions.md) put most of what the shielded S_d still loses there: with each seen
//! mover's true outline and velocity the evasion fails 34 instead of 45 of 500 dev episodes.
//! This module estimates both from the scan:
//!
//! - **Objects.** The movers are grouped by single linkage at [`MOVER_CLUSTER_M`], the radius of
//!   the movers' own clusters.
//! - **Outline** ([`ShieldConfig::mover_extent_m`]). Each object takes the scan's points (at or
//!   above the LiDAR) that connect to it through points at most [`OUTLINE_LINK_M`] apart, within
//!   the extent of one of its movers: a box's other faces, seen but not moved.
//! - **Velocity** ([`ShieldConfig::mover_fit_velocity`]). One translation for the whole object
//!   since the previous scan, fitted to the previous scan's points by iterated nearest
//!   neighbours (translation-only ICP), started from the mean of its movers' velocities: two
//!   faces at an angle fix both components, where each face's points fix only its normal one.
//!   A fit that fails (too few matches, or faster than `max_speed_m_s`) keeps the movers' own
//!   velocities.
//! - **Object speed** ([`ShieldConfig::mover_object_min_speed_m_s`], off by default). An object
//!   fitted slower than it is dropped: a still face that the LiDAR resamples as the robot drives
//!   past looks moved point by point, but its whole outline fits to where it was. It halves the
//!   still rows' false movers without changing their outcomes (session 35).
//!
//! Not part of the paper.
//!
//! [`ShieldConfig::mover_extent_m`]: crate::ShieldConfig::mover_extent_m
//! [`ShieldConfig::mover_fit_velocity`]: crate::ShieldConfig::mover_fit_velocity
//! [`ShieldConfig::mover_object_min_speed_m_s`]: crate::ShieldConfig::mover_object_min_speed_m_s

use crate::scan_memory::{MOVER_CLUSTER_M, Mover};
use crate::shield::PointGrid;
use nalgebra::{Point2, Vector2};

/// Largest gap between consecutive points of one object's outline, m
/// ([`ShieldConfig::mover_extent_m`](crate::ShieldConfig::mover_extent_m)): a 1 deg scan
/// samples a face 2.6 cm apart at 1.5 m, and the merged points of one column lie closer.
pub const OUTLINE_LINK_M: f64 = 0.05;

/// A fitted point's nearest previous point counts as its match only this close, m (half a
/// sample spacing at the memory's reach plus the fit's error).
const FIT_MATCH_M: f64 = 0.04;

/// Fewest matched points of a fit.
const FIT_MIN_MATCHES: usize = 3;

/// Most iterations of a fit.
const FIT_ITERATIONS: usize = 10;

/// A fit has converged once an iteration moves the translation less than this, m.
const FIT_CONVERGED_M: f64 = 1e-4;

/// Scratch of [`objectify`].
#[derive(Debug, Clone, Default)]
pub(crate) struct ObjectScratch {
    label: Vec<usize>,
    stack: Vec<usize>,
    /// The outline's points and their objects.
    outline: Vec<(Point2<f64>, usize)>,
    /// Per candidate: its object, once grown into.
    taken: Vec<Option<usize>>,
    velocity: Vec<Option<Vector2<f64>>>,
    fit_points: Vec<Point2<f64>>,
    grown: Vec<Mover>,
    /// The movers by [`MOVER_CLUSTER_M`] cells (grouping), by [`OUTLINE_LINK_M`] cells and by
    /// extent cells, and the candidates the outline can reach by [`OUTLINE_LINK_M`] cells.
    by_cluster: Buckets,
    by_link: Buckets,
    by_extent: Buckets,
    reachable: Buckets,
}

/// What [`objectify`] does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ObjectSettings {
    /// [`ShieldConfig::mover_extent_m`](crate::ShieldConfig::mover_extent_m).
    pub(crate) extent_m: f64,
    /// [`ShieldConfig::mover_fit_velocity`](crate::ShieldConfig::mover_fit_velocity).
    pub(crate) fit_velocity: bool,
    /// Time since the previous scan, s.
    pub(crate) dt_s: f64,
    /// Fastest translation a fit may find, m/s.
    pub(crate) max_speed_m_s: f64,
    /// [`ShieldConfig::mover_object_min_speed_m_s`](crate::ShieldConfig::mover_object_min_speed_m_s).
    pub(crate) object_min_speed_m_s: f64,
}

/// Replaces `movers` (current frame) by their objects' outlines and velocities (see the module
/// docs). `candidates` are the scan's points at or above the LiDAR and `previous` the previous
/// scan's, both in the current frame; `previous` is bucketed for nearest-neighbour lookups.
pub(crate) fn objectify(
    movers: &mut Vec<Mover>,
    candidates: &[Point2<f64>],
    previous: &PointGrid,
    settings: &ObjectSettings,
    scratch: &mut ObjectScratch,
) {
    if movers.is_empty() || (settings.extent_m <= 0.0 && !settings.fit_velocity) {
        return;
    }
    let objects = group(movers, scratch);
    scratch.outline.clear();
    if settings.extent_m > 0.0 {
        grow(movers, candidates, settings.extent_m, scratch);
    }
    let ObjectScratch {
        label,
        outline,
        velocity,
        fit_points,
        grown,
        ..
    } = scratch;
    velocity.clear();
    velocity.resize(objects, None);
    if settings.fit_velocity {
        for (object, fitted) in velocity.iter_mut().enumerate() {
            let in_object = |l: &usize| *l == object;
            let (mut sum, mut n) = (Vector2::zeros(), 0.0);
            fit_points.clear();
            for ((p, v), _) in movers
                .iter()
                .zip(label.iter())
                .filter(|(_, l)| in_object(l))
            {
                sum += v;
                n += 1.0;
                fit_points.push(*p);
            }
            fit_points.extend(
                outline
                    .iter()
                    .filter(|(_, l)| in_object(l))
                    .map(|(p, _)| *p),
            );
            let start = sum * (settings.dt_s / n);
            *fitted = fit_translation(fit_points, previous, start)
                .map(|d| d / settings.dt_s)
                .filter(|v| v.norm() <= settings.max_speed_m_s);
        }
    }
    for ((_, v), l) in movers.iter_mut().zip(label.iter()) {
        if let Some(Some(fitted)) = velocity.get(*l) {
            *v = *fitted;
        }
    }
    if settings.object_min_speed_m_s > 0.0 {
        // An object fitted slower than that is no mover: its points and its outline go.
        let slow = |l: &usize| {
            velocity
                .get(*l)
                .copied()
                .flatten()
                .is_some_and(|v| v.norm() < settings.object_min_speed_m_s)
        };
        let mut kept = label.iter().map(|l| !slow(l));
        movers.retain(|_| kept.next().unwrap_or(true));
        label.retain(|l| !slow(l));
        outline.retain(|(_, l)| !slow(l));
    }
    // A grown point moves with its object, or else with its nearest mover of that object.
    grown.clear();
    grown.extend(outline.iter().filter_map(|&(p, l)| {
        let own = velocity.get(l).copied().flatten();
        own.or_else(|| {
            movers
                .iter()
                .zip(label.iter())
                .filter(|(_, ml)| **ml == l)
                .min_by(|(a, _), (b, _)| {
                    (a.0 - p)
                        .norm_squared()
                        .total_cmp(&(b.0 - p).norm_squared())
                })
                .map(|((_, v), _)| *v)
        })
        .map(|v| (p, v))
    }));
    movers.extend_from_slice(grown);
}

/// Most cells per side of [`Buckets`] (points beyond share the edge cells).
const MAX_BUCKET_CELLS: i64 = 512;

/// Indices of points bucketed by square cells of one size over the points' bounding box (a
/// counting sort), for the neighbours within that size of a point: the 3 x 3 cells around it.
/// Each cell keeps its indices in the order they were added.
#[derive(Debug, Clone, Default)]
struct Buckets {
    size_m: f64,
    /// The first cell's column and row, and how many columns and rows there are.
    origin: (i64, i64),
    dims: (i64, i64),
    /// `starts[c]..starts[c + 1]` index `indices` of cell `c` (row-major).
    starts: Vec<usize>,
    indices: Vec<usize>,
    /// Scratch of [`Buckets::build`]: each point's index and cell, and the placing cursors.
    cells: Vec<(usize, (i64, i64))>,
    cursor: Vec<usize>,
}

impl Buckets {
    /// Buckets `points` (index, position) by cells of `size_m`, reusing the storage.
    fn build(&mut self, size_m: f64, points: impl Iterator<Item = (usize, Point2<f64>)>) {
        // Saturating casts: a far point lands in an edge cell, which only costs lookups.
        let raw = |p: &Point2<f64>| ((p.x / size_m).floor() as i64, (p.y / size_m).floor() as i64);
        let mut cells = std::mem::take(&mut self.cells);
        cells.clear();
        cells.extend(points.map(|(i, p)| (i, raw(&p))));
        self.size_m = size_m;
        self.starts.clear();
        self.indices.clear();
        let (Some(x0), Some(y0)) = (
            cells.iter().map(|(_, (x, _))| *x).min(),
            cells.iter().map(|(_, (_, y))| *y).min(),
        ) else {
            self.origin = (0, 0);
            self.dims = (0, 0);
            self.cells = cells;
            return;
        };
        let span = |max: Option<i64>, min: i64| {
            max.map_or(1, |m| m.saturating_sub(min).saturating_add(1))
                .clamp(1, MAX_BUCKET_CELLS)
        };
        self.origin = (x0, y0);
        self.dims = (
            span(cells.iter().map(|(_, (x, _))| *x).max(), x0),
            span(cells.iter().map(|(_, (_, y))| *y).max(), y0),
        );
        self.starts
            .resize((self.dims.0 * self.dims.1) as usize + 1, 0);
        self.indices.resize(cells.len(), 0);
        for &(_, c) in &cells {
            let slot = self.slot(c);
            if let Some(n) = self.starts.get_mut(slot + 1) {
                *n += 1;
            }
        }
        let mut total = 0;
        for start in &mut self.starts {
            total += *start;
            *start = total;
        }
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.starts);
        for &(i, c) in &cells {
            let slot = self.slot(c);
            if let Some(at) = self.cursor.get_mut(slot) {
                if let Some(to) = self.indices.get_mut(*at) {
                    *to = i;
                }
                *at += 1;
            }
        }
        self.cells = cells;
    }

    /// The slot of cell `(x, y)`, clamped to the grid.
    fn slot(&self, (x, y): (i64, i64)) -> usize {
        let cx = x.saturating_sub(self.origin.0).clamp(0, self.dims.0 - 1);
        let cy = y.saturating_sub(self.origin.1).clamp(0, self.dims.1 - 1);
        (cy * self.dims.0 + cx) as usize
    }

    /// The indices in the cells around `p`: every point within `size_m` of it, and others.
    fn around(&self, p: &Point2<f64>) -> impl Iterator<Item = usize> + '_ {
        let c = (
            (p.x / self.size_m).floor() as i64,
            (p.y / self.size_m).floor() as i64,
        );
        let empty = self.indices.is_empty();
        // Clamped cells can repeat near the grid's edge: each is visited once.
        let mut seen = [usize::MAX; 9];
        let mut n = 0;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let slot = self.slot((c.0.saturating_add(dx), c.1.saturating_add(dy)));
                if !empty && !seen[..n].contains(&slot) {
                    seen[n] = slot;
                    n += 1;
                }
            }
        }
        seen.into_iter().take(n).flat_map(move |slot| {
            let from = self.starts.get(slot).copied().unwrap_or(0);
            let to = self.starts.get(slot + 1).copied().unwrap_or(from);
            self.indices.get(from..to).unwrap_or(&[]).iter().copied()
        })
    }
}

/// Labels `movers` by single linkage at [`MOVER_CLUSTER_M`] (`scratch.label`, in order of
/// first appearance) and returns how many objects there are.
fn group(movers: &[Mover], scratch: &mut ObjectScratch) -> usize {
    let link2 = MOVER_CLUSTER_M * MOVER_CLUSTER_M;
    let buckets = &mut scratch.by_cluster;
    buckets.build(MOVER_CLUSTER_M, movers.iter().map(|(p, _)| *p).enumerate());
    let (buckets, label, stack) = (&*buckets, &mut scratch.label, &mut scratch.stack);
    label.clear();
    label.resize(movers.len(), usize::MAX);
    let mut objects = 0;
    for seed in 0..movers.len() {
        if label.get(seed).is_none_or(|&l| l != usize::MAX) {
            continue;
        }
        stack.clear();
        stack.push(seed);
        if let Some(l) = label.get_mut(seed) {
            *l = objects;
        }
        while let Some(i) = stack.pop() {
            let Some(&(p, _)) = movers.get(i) else {
                continue;
            };
            for j in buckets.around(&p) {
                if let (Some(l), Some((q, _))) = (label.get_mut(j), movers.get(j))
                    && *l == usize::MAX
                    && (p - q).norm_squared() <= link2
                {
                    *l = objects;
                    stack.push(j);
                }
            }
        }
        objects += 1;
    }
    objects
}

/// Appends to `outline` the `candidates` that connect to a mover through candidates at most
/// [`OUTLINE_LINK_M`] apart and lie within `extent_m` of a mover of the object they grow into
/// (each with that object; a candidate on a mover is not appended).
fn grow(movers: &[Mover], candidates: &[Point2<f64>], extent_m: f64, scratch: &mut ObjectScratch) {
    let ObjectScratch {
        label,
        stack,
        outline,
        taken,
        by_link,
        by_extent,
        reachable,
        ..
    } = scratch;
    let (link2, extent2) = (OUTLINE_LINK_M * OUTLINE_LINK_M, extent_m * extent_m);
    let on_mover2 = 1e-12;
    let mover_points = || movers.iter().map(|(p, _)| *p).enumerate();
    by_extent.build(extent_m, mover_points());
    by_link.build(OUTLINE_LINK_M, mover_points());
    let (label, by_extent, by_link) = (&*label, &*by_extent, &*by_link);
    // The first mover (of `object`, or any) within `r2` of `c`.
    let mover_near = |buckets: &Buckets, c: &Point2<f64>, r2: f64, object: Option<usize>| {
        buckets.around(c).find(|&j| {
            movers
                .get(j)
                .is_some_and(|(p, _)| (p - c).norm_squared() <= r2)
                && label.get(j).is_some_and(|l| object.is_none_or(|o| o == *l))
        })
    };
    taken.clear();
    taken.resize(candidates.len(), None);
    // Only candidates within the extent of some mover can be grown into.
    reachable.build(
        OUTLINE_LINK_M,
        candidates
            .iter()
            .copied()
            .enumerate()
            .filter(|(_, c)| mover_near(by_extent, c, extent2, None).is_some()),
    );
    stack.clear();
    // The movers seed the growth: every reachable candidate within a link of one.
    for (i, c) in candidates.iter().enumerate() {
        let Some(j) = mover_near(by_link, c, link2, None)
            .filter(|_| mover_near(by_extent, c, extent2, None).is_some())
        else {
            continue;
        };
        if let (Some(&l), Some(t)) = (label.get(j), taken.get_mut(i)) {
            *t = Some(l);
            stack.push(i);
        }
    }
    while let Some(i) = stack.pop() {
        let (Some(&c), Some(&Some(l))) = (candidates.get(i), taken.get(i)) else {
            continue;
        };
        for j in reachable.around(&c) {
            let Some(&d) = candidates.get(j) else {
                continue;
            };
            if taken.get(j).is_some_and(Option::is_none)
                && (c - d).norm_squared() <= link2
                && mover_near(by_extent, &d, extent2, Some(l)).is_some()
            {
                if let Some(t) = taken.get_mut(j) {
                    *t = Some(l);
                }
                stack.push(j);
            }
        }
    }
    for (c, t) in candidates.iter().zip(taken.iter()) {
        if let Some(l) = *t
            && mover_near(by_link, c, on_mover2, None).is_none()
        {
            outline.push((*c, l));
        }
    }
}

/// The translation (m) that carries the previous scan's points (`previous`, bucketed) onto
/// `points`, by translation-only iterated nearest neighbours from `start`: each iteration takes
/// the mean offset between every point and its nearest previous point within
/// [`FIT_MATCH_M`] of where the current translation puts it. `None` with fewer than
/// [`FIT_MIN_MATCHES`] matches.
pub(crate) fn fit_translation(
    points: &[Point2<f64>],
    previous: &PointGrid,
    start: Vector2<f64>,
) -> Option<Vector2<f64>> {
    let r = FIT_MATCH_M;
    let mut d = start;
    for _ in 0..FIT_ITERATIONS {
        let (mut sum, mut n) = (Vector2::zeros(), 0usize);
        for p in points {
            let at = p - d;
            let mut nearest: Option<(f64, Point2<f64>)> = None;
            previous.any_in((at.x - r, at.x + r), (at.y - r, at.y + r), |q| {
                let d2 = (at - q).norm_squared();
                if d2 <= r * r && nearest.is_none_or(|(best, _)| d2 < best) {
                    nearest = Some((d2, *q));
                }
                false
            });
            if let Some((_, q)) = nearest {
                sum += p - q;
                n += 1;
            }
        }
        if n < FIT_MIN_MATCHES {
            return None;
        }
        let next = sum / n as f64;
        let moved = (next - d).norm();
        d = next;
        if moved < FIT_CONVERGED_M {
            break;
        }
    }
    Some(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The outline of a 0.2 m box's two faces that the robot at the origin sees, corner at
    /// `corner` (+x and +y from it run the box's near faces, toward and across the robot), 1 cm
    /// apart.
    fn l_shape(corner: Point2<f64>) -> Vec<Point2<f64>> {
        let along_x = (0..=20).map(|i| corner + Vector2::new(f64::from(i) * 0.01, 0.0));
        let along_y = (1..=20).map(|i| corner + Vector2::new(0.0, f64::from(i) * 0.01));
        along_x.chain(along_y).collect()
    }

    fn grid(points: &[Point2<f64>]) -> PointGrid {
        let mut g = PointGrid::default();
        g.build(points, 2.0);
        g
    }

    fn settings(extent_m: f64, fit_velocity: bool) -> ObjectSettings {
        ObjectSettings {
            extent_m,
            fit_velocity,
            dt_s: 0.5,
            max_speed_m_s: 0.3,
            object_min_speed_m_s: 0.0,
        }
    }

    #[test]
    fn movers_far_apart_are_two_objects() {
        let movers: Vec<Mover> = [0.0, 0.05, 0.5, 0.55]
            .iter()
            .map(|&x| (Point2::new(x, 0.0), Vector2::zeros()))
            .collect();
        let mut scratch = ObjectScratch::default();
        assert_eq!(group(&movers, &mut scratch), 2);
        assert_eq!(scratch.label, [0, 0, 1, 1]);
    }

    #[test]
    fn the_fit_finds_both_components_of_an_l_shapes_translation() {
        // The box moved 3 cm along x and 4 cm along y; each face alone tells one component.
        let before = l_shape(Point2::new(0.5, 0.1));
        let now = l_shape(Point2::new(0.53, 0.14));
        let d = fit_translation(&now, &grid(&before), Vector2::new(0.0, 0.04)).unwrap();
        assert_relative_eq!(d.x, 0.03, epsilon = 2e-3);
        assert_relative_eq!(d.y, 0.04, epsilon = 2e-3);
        // Nothing near: no fit.
        assert!(fit_translation(&now, &grid(&[]), Vector2::zeros()).is_none());
    }

    #[test]
    fn a_box_sliding_along_its_seen_face_gets_its_whole_outline_and_velocity() {
        // The face along x (across the robot's view) slides along itself at 0.1 m/s: it looks
        // still. Only the face along y, which closes along its normal, has movers, with the
        // full velocity (its normal is x).
        let before = l_shape(Point2::new(0.5, 0.1));
        let now = l_shape(Point2::new(0.55, 0.1));
        let v = Vector2::new(0.1, 0.0);
        let face_y: Vec<Mover> = now.iter().skip(21).map(|p| (*p, v)).collect();
        let wall: Vec<Point2<f64>> = (0..=40)
            .map(|i| Point2::new(1.2, -0.2 + f64::from(i) * 0.01))
            .collect();
        let candidates: Vec<Point2<f64>> = now.iter().chain(&wall).copied().collect();
        let previous: Vec<Point2<f64>> = before.iter().chain(&wall).copied().collect();
        let mut movers = face_y.clone();
        let mut scratch = ObjectScratch::default();
        objectify(
            &mut movers,
            &candidates,
            &grid(&previous),
            &settings(0.25, true),
            &mut scratch,
        );
        // Both faces, and not the wall 0.45 m beyond the extent.
        assert_eq!(movers.len(), now.len());
        for (p, w) in &movers {
            assert!(now.iter().any(|q| (p - q).norm() < 1e-12));
            assert_relative_eq!(w.x, 0.1, epsilon = 4e-3);
            assert_relative_eq!(w.y, 0.0, epsilon = 4e-3);
        }
        // Neither setting: the movers as they were.
        let mut unchanged = face_y.clone();
        objectify(
            &mut unchanged,
            &candidates,
            &grid(&previous),
            &settings(0.0, false),
            &mut scratch,
        );
        assert_eq!(unchanged, face_y);
    }

    #[test]
    fn an_object_fitted_slower_than_the_object_minimum_is_no_mover() {
        // A still L-shape whose points look moved (the LiDAR resampled them): the whole
        // outline fits to where it was, so with an object minimum it is dropped; a real mover
        // at 0.1 m/s is kept.
        let still = l_shape(Point2::new(0.5, 0.1));
        let false_movers: Vec<Mover> = still
            .iter()
            .take(10)
            .map(|p| (*p, Vector2::new(0.05, 0.0)))
            .collect();
        let with_minimum = ObjectSettings {
            object_min_speed_m_s: 0.045,
            ..settings(0.25, true)
        };
        let mut scratch = ObjectScratch::default();
        let mut kept = false_movers.clone();
        objectify(
            &mut kept,
            &still,
            &grid(&still),
            &settings(0.25, true),
            &mut scratch,
        );
        assert_eq!(kept.len(), still.len());
        assert!(kept.iter().all(|(_, v)| v.norm() < 1e-3));
        let mut dropped = false_movers;
        objectify(
            &mut dropped,
            &still,
            &grid(&still),
            &with_minimum,
            &mut scratch,
        );
        assert!(dropped.is_empty(), "{dropped:?}");
        let before = l_shape(Point2::new(0.5, 0.1));
        let now = l_shape(Point2::new(0.55, 0.1));
        let mut moving: Vec<Mover> = now
            .iter()
            .skip(21)
            .map(|p| (*p, Vector2::new(0.1, 0.0)))
            .collect();
        objectify(
            &mut moving,
            &now,
            &grid(&before),
            &with_minimum,
            &mut scratch,
        );
        assert_eq!(moving.len(), now.len());
    }

    #[test]
    fn the_outline_stops_at_the_extent_and_at_gaps() {
        // A mover at the origin, a still row along x from it 1 cm apart up to 0.5 m, and a
        // point past a 6 cm gap from the row's end at 0.1 m.
        let movers = vec![(Point2::new(0.0, 0.0), Vector2::new(-0.1, 0.0))];
        let mut candidates: Vec<Point2<f64>> = (1..=50)
            .map(|i| Point2::new(f64::from(i) * 0.01, 0.0))
            .collect();
        candidates.push(Point2::new(0.0, 0.11));
        let mut grown = movers.clone();
        let mut scratch = ObjectScratch::default();
        objectify(
            &mut grown,
            &candidates,
            &grid(&[]),
            &settings(0.2, false),
            &mut scratch,
        );
        // Out to 0.2 m, each with the mover's velocity.
        assert_eq!(grown.len(), 1 + 20);
        assert!(
            grown
                .iter()
                .all(|(p, v)| p.x <= 0.2 + 1e-9 && p.y == 0.0 && v.x == -0.1)
        );
    }
}
