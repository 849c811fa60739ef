//! Model selection: ranks a training run's evaluated actors on held-out episodes and names the
//! best, so the rule that picks a Table III candidate is fixed before its test numbers exist.
//!
//! ```sh
//! # the three-scene rule (docs/training.md, "Model selection"): S_r 4x4/20, S_d and S_r 8x8/120
//! cargo run --release --example select -- --run out/train54 --from-episode 1150
//! # session 9's rule, on the training scene alone
//! cargo run --release --example select -- --run out/train32 --from-episode 650 --presets sr-4x4-20
//! ```
//!
//! Each actor kept under `<run>/evaluated/<episode>/` (`train --keep-evaluated-actors`) from
//! `--from-episode` on runs alone and greedy on every preset, on seed indices that never overlap
//! the tables' (0–4). The score is its mean SNR over the presets; ties go to the lower mean CR,
//! then to the earlier episode. Writes `selection.csv` (one line per actor and preset),
//! `selection.md` and `episodes.csv` into `--out`.

mod common;

use anyhow::{Context, Result};
use clap::Parser;
use gasnav::task::{EvaluationConfig, Preset, TableMode, evaluate, write_episodes_csv};
use std::cmp::Ordering;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The seed indices the tables in docs/results.md are measured on are `0..TABLE_SEEDS`
/// (`evaluate`'s defaults: `--first-seed 0 --seeds 5`); selection never sees them.
const TABLE_SEEDS: u32 = 5;

#[derive(Parser, Debug)]
#[command(about = "Rank a training run's evaluated actors on held-out episodes")]
struct Args {
    /// Training output directory (its `evaluated/<episode>/` actors are the candidates).
    #[arg(long)]
    run: PathBuf,
    /// First candidate episode (earlier actors are skipped).
    #[arg(long, default_value_t = 0)]
    from_episode: u64,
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
#[derive(Debug, Clone, PartialEq)]
struct Score {
    episode: u64,
    /// (SNR, CR) in [0, 1] per preset, in the order of `--presets`.
    per_preset: Vec<(f64, f64)>,
}

impl Score {
    fn mean_snr(&self) -> f64 {
        mean(self.per_preset.iter().map(|p| p.0))
    }

    fn mean_cr(&self) -> f64 {
        mean(self.per_preset.iter().map(|p| p.1))
    }

    /// The selection order: higher mean SNR first, then lower mean CR, then the earlier episode.
    fn rank(&self, other: &Self) -> Ordering {
        other
            .mean_snr()
            .total_cmp(&self.mean_snr())
            .then(self.mean_cr().total_cmp(&other.mean_cr()))
            .then(self.episode.cmp(&other.episode))
    }
}

fn mean(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len();
    values.sum::<f64>() / n.max(1) as f64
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
    let found = common::evaluated_actors(&args.run, args.from_episode)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;

    let run = EvaluationConfig {
        seeds: args.seeds,
        episodes_per_seed: args.episodes,
        first_seed_index: args.first_seed,
        parallel: true,
    };
    let selection = common::selection(false);
    let mut scores = Vec::new();
    let mut all_episodes = Vec::new();
    let mut csv = String::from("episode,preset,snr,cr\n");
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
                    common::make_policy(&args.method, &config, Some(dir), selection).map_err(|e| {
                        gasnav::task::TaskError::Policy {
                            policy: format!("{} ({})", args.method, dir.display()),
                            reason: format!("{e:#}"),
                        }
                    })
                },
                &run,
                &|_| {},
            )
            .with_context(|| format!("evaluating {} on {}", dir.display(), preset.name))?;
            let (snr, cr) = (result.metrics.snr.mean, result.metrics.cr.mean);
            writeln!(csv, "{episode},{},{snr},{cr}", preset.name)?;
            per_preset.push((snr, cr));
            all_episodes.extend(result.episodes.into_iter().map(|mut e| {
                e.method = format!("{}@{episode}", args.method);
                e
            }));
        }
        let score = Score {
            episode: *episode,
            per_preset,
        };
        common::say!(
            "episode {episode}: mean SNR {:.1} %, mean CR {:.1} %",
            100.0 * score.mean_snr(),
            100.0 * score.mean_cr()
        );
        scores.push(score);
    }
    let mut ranked = scores.clone();
    ranked.sort_by(Score::rank);
    let best = &ranked[0];

    let names: Vec<&str> = presets.iter().map(|p| p.name).collect();
    let mut table = format!(
        "Selection on {} x {} held-out episodes per preset (seed indices {}..{last_seed}), method \
         `{}`, greedy; SNR / CR in %.\n\n| episode | {} | mean SNR | mean CR |\n|---|{}---|---|\n",
        args.seeds,
        args.episodes,
        args.first_seed,
        args.method,
        names.join(" | "),
        "---|".repeat(names.len())
    );
    for s in &scores {
        let cells: Vec<String> = s
            .per_preset
            .iter()
            .map(|(snr, cr)| format!("{:.1} / {:.1}", 100.0 * snr, 100.0 * cr))
            .collect();
        let mark = if s.episode == best.episode { " **" } else { "" };
        writeln!(
            table,
            "| {}{mark} | {} | {:.1} | {:.1} |",
            s.episode,
            cells.join(" | "),
            100.0 * s.mean_snr(),
            100.0 * s.mean_cr()
        )?;
    }
    let best_dir = &found
        .iter()
        .find(|c| c.0 == best.episode)
        .context("the best candidate has no directory")?
        .1;
    writeln!(
        table,
        "\nSelected: episode {} ({})",
        best.episode,
        best_dir.display()
    )?;
    write_out(&args.out.join("selection.csv"), &csv)?;
    write_out(&args.out.join("selection.md"), &table)?;
    write_episodes_csv(&args.out.join("episodes.csv"), &all_episodes)?;
    common::say!("{table}");
    Ok(())
}

fn write_out(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn score(episode: u64, per_preset: &[(f64, f64)]) -> Score {
        Score {
            episode,
            per_preset: per_preset.to_vec(),
        }
    }

    #[test]
    fn ranks_by_mean_snr_then_cr_then_episode() {
        let mut s = [
            score(1300, &[(0.875, 0.125), (0.625, 0.125)]),
            score(1200, &[(0.75, 0.0), (0.75, 0.0)]),
            score(1150, &[(0.75, 0.0), (0.75, 0.0)]),
            score(1250, &[(1.0, 0.0), (0.625, 0.0)]),
        ];
        s.sort_by(Score::rank);
        let order: Vec<u64> = s.iter().map(|s| s.episode).collect();
        // 1250: 0.8125; 1150 and 1200: 0.75 at CR 0 (the earlier first); 1300: 0.75 at CR 0.125
        assert_eq!(order, [1250, 1150, 1200, 1300]);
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
