//! One network frame: the range image E and the guidance image K side by side
//! (Algorithm 1 as a whole), in `[channel][row][column]` order.

use nalgebra::{Isometry2, Point2, Point3};

use crate::error::Result;
use crate::guidance::{GuidanceConfig, GuidanceEncoder, GuidanceInfo};
use crate::organized::OrganizedScanGeometry;
use crate::range_image::{RangeImageConfig, RangeImageEncoder, RangeImageStats};

/// Writes two-channel frames: channel 0 = E, channel 1 = K; owns its frame buffer.
#[derive(Debug, Clone)]
pub struct FrameEncoder {
    range: RangeImageEncoder,
    guidance: GuidanceEncoder,
    frame: Vec<f32>,
}

impl FrameEncoder {
    /// Channels per frame (E and K).
    pub const CHANNELS: usize = 2;

    /// Builds both encoders on the image layout of `range`.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`](crate::EncodeError::InvalidConfig) if either config is invalid.
    pub fn new(range: RangeImageConfig, guidance: GuidanceConfig) -> Result<Self> {
        let guidance = GuidanceEncoder::new(guidance, &range)?;
        let range = RangeImageEncoder::new(range)?;
        let frame = vec![0.0; Self::CHANNELS * range.image_len()];
        Ok(Self {
            range,
            guidance,
            frame,
        })
    }

    /// `(channels, rows, columns)` of a frame, i.e. gasnav-sac's `ObservationSpec` without `history`.
    #[must_use]
    pub fn shape(&self) -> (usize, usize, usize) {
        let c = self.range.config();
        (Self::CHANNELS, c.rows, c.columns)
    }

    /// The range-image encoder (channel 0).
    #[must_use]
    pub fn range_encoder(&self) -> &RangeImageEncoder {
        &self.range
    }

    /// The guidance-image encoder (channel 1).
    #[must_use]
    pub fn guidance_encoder(&self) -> &GuidanceEncoder {
        &self.guidance
    }

    /// Encodes one frame from a velodyne-frame cloud, the robot pose and the
    /// local goal (map frame) and returns it; allocates nothing.
    ///
    /// # Errors
    /// As [`GuidanceEncoder::encode`]; the frame is unspecified on error.
    pub fn encode(
        &mut self,
        points: &[Point3<f32>],
        map_from_robot: &Isometry2<f64>,
        goal_in_map: &Point2<f64>,
    ) -> Result<(&[f32], RangeImageStats, GuidanceInfo)> {
        let (e, k) = self.frame.split_at_mut(self.range.image_len());
        let stats = self.range.encode(points, e)?;
        let info = self.guidance.encode(map_from_robot, goal_in_map, k)?;
        Ok((&self.frame, stats, info))
    }

    /// [`encode`](Self::encode) from an organised scan (`[channel][column]` ranges, NaN = no
    /// return) via [`RangeImageEncoder::encode_organized`]; allocates nothing.
    ///
    /// # Errors
    /// As [`RangeImageEncoder::encode_organized`] and [`GuidanceEncoder::encode`]; the frame is
    /// unspecified on error.
    pub fn encode_organized(
        &mut self,
        ranges_m: &[f32],
        geometry: &OrganizedScanGeometry,
        map_from_robot: &Isometry2<f64>,
        goal_in_map: &Point2<f64>,
    ) -> Result<(&[f32], RangeImageStats, GuidanceInfo)> {
        let (e, k) = self.frame.split_at_mut(self.range.image_len());
        let stats = self.range.encode_organized(ranges_m, geometry, e)?;
        let info = self.guidance.encode(map_from_robot, goal_in_map, k)?;
        Ok((&self.frame, stats, info))
    }

    /// The latest frame written by [`encode`](Self::encode) (zeros before the first call).
    #[must_use]
    pub fn frame(&self) -> &[f32] {
        &self.frame
    }
}
