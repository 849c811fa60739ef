//! [`ExpertConfig`]: pick an expert and its tunables from TOML and build it behind `dyn Expert`.

use serde::{Deserialize, Serialize};

use crate::braitenberg::{Braitenberg, BraitenbergConfig};
use crate::error::Result;
use crate::expert::Expert;
use crate::gfoa::Gfoa;
use crate::gfoa_config::GfoaConfig;
use crate::gradient::{GradientAscent, GradientConfig};
use crate::oracle::{Oracle, OracleAheadConfig};
use crate::run_and_tumble::{RunAndTumble, RunAndTumbleConfig};
use crate::surge_cast::{SurgeCast, SurgeCastConfig};

/// Which expert to use, with its configuration; internally tagged by `kind` in TOML:
///
/// ```toml
/// kind = "gfoa"
/// max_step_m = 0.8
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ExpertConfig {
    /// [`Gfoa`] (Eq. 1–2 with reverse and Cauchy learning as configured).
    Gfoa(GfoaConfig),
    /// [`Oracle`]: the true source from each observation.
    Oracle,
    /// [`Oracle::ahead`]: a goal at most `step_m` toward the true source, every step.
    OracleAhead(OracleAheadConfig),
    /// [`RunAndTumble`] (E. coli).
    RunAndTumble(RunAndTumbleConfig),
    /// [`Braitenberg`] vehicle 2b.
    Braitenberg(BraitenbergConfig),
    /// [`SurgeCast`] (moth-inspired, needs wind).
    SurgeCast(SurgeCastConfig),
    /// [`GradientAscent`] on the ring's least-squares gradient.
    Gradient(GradientConfig),
}

impl Default for ExpertConfig {
    /// GFOA with both learning additions, the paper's expert.
    fn default() -> Self {
        Self::Gfoa(GfoaConfig::default())
    }
}

impl ExpertConfig {
    /// Validates the inner configuration.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Gfoa(c) => c.validate(),
            Self::Oracle => Ok(()),
            Self::OracleAhead(c) => c.validate(),
            Self::RunAndTumble(c) => c.validate(),
            Self::Braitenberg(c) => c.validate(),
            Self::SurgeCast(c) => c.validate(),
            Self::Gradient(c) => c.validate(),
        }
    }

    /// Builds the expert, seeded with `seed`.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) naming the first bad field.
    pub fn build(&self, seed: u64) -> Result<Box<dyn Expert + Send>> {
        Ok(match *self {
            Self::Gfoa(c) => Box::new(Gfoa::new(c, seed)?),
            Self::Oracle => Box::new(Oracle::new()),
            Self::OracleAhead(c) => Box::new(Oracle::ahead(c)?),
            Self::RunAndTumble(c) => Box::new(RunAndTumble::new(c, seed)?),
            Self::Braitenberg(c) => Box::new(Braitenberg::new(c)?),
            Self::SurgeCast(c) => Box::new(SurgeCast::new(c, seed)?),
            Self::Gradient(c) => Box::new(GradientAscent::new(c, seed)?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_every_kind_with_its_name() {
        let kinds = [
            (ExpertConfig::default(), "gfoa"),
            (ExpertConfig::Gfoa(GfoaConfig::plain()), "gfoa-plain"),
            (ExpertConfig::Oracle, "oracle"),
            (
                ExpertConfig::OracleAhead(OracleAheadConfig::default()),
                "oracle-ahead",
            ),
            (
                ExpertConfig::RunAndTumble(RunAndTumbleConfig::default()),
                "run-and-tumble",
            ),
            (
                ExpertConfig::Braitenberg(BraitenbergConfig::default()),
                "braitenberg",
            ),
            (
                ExpertConfig::SurgeCast(SurgeCastConfig::default()),
                "surge-cast",
            ),
            (
                ExpertConfig::Gradient(GradientConfig::default()),
                "gradient",
            ),
        ];
        for (cfg, name) in kinds {
            assert!(cfg.validate().is_ok());
            assert_eq!(cfg.build(1).unwrap().name(), name);
        }
        let bad = ExpertConfig::Gradient(GradientConfig {
            step_m: -1.0,
            ..GradientConfig::default()
        });
        assert!(bad.build(0).is_err());
    }

    #[test]
    fn a_pooled_gradient_reads_from_toml_and_an_unknown_field_is_an_error() {
        let cfg: ExpertConfig =
            toml::from_str("kind = \"gradient\"\nwindow_proposals = 8\nmax_steps_per_goal = 1\n")
                .unwrap();
        assert_eq!(
            cfg,
            ExpertConfig::Gradient(GradientConfig {
                window_proposals: 8,
                max_steps_per_goal: 1,
                ..GradientConfig::default()
            })
        );
        assert!(
            ExpertConfig::Gradient(GradientConfig::pooled())
                .validate()
                .is_ok()
        );
        assert_eq!(cfg.build(0).unwrap().name(), "gradient-pooled");
        assert!(toml::from_str::<ExpertConfig>("kind = \"gradient\"\nwindow = 8\n").is_err());
    }
}
