//! Grid advection–diffusion solver against closed-form references.
//!
//! Reference solutions (steady 2D, point source of rate q, diffusivity D, decay k, no wind):
//! `c(r) = q / (2 pi D) K0(r / lambda)`, `lambda = sqrt(D / k)` in free space. A straight
//! no-flux wall is reproduced by an image source mirrored across the wall face. `K0` is
//! computed here by quadrature of `K0(x) = int_0^inf exp(-x cosh t) dt`, independently of the
//! solver.

#![allow(clippy::unwrap_used, reason = "test helpers unwrap known-good inputs")]

use gasnav_plume::{
    Boundary, ConcentrationField, Grid2, GridPlume, GridPlumeConfig, GridSolver, ObstacleMask,
    PlumeError,
};
use nalgebra::{Point2, Point3, Vector2};

/// Modified Bessel function K0 by the trapezoid rule on [0, 12] (the integrand decays as
/// exp(-x e^t / 2); for x >= 0.05 the truncation is far below 1e-12).
fn bessel_k0(x: f64) -> f64 {
    let n = 24_000;
    let t_max = 12.0;
    let h = t_max / n as f64;
    let mut s = 0.5 * (-x).exp();
    for k in 1..n {
        s += (-x * (k as f64 * h).cosh()).exp();
    }
    s * h
}

const D: f64 = 0.05;
const K: f64 = 0.2; // lambda = 0.5 m

fn config(boundary: Boundary) -> GridPlumeConfig {
    GridPlumeConfig {
        emission_rate: 1.0,
        diffusivity_m2ps: D,
        decay_rate_hz: K,
        wind_mps: Vector2::zeros(),
        boundary,
    }
}

/// 8 x 8 m at 0.05 m (160 x 160 cells), source at a cell centre in the middle.
fn grid() -> Grid2 {
    Grid2::new(Point2::new(-4.0, -4.0), 0.05, 160, 160).unwrap()
}

const SOURCE: Point3<f64> = Point3::new(0.025, 0.025, 0.0);

fn free_space(r: f64) -> f64 {
    1.0 / (2.0 * std::f64::consts::PI * D) * bessel_k0(r / (D / K).sqrt())
}

#[test]
fn k0_quadrature_matches_tabulated_values() {
    // Abramowitz & Stegun Table 9.8: K0(1) = 0.4210244382, K0(2) = 0.1138938727.
    assert!((bessel_k0(1.0) - 0.421_024_438_2).abs() < 1e-9);
    assert!((bessel_k0(2.0) - 0.113_893_872_7).abs() < 1e-9);
}

#[test]
fn matches_free_space_diffusion_away_from_source_and_boundary() {
    let g = grid();
    let plume = GridPlume::solve(&config(Boundary::Zero), &ObstacleMask::empty(g), SOURCE).unwrap();
    // Compare at cell centres 0.3..1.5 m from the source (>= 6 cells from it, >= 2.5 m =
    // 5 lambda from the boundary) along an axis and a diagonal.
    let mut worst: f64 = 0.0;
    for k in 6..=30 {
        for (dx, dy) in [(1, 0), (0, 1), (1, 1), (-1, 0)] {
            let (i, j) = (80 + dx * k, 80 + dy * k);
            let c = plume.cell_value(i as usize, j as usize).unwrap();
            let p = g.cell_center_m(i as usize, j as usize);
            let r = (p.x - SOURCE.x).hypot(p.y - SOURCE.y);
            let reference = free_space(r);
            worst = worst.max((c - reference).abs() / reference);
        }
    }
    eprintln!("free-space worst relative error {worst:.5}");
    // Stated tolerance: 1 % relative (measured 0.29 %; second-order FV on a 0.05 m grid; the point source is
    // smeared over one cell, whose O((h / r)^2) effect is < 1 % at r >= 0.3 m).
    assert!(worst < 0.01, "worst relative error {worst}");
}

#[test]
fn mass_balance_source_equals_decay_plus_outflow() {
    let g = Grid2::new(Point2::new(0.0, 0.0), 0.05, 80, 60).unwrap();
    let mask = ObstacleMask::from_fn(g, |p| (p.x - 2.5).abs() < 0.3 && (p.y - 1.5).abs() < 0.6);
    let source = Point3::new(1.0, 1.4, 0.0);
    for (cfg, name) in [
        (config(Boundary::Zero), "zero, no wind"),
        (
            GridPlumeConfig {
                wind_mps: Vector2::new(0.3, 0.1),
                decay_rate_hz: 0.01,
                ..config(Boundary::Open)
            },
            "open, wind",
        ),
        (
            GridPlumeConfig {
                wind_mps: Vector2::new(-0.2, 0.2),
                decay_rate_hz: 0.0,
                ..config(Boundary::Zero)
            },
            "zero, wind, no decay",
        ),
    ] {
        let plume = GridPlume::solve(&cfg, &mask, source).unwrap();
        let b = plume.mass_balance();
        assert!(
            b.relative_residual().abs() < 1e-9,
            "{name}: {b:?} residual {}",
            b.relative_residual()
        );
        assert!(b.boundary_outflow > 0.0);
        assert!(plume.cell_values().iter().all(|&c| c >= 0.0));
    }
}

#[test]
fn no_flux_wall_matches_image_source() {
    // Obstacle half-plane x >= 0.5 m; the fluid face of the wall is at x = 0.5 m. The source
    // sits at a cell centre 0.475 m from the wall; its image is mirrored across x = 0.5 m.
    let g = grid();
    let mask = ObstacleMask::from_fn(g, |p| p.x > 0.5);
    let plume = GridPlume::solve(&config(Boundary::Zero), &mask, SOURCE).unwrap();
    let image = Point2::new(1.0 - SOURCE.x, SOURCE.y);
    let lambda = (D / K).sqrt();
    let mut worst: f64 = 0.0;
    for (i, j) in [(70, 80), (74, 86), (80, 92), (84, 74), (89, 80), (75, 100)] {
        let p = g.cell_center_m(i, j);
        let r1 = (p.x - SOURCE.x).hypot(p.y - SOURCE.y);
        let r2 = (p.x - image.x).hypot(p.y - image.y);
        let reference =
            (bessel_k0(r1 / lambda) + bessel_k0(r2 / lambda)) / (2.0 * std::f64::consts::PI * D);
        let c = plume.cell_value(i, j).unwrap();
        worst = worst.max((c - reference).abs() / reference);
    }
    eprintln!("image-source worst relative error {worst:.5}");
    assert!(
        worst < 0.01,
        "worst relative error {worst} (measured 0.25 %)"
    );
    // Exactly no gas flux into the wall, and none inside it.
    for j in 0..g.ny() {
        assert_eq!(plume.gas_flux_east(89, j), Some(0.0));
        assert_eq!(plume.cell_value(95, j), Some(0.0));
    }
    // An absorbing (Zero) version of the same geometry would read lower at the wall: the
    // no-flux wall raises the concentration next to it above free space.
    let p = g.cell_center_m(89, 80);
    let r = (p.x - SOURCE.x).hypot(p.y - SOURCE.y);
    assert!(plume.cell_value(89, 80).unwrap() > 1.5 * free_space(r));
}

#[test]
fn enclosed_pocket_stays_clean_and_wind_goes_around_obstacles() {
    let g = Grid2::new(Point2::new(0.0, 0.0), 0.1, 60, 40).unwrap();
    // A closed square ring of obstacle cells around (4.5, 2.0), and a solid block at x ~ 2 m.
    let mask = ObstacleMask::from_fn(g, |p| {
        let (dx, dy) = ((p.x - 4.5).abs(), (p.y - 2.0).abs());
        let ring = dx.max(dy) > 0.6 && dx.max(dy) < 0.8;
        let block = (p.x - 2.0).abs() < 0.3 && (p.y - 2.0).abs() < 0.5;
        ring || block
    });
    let cfg = GridPlumeConfig {
        wind_mps: Vector2::new(0.5, 0.0),
        ..config(Boundary::Open)
    };
    let plume = GridPlume::solve(&cfg, &mask, Point3::new(0.5, 2.0, 0.0)).unwrap();
    assert_eq!(plume.concentration(&Point3::new(4.5, 2.0, 0.0)), 0.0);
    // Wind is zero inside the block and deflected around it.
    let w_in = plume.wind_at(&Point3::new(2.0, 2.0, 0.0)).unwrap();
    assert_eq!(w_in.norm(), 0.0);
    let w_side = plume.wind_at(&Point3::new(2.0, 2.65, 0.0)).unwrap();
    assert!(w_side.x > 0.5, "flow speeds up beside the block: {w_side}");
    // Gas is carried downwind: more at 1 m downwind than 1 m upwind of the source.
    let down = plume.concentration(&Point3::new(1.5, 2.0, 0.0));
    let up = plume.concentration(&Point3::new(-0.0 + 0.05, 2.0, 0.0));
    assert!(down > up);
    assert!(plume.mass_balance().relative_residual().abs() < 1e-9);
}

#[test]
fn solver_reuse_gives_identical_results() {
    let g = Grid2::new(Point2::new(0.0, 0.0), 0.1, 40, 40).unwrap();
    let solver = GridSolver::new(g).unwrap();
    let mask_a = ObstacleMask::from_fn(g, |p| p.x > 3.0 && p.y < 1.0);
    let mask_b = ObstacleMask::from_fn(g, |p| (p.x - 2.0).abs() < 0.2);
    let cfg = config(Boundary::Open);
    let src = Point3::new(1.0, 1.0, 0.0);
    let a1 = solver.solve(&cfg, &mask_a, src).unwrap();
    let _b = solver.solve(&cfg, &mask_b, src).unwrap();
    let a2 = solver.solve(&cfg, &mask_a, src).unwrap();
    let fresh = GridPlume::solve(&cfg, &mask_a, src).unwrap();
    let bits = |p: &GridPlume| {
        p.cell_values()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&a1), bits(&a2));
    assert_eq!(bits(&a1), bits(&fresh));
}

#[test]
fn source_is_the_maximum_and_bilinear_queries_are_continuous() {
    let g = grid();
    let plume = GridPlume::solve(&config(Boundary::Zero), &ObstacleMask::empty(g), SOURCE).unwrap();
    let peak = plume.concentration(&SOURCE);
    assert_eq!(Some(peak), plume.peak_concentration());
    let mut prev = plume.concentration(&Point3::new(0.0, 0.0, 0.0));
    for k in 1..200 {
        let c = plume.concentration(&Point3::new(0.005 * k as f64, 0.0, 0.0));
        assert!(c <= peak);
        assert!((c - prev).abs() < 0.05 * peak, "jump at step {k}");
        prev = c;
    }
}

#[test]
fn bad_inputs_are_typed_errors() {
    let g = Grid2::new(Point2::new(0.0, 0.0), 0.1, 20, 20).unwrap();
    let mask = ObstacleMask::from_fn(g, |p| p.x < 0.5);
    let cfg = config(Boundary::Open);
    assert!(matches!(
        GridPlume::solve(&cfg, &mask, Point3::new(0.25, 1.0, 0.0)),
        Err(PlumeError::SourceInObstacle { .. })
    ));
    assert!(matches!(
        GridPlume::solve(&cfg, &mask, Point3::new(5.0, 1.0, 0.0)),
        Err(PlumeError::SourceOutsideDomain { .. })
    ));
    let no_sink = GridPlumeConfig {
        decay_rate_hz: 0.0,
        ..cfg
    };
    assert!(matches!(
        GridPlume::solve(&no_sink, &mask, Point3::new(1.0, 1.0, 0.0)),
        Err(PlumeError::InvalidConfig(_))
    ));
    let nan_wind = GridPlumeConfig {
        wind_mps: Vector2::new(f64::NAN, 0.0),
        ..cfg
    };
    assert!(matches!(
        nan_wind.validate(),
        Err(PlumeError::InvalidWind { .. })
    ));
    let other = Grid2::new(Point2::new(0.0, 0.0), 0.1, 21, 20).unwrap();
    assert!(matches!(
        GridSolver::new(g).unwrap().solve(
            &cfg,
            &ObstacleMask::empty(other),
            Point3::new(1.0, 1.0, 0.0)
        ),
        Err(PlumeError::GridSize { .. })
    ));
    assert!(matches!(
        ObstacleMask::from_vec(g, vec![false; 3]),
        Err(PlumeError::GridSize { .. })
    ));
}
