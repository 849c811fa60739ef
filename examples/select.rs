//! Model selection: ranks a training run's evaluated actors on held-out episodes and names the
//! best, so the rule that picks a Table III candidate is fixed before its test numbers exist.
//!
//! ```sh
//! # the three-scene rule (docs/training.md, "Model selection"): S_r 4x4/20, S_d and S_r 8x8/120
//! cargo run --release --example select -- --run out/train54 --from-episode 1150
//! # session 9's rule, on the training scene alone
//! cargo run --release --example select -- --run out/train32 --from-episode 650 --presets sr-4x4-20
//! # policy directories (actors or ensembles) against each other, the incumbent first, on
//! # session 16's 500 episodes per preset
//! cargo run --release --example select -- --seeds 5 --episodes 100 \
//!   --candidates policies/pooled-3m-wait-ensemble4,policies/pooled-3m-wait-ensemble
//! ```
//!
//! Each actor kept under `<run>/evaluated/<episode>/` (`train --keep-evaluated-actors`) from
//! `--from-episode` on, or each directory of `--candidates`, runs alone and greedy on every
//! preset, on seed indices that never overlap the tables' (0–4). The score is its mean SNR over
//! the presets; ties go to the lower mean CR, then to the earlier episode (the earlier-listed
//! candidate). Writes `selection.csv` (one line per actor and preset), `selection.md` and
//! `episodes.csv` into `--out`.

mod common;

use anyhow::{Context, Result};
use clap::Parser;
use gasnav::task::{
    EpisodeOutcome, EpisodeSummary, EvaluationConfig, Preset, TableMode, evaluate,
    write_episodes_csv,
};
use std::cmp::Ordering;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The seed indices the tables in docs/results.md are measured on are `0..TABLE_SEEDS`
/// (`evaluate`'s defaults: `--first-seed 0 --seeds 5`); selection never sees them.
const TABLE_SEEDS: u32 = 5;

#[derive(Parser, Debug)]
#[command(
    about = "Rank a training run's evaluated actors, or listed policy directories, on held-out episodes"
)]
struct Args {
    /// Training output directory (its `evaluated/<episode>/` actors are the candidates).
    #[arg(long, required_unless_present = "candidates")]
    run: Option<PathBuf>,
    /// First candidate episode (earlier actors are skipped).
    #[arg(long, default_value_t = 0, conflicts_with = "candidates")]
    from_episode: u64,
    /// Comma-separated policy directories (actors or ensembles) to rank instead of a run's
    /// kept actors; numbered 1, 2, ... in this order, and a tie goes to the earlier one.
    #[arg(long, value_delimiter = ',', conflicts_with = "run")]
    candidates: Vec<PathBuf>,
    /// Comma-separated presets the score averages over (`evaluate --presets` names).
    #[arg(long, default_value = "sr-4x4-20,sd-4x4-10,sr-8x8-120")]
    presets: String,
    /// How each candidate runs: `sac` (the integrated actor alone), `raw` (a Raw Data actor),
    /// either with `+shield`.
    #[arg(long, default_value = "sac")]
    method: String,
    /// Held-out seeds per preset.
    #[arg(long, default_value_t = 5)]
    seeds: u32,
    /// Episodes per seed.
    #[arg(long, default_value_t = 40)]
    episodes: u32,
    /// First held-out seed index (the seeds must not overlap the tables' 0–4).
    #[arg(long, default_value_t = 1000)]
    first_seed: u32,
    /// LiDAR azimuth columns override (the tables use 360).
    #[arg(long, default_value_t = 360)]
    lidar_columns: usize,
    /// Keep starts the robot cannot leave (the scenes of the selections before session 15,
    /// whose scores docs/training.md quotes; by default they are redrawn).
    #[arg(long)]
    keep_trapped_starts: bool,
    /// Output directory.
    #[arg(long, default_value = "out/select")]
    out: PathBuf,
}

/// One candidate's scores, per preset and over all of them.
///
/// The scores are counts, not rates: every preset runs the same seeds x episodes, so the mean
/// SNR over the presets orders candidates as their total successes do, and counts compare
/// exactly. (Means of rates do not: 0.932, 0.742, 0.782 and 0.922, 0.726, 0.808 are the same
/// 1,228 successes in 1,500 episodes, yet their floating-point means differ in the last bit,
/// which once decided a tie that the lower CR should have.)
#[derive(Debug, Clone, PartialEq)]
struct Score {
    /// The kept actor's training episode, or the listed candidate's number (from 1).
    episode: u64,
    /// Episodes per preset (the same for every preset).
    episodes: usize,
    /// (successes, collisions) per preset, in the order of `--presets`.
    per_preset: Vec<(usize, usize)>,
}

impl Score {
    fn successes(&self) -> usize {
        self.per_preset.iter().map(|p| p.0).sum()
    }

    fn collisions(&self) -> usize {
        self.per_preset.iter().map(|p| p.1).sum()
    }

    /// Mean over the presets of a count per preset, as a fraction of the episodes.
    fn mean_rate(&self, total: usize) -> f64 {
        total as f64 / (self.episodes * self.per_preset.len()).max(1) as f64
    }

    fn mean_snr(&self) -> f64 {
        self.mean_rate(self.successes())
    }

    fn mean_cr(&self) -> f64 {
        self.mean_rate(self.collisions())
    }

    /// (SNR, CR) of one preset, fractions in [0, 1].
    fn rates(&self, preset: usize) -> (f64, f64) {
        let (s, c) = self.per_preset[preset];
        let n = self.episodes.max(1) as f64;
        (s as f64 / n, c as f64 / n)
    }

    /// The selection order: higher mean SNR first, then lower mean CR, then the earlier episode.
    fn rank(&self, other: &Self) -> Ordering {
        other
            .successes()
            .cmp(&self.successes())
            .then(self.collisions().cmp(&other.collisions()))
            .then(self.episode.cmp(&other.episode))
    }
}

/// (successes, collisions) among `episodes`.
fn outcome_counts(episodes: &[EpisodeSummary]) -> (usize, usize) {
    let count = |o: EpisodeOutcome| episodes.iter().filter(|e| e.outcome == o).count();
    (
        count(EpisodeOutcome::Success),
        count(EpisodeOutcome::Collision),
    )
}

fn main() -> Result<()> {
    let args = Args::parse();
    anyhow::ensure!(
        args.seeds > 0 && args.episodes > 0,
        "--seeds and --episodes must be at least 1"
    );
    let last_seed = args
        .first_seed
        .checked_add(args.seeds)
        .context("--first-seed + --seeds overflows")?;
    anyhow::ensure!(
        args.first_seed >= TABLE_SEEDS,
        "selection seeds {}..{last_seed} overlap the tables' seeds 0..{TABLE_SEEDS}",
        args.first_seed
    );
    anyhow::ensure!(
        matches!(common::base_method(&args.method), "sac" | "raw"),
        "--method must be sac or raw (with or without {}), not `{}`",
        common::SHIELD_SUFFIX,
        args.method
    );
    let presets: Vec<Preset> = args
        .presets
        .split(',')
        .map(|n| Preset::by_name(n.trim()))
        .collect::<Result<_, _>>()?;
    anyhow::ensure!(!presets.is_empty(), "no presets given");
    let found = match &args.run {
        Some(run) => common::evaluated_actors(run, args.from_episode)?,
        None => listed_candidates(&args.candidates)?,
    };
    // What a row is called: a kept actor by its training episode, a listed directory by its
    // place in `--candidates`.
    let listed = args.run.is_none();
    let unit = if listed { "candidate" } else { "episode" };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    common::write_command_line(&args.out)?;

    let run = EvaluationConfig {
        seeds: args.seeds,
        episodes_per_seed: args.episodes,
        first_seed_index: args.first_seed,
        parallel: true,
        audit_collisions: false,
        audit_perception: false,
    };
    let per_preset_episodes = args.seeds as usize * args.episodes as usize;
    let selection = common::selection(false);
    let mut scores = Vec::new();
    let mut all_episodes = Vec::new();
    let mut csv = format!("{unit},preset,snr,cr\n");
    for (episode, dir) in &found {
        let mut per_preset = Vec::new();
        for preset in &presets {
            let mut config = preset.config(TableMode::GasSearch);
            config.lidar.columns = args.lidar_columns;
            if args.keep_trapped_starts {
                config.episode.start_escape_steps = 0;
            }
            let config = common::method_config(&args.method, config, Some(dir))?;
            let result = evaluate(
                &config,
                || {
                    common::make_policy(&args.method, &config, Some(dir), selection, None).map_err(
                        |e| gasnav::task::TaskError::Policy {
                            policy: format!("{} ({})", args.method, dir.display()),
                            reason: format!("{e:#}"),
                        },
                    )
                },
                &run,
                &|_| {},
            )
            .with_context(|| format!("evaluating {} on {}", dir.display(), preset.name))?;
            anyhow::ensure!(
                result.episodes.len() == per_preset_episodes,
                "{} on {} ran {} episodes, not {per_preset_episodes}",
                dir.display(),
                preset.name,
                result.episodes.len()
            );
            let counts = outcome_counts(&result.episodes);
            let n = per_preset_episodes as f64;
            let (snr, cr) = (counts.0 as f64 / n, counts.1 as f64 / n);
            writeln!(csv, "{episode},{},{snr},{cr}", preset.name)?;
            per_preset.push(counts);
            all_episodes.extend(result.episodes.into_iter().map(|mut e| {
                e.method = format!("{}@{episode}", args.method);
                e
            }));
        }
        let score = Score {
            episode: *episode,
            episodes: per_preset_episodes,
            per_preset,
        };
        common::say!(
            "{unit} {episode} ({}): mean SNR {:.1} %, mean CR {:.1} %",
            common::display_relative(dir),
            100.0 * score.mean_snr(),
            100.0 * score.mean_cr()
        );
        scores.push(score);
    }
    // `scores[i]` is the score of `found[i]`.
    let best = (0..scores.len())
        .min_by(|&a, &b| scores[a].rank(&scores[b]))
        .context("no candidate was scored")?;

    let names: Vec<&str> = presets.iter().map(|p| p.name).collect();
    let mut table = format!(
        "Selection on {} x {} held-out episodes per preset (seed indices {}..{last_seed}), method \
         `{}`, greedy; SNR / CR in %; the rank is by successes, then collisions.\n\n| {unit} | {} \
         | mean SNR | mean CR | successes | collisions |\n|---|{}---|---|---|---|\n",
        args.seeds,
        args.episodes,
        args.first_seed,
        args.method,
        names.join(" | "),
        "---|".repeat(names.len())
    );
    for (i, (s, (_, dir))) in scores.iter().zip(&found).enumerate() {
        let cells: Vec<String> = (0..s.per_preset.len())
            .map(|i| s.rates(i))
            .map(|(snr, cr)| format!("{:.1} / {:.1}", 100.0 * snr, 100.0 * cr))
            .collect();
        let mark = if i == best { " **" } else { "" };
        let label = if listed {
            format!("{}: {}", s.episode, common::display_relative(dir))
        } else {
            s.episode.to_string()
        };
        writeln!(
            table,
            "| {label}{mark} | {} | {:.1} | {:.1} | {} | {} |",
            cells.join(" | "),
            100.0 * s.mean_snr(),
            100.0 * s.mean_cr(),
            s.successes(),
            s.collisions()
        )?;
    }
    writeln!(
        table,
        "\nSelected: {unit} {} ({})",
        found[best].0,
        found[best].1.display()
    )?;
    write_out(&args.out.join("selection.csv"), &csv)?;
    write_out(&args.out.join("selection.md"), &table)?;
    write_episodes_csv(&args.out.join("episodes.csv"), &all_episodes)?;
    common::say!("{table}");
    Ok(())
}

/// `--candidates` numbered from 1 in their order; each must be a policy directory.
fn listed_candidates(dirs: &[PathBuf]) -> Result<Vec<(u64, PathBuf)>> {
    anyhow::ensure!(!dirs.is_empty(), "--candidates names no directory");
    (1..)
        .zip(dirs)
        .map(|(i, dir)| {
            anyhow::ensure!(
                common::is_policy_dir(dir),
                "candidate {i}, {}, is not a policy directory (no actor or {})",
                dir.display(),
                common::ENSEMBLE_FILE
            );
            Ok((i, dir.clone()))
        })
        .collect()
}

fn write_out(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn score(episode: u64, episodes: usize, per_preset: &[(usize, usize)]) -> Score {
        Score {
            episode,
            episodes,
            per_preset: per_preset.to_vec(),
        }
    }

    #[test]
    fn ranks_by_mean_snr_then_cr_then_episode() {
        let mut s = [
            score(1300, 8, &[(7, 1), (5, 1)]),
            score(1200, 8, &[(6, 0), (6, 0)]),
            score(1150, 8, &[(6, 0), (6, 0)]),
            score(1250, 8, &[(8, 0), (5, 0)]),
        ];
        s.sort_by(Score::rank);
        let order: Vec<u64> = s.iter().map(|s| s.episode).collect();
        // 1250: 0.8125; 1150 and 1200: 0.75 at CR 0 (the earlier first); 1300: 0.75 at CR 0.125
        assert_eq!(order, [1250, 1150, 1200, 1300]);
        assert_eq!(s[0].mean_snr(), 0.8125);
        assert_eq!(s[3].mean_cr(), 0.125);
        assert_eq!(s[3].rates(0), (0.875, 0.125));
    }

    #[test]
    fn equal_successes_are_a_tie_that_the_lower_cr_breaks() {
        // Session 16's selection: the same 1,228 successes of 1,500 episodes, whose means of
        // rates differ in the last bit (0.8186666666666667 and ...668); the lower CR must win.
        let shipped = score(1, 500, &[(466, 25), (371, 129), (391, 31)]);
        let other = score(2, 500, &[(461, 33), (363, 137), (404, 46)]);
        let rates = |s: &Score| (0..3).map(|i| s.rates(i).0).sum::<f64>() / 3.0;
        assert!(rates(&shipped) < rates(&other), "the floating-point trap");
        assert_eq!(shipped.rank(&other), Ordering::Less);
        assert_eq!(other.rank(&shipped), Ordering::Greater);
        assert_eq!(shipped.mean_snr(), other.mean_snr());
    }

    #[test]
    fn listed_candidates_are_numbered_in_order_and_must_be_policies() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        for d in [&a, &b] {
            std::fs::create_dir_all(d).unwrap();
        }
        std::fs::write(a.join(common::ENSEMBLE_FILE), "members = []\n").unwrap();
        let err = listed_candidates(&[a.clone(), b.clone()]).unwrap_err();
        assert!(
            format!("{err:#}").contains("candidate 2")
                && format!("{err:#}").contains("not a policy"),
            "{err:#}"
        );
        std::fs::write(b.join(common::ENSEMBLE_FILE), "members = []\n").unwrap();
        let found = listed_candidates(&[b.clone(), a.clone()]).unwrap();
        assert_eq!(found, [(1, b), (2, a)]);
        assert!(listed_candidates(&[]).is_err());
    }

    #[test]
    fn a_run_without_kept_actors_is_a_named_error() {
        let dir = tempfile::tempdir().unwrap();
        let err = common::evaluated_actors(dir.path(), 0).unwrap_err();
        assert!(
            format!("{err:#}").contains("--keep-evaluated-actors"),
            "{err:#}"
        );
        std::fs::create_dir_all(dir.path().join("evaluated/notes")).unwrap();
        std::fs::create_dir_all(dir.path().join("evaluated/100")).unwrap();
        let err = common::evaluated_actors(dir.path(), 0).unwrap_err();
        assert!(
            format!("{err:#}").contains("no evaluated actors"),
            "{err:#}"
        );
    }
}
