//! Degenerate readings: all zero, all equal, NaN, infinite, negative, empty or collinear rings.
//! Each expert gives its documented finite goal or a typed error, never a panic or a NaN goal.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test code: a failed unwrap is a failed test"
)]

use gasnav_expert::{
    BraitenbergConfig, Expert, ExpertConfig, ExpertError, GasObservation, GfoaConfig,
    GradientConfig, RingSample, RunAndTumbleConfig, SearchArea, SurgeCastConfig,
};
use nalgebra::{Point2, Vector2};

fn ring(p: Point2<f64>, value: f64) -> Vec<RingSample> {
    (0..8)
        .map(|k| {
            let a = std::f64::consts::TAU * f64::from(k) / 8.0;
            RingSample::new(p + Vector2::new(a.cos(), a.sin()) * 0.1, value)
        })
        .collect()
}

fn experts() -> Vec<Box<dyn Expert + Send>> {
    [
        ExpertConfig::Gfoa(GfoaConfig::default()),
        ExpertConfig::Gfoa(GfoaConfig::plain()),
        ExpertConfig::RunAndTumble(RunAndTumbleConfig::default()),
        ExpertConfig::Braitenberg(BraitenbergConfig::default()),
        ExpertConfig::SurgeCast(SurgeCastConfig::default()),
        ExpertConfig::Gradient(GradientConfig::default()),
    ]
    .iter()
    .map(|c| c.build(3).unwrap())
    .collect()
}

#[test]
fn all_zero_and_all_equal_readings_give_finite_goals_in_the_area() {
    let p = Point2::new(0.2, -0.4);
    let area = SearchArea::new(Point2::new(-1.0, -1.0), Point2::new(1.0, 1.0)).unwrap();
    for value in [0.0, 0.7] {
        let r = ring(p, value);
        for mut e in experts() {
            // Repeated proposals exercise stall detection and escape jumps too.
            let mut moved = false;
            for _ in 0..40 {
                let obs = GasObservation::new(p, 0.3, value, &r)
                    .with_wind(Vector2::new(0.5, 0.0))
                    .with_search_area(area);
                let g = e.propose(&obs).unwrap();
                assert!(g.x.is_finite() && g.y.is_finite(), "{}", e.name());
                assert!(area.contains(&g), "{} left the area: {g:?}", e.name());
                moved |= (g - p).norm() > 1e-9;
            }
            assert!(moved, "{} froze on uniform readings", e.name());
        }
    }
}

#[test]
fn gfoa_and_gradient_on_uniform_readings_explore_in_all_directions() {
    let p = Point2::origin();
    let r = ring(p, 0.0);
    for cfg in [
        ExpertConfig::Gfoa(GfoaConfig::plain()),
        ExpertConfig::Gradient(GradientConfig::default()),
    ] {
        let mut e = cfg.build(5).unwrap();
        // Octants centred on the ring directions (GFOA picks one of them uniformly).
        let mut octants = [0u32; 8];
        for _ in 0..400 {
            let g = e.propose(&GasObservation::new(p, 0.0, 0.0, &r)).unwrap();
            let k = (g.y.atan2(g.x) / std::f64::consts::FRAC_PI_4)
                .round()
                .rem_euclid(8.0) as usize;
            octants[k] += 1;
        }
        assert!(octants.iter().all(|&n| n > 25), "{}: {octants:?}", e.name());
    }
}

#[test]
fn nan_inf_and_negative_readings_are_typed_errors() {
    let p = Point2::origin();
    for mut e in experts() {
        let mut r = ring(p, 0.5);
        r[3].concentration = f64::NAN;
        let err = e
            .propose(&GasObservation::new(p, 0.0, 0.5, &r).with_wind(Vector2::x()))
            .unwrap_err();
        // Experts that ignore the ring still validate it.
        assert_eq!(
            err,
            ExpertError::NonFiniteObservation {
                field: "ring.concentration",
                index: Some(3)
            },
            "{}",
            e.name()
        );
        let r = ring(p, 0.5);
        let err = e
            .propose(&GasObservation::new(p, 0.0, f64::INFINITY, &r).with_wind(Vector2::x()))
            .unwrap_err();
        assert_eq!(
            err,
            ExpertError::NonFiniteObservation {
                field: "concentration",
                index: None
            }
        );
        let err = e
            .propose(&GasObservation::new(p, f64::NAN, 0.5, &r).with_wind(Vector2::x()))
            .unwrap_err();
        assert_eq!(
            err,
            ExpertError::NonFiniteObservation {
                field: "heading_rad",
                index: None
            }
        );
        let err = e
            .propose(&GasObservation::new(p, 0.0, -0.1, &r).with_wind(Vector2::x()))
            .unwrap_err();
        assert!(matches!(err, ExpertError::NegativeConcentration { .. }));
        let err = e
            .propose(&GasObservation::new(p, 0.0, 0.5, &r).with_wind(Vector2::new(f64::NAN, 0.0)))
            .unwrap_err();
        assert_eq!(
            err,
            ExpertError::NonFiniteObservation {
                field: "wind_mps",
                index: None
            }
        );
    }
}

#[test]
fn ring_requirements_are_typed_errors() {
    let p = Point2::origin();
    let obs = GasObservation::new(p, 0.0, 0.5, &[]);
    let needs = [
        (ExpertConfig::Gfoa(GfoaConfig::default()), 1),
        (ExpertConfig::Braitenberg(BraitenbergConfig::default()), 2),
        (ExpertConfig::Gradient(GradientConfig::default()), 2),
    ];
    for (cfg, needed) in needs {
        let mut e = cfg.build(0).unwrap();
        assert_eq!(
            e.propose(&obs),
            Err(ExpertError::TooFewRingSamples { needed, got: 0 })
        );
    }
    // Run-and-tumble and surge-cast use only C(t): an empty ring is fine.
    let mut rt = ExpertConfig::RunAndTumble(RunAndTumbleConfig::default())
        .build(0)
        .unwrap();
    assert!(rt.propose(&obs).is_ok());
    let mut sc = ExpertConfig::SurgeCast(SurgeCastConfig::default())
        .build(0)
        .unwrap();
    assert_eq!(sc.propose(&obs), Err(ExpertError::MissingWind));
    assert!(sc.propose(&obs.with_wind(Vector2::new(0.0, -0.4))).is_ok());
}
