//! SNR, CR and NT of chosen methods on chosen presets, as the paper's Table II or III.
//!
//! ```sh
//! # Table III rows of Tradition and the random floor, 5 seeds x 100 episodes:
//! cargo run --release --example evaluate -- --methods tradition,random --seeds 5 --episodes 100
//! # Table II (navigation only) for greedy on two presets:
//! cargo run --release --example evaluate -- --table ii --methods greedy --presets sr-4x4-10,sr-8x8-40
//! ```
//! Writes `episodes.csv` (one line per episode) and `table.md` into `--out`; with
//! `--audit-collisions` also `collisions.csv` and `collisions.md` (gasnav-task's
//! `collision_audit`: what each collision touched, who moved, and how many steps before it the
//! robot could still have kept clear, with the four actions and with a reverse); with
//! `--audit-perception` also `perception.md` (gasnav-task's `perception_audit`: how well each
//! shielded method's tracked movers match the simulator's moving obstacles).

mod common;

use anyhow::{Context, Result};
use clap::Parser;
use gasnav::expert::ExpertConfig;
use gasnav::task::{
    Evaluation, EvaluationConfig, Metrics, PRESETS, PlumeModelConfig, Preset, TableMode,
    collision_audit_table, evaluate, perception_audit_table, table_ii, table_iii,
    write_collisions_csv, write_episodes_csv,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(about = "Evaluate methods on the paper's presets (Tables II/III)")]
struct Args {
    /// Comma-separated methods: tradition, greedy, random, sac (the trained integrated policy),
    /// raw (the trained Raw Data policy, evaluated with raw-concentration input); a `+shield`
    /// suffix (e.g. `sac+shield`) adds the swept-footprint safety shield (not in the paper).
    #[arg(long, default_value = "tradition,random")]
    methods: String,
    /// Comma-separated presets, or `all`.
    #[arg(long, default_value = "all")]
    presets: String,
    /// `iii`: gas-source search with GFOA guidance; `ii`: navigation only (goal given).
    #[arg(long, default_value = "iii")]
    table: String,
    /// Independent seeds.
    #[arg(long, default_value_t = 5)]
    seeds: u32,
    /// Episodes per seed.
    #[arg(long, default_value_t = 100)]
    episodes: u32,
    /// First evaluation seed index.
    #[arg(long, default_value_t = 0)]
    first_seed: u32,
    /// Step limit override (default 200).
    #[arg(long)]
    max_steps: Option<u32>,
    /// LiDAR azimuth columns override (default 1800).
    #[arg(long)]
    lidar_columns: Option<usize>,
    /// Keep starts the robot cannot leave (the scenes of the tables before session 15; by
    /// default they are redrawn, gasnav-task's `EpisodeConfig::start_escape_steps`).
    #[arg(long)]
    keep_trapped_starts: bool,
    /// The safety shield's settings (`+shield`; not in the paper).
    #[command(flatten)]
    shield: common::ShieldArgs,
    #[command(flatten)]
    guide: common::GuideArgs,
    #[command(flatten)]
    image: common::ImageArgs,
    #[command(flatten)]
    vote: common::VoteArgs,
    /// A TOML file holding one gas field (`gasnav_task::PlumeModelConfig`, the `[plume]` table of
    /// a task.toml, e.g. `model = "grid"` with `[solver]` `wind_mps = [0.1, 0.0]`) used in every
    /// preset instead of the paper's Gaussian (Table III only; not in the paper).
    #[arg(long)]
    plume: Option<PathBuf>,
    /// A TOML file holding one expert (`gasnav_expert::ExpertConfig`, the `[guidance.expert]`
    /// table of a task.toml, e.g. `kind = "gradient"` with `window_proposals = 8`) used instead of
    /// the preset's GFOA and of a policy's own expert, by every method that reads an expert
    /// (Table III only).
    #[arg(long)]
    expert: Option<PathBuf>,
    /// Additive Gaussian noise on every gas reading, in the field's concentration units (the
    /// Gaussian's peak is 1; default 0: the paper's ideal sensors; not in the paper).
    #[arg(long)]
    sensor_noise: Option<f64>,
    /// Multiplicative Gaussian noise on every gas reading, a fraction of the true reading
    /// (default 0).
    #[arg(long)]
    sensor_noise_relative: Option<f64>,
    /// Lower bound on GFOA's Eq. 1 step, m (default: gasnav-task's 0.3 m; 0 = the paper's step).
    #[arg(long)]
    gfoa_min_step_m: Option<f64>,
    /// Checkpoint directory for `sac` (default: the shipped policy): an actor directory, or an
    /// ensemble of them (a directory with an `ensemble.toml`).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Checkpoint directory for `raw` (default: the shipped `policies/raw/`); an ensemble too.
    #[arg(long)]
    raw_checkpoint: Option<PathBuf>,
    /// Sample the trained policy's actions from its distribution (seeded per episode) instead
    /// of taking the likeliest (`sac`, `raw`; the tables in docs/results.md say which they use).
    #[arg(long)]
    sample_actions: bool,
    /// Run seeds one after another instead of in parallel.
    #[arg(long)]
    sequential: bool,
    /// Audit every collision (not in the paper; slower): writes collisions.csv and
    /// collisions.md.
    #[arg(long)]
    audit_collisions: bool,
    /// Compare what each shielded method tracked as moving obstacles with the simulator's at
    /// every decision (not in the paper): how often a near mover was seen, per speed band, the
    /// tracked velocities' errors and the false movers; writes perception.md.
    #[arg(long)]
    audit_perception: bool,
    /// Output directory for episodes.csv and table.md.
    #[arg(long, default_value = "out/evaluate")]
    out: PathBuf,
}

/// The TOML table in `path` (the file of the Table III option `flag`, which holds `what`), if
/// given.
fn gas_search_table<T: serde::de::DeserializeOwned>(
    path: Option<&std::path::Path>,
    mode: TableMode,
    flag: &str,
    what: &str,
) -> Result<Option<T>> {
    let Some(path) = path else {
        return Ok(None);
    };
    anyhow::ensure!(
        mode == TableMode::GasSearch,
        "{flag} needs --table iii (Table II has no gas field and no expert)"
    );
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let table =
        toml::from_str(&text).with_context(|| format!("{} is not {what}", path.display()))?;
    Ok(Some(table))
}

fn main() -> Result<()> {
    let args = Args::parse();
    let mode = match args.table.as_str() {
        "iii" | "III" | "3" => TableMode::GasSearch,
        "ii" | "II" | "2" => TableMode::Navigation,
        other => anyhow::bail!("unknown table `{other}` (ii, iii)"),
    };
    let presets: Vec<Preset> = if args.presets == "all" {
        PRESETS.to_vec()
    } else {
        args.presets
            .split(',')
            .map(|n| Preset::by_name(n.trim()))
            .collect::<Result<_, _>>()?
    };
    let plume: Option<PlumeModelConfig> =
        gas_search_table(args.plume.as_deref(), mode, "--plume", "a gas-field table")?;
    let expert: Option<ExpertConfig> =
        gas_search_table(args.expert.as_deref(), mode, "--expert", "an expert table")?;
    if let (Some(e), Some(path)) = (&expert, &args.expert) {
        e.validate()
            .with_context(|| format!("the expert in {}", path.display()))?;
    }
    let methods: Vec<String> = args
        .methods
        .split(',')
        .map(|m| m.trim().to_owned())
        .collect();
    let checkpoint = args.checkpoint.clone().or_else(common::shipped_policy);
    let raw_checkpoint = args
        .raw_checkpoint
        .clone()
        .or_else(common::shipped_raw_policy);
    let selection = common::selection(args.sample_actions);
    let run = EvaluationConfig {
        seeds: args.seeds,
        episodes_per_seed: args.episodes,
        first_seed_index: args.first_seed,
        parallel: !args.sequential,
        audit_collisions: args.audit_collisions,
        audit_perception: args.audit_perception,
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    common::write_command_line(&args.out)?;

    let total = (presets.len() * methods.len()) as u64 * u64::from(args.seeds);
    let bar = ProgressBar::new(total);
    if let Ok(style) = ProgressStyle::with_template("{bar:40} {pos}/{len} seeds {elapsed} {msg}") {
        bar.set_style(style);
    }
    let started = std::time::Instant::now();
    let mut all_episodes = Vec::new();
    let mut all_collisions = Vec::new();
    let mut perception = Vec::new();
    let mut results: Vec<Vec<Option<Evaluation>>> = Vec::new();
    for preset in &presets {
        let mut config = preset.config(mode);
        if let Some(n) = args.max_steps {
            config.episode.max_steps = n;
        }
        if let Some(c) = args.lidar_columns {
            config.lidar.columns = c;
        }
        if args.keep_trapped_starts {
            config.episode.start_escape_steps = 0;
        }
        if let Some(p) = &plume {
            config.plume = p.clone();
        }
        if let Some(std) = args.sensor_noise {
            config.sensor_noise.std = std;
        }
        if let Some(r) = args.sensor_noise_relative {
            config.sensor_noise.relative_std = r;
        }
        args.shield.apply(&mut config);
        args.guide.apply(&mut config);
        args.image.apply(&mut config);
        let mut row = Vec::new();
        for method in &methods {
            bar.set_message(format!("{} {method}", preset.name));
            let cell_checkpoint = if common::base_method(method) == "raw" {
                raw_checkpoint.as_deref()
            } else {
                checkpoint.as_deref()
            };
            let mut cell_config = common::method_config(method, config.clone(), cell_checkpoint)?;
            if let Some(e) = expert
                && cell_config.guidance.mode.uses_expert()
            {
                cell_config.guidance.expert = e;
                cell_config.guidance.max_steps_per_goal = None;
            }
            if let (Some(m), ExpertConfig::Gfoa(g)) =
                (args.gfoa_min_step_m, &mut cell_config.guidance.expert)
            {
                g.min_step_m = m;
            }
            let result = evaluate(
                &cell_config,
                || {
                    common::make_policy(
                        method,
                        &cell_config,
                        cell_checkpoint,
                        selection,
                        args.vote.vote(),
                    )
                    .map_err(|e| gasnav::task::TaskError::Policy {
                        policy: method.clone(),
                        reason: format!("{e:#}"),
                    })
                },
                &run,
                &|_| bar.inc(1),
            )?;
            all_episodes.extend(result.episodes.iter().cloned());
            all_collisions.extend(result.collisions.iter().cloned());
            if let Some(p) = &result.perception {
                perception.push((preset.name.to_owned(), method.clone(), p.clone()));
            }
            row.push(Some(result));
        }
        results.push(row);
    }
    bar.finish_and_clear();

    let table = if mode == TableMode::Navigation && methods.len() == 1 {
        let rows: Vec<_> = presets
            .iter()
            .zip(&results)
            .map(|(p, r)| {
                (
                    p.label(),
                    r.first().and_then(|e| e.as_ref()).map(|e| &e.metrics),
                )
            })
            .collect();
        table_ii(&rows)
    } else {
        let names: Vec<&str> = methods.iter().map(String::as_str).collect();
        let rows: Vec<_> = presets
            .iter()
            .zip(&results)
            .map(|(p, r)| {
                let cells: Vec<Option<&Metrics>> =
                    r.iter().map(|e| e.as_ref().map(|e| &e.metrics)).collect();
                (p.label(), cells)
            })
            .collect();
        table_iii(&names, &rows)
    };
    common::say!("{table}");
    common::say!(
        "{} episodes ({} seeds x {} episodes per cell) in {:.1} s",
        all_episodes.len(),
        args.seeds,
        args.episodes,
        started.elapsed().as_secs_f64()
    );
    let csv = args.out.join("episodes.csv");
    write_episodes_csv(&csv, &all_episodes)?;
    std::fs::write(args.out.join("table.md"), &table)?;
    common::say!(
        "episodes: {}\ntable: {}",
        csv.display(),
        args.out.join("table.md").display()
    );
    if args.audit_collisions {
        let audit = collision_audit_table(&all_collisions);
        common::say!("{audit}");
        let csv = args.out.join("collisions.csv");
        write_collisions_csv(&csv, &all_collisions)?;
        std::fs::write(args.out.join("collisions.md"), &audit)?;
        common::say!("collisions: {}", csv.display());
    }
    if args.audit_perception {
        let audit = perception_audit_table(&perception);
        common::say!("{audit}");
        let path = args.out.join("perception.md");
        std::fs::write(&path, &audit)?;
        common::say!("perception: {}", path.display());
    }
    Ok(())
}
