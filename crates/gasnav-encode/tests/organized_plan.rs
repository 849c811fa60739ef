//! Public-API tests of [`OrganizedRangeEncoder`]: bit for bit the image and stats of
//! `RangeImageEncoder::encode_organized`, for many image windows, sizes and scan geometries.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests fail loudly on setup errors"
)]

use gasnav_encode::{
    EncodeError, OrganizedRangeEncoder, OrganizedScanGeometry, RangeImageConfig, RangeImageEncoder,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Random ranges with every kind of dropped beam: NaN, +-inf, 0, negative, beyond the range
/// limit, below `min_range_m`, plus runs of equal values (ties across pixels).
fn scan(geometry: &OrganizedScanGeometry, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..geometry.beams())
        .map(|_| match rng.random_range(0..40) {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => f32::NEG_INFINITY,
            3 => 0.0,
            4 => -1.0,
            5 => 150.0,
            6 => 0.2,
            7 => 3.0,
            _ => rng.random_range(0.0..12.0),
        })
        .collect()
}

fn assert_bit_identical(config: &RangeImageConfig, geometry: &OrganizedScanGeometry, seed: u64) {
    let encoder = RangeImageEncoder::new(config.clone()).unwrap();
    let mut plan = OrganizedRangeEncoder::new(&encoder, geometry).unwrap();
    assert_eq!(plan.image_len(), encoder.image_len());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut from_plan = vec![-3.0_f32; plan.image_len()];
    let mut reference = vec![5.0_f32; encoder.image_len()];
    // Several scans through the same plan: its scratch must not leak between calls.
    for frame in 0..3 {
        let mut ranges = scan(geometry, &mut rng);
        if frame == 2 {
            ranges.fill(f32::NAN); // nothing returns: fill with max_range_m
        }
        let a = plan.encode(&ranges, &mut from_plan).unwrap();
        let b = encoder
            .encode_organized(&ranges, geometry, &mut reference)
            .unwrap();
        let what = format!("frame {frame}, {config:?}, {geometry:?}");
        assert_eq!(a, b, "{what}");
        let bits = |image: &[f32]| image.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&from_plan), bits(&reference), "{what}");
    }
}

#[test]
fn plan_matches_encode_organized_bit_for_bit() {
    let vlp16 = OrganizedScanGeometry::default();
    let mut seed = 0;
    for columns in [1, 7, 90, 180, 360, 700, 720, 1000, 1800, 2500] {
        for normalise in [false, true] {
            let config = RangeImageConfig {
                columns,
                normalise,
                min_range_m: 0.25,
                ..RangeImageConfig::default()
            };
            seed += 1;
            assert_bit_identical(&config, &vlp16, seed);
        }
    }
    // Partial windows: channels and columns outside are dropped and not counted.
    let window = RangeImageConfig {
        rows: 5,
        columns: 90,
        azimuth_min_rad: -1.0,
        azimuth_max_rad: 1.3,
        elevation_min_rad: (-10.0_f64).to_radians(),
        elevation_max_rad: 10.0_f64.to_radians(),
        min_range_m: 0.5,
        max_range_m: 3.0,
        normalise: false,
    };
    assert_bit_identical(&window, &vlp16, 100);
    // A window up to +pi (not the full circle) and coarse rows (several channels per row).
    let behind = RangeImageConfig {
        rows: 4,
        columns: 50,
        azimuth_min_rad: 1.0,
        azimuth_max_rad: std::f64::consts::PI,
        ..RangeImageConfig::default()
    };
    assert_bit_identical(&behind, &vlp16, 101);
    // Other geometries: start ahead, odd counts, one channel, a scan coarser than the image.
    for (geometry, columns) in [
        (
            OrganizedScanGeometry {
                channels: 8,
                columns: 1000,
                min_elevation_rad: (-14.0_f64).to_radians(),
                max_elevation_rad: 14.0_f64.to_radians(),
                azimuth_start_rad: 0.0,
            },
            250,
        ),
        (
            OrganizedScanGeometry {
                azimuth_start_rad: 2.9,
                columns: 1001,
                ..vlp16
            },
            360,
        ),
        (
            OrganizedScanGeometry {
                channels: 1,
                columns: 33,
                min_elevation_rad: 0.0,
                max_elevation_rad: 0.0,
                azimuth_start_rad: -0.3,
            },
            16,
        ),
        (OrganizedScanGeometry::vlp16(360), 1800),
    ] {
        let config = RangeImageConfig {
            rows: geometry.channels.min(16),
            columns,
            ..RangeImageConfig::default()
        };
        seed += 1;
        assert_bit_identical(&config, &geometry, seed);
    }
}

#[test]
fn hand_computed_plan_image() {
    // 2 channels x 8 columns into a 2 x 4 image: two scan columns per pixel, nearest wins,
    // the empty pixel takes the farthest kept range.
    let geometry = OrganizedScanGeometry {
        channels: 2,
        columns: 8,
        min_elevation_rad: -0.1,
        max_elevation_rad: 0.1,
        azimuth_start_rad: -std::f64::consts::PI,
    };
    let config = RangeImageConfig {
        rows: 2,
        columns: 4,
        elevation_min_rad: -0.2,
        elevation_max_rad: 0.2,
        normalise: false,
        ..RangeImageConfig::default()
    };
    let encoder = RangeImageEncoder::new(config).unwrap();
    let mut plan = OrganizedRangeEncoder::new(&encoder, &geometry).unwrap();
    let nan = f32::NAN;
    #[rustfmt::skip]
    let ranges = [
        4.0, 2.0,   nan, 7.0,   nan, nan,   1.0, 1.5,
        9.0, 8.0,   3.0, 150.0, 6.0, 6.5,   nan, 0.5,
    ];
    let mut image = [0.0_f32; 8];
    let stats = plan.encode(&ranges, &mut image).unwrap();
    assert_eq!(image, [2.0, 7.0, 9.0, 1.0, 8.0, 3.0, 6.0, 0.5]);
    assert_eq!(stats.points_used, 11);
    assert_eq!(stats.empty_pixels, 1);
    assert_eq!(stats.fill_range_m, 9.0);
    assert_eq!(stats.points_in, 16);
}

#[test]
fn bad_buffers_and_geometries_are_typed_errors() {
    let encoder = RangeImageEncoder::new(RangeImageConfig::default()).unwrap();
    let bad = OrganizedScanGeometry {
        columns: 0,
        ..OrganizedScanGeometry::default()
    };
    assert!(matches!(
        OrganizedRangeEncoder::new(&encoder, &bad),
        Err(EncodeError::InvalidConfig { .. })
    ));
    let geometry = OrganizedScanGeometry::default();
    let mut plan = OrganizedRangeEncoder::new(&encoder, &geometry).unwrap();
    assert_eq!(plan.geometry(), &geometry);
    assert_eq!(plan.encoder().config(), encoder.config());
    let mut image = vec![0.0; plan.image_len()];
    assert!(matches!(
        plan.encode(&[1.0; 10], &mut image),
        Err(EncodeError::BufferLength { .. })
    ));
    let ranges = vec![1.0; geometry.beams()];
    assert!(matches!(
        plan.encode(&ranges, &mut image[1..]),
        Err(EncodeError::BufferLength { .. })
    ));
}
