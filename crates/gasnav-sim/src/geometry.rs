//! Footprint geometry: clearance, contact and obstacle–obstacle distances.
//!
//! Contact uses parry3d (`intersection_test`); parry 0.31 speaks glam (f32) and its types never
//! leave this module. Every parry query is a 2D footprint query posed in 3D: all prisms (robot,
//! obstacles, walls) are extruded over the same height band, so 3D answers equal the floor
//! footprints' answers. Poses are expressed relative to the first shape in f64 before the
//! conversion to f32, so precision does not depend on where in the room the query happens.
//!
//! Distances (clearance) are computed exactly in 2D in f64 (rectangle–rectangle by separating axes
//! and vertex–edge distances, rectangle–disc, disc–disc, polygon–walls by vertices) and
//! cross-checked against parry's `distance` in the tests. parry 0.31's GJK distance was measured
//! to return wrong values near vertex–face alignment (a square rotated 45 deg toward a wall:
//! 2.0 m instead of 1.8586 m for |yaw - pi/4| < 1e-4 rad), see docs/decisions.md.

use nalgebra::Point2;
use parry3d::math::{Pose, Rot3, Vector};
use parry3d::query;
use parry3d::shape::{Cuboid, Cylinder, Shape};

use crate::obstacle::{Obstacle, ObstacleShape, Room};
use crate::pose::Pose2;
use crate::robot::Footprint;

/// Half height of the common extrusion band of every prism in these queries (m).
const BAND_HALF_HEIGHT_M: f32 = 0.5;

/// A parry shape standing for one upright prism.
enum Prism {
    Cuboid(Cuboid),
    Cylinder(Cylinder),
}

impl Prism {
    fn shape(&self) -> &dyn Shape {
        match self {
            Prism::Cuboid(c) => c,
            Prism::Cylinder(c) => c,
        }
    }
}

/// A prism with its 2D centre and yaw in `map` (f64) and its circumscribed radius.
struct Placed {
    prism: Prism,
    center: Point2<f64>,
    yaw_rad: f64,
    radius_m: f64,
}

fn placed_obstacle(o: &Obstacle) -> Placed {
    let prism = match o.shape {
        ObstacleShape::Box { half_x_m, half_y_m } => Prism::Cuboid(Cuboid::new(Vector::new(
            half_x_m as f32,
            half_y_m as f32,
            BAND_HALF_HEIGHT_M,
        ))),
        ObstacleShape::Cylinder { radius_m } => {
            Prism::Cylinder(Cylinder::new(BAND_HALF_HEIGHT_M, radius_m as f32))
        }
    };
    Placed {
        prism,
        center: o.pose.position(),
        yaw_rad: o.pose.yaw_rad,
        radius_m: o.bounding_radius_m(),
    }
}

fn placed_robot(fp: &Footprint, pose: &Pose2) -> Placed {
    let (hx, hy) = fp.half_extents_m();
    Placed {
        prism: Prism::Cuboid(Cuboid::new(Vector::new(
            hx as f32,
            hy as f32,
            BAND_HALF_HEIGHT_M,
        ))),
        center: pose.transform_point(&fp.center_m()),
        yaw_rad: pose.yaw_rad,
        radius_m: hx.hypot(hy),
    }
}

/// Pose of the upright prism `b` relative to `a` (f64 -> f32 after the subtraction).
fn relative_pose(a: &Placed, b: &Placed) -> (Pose, Pose) {
    let d = b.center - a.center;
    let (s, c) = a.yaw_rad.sin_cos();
    let local = Vector::new((c * d.x + s * d.y) as f32, (-s * d.x + c * d.y) as f32, 0.0);
    let rel_yaw = (b.yaw_rad - a.yaw_rad) as f32;
    let up = |p: &Placed, yaw: f32| match p.prism {
        // parry's cylinder axis is y: tip it upright about x before yawing.
        Prism::Cylinder(_) => {
            Rot3::from_rotation_z(yaw) * Rot3::from_rotation_x(std::f32::consts::FRAC_PI_2)
        }
        Prism::Cuboid(_) => Rot3::from_rotation_z(yaw),
    };
    (
        Pose::from_parts(Vector::ZERO, up(a, 0.0)),
        Pose::from_parts(local, up(b, rel_yaw)),
    )
}

/// Distance between two placed prisms' footprints via parry (0 when touching or overlapping).
#[cfg(test)]
fn pair_distance(a: &Placed, b: &Placed) -> f64 {
    let (pa, pb) = relative_pose(a, b);
    match query::distance(&pa, a.prism.shape(), &pb, b.prism.shape()) {
        Ok(d) => f64::from(d.distance),
        // Cuboid/cylinder pairs are always supported; fall back to the bounding circles.
        Err(_) => ((b.center - a.center).norm() - a.radius_m - b.radius_m).max(0.0),
    }
}

/// A 2D convex footprint in `map`: rectangle corners (counter-clockwise) or a disc.
#[derive(Clone, Copy)]
enum Flat {
    Rect([Point2<f64>; 4]),
    Disc(Point2<f64>, f64),
}

fn rect_corners(center: Point2<f64>, yaw_rad: f64, hx: f64, hy: f64) -> [Point2<f64>; 4] {
    let (s, c) = yaw_rad.sin_cos();
    let ax = nalgebra::Vector2::new(c, s);
    let ay = nalgebra::Vector2::new(-s, c);
    [
        center - ax * hx - ay * hy,
        center + ax * hx - ay * hy,
        center + ax * hx + ay * hy,
        center - ax * hx + ay * hy,
    ]
}

fn flat_obstacle(o: &Obstacle) -> Flat {
    match o.shape {
        ObstacleShape::Box { half_x_m, half_y_m } => Flat::Rect(rect_corners(
            o.pose.position(),
            o.pose.yaw_rad,
            half_x_m,
            half_y_m,
        )),
        ObstacleShape::Cylinder { radius_m } => Flat::Disc(o.pose.position(), radius_m),
    }
}

fn flat_robot(fp: &Footprint, pose: &Pose2) -> [Point2<f64>; 4] {
    let cs = fp.corners_m();
    [
        pose.transform_point(&cs[0]),
        pose.transform_point(&cs[1]),
        pose.transform_point(&cs[2]),
        pose.transform_point(&cs[3]),
    ]
}

fn point_segment_distance(p: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}

/// Signed distance from `p` to a counter-clockwise convex polygon (negative inside).
fn point_polygon_signed_distance(p: &Point2<f64>, poly: &[Point2<f64>; 4]) -> f64 {
    let mut d = f64::INFINITY;
    let mut inside = true;
    for i in 0..4 {
        let a = poly[i];
        let b = poly[(i + 1) % 4];
        d = d.min(point_segment_distance(p, &a, &b));
        let e = b - a;
        if e.x * (p.y - a.y) - e.y * (p.x - a.x) < 0.0 {
            inside = false;
        }
    }
    if inside { -d } else { d }
}

/// Whether two convex quadrilaterals overlap (separating-axis test on their edge normals).
fn rects_overlap(a: &[Point2<f64>; 4], b: &[Point2<f64>; 4]) -> bool {
    for poly in [a, b] {
        for i in 0..2 {
            let e = poly[i + 1] - poly[i];
            let n = nalgebra::Vector2::new(-e.y, e.x);
            let (mut amin, mut amax, mut bmin, mut bmax) = (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            );
            for p in a {
                let v = n.dot(&p.coords);
                amin = amin.min(v);
                amax = amax.max(v);
            }
            for p in b {
                let v = n.dot(&p.coords);
                bmin = bmin.min(v);
                bmax = bmax.max(v);
            }
            if amax < bmin || bmax < amin {
                return false;
            }
        }
    }
    true
}

fn rect_rect_distance(a: &[Point2<f64>; 4], b: &[Point2<f64>; 4]) -> f64 {
    if rects_overlap(a, b) {
        return 0.0;
    }
    let mut d = f64::INFINITY;
    for i in 0..4 {
        for p in a {
            d = d.min(point_segment_distance(p, &b[i], &b[(i + 1) % 4]));
        }
        for p in b {
            d = d.min(point_segment_distance(p, &a[i], &a[(i + 1) % 4]));
        }
    }
    d
}

fn flat_distance(a: &Flat, b: &Flat) -> f64 {
    match (a, b) {
        (Flat::Rect(ra), Flat::Rect(rb)) => rect_rect_distance(ra, rb),
        (Flat::Rect(r), Flat::Disc(c, rad)) | (Flat::Disc(c, rad), Flat::Rect(r)) => {
            (point_polygon_signed_distance(c, r) - rad).max(0.0)
        }
        (Flat::Disc(c1, r1), Flat::Disc(c2, r2)) => ((c2 - c1).norm() - r1 - r2).max(0.0),
    }
}

/// Distance from the robot footprint at `pose` to the nearest obstacle or wall (m); 0 on contact.
pub(crate) fn clearance_m(
    fp: &Footprint,
    pose: &Pose2,
    room: &Room,
    obstacles: &[Obstacle],
) -> f64 {
    let corners = flat_robot(fp, pose);
    let center = pose.transform_point(&fp.center_m());
    let (hx, hy) = fp.half_extents_m();
    let radius = hx.hypot(hy);
    // Walls: the room is convex and the footprint a polygon, so the nearest point is a vertex.
    let mut best = corners
        .iter()
        .map(|c| room.wall_distance_m(c))
        .fold(f64::INFINITY, f64::min);
    if best <= 0.0 {
        return 0.0;
    }
    let robot = Flat::Rect(corners);
    for o in obstacles {
        let lower = (o.pose.position() - center).norm() - radius - o.bounding_radius_m();
        if lower >= best {
            continue;
        }
        best = best.min(flat_distance(&robot, &flat_obstacle(o)));
        if best <= 0.0 {
            return 0.0;
        }
    }
    best
}

/// What a footprint in contact touches first ([`first_contact`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Touch {
    /// A footprint corner is on or outside a wall.
    Wall,
    /// The obstacle at this index of the slice checked.
    Obstacle(usize),
}

/// Whether the robot footprint at `pose` touches or overlaps an obstacle or leaves the room.
pub(crate) fn in_contact(
    fp: &Footprint,
    pose: &Pose2,
    room: &Room,
    obstacles: &[Obstacle],
) -> bool {
    first_contact(fp, pose, room, obstacles).is_some()
}

/// What the robot footprint at `pose` touches: the walls first, then the first obstacle in
/// slice order; `None` when it touches nothing.
pub(crate) fn first_contact(
    fp: &Footprint,
    pose: &Pose2,
    room: &Room,
    obstacles: &[Obstacle],
) -> Option<Touch> {
    // Walls: exact from the footprint corners (the room is convex, the footprint a rectangle).
    let corners_inside = fp
        .corners_m()
        .iter()
        .all(|c| room.wall_distance_m(&pose.transform_point(c)) > 0.0);
    if !corners_inside {
        return Some(Touch::Wall);
    }
    let robot = placed_robot(fp, pose);
    obstacles
        .iter()
        .position(|o| robot_touches(&robot, o))
        .map(Touch::Obstacle)
}

/// Whether the robot footprint at `pose` touches or overlaps obstacle `o` (walls ignored).
pub(crate) fn robot_touches_obstacle(fp: &Footprint, pose: &Pose2, o: &Obstacle) -> bool {
    // Early out before placing the robot (a sin/cos and a hypot): the footprint lies within
    // |offset|_1 + hx + hy of the robot origin.
    let (hx, hy) = fp.half_extents_m();
    let offset = fp.center_m();
    if surely_apart(
        &pose.position(),
        &o.pose.position(),
        offset.x.abs() + offset.y.abs() + hx + hy,
        bounding_radius_upper_m(o),
    ) {
        return false;
    }
    robot_touches(&placed_robot(fp, pose), o)
}

/// An upper bound of [`Obstacle::bounding_radius_m`] without the `hypot` call (m).
fn bounding_radius_upper_m(o: &Obstacle) -> f64 {
    match o.shape {
        ObstacleShape::Box { half_x_m, half_y_m } => half_x_m + half_y_m,
        ObstacleShape::Cylinder { radius_m } => radius_m,
    }
}

/// `true` when circles of radii at most `ra_upper`, `rb_upper` around `a` and `b` are
/// certainly apart: one coordinate gap alone exceeds the sum (with a relative margin far above
/// the rounding of the exact test). Then the exact bounding-circle gap
/// `|b - a| - r_a - r_b` is positive, so this early out answers exactly as that test would,
/// without its square root and `hypot` calls.
fn surely_apart(a: &Point2<f64>, b: &Point2<f64>, ra_upper: f64, rb_upper: f64) -> bool {
    let reach = (ra_upper + rb_upper) * (1.0 + 1e-9) + 1e-12;
    (b.x - a.x).abs() > reach || (b.y - a.y).abs() > reach
}

fn robot_touches(robot: &Placed, o: &Obstacle) -> bool {
    if surely_apart(
        &robot.center,
        &o.pose.position(),
        robot.radius_m,
        bounding_radius_upper_m(o),
    ) {
        return false;
    }
    let gap = (o.pose.position() - robot.center).norm() - robot.radius_m - o.bounding_radius_m();
    if gap > 0.0 {
        return false;
    }
    let b = placed_obstacle(o);
    let (pa, pb) = relative_pose(robot, &b);
    match query::intersection_test(&pa, robot.prism.shape(), &pb, b.prism.shape()) {
        Ok(r) => r.intersecting,
        Err(_) => true,
    }
}

/// Footprint distance between two obstacles (m); 0 when touching or overlapping.
pub(crate) fn obstacle_distance_m(a: &Obstacle, b: &Obstacle) -> f64 {
    let lower = (b.pose.position() - a.pose.position()).norm()
        - a.bounding_radius_m()
        - b.bounding_radius_m();
    if lower > 1.0 {
        return lower; // far apart: callers only compare against small gaps
    }
    flat_distance(&flat_obstacle(a), &flat_obstacle(b))
}

/// Whether two obstacle footprints touch or overlap.
pub(crate) fn obstacles_overlap(a: &Obstacle, b: &Obstacle) -> bool {
    if surely_apart(
        &a.pose.position(),
        &b.pose.position(),
        bounding_radius_upper_m(a),
        bounding_radius_upper_m(b),
    ) {
        return false;
    }
    let lower = (b.pose.position() - a.pose.position()).norm()
        - a.bounding_radius_m()
        - b.bounding_radius_m();
    lower <= 0.0 && flat_distance(&flat_obstacle(a), &flat_obstacle(b)) <= 0.0
}

/// Distance from an obstacle's footprint to the nearest wall; negative when it pokes out (m).
pub(crate) fn obstacle_wall_distance_m(o: &Obstacle, room: &Room) -> f64 {
    let (gx, gy) = obstacle_wall_gaps(o, room);
    gx.min(gy)
}

/// Gaps (m) between an obstacle's footprint and the nearer x wall and nearer y wall; negative
/// when it pokes through.
pub(crate) fn obstacle_wall_gaps(o: &Obstacle, room: &Room) -> (f64, f64) {
    let (hx, hy) = (0.5 * room.size_x_m, 0.5 * room.size_y_m);
    let p = o.pose.position();
    let (ex, ey) = match o.shape {
        ObstacleShape::Cylinder { radius_m } => (radius_m, radius_m),
        ObstacleShape::Box { half_x_m, half_y_m } => {
            let (s, c) = o.pose.yaw_rad.sin_cos();
            (
                c.abs() * half_x_m + s.abs() * half_y_m,
                s.abs() * half_x_m + c.abs() * half_y_m,
            )
        }
    };
    (hx - p.x.abs() - ex, hy - p.y.abs() - ey)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obstacle::ObstacleKind;
    use approx::assert_relative_eq;

    fn square_fp() -> Footprint {
        Footprint {
            min_x_m: -0.1,
            max_x_m: 0.1,
            min_y_m: -0.1,
            max_y_m: 0.1,
            height_m: 0.2,
        }
    }

    #[test]
    fn clearance_to_wall_and_box_hand_computed() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let fp = square_fp();
        // Robot at the centre, nothing inside: 2 m to each wall minus half width 0.1.
        assert_relative_eq!(
            clearance_m(&fp, &Pose2::new(0.0, 0.0, 0.0), &room, &[]),
            1.9,
            epsilon = 1e-12
        );
        // Rotated 45 deg: the corner reaches 0.1*sqrt(2) toward the walls.
        let c = clearance_m(
            &fp,
            &Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_4),
            &room,
            &[],
        );
        assert_relative_eq!(c, 2.0 - 0.1 * 2f64.sqrt(), epsilon = 1e-12);
        // A box 0.5 m ahead: faces 1.0 - 0.1 - 0.1 = 0.8 apart... box centre at x = 1.0, half 0.1.
        let b = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(1.0, 0.0, 0.0),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        assert_relative_eq!(
            clearance_m(
                &fp,
                &Pose2::new(0.0, 0.0, 0.0),
                &room,
                std::slice::from_ref(&b)
            ),
            0.8,
            epsilon = 1e-12
        );
        // A drum diagonally: distance from corner (0.1, 0.1) to centre (1, 1) minus radius 0.2.
        let d =
            Obstacle::new_cylinder(ObstacleKind::OilDrum, Point2::new(1.0, 1.0), 0.2, 0.9).unwrap();
        let expect = (0.9f64 * 0.9 * 2.0).sqrt() - 0.2;
        assert_relative_eq!(
            clearance_m(&fp, &Pose2::new(0.0, 0.0, 0.0), &room, &[d]),
            expect,
            epsilon = 1e-12
        );
        // Far from the origin the precision holds (relative poses).
        let room8 = Room::new(8.0, 8.0, 2.5).unwrap();
        let b2 = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(3.5, 3.0, 0.0),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        let c2 = clearance_m(&fp, &Pose2::new(3.0, 3.0, 0.0), &room8, &[b2]);
        assert_relative_eq!(c2, 0.3, epsilon = 1e-12);
    }

    #[test]
    fn contact_hand_computed() {
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let fp = square_fp();
        let b = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(0.25, 0.0, 0.0),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        // Gap of 0.05 m: no contact; after moving 0.06 m: contact.
        assert!(!in_contact(
            &fp,
            &Pose2::new(0.0, 0.0, 0.0),
            &room,
            std::slice::from_ref(&b)
        ));
        assert!(in_contact(
            &fp,
            &Pose2::new(0.06, 0.0, 0.0),
            &room,
            std::slice::from_ref(&b)
        ));
        // Rotating 45 deg puts the corner at 0.1414 < 0.15: still free.
        assert!(!in_contact(
            &fp,
            &Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_4),
            &room,
            std::slice::from_ref(&b)
        ));
        // Wall: corner beyond x = 2.
        assert!(in_contact(&fp, &Pose2::new(1.95, 0.0, 0.0), &room, &[]));
        assert!(!in_contact(&fp, &Pose2::new(1.85, 0.0, 0.0), &room, &[]));
    }

    #[test]
    fn obstacle_pair_distance() {
        let a = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(0.0, 0.0, 0.0),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        let b =
            Obstacle::new_cylinder(ObstacleKind::OilDrum, Point2::new(0.5, 0.0), 0.1, 0.9).unwrap();
        assert_relative_eq!(obstacle_distance_m(&a, &b), 0.3, epsilon = 1e-12);
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let c = Obstacle::new_box(
            ObstacleKind::WoodenBox,
            Pose2::new(1.8, 0.0, std::f64::consts::FRAC_PI_4),
            0.2,
            0.2,
            0.3,
        )
        .unwrap();
        assert_relative_eq!(
            obstacle_wall_distance_m(&c, &room),
            0.2 - 0.1 * 2f64.sqrt(),
            epsilon = 1e-12
        );
    }

    /// Dense samples of a footprint boundary (m).
    fn boundary(flat: &Flat, n: usize) -> Vec<Point2<f64>> {
        match flat {
            Flat::Rect(r) => (0..4)
                .flat_map(|i| {
                    (0..n).map(move |k| r[i] + (r[(i + 1) % 4] - r[i]) * (k as f64 / n as f64))
                })
                .collect(),
            Flat::Disc(c, rad) => (0..4 * n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / (4 * n) as f64;
                    c + nalgebra::Vector2::new(a.cos(), a.sin()) * *rad
                })
                .collect(),
        }
    }

    #[test]
    fn exact_distances_match_boundary_sampling_and_parry_contact() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let fp = Footprint {
            min_x_m: -0.102,
            max_x_m: 0.038,
            min_y_m: -0.089,
            max_y_m: 0.089,
            height_m: 0.2,
        };
        let room = Room::new(10.0, 10.0, 2.5).unwrap();
        let mut parry_max_err = 0.0f64;
        for _ in 0..120 {
            let pose = Pose2::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-3.1..3.1),
            );
            let o = if rng.random_bool(0.5) {
                Obstacle::new_box(
                    ObstacleKind::WoodenBox,
                    Pose2::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-3.1..3.1),
                    ),
                    rng.random_range(0.05..0.5),
                    rng.random_range(0.05..0.5),
                    0.3,
                )
                .unwrap()
            } else {
                Obstacle::new_cylinder(
                    ObstacleKind::OilDrum,
                    Point2::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)),
                    rng.random_range(0.05..0.3),
                    0.8,
                )
                .unwrap()
            };
            let a = Flat::Rect(flat_robot(&fp, &pose));
            let b = flat_obstacle(&o);
            let exact = flat_distance(&a, &b);
            // Independent reference: brute force over boundary samples spaced <= 2.5 mm. It can only
            // overestimate the true distance, by at most half a spacing per shape.
            let (pa, pb) = (boundary(&a, 100), boundary(&b, 200));
            let brute = pa
                .iter()
                .flat_map(|p| pb.iter().map(move |q| (p - q).norm()))
                .fold(f64::INFINITY, f64::min);
            if exact > 0.0 {
                assert!(
                    exact <= brute + 1e-12 && exact >= brute - 3e-3,
                    "exact {exact} brute {brute}"
                );
            }
            let contact = in_contact(&fp, &pose, &room, std::slice::from_ref(&o));
            if exact > 1e-4 {
                assert!(!contact, "contact reported at distance {exact}");
            } else if exact == 0.0 {
                assert!(contact, "no contact reported for overlapping footprints");
            }
            parry_max_err = parry_max_err.max(
                (pair_distance(&placed_robot(&fp, &pose), &placed_obstacle(&o)) - exact).abs(),
            );
        }
        // Recorded in docs/decisions.md: parry 0.31's distance() disagrees with the exact value.
        eprintln!("parry distance max abs error over the sample: {parry_max_err} m");
    }

    #[test]
    fn early_outs_answer_like_the_exact_tests() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(13);
        let fp = Footprint {
            min_x_m: -0.102,
            max_x_m: 0.038,
            min_y_m: -0.089,
            max_y_m: 0.089,
            height_m: 0.2,
        };
        let draw = |rng: &mut rand_chacha::ChaCha8Rng| {
            let p = Point2::new(rng.random_range(-0.6..0.6), rng.random_range(-0.6..0.6));
            if rng.random_bool(0.5) {
                Obstacle::new_box(
                    ObstacleKind::WoodenBox,
                    Pose2::new(p.x, p.y, rng.random_range(-3.1..3.1)),
                    rng.random_range(0.02..0.5),
                    rng.random_range(0.02..0.5),
                    0.3,
                )
                .unwrap()
            } else {
                Obstacle::new_cylinder(ObstacleKind::OilDrum, p, rng.random_range(0.02..0.3), 0.8)
                    .unwrap()
            }
        };
        let (mut touching, mut apart) = (0, 0);
        for _ in 0..4000 {
            let (a, b) = (draw(&mut rng), draw(&mut rng));
            // The tests before the early outs.
            let lower = (b.pose.position() - a.pose.position()).norm()
                - a.bounding_radius_m()
                - b.bounding_radius_m();
            let overlap =
                lower <= 0.0 && flat_distance(&flat_obstacle(&a), &flat_obstacle(&b)) <= 0.0;
            assert_eq!(obstacles_overlap(&a, &b), overlap);
            let pose = Pose2::new(
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.6..0.6),
                rng.random_range(-3.1..3.1),
            );
            let robot = placed_robot(&fp, &pose);
            let gap =
                (a.pose.position() - robot.center).norm() - robot.radius_m - a.bounding_radius_m();
            let touches = gap <= 0.0 && {
                let placed = placed_obstacle(&a);
                let (pa, pb) = relative_pose(&robot, &placed);
                query::intersection_test(&pa, robot.prism.shape(), &pb, placed.prism.shape())
                    .map_or(true, |r| r.intersecting)
            };
            assert_eq!(robot_touches_obstacle(&fp, &pose, &a), touches);
            if touches { touching += 1 } else { apart += 1 }
        }
        assert!(
            touching > 300 && apart > 300,
            "touching {touching} apart {apart}"
        );
    }

    #[test]
    fn degenerate_alignment_is_exact() {
        // parry 0.31 returns 2.0 here; the exact value is 2 - 0.1 sqrt(2).
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let c = clearance_m(
            &square_fp(),
            &Pose2::new(0.0, 0.0, std::f64::consts::FRAC_PI_4),
            &room,
            &[],
        );
        assert_relative_eq!(c, 2.0 - 0.1 * 2f64.sqrt(), epsilon = 1e-12);
    }
}
