//! Hyper-parameters of discrete SAC.

use crate::adam::AdamConfig;
use crate::error::{Result, invalid};
use crate::network::NetworkConfig;

/// Which discrete-SAC formulation to train.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SacVariant {
    /// The paper's (Haarnoja 2018a, discrete): actor, one soft Q, a state
    /// value V with a Polyak target V; fixed temperature.
    Paper,
    /// Christodoulou 2019: twin Q with Polyak targets, expectations over
    /// actions in the targets and the actor loss, temperature tuned to a
    /// target entropy.
    Modern,
}

/// Everything [`SacAgent`](crate::SacAgent) needs; `Default` is the paper's
/// hyper-parameters (Sec. V-A, V-B) on the 2-core default network.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Formulation.
    pub variant: SacVariant,
    /// Architecture of the actor and every critic.
    pub network: NetworkConfig,
    /// Discount factor per step (dimensionless; paper 0.99).
    pub gamma: f32,
    /// Entropy temperature (reward units per nat; paper 0.02). Fixed for
    /// `Paper`; the initial value for `Modern` with `auto_alpha`.
    pub alpha: f32,
    /// `Modern` only: tune alpha to the target entropy.
    pub auto_alpha: bool,
    /// Target entropy as a fraction of `ln |A|` (dimensionless; 0.6–0.8 is
    /// stable, 0.98 diverges for small action sets).
    pub target_entropy_ratio: f32,
    /// Actor learning rate (paper 5e-6).
    pub lr_actor: f32,
    /// Q critic(s) learning rate (paper 1e-6).
    pub lr_q: f32,
    /// V critic learning rate (`Paper` only; paper 5e-4).
    pub lr_v: f32,
    /// `log alpha` learning rate (`Modern` with `auto_alpha`).
    pub lr_alpha: f32,
    /// Polyak factor of the target networks per update (dimensionless).
    pub tau: f32,
    /// Transitions per update (paper 32).
    pub batch_size: usize,
    /// Adam moments.
    pub adam: AdamConfig,
    /// Clip each network's global gradient L2 norm to this (none in the paper).
    pub max_grad_norm: Option<f32>,
    /// One encoder (CNN + LSTM) for every network instead of one each (not in
    /// the paper; default off). The encoder lives in the first critic (`q` /
    /// `q1`) and is trained by the sum of the critic losses at `lr_q`; the
    /// other critic's and the actor's heads read its features, the actor's
    /// *detached* (its gradient does not reach the encoder); the target
    /// critics share one target encoder, Polyak-averaged with them. After
    /// every update the encoder's values are copied into the actor and the
    /// other critic, so each saved network (and [`SacAgent::policy`](crate::SacAgent::policy))
    /// is a complete network. Checkpoint format unchanged. The shared-encoder
    /// update runs on the caller's thread whatever `threads` says.
    pub shared_encoder: bool,
    /// Worker threads for an update: 1 = everything on the caller's thread;
    /// more run the networks of an update concurrently. Results are
    /// bit-identical for any value (each network is computed sequentially).
    pub threads: usize,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            variant: SacVariant::Paper,
            network: NetworkConfig::default(),
            gamma: 0.99,
            alpha: 0.02,
            auto_alpha: true,
            target_entropy_ratio: 0.7,
            lr_actor: 5e-6,
            lr_q: 1e-6,
            lr_v: 5e-4,
            lr_alpha: 3e-4,
            tau: 0.005,
            batch_size: 32,
            adam: AdamConfig::default(),
            max_grad_norm: None,
            shared_encoder: false,
            threads: 1,
        }
    }
}

impl SacConfig {
    /// The paper's configuration including its network (Table I, LSTM 1024).
    #[must_use]
    pub fn paper() -> Self {
        Self {
            network: NetworkConfig::paper(),
            ..Self::default()
        }
    }

    /// Modern discrete SAC with the usual learning rates (3e-4) on the default network.
    #[must_use]
    pub fn modern() -> Self {
        Self {
            variant: SacVariant::Modern,
            alpha: 0.2,
            lr_actor: 3e-4,
            lr_q: 3e-4,
            lr_alpha: 3e-4,
            max_grad_norm: Some(10.0),
            ..Self::default()
        }
    }

    /// # Errors
    /// [`crate::SacError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        self.network.validate()?;
        self.adam.validate()?;
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(invalid("gamma", format!("{} not in [0, 1]", self.gamma)));
        }
        if !(self.alpha > 0.0 && self.alpha.is_finite()) {
            return Err(invalid("alpha", "must be positive and finite"));
        }
        if !(self.target_entropy_ratio > 0.0 && self.target_entropy_ratio < 1.0) {
            return Err(invalid("target_entropy_ratio", "must be in (0, 1)"));
        }
        for (name, lr) in [
            ("lr_actor", self.lr_actor),
            ("lr_q", self.lr_q),
            ("lr_v", self.lr_v),
            ("lr_alpha", self.lr_alpha),
        ] {
            if !(lr >= 0.0 && lr.is_finite()) {
                return Err(invalid(name, "must be >= 0 and finite"));
            }
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(invalid("tau", "must be in (0, 1]"));
        }
        if self.batch_size == 0 {
            return Err(invalid("batch_size", "must be >= 1"));
        }
        if let Some(m) = self.max_grad_norm
            && !(m > 0.0 && m.is_finite())
        {
            return Err(invalid("max_grad_norm", "must be positive"));
        }
        if self.threads == 0 {
            return Err(invalid("threads", "must be >= 1"));
        }
        Ok(())
    }
}
