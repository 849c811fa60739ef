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
//! channels x (columns + sum of obstacle spans). Per obstacle the direction-independent part of
//! the 2D intersection is computed once per scan, the span is walked with an incremental wrap,
//! and (channels ordered by elevation) the channel loop stops at the first beam that climbs
//! above the obstacle, since every higher one does too; it starts at the first channel that is
//! still above the floor where the obstacle's circumscribed circle begins (lower beams reach the
//! floor first in every column of the span). Exact for convex upright prisms (a test
//! keeps the straightforward per-channel version and checks the two agree bit for bit);
//! allocation-free once its scratch has grown to the scan's column count.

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
        // Channels ordered by elevation make z(s_in) non-decreasing in the channel (rounding is
        // monotone), so once a beam passes over an obstacle climbing, every later one does too.
        let ascending = scan.elevation.windows(2).all(|w| w[0].2 <= w[1].2);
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
            let rays = o.rays_from(o.pose.yaw_rad.sin_cos(), &origin);
            // Channels that reach the floor before the obstacle in every column: with
            // s_in >= s_lb (the circumscribed circle, minus a rounding margin) and e < 0,
            // z(s_in) <= z(s_lb) < 0 (monotone rounding), so such a beam neither hits the side
            // nor (being below the floor, z < 0 <= h) the top: the loop would skip it.
            let s_lb = ((d - radius) * (1.0 - 1e-9) - 1e-12).max(0.0);
            let first_channel = scan
                .elevation
                .iter()
                .take_while(|&&(_, _, te)| te < 0.0 && z0 + s_lb * te < 0.0)
                .count();
            let channels = scan.elevation.get(first_channel..).unwrap_or(&[]);
            // Walk the span with an incremental wrap (no integer division per column).
            let mut j = j_lo.rem_euclid(m as i64) as usize;
            for _ in 0..count {
                let column = j;
                j = if j + 1 == m { 0 } else { j + 1 };
                let Some(dir) = self.dirs.get(column) else {
                    continue;
                };
                let Some((t_in, t_out)) = rays.interval(dir) else {
                    continue;
                };
                let s_in = t_in.max(0.0);
                for (k, &(_, ce, te)) in (first_channel..).zip(channels) {
                    let z_in = z0 + s_in * te;
                    let s_hit = if (0.0..=h).contains(&z_in) {
                        s_in
                    } else if z_in > h && te < 0.0 {
                        let s_top = (h - z0) / te;
                        if s_top <= t_out { s_top } else { continue }
                    } else if z_in > h && ascending {
                        break; // climbing above the top: so are all higher channels
                    } else {
                        continue;
                    };
                    if let Some(r) = scan.ranges_m.get_mut(k * m + column) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pose::Pose2;
    use crate::robot::RobotModel;
    use crate::scene::{Scene, SceneConfig};

    /// The caster before its performance pass (obstacle by obstacle, every channel per column):
    /// the optimised one must reproduce it bit for bit.
    fn reference_cast(
        room: &Room,
        obstacles: &[Obstacle],
        map_from_velodyne: &Isometry3<f64>,
        scan: &mut LidarScan,
    ) {
        let yaw = upright_yaw(map_from_velodyne).unwrap();
        let t = map_from_velodyne.translation.vector;
        let origin = Point2::new(t.x, t.y);
        let z0 = t.z;
        let m = scan.azimuth.len();
        let (sy, cy) = yaw.sin_cos();
        let dirs: Vec<Vector2<f64>> = scan
            .azimuth
            .iter()
            .map(|&(sa, ca)| Vector2::new(cy * ca - sy * sa, sy * ca + cy * sa))
            .collect();
        let walls: Vec<f64> = dirs
            .iter()
            .map(|dir| room.exit_distance_m(&origin, dir).max(0.0))
            .collect();
        for (row, &(_, ce, te)) in scan.ranges_m.chunks_exact_mut(m).zip(scan.elevation.iter()) {
            let s_cap = if te < 0.0 {
                z0 / -te
            } else if te > 0.0 {
                (room.height_m - z0) / te
            } else {
                f64::INFINITY
            }
            .max(0.0);
            for (r, &s_wall) in row.iter_mut().zip(&walls) {
                *r = (s_wall.min(s_cap) * (1.0 / ce)) as f32;
            }
        }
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
                let lo = u_lo.floor() as i64;
                let hi = u_hi.ceil() as i64;
                (lo, ((hi - lo + 1).max(0) as usize).min(m))
            };
            let h = o.height_m;
            let yaw_sc = o.pose.yaw_rad.sin_cos();
            for step in 0..count {
                let j = (j_lo + step as i64).rem_euclid(m as i64) as usize;
                let Some((t_in, t_out)) = o.ray_interval_with(yaw_sc, &origin, &dirs[j]) else {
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
                    let r = &mut scan.ranges_m[k * m + j];
                    let range = (s_hit / ce) as f32;
                    if range < *r {
                        *r = range;
                    }
                }
            }
        }
    }

    #[test]
    fn optimised_caster_reproduces_the_reference_bit_for_bit() {
        let robot = RobotModel::burger().unwrap();
        let configs = [
            SceneConfig::random(4.0, 30),
            SceneConfig::random(8.0, 120),
            SceneConfig::complex(),
            SceneConfig::mixed(),
            SceneConfig::dynamic(),
        ];
        let mut fast = FastCaster::new();
        let mut checked = 0;
        for (c, config) in configs.iter().enumerate() {
            for seed in 0..4 {
                let scene = Scene::generate(config, seed).unwrap();
                // The start pose and a few others, some inside the bounding circles of obstacles.
                let mut poses = vec![scene.start];
                for o in scene.obstacles.iter().take(3) {
                    let p = o.pose.position();
                    poses.push(Pose2::new(p.x + 0.12, p.y - 0.05, 0.3 * seed as f64 - 1.0));
                }
                for (p, pose) in poses.iter().enumerate() {
                    for columns in [1800, 7] {
                        let config = crate::lidar::LidarConfig {
                            columns,
                            ..Default::default()
                        };
                        let mut a = LidarScan::new(&config).unwrap();
                        let mut b = LidarScan::new(&config).unwrap();
                        let tf = pose.to_isometry3() * robot.lidar_mount;
                        fast.cast(&scene.room, &scene.obstacles, &tf, &mut a)
                            .unwrap();
                        reference_cast(&scene.room, &scene.obstacles, &tf, &mut b);
                        let bits = |s: &LidarScan| -> Vec<u32> {
                            s.ranges_m().iter().map(|r| r.to_bits()).collect()
                        };
                        assert_eq!(bits(&a), bits(&b), "scene {c} seed {seed} pose {p}");
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 5 * 4 * 4 * 2);
    }
}
