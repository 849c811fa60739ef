#![doc = include_str!("../README.md")]
//!
//! # Contents
//! - [`RangeImageEncoder`]: LiDAR points (velodyne frame) to the range image E (Eq. 3–5).
//! - [`RangeImageEncoder::encode_organized`]: the same image E from an organised scan (ranges
//!   per ring and azimuth column, [`OrganizedScanGeometry`]), without per-point trigonometry.
//! - [`OrganizedRangeEncoder`]: the same again with the beam-to-pixel plan of one fixed scan
//!   geometry built once (bit-identical, the fastest path for a simulator or a fixed driver).
//! - [`LowObstacleExtrusion`]: an organised scan in which every obstacle lower than a set height
//!   returns as if it were that tall (not in the paper; what E shows a policy trained among the
//!   paper's boxes).
//! - [`GuidanceEncoder`]: robot pose + local goal to the guidance image K (Eq. 6–8).
//! - [`ConcentrationImageEncoder`]: ring concentration samples to an image (the "Raw Data" baseline).
//! - [`FrameEncoder`]: E and K as one two-channel frame.
//! - [`FrameStack`]: the last `history` frames in one `[frame][channel][row][column]` buffer.
//! - [`fast_atan2`], [`wrap_angle_rad`]: angle helpers.
//!
//! All images are `L x M` `f32`, row-major `[row][column]`: row = elevation
//! bin (LiDAR ring, 0 = lowest), column = azimuth bin (0 = `azimuth_min_rad`,
//! counter-clockwise).

mod angle;
mod band;
mod concentration;
mod error;
mod extrude;
mod frame;
mod guidance;
mod organized;
mod organized_plan;
mod range_image;
mod stack;

pub use angle::{FAST_ATAN2_MAX_ERROR_RAD, fast_atan2, wrap_angle_rad};
pub use band::ColumnBand;
pub use concentration::{
    ConcentrationImageConfig, ConcentrationImageEncoder, ConcentrationScale,
    RING_RANGE_RELATIVE_FLOOR,
};
pub use error::{EncodeError, Result};
pub use extrude::{LowObstacleExtrusion, SAME_SURFACE_TOLERANCE_M};
pub use frame::FrameEncoder;
pub use guidance::{GuidanceConfig, GuidanceEncoder, GuidanceInfo};
pub use organized::{MAX_ORGANIZED_CHANNELS, OrganizedScanGeometry};
pub use organized_plan::OrganizedRangeEncoder;
pub use range_image::{Pixel, RangeImageConfig, RangeImageEncoder, RangeImageStats};
pub use stack::FrameStack;
