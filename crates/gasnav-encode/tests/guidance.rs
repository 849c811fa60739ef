//! Public-API tests of the guidance image K (Eq. 6–8) and the raw-concentration image.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches fail loudly on setup errors"
)]

use std::f64::consts::{FRAC_PI_2, PI};

use gasnav_encode::{
    ConcentrationImageConfig, ConcentrationImageEncoder, ConcentrationScale, EncodeError,
    GuidanceConfig, GuidanceEncoder, RangeImageConfig,
};
use nalgebra::{Isometry2, Point2, Vector2};

const M: usize = 360;
const L: usize = 16;

fn encoder() -> GuidanceEncoder {
    GuidanceEncoder::new(
        GuidanceConfig::default(),
        &RangeImageConfig {
            columns: M,
            ..Default::default()
        },
    )
    .unwrap()
}

/// Columns of row `row` that are non-zero.
fn lit_columns(image: &[f32], row: usize) -> Vec<usize> {
    (0..M).filter(|&j| image[row * M + j] != 0.0).collect()
}

fn goal_at(bearing: f64, distance: f64) -> Point2<f64> {
    Point2::new(distance * bearing.cos(), distance * bearing.sin())
}

#[test]
fn band_position_and_width_at_cardinal_bearings() {
    let enc = encoder();
    let mut image = vec![0.0; L * M];
    // Bearing b has h_c = (b + pi) / 1 deg; the band is the 20 columns round(h_c) - 10 .. + 10.
    for (bearing, first) in [(0.0, 170), (FRAC_PI_2, 260), (-FRAC_PI_2, 80)] {
        let info = enc
            .encode_relative(&goal_at(bearing, 6.0), &mut image)
            .unwrap();
        let expected: Vec<usize> = (first..first + 20).collect();
        for row in 0..L {
            assert_eq!(lit_columns(&image, row), expected, "bearing {bearing}");
        }
        assert!((info.value - 0.5).abs() < 1e-6, "6 m / 12 m");
        assert!(image.iter().all(|&v| v == 0.0 || (v - 0.5).abs() < 1e-6));
        assert_eq!(info.band.unwrap().width, 20);
    }
}

#[test]
fn band_wraps_around_pi() {
    let enc = encoder();
    let mut image = vec![0.0; L * M];
    let info = enc
        .encode_relative(&Point2::new(-3.0, 0.0), &mut image)
        .unwrap();
    assert!((info.bearing_rad - PI).abs() < 1e-12);
    let expected: Vec<usize> = (0..10).chain(350..360).collect();
    assert_eq!(lit_columns(&image, 0), expected);
    assert_eq!(lit_columns(&image, L - 1), expected);
    // Slightly clockwise of pi (bearing -pi + 0.3 deg): same band, rounding h_c = 0.3 -> 0.
    enc.encode_relative(&goal_at(-PI + 0.3_f64.to_radians(), 3.0), &mut image)
        .unwrap();
    assert_eq!(lit_columns(&image, 3), expected);
}

#[test]
fn bearing_is_relative_to_the_heading() {
    let enc = encoder();
    let mut image = vec![0.0; L * M];
    // Robot at (1, 1) facing +y; goal at (1, 4) is straight ahead, 3 m.
    let robot = Isometry2::new(Vector2::new(1.0, 1.0), FRAC_PI_2);
    let info = enc
        .encode(&robot, &Point2::new(1.0, 4.0), &mut image)
        .unwrap();
    assert!(info.bearing_rad.abs() < 1e-12);
    assert!((info.distance_m - 3.0).abs() < 1e-12);
    assert_eq!(lit_columns(&image, 0), (170..190).collect::<Vec<_>>());
    assert!((image[180] - 0.25).abs() < 1e-6);
}

#[test]
fn far_goals_saturate_at_one() {
    let enc = encoder();
    let mut image = vec![0.0; L * M];
    let info = enc
        .encode_relative(&Point2::new(30.0, 0.0), &mut image)
        .unwrap();
    assert_eq!(info.value, 1.0);
    assert_eq!(image.iter().copied().fold(0.0_f32, f32::max), 1.0);
}

#[test]
fn goal_nearer_than_tolerance_or_at_the_robot_leaves_k_blank() {
    let enc = encoder();
    let mut image = vec![7.0; L * M];
    let info = enc
        .encode_relative(&Point2::new(0.1, 0.1), &mut image)
        .unwrap();
    assert!(info.band.is_none());
    assert!(image.iter().all(|&v| v == 0.0));
    image.fill(7.0);
    let info = enc
        .encode_relative(&Point2::new(0.0, 0.0), &mut image)
        .unwrap();
    assert_eq!(
        (info.distance_m, info.bearing_rad, info.band),
        (0.0, 0.0, None)
    );
    assert!(image.iter().all(|&v| v == 0.0));
    // Just outside the tolerance the band is drawn.
    enc.encode_relative(&Point2::new(0.21, 0.0), &mut image)
        .unwrap();
    assert_eq!(lit_columns(&image, 0).len(), 20);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let enc = encoder();
    let mut image = vec![0.0; L * M];
    assert!(matches!(
        enc.encode_relative(&Point2::new(f64::NAN, 0.0), &mut image),
        Err(EncodeError::NonFinite { .. })
    ));
    assert!(matches!(
        enc.encode_relative(&Point2::new(1.0, 0.0), &mut image[..5]),
        Err(EncodeError::BufferLength { .. })
    ));
    let config = GuidanceConfig {
        half_width_columns: 0,
        ..Default::default()
    };
    assert!(GuidanceEncoder::new(config, &RangeImageConfig::default()).is_err());
    let config = GuidanceConfig {
        normalisation_distance_m: 0.0,
        ..Default::default()
    };
    assert!(GuidanceEncoder::new(config, &RangeImageConfig::default()).is_err());
}

/// A robot at (2, 2) facing +y and four ring samples at radius 0.1: ahead (+y in the map),
/// left (-x), behind, right.
fn four_ring_samples() -> (Isometry2<f64>, [Point2<f64>; 4]) {
    let robot = Isometry2::new(Vector2::new(2.0, 2.0), FRAC_PI_2);
    let positions = [
        Point2::new(2.0, 2.1),
        Point2::new(1.9, 2.0),
        Point2::new(2.0, 1.9),
        Point2::new(2.1, 2.0),
    ];
    (robot, positions)
}

#[test]
fn concentration_image_bands_and_running_max() {
    let image_config = RangeImageConfig {
        columns: M,
        ..Default::default()
    };
    let config = ConcentrationImageConfig {
        half_width_columns: 5,
        scale: ConcentrationScale::RunningMax,
    };
    let mut enc = ConcentrationImageEncoder::new(config, &image_config).unwrap();
    let (robot, positions) = four_ring_samples();
    let mut image = vec![0.0; L * M];
    enc.encode(&robot, &positions, &[4.0, 2.0, 1.0, 0.0], &mut image)
        .unwrap();
    let row: Vec<f32> = image[..M].to_vec();
    assert!((row[180] - 1.0).abs() < 1e-6, "ahead: 4 / running max 4");
    assert!((row[270] - 0.5).abs() < 1e-6, "left");
    assert!(
        (row[0] - 0.25).abs() < 1e-6 && (row[355] - 0.25).abs() < 1e-6,
        "behind wraps"
    );
    assert_eq!(row[90], 0.0, "right sample has zero concentration");
    assert_eq!(row.iter().filter(|&&v| v > 0.0).count(), 30);
    assert!((0..L).all(|r| image[r * M..(r + 1) * M] == row[..]));
    // A weaker second step keeps the scale of the first.
    enc.encode(&robot, &positions, &[2.0, 2.0, 2.0, 2.0], &mut image)
        .unwrap();
    assert!((image[180] - 0.5).abs() < 1e-6);
    enc.reset();
    enc.encode(&robot, &positions, &[2.0, 2.0, 2.0, 2.0], &mut image)
        .unwrap();
    assert!((image[180] - 1.0).abs() < 1e-6);
    assert!(matches!(
        enc.encode(&robot, &positions, &[1.0, -1.0, 0.0, 0.0], &mut image),
        Err(EncodeError::InvalidConcentration { index: 1, .. })
    ));
    assert!(matches!(
        enc.encode(&robot, &positions, &[1.0], &mut image),
        Err(EncodeError::BufferLength { .. })
    ));
}

#[test]
fn concentration_image_with_fixed_scale() {
    let image_config = RangeImageConfig {
        columns: M,
        ..Default::default()
    };
    let config = ConcentrationImageConfig {
        half_width_columns: 10,
        scale: ConcentrationScale::Fixed(10.0),
    };
    let mut enc = ConcentrationImageEncoder::new(config, &image_config).unwrap();
    let mut image = vec![0.0; L * M];
    enc.encode(
        &Isometry2::identity(),
        &[Point2::new(1.0, 0.0)],
        &[25.0],
        &mut image,
    )
    .unwrap();
    assert_eq!(image[180], 1.0);
    enc.encode(
        &Isometry2::identity(),
        &[Point2::new(1.0, 0.0)],
        &[2.5],
        &mut image,
    )
    .unwrap();
    assert!((image[180] - 0.25).abs() < 1e-6);
}

#[test]
fn concentration_image_ring_range_stretches_each_ring() {
    let image_config = RangeImageConfig {
        columns: M,
        ..Default::default()
    };
    let mut enc =
        ConcentrationImageEncoder::new(ConcentrationImageConfig::default(), &image_config).unwrap();
    assert_eq!(enc.scale(), None);
    // A weak plume rising ahead.
    let (robot, positions) = four_ring_samples();
    let mut image = vec![0.0; L * M];
    enc.encode(
        &robot,
        &positions,
        &[0.0104, 0.0102, 0.0100, 0.0102],
        &mut image,
    )
    .unwrap();
    assert!((image[180] - 1.0).abs() < 1e-5, "strongest sample is 1");
    assert!((image[270] - 0.5).abs() < 1e-5, "midway sample is 0.5");
    assert!((image[90] - 0.5).abs() < 1e-5);
    assert_eq!(image[0], 0.0, "weakest sample is 0");
    // The same shape a hundred times stronger draws the same image: only the spread counts.
    let mut strong = vec![0.0; L * M];
    enc.encode(&robot, &positions, &[1.04, 1.02, 1.00, 1.02], &mut strong)
        .unwrap();
    assert!(image.iter().zip(&strong).all(|(a, b)| (a - b).abs() < 1e-5));
    // A flat ring (spread within rounding) has no direction: the image is blank.
    let flat = 0.3_f64;
    enc.encode(
        &robot,
        &positions,
        &[flat, flat, flat * (1.0 + 1e-12), flat],
        &mut image,
    )
    .unwrap();
    assert!(image.iter().all(|&v| v == 0.0));
    enc.encode(&robot, &positions, &[0.0; 4], &mut image)
        .unwrap();
    assert!(image.iter().all(|&v| v == 0.0));
}

#[test]
fn concentration_scale_reads_from_toml_and_rejects_bad_fixed_scale() {
    for (text, scale) in [
        ("", ConcentrationScale::RingRange),
        ("scale = \"ring_range\"", ConcentrationScale::RingRange),
        ("scale = \"running_max\"", ConcentrationScale::RunningMax),
        ("scale = { fixed = 10.0 }", ConcentrationScale::Fixed(10.0)),
    ] {
        let config: ConcentrationImageConfig = toml::from_str(text).unwrap();
        assert_eq!(config.scale, scale, "{text}");
        let back: ConcentrationImageConfig =
            toml::from_str(&toml::to_string(&config).unwrap()).unwrap();
        assert_eq!(back, config);
    }
    assert!(toml::from_str::<ConcentrationImageConfig>("scale = \"loudest\"").is_err());
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let config = ConcentrationImageConfig {
            scale: ConcentrationScale::Fixed(bad),
            ..Default::default()
        };
        assert!(matches!(
            ConcentrationImageEncoder::new(config, &RangeImageConfig::default()),
            Err(EncodeError::InvalidConfig { .. })
        ));
    }
}
