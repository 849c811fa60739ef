//! Criterion benchmarks: field queries, filament steps, grid factor/solve.
//!
//! `cargo bench -p gasnav-plume --bench plume -- --warm-up-time 1 --measurement-time 3`

#![allow(clippy::unwrap_used, reason = "benchmark setup on known-good inputs")]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use gasnav_plume::{
    Bounds2, ConcentrationField, FilamentConfig, FilamentModel, GaussianPlume,
    GaussianSourceConfig, Grid2, GridPlumeConfig, GridSolver, IsotropicGaussian, ObstacleMask,
    SensorRing, SensorRingConfig, WindPlumeConfig,
};
use nalgebra::{Point2, Point3, Vector2};

/// The 9 points a control step reads: the robot centre and a ring of 8.
fn nine_points(cx: f64) -> Vec<Point3<f64>> {
    let ring = SensorRing::new(SensorRingConfig::default()).unwrap();
    let c = Point2::new(cx, 0.1);
    let mut v = vec![Point3::new(c.x, c.y, 0.15)];
    v.extend((0..8).map(|k| ring.sample_position(&c, 0.3, k).0));
    v
}

fn analytic(c: &mut Criterion) {
    let g = IsotropicGaussian::new(GaussianSourceConfig::default(), Point3::new(1.0, 1.0, 0.0))
        .unwrap();
    let p = Point3::new(0.3, -0.2, 0.15);
    c.bench_function("gaussian/query", |b| {
        b.iter(|| g.concentration(black_box(&p)))
    });
    let pts = nine_points(0.0);
    c.bench_function("gaussian/ring_9_points", |b| {
        b.iter(|| {
            pts.iter()
                .map(|p| g.concentration(black_box(p)))
                .sum::<f64>()
        })
    });
    let plume =
        GaussianPlume::new(WindPlumeConfig::default(), Point3::new(-1.0, 0.0, 0.2)).unwrap();
    c.bench_function("wind_plume/query", |b| {
        b.iter(|| plume.concentration(black_box(&p)))
    });
}

fn filaments(c: &mut Criterion) {
    let bounds = Bounds2::new(Point2::new(-5.0, -10.0), Point2::new(25.0, 10.0)).unwrap();
    let mut group = c.benchmark_group("filament");
    for target in [1_000usize, 10_000] {
        let cfg = FilamentConfig {
            release_rate_hz: target as f64 / 40.0,
            max_age_s: 40.0,
            max_filaments: 2 * target,
            ..Default::default()
        };
        let mut m = FilamentModel::new(cfg, Point3::new(0.0, 0.0, 0.2), bounds, 1).unwrap();
        m.advance(45.0).unwrap();
        let n = m.filament_count();
        eprintln!("filament bench: {n} live filaments (target {target})");
        group.bench_function(BenchmarkId::new("step_0.5s", target), |b| {
            b.iter(|| m.advance(black_box(0.5)).unwrap())
        });
        let pts = nine_points(3.0);
        group.bench_function(BenchmarkId::new("query_9_points", target), |b| {
            b.iter(|| {
                pts.iter()
                    .map(|p| m.concentration(black_box(p)))
                    .sum::<f64>()
            })
        });
    }
    group.finish();
}

fn grid(c: &mut Criterion) {
    let mut group = c.benchmark_group("grid");
    group.sample_size(10);
    for n in [200usize, 400] {
        let grid = Grid2::new(Point2::new(0.0, 0.0), 8.0 / n as f64, n, n).unwrap();
        let mask = ObstacleMask::from_fn(grid, |p| {
            ((p.x - 4.0).abs() < 0.4 && (p.y - 3.0).abs() < 1.5)
                || ((p.x - 6.0).abs() < 0.3 && (p.y - 6.0).abs() < 0.3)
        });
        let src = Point3::new(2.0, 3.0, 0.0);
        group.bench_function(BenchmarkId::new("symbolic_lu", n), |b| {
            b.iter(|| GridSolver::new(black_box(grid)).unwrap())
        });
        let solver = GridSolver::new(grid).unwrap();
        let still = GridPlumeConfig::default();
        group.bench_function(BenchmarkId::new("numeric_lu_and_solve_no_wind", n), |b| {
            b.iter(|| solver.solve(black_box(&still), &mask, src).unwrap())
        });
        let windy = GridPlumeConfig {
            wind_mps: Vector2::new(0.3, 0.1),
            ..Default::default()
        };
        group.bench_function(BenchmarkId::new("numeric_lu_and_solve_wind", n), |b| {
            b.iter(|| solver.solve(black_box(&windy), &mask, src).unwrap())
        });
        let plume = solver.solve(&windy, &mask, src).unwrap();
        let pts = nine_points(3.0);
        group.bench_function(BenchmarkId::new("query_9_points", n), |b| {
            b.iter(|| {
                pts.iter()
                    .map(|p| plume.concentration(black_box(p)))
                    .sum::<f64>()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, analytic, filaments, grid);
criterion_main!(benches);
