//! Scene presets of the paper's Tables II and III (Sec. V-C, VI).
//!
//! Each preset is one table row: S_r 4x4/10, /20, /30, 8x8/40, /80, /120; S_d 4x4/10 (dynamic);
//! S_c 4x4/30; S_m 4x4/30. [`Preset::config`] turns a row into a [`TaskConfig`] for one of the
//! two tables:
//!
//! - [`TableMode::GasSearch`] (Table III): the isotropic Gaussian field with
//!   `sigma = room side / 2` (2 m in 4 x 4 m rooms, 4 m in 8 x 8 m rooms, so the gradient is
//!   readable across the room), GFOA guidance;
//! - [`TableMode::Navigation`] (Table II): navigation only, the goal (the "source") is given
//!   and no gas is simulated.
//!
//! Preset names are `sr-4x4-10`, ..., `sd-4x4-10`, `sc-4x4-30`, `sm-4x4-30`;
//! [`preset_config`] also accepts `nav-` in front of a name for the Table II mode.

use crate::config::{GuidanceMode, PlumeModelConfig, TaskConfig};
use crate::error::{Result, TaskError};
use crate::table::RowLabel;
use gasnav_plume::GaussianSourceConfig;
use gasnav_sim::{SceneConfig, SceneKind};

/// Which table a preset is evaluated for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TableMode {
    /// Table III: active gas-source search with expert guidance.
    GasSearch,
    /// Table II: navigation to a given goal, no gas.
    Navigation,
}

/// One row of Tables II/III.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Preset {
    /// Machine name (`sr-4x4-10`).
    pub name: &'static str,
    /// Scene family.
    pub kind: SceneKind,
    /// Room side, m (rooms are square).
    pub room_size_m: u32,
    /// Number of obstacles (count).
    pub obstacle_count: usize,
}

/// Every preset, in the tables' row order.
pub const PRESETS: [Preset; 9] = [
    Preset::new("sr-4x4-10", SceneKind::Random, 4, 10),
    Preset::new("sr-4x4-20", SceneKind::Random, 4, 20),
    Preset::new("sr-4x4-30", SceneKind::Random, 4, 30),
    Preset::new("sr-8x8-40", SceneKind::Random, 8, 40),
    Preset::new("sr-8x8-80", SceneKind::Random, 8, 80),
    Preset::new("sr-8x8-120", SceneKind::Random, 8, 120),
    Preset::new("sd-4x4-10", SceneKind::Dynamic, 4, 10),
    Preset::new("sc-4x4-30", SceneKind::Complex, 4, 30),
    Preset::new("sm-4x4-30", SceneKind::Mixed, 4, 30),
];

impl Preset {
    const fn new(
        name: &'static str,
        kind: SceneKind,
        room_size_m: u32,
        obstacle_count: usize,
    ) -> Self {
        Self {
            name,
            kind,
            room_size_m,
            obstacle_count,
        }
    }

    /// The preset called `name` (without the `nav-` prefix).
    ///
    /// # Errors
    /// [`TaskError::UnknownPreset`] listing the known names.
    pub fn by_name(name: &str) -> Result<Self> {
        PRESETS
            .iter()
            .find(|p| p.name == name)
            .copied()
            .ok_or_else(|| TaskError::UnknownPreset {
                name: name.to_owned(),
                known: PRESETS
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The table row label (`S_r`, `4x4/10`; dynamic rows get `(D)`).
    #[must_use]
    pub fn label(&self) -> RowLabel {
        let style = match self.kind {
            SceneKind::Random => "S_r",
            SceneKind::Dynamic => "S_d",
            SceneKind::Complex => "S_c",
            SceneKind::Mixed => "S_m",
        };
        let dynamic = if self.kind == SceneKind::Dynamic {
            "(D)"
        } else {
            ""
        };
        RowLabel {
            style: style.to_owned(),
            size: format!(
                "{0}x{0}/{1}{dynamic}",
                self.room_size_m, self.obstacle_count
            ),
        }
    }

    /// The scene configuration of this row (other scene fields: gasnav-sim's defaults).
    #[must_use]
    pub fn scene(&self) -> SceneConfig {
        let side = f64::from(self.room_size_m);
        SceneConfig {
            kind: self.kind,
            room_size_x_m: side,
            room_size_y_m: side,
            obstacle_count: self.obstacle_count,
            ..SceneConfig::default()
        }
    }

    /// The full task configuration of this row for `mode`.
    #[must_use]
    pub fn config(&self, mode: TableMode) -> TaskConfig {
        let side = f64::from(self.room_size_m);
        let mut config = TaskConfig {
            name: self.name.to_owned(),
            scene: self.scene(),
            plume: PlumeModelConfig::Gaussian(GaussianSourceConfig {
                sigma_m: 0.5 * side,
                ..GaussianSourceConfig::default()
            }),
            ..TaskConfig::default()
        };
        if mode == TableMode::Navigation {
            config.name = format!("nav-{}", self.name);
            config.guidance.mode = GuidanceMode::NavigationOnly;
        }
        config
    }
}

/// The configuration of preset `name`; a `nav-` prefix selects the Table II (navigation-only)
/// mode, otherwise Table III (gas search with GFOA).
///
/// # Errors
/// [`TaskError::UnknownPreset`] listing the known names.
pub fn preset_config(name: &str) -> Result<TaskConfig> {
    match name.strip_prefix("nav-") {
        Some(rest) => Ok(Preset::by_name(rest)?.config(TableMode::Navigation)),
        None => Ok(Preset::by_name(name)?.config(TableMode::GasSearch)),
    }
}

/// The paper's reported values of one Table II/III cell: SNR and CR in percent, NT in steps,
/// each `(mean, std)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperCell {
    /// Successful navigation rate, % (mean, std).
    pub snr_percent: (f64, f64),
    /// Collision rate, % (mean, std).
    pub cr_percent: (f64, f64),
    /// Navigation time, steps (mean, std).
    pub nt_steps: (f64, f64),
}

const fn cell(snr: (f64, f64), cr: (f64, f64), nt: (f64, f64)) -> PaperCell {
    PaperCell {
        snr_percent: snr,
        cr_percent: cr,
        nt_steps: nt,
    }
}

/// The paper's Table III "Method of Tradition" column, in [`PRESETS`] order.
pub const PAPER_TRADITION: [PaperCell; 9] = [
    cell((98.4, 1.2), (1.6, 1.2), (61.4, 4.8)),
    cell((90.6, 2.8), (10.4, 2.8), (66.9, 3.7)),
    cell((83.2, 4.2), (16.8, 4.2), (69.2, 3.8)),
    cell((96.6, 2.4), (3.4, 2.4), (94.3, 3.8)),
    cell((84.7, 4.3), (15.3, 4.3), (103.2, 4.6)),
    cell((76.8, 6.6), (23.2, 6.6), (123.2, 11.3)),
    cell((73.4, 6.8), (24.8, 1.3), (63.4, 4.8)),
    cell((85.4, 3.4), (14.6, 3.4), (65.3, 4.5)),
    cell((83.9, 2.9), (16.1, 2.9), (63.7, 5.8)),
];

/// The paper's Table III "Ours" column, in [`PRESETS`] order.
pub const PAPER_OURS: [PaperCell; 9] = [
    cell((100.0, 0.0), (0.0, 0.0), (53.4, 2.4)),
    cell((96.8, 0.5), (3.2, 0.5), (60.3, 2.1)),
    cell((93.8, 0.9), (6.2, 0.9), (62.1, 2.8)),
    cell((99.4, 0.6), (0.6, 0.6), (102.1, 5.4)),
    cell((92.8, 1.6), (7.2, 1.6), (109.6, 6.2)),
    cell((89.2, 2.0), (10.8, 2.0), (115.3, 6.9)),
    cell((95.2, 2.2), (4.2, 2.4), (52.3, 4.8)),
    cell((90.4, 1.2), (9.6, 1.2), (57.2, 2.2)),
    cell((87.4, 1.8), (12.6, 1.8), (54.0, 3.0)),
];

/// The paper's Table II (navigation only, "Ours"), in [`PRESETS`] order.
pub const PAPER_NAVIGATION: [PaperCell; 9] = [
    cell((100.0, 0.0), (0.0, 0.0), (43.1, 2.0)),
    cell((97.9, 0.7), (2.1, 0.7), (47.3, 2.2)),
    cell((96.5, 0.9), (3.5, 0.9), (48.7, 1.2)),
    cell((99.4, 0.2), (0.6, 0.2), (94.3, 3.8)),
    cell((95.4, 0.8), (4.6, 0.8), (103.2, 4.6)),
    cell((92.2, 1.2), (7.8, 1.2), (110.8, 5.3)),
    cell((96.4, 2.0), (3.6, 2.0), (41.3, 5.8)),
    cell((95.5, 2.5), (4.5, 2.5), (54.3, 4.1)),
    cell((94.6, 2.4), (5.4, 2.4), (49.7, 7.6)),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_validates_and_is_named() {
        for p in PRESETS {
            for mode in [TableMode::GasSearch, TableMode::Navigation] {
                let c = p.config(mode);
                c.validate().unwrap();
                assert_eq!(c.scene.obstacle_count, p.obstacle_count);
            }
            assert_eq!(preset_config(p.name).unwrap().name, p.name);
            let nav = preset_config(&format!("nav-{}", p.name)).unwrap();
            assert_eq!(nav.guidance.mode, GuidanceMode::NavigationOnly);
        }
    }

    #[test]
    fn labels_match_the_paper() {
        let l = Preset::by_name("sd-4x4-10").unwrap().label();
        assert_eq!((l.style.as_str(), l.size.as_str()), ("S_d", "4x4/10(D)"));
        let l = Preset::by_name("sr-8x8-120").unwrap().label();
        assert_eq!((l.style.as_str(), l.size.as_str()), ("S_r", "8x8/120"));
        let c = preset_config("sr-8x8-40").unwrap();
        assert!((c.scene.room_size_x_m - 8.0).abs() < 1e-12);
    }

    #[test]
    fn unknown_preset_lists_known_names() {
        let err = preset_config("sr-5x5-1").unwrap_err().to_string();
        assert!(err.contains("sm-4x4-30"), "{err}");
    }
}
