//! A named parameter tensor with its gradient and Adam moments.

use rand::Rng;
use rand_distr::{Distribution, Uniform};

/// One learnable tensor of a [`Network`](crate::Network).
///
/// Values are row-major in PyTorch's layout for the same layer
/// (`Linear.weight` `[out, in]`, `Conv2d.weight` `[out, in, kh, kw]`,
/// `LSTM.weight_ih_l0` `[4H, in]` with gate order i, f, g, o).
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    pub(crate) name: String,
    pub(crate) shape: Vec<usize>,
    pub(crate) value: Vec<f32>,
    pub(crate) grad: Vec<f32>,
    pub(crate) adam_m: Vec<f32>,
    pub(crate) adam_v: Vec<f32>,
}

impl Param {
    /// A tensor of `shape` drawn uniformly from `[-bound, bound]`.
    pub(crate) fn uniform(name: String, shape: Vec<usize>, bound: f32, rng: &mut impl Rng) -> Self {
        let len: usize = shape.iter().product();
        let value = if bound > 0.0 {
            // `bound > 0` is checked, so the range is valid.
            match Uniform::new_inclusive(-bound, bound) {
                Ok(dist) => (0..len).map(|_| dist.sample(rng)).collect(),
                Err(_) => vec![0.0; len],
            }
        } else {
            vec![0.0; len]
        };
        Self {
            name,
            shape,
            grad: vec![0.0; len],
            value,
            adam_m: Vec::new(),
            adam_v: Vec::new(),
        }
    }

    /// PyTorch-style name, e.g. `conv0.weight`.
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Shape, PyTorch convention.
    #[must_use]
    pub fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// Current values (row-major).
    #[must_use]
    pub fn value(&self) -> &[f32] {
        &self.value
    }

    /// Mutable values (row-major); the length cannot change.
    pub fn value_mut(&mut self) -> &mut [f32] {
        &mut self.value
    }

    /// Gradient of the last [`Network::backward`](crate::Network::backward).
    #[must_use]
    pub fn grad(&self) -> &[f32] {
        &self.grad
    }

    /// Number of scalars.
    #[must_use]
    pub fn len(&self) -> usize {
        self.value.len()
    }

    /// `true` for an empty tensor.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.value.is_empty()
    }
}
