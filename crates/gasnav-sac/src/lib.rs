#![doc = include_str!("../README.md")]

mod environment;

pub use environment::{Environment, ObservationSpec, StepOutcome};
