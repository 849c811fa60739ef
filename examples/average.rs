//! Weight averaging: one actor whose every weight is the mean of several actors of one training
//! run (as in stochastic weight averaging), written as a policy directory that `evaluate`,
//! `select` and `search` load like any other.
//!
//! ```sh
//! # the mean of a run's last three kept actors (docs/training.md, "Session 13")
//! cargo run --release --example average -- --run out/train63-wait --last 3 --out out/avg63
//! # named actors
//! cargo run --release --example average -- --actors out/train63-wait/evaluated/1000 \
//!   --actors out/train63-wait/evaluated/1050 --out out/avg63-two
//! ```
//!
//! Every input must hold `actor.safetensors`, `network.json` and `task.toml`, the last two
//! byte-identical across the inputs (the same architecture and the same observation images).
//! Writes `actor.safetensors`, copies of `network.json` and `task.toml`, and `average.md` (the
//! inputs, in order) into `--out`. Nothing is written unless every input loads.

mod common;

use anyhow::{Context, Result};
use clap::Parser;
use gasnav::sac::{Environment, Network, NetworkConfig, load_actor, save_actor};
use gasnav::sim::Action;
use gasnav::task::{GasSearchEnv, TaskConfig};
use std::path::{Path, PathBuf};

#[derive(Parser, Debug)]
#[command(about = "Average the weights of several actors of one training run")]
struct Args {
    /// Training output directory whose last `--last` kept actors (`evaluated/<episode>/`) are
    /// averaged.
    #[arg(long, conflicts_with = "actors", requires = "last")]
    run: Option<PathBuf>,
    /// How many of `--run`'s kept actors, counted back from its last episode.
    #[arg(long, requires = "run")]
    last: Option<usize>,
    /// A policy directory to average; repeat for each (instead of `--run`).
    #[arg(long, required_unless_present = "run")]
    actors: Vec<PathBuf>,
    /// Output policy directory.
    #[arg(long)]
    out: PathBuf,
}

/// The text of `dir/name`, with the path in the error.
fn read(dir: &Path, name: &str) -> Result<String> {
    let path = dir.join(name);
    std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))
}

/// The input directories: `--actors` as given, or `--run`'s last `--last` kept actors.
fn inputs(args: &Args) -> Result<Vec<PathBuf>> {
    let Some(run) = &args.run else {
        return Ok(args.actors.clone());
    };
    let last = args.last.context("--run needs --last")?;
    anyhow::ensure!(last > 0, "--last must be at least 1");
    let kept = common::evaluated_actors(run, 0)?;
    anyhow::ensure!(
        kept.len() >= last,
        "{} keeps {} actors, fewer than --last {last}",
        run.display(),
        kept.len()
    );
    Ok(kept[kept.len() - last..]
        .iter()
        .map(|(_, dir)| dir.clone())
        .collect())
}

/// The mean actor of `dirs`, and the `network.json` and `task.toml` text they share.
fn average(dirs: &[PathBuf]) -> Result<(Network, String, String)> {
    let first = dirs.first().context("no actors to average")?;
    let network_text = read(first, "network.json")?;
    let task_text = read(first, "task.toml")?;
    for dir in &dirs[1..] {
        anyhow::ensure!(
            read(dir, "network.json")? == network_text,
            "{}/network.json differs from {}'s: only actors of one architecture average",
            dir.display(),
            first.display()
        );
        anyhow::ensure!(
            read(dir, "task.toml")? == task_text,
            "{}/task.toml differs from {}'s: only actors of one task average",
            dir.display(),
            first.display()
        );
    }
    let network: NetworkConfig = serde_json::from_str(&network_text)
        .with_context(|| format!("parsing {}/network.json", first.display()))?;
    let task = TaskConfig::from_toml_str(&task_text)
        .with_context(|| format!("parsing {}/task.toml", first.display()))?;
    let spec = GasSearchEnv::new(task)?.spec();
    let actors = dirs
        .iter()
        .map(|dir| {
            let path = dir.join("actor.safetensors");
            load_actor(&path, &network, spec, Action::COUNT)
                .with_context(|| format!("loading {}", path.display()))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut mean = actors[0].clone();
    mean.set_mean_of(&actors.iter().collect::<Vec<_>>())?;
    Ok((mean, network_text, task_text))
}

fn main() -> Result<()> {
    let args = Args::parse();
    let dirs = inputs(&args)?;
    let (mean, network_text, task_text) = average(&dirs)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    save_actor(args.out.join("actor.safetensors"), &mean)?;
    for (name, text) in [("network.json", &network_text), ("task.toml", &task_text)] {
        let path = args.out.join(name);
        std::fs::write(&path, text).with_context(|| format!("writing {}", path.display()))?;
    }
    let mut md = format!(
        "Weight average of {} actors (`average`; every weight the mean of theirs):\n\n",
        dirs.len()
    );
    for dir in &dirs {
        md.push_str(&format!("- `{}`\n", dir.display()));
    }
    let path = args.out.join("average.md");
    std::fs::write(&path, md).with_context(|| format!("writing {}", path.display()))?;
    common::say!(
        "averaged {} actor{} -> {}",
        dirs.len(),
        if dirs.len() == 1 { "" } else { "s" },
        args.out.join("actor.safetensors").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averaging_refuses_mismatched_or_missing_inputs() {
        let root = std::env::temp_dir().join(format!("gasnav-average-{}", std::process::id()));
        let (a, b) = (root.join("a"), root.join("b"));
        for dir in [&a, &b] {
            std::fs::create_dir_all(dir).unwrap();
            std::fs::write(dir.join("network.json"), "{}").unwrap();
            std::fs::write(dir.join("task.toml"), "").unwrap();
        }
        std::fs::write(b.join("task.toml"), "[scene]\n").unwrap();
        let err = average(&[a.clone(), b.clone()]).unwrap_err();
        assert!(format!("{err:#}").contains("task.toml differs"), "{err:#}");
        std::fs::write(b.join("network.json"), "[]").unwrap();
        let err = average(&[a.clone(), b]).unwrap_err();
        assert!(
            format!("{err:#}").contains("network.json differs"),
            "{err:#}"
        );
        let err = average(&[root.join("missing")]).unwrap_err();
        assert!(format!("{err:#}").contains("reading"), "{err:#}");
        assert!(average(&[]).is_err());
        std::fs::remove_dir_all(&root).unwrap();
    }
}
