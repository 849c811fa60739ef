//! Per-frame convolutional encoder with an optional residual connection.
//!
//! Main path: `a_0 = x`, `a_l = relu(conv_l(a_{l-1}))` for each layer. Output:
//! `a_last + s` with the shortcut `s` either nothing, `a_from` (identity
//! shortcut from an earlier layer of the same shape), or `shortcut(x)` (a
//! linear projection convolution of the input, the paper's Table I "Cov 2").
//! The output is flattened in PyTorch's `[c, h, w]` order.

use crate::conv::{Conv2d, ConvSpec};
use crate::error::{Result, SacError};
use crate::param::Param;
use rand::Rng;

/// The shortcut added to the output of the last convolution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Residual {
    /// No shortcut.
    None,
    /// Add the (post-ReLU) output of main-path layer `from` (0-based, before the last).
    Identity {
        /// Index of the main-path layer whose output is added.
        from: usize,
    },
    /// Add a linear convolution of the network input (no activation).
    Projection(ConvSpec),
}

#[derive(Debug, Clone)]
pub(crate) struct Cnn {
    convs: Vec<Conv2d>,
    shortcut: Option<Conv2d>,
    identity_from: Option<usize>,
    in_len: usize,
    pub(crate) out_len: usize,
    /// Post-ReLU outputs per layer, `[n, out_len_l]`.
    acts: Vec<Vec<f32>>,
    d_acts: Vec<Vec<f32>>,
    proj: Vec<f32>,
    /// Encoder output `[n, out_len]`.
    pub(crate) out: Vec<f32>,
}

impl Cnn {
    pub(crate) fn new(
        params: &mut Vec<Param>,
        prefix: &str,
        in_shape: (usize, usize, usize),
        convs: &[ConvSpec],
        residual: &Residual,
        rng: &mut impl Rng,
    ) -> Result<Self> {
        let mut layers = Vec::with_capacity(convs.len());
        let mut shape = in_shape;
        for (i, spec) in convs.iter().enumerate() {
            let layer = Conv2d::new(params, &format!("{prefix}conv{i}"), shape, spec, rng)
                .ok_or_else(|| {
                    SacError::InvalidShape(format!(
                        "conv{i} {spec:?} does not fit its input {}x{}x{}",
                        shape.0, shape.1, shape.2
                    ))
                })?;
            shape = (layer.o, layer.ho, layer.wo);
            layers.push(layer);
        }
        let (mut shortcut, mut identity_from) = (None, None);
        match residual {
            Residual::None => {}
            Residual::Identity { from } => {
                let ok = *from + 1 < layers.len()
                    && layers
                        .get(*from)
                        .is_some_and(|l| (l.o, l.ho, l.wo) == shape);
                if !ok {
                    return Err(SacError::InvalidShape(format!(
                        "identity residual from conv{from}: needs an earlier layer with output {}x{}x{}",
                        shape.0, shape.1, shape.2
                    )));
                }
                identity_from = Some(*from);
            }
            Residual::Projection(spec) => {
                let layer = Conv2d::new(params, &format!("{prefix}shortcut"), in_shape, spec, rng)
                    .ok_or_else(|| {
                        SacError::InvalidShape(format!("shortcut {spec:?} does not fit the input"))
                    })?;
                if layers.is_empty() || (layer.o, layer.ho, layer.wo) != shape {
                    return Err(SacError::InvalidShape(format!(
                        "projection shortcut output {}x{}x{} differs from the main path {}x{}x{}",
                        layer.o, layer.ho, layer.wo, shape.0, shape.1, shape.2
                    )));
                }
                shortcut = Some(layer);
            }
        }
        let in_len = in_shape.0 * in_shape.1 * in_shape.2;
        let n = layers.len();
        Ok(Self {
            convs: layers,
            shortcut,
            identity_from,
            in_len,
            out_len: shape.0 * shape.1 * shape.2,
            acts: vec![Vec::new(); n],
            d_acts: vec![Vec::new(); n],
            proj: Vec::new(),
            out: Vec::new(),
        })
    }

    pub(crate) fn macs(&self) -> usize {
        self.convs.iter().map(Conv2d::macs).sum::<usize>()
            + self.shortcut.as_ref().map_or(0, Conv2d::macs)
    }

    fn reserve(&mut self, n: usize) {
        for (l, (a, d)) in self
            .convs
            .iter()
            .zip(self.acts.iter_mut().zip(self.d_acts.iter_mut()))
        {
            if a.len() < n * l.out_len() {
                a.resize(n * l.out_len(), 0.0);
                d.resize(n * l.out_len(), 0.0);
            }
        }
        if self.out.len() < n * self.out_len {
            self.out.resize(n * self.out_len, 0.0);
        }
        if self.shortcut.is_some() && self.proj.len() < n * self.out_len {
            self.proj.resize(n * self.out_len, 0.0);
        }
    }

    /// Encodes `n` frames `x [n, c, h, w]` into `self.out [n, out_len]`.
    pub(crate) fn forward(&mut self, params: &[Param], x: &[f32], n: usize, threads: usize) {
        self.reserve(n);
        let len = n * self.out_len;
        if self.convs.is_empty() {
            self.out[..len].copy_from_slice(&x[..n * self.in_len]);
            return;
        }
        for l in 0..self.convs.len() {
            let (prev, rest) = self.acts.split_at_mut(l);
            let input = if l == 0 { x } else { &prev[l - 1][..] };
            let layer = &mut self.convs[l];
            let out = &mut rest[0][..n * layer.out_len()];
            layer.forward(params, input, n, out, true, threads);
        }
        let last = self.convs.len() - 1;
        self.out[..len].copy_from_slice(&self.acts[last][..len]);
        if let Some(from) = self.identity_from {
            for (o, s) in self.out[..len].iter_mut().zip(&self.acts[from][..len]) {
                *o += s;
            }
        }
        if let Some(sc) = self.shortcut.as_mut() {
            sc.forward(params, x, n, &mut self.proj[..len], false, threads);
            for (o, s) in self.out[..len].iter_mut().zip(&self.proj[..len]) {
                *o += s;
            }
        }
    }

    /// Backward from `d_out [n, out_len]` for the first `n` frames of the
    /// latest forward; overwrites the parameter gradients. The input gradient
    /// is not needed (the encoder reads observations).
    pub(crate) fn backward(
        &mut self,
        params: &mut [Param],
        d_out: &[f32],
        n: usize,
        threads: usize,
    ) {
        if self.convs.is_empty() {
            return;
        }
        let len = n * self.out_len;
        if let Some(sc) = self.shortcut.as_mut() {
            sc.backward(params, &d_out[..len], n, None, None, threads);
        }
        let last = self.convs.len() - 1;
        self.d_acts[last][..len].copy_from_slice(&d_out[..len]);
        for l in (0..=last).rev() {
            let (lo, hi) = self.d_acts.split_at_mut(l);
            let dz = &mut hi[0];
            let size = n * self.convs[l].out_len();
            if Some(l) == self.identity_from {
                for (d, g) in dz[..size].iter_mut().zip(&d_out[..len]) {
                    *d += g;
                }
            }
            let dx = if l == 0 {
                None
            } else {
                Some(&mut lo[l - 1][..])
            };
            // The ReLU mask is applied inside the layer's gather of `dz`.
            let y = Some(&self.acts[l][..size]);
            self.convs[l].backward(params, &dz[..size], n, y, dx, threads);
        }
    }
}
