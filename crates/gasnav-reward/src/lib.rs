#![doc = include_str!("../README.md")]
//!
//! # Contents
//! - [`RewardConfig`]: the constants of Sec. V-A (TOML/serde-loadable, validated).
//! - [`Reward`]: evaluates Eq. 9–12 for a [`RewardInput`] into [`RewardTerms`].

mod config;
mod error;
mod reward;

pub use config::RewardConfig;
pub use error::{Result, RewardError};
pub use reward::{PathProgress, Reward, RewardInput, RewardTerms};
