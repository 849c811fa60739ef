//! Online inference with per-frame caching.
//!
//! The LSTM restarts from zero state for every window of `history` frames,
//! so its state cannot be carried from one decision to the next. What *can*
//! be reused is everything per frame: the CNN features and the LSTM input
//! projection `W_ih x + b` of each frame do not depend on its position in
//! the window. [`Policy::observe`] therefore encodes only the new frame and
//! re-runs the short recurrence (`history - 1` products with `W_hh`) and the
//! head — the same arithmetic as the full forward, up to GEMM rounding order.

use crate::activation::softmax_rows;
use crate::error::{Result, check_len};
use crate::network::Network;
use crate::sac::{ActionSelection, select};
use rand::Rng;

/// An actor network plus the cached projections of the latest frames.
#[derive(Debug, Clone)]
pub struct Policy {
    net: Network,
    /// `[history, 4H]`, oldest first.
    cache: Vec<f32>,
    scratch: Vec<f32>,
    probs: Vec<f32>,
}

impl Policy {
    /// Wraps an actor network (e.g. [`SacAgent::policy`](crate::SacAgent::policy)
    /// or one loaded with [`load_actor`](crate::load_actor)).
    #[must_use]
    pub fn new(actor: Network) -> Self {
        let g = 4 * actor.lstm.hid;
        let h = actor.spec().history;
        Self {
            cache: vec![0.0; h * g],
            scratch: vec![0.0; g],
            probs: vec![0.0; actor.outputs()],
            net: actor,
        }
    }

    /// The wrapped actor.
    #[must_use]
    pub fn network(&self) -> &Network {
        &self.net
    }

    fn project_frame(&mut self, frame: &[f32]) -> Result<()> {
        check_len("frame", self.net.spec().frame_len(), frame.len())?;
        let net = &mut self.net;
        net.cnn.forward(&net.params, frame, 1, 1);
        net.lstm
            .project(&net.params, &net.cnn.out, 1, &mut self.scratch, 1);
        Ok(())
    }

    fn decide(&mut self) -> &[f32] {
        let net = &mut self.net;
        let t = net.spec().history;
        let g = 4 * net.lstm.hid;
        net.lstm.prepare(1, t);
        net.lstm.xp[..t * g].copy_from_slice(&self.cache);
        let hd = net.lstm.hid;
        if net.hidden.len() < hd {
            net.hidden.resize(hd, 0.0);
        }
        net.lstm.recur(&net.params, 1, t, &mut net.hidden, 1);
        let a = net.outputs();
        let logits = net.finish_head(1);
        softmax_rows(logits, a, &mut self.probs);
        &self.probs
    }

    /// Starts an episode: every history slot holds `frame`. Returns the action probabilities.
    ///
    /// # Errors
    /// [`crate::SacError::LengthMismatch`] for a wrong-sized frame.
    pub fn reset(&mut self, frame: &[f32]) -> Result<&[f32]> {
        self.project_frame(frame)?;
        for chunk in self.cache.chunks_exact_mut(self.scratch.len()) {
            chunk.copy_from_slice(&self.scratch);
        }
        Ok(self.decide())
    }

    /// Adds the newest frame (encoding only it) and returns the action probabilities.
    ///
    /// # Errors
    /// [`crate::SacError::LengthMismatch`] for a wrong-sized frame.
    pub fn observe(&mut self, frame: &[f32]) -> Result<&[f32]> {
        self.project_frame(frame)?;
        let g = self.scratch.len();
        self.cache.copy_within(g.., 0);
        let n = self.cache.len();
        self.cache[n - g..].copy_from_slice(&self.scratch);
        Ok(self.decide())
    }

    /// Probabilities from a whole observation `[history, c, h, w]` (no caching).
    ///
    /// # Errors
    /// [`crate::SacError::LengthMismatch`] for a wrong-sized observation.
    pub fn probs(&mut self, obs: &[f32]) -> Result<&[f32]> {
        let a = self.net.outputs();
        let logits = self.net.forward(obs, 1)?;
        softmax_rows(logits, a, &mut self.probs);
        Ok(&self.probs)
    }

    /// Chooses from the probabilities of the latest `reset`/`observe`/`probs`.
    pub fn choose(&self, mode: ActionSelection, rng: &mut impl Rng) -> usize {
        select(&self.probs, mode, rng)
    }
}
