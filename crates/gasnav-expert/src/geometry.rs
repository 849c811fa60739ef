//! Small plane-geometry and sampling helpers shared by the experts.

use nalgebra::{Point2, Vector2};
use rand::Rng;

/// Wraps an angle to (-pi, pi], rad.
pub(crate) fn wrap_angle(angle_rad: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut a = angle_rad.rem_euclid(two_pi);
    if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

/// Unit vector at `angle_rad` from the x axis.
pub(crate) fn unit(angle_rad: f64) -> Vector2<f64> {
    Vector2::new(angle_rad.cos(), angle_rad.sin())
}

/// A uniform angle in (-pi, pi], rad.
pub(crate) fn uniform_angle(rng: &mut impl Rng) -> f64 {
    wrap_angle(rng.random::<f64>() * std::f64::consts::TAU)
}

/// A standard Cauchy(0, 1) variate by inversion, `tan(pi (u - 1/2))`, `u` uniform in (0, 1).
///
/// Inversion (instead of a ratio of normals) makes the variate a pure function of one `u64` draw,
/// so runs are bit-identical across platforms with the same libm.
pub(crate) fn standard_cauchy(rng: &mut impl Rng) -> f64 {
    // `random::<f64>()` is in [0, 1); shift away from 0 so the tangent stays finite.
    let u = rng.random::<f64>().max(f64::MIN_POSITIVE);
    (std::f64::consts::PI * (u - 0.5)).tan()
}

/// Rescales `step` so its length lies in `[min_m, max_m]`; a zero step stays zero.
pub(crate) fn bound_length(step: Vector2<f64>, min_m: f64, max_m: f64) -> Vector2<f64> {
    let len = step.norm();
    if len == 0.0 || !len.is_finite() {
        return if len.is_finite() {
            step
        } else {
            Vector2::zeros()
        };
    }
    let target = len.clamp(min_m, max_m);
    step * (target / len)
}

/// Rotates `v` by `angle_rad` counter-clockwise.
pub(crate) fn rotate(v: Vector2<f64>, angle_rad: f64) -> Vector2<f64> {
    let (s, c) = angle_rad.sin_cos();
    Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// Bearing of `to - from`, rad in (-pi, pi].
pub(crate) fn bearing(from: &Point2<f64>, to: &Point2<f64>) -> f64 {
    let d = to - from;
    d.y.atan2(d.x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_maps_into_half_open_interval() {
        assert_relative_eq!(wrap_angle(PI), PI);
        assert_relative_eq!(wrap_angle(-PI), PI);
        assert_relative_eq!(wrap_angle(3.0 * PI / 2.0), -PI / 2.0, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(-0.25), -0.25);
    }

    #[test]
    fn cauchy_quartiles_match_closed_form() {
        // Quartiles of Cauchy(0, 1) are -1 and +1: P(|X| <= 1) = 1/2, P(|X| <= tan(pi/8)) = 1/4.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = 20_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_cauchy(&mut rng)).collect();
        assert!(xs.iter().all(|x| x.is_finite()));
        let within_one = xs.iter().filter(|x| x.abs() <= 1.0).count() as f64 / n as f64;
        let within_q = xs.iter().filter(|x| x.abs() <= (PI / 8.0).tan()).count() as f64 / n as f64;
        assert!((within_one - 0.5).abs() < 0.015, "{within_one}");
        assert!((within_q - 0.25).abs() < 0.015, "{within_q}");
    }

    #[test]
    fn bound_length_keeps_direction() {
        let v = bound_length(Vector2::new(3.0, 4.0), 0.0, 1.0);
        assert_relative_eq!(v, Vector2::new(0.6, 0.8), epsilon = 1e-12);
        let w = bound_length(Vector2::new(0.03, 0.04), 0.5, 1.0);
        assert_relative_eq!(w.norm(), 0.5, epsilon = 1e-12);
        assert_eq!(bound_length(Vector2::zeros(), 0.5, 1.0), Vector2::zeros());
    }

    #[test]
    fn rotate_quarter_turn() {
        assert_relative_eq!(
            rotate(Vector2::x(), PI / 2.0),
            Vector2::y(),
            epsilon = 1e-12
        );
        assert_relative_eq!(
            bearing(&Point2::origin(), &Point2::new(0.0, -1.0)),
            -PI / 2.0
        );
    }
}
