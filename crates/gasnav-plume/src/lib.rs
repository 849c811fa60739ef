#![doc = include_str!("../README.md")]
//!
//! # Contents
//! - [`ConcentrationField`]: the field trait (concentration at a 3D point at the field's
//!   current time, `advance`, source position, known peak, wind).
//! - Models: [`IsotropicGaussian`] (the paper's Table III field), [`GaussianPlume`] (steady
//!   plume in wind with ground reflection), [`FilamentModel`] (Farrell et al. 2002 / GADEN
//!   puffs), [`GridPlume`] (obstacle-aware steady advection–diffusion, faer sparse LU),
//!   [`ImportedField`] (CFD exports from JSON or CSV).
//! - Sensors: [`IdealSensor`], [`MoxSensor`] (TGS2620-like), [`SensorRing`] (the paper's
//!   N samples `C_e` at radius `L_c` around the robot).
//! - [`PlumeModelConfig`]: pick and parameterise a model from TOML, build it per scene.
//!
//! # Use in a search episode
//! Build the field once per episode (the grid solver: keep one [`GridSolver`] per grid size
//! and call [`GridSolver::solve`] once per scene), call
//! [`advance`](ConcentrationField::advance) once per control step (only the filament model
//! does work there), and read `C(t)` and `C_e(t)` with [`SensorRing`]. Every query takes
//! `&self` and allocates nothing.

mod error;
mod field;
mod filament;
mod gaussian;
mod grid;
mod grid_solver;
mod imported;
mod imported_csv;
mod model;
mod ring;
mod sensor;
mod wind_plume;

pub use error::{PlumeError, Result};
pub use field::{Bounds2, ConcentrationField};
pub use filament::{FilamentConfig, FilamentModel};
pub use gaussian::{GaussianSourceConfig, IsotropicGaussian};
pub use grid::{Grid2, ObstacleMask};
pub use grid_solver::{Boundary, GridPlume, GridPlumeConfig, GridSolver, MassBalance};
pub use imported::{FieldFile, ImportedField, OutsidePolicy};
pub use model::{BoxedField, GridModelConfig, PlumeModelConfig};
pub use ring::{RingSample, SensorRing, SensorRingConfig, wrap_angle};
pub use sensor::{IdealSensor, MoxConfig, MoxReading, MoxSensor};
pub use wind_plume::{
    GaussianPlume, MIN_WIND_SPEED_MPS, SigmaLaw, StabilityClass, WindPlumeConfig,
};
