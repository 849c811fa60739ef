//! Multi-layer perceptron head: `Linear -> ReLU` per hidden layer, then a linear output.

use crate::activation::{relu_backward_inplace, relu_inplace};
use crate::linear::Linear;
use crate::param::Param;
use crate::prof::span;
use rand::Rng;

#[derive(Debug, Clone)]
pub(crate) struct Mlp {
    layers: Vec<Linear>,
    /// Outputs per layer `[batch, out_l]` (post-ReLU for hidden layers).
    acts: Vec<Vec<f32>>,
    d_acts: Vec<Vec<f32>>,
    pub(crate) d_input: Vec<f32>,
}

impl Mlp {
    pub(crate) fn new(
        params: &mut Vec<Param>,
        prefix: &str,
        inp: usize,
        hidden: &[usize],
        out: usize,
        rng: &mut impl Rng,
    ) -> Self {
        let mut layers = Vec::new();
        let mut width = inp;
        for (i, &h) in hidden.iter().chain(std::iter::once(&out)).enumerate() {
            layers.push(Linear::new(
                params,
                &format!("{prefix}fc{i}"),
                width,
                h,
                rng,
            ));
            width = h;
        }
        let n = layers.len();
        Self {
            layers,
            acts: vec![Vec::new(); n],
            d_acts: vec![Vec::new(); n],
            d_input: Vec::new(),
        }
    }

    pub(crate) fn macs(&self) -> usize {
        self.layers.iter().map(|l| l.inp * l.out).sum()
    }

    pub(crate) fn forward(
        &mut self,
        params: &[Param],
        x: &[f32],
        batch: usize,
        threads: usize,
    ) -> &[f32] {
        let last = self.layers.len() - 1;
        for (l, layer) in self.layers.iter().enumerate() {
            if self.acts[l].len() < batch * layer.out {
                self.acts[l].resize(batch * layer.out, 0.0);
                self.d_acts[l].resize(batch * layer.out, 0.0);
            }
            let (prev, rest) = self.acts.split_at_mut(l);
            let input = if l == 0 { x } else { &prev[l - 1][..] };
            let out = &mut rest[0][..batch * layer.out];
            span("head fwd", || {
                layer.forward(params, input, batch, out, threads)
            });
            if l < last {
                relu_inplace(out);
            }
        }
        &self.acts[last][..batch * self.layers[last].out]
    }

    /// Backward from `d_out`; fills gradients and `self.d_input [batch, inp]`.
    pub(crate) fn backward(
        &mut self,
        params: &mut [Param],
        x: &[f32],
        d_out: &[f32],
        batch: usize,
        threads: usize,
    ) {
        let last = self.layers.len() - 1;
        let inp = self.layers[0].inp;
        if self.d_input.len() < batch * inp {
            self.d_input.resize(batch * inp, 0.0);
        }
        let n_last = batch * self.layers[last].out;
        self.d_acts[last][..n_last].copy_from_slice(&d_out[..n_last]);
        for l in (0..=last).rev() {
            let layer = &self.layers[l];
            let size = batch * layer.out;
            let (lo, hi) = self.d_acts.split_at_mut(l);
            let dy = &mut hi[0][..size];
            if l < last {
                relu_backward_inplace(dy, &self.acts[l][..size]);
            }
            let input = if l == 0 { x } else { &self.acts[l - 1][..] };
            let dx = if l == 0 {
                &mut self.d_input[..]
            } else {
                &mut lo[l - 1][..]
            };
            span("head bwd", || {
                layer.backward(params, input, dy, batch, Some(dx), threads);
            });
        }
    }
}
