//! Episode outcomes and the paper's metrics SNR, CR and NT.
//!
//! Definitions (DESIGN.md, Sec. VI): over the episodes of one independent seed,
//! **SNR** = successes / episodes, **CR** = collisions / episodes and **NT** = mean number of
//! steps of the successful episodes. Each is then reported as mean ± std over the seeds
//! (sample standard deviation, `n - 1` in the denominator; 0 for a single seed). A seed without
//! any success has no NT and does not enter NT's mean; when no seed has a success NT is `None`.

use gasnav_sim::Contact;
use serde::{Deserialize, Serialize};

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EpisodeOutcome {
    /// The robot centre came within the success radius of the source.
    Success,
    /// The robot footprint touched an obstacle or a wall.
    Collision,
    /// The step limit was reached first.
    Timeout,
}

impl EpisodeOutcome {
    /// Lower-case name used in CSV files.
    #[must_use]
    pub const fn as_str(self) -> &'static str {
        match self {
            Self::Success => "success",
            Self::Collision => "collision",
            Self::Timeout => "timeout",
        }
    }
}

impl std::fmt::Display for EpisodeOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One finished episode, as written to the per-episode CSV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Preset name (e.g. `sr-4x4-10`).
    pub preset: String,
    /// Method (policy) name (e.g. `tradition`).
    pub method: String,
    /// Index of the independent evaluation seed this episode belongs to.
    pub seed_index: u32,
    /// Episode index within its seed.
    pub episode: u32,
    /// The `u64` seed passed to `reset`.
    pub episode_seed: u64,
    /// How the episode ended.
    pub outcome: EpisodeOutcome,
    /// Control steps taken (each of the control period, 0.5 s by default).
    pub steps: u32,
    /// Undiscounted sum of the rewards.
    pub episode_return: f64,
    /// Length of the robot centre's path, m.
    pub path_length_m: f64,
    /// Distance from the robot centre to the source at the start, m.
    pub initial_distance_m: f64,
    /// Distance from the robot centre to the source at the end, m.
    pub final_distance_m: f64,
    /// Smallest clearance (footprint to nearest obstacle or wall) seen during the episode, m.
    pub min_clearance_m: f64,
    /// Number of local goals the expert proposed (including the one at reset).
    pub goals_proposed: u32,
    /// What a collision touched, and who moved; `None` for other outcomes and in files written
    /// before the column existed.
    #[serde(default)]
    pub contact: Option<Contact>,
}

/// A mean and a standard deviation over independent seeds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanStd {
    /// Mean over seeds.
    pub mean: f64,
    /// Sample standard deviation over seeds (`n - 1`); 0 for one seed.
    pub std: f64,
    /// Number of seeds that contributed.
    pub count: usize,
}

impl MeanStd {
    /// Mean and sample standard deviation of `values`; `None` when `values` is empty.
    #[must_use]
    pub fn from_values(values: &[f64]) -> Option<Self> {
        if values.is_empty() {
            return None;
        }
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = if values.len() > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Some(Self {
            mean,
            std,
            count: values.len(),
        })
    }
}

/// Per-seed rates of one method on one preset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SeedMetrics {
    /// The seed index.
    pub seed_index: u32,
    /// Episodes run with this seed.
    pub episodes: usize,
    /// Successful navigation rate, fraction in [0, 1].
    pub snr: f64,
    /// Collision rate, fraction in [0, 1].
    pub cr: f64,
    /// Mean steps of the successful episodes; `None` without successes.
    pub nt: Option<f64>,
}

/// SNR, CR and NT of one method on one preset, as mean ± std over seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Successful navigation rate (fraction in [0, 1]).
    pub snr: MeanStd,
    /// Collision rate (fraction in [0, 1]).
    pub cr: MeanStd,
    /// Navigation time in steps; `None` when no episode succeeded.
    pub nt: Option<MeanStd>,
    /// The per-seed values the means were taken over.
    pub per_seed: Vec<SeedMetrics>,
    /// Total episodes.
    pub episodes: usize,
}

impl Metrics {
    /// Groups `episodes` by `seed_index` and computes the metrics.
    ///
    /// Returns `None` for an empty slice. Episodes of several presets or methods are not
    /// separated: pass one (preset, method) cell at a time.
    #[must_use]
    pub fn from_episodes(episodes: &[EpisodeSummary]) -> Option<Self> {
        let mut seeds: Vec<u32> = episodes.iter().map(|e| e.seed_index).collect();
        seeds.sort_unstable();
        seeds.dedup();
        let per_seed: Vec<SeedMetrics> = seeds
            .iter()
            .map(|&seed_index| {
                let of_seed = episodes.iter().filter(|e| e.seed_index == seed_index);
                let (mut n, mut ok, mut hit, mut steps) = (0usize, 0usize, 0usize, 0u64);
                for e in of_seed {
                    n += 1;
                    match e.outcome {
                        EpisodeOutcome::Success => {
                            ok += 1;
                            steps += u64::from(e.steps);
                        }
                        EpisodeOutcome::Collision => hit += 1,
                        EpisodeOutcome::Timeout => {}
                    }
                }
                SeedMetrics {
                    seed_index,
                    episodes: n,
                    snr: ok as f64 / n as f64,
                    cr: hit as f64 / n as f64,
                    nt: (ok > 0).then(|| steps as f64 / ok as f64),
                }
            })
            .collect();
        let snr: Vec<f64> = per_seed.iter().map(|s| s.snr).collect();
        let cr: Vec<f64> = per_seed.iter().map(|s| s.cr).collect();
        let nt: Vec<f64> = per_seed.iter().filter_map(|s| s.nt).collect();
        Some(Self {
            snr: MeanStd::from_values(&snr)?,
            cr: MeanStd::from_values(&cr)?,
            nt: MeanStd::from_values(&nt),
            per_seed,
            episodes: episodes.len(),
        })
    }
}

/// An episode of preset "p", method "m" with the given seed index, outcome and length, and
/// every other field zero (or one proposal, no contact): the crate's tests' fixture.
#[cfg(test)]
pub(crate) fn test_episode(seed_index: u32, outcome: EpisodeOutcome, steps: u32) -> EpisodeSummary {
    EpisodeSummary {
        preset: "p".into(),
        method: "m".into(),
        seed_index,
        episode: 0,
        episode_seed: 0,
        outcome,
        steps,
        episode_return: 0.0,
        path_length_m: 0.0,
        initial_distance_m: 0.0,
        final_distance_m: 0.0,
        min_clearance_m: 0.0,
        goals_proposed: 1,
        contact: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn episode(seed_index: u32, outcome: EpisodeOutcome, steps: u32) -> EpisodeSummary {
        test_episode(seed_index, outcome, steps)
    }

    #[test]
    fn hand_computed_metrics() {
        use EpisodeOutcome::{Collision, Success, Timeout};
        // Seed 0: 3 of 4 succeed in 10, 20, 30 steps, one collision -> SNR .75, CR .25, NT 20.
        // Seed 1: 1 of 4 succeeds in 40 steps, 1 collision, 2 timeouts -> .25, .25, 40.
        let eps = vec![
            episode(0, Success, 10),
            episode(0, Success, 20),
            episode(0, Success, 30),
            episode(0, Collision, 5),
            episode(1, Success, 40),
            episode(1, Collision, 7),
            episode(1, Timeout, 200),
            episode(1, Timeout, 200),
        ];
        let m = Metrics::from_episodes(&eps).unwrap();
        assert_relative_eq!(m.snr.mean, 0.5);
        // Sample std of {0.75, 0.25} = sqrt(2 * 0.25^2 / 1) = 0.353553...
        assert_relative_eq!(m.snr.std, 0.125_f64.sqrt(), epsilon = 1e-12);
        assert_relative_eq!(m.cr.mean, 0.25);
        assert_relative_eq!(m.cr.std, 0.0);
        let nt = m.nt.unwrap();
        assert_relative_eq!(nt.mean, 30.0);
        assert_relative_eq!(nt.std, 200.0_f64.sqrt(), epsilon = 1e-12);
        assert_eq!(m.episodes, 8);
        assert_eq!(m.per_seed.len(), 2);
    }

    #[test]
    fn no_success_means_no_nt() {
        let eps = vec![episode(0, EpisodeOutcome::Timeout, 200)];
        let m = Metrics::from_episodes(&eps).unwrap();
        assert_eq!(m.nt, None);
        assert_relative_eq!(m.snr.mean, 0.0);
        assert_eq!(Metrics::from_episodes(&[]), None);
    }
}
