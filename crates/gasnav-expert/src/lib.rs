#![doc = include_str!("../README.md")]
//!
//! # Contents
//! - [`Expert`]: the trait every expert implements; [`GasObservation`] / [`RingSample`] /
//!   [`SearchArea`] are its input.
//! - [`Gfoa`] / [`GfoaConfig`]: the paper's expert, Eq. 1–2, with reverse and Cauchy learning
//!   (the design is in the [`Gfoa`] docs).
//! - [`Oracle`]: the true source.
//! - Baselines: [`RunAndTumble`] (E. coli), [`Braitenberg`] (vehicle 2b), [`SurgeCast`] (moth,
//!   needs wind), [`GradientAscent`] (least-squares ring gradient, [`ring_gradient`], or pooled over
//!   its last proposals, [`pooled_gradient`]).
//! - [`ExpertConfig`]: any of them from TOML, built as `Box<dyn Expert + Send>`.
//! - [`ExpertError`] / [`Result`].
//!
//! # Schedule
//! The caller asks for a new goal when the current one is reached (within L_g) or after
//! [`Expert::max_steps_per_goal`] control steps, whichever comes first.

mod braitenberg;
mod config;
mod error;
mod expert;
mod geometry;
mod gfoa;
mod gfoa_config;
mod gradient;
mod observation;
mod oracle;
mod run_and_tumble;
mod surge_cast;

pub use braitenberg::{Braitenberg, BraitenbergConfig};
pub use config::ExpertConfig;
pub use error::{ExpertError, Result};
pub use expert::Expert;
pub use gfoa::{Gfoa, GfoaMove};
pub use gfoa_config::{CauchyStep, GfoaConfig};
pub use gradient::{
    GradientAscent, GradientConfig, PEAK_MIN_T, fitted_peak, pooled_gradient, ring_gradient,
};
pub use observation::{GasObservation, RingSample, SearchArea};
pub use oracle::{Oracle, OracleAheadConfig};
pub use run_and_tumble::{RunAndTumble, RunAndTumbleConfig};
pub use surge_cast::{SurgeCast, SurgeCastConfig, SurgeCastPhase};
