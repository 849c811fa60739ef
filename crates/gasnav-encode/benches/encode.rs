//! Encoding a full 16 x 1800 VLP-16 scan into E (M = 360 and M = 1800) from points and from the
//! organised ranges, and K; the low-obstacle extrusion of such a scan.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches fail loudly on setup errors"
)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_encode::{
    GuidanceConfig, GuidanceEncoder, LowObstacleExtrusion, OrganizedRangeEncoder,
    OrganizedScanGeometry, RangeImageConfig, RangeImageEncoder,
};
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

/// The same kind of scan organised `[channel][column]`, every 13th beam without a return.
fn organised_scan() -> Vec<f32> {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    (0..16 * 1800)
        .map(|beam| {
            let r: f32 = rng.random_range(0.5..10.0);
            if beam % 13 == 0 { f32::NAN } else { r }
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let points = scan();
    let ranges = organised_scan();
    let geometry = OrganizedScanGeometry::default();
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
        c.bench_function(&format!("range_image_16x1800_organized_M{columns}"), |b| {
            b.iter(|| {
                enc.encode_organized(black_box(&ranges), &geometry, &mut image)
                    .unwrap()
            })
        });
        let mut plan = OrganizedRangeEncoder::new(&enc, &geometry).unwrap();
        c.bench_function(&format!("range_image_16x1800_planned_M{columns}"), |b| {
            b.iter(|| plan.encode(black_box(&ranges), &mut image).unwrap())
        });
    }
    // Random ranges put a low return in almost every column: the transform's most work.
    for columns in [360, 1800] {
        let geometry = OrganizedScanGeometry::vlp16(columns);
        let ranges = &ranges[..geometry.beams()];
        let mut extrusion = LowObstacleExtrusion::new(&geometry, 0.18, 0.05, 0.3).unwrap();
        let mut out = vec![0.0; geometry.beams()];
        c.bench_function(&format!("low_obstacle_extrusion_16x{columns}"), |b| {
            b.iter(|| extrusion.apply(black_box(ranges), &mut out).unwrap())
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

/// Process CPU seconds (user + system) from /proc/self/stat (Linux; clock ticks of 10 ms).
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = stat.rsplit_once(')')?.1;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = fields.get(11)?.parse::<f64>().ok()? + fields.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// CPU time per call of `f`, over at least one CPU second: unlike criterion's wall time it
/// does not count the time other processes hold the core.
fn cpu_per_call(mut f: impl FnMut()) -> Option<(f64, u64)> {
    let start = cpu_seconds()?;
    let mut calls = 0_u64;
    loop {
        for _ in 0..100 {
            f();
        }
        calls += 100;
        let spent = cpu_seconds()? - start;
        if spent >= 1.0 {
            return Some((spent / calls as f64, calls));
        }
    }
}

/// `GASNAV_CPU_PROBE=1`: also print CPU µs per call (load-independent, unlike wall time).
fn cpu_probe(_c: &mut Criterion) {
    if std::env::var("GASNAV_CPU_PROBE").is_err() {
        return;
    }
    let points = scan();
    let ranges = organised_scan();
    let geometry = OrganizedScanGeometry::default();
    for columns in [360, 1800] {
        let enc = RangeImageEncoder::new(RangeImageConfig {
            columns,
            ..Default::default()
        })
        .unwrap();
        let mut image = vec![0.0; enc.image_len()];
        let points_s = cpu_per_call(|| {
            black_box(enc.encode(black_box(&points), &mut image).unwrap());
        });
        let organized_s = cpu_per_call(|| {
            black_box(
                enc.encode_organized(black_box(&ranges), &geometry, &mut image)
                    .unwrap(),
            );
        });
        let mut plan = OrganizedRangeEncoder::new(&enc, &geometry).unwrap();
        let planned_s = cpu_per_call(|| {
            black_box(plan.encode(black_box(&ranges), &mut image).unwrap());
        });
        if let (Some((p, pn)), Some((o, on)), Some((q, qn))) = (points_s, organized_s, planned_s) {
            eprintln!(
                "cpu_probe range_image_16x1800 M{columns}: points {:.1} µs CPU/call ({pn} calls), organized {:.1} µs CPU/call ({on} calls), planned {:.1} µs CPU/call ({qn} calls)",
                p * 1e6,
                o * 1e6,
                q * 1e6
            );
        }
    }
}

criterion_group!(benches, cpu_probe, bench);
criterion_main!(benches);
