//! The task configuration: everything one gas-source-search episode is made of.
//!
//! [`TaskConfig`] gathers the leaf crates' own configurations (scene, world, LiDAR, plume,
//! sensor ring, expert, encoders, reward) with the episode rules. It is TOML-loadable; every
//! table may be left out and then takes its `Default`, which is the paper's value:
//!
//! ```toml
//! name = "sr-4x4-30"
//! [scene]
//! kind = "Random"
//! obstacle_count = 30
//! [guidance]
//! mode = "expert"
//! [guidance.expert]
//! kind = "gfoa"
//! [plume]
//! model = "gaussian"
//! sigma_m = 2.0
//! ```

use crate::error::{Result, TaskError};
use crate::scan_memory::ShieldConfig;
use crate::vfh::VfhConfig;
use gasnav_encode::{ConcentrationImageConfig, GuidanceConfig, RangeImageConfig};
use gasnav_expert::{ExpertConfig, GfoaConfig};
use gasnav_plume::{
    FilamentConfig, GaussianSourceConfig, GridPlumeConfig, SensorRingConfig, WindPlumeConfig,
};
use gasnav_reward::RewardConfig;
use gasnav_sim::{LidarConfig, SceneConfig, WorldConfig};
use serde::{Deserialize, Serialize};

/// Where the local goal comes from, and what the frame's channels after E show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GuidanceMode {
    /// The expert in [`TaskGuidanceConfig::expert`] proposes local goals from the gas readings
    /// (GFOA: the paper's method; `oracle`: the true source, the paper's training phase 1);
    /// channel 2 is the guidance image K.
    Expert,
    /// Table II, navigation only: the goal is the source position, given; no gas is simulated
    /// (all concentrations read 0); channel 2 is K.
    NavigationOnly,
    /// The paper's "Method of Raw Data": no expert; channel 2 is the raw-concentration image of
    /// the ring samples. The reward still needs a goal: it is the true source (privileged
    /// information in the training signal only; the policy never sees it).
    RawData,
    /// Not in the paper: the expert's guidance image K as in [`Expert`](Self::Expert), and the
    /// raw-concentration image of [`RawData`](Self::RawData) as a third channel. The policy sees
    /// both what the expert concluded from the ring and the ring itself, so "expert + raw"
    /// against "raw" isolates what the expert adds.
    ExpertAndRaw,
}

impl GuidanceMode {
    /// Whether goals come from the configured expert (else they are the source).
    #[must_use]
    pub const fn uses_expert(self) -> bool {
        matches!(self, Self::Expert | Self::ExpertAndRaw)
    }

    /// Image channels of a frame: E, then K and/or the raw-concentration image.
    #[must_use]
    pub const fn channels(self) -> usize {
        1 + self.has_guidance_image() as usize + self.has_concentration_image() as usize
    }

    /// Whether a frame holds the guidance image K.
    #[must_use]
    pub const fn has_guidance_image(self) -> bool {
        !matches!(self, Self::RawData)
    }

    /// Whether a frame holds the raw-concentration image.
    #[must_use]
    pub const fn has_concentration_image(self) -> bool {
        matches!(self, Self::RawData | Self::ExpertAndRaw)
    }
}

/// The goal the reward's guide and goal terms (Eq. 10–12) measure progress to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardGoal {
    /// The current local goal, the one behind K (the paper). Navigation-only and Raw Data modes
    /// have the source as their goal.
    #[default]
    Guidance,
    /// The true source, whatever the guidance (not in the paper): privileged information in the
    /// training signal only, as Raw Data's reward already uses; the policy never sees it. With
    /// it the policy is paid for finding the source, not for following the expert.
    Source,
}

/// How the reward's guide and yaw terms (Eq. 11–12) measure progress to the reward goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RewardDistance {
    /// The straight distance to the goal and the bearing of the goal (the paper).
    #[default]
    Euclidean,
    /// Along the shortest free path to the goal (not in the paper; the geodesic reward of
    /// point-goal navigation): the guide term pays the decrease of the path length through the
    /// room's free cells ([`PATH_CELL_M`] cells, obstacles and walls grown by the reward's
    /// `robot_radius_m`, from the layout at the first step measured against the goal), the yaw
    /// term turning toward the point [`PATH_LOOKAHEAD_M`] along that path. A step where either
    /// end has no free path to the goal falls back to the straight terms. Privileged information in the
    /// training signal only: the policy never sees it. With `reward_goal = "source"` the field
    /// is built once per episode (about 0.35 ms in a 4 x 4 m room); with the local goal it is
    /// rebuilt, and allocated, whenever the goal moves.
    Geodesic,
}

/// Cell side of [`RewardDistance::Geodesic`]'s path field, m.
pub const PATH_CELL_M: f64 = 0.05;

/// How far along the path [`RewardDistance::Geodesic`]'s yaw term looks, m.
pub const PATH_LOOKAHEAD_M: f64 = 0.5;

/// Guidance: the mode and the expert it uses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskGuidanceConfig {
    /// Where goals come from.
    pub mode: GuidanceMode,
    /// The expert of [`GuidanceMode::Expert`] and [`GuidanceMode::ExpertAndRaw`] (ignored by
    /// the other modes).
    pub expert: ExpertConfig,
    /// Ask the expert for a new goal after this many control steps on one goal (count), even
    /// if it was not reached; `None` uses the expert's own hint
    /// (`Expert::max_steps_per_goal`), and without a hint only reaching the goal triggers one.
    pub max_steps_per_goal: Option<u32>,
    /// The goal counts as reached within this distance of the robot centre, m (the paper's L_g).
    pub goal_reached_m: f64,
    /// Clamp goals into the room shrunk by this margin, m (keeps goals off the walls).
    pub wall_margin_m: f64,
    /// What the reward measures progress to (a training knob: SNR, CR and NT do not depend on
    /// it).
    pub reward_goal: RewardGoal,
    /// How the reward measures progress to that goal (a training knob, like `reward_goal`).
    pub reward_distance: RewardDistance,
    /// Path guidance (not in the paper; 0 = off, K shows the goal): where the straight way to
    /// the goal crosses an obstacle the LiDAR has seen, grown by this much (m; the robot's
    /// half-width plus a margin), K shows the farthest point in sight along the shortest path
    /// round instead (gasnav-task's `path_guide.rs`; session 36). The goal schedule and the
    /// reward keep the expert's goal.
    pub path_inflation_m: f64,
}

/// Lower bound on GFOA's Eq. 1 step used by the task, m: above the goal tolerance L_g (0.2 m),
/// so a proposed goal is never "reached" where it is proposed. With the paper's unbounded-below
/// step (0.1 m ring x e^omega x |Cauchy|) about half the Eq. 1 goals fell within L_g of the
/// robot (docs/decisions.md).
pub const DEFAULT_GFOA_MIN_STEP_M: f64 = 0.3;

impl Default for TaskGuidanceConfig {
    fn default() -> Self {
        Self {
            mode: GuidanceMode::Expert,
            expert: ExpertConfig::Gfoa(GfoaConfig {
                min_step_m: DEFAULT_GFOA_MIN_STEP_M,
                ..GfoaConfig::default()
            }),
            max_steps_per_goal: None,
            goal_reached_m: 0.2,
            wall_margin_m: 0.15,
            reward_goal: RewardGoal::Guidance,
            reward_distance: RewardDistance::Euclidean,
            path_inflation_m: 0.0,
        }
    }
}

/// The gas field of an episode; the source sits at the scene's source position, at the
/// sensors' height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum PlumeModelConfig {
    /// Isotropic Gaussian source (the paper's Table III field).
    Gaussian(GaussianSourceConfig),
    /// Gaussian plume with wind.
    WindPlume(WindPlumeConfig),
    /// Filament model (time-varying, seeded per episode).
    Filament(FilamentConfig),
    /// Obstacle-aware steady advection–diffusion on a grid over the room (factored per episode).
    Grid(GridModelConfig),
}

impl Default for PlumeModelConfig {
    fn default() -> Self {
        Self::Gaussian(GaussianSourceConfig::default())
    }
}

/// The grid plume model and its discretisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridModelConfig {
    /// Cell side of the solver grid, m.
    pub cell_size_m: f64,
    /// Solver parameters (emission, diffusivity, decay, wind, boundary).
    pub solver: GridPlumeConfig,
}

impl Default for GridModelConfig {
    fn default() -> Self {
        Self {
            cell_size_m: 0.05,
            solver: GridPlumeConfig::default(),
        }
    }
}

/// The images the policy sees (Algorithm 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImageConfig {
    /// Range image E: rows L, columns M, angular ranges, normalisation.
    pub range: RangeImageConfig,
    /// Guidance image K (band half-width H_d, normalisation distance).
    pub guidance: GuidanceConfig,
    /// Raw-concentration image of [`GuidanceMode::RawData`] and [`GuidanceMode::ExpertAndRaw`].
    pub concentration: ConcentrationImageConfig,
    /// Frames a policy reads per decision (count; the paper: 3).
    pub history: usize,
    /// How long still points that dropped below the LiDAR's lowest beam are remembered and
    /// written into E, s of the robot's moving time (0 = not at all, the paper's E). Not in the
    /// paper: a box lower than the LiDAR vanishes from the scan as the robot nears it, and a
    /// policy that reads E alone then drives into it. With this, the points the safety
    /// shield's blind-spot memory keeps (`scan_memory.rs`; the band of `[vfh]`) mark the
    /// lowest row of E at their azimuth with their range, where nearer than what the beam saw
    /// ([`RangeImageEncoder::mark_lowest_row`](gasnav_encode::RangeImageEncoder::mark_lowest_row)).
    pub low_memory_s: f64,
    /// E shows every obstacle lower than this as if it were this tall, m (0 = off, the paper's
    /// E). Not in the paper: the learnt policies were trained among the paper's 0.3 m boxes and
    /// drive into boxes lower than the LiDAR, whose rings mostly pass over them. With this, in
    /// each azimuth column the nearest return above the floor band (`vfh.band_min_m`) and below
    /// this height is extruded into a face from the floor to this height
    /// ([`LowObstacleExtrusion`](gasnav_encode::LowObstacleExtrusion)); obstacles at least this
    /// tall leave E bit for bit as it was. Only E changes: the shield, Tradition and path
    /// guidance read the scan as delivered.
    pub low_obstacle_height_m: f64,
}

impl Default for ImageConfig {
    fn default() -> Self {
        Self {
            range: RangeImageConfig {
                // M = 180 (2° columns, the DESIGN.md reference network); ranges normalised by
                // 12 m (more than the 8 x 8 m room's diagonal) so E lies in [0, 1].
                columns: 180,
                max_range_m: 12.0,
                normalise: true,
                ..RangeImageConfig::default()
            },
            guidance: GuidanceConfig::default(),
            concentration: ConcentrationImageConfig::default(),
            history: 3,
            low_memory_s: 0.0,
            low_obstacle_height_m: 0.0,
        }
    }
}

/// Episode rules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EpisodeConfig {
    /// Step limit; reaching it truncates the episode (count; the paper: 200).
    pub max_steps: u32,
    /// Success when the robot centre is within this distance of the source, m (L_g = 0.2).
    pub success_radius_m: f64,
    /// Reward added to the step that reaches the source (not in the paper, whose Eq. 9–12 pay
    /// nothing for it beyond r_goal of a local goal there; 0 = the paper). A training knob: SNR,
    /// CR and NT do not depend on it.
    pub success_reward: f64,
    /// A start the robot cannot leave within this many control steps (gasnav-sim's
    /// [`EscapeCheck`](gasnav_sim::EscapeCheck): it cannot reverse and pivots about a wheel) is
    /// redrawn when the scene is generated (count; 0 = keep every start, the scenes before
    /// session 15, docs/decisions.md "Starts the robot cannot leave"). Not in the paper, whose
    /// 100 % on S_r 4x4/10 implies starts that can be left.
    pub start_escape_steps: u32,
}

/// [`EpisodeConfig::start_escape_steps`]'s default: 15 s of search, more than a turn needs to
/// sweep a full circle (12.2 s for the Burger).
pub const START_ESCAPE_STEPS: u32 = 30;

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            max_steps: 200,
            success_radius_m: 0.2,
            success_reward: 0.0,
            start_escape_steps: START_ESCAPE_STEPS,
        }
    }
}

/// Gaussian noise on every gas reading, C(t) and each ring sample, drawn independently per
/// reading from the episode's own stream (`Component::SensorNoise`): the reading of a true
/// concentration `c` is `max(0, c * (1 + relative_std * n1) + std * n2)`, `n1`, `n2` standard
/// normal. Not in the paper, whose sensors are ideal; both zero (the default) reads `c` exactly
/// and draws nothing.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorNoiseConfig {
    /// Additive standard deviation, in the field's concentration units (the Gaussian's peak is
    /// 1 by default).
    pub std: f64,
    /// Multiplicative standard deviation, a fraction of the true reading.
    pub relative_std: f64,
}

impl SensorNoiseConfig {
    /// Checks both deviations.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] naming a negative or non-finite deviation.
    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("sensor_noise.std", self.std),
            ("sensor_noise.relative_std", self.relative_std),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(field, "must be finite and >= 0"));
            }
        }
        Ok(())
    }

    /// Whether readings are exact (both deviations zero).
    #[must_use]
    pub fn is_ideal(&self) -> bool {
        self.std == 0.0 && self.relative_std == 0.0
    }

    /// One noisy reading of the true concentration `c`.
    pub fn read(&self, c: f64, rng: &mut impl rand::Rng) -> f64 {
        if self.is_ideal() {
            return c;
        }
        let n1: f64 = rng.sample(rand_distr::StandardNormal);
        let n2: f64 = rng.sample(rand_distr::StandardNormal);
        (c * self.relative_std.mul_add(n1, 1.0) + self.std * n2).max(0.0)
    }
}

/// Everything that defines the task. `Default` is the paper's training scene S_r 4 x 4 m / 20
/// boxes with GFOA guidance on the isotropic Gaussian field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    /// Name for logs and tables (a preset name, or anything).
    pub name: String,
    /// Scene generation (kind, room size, obstacle count, movers).
    pub scene: SceneConfig,
    /// World stepping (control period 0.5 s, collision sub-steps).
    pub world: WorldConfig,
    /// The LiDAR (16 channels, 1800 azimuth columns by default).
    pub lidar: LidarConfig,
    /// The gas field.
    pub plume: PlumeModelConfig,
    /// The N gas sensors on a ring of radius L_c around the robot.
    pub sensors: SensorRingConfig,
    /// Noise on every gas reading (default none: the paper's sensors are ideal).
    pub sensor_noise: SensorNoiseConfig,
    /// Guidance mode and expert.
    pub guidance: TaskGuidanceConfig,
    /// Observation images.
    pub image: ImageConfig,
    /// Reward (Eq. 9–12).
    pub reward: RewardConfig,
    /// Episode rules.
    pub episode: EpisodeConfig,
    /// The VFH+ navigator of the Tradition baseline (used by
    /// [`TraditionPolicy`](crate::TraditionPolicy) built from this config).
    pub vfh: VfhConfig,
    /// What the safety shield ([`Shielded`](crate::Shielded)) remembers between scans: moving
    /// obstacles and low ones below the lowest beam (not in the paper). The Tradition baseline
    /// checks the current scan only, as the paper's does.
    pub shield: ShieldConfig,
}

impl Default for TaskConfig {
    fn default() -> Self {
        Self {
            name: "sr-4x4-20".to_owned(),
            scene: SceneConfig::default(),
            world: WorldConfig::default(),
            lidar: LidarConfig::default(),
            plume: PlumeModelConfig::default(),
            sensors: SensorRingConfig::default(),
            sensor_noise: SensorNoiseConfig::default(),
            guidance: TaskGuidanceConfig::default(),
            image: ImageConfig::default(),
            reward: RewardConfig::default(),
            episode: EpisodeConfig::default(),
            vfh: VfhConfig::default(),
            shield: ShieldConfig::default(),
        }
    }
}

fn invalid(field: &'static str, reason: impl std::fmt::Display) -> TaskError {
    TaskError::InvalidConfig {
        field,
        reason: reason.to_string(),
    }
}

impl TaskConfig {
    /// Parses a TOML document (missing tables take their defaults) and validates it.
    ///
    /// # Errors
    /// [`TaskError::ParseToml`] for malformed TOML or unknown fields,
    /// [`TaskError::InvalidConfig`] from [`validate`](Self::validate).
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let config: Self = toml::from_str(text)?;
        config.validate()?;
        Ok(config)
    }

    /// Reads and parses a TOML file.
    ///
    /// # Errors
    /// [`TaskError::Io`] when the file cannot be read; as [`from_toml_str`](Self::from_toml_str).
    pub fn from_toml_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| TaskError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_str(&text)
    }

    /// Renders the config as TOML.
    ///
    /// # Errors
    /// [`TaskError::WriteToml`] if a value cannot be represented.
    pub fn to_toml_string(&self) -> Result<String> {
        Ok(toml::to_string_pretty(self)?)
    }

    /// The same config with another guidance mode.
    #[must_use]
    pub fn with_mode(mut self, mode: GuidanceMode) -> Self {
        self.guidance.mode = mode;
        self
    }

    /// The same config with `expert` proposing the goals: the mode becomes
    /// [`GuidanceMode::Expert`] unless it already uses an expert.
    #[must_use]
    pub fn with_expert(mut self, expert: ExpertConfig) -> Self {
        if !self.guidance.mode.uses_expert() {
            self.guidance.mode = GuidanceMode::Expert;
        }
        self.guidance.expert = expert;
        self
    }

    /// Checks the task's own fields and every leaf configuration.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] naming the first offending field.
    pub fn validate(&self) -> Result<()> {
        self.scene.validate().map_err(|e| invalid("scene", e))?;
        self.world.validate().map_err(|e| invalid("world", e))?;
        self.lidar.validate().map_err(|e| invalid("lidar", e))?;
        match &self.plume {
            PlumeModelConfig::Gaussian(c) => c.validate().map_err(|e| invalid("plume", e))?,
            PlumeModelConfig::WindPlume(c) => c.validate().map_err(|e| invalid("plume", e))?,
            PlumeModelConfig::Filament(c) => c.validate().map_err(|e| invalid("plume", e))?,
            PlumeModelConfig::Grid(c) => {
                if !(c.cell_size_m.is_finite() && c.cell_size_m > 0.0) {
                    return Err(invalid("plume.cell_size_m", "must be finite and positive"));
                }
                c.solver
                    .validate()
                    .map_err(|e| invalid("plume.solver", e))?;
            }
        }
        self.sensors.validate().map_err(|e| invalid("sensors", e))?;
        self.sensor_noise.validate()?;
        self.guidance
            .expert
            .validate()
            .map_err(|e| invalid("guidance.expert", e))?;
        if self.guidance.max_steps_per_goal == Some(0) {
            return Err(invalid("guidance.max_steps_per_goal", "must be at least 1"));
        }
        let g = &self.guidance;
        if !(g.goal_reached_m.is_finite() && g.goal_reached_m > 0.0) {
            return Err(invalid(
                "guidance.goal_reached_m",
                "must be finite and positive",
            ));
        }
        if !(g.path_inflation_m.is_finite() && g.path_inflation_m >= 0.0) {
            return Err(invalid(
                "guidance.path_inflation_m",
                "must be finite and non-negative",
            ));
        }
        let half_room = 0.5 * self.scene.room_size_x_m.min(self.scene.room_size_y_m);
        if !(g.wall_margin_m.is_finite() && g.wall_margin_m >= 0.0 && g.wall_margin_m < half_room) {
            return Err(invalid(
                "guidance.wall_margin_m",
                "must be finite, >= 0 and smaller than half the room",
            ));
        }
        self.image
            .range
            .validate()
            .map_err(|e| invalid("image.range", e))?;
        self.image
            .guidance
            .validate()
            .map_err(|e| invalid("image.guidance", e))?;
        self.image
            .concentration
            .validate()
            .map_err(|e| invalid("image.concentration", e))?;
        if self.image.history == 0 {
            return Err(invalid("image.history", "must be at least 1"));
        }
        let m = self.image.low_memory_s;
        if !(m.is_finite() && m >= 0.0) {
            return Err(invalid(
                "image.low_memory_s",
                "must be finite and non-negative",
            ));
        }
        let h = self.image.low_obstacle_height_m;
        if !(h.is_finite() && (h == 0.0 || h > self.vfh.band_min_m)) {
            return Err(invalid(
                "image.low_obstacle_height_m",
                "must be 0 (off) or finite and above vfh.band_min_m",
            ));
        }
        self.reward.validate().map_err(|e| invalid("reward", e))?;
        if self.episode.max_steps == 0 {
            return Err(invalid("episode.max_steps", "must be at least 1"));
        }
        let r = self.episode.success_radius_m;
        if !(r.is_finite() && r > 0.0) {
            return Err(invalid(
                "episode.success_radius_m",
                "must be finite and positive",
            ));
        }
        if !self.episode.success_reward.is_finite() {
            return Err(invalid("episode.success_reward", "must be finite"));
        }
        self.vfh.validate()?;
        self.shield.validate()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_validates_and_has_paper_values() {
        let c = TaskConfig::default();
        c.validate().unwrap();
        assert_eq!(c.episode.max_steps, 200);
        assert!((c.world.control_period_s - 0.5).abs() < 1e-12);
        assert_eq!(c.lidar.columns, 1800);
        assert_eq!(c.image.history, 3);
        assert!((c.reward.goal_tolerance_m - 0.2).abs() < 1e-12);
    }

    #[test]
    fn toml_round_trip() {
        let c = TaskConfig::default();
        let text = c.to_toml_string().unwrap();
        let back = TaskConfig::from_toml_str(&text).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn partial_toml_takes_defaults() {
        let c = TaskConfig::from_toml_str(
            "name = \"x\"\n[episode]\nmax_steps = 50\n[guidance]\nmode = \"raw_data\"\n[plume]\nmodel = \"gaussian\"\nsigma_m = 1.5\n",
        )
        .unwrap();
        assert_eq!(c.episode.max_steps, 50);
        assert_eq!(c.guidance.mode, GuidanceMode::RawData);
        assert!(
            matches!(c.plume, PlumeModelConfig::Gaussian(g) if (g.sigma_m - 1.5).abs() < 1e-12)
        );
        assert_eq!(c.scene, SceneConfig::default());
    }

    #[test]
    fn expert_and_raw_mode_and_reward_goal_parse() {
        let c = TaskConfig::from_toml_str(
            "[guidance]\nmode = \"expert_and_raw\"\nreward_goal = \"source\"\n",
        )
        .unwrap();
        assert_eq!(c.guidance.mode, GuidanceMode::ExpertAndRaw);
        assert_eq!(c.guidance.reward_goal, RewardGoal::Source);
        assert_eq!(c.guidance.mode.channels(), 3);
        assert!(c.guidance.mode.uses_expert());
        let c = c.with_expert(ExpertConfig::Oracle);
        assert_eq!(c.guidance.mode, GuidanceMode::ExpertAndRaw, "kept");
        let c = c
            .with_mode(GuidanceMode::RawData)
            .with_expert(ExpertConfig::Oracle);
        assert_eq!(c.guidance.mode, GuidanceMode::Expert);
        assert_eq!(
            TaskConfig::default().guidance.reward_goal,
            RewardGoal::Guidance
        );
        assert!(TaskConfig::from_toml_str("[guidance]\nreward_goal = \"nearest\"\n").is_err());
    }

    #[test]
    fn reward_distance_parses_and_defaults_to_the_papers() {
        assert_eq!(
            TaskConfig::default().guidance.reward_distance,
            RewardDistance::Euclidean
        );
        let c = TaskConfig::from_toml_str("[guidance]\nreward_distance = \"geodesic\"\n").unwrap();
        assert_eq!(c.guidance.reward_distance, RewardDistance::Geodesic);
        assert!(
            TaskConfig::from_toml_str("[guidance]\nreward_distance = \"manhattan\"\n").is_err()
        );
    }

    #[test]
    fn bad_values_are_named() {
        let mut c = TaskConfig::default();
        c.episode.max_steps = 0;
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains("episode.max_steps"), "{err}");
        assert!(TaskConfig::from_toml_str("[episode]\nmax_stepz = 3\n").is_err());
        let mut c = TaskConfig::default();
        c.guidance.goal_reached_m = f64::NAN;
        assert!(c.validate().is_err());
        for bad in [f64::NAN, -0.1, f64::INFINITY] {
            let mut c = TaskConfig::default();
            c.guidance.path_inflation_m = bad;
            let err = c.validate().unwrap_err().to_string();
            assert!(err.contains("guidance.path_inflation_m"), "{err}");
        }
        let c = TaskConfig::from_toml_str("[guidance]\npath_inflation_m = 0.1\n").unwrap();
        assert_eq!(c.guidance.path_inflation_m, 0.1);
    }
}
