//! Online inference with per-frame caching.
//!
//! The LSTM restarts from zero state for every window of `T = history`
//! frames, so no state carries from one decision's window to the next. Two
//! things do carry: everything per frame (the CNN features and the LSTM input
//! projection `W_ih x + b` of a frame do not depend on its position in the
//! window), and the partial recurrences of the windows that are still
//! filling. [`Policy`] keeps, for each of the `T - 1` windows that started at
//! the latest frames, its LSTM state after the frames it has seen (a
//! "chain"). A new frame is encoded and projected once; then one pass over
//! `W_hh` multiplies all `T - 1` chain states at once (the products the
//! full forward computes one window at a time), each chain advances by the
//! new frame, the longest one completes its window and feeds the head, and a
//! new chain starts from zero state. Per decision that reads `W_ih` once and
//! `W_hh` once (the full forward reads `W_hh` `T - 1` times) — the same
//! arithmetic as the full forward, up to summation order.

use crate::activation::softmax_rows;
use crate::error::{Result, check_len};
use crate::gemm::gemv_many;
use crate::lstm::cell;
use crate::network::Network;
use crate::prof::span;
use crate::sac::{ActionSelection, select_action};
use rand::Rng;

/// An actor network plus the cached recurrences of the windows in progress.
#[derive(Debug, Clone)]
pub struct Policy {
    net: Network,
    /// `[T - 1, H]`: hidden state of the chain that has seen `k + 1` frames, row `k`.
    chain_h: Vec<f32>,
    /// `[T - 1, H]`: the chains' cell states.
    chain_c: Vec<f32>,
    /// `[T - 1, 4H]`: `W_hh h` of every chain.
    rec: Vec<f32>,
    /// `[4H]`: the newest frame's input projection.
    xp: Vec<f32>,
    /// `[4H]`: pre-activations of one cell step.
    pre: Vec<f32>,
    /// `[H]`: cell state of the completed window.
    c_out: Vec<f32>,
    probs: Vec<f32>,
}

impl Policy {
    /// Wraps an actor network (e.g. [`SacAgent::policy`](crate::SacAgent::policy)
    /// or one loaded with [`load_actor`](crate::load_actor)).
    #[must_use]
    pub fn new(actor: Network) -> Self {
        let hd = actor.lstm.hid;
        let t = actor.spec().history;
        Self {
            chain_h: vec![0.0; (t - 1) * hd],
            chain_c: vec![0.0; (t - 1) * hd],
            rec: vec![0.0; (t - 1) * 4 * hd],
            xp: vec![0.0; 4 * hd],
            pre: vec![0.0; 4 * hd],
            c_out: vec![0.0; hd],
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
        span("policy cnn", || net.cnn.forward(&net.params, frame, 1, 1));
        span("policy W_ih pass", || {
            net.lstm
                .project_one(&net.params, &net.cnn.out, &mut self.xp);
        });
        Ok(())
    }

    /// The ReLU'd head on `net.hidden[..H]` -> probabilities.
    fn finish(&mut self) -> &[f32] {
        let a = self.net.outputs();
        let logits = span("policy head", || self.net.finish_head(1));
        softmax_rows(logits, a, &mut self.probs);
        &self.probs
    }

    /// Starts an episode: every history slot holds `frame`. Returns the action probabilities.
    ///
    /// # Errors
    /// [`crate::SacError::LengthMismatch`] for a wrong-sized frame.
    pub fn reset(&mut self, frame: &[f32]) -> Result<&[f32]> {
        self.project_frame(frame)?;
        let hd = self.net.lstm.hid;
        let t = self.net.spec().history;
        let g = 4 * hd;
        if self.net.hidden.len() < hd {
            self.net.hidden.resize(hd, 0.0);
        }
        // The chain that has seen k copies of `frame` is the state after k
        // steps of the constant window: compute them in turn.
        for k in 0..t {
            self.pre.copy_from_slice(&self.xp);
            if k > 0 {
                let h_prev = &self.chain_h[(k - 1) * hd..k * hd];
                let w_hh = &self.net.params[self.net.lstm.w_hh].value;
                gemv_many(&mut self.pre, true, w_hh, g, hd, h_prev, 1);
            }
            let (c_prev, c, h) = if k + 1 == t {
                let c_prev = (k > 0).then(|| &self.chain_c[(k - 1) * hd..k * hd]);
                (c_prev, &mut self.c_out[..], &mut self.net.hidden[..hd])
            } else {
                let (lo, hi) = self.chain_c.split_at_mut(k * hd);
                let c_prev = (k > 0).then(|| &lo[(k - 1) * hd..]);
                (
                    c_prev,
                    &mut hi[..hd],
                    &mut self.chain_h[k * hd..(k + 1) * hd],
                )
            };
            cell(&self.pre, c_prev, c, h);
        }
        Ok(self.finish())
    }

    /// Adds the newest frame (encoding only it) and returns the action probabilities.
    ///
    /// # Errors
    /// [`crate::SacError::LengthMismatch`] for a wrong-sized frame.
    pub fn observe(&mut self, frame: &[f32]) -> Result<&[f32]> {
        self.project_frame(frame)?;
        let hd = self.net.lstm.hid;
        let t = self.net.spec().history;
        let g = 4 * hd;
        if self.net.hidden.len() < hd {
            self.net.hidden.resize(hd, 0.0);
        }
        if t > 1 {
            // One pass over W_hh for every chain.
            let w_hh = &self.net.params[self.net.lstm.w_hh].value;
            span("policy W_hh pass", || {
                gemv_many(&mut self.rec, false, w_hh, g, hd, &self.chain_h, t - 1);
            });
        }
        // Oldest chain first: chain k (k + 1 frames seen) moves to slot k + 1
        // (or completes the window), after slot k + 1 has been consumed.
        for k in (0..t - 1).rev() {
            for ((p, x), r) in self
                .pre
                .iter_mut()
                .zip(&self.xp)
                .zip(&self.rec[k * g..(k + 1) * g])
            {
                *p = x + r;
            }
            let (lo, hi) = self.chain_c.split_at_mut((k + 1) * hd);
            let c_prev = &lo[k * hd..];
            if k + 2 == t {
                cell(
                    &self.pre,
                    Some(c_prev),
                    &mut self.c_out,
                    &mut self.net.hidden[..hd],
                );
            } else {
                let h_next = &mut self.chain_h[(k + 1) * hd..(k + 2) * hd];
                cell(&self.pre, Some(c_prev), &mut hi[..hd], h_next);
            }
        }
        // A new chain starts at this frame (the whole window when T = 1).
        if t == 1 {
            cell(&self.xp, None, &mut self.c_out, &mut self.net.hidden[..hd]);
        } else {
            cell(
                &self.xp,
                None,
                &mut self.chain_c[..hd],
                &mut self.chain_h[..hd],
            );
        }
        Ok(self.finish())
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
        select_action(&self.probs, mode, rng)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::ObservationSpec;
    use crate::network::NetworkConfig;
    use crate::testutil::random_vec;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The chained recurrences equal the full forward on the sliding window
    /// (first frame repeated after a reset) for any history length, across
    /// two episodes.
    #[test]
    fn chains_equal_the_full_forward_for_any_history() {
        for history in [1, 2, 3, 5] {
            let s = ObservationSpec {
                channels: 1,
                height: 1,
                width: 7,
                history,
            };
            let mut rng = ChaCha8Rng::seed_from_u64(history as u64);
            let config = NetworkConfig {
                lstm_output_relu: true,
                ..NetworkConfig::flat(9, vec![10])
            };
            let mut net = Network::new(&config, s, 3, "actor", &mut rng).unwrap();
            let mut policy = Policy::new(net.clone());
            for _episode in 0..2 {
                let frames: Vec<Vec<f32>> = (0..8).map(|_| random_vec(&mut rng, 7)).collect();
                let mut window = vec![0usize; history];
                for (k, f) in frames.iter().enumerate() {
                    let got = if k == 0 {
                        policy.reset(f).unwrap().to_vec()
                    } else {
                        window.remove(0);
                        window.push(k);
                        policy.observe(f).unwrap().to_vec()
                    };
                    let obs: Vec<f32> = window.iter().flat_map(|&i| frames[i].clone()).collect();
                    let logits = net.forward(&obs, 1).unwrap().to_vec();
                    let mut want = vec![0.0; 3];
                    softmax_rows(&logits, 3, &mut want);
                    for (a, b) in got.iter().zip(&want) {
                        assert!(
                            (a - b).abs() < 1e-5,
                            "T={history} step {k}: {got:?} vs {want:?}"
                        );
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod perf {
    use super::*;
    use crate::environment::ObservationSpec;
    use crate::network::NetworkConfig;
    use crate::prof::{record, span, thread_cpu_s, totals};
    use crate::testutil::random_vec;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// CPU time per decision, cached and 3-frame, with the cached path's
    /// stages: `cargo test -p gasnav-sac --lib policy::perf -- --ignored --nocapture`.
    #[test]
    #[ignore = "timing probe, not a test"]
    fn inference() {
        let s = ObservationSpec {
            channels: 2,
            height: 16,
            width: 180,
            history: 3,
        };
        for (name, config) in [
            ("default", NetworkConfig::default()),
            ("paper", NetworkConfig::paper()),
        ] {
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            let net = Network::new(&config, s, 4, "actor", &mut rng).unwrap();
            let weights = net.num_params() * 4;
            let mut policy = Policy::new(net);
            let frames: Vec<Vec<f32>> = (0..8)
                .map(|_| random_vec(&mut rng, s.frame_len()))
                .collect();
            let obs: Vec<f32> = frames[..3].concat();
            policy.reset(&frames[0]).unwrap();
            let reps = 200;
            let t0 = thread_cpu_s();
            for i in 0..reps {
                std::hint::black_box(policy.observe(&frames[i % 8]).unwrap()[0]);
            }
            let cached = (thread_cpu_s() - t0) / reps as f64;
            let t0 = thread_cpu_s();
            for _ in 0..reps / 4 {
                std::hint::black_box(policy.probs(&obs).unwrap()[0]);
            }
            let full = (thread_cpu_s() - t0) / (reps / 4) as f64;
            record(true);
            for i in 0..reps {
                span("observe total", || {
                    std::hint::black_box(policy.observe(&frames[i % 8]).unwrap()[0]);
                });
            }
            let stages = totals();
            record(false);
            eprintln!(
                "{name}: cached {:.3} ms CPU, 3-frame {:.3} ms CPU, weights {:.1} MB",
                cached * 1e3,
                full * 1e3,
                weights as f64 / 1e6
            );
            for (k, v) in stages {
                eprintln!("  {k}: {:.3} ms (wall)", v * 1e3 / reps as f64);
            }
        }
    }
}
