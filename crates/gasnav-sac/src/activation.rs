//! Element-wise activations and the softmax policy head.
//!
//! `log_softmax(z)_j = z_j - max(z) - ln(sum_a exp(z_a - max(z)))`: the
//! shift by the maximum keeps every exponent `<= 0`, so probabilities and
//! log-probabilities stay finite for any finite logits.

/// In place `x = max(x, 0)`.
pub(crate) fn relu_inplace(x: &mut [f32]) {
    for v in x {
        *v = v.max(0.0);
    }
}

/// `dx = dy * [y > 0]` in place on `dy`, given the ReLU output `y`.
pub(crate) fn relu_backward_inplace(dy: &mut [f32], y: &[f32]) {
    for (d, &o) in dy.iter_mut().zip(y) {
        if o <= 0.0 {
            *d = 0.0;
        }
    }
}

/// Row-wise log-softmax of `logits` (`rows x n`) into `log_probs`.
///
/// Probabilities are `exp(log_probs)`; each row of them sums to 1 up to rounding.
/// `logits` and `log_probs` must have the same length, a multiple of `n`.
pub fn log_softmax_rows(logits: &[f32], n: usize, log_probs: &mut [f32]) {
    if n == 0 {
        return;
    }
    for (z, out) in logits.chunks_exact(n).zip(log_probs.chunks_exact_mut(n)) {
        let max = z.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let sum: f32 = z.iter().map(|&v| (v - max).exp()).sum();
        let lse = max + sum.ln();
        for (o, &v) in out.iter_mut().zip(z) {
            *o = v - lse;
        }
    }
}

/// Row-wise softmax of `logits` (`rows x n`) into `probs`.
pub fn softmax_rows(logits: &[f32], n: usize, probs: &mut [f32]) {
    log_softmax_rows(logits, n, probs);
    for p in probs.iter_mut() {
        *p = p.exp();
    }
}

/// Reference for the actor gradient in `sac.rs` (tested against finite differences).
///
/// Gradient through softmax: given `p = softmax(z)` and `g = dL/dp`,
/// writes `dL/dz_j = p_j (g_j - sum_a p_a g_a)` into `g` (one row of `n`).
#[cfg(test)]
pub(crate) fn softmax_backward_row(p: &[f32], g: &mut [f32]) {
    let dot: f32 = p.iter().zip(g.iter()).map(|(a, b)| a * b).sum();
    for (gj, &pj) in g.iter_mut().zip(p) {
        *gj = pj * (*gj - dot);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        // Fixed seed: the same cases every run (default case count).
        #![proptest_config(ProptestConfig {
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a5_0006),
            ..ProptestConfig::default()
        })]

        #[test]
        fn softmax_sums_to_one_and_logs_are_finite(z in proptest::collection::vec(-1.0e30f32..1.0e30, 1..8)) {
            let n = z.len();
            let mut lp = vec![0.0; n];
            log_softmax_rows(&z, n, &mut lp);
            prop_assert!(lp.iter().all(|v| v.is_finite() || *v == f32::NEG_INFINITY));
            let s: f32 = lp.iter().map(|v| v.exp()).sum();
            prop_assert!((s - 1.0).abs() < 1e-5, "sum {}", s);
            prop_assert!(lp.iter().all(|&v| v <= 1e-6));
        }
    }

    #[test]
    fn extreme_logits_stay_finite() {
        let z = [1.0e4f32, -1.0e4, 0.0, 3.0e38];
        let mut lp = [0.0; 4];
        log_softmax_rows(&z, 4, &mut lp);
        // The largest logit gets log-prob 0 exactly; others are very negative but finite.
        assert_eq!(lp[3], 0.0);
        assert!(lp.iter().all(|v| v.is_finite()));
        let mut p = [0.0; 4];
        softmax_rows(&z, 4, &mut p);
        assert!((p.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn softmax_backward_matches_finite_differences() {
        let z = [0.3f64, -1.2, 2.0, 0.5];
        let w = [0.7f64, -0.4, 1.3, 0.2]; // L = sum w_j p_j
        let f = |z: &[f64]| {
            let m = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let s: f64 = z.iter().map(|v| (v - m).exp()).sum();
            z.iter()
                .zip(&w)
                .map(|(v, wj)| wj * (v - m).exp() / s)
                .sum::<f64>()
        };
        let zf: Vec<f32> = z.iter().map(|&v| v as f32).collect();
        let mut p = [0.0f32; 4];
        softmax_rows(&zf, 4, &mut p);
        let mut g: Vec<f32> = w.iter().map(|&v| v as f32).collect();
        softmax_backward_row(&p, &mut g);
        for j in 0..4 {
            let h = 1e-6;
            let mut zp = z;
            zp[j] += h;
            let mut zm = z;
            zm[j] -= h;
            let fd = (f(&zp) - f(&zm)) / (2.0 * h);
            assert!((fd - f64::from(g[j])).abs() < 1e-5, "{j}: {fd} vs {}", g[j]);
        }
    }
}
