//! 2-D convolution by im2col + one GEMM over the whole batch.
//!
//! Input `x` `[n, c, h, w]`, weight `W` `[o, c, kh, kw]` (PyTorch
//! `Conv2d.weight`, seen as `[o, K]` with `K = c*kh*kw`), bias `[o]`, output
//! `y` `[n, o, ho, wo]` with `ho = (h + 2 ph - kh) / sh + 1` (likewise `wo`),
//! zero padding. Forward: `cols [n*ho*wo, K]` holds one receptive field per
//! row, `T = cols W^T` (`[n*ho*wo, o]`), `y[n, o, p] = T[n*P + p, o] + b[o]`.
//! Backward: `dW = dT^T cols`, `db = sum dT`, `dcols = dT W`, `dx = col2im(dcols)`.

use crate::gemm::{Op, gemm};
use crate::param::Param;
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
    cols: Vec<f32>,
    tmp: Vec<f32>,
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
        let rows = n * self.ho * self.wo;
        if self.cols.len() < rows * self.k() {
            self.cols.resize(rows * self.k(), 0.0);
        }
        if self.tmp.len() < rows * self.o {
            self.tmp.resize(rows * self.o, 0.0);
        }
    }

    fn im2col(&mut self, x: &[f32], n: usize) {
        let (k, p) = (self.k(), self.ho * self.wo);
        let plane = self.h * self.w;
        for ni in 0..n {
            let xs = &x[ni * self.in_len()..(ni + 1) * self.in_len()];
            for oy in 0..self.ho {
                for ox in 0..self.wo {
                    let row = ni * p + oy * self.wo + ox;
                    let dst = &mut self.cols[row * k..(row + 1) * k];
                    let mut idx = 0;
                    for ci in 0..self.c {
                        let xc = &xs[ci * plane..(ci + 1) * plane];
                        for ki in 0..self.kh {
                            let iy = (oy * self.sh + ki) as isize - self.ph as isize;
                            let row_ok = iy >= 0 && (iy as usize) < self.h;
                            for kj in 0..self.kw {
                                let ix = (ox * self.sw + kj) as isize - self.pw as isize;
                                dst[idx] = if row_ok && ix >= 0 && (ix as usize) < self.w {
                                    xc[iy as usize * self.w + ix as usize]
                                } else {
                                    0.0
                                };
                                idx += 1;
                            }
                        }
                    }
                }
            }
        }
    }

    fn col2im(&self, dx: &mut [f32], n: usize) {
        let (k, p) = (self.k(), self.ho * self.wo);
        let plane = self.h * self.w;
        dx[..n * self.in_len()].fill(0.0);
        for ni in 0..n {
            let xs = &mut dx[ni * self.in_len()..(ni + 1) * self.in_len()];
            for oy in 0..self.ho {
                for ox in 0..self.wo {
                    let row = ni * p + oy * self.wo + ox;
                    let src = &self.cols[row * k..(row + 1) * k];
                    let mut idx = 0;
                    for ci in 0..self.c {
                        for ki in 0..self.kh {
                            let iy = (oy * self.sh + ki) as isize - self.ph as isize;
                            let row_ok = iy >= 0 && (iy as usize) < self.h;
                            for kj in 0..self.kw {
                                let ix = (ox * self.sw + kj) as isize - self.pw as isize;
                                if row_ok && ix >= 0 && (ix as usize) < self.w {
                                    xs[ci * plane + iy as usize * self.w + ix as usize] += src[idx];
                                }
                                idx += 1;
                            }
                        }
                    }
                }
            }
        }
    }

    /// `y [n, o, ho, wo]` from `x [n, c, h, w]`; keeps `cols` for backward.
    pub(crate) fn forward(
        &mut self,
        params: &[Param],
        x: &[f32],
        n: usize,
        y: &mut [f32],
        threads: usize,
    ) {
        self.reserve(n);
        self.im2col(x, n);
        let (k, p, o) = (self.k(), self.ho * self.wo, self.o);
        let rows = n * p;
        gemm(
            &mut self.tmp[..rows * o],
            0,
            false,
            Op::n(&self.cols[..rows * k]),
            Op::t(&params[self.weight].value),
            rows,
            k,
            o,
            threads,
        );
        let bias = &params[self.bias].value;
        for ni in 0..n {
            let ys = &mut y[ni * o * p..(ni + 1) * o * p];
            let ts = &self.tmp[ni * p * o..(ni + 1) * p * o];
            for (oi, &b) in bias.iter().enumerate() {
                let yrow = &mut ys[oi * p..(oi + 1) * p];
                for (pi, v) in yrow.iter_mut().enumerate() {
                    *v = ts[pi * o + oi] + b;
                }
            }
        }
    }

    /// Overwrites the parameter gradients; writes `dx` when given. Must follow
    /// the matching `forward` (uses and then overwrites its `cols`).
    pub(crate) fn backward(
        &mut self,
        params: &mut [Param],
        dy: &[f32],
        n: usize,
        dx: Option<&mut [f32]>,
        threads: usize,
    ) {
        let (k, p, o) = (self.k(), self.ho * self.wo, self.o);
        let rows = n * p;
        for ni in 0..n {
            let ds = &dy[ni * o * p..(ni + 1) * o * p];
            let ts = &mut self.tmp[ni * p * o..(ni + 1) * p * o];
            for oi in 0..o {
                for pi in 0..p {
                    ts[pi * o + oi] = ds[oi * p + pi];
                }
            }
        }
        gemm(
            &mut params[self.weight].grad,
            0,
            false,
            Op::t(&self.tmp[..rows * o]),
            Op::n(&self.cols[..rows * k]),
            o,
            rows,
            k,
            threads,
        );
        let db = &mut params[self.bias].grad;
        db.fill(0.0);
        for row in self.tmp[..rows * o].chunks_exact(o) {
            for (g, d) in db.iter_mut().zip(row) {
                *g += d;
            }
        }
        if let Some(dx) = dx {
            gemm(
                &mut self.cols[..rows * k],
                0,
                false,
                Op::n(&self.tmp[..rows * o]),
                Op::n(&params[self.weight].value),
                rows,
                o,
                k,
                threads,
            );
            self.col2im(dx, n);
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
        layer.forward(&params, &x, n, &mut y, 1);
        let mut dx = vec![0.0; x.len()];
        layer.backward(&mut params, &w_out, n, Some(&mut dx), 1);
        let proto = layer.clone();
        let out_len = layer.out_len();
        check_grads(&params, &x, &dx, &w_out, |p, x| {
            let mut l = proto.clone();
            let mut y = vec![0.0; n * out_len];
            l.forward(p, x, n, &mut y, 1);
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
        layer.forward(&params, &x, 1, &mut y, 1);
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
