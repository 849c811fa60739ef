//! A recurrent image-sequence network: per-frame CNN -> LSTM over the frames -> MLP head.
//!
//! Input `[batch, T, c, h, w]` (T = [`ObservationSpec::history`], frame 0 the
//! oldest). All `batch * T` frames go through the CNN as one GEMM batch; the
//! LSTM (zero initial state) runs over the T feature vectors of each sample
//! and its last hidden state (optionally ReLU'd) feeds the head.

use crate::activation::{relu_backward_inplace, relu_inplace};
use crate::cnn::{Cnn, Residual};
use crate::conv::ConvSpec;
use crate::environment::ObservationSpec;
use crate::error::{Result, SacError, check_len, invalid};
use crate::lstm::Lstm;
use crate::mlp::Mlp;
use crate::param::Param;
use crate::prof::span;
use rand::Rng;

/// Architecture shared by the actor and the critics (their output sizes differ).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkConfig {
    /// Main-path convolutions, each followed by ReLU; empty = frames are fed to the LSTM as they are.
    pub convs: Vec<ConvSpec>,
    /// Shortcut added to the last convolution's output.
    pub residual: Residual,
    /// LSTM hidden units (the paper: 1024).
    pub lstm_hidden: usize,
    /// Apply ReLU to the LSTM output (the paper: "1024 units with ReLU activation").
    pub lstm_output_relu: bool,
    /// Hidden widths of the MLP heads (the paper: `[512, 256]`).
    pub head_hidden: Vec<usize>,
}

impl Default for NetworkConfig {
    /// The default preset: the DESIGN.md reference CNN with an LSTM of 128
    /// units and `[256, 128]` heads, sized for training on 2 CPU cores.
    fn default() -> Self {
        let mut c = Self::reference(128);
        c.head_hidden = vec![256, 128];
        c
    }
}

impl NetworkConfig {
    /// The paper's network (Table I, Sec. V-A): conv0 3x3/3x3 -> 16, conv1
    /// 3x3/3x3 -> 32, and "Cov 2" (16x9, stride 3x9) -> 32 as a projection
    /// shortcut from the input (the only reading under which Table I fits a
    /// 16-row image: both paths give 32 x 1 x M/9 for M divisible by 9),
    /// LSTM 1024 with ReLU, heads 512-256.
    #[must_use]
    pub fn paper() -> Self {
        let conv = |o, k: [usize; 2], s: [usize; 2]| ConvSpec {
            out_channels: o,
            kernel: k,
            stride: s,
            padding: [0, 0],
        };
        Self {
            convs: vec![conv(16, [3, 3], [3, 3]), conv(32, [3, 3], [3, 3])],
            residual: Residual::Projection(conv(32, [16, 9], [3, 9])),
            lstm_hidden: 1024,
            lstm_output_relu: true,
            head_hidden: vec![512, 256],
        }
    }

    /// The DESIGN.md benchmark network (for a 2x16x180 frame): conv 3x3
    /// stride 3 pad (1, 0) -> 16; conv 3x3 stride 2 pad 1 -> 32; conv 3x3
    /// stride 1 pad 1 -> 32 plus the identity residual from the second conv;
    /// LSTM `lstm_hidden`; heads 512-256.
    #[must_use]
    pub fn reference(lstm_hidden: usize) -> Self {
        let conv = |o, s: [usize; 2], p: [usize; 2]| ConvSpec {
            out_channels: o,
            kernel: [3, 3],
            stride: s,
            padding: p,
        };
        Self {
            convs: vec![
                conv(16, [3, 3], [1, 0]),
                conv(32, [2, 2], [1, 1]),
                conv(32, [1, 1], [1, 1]),
            ],
            residual: Residual::Identity { from: 1 },
            lstm_hidden,
            lstm_output_relu: false,
            head_hidden: vec![512, 256],
        }
    }

    /// A lighter preset for tight training budgets (about 4x fewer
    /// multiply-adds than the default): the reference layout with 8/16/16
    /// channels (feature 16 x 3 x 30 = 1440 for 2x16x180), LSTM 64, heads 128-64.
    #[must_use]
    pub fn lite() -> Self {
        let mut c = Self::reference(64);
        for (spec, ch) in c.convs.iter_mut().zip([8, 16, 16]) {
            spec.out_channels = ch;
        }
        c.head_hidden = vec![128, 64];
        c
    }

    /// A small preset for flat observations or tests: no CNN, the given LSTM and heads.
    #[must_use]
    pub fn flat(lstm_hidden: usize, head_hidden: Vec<usize>) -> Self {
        Self {
            convs: Vec::new(),
            residual: Residual::None,
            lstm_hidden,
            lstm_output_relu: false,
            head_hidden,
        }
    }

    /// Checks sizes; shape compatibility with a frame is checked by [`Network::new`].
    ///
    /// # Errors
    /// [`SacError::InvalidConfig`] on a zero width.
    pub fn validate(&self) -> Result<()> {
        if self.lstm_hidden == 0 {
            return Err(invalid("network.lstm_hidden", "must be >= 1"));
        }
        if self.head_hidden.contains(&0) {
            return Err(invalid("network.head_hidden", "widths must be >= 1"));
        }
        if self.convs.iter().any(|c| c.out_channels == 0) {
            return Err(invalid("network.convs", "out_channels must be >= 1"));
        }
        Ok(())
    }
}

/// CNN + LSTM + MLP with hand-written backward pass and reusable workspaces.
///
/// Parameters are named PyTorch-style under a prefix, e.g.
/// `actor.conv0.weight` `[16, 2, 3, 3]`, `actor.lstm.weight_ih_l0`,
/// `actor.fc2.bias`.
#[derive(Debug, Clone)]
pub struct Network {
    spec: ObservationSpec,
    outputs: usize,
    pub(crate) params: Vec<Param>,
    pub(crate) cnn: Cnn,
    pub(crate) lstm: Lstm,
    lstm_relu: bool,
    pub(crate) head: Mlp,
    /// Index of the head's first tensor in `params` (encoder tensors come before).
    head_start: usize,
    /// `[batch, H]` LSTM output (after the optional ReLU).
    pub(crate) hidden: Vec<f32>,
    d_feat: Vec<f32>,
    /// [`Network::forward_pair_unchecked`]: the distinct frames, `obs` first.
    frames: Vec<f32>,
    /// LSTM input projections of `frames`.
    xp_all: Vec<f32>,
    /// Row of `frames` for each frame of the next observations `[batch, T]`.
    next_rows: Vec<usize>,
    /// Features of the next observations in [`Network::forward_pair_unchecked`].
    hidden_next: Vec<f32>,
    batch: usize,
    threads: usize,
}

impl Network {
    /// Builds a network for frames of `spec` with `outputs` outputs, parameters
    /// named `{prefix}.…` and initialised from `rng` (PyTorch's default init).
    ///
    /// # Errors
    /// [`SacError::InvalidConfig`] / [`SacError::InvalidShape`] when the config
    /// does not fit the frame shape.
    pub fn new(
        config: &NetworkConfig,
        spec: ObservationSpec,
        outputs: usize,
        prefix: &str,
        rng: &mut impl Rng,
    ) -> Result<Self> {
        config.validate()?;
        if spec.frame_len() == 0 || spec.history == 0 {
            return Err(invalid("spec", "frame and history must be non-empty"));
        }
        if outputs == 0 {
            return Err(invalid("outputs", "must be >= 1"));
        }
        let p = if prefix.is_empty() {
            String::new()
        } else {
            format!("{prefix}.")
        };
        let mut params = Vec::new();
        let cnn = Cnn::new(
            &mut params,
            &p,
            (spec.channels, spec.height, spec.width),
            &config.convs,
            &config.residual,
            rng,
        )?;
        let lstm = Lstm::new(
            &mut params,
            &format!("{p}lstm"),
            cnn.out_len,
            config.lstm_hidden,
            rng,
        );
        let head_start = params.len();
        let head = Mlp::new(
            &mut params,
            &p,
            config.lstm_hidden,
            &config.head_hidden,
            outputs,
            rng,
        );
        Ok(Self {
            spec,
            outputs,
            params,
            cnn,
            lstm,
            lstm_relu: config.lstm_output_relu,
            head,
            head_start,
            hidden: Vec::new(),
            d_feat: Vec::new(),
            frames: Vec::new(),
            xp_all: Vec::new(),
            next_rows: Vec::new(),
            hidden_next: Vec::new(),
            batch: 0,
            threads: 1,
        })
    }

    /// Frame shape and history this network reads.
    #[must_use]
    pub fn spec(&self) -> ObservationSpec {
        self.spec
    }

    /// Number of outputs per sample.
    #[must_use]
    pub fn outputs(&self) -> usize {
        self.outputs
    }

    /// Length of the per-frame CNN feature vector (the LSTM input).
    #[must_use]
    pub fn feature_len(&self) -> usize {
        self.cnn.out_len
    }

    /// All parameter tensors in a fixed order.
    #[must_use]
    pub fn params(&self) -> &[Param] {
        &self.params
    }

    /// Mutable access to the parameter tensors (values only change, never shapes).
    pub fn params_mut(&mut self) -> &mut [Param] {
        &mut self.params
    }

    /// Total number of scalar parameters.
    #[must_use]
    pub fn num_params(&self) -> usize {
        self.params.iter().map(Param::len).sum()
    }

    /// Threads the GEMMs of this network may use (1 = sequential, deterministic).
    pub fn set_threads(&mut self, threads: usize) {
        self.threads = threads.max(1);
    }

    /// Multiply-adds of the per-frame part (CNN and LSTM input projection) of
    /// one frame; [`Network::macs_per_sample`] counts it `history` times.
    #[must_use]
    pub fn macs_per_frame(&self) -> usize {
        self.cnn.macs() + 4 * self.lstm.hid * self.lstm.inp
    }

    /// Multiply-adds of one forward pass for one sample.
    #[must_use]
    pub fn macs_per_sample(&self) -> usize {
        let t = self.spec.history;
        let h = self.lstm.hid;
        t * (self.cnn.macs() + 4 * h * self.lstm.inp) + (t - 1) * 4 * h * h + self.head.macs()
    }

    /// Forward pass on `batch` observations `[batch, history, c, h, w]`;
    /// returns `[batch, outputs]`. Caches what [`Network::backward`] needs.
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] if `obs` is not `batch * observation_len` long.
    pub fn forward(&mut self, obs: &[f32], batch: usize) -> Result<&[f32]> {
        check_len(
            "observations",
            batch * self.spec.observation_len(),
            obs.len(),
        )?;
        if batch == 0 {
            return Ok(&[]);
        }
        Ok(self.forward_unchecked(obs, batch))
    }

    pub(crate) fn forward_unchecked(&mut self, obs: &[f32], batch: usize) -> &[f32] {
        self.cnn_lstm_forward(obs, batch);
        self.finish_head(batch)
    }

    /// CNN and LSTM on `obs`: the last hidden states (before the optional ReLU) into
    /// `self.hidden[..batch * H]`, with the caches for the backward pass.
    fn cnn_lstm_forward(&mut self, obs: &[f32], batch: usize) {
        let t = self.spec.history;
        let threads = self.threads;
        self.batch = batch;
        self.cnn.forward(&self.params, obs, batch * t, threads);
        let hd = self.lstm.hid;
        if self.hidden.len() < batch * hd {
            self.hidden.resize(batch * hd, 0.0);
        }
        self.lstm.forward(
            &self.params,
            &self.cnn.out,
            batch,
            t,
            &mut self.hidden,
            threads,
        );
    }

    /// Forward on `obs` and on `next_obs` (both `[batch, T, c, h, w]`) with
    /// the per-frame part (CNN and LSTM input projection) computed once per
    /// distinct frame: where a next observation is its observation shifted by
    /// one frame (`next[i][..T-1] == obs[i][1..]` bit for bit, which the
    /// replay buffer's windows always satisfy, first-frame padding included),
    /// only its newest frame is encoded. Writes the next observations' outputs
    /// into `out_next` and returns those of `obs`; the caches are those of
    /// `obs`, so [`Network::backward_unchecked`] follows as after
    /// `forward_unchecked(obs)`. Equal to the two separate forwards up to
    /// GEMM summation order.
    pub(crate) fn forward_pair_unchecked(
        &mut self,
        obs: &[f32],
        next_obs: &[f32],
        batch: usize,
        out_next: &mut Vec<f32>,
    ) -> &[f32] {
        let mut hidden_next = std::mem::take(&mut self.hidden_next);
        self.encode_pair_unchecked(obs, next_obs, batch, &mut hidden_next);
        // Next observations' head first: the head caches left must be those of `obs`.
        let y = self.head_forward(&hidden_next, batch);
        out_next.clear();
        out_next.extend_from_slice(y);
        self.hidden_next = hidden_next;
        let hd = self.lstm.hid;
        let threads = self.threads;
        self.head
            .forward(&self.params, &self.hidden[..batch * hd], batch, threads)
    }

    /// The encoder half of [`Network::forward_pair_unchecked`]: leaves the
    /// features of `obs` in `self.hidden` (with the encoder caches of `obs`)
    /// and writes those of `next_obs` into `hidden_next` (`[batch, H]` each,
    /// after the optional ReLU).
    pub(crate) fn encode_pair_unchecked(
        &mut self,
        obs: &[f32],
        next_obs: &[f32],
        batch: usize,
        hidden_next: &mut Vec<f32>,
    ) {
        let t = self.spec.history;
        let fl = self.spec.frame_len();
        let olen = t * fl;
        let threads = self.threads;
        self.frames.clear();
        self.frames.extend_from_slice(&obs[..batch * olen]);
        self.next_rows.clear();
        let mut rows = batch * t;
        for i in 0..batch {
            let (o, n) = (
                &obs[i * olen..(i + 1) * olen],
                &next_obs[i * olen..(i + 1) * olen],
            );
            // Bit equality: the very same frames (and NaN-safe).
            let shared = n[..olen - fl]
                .iter()
                .zip(&o[fl..])
                .all(|(a, b)| a.to_bits() == b.to_bits());
            let new_from = if shared {
                self.next_rows.extend((1..t).map(|k| i * t + k));
                t - 1
            } else {
                0
            };
            for k in new_from..t {
                self.frames.extend_from_slice(&n[k * fl..(k + 1) * fl]);
                self.next_rows.push(rows);
                rows += 1;
            }
        }
        self.batch = batch;
        self.cnn.forward(&self.params, &self.frames, rows, threads);
        let g = 4 * self.lstm.hid;
        if self.xp_all.len() < rows * g {
            self.xp_all.resize(rows * g, 0.0);
        }
        self.lstm
            .project(&self.params, &self.cnn.out, rows, &mut self.xp_all, threads);
        let hd = self.lstm.hid;
        if self.hidden.len() < batch * hd {
            self.hidden.resize(batch * hd, 0.0);
        }
        // Next observations first: the caches left behind must be those of `obs`.
        self.lstm.prepare(batch, t);
        for (dst, &r) in self.lstm.xp.chunks_exact_mut(g).zip(&self.next_rows) {
            dst.copy_from_slice(&self.xp_all[r * g..(r + 1) * g]);
        }
        hidden_next.clear();
        hidden_next.resize(batch * hd, 0.0);
        span("lstm recurrence fwd", || {
            self.lstm
                .recur(&self.params, batch, t, hidden_next, threads);
        });
        if self.lstm_relu {
            relu_inplace(hidden_next);
        }
        self.lstm.xp[..batch * t * g].copy_from_slice(&self.xp_all[..batch * t * g]);
        span("lstm recurrence fwd", || {
            self.lstm
                .recur(&self.params, batch, t, &mut self.hidden, threads);
        });
        if self.lstm_relu {
            relu_inplace(&mut self.hidden[..batch * hd]);
        }
    }

    /// Encoder only: CNN and LSTM on `obs`, features (after the optional ReLU)
    /// into `self.hidden[..batch * H]`, which it returns; caches for
    /// [`Network::encoder_backward`].
    pub(crate) fn encode_unchecked(&mut self, obs: &[f32], batch: usize) -> &[f32] {
        self.cnn_lstm_forward(obs, batch);
        let hd = self.lstm.hid;
        if self.lstm_relu {
            relu_inplace(&mut self.hidden[..batch * hd]);
        }
        &self.hidden[..batch * hd]
    }

    /// Head only, on external features `hidden [batch, H]`; caches for
    /// [`Network::head_backward`] (which must get the same `hidden`).
    pub(crate) fn head_forward(&mut self, hidden: &[f32], batch: usize) -> &[f32] {
        let hd = self.lstm.hid;
        self.head
            .forward(&self.params, &hidden[..batch * hd], batch, self.threads)
    }

    /// Backward of the latest [`Network::head_forward`] on `hidden`: writes the
    /// head's gradients and returns `dL/d hidden` (`[batch, H]`).
    pub(crate) fn head_backward(&mut self, hidden: &[f32], d_out: &[f32], batch: usize) -> &[f32] {
        let hd = self.lstm.hid;
        self.head.backward(
            &mut self.params,
            &hidden[..batch * hd],
            d_out,
            batch,
            self.threads,
        );
        &self.head.d_input[..batch * hd]
    }

    /// Index of the head's first tensor in [`Network::params`]; the encoder's
    /// (CNN and LSTM) tensors are the ones before it.
    pub(crate) fn head_start(&self) -> usize {
        self.head_start
    }

    /// Copies the encoder (CNN and LSTM) tensor values from `other`, which
    /// must have the same architecture (checked by the caller at construction).
    pub(crate) fn copy_encoder_from(&mut self, other: &Network) {
        let n = self.head_start.min(other.head_start);
        for (a, b) in self.params[..n].iter_mut().zip(&other.params[..n]) {
            a.value.copy_from_slice(&b.value);
        }
    }

    /// Applies the optional ReLU to `self.hidden` and runs the head.
    pub(crate) fn finish_head(&mut self, batch: usize) -> &[f32] {
        let hd = self.lstm.hid;
        if self.lstm_relu {
            relu_inplace(&mut self.hidden[..batch * hd]);
        }
        self.head.forward(
            &self.params,
            &self.hidden[..batch * hd],
            batch,
            self.threads,
        )
    }

    /// Backward pass of the latest [`Network::forward`] given `d_out = dL/d output`
    /// (`[batch, outputs]`); overwrites every parameter's gradient.
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] if `d_out` does not match the latest forward.
    pub fn backward(&mut self, d_out: &[f32]) -> Result<()> {
        check_len("output gradient", self.batch * self.outputs, d_out.len())?;
        if self.batch == 0 {
            return Ok(());
        }
        self.backward_unchecked(d_out);
        Ok(())
    }

    pub(crate) fn backward_unchecked(&mut self, d_out: &[f32]) {
        let (batch, threads) = (self.batch, self.threads);
        let hd = self.lstm.hid;
        self.head.backward(
            &mut self.params,
            &self.hidden[..batch * hd],
            d_out,
            batch,
            threads,
        );
        let mut dh = std::mem::take(&mut self.head.d_input);
        self.encoder_backward(&mut dh[..batch * hd]);
        self.head.d_input = dh;
    }

    /// Backward of the encoder's latest forward (`encode*` or `forward*`)
    /// from `d_hidden = dL/d features` (`[batch, H]`, used as scratch):
    /// overwrites the encoder's gradients, leaves the head's alone.
    pub(crate) fn encoder_backward(&mut self, d_hidden: &mut [f32]) {
        let (batch, t, threads) = (self.batch, self.spec.history, self.threads);
        let hd = self.lstm.hid;
        let need_dx = !self.cnn_is_identity();
        let dh = &mut d_hidden[..batch * hd];
        if self.lstm_relu {
            relu_backward_inplace(dh, &self.hidden[..batch * hd]);
        }
        let flen = self.cnn.out_len;
        if need_dx && self.d_feat.len() < batch * t * flen {
            self.d_feat.resize(batch * t * flen, 0.0);
        }
        let dx = if need_dx {
            Some(&mut self.d_feat[..batch * t * flen])
        } else {
            None
        };
        self.lstm
            .backward(&mut self.params, &self.cnn.out, dh, dx, threads);
        if need_dx {
            self.cnn
                .backward(&mut self.params, &self.d_feat, batch * t, threads);
        }
    }

    fn cnn_is_identity(&self) -> bool {
        self.cnn.macs() == 0
    }

    /// Sets every gradient to zero.
    pub fn zero_grad(&mut self) {
        for p in &mut self.params {
            p.grad.fill(0.0);
        }
    }

    /// `self = tau * other + (1 - tau) * self` for every parameter (Polyak averaging).
    ///
    /// # Errors
    /// [`SacError::InvalidShape`] if the two networks differ in architecture.
    pub fn soft_update_from(&mut self, other: &Network, tau: f32) -> Result<()> {
        if !self.same_shapes(other) {
            return Err(SacError::InvalidShape(
                "soft update between different architectures".into(),
            ));
        }
        for (a, b) in self.params.iter_mut().zip(&other.params) {
            for (x, y) in a.value.iter_mut().zip(&b.value) {
                *x += tau * (y - *x);
            }
        }
        Ok(())
    }

    /// Whether `other` has as many parameters as `self`, each of the same shape.
    fn same_shapes(&self, other: &Network) -> bool {
        self.params.len() == other.params.len()
            && self
                .params
                .iter()
                .zip(&other.params)
                .all(|(a, b)| a.shape == b.shape)
    }

    /// Copies every parameter value from `other` (hard target update).
    ///
    /// # Errors
    /// [`SacError::InvalidShape`] if the two networks differ in architecture.
    pub fn copy_from(&mut self, other: &Network) -> Result<()> {
        self.soft_update_from(other, 1.0)?;
        for (a, b) in self.params.iter_mut().zip(&other.params) {
            a.value.copy_from_slice(&b.value);
        }
        Ok(())
    }

    /// Sets every parameter to the element-wise mean of the same parameter in `nets` (weight
    /// averaging of checkpoints of one run, as in stochastic weight averaging). Each mean is
    /// summed in `f64` in the order of `nets`, so the result does not depend on the machine.
    ///
    /// # Errors
    /// [`SacError::InvalidConfig`] if `nets` is empty, [`SacError::InvalidShape`] if any of them
    /// differs from `self` in architecture, [`SacError::NonFinite`] if a mean is not finite;
    /// `self` is unchanged on error.
    pub fn set_mean_of(&mut self, nets: &[&Network]) -> Result<()> {
        if nets.is_empty() {
            return Err(SacError::InvalidConfig {
                field: "nets".into(),
                reason: "the mean of no networks".into(),
            });
        }
        let same = |n: &Network| {
            self.same_shapes(n)
                && n.params
                    .iter()
                    .zip(&self.params)
                    .all(|(a, b)| a.name == b.name)
        };
        if !nets.iter().all(|n| same(n)) {
            return Err(SacError::InvalidShape(
                "mean of networks of different architectures".into(),
            ));
        }
        let count = nets.len() as f64;
        let mut means = Vec::with_capacity(self.params.len());
        for (i, p) in self.params.iter().enumerate() {
            let mean: Vec<f32> = (0..p.value.len())
                .map(|j| {
                    let sum: f64 = nets.iter().map(|n| f64::from(n.params[i].value[j])).sum();
                    (sum / count) as f32
                })
                .collect();
            if mean.iter().any(|x| !x.is_finite()) {
                return Err(SacError::NonFinite("averaged weights"));
            }
            means.push(mean);
        }
        for (p, mean) in self.params.iter_mut().zip(means) {
            p.value = mean;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::{Batch, ReplayBuffer};
    use crate::testutil::random_vec;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn spec(history: usize) -> ObservationSpec {
        ObservationSpec {
            channels: 2,
            height: 8,
            width: 18,
            history,
        }
    }

    fn small() -> NetworkConfig {
        let conv = |o, s: [usize; 2], p: [usize; 2]| ConvSpec {
            out_channels: o,
            kernel: [3, 3],
            stride: s,
            padding: p,
        };
        NetworkConfig {
            convs: vec![conv(4, [2, 3], [1, 0]), conv(6, [1, 1], [1, 1])],
            residual: Residual::None,
            lstm_hidden: 8,
            lstm_output_relu: true,
            head_hidden: vec![12],
        }
    }

    /// A batch from a replay buffer with short episodes, so that windows
    /// padded with the first frame and episode ends are sampled.
    fn replay_batch(s: ObservationSpec, rng: &mut ChaCha8Rng, size: usize) -> Batch {
        let mut rb = ReplayBuffer::new(s, 60).unwrap();
        for _ in 0..12 {
            rb.start_episode(&random_vec(rng, s.frame_len())).unwrap();
            for t in 0..3 {
                rb.push(0, 0.0, t == 2, false, &random_vec(rng, s.frame_len()))
                    .unwrap();
            }
        }
        let mut b = Batch::default();
        rb.sample_into(size, rng, &mut b).unwrap();
        b
    }

    fn close(a: &[f32], b: &[f32], what: &str) {
        assert_eq!(a.len(), b.len(), "{what}");
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                (x - y).abs() <= 1e-5 + 1e-4 * y.abs(),
                "{what}[{i}]: {x} vs {y}"
            );
        }
    }

    /// The frame-sharing pair forward equals two separate forwards, and the
    /// backward after it equals the backward after `forward(obs)`.
    fn check_pair(s: ObservationSpec, batch: &Batch, seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = batch.len();
        let mut net = Network::new(&small(), s, 3, "n", &mut rng).unwrap();
        let mut reference = net.clone();
        let d_out = random_vec(&mut rng, n * 3);
        let mut next = Vec::new();
        let y = net
            .forward_pair_unchecked(&batch.obs, &batch.next_obs, n, &mut next)
            .to_vec();
        net.backward_unchecked(&d_out);
        let want_next = reference.forward_unchecked(&batch.next_obs, n).to_vec();
        let want = reference.forward_unchecked(&batch.obs, n).to_vec();
        reference.backward_unchecked(&d_out);
        close(&next, &want_next, "next outputs");
        close(&y, &want, "outputs");
        for (p, q) in net.params().iter().zip(reference.params()) {
            close(p.grad(), q.grad(), p.name());
        }
    }

    #[test]
    fn pair_forward_shares_replay_frames_and_matches_separate_forwards() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let s = spec(3);
        let b = replay_batch(s, &mut rng, 24);
        // The buffer's windows always share: every sample encodes one new frame.
        let mut net = Network::new(&small(), s, 3, "n", &mut rng).unwrap();
        let mut next = Vec::new();
        net.forward_pair_unchecked(&b.obs, &b.next_obs, b.len(), &mut next);
        assert_eq!(net.next_rows.len(), 3 * b.len());
        assert_eq!(net.frames.len(), 4 * b.len() * s.frame_len());
        check_pair(s, &b, 1);
    }

    #[test]
    fn pair_forward_encodes_unrelated_next_observations_whole() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let s = spec(3);
        let mut b = replay_batch(s, &mut rng, 6);
        // Sample 2's next observation is unrelated to its observation.
        let olen = s.observation_len();
        let other = random_vec(&mut rng, olen);
        b.next_obs[2 * olen..3 * olen].copy_from_slice(&other);
        let mut net = Network::new(&small(), s, 3, "n", &mut rng).unwrap();
        let mut next = Vec::new();
        net.forward_pair_unchecked(&b.obs, &b.next_obs, b.len(), &mut next);
        assert_eq!(net.frames.len(), (4 * 6 + 2) * s.frame_len());
        check_pair(s, &b, 2);
        // History 1: nothing is shared.
        let s1 = spec(1);
        let b1 = replay_batch(s1, &mut rng, 5);
        check_pair(s1, &b1, 5);
    }

    #[test]
    fn mean_of_networks_is_elementwise_and_checks_its_inputs() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let s = spec(2);
        let a = Network::new(&small(), s, 3, "actor", &mut rng).unwrap();
        let b = Network::new(&small(), s, 3, "actor", &mut rng).unwrap();
        let mut m = Network::new(&small(), s, 3, "actor", &mut rng).unwrap();
        m.set_mean_of(&[&a, &b]).unwrap();
        for ((pm, pa), pb) in m.params().iter().zip(a.params()).zip(b.params()) {
            for ((x, y), z) in pm.value().iter().zip(pa.value()).zip(pb.value()) {
                approx::assert_relative_eq!(*x, 0.5 * (y + z), max_relative = 1e-6);
            }
        }
        // The mean of one network is that network, bit for bit.
        m.set_mean_of(&[&a]).unwrap();
        assert!(
            m.params()
                .iter()
                .zip(a.params())
                .all(|(x, y)| x.value() == y.value())
        );
        // Errors leave the target unchanged.
        assert!(matches!(
            m.set_mean_of(&[]),
            Err(SacError::InvalidConfig { .. })
        ));
        let other = Network::new(&small(), s, 4, "actor", &mut rng).unwrap();
        assert!(matches!(
            m.set_mean_of(&[&a, &other]),
            Err(SacError::InvalidShape(_))
        ));
        let renamed = Network::new(&small(), s, 3, "q1", &mut rng).unwrap();
        assert!(matches!(
            m.set_mean_of(&[&renamed]),
            Err(SacError::InvalidShape(_))
        ));
        let mut bad = b.clone();
        bad.params_mut()[0].value_mut()[0] = f32::NAN;
        assert!(matches!(
            m.set_mean_of(&[&a, &bad]),
            Err(SacError::NonFinite(_))
        ));
        assert!(
            m.params()
                .iter()
                .zip(a.params())
                .all(|(x, y)| x.value() == y.value())
        );
    }
}
