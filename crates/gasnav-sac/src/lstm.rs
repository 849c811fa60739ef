//! Single-layer LSTM over a short sequence, starting from zero state.
//!
//! PyTorch layout and gate order (i, f, g, o): `weight_ih_l0` `[4H, I]`,
//! `weight_hh_l0` `[4H, H]`, `bias_ih_l0`, `bias_hh_l0` `[4H]`. For step `t`:
//! `a_t = W_ih x_t + b_ih + b_hh + W_hh h_{t-1}`, `i, f, o = sigmoid(.)`,
//! `g = tanh(.)`, `c_t = f c_{t-1} + i g`, `h_t = o tanh(c_t)`, `h_0 = c_0 = 0`.
//! The layer outputs `h_T`. The input projection of all `batch * T` steps is
//! one GEMM; only the recurrent product runs per step.
//!
//! Input rows are ordered `[batch, T, I]` (row `b*T + t`).

use crate::gemm::{Op, gemm, gemv_many};
use crate::param::Param;
use crate::prof::span;
use rand::Rng;

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// `tanh(x) = 1 - 2 / (exp(2x) + 1)`: one `expf` instead of libm's slower
/// `tanhf` (which dominated small-network profiles); saturates to +-1
/// exactly, absolute error ~1e-7.
fn tanh(x: f32) -> f32 {
    1.0 - 2.0 / ((2.0 * x).exp() + 1.0)
}

/// One cell step of one sample: pre-activations `a [4H]` (gate order i, f,
/// g, o), the previous cell state (`None` = zero) -> new `c`, `h` (`[H]`).
/// The same arithmetic as one sample of [`Lstm::recur`].
pub(crate) fn cell(a: &[f32], c_prev: Option<&[f32]>, c: &mut [f32], h: &mut [f32]) {
    let hd = h.len();
    for j in 0..hd {
        let i = sigmoid(a[j]);
        let f = sigmoid(a[hd + j]);
        let gg = tanh(a[2 * hd + j]);
        let o = sigmoid(a[3 * hd + j]);
        let cp = c_prev.map_or(0.0, |cp| cp[j]);
        let cn = f * cp + i * gg;
        c[j] = cn;
        h[j] = o * tanh(cn);
    }
}

/// LSTM layer with its per-step caches.
#[derive(Debug, Clone)]
pub(crate) struct Lstm {
    pub(crate) inp: usize,
    pub(crate) hid: usize,
    w_ih: usize,
    pub(crate) w_hh: usize,
    b_ih: usize,
    b_hh: usize,
    /// `[batch*T, 4H]`: input projections plus both biases.
    pub(crate) xp: Vec<f32>,
    /// `[T][batch, 4H]`: gate activations.
    gates: Vec<f32>,
    /// `[T+1][batch, H]`: cell states, step 0 = zeros.
    c: Vec<f32>,
    /// `[T+1][batch, H]`: hidden states, step 0 = zeros.
    h: Vec<f32>,
    /// `[T][batch, H]`: `tanh(c_t)`.
    tc: Vec<f32>,
    /// `[batch*T, 4H]`: gradients of the gate pre-activations.
    dgates: Vec<f32>,
    dh: Vec<f32>,
    dc: Vec<f32>,
    batch: usize,
    steps: usize,
}

impl Lstm {
    /// Appends the four tensors `{prefix}.{weight,bias}_{ih,hh}_l0` with
    /// PyTorch's init `U(-1/sqrt(H), 1/sqrt(H))`.
    pub(crate) fn new(
        params: &mut Vec<Param>,
        prefix: &str,
        inp: usize,
        hid: usize,
        rng: &mut impl Rng,
    ) -> Self {
        let bound = 1.0 / (hid.max(1) as f32).sqrt();
        let mut add = |name: &str, shape: Vec<usize>| {
            params.push(Param::uniform(
                format!("{prefix}.{name}"),
                shape,
                bound,
                rng,
            ));
            params.len() - 1
        };
        let w_ih = add("weight_ih_l0", vec![4 * hid, inp]);
        let w_hh = add("weight_hh_l0", vec![4 * hid, hid]);
        let b_ih = add("bias_ih_l0", vec![4 * hid]);
        let b_hh = add("bias_hh_l0", vec![4 * hid]);
        Self {
            inp,
            hid,
            w_ih,
            w_hh,
            b_ih,
            b_hh,
            xp: Vec::new(),
            gates: Vec::new(),
            c: Vec::new(),
            h: Vec::new(),
            tc: Vec::new(),
            dgates: Vec::new(),
            dh: Vec::new(),
            dc: Vec::new(),
            batch: 0,
            steps: 0,
        }
    }

    fn reserve(&mut self, batch: usize, steps: usize) {
        let g = 4 * self.hid;
        let grow = |v: &mut Vec<f32>, n: usize| {
            if v.len() < n {
                v.resize(n, 0.0);
            }
        };
        grow(&mut self.xp, batch * steps * g);
        grow(&mut self.gates, batch * steps * g);
        grow(&mut self.dgates, batch * steps * g);
        grow(&mut self.c, batch * (steps + 1) * self.hid);
        grow(&mut self.h, batch * (steps + 1) * self.hid);
        grow(&mut self.tc, batch * steps * self.hid);
        grow(&mut self.dh, batch * self.hid);
        grow(&mut self.dc, batch * self.hid);
        self.batch = batch;
        self.steps = steps;
    }

    /// Input projection of `rows` inputs `x [rows, I]` into `out [rows, 4H]`
    /// (`W_ih x + b_ih + b_hh`).
    pub(crate) fn project(
        &self,
        params: &[Param],
        x: &[f32],
        rows: usize,
        out: &mut [f32],
        threads: usize,
    ) {
        let g = 4 * self.hid;
        let out = &mut out[..rows * g];
        span("lstm gemm proj (x W_ih^T)", || {
            gemm(
                out,
                0,
                false,
                Op::n(&x[..rows * self.inp]),
                Op::t(&params[self.w_ih].value),
                rows,
                self.inp,
                g,
                threads,
            );
        });
        let (bi, bh) = (&params[self.b_ih].value, &params[self.b_hh].value);
        for row in out.chunks_exact_mut(g) {
            for ((v, a), b) in row.iter_mut().zip(bi).zip(bh) {
                *v += a + b;
            }
        }
    }

    /// Input projection of one input `x [I]` into `out [4H]` by one
    /// memory-bound pass over `W_ih` (batch-1 inference).
    pub(crate) fn project_one(&self, params: &[Param], x: &[f32], out: &mut [f32]) {
        let g = 4 * self.hid;
        let out = &mut out[..g];
        gemv_many(
            out,
            false,
            &params[self.w_ih].value,
            g,
            self.inp,
            &x[..self.inp],
            1,
        );
        let (bi, bh) = (&params[self.b_ih].value, &params[self.b_hh].value);
        for ((v, a), b) in out.iter_mut().zip(bi).zip(bh) {
            *v += a + b;
        }
    }

    /// Full forward: `x [batch*T, I]` -> `h_T [batch, H]` into `out`.
    pub(crate) fn forward(
        &mut self,
        params: &[Param],
        x: &[f32],
        batch: usize,
        steps: usize,
        out: &mut [f32],
        threads: usize,
    ) {
        self.reserve(batch, steps);
        let mut xp = std::mem::take(&mut self.xp);
        self.project(params, x, batch * steps, &mut xp, threads);
        self.xp = xp;
        span("lstm recurrence fwd", || {
            self.recur(params, batch, steps, out, threads);
        });
    }

    /// Prepares the workspace for `batch x steps` so that the caller can fill
    /// [`Lstm::xp`] itself before [`Lstm::recur`].
    pub(crate) fn prepare(&mut self, batch: usize, steps: usize) {
        self.reserve(batch, steps);
    }

    /// The recurrence over the projections already in `xp`.
    pub(crate) fn recur(
        &mut self,
        params: &[Param],
        batch: usize,
        steps: usize,
        out: &mut [f32],
        threads: usize,
    ) {
        let (hd, g) = (self.hid, 4 * self.hid);
        let bh = batch * hd;
        self.c[..bh].fill(0.0);
        self.h[..bh].fill(0.0);
        for s in 0..steps {
            let gs = &mut self.gates[s * batch * g..(s + 1) * batch * g];
            for b in 0..batch {
                let src = &self.xp[(b * steps + s) * g..(b * steps + s + 1) * g];
                gs[b * g..(b + 1) * g].copy_from_slice(src);
            }
            if s > 0 {
                gemm(
                    gs,
                    0,
                    true,
                    Op::n(&self.h[s * bh..(s + 1) * bh]),
                    Op::t(&params[self.w_hh].value),
                    batch,
                    hd,
                    g,
                    threads,
                );
            }
            let (c_prev, c_next) = self.c.split_at_mut((s + 1) * bh);
            let c_prev = &c_prev[s * bh..];
            let c_next = &mut c_next[..bh];
            let h_next = &mut self.h[(s + 1) * bh..(s + 2) * bh];
            let tc = &mut self.tc[s * bh..(s + 1) * bh];
            for b in 0..batch {
                let a = &mut gs[b * g..(b + 1) * g];
                for j in 0..hd {
                    let i = sigmoid(a[j]);
                    let f = sigmoid(a[hd + j]);
                    let gg = tanh(a[2 * hd + j]);
                    let o = sigmoid(a[3 * hd + j]);
                    a[j] = i;
                    a[hd + j] = f;
                    a[2 * hd + j] = gg;
                    a[3 * hd + j] = o;
                    let k = b * hd + j;
                    let c = f * c_prev[k] + i * gg;
                    c_next[k] = c;
                    let t = tanh(c);
                    tc[k] = t;
                    h_next[k] = o * t;
                }
            }
        }
        out[..bh].copy_from_slice(&self.h[steps * bh..(steps + 1) * bh]);
    }

    /// Backward from `dh_T [batch, H]`; overwrites the parameter gradients and
    /// writes `dx [batch*T, I]` when given. Must follow the matching `forward`.
    pub(crate) fn backward(
        &mut self,
        params: &mut [Param],
        x: &[f32],
        dh_last: &[f32],
        dx: Option<&mut [f32]>,
        threads: usize,
    ) {
        span("lstm recurrence bwd", || {
            self.backward_recurrent(params, dh_last, threads);
        });
        self.backward_inputs(params, x, dx, threads);
    }

    /// The recurrent half of [`Lstm::backward`]: gate gradients and `dW_hh`.
    fn backward_recurrent(&mut self, params: &mut [Param], dh_last: &[f32], threads: usize) {
        let (batch, steps) = (self.batch, self.steps);
        let (hd, g) = (self.hid, 4 * self.hid);
        let bh = batch * hd;
        self.dh[..bh].copy_from_slice(&dh_last[..bh]);
        self.dc[..bh].fill(0.0);
        params[self.w_hh].grad.fill(0.0);
        let row_stride = steps * g;
        for s in (0..steps).rev() {
            let gs = &self.gates[s * batch * g..(s + 1) * batch * g];
            let c_prev = &self.c[s * bh..(s + 1) * bh];
            let tc = &self.tc[s * bh..(s + 1) * bh];
            for b in 0..batch {
                let a = &gs[b * g..(b + 1) * g];
                let dg = &mut self.dgates[(b * steps + s) * g..(b * steps + s + 1) * g];
                for j in 0..hd {
                    let k = b * hd + j;
                    let (i, f, gg, o) = (a[j], a[hd + j], a[2 * hd + j], a[3 * hd + j]);
                    let dh = self.dh[k];
                    let t = tc[k];
                    let dc = self.dc[k] + dh * o * (1.0 - t * t);
                    dg[j] = dc * gg * i * (1.0 - i);
                    dg[hd + j] = dc * c_prev[k] * f * (1.0 - f);
                    dg[2 * hd + j] = dc * i * (1.0 - gg * gg);
                    dg[3 * hd + j] = dh * t * o * (1.0 - o);
                    self.dc[k] = dc * f;
                }
            }
            if s > 0 {
                let dgs = Op {
                    data: &self.dgates[s * g..],
                    transposed: true,
                    stride: row_stride,
                };
                gemm(
                    &mut params[self.w_hh].grad,
                    0,
                    true,
                    dgs,
                    Op::n(&self.h[s * bh..(s + 1) * bh]),
                    g,
                    batch,
                    hd,
                    threads,
                );
                gemm(
                    &mut self.dh[..bh],
                    0,
                    false,
                    Op::strided(&self.dgates[s * g..], row_stride),
                    Op::n(&params[self.w_hh].value),
                    batch,
                    g,
                    hd,
                    threads,
                );
            }
        }
    }

    /// The input-side half of [`Lstm::backward`]: `dW_ih`, the biases and `dx`.
    fn backward_inputs(
        &mut self,
        params: &mut [Param],
        x: &[f32],
        dx: Option<&mut [f32]>,
        threads: usize,
    ) {
        let (batch, steps, g) = (self.batch, self.steps, 4 * self.hid);
        let rows = batch * steps;
        let dgates = &self.dgates[..rows * g];
        span("lstm gemm dW_ih (dgates^T x)", || {
            gemm(
                &mut params[self.w_ih].grad,
                0,
                false,
                Op::t(dgates),
                Op::n(&x[..rows * self.inp]),
                g,
                rows,
                self.inp,
                threads,
            )
        });
        let db = &mut params[self.b_ih].grad;
        db.fill(0.0);
        for row in dgates.chunks_exact(g) {
            for (d, v) in db.iter_mut().zip(row) {
                *d += v;
            }
        }
        // Both biases enter the pre-activation identically: equal gradients.
        let (lo, hi) = params.split_at_mut(self.b_hh);
        hi[0].grad.copy_from_slice(&lo[self.b_ih].grad);
        if let Some(dx) = dx {
            span("lstm gemm dx (dgates W_ih)", || {
                gemm(
                    &mut dx[..rows * self.inp],
                    0,
                    false,
                    Op::n(dgates),
                    Op::n(&params[self.w_ih].value),
                    rows,
                    g,
                    self.inp,
                    threads,
                );
            });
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
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut params = Vec::new();
        let (inp, hid, batch, steps) = (4, 3, 2, 3);
        let mut layer = Lstm::new(&mut params, "lstm", inp, hid, &mut rng);
        let x = random_vec(&mut rng, batch * steps * inp);
        let w_out = random_vec(&mut rng, batch * hid);
        let mut out = vec![0.0; batch * hid];
        layer.forward(&params, &x, batch, steps, &mut out, 1);
        let mut dx = vec![0.0; x.len()];
        layer.backward(&mut params, &x, &w_out, Some(&mut dx), 1);
        let proto = layer.clone();
        check_grads(&params, &x, &dx, &w_out, |p, x| {
            let mut l = proto.clone();
            let mut out = vec![0.0; batch * hid];
            l.forward(p, x, batch, steps, &mut out, 1);
            out
        });
    }

    #[test]
    fn fast_tanh_is_accurate_and_saturates() {
        for i in -2000..=2000 {
            let x = i as f32 * 0.01;
            assert!((tanh(x) - x.tanh()).abs() < 3e-7, "{x}");
        }
        assert_eq!(tanh(100.0), 1.0);
        assert_eq!(tanh(-100.0), -1.0);
        assert_eq!(tanh(f32::INFINITY), 1.0);
    }

    #[test]
    fn single_step_matches_closed_form() {
        // One step from zero state: h = o * tanh(i * g) with the projections only.
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut params = Vec::new();
        let mut layer = Lstm::new(&mut params, "l", 2, 1, &mut rng);
        let x = [0.5f32, -0.25];
        let mut out = [0.0f32];
        layer.forward(&params, &x, 1, 1, &mut out, 1);
        let w = &params[0].value;
        let pre = |gate: usize| {
            w[gate * 2] * x[0]
                + w[gate * 2 + 1] * x[1]
                + params[2].value[gate]
                + params[3].value[gate]
        };
        let i = sigmoid(pre(0));
        let g = pre(2).tanh();
        assert!((tanh(pre(2)) - g).abs() < 1e-6);
        let o = sigmoid(pre(3));
        assert!((out[0] - o * (i * g).tanh()).abs() < 1e-6);
    }
}
