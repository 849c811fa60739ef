//! Scene generators of the paper (Sec. V-C): S_r, S_d, S_c, S_m.
//!
//! A scene is a walled room with obstacles, a start pose and a gas-source position. Generation is
//! seeded (`ChaCha8Rng::seed_from_u64(seed)`), so the same config and seed give the same scene bit
//! for bit. Obstacles are placed one by one by rejection (inside the walls, at least
//! `obstacle_gap_m` from every earlier obstacle); the start and the source are drawn on free cells
//! of an occupancy grid inflated by `robot_radius_m`, at least `min_start_source_distance_m`
//! apart, and are accepted only if a 4-connected free path joins them. Every loop is bounded:
//! a request that cannot be met (e.g. 400 boxes in 4 x 4 m) returns [`SimError::SceneGeneration`].
//!
//! Beyond the paper, three training mixes: a range of obstacle counts
//! ([`SceneConfig::obstacle_count_max`]), S_d's movers among the still obstacles of the other
//! families ([`SceneConfig::mover_count`]) and S_r boxes of random heights, all or a share of
//! them ([`SceneConfig::box_height_range_m`], [`SceneConfig::box_height_fraction`]).

use nalgebra::{Point2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::geometry;
use crate::grid::OccupancyGrid;
use crate::obstacle::{Motion, Obstacle, ObstacleKind, Room};
use crate::pose::Pose2;

/// Which of the paper's scene families to generate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum SceneKind {
    /// S_r: identical 0.2 x 0.2 x 0.3 m wooden boxes.
    Random,
    /// S_d: moving 0.2 x 0.2 x 0.3 m objects at constant velocity, bouncing.
    Dynamic,
    /// S_c: wooden boxes of random sizes (0.1–0.5 m sides, 0.15–0.6 m tall).
    Complex,
    /// S_m: a mix of wooden boxes, cardboard boxes and oil drums of random sizes.
    Mixed,
}

/// Scene-generation parameters. `Default` is the paper's training scene S_r 4 x 4 m / 20 boxes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneConfig {
    /// Scene family.
    pub kind: SceneKind,
    /// Room inner size along x (m).
    pub room_size_x_m: f64,
    /// Room inner size along y (m).
    pub room_size_y_m: f64,
    /// Wall and ceiling height (m).
    pub room_height_m: f64,
    /// Number of obstacles (count); the smallest number when `obstacle_count_max` is set.
    pub obstacle_count: usize,
    /// When set, each scene draws its obstacle count uniformly from
    /// `obstacle_count..=obstacle_count_max` (a density mix for training; count). `None` (the
    /// paper's scenes) draws nothing, so fixed-count scenes do not change.
    pub obstacle_count_max: Option<usize>,
    /// How many of the obstacles move (count; the first ones placed), at a constant velocity
    /// drawn as S_d's movers' (`mover_speed_min_m_s..mover_speed_max_m_s`, a uniform heading),
    /// bouncing off walls and each other: movers among still obstacles, a training mix not in
    /// the paper. In S_r a mover is S_d's moving box; in S_c and S_m the obstacle drawn moves.
    /// At most `obstacle_count`; ignored by [`SceneKind::Dynamic`], whose obstacles all move.
    /// 0 (the paper's scenes) draws nothing, so still scenes do not change.
    pub mover_count: usize,
    /// S_r's still boxes draw their height uniformly from `[min, max]` (m; a training mix, not
    /// in the paper). `None` (the paper's scenes) keeps the 0.3 m box and draws nothing, so
    /// scenes do not change. Ignored by the other families and by movers.
    pub box_height_range_m: Option<[f64; 2]>,
    /// The share of S_r's still boxes whose height is drawn from `box_height_range_m` (fraction
    /// in [0, 1]; a training mix, not in the paper): each box, independently, draws from the
    /// range with this probability and is the paper's 0.3 m box otherwise. 1 (the default)
    /// draws every height from the range and draws nothing else, so scenes made before the
    /// field existed do not change. Ignored while `box_height_range_m` is `None`.
    pub box_height_fraction: f64,
    /// Whether boxes get a uniformly random yaw (otherwise axis-aligned).
    pub random_yaw: bool,
    /// Minimum footprint gap between obstacles (m).
    pub obstacle_gap_m: f64,
    /// Minimum straight-line distance between start and source (m).
    pub min_start_source_distance_m: f64,
    /// Inflation radius for start/source cells and the path check; the robot's turning radius (m;
    /// 0.135 for the shipped Burger footprint).
    pub robot_radius_m: f64,
    /// Extra distance kept between the start and moving obstacles (m).
    pub mover_start_clearance_m: f64,
    /// Cell side of the path-check grid (m).
    pub grid_resolution_m: f64,
    /// Minimum speed of S_d movers (m/s).
    pub mover_speed_min_m_s: f64,
    /// Maximum speed of S_d movers (m/s).
    pub mover_speed_max_m_s: f64,
    /// Largest total obstacle footprint as a fraction of the floor area (fraction in (0, 1)).
    pub max_fill_fraction: f64,
    /// Whole-scene attempts before giving up (count).
    pub max_attempts: usize,
    /// Random poses tried per obstacle within one attempt (count).
    pub placement_tries: usize,
    /// Start/source pairs tried per attempt (count).
    pub endpoint_tries: usize,
}

impl Default for SceneConfig {
    fn default() -> Self {
        Self {
            kind: SceneKind::Random,
            room_size_x_m: 4.0,
            room_size_y_m: 4.0,
            room_height_m: 2.5,
            obstacle_count: 20,
            obstacle_count_max: None,
            mover_count: 0,
            box_height_range_m: None,
            box_height_fraction: 1.0,
            random_yaw: true,
            obstacle_gap_m: 0.0,
            min_start_source_distance_m: 1.0,
            robot_radius_m: 0.135,
            mover_start_clearance_m: 0.5,
            grid_resolution_m: 0.05,
            mover_speed_min_m_s: 0.05,
            mover_speed_max_m_s: 0.15,
            max_fill_fraction: 0.5,
            max_attempts: 50,
            placement_tries: 500,
            endpoint_tries: 50,
        }
    }
}

impl SceneConfig {
    /// S_r: a `size_m` x `size_m` room with `boxes` 0.2 x 0.2 x 0.3 m boxes (paper: 4/10–30, 8/40–120).
    #[must_use]
    pub fn random(size_m: f64, boxes: usize) -> Self {
        Self {
            room_size_x_m: size_m,
            room_size_y_m: size_m,
            obstacle_count: boxes,
            ..Self::default()
        }
    }

    /// S_d: 4 x 4 m with 10 moving objects.
    #[must_use]
    pub fn dynamic() -> Self {
        Self {
            kind: SceneKind::Dynamic,
            obstacle_count: 10,
            ..Self::default()
        }
    }

    /// S_c: 4 x 4 m with 30 boxes of different sizes.
    #[must_use]
    pub fn complex() -> Self {
        Self {
            kind: SceneKind::Complex,
            obstacle_count: 30,
            ..Self::default()
        }
    }

    /// S_m: 4 x 4 m with 30 wooden boxes, cardboard boxes and oil drums.
    #[must_use]
    pub fn mixed() -> Self {
        Self {
            kind: SceneKind::Mixed,
            obstacle_count: 30,
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: f64, reason| {
            Err(SimError::InvalidConfig {
                field,
                value,
                reason,
            })
        };
        for (field, v) in [
            ("room_size_x_m", self.room_size_x_m),
            ("room_size_y_m", self.room_size_y_m),
            ("room_height_m", self.room_height_m),
            ("grid_resolution_m", self.grid_resolution_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, v, "must be positive and finite");
            }
        }
        for (field, v) in [
            ("obstacle_gap_m", self.obstacle_gap_m),
            (
                "min_start_source_distance_m",
                self.min_start_source_distance_m,
            ),
            ("robot_radius_m", self.robot_radius_m),
            ("mover_start_clearance_m", self.mover_start_clearance_m),
            ("mover_speed_min_m_s", self.mover_speed_min_m_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v, "must be >= 0 and finite");
            }
        }
        if !(self.mover_speed_max_m_s.is_finite()
            && self.mover_speed_max_m_s >= self.mover_speed_min_m_s)
        {
            return bad(
                "mover_speed_max_m_s",
                self.mover_speed_max_m_s,
                "must be finite and >= mover_speed_min_m_s",
            );
        }
        if !(self.max_fill_fraction > 0.0 && self.max_fill_fraction < 1.0) {
            return bad(
                "max_fill_fraction",
                self.max_fill_fraction,
                "must be in (0, 1)",
            );
        }
        for (field, v) in [
            ("max_attempts", self.max_attempts),
            ("placement_tries", self.placement_tries),
            ("endpoint_tries", self.endpoint_tries),
        ] {
            if v == 0 {
                return bad(field, 0.0, "must be at least 1");
            }
        }
        if let Some(max) = self.obstacle_count_max
            && max < self.obstacle_count
        {
            return bad(
                "obstacle_count_max",
                max as f64,
                "must be >= obstacle_count",
            );
        }
        if let Some([lo, hi]) = self.box_height_range_m
            && !(lo.is_finite()
                && hi.is_finite()
                && lo > 0.0
                && lo <= hi
                && hi <= self.room_height_m)
        {
            return bad(
                "box_height_range_m",
                if lo.is_finite() && lo > 0.0 { hi } else { lo },
                "must be 0 < min <= max <= room_height_m",
            );
        }
        if !(0.0..=1.0).contains(&self.box_height_fraction) {
            return bad(
                "box_height_fraction",
                self.box_height_fraction,
                "must be in [0, 1]",
            );
        }
        if self.kind != SceneKind::Dynamic && self.mover_count > self.obstacle_count {
            return bad(
                "mover_count",
                self.mover_count as f64,
                "must be <= obstacle_count",
            );
        }
        if self.room_size_x_m * self.room_size_y_m
            / (self.grid_resolution_m * self.grid_resolution_m)
            > 1.0e7
        {
            return bad(
                "grid_resolution_m",
                self.grid_resolution_m,
                "grid would exceed 1e7 cells",
            );
        }
        Ok(())
    }
}

/// A generated scene: room, obstacles at t = 0, start pose and gas-source position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Scene family it was drawn from.
    pub kind: SceneKind,
    /// The walled room.
    pub room: Room,
    /// Obstacles (poses at t = 0).
    pub obstacles: Vec<Obstacle>,
    /// Robot start pose (`base_footprint` in `map`).
    pub start: Pose2,
    /// Gas-source position on the floor (m).
    pub source: Point2<f64>,
}

impl Scene {
    /// Generates a scene from `config` with `seed`.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] for a bad config; [`SimError::SceneGeneration`] when the request
    /// cannot be met within the attempt budget (too many or too large obstacles, no free path).
    pub fn generate(config: &SceneConfig, seed: u64) -> Result<Self> {
        Self::generate_with(config, seed, |_, _, _| true)
    }

    /// As [`Scene::generate`], but a start is kept only if `accept_start(room, obstacles,
    /// start)` holds; a rejected one is redrawn like a start without a free path (e.g. with
    /// [`EscapeCheck::can_leave`](crate::EscapeCheck::can_leave), which needs the robot). The
    /// predicate is asked only about starts that pass every other check, so a seed whose first
    /// such start is accepted gives exactly the scene of [`Scene::generate`].
    ///
    /// # Errors
    /// As [`Scene::generate`].
    pub fn generate_with(
        config: &SceneConfig,
        seed: u64,
        mut accept_start: impl FnMut(&Room, &[Obstacle], &Pose2) -> bool,
    ) -> Result<Self> {
        config.validate()?;
        let room = Room::new(
            config.room_size_x_m,
            config.room_size_y_m,
            config.room_height_m,
        )?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mean_area = match config.kind {
            SceneKind::Random | SceneKind::Dynamic => 0.04,
            SceneKind::Complex => 0.09,
            SceneKind::Mixed => 0.08,
        };
        let floor = config.room_size_x_m * config.room_size_y_m;
        let most = config.obstacle_count_max.unwrap_or(config.obstacle_count);
        let demand = mean_area * most as f64;
        if demand > config.max_fill_fraction * floor {
            return Err(SimError::SceneGeneration {
                reason: format!(
                    "{most} obstacles need about {demand:.2} m^2, more than {:.0}% of the {floor:.2} m^2 floor",
                    100.0 * config.max_fill_fraction
                ),
                attempts: 0,
            });
        }
        let count = if most > config.obstacle_count {
            rng.random_range(config.obstacle_count..=most)
        } else {
            config.obstacle_count
        };
        let mut last_reason = String::new();
        let mut obstacles = Vec::with_capacity(count);
        for _attempt in 0..config.max_attempts {
            obstacles.clear();
            if let Err(reason) = place_obstacles(config, count, &room, &mut rng, &mut obstacles) {
                last_reason = reason;
                continue;
            }
            let grid = OccupancyGrid::build(
                &room,
                &obstacles,
                config.grid_resolution_m,
                config.robot_radius_m,
            )?;
            let free: Vec<(usize, usize)> = (0..grid.height)
                .flat_map(|iy| (0..grid.width).map(move |ix| (ix, iy)))
                .filter(|&(ix, iy)| !grid.is_occupied(ix, iy))
                .collect();
            if free.is_empty() {
                last_reason = "no free cell for the robot".into();
                continue;
            }
            let mut accept = |start: &Pose2| accept_start(&room, &obstacles, start);
            match draw_endpoints(config, &grid, &free, &obstacles, &mut rng, &mut accept) {
                Some((start, source)) => {
                    return Ok(Self {
                        kind: config.kind,
                        room,
                        obstacles,
                        start,
                        source,
                    });
                }
                None => {
                    last_reason = "no start/source pair with a free path, the minimum \
                                   separation and an accepted start"
                        .into()
                }
            }
        }
        Err(SimError::SceneGeneration {
            reason: last_reason,
            attempts: config.max_attempts,
        })
    }

    /// Whether `p` lies inside the room and outside every obstacle footprint.
    #[must_use]
    pub fn is_free(&self, p: &Point2<f64>) -> bool {
        self.room.wall_distance_m(p) > 0.0
            && self.obstacles.iter().all(|o| o.signed_distance_m(p) > 0.0)
    }
}

/// Draws one obstacle; `moving` gives it S_d's constant-velocity motion (always in
/// [`SceneKind::Dynamic`]). The motion is drawn after the shape, so a still obstacle takes the
/// draws it always took.
fn draw_obstacle(
    config: &SceneConfig,
    room: &Room,
    moving: bool,
    rng: &mut ChaCha8Rng,
) -> Result<Obstacle> {
    let (hx, hy) = (0.5 * room.size_x_m, 0.5 * room.size_y_m);
    let x = rng.random_range(-hx..hx);
    let y = rng.random_range(-hy..hy);
    let yaw = if config.random_yaw {
        rng.random_range(-std::f64::consts::PI..std::f64::consts::PI)
    } else {
        0.0
    };
    let pose = Pose2::new(x, y, yaw);
    let moving = moving || config.kind == SceneKind::Dynamic;
    let still = match config.kind {
        SceneKind::Random | SceneKind::Dynamic => {
            let (kind, height) = match config.box_height_range_m {
                _ if moving => (ObstacleKind::Mover, 0.3),
                Some([lo, hi])
                    if config.kind == SceneKind::Random
                        && (config.box_height_fraction >= 1.0
                            || rng.random_bool(config.box_height_fraction)) =>
                {
                    (ObstacleKind::WoodenBox, rng.random_range(lo..=hi))
                }
                _ => (ObstacleKind::WoodenBox, 0.3),
            };
            Obstacle::new_box(kind, pose, 0.2, 0.2, height)
        }
        SceneKind::Complex => {
            let sx = rng.random_range(0.1..0.5);
            let sy = rng.random_range(0.1..0.5);
            let h = rng.random_range(0.15..0.6);
            Obstacle::new_box(ObstacleKind::WoodenBox, pose, sx, sy, h)
        }
        SceneKind::Mixed => match rng.random_range(0..3u8) {
            0 => {
                let (sx, sy, h) = (
                    rng.random_range(0.15..0.4),
                    rng.random_range(0.15..0.4),
                    rng.random_range(0.2..0.5),
                );
                Obstacle::new_box(ObstacleKind::WoodenBox, pose, sx, sy, h)
            }
            1 => {
                let (sx, sy, h) = (
                    rng.random_range(0.2..0.5),
                    rng.random_range(0.2..0.5),
                    rng.random_range(0.1..0.4),
                );
                Obstacle::new_box(ObstacleKind::CardboardBox, pose, sx, sy, h)
            }
            _ => {
                let (r, h) = (rng.random_range(0.1..0.2), rng.random_range(0.6..0.9));
                Obstacle::new_cylinder(ObstacleKind::OilDrum, Point2::new(x, y), r, h)
            }
        },
    }?;
    if !moving {
        return Ok(still);
    }
    let speed = if config.mover_speed_max_m_s > config.mover_speed_min_m_s {
        rng.random_range(config.mover_speed_min_m_s..config.mover_speed_max_m_s)
    } else {
        config.mover_speed_min_m_s
    };
    let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    still.with_motion(Motion::ConstantVelocity {
        velocity_m_s: Vector2::new(heading.cos(), heading.sin()) * speed,
    })
}

fn place_obstacles(
    config: &SceneConfig,
    count: usize,
    room: &Room,
    rng: &mut ChaCha8Rng,
    out: &mut Vec<Obstacle>,
) -> std::result::Result<(), String> {
    for i in 0..count {
        let mut placed = false;
        for _ in 0..config.placement_tries {
            let o = draw_obstacle(config, room, i < config.mover_count, rng)
                .map_err(|e| e.to_string())?;
            if geometry::obstacle_wall_distance_m(&o, room) < 0.0 {
                continue;
            }
            if out
                .iter()
                .all(|p| geometry::obstacle_distance_m(&o, p) > config.obstacle_gap_m)
            {
                out.push(o);
                placed = true;
                break;
            }
        }
        if !placed {
            return Err(format!(
                "could not place obstacle {} of {count} without overlap",
                i + 1
            ));
        }
    }
    Ok(())
}

fn draw_endpoints(
    config: &SceneConfig,
    grid: &OccupancyGrid,
    free: &[(usize, usize)],
    obstacles: &[Obstacle],
    rng: &mut ChaCha8Rng,
    accept_start: &mut dyn FnMut(&Pose2) -> bool,
) -> Option<(Pose2, Point2<f64>)> {
    let pick = |rng: &mut ChaCha8Rng| {
        free.get(rng.random_range(0..free.len()))
            .map(|&(ix, iy)| grid.center_of(ix, iy))
    };
    for _ in 0..config.endpoint_tries {
        let start = pick(rng)?;
        let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        let source = pick(rng)?;
        if (source - start).norm() < config.min_start_source_distance_m {
            continue;
        }
        let movers_clear = obstacles.iter().filter(|o| o.is_moving()).all(|o| {
            o.signed_distance_m(&start) > config.robot_radius_m + config.mover_start_clearance_m
        });
        if !movers_clear {
            continue;
        }
        if grid.connected(&start, &source) {
            let start = Pose2::new(start.x, start.y, yaw);
            if accept_start(&start) {
                return Some((start, source));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generate_with_redraws_only_the_rejected_start() {
        let cfg = SceneConfig::random(4.0, 30);
        for seed in 0..20 {
            let plain = Scene::generate(&cfg, seed).unwrap();
            assert_eq!(
                Scene::generate_with(&cfg, seed, |_, _, _| true).unwrap(),
                plain
            );
            let first = plain.start;
            let mut asked = 0;
            let redrawn = Scene::generate_with(&cfg, seed, |room, obstacles, start| {
                asked += 1;
                assert_eq!((room, obstacles), (&plain.room, plain.obstacles.as_slice()));
                *start != first
            })
            .unwrap();
            assert_ne!(redrawn.start, first);
            assert!(asked >= 2);
            assert_eq!(redrawn.obstacles, plain.obstacles);
        }
        // A predicate that accepts nothing exhausts the budget with a clear error.
        let err = Scene::generate_with(&cfg, 1, |_, _, _| false).unwrap_err();
        assert!(matches!(err, SimError::SceneGeneration { .. }), "{err}");
    }

    #[test]
    fn impossible_request_is_an_error() {
        let err = Scene::generate(&SceneConfig::random(4.0, 400), 1).unwrap_err();
        assert!(matches!(err, SimError::SceneGeneration { .. }), "{err}");
        // Under the fill limit but too dense to place without overlap within the budget.
        let cfg = SceneConfig {
            max_fill_fraction: 0.99,
            max_attempts: 2,
            placement_tries: 20,
            ..SceneConfig::random(2.0, 90)
        };
        assert!(matches!(
            Scene::generate(&cfg, 1),
            Err(SimError::SceneGeneration { .. })
        ));
    }

    #[test]
    fn generated_scene_satisfies_its_constraints() {
        for (cfg, seed) in [
            (SceneConfig::random(4.0, 30), 3),
            (SceneConfig::random(8.0, 120), 4),
            (SceneConfig::dynamic(), 5),
            (SceneConfig::complex(), 6),
            (SceneConfig::mixed(), 7),
        ] {
            let s = Scene::generate(&cfg, seed).unwrap();
            assert_eq!(s.obstacles.len(), cfg.obstacle_count);
            assert!((s.source - s.start.position()).norm() >= cfg.min_start_source_distance_m);
            for (i, a) in s.obstacles.iter().enumerate() {
                assert!(geometry::obstacle_wall_distance_m(a, &s.room) >= 0.0);
                for b in &s.obstacles[i + 1..] {
                    assert!(geometry::obstacle_distance_m(a, b) > 0.0);
                }
                // Start and source keep the robot radius from every obstacle.
                assert!(a.signed_distance_m(&s.start.position()) > cfg.robot_radius_m);
                assert!(a.signed_distance_m(&s.source) > cfg.robot_radius_m);
            }
            assert!(s.is_free(&s.source));
            let grid = OccupancyGrid::build(
                &s.room,
                &s.obstacles,
                cfg.grid_resolution_m,
                cfg.robot_radius_m,
            )
            .unwrap();
            assert!(grid.connected(&s.start.position(), &s.source));
        }
    }

    #[test]
    fn obstacle_count_range_draws_every_count_and_leaves_fixed_scenes_alone() {
        let fixed = SceneConfig::random(4.0, 20);
        let ranged = SceneConfig {
            obstacle_count: 10,
            obstacle_count_max: Some(13),
            ..fixed.clone()
        };
        let counts: std::collections::BTreeSet<usize> = (0..40)
            .map(|seed| Scene::generate(&ranged, seed).unwrap().obstacles.len())
            .collect();
        assert_eq!(counts.into_iter().collect::<Vec<_>>(), vec![10, 11, 12, 13]);
        // A range of one count draws nothing: the same scenes as the fixed count.
        let degenerate = SceneConfig {
            obstacle_count_max: Some(20),
            ..fixed.clone()
        };
        for seed in 0..3 {
            assert_eq!(
                Scene::generate(&degenerate, seed).unwrap(),
                Scene::generate(&fixed, seed).unwrap()
            );
        }
        let backwards = SceneConfig {
            obstacle_count_max: Some(19),
            ..fixed
        };
        assert!(matches!(
            backwards.validate(),
            Err(SimError::InvalidConfig {
                field: "obstacle_count_max",
                ..
            })
        ));
        // The fill check uses the largest count.
        let too_many = SceneConfig {
            obstacle_count_max: Some(400),
            ..ranged
        };
        assert!(matches!(
            Scene::generate(&too_many, 1),
            Err(SimError::SceneGeneration { .. })
        ));
    }

    #[test]
    fn mover_count_moves_the_first_obstacles_and_keeps_them_off_the_start() {
        let cfg = SceneConfig {
            mover_count: 4,
            ..SceneConfig::random(4.0, 20)
        };
        for seed in 0..10 {
            let s = Scene::generate(&cfg, seed).unwrap();
            assert_eq!(s.obstacles.len(), 20);
            for (i, o) in s.obstacles.iter().enumerate() {
                assert_eq!(o.is_moving(), i < 4, "obstacle {i} of seed {seed}");
                let want = if i < 4 {
                    ObstacleKind::Mover
                } else {
                    ObstacleKind::WoodenBox
                };
                assert_eq!(o.kind, want);
                if let Motion::ConstantVelocity { velocity_m_s } = o.motion {
                    let speed = velocity_m_s.norm();
                    assert!(
                        (cfg.mover_speed_min_m_s..=cfg.mover_speed_max_m_s).contains(&speed),
                        "{speed}"
                    );
                    assert!(
                        o.signed_distance_m(&s.start.position())
                            > cfg.robot_radius_m + cfg.mover_start_clearance_m
                    );
                }
            }
        }
        // In S_m the drawn obstacle itself moves, whatever its kind.
        let mixed = SceneConfig {
            mover_count: 3,
            ..SceneConfig::mixed()
        };
        let s = Scene::generate(&mixed, 2).unwrap();
        assert_eq!(s.obstacles.iter().filter(|o| o.is_moving()).count(), 3);
        assert!(s.obstacles.iter().all(|o| o.kind != ObstacleKind::Mover));
        // S_d's obstacles all move, whatever the count says.
        let dynamic = SceneConfig {
            mover_count: 2,
            ..SceneConfig::dynamic()
        };
        assert_eq!(
            Scene::generate(&dynamic, 3).unwrap(),
            Scene::generate(&SceneConfig::dynamic(), 3).unwrap()
        );
        let too_many = SceneConfig {
            mover_count: 21,
            ..SceneConfig::random(4.0, 20)
        };
        assert!(matches!(
            too_many.validate(),
            Err(SimError::InvalidConfig {
                field: "mover_count",
                ..
            })
        ));
        let c: SceneConfig = toml::from_str("mover_count = 3").unwrap();
        assert_eq!(c.mover_count, 3);
    }

    #[test]
    fn box_height_range_draws_still_box_heights_and_changes_nothing_else() {
        let cfg = SceneConfig {
            box_height_range_m: Some([0.1, 0.6]),
            mover_count: 2,
            ..SceneConfig::random(4.0, 20)
        };
        let mut heights = Vec::new();
        for seed in 0..10 {
            let s = Scene::generate(&cfg, seed).unwrap();
            assert_eq!(s.obstacles.len(), 20);
            for o in &s.obstacles {
                if o.is_moving() {
                    assert_eq!(o.height_m, 0.3);
                } else {
                    assert!((0.1..=0.6).contains(&o.height_m), "{}", o.height_m);
                    heights.push(o.height_m);
                }
            }
        }
        assert!(heights.iter().any(|&h| h < 0.2) && heights.iter().any(|&h| h > 0.5));
        // Unset, the paper's scenes; other families ignore the range.
        let plain = SceneConfig::random(4.0, 20);
        assert!(
            Scene::generate(&plain, 4)
                .unwrap()
                .obstacles
                .iter()
                .all(|o| o.height_m == 0.3)
        );
        for family in [
            SceneConfig::dynamic(),
            SceneConfig::complex(),
            SceneConfig::mixed(),
        ] {
            let ranged = SceneConfig {
                box_height_range_m: Some([0.1, 0.6]),
                ..family.clone()
            };
            assert_eq!(
                Scene::generate(&ranged, 5).unwrap(),
                Scene::generate(&family, 5).unwrap()
            );
        }
        for bad in [[0.0, 0.5], [0.5, 0.4], [0.1, 3.0], [f64::NAN, 0.5]] {
            let c = SceneConfig {
                box_height_range_m: Some(bad),
                ..SceneConfig::random(4.0, 20)
            };
            assert!(
                matches!(
                    c.validate(),
                    Err(SimError::InvalidConfig {
                        field: "box_height_range_m",
                        ..
                    })
                ),
                "{bad:?}"
            );
        }
        let c: SceneConfig = toml::from_str("box_height_range_m = [0.1, 0.6]").unwrap();
        assert_eq!(c.box_height_range_m, Some([0.1, 0.6]));
        assert_eq!(c.box_height_fraction, 1.0);
    }

    #[test]
    fn box_height_fraction_draws_a_share_of_the_heights() {
        let share = |fraction: f64| {
            let cfg = SceneConfig {
                box_height_range_m: Some([0.1, 0.2]),
                box_height_fraction: fraction,
                ..SceneConfig::random(8.0, 80)
            };
            let (mut low, mut all) = (0usize, 0usize);
            for seed in 0..10 {
                for o in &Scene::generate(&cfg, seed).unwrap().obstacles {
                    all += 1;
                    if o.height_m == 0.3 {
                        continue;
                    }
                    assert!((0.1..=0.2).contains(&o.height_m), "{}", o.height_m);
                    low += 1;
                }
            }
            low as f64 / all as f64
        };
        // 800 boxes: a binomial share's standard error at 0.2 is 0.014.
        assert!((share(0.2) - 0.2).abs() < 0.06, "{}", share(0.2));
        assert_eq!(share(0.0), 0.0);
        assert_eq!(share(1.0), 1.0);
        // Without a range the fraction draws nothing: the paper's scenes.
        let unranged = SceneConfig {
            box_height_fraction: 0.2,
            ..SceneConfig::random(4.0, 20)
        };
        assert_eq!(
            Scene::generate(&unranged, 6).unwrap(),
            Scene::generate(&SceneConfig::random(4.0, 20), 6).unwrap()
        );
        for bad in [-0.1, 1.5, f64::NAN] {
            let c = SceneConfig {
                box_height_fraction: bad,
                ..SceneConfig::random(4.0, 20)
            };
            assert!(
                matches!(
                    c.validate(),
                    Err(SimError::InvalidConfig {
                        field: "box_height_fraction",
                        ..
                    })
                ),
                "{bad}"
            );
        }
    }

    #[test]
    fn mixed_scene_has_all_three_kinds() {
        let s = Scene::generate(&SceneConfig::mixed(), 11).unwrap();
        for kind in [
            ObstacleKind::WoodenBox,
            ObstacleKind::CardboardBox,
            ObstacleKind::OilDrum,
        ] {
            assert!(
                s.obstacles.iter().any(|o| o.kind == kind),
                "{kind:?} missing"
            );
        }
        let d = Scene::generate(&SceneConfig::dynamic(), 11).unwrap();
        assert!(d.obstacles.iter().all(Obstacle::is_moving));
    }

    #[test]
    fn config_toml_and_validation() {
        let c: SceneConfig = toml::from_str("kind = \"Mixed\"\nobstacle_count = 12").unwrap();
        assert_eq!(c.kind, SceneKind::Mixed);
        assert_eq!(c.obstacle_count, 12);
        assert!(
            SceneConfig {
                room_size_x_m: -1.0,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
        assert!(
            SceneConfig {
                max_fill_fraction: 1.5,
                ..Default::default()
            }
            .validate()
            .is_err()
        );
    }
}
