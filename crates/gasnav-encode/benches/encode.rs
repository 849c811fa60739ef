//! Encoding a full 16 x 1800 VLP-16 scan into E (M = 360 and M = 1800), and K.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches fail loudly on setup errors"
)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_encode::{GuidanceConfig, GuidanceEncoder, RangeImageConfig, RangeImageEncoder};
use nalgebra::{Point2, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// 16 rings x 1800 azimuths, ranges 0.5..10 m, in scan order.
fn scan() -> Vec<Point3<f32>> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut points = Vec::with_capacity(16 * 1800);
    for k in 0..1800 {
        let azimuth = -std::f32::consts::PI + (k as f32 + 0.5) * std::f32::consts::TAU / 1800.0;
        for ring in 0..16 {
            let elevation = (-15.0 + 2.0 * ring as f32).to_radians();
            let r: f32 = rng.random_range(0.5..10.0);
            points.push(Point3::new(
                r * elevation.cos() * azimuth.cos(),
                r * elevation.cos() * azimuth.sin(),
                r * elevation.sin(),
            ));
        }
    }
    points
}

fn bench(c: &mut Criterion) {
    let points = scan();
    for columns in [360, 1800] {
        let enc = RangeImageEncoder::new(RangeImageConfig {
            columns,
            ..Default::default()
        })
        .unwrap();
        let mut image = vec![0.0; enc.image_len()];
        c.bench_function(&format!("range_image_16x1800_points_M{columns}"), |b| {
            b.iter(|| enc.encode(black_box(&points), &mut image).unwrap())
        });
    }
    let enc = GuidanceEncoder::new(
        GuidanceConfig::default(),
        &RangeImageConfig {
            columns: 360,
            ..Default::default()
        },
    )
    .unwrap();
    let mut image = vec![0.0; enc.image_len()];
    c.bench_function("guidance_image_M360", |b| {
        b.iter(|| {
            enc.encode_relative(black_box(&Point2::new(1.0, 2.0)), &mut image)
                .unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
