//! Trains the integrated policy with the paper's two-phase protocol (Sec. V-B, VI-A).
//!
//! Phase 1 trains on S_r 4x4/20 with the true source as the local goal (the oracle expert),
//! phase 2 on the same scene with GFOA's local goals, and an optional phase 3 on the dynamic
//! scene S_d. `--method raw` trains the paper's "Method of Raw Data" instead (raw ring
//! concentrations as the second image channel, no expert) on the same schedule, and
//! `--method expert-raw` ours with the raw concentrations as a third channel beside K.
//! `--reward-goal source` pays the reward for approaching the true source instead of the local
//! goal, and `--sensor-noise STD` trains with noisy gas readings (neither is in the paper). An
//! `[expert]` table in the TOML replaces GFOA behind K after phase 1, e.g. the pooled-gradient
//! expert of `configs/train-pooled-expert-raw.toml`, and a `[phase1_expert]` table replaces the
//! oracle in phase 1, e.g. the goal 1 m toward the source of `configs/train-ahead-ours.toml`
//! (neither is in the paper). `--obstacles-min`/`--obstacles-max` draw each training scene's
//! box count from a range, `--movers N` makes N of its boxes move as S_d's do, from the
//! first episode, and `--box-heights MIN,MAX` draws its still boxes' heights from a range
//! (`--box-height-fraction F`: only a share F of them; training mixes, not in the paper).
//!
//! ```sh
//! # the default run (1500 + 500 episodes, default network) into out/train:
//! cargo run --release --example train
//! # a sized run, then continuing it after an interruption (kill -9 loses < 1 checkpoint interval):
//! cargo run --release --example train -- --phase1-episodes 450 --phase2-episodes 150 --out out/t1
//! cargo run --release --example train -- --resume --out out/t1
//! # everything from a TOML file (see `TrainConfig`; CLI flags override it):
//! cargo run --release --example train -- --config train.toml
//! ```
//!
//! Writes into `--out`: `train.toml` (the resolved configuration), `task.toml` and
//! `network.json` (what the policy needs at inference), `metrics.csv` (one row per training
//! episode), `eval.csv` (one row per periodic evaluation on held-out seeds),
//! `learning_curves.png` / `eval_curves.png` (text-free; the same as `.svg` with titles and
//! axes), `checkpoint.safetensors` (atomic, full trainer state with the replay buffer),
//! `actor.safetensors` (latest actor), `best/` (the actor with the best held-out success rate,
//! with its `network.json` and `task.toml`) and `summary.json`.
//!
//! Seeds: training episode `k` of run `r` is reset with gasnav-task's `training_seed(r, k)`;
//! periodic evaluation uses `evaluation_seed(i, e)` with `i >= --eval-first-seed` (1000 by
//! default), disjoint from both the training seeds and the Table II/III seeds (`i` = 0..5).

mod common;

use anyhow::{Context, Result, bail};
use clap::{Parser, ValueEnum};
use gasnav::expert::ExpertConfig;
use gasnav::record::{LearningCurvesStyle, MetricsTable, plot_learning_curves};
use gasnav::reward::RewardConfig;
use gasnav::sac::{
    ActionSelection, EpisodeStats, NetworkConfig, TrainCallback, Trainer, TrainerConfig,
    UpdateStats, save_actor,
};
use gasnav::task::{
    CurriculumEnv, CurriculumPhase, EpisodeOutcome, EvaluationConfig, FootprintGuard, GuidanceMode,
    PhaseMix, Policy, Preset, RewardDistance, RewardGoal, START_ESCAPE_STEPS, SacPolicy,
    SensorNoiseConfig, Shielded, TableMode, TaskConfig, TaskError, TrainingShield, evaluate,
};
use indicatif::{ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which method is trained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "snake_case")]
enum Method {
    /// The paper's integrated method: guidance image K from the expert (oracle, then GFOA).
    Ours,
    /// The paper's "Method of Raw Data": raw ring concentrations, no expert.
    Raw,
    /// Not in the paper: ours with the raw-concentration image as a third channel beside K
    /// (`GuidanceMode::ExpertAndRaw`), on ours' schedule (oracle, then GFOA).
    ExpertRaw,
}

/// `--reward-goal` (gasnav-task's `RewardGoal`, which does not depend on clap).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RewardGoalArg {
    /// The local goal behind K (the paper).
    Guidance,
    /// The true source, whatever the guidance.
    Source,
}

impl From<RewardGoalArg> for RewardGoal {
    fn from(a: RewardGoalArg) -> Self {
        match a {
            RewardGoalArg::Guidance => Self::Guidance,
            RewardGoalArg::Source => Self::Source,
        }
    }
}

/// `--reward-distance` (gasnav-task's `RewardDistance`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum RewardDistanceArg {
    /// The straight distance and the goal's bearing (the paper).
    Euclidean,
    /// Along the shortest free path to the goal (not in the paper).
    Geodesic,
}

impl From<RewardDistanceArg> for RewardDistance {
    fn from(a: RewardDistanceArg) -> Self {
        match a {
            RewardDistanceArg::Euclidean => Self::Euclidean,
            RewardDistanceArg::Geodesic => Self::Geodesic,
        }
    }
}

/// Network architecture preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "snake_case")]
enum NetworkPreset {
    /// gasnav-sac's default (reference CNN, LSTM 128, heads 256-128), sized for 2 CPU cores.
    Default,
    /// The paper's Table I network (LSTM 1024, heads 512-256).
    Paper,
    /// gasnav-sac's lite preset (8/16/16 channels, LSTM 64, heads 128-64): ~3x cheaper updates.
    Lite,
}

/// Everything a training run is made of; TOML-loadable, every field optional.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct TrainConfig {
    /// Method trained.
    method: Method,
    /// Training run index of gasnav-task's seed scheme (episode `k` uses `training_seed(run, k)`).
    run: u64,
    /// Training scene preset (the paper: S_r 4x4 with 20 boxes).
    preset: String,
    /// Smallest obstacle count of the training preset's scenes (`None` = the preset's count,
    /// the paper). Not applied to the dynamic phase.
    obstacles_min: Option<usize>,
    /// Largest obstacle count: each training scene draws its count uniformly from
    /// `obstacles_min..=obstacles_max` (a density mix, not in the paper; `None` = a fixed
    /// count).
    obstacles_max: Option<usize>,
    /// How many of each training scene's obstacles move, as S_d's movers do (gasnav-sim's
    /// `SceneConfig::mover_count`; not in the paper): movers among the still boxes from the
    /// first episode, in every phase on the training preset. Not applied to the dynamic preset,
    /// whose obstacles all move. 0 = still rooms, the paper.
    movers: usize,
    /// Heights of the training preset's still boxes, drawn uniformly from `[min, max]` m in
    /// every phase (gasnav-sim's `SceneConfig::box_height_range_m`; S_r only, not the dynamic
    /// preset; not in the paper). `None` = the paper's 0.3 m boxes.
    box_heights_m: Option<[f64; 2]>,
    /// The share of those boxes whose height is drawn from `box_heights_m`, each box
    /// independently; the others are the paper's 0.3 m boxes (gasnav-sim's
    /// `SceneConfig::box_height_fraction`; fraction in [0, 1]). 1 = every box.
    box_height_fraction: f64,
    /// Phase 1 episodes: oracle guidance (the paper: 1500).
    phase1_episodes: u64,
    /// Phase 2 episodes: GFOA guidance (the paper: 500).
    phase2_episodes: u64,
    /// Optional phase 3 episodes on the dynamic scene with GFOA guidance (0 = none).
    dynamic_episodes: u64,
    /// Preset of phase 3.
    dynamic_preset: String,
    /// Optional phase 4 episodes: back on the training preset with phase 2's guidance, after
    /// the dynamic phase (0 = none).
    final_episodes: u64,
    /// Interleave the dynamic preset into the final phase (not in the paper): episode `j` of
    /// the final phase (counted from its start) runs on `dynamic_preset` when `j` is a multiple
    /// of this, on the training preset otherwise. 0 = never (the paper's sequential phases);
    /// 2 = every other episode; 1 = all of them.
    final_dynamic_every: u64,
    /// Network preset; `None` keeps `trainer.sac.network`.
    network: Option<NetworkPreset>,
    /// LiDAR azimuth columns override (beams per ring; `None` = the task default 1800).
    lidar_columns: Option<usize>,
    /// Reward constants for every phase (`None` = the paper's, gasnav-reward's default).
    reward: Option<RewardConfig>,
    /// Guidance image K's normalisation distance override, m (`None` = gasnav-encode's
    /// default): K = min(d_r / this, 1).
    guidance_normalisation_m: Option<f64>,
    /// Range image E's maximum range override, m (`None` = the task default, 12 m): farther
    /// returns read as this range, and E is divided by it.
    range_normalisation_m: Option<f64>,
    /// Write the still points that dropped below the LiDAR's lowest beam into E for this long
    /// of moving time, s (gasnav-task's `image.low_memory_s`; not in the paper). `None` = not
    /// at all (the paper's E).
    low_memory_s: Option<f64>,
    /// Path guidance in every phase and in the periodic evaluations (gasnav-task's
    /// `TaskGuidanceConfig::path_inflation_m`; not in the paper): where the straight way to the
    /// goal behind K crosses a box the LiDAR has seen, grown by this much, m, K shows the
    /// farthest point in sight along the shortest way round instead. `None` = K marks the goal,
    /// the paper.
    path_guidance_m: Option<f64>,
    /// Train with gasnav-task's safety shield in the loop (not in the paper): an action the
    /// swept-footprint check rejects is replaced by a safe one, and the agent, which learns
    /// from its own choice, is charged this much reward for the replacement. The periodic
    /// evaluations then run the actor behind the shield too. `None` = no shield (the paper).
    shield_penalty: Option<f64>,
    /// Charge this much reward for each action the safety shield would replace, but execute
    /// the agent's own action (not in the paper): the swept-footprint check becomes a dense
    /// warning before a collision while the collision itself stays real, so the actor cannot
    /// lean on a shield it will not have alone. The periodic evaluations run the actor alone.
    /// `None` = no charge (the paper). Exclusive with `shield_penalty`.
    unsafe_action_penalty: Option<f64>,
    /// Reward for reaching the source, added to that step in every phase (gasnav-task's
    /// `EpisodeConfig::success_reward`; not in the paper). `None` = 0, the paper.
    success_reward: Option<f64>,
    /// What the reward measures progress to in every phase (gasnav-task's
    /// `TaskGuidanceConfig::reward_goal`): `None` = the local goal behind K, the paper;
    /// `source` pays for approaching the true source whatever the guidance.
    reward_goal: Option<RewardGoal>,
    /// How the reward measures progress to that goal in every phase (gasnav-task's
    /// `TaskGuidanceConfig::reward_distance`): `None` = the straight distance, the paper;
    /// `geodesic` = along the shortest free path.
    reward_distance: Option<RewardDistance>,
    /// Noise on every gas reading in every phase and in the periodic evaluations (gasnav-task's
    /// `TaskConfig::sensor_noise`; not in the paper). `None` = ideal sensors, the paper.
    sensor_noise: Option<SensorNoiseConfig>,
    /// The expert behind K after phase 1 (phase 2, the dynamic and the final phase; gasnav-expert's
    /// `ExpertConfig`, TOML `[expert]` with its `kind`). `None` = the task's GFOA, the paper.
    expert: Option<ExpertConfig>,
    /// The expert behind K in phase 1 (TOML `[phase1_expert]`). `None` = the oracle, the paper's
    /// true source; e.g. `kind = "oracle_ahead"` caps the goal 1 m toward the source, the look
    /// of the pooled expert's K (not in the paper).
    phase1_expert: Option<ExpertConfig>,
    /// A start the robot cannot leave within this many control steps is redrawn, in every
    /// phase and in the periodic evaluations (gasnav-task's `EpisodeConfig::start_escape_steps`;
    /// not in the paper; 0 = keep every start). A file without the key keeps every start, as
    /// every run before session 15 did, so that its run reproduces; new runs redraw.
    #[serde(default)]
    start_escape_steps: u32,
    /// Evaluate the greedy actor every this many training episodes (0 = never).
    eval_every_episodes: u64,
    /// Independent held-out seeds per periodic evaluation (count).
    eval_seeds: u32,
    /// Episodes per held-out seed (count).
    eval_episodes: u32,
    /// First held-out evaluation seed index (keep it away from the tables' 0..5).
    eval_first_seed: u32,
    /// Keep every evaluated actor as a policy directory `evaluated/<episode>/` (for model
    /// selection on more held-out episodes than the periodic evaluation runs).
    keep_evaluated_actors: bool,
    /// Write a checkpoint at least this often, s of wall time.
    checkpoint_every_s: f64,
    /// Stop (checkpointed, resumable) after this much wall time in this process, min (0 = none).
    time_limit_min: f64,
    /// The learner and the loop.
    trainer: TrainerConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            method: Method::Ours,
            run: 0,
            preset: "sr-4x4-20".to_owned(),
            obstacles_min: None,
            obstacles_max: None,
            movers: 0,
            box_heights_m: None,
            box_height_fraction: 1.0,
            phase1_episodes: 1500,
            phase2_episodes: 500,
            dynamic_episodes: 0,
            dynamic_preset: "sd-4x4-10".to_owned(),
            final_episodes: 0,
            final_dynamic_every: 0,
            network: None,
            lidar_columns: None,
            reward: None,
            guidance_normalisation_m: None,
            range_normalisation_m: None,
            low_memory_s: None,
            path_guidance_m: None,
            shield_penalty: None,
            unsafe_action_penalty: None,
            success_reward: None,
            reward_goal: None,
            reward_distance: None,
            sensor_noise: None,
            expert: None,
            phase1_expert: None,
            start_escape_steps: START_ESCAPE_STEPS,
            eval_every_episodes: 100,
            eval_seeds: 2,
            eval_episodes: 25,
            eval_first_seed: 1000,
            keep_evaluated_actors: false,
            checkpoint_every_s: 120.0,
            time_limit_min: 0.0,
            trainer: TrainerConfig::default(),
        }
    }
}

#[derive(Parser, Debug)]
#[command(about = "Train the integrated gas-source-search policy (two-phase protocol)")]
struct Args {
    /// TOML training configuration (fields of `TrainConfig`); flags below override it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "out/train")]
    out: PathBuf,
    /// Continue the run in `--out` from its checkpoint (its train.toml is used; flags ignored
    /// except --time-limit-min).
    #[arg(long)]
    resume: bool,
    /// Only redraw the learning curves of the run in `--out` from its metrics.csv and eval.csv
    /// (PNG and SVG), then exit; trains nothing.
    #[arg(long, conflicts_with = "resume")]
    plot_only: bool,
    /// Method trained.
    #[arg(long, value_enum)]
    method: Option<Method>,
    /// Network preset.
    #[arg(long, value_enum)]
    network: Option<NetworkPreset>,
    /// SAC formulation: paper (V critic, fixed alpha) or modern (twin Q, auto alpha).
    #[arg(long)]
    variant: Option<String>,
    /// Phase 1 (oracle) episodes.
    #[arg(long)]
    phase1_episodes: Option<u64>,
    /// Phase 2 (GFOA) episodes.
    #[arg(long)]
    phase2_episodes: Option<u64>,
    /// Phase 3 (dynamic scene) episodes.
    #[arg(long)]
    dynamic_episodes: Option<u64>,
    /// Phase 4 episodes (training preset, phase 2's guidance, after the dynamic phase).
    #[arg(long)]
    final_episodes: Option<u64>,
    /// Run every N-th episode of phase 4 on the dynamic preset (0 = none).
    #[arg(long, value_name = "N")]
    final_dynamic_every: Option<u64>,
    /// Training scene preset.
    #[arg(long)]
    preset: Option<String>,
    /// Smallest obstacle count of the training scenes (default: the preset's).
    #[arg(long)]
    obstacles_min: Option<usize>,
    /// Largest obstacle count: each training scene draws its count uniformly from
    /// min..=max (a density mix; default: a fixed count).
    #[arg(long)]
    obstacles_max: Option<usize>,
    /// How many of each training scene's obstacles move like S_d's movers (default 0).
    #[arg(long, value_name = "N")]
    movers: Option<usize>,
    /// Heights of the training preset's still boxes, drawn uniformly from MIN..=MAX m (S_r
    /// only; default: the paper's 0.3 m).
    #[arg(long, value_name = "MIN,MAX", value_delimiter = ',')]
    box_heights: Option<Vec<f64>>,
    /// The share of the still boxes whose height `--box-heights` draws, each box independently;
    /// the others stay 0.3 m (default 1: every box).
    #[arg(long, value_name = "FRACTION")]
    box_height_fraction: Option<f64>,
    /// Master seed of the learner (network init, sampling).
    #[arg(long)]
    seed: Option<u64>,
    /// Training run index (episode seeds).
    #[arg(long)]
    run: Option<u64>,
    /// Actor learning rate.
    #[arg(long)]
    lr_actor: Option<f32>,
    /// Q learning rate.
    #[arg(long)]
    lr_q: Option<f32>,
    /// V learning rate (paper form).
    #[arg(long)]
    lr_v: Option<f32>,
    /// Entropy temperature (fixed for `paper`, initial for `modern`).
    #[arg(long)]
    alpha: Option<f32>,
    /// Target entropy as a fraction of ln |A| (modern form with auto alpha).
    #[arg(long)]
    target_entropy_ratio: Option<f32>,
    /// One CNN + LSTM encoder shared by the critics and read by the actor
    /// (`SacConfig::shared_encoder`; not in the paper).
    #[arg(long)]
    shared_encoder: bool,
    /// Fixed temperature (turns the modern form's auto-tuning off).
    #[arg(long)]
    fixed_alpha: bool,
    /// Polyak factor of the target networks.
    #[arg(long)]
    tau: Option<f32>,
    /// Random-action warm-up, env steps.
    #[arg(long)]
    warmup: Option<u64>,
    /// Updates per `--update-every` env steps.
    #[arg(long)]
    gradient_steps: Option<u32>,
    /// Env steps between update rounds.
    #[arg(long)]
    update_every: Option<u64>,
    /// Replay capacity, frames.
    #[arg(long)]
    replay: Option<usize>,
    /// Worker threads for one SAC update.
    #[arg(long)]
    threads: Option<usize>,
    /// LiDAR azimuth columns.
    #[arg(long)]
    lidar_columns: Option<usize>,
    /// Guidance image K's normalisation distance, m (K = min(d_r / this, 1)).
    #[arg(long)]
    guidance_normalisation_m: Option<f64>,
    /// Range image E's maximum range, m (E = min(range, this) / this).
    #[arg(long)]
    range_normalisation_m: Option<f64>,
    /// Mark the still points that dropped below the LiDAR's lowest beam in E's lowest row, kept
    /// this long of moving time, s (not in the paper; 10 is the shield's blind-spot memory).
    #[arg(long)]
    low_memory_s: Option<f64>,
    /// Path guidance (not in the paper): where the straight way to the goal crosses a box the
    /// LiDAR has seen, grown by this much, m, K shows the farthest point in sight along the
    /// shortest way round, in every phase and in the periodic evaluations (the shipped policy
    /// runs with 0.1; default: off, the paper's K).
    #[arg(long)]
    path_guidance_m: Option<f64>,
    /// Reward safe distance L_d, m of footprint clearance (paper 0.6 m, centre to centre).
    #[arg(long)]
    safe_distance_m: Option<f64>,
    /// Reward obstacle gain beta_d (paper 0.35).
    #[arg(long)]
    obstacle_gain: Option<f64>,
    /// Reward guide gain beta_g, per m of approach (paper 0.07).
    #[arg(long)]
    guide_gain: Option<f64>,
    /// Reward added on a step where the robot neither moves nor turns (`RewardConfig::wait_reward`,
    /// <= 0; not in the paper, default 0).
    #[arg(long, allow_negative_numbers = true)]
    wait_reward: Option<f64>,
    /// Train behind the safety shield, charging this much reward per replaced action (not in
    /// the paper; the periodic evaluations are shielded too).
    #[arg(long)]
    shield_penalty: Option<f64>,
    /// Charge this much reward per action the safety shield would replace, executing the
    /// agent's own action (not in the paper; the periodic evaluations run the actor alone).
    #[arg(long)]
    unsafe_action_penalty: Option<f64>,
    /// Reward for reaching the source, in every phase (not in the paper; default 0).
    #[arg(long)]
    success_reward: Option<f64>,
    /// What the reward measures progress to: `guidance` (the local goal behind K, the paper)
    /// or `source` (the true source; not in the paper).
    #[arg(long, value_enum)]
    reward_goal: Option<RewardGoalArg>,
    /// How the reward measures progress: `euclidean` (the straight distance, the paper) or
    /// `geodesic` (along the shortest free path through the room; not in the paper).
    #[arg(long, value_enum)]
    reward_distance: Option<RewardDistanceArg>,
    /// Additive Gaussian noise on every gas reading, in every phase and in the periodic
    /// evaluations (not in the paper; default 0).
    #[arg(long)]
    sensor_noise: Option<f64>,
    /// Evaluate every this many episodes (0 = never).
    #[arg(long)]
    eval_every: Option<u64>,
    /// Held-out seeds per evaluation.
    #[arg(long)]
    eval_seeds: Option<u32>,
    /// Episodes per held-out seed.
    #[arg(long)]
    eval_episodes: Option<u32>,
    /// Keep every evaluated actor under `<out>/evaluated/<episode>/`.
    #[arg(long)]
    keep_evaluated_actors: bool,
    /// Redraw starts the robot cannot leave within this many control steps (0 = keep every
    /// start; default 30, or the config file's value, 0 in files from before session 15).
    #[arg(long)]
    start_escape_steps: Option<u32>,
    /// Checkpoint interval, s.
    #[arg(long)]
    checkpoint_every_s: Option<f64>,
    /// Stop after this many minutes (checkpointed, resumable).
    #[arg(long)]
    time_limit_min: Option<f64>,
    /// No progress bar (logs only).
    #[arg(long)]
    quiet: bool,
}

impl Args {
    /// The configuration: the TOML file (or defaults) with the flags applied.
    fn resolve(&self) -> Result<TrainConfig> {
        let mut c = match &self.config {
            Some(p) => toml::from_str(
                &std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?,
            )
            .with_context(|| format!("parsing {}", p.display()))?,
            None => TrainConfig::default(),
        };
        let t = &mut c.trainer;
        if let Some(v) = &self.variant {
            let base = match v.as_str() {
                "paper" => gasnav::sac::SacConfig::default(),
                "modern" => gasnav::sac::SacConfig::modern(),
                other => bail!("unknown --variant `{other}` (paper, modern)"),
            };
            t.sac = gasnav::sac::SacConfig {
                network: t.sac.network.clone(),
                threads: t.sac.threads,
                ..base
            };
        }
        macro_rules! set {
            ($src:expr => $dst:expr) => {
                if let Some(v) = $src.clone() {
                    $dst = v;
                }
            };
        }
        set!(self.seed => t.seed);
        set!(self.lr_actor => t.sac.lr_actor);
        set!(self.lr_q => t.sac.lr_q);
        set!(self.lr_v => t.sac.lr_v);
        set!(self.alpha => t.sac.alpha);
        set!(self.target_entropy_ratio => t.sac.target_entropy_ratio);
        set!(self.tau => t.sac.tau);
        if self.fixed_alpha {
            t.sac.auto_alpha = false;
        }
        t.sac.shared_encoder |= self.shared_encoder;
        set!(self.warmup => t.warmup_steps);
        set!(self.gradient_steps => t.gradient_steps);
        set!(self.update_every => t.update_every);
        set!(self.replay => t.replay_capacity);
        set!(self.threads => t.sac.threads);
        set!(self.method => c.method);
        set!(self.phase1_episodes => c.phase1_episodes);
        set!(self.phase2_episodes => c.phase2_episodes);
        set!(self.dynamic_episodes => c.dynamic_episodes);
        set!(self.final_episodes => c.final_episodes);
        set!(self.final_dynamic_every => c.final_dynamic_every);
        set!(self.preset => c.preset);
        set!(self.movers => c.movers);
        if let Some(h) = &self.box_heights {
            let [lo, hi] = h.as_slice() else {
                bail!("--box-heights takes MIN,MAX");
            };
            c.box_heights_m = Some([*lo, *hi]);
        }
        set!(self.box_height_fraction => c.box_height_fraction);
        set!(self.run => c.run);
        set!(self.eval_every => c.eval_every_episodes);
        set!(self.eval_seeds => c.eval_seeds);
        set!(self.eval_episodes => c.eval_episodes);
        c.keep_evaluated_actors |= self.keep_evaluated_actors;
        set!(self.start_escape_steps => c.start_escape_steps);
        set!(self.checkpoint_every_s => c.checkpoint_every_s);
        set!(self.time_limit_min => c.time_limit_min);
        c.network = self.network.or(c.network);
        c.obstacles_min = self.obstacles_min.or(c.obstacles_min);
        c.obstacles_max = self.obstacles_max.or(c.obstacles_max);
        c.lidar_columns = self.lidar_columns.or(c.lidar_columns);
        c.guidance_normalisation_m = self.guidance_normalisation_m.or(c.guidance_normalisation_m);
        c.range_normalisation_m = self.range_normalisation_m.or(c.range_normalisation_m);
        c.low_memory_s = self.low_memory_s.or(c.low_memory_s);
        c.path_guidance_m = self.path_guidance_m.or(c.path_guidance_m);
        c.shield_penalty = self.shield_penalty.or(c.shield_penalty);
        c.unsafe_action_penalty = self.unsafe_action_penalty.or(c.unsafe_action_penalty);
        c.success_reward = self.success_reward.or(c.success_reward);
        c.reward_goal = self.reward_goal.map(RewardGoal::from).or(c.reward_goal);
        c.reward_distance = self
            .reward_distance
            .map(RewardDistance::from)
            .or(c.reward_distance);
        if let Some(std) = self.sensor_noise {
            c.sensor_noise
                .get_or_insert_with(SensorNoiseConfig::default)
                .std = std;
        }
        if let Some(n) = &c.sensor_noise {
            n.validate()?;
        }
        for (name, e) in [("expert", &c.expert), ("phase1_expert", &c.phase1_expert)] {
            if let Some(e) = e {
                if c.method == Method::Raw {
                    bail!("`{name}` is for the methods that read K (ours, expert-raw), not raw");
                }
                e.validate()
                    .with_context(|| format!("the `{name}` table"))?;
            }
        }
        if self.safe_distance_m.is_some()
            || self.obstacle_gain.is_some()
            || self.guide_gain.is_some()
            || self.wait_reward.is_some()
        {
            let r = c.reward.get_or_insert_with(RewardConfig::default);
            set!(self.safe_distance_m => r.safe_distance_m);
            set!(self.obstacle_gain => r.obstacle_gain);
            set!(self.guide_gain => r.guide_gain);
            set!(self.wait_reward => r.wait_reward);
        }
        if let Some(r) = &c.reward {
            r.validate()?;
        }
        match c.network {
            Some(NetworkPreset::Default) => c.trainer.sac.network = NetworkConfig::default(),
            Some(NetworkPreset::Paper) => c.trainer.sac.network = NetworkConfig::paper(),
            Some(NetworkPreset::Lite) => c.trainer.sac.network = NetworkConfig::lite(),
            None => {}
        }
        c.trainer.validate()?;
        if c.phase1_episodes + c.phase2_episodes + c.dynamic_episodes + c.final_episodes == 0 {
            bail!("no training episodes: every phase has 0 episodes");
        }
        if !(c.checkpoint_every_s.is_finite() && c.checkpoint_every_s > 0.0) {
            bail!("checkpoint_every_s must be positive");
        }
        for (name, p) in [
            ("shield_penalty", c.shield_penalty),
            ("unsafe_action_penalty", c.unsafe_action_penalty),
            ("path_guidance_m", c.path_guidance_m),
        ] {
            if p.is_some_and(|p| !(p.is_finite() && p >= 0.0)) {
                bail!("{name} must be finite and >= 0");
            }
        }
        if c.shield_penalty.is_some() && c.unsafe_action_penalty.is_some() {
            bail!("shield_penalty and unsafe_action_penalty exclude each other");
        }
        Ok(c)
    }
}

/// The phases of `c` (phases with 0 episodes are left out).
fn phases(c: &TrainConfig) -> Result<Vec<CurriculumPhase>> {
    let apply = |mut t: TaskConfig| {
        if let Some(n) = c.lidar_columns {
            t.lidar.columns = n;
        }
        if let Some(r) = &c.reward {
            t.reward = r.clone();
        }
        if let Some(d) = c.guidance_normalisation_m {
            t.image.guidance.normalisation_distance_m = d;
        }
        if let Some(d) = c.range_normalisation_m {
            t.image.range.max_range_m = d;
        }
        if let Some(s) = c.low_memory_s {
            t.image.low_memory_s = s;
        }
        if let Some(m) = c.path_guidance_m {
            t.guidance.path_inflation_m = m;
        }
        if let Some(r) = c.success_reward {
            t.episode.success_reward = r;
        }
        t.episode.start_escape_steps = c.start_escape_steps;
        if let Some(g) = c.reward_goal {
            t.guidance.reward_goal = g;
        }
        if let Some(d) = c.reward_distance {
            t.guidance.reward_distance = d;
        }
        if let Some(n) = c.sensor_noise {
            t.sensor_noise = n;
        }
        t
    };
    let mut train = Preset::by_name(&c.preset)?.config(TableMode::GasSearch);
    if let Some(n) = c.obstacles_min {
        train.scene.obstacle_count = n;
    }
    train.scene.obstacle_count_max = c.obstacles_max;
    train.scene.mover_count = c.movers;
    train.scene.box_height_range_m = c.box_heights_m;
    train.scene.box_height_fraction = c.box_height_fraction;
    if c.box_heights_m.is_none() && c.box_height_fraction != 1.0 {
        bail!(
            "box_height_fraction = {} needs box_heights_m (--box-heights MIN,MAX): without a \
             range every box is the paper's 0.3 m",
            c.box_height_fraction
        );
    }
    train.scene.validate().context(
        "the training scenes' obstacles (obstacles_min / obstacles_max / movers / box_heights_m / \
         box_height_fraction)",
    )?;
    if let Some(max) = c.obstacles_max {
        train.name = format!(
            "{} ({}..={max} obstacles)",
            c.preset, train.scene.obstacle_count
        );
    }
    if c.movers > 0 {
        train.name = format!("{} ({} moving)", train.name, c.movers);
    }
    if let Some([lo, hi]) = c.box_heights_m {
        train.name = if c.box_height_fraction < 1.0 {
            format!(
                "{} ({}% of boxes {lo}..={hi} m tall)",
                train.name,
                100.0 * c.box_height_fraction
            )
        } else {
            format!("{} ({lo}..={hi} m tall)", train.name)
        };
    }
    let dynamic = Preset::by_name(&c.dynamic_preset)?.config(TableMode::GasSearch);
    let list = match c.method {
        Method::Ours | Method::ExpertRaw => {
            let mode = if c.method == Method::ExpertRaw {
                GuidanceMode::ExpertAndRaw
            } else {
                GuidanceMode::Expert
            };
            let (mut train, mut dynamic) = (train.with_mode(mode), dynamic.with_mode(mode));
            if let Some(expert) = c.expert {
                train = train.with_expert(expert);
                dynamic = dynamic.with_expert(expert);
            }
            vec![
                (
                    "oracle",
                    train
                        .clone()
                        .with_expert(c.phase1_expert.unwrap_or(ExpertConfig::Oracle)),
                    c.phase1_episodes,
                    None,
                ),
                (
                    if c.expert.is_some() { "expert" } else { "gfoa" },
                    train.clone(),
                    c.phase2_episodes,
                    None,
                ),
                ("dynamic", dynamic.clone(), c.dynamic_episodes, None),
                (
                    if c.expert.is_some() {
                        "expert-final"
                    } else {
                        "gfoa-final"
                    },
                    train,
                    c.final_episodes,
                    Some(dynamic),
                ),
            ]
        }
        Method::Raw => {
            let raw = train.with_mode(GuidanceMode::RawData);
            let dynamic = dynamic.with_mode(GuidanceMode::RawData);
            vec![
                ("raw", raw.clone(), c.phase1_episodes, None),
                ("raw-2", raw.clone(), c.phase2_episodes, None),
                ("raw-dynamic", dynamic.clone(), c.dynamic_episodes, None),
                ("raw-final", raw, c.final_episodes, Some(dynamic)),
            ]
        }
    };
    Ok(list
        .into_iter()
        .filter(|(_, _, n, _)| *n > 0)
        .map(|(name, task, episodes, mix)| CurriculumPhase {
            name: name.to_owned(),
            task: apply(task),
            episodes,
            mix: mix
                .filter(|_| c.final_dynamic_every > 0)
                .map(|task| PhaseMix {
                    task: apply(task),
                    every: c.final_dynamic_every,
                }),
        })
        .collect())
}

/// Collects episode stats and update losses between drains.
#[derive(Default)]
struct Collector {
    episodes: Vec<EpisodeStats>,
    sum: UpdateSums,
}

#[derive(Default, Clone, Copy)]
struct UpdateSums {
    n: u64,
    actor: f64,
    q: f64,
    v: f64,
    alpha: f64,
    entropy: f64,
    mean_q: f64,
}

impl TrainCallback for Collector {
    fn on_episode(&mut self, stats: &EpisodeStats) {
        self.episodes.push(*stats);
    }

    fn on_update(&mut self, _updates: u64, s: &UpdateStats) {
        let m = &mut self.sum;
        m.n += 1;
        m.actor += f64::from(s.actor_loss);
        m.q += f64::from(s.q_loss);
        m.v += f64::from(s.v_loss.unwrap_or(f32::NAN));
        m.alpha += f64::from(s.alpha);
        m.entropy += f64::from(s.entropy);
        m.mean_q += f64::from(s.mean_q);
    }
}

const METRICS_HEADER: &str = "episode,step,phase,return,length,success,collision,timeout,\
loss_actor,loss_critic,loss_v,alpha,entropy,mean_q,updates,wall_s,interventions";
const EVAL_HEADER: &str = "episode,step,phase,success,collision,nt,return,snr_std,episodes,wall_s";

/// Keeps the header and the rows of `path` whose first cell (the episode) passes `keep`.
fn truncate_csv(path: &Path, header: &str, keep: impl Fn(u64) -> bool) -> Result<()> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let mut out = format!("{header}\n");
    for line in text.lines().skip(1) {
        let ep: Option<u64> = line.split(',').next().and_then(|c| c.parse().ok());
        if ep.is_some_and(&keep) {
            out.push_str(line);
            out.push('\n');
        }
    }
    std::fs::write(path, out).with_context(|| format!("writing {}", path.display()))
}

/// The `wall_s` cell of the last row of a metrics CSV, found by its header (0 when there is
/// none).
fn last_wall_s(path: &Path) -> f64 {
    let Ok(text) = std::fs::read_to_string(path) else {
        return 0.0;
    };
    let mut lines = text.lines();
    let column = lines
        .next()
        .and_then(|h| h.split(',').position(|c| c == "wall_s"));
    column
        .zip(lines.last())
        .and_then(|(i, row)| row.split(',').nth(i).and_then(|c| c.parse().ok()))
        .unwrap_or(0.0)
}

fn append(path: &Path) -> Result<std::fs::File> {
    std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
        .with_context(|| format!("opening {}", path.display()))
}

fn f(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.6}")
    } else {
        String::new()
    }
}

/// The best held-out result so far (success rate, then fewer collisions).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
struct Best {
    episode: u64,
    snr: f64,
    cr: f64,
}

impl Best {
    fn beats(&self, other: Option<&Best>) -> bool {
        other.is_none_or(|o| self.snr > o.snr || (self.snr == o.snr && self.cr < o.cr))
    }
}

fn write_policy_dir(dir: &Path, trainer: &Trainer<CurriculumEnv>, task: &TaskConfig) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    save_actor(dir.join("actor.safetensors"), trainer.agent().actor())?;
    std::fs::write(
        dir.join("network.json"),
        serde_json::to_string_pretty(&trainer.config().sac.network)?,
    )?;
    std::fs::write(dir.join("task.toml"), task.to_toml_string()?)?;
    Ok(())
}

/// Draws `learning_curves` and `eval_curves` (PNG and SVG) from the run's CSVs; returns what
/// could not be read or drawn (a CSV without rows is nothing to draw yet, not a failure).
fn plot(out: &Path) -> Vec<String> {
    let style = LearningCurvesStyle::default();
    let mut failed = Vec::new();
    for (csv, name, window) in [
        ("metrics.csv", "learning_curves", style.window),
        ("eval.csv", "eval_curves", 1),
    ] {
        let table = match MetricsTable::read(out.join(csv)) {
            Ok(t) if !t.is_empty() => t,
            Ok(_) => continue,
            Err(e) => {
                failed.push(format!("{csv}: {e}"));
                continue;
            }
        };
        let s = LearningCurvesStyle {
            window,
            ..style.clone()
        };
        // The PNG has no text (gasnav-record); the SVG has titles and axes.
        for ext in ["png", "svg"] {
            let file = format!("{name}.{ext}");
            if let Err(e) = plot_learning_curves(&table, out.join(&file), &s) {
                tracing::warn!("plot {file}: {e}");
                failed.push(format!("{file}: {e}"));
            }
        }
    }
    failed
}

fn main() -> Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .init();
    let args = Args::parse();
    let out = args.out.clone();
    if args.plot_only {
        let metrics = out.join("metrics.csv");
        if !metrics.is_file() {
            bail!("--plot-only: no {}", metrics.display());
        }
        let failed = plot(&out);
        if !failed.is_empty() {
            bail!("--plot-only: {}", failed.join("; "));
        }
        common::say!("redrew the learning curves in {}", out.display());
        return Ok(());
    }
    let ckpt = out.join("checkpoint.safetensors");
    let config = if args.resume {
        let p = out.join("train.toml");
        let mut c: TrainConfig = toml::from_str(
            &std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?,
        )?;
        if let Some(t) = args.time_limit_min {
            c.time_limit_min = t;
        }
        c
    } else {
        args.resolve()?
    };
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let phases = phases(&config)?;
    let eval_task = phases
        .iter()
        .rev()
        .find(|p| p.name != "dynamic" && p.name != "raw-dynamic")
        .or(phases.last())
        .map(|p| p.task.clone())
        .context("no phase")?;
    let charge = match (config.shield_penalty, config.unsafe_action_penalty) {
        (Some(p), _) => Some((p, true)),
        (None, Some(p)) => Some((p, false)),
        (None, None) => None,
    };
    let shield = charge
        .map(|(p, veto)| -> Result<TrainingShield> {
            Ok(TrainingShield {
                guard: FootprintGuard::new(&eval_task.vfh)?.with_shield(eval_task.shield)?,
                penalty: p as f32,
                veto,
            })
        })
        .transpose()?;
    let shielded_eval = shield.as_ref().is_some_and(|s| s.veto);
    let env = CurriculumEnv::new(&phases, config.trainer.seed, config.run, shield)?;
    let total = env.total_episodes();

    let mut trainer = if args.resume {
        if !ckpt.is_file() {
            bail!("--resume: no checkpoint at {}", ckpt.display());
        }
        let t = Trainer::load(&ckpt, env).context("loading the checkpoint")?;
        let done = t.episodes();
        truncate_csv(&out.join("metrics.csv"), METRICS_HEADER, |e| e < done)?;
        truncate_csv(&out.join("eval.csv"), EVAL_HEADER, |e| e <= done)?;
        common::say!(
            "resumed {} at episode {done}, {} env steps, {} updates",
            ckpt.display(),
            t.env_steps(),
            t.agent().updates()
        );
        t
    } else {
        if ckpt.exists() {
            bail!(
                "{} exists: pass --resume to continue it, or choose another --out",
                ckpt.display()
            );
        }
        std::fs::write(out.join("train.toml"), toml::to_string_pretty(&config)?)?;
        std::fs::write(out.join("metrics.csv"), format!("{METRICS_HEADER}\n"))?;
        std::fs::write(out.join("eval.csv"), format!("{EVAL_HEADER}\n"))?;
        Trainer::new(config.trainer.clone(), env)?
    };
    std::fs::write(
        out.join("network.json"),
        serde_json::to_string_pretty(&config.trainer.sac.network)?,
    )?;
    std::fs::write(out.join("task.toml"), eval_task.to_toml_string()?)?;
    let best_path = out.join("best").join("best.json");
    let mut best: Option<Best> = std::fs::read_to_string(&best_path)
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
        .filter(|b: &Best| b.episode <= trainer.episodes());
    let mut metrics = append(&out.join("metrics.csv"))?;
    let mut evals = append(&out.join("eval.csv"))?;

    common::say!(
        "training {:?} ({:?} SAC, lstm {}, heads {:?}) for {total} episodes: {}",
        config.method,
        config.trainer.sac.variant,
        config.trainer.sac.network.lstm_hidden,
        config.trainer.sac.network.head_hidden,
        phases
            .iter()
            .map(|p| match &p.mix {
                Some(m) => format!(
                    "{} {} x {} (every {} on {})",
                    p.name, p.task.name, p.episodes, m.every, m.task.name
                ),
                None => format!("{} {} x {}", p.name, p.task.name, p.episodes),
            })
            .collect::<Vec<_>>()
            .join(", ")
    );
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    if let Ok(style) =
        ProgressStyle::with_template("{bar:30} {pos}/{len} ep {elapsed_precise} eta {eta} {msg}")
    {
        bar.set_style(style);
    }
    bar.set_position(trainer.episodes());

    // Wall time continues across resumes: start from the last row written before the checkpoint.
    let wall_offset_s = last_wall_s(&out.join("metrics.csv"));
    let started = Instant::now();
    let wall = || wall_offset_s + started.elapsed().as_secs_f64();
    let mut last_ckpt = Instant::now();
    let mut collector = Collector::default();
    let mut recent: std::collections::VecDeque<(bool, bool)> = std::collections::VecDeque::new();
    let (mut env_time, mut env_steps_timed) = (0.0f64, 0u64);
    let (mut upd_time, mut upd_steps_timed) = (0.0f64, 0u64);
    let mut last_eval = String::new();
    let mut stopped_early = false;
    while trainer.episodes() < total {
        let updates_before = trainer.agent().updates();
        let t0 = Instant::now();
        trainer.run(1, &mut collector)?;
        let dt = t0.elapsed().as_secs_f64();
        if trainer.agent().updates() == updates_before {
            env_time += dt;
            env_steps_timed += 1;
        } else {
            upd_time += dt;
            upd_steps_timed += 1;
        }
        let finished = trainer.env_mut().take_finished();
        for (stats, fin) in std::mem::take(&mut collector.episodes)
            .iter()
            .zip(&finished)
        {
            let s = std::mem::take(&mut collector.sum);
            let n = s.n.max(1) as f64;
            let mean = |v: f64| if s.n == 0 { f64::NAN } else { v / n };
            let success = fin.outcome == Some(EpisodeOutcome::Success);
            let collision = fin.outcome == Some(EpisodeOutcome::Collision);
            writeln!(
                metrics,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.1},{}",
                fin.episode,
                stats.env_steps,
                fin.phase,
                f(f64::from(stats.episode_return)),
                stats.length,
                u8::from(success),
                u8::from(collision),
                u8::from(!success && !collision),
                f(mean(s.actor)),
                f(mean(s.q)),
                f(mean(s.v)),
                f(mean(s.alpha)),
                f(mean(s.entropy)),
                f(mean(s.mean_q)),
                trainer.agent().updates(),
                wall(),
                fin.interventions,
            )?;
            recent.push_back((success, collision));
            if recent.len() > 50 {
                recent.pop_front();
            }
            bar.inc(1);
            let k = recent.len().max(1) as f64;
            let sr = recent.iter().filter(|r| r.0).count() as f64 / k;
            let cr = recent.iter().filter(|r| r.1).count() as f64 / k;
            bar.set_message(format!(
                "{} train50 SNR {:.0}% CR {:.0}% {last_eval}",
                phases[fin.phase].name,
                100.0 * sr,
                100.0 * cr
            ));
        }
        let done = trainer.episodes();
        if !finished.is_empty()
            && config.eval_every_episodes > 0
            && (done.is_multiple_of(config.eval_every_episodes) || done == total)
        {
            let run = EvaluationConfig {
                seeds: config.eval_seeds,
                episodes_per_seed: config.eval_episodes,
                first_seed_index: config.eval_first_seed,
                parallel: true,
                audit_collisions: false,
                audit_perception: false,
            };
            let actor = trainer.agent().actor().clone();
            let result = evaluate(
                &eval_task,
                || -> Result<Box<dyn Policy + Send>, TaskError> {
                    let policy = SacPolicy::new("sac", actor.clone(), ActionSelection::Greedy);
                    Ok(if shielded_eval {
                        Box::new(Shielded::with_guard(
                            policy,
                            FootprintGuard::new(&eval_task.vfh)?.with_shield(eval_task.shield)?,
                        ))
                    } else {
                        Box::new(policy)
                    })
                },
                &run,
                &|_| {},
            )?;
            let m = &result.metrics;
            let ret = result
                .episodes
                .iter()
                .map(|e| e.episode_return)
                .sum::<f64>()
                / result.episodes.len().max(1) as f64;
            writeln!(
                evals,
                "{done},{},{},{},{},{},{},{},{},{:.1}",
                trainer.env_steps(),
                trainer.env().phase_of(done.saturating_sub(1)),
                f(m.snr.mean),
                f(m.cr.mean),
                f(m.nt.map_or(f64::NAN, |n| n.mean)),
                f(ret),
                f(m.snr.std),
                m.episodes,
                wall(),
            )?;
            evals.flush()?;
            last_eval = format!(
                "| eval SNR {:.0}% CR {:.0}%",
                100.0 * m.snr.mean,
                100.0 * m.cr.mean
            );
            bar.println(format!(
                "episode {done}: held-out SNR {:.1}% CR {:.1}% NT {} return {ret:.2} ({} episodes)",
                100.0 * m.snr.mean,
                100.0 * m.cr.mean,
                m.nt.map_or("-".to_owned(), |n| format!("{:.1}", n.mean)),
                m.episodes
            ));
            let candidate = Best {
                episode: done,
                snr: m.snr.mean,
                cr: m.cr.mean,
            };
            // Only GFOA-phase (final-task) actors are candidates for the shipped policy.
            let final_phase =
                phases[trainer.env().phase_of(done.saturating_sub(1))].name != "oracle";
            if config.keep_evaluated_actors {
                write_policy_dir(
                    &out.join("evaluated").join(done.to_string()),
                    &trainer,
                    &eval_task,
                )?;
            }
            if final_phase && candidate.beats(best.as_ref()) {
                write_policy_dir(&out.join("best"), &trainer, &eval_task)?;
                std::fs::write(&best_path, serde_json::to_string_pretty(&candidate)?)?;
                best = Some(candidate);
            }
            plot(&out);
        }
        let over_time = config.time_limit_min > 0.0
            && started.elapsed().as_secs_f64() > 60.0 * config.time_limit_min;
        if last_ckpt.elapsed().as_secs_f64() > config.checkpoint_every_s
            || trainer.episodes() >= total
            || over_time
        {
            metrics.flush()?;
            metrics.sync_all()?;
            evals.sync_all()?;
            trainer.save(&ckpt, true)?;
            save_actor(out.join("actor.safetensors"), trainer.agent().actor())?;
            last_ckpt = Instant::now();
            if over_time && trainer.episodes() < total {
                stopped_early = true;
                break;
            }
        }
    }
    bar.finish_and_clear();
    plot(&out);
    let wall = started.elapsed().as_secs_f64(); // this process
    let env_ms = 1e3 * env_time / env_steps_timed.max(1) as f64;
    let upd_ms = 1e3 * upd_time / upd_steps_timed.max(1) as f64;
    let summary = serde_json::json!({
        "episodes": trainer.episodes(),
        "env_steps": trainer.env_steps(),
        "updates": trainer.agent().updates(),
        "wall_s_this_process": wall,
        "wall_s_total": wall_offset_s + wall,
        "ms_per_step_without_update": env_ms,
        "ms_per_step_with_updates": upd_ms,
        "best": best,
        "stopped_early": stopped_early,
    });
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?,
    )?;
    common::say!(
        "{} episodes, {} env steps, {} updates in {wall:.0} s; {env_ms:.2} ms per env step \
         (no update), {upd_ms:.2} ms per step with its updates",
        trainer.episodes(),
        trainer.env_steps(),
        trainer.agent().updates()
    );
    if let Some(b) = best {
        common::say!(
            "best held-out: episode {} SNR {:.1}% CR {:.1}% -> {}",
            b.episode,
            100.0 * b.snr,
            100.0 * b.cr,
            out.join("best").display()
        );
    }
    if stopped_early {
        common::say!(
            "time limit reached: continue with --resume --out {}",
            out.display()
        );
    }
    Ok(())
}
