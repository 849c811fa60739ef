//! The JSON schemas written into every recording, embedded at compile time.
//!
//! The `foxglove.*` schemas are copies of the official Foxglove SDK schemas
//! (`schemas/foxglove/`, MIT licence, copyright Foxglove Technologies Inc; the licence text is
//! [`FOXGLOVE_SCHEMA_LICENSE`]). The `gasnav.*` schemas are this crate's own plottable messages.

/// Licence of the embedded Foxglove schemas (MIT).
pub const FOXGLOVE_SCHEMA_LICENSE: &str = include_str!("../schemas/foxglove/LICENSE.MIT");

/// A named JSON schema as stored in an MCAP `Schema` record (encoding `jsonschema`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SchemaDef {
    /// Schema name, e.g. `"foxglove.PointCloud"`.
    pub name: &'static str,
    /// The JSON-schema text.
    pub json: &'static str,
}

/// `foxglove.FrameTransform`.
pub const FRAME_TRANSFORM: SchemaDef = SchemaDef {
    name: "foxglove.FrameTransform",
    json: include_str!("../schemas/foxglove/FrameTransform.json"),
};
/// `foxglove.PointCloud`.
pub const POINT_CLOUD: SchemaDef = SchemaDef {
    name: "foxglove.PointCloud",
    json: include_str!("../schemas/foxglove/PointCloud.json"),
};
/// `foxglove.SceneUpdate`.
pub const SCENE_UPDATE: SchemaDef = SchemaDef {
    name: "foxglove.SceneUpdate",
    json: include_str!("../schemas/foxglove/SceneUpdate.json"),
};
/// `foxglove.Grid`.
pub const GRID: SchemaDef = SchemaDef {
    name: "foxglove.Grid",
    json: include_str!("../schemas/foxglove/Grid.json"),
};
/// `foxglove.Log`.
pub const LOG: SchemaDef = SchemaDef {
    name: "foxglove.Log",
    json: include_str!("../schemas/foxglove/Log.json"),
};
/// `foxglove.LaserScan` (shipped for users who publish 2D scans; gasnav itself writes clouds).
pub const LASER_SCAN: SchemaDef = SchemaDef {
    name: "foxglove.LaserScan",
    json: include_str!("../schemas/foxglove/LaserScan.json"),
};
/// `gasnav.EpisodeMeta`.
pub const EPISODE_META: SchemaDef = SchemaDef {
    name: "gasnav.EpisodeMeta",
    json: include_str!("../schemas/gasnav/EpisodeMeta.json"),
};
/// `gasnav.GasReadings`.
pub const GAS_READINGS: SchemaDef = SchemaDef {
    name: "gasnav.GasReadings",
    json: include_str!("../schemas/gasnav/GasReadings.json"),
};
/// `gasnav.RewardTerms`.
pub const REWARD_TERMS: SchemaDef = SchemaDef {
    name: "gasnav.RewardTerms",
    json: include_str!("../schemas/gasnav/RewardTerms.json"),
};

/// Every embedded schema.
pub const ALL_SCHEMAS: [SchemaDef; 9] = [
    FRAME_TRANSFORM,
    POINT_CLOUD,
    SCENE_UPDATE,
    GRID,
    LOG,
    LASER_SCAN,
    EPISODE_META,
    GAS_READINGS,
    REWARD_TERMS,
];

/// The embedded schema called `name`, if any.
#[must_use]
pub fn schema_by_name(name: &str) -> Option<SchemaDef> {
    ALL_SCHEMAS.into_iter().find(|s| s.name == name)
}

/// Recording topics and the schema of each.
pub mod topics {
    use super::{
        EPISODE_META, FRAME_TRANSFORM, GAS_READINGS, GRID, LOG, POINT_CLOUD, REWARD_TERMS,
        SCENE_UPDATE, SchemaDef,
    };

    /// Episode metadata (`gasnav.EpisodeMeta`), once per episode.
    pub const EPISODE: &str = "/gasnav/episode";
    /// Transform tree `map -> base_link -> velodyne` (`foxglove.FrameTransform`), per step.
    pub const TF: &str = "/tf";
    /// LiDAR cloud in `velodyne` (`foxglove.PointCloud`), per step.
    pub const CLOUD: &str = "/velodyne_points";
    /// Obstacles, source, local goal, robot and trajectory (`foxglove.SceneUpdate`), per step.
    pub const SCENE: &str = "/scene";
    /// Concentration map (`foxglove.Grid`), when the step carries one.
    pub const CONCENTRATION: &str = "/concentration";
    /// Gas readings and planar pose (`gasnav.GasReadings`), per step.
    pub const GAS: &str = "/gas";
    /// Reward terms (`gasnav.RewardTerms`), per step.
    pub const REWARD: &str = "/reward";
    /// Episode events (`foxglove.Log`).
    pub const EVENTS: &str = "/events";

    /// Every topic with its schema, in the order the writer registers them.
    pub const ALL: [(&str, SchemaDef); 8] = [
        (EPISODE, EPISODE_META),
        (TF, FRAME_TRANSFORM),
        (CLOUD, POINT_CLOUD),
        (SCENE, SCENE_UPDATE),
        (CONCENTRATION, GRID),
        (GAS, GAS_READINGS),
        (REWARD, REWARD_TERMS),
        (EVENTS, LOG),
    ];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_schema_is_json_with_its_title() {
        for s in ALL_SCHEMAS {
            let v: serde_json::Value = serde_json::from_str(s.json).unwrap();
            assert_eq!(v["title"], s.name, "{}", s.name);
        }
        assert!(FOXGLOVE_SCHEMA_LICENSE.contains("MIT License"));
        assert_eq!(schema_by_name("foxglove.Grid"), Some(GRID));
        assert_eq!(schema_by_name("nope"), None);
    }
}
