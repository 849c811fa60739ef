#![doc = include_str!("../README.md")]
//!
//! # Contents
//! - [`Environment`], [`ObservationSpec`], [`StepOutcome`]: the contract an MDP implements.
//! - [`NetworkConfig`], [`Network`], [`ConvSpec`], [`Residual`], [`Param`]: CNN -> LSTM -> MLP
//!   networks with hand-derived backward passes on faer GEMMs.
//! - [`SacConfig`], [`SacVariant`], [`SacAgent`], [`UpdateStats`]: discrete SAC (paper / modern).
//! - [`ReplayBuffer`], [`Batch`], [`FrameStack`]: sequence replay storing each frame once.
//! - [`Policy`]: online inference that encodes one new frame per step.
//! - [`Trainer`], [`TrainerConfig`], [`TrainCallback`], [`evaluate`]: the training loop.
//! - [`Trainer::save`], [`Trainer::load`], [`save_actor`], [`load_actor`]: safetensors checkpoints.
//! - [`Network::set_mean_of`]: weight averaging of several checkpoints of one run.

mod activation;
mod adam;
mod checkpoint;
mod cnn;
mod config;
mod conv;
mod environment;
mod error;
mod gemm;
mod linear;
mod lstm;
mod mlp;
mod network;
mod param;
mod policy;
mod prof;
mod replay;
mod sac;
#[cfg(test)]
mod testutil;
mod trainer;

pub use activation::{log_softmax_rows, softmax_rows};
pub use adam::AdamConfig;
pub use checkpoint::{load_actor, save_actor};
pub use cnn::Residual;
pub use config::{SacConfig, SacVariant};
pub use conv::ConvSpec;
pub use environment::{Environment, ObservationSpec, StepOutcome};
pub use error::{Result, SacError};
pub use network::{Network, NetworkConfig};
pub use param::Param;
pub use policy::Policy;
pub use replay::{Batch, FrameStack, ReplayBuffer};
pub use sac::{ActionSelection, SacAgent, UpdateStats, select_action};
pub use trainer::{
    EpisodeStats, EvalStats, TrainCallback, Trainer, TrainerConfig, episode_seed, evaluate,
};
