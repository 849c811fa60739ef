//! Finite-difference gradient checks shared by the layer tests.

use crate::param::Param;
use rand::Rng;

pub(crate) fn random_vec(rng: &mut impl Rng, n: usize) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect()
}

/// Loss `L = sum_i w_i y_i` evaluated in f64.
fn loss(y: &[f32], w: &[f32]) -> f64 {
    y.iter()
        .zip(w)
        .map(|(a, b)| f64::from(*a) * f64::from(*b))
        .sum()
}

/// Central differences with step 1e-2 in f32 against analytic gradients.
///
/// Tolerance: the layers are smooth (or piecewise linear away from kinks),
/// so the central-difference truncation error is O(h^2) ~ 1e-4 relative; f32
/// rounding of a loss of magnitude ~10 over 2h = 2e-2 adds ~1e-4 absolute.
/// We accept `|fd - an| <= 2e-3 + 2e-2 * |fd|`.
pub(crate) fn check_grads(
    params: &[Param],
    x: &[f32],
    dx: &[f32],
    w_out: &[f32],
    forward: impl Fn(&[Param], &[f32]) -> Vec<f32>,
) {
    let h = 1e-2f32;
    let tol = |fd: f64, an: f64| (fd - an).abs() <= 2e-3 + 2e-2 * fd.abs();
    let mut xs = x.to_vec();
    for i in 0..x.len() {
        xs[i] = x[i] + h;
        let lp = loss(&forward(params, &xs), w_out);
        xs[i] = x[i] - h;
        let lm = loss(&forward(params, &xs), w_out);
        xs[i] = x[i];
        let fd = (lp - lm) / (2.0 * f64::from(h));
        assert!(
            tol(fd, f64::from(dx[i])),
            "dx[{i}]: fd {fd} vs analytic {}",
            dx[i]
        );
    }
    let mut ps = params.to_vec();
    for (pi, p) in params.iter().enumerate() {
        for i in 0..p.value.len() {
            let v = p.value[i];
            ps[pi].value[i] = v + h;
            let lp = loss(&forward(&ps, x), w_out);
            ps[pi].value[i] = v - h;
            let lm = loss(&forward(&ps, x), w_out);
            ps[pi].value[i] = v;
            let fd = (lp - lm) / (2.0 * f64::from(h));
            assert!(
                tol(fd, f64::from(p.grad[i])),
                "{}[{i}]: fd {fd} vs analytic {}",
                p.name,
                p.grad[i]
            );
        }
    }
}
