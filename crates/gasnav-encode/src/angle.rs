//! Angle helpers: wrapping to (-pi, pi] and a branch-free `atan2` with a bounded error.
//!
//! The range encoder needs two arctangents per LiDAR point (Eq. 3); the
//! standard library's `atan2` costs tens of nanoseconds and does not
//! vectorise, so the encoder uses [`fast_atan2`]: the Abramowitz & Stegun
//! 4.4.49 minimax polynomial of degree 9 on [0, 1] plus octant reduction.
//! Its absolute error is below [`FAST_ATAN2_MAX_ERROR_RAD`] everywhere (the
//! unit tests check this against `f64::atan2` on a dense grid of directions),
//! far below one azimuth bin of a VLP-16 (0.2 deg = 3.5e-3 rad) and one ring
//! spacing (2 deg).

use std::f32::consts::{FRAC_PI_2, PI};

/// Upper bound of `|fast_atan2(y, x) - atan2(y, x)|` in radians, f32 rounding included.
pub const FAST_ATAN2_MAX_ERROR_RAD: f32 = 1.5e-5;

/// Wraps an angle in radians to (-pi, pi].
#[must_use]
pub fn wrap_angle_rad(angle_rad: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if !angle_rad.is_finite() {
        return angle_rad;
    }
    let mut a = angle_rad % TAU;
    if a <= -PI {
        a += TAU;
    } else if a > PI {
        a -= TAU;
    }
    a
}

/// `atan2(y, x)` in radians within [`FAST_ATAN2_MAX_ERROR_RAD`], branch-free.
///
/// Returns a value in [-pi, pi]; `fast_atan2(0.0, 0.0)` is `0.0`, and a
/// negative-zero `y` with negative `x` gives `+pi` (the (-pi, pi] convention).
/// Non-finite inputs give an unspecified (possibly NaN) value.
#[must_use]
#[inline]
pub fn fast_atan2(y: f32, x: f32) -> f32 {
    // Abramowitz & Stegun 4.4.49, |error| <= 1e-5 on [0, 1].
    const A1: f32 = 0.999_866;
    const A3: f32 = -0.330_299_5;
    const A5: f32 = 0.180_141;
    const A7: f32 = -0.085_133;
    const A9: f32 = 0.020_835_1;
    let ax = x.abs();
    let ay = y.abs();
    let big = ax.max(ay);
    let small = ax.min(ay);
    let ratio = if big > 0.0 { small / big } else { 0.0 };
    let s = ratio * ratio;
    let mut r = ratio * (A1 + s * (A3 + s * (A5 + s * (A7 + s * A9))));
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if x < 0.0 {
        r = PI - r;
    }
    if y < 0.0 { -r } else { r }
}

/// [`fast_atan2`] for `x >= 0` (or NaN): the same bits without the `x < 0` reflection, for
/// elevations `atan2(z, sqrt(x^2 + y^2))`.
#[must_use]
#[inline]
pub(crate) fn fast_atan2_right_half(y: f32, x_nonneg: f32) -> f32 {
    const A1: f32 = 0.999_866;
    const A3: f32 = -0.330_299_5;
    const A5: f32 = 0.180_141;
    const A7: f32 = -0.085_133;
    const A9: f32 = 0.020_835_1;
    let ax = x_nonneg;
    let ay = y.abs();
    let big = ax.max(ay);
    let small = ax.min(ay);
    let ratio = if big > 0.0 { small / big } else { 0.0 };
    let s = ratio * ratio;
    let mut r = ratio * (A1 + s * (A3 + s * (A5 + s * (A7 + s * A9))));
    if ay > ax {
        r = FRAC_PI_2 - r;
    }
    if y < 0.0 { -r } else { r }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_half_atan2_has_the_same_bits() {
        for k in 0..100_000 {
            let a = -1.6 + 3.2 * (k as f32 + 0.25) / 100_000.0;
            for radius in [0.0_f32, 1e-3, 0.7, 13.0, 99.0] {
                let (y, x) = (radius * a.sin(), (radius * a.cos()).abs());
                assert_eq!(
                    fast_atan2_right_half(y, x).to_bits(),
                    fast_atan2(y, x).to_bits(),
                    "y = {y}, x = {x}"
                );
            }
        }
        for (y, x) in [(0.0, 0.0), (-0.0, 0.0), (1.0, 0.0), (-1.0, 0.0), (0.0, 5.0)] {
            assert_eq!(
                fast_atan2_right_half(y, x).to_bits(),
                fast_atan2(y, x).to_bits()
            );
        }
    }

    #[test]
    fn fast_atan2_error_is_bounded_on_a_dense_circle() {
        let mut worst = 0.0_f64;
        let n = 200_000;
        for k in 0..n {
            let a = -std::f64::consts::PI + std::f64::consts::TAU * (k as f64 + 0.37) / n as f64;
            for radius in [1e-3_f64, 0.7, 13.0, 99.0] {
                let (y, x) = ((radius * a.sin()) as f32, (radius * a.cos()) as f32);
                let exact = f64::from(y).atan2(f64::from(x));
                let err = (f64::from(fast_atan2(y, x)) - exact).abs();
                worst = worst.max(err);
            }
        }
        assert!(
            worst < f64::from(FAST_ATAN2_MAX_ERROR_RAD),
            "worst error {worst}"
        );
        // The bound is not vacuous: the polynomial really is approximate.
        assert!(worst > 1e-7, "worst error {worst}");
    }

    #[test]
    fn fast_atan2_axes_and_signs() {
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
        assert!((fast_atan2(0.0, 1.0)).abs() < 1e-7);
        assert!((fast_atan2(1.0, 0.0) - FRAC_PI_2).abs() < 2e-5);
        assert!((fast_atan2(-1.0, 0.0) + FRAC_PI_2).abs() < 2e-5);
        assert!((fast_atan2(0.0, -1.0) - PI).abs() < 1e-6);
        assert!((fast_atan2(-0.0, -1.0) - PI).abs() < 1e-6);
        assert!((fast_atan2(-1e-6, -1.0) + PI).abs() < 1e-5);
    }

    #[test]
    fn wrap_maps_into_half_open_interval() {
        use std::f64::consts::PI;
        assert_eq!(wrap_angle_rad(PI), PI);
        assert_eq!(wrap_angle_rad(-PI), PI);
        assert!((wrap_angle_rad(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle_rad(-0.5 * PI - 4.0 * PI) + 0.5 * PI).abs() < 1e-12);
        assert!((wrap_angle_rad(7.0) - (7.0 - 2.0 * PI)).abs() < 1e-12);
        assert_eq!(wrap_angle_rad(0.25), 0.25);
    }
}
