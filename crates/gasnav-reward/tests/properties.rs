//! Property tests: every term is finite and bounded for arbitrary finite inputs.

use gasnav_reward::{Reward, RewardConfig, RewardInput};
use nalgebra::{Isometry2, Point2, Vector2};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a5_0004),
        ..ProptestConfig::default()
    })]

    #[test]
    fn terms_are_finite_and_bounded(
        x0 in -20.0_f64..20.0, y0 in -20.0_f64..20.0, a0 in -10.0_f64..10.0,
        dx in -0.5_f64..0.5, dy in -0.5_f64..0.5, da in -2.0_f64..2.0,
        gx in -20.0_f64..20.0, gy in -20.0_f64..20.0,
        hx in -20.0_f64..20.0, hy in -20.0_f64..20.0,
        clearance in prop_oneof![-1.0_f64..5.0, Just(f64::INFINITY)],
        collided in any::<bool>(),
    ) {
        let reward = Reward::new(RewardConfig::default()).expect("paper config is valid");
        let input = RewardInput {
            pose_before: Isometry2::new(Vector2::new(x0, y0), a0),
            pose_after: Isometry2::new(Vector2::new(x0 + dx, y0 + dy), a0 + da),
            goal_before: Point2::new(hx, hy),
            goal_after: Point2::new(gx, gy),
            clearance_m: clearance,
            collided,
        };
        let t = reward.evaluate(&input).expect("finite inputs");
        for v in [t.yaw, t.obstacle, t.guide, t.step, t.wait, t.total] {
            prop_assert!(v.is_finite());
        }
        // |yaw| <= beta_s * pi; |guide| <= max(r_goal, beta_g * step length); obstacle in [r_collision, 0].
        prop_assert!(t.yaw.abs() <= 0.5 * std::f64::consts::PI + 1e-12);
        let moved = (dx * dx + dy * dy).sqrt();
        prop_assert!(t.guide == 5.0 || t.guide.abs() <= 0.07 * moved + 1e-12);
        prop_assert!((-5.0..=0.0).contains(&t.obstacle));
        prop_assert!(t.yaw_error_after_rad > -std::f64::consts::PI && t.yaw_error_after_rad <= std::f64::consts::PI);
    }
}
