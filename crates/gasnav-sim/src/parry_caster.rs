//! General LiDAR caster on parry3d: every beam is cast against every shape.
//!
//! The room (floor, ceiling and wall slabs) and upright boxes are parry cuboids, user triangle
//! meshes added with [`ParryCaster::add_mesh`] are parry meshes, and upright cylinders (oil drums)
//! use an exact 3D ray-cylinder intersection in f64 (see `RayShape::Drum` for why). Shapes are
//! placed relative to the sensor in f64 before the f32 conversion. A bounding-sphere test skips
//! shapes a beam cannot hit before the nearest hit found so far. This is the reference the fast
//! caster is tested against, and the caster to use for non-prismatic geometry; it is slower by
//! design.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::math::{Pose, Rot3, Vector};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::{Cuboid, TriMesh};

use crate::error::{Result, SimError};
use crate::lidar::{LidarCaster, LidarScan};
use crate::obstacle::{Obstacle, ObstacleShape, Room};

/// Slab thickness of the walls, floor and ceiling (m).
const SLAB_M: f64 = 0.5;

enum RayShape {
    Cuboid(Cuboid),
    /// An upright cylinder, cast exactly in f64. parry 0.31 has no watertight option for it:
    /// its support-map (GJK) ray cast on `Cylinder` was measured to miss beams that hit the drum
    /// by up to a metre of range, and a faceted `TriMesh` leaks: parry's f32 ray-triangle test
    /// is not watertight, so a beam crossing the shared diagonal of two side triangles can miss
    /// both and return the drum's far side (12 cm too long in the caster proptest's regression
    /// case `(2, 3667642966375302153, -0.48952444019398583)`).
    Drum(Drum),
}

/// An upright cylinder relative to the sensor: axis at `(x, y)`, from `z_lo` to `z_hi` (m).
struct Drum {
    x: f64,
    y: f64,
    z_lo: f64,
    z_hi: f64,
    radius: f64,
}

impl Drum {
    /// Distance along the unit ray from the sensor (the origin) to the solid drum: 0 when the
    /// sensor is inside, `None` on a miss.
    fn cast(&self, dir: &Vector3<f64>) -> Option<f64> {
        // Slab in z.
        let (mut t0, mut t1) = if dir.z == 0.0 {
            if !(self.z_lo..=self.z_hi).contains(&0.0) {
                return None;
            }
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            let (a, b) = (self.z_lo / dir.z, self.z_hi / dir.z);
            (a.min(b), a.max(b))
        };
        // Infinite cylinder: |o + t d_xy - c|^2 = r^2 with o = 0, i.e. a t^2 - 2 b t + c = 0.
        let a = dir.x * dir.x + dir.y * dir.y;
        let c = self.x * self.x + self.y * self.y - self.radius * self.radius;
        if a == 0.0 {
            if c > 0.0 {
                return None;
            }
        } else {
            let b = self.x * dir.x + self.y * dir.y;
            let disc = b * b - a * c;
            if disc < 0.0 {
                return None;
            }
            let sq = disc.sqrt();
            t0 = t0.max((b - sq) / a);
            t1 = t1.min((b + sq) / a);
        }
        (t1 >= t0 && t1 >= 0.0).then_some(t0.max(0.0))
    }
}

/// A shape placed relative to the sensor, with its bounding sphere.
struct Item {
    shape: RayShape,
    pose: Pose,
    center: Vector,
    radius: f32,
}

/// User mesh in `map`.
struct MeshItem {
    mesh: TriMesh,
    map_from_mesh: Isometry3<f64>,
}

/// General ray caster built on parry3d.
#[derive(Default)]
pub struct ParryCaster {
    items: Vec<Item>,
    meshes: Vec<MeshItem>,
}

impl std::fmt::Debug for ParryCaster {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ParryCaster")
            .field("meshes", &self.meshes.len())
            .finish_non_exhaustive()
    }
}

impl ParryCaster {
    /// A caster with no extra meshes.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a static triangle mesh (vertices in the mesh frame, m) placed at `map_from_mesh`.
    ///
    /// Beams are cast with parry's f32 ray-triangle test, which is not watertight: a beam that
    /// crosses an edge shared by two triangles to within f32 rounding can miss both and return
    /// whatever lies behind.
    ///
    /// # Errors
    /// [`SimError::InvalidMesh`] for out-of-range indices, non-finite vertices or an empty mesh.
    pub fn add_mesh(
        &mut self,
        vertices: &[Point3<f64>],
        indices: &[[u32; 3]],
        map_from_mesh: Isometry3<f64>,
    ) -> Result<()> {
        if vertices
            .iter()
            .any(|v| !(v.x.is_finite() && v.y.is_finite() && v.z.is_finite()))
        {
            return Err(SimError::InvalidMesh("non-finite vertex".into()));
        }
        if indices
            .iter()
            .flatten()
            .any(|&i| i as usize >= vertices.len())
        {
            return Err(SimError::InvalidMesh("triangle index out of range".into()));
        }
        let verts = vertices
            .iter()
            .map(|v| Vector::new(v.x as f32, v.y as f32, v.z as f32))
            .collect();
        let mesh = TriMesh::new(verts, indices.to_vec())
            .map_err(|e| SimError::InvalidMesh(format!("{e:?}")))?;
        self.meshes.push(MeshItem {
            mesh,
            map_from_mesh,
        });
        Ok(())
    }

    fn push_cuboid(&mut self, center_rel: Vector3<f64>, half: Vector3<f64>, yaw_rad: f64) {
        let center = Vector::new(
            center_rel.x as f32,
            center_rel.y as f32,
            center_rel.z as f32,
        );
        self.items.push(Item {
            shape: RayShape::Cuboid(Cuboid::new(Vector::new(
                half.x as f32,
                half.y as f32,
                half.z as f32,
            ))),
            pose: Pose::from_parts(center, Rot3::from_rotation_z(yaw_rad as f32)),
            center,
            radius: half.norm() as f32,
        });
    }

    fn build(&mut self, room: &Room, obstacles: &[Obstacle], sensor: &Vector3<f64>) {
        self.items.clear();
        let (hx, hy, hz) = (0.5 * room.size_x_m, 0.5 * room.size_y_m, room.height_m);
        let t = 0.5 * SLAB_M;
        let rel = |x: f64, y: f64, z: f64| Vector3::new(x, y, z) - sensor;
        // Floor, ceiling, four walls.
        self.push_cuboid(
            rel(0.0, 0.0, -t),
            Vector3::new(hx + SLAB_M, hy + SLAB_M, t),
            0.0,
        );
        self.push_cuboid(
            rel(0.0, 0.0, hz + t),
            Vector3::new(hx + SLAB_M, hy + SLAB_M, t),
            0.0,
        );
        self.push_cuboid(
            rel(hx + t, 0.0, 0.5 * hz),
            Vector3::new(t, hy + SLAB_M, 0.5 * hz + SLAB_M),
            0.0,
        );
        self.push_cuboid(
            rel(-hx - t, 0.0, 0.5 * hz),
            Vector3::new(t, hy + SLAB_M, 0.5 * hz + SLAB_M),
            0.0,
        );
        self.push_cuboid(
            rel(0.0, hy + t, 0.5 * hz),
            Vector3::new(hx + SLAB_M, t, 0.5 * hz + SLAB_M),
            0.0,
        );
        self.push_cuboid(
            rel(0.0, -hy - t, 0.5 * hz),
            Vector3::new(hx + SLAB_M, t, 0.5 * hz + SLAB_M),
            0.0,
        );
        for o in obstacles {
            let c = rel(o.pose.x_m, o.pose.y_m, 0.5 * o.height_m);
            match o.shape {
                ObstacleShape::Box { half_x_m, half_y_m } => {
                    self.push_cuboid(
                        c,
                        Vector3::new(half_x_m, half_y_m, 0.5 * o.height_m),
                        o.pose.yaw_rad,
                    );
                }
                ObstacleShape::Cylinder { radius_m } => {
                    let center = Vector::new(c.x as f32, c.y as f32, c.z as f32);
                    self.items.push(Item {
                        shape: RayShape::Drum(Drum {
                            x: c.x,
                            y: c.y,
                            z_lo: -sensor.z,
                            z_hi: o.height_m - sensor.z,
                            radius: radius_m,
                        }),
                        pose: Pose::from_translation(center),
                        center,
                        radius: radius_m.hypot(0.5 * o.height_m) as f32,
                    });
                }
            }
        }
    }
}

impl LidarCaster for ParryCaster {
    fn cast(
        &mut self,
        room: &Room,
        obstacles: &[Obstacle],
        map_from_velodyne: &Isometry3<f64>,
        scan: &mut LidarScan,
    ) -> Result<()> {
        let sensor = map_from_velodyne.translation.vector;
        if !(sensor.x.is_finite() && sensor.y.is_finite() && sensor.z.is_finite()) {
            return Err(SimError::NonFinite { what: "LiDAR pose" });
        }
        self.build(room, obstacles, &sensor);
        // Meshes relative to the sensor position (rotation kept).
        let mesh_poses: Vec<Pose> = self
            .meshes
            .iter()
            .map(|mi| {
                let tr = mi.map_from_mesh.translation.vector - sensor;
                let q = mi.map_from_mesh.rotation;
                Pose::from_parts(
                    Vector::new(tr.x as f32, tr.y as f32, tr.z as f32),
                    Rot3::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32),
                )
            })
            .collect();
        let rot = map_from_velodyne.rotation;
        let max_range = (scan.config().max_range_m as f32) * 2.0;
        let m = scan.azimuth.len();
        for (k, &(se, ce, _)) in scan.elevation.iter().enumerate() {
            for (j, &(sa, ca)) in scan.azimuth.iter().enumerate() {
                let d = rot * Vector3::new(ce * ca, ce * sa, se);
                let dir = Vector::new(d.x as f32, d.y as f32, d.z as f32);
                let ray = Ray::new(Vector::ZERO, dir);
                // A finite bound: parry's support-map ray cast misbehaves with an infinite one.
                let mut best = max_range;
                for it in &self.items {
                    // Bounding sphere: along-ray distance of the centre and squared miss distance.
                    let along = it.center.dot(dir);
                    let miss2 = it.center.length_squared() - along * along;
                    if miss2 > it.radius * it.radius
                        || along + it.radius < 0.0
                        || along - it.radius > best
                    {
                        continue;
                    }
                    match &it.shape {
                        RayShape::Cuboid(c) => {
                            if let Some(toi) = c.cast_ray(&it.pose, &ray, best, true) {
                                best = best.min(toi);
                            }
                        }
                        RayShape::Drum(drum) => {
                            if let Some(toi) = drum.cast(&d) {
                                best = best.min(toi as f32);
                            }
                        }
                    }
                }
                for (mi, pose) in self.meshes.iter().zip(&mesh_poses) {
                    if let Some(toi) = mi.mesh.cast_ray(pose, &ray, best, true) {
                        best = best.min(toi);
                    }
                }
                if let Some(r) = scan.ranges_m.get_mut(k * m + j) {
                    *r = if best < max_range { best } else { f32::NAN };
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A drum of radius 0.2 m centred 1 m ahead, from 0.2 m below to 0.5 m above the sensor.
    fn drum() -> Drum {
        Drum {
            x: 1.0,
            y: 0.0,
            z_lo: -0.2,
            z_hi: 0.5,
            radius: 0.2,
        }
    }

    #[test]
    fn drum_side_top_inside_and_miss_are_exact() {
        let d = drum();
        // Straight ahead: the side at 1 - 0.2 = 0.8 m.
        assert_relative_eq!(d.cast(&Vector3::x()).unwrap(), 0.8, epsilon = 1e-12);
        // Descending at 45 deg onto the top 0.5 m below of a drum 0.5 m ahead: the side at
        // 0.3 m is passed 0.3 m below the sensor, above the top, then the top at 0.5 sqrt(2) m.
        let above = Drum {
            x: 0.5,
            z_lo: -1.2,
            z_hi: -0.5,
            ..d
        };
        let t = above
            .cast(&Vector3::new(1.0, 0.0, -1.0).normalize())
            .unwrap();
        assert!((t - 0.5 * 2f64.sqrt()).abs() < 1e-12, "{t}");
        // Sensor inside the solid drum.
        let inside = Drum { x: 0.1, ..d };
        assert_eq!(inside.cast(&Vector3::y()), Some(0.0));
        // Passing beside it, and over it.
        assert_eq!(d.cast(&Vector3::new(1.0, 0.3, 0.0).normalize()), None);
        assert_eq!(d.cast(&Vector3::new(1.0, 0.0, 1.0).normalize()), None);
        // Behind the sensor.
        assert_eq!(d.cast(&-Vector3::x()), None);
    }
}
