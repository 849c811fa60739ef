//! Adam (Kingma & Ba 2015) with bias correction, optional global-norm clipping.
//!
//! `m = b1 m + (1-b1) g`, `v = b2 v + (1-b2) g^2`,
//! `theta -= lr * (m / (1-b1^t)) / (sqrt(v / (1-b2^t)) + eps)`.

use crate::error::{Result, invalid};
use crate::param::Param;

/// Adam hyper-parameters (PyTorch defaults).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdamConfig {
    /// First-moment decay (dimensionless, PyTorch: 0.9).
    pub beta1: f32,
    /// Second-moment decay (dimensionless, PyTorch: 0.999).
    pub beta2: f32,
    /// Denominator guard (PyTorch: 1e-8).
    pub eps: f32,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }
}

impl AdamConfig {
    /// # Errors
    /// [`crate::SacError::InvalidConfig`] unless `0 <= beta < 1` and `eps > 0`.
    pub fn validate(&self) -> Result<()> {
        for (name, b) in [("adam.beta1", self.beta1), ("adam.beta2", self.beta2)] {
            if !(0.0..1.0).contains(&b) {
                return Err(invalid(name, format!("{b} not in [0, 1)")));
            }
        }
        if !(self.eps > 0.0 && self.eps.is_finite()) {
            return Err(invalid("adam.eps", "must be positive and finite"));
        }
        Ok(())
    }
}

/// One Adam step on every parameter (`step` is 1-based). If `max_grad_norm`
/// is given, gradients are first scaled so their global L2 norm is at most it
/// and the norm before clipping is returned (it is not computed otherwise).
pub(crate) fn adam_step(
    params: &mut [Param],
    lr: f32,
    cfg: &AdamConfig,
    step: u64,
    max_grad_norm: Option<f32>,
) -> Option<f32> {
    let norm = max_grad_norm.map(|_| {
        params
            .iter()
            .flat_map(|p| p.grad.iter())
            .map(|g| f64::from(*g) * f64::from(*g))
            .sum::<f64>()
            .sqrt() as f32
    });
    let scale = match (max_grad_norm, norm) {
        (Some(m), Some(norm)) if norm > m && norm > 0.0 => m / norm,
        _ => 1.0,
    };
    let t = step.min(i32::MAX as u64) as i32;
    let bc1 = 1.0 - cfg.beta1.powi(t);
    let bc2 = 1.0 - cfg.beta2.powi(t);
    let step_size = lr / bc1;
    let bc2_sqrt = bc2.sqrt();
    for p in params {
        if p.adam_m.len() != p.value.len() {
            p.adam_m = vec![0.0; p.value.len()];
            p.adam_v = vec![0.0; p.value.len()];
        }
        for (((w, g), m), v) in p
            .value
            .iter_mut()
            .zip(&p.grad)
            .zip(p.adam_m.iter_mut())
            .zip(p.adam_v.iter_mut())
        {
            let g = g * scale;
            *m = cfg.beta1 * *m + (1.0 - cfg.beta1) * g;
            *v = cfg.beta2 * *v + (1.0 - cfg.beta2) * g * g;
            *w -= step_size * *m / (v.sqrt() / bc2_sqrt + cfg.eps);
        }
    }
    norm
}

/// Adam state of one scalar (the entropy temperature's `log alpha`).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub(crate) struct ScalarAdam {
    pub(crate) m: f32,
    pub(crate) v: f32,
}

impl ScalarAdam {
    pub(crate) fn step(&mut self, x: &mut f32, g: f32, lr: f32, cfg: &AdamConfig, step: u64) {
        let t = step.min(i32::MAX as u64) as i32;
        self.m = cfg.beta1 * self.m + (1.0 - cfg.beta1) * g;
        self.v = cfg.beta2 * self.v + (1.0 - cfg.beta2) * g * g;
        let mh = self.m / (1.0 - cfg.beta1.powi(t));
        let vh = self.v / (1.0 - cfg.beta2.powi(t));
        *x -= lr * mh / (vh.sqrt() + cfg.eps);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn first_step_moves_by_lr_against_the_gradient_sign() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut p = vec![Param::uniform("w".into(), vec![3], 0.0, &mut rng)];
        p[0].grad = vec![2.0, -0.5, 0.0];
        adam_step(&mut p, 0.1, &AdamConfig::default(), 1, None);
        // Bias-corrected first step is lr * g / (|g| + eps') = lr * sign(g).
        assert!((p[0].value[0] + 0.1).abs() < 1e-5);
        assert!((p[0].value[1] - 0.1).abs() < 1e-5);
        assert_eq!(p[0].value[2], 0.0);
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut p = vec![Param::uniform("w".into(), vec![2], 1.0, &mut rng)];
        for t in 1..=2000 {
            let g: Vec<f32> = p[0].value.iter().map(|w| 2.0 * (w - 3.0)).collect();
            p[0].grad = g;
            adam_step(&mut p, 0.05, &AdamConfig::default(), t, Some(10.0));
        }
        assert!(p[0].value.iter().all(|w| (w - 3.0).abs() < 1e-2));
    }

    #[test]
    fn clipping_scales_to_the_max_norm() {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let mut p = vec![Param::uniform("w".into(), vec![2], 0.0, &mut rng)];
        p[0].grad = vec![3.0, 4.0];
        let n = adam_step(&mut p, 0.1, &AdamConfig::default(), 1, Some(1.0));
        assert!((n.unwrap() - 5.0).abs() < 1e-6);
        assert!((p[0].adam_m[0] - 0.1 * 0.6).abs() < 1e-6);
    }
}
