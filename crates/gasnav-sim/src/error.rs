//! Errors of the simulator crate.

/// Result alias for fallible gasnav-sim operations.
pub type Result<T> = std::result::Result<T, SimError>;

/// Everything that can go wrong when building or running a simulated world.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The URDF text is not well-formed XML or not a valid URDF document.
    #[error("malformed URDF: {0}")]
    MalformedUrdf(String),
    /// A required wheel joint (`wheel_left_joint` or `wheel_right_joint`) is absent.
    #[error(
        "URDF has no {side} wheel joint (expected a joint named `[namespace]wheel_{side}_joint`)"
    )]
    MissingWheel {
        /// `"left"` or `"right"`.
        side: &'static str,
    },
    /// A wheel link has no cylinder collision geometry to read the radius from.
    #[error("wheel link `{link}` has no cylinder collision geometry")]
    MissingWheelGeometry {
        /// Name of the wheel link (namespace prefix stripped).
        link: String,
    },
    /// No LiDAR link (`velodyne` or `base_scan`) was found.
    #[error("URDF has no scan link (expected a link named `velodyne` or `base_scan`)")]
    MissingScanLink,
    /// The link tree is broken (a cycle, or a link not connected to the root).
    #[error("URDF link tree is invalid: {0}")]
    InvalidLinkTree(String),
    /// The base link has no box/cylinder collision geometry to take the footprint from.
    #[error("URDF link `{link}` has no usable collision geometry for the footprint")]
    MissingFootprint {
        /// Name of the base link.
        link: String,
    },
    /// A configuration field is out of its valid range.
    #[error("invalid config `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Name of the offending field.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// An obstacle description is invalid (non-finite or non-positive size, bad waypoints).
    #[error("invalid obstacle: {0}")]
    InvalidObstacle(String),
    /// A pose or point is non-finite.
    #[error("non-finite {what}")]
    NonFinite {
        /// What was non-finite.
        what: &'static str,
    },
    /// Scene generation could not satisfy the request within its attempt budget.
    #[error("cannot generate scene: {reason} (after {attempts} attempts)")]
    SceneGeneration {
        /// Why the request failed.
        reason: String,
        /// Attempts made before giving up.
        attempts: usize,
    },
    /// The fast caster needs a LiDAR mount whose only rotation is a yaw.
    #[error(
        "fast caster needs an upright LiDAR mount (roll = pitch = 0), got roll {roll_rad} rad, pitch {pitch_rad} rad"
    )]
    TiltedLidarMount {
        /// Roll of the mount (rad).
        roll_rad: f64,
        /// Pitch of the mount (rad).
        pitch_rad: f64,
    },
    /// A triangle mesh given to the parry caster is invalid.
    #[error("invalid triangle mesh: {0}")]
    InvalidMesh(String),
}
