#![doc = include_str!("../README.md")]

pub mod collision_audit;
mod config;
mod curriculum;
mod env;
mod episode_csv;
mod error;
mod evaluate;
mod info;
mod low_memory;
mod metrics;
mod mover_objects;
mod paired;
mod path_guide;
pub mod perception_audit;
mod policy;
mod preset;
mod sac_policy;
mod scan_memory;
pub mod seeds;
mod shield;
mod table;
#[cfg(test)]
mod test_support;
mod tradition;
mod vec_env;
mod vfh;

pub use collision_audit::{
    AUDIT_CLEAR_AFTER_STEPS, AUDIT_LOOKBACK_STEPS, CLOSING_M_S, COLLISION_CSV_HEADER,
    CollisionRecord, EpisodeAuditor, RETURN_ON_OBSTACLE_M, closing_speeds, collision_audit_table,
    collision_lead, collisions_to_csv, returns_on, write_collisions_csv,
};
pub use config::{
    DEFAULT_GFOA_MIN_STEP_M, EpisodeConfig, GridModelConfig, GuidanceMode, ImageConfig,
    PATH_CELL_M, PATH_LOOKAHEAD_M, PlumeModelConfig, RewardDistance, RewardGoal,
    START_ESCAPE_STEPS, SensorNoiseConfig, TaskConfig, TaskGuidanceConfig,
};
pub use curriculum::{CurriculumEnv, CurriculumPhase, FinishedEpisode, PhaseMix, TrainingShield};
pub use env::{GasSearchEnv, SeedRole};
pub use episode_csv::{
    EPISODE_CSV_HEADER, EPISODE_CSV_HEADER_WITHOUT_CONTACT, episodes_from_csv, episodes_to_csv,
    write_episodes_csv,
};
pub use error::{Result, TaskError};
pub use evaluate::{Evaluation, EvaluationConfig, evaluate, run_episode, run_episode_observed};
pub use info::{RingReading, StepInfo};
pub use metrics::{EpisodeOutcome, EpisodeSummary, MeanStd, Metrics, SeedMetrics};
pub use mover_objects::OUTLINE_LINK_M;
pub use paired::{PairedEstimate, PairedRow, PairedTotal, paired_differences, paired_total};
pub use path_guide::{PATH_WAYPOINT_HOLD_M, PATH_WAYPOINT_REACHED_M, SHIPPED_PATH_INFLATION_M};
pub use perception_audit::{
    AUDIT_NEAR_M, AUDIT_ON_BODY_M, AUDIT_SPEED_BANDS_M_S, PerceptionAudit, perception_audit_table,
};
pub use policy::{GreedyPolicy, Policy, PolicyInput, RandomPolicy};
pub use preset::{
    PAPER_NAVIGATION, PAPER_OURS, PAPER_TRADITION, PRESETS, PaperCell, Preset, TableMode,
    preset_config,
};
pub use sac_policy::{EnsembleVote, SacPolicy};
pub use scan_memory::{
    MAX_EVADE_PLAN_STEPS, MOVER_CLUSTER_M, MOVER_CLUSTER_POINTS, MOVER_CLUSTER_SPEED_M_S,
    MOVER_MIN_SPEED_M_S, MOVER_TRACK_GATE_M, Mover, OCCLUSION_MARGIN_M, PREDICTION_SPACING_M,
    SHIELD_EVADE_HORIZON_S, SHIELD_EVADE_PLAN_STEPS, SHIELD_LOOKAHEAD_S, SHIELD_MOVER_EXTENT_M,
    ShieldConfig,
};
pub use seeds::{evaluation_seed, is_evaluation_seed, training_seed};
pub use shield::{
    ESCAPE_PLAN_DISTANCE_M, ESCAPE_PLAN_MAX_POSES, EVADE_PLAN_CLEARANCE_M, FootprintGuard,
    STEP_FALLBACK_MARGIN_M, Shielded,
};
pub use table::{RowLabel, table_ii, table_iii};
pub use tradition::TraditionPolicy;
pub use vec_env::VecEnv;
pub use vfh::{Vfh, VfhConfig, VfhDecision};
