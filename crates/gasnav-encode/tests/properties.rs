//! Property tests: E and K stay finite and in range for arbitrary inputs.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches fail loudly on setup errors"
)]

use gasnav_encode::{GuidanceConfig, GuidanceEncoder, RangeImageConfig, RangeImageEncoder};
use nalgebra::{Point2, Point3};
use proptest::prelude::*;

fn coordinate() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -120.0_f32..120.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(0.0_f32),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 128,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a5_0003),
        ..ProptestConfig::default()
    })]

    #[test]
    fn range_image_is_finite_and_within_range(
        cloud in prop::collection::vec((coordinate(), coordinate(), coordinate()), 0..300),
        normalise in any::<bool>(),
    ) {
        let config = RangeImageConfig { columns: 90, normalise, ..Default::default() };
        let enc = RangeImageEncoder::new(config).unwrap();
        let points: Vec<_> = cloud.iter().map(|&(x, y, z)| Point3::new(x, y, z)).collect();
        let mut image = vec![0.0; enc.image_len()];
        let stats = enc.encode(&points, &mut image).unwrap();
        let top = if normalise { 1.0 } else { 100.0 };
        prop_assert!(image.iter().all(|v| v.is_finite() && *v > 0.0 && *v <= top));
        prop_assert!(stats.points_used <= points.len());
        // Every used point lies in its pixel's value or above it (nearest wins).
        for p in &points {
            if let Some(px) = enc.pixel_of(p) {
                let v = image[px.row * 90 + px.column];
                let d = p.coords.norm() / if normalise { 100.0 } else { 1.0 };
                prop_assert!(v <= d * (1.0 + 1e-6));
            }
        }
    }

    #[test]
    fn guidance_image_is_finite_and_in_unit_range(
        x in -50.0_f64..50.0, y in -50.0_f64..50.0, half_width in 1_usize..200,
    ) {
        let config = GuidanceConfig { half_width_columns: half_width, ..Default::default() };
        let enc = GuidanceEncoder::new(config, &RangeImageConfig { columns: 180, ..Default::default() }).unwrap();
        let mut image = vec![0.0; enc.image_len()];
        let info = enc.encode_relative(&Point2::new(x, y), &mut image).unwrap();
        prop_assert!(image.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)));
        let lit = image.iter().filter(|&&v| v > 0.0).count();
        if info.distance_m >= 0.2 {
            prop_assert_eq!(lit, 16 * (2 * half_width).min(180));
            prop_assert!(info.bearing_rad > -std::f64::consts::PI && info.bearing_rad <= std::f64::consts::PI);
        } else {
            prop_assert_eq!(lit, 0);
        }
    }
}
