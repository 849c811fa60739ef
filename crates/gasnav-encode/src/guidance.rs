//! Guidance image K from the robot pose and the local goal (Eq. 6–8,
//! Algorithm 1 lines 5–9).
//!
//! The goal is expressed in the robot frame (E is in the robot's `velodyne`
//! frame, whose axes are those of `base_link`), giving the distance
//! `d_r = ||goal - robot||` (Eq. 6, in the plane: goals are 2D) and the
//! bearing `d_s = atan2(y, x)` relative to the heading (Eq. 7), in (-pi, pi].
//! Its column is `h_c = (d_s - eta_min) / d_eta` (Eq. 8) on the azimuth axis
//! of the range image. K is zero except for a band of `2 * H_d` columns
//! around `h_c` (all rows), wrapped around +-pi when the axis is the whole
//! circle (the paper's `max(0, .)`/`min(., M)` clip loses half the band
//! behind the robot). The band's value is `min(d_r / D, 1)` with the
//! normalisation distance `D = normalisation_distance_m` (default 12 m,
//! more than the 11.3 m diagonal of the paper's largest 8 x 8 m room, so
//! values stay below 1 in every paper scene). A goal nearer than
//! `reached_distance_m` (default L_g = 0.2 m) is reached: K is all zero,
//! which also covers a goal exactly at the robot, whose bearing is undefined.

use nalgebra::{Isometry2, Point2};
use serde::{Deserialize, Serialize};

use crate::band::{AzimuthAxis, ColumnBand};
use crate::error::{EncodeError, Result, invalid};
use crate::range_image::RangeImageConfig;

/// Tunables of the guidance image K.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GuidanceConfig {
    /// Half width H_d of the band, columns (>= 1); the band is `2 * H_d` columns wide.
    pub half_width_columns: usize,
    /// Distance D mapped to the value 1, metres (> 0); farther goals saturate at 1.
    pub normalisation_distance_m: f64,
    /// Goals nearer than this are reached and leave K blank, metres (>= 0; the paper's L_g).
    pub reached_distance_m: f64,
}

impl Default for GuidanceConfig {
    fn default() -> Self {
        Self {
            half_width_columns: 10,
            normalisation_distance_m: 12.0,
            reached_distance_m: 0.2,
        }
    }
}

impl GuidanceConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if self.half_width_columns == 0 {
            return Err(invalid("half_width_columns", 0, "must be at least 1"));
        }
        if !(self.normalisation_distance_m.is_finite() && self.normalisation_distance_m > 0.0) {
            return Err(invalid(
                "normalisation_distance_m",
                self.normalisation_distance_m,
                "must be finite and > 0",
            ));
        }
        if !(self.reached_distance_m.is_finite() && self.reached_distance_m >= 0.0) {
            return Err(invalid(
                "reached_distance_m",
                self.reached_distance_m,
                "must be finite and >= 0",
            ));
        }
        Ok(())
    }
}

/// What one [`GuidanceEncoder::encode`] call drew.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GuidanceInfo {
    /// Distance d_r from the robot to the goal (Eq. 6), metres.
    pub distance_m: f64,
    /// Bearing d_s of the goal relative to the heading (Eq. 7), radians in (-pi, pi]; 0 for a goal at the robot.
    pub bearing_rad: f64,
    /// Fractional column h_c of the bearing (Eq. 8).
    pub centre_column: f64,
    /// Value written in the band, in [0, 1].
    pub value: f32,
    /// Columns set to `value`; `None` when the goal is reached or outside a partial window.
    pub band: Option<ColumnBand>,
}

/// Draws guidance images K on the axis of a range image; allocates nothing.
#[derive(Debug, Clone)]
pub struct GuidanceEncoder {
    config: GuidanceConfig,
    axis: AzimuthAxis,
}

impl GuidanceEncoder {
    /// Builds an encoder for images shaped and angled like `image`.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] if either config is invalid.
    pub fn new(config: GuidanceConfig, image: &RangeImageConfig) -> Result<Self> {
        config.validate()?;
        image.validate()?;
        Ok(Self {
            config,
            axis: AzimuthAxis::new(image),
        })
    }

    /// The configuration this encoder was built from.
    #[must_use]
    pub fn config(&self) -> &GuidanceConfig {
        &self.config
    }

    /// Values in one image (`rows * columns`).
    #[must_use]
    pub fn image_len(&self) -> usize {
        self.axis.image_len()
    }

    /// Draws K for a goal given in the map frame and the robot pose `map_from_robot`.
    ///
    /// # Errors
    /// [`EncodeError::NonFinite`] for a non-finite pose or goal,
    /// [`EncodeError::BufferLength`] for a wrongly sized `image`.
    pub fn encode(
        &self,
        map_from_robot: &Isometry2<f64>,
        goal_in_map: &Point2<f64>,
        image: &mut [f32],
    ) -> Result<GuidanceInfo> {
        let finite_pose = map_from_robot
            .translation
            .vector
            .iter()
            .all(|v| v.is_finite())
            && map_from_robot.rotation.re.is_finite()
            && map_from_robot.rotation.im.is_finite();
        if !finite_pose {
            return Err(EncodeError::NonFinite { what: "robot pose" });
        }
        if !goal_in_map.coords.iter().all(|v| v.is_finite()) {
            return Err(EncodeError::NonFinite { what: "goal" });
        }
        self.encode_relative(&map_from_robot.inverse_transform_point(goal_in_map), image)
    }

    /// Draws K for a goal already expressed in the robot frame (x forward, y left), metres.
    ///
    /// # Errors
    /// [`EncodeError::NonFinite`] for a non-finite goal,
    /// [`EncodeError::BufferLength`] for a wrongly sized `image`.
    pub fn encode_relative(
        &self,
        goal_in_robot: &Point2<f64>,
        image: &mut [f32],
    ) -> Result<GuidanceInfo> {
        if image.len() != self.image_len() {
            return Err(EncodeError::BufferLength {
                what: "guidance image",
                expected: self.image_len(),
                actual: image.len(),
            });
        }
        if !goal_in_robot.coords.iter().all(|v| v.is_finite()) {
            return Err(EncodeError::NonFinite { what: "goal" });
        }
        image.fill(0.0);
        let distance_m = goal_in_robot.coords.norm();
        let bearing_rad = crate::angle::wrap_angle_rad(goal_in_robot.y.atan2(goal_in_robot.x));
        let centre_column = self.axis.centre_column(bearing_rad);
        let value = (distance_m / self.config.normalisation_distance_m).min(1.0) as f32;
        if distance_m < self.config.reached_distance_m || distance_m == 0.0 {
            return Ok(GuidanceInfo {
                distance_m,
                bearing_rad,
                centre_column,
                value: 0.0,
                band: None,
            });
        }
        let band = self
            .axis
            .band(centre_column, self.config.half_width_columns);
        if let Some(band) = &band {
            self.axis.paint_max(image, band, value);
        }
        Ok(GuidanceInfo {
            distance_m,
            bearing_rad,
            centre_column,
            value,
            band,
        })
    }
}
