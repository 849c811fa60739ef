//! Thin row-major wrapper over faer's matrix multiply.
//!
//! All our tensors are row-major `f32` slices. `gemm` computes
//! `C (m x n) [+]= op(A) (m x k) * op(B) (k x n)` where `op(A)` is `A` stored
//! `m x k` (or its transpose stored `k x m` when `ta`), likewise for `B`.

use faer::{Accum, MatMut, MatRef, Par};

/// Row-major operand: data, whether it is stored transposed, and its row stride.
#[derive(Clone, Copy)]
pub(crate) struct Op<'a> {
    pub(crate) data: &'a [f32],
    pub(crate) transposed: bool,
    /// Distance between consecutive stored rows (0 = dense).
    pub(crate) stride: usize,
}

impl<'a> Op<'a> {
    pub(crate) fn n(data: &'a [f32]) -> Self {
        Self {
            data,
            transposed: false,
            stride: 0,
        }
    }
    pub(crate) fn t(data: &'a [f32]) -> Self {
        Self {
            data,
            transposed: true,
            stride: 0,
        }
    }
    pub(crate) fn strided(data: &'a [f32], stride: usize) -> Self {
        Self {
            data,
            transposed: false,
            stride,
        }
    }

    /// Element `(i, j)` of the logical `rows x cols` matrix.
    #[inline]
    fn at(&self, i: usize, j: usize, rows: usize, cols: usize) -> f32 {
        let (r, c, sc) = if self.transposed {
            (j, i, rows)
        } else {
            (i, j, cols)
        };
        let stride = if self.stride == 0 { sc } else { self.stride };
        self.data[r * stride + c]
    }

    /// View as the logical `rows x cols` matrix.
    fn view(&self, rows: usize, cols: usize) -> MatRef<'a, f32> {
        let (sr, sc) = if self.transposed {
            (cols, rows)
        } else {
            (rows, cols)
        };
        let stride = if self.stride == 0 { sc } else { self.stride };
        let needed = if sr == 0 { 0 } else { (sr - 1) * stride + sc };
        // faer 0.24.4's `from_row_major_slice_with_stride` builds a column-major
        // view; a row-major matrix is the transpose of a column-major one.
        let m = MatRef::from_column_major_slice_with_stride(&self.data[..needed], sc, sr, stride)
            .transpose();
        if self.transposed { m.transpose() } else { m }
    }
}

/// Products up to this many multiply-adds use a plain loop: faer's dispatch
/// costs more than the arithmetic there.
const SMALL_MACS: usize = 4096;

/// Sizes below this many multiply-adds run sequentially even when threads are allowed.
const PAR_THRESHOLD_MACS: usize = 1 << 22;

/// `c (m x n, row stride ldc or n) = [c +] alpha * op(a) op(b)`.
#[expect(clippy::too_many_arguments, reason = "BLAS-style signature")]
pub(crate) fn gemm(
    c: &mut [f32],
    ldc: usize,
    accumulate: bool,
    a: Op<'_>,
    b: Op<'_>,
    m: usize,
    k: usize,
    n: usize,
    threads: usize,
) {
    if m == 0 || n == 0 {
        return;
    }
    let ldc = if ldc == 0 { n } else { ldc };
    if m * n * k <= SMALL_MACS {
        for i in 0..m {
            for j in 0..n {
                let mut acc = 0.0f32;
                for p in 0..k {
                    acc += a.at(i, p, m, k) * b.at(p, j, k, n);
                }
                let d = &mut c[i * ldc + j];
                *d = if accumulate { *d + acc } else { acc };
            }
        }
        return;
    }
    let needed = (m - 1) * ldc + n;
    let dst = MatMut::from_column_major_slice_with_stride_mut(&mut c[..needed], n, m, ldc)
        .transpose_mut();
    if k == 0 {
        if !accumulate {
            let mut dst = dst;
            dst.fill(0.0);
        }
        return;
    }
    let par = if threads > 1 && m * n * k >= PAR_THRESHOLD_MACS {
        Par::rayon(threads)
    } else {
        Par::Seq
    };
    let acc = if accumulate {
        Accum::Add
    } else {
        Accum::Replace
    };
    faer::linalg::matmul::matmul(dst, acc, a.view(m, k), b.view(k, n), 1.0f32, par);
}

/// Matrix times a few vectors in one pass over the matrix (memory-bound
/// inference): `out[q, r] (+)= sum_j w[r, j] xs[q, j]` for the `rows x cols`
/// row-major `w` and the `nq` vectors `xs [nq, cols]`, `out [nq, rows]`.
/// Each weight row is read once for all vectors, with the widest SIMD the
/// CPU has (AVX2 + FMA here, dispatched at run time by `pulp`); the
/// summation order depends on that width only, so a machine always gives
/// the same bits.
pub(crate) fn gemv_many(
    out: &mut [f32],
    accumulate: bool,
    w: &[f32],
    rows: usize,
    cols: usize,
    xs: &[f32],
    nq: usize,
) {
    if cols == 0 {
        if !accumulate {
            out[..nq * rows].fill(0.0);
        }
        return;
    }
    pulp::Arch::new().dispatch(GemvMany {
        out,
        accumulate,
        w,
        rows,
        cols,
        xs,
        nq,
    });
}

struct GemvMany<'a> {
    out: &'a mut [f32],
    accumulate: bool,
    w: &'a [f32],
    rows: usize,
    cols: usize,
    xs: &'a [f32],
    nq: usize,
}

impl pulp::WithSimd for GemvMany<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Self::Output {
        let Self {
            out,
            accumulate,
            w,
            rows,
            cols,
            xs,
            nq,
        } = self;
        for (r, row) in w[..rows * cols].chunks_exact(cols).enumerate() {
            let (rh, rt) = S::as_simd_f32s(row);
            for q in 0..nq {
                let (xh, xt) = S::as_simd_f32s(&xs[q * cols..(q + 1) * cols]);
                // Four independent accumulators hide the FMA latency.
                let mut acc = [simd.splat_f32s(0.0); 4];
                let (r4, r1) = rh.split_at(rh.len() / 4 * 4);
                let (x4, x1) = xh.split_at(r4.len());
                for (wc, xc) in r4.chunks_exact(4).zip(x4.chunks_exact(4)) {
                    for l in 0..4 {
                        acc[l] = simd.mul_add_f32s(wc[l], xc[l], acc[l]);
                    }
                }
                for (wv, xv) in r1.iter().zip(x1) {
                    acc[0] = simd.mul_add_f32s(*wv, *xv, acc[0]);
                }
                let v = simd.add_f32s(simd.add_f32s(acc[0], acc[1]), simd.add_f32s(acc[2], acc[3]));
                let mut sum = simd.reduce_sum_f32s(v);
                for (a, b) in rt.iter().zip(xt) {
                    sum = a.mul_add(*b, sum);
                }
                let d = &mut out[q * rows + r];
                *d = if accumulate { *d + sum } else { sum };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(a: &[f32], b: &[f32], m: usize, k: usize, n: usize) -> Vec<f32> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                for p in 0..k {
                    c[i * n + j] += a[i * k + p] * b[p * n + j];
                }
            }
        }
        c
    }

    fn transpose(x: &[f32], r: usize, c: usize) -> Vec<f32> {
        let mut t = vec![0.0; r * c];
        for i in 0..r {
            for j in 0..c {
                t[j * r + i] = x[i * c + j];
            }
        }
        t
    }

    #[test]
    fn all_transpose_combinations_match_naive() {
        let (m, k, n) = (5, 7, 3);
        let a: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.11).cos()).collect();
        let want = naive(&a, &b, m, k, n);
        let at = transpose(&a, m, k);
        let bt = transpose(&b, k, n);
        for (oa, ob) in [
            (Op::n(&a), Op::n(&b)),
            (Op::t(&at), Op::n(&b)),
            (Op::n(&a), Op::t(&bt)),
            (Op::t(&at), Op::t(&bt)),
        ] {
            let mut c = vec![1.0; m * n];
            gemm(&mut c, 0, false, oa, ob, m, k, n, 1);
            for (x, y) in c.iter().zip(&want) {
                assert!((x - y).abs() < 1e-5);
            }
            gemm(&mut c, 0, true, oa, ob, m, k, n, 1);
            for (x, y) in c.iter().zip(&want) {
                assert!((x - 2.0 * y).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn large_products_match_naive() {
        let (m, k, n) = (33, 40, 17);
        let a: Vec<f32> = (0..m * k).map(|i| (i as f32 * 0.37).sin()).collect();
        let b: Vec<f32> = (0..k * n).map(|i| (i as f32 * 0.11).cos()).collect();
        let want = naive(&a, &b, m, k, n);
        let bt = transpose(&b, k, n);
        let mut c = vec![0.0; m * n];
        gemm(&mut c, 0, false, Op::n(&a), Op::t(&bt), m, k, n, 2);
        for (x, y) in c.iter().zip(&want) {
            assert!((x - y).abs() < 1e-4);
        }
    }

    #[test]
    fn gemv_many_matches_naive() {
        let (rows, cols) = (13, 21);
        let w: Vec<f32> = (0..rows * cols).map(|i| (i as f32 * 0.37).sin()).collect();
        let xs: Vec<f32> = (0..3 * cols).map(|i| (i as f32 * 0.11).cos()).collect();
        let mut out = vec![1.0; 3 * rows];
        gemv_many(&mut out, false, &w, rows, cols, &xs, 3);
        for q in 0..3 {
            let want = naive(&w, &xs[q * cols..(q + 1) * cols], rows, cols, 1);
            for r in 0..rows {
                assert!((out[q * rows + r] - want[r]).abs() < 1e-5);
            }
        }
        let before = out.clone();
        gemv_many(&mut out, true, &w, rows, cols, &xs, 3);
        for (a, b) in out.iter().zip(&before) {
            assert!((a - 2.0 * b).abs() < 1e-5);
        }
    }

    #[test]
    fn strided_operands() {
        // A is rows 0,2,4 of a 6x4 matrix viewed with stride 8.
        let big: Vec<f32> = (0..24).map(|i| i as f32).collect();
        let a: Vec<f32> = [0usize, 2, 4]
            .iter()
            .flat_map(|&r| big[r * 4..r * 4 + 4].to_vec())
            .collect();
        let b: Vec<f32> = (0..8).map(|i| i as f32 * 0.5).collect();
        let want = naive(&a, &b, 3, 4, 2);
        let mut c = vec![0.0; 3 * 5];
        gemm(
            &mut c,
            5,
            false,
            Op::strided(&big, 8),
            Op::n(&b),
            3,
            4,
            2,
            1,
        );
        for i in 0..3 {
            for j in 0..2 {
                assert!((c[i * 5 + j] - want[i * 2 + j]).abs() < 1e-4);
            }
        }
    }
}

#[cfg(test)]
mod perf {
    use super::*;

    /// Batch-1 inference shapes of the paper preset, faer vs `gemv_many`, CPU time:
    /// `cargo test -p gasnav-sac --lib gemv_shapes -- --ignored --nocapture`.
    #[test]
    #[ignore = "timing probe, not a test"]
    fn gemv_shapes() {
        eprintln!("pulp arch: {:?}", pulp::Arch::new());
        for &(rows, cols, nq) in &[
            (4096, 640, 1),
            (4096, 1024, 1),
            (4096, 1024, 2),
            (512, 1024, 1),
        ] {
            let w: Vec<f32> = (0..rows * cols).map(|i| (i % 13) as f32 * 0.01).collect();
            let x = vec![0.5f32; nq * cols];
            let mut out = vec![0.0f32; nq * rows];
            let reps = 50;
            let cpu = crate::prof::thread_cpu_s;
            let t0 = cpu();
            for _ in 0..reps {
                gemm(&mut out, 0, false, Op::n(&x), Op::t(&w), nq, cols, rows, 1);
            }
            let faer = (cpu() - t0) / f64::from(reps);
            let t0 = cpu();
            let w0 = std::time::Instant::now();
            for _ in 0..reps {
                gemv_many(&mut out, false, &w, rows, cols, &x, nq);
            }
            let own = (cpu() - t0) / f64::from(reps);
            eprintln!(
                "  gemv_many wall {:.3} ms",
                w0.elapsed().as_secs_f64() * 1e3 / f64::from(reps)
            );
            let t0 = cpu();
            for _ in 0..reps {
                gemm(&mut out, 0, false, Op::n(&w), Op::t(&x), rows, cols, nq, 1);
            }
            let faer_t = (cpu() - t0) / f64::from(reps);
            eprintln!("  faer W X^T: {:.3} ms", faer_t * 1e3);
            let gb = (rows * cols * 4) as f64 / 1e9;
            eprintln!(
                "{rows}x{cols} x {nq} vectors: faer {:.3} ms ({:.1} GB/s), gemv_many {:.3} ms ({:.1} GB/s)",
                faer * 1e3,
                gb / faer,
                own * 1e3,
                gb / own
            );
        }
    }

    /// The update's GEMM shapes (as the layers call them), CPU time, one thread:
    /// `cargo test -p gasnav-sac --lib gemm_shapes -- --ignored --nocapture`.
    #[test]
    #[ignore = "timing probe, not a test"]
    fn gemm_shapes() {
        // (what, m, k, n, A transposed, B transposed)
        let shapes = [
            ("lstm proj x W_ih^T", 96, 2880, 512, false, true),
            ("lstm dW_ih = dG^T x", 512, 96, 2880, true, false),
            ("lstm dx = dG W_ih", 96, 512, 2880, false, false),
            ("conv2 fwd W cols", 32, 288, 8640, false, false),
            ("conv2 dW = dT cols^T", 32, 8640, 288, false, true),
            ("conv2 dcols = W^T dT", 288, 32, 8640, true, false),
            ("conv1 fwd W cols", 32, 144, 8640, false, false),
            ("conv0 fwd W cols", 16, 18, 34560, false, false),
        ];
        let cpu = crate::prof::thread_cpu_s;
        for &(what, m, k, n, ta, tb) in &shapes {
            let a = vec![0.5f32; m * k];
            let b = vec![0.25f32; k * n];
            let mut c = vec![0.0f32; m * n];
            let oa = if ta { Op::t(&a) } else { Op::n(&a) };
            let ob = if tb { Op::t(&b) } else { Op::n(&b) };
            gemm(&mut c, 0, false, oa, ob, m, k, n, 1);
            let reps = 40;
            let t0 = cpu();
            for _ in 0..reps {
                gemm(&mut c, 0, false, oa, ob, m, k, n, 1);
            }
            let dt = (cpu() - t0) / f64::from(reps);
            eprintln!(
                "| {what} | {m}x{k}x{n} | {:.2} ms | {:.1} GFLOP/s |",
                dt * 1e3,
                2.0 * (m * k * n) as f64 / dt / 1e9
            );
        }
    }
}
