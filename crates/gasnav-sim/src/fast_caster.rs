//! Exact fast caster for upright prisms in a walled room.
//!
//! Per azimuth column the 2D ray from the sensor is intersected with the room walls (exit distance
//! s_w) and with each obstacle footprint (entry/exit distances [s_in, s_out]); then, per channel
//! with elevation e, the 3D hit is found from the height z(s) = z0 + s tan(e) along the horizontal
//! distance s:
//!
//! * background: the wall at s_w, or the floor (z = 0) / ceiling (z = H) if reached first;
//! * obstacle of height h: its side at s_in if 0 <= z(s_in) <= h, else its top face at
//!   s_top = (h - z0) / tan(e) when the beam descends onto it (z(s_in) > h, e < 0, s_top <= s_out);
//!
//! and the range is r = s / cos(e), the nearest over background and obstacles. Only the columns an
//! obstacle's circumscribed circle subtends are visited, so the cost is about
//! channels x (columns + sum of obstacle spans). Exact for convex upright prisms; allocation-free
//! once its scratch has grown to the scan's column count.

use nalgebra::{Isometry3, Point2, Vector2};

use crate::error::{Result, SimError};
use crate::lidar::{LidarCaster, LidarScan};
use crate::obstacle::{Obstacle, Room};

/// Exact LiDAR caster for upright prisms (boxes, cylinders) plus floor, ceiling and walls.
#[derive(Debug, Clone, Default)]
pub struct FastCaster {
    /// Per-column unit 2D direction in `map`.
    dirs: Vec<Vector2<f64>>,
    /// Per-column horizontal distance to the wall (m).
    walls: Vec<f64>,
}

impl FastCaster {
    /// A new caster (its scratch grows on the first scan).
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }
}

/// Yaw of a pure-yaw rotation, or the tilt error.
fn upright_yaw(map_from_velodyne: &Isometry3<f64>) -> Result<f64> {
    let (roll, pitch, yaw) = map_from_velodyne.rotation.euler_angles();
    if roll.abs() > 1e-9 || pitch.abs() > 1e-9 {
        return Err(SimError::TiltedLidarMount {
            roll_rad: roll,
            pitch_rad: pitch,
        });
    }
    Ok(yaw)
}

impl LidarCaster for FastCaster {
    fn cast(
        &mut self,
        room: &Room,
        obstacles: &[Obstacle],
        map_from_velodyne: &Isometry3<f64>,
        scan: &mut LidarScan,
    ) -> Result<()> {
        let yaw = upright_yaw(map_from_velodyne)?;
        let t = map_from_velodyne.translation.vector;
        let origin = Point2::new(t.x, t.y);
        let z0 = t.z;
        if !(origin.x.is_finite() && origin.y.is_finite() && z0.is_finite()) {
            return Err(SimError::NonFinite { what: "LiDAR pose" });
        }
        let m = scan.azimuth.len();
        let (sy, cy) = yaw.sin_cos();
        self.dirs.clear();
        self.dirs.extend(
            scan.azimuth
                .iter()
                .map(|&(sa, ca)| Vector2::new(cy * ca - sy * sa, sy * ca + cy * sa)),
        );

        // Background: walls (per column), then floor or ceiling (per channel), row by row.
        let h_room = room.height_m;
        self.walls.clear();
        self.walls.extend(
            self.dirs
                .iter()
                .map(|dir| room.exit_distance_m(&origin, dir).max(0.0)),
        );
        for (row, &(_, ce, te)) in scan.ranges_m.chunks_exact_mut(m).zip(scan.elevation.iter()) {
            let s_cap = if te < 0.0 {
                z0 / -te
            } else if te > 0.0 {
                (h_room - z0) / te
            } else {
                f64::INFINITY
            }
            .max(0.0);
            let inv_ce = 1.0 / ce;
            for (r, &s_wall) in row.iter_mut().zip(&self.walls) {
                *r = (s_wall.min(s_cap) * inv_ce) as f32;
            }
        }

        // Obstacles over the columns their circumscribed circles subtend.
        let dtheta = std::f64::consts::TAU / m as f64;
        for o in obstacles {
            let c = o.pose.position() - origin;
            let d = c.norm();
            let radius = o.bounding_radius_m();
            let (j_lo, count) = if d <= radius * (1.0 + 1e-9) + 1e-12 {
                (0i64, m)
            } else {
                let half = (radius / d).asin();
                let rel = c.y.atan2(c.x) - yaw;
                let u_lo = (rel - half + std::f64::consts::PI) / dtheta - 0.5;
                let u_hi = (rel + half + std::f64::consts::PI) / dtheta - 0.5;
                let lo = u_lo.floor() as i64; // one column of margin on each side
                let hi = u_hi.ceil() as i64;
                (lo, ((hi - lo + 1).max(0) as usize).min(m))
            };
            let h = o.height_m;
            let yaw_sc = o.pose.yaw_rad.sin_cos();
            for step in 0..count {
                let j = (j_lo + step as i64).rem_euclid(m as i64) as usize;
                let Some(dir) = self.dirs.get(j) else {
                    continue;
                };
                let Some((t_in, t_out)) = o.ray_interval_with(yaw_sc, &origin, dir) else {
                    continue;
                };
                let s_in = t_in.max(0.0);
                for (k, &(_, ce, te)) in scan.elevation.iter().enumerate() {
                    let z_in = z0 + s_in * te;
                    let s_hit = if (0.0..=h).contains(&z_in) {
                        s_in
                    } else if z_in > h && te < 0.0 {
                        let s_top = (h - z0) / te;
                        if s_top <= t_out { s_top } else { continue }
                    } else {
                        continue;
                    };
                    if let Some(r) = scan.ranges_m.get_mut(k * m + j) {
                        let range = (s_hit / ce) as f32;
                        if range < *r {
                            *r = range;
                        }
                    }
                }
            }
        }
        Ok(())
    }
}
