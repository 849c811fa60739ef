//! [`GasSearchEnv`]: the gas-source-search MDP implementing gasnav-sac's `Environment`.
//!
//! One control step (0.5 s by default):
//!
//! 1. the action's wheel speeds drive the robot over the control period, in collision
//!    sub-steps, while moving obstacles move (gasnav-sim `World::step`);
//! 2. the plume advances by the control period;
//! 3. the sensors read C(t) at the robot and C_e(t) on the ring of N samples at radius L_c;
//! 4. the reward (Eq. 9–12) is evaluated for the goal the action was chosen against, with
//!    straight distances, or along the shortest free path with
//!    `guidance.reward_distance = "geodesic"` (not in the paper);
//! 5. termination: collision (terminated, r_collision), robot centre within L_g of the source
//!    (terminated, success), or the step limit (truncated);
//! 6. **goal schedule**: if the episode goes on and the robot is within `goal_reached_m` of its
//!    local goal, or it has spent `max_steps_per_goal` steps on it (the task config, else the
//!    expert's own hint), the expert proposes a new goal from the new readings. A goal is also
//!    proposed at every reset. Navigation-only and Raw Data modes use the source as the goal,
//!    and so does the reward with `guidance.reward_goal = "source"`;
//! 7. the LiDAR scans (16 x 1800 beams by default) and the frame is encoded: channel 0 the
//!    range image E (from the scan's organised ranges; with `image.low_obstacle_height_m`,
//!    obstacles lower than that shown as that tall; with `image.low_memory_s`, what dropped
//!    below the lowest beam marked in its lowest row), channel 1 the guidance image K
//!    of the new goal (with `guidance.path_inflation_m`, of a waypoint round the boxes seen
//!    so far where they block the straight way: `path_guide.rs`; Raw Data mode: the
//!    raw-concentration image; expert-and-raw mode: K, and the raw-concentration image as
//!    channel 2), `[channel][row][column]` f32.
//!
//! The episode seed is split into independent streams (scene, expert, gas, LiDAR; see
//! [`crate::seeds`]), so one seed gives a bit-identical episode for the same actions.
//! Per-step work allocates nothing; per-episode work (scene generation, world, plume) does.

use crate::config::{
    GuidanceMode, PATH_CELL_M, PATH_LOOKAHEAD_M, PlumeModelConfig, RewardDistance, RewardGoal,
    TaskConfig,
};
use crate::error::{Result, TaskError};
use crate::info::{RingReading, StepInfo};
use crate::low_memory::LowPointMemory;
use crate::metrics::{EpisodeOutcome, EpisodeSummary};
use crate::path_guide::PathGuide;
use crate::seeds::{Component, EVALUATION_SEED_BIT, component_rng, component_seed};
use gasnav_encode::{
    ConcentrationImageEncoder, GuidanceEncoder, LowObstacleExtrusion, OrganizedRangeEncoder,
    OrganizedScanGeometry, RangeImageEncoder,
};
use gasnav_expert::{Expert, GasObservation, RingSample, SearchArea};
use gasnav_plume::{
    Bounds2, ConcentrationField, FilamentModel, GaussianPlume, Grid2, GridPlume, IsotropicGaussian,
    ObstacleMask, SensorRing,
};
use gasnav_reward::{PathProgress, Reward, RewardInput};
use gasnav_sac::{Environment, ObservationSpec, StepOutcome};
use gasnav_sim::{
    Action, EscapeCheck, FastCaster, LidarScan, PathField, Pose2, RobotModel, Scene, World,
    scan_with,
};
use nalgebra::{Isometry3, Point2, Point3, Vector2};
use rand_chacha::ChaCha8Rng;

/// How `reset` treats the seeds it is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum SeedRole {
    /// Use every seed as given.
    #[default]
    Any,
    /// Clear the evaluation bit (see [`crate::seeds`]): a training environment never draws
    /// an evaluation episode, whatever seeds its trainer passes.
    Training,
    /// Set the evaluation bit.
    Evaluation,
}

impl SeedRole {
    /// The seed `reset` will actually use for `seed`.
    #[must_use]
    pub const fn apply(self, seed: u64) -> u64 {
        match self {
            Self::Any => seed,
            Self::Training => seed & !EVALUATION_SEED_BIT,
            Self::Evaluation => seed | EVALUATION_SEED_BIT,
        }
    }
}

/// Running totals of the current episode (for [`EpisodeSummary`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Totals {
    episode_return: f64,
    path_length_m: f64,
    initial_distance_m: f64,
    min_clearance_m: f64,
}

struct Episode {
    world: World,
    field: Option<Box<dyn ConcentrationField + Send>>,
    lidar_rng: ChaCha8Rng,
    /// Gas-sensor noise (`Component::SensorNoise`).
    noise_rng: ChaCha8Rng,
    area: Option<SearchArea>,
    steps_on_goal: u32,
    done: bool,
    totals: Totals,
    /// Path lengths to the reward goal ([`RewardDistance::Geodesic`]), built at the first step
    /// measured against that goal.
    path_field: Option<PathField>,
}

impl Episode {
    /// The guide and yaw terms' quantities along the shortest free path to `goal`, from
    /// `before` to `after` ([`RewardDistance::Geodesic`]); `None` where either end has no free
    /// path. Rebuilds the path field when the goal moved.
    fn path_progress(
        &mut self,
        goal: &Point2<f64>,
        inflation_m: f64,
        before: &Point2<f64>,
        after: &Point2<f64>,
    ) -> Result<Option<PathProgress>> {
        let field = match self.path_field.take() {
            Some(field) if field.goal() == *goal => field,
            _ => PathField::new(self.world.occupancy(PATH_CELL_M, inflation_m)?, goal)?,
        };
        let progress = progress_along(&field, before, after);
        self.path_field = Some(field);
        Ok(progress)
    }
}

/// [`PathProgress`] from `before` to `after` on `field`; `None` where either end has no path.
fn progress_along(
    field: &PathField,
    before: &Point2<f64>,
    after: &Point2<f64>,
) -> Option<PathProgress> {
    Some(PathProgress {
        length_before_m: field.length_m(before)?,
        length_after_m: field.length_m(after)?,
        heading_target_before: field.lookahead(before, PATH_LOOKAHEAD_M)?,
        heading_target_after: field.lookahead(after, PATH_LOOKAHEAD_M)?,
    })
}

/// The gas-source-search environment (see the module docs for one step).
pub struct GasSearchEnv {
    config: TaskConfig,
    robot: RobotModel,
    caster: FastCaster,
    scan: LidarScan,
    /// E from the scan's organised ranges, its beam-to-pixel plan built once.
    range: OrganizedRangeEncoder,
    guidance: GuidanceEncoder,
    concentration_image: ConcentrationImageEncoder,
    ring: SensorRing,
    reward: Reward,
    expert: Box<dyn Expert + Send>,
    spec: ObservationSpec,
    frame: Vec<f32>,
    expert_ring: Vec<RingSample>,
    plume_ring: Vec<gasnav_plume::RingSample>,
    raw_positions: Vec<Point2<f64>>,
    raw_values: Vec<f64>,
    info: StepInfo,
    seed_role: SeedRole,
    /// Redraws starts the robot cannot leave (`None` when `episode.start_escape_steps` is 0).
    escape: Option<EscapeCheck>,
    /// Marks what dropped below the lowest beam in E (`None` when `image.low_memory_s` is 0).
    low_memory: Option<LowPointMemory>,
    /// E's view of low obstacles as tall ones and the scan it rewrites into (`None` when
    /// `image.low_obstacle_height_m` is 0).
    extrusion: Option<(LowObstacleExtrusion, Vec<f32>)>,
    /// Path guidance's seen occupancy (`None` when `guidance.path_inflation_m` is 0).
    path_guide: Option<PathGuide>,
    episode: Option<Episode>,
}

impl std::fmt::Debug for GasSearchEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GasSearchEnv")
            .field("config", &self.config.name)
            .field("spec", &self.spec)
            .field("step", &self.info.step)
            .finish_non_exhaustive()
    }
}

fn wind_2d(field: &dyn ConcentrationField, p: &Point2<f64>, z: f64) -> Option<Vector2<f64>> {
    field
        .wind_at(&Point3::new(p.x, p.y, z))
        .map(|w| Vector2::new(w.x, w.y))
}

impl GasSearchEnv {
    /// An environment for `config` with the shipped TurtleBot3-Burger-class robot.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] when `config` does not validate; leaf-crate errors when a
    /// component cannot be built.
    pub fn new(config: TaskConfig) -> Result<Self> {
        Self::with_robot(config, RobotModel::burger()?)
    }

    /// An environment for `config` with `robot`.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_robot(config: TaskConfig, robot: RobotModel) -> Result<Self> {
        config.validate()?;
        if config.image.range.rows != config.lidar.channels {
            return Err(TaskError::InvalidConfig {
                field: "image.range.rows",
                reason: format!(
                    "must equal lidar.channels ({}), got {}",
                    config.lidar.channels, config.image.range.rows
                ),
            });
        }
        let scan = LidarScan::new(&config.lidar)?;
        let range = RangeImageEncoder::new(config.image.range.clone())?;
        // E is encoded from the scan's organised ranges (one per beam, known directions): the
        // same image as from its points, without an arctangent per point; the plan (row of
        // each channel, image column of each scan column) is built here once.
        let geometry = OrganizedScanGeometry {
            channels: config.lidar.channels,
            columns: config.lidar.columns,
            min_elevation_rad: config.lidar.min_elevation_rad,
            max_elevation_rad: config.lidar.max_elevation_rad,
            azimuth_start_rad: -std::f64::consts::PI,
        };
        let range = OrganizedRangeEncoder::new(&range, &geometry)?;
        let extrusion = match config.image.low_obstacle_height_m {
            0.0 => None,
            height_m => Some((
                LowObstacleExtrusion::new(
                    &geometry,
                    robot.lidar_height_m(),
                    config.vfh.band_min_m,
                    height_m,
                )?,
                vec![0.0; geometry.beams()],
            )),
        };
        let guidance = GuidanceEncoder::new(config.image.guidance.clone(), &config.image.range)?;
        let concentration_image = ConcentrationImageEncoder::new(
            config.image.concentration.clone(),
            &config.image.range,
        )?;
        let ring = SensorRing::new(config.sensors)?;
        let reward = Reward::new(config.reward.clone())?;
        let expert = config.guidance.expert.build(0)?;
        let spec = ObservationSpec {
            channels: config.guidance.mode.channels(),
            height: config.image.range.rows,
            width: config.image.range.columns,
            history: config.image.history,
        };
        let escape = match config.episode.start_escape_steps {
            0 => None,
            steps => Some(EscapeCheck::new(&robot, &config.world, steps as usize)?),
        };
        let low_memory = (config.image.low_memory_s > 0.0).then(|| {
            LowPointMemory::new(
                config.image.low_memory_s,
                (config.vfh.band_min_m, config.vfh.band_max_m),
            )
        });
        let path_guide = (config.guidance.path_inflation_m > 0.0).then(|| {
            PathGuide::new(
                config.guidance.path_inflation_m,
                (config.vfh.band_min_m, config.vfh.band_max_m),
            )
        });
        let n = config.sensors.count;
        Ok(Self {
            frame: vec![0.0; spec.frame_len()],
            expert_ring: Vec::with_capacity(n),
            plume_ring: Vec::with_capacity(n),
            raw_positions: Vec::with_capacity(n),
            raw_values: Vec::with_capacity(n),
            info: StepInfo::empty(),
            seed_role: SeedRole::Any,
            escape,
            low_memory,
            extrusion,
            path_guide,
            episode: None,
            caster: FastCaster::new(),
            config,
            robot,
            scan,
            range,
            guidance,
            concentration_image,
            ring,
            reward,
            expert,
            spec,
        })
    }

    /// Sets how `reset` treats seeds (see [`SeedRole`]).
    pub fn set_seed_role(&mut self, role: SeedRole) {
        self.seed_role = role;
    }

    /// The seed role.
    #[must_use]
    pub const fn seed_role(&self) -> SeedRole {
        self.seed_role
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &TaskConfig {
        &self.config
    }

    /// The robot model.
    #[must_use]
    pub const fn robot(&self) -> &RobotModel {
        &self.robot
    }

    /// The LiDAR mount `base_footprint_from_velodyne` (z = height above the floor).
    #[must_use]
    pub const fn lidar_mount(&self) -> &Isometry3<f64> {
        &self.robot.lidar_mount
    }

    /// The record of the latest `reset`/`step`.
    #[must_use]
    pub const fn info(&self) -> &StepInfo {
        &self.info
    }

    /// The latest scan's points, `velodyne` frame (empty before the first reset); built from
    /// the scan's ranges on the first call after each step.
    #[must_use]
    pub fn scan_points(&self) -> &[Point3<f32>] {
        self.scan.points()
    }

    /// The world of the current episode (`None` before the first reset).
    #[must_use]
    pub fn world(&self) -> Option<&World> {
        self.episode.as_ref().map(|e| &e.world)
    }

    /// The gas field of the current episode (`None` before reset and in navigation-only mode).
    #[must_use]
    pub fn field(&self) -> Option<&dyn ConcentrationField> {
        self.episode
            .as_ref()
            .and_then(|e| e.field.as_deref().map(|f| f as &dyn ConcentrationField))
    }

    /// `true` between a reset and the end of its episode.
    #[must_use]
    pub fn is_running(&self) -> bool {
        self.episode.as_ref().is_some_and(|e| !e.done)
    }

    /// The summary of the current episode so far (an episode still running counts as a
    /// timeout); `None` before the first reset. The names and indices label the CSV row.
    #[must_use]
    pub fn episode_summary(
        &self,
        preset: &str,
        method: &str,
        seed_index: u32,
        episode: u32,
    ) -> Option<EpisodeSummary> {
        let e = self.episode.as_ref()?;
        let outcome = self.info.outcome.unwrap_or(EpisodeOutcome::Timeout);
        Some(EpisodeSummary {
            preset: preset.to_owned(),
            method: method.to_owned(),
            seed_index,
            episode,
            episode_seed: self.info.episode_seed,
            outcome,
            steps: self.info.step,
            episode_return: e.totals.episode_return,
            path_length_m: e.totals.path_length_m,
            initial_distance_m: e.totals.initial_distance_m,
            final_distance_m: self.info.distance_to_source_m,
            min_clearance_m: e.totals.min_clearance_m,
            goals_proposed: self.info.goals_proposed,
            contact: if outcome == EpisodeOutcome::Collision {
                self.info.contact
            } else {
                None
            },
        })
    }

    fn build_field(
        &self,
        world: &World,
        scene: &Scene,
        seed: u64,
    ) -> Result<Option<Box<dyn ConcentrationField + Send>>> {
        if self.config.guidance.mode == GuidanceMode::NavigationOnly {
            return Ok(None);
        }
        let source = Point3::new(scene.source.x, scene.source.y, self.config.sensors.height_m);
        let room = world.room();
        let bounds = Bounds2::new(room.min(), room.max())?;
        let field: Box<dyn ConcentrationField + Send> = match &self.config.plume {
            PlumeModelConfig::Gaussian(c) => Box::new(IsotropicGaussian::new(*c, source)?),
            PlumeModelConfig::WindPlume(c) => Box::new(GaussianPlume::new(*c, source)?),
            PlumeModelConfig::Filament(c) => Box::new(FilamentModel::new(
                *c,
                source,
                bounds,
                component_seed(seed, Component::Gas),
            )?),
            PlumeModelConfig::Grid(c) => {
                let grid = Grid2::covering(&bounds, c.cell_size_m)?;
                let mask = ObstacleMask::from_fn(grid, |p| !world.is_free(&p));
                Box::new(GridPlume::solve(&c.solver, &mask, source)?)
            }
        };
        Ok(Some(field))
    }

    /// Reads C(t) and the ring into `info` (zeros without a field).
    fn read_gas(&mut self) -> Result<()> {
        let Some(episode) = self.episode.as_mut() else {
            return Err(TaskError::NotReset);
        };
        let pose = episode.world.pose();
        let centre = pose.position();
        let noise = self.config.sensor_noise;
        self.info.ring.clear();
        match episode.field.as_deref() {
            Some(field) => {
                let rng = &mut episode.noise_rng;
                self.info.concentration = noise.read(self.ring.read_center(field, &centre), rng);
                self.ring
                    .sample(field, &centre, pose.yaw_rad, &mut self.plume_ring)?;
                for s in &self.plume_ring {
                    self.info.ring.push(RingReading {
                        position: Point2::new(s.position_m.x, s.position_m.y),
                        bearing_rad: s.bearing_rad,
                        concentration: noise.read(s.concentration, rng),
                    });
                }
            }
            None => {
                self.info.concentration = 0.0;
                for k in 0..self.config.sensors.count {
                    let (p, bearing_rad) = self.ring.sample_position(&centre, pose.yaw_rad, k);
                    self.info.ring.push(RingReading {
                        position: Point2::new(p.x, p.y),
                        bearing_rad,
                        concentration: 0.0,
                    });
                }
            }
        }
        Ok(())
    }

    /// Asks the expert (or the mode's rule) for a goal from the current readings.
    fn propose_goal(&mut self) -> Result<()> {
        let Some(episode) = self.episode.as_mut() else {
            return Err(TaskError::NotReset);
        };
        let source = episode.world.source();
        let goal = match self.config.guidance.mode {
            GuidanceMode::NavigationOnly | GuidanceMode::RawData => source,
            GuidanceMode::Expert | GuidanceMode::ExpertAndRaw => {
                let pose = episode.world.pose();
                self.expert_ring.clear();
                self.expert_ring.extend(
                    self.info
                        .ring
                        .iter()
                        .map(|r| RingSample::new(r.position, r.concentration)),
                );
                let mut obs = GasObservation::new(
                    pose.position(),
                    pose.yaw_rad,
                    self.info.concentration,
                    &self.expert_ring,
                )
                .with_true_source(source);
                if let Some(area) = episode.area {
                    obs = obs.with_search_area(area);
                }
                if let Some(w) = episode
                    .field
                    .as_deref()
                    .and_then(|f| wind_2d(f, &pose.position(), self.config.sensors.height_m))
                {
                    obs = obs.with_wind(w);
                }
                self.expert.propose(&obs)?
            }
        };
        episode.steps_on_goal = 0;
        self.info.goal = goal;
        self.info.goal_changed = true;
        self.info.goals_proposed += 1;
        Ok(())
    }

    /// Scans and encodes the frame for the current pose and goal.
    fn observe(&mut self) -> Result<()> {
        let Some(episode) = self.episode.as_mut() else {
            return Err(TaskError::NotReset);
        };
        // Ranges only: the scan's points are built when someone asks for them
        // (`scan_points`, e.g. a Tradition policy or a recording), not in every step.
        let world = &episode.world;
        scan_with(
            &mut self.caster,
            world.room(),
            world.obstacles(),
            &world.map_from_velodyne(),
            &mut self.scan,
            &mut episode.lidar_rng,
        )?;
        let map_from_robot = episode.world.pose().to_isometry2();
        let mode = self.config.guidance.mode;
        let n = self.range.image_len();
        let (e, rest) = self.frame.split_at_mut(n);
        match self.extrusion.as_mut() {
            Some((extrusion, ranges)) => {
                extrusion.apply(self.scan.ranges_m(), ranges)?;
                self.range.encode(ranges, e)?;
            }
            None => {
                self.range.encode(self.scan.ranges_m(), e)?;
            }
        }
        if let Some(memory) = self.low_memory.as_mut() {
            memory.mark(
                &self.info,
                self.scan.points(),
                &self.robot.lidar_mount,
                &self.config.lidar,
                self.range.encoder(),
                e,
            )?;
        }
        let mut rest = rest.chunks_exact_mut(n);
        self.info.guide_point = self.info.goal;
        if mode.has_guidance_image()
            && let Some(k) = rest.next()
        {
            if let Some(guide) = self.path_guide.as_mut() {
                guide.observe(&world.map_from_velodyne(), self.scan.points());
                self.info.guide_point = guide.waypoint(&world.pose().position(), &self.info.goal);
            }
            self.guidance
                .encode(&map_from_robot, &self.info.guide_point, k)?;
        }
        if mode.has_concentration_image()
            && let Some(c) = rest.next()
        {
            self.raw_positions.clear();
            self.raw_values.clear();
            for r in &self.info.ring {
                self.raw_positions.push(r.position);
                self.raw_values.push(r.concentration);
            }
            self.concentration_image.encode(
                &map_from_robot,
                &self.raw_positions,
                &self.raw_values,
                c,
            )?;
        }
        Ok(())
    }

    fn update_pose_info(&mut self) {
        if let Some(episode) = self.episode.as_ref() {
            let pose = episode.world.pose();
            self.info.pose = pose;
            self.info.time_s = episode.world.time_s();
            self.info.clearance_m = episode.world.clearance_m();
            self.info.source = episode.world.source();
            self.info.distance_to_source_m = (self.info.source - pose.position()).norm();
        }
    }

    fn reset_inner(&mut self, seed: u64) -> Result<()> {
        let seed = self.seed_role.apply(seed);
        self.episode = None;
        if let Some(memory) = self.low_memory.as_mut() {
            memory.forget();
        }
        let scene_seed = component_seed(seed, Component::Scene);
        let escape = self.escape.as_ref();
        let scene =
            Scene::generate_with(&self.config.scene, scene_seed, |room, obstacles, start| {
                escape.is_none_or(|check| check.can_leave(room, obstacles, start))
            })?;
        let world = World::new(self.robot.clone(), scene.clone(), self.config.world.clone())?;
        let field = self.build_field(&world, &scene, seed)?;
        let room = world.room();
        if let Some(guide) = self.path_guide.as_mut() {
            guide.reset(room.min(), room.max());
        }
        let margin = self.config.guidance.wall_margin_m;
        let area = SearchArea::new(
            Point2::new(room.min().x + margin, room.min().y + margin),
            Point2::new(room.max().x - margin, room.max().y - margin),
        )
        .ok();
        self.expert.reset(component_seed(seed, Component::Expert));
        self.concentration_image.reset();
        let initial_distance_m = (scene.source - scene.start.position()).norm();
        self.episode = Some(Episode {
            world,
            field,
            lidar_rng: component_rng(seed, Component::Lidar),
            noise_rng: component_rng(seed, Component::SensorNoise),
            area,
            steps_on_goal: 0,
            done: false,
            totals: Totals {
                episode_return: 0.0,
                path_length_m: 0.0,
                initial_distance_m,
                min_clearance_m: f64::INFINITY,
            },
            path_field: None,
        });
        self.info.step = 0;
        self.info.episode_seed = seed;
        self.info.action = None;
        self.info.collided = false;
        self.info.contact = None;
        self.info.reward = None;
        self.info.outcome = None;
        self.info.goals_proposed = 0;
        self.update_pose_info();
        if let Some(e) = self.episode.as_mut() {
            e.totals.min_clearance_m = self.info.clearance_m;
        }
        self.read_gas()?;
        self.propose_goal()?;
        self.observe()
    }

    fn step_inner(&mut self, action_index: usize) -> Result<StepOutcome> {
        let action = Action::from_index(action_index).ok_or(TaskError::InvalidAction {
            action: action_index,
            num_actions: Action::COUNT,
        })?;
        self.step_action(action)
    }

    /// Executes `action` for one control period: [`Environment::step`] by action
    /// rather than by the agent's index, so it also takes [`Action::Reverse`], which no policy
    /// outputs but the safety shield may execute.
    ///
    /// # Errors
    /// [`TaskError::NotReset`] before the first reset, [`TaskError::EpisodeOver`] after the
    /// episode ended, and the gas field's and reward's errors.
    pub fn step_action(&mut self, action: Action) -> Result<StepOutcome> {
        let Some(episode) = self.episode.as_mut() else {
            return Err(TaskError::NotReset);
        };
        if episode.done {
            return Err(TaskError::EpisodeOver {
                steps: self.info.step,
            });
        }
        let pose_before = episode.world.pose();
        let report = episode.world.step(action);
        if let Some(field) = episode.field.as_mut() {
            field.advance(self.config.world.control_period_s)?;
        }
        episode.steps_on_goal += 1;
        episode.totals.path_length_m += (report.pose.position() - pose_before.position()).norm();
        self.info.step += 1;
        self.info.action = Some(action);
        self.info.collided = report.collided;
        self.info.contact = report.contact;
        self.info.goal_changed = false;
        self.update_pose_info();
        self.read_gas()?;
        let goal = match self.config.guidance.reward_goal {
            RewardGoal::Guidance => self.info.goal,
            RewardGoal::Source => self.info.source,
        };
        let input = RewardInput {
            pose_before: pose_before.to_isometry2(),
            pose_after: self.info.pose.to_isometry2(),
            goal_before: goal,
            goal_after: goal,
            clearance_m: self.info.clearance_m,
            collided: report.collided,
        };
        let path = match self.config.guidance.reward_distance {
            RewardDistance::Euclidean => None,
            RewardDistance::Geodesic => {
                let Some(episode) = self.episode.as_mut() else {
                    return Err(TaskError::NotReset);
                };
                episode.path_progress(
                    &goal,
                    self.config.reward.robot_radius_m,
                    &pose_before.position(),
                    &self.info.pose.position(),
                )?
            }
        };
        let terms = match path {
            Some(path) => self.reward.evaluate_along(&input, &path)?,
            None => self.reward.evaluate(&input)?,
        };
        let outcome = if report.collided {
            Some(EpisodeOutcome::Collision)
        } else if self.info.distance_to_source_m < self.config.episode.success_radius_m {
            Some(EpisodeOutcome::Success)
        } else if self.info.step >= self.config.episode.max_steps {
            Some(EpisodeOutcome::Timeout)
        } else {
            None
        };
        let bonus = self.config.episode.success_reward;
        let mut terms = terms;
        // Skipped when 0 so the paper's configuration keeps its exact bits (-0.0 + 0.0 = +0.0).
        if outcome == Some(EpisodeOutcome::Success) && bonus != 0.0 {
            terms.total += bonus;
        }
        self.info.reward = Some(terms);
        self.info.outcome = outcome;
        let steps_on_goal;
        {
            let Some(episode) = self.episode.as_mut() else {
                return Err(TaskError::NotReset);
            };
            episode.totals.episode_return += terms.total;
            episode.totals.min_clearance_m =
                episode.totals.min_clearance_m.min(self.info.clearance_m);
            episode.done = outcome.is_some();
            steps_on_goal = episode.steps_on_goal;
        }
        if outcome.is_none() {
            let reached = (self.info.goal - self.info.pose.position()).norm()
                < self.config.guidance.goal_reached_m;
            let limit = self
                .config
                .guidance
                .max_steps_per_goal
                .or_else(|| self.expert.max_steps_per_goal());
            let stale = self.config.guidance.mode.uses_expert()
                && limit.is_some_and(|k| steps_on_goal >= k);
            if reached || stale {
                self.propose_goal()?;
            }
        }
        self.observe()?;
        Ok(StepOutcome {
            reward: terms.total as f32,
            terminated: matches!(
                outcome,
                Some(EpisodeOutcome::Collision | EpisodeOutcome::Success)
            ),
            truncated: outcome == Some(EpisodeOutcome::Timeout),
        })
    }

    /// Starts a new episode at an explicit start pose, keeping the generated obstacles and
    /// source of `seed` (for tests and demonstrations).
    ///
    /// # Errors
    /// As `reset`; [`TaskError::Sim`] when the pose is not finite.
    pub fn reset_with_start(&mut self, seed: u64, start: Pose2) -> Result<()> {
        self.reset_inner(seed)?;
        if let Some(e) = self.episode.as_mut() {
            e.world.set_pose(start)?;
            e.totals.initial_distance_m = (e.world.source() - start.position()).norm();
        }
        self.update_pose_info();
        if let Some(e) = self.episode.as_mut() {
            e.totals.min_clearance_m = self.info.clearance_m;
        }
        self.info.goals_proposed = 0;
        self.read_gas()?;
        self.propose_goal()?;
        self.observe()
    }
}

impl Environment for GasSearchEnv {
    type Error = TaskError;

    fn spec(&self) -> ObservationSpec {
        self.spec
    }

    fn num_actions(&self) -> usize {
        Action::COUNT
    }

    fn reset(&mut self, seed: u64) -> Result<()> {
        let r = self.reset_inner(seed);
        if r.is_err() {
            self.episode = None;
        }
        r
    }

    fn step(&mut self, action: usize) -> Result<StepOutcome> {
        self.step_inner(action)
    }

    fn frame(&self) -> &[f32] {
        &self.frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::preset_config;

    /// The environment encodes E with the precomputed plan: bit for bit what
    /// `encode_organized` makes from the same scan.
    #[test]
    fn range_channel_is_encode_organized_of_the_scan() {
        let config = preset_config("sr-4x4-30").unwrap();
        let encoder = RangeImageEncoder::new(config.image.range.clone()).unwrap();
        let mut env = GasSearchEnv::new(config).unwrap();
        env.reset(11).unwrap();
        let n = encoder.image_len();
        let mut expected = vec![0.0_f32; n];
        for t in 0..12 {
            encoder
                .encode_organized(env.scan.ranges_m(), env.range.geometry(), &mut expected)
                .unwrap();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&env.frame()[..n]), bits(&expected), "step {t}");
            if env.step([0, 1, 0, 2][t % 4]).unwrap().done() {
                break;
            }
        }
    }

    /// Drives `paper` and `variant` side by side through `seeds`, `actions` cycled for up to
    /// `steps` steps each, and hands `check` the seed, the step and both frames before every
    /// step; the two must earn the same rewards and end together.
    fn drive_pair(
        paper: TaskConfig,
        variant: TaskConfig,
        seeds: std::ops::Range<u64>,
        steps: usize,
        actions: &[usize],
        mut check: impl FnMut(u64, usize, &[f32], &[f32]),
    ) {
        let (mut a, mut b) = (
            GasSearchEnv::new(paper).unwrap(),
            GasSearchEnv::new(variant).unwrap(),
        );
        for seed in seeds {
            a.reset(seed).unwrap();
            b.reset(seed).unwrap();
            for t in 0..steps {
                check(seed, t, a.frame(), b.frame());
                let action = actions[t % actions.len()];
                let (sa, sb) = (a.step(action).unwrap(), b.step(action).unwrap());
                assert_eq!(
                    sa.reward.to_bits(),
                    sb.reward.to_bits(),
                    "seed {seed} step {t}"
                );
                assert_eq!(sa.done(), sb.done(), "seed {seed} step {t}");
                if sa.done() {
                    break;
                }
            }
        }
    }

    /// Asserts that `variant`'s frame differs from `paper`'s only in its first `changeable`
    /// values and there only nearer; returns how many are nearer.
    fn nearer_only_in_first(
        changeable: usize,
        (seed, t): (u64, usize),
        paper: &[f32],
        variant: &[f32],
    ) -> usize {
        let mut nearer = 0;
        for (i, (&x, &y)) in paper.iter().zip(variant).enumerate() {
            if i < changeable {
                assert!(y <= x, "seed {seed} step {t} pixel {i}: {y} > {x}");
                nearer += usize::from(y < x);
            } else {
                assert_eq!(x.to_bits(), y.to_bits(), "seed {seed} step {t} value {i}");
            }
        }
        nearer
    }

    /// With `image.low_memory_s`, E differs from the paper's only in its lowest row, and only
    /// where a remembered low point is nearer; the rest of the frame and the episode are the
    /// same. Driving straight at the boxes of S_c (some lower than the LiDAR) marks some.
    #[test]
    fn low_memory_changes_only_the_lowest_row_of_e_and_only_nearer() {
        let paper = preset_config("sc-4x4-30").unwrap();
        let mut marked = paper.clone();
        marked.image.low_memory_s = 10.0;
        let columns = paper.image.range.columns;
        let mut lower = 0;
        drive_pair(paper, marked, 0..6, 60, &[0], |seed, t, fa, fb| {
            lower += nearer_only_in_first(columns, (seed, t), fa, fb);
        });
        assert!(lower > 0, "no remembered low point was marked");
    }

    /// With `image.low_obstacle_height_m` = 0.3 m, rooms of the paper's 0.3 m boxes, movers and
    /// walls (S_r, S_d) give E bit for bit as without it, and so the same episodes.
    #[test]
    fn low_obstacle_extrusion_leaves_rooms_of_the_paper_boxes_bit_for_bit() {
        for preset in ["sr-4x4-30", "sd-4x4-10"] {
            let paper = preset_config(preset).unwrap();
            let mut extruded = paper.clone();
            extruded.image.low_obstacle_height_m = 0.3;
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            drive_pair(
                paper,
                extruded,
                0..4,
                40,
                &[0, 0, 1, 0, 2],
                |seed, t, fa, fb| {
                    assert_eq!(bits(fa), bits(fb), "{preset} seed {seed} step {t}");
                },
            );
        }
    }

    /// A box lower than the LiDAR, extruded, scans as the same box 0.3 m tall would, through
    /// the simulator's own caster; where no box is, the scan is the delivered one.
    #[test]
    fn a_low_box_extruded_scans_as_the_paper_box() {
        use gasnav_sim::{Obstacle, ObstacleKind, Room};
        use rand::SeedableRng;
        let config = preset_config("sr-4x4-10").unwrap();
        let robot = RobotModel::burger().unwrap();
        let env = GasSearchEnv::new(config.clone()).unwrap();
        let mut extrusion = LowObstacleExtrusion::new(
            env.range.geometry(),
            robot.lidar_height_m(),
            config.vfh.band_min_m,
            0.3,
        )
        .unwrap();
        let room = Room::new(4.0, 4.0, 2.5).unwrap();
        let pose = Pose2::new(1.0, 2.0, 0.3);
        let map_from_velodyne = pose.to_isometry3() * robot.lidar_mount;
        let scan_of = |height_m: f64| {
            let boxes = [
                (Pose2::new(1.7, 2.1, 0.4), 0.3, 0.2),
                (Pose2::new(0.4, 1.1, 0.0), 0.4, 0.25),
                (Pose2::new(2.6, 2.9, 1.0), 0.2, 0.2),
            ]
            .map(|(p, sx, sy)| {
                Obstacle::new_box(ObstacleKind::CardboardBox, p, sx, sy, height_m).unwrap()
            });
            let mut scan = LidarScan::new(&config.lidar).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(1);
            scan_with(
                &mut FastCaster::new(),
                &room,
                &boxes,
                &map_from_velodyne,
                &mut scan,
                &mut rng,
            )
            .unwrap();
            scan.ranges_m().to_vec()
        };
        let tall = scan_of(0.3);
        let mut unchanged = vec![0.0; tall.len()];
        assert_eq!(extrusion.apply(&tall, &mut unchanged).unwrap(), 0);
        for low_m in [0.1, 0.15, 0.2] {
            let low = scan_of(low_m);
            let mut out = vec![0.0; low.len()];
            let replaced = extrusion.apply(&low, &mut out).unwrap();
            let differ = low
                .iter()
                .zip(&tall)
                .filter(|(l, t)| l.to_bits() != t.to_bits());
            assert!(
                replaced > 0 && replaced <= differ.count(),
                "{low_m}: {replaced}"
            );
            let mismatched = out
                .iter()
                .zip(&tall)
                .filter(|&(&o, &t)| (o - t).abs() > 1e-4 * t.max(1.0))
                .count();
            // The nearest box face a ring meets on the low box may lie a hair behind the tall
            // box's (a ring coming down on the top): allow one beam in a thousand.
            assert!(
                mismatched * 1000 <= out.len(),
                "{low_m}: {mismatched} beams differ"
            );
        }
    }

    /// With `image.low_obstacle_height_m`, E changes only nearer, and the rest of the frame
    /// and the episode are the same; driving straight through S_c changes some pixels.
    #[test]
    fn low_obstacle_extrusion_changes_only_e_and_only_nearer() {
        let paper = preset_config("sc-4x4-30").unwrap();
        let mut extruded = paper.clone();
        extruded.image.low_obstacle_height_m = 0.3;
        let n = paper.image.range.rows * paper.image.range.columns;
        let mut nearer = 0;
        drive_pair(paper, extruded, 0..6, 60, &[0], |seed, t, fa, fb| {
            nearer += nearer_only_in_first(n, (seed, t), fa, fb);
        });
        assert!(nearer > 0, "no low box was extruded");
    }

    #[test]
    fn low_obstacle_height_must_be_off_or_above_the_floor_band() {
        for h in [-0.1, 0.02, f64::NAN, f64::INFINITY] {
            let mut config = preset_config("sc-4x4-30").unwrap();
            config.image.low_obstacle_height_m = h;
            assert!(
                matches!(
                    GasSearchEnv::new(config),
                    Err(TaskError::InvalidConfig { field, .. }) if field == "image.low_obstacle_height_m"
                ),
                "{h}"
            );
        }
    }

    /// Path guidance changes K alone, and only where it shows a waypoint instead of the goal;
    /// E, the goals and the rewards stay the paper's. Driving straight through S_c puts boxes
    /// between the robot and its goal.
    #[test]
    fn path_guidance_changes_only_k_and_only_where_it_shows_a_waypoint() {
        let paper = preset_config("sc-4x4-30").unwrap();
        let mut guided = paper.clone();
        guided.guidance.path_inflation_m = 0.1;
        let n = paper.image.range.rows * paper.image.range.columns;
        let (mut a, mut b) = (
            GasSearchEnv::new(paper).unwrap(),
            GasSearchEnv::new(guided.clone()).unwrap(),
        );
        let mut replay = GasSearchEnv::new(guided).unwrap();
        let mut waypoints = 0;
        for seed in 0..6 {
            a.reset(seed).unwrap();
            b.reset(seed).unwrap();
            replay.reset(seed).unwrap();
            for t in 0..60 {
                let (fa, fb) = (a.frame(), b.frame());
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fa[..n]), bits(&fb[..n]), "seed {seed} step {t}: E");
                assert_eq!(a.info().goal, b.info().goal, "seed {seed} step {t}");
                assert_eq!(a.info().guide_point, a.info().goal);
                if b.info().guide_point == b.info().goal {
                    assert_eq!(bits(fa), bits(fb), "seed {seed} step {t}: K");
                } else {
                    waypoints += 1;
                }
                assert_eq!(
                    bits(fb),
                    bits(replay.frame()),
                    "seed {seed} step {t}: replay"
                );
                let action = [0, 0, 0, 1, 0, 0, 0, 2][t % 8];
                let (sa, sb) = (a.step(action).unwrap(), b.step(action).unwrap());
                replay.step(action).unwrap();
                assert_eq!(sa.reward.to_bits(), sb.reward.to_bits());
                assert_eq!(sa.done(), sb.done());
                if sa.done() {
                    break;
                }
            }
        }
        assert!(waypoints > 0, "no waypoint was shown");
    }
}
