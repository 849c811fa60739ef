//! Properties of the shortest-free-path field on generated scenes.

#![allow(clippy::unwrap_used, reason = "tests fail loudly on setup errors")]

use gasnav_sim::{OccupancyGrid, PathField, Scene, SceneConfig};
use nalgebra::Point2;
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x6a5_0018),
        ..ProptestConfig::default()
    })]

    /// On random S_r scenes: no path is shorter than the straight line to the source, the
    /// start (which the generator keeps clear) has a path, the path length falls along the
    /// lookahead, and the lookahead point lies within its distance (plus a cell) of the query.
    #[test]
    fn path_lengths_bound_straight_lines_and_fall_along_the_lookahead(
        seed in 0u64..10_000,
        boxes in 0usize..40,
        qx in -1.9f64..1.9,
        qy in -1.9f64..1.9,
    ) {
        let scene = Scene::generate(&SceneConfig::random(4.0, boxes), seed).unwrap();
        let grid = OccupancyGrid::build(&scene.room, &scene.obstacles, 0.05, 0.1).unwrap();
        let field = PathField::new(grid, &scene.source).unwrap();
        let start = scene.start.position();
        let from_start = field.length_m(&start);
        prop_assert!(from_start.is_some(), "the start has no path to the source");
        for p in [start, Point2::new(qx, qy)] {
            let Some(length) = field.length_m(&p) else { continue };
            prop_assert!(length >= (scene.source - p).norm() - 1e-9);
            let ahead = field.lookahead(&p, 0.5).unwrap();
            prop_assert!((ahead - p).norm() <= 0.5 + 0.2, "{p} -> {ahead}");
            let ahead_length = field.length_m(&ahead).unwrap();
            prop_assert!(ahead_length <= length + 1e-9, "{ahead_length} > {length}");
        }
    }
}
