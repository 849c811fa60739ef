//! 2-D convolution by im2col + one GEMM over the whole batch.
//!
//! Input `x` `[n, c, h, w]`, weight `W` `[o, c, kh, kw]` (PyTorch
//! `Conv2d.weight`, seen as `[o, K]` with `K = c*kh*kw`), bias `[o]`, output
//! `y` `[n, o, ho, wo]` with `ho = (h + 2 ph - kh) / sh + 1` (likewise `wo`),
//! zero padding. With `P = ho*wo` receptive fields per frame, `cols [K, n*P]`
//! holds one receptive field per *column* (column `ni*P + p`), so im2col and
//! col2im read and write whole output rows and the GEMM result
//! `T = W cols` (`[o, n*P]`) maps to `y` by contiguous copies of `P` values:
//! `y[ni, oi, :] = T[oi, ni*P..(ni+1)*P] + b[oi]` (ReLU fused when asked).
//! Backward: `dT` gathered from `dy` the same way (ReLU mask fused),
//! `dW = dT cols^T`, `db = row sums of dT`, `dcols = W^T dT`, `dx = col2im(dcols)`.

use crate::gemm::{Op, gemm};
use crate::param::Param;
use crate::prof::span;
use rand::Rng;

/// Shape of one convolution: kernel, stride and zero padding per axis (rows, columns).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvSpec {
    /// Output channels.
    pub out_channels: usize,
    /// Kernel size `[rows, columns]` in pixels.
    pub kernel: [usize; 2],
    /// Stride `[rows, columns]` in pixels.
    pub stride: [usize; 2],
    /// Zero padding `[rows, columns]` in pixels on each side.
    pub padding: [usize; 2],
}

impl ConvSpec {
    /// Output `(rows, columns)` for an input of `rows x cols`, or `None` if the
    /// kernel does not fit the padded input or a size is zero.
    #[must_use]
    pub fn output_size(&self, rows: usize, cols: usize) -> Option<(usize, usize)> {
        let [kh, kw] = self.kernel;
        let [sh, sw] = self.stride;
        let [ph, pw] = self.padding;
        if kh == 0 || kw == 0 || sh == 0 || sw == 0 || rows == 0 || cols == 0 {
            return None;
        }
        let (hp, wp) = (rows + 2 * ph, cols + 2 * pw);
        if kh > hp || kw > wp {
            return None;
        }
        Some(((hp - kh) / sh + 1, (wp - kw) / sw + 1))
    }
}

/// A convolution layer with its im2col workspace.
#[derive(Debug, Clone)]
pub(crate) struct Conv2d {
    c: usize,
    h: usize,
    w: usize,
    pub(crate) o: usize,
    kh: usize,
    kw: usize,
    sh: usize,
    sw: usize,
    ph: usize,
    pw: usize,
    pub(crate) ho: usize,
    pub(crate) wo: usize,
    weight: usize,
    bias: usize,
    /// `[K, fwd_n * P]` receptive fields of the latest forward.
    cols: Vec<f32>,
    /// `[o, n * P]` GEMM output / output gradient.
    tmp: Vec<f32>,
    /// Frames in the latest forward (the row length of `cols` is `fwd_n * P`).
    fwd_n: usize,
}

impl Conv2d {
    /// Appends `{prefix}.weight` `[o, c, kh, kw]` and `{prefix}.bias` `[o]`
    /// (PyTorch default init `U(-1/sqrt(K), 1/sqrt(K))`). `None` if the spec does not fit.
    pub(crate) fn new(
        params: &mut Vec<Param>,
        prefix: &str,
        in_shape: (usize, usize, usize),
        spec: &ConvSpec,
        rng: &mut impl Rng,
    ) -> Option<Self> {
        let (c, h, w) = in_shape;
        let (ho, wo) = spec.output_size(h, w)?;
        if c == 0 || spec.out_channels == 0 {
            return None;
        }
        let k = c * spec.kernel[0] * spec.kernel[1];
        let bound = 1.0 / (k as f32).sqrt();
        let weight = params.len();
        params.push(Param::uniform(
            format!("{prefix}.weight"),
            vec![spec.out_channels, c, spec.kernel[0], spec.kernel[1]],
            bound,
            rng,
        ));
        let bias = params.len();
        params.push(Param::uniform(
            format!("{prefix}.bias"),
            vec![spec.out_channels],
            bound,
            rng,
        ));
        Some(Self {
            c,
            h,
            w,
            o: spec.out_channels,
            kh: spec.kernel[0],
            kw: spec.kernel[1],
            sh: spec.stride[0],
            sw: spec.stride[1],
            ph: spec.padding[0],
            pw: spec.padding[1],
            ho,
            wo,
            weight,
            bias,
            cols: Vec::new(),
            tmp: Vec::new(),
            fwd_n: 0,
        })
    }

    fn k(&self) -> usize {
        self.c * self.kh * self.kw
    }

    pub(crate) fn in_len(&self) -> usize {
        self.c * self.h * self.w
    }

    pub(crate) fn out_len(&self) -> usize {
        self.o * self.ho * self.wo
    }

    /// Multiply-adds of one forward for one sample.
    pub(crate) fn macs(&self) -> usize {
        self.ho * self.wo * self.k() * self.o
    }

    fn reserve(&mut self, n: usize) {
        let cols = n * self.ho * self.wo;
        if self.cols.len() < cols * self.k() {
            self.cols.resize(cols * self.k(), 0.0);
        }
        if self.tmp.len() < cols * self.o {
            self.tmp.resize(cols * self.o, 0.0);
        }
    }

    /// Output columns `[lo, hi)` whose input column `ox*sw + kj - pw` lies
    /// inside the image (the others read zero padding).
    fn valid_columns(&self, kj: usize) -> (usize, usize) {
        let (sw, pw, w, wo) = (self.sw, self.pw, self.w, self.wo);
        let lo = if kj >= pw { 0 } else { (pw - kj).div_ceil(sw) };
        let hi = if w + pw > kj {
            ((w + pw - kj - 1) / sw + 1).min(wo)
        } else {
            0
        };
        (lo.min(hi), hi)
    }

    /// Input row of output row `oy` at kernel row `ki`, if inside the image.
    fn input_row(&self, oy: usize, ki: usize) -> Option<usize> {
        (oy * self.sh + ki)
            .checked_sub(self.ph)
            .filter(|&iy| iy < self.h)
    }

    fn im2col(&mut self, x: &[f32], n: usize) {
        let p = self.ho * self.wo;
        let row_len = n * p;
        let (plane, in_len, wo, sw) = (self.h * self.w, self.in_len(), self.wo, self.sw);
        let mut cols = std::mem::take(&mut self.cols);
        for ci in 0..self.c {
            for ki in 0..self.kh {
                for kj in 0..self.kw {
                    let r = (ci * self.kh + ki) * self.kw + kj;
                    let row = &mut cols[r * row_len..(r + 1) * row_len];
                    let (lo, hi) = self.valid_columns(kj);
                    for ni in 0..n {
                        let xc = &x[ni * in_len + ci * plane..ni * in_len + (ci + 1) * plane];
                        for oy in 0..self.ho {
                            let dst = &mut row[ni * p + oy * wo..ni * p + (oy + 1) * wo];
                            let Some(iy) = self.input_row(oy, ki) else {
                                dst.fill(0.0);
                                continue;
                            };
                            dst[..lo].fill(0.0);
                            dst[hi..].fill(0.0);
                            if lo < hi {
                                // ix = ox*sw + kj - pw >= 0 for ox >= lo.
                                let first = lo * sw + kj - self.pw;
                                let src = &xc[iy * self.w + first..];
                                if sw == 1 {
                                    dst[lo..hi].copy_from_slice(&src[..hi - lo]);
                                } else {
                                    let src = &src[..(hi - lo - 1) * sw + 1];
                                    for (i, d) in dst[lo..hi].iter_mut().enumerate() {
                                        *d = src[i * sw];
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        self.cols = cols;
    }

    /// `dx [n, c, h, w] = col2im(cols)` for the first `n` frames of `cols`
    /// (whose rows are `row_len` long).
    fn col2im(&self, dx: &mut [f32], n: usize, row_len: usize) {
        let p = self.ho * self.wo;
        let (plane, in_len, wo, sw) = (self.h * self.w, self.in_len(), self.wo, self.sw);
        dx[..n * in_len].fill(0.0);
        for ci in 0..self.c {
            for ki in 0..self.kh {
                for kj in 0..self.kw {
                    let r = (ci * self.kh + ki) * self.kw + kj;
                    let row = &self.cols[r * row_len..r * row_len + n * p];
                    let (lo, hi) = self.valid_columns(kj);
                    if lo >= hi {
                        continue;
                    }
                    let first = lo * sw + kj - self.pw;
                    for ni in 0..n {
                        let xc = &mut dx[ni * in_len + ci * plane..ni * in_len + (ci + 1) * plane];
                        for oy in 0..self.ho {
                            let Some(iy) = self.input_row(oy, ki) else {
                                continue;
                            };
                            let src = &row[ni * p + oy * wo + lo..ni * p + oy * wo + hi];
                            let dst = &mut xc[iy * self.w + first..];
                            if sw == 1 {
                                for (d, s) in dst.iter_mut().zip(src) {
                                    *d += s;
                                }
                            } else {
                                let dst = &mut dst[..(src.len() - 1) * sw + 1];
                                for (i, v) in src.iter().enumerate() {
                                    dst[i * sw] += v;
                                }
                            }
                        }
                    }
                }
            }
        }
    }

    /// `y [n, o, ho, wo]` from `x [n, c, h, w]`, ReLU applied when `relu`;
    /// keeps `cols` for backward.
    pub(crate) fn forward(
        &mut self,
        params: &[Param],
        x: &[f32],
        n: usize,
        y: &mut [f32],
        relu: bool,
        threads: usize,
    ) {
        self.reserve(n);
        span("conv im2col", || self.im2col(x, n));
        self.fwd_n = n;
        let (k, p, o) = (self.k(), self.ho * self.wo, self.o);
        let np = n * p;
        span("conv gemm fwd (W cols)", || {
            gemm(
                &mut self.tmp[..o * np],
                0,
                false,
                Op::n(&params[self.weight].value),
                Op::n(&self.cols[..k * np]),
                o,
                k,
                np,
                threads,
            );
        });
        let bias = &params[self.bias].value;
        let tmp = &self.tmp;
        span("conv bias+relu scatter", || {
            for (oi, &b) in bias.iter().enumerate() {
                let t_row = &tmp[oi * np..(oi + 1) * np];
                for (ni, src) in t_row.chunks_exact(p).enumerate() {
                    let dst = &mut y[(ni * o + oi) * p..(ni * o + oi + 1) * p];
                    if relu {
                        for (d, s) in dst.iter_mut().zip(src) {
                            *d = (s + b).max(0.0);
                        }
                    } else {
                        for (d, s) in dst.iter_mut().zip(src) {
                            *d = s + b;
                        }
                    }
                }
            }
        });
    }

    /// Backward of the first `n` frames of the latest forward (`n` at most the
    /// forward's). `relu_out`: the forward's ReLU output `y` when the ReLU was
    /// fused (masks `dy`). Overwrites the parameter gradients; writes `dx`
    /// when given (then overwrites the forward's `cols`).
    pub(crate) fn backward(
        &mut self,
        params: &mut [Param],
        dy: &[f32],
        n: usize,
        relu_out: Option<&[f32]>,
        dx: Option<&mut [f32]>,
        threads: usize,
    ) {
        let (k, p, o) = (self.k(), self.ho * self.wo, self.o);
        let np = n * p;
        let row_len = self.fwd_n * p;
        let tmp = &mut self.tmp;
        span("conv gather dy (+relu mask)", || {
            for oi in 0..o {
                let t_row = &mut tmp[oi * np..(oi + 1) * np];
                for (ni, dst) in t_row.chunks_exact_mut(p).enumerate() {
                    let at = (ni * o + oi) * p;
                    let src = &dy[at..at + p];
                    match relu_out {
                        Some(y) => {
                            for ((d, s), y) in dst.iter_mut().zip(src).zip(&y[at..at + p]) {
                                *d = if *y > 0.0 { *s } else { 0.0 };
                            }
                        }
                        None => dst.copy_from_slice(src),
                    }
                }
            }
        });
        let cols_t = Op {
            data: &self.cols[..],
            transposed: true,
            stride: row_len,
        };
        span("conv gemm dW (dT cols^T)", || {
            gemm(
                &mut params[self.weight].grad,
                0,
                false,
                Op::n(&self.tmp[..o * np]),
                cols_t,
                o,
                np,
                k,
                threads,
            );
        });
        let db = &mut params[self.bias].grad;
        for (g, row) in db.iter_mut().zip(self.tmp[..o * np].chunks_exact(np)) {
            *g = row.iter().sum();
        }
        if let Some(dx) = dx {
            span("conv gemm dcols (W^T dT)", || {
                gemm(
                    &mut self.cols[..],
                    row_len,
                    false,
                    Op::t(&params[self.weight].value),
                    Op::n(&self.tmp[..o * np]),
                    k,
                    o,
                    np,
                    threads,
                );
            });
            span("conv col2im", || self.col2im(dx, n, row_len));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{check_grads, random_vec};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn check(spec: ConvSpec, in_shape: (usize, usize, usize), n: usize) {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut params = Vec::new();
        let mut layer = Conv2d::new(&mut params, "conv", in_shape, &spec, &mut rng).unwrap();
        let x = random_vec(&mut rng, n * layer.in_len());
        let w_out = random_vec(&mut rng, n * layer.out_len());
        let mut y = vec![0.0; n * layer.out_len()];
        layer.forward(&params, &x, n, &mut y, false, 1);
        let mut dx = vec![0.0; x.len()];
        layer.backward(&mut params, &w_out, n, None, Some(&mut dx), 1);
        let proto = layer.clone();
        let out_len = layer.out_len();
        check_grads(&params, &x, &dx, &w_out, |p, x| {
            let mut l = proto.clone();
            let mut y = vec![0.0; n * out_len];
            l.forward(p, x, n, &mut y, false, 1);
            y
        });
    }

    #[test]
    fn backward_matches_finite_differences_square() {
        check(
            ConvSpec {
                out_channels: 3,
                kernel: [3, 3],
                stride: [1, 1],
                padding: [1, 1],
            },
            (2, 5, 6),
            2,
        );
    }

    #[test]
    fn backward_matches_finite_differences_per_axis_stride_padding() {
        check(
            ConvSpec {
                out_channels: 2,
                kernel: [3, 2],
                stride: [2, 3],
                padding: [1, 0],
            },
            (2, 7, 8),
            2,
        );
    }

    #[test]
    fn forward_matches_direct_convolution() {
        let spec = ConvSpec {
            out_channels: 2,
            kernel: [2, 3],
            stride: [1, 2],
            padding: [1, 1],
        };
        let (c, h, w) = (2, 4, 5);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut params = Vec::new();
        let mut layer = Conv2d::new(&mut params, "c", (c, h, w), &spec, &mut rng).unwrap();
        let x = random_vec(&mut rng, c * h * w);
        let mut y = vec![0.0; layer.out_len()];
        layer.forward(&params, &x, 1, &mut y, false, 1);
        let (ho, wo) = spec.output_size(h, w).unwrap();
        assert_eq!((ho, wo), (5, 3));
        let wt = &params[0].value;
        for o in 0..2 {
            for oy in 0..ho {
                for ox in 0..wo {
                    let mut s = f64::from(params[1].value[o]);
                    for ci in 0..c {
                        for ki in 0..2 {
                            for kj in 0..3 {
                                let iy = (oy + ki) as isize - 1;
                                let ix = (ox * 2 + kj) as isize - 1;
                                if iy >= 0 && iy < h as isize && ix >= 0 && ix < w as isize {
                                    s += f64::from(wt[((o * c + ci) * 2 + ki) * 3 + kj])
                                        * f64::from(x[(ci * h + iy as usize) * w + ix as usize]);
                                }
                            }
                        }
                    }
                    let got = y[(o * ho + oy) * wo + ox];
                    assert!((f64::from(got) - s).abs() < 1e-5);
                }
            }
        }
    }

    #[test]
    fn output_size_rejects_oversized_kernels() {
        let s = ConvSpec {
            out_channels: 1,
            kernel: [16, 9],
            stride: [3, 9],
            padding: [0, 0],
        };
        assert_eq!(s.output_size(16, 180), Some((1, 20)));
        assert_eq!(s.output_size(1, 20), None);
    }
}

#[cfg(test)]
mod perf {
    use super::*;
    use crate::prof::thread_cpu_s;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// im2col / col2im CPU time per layer of the reference CNN at 96 frames:
    /// `cargo test -p gasnav-sac --lib conv::perf -- --ignored --nocapture`.
    #[test]
    #[ignore = "timing probe, not a test"]
    fn im2col_col2im() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let layers = [
            ("conv0", (2, 16, 180), [3, 3], [1, 0], 16),
            ("conv1", (16, 6, 60), [2, 2], [1, 1], 32),
            ("conv2", (32, 3, 30), [1, 1], [1, 1], 32),
        ];
        let n = 96;
        for (name, shape, stride, padding, o) in layers {
            let spec = ConvSpec {
                out_channels: o,
                kernel: [3, 3],
                stride,
                padding,
            };
            let mut params = Vec::new();
            let mut l = Conv2d::new(&mut params, "c", shape, &spec, &mut rng).unwrap();
            let x: Vec<f32> = (0..n * l.in_len()).map(|i| (i % 17) as f32).collect();
            let mut dx = vec![0.0; x.len()];
            l.reserve(n);
            let reps = 30;
            let t0 = thread_cpu_s();
            for _ in 0..reps {
                l.im2col(&x, n);
            }
            let t1 = thread_cpu_s();
            let row_len = n * l.ho * l.wo;
            for _ in 0..reps {
                l.col2im(&mut dx, n, row_len);
            }
            let t2 = thread_cpu_s();
            let mb = (l.k() * row_len * 4) as f64 / 1e6;
            eprintln!(
                "{name}: cols {mb:.1} MB, im2col {:.3} ms, col2im {:.3} ms",
                (t1 - t0) * 1e3 / f64::from(reps),
                (t2 - t1) * 1e3 / f64::from(reps)
            );
        }
    }
}
