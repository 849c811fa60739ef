//! Filament model: time-averaged centreline decay, determinism, positivity.

#![allow(clippy::unwrap_used, reason = "test helpers unwrap known-good inputs")]

use gasnav_plume::{Bounds2, ConcentrationField, FilamentConfig, FilamentModel};
use nalgebra::{Point2, Point3, Vector2};
use proptest::prelude::*;

fn bounds() -> Bounds2 {
    Bounds2::new(Point2::new(-2.0, -5.0), Point2::new(14.0, 5.0)).unwrap()
}

const SOURCE: Point3<f64> = Point3::new(0.0, 0.0, 0.2);

#[test]
fn long_time_centreline_average_decays_downwind() {
    let mut m = FilamentModel::new(FilamentConfig::default(), SOURCE, bounds(), 42).unwrap();
    m.advance(30.0).unwrap(); // the plume reaches ~15 m at 0.5 m/s
    let xs = [0.5, 1.0, 2.0, 4.0, 8.0];
    let mut mean = [0.0; 5];
    let steps = 400; // 200 s of 0.5 s control steps
    for _ in 0..steps {
        m.advance(0.5).unwrap();
        for (acc, &x) in mean.iter_mut().zip(&xs) {
            *acc += m.concentration(&Point3::new(x, 0.0, 0.2)) / steps as f64;
        }
    }
    for w in mean.windows(2) {
        assert!(w[1] < w[0], "centreline mean not decreasing: {mean:?}");
    }
    assert!(mean[4] > 0.0, "gas reached 8 m: {mean:?}");
    // Off the centreline (2 m crosswind at 2 m downwind) the mean is lower than on it.
    let mut off = 0.0;
    for _ in 0..100 {
        m.advance(0.5).unwrap();
        off += m.concentration(&Point3::new(2.0, 2.0, 0.2)) / 100.0;
    }
    assert!(off < mean[2], "off-axis {off} vs centreline {}", mean[2]);
}

#[test]
fn instantaneous_field_is_intermittent() {
    // A filament plume is patchy: at 4 m downwind the reading is often near zero and
    // sometimes far above its mean (unlike a time-averaged Gaussian plume).
    let mut m = FilamentModel::new(FilamentConfig::default(), SOURCE, bounds(), 5).unwrap();
    m.advance(30.0).unwrap();
    let mut readings = Vec::new();
    for _ in 0..400 {
        m.advance(0.5).unwrap();
        readings.push(m.concentration(&Point3::new(4.0, 0.0, 0.2)));
    }
    let mean = readings.iter().sum::<f64>() / readings.len() as f64;
    let max = readings.iter().copied().fold(0.0, f64::max);
    let low = readings.iter().filter(|&&c| c < 0.1 * mean).count();
    assert!(max > 3.0 * mean, "max {max} mean {mean}");
    assert!(low > 20, "{low} near-zero readings");
}

#[test]
fn same_seed_gives_bitwise_identical_fields() {
    let run = |seed: u64| {
        let mut m = FilamentModel::new(FilamentConfig::default(), SOURCE, bounds(), seed).unwrap();
        let mut bits = Vec::new();
        for _ in 0..60 {
            m.advance(0.5).unwrap();
            for k in 0..9 {
                let p = Point3::new(0.4 * k as f64, 0.1 * k as f64 - 0.4, 0.2);
                bits.push(m.concentration(&p).to_bits());
            }
        }
        bits
    };
    assert_eq!(run(9), run(9));
    assert_ne!(run(9), run(10));
    // reset(seed) replays the same episode.
    let mut m = FilamentModel::new(FilamentConfig::default(), SOURCE, bounds(), 9).unwrap();
    m.advance(13.0).unwrap();
    m.reset(9);
    let mut bits = Vec::new();
    for _ in 0..60 {
        m.advance(0.5).unwrap();
        for k in 0..9 {
            let p = Point3::new(0.4 * k as f64, 0.1 * k as f64 - 0.4, 0.2);
            bits.push(m.concentration(&p).to_bits());
        }
    }
    assert_eq!(bits, run(9));
}

#[test]
fn zero_mean_wind_spreads_around_the_source() {
    let cfg = FilamentConfig {
        wind_mps: Vector2::zeros(),
        meander_std_mps: 0.05,
        ..Default::default()
    };
    let mut m = FilamentModel::new(cfg, SOURCE, bounds(), 3).unwrap();
    m.advance(20.0).unwrap();
    assert!(m.concentration(&SOURCE) > m.concentration(&Point3::new(3.0, 0.0, 0.2)));
    assert!(m.advance(-1.0).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a5_0002),
        ..ProptestConfig::default()
    })]
    #[test]
    fn filament_concentration_is_non_negative(
        seed in 0u64..1000, x in -3.0f64..15.0, y in -6.0f64..6.0, z in -1.0f64..2.0,
    ) {
        let mut m = FilamentModel::new(FilamentConfig::default(), SOURCE, bounds(), seed).unwrap();
        m.advance(5.0).unwrap();
        let c = m.concentration(&Point3::new(x, y, z));
        prop_assert!(c.is_finite() && c >= 0.0);
    }
}
