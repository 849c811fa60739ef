//! Hand-worked cases for every term of Eq. 9–12 with the paper's constants.

#![allow(clippy::unwrap_used, reason = "tests fail loudly on setup errors")]

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use approx::assert_abs_diff_eq;
use gasnav_reward::{PathProgress, Reward, RewardConfig, RewardError, RewardInput};
use nalgebra::{Isometry2, Point2, Vector2};

fn pose(x: f64, y: f64, yaw: f64) -> Isometry2<f64> {
    Isometry2::new(Vector2::new(x, y), yaw)
}

fn reward() -> Reward {
    Reward::new(RewardConfig::default()).unwrap()
}

/// A step far from obstacles toward a goal at (3, 0).
fn base() -> RewardInput {
    let goal = Point2::new(3.0, 0.0);
    RewardInput {
        pose_before: pose(0.0, 0.0, 0.0),
        pose_after: pose(0.0, 0.0, 0.0),
        goal_before: goal,
        goal_after: goal,
        clearance_m: 2.0,
        collided: false,
    }
}

#[test]
fn paper_constants_are_the_default() {
    let c = RewardConfig::default();
    assert_eq!(
        (
            c.collision_reward,
            c.goal_reward,
            c.step_reward,
            c.yaw_gain,
            c.obstacle_gain,
            c.guide_gain
        ),
        (-5.0, 5.0, -0.01, 0.5, 0.35, 0.07)
    );
    assert_eq!(
        (c.safe_distance_m, c.robot_radius_m, c.goal_tolerance_m),
        (0.6, 0.1, 0.2)
    );
    // The wait term is not in the paper: off by default.
    assert_eq!(c.wait_reward, 0.0);
    assert_abs_diff_eq!(
        c.clearance_from_centre_distance(0.35),
        0.25,
        epsilon = 1e-12
    );
}

#[test]
fn approaching_is_rewarded_and_retreating_penalised() {
    let r = reward();
    let mut input = base();
    input.pose_after = pose(0.25, 0.0, 0.0);
    let t = r.evaluate(&input).unwrap();
    assert_abs_diff_eq!(t.guide, 0.07 * 0.25, epsilon = 1e-12);
    assert_abs_diff_eq!(t.goal_distance_before_m, 3.0, epsilon = 1e-12);
    assert_abs_diff_eq!(t.goal_distance_after_m, 2.75, epsilon = 1e-12);
    assert_eq!((t.yaw, t.obstacle, t.step), (0.0, 0.0, -0.01));
    assert_abs_diff_eq!(t.total, 0.0175 - 0.01, epsilon = 1e-12);
    assert!(!t.goal_reached && !t.collision && !t.goal_changed);

    input.pose_before = pose(0.25, 0.0, 0.0);
    input.pose_after = pose(0.0, 0.0, 0.0);
    let t = r.evaluate(&input).unwrap();
    assert_abs_diff_eq!(t.guide, -0.0175, epsilon = 1e-12);
}

#[test]
fn turning_toward_the_goal_is_rewarded() {
    let r = reward();
    let mut input = base();
    // Goal straight ahead at (3, 0); the robot turns from facing +y (error -pi/2) to +pi/4 (error -pi/4).
    input.pose_before = pose(0.0, 0.0, FRAC_PI_2);
    input.pose_after = pose(0.0, 0.0, FRAC_PI_4);
    let t = r.evaluate(&input).unwrap();
    assert_abs_diff_eq!(t.yaw_error_before_rad, -FRAC_PI_2, epsilon = 1e-12);
    assert_abs_diff_eq!(t.yaw_error_after_rad, -FRAC_PI_4, epsilon = 1e-12);
    assert_abs_diff_eq!(t.yaw, 0.5 * FRAC_PI_4, epsilon = 1e-12);
    assert_eq!(t.guide, 0.0);
    // Turning away is penalised by the same amount.
    std::mem::swap(&mut input.pose_before, &mut input.pose_after);
    assert_abs_diff_eq!(
        r.evaluate(&input).unwrap().yaw,
        -0.5 * FRAC_PI_4,
        epsilon = 1e-12
    );
}

#[test]
fn yaw_error_wraps_around_pi() {
    let r = reward();
    let mut input = base();
    // Goal behind the robot at (-3, 0): heading 0 -> error pi; heading -170 deg -> error -10 deg... of the
    // other side: |wrap(pi - (-170 deg))| = 10 deg. Turning clockwise through -pi/2 to -170 deg gains 170 deg.
    input.goal_after = Point2::new(-3.0, 0.0);
    input.goal_before = input.goal_after;
    input.pose_before = pose(0.0, 0.0, 0.0);
    input.pose_after = pose(0.0, 0.0, (-170.0_f64).to_radians());
    let t = r.evaluate(&input).unwrap();
    assert_abs_diff_eq!(t.yaw_error_before_rad, PI, epsilon = 1e-12);
    assert_abs_diff_eq!(
        t.yaw_error_after_rad,
        (-10.0_f64).to_radians(),
        epsilon = 1e-12
    );
    assert_abs_diff_eq!(t.yaw, 0.5 * 170.0_f64.to_radians(), epsilon = 1e-12);
}

#[test]
fn entering_the_safe_distance_is_penalised_linearly() {
    let r = reward();
    let mut input = base();
    for (clearance, expected) in [
        (0.6, 0.0),
        (0.7, 0.0),
        (0.5, -0.35 * 0.1),
        (0.2, -0.35 * 0.4),
        (0.01, -0.35 * 0.59),
    ] {
        input.clearance_m = clearance;
        let t = r.evaluate(&input).unwrap();
        assert_abs_diff_eq!(t.obstacle, expected, epsilon = 1e-12);
        assert!(!t.collision);
    }
    input.clearance_m = f64::INFINITY;
    assert_eq!(r.evaluate(&input).unwrap().obstacle, 0.0);
}

#[test]
fn collision_gives_r_collision() {
    let r = reward();
    let mut input = base();
    input.collided = true;
    input.clearance_m = 0.05;
    let t = r.evaluate(&input).unwrap();
    assert!(t.collision);
    assert_eq!(t.obstacle, -5.0);
    assert_abs_diff_eq!(t.total, -5.01, epsilon = 1e-12);
    // Zero or negative clearance is a collision even without the flag.
    input.collided = false;
    input.clearance_m = 0.0;
    assert_eq!(r.evaluate(&input).unwrap().obstacle, -5.0);
    input.clearance_m = -0.02;
    assert!(r.evaluate(&input).unwrap().collision);
}

#[test]
fn reaching_the_goal_gives_r_goal() {
    let r = reward();
    let mut input = base();
    input.pose_before = pose(2.6, 0.0, 0.0);
    input.pose_after = pose(2.85, 0.0, 0.0);
    let t = r.evaluate(&input).unwrap();
    assert!(t.goal_reached);
    assert_eq!(t.guide, 5.0);
    // Within L_g the heading error is 0, so the yaw term only counts the error left behind (0 here).
    assert_eq!(t.yaw_error_after_rad, 0.0);
    assert_abs_diff_eq!(t.total, 5.0 - 0.01, epsilon = 1e-12);
    // Just outside the tolerance: dense term only.
    input.pose_after = pose(2.79, 0.0, 0.0);
    let t = r.evaluate(&input).unwrap();
    assert!(!t.goal_reached);
    assert_abs_diff_eq!(t.guide, 0.07 * 0.19, epsilon = 1e-12);
}

#[test]
fn a_goal_already_within_l_g_pays_no_r_goal() {
    // A goal proposed 0.1 m from the robot: staying put must not earn r_goal on every step.
    let r = reward();
    let mut input = base();
    input.pose_before = pose(2.9, 0.0, 0.0);
    input.pose_after = pose(2.9, 0.0, 0.0);
    let t = r.evaluate(&input).unwrap();
    assert!(!t.goal_reached);
    assert_eq!(t.guide, 0.0);
    assert_abs_diff_eq!(t.total, -0.01, epsilon = 1e-12);
    // Moving while still within L_g pays only the dense term (0.05 m farther away).
    input.pose_after = pose(2.85, 0.0, 0.0);
    let t = r.evaluate(&input).unwrap();
    assert!(!t.goal_reached);
    assert_abs_diff_eq!(t.guide, -0.07 * 0.05, epsilon = 1e-12);
}

#[test]
fn a_moved_goal_measures_both_distances_to_the_new_goal() {
    let r = reward();
    let mut input = base();
    input.goal_before = Point2::new(3.0, 0.0);
    input.goal_after = Point2::new(0.0, 4.0);
    input.pose_after = pose(0.0, 1.0, 0.0);
    let t = r.evaluate(&input).unwrap();
    assert!(t.goal_changed);
    assert_abs_diff_eq!(t.goal_distance_before_m, 4.0, epsilon = 1e-12);
    assert_abs_diff_eq!(t.goal_distance_after_m, 3.0, epsilon = 1e-12);
    assert_abs_diff_eq!(t.guide, 0.07, epsilon = 1e-12);
    // Both heading errors are to the new goal (pi/2 to the left): unchanged, so no yaw term.
    assert_abs_diff_eq!(t.yaw_error_before_rad, FRAC_PI_2, epsilon = 1e-12);
    assert_eq!(t.yaw, 0.0);
}

#[test]
fn totals_are_the_sum_of_terms() {
    let r = reward();
    let mut input = base();
    input.pose_before = pose(0.0, 0.0, 0.3);
    input.pose_after = pose(0.2, 0.05, 0.1);
    input.clearance_m = 0.3;
    let t = r.evaluate(&input).unwrap();
    assert_abs_diff_eq!(
        t.total,
        t.yaw + t.obstacle + t.guide + t.step,
        epsilon = 1e-15
    );
    assert!(t.yaw > 0.0 && t.guide > 0.0 && t.obstacle < 0.0);
}

#[test]
fn waiting_is_charged_only_when_configured() {
    // Standing still far from the goal: with the paper's constants only p_r, and the wait is
    // reported but costs nothing.
    let mut input = base();
    let t = reward().evaluate(&input).unwrap();
    assert!(t.waited);
    assert_eq!((t.wait, t.total), (0.0, -0.01));
    let waiting = Reward::new(RewardConfig {
        wait_reward: -0.05,
        ..Default::default()
    })
    .unwrap();
    let t = waiting.evaluate(&input).unwrap();
    assert!(t.waited);
    assert_eq!(t.wait, -0.05);
    assert_abs_diff_eq!(t.total, -0.06, epsilon = 1e-15);
    assert_abs_diff_eq!(
        t.total,
        t.yaw + t.obstacle + t.guide + t.step + t.wait,
        epsilon = 1e-15
    );
    // A turn in place or a short step is not a wait; motion just under both tolerances is.
    for (after, waited) in [
        (pose(0.0, 0.0, 0.2), false),
        (pose(0.0, 0.0, -2e-3), false),
        (pose(0.083, 0.0, 0.0), false),
        (pose(0.0, 2e-3, 0.0), false),
        (pose(5e-4, 5e-4, 5e-4), true),
    ] {
        input.pose_after = after;
        let t = waiting.evaluate(&input).unwrap();
        assert_eq!(t.waited, waited, "{after:?}");
        assert_eq!(t.wait, if waited { -0.05 } else { 0.0 });
    }
    // A heading that wraps from just below pi to just above -pi has barely turned.
    input.pose_before = pose(1.0, 1.0, std::f64::consts::PI - 1e-4);
    input.pose_after = pose(1.0, 1.0, -std::f64::consts::PI + 1e-4);
    assert!(
        waiting
            .config()
            .is_wait(&input.pose_before, &input.pose_after)
    );
    // With `wait_rotation_rad = inf` a turn in place is a wait too; a forward step still is not.
    let config: RewardConfig =
        toml::from_str("wait_reward = -0.05\nwait_rotation_rad = inf").unwrap();
    let turns = Reward::new(config).unwrap();
    let mut input = base();
    input.pose_after = pose(0.0, 0.0, 0.2);
    assert_eq!(turns.evaluate(&input).unwrap().wait, -0.05);
    input.pose_after = pose(0.083, 0.0, 0.0);
    assert!(!turns.evaluate(&input).unwrap().waited);
}

#[test]
fn invalid_inputs_and_configs_are_typed_errors() {
    let r = reward();
    let mut input = base();
    input.clearance_m = f64::NAN;
    assert!(matches!(
        r.evaluate(&input),
        Err(RewardError::InvalidInput {
            what: "clearance_m",
            ..
        })
    ));
    let mut input = base();
    input.goal_after = Point2::new(f64::INFINITY, 0.0);
    assert!(matches!(
        r.evaluate(&input),
        Err(RewardError::InvalidInput {
            what: "goal_after",
            ..
        })
    ));
    let mut input = base();
    input.pose_after = pose(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        r.evaluate(&input),
        Err(RewardError::InvalidInput {
            what: "pose_after",
            ..
        })
    ));
    for config in [
        RewardConfig {
            collision_reward: 1.0,
            ..Default::default()
        },
        RewardConfig {
            safe_distance_m: 0.0,
            ..Default::default()
        },
        RewardConfig {
            guide_gain: f64::NAN,
            ..Default::default()
        },
        RewardConfig {
            goal_tolerance_m: -0.1,
            ..Default::default()
        },
        RewardConfig {
            wait_reward: 0.01,
            ..Default::default()
        },
        RewardConfig {
            wait_reward: f64::NEG_INFINITY,
            ..Default::default()
        },
        RewardConfig {
            wait_translation_m: 0.0,
            ..Default::default()
        },
        RewardConfig {
            wait_rotation_rad: f64::NAN,
            ..Default::default()
        },
        RewardConfig {
            wait_rotation_rad: -1.0,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            Reward::new(config),
            Err(RewardError::InvalidConfig { .. })
        ));
    }
}

#[test]
fn config_and_terms_serialise() {
    let config: RewardConfig = toml::from_str("guide_gain = 0.1\nsafe_distance_m = 0.5").unwrap();
    assert_eq!(config.guide_gain, 0.1);
    assert_eq!(config.goal_reward, 5.0);
    assert!(toml::from_str::<RewardConfig>("beta_q = 1.0").is_err());
    let back: RewardConfig = toml::from_str(&toml::to_string(&config).unwrap()).unwrap();
    assert_eq!(back, config);
    let terms = reward().evaluate(&base()).unwrap();
    let json = serde_json::to_string(&terms).unwrap();
    assert!(json.contains("\"guide\"") && json.contains("\"total\""));
}

#[test]
fn a_straight_path_gives_the_paper_terms_bit_for_bit() {
    let r = reward();
    let mut input = base();
    input.pose_after = pose(0.2, 0.05, 0.3);
    let goal = input.goal_after;
    let straight = PathProgress {
        length_before_m: (goal - Point2::new(0.0, 0.0)).norm(),
        length_after_m: (goal - Point2::new(0.2, 0.05)).norm(),
        heading_target_before: goal,
        heading_target_after: goal,
    };
    assert_eq!(
        r.evaluate_along(&input, &straight).unwrap(),
        r.evaluate(&input).unwrap()
    );
}

#[test]
fn a_detour_along_the_path_is_paid_while_it_is_driven() {
    let r = reward();
    // A box between the robot and the goal at (3, 0): the path leaves via (0.5, 1).
    let mut input = base();
    input.pose_before = pose(0.0, 0.0, FRAC_PI_2);
    input.pose_after = pose(0.0, 0.1, FRAC_PI_2);
    let straight = r.evaluate(&input).unwrap();
    assert!(straight.guide < 0.0, "the straight terms charge the detour");
    assert!(straight.yaw < 0.0);
    let path = PathProgress {
        length_before_m: 4.0,
        length_after_m: 3.9,
        heading_target_before: Point2::new(0.0, 0.5),
        heading_target_after: Point2::new(0.0, 0.6),
    };
    let t = r.evaluate_along(&input, &path).unwrap();
    assert_abs_diff_eq!(t.guide, 0.07 * 0.1, epsilon = 1e-12);
    assert_abs_diff_eq!(t.yaw, 0.0, epsilon = 1e-12);
    assert_abs_diff_eq!(t.goal_distance_before_m, 4.0);
    assert_abs_diff_eq!(t.goal_distance_after_m, 3.9);
    assert!(!t.goal_reached);
    // Reaching the goal is still the straight distance within L_g.
    let mut arrive = base();
    arrive.pose_before = pose(2.7, 0.0, 0.0);
    arrive.pose_after = pose(2.85, 0.0, 0.0);
    let path = PathProgress {
        length_before_m: 0.3,
        length_after_m: 0.15,
        heading_target_before: arrive.goal_after,
        heading_target_after: arrive.goal_after,
    };
    let t = r.evaluate_along(&arrive, &path).unwrap();
    assert!(t.goal_reached);
    assert_abs_diff_eq!(t.guide, 5.0);
}

#[test]
fn bad_path_quantities_are_typed_errors() {
    let r = reward();
    let input = base();
    let good = PathProgress {
        length_before_m: 3.0,
        length_after_m: 3.0,
        heading_target_before: input.goal_after,
        heading_target_after: input.goal_after,
    };
    for bad in [
        PathProgress {
            length_before_m: f64::NAN,
            ..good
        },
        PathProgress {
            length_after_m: -1.0,
            ..good
        },
        PathProgress {
            length_after_m: f64::INFINITY,
            ..good
        },
        PathProgress {
            heading_target_after: Point2::new(f64::NAN, 0.0),
            ..good
        },
    ] {
        assert!(matches!(
            r.evaluate_along(&input, &bad),
            Err(RewardError::InvalidInput { .. })
        ));
    }
}
