//! Public-API tests of the closed-form fields: values at hand-picked points, positivity,
//! the source as the maximum, typed errors, TOML configs.

#![allow(clippy::unwrap_used, reason = "test helpers unwrap known-good inputs")]

use approx::assert_relative_eq;
use gasnav_plume::{
    ConcentrationField, GaussianPlume, GaussianSourceConfig, IsotropicGaussian, PlumeError,
    SigmaLaw, StabilityClass, WindPlumeConfig,
};
use nalgebra::{Point3, Vector2};
use proptest::prelude::*;

fn power_law_plume(reflect: bool) -> GaussianPlume {
    let cfg = WindPlumeConfig {
        emission_rate: 2.0,
        wind_mps: Vector2::new(0.0, 2.0),
        sigma_law: SigmaLaw::PowerLaw {
            a_y: 0.1,
            b_y: 1.0,
            a_z: 0.2,
            b_z: 1.0,
        },
        source_sigma_m: 0.0,
        ground_reflection: reflect,
    };
    GaussianPlume::new(cfg, Point3::new(1.0, 1.0, 0.5)).unwrap()
}

#[test]
fn wind_plume_closed_form_with_and_without_reflection() {
    // Wind along +y: the point is 2 m downwind and 0.2 m crosswind (to the right), 0.2 m
    // below the release height; sigma_y = 0.2 m, sigma_z = 0.4 m.
    // C = Q / (2 pi u sy sz) e^(-y^2 / 2 sy^2) [e^(-(z-H)^2 / 2 sz^2) + e^(-(z+H)^2 / 2 sz^2)]
    //   = 2 / (2 pi 2 0.2 0.4) e^-0.5 [e^-0.125 + e^-2]
    let p = Point3::new(1.2, 3.0, 0.3);
    assert_relative_eq!(
        power_law_plume(true).concentration(&p),
        1.228_171_693_498_892_7,
        max_relative = 1e-12
    );
    assert_relative_eq!(
        power_law_plume(false).concentration(&p),
        1.064_868_777_440_331_1,
        max_relative = 1e-12
    );
    // Mirror symmetry across the plume axis.
    let q = Point3::new(0.8, 3.0, 0.3);
    assert_relative_eq!(
        power_law_plume(true).concentration(&q),
        power_law_plume(true).concentration(&p),
        max_relative = 1e-14
    );
}

#[test]
fn wind_plume_centreline_decays_downwind() {
    let plume = GaussianPlume::new(
        WindPlumeConfig {
            sigma_law: SigmaLaw::Briggs {
                class: StabilityClass::B,
            },
            ..Default::default()
        },
        Point3::new(0.0, 0.0, 0.0),
    )
    .unwrap();
    let mut last = f64::INFINITY;
    for k in 1..40 {
        let c = plume.concentration(&Point3::new(0.25 * k as f64, 0.0, 0.0));
        assert!(c < last, "not decreasing at x = {}", 0.25 * k as f64);
        last = c;
    }
}

#[test]
fn gaussian_source_is_the_maximum_on_a_dense_grid() {
    let src = Point3::new(1.3, -0.7, 0.0);
    let g = IsotropicGaussian::new(GaussianSourceConfig::default(), src).unwrap();
    let peak = g.concentration(&src);
    assert_eq!(Some(peak), g.peak_concentration());
    for i in 0..81 {
        for j in 0..81 {
            let p = Point3::new(-3.0 + 0.1 * i as f64, -4.0 + 0.1 * j as f64, 0.2);
            let c = g.concentration(&p);
            assert!(c <= peak);
            if (p.x - src.x).hypot(p.y - src.y) > 1e-9 {
                assert!(c < peak);
            }
        }
    }
}

#[test]
fn configs_load_from_toml() {
    let g: GaussianSourceConfig = toml::from_str("sigma_m = 0.75").unwrap();
    assert_eq!(g.sigma_m, 0.75);
    assert_eq!(g.peak_concentration, 1.0);
    let w: WindPlumeConfig =
        toml::from_str("wind_mps = [0.0, 1.5]\nsigma_law = { law = \"briggs\", class = \"F\" }\n")
            .unwrap();
    assert_eq!(
        w.sigma_law,
        SigmaLaw::Briggs {
            class: StabilityClass::F
        }
    );
    let bad: WindPlumeConfig = toml::from_str("wind_mps = [0.0, 0.0]").unwrap();
    assert!(matches!(
        bad.validate(),
        Err(PlumeError::InvalidWind { .. })
    ));
    assert!(toml::from_str::<GaussianSourceConfig>("sigma = 1.0").is_err());
}

#[test]
fn negative_spread_is_a_typed_error() {
    let err = IsotropicGaussian::new(
        GaussianSourceConfig {
            sigma_m: -0.5,
            ..Default::default()
        },
        Point3::origin(),
    )
    .unwrap_err();
    assert!(matches!(
        err,
        PlumeError::NotPositive {
            name: "sigma_m",
            ..
        }
    ));
}

proptest! {
    // Fixed seed: the same cases every run (default case count).
    #![proptest_config(ProptestConfig {
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a5_0005),
        ..ProptestConfig::default()
    })]

    #[test]
    fn gaussian_is_positive_and_bounded(
        x in -50.0f64..50.0, y in -50.0f64..50.0, z in -5.0f64..5.0,
        sigma in 0.05f64..5.0, peak in 1e-3f64..1e3,
    ) {
        let g = IsotropicGaussian::new(
            GaussianSourceConfig { peak_concentration: peak, sigma_m: sigma, planar: true },
            Point3::new(0.5, -0.5, 0.1),
        ).unwrap();
        let c = g.concentration(&Point3::new(x, y, z));
        prop_assert!(c >= 0.0 && c <= peak);
    }

    #[test]
    fn wind_plume_is_non_negative_and_finite(
        x in -20.0f64..20.0, y in -20.0f64..20.0, z in -1.0f64..3.0,
        wx in -3.0f64..3.0, wy in -3.0f64..3.0, h in 0.0f64..1.0,
        class in 0usize..6, s0 in 0.0f64..0.3,
    ) {
        prop_assume!(wx.hypot(wy) > 1e-3);
        let classes = [StabilityClass::A, StabilityClass::B, StabilityClass::C,
                       StabilityClass::D, StabilityClass::E, StabilityClass::F];
        let plume = GaussianPlume::new(
            WindPlumeConfig {
                wind_mps: Vector2::new(wx, wy),
                sigma_law: SigmaLaw::Briggs { class: classes[class] },
                source_sigma_m: s0,
                ..Default::default()
            },
            Point3::new(0.0, 0.0, h),
        ).unwrap();
        let c = plume.concentration(&Point3::new(x, y, z));
        prop_assert!(c.is_finite() && c >= 0.0);
    }
}
