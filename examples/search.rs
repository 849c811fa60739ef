//! One or more gas-source-search episodes with a chosen method on a chosen preset; prints the
//! outcome, writes an MCAP recording (Foxglove) and a PNG of the run.
//!
//! ```sh
//! cargo run --release --example search                       # best shipped policy + shield
//! cargo run --release --example search -- --method greedy --preset sr-8x8-80 --episodes 3
//! cargo run --release --example search -- --expert oracle --out out/oracle
//! cargo run --release --example search -- --method sac        # the shipped policy alone (paper)
//! ```

mod common;

use anyhow::{Context, Result};
use clap::Parser;
use gasnav::expert::{ExpertConfig, GfoaConfig, GradientConfig};
use gasnav::record::{Episode, RecordConfig, RecordWriter, TrajectoryPlotStyle, plot_trajectory};
use gasnav::task::{
    EnsembleVote, GasSearchEnv, SHIPPED_PATH_INFLATION_M, TaskConfig, evaluation_seed,
    preset_config, run_episode,
};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(about = "Run gas-source-search episodes and record them")]
struct Args {
    /// Preset (sr-4x4-10 ... sm-4x4-30; `nav-` prefix for navigation only).
    #[arg(long, default_value = "sr-4x4-20")]
    preset: String,
    /// TOML task config (overrides --preset).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Method: auto, tradition, greedy, random, sac, raw, optionally with `+shield`
    /// ([`method_help`] writes the `--help` text, with `auto`'s order of preference).
    #[arg(long, default_value = "auto", help = method_help())]
    method: String,
    /// Policy checkpoint directory for `auto`, `sac` or `raw` (actor.safetensors + network.json,
    /// or an ensemble's ensemble.toml; default: the best shipped policy, `policies/default/` or
    /// `policies/raw/`); an error with the methods that read no policy.
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Expert overriding the preset's and the policy's: gfoa, gfoa-plain, oracle, gradient,
    /// gradient-pooled (the pooled setting of `configs/expert-pooled-gradient.toml`),
    /// gradient-pooled-peak (its goal stopped at the fitted peak,
    /// `configs/expert-pooled-peak.toml`).
    #[arg(long)]
    expert: Option<String>,
    /// Number of episodes.
    #[arg(long, default_value_t = 1)]
    episodes: u32,
    /// Evaluation seed index (episodes use evaluation_seed(seed, 0..episodes)).
    #[arg(long, default_value_t = 0)]
    seed: u32,
    /// Step limit override (default: the preset's 200).
    #[arg(long)]
    max_steps: Option<u32>,
    /// LiDAR azimuth columns override (default 1800).
    #[arg(long)]
    lidar_columns: Option<usize>,
    /// The safety shield's settings (`+shield`; not in the paper).
    #[command(flatten)]
    shield: common::ShieldArgs,
    #[command(flatten)]
    guide: common::GuideArgs,
    #[command(flatten)]
    image: common::ImageArgs,
    #[command(flatten)]
    vote: common::VoteArgs,
    /// Sample the trained policy's actions from its distribution (seeded per episode) instead
    /// of taking the likeliest (`sac`, `raw`; the tables in docs/results.md say which they use).
    #[arg(long)]
    sample_actions: bool,
    /// Output directory for search.mcap and search.png.
    #[arg(long, default_value = "out/search")]
    out: PathBuf,
    /// Write every k-th point cloud into the MCAP (0 = none).
    #[arg(long, default_value_t = 1)]
    cloud_every: u32,
    /// Skip the MCAP and PNG.
    #[arg(long)]
    no_record: bool,
}

/// `--method`'s help. `auto`'s order of preference comes from the list `auto` reads, so the
/// help cannot fall behind the shipped policy.
fn method_help() -> String {
    format!(
        "Method: auto (the best shipped policy behind the safety shield, with path guidance \
         (`--path-guidance-m {}` unless given or with --config; not in the paper): {}; \
         Tradition if none is shipped), tradition, greedy, random, sac (the policy alone, as in \
         the paper), raw (the shipped Raw Data baseline, reading raw ring concentrations); a \
         `+shield` suffix (e.g. \
         `sac+shield`, `greedy+shield`) adds the swept-footprint safety shield (not in the paper)",
        SHIPPED_PATH_INFLATION_M,
        common::shipped_preference_text()
    )
}

fn main() -> Result<()> {
    let args = Args::parse();
    let mut config: TaskConfig = match &args.config {
        Some(path) => TaskConfig::from_toml_file(path)?,
        None => preset_config(&args.preset)?,
    };
    if let Some(n) = args.max_steps {
        config.episode.max_steps = n;
    }
    if let Some(c) = args.lidar_columns {
        config.lidar.columns = c;
    }
    args.shield.apply(&mut config);
    args.guide.apply(&mut config);
    args.image.apply(&mut config);
    let (method, checkpoint) = match common::base_method(&args.method) {
        // The shipped policy (or the one `--checkpoint` names) behind the safety shield: the
        // shield ends the policy's collisions and raises its success rate in every Table III
        // row (docs/results.md).
        // With path guidance, which lifts it held-out (docs/results.md, "Session 36").
        "auto" => match args.checkpoint.clone().or_else(common::best_shipped_policy) {
            Some(dir) => {
                if !args.guide.is_set() && args.config.is_none() {
                    config.guidance.path_inflation_m = SHIPPED_PATH_INFLATION_M;
                }
                (format!("sac{}", common::SHIELD_SUFFIX), Some(dir))
            }
            None => ("tradition".to_owned(), None),
        },
        "sac" => (
            args.method.clone(),
            args.checkpoint.clone().or_else(common::shipped_policy),
        ),
        "raw" => (
            args.method.clone(),
            args.checkpoint.clone().or_else(common::shipped_raw_policy),
        ),
        other => {
            if let Some(dir) = &args.checkpoint {
                anyhow::bail!(
                    "--checkpoint {} is for the methods that run a trained policy (auto, sac, \
                     raw); `{other}` reads none",
                    dir.display()
                );
            }
            (args.method.clone(), None)
        }
    };
    // A task file given with --config is taken as it is.
    if args.config.is_none() {
        config = common::method_config(&method, config, checkpoint.as_deref())?;
    }
    // After the policy's inputs: an expert named here replaces the one it was trained with
    // (the Raw Data policy reads no expert).
    if let Some(expert) = &args.expert
        && common::base_method(&method) != "raw"
    {
        config = config.with_expert(match expert.as_str() {
            "gfoa" => ExpertConfig::Gfoa(GfoaConfig::default()),
            "gfoa-plain" => ExpertConfig::Gfoa(GfoaConfig::plain()),
            "oracle" => ExpertConfig::Oracle,
            "gradient" => ExpertConfig::Gradient(GradientConfig::default()),
            "gradient-pooled" => ExpertConfig::Gradient(GradientConfig::pooled()),
            "gradient-pooled-peak" => ExpertConfig::Gradient(GradientConfig::pooled_peak()),
            other => anyhow::bail!(
                "unknown expert `{other}` (gfoa, gfoa-plain, oracle, gradient, gradient-pooled, \
                 gradient-pooled-peak)"
            ),
        });
    }
    // Only the methods that run a trained policy have a checkpoint here.
    let vote = checkpoint
        .as_deref()
        .map(|dir| common::ensemble_vote(dir, args.vote.vote()))
        .transpose()?;
    let mut policy = common::make_policy(
        &method,
        &config,
        checkpoint.as_deref(),
        common::selection(args.sample_actions),
        vote,
    )?;
    common::say!(
        "method: {method}{}; preset: {}; guidance: {:?}{}{}{}",
        match (common::base_method(&args.method), &checkpoint) {
            ("auto", Some(dir)) => format!(
                " ({} trained policy {} behind the safety shield; `--method sac --checkpoint \
                 {1}` for the policy alone)",
                if args.checkpoint.is_some() {
                    "the"
                } else {
                    "shipped"
                },
                common::display_relative(dir)
            ),
            ("auto", None) => {
                " (no trained policy shipped yet: Tradition = GFOA waypoints + VFH+)".to_owned()
            }
            _ => String::new(),
        },
        config.name,
        config.guidance.mode,
        if config.guidance.mode.uses_expert() {
            format!("; expert: {}", config.guidance.expert.build(0)?.name())
        } else {
            String::new()
        },
        if config.guidance.path_inflation_m > 0.0 {
            format!(
                "; path guidance round seen boxes grown by {} m",
                config.guidance.path_inflation_m
            )
        } else {
            String::new()
        },
        match vote {
            Some(v) if v != EnsembleVote::default() => format!("; ensemble vote: {v}"),
            _ => String::new(),
        },
    );

    let mut env = GasSearchEnv::new(config.clone())?;
    let mut writer = if args.no_record {
        None
    } else {
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("creating {}", args.out.display()))?;
        Some(RecordWriter::create(
            args.out.join("search.mcap"),
            RecordConfig::default(),
        )?)
    };
    let mut last_episode: Option<Episode> = None;
    for e in 0..args.episodes {
        let seed = evaluation_seed(args.seed, e);
        let mut steps = Vec::new();
        let every = args.cloud_every;
        let recording = writer.is_some();
        let summary = run_episode(
            &mut env,
            &mut policy,
            seed,
            (&config.name, args.seed, e),
            &mut |env| {
                if recording {
                    let k = env.info().step;
                    let cloud = every > 0 && k % every == 0;
                    steps.push(common::step_record(env, cloud));
                }
            },
        )?;
        common::say!(
            "episode {e} (seed {seed:#x}): {} after {} steps, return {:.2}, path {:.2} m, distance to source {:.2} -> {:.2} m, {} goals",
            summary.outcome,
            summary.steps,
            summary.episode_return,
            summary.path_length_m,
            summary.initial_distance_m,
            summary.final_distance_m,
            summary.goals_proposed,
        );
        if let Some(w) = writer.as_mut() {
            let mut episode = Episode {
                meta: common::episode_meta(&env, e),
                steps,
            };
            if let (Some(grid), Some(last)) = (
                common::concentration_grid(&env, 0.05)?,
                episode.steps.last_mut(),
            ) {
                last.concentration = Some(grid);
            }
            w.write_episode(&episode)?;
            last_episode = Some(episode);
        }
    }
    if let Some(w) = writer {
        let s = w.finish()?;
        common::say!(
            "recording: {} ({} episodes, {} steps, {} messages)",
            args.out.join("search.mcap").display(),
            s.episodes,
            s.steps,
            s.messages
        );
    }
    if let Some(episode) = last_episode {
        let png = args.out.join("search.png");
        plot_trajectory(&episode, &png, &TrajectoryPlotStyle::default())?;
        common::say!("plot: {} (last episode)", png.display());
    }
    Ok(())
}
