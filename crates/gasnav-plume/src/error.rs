//! Errors of this crate and the small validation helpers every config uses.

/// Everything that can go wrong when building, advancing or loading a field or a sensor.
///
/// Variants carry the offending numbers so a message alone tells what to fix.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlumeError {
    /// A parameter that must be finite and strictly positive was not.
    #[error("{name} must be finite and > 0, got {value}")]
    NotPositive {
        /// Name of the parameter (config field name, with unit).
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter that must be finite and non-negative (a spread, a noise level) was not.
    #[error("{name} must be finite and >= 0, got {value}")]
    Negative {
        /// Name of the parameter (config field name, with unit).
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A parameter or coordinate that must be finite was NaN or infinite.
    #[error("{name} must be finite, got {value}")]
    NotFinite {
        /// Name of the parameter or coordinate.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A wind vector was zero, too small to define a downwind direction, or not finite.
    #[error("wind must be finite with speed > 0, got ({x_mps}, {y_mps}) m/s")]
    InvalidWind {
        /// Wind x component (m/s, map frame).
        x_mps: f64,
        /// Wind y component (m/s, map frame).
        y_mps: f64,
    },
    /// The source lies in a cell marked as an obstacle.
    #[error("source at ({x_m}, {y_m}) m lies inside an obstacle cell")]
    SourceInObstacle {
        /// Source x (m, map frame).
        x_m: f64,
        /// Source y (m, map frame).
        y_m: f64,
    },
    /// The source lies outside the domain of a bounded model.
    #[error("source at ({x_m}, {y_m}) m lies outside the domain")]
    SourceOutsideDomain {
        /// Source x (m, map frame).
        x_m: f64,
        /// Source y (m, map frame).
        y_m: f64,
    },
    /// A grid (obstacle mask, concentration values, wind values) has the wrong number of entries.
    #[error("{what}: expected {expected} entries, got {actual}")]
    GridSize {
        /// Which array was wrong.
        what: &'static str,
        /// Entries implied by the grid shape.
        expected: usize,
        /// Entries found.
        actual: usize,
    },
    /// A grid value was NaN or infinite.
    #[error("{what}[{index}] is not finite ({value})")]
    GridValueNotFinite {
        /// Which array held the value.
        what: &'static str,
        /// Flat index of the value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A concentration value was negative.
    #[error("{what}[{index}] is negative ({value}); concentrations must be >= 0")]
    NegativeConcentration {
        /// Which array held the value.
        what: &'static str,
        /// Flat index of the value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A structurally invalid configuration (wrong shape, inconsistent bounds, ...).
    #[error("invalid configuration: {0}")]
    InvalidConfig(String),
    /// The linear system of the grid solver could not be built or factorised.
    #[error("grid solver failed: {0}")]
    Solver(String),
    /// A field file was not valid JSON or did not match the documented schema.
    #[error("cannot parse field file: {0}")]
    Json(#[from] serde_json::Error),
    /// A field file could not be read.
    #[error("cannot read field file: {0}")]
    Io(#[from] std::io::Error),
}

/// Result type of this crate.
pub type Result<T> = std::result::Result<T, PlumeError>;

/// Checks `value` is finite and > 0.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(PlumeError::NotPositive { name, value })
    }
}

/// Checks `value` is finite and >= 0.
pub(crate) fn check_non_negative(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(PlumeError::Negative { name, value })
    }
}

/// Checks `value` is finite.
pub(crate) fn check_finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PlumeError::NotFinite { name, value })
    }
}

/// Checks every coordinate of a point is finite.
pub(crate) fn check_point(name: &'static str, p: &nalgebra::Point3<f64>) -> Result<()> {
    for &v in p.coords.iter() {
        check_finite(name, v)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helpers_reject_bad_values() {
        assert!(check_positive("a", 0.0).is_err());
        assert!(check_positive("a", f64::NAN).is_err());
        assert!(check_positive("a", 1e-9).is_ok());
        assert!(check_non_negative("a", -1e-12).is_err());
        assert!(check_non_negative("a", 0.0).is_ok());
        assert!(check_finite("a", f64::INFINITY).is_err());
        let msg = check_positive("sigma_m", -2.0).unwrap_err().to_string();
        assert!(msg.contains("sigma_m") && msg.contains("-2"), "{msg}");
    }
}
