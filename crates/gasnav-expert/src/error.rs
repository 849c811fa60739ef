//! Errors of the experts.

/// Everything that can go wrong when building an expert or asking it for a goal.
///
/// Variants carry the offending numbers so a caller can log or fix them without re-deriving them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ExpertError {
    /// A configuration field is out of its documented range.
    #[error("invalid config `{field}` = {value}: {reason}")]
    InvalidConfig {
        /// Name of the field, e.g. `"max_step_m"`.
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the field must satisfy.
        reason: &'static str,
    },
    /// A number in the observation is NaN or infinite.
    #[error("non-finite observation field `{field}`{}", index_suffix(*.index))]
    NonFiniteObservation {
        /// Which field: `"position"`, `"heading_rad"`, `"concentration"`, `"ring.position"`,
        /// `"ring.concentration"`, `"wind_mps"` or `"true_source"`.
        field: &'static str,
        /// Index of the ring sample, when the field belongs to one.
        index: Option<usize>,
    },
    /// A concentration reading is negative (concentrations are >= 0 by definition, Sec. III).
    #[error("negative concentration {value} in `{field}`{}", index_suffix(*.index))]
    NegativeConcentration {
        /// `"concentration"` or `"ring.concentration"`.
        field: &'static str,
        /// Index of the ring sample, when the reading belongs to one.
        index: Option<usize>,
        /// The rejected reading.
        value: f64,
    },
    /// The expert needs more ring samples C_e than the observation holds.
    #[error("expert needs at least {needed} ring samples, got {got}")]
    TooFewRingSamples {
        /// Minimum number of samples this expert needs.
        needed: usize,
        /// Number of samples in the observation.
        got: usize,
    },
    /// The ring samples cannot be used: one sits on the robot, or they do not span the plane.
    #[error("degenerate ring: {reason}")]
    DegenerateRing {
        /// Why the ring is unusable.
        reason: &'static str,
    },
    /// The expert needs a wind measurement and the observation has none.
    #[error("this expert needs a wind measurement (GasObservation::wind_mps is None)")]
    MissingWind,
    /// The oracle was asked for a goal without a true source.
    #[error("the oracle needs GasObservation::true_source or a fixed source")]
    MissingTrueSource,
    /// A search area whose minimum corner is not below its maximum corner, or not finite.
    #[error(
        "invalid search area: min ({min_x}, {min_y}) must be finite and below max ({max_x}, {max_y})"
    )]
    InvalidSearchArea {
        /// Minimum corner x, m.
        min_x: f64,
        /// Minimum corner y, m.
        min_y: f64,
        /// Maximum corner x, m.
        max_x: f64,
        /// Maximum corner y, m.
        max_y: f64,
    },
}

fn index_suffix(index: Option<usize>) -> String {
    index.map_or_else(String::new, |i| format!(" (ring sample {i})"))
}

/// Result of this crate's fallible functions.
pub type Result<T> = std::result::Result<T, ExpertError>;

/// Checks `lo <= value <= hi` (and finiteness) for a config field.
pub(crate) fn check_range(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    reason: &'static str,
) -> Result<()> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(ExpertError::InvalidConfig {
            field,
            value,
            reason,
        })
    }
}

/// Checks `value > 0` (and finiteness) for a config field.
pub(crate) fn check_positive(field: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ExpertError::InvalidConfig {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}
