//! Paired comparison of two methods on the same evaluation episodes.
//!
//! Two methods evaluated on the same presets, seed indices and episodes face the same scenes,
//! starts and sources (the episode seeds are a function of the seed index and the episode alone,
//! [`crate::evaluation_seed`]). Their difference per episode removes the scene-to-scene variance
//! that dominates a row's standard deviation, so a few points of difference can be told from
//! noise with far fewer episodes than two independent rates need.
//!
//! Each side of the comparison is a *group* of one or more evaluations of one method each, e.g.
//! the actors of two training runs: per episode, a side's outcome indicator is its group's mean.
//! For every preset, the difference A − B is averaged over the episodes of each seed index, and
//! the row reports the mean over seed indices with its standard error (sample standard
//! deviation / sqrt(seeds)). The standard error covers the test episodes only, not the spread
//! between training runs; a group of several runs shows that spread only through its mean.

use crate::error::{Result, TaskError};
use crate::metrics::{EpisodeOutcome, EpisodeSummary};
use std::collections::BTreeMap;

/// A mean over seed indices and its standard error, in rate units (fractions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedEstimate {
    /// Mean over seed indices of the per-seed mean difference.
    pub mean: f64,
    /// Sample standard deviation of the per-seed differences over sqrt(seeds); `None` for one
    /// seed index.
    pub standard_error: Option<f64>,
}

/// The paired differences A − B of one preset.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedRow {
    /// Preset name, as in the episodes (`sr-4x4-10`).
    pub preset: String,
    /// Seed indices both sides have episodes for.
    pub seeds: usize,
    /// Episodes paired (present in every evaluation of both sides).
    pub episodes: usize,
    /// Difference of the success rates.
    pub success: PairedEstimate,
    /// Difference of the collision rates.
    pub collision: PairedEstimate,
    /// Paired episodes that A succeeds in more often than B (for groups: a larger mean).
    pub success_gained: usize,
    /// Paired episodes that A succeeds in less often than B.
    pub success_lost: usize,
}

impl PairedRow {
    /// One-sided sign test of "A succeeds less often than B" over the episodes whose success
    /// changed: the probability of at least [`PairedRow::success_lost`] losses among the
    /// `success_gained + success_lost` changed episodes if each were a fair coin (1 when none
    /// changed). It tests the changed episodes themselves, where the standard error over seed
    /// indices is degenerate when only a few episodes change (docs/training.md, session 23).
    #[must_use]
    pub fn sign_test_p_below(&self) -> f64 {
        binomial_half_upper_tail(self.success_gained + self.success_lost, self.success_lost)
    }

    /// Whether A's success rate *falls* below B's: lower by more than two standard errors and
    /// [`PairedRow::sign_test_p_below`] under 0.05 (the test of the shield and training rules
    /// since session 23). Never with one seed index, which has no standard error.
    #[must_use]
    pub fn falls(&self) -> bool {
        self.success
            .standard_error
            .is_some_and(|se| self.success.mean < -2.0 * se)
            && self.sign_test_p_below() < 0.05
    }
}

/// The paired differences A − B summed over every preset: the rules that judge a training
/// variant over all rows at once (docs/training.md, session 24) count its successes and
/// collisions over the presets, per seed index.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedTotal {
    /// Presets with paired episodes.
    pub presets: usize,
    /// Seed indices with paired episodes in any preset.
    pub seeds: usize,
    /// Episodes paired over all presets.
    pub episodes: usize,
    /// A's successes over the paired episodes (a group counts the mean of its evaluations).
    pub successes_a: f64,
    /// B's successes over the paired episodes.
    pub successes_b: f64,
    /// A's collisions over the paired episodes.
    pub collisions_a: f64,
    /// B's collisions over the paired episodes.
    pub collisions_b: f64,
    /// Per seed index, A's successes minus B's summed over the presets, in episodes.
    pub success: PairedEstimate,
    /// Per seed index, A's collisions minus B's summed over the presets, in episodes.
    pub collision: PairedEstimate,
}

/// P(X >= k) for X ~ Binomial(n, 1/2), summed in log space (no overflow for any n).
fn binomial_half_upper_tail(n: usize, k: usize) -> f64 {
    if k == 0 {
        return 1.0;
    }
    if k > n {
        return 0.0;
    }
    let ln_half_n = -(n as f64) * std::f64::consts::LN_2;
    // ln C(n, j) for j = k..=n, from ln C(n, 0) = 0 by C(n, j + 1) = C(n, j) (n - j) / (j + 1).
    let mut ln_c = 0.0;
    let mut terms = Vec::with_capacity(n - k + 1);
    for j in 0..=n {
        if j >= k {
            terms.push(ln_c + ln_half_n);
        }
        ln_c += ((n - j) as f64).ln() - ((j + 1) as f64).ln();
    }
    let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let sum: f64 = terms.iter().map(|t| (t - top).exp()).sum();
    (top + sum.ln()).exp().min(1.0)
}

/// (preset, seed index, episode) → (episode seed, outcome) of one evaluation.
type Outcomes<'a> = BTreeMap<(&'a str, u32, u32), (u64, EpisodeOutcome)>;

fn outcomes(episodes: &[EpisodeSummary]) -> Result<Outcomes<'_>> {
    let mut map = Outcomes::new();
    for e in episodes {
        let key = (e.preset.as_str(), e.seed_index, e.episode);
        if map.insert(key, (e.episode_seed, e.outcome)).is_some() {
            return Err(unpaired(format!(
                "episode {} of seed index {} on {} appears twice in one evaluation (mixed methods?)",
                e.episode, e.seed_index, e.preset
            )));
        }
    }
    Ok(map)
}

fn unpaired(reason: String) -> TaskError {
    TaskError::InvalidConfig {
        field: "paired comparison",
        reason,
    }
}

fn estimate(per_seed: &[f64]) -> PairedEstimate {
    let n = per_seed.len() as f64;
    let mean = per_seed.iter().sum::<f64>() / n;
    let standard_error = (per_seed.len() > 1).then(|| {
        let var = per_seed.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (var / n).sqrt()
    });
    PairedEstimate {
        mean,
        standard_error,
    }
}

/// One paired episode: each side's success and collision indicators, a group's as the mean over
/// its evaluations.
#[derive(Debug, Clone, Copy)]
struct Pair {
    success_a: f64,
    collision_a: f64,
    success_b: f64,
    collision_b: f64,
}

impl Pair {
    fn success(&self) -> f64 {
        self.success_a - self.success_b
    }

    fn collision(&self) -> f64 {
        self.collision_a - self.collision_b
    }
}

/// Seed index → the paired episodes of one preset with that seed index.
type PerSeed = BTreeMap<u32, Vec<Pair>>;

/// The episodes present in every evaluation of both sides, per preset (in the order the presets
/// first appear in `a[0]`, presets without any left out) and seed index.
fn pair(a: &[&[EpisodeSummary]], b: &[&[EpisodeSummary]]) -> Result<Vec<(String, PerSeed)>> {
    if a.is_empty() || b.is_empty() {
        return Err(unpaired(
            "each side needs at least one evaluation".to_owned(),
        ));
    }
    let a_maps = a.iter().map(|e| outcomes(e)).collect::<Result<Vec<_>>>()?;
    let b_maps = b.iter().map(|e| outcomes(e)).collect::<Result<Vec<_>>>()?;
    let mut presets: Vec<&str> = Vec::new();
    for e in a[0] {
        if !presets.contains(&e.preset.as_str()) {
            presets.push(&e.preset);
        }
    }
    let rate = |maps: &[Outcomes<'_>], key, what| {
        maps.iter()
            .filter(|m| m.get(&key).is_some_and(|&(_, o)| o == what))
            .count() as f64
            / maps.len() as f64
    };
    let mut paired = Vec::new();
    for preset in presets {
        let mut per_seed = PerSeed::new();
        for (&key, &(seed, _)) in a_maps[0].range((preset, 0, 0)..=(preset, u32::MAX, u32::MAX)) {
            let mut all_present = true;
            for m in a_maps.iter().chain(&b_maps) {
                match m.get(&key) {
                    Some(&(s, _)) if s != seed => {
                        return Err(unpaired(format!(
                            "episode {} of seed index {} on {preset} has episode seed {seed} in one \
                             evaluation and {s} in another: they were not run on the same episodes",
                            key.2, key.1
                        )));
                    }
                    Some(_) => {}
                    None => all_present = false,
                }
            }
            if !all_present {
                continue;
            }
            per_seed.entry(key.1).or_default().push(Pair {
                success_a: rate(&a_maps, key, EpisodeOutcome::Success),
                collision_a: rate(&a_maps, key, EpisodeOutcome::Collision),
                success_b: rate(&b_maps, key, EpisodeOutcome::Success),
                collision_b: rate(&b_maps, key, EpisodeOutcome::Collision),
            });
        }
        if !per_seed.is_empty() {
            paired.push((preset.to_owned(), per_seed));
        }
    }
    Ok(paired)
}

/// The paired differences A − B per preset, in the order the presets first appear in `a[0]`.
///
/// Each element of `a` and `b` is one evaluation's episodes of one method. Only episodes present
/// in every evaluation of both sides are paired; presets without any are left out.
///
/// # Errors
/// [`TaskError::InvalidConfig`] when a side is empty, when one evaluation lists an episode twice
/// (several methods in one slice), or when the same (preset, seed index, episode) has different
/// episode seeds in two evaluations (they were not run on the same episodes).
pub fn paired_differences(
    a: &[&[EpisodeSummary]],
    b: &[&[EpisodeSummary]],
) -> Result<Vec<PairedRow>> {
    let rows = pair(a, b)?
        .into_iter()
        .map(|(preset, per_seed)| {
            let mean_of =
                |v: &[Pair], f: fn(&Pair) -> f64| v.iter().map(f).sum::<f64>() / v.len() as f64;
            let changed = |keep: fn(f64) -> bool| {
                per_seed
                    .values()
                    .flatten()
                    .filter(|p| keep(p.success()))
                    .count()
            };
            let success: Vec<f64> = per_seed
                .values()
                .map(|v| mean_of(v, Pair::success))
                .collect();
            let collision: Vec<f64> = per_seed
                .values()
                .map(|v| mean_of(v, Pair::collision))
                .collect();
            PairedRow {
                seeds: per_seed.len(),
                episodes: per_seed.values().map(Vec::len).sum(),
                success: estimate(&success),
                collision: estimate(&collision),
                success_gained: changed(|d| d > 0.0),
                success_lost: changed(|d| d < 0.0),
                preset,
            }
        })
        .collect();
    Ok(rows)
}

/// The paired differences A − B summed over every preset ([`PairedTotal`]); `None` when the
/// sides share no episode. Per seed index, the differences of all presets' paired episodes with
/// that seed index are summed; the estimate is over seed indices, as in [`paired_differences`].
///
/// # Errors
/// As [`paired_differences`].
pub fn paired_total(
    a: &[&[EpisodeSummary]],
    b: &[&[EpisodeSummary]],
) -> Result<Option<PairedTotal>> {
    let paired = pair(a, b)?;
    if paired.is_empty() {
        return Ok(None);
    }
    // seed index -> (success, collision) differences summed over the presets
    let mut per_seed: BTreeMap<u32, (f64, f64)> = BTreeMap::new();
    let all = || paired.iter().flat_map(|(_, s)| s.values()).flatten();
    for (seed, pairs) in paired.iter().flat_map(|(_, s)| s) {
        let sums = per_seed.entry(*seed).or_default();
        for p in pairs {
            sums.0 += p.success();
            sums.1 += p.collision();
        }
    }
    let sum = |f: fn(&Pair) -> f64| all().map(f).sum::<f64>();
    let (success, collision): (Vec<f64>, Vec<f64>) = per_seed.into_values().unzip();
    Ok(Some(PairedTotal {
        presets: paired.len(),
        seeds: success.len(),
        episodes: all().count(),
        successes_a: sum(|p| p.success_a),
        successes_b: sum(|p| p.success_b),
        collisions_a: sum(|p| p.collision_a),
        collisions_b: sum(|p| p.collision_b),
        success: estimate(&success),
        collision: estimate(&collision),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::test_episode;

    fn episode(
        preset: &str,
        seed_index: u32,
        episode: u32,
        outcome: EpisodeOutcome,
    ) -> EpisodeSummary {
        EpisodeSummary {
            preset: preset.to_owned(),
            episode,
            episode_seed: u64::from(seed_index) * 1000 + u64::from(episode),
            initial_distance_m: 1.0,
            final_distance_m: 0.1,
            min_clearance_m: 0.2,
            ..test_episode(seed_index, outcome, 10)
        }
    }

    /// Two seed indices x two episodes from a string of outcomes: s(uccess), c(ollision), t(imeout).
    fn evaluation(preset: &str, outcomes: &str) -> Vec<EpisodeSummary> {
        outcomes
            .chars()
            .enumerate()
            .map(|(i, c)| {
                let o = match c {
                    's' => EpisodeOutcome::Success,
                    'c' => EpisodeOutcome::Collision,
                    _ => EpisodeOutcome::Timeout,
                };
                episode(preset, i as u32 / 2, i as u32 % 2, o)
            })
            .collect()
    }

    #[test]
    fn differences_are_paired_per_episode_and_averaged_per_seed() {
        let a = evaluation("p", "sssc");
        let b = evaluation("p", "stcc");
        let rows = paired_differences(&[&a], &[&b]).unwrap();
        assert_eq!(rows.len(), 1);
        let r = &rows[0];
        assert_eq!((r.seeds, r.episodes), (2, 4));
        // Success differences: seed 0 (0 + 1) / 2 = 0.5, seed 1 (1 + 0) / 2 = 0.5.
        assert!((r.success.mean - 0.5).abs() < 1e-12);
        assert!(r.success.standard_error.unwrap().abs() < 1e-12);
        // Collision differences: seed 0 0, seed 1 (-1 + 0) / 2 = -0.5; SE = 0.25.
        assert!((r.collision.mean + 0.25).abs() < 1e-12);
        assert!((r.collision.standard_error.unwrap() - 0.25).abs() < 1e-12);
    }

    #[test]
    fn changed_episodes_are_counted_and_sign_tested() {
        // Seed 0: s/t gained, s/s same; seed 1: t/s lost, c/t (no success either way) same.
        let a = evaluation("p", "sstc");
        let b = evaluation("p", "tsst");
        let r = &paired_differences(&[&a], &[&b]).unwrap()[0];
        assert_eq!((r.success_gained, r.success_lost), (1, 1));
        // One loss of two changed: P(X >= 1) = 3/4.
        assert!((r.sign_test_p_below() - 0.75).abs() < 1e-12);
        let row = |gained, lost| PairedRow {
            success_gained: gained,
            success_lost: lost,
            ..r.clone()
        };
        assert_eq!(row(0, 0).sign_test_p_below(), 1.0);
        assert_eq!(row(3, 0).sign_test_p_below(), 1.0);
        // Four losses and no gains: 1/16; seven: 1/128; eight of ten: 56/1024.
        assert!((row(0, 4).sign_test_p_below() - 1.0 / 16.0).abs() < 1e-12);
        assert!((row(0, 7).sign_test_p_below() - 1.0 / 128.0).abs() < 1e-12);
        assert!((row(2, 8).sign_test_p_below() - 56.0 / 1024.0).abs() < 1e-12);
        // Far beyond f64's 2^1023: half of 2,001 changed episodes lost or more is 1/2.
        assert!((row(1000, 1001).sign_test_p_below() - 0.5).abs() < 1e-9);
    }

    #[test]
    fn a_group_counts_the_mean_of_its_evaluations() {
        let a1 = evaluation("p", "ssss");
        let a2 = evaluation("p", "tttt");
        let b = evaluation("p", "tttt");
        let rows = paired_differences(&[&a1, &a2], &[&b]).unwrap();
        assert!((rows[0].success.mean - 0.5).abs() < 1e-12);
        // Swapping the sides negates the difference.
        let back = paired_differences(&[&b], &[&a1, &a2]).unwrap();
        assert!((back[0].success.mean + 0.5).abs() < 1e-12);
    }

    #[test]
    fn only_common_episodes_are_paired_and_presets_keep_their_order() {
        let mut a = evaluation("q", "ssss");
        a.extend(evaluation("p", "ssss"));
        let b = evaluation("p", "sstt")[..3].to_vec();
        let rows = paired_differences(&[&a], &[&b]).unwrap();
        assert_eq!(rows.len(), 1, "q has no partner");
        assert_eq!(rows[0].preset, "p");
        assert_eq!(rows[0].episodes, 3);
        assert_eq!(rows[0].seeds, 2);
        assert!(rows[0].success.standard_error.is_some());
    }

    #[test]
    fn the_total_sums_every_preset_per_seed_index() {
        // p: seed 0 s/t s/s, seed 1 c/c t/s; q: seed 0 c/t c/c, seed 1 s/s s/t.
        let mut a = evaluation("p", "ssct");
        a.extend(evaluation("q", "ccss"));
        let mut b = evaluation("p", "tscs");
        b.extend(evaluation("q", "tcst"));
        let t = paired_total(&[&a], &[&b]).unwrap().unwrap();
        assert_eq!((t.presets, t.seeds, t.episodes), (2, 2, 8));
        assert_eq!((t.successes_a, t.successes_b), (4.0, 3.0));
        assert_eq!((t.collisions_a, t.collisions_b), (3.0, 2.0));
        // Successes per seed index: 0: +1 (p) + 0 (q) = 1; 1: -1 (p) + 1 (q) = 0.
        assert!((t.success.mean - 0.5).abs() < 1e-12);
        assert!((t.success.standard_error.unwrap() - 0.5).abs() < 1e-12);
        // Collisions: seed 0: 0 + 1 = 1; seed 1: 0 + 0 = 0.
        assert!((t.collision.mean - 0.5).abs() < 1e-12);
        // Nothing shared is `None`.
        let none = paired_total(&[&evaluation("r", "ssss")], &[&b]).unwrap();
        assert!(none.is_none());
    }

    #[test]
    fn a_row_falls_only_below_two_standard_errors_and_by_the_sign_test() {
        let estimate = |mean, se| PairedEstimate {
            mean,
            standard_error: se,
        };
        let row = |mean, se, gained, lost| PairedRow {
            preset: "p".to_owned(),
            seeds: 5,
            episodes: 500,
            success: estimate(mean, se),
            collision: estimate(0.0, se),
            success_gained: gained,
            success_lost: lost,
        };
        assert!(row(-0.03, Some(0.01), 0, 15).falls());
        assert!(!row(-0.03, Some(0.02), 0, 15).falls(), "within two s.e.");
        assert!(
            !row(-0.03, Some(0.01), 10, 15).falls(),
            "sign test p = 0.21"
        );
        assert!(!row(-0.03, None, 0, 15).falls(), "one seed index");
        assert!(!row(0.03, Some(0.01), 15, 0).falls());
    }

    #[test]
    fn mismatched_or_malformed_inputs_are_typed_errors() {
        let a = evaluation("p", "ssss");
        let mut other_seeds = evaluation("p", "ssss");
        other_seeds[1].episode_seed += 1;
        let err = paired_differences(&[&a], &[&other_seeds]).unwrap_err();
        assert!(
            err.to_string().contains("not run on the same episodes"),
            "{err}"
        );
        let mut twice = a.clone();
        twice.extend(a.clone());
        assert!(paired_differences(&[&twice], &[&a]).is_err());
        assert!(paired_differences(&[], &[&a]).is_err());
    }
}
