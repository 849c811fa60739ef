//! Choosing a model from a config file: [`PlumeModelConfig`] names one of the models with
//! its parameters (TOML/JSON, tagged by `model`) and builds it for a scene.
//!
//! ```toml
//! model = "grid"
//! cell_size_m = 0.05
//! diffusivity_m2ps = 0.05
//! wind_mps = [0.2, 0.0]
//! ```

use std::path::PathBuf;

use nalgebra::{Point2, Point3};
use serde::{Deserialize, Serialize};

use crate::error::{Result, check_positive};
use crate::field::{Bounds2, ConcentrationField};
use crate::filament::{FilamentConfig, FilamentModel};
use crate::gaussian::{GaussianSourceConfig, IsotropicGaussian};
use crate::grid::{Grid2, ObstacleMask};
use crate::grid_solver::{GridPlumeConfig, GridSolver};
use crate::imported::ImportedField;
use crate::wind_plume::{GaussianPlume, WindPlumeConfig};

/// A boxed field that can cross threads (vectorised environments).
pub type BoxedField = Box<dyn ConcentrationField + Send + Sync>;

/// Parameters of the grid model as a config entry: the solver config plus the cell size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridModelConfig {
    /// Cell side (m). Default 0.05 m (80 x 80 cells for a 4 x 4 m room).
    pub cell_size_m: f64,
    /// Solver parameters (flattened into the same table).
    #[serde(flatten)]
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

/// Which concentration model a scene uses, with its parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum PlumeModelConfig {
    /// [`IsotropicGaussian`]: the paper's Table III field (the default).
    Gaussian(GaussianSourceConfig),
    /// [`GaussianPlume`]: steady plume in a uniform wind.
    WindPlume(WindPlumeConfig),
    /// [`FilamentModel`]: time-varying filaments; warmed up for `warm_up_s` before use.
    Filament {
        /// Filament parameters.
        #[serde(flatten)]
        config: FilamentConfig,
        /// Simulated time before the episode starts (s), so the plume is developed. Default 0.
        #[serde(default)]
        warm_up_s: f64,
    },
    /// [`GridPlume`](crate::GridPlume): obstacle-aware steady advection–diffusion.
    Grid(GridModelConfig),
    /// [`ImportedField`] loaded from a JSON or CSV file; the scene's source is ignored.
    Imported {
        /// Path of the field file.
        path: PathBuf,
    },
}

impl Default for PlumeModelConfig {
    fn default() -> Self {
        Self::Gaussian(GaussianSourceConfig::default())
    }
}

impl PlumeModelConfig {
    /// Checks the parameters of the chosen model.
    ///
    /// # Errors
    /// The chosen model's own validation errors.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Gaussian(c) => c.validate(),
            Self::WindPlume(c) => c.validate(),
            Self::Filament { config, warm_up_s } => {
                config.validate()?;
                crate::error::check_non_negative("warm_up_s", *warm_up_s)
            }
            Self::Grid(c) => {
                check_positive("cell_size_m", c.cell_size_m)?;
                c.solver.validate()
            }
            Self::Imported { .. } => Ok(()),
        }
    }

    /// Builds the field for one scene: source `source_m` (map frame, m), domain `bounds`
    /// (filaments and grid), obstacle test `is_obstacle` on xy points (grid only), `seed`
    /// (filaments only).
    ///
    /// # Errors
    /// Validation errors, and the chosen model's construction errors (e.g.
    /// [`PlumeError::SourceInObstacle`](crate::PlumeError::SourceInObstacle) for the grid,
    /// [`PlumeError::Io`](crate::PlumeError::Io) for a missing file).
    pub fn build(
        &self,
        source_m: Point3<f64>,
        bounds: &Bounds2,
        is_obstacle: impl FnMut(Point2<f64>) -> bool,
        seed: u64,
    ) -> Result<BoxedField> {
        self.validate()?;
        Ok(match self {
            Self::Gaussian(c) => Box::new(IsotropicGaussian::new(*c, source_m)?),
            Self::WindPlume(c) => Box::new(GaussianPlume::new(*c, source_m)?),
            Self::Filament { config, warm_up_s } => {
                let mut m = FilamentModel::new(*config, source_m, *bounds, seed)?;
                if *warm_up_s > 0.0 {
                    m.advance(*warm_up_s)?;
                }
                Box::new(m)
            }
            Self::Grid(c) => {
                let grid = Grid2::covering(bounds, c.cell_size_m)?;
                let mask = ObstacleMask::from_fn(grid, is_obstacle);
                Box::new(GridSolver::new(grid)?.solve(&c.solver, &mask, source_m)?)
            }
            Self::Imported { path } => Box::new(ImportedField::from_path(path)?),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PlumeError;

    fn bounds() -> Bounds2 {
        Bounds2::new(Point2::new(0.0, 0.0), Point2::new(4.0, 4.0)).unwrap()
    }

    #[test]
    fn every_model_builds_from_toml() {
        let src = Point3::new(1.0, 2.0, 0.2);
        for text in [
            "model = \"gaussian\"\nsigma_m = 1.0",
            "model = \"wind_plume\"\nwind_mps = [1.0, 0.0]",
            "model = \"filament\"\nrelease_rate_hz = 5.0\nwarm_up_s = 10.0",
            "model = \"grid\"\ncell_size_m = 0.1\nwind_mps = [0.2, 0.0]",
        ] {
            let cfg: PlumeModelConfig = toml::from_str(text).unwrap();
            let field = cfg.build(src, &bounds(), |p| p.x > 3.5, 1).unwrap();
            assert_eq!(field.source_position(), src, "{text}");
            assert!(
                field.concentration(&Point3::new(1.3, 2.0, 0.2)) > 0.0,
                "{text}"
            );
        }
        assert_eq!(
            PlumeModelConfig::default(),
            toml::from_str("model = \"gaussian\"").unwrap()
        );
    }

    #[test]
    fn build_reports_model_errors() {
        let grid = PlumeModelConfig::Grid(GridModelConfig::default());
        assert!(matches!(
            grid.build(Point3::new(3.9, 1.0, 0.0), &bounds(), |p| p.x > 3.5, 0),
            Err(PlumeError::SourceInObstacle { .. })
        ));
        let missing = PlumeModelConfig::Imported {
            path: PathBuf::from("/nonexistent/field.json"),
        };
        assert!(matches!(
            missing.build(Point3::origin(), &bounds(), |_| false, 0),
            Err(PlumeError::Io(_))
        ));
        assert!(toml::from_str::<PlumeModelConfig>("model = \"grid\"\ncell_size = 0.1").is_err());
        assert!(toml::from_str::<PlumeModelConfig>("model = \"smoke\"").is_err());
        let bad: PlumeModelConfig = toml::from_str("model = \"gaussian\"\nsigma_m = -1.0").unwrap();
        assert!(bad.validate().is_err());
    }
}
