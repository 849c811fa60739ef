//! What the safety shield remembers below the LiDAR's lowest beam, written into the range
//! image E for the policy to read ([`ImageConfig::low_memory_s`](crate::ImageConfig::low_memory_s);
//! not in the paper).
//!
//! A box lower than the LiDAR drops below its lowest beam as the robot nears it (for the
//! Burger's VLP-16 at 0.18 m and a 0.1 m box, within about 0.3 m): it vanishes from the scan,
//! and so from E, just when it matters. The shield's blind-spot memory (`scan_memory.rs`)
//! keeps such points while they stay hidden; [`LowPointMemory`] runs the same memory in the
//! environment and marks each remembered point in the lowest row of E, at its azimuth, with its
//! range from the LiDAR.

use crate::error::Result;
use crate::info::StepInfo;
use crate::scan_memory::{LidarView, SHIELD_LOOKAHEAD_S, ScanMemory, ShieldConfig};
use crate::shield::band_point;
use gasnav_encode::RangeImageEncoder;
use gasnav_sim::LidarConfig;
use nalgebra::{Isometry3, Point2, Point3};

/// The blind-spot memory behind [`ImageConfig::low_memory_s`](crate::ImageConfig::low_memory_s).
#[derive(Debug, Clone)]
pub(crate) struct LowPointMemory {
    /// The shield's memory with motion prediction (so that a mover's low part is not
    /// remembered where the mover was) and no evasion.
    config: ShieldConfig,
    /// The obstacle height band of the swept-footprint check, m.
    band: (f64, f64),
    memory: ScanMemory,
    /// Scratch: band points within reach (`base_footprint` frame), then what the memory adds.
    points: Vec<Point2<f64>>,
    heights: Vec<f64>,
}

impl LowPointMemory {
    /// A memory that keeps hidden points for `memory_s` of moving time, over the height band
    /// `band` (m).
    pub(crate) fn new(memory_s: f64, band: (f64, f64)) -> Self {
        Self {
            config: ShieldConfig {
                lookahead_s: SHIELD_LOOKAHEAD_S,
                blind_memory_s: memory_s,
                ..ShieldConfig::STILL_SCAN
            },
            band,
            memory: ScanMemory::default(),
            points: Vec::new(),
            heights: Vec::new(),
        }
    }

    /// Forgets every earlier scan (a new episode).
    pub(crate) fn forget(&mut self) {
        self.memory.forget();
    }

    /// Farthest from `base_footprint` a band point can hide below the lowest beam, m (the
    /// floor where that beam meets it), capped by the range image's window.
    fn reach_m(mount: &Isometry3<f64>, lidar: &LidarConfig, encoder: &RangeImageEncoder) -> f64 {
        let t = mount.translation.vector;
        let down = -lidar.min_elevation_rad.tan();
        let max_m = encoder.config().max_range_m;
        let floor_m = if down > 0.0 { t.z / down } else { max_m };
        t.x.hypot(t.y) + floor_m.min(max_m)
    }

    /// Takes the scan of `info`'s step (`velodyne` frame) and marks the points it remembers
    /// below the lowest beam in `image` (E, encoded from that scan). Returns how many it
    /// marked.
    ///
    /// # Errors
    /// The encoder's, for an `image` of the wrong length.
    pub(crate) fn mark(
        &mut self,
        info: &StepInfo,
        scan: &[Point3<f32>],
        mount: &Isometry3<f64>,
        lidar: &LidarConfig,
        encoder: &RangeImageEncoder,
        image: &mut [f32],
    ) -> Result<usize> {
        let t = mount.translation.vector;
        let reach_m = Self::reach_m(mount, lidar, encoder);
        let reach2 = reach_m * reach_m;
        self.points.clear();
        self.heights.clear();
        for (x, y, z) in scan.iter().filter_map(|p| band_point(p, &t, self.band)) {
            if x * x + y * y <= reach2 {
                self.points.push(Point2::new(x, y));
                self.heights.push(z);
            }
        }
        let measured = self.points.len();
        let view = LidarView {
            mount_m: t,
            tan_lowest: lidar.min_elevation_rad.tan(),
        };
        self.memory.update(
            &self.config,
            info,
            &view,
            &mut self.points,
            &self.heights,
            reach_m,
        );
        let hidden = measured + self.memory.predicted_len();
        let mut marked = 0;
        for (p, z) in self
            .points
            .get(hidden..)
            .unwrap_or_default()
            .iter()
            .zip(self.memory.hidden_heights())
        {
            let in_lidar = Point3::new((p.x - t.x) as f32, (p.y - t.y) as f32, (z - t.z) as f32);
            marked += usize::from(encoder.mark_lowest_row(&in_lidar, image)?);
        }
        Ok(marked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::step_info;
    use gasnav_encode::RangeImageConfig;
    use gasnav_sim::{Pose2, RobotModel};

    /// The face of a 0.08 m box across the robot's path, `x_m` ahead (`base_footprint`), as the
    /// LiDAR sees it (`velodyne` frame).
    fn low_face(x_m: f64, mount: &Isometry3<f64>) -> Vec<Point3<f32>> {
        let t = mount.translation.vector;
        (-10..=10)
            .map(|i| {
                let y = 0.01 * f64::from(i);
                Point3::new((x_m - t.x) as f32, (y - t.y) as f32, (0.08 - t.z) as f32)
            })
            .collect()
    }

    #[test]
    fn a_low_box_that_drops_below_the_lowest_beam_stays_in_the_lowest_row_of_e() {
        let robot = RobotModel::burger().unwrap();
        let mount = robot.lidar_mount;
        let lidar = LidarConfig::default();
        let encoder = RangeImageEncoder::new(RangeImageConfig {
            columns: 360,
            max_range_m: 3.0,
            normalise: true,
            ..RangeImageConfig::default()
        })
        .unwrap();
        let mut memory = LowPointMemory::new(10.0, (0.05, 0.6));
        let n = encoder.image_len();
        let encoded = |scan: &[Point3<f32>]| {
            let mut image = vec![0.0; n];
            encoder.encode(scan, &mut image).unwrap();
            image
        };
        // E of `scan` taken at step `step` from `pose`, as the environment makes it, and how
        // many remembered points were marked in it.
        let observe =
            |memory: &mut LowPointMemory, step: u32, pose: Pose2, scan: &[Point3<f32>]| {
                let mut image = encoded(scan);
                let marked = memory
                    .mark(
                        &step_info(step, pose),
                        scan,
                        &mount,
                        &lidar,
                        &encoder,
                        &mut image,
                    )
                    .unwrap();
                (marked, image)
            };
        // Seen 0.6 m ahead: the scan has it, nothing is remembered.
        let far = low_face(0.6, &mount);
        let (marked, image) = observe(&mut memory, 1, Pose2::new(0.0, 0.0, 0.0), &far);
        assert_eq!(marked, 0);
        assert_eq!(image, encoded(&far));
        // 0.35 m on, the box is 0.25 m ahead and below the lowest beam: the scan is empty, and
        // E's lowest row ahead holds the box's range.
        let close = Pose2::new(0.35, 0.0, 0.0);
        let (marked, image) = observe(&mut memory, 2, close, &[]);
        assert!(marked > 0);
        let ahead = encoder
            .pixel_of(&Point3::new(1.0, 0.0, 0.0))
            .unwrap()
            .column;
        let t = mount.translation.vector;
        let range = ((0.25 - t.x).powi(2) + (0.08 - t.z).powi(2)).sqrt() / 3.0;
        assert!(
            (f64::from(image[ahead]) - range).abs() < 0.01,
            "{} against {range}",
            image[ahead]
        );
        let empty = encoded(&[]);
        let changed: Vec<usize> = (0..n).filter(|&i| image[i] != empty[i]).collect();
        assert!(
            changed.iter().all(|&i| i < encoder.config().columns),
            "{changed:?}"
        );
        // A new episode forgets it.
        memory.forget();
        let (marked, image) = observe(&mut memory, 0, close, &[]);
        assert_eq!(marked, 0);
        assert_eq!(image, empty);
    }
}
