//! Public-API tests of the range image E (Eq. 3–5).

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches fail loudly on setup errors"
)]

use std::f32::consts::PI;

use gasnav_encode::{Pixel, RangeImageConfig, RangeImageEncoder};
use nalgebra::Point3;

fn encoder(columns: usize) -> RangeImageEncoder {
    RangeImageEncoder::new(RangeImageConfig {
        columns,
        ..RangeImageConfig::default()
    })
    .unwrap()
}

/// Range along a ray from a sensor 0.2 m above the floor at (1.0, -0.5) in a
/// 4 m x 3 m room of height 2.5 m: the nearest of walls, floor and ceiling.
fn room_range(azimuth: f64, elevation: f64) -> f64 {
    let (sensor_x, sensor_y, sensor_z) = (1.0, -0.5, 0.2);
    let (x_min, x_max, y_min, y_max, z_min, z_max) = (-1.0, 3.0, -2.0, 1.0, 0.0, 2.5);
    let d = [
        elevation.cos() * azimuth.cos(),
        elevation.cos() * azimuth.sin(),
        elevation.sin(),
    ];
    let mut best = f64::INFINITY;
    for (axis, (lo, hi), origin) in [
        (0, (x_min, x_max), sensor_x),
        (1, (y_min, y_max), sensor_y),
        (2, (z_min, z_max), sensor_z),
    ] {
        let component: f64 = d[axis];
        if component > 1e-12 {
            best = best.min((hi - origin) / component);
        } else if component < -1e-12 {
            best = best.min((lo - origin) / component);
        }
    }
    best
}

/// A synthetic VLP-16 scan: 16 rings at -15..+15 deg (2 deg apart), 1800
/// azimuths, in the room above; returns (ring index, point).
fn vlp16_scan() -> Vec<(usize, Point3<f32>)> {
    let mut points = Vec::with_capacity(16 * 1800);
    for ring in 0..16 {
        let elevation = (-15.0 + 2.0 * ring as f64).to_radians();
        for k in 0..1800 {
            let azimuth = -std::f64::consts::PI + (k as f64 + 0.5) * std::f64::consts::TAU / 1800.0;
            let r = room_range(azimuth, elevation);
            let p = Point3::new(
                (r * elevation.cos() * azimuth.cos()) as f32,
                (r * elevation.cos() * azimuth.sin()) as f32,
                (r * elevation.sin()) as f32,
            );
            points.push((ring, p));
        }
    }
    points
}

#[test]
fn every_vlp16_ring_lands_in_its_own_row() {
    let enc = encoder(1800);
    let scan = vlp16_scan();
    for (ring, p) in &scan {
        let pixel = enc
            .pixel_of(p)
            .expect("every point of the room scan is used");
        assert_eq!(pixel.row, *ring, "point {p:?}");
    }
    let cloud: Vec<_> = scan.iter().map(|(_, p)| *p).collect();
    let mut image = vec![0.0; enc.image_len()];
    let stats = enc.encode(&cloud, &mut image).unwrap();
    assert_eq!(stats.points_used, 16 * 1800);
    // One point per pixel: nothing is empty.
    assert_eq!(stats.empty_pixels, 0);
    for (ring, p) in &scan {
        let pixel = enc.pixel_of(p).unwrap();
        let value = image[pixel.row * 1800 + pixel.column];
        assert!((value - p.coords.norm()).abs() < 1e-6);
        assert_eq!(*ring, pixel.row);
    }
}

#[test]
fn paper_pitch_formula_would_misplace_rings_behind_and_beside_the_robot() {
    // Eq. 3 as printed: theta = atan2(z, x). Count points whose row under that
    // formula differs from their ring: the whole rear half and the sides.
    let config = RangeImageConfig::default();
    let step = config.elevation_step_rad();
    let wrong = vlp16_scan()
        .iter()
        .filter(|(ring, p)| {
            let theta = f64::from(p.z).atan2(f64::from(p.x));
            let row = ((theta - config.elevation_min_rad) / step).floor();
            row != *ring as f64
        })
        .count();
    assert!(wrong > 16 * 900, "only {wrong} points misplaced");
}

#[test]
fn hand_computed_pixels_and_values() {
    // M = 360: columns of 1 deg from -180 deg; rows of 2 deg from -16 deg.
    let enc = encoder(360);
    // Straight ahead on the horizon, 2 m: azimuth 0 -> column 180, elevation 0 -> row 8.
    assert_eq!(
        enc.pixel_of(&Point3::new(2.0, 0.0, 0.0)),
        Some(Pixel {
            row: 8,
            column: 180
        })
    );
    // Left (azimuth +90.5 deg) at elevation -15 deg: column 270, row 0.
    let (az, el) = (90.5_f32.to_radians(), (-15.0_f32).to_radians());
    let p = Point3::new(
        3.0 * el.cos() * az.cos(),
        3.0 * el.cos() * az.sin(),
        3.0 * el.sin(),
    );
    assert_eq!(
        enc.pixel_of(&p),
        Some(Pixel {
            row: 0,
            column: 270
        })
    );
    // Behind and up (azimuth -179.5 deg, elevation +15 deg): column 0, row 15.
    let (az, el) = ((-179.5_f32).to_radians(), 15.0_f32.to_radians());
    let q = Point3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    assert_eq!(enc.pixel_of(&q), Some(Pixel { row: 15, column: 0 }));
    // Above the window (elevation 20 deg) is dropped.
    assert_eq!(enc.pixel_of(&Point3::new(1.0, 0.0, 0.364)), None);

    let mut image = vec![-1.0; enc.image_len()];
    let stats = enc
        .encode(&[Point3::new(2.0, 0.0, 0.0), p, q], &mut image)
        .unwrap();
    assert_eq!(stats.points_used, 3);
    assert_eq!(stats.empty_pixels, 16 * 360 - 3);
    assert!((image[8 * 360 + 180] - 2.0).abs() < 1e-6);
    assert!((image[270] - 3.0).abs() < 1e-6);
    assert!((image[15 * 360] - 1.0).abs() < 1e-6);
    // Fill rule: every other pixel holds the farthest range, 3 m.
    assert!((stats.fill_range_m - 3.0).abs() < 1e-6);
    assert!((image[5] - 3.0).abs() < 1e-6);
    assert_eq!(
        image.iter().filter(|&&v| (v - 3.0).abs() < 1e-6).count(),
        16 * 360 - 2
    );
}

#[test]
fn nearest_point_wins_regardless_of_order() {
    let enc = encoder(360);
    let near = Point3::new(1.0, 0.001, 0.0);
    let far = Point3::new(4.0, 0.002, 0.0);
    let mut a = vec![0.0; enc.image_len()];
    let mut b = vec![0.0; enc.image_len()];
    enc.encode(&[near, far], &mut a).unwrap();
    enc.encode(&[far, near], &mut b).unwrap();
    let pixel = 8 * 360 + 180;
    assert!((a[pixel] - near.coords.norm()).abs() < 1e-6);
    assert_eq!(a, b);
    // The farther point still sets the fill value.
    assert!((a[0] - far.coords.norm()).abs() < 1e-6);
}

#[test]
fn wrap_around_at_plus_minus_pi() {
    let enc = encoder(360);
    // Directly behind: y = +0 gives eta = +pi, y = -0 / tiny negative gives -pi: same column 0.
    assert_eq!(
        enc.pixel_of(&Point3::new(-2.0, 0.0, 0.0)).map(|p| p.column),
        Some(0)
    );
    assert_eq!(
        enc.pixel_of(&Point3::new(-2.0, -1e-6, 0.0))
            .map(|p| p.column),
        Some(0)
    );
    // Just counter-clockwise of -pi (eta = -pi + 0.5 deg): column 0; just clockwise of +pi: column 359.
    let a = -PI + 0.5_f32.to_radians();
    assert_eq!(
        enc.pixel_of(&Point3::new(a.cos(), a.sin(), 0.0))
            .map(|p| p.column),
        Some(0)
    );
    let b = PI - 0.5_f32.to_radians();
    assert_eq!(
        enc.pixel_of(&Point3::new(b.cos(), b.sin(), 0.0))
            .map(|p| p.column),
        Some(359)
    );
}

#[test]
fn empty_and_all_invalid_clouds_fill_with_max_range() {
    let enc = encoder(360);
    let mut image = vec![0.0; enc.image_len()];
    let stats = enc.encode(&[], &mut image).unwrap();
    assert_eq!((stats.points_used, stats.empty_pixels), (0, 16 * 360));
    assert!(image.iter().all(|&v| v == 100.0));

    let bad = [
        Point3::new(f32::NAN, 0.0, 0.0),
        Point3::new(1.0, f32::INFINITY, 0.0),
        Point3::new(1.0, 0.0, f32::NEG_INFINITY),
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(150.0, 0.0, 0.0),
    ];
    image.fill(0.0);
    let stats = enc.encode(&bad, &mut image).unwrap();
    assert_eq!(stats.points_used, 0);
    assert!(image.iter().all(|&v| v == 100.0));
}

#[test]
fn normalisation_divides_by_max_range() {
    let config = RangeImageConfig {
        columns: 360,
        normalise: true,
        max_range_m: 10.0,
        ..Default::default()
    };
    let enc = RangeImageEncoder::new(config).unwrap();
    let mut image = vec![0.0; enc.image_len()];
    enc.encode(
        &[Point3::new(2.0, 0.0, 0.0), Point3::new(0.0, 5.0, 0.0)],
        &mut image,
    )
    .unwrap();
    assert!((image[8 * 360 + 180] - 0.2).abs() < 1e-6);
    assert!((image[0] - 0.5).abs() < 1e-6);
    assert!(image.iter().all(|&v| (0.0..=1.0).contains(&v)));
}

#[test]
fn partial_azimuth_window_drops_points_outside() {
    let config = RangeImageConfig {
        columns: 180,
        azimuth_min_rad: -std::f64::consts::FRAC_PI_2,
        azimuth_max_rad: std::f64::consts::FRAC_PI_2,
        ..Default::default()
    };
    let enc = RangeImageEncoder::new(config).unwrap();
    assert_eq!(enc.pixel_of(&Point3::new(-1.0, 0.1, 0.0)), None);
    assert_eq!(
        enc.pixel_of(&Point3::new(1.0, 0.0, 0.0)).map(|p| p.column),
        Some(90)
    );
}

#[test]
fn bad_configs_and_buffers_are_typed_errors() {
    for config in [
        RangeImageConfig {
            rows: 0,
            ..Default::default()
        },
        RangeImageConfig {
            columns: 0,
            ..Default::default()
        },
        RangeImageConfig {
            azimuth_min_rad: 1.0,
            azimuth_max_rad: 0.5,
            ..Default::default()
        },
        RangeImageConfig {
            azimuth_max_rad: 4.0,
            ..Default::default()
        },
        RangeImageConfig {
            elevation_min_rad: f64::NAN,
            ..Default::default()
        },
        RangeImageConfig {
            max_range_m: 0.0,
            ..Default::default()
        },
        RangeImageConfig {
            min_range_m: -1.0,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            RangeImageEncoder::new(config),
            Err(gasnav_encode::EncodeError::InvalidConfig { .. })
        ));
    }
    let enc = encoder(360);
    let mut short = vec![0.0; 10];
    assert!(matches!(
        enc.encode(&[], &mut short),
        Err(gasnav_encode::EncodeError::BufferLength {
            expected: 5760,
            actual: 10,
            ..
        })
    ));
}

#[test]
fn config_round_trips_through_toml() {
    let config = RangeImageConfig {
        columns: 360,
        normalise: true,
        ..Default::default()
    };
    let text = toml::to_string(&config).unwrap();
    let back: RangeImageConfig = toml::from_str(&text).unwrap();
    assert_eq!(back, config);
    let partial: RangeImageConfig = toml::from_str("columns = 180").unwrap();
    assert_eq!(partial.columns, 180);
    assert_eq!(partial.rows, 16);
}

#[test]
fn a_point_below_the_window_marks_the_lowest_row_of_its_column_if_nearer() {
    let enc = RangeImageEncoder::new(RangeImageConfig {
        columns: 360,
        max_range_m: 4.0,
        normalise: true,
        ..RangeImageConfig::default()
    })
    .unwrap();
    let wall = [Point3::new(2.0_f32, 0.0, 0.0), Point3::new(0.0, 2.0, 0.0)];
    let mut image = vec![0.0_f32; enc.image_len()];
    enc.encode(&wall, &mut image).unwrap();
    let unmarked = image.clone();
    // 0.3 m ahead-left at 45 deg, 0.15 m below the sensor: about -26.6 deg, below the -16 deg
    // edge of the window, so `encode` drops it and `pixel_of` has no pixel for it.
    let low = Point3::new(0.3_f32 / 2.0_f32.sqrt(), 0.3 / 2.0_f32.sqrt(), -0.15);
    assert_eq!(enc.pixel_of(&low), None);
    assert!(enc.mark_lowest_row(&low, &mut image).unwrap());
    let column = enc
        .pixel_of(&Point3::new(low.x, low.y, 0.0))
        .unwrap()
        .column;
    assert_eq!(column, 225, "45 deg is column 225 of 360 from -180 deg");
    let range = low.coords.norm() / 4.0;
    assert!((image[column] - range).abs() < 1e-6, "{}", image[column]);
    for (i, (&a, &b)) in image.iter().zip(&unmarked).enumerate() {
        if i != column {
            assert_eq!(a.to_bits(), b.to_bits(), "pixel {i}");
        }
    }
    // A farther mark keeps the nearer value; out-of-range and straight-down points mark nothing.
    let far = Point3::new(low.x * 10.0, low.y * 10.0, -0.15);
    assert!(enc.mark_lowest_row(&far, &mut image).unwrap());
    assert!((image[column] - range).abs() < 1e-6);
    let before = image.clone();
    for p in [
        Point3::new(10.0_f32, 0.0, -0.1),
        Point3::new(0.0, 0.0, -0.2),
        Point3::new(f32::NAN, 0.0, -0.1),
    ] {
        assert!(!enc.mark_lowest_row(&p, &mut image).unwrap(), "{p:?}");
    }
    assert_eq!(image, before);
    assert!(enc.mark_lowest_row(&low, &mut image[1..]).is_err());
}
