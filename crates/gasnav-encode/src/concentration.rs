//! Raw-concentration image for the paper's "Raw Data" baseline (Sec. V-C).
//!
//! The baseline feeds the network the gas concentrations sampled on a ring
//! around the robot instead of an expert's local goal. To keep the network
//! input unchanged (two `L x M` channels), each of the N samples is drawn
//! like a goal in K: a band of `2 * half_width_columns` columns (all rows) at
//! the sample's bearing relative to the robot heading, valued
//! `min(c / c_max, 1)`. Where bands overlap the larger value wins; columns
//! no band reaches are 0. The scale `c_max` is either fixed
//! (`fixed_max`, in the field's concentration unit) or, by default, the
//! running maximum of every sample seen since the last
//! [`ConcentrationImageEncoder::reset`] (call it at episode start), so the
//! strongest reading so far is 1 and the image needs no knowledge of the
//! plume's scale. A sample at the robot's own position has no bearing and is
//! skipped (it still updates the running maximum).

use nalgebra::{Isometry2, Point2};
use serde::{Deserialize, Serialize};

use crate::band::AzimuthAxis;
use crate::error::{EncodeError, Result, invalid};
use crate::range_image::RangeImageConfig;

/// Tunables of the raw-concentration image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConcentrationImageConfig {
    /// Half width of each sample's band, columns (>= 1); default 10 like H_d.
    pub half_width_columns: usize,
    /// Concentration mapped to 1 (field units, > 0); `None` = running maximum since `reset`.
    pub fixed_max: Option<f64>,
}

impl Default for ConcentrationImageConfig {
    fn default() -> Self {
        Self {
            half_width_columns: 10,
            fixed_max: None,
        }
    }
}

impl ConcentrationImageConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        if self.half_width_columns == 0 {
            return Err(invalid("half_width_columns", 0, "must be at least 1"));
        }
        if let Some(max) = self.fixed_max
            && !(max.is_finite() && max > 0.0)
        {
            return Err(invalid("fixed_max", max, "must be finite and > 0"));
        }
        Ok(())
    }
}

/// Draws raw-concentration images; keeps the running maximum, allocates nothing.
#[derive(Debug, Clone)]
pub struct ConcentrationImageEncoder {
    config: ConcentrationImageConfig,
    axis: AzimuthAxis,
    running_max: f64,
}

impl ConcentrationImageEncoder {
    /// Builds an encoder for images shaped and angled like `image`.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] if either config is invalid.
    pub fn new(config: ConcentrationImageConfig, image: &RangeImageConfig) -> Result<Self> {
        config.validate()?;
        image.validate()?;
        Ok(Self {
            config,
            axis: AzimuthAxis::new(image),
            running_max: 0.0,
        })
    }

    /// The configuration this encoder was built from.
    #[must_use]
    pub fn config(&self) -> &ConcentrationImageConfig {
        &self.config
    }

    /// Values in one image (`rows * columns`).
    #[must_use]
    pub fn image_len(&self) -> usize {
        self.axis.image_len()
    }

    /// Forgets the running maximum (call at episode start).
    pub fn reset(&mut self) {
        self.running_max = 0.0;
    }

    /// The scale `c_max` the next image would use before seeing new samples.
    #[must_use]
    pub fn scale(&self) -> f64 {
        self.config.fixed_max.unwrap_or(self.running_max)
    }

    /// Draws the image for samples at `positions_in_map` with `concentrations`
    /// (same length), seen from the robot pose `map_from_robot`.
    ///
    /// # Errors
    /// [`EncodeError::BufferLength`] for mismatched slices or a wrongly sized
    /// `image`, [`EncodeError::NonFinite`] for a non-finite pose or position,
    /// [`EncodeError::InvalidConcentration`] for a negative or non-finite
    /// concentration. On error the image and the running maximum are unchanged.
    pub fn encode(
        &mut self,
        map_from_robot: &Isometry2<f64>,
        positions_in_map: &[Point2<f64>],
        concentrations: &[f64],
        image: &mut [f32],
    ) -> Result<()> {
        if concentrations.len() != positions_in_map.len() {
            return Err(EncodeError::BufferLength {
                what: "concentrations",
                expected: positions_in_map.len(),
                actual: concentrations.len(),
            });
        }
        if image.len() != self.image_len() {
            return Err(EncodeError::BufferLength {
                what: "concentration image",
                expected: self.image_len(),
                actual: image.len(),
            });
        }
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
        if positions_in_map
            .iter()
            .any(|p| !p.coords.iter().all(|v| v.is_finite()))
        {
            return Err(EncodeError::NonFinite {
                what: "sample position",
            });
        }
        let mut batch_max = 0.0_f64;
        for (index, &value) in concentrations.iter().enumerate() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(EncodeError::InvalidConcentration { index, value });
            }
            batch_max = batch_max.max(value);
        }
        self.running_max = self.running_max.max(batch_max);
        let scale = self.scale();
        image.fill(0.0);
        for (position, &c) in positions_in_map.iter().zip(concentrations) {
            let local = map_from_robot.inverse_transform_point(position);
            if local.coords.norm() == 0.0 {
                continue;
            }
            let bearing = crate::angle::wrap_angle_rad(local.y.atan2(local.x));
            let value = if scale > 0.0 {
                (c / scale).min(1.0) as f32
            } else {
                0.0
            };
            if let Some(band) = self.axis.band(
                self.axis.centre_column(bearing),
                self.config.half_width_columns,
            ) {
                self.axis.paint_max(image, &band, value);
            }
        }
        Ok(())
    }
}
