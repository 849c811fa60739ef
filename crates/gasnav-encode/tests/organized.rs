//! Public-API tests of the organised-scan path: same image as the point path.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches fail loudly on setup errors"
)]

use gasnav_encode::{
    EncodeError, FrameEncoder, GuidanceConfig, OrganizedScanGeometry, RangeImageConfig,
    RangeImageEncoder,
};
use nalgebra::Point3;
use nalgebra::{Isometry2, Point2, Vector2};

/// Range along a ray from a sensor 0.2 m above the floor at (1.0, -0.5) in a
/// 4 m x 3 m room of height 2.5 m, with a box-like bump: a deterministic,
/// non-constant range per beam.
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

/// An organised scan of the room for `geometry`, `[channel][column]`, with
/// holes: NaN (no return) on every 7th beam and a whole NaN sector, +inf and
/// beyond-range values on a few beams, and one beam at range 0.
fn organised_scan(geometry: &OrganizedScanGeometry) -> Vec<f32> {
    let mut ranges = Vec::with_capacity(geometry.beams());
    for k in 0..geometry.channels {
        for j in 0..geometry.columns {
            let beam = k * geometry.columns + j;
            let r = room_range(geometry.azimuth_rad(j), geometry.elevation_rad(k)) as f32;
            let r = if beam % 7 == 3 || (100..160).contains(&j) {
                f32::NAN
            } else if beam % 101 == 5 {
                150.0 // beyond max_range_m = 100
            } else if beam % 211 == 9 {
                f32::INFINITY
            } else if beam == 17 {
                0.0
            } else {
                r
            };
            ranges.push(r);
        }
    }
    ranges
}

/// The point cloud a driver would build from the same scan (as gasnav-sim's
/// `LidarScan::points`: f64 trigonometry, rounded to f32); non-finite ranges
/// give no point, out-of-range ones are left for the encoder to drop.
fn points_of(ranges: &[f32], geometry: &OrganizedScanGeometry) -> Vec<Point3<f32>> {
    let mut points = Vec::new();
    for k in 0..geometry.channels {
        let (se, ce) = geometry.elevation_rad(k).sin_cos();
        for j in 0..geometry.columns {
            let (sa, ca) = geometry.azimuth_rad(j).sin_cos();
            let r = f64::from(ranges[k * geometry.columns + j]);
            if r.is_finite() {
                points.push(Point3::new(
                    (r * ce * ca) as f32,
                    (r * ce * sa) as f32,
                    (r * se) as f32,
                ));
            }
        }
    }
    points
}

/// Encodes the same scan both ways and checks the images agree pixel for pixel.
fn assert_paths_agree(config: RangeImageConfig, geometry: &OrganizedScanGeometry) {
    let enc = RangeImageEncoder::new(config.clone()).unwrap();
    let ranges = organised_scan(geometry);
    let points = points_of(&ranges, geometry);
    let mut from_points = vec![0.0; enc.image_len()];
    let mut from_ranges = vec![-7.0; enc.image_len()];
    let a = enc.encode(&points, &mut from_points).unwrap();
    let b = enc
        .encode_organized(&ranges, geometry, &mut from_ranges)
        .unwrap();
    let what = format!("M = {}, geometry {geometry:?}", config.columns);
    assert!(a.points_used > 0, "{what}");
    assert_eq!(a.points_used, b.points_used, "{what}");
    assert_eq!(a.empty_pixels, b.empty_pixels, "{what}");
    assert_eq!(b.points_in, geometry.beams());
    assert!(
        (a.fill_range_m - b.fill_range_m).abs() <= 1e-6 * a.fill_range_m,
        "{what}: fill {} vs {}",
        a.fill_range_m,
        b.fill_range_m
    );
    for (i, (p, r)) in from_points.iter().zip(&from_ranges).enumerate() {
        // The point path recomputes the range from rounded coordinates: a few ulps.
        assert!(
            (p - r).abs() <= 1e-6 * p.abs().max(1e-3),
            "{what}: pixel {i} (row {}, column {}): points {p} vs organised {r}",
            i / config.columns,
            i % config.columns
        );
    }
}

#[test]
fn organised_path_matches_point_path_for_vlp16_widths() {
    let geometry = OrganizedScanGeometry::default();
    for columns in [7, 90, 360, 700, 1000, 1800] {
        for normalise in [false, true] {
            let config = RangeImageConfig {
                columns,
                normalise,
                ..RangeImageConfig::default()
            };
            assert_paths_agree(config, &geometry);
        }
    }
}

#[test]
fn organised_path_matches_point_path_with_windows_and_offsets() {
    // Partial windows: some channels and columns fall outside and are dropped.
    let config = RangeImageConfig {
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
    assert_paths_agree(config, &OrganizedScanGeometry::default());
    // A scan starting straight ahead with another column count and ring spacing.
    let geometry = OrganizedScanGeometry {
        channels: 8,
        columns: 1000,
        min_elevation_rad: (-14.0_f64).to_radians(),
        max_elevation_rad: 14.0_f64.to_radians(),
        azimuth_start_rad: 0.0,
    };
    let config = RangeImageConfig {
        rows: 8,
        columns: 250,
        ..RangeImageConfig::default()
    };
    assert_paths_agree(config, &geometry);
    // A coarse scan into a finer image (more image columns than scan columns).
    let config = RangeImageConfig {
        columns: 1800,
        ..RangeImageConfig::default()
    };
    assert_paths_agree(config, &OrganizedScanGeometry::vlp16(360));
}

#[test]
fn hand_computed_organised_scan() {
    // Two channels at -15 and +15 deg, four columns centred at -135, -45, 45, 135 deg;
    // image M = 4 over (-pi, pi], rows 16 of 2 deg from -16 deg: channel 0 -> row 0,
    // channel 1 -> row 15; column j -> image column j.
    let geometry = OrganizedScanGeometry {
        channels: 2,
        columns: 4,
        ..OrganizedScanGeometry::vlp16(4)
    };
    let enc = RangeImageEncoder::new(RangeImageConfig {
        columns: 4,
        ..RangeImageConfig::default()
    })
    .unwrap();
    let ranges = [1.0, f32::NAN, 3.0, 120.0, 2.0, 0.5, f32::INFINITY, 4.0];
    let mut image = vec![0.0; enc.image_len()];
    let stats = enc
        .encode_organized(&ranges, &geometry, &mut image)
        .unwrap();
    assert_eq!(stats.points_in, 8);
    assert_eq!(stats.points_used, 5);
    assert_eq!(stats.fill_range_m, 4.0);
    assert_eq!(stats.empty_pixels, 16 * 4 - 5);
    assert_eq!(&image[..4], &[1.0, 4.0, 3.0, 4.0]);
    assert_eq!(&image[15 * 4..], &[2.0, 0.5, 4.0, 4.0]);
    assert!(image[4..60].iter().all(|&v| v == 4.0));
}

#[test]
fn nearest_beam_wins_within_a_pixel() {
    // M = 1: every column of a channel lands in one pixel; the nearest range wins.
    let geometry = OrganizedScanGeometry::vlp16(6);
    let enc = RangeImageEncoder::new(RangeImageConfig {
        columns: 1,
        ..RangeImageConfig::default()
    })
    .unwrap();
    let mut ranges = vec![f32::NAN; geometry.beams()];
    ranges[8 * 6..9 * 6].copy_from_slice(&[5.0, 2.5, 7.0, f32::NAN, 3.0, 9.0]);
    let mut image = vec![0.0; 16];
    let stats = enc
        .encode_organized(&ranges, &geometry, &mut image)
        .unwrap();
    assert_eq!(image[8], 2.5);
    assert_eq!(stats.points_used, 5);
    assert_eq!(stats.fill_range_m, 9.0);
    assert_eq!(image[0], 9.0);
}

#[test]
fn empty_and_all_nan_scans_fill_with_max_range() {
    let geometry = OrganizedScanGeometry::default();
    let enc = RangeImageEncoder::new(RangeImageConfig {
        columns: 360,
        normalise: true,
        ..RangeImageConfig::default()
    })
    .unwrap();
    let ranges = vec![f32::NAN; geometry.beams()];
    let mut image = vec![0.0; enc.image_len()];
    let stats = enc
        .encode_organized(&ranges, &geometry, &mut image)
        .unwrap();
    assert_eq!(stats.points_used, 0);
    assert_eq!(stats.empty_pixels, 16 * 360);
    assert_eq!(stats.fill_range_m, 100.0);
    assert!(image.iter().all(|&v| v == 1.0));
}

#[test]
fn bad_buffers_and_geometries_are_typed_errors() {
    let enc = RangeImageEncoder::new(RangeImageConfig::default()).unwrap();
    let geometry = OrganizedScanGeometry::default();
    let mut image = vec![0.0; enc.image_len()];
    let short = vec![1.0; geometry.beams() - 1];
    assert!(matches!(
        enc.encode_organized(&short, &geometry, &mut image),
        Err(EncodeError::BufferLength {
            expected: 28_800,
            actual: 28_799,
            ..
        })
    ));
    let ranges = vec![1.0; geometry.beams()];
    let mut small = vec![0.0; 10];
    assert!(matches!(
        enc.encode_organized(&ranges, &geometry, &mut small),
        Err(EncodeError::BufferLength { .. })
    ));
    for bad in [
        OrganizedScanGeometry {
            channels: 0,
            ..geometry
        },
        OrganizedScanGeometry {
            channels: 300,
            ..geometry
        },
        OrganizedScanGeometry {
            columns: 0,
            ..geometry
        },
        OrganizedScanGeometry {
            min_elevation_rad: f64::NAN,
            ..geometry
        },
        OrganizedScanGeometry {
            max_elevation_rad: -0.5,
            ..geometry
        },
        OrganizedScanGeometry {
            azimuth_start_rad: f64::INFINITY,
            ..geometry
        },
    ] {
        assert!(
            matches!(
                enc.encode_organized(&ranges, &bad, &mut image),
                Err(EncodeError::InvalidConfig { .. })
            ),
            "{bad:?}"
        );
    }
}

#[test]
fn geometry_loads_from_toml() {
    let g: OrganizedScanGeometry = toml::from_str("columns = 900").unwrap();
    assert_eq!(g, OrganizedScanGeometry::vlp16(900));
    g.validate().unwrap();
    assert!(toml::from_str::<OrganizedScanGeometry>("colums = 900").is_err());
}

#[test]
fn frame_encoder_organised_frame_matches_point_frame() {
    let geometry = OrganizedScanGeometry::default();
    let range = RangeImageConfig {
        columns: 360,
        ..RangeImageConfig::default()
    };
    let mut a = FrameEncoder::new(range.clone(), GuidanceConfig::default()).unwrap();
    let mut b = FrameEncoder::new(range, GuidanceConfig::default()).unwrap();
    let ranges = organised_scan(&geometry);
    let points = points_of(&ranges, &geometry);
    let robot = Isometry2::new(Vector2::new(0.5, -0.2), 0.7);
    let goal = Point2::new(2.0, 1.0);
    let (fa, sa, ga) = a.encode(&points, &robot, &goal).unwrap();
    let (fb, sb, gb) = b
        .encode_organized(&ranges, &geometry, &robot, &goal)
        .unwrap();
    assert_eq!(sa.points_used, sb.points_used);
    assert_eq!(ga, gb);
    assert_eq!(fa.len(), fb.len());
    let half = fa.len() / 2;
    assert_eq!(fa[half..], fb[half..], "K is identical");
    for (x, y) in fa[..half].iter().zip(&fb[..half]) {
        assert!((x - y).abs() <= 1e-6 * x.abs(), "{x} vs {y}");
    }
    assert!(matches!(
        b.encode_organized(&ranges[1..], &geometry, &robot, &goal),
        Err(EncodeError::BufferLength { .. })
    ));
}
