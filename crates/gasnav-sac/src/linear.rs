//! Fully connected layer `y = x W^T + b`.
//!
//! Shapes: `x` `[batch, in]`, `W` `[out, in]` (PyTorch `Linear.weight`),
//! `b` `[out]`, `y` `[batch, out]`. Backward: `dW = dy^T x`,
//! `db = sum_batch dy`, `dx = dy W`.

use crate::gemm::{Op, gemm};
use crate::param::Param;
use rand::Rng;

/// A linear layer; its tensors live in the owning network's parameter list.
#[derive(Debug, Clone)]
pub(crate) struct Linear {
    pub(crate) inp: usize,
    pub(crate) out: usize,
    w: usize,
    b: usize,
}

impl Linear {
    /// Appends `{prefix}.weight` and `{prefix}.bias`, PyTorch's default
    /// initialisation `U(-1/sqrt(in), 1/sqrt(in))`.
    pub(crate) fn new(
        params: &mut Vec<Param>,
        prefix: &str,
        inp: usize,
        out: usize,
        rng: &mut impl Rng,
    ) -> Self {
        let bound = 1.0 / (inp.max(1) as f32).sqrt();
        let w = params.len();
        params.push(Param::uniform(
            format!("{prefix}.weight"),
            vec![out, inp],
            bound,
            rng,
        ));
        let b = params.len();
        params.push(Param::uniform(
            format!("{prefix}.bias"),
            vec![out],
            bound,
            rng,
        ));
        Self { inp, out, w, b }
    }

    pub(crate) fn forward(
        &self,
        params: &[Param],
        x: &[f32],
        batch: usize,
        y: &mut [f32],
        threads: usize,
    ) {
        let y = &mut y[..batch * self.out];
        gemm(
            y,
            0,
            false,
            Op::n(&x[..batch * self.inp]),
            Op::t(&params[self.w].value),
            batch,
            self.inp,
            self.out,
            threads,
        );
        let bias = &params[self.b].value;
        for row in y.chunks_exact_mut(self.out) {
            for (v, b) in row.iter_mut().zip(bias) {
                *v += b;
            }
        }
    }

    /// Writes `dW`, `db` into the parameters' gradients (overwriting) and, when
    /// given, `dx` (overwriting).
    pub(crate) fn backward(
        &self,
        params: &mut [Param],
        x: &[f32],
        dy: &[f32],
        batch: usize,
        dx: Option<&mut [f32]>,
        threads: usize,
    ) {
        let dy = &dy[..batch * self.out];
        gemm(
            &mut params[self.w].grad,
            0,
            false,
            Op::t(dy),
            Op::n(&x[..batch * self.inp]),
            self.out,
            batch,
            self.inp,
            threads,
        );
        let db = &mut params[self.b].grad;
        db.fill(0.0);
        for row in dy.chunks_exact(self.out) {
            for (g, d) in db.iter_mut().zip(row) {
                *g += d;
            }
        }
        if let Some(dx) = dx {
            gemm(
                &mut dx[..batch * self.inp],
                0,
                false,
                Op::n(dy),
                Op::n(&params[self.w].value),
                batch,
                self.out,
                self.inp,
                threads,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{check_grads, random_vec};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn backward_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut params = Vec::new();
        let layer = Linear::new(&mut params, "fc", 5, 3, &mut rng);
        let batch = 4;
        let x = random_vec(&mut rng, batch * 5);
        let w_out = random_vec(&mut rng, batch * 3);
        let forward = |params: &[Param], x: &[f32]| {
            let mut y = vec![0.0; batch * 3];
            layer.forward(params, x, batch, &mut y, 1);
            y
        };
        let mut dx = vec![0.0; batch * 5];
        layer.backward(&mut params, &x, &w_out, batch, Some(&mut dx), 1);
        check_grads(&params, &x, &dx, &w_out, forward);
    }
}
