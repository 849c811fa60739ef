//! Cost of one `propose` call per expert (8-sample ring, Gaussian readings).

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test code: a failed unwrap is a failed test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_expert::{
    Braitenberg, BraitenbergConfig, Expert, GasObservation, Gfoa, GfoaConfig, GradientAscent,
    GradientConfig, RingSample, RunAndTumble, RunAndTumbleConfig, SurgeCast, SurgeCastConfig,
};
use nalgebra::{Point2, Vector2};
use std::hint::black_box;

fn ring(p: Point2<f64>, n: usize) -> Vec<RingSample> {
    let source = Point2::new(2.0, 1.0);
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            let q = p + Vector2::new(a.cos(), a.sin()) * 0.1;
            RingSample::new(q, (-(q - source).norm_squared() / 2.0).exp())
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let p = Point2::new(0.3, -0.2);
    let r = ring(p, 8);
    let obs = GasObservation::new(p, 0.4, 0.2, &r).with_wind(Vector2::new(-1.0, -0.5));
    let peaked_config = GradientConfig {
        window_proposals: 8,
        peak_goal: true,
        ..GradientConfig::default()
    };
    let mut experts: Vec<Box<dyn Expert>> = vec![
        Box::new(Gfoa::new(GfoaConfig::default(), 1).unwrap()),
        Box::new(RunAndTumble::new(RunAndTumbleConfig::default(), 1).unwrap()),
        Box::new(Braitenberg::new(BraitenbergConfig::default()).unwrap()),
        Box::new(SurgeCast::new(SurgeCastConfig::default(), 1).unwrap()),
        Box::new(GradientAscent::new(GradientConfig::default(), 1).unwrap()),
        // Pooled over 8 proposals (72 readings): the session-8 expert's setting.
        Box::new(
            GradientAscent::new(
                GradientConfig {
                    window_proposals: 8,
                    peak_goal: false,
                    ..GradientConfig::default()
                },
                1,
            )
            .unwrap(),
        ),
        // The same with the goal stopped at the fitted peak (session 21): a 4 x 4 paraboloid fit
        // and a residual pass over the 72 readings on top.
        Box::new(GradientAscent::new(peaked_config, 1).unwrap()),
    ];
    let mut group = c.benchmark_group("propose_ring8");
    for e in &mut experts {
        let name = e.name();
        group.bench_function(name, |b| {
            b.iter(|| black_box(e.propose(black_box(&obs)).unwrap()))
        });
    }
    // Near the source the peak fit is concave and significant, so the peak is used: the
    // slowest path of `peak_goal` (the residual pass and the variance solve run only there).
    let near = Point2::new(1.7, 0.8);
    let r_near = ring(near, 8);
    let source = Point2::new(2.0, 1.0);
    let c_near = (-(near - source).norm_squared() / 2.0).exp();
    let obs_near = GasObservation::new(near, 0.4, c_near, &r_near);
    let mut peaked = GradientAscent::new(peaked_config, 1).unwrap();
    let goal = peaked.propose(&obs_near).unwrap();
    assert!(
        (goal - near).norm() < 0.5 && (goal - source).norm() < 0.2,
        "the bench's near point uses the peak, not the 1 m step: {goal}"
    );
    group.bench_function("gradient-pooled-peak near the source", |b| {
        b.iter(|| black_box(peaked.propose(black_box(&obs_near)).unwrap()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
