//! General LiDAR caster on parry3d: every beam is a parry ray against every shape.
//!
//! Cylinders are meshed with 128 facets (see `RayShape::Mesh` for why).
//!
//! Handles any parry shape: the room (floor, ceiling and wall slabs), upright boxes and cylinders,
//! and user triangle meshes added with [`ParryCaster::add_mesh`]. Shapes are placed relative to the
//! sensor in f64 before the f32 conversion. A bounding-sphere test skips shapes a beam cannot hit
//! before the nearest hit found so far. This is the reference the fast caster is tested against,
//! and the caster to use for non-prismatic geometry; it is slower by design.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d::math::{Pose, Rot3, Vector};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::{Cuboid, Cylinder, TriMesh};

use crate::error::{Result, SimError};
use crate::lidar::{LidarCaster, LidarScan};
use crate::obstacle::{Obstacle, ObstacleShape, Room};

/// Slab thickness of the walls, floor and ceiling (m).
const SLAB_M: f64 = 0.5;

enum RayShape {
    Cuboid(Cuboid),
    /// Cylinders are cast as fine triangle meshes: parry 0.31's support-map (GJK) ray cast on
    /// `Cylinder` was measured to miss beams that hit the drum by up to a metre of range.
    Mesh(Box<TriMesh>),
}

/// Facets around a drum's mesh: radial error r (1 - cos(pi / n)) = 0.06 mm at r = 0.2 m.
const CYLINDER_FACETS: u32 = 128;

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
                    let (verts, tris) = Cylinder::new(0.5 * o.height_m as f32, radius_m as f32)
                        .to_trimesh(CYLINDER_FACETS);
                    let Ok(mesh) = TriMesh::new(verts, tris) else {
                        continue;
                    };
                    self.items.push(Item {
                        shape: RayShape::Mesh(Box::new(mesh)),
                        // parry's cylinder axis is y: tip it upright.
                        pose: Pose::from_parts(
                            center,
                            Rot3::from_rotation_x(std::f32::consts::FRAC_PI_2),
                        ),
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
                    let toi = match &it.shape {
                        RayShape::Cuboid(c) => c.cast_ray(&it.pose, &ray, best, true),
                        RayShape::Mesh(m) => m.cast_ray(&it.pose, &ray, best, true),
                    };
                    if let Some(toi) = toi {
                        best = best.min(toi);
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
