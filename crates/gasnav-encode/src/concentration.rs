//! Raw-concentration image for the paper's "Raw Data" baseline (Sec. V-C).
//!
//! The baseline feeds the network the gas concentrations sampled on a ring
//! around the robot instead of an expert's local goal. To keep the network
//! input unchanged (two `L x M` channels), each of the N samples is drawn
//! like a goal in K: a band of `2 * half_width_columns` columns (all rows) at
//! the sample's bearing relative to the robot heading, valued by
//! [`ConcentrationScale`]. Where bands overlap the larger value wins; columns
//! no band reaches are 0.
//!
//! The default scale, [`ConcentrationScale::RingRange`], stretches each
//! decision's samples to `[0, 1]` (the weakest 0, the strongest 1), so the
//! image shows which way the ring's readings rise at any plume strength. The
//! alternatives divide by the running maximum since the last
//! [`ConcentrationImageEncoder::reset`] (call it at episode start) or by a
//! fixed concentration; with those, the samples of one ring differ by a few
//! percent of the image's range (docs/decisions.md, "Raw-concentration
//! image"). A sample at the robot's own position has no bearing and is
//! skipped (it still counts for the scale).

use nalgebra::{Isometry2, Point2};
use serde::{Deserialize, Serialize};

use crate::band::AzimuthAxis;
use crate::error::{EncodeError, Result, invalid};
use crate::range_image::RangeImageConfig;

/// Below this fraction of the strongest sample, a ring's spread is rounding
/// noise and [`ConcentrationScale::RingRange`] draws nothing.
pub const RING_RANGE_RELATIVE_FLOOR: f64 = 1e-9;

/// How a sample's concentration `c` becomes a pixel value in `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConcentrationScale {
    /// `(c - c_lo) / (c_hi - c_lo)` over this decision's samples; all 0 when
    /// their spread is below [`RING_RANGE_RELATIVE_FLOOR`] of `c_hi` (default).
    RingRange,
    /// `min(c / c_max, 1)`, `c_max` the largest sample since `reset` (the
    /// only scale before session 6).
    RunningMax,
    /// `min(c / max, 1)` for a fixed `max` (field units, > 0; TOML
    /// `scale = { fixed = 10.0 }`).
    Fixed(f64),
}

/// Tunables of the raw-concentration image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConcentrationImageConfig {
    /// Half width of each sample's band, columns (>= 1); default 10 like H_d.
    pub half_width_columns: usize,
    /// Concentration to pixel value (default: the ring's own range).
    pub scale: ConcentrationScale,
}

impl Default for ConcentrationImageConfig {
    fn default() -> Self {
        Self {
            half_width_columns: 10,
            scale: ConcentrationScale::RingRange,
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
        if let ConcentrationScale::Fixed(max) = self.scale
            && !(max.is_finite() && max > 0.0)
        {
            return Err(invalid("scale.fixed", max, "must be finite and > 0"));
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

    /// The divisor `c_max` the next image would use before seeing new
    /// samples; `None` for [`ConcentrationScale::RingRange`], which has none.
    #[must_use]
    pub fn scale(&self) -> Option<f64> {
        match self.config.scale {
            ConcentrationScale::RingRange => None,
            ConcentrationScale::RunningMax => Some(self.running_max),
            ConcentrationScale::Fixed(max) => Some(max),
        }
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
        let mut batch_min = f64::INFINITY;
        for (index, &value) in concentrations.iter().enumerate() {
            if !(value.is_finite() && value >= 0.0) {
                return Err(EncodeError::InvalidConcentration { index, value });
            }
            batch_max = batch_max.max(value);
            batch_min = batch_min.min(value);
        }
        self.running_max = self.running_max.max(batch_max);
        // Every scale is `(c - offset) / divisor`, clipped to [0, 1]; a divisor
        // of 0 draws nothing.
        let (offset, divisor) = match self.scale() {
            Some(divisor) => (0.0, divisor),
            None if batch_max - batch_min > RING_RANGE_RELATIVE_FLOOR * batch_max => {
                (batch_min, batch_max - batch_min)
            }
            None => (0.0, 0.0),
        };
        image.fill(0.0);
        for (position, &c) in positions_in_map.iter().zip(concentrations) {
            let local = map_from_robot.inverse_transform_point(position);
            if local.coords.norm() == 0.0 {
                continue;
            }
            let bearing = crate::angle::wrap_angle_rad(local.y.atan2(local.x));
            let value = if divisor > 0.0 {
                ((c - offset) / divisor).clamp(0.0, 1.0) as f32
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
