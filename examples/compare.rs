//! Paired SNR and CR differences of two methods on the same evaluation episodes.
//!
//! Reads `episodes.csv` files written by the `evaluate` example and prints, per preset, the mean
//! difference A − B over seed indices with its standard error (gasnav-task's
//! `paired_differences`). A side named several times is a group: per episode its outcome is the
//! group's mean (e.g. the actors of two training runs). Per preset it also counts the episodes
//! whose success changed and gives the one-sided sign test that A succeeds less often
//! (`PairedRow::sign_test_p_below`), the second half of the shield rules since session 23, and
//! whether A *falls* there (`PairedRow::falls`). Below the table it sums the presets
//! (`paired_total`): successes and collisions of each side, and their difference per seed index,
//! as the training rules since session 24 count them.
//!
//! ```sh
//! # the shipped Raw Data actor against the shipped integrated policy, both behind the shield:
//! cargo run --release --example evaluate -- --methods raw+shield,sac+shield --out out/both
//! cargo run --release --example compare -- \
//!   --a out/both/episodes.csv:raw+shield --b out/both/episodes.csv:sac+shield
//! # two runs against two runs:
//! cargo run --release --example compare -- --a out/r1/episodes.csv:sac --a out/r2/episodes.csv:sac \
//!   --b out/r3/episodes.csv:raw --b out/r4/episodes.csv:raw
//! ```

mod common;

use anyhow::{Context, Result, bail};
use clap::Parser;
use gasnav::task::{
    EpisodeSummary, PairedEstimate, Preset, episodes_from_csv, paired_differences, paired_total,
};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(about = "Paired SNR / CR differences A - B on the same evaluation episodes")]
struct Args {
    /// Side A: `PATH:METHOD` (an episodes.csv and a method in it); repeat for a group.
    #[arg(long = "a", required = true)]
    a: Vec<String>,
    /// Side B: `PATH:METHOD`; repeat for a group.
    #[arg(long = "b", required = true)]
    b: Vec<String>,
}

/// One `PATH:METHOD` side member: that method's episodes in that file.
fn load(spec: &str) -> Result<Vec<EpisodeSummary>> {
    let Some((path, method)) = spec.rsplit_once(':') else {
        bail!("`{spec}` is not PATH:METHOD");
    };
    let path = PathBuf::from(path);
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let episodes: Vec<EpisodeSummary> = episodes_from_csv(&text)
        .with_context(|| format!("parsing {}", path.display()))?
        .into_iter()
        .filter(|e| e.method == method)
        .collect();
    if episodes.is_empty() {
        bail!("{} has no episodes of method `{method}`", path.display());
    }
    Ok(episodes)
}

/// `scale` x the estimate with its standard error (100 for percentage points, 1 for episodes).
fn show(e: &PairedEstimate, scale: f64) -> String {
    e.standard_error.map_or_else(
        || format!("{:+.1}", scale * e.mean),
        |se| format!("{:+.1} ± {:.1}", scale * e.mean, scale * se),
    )
}

fn main() -> Result<()> {
    let args = Args::parse();
    let a = args.a.iter().map(|s| load(s)).collect::<Result<Vec<_>>>()?;
    let b = args.b.iter().map(|s| load(s)).collect::<Result<Vec<_>>>()?;
    let a_refs: Vec<&[EpisodeSummary]> = a.iter().map(Vec::as_slice).collect();
    let b_refs: Vec<&[EpisodeSummary]> = b.iter().map(Vec::as_slice).collect();
    let rows = paired_differences(&a_refs, &b_refs)?;
    if rows.is_empty() {
        bail!("the two sides share no episode (same presets, seed indices and episodes?)");
    }
    common::say!("A = {}\nB = {}\n", args.a.join(" + "), args.b.join(" + "));
    common::say!(
        "| Environment | Style | episodes | SNR A − B | CR A − B | successes gained / lost by A | sign test p (A below) | A falls |"
    );
    common::say!("|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let (style, size) = Preset::by_name(&r.preset).map_or_else(
            |_| (r.preset.clone(), String::new()),
            |p| {
                let l = p.label();
                (l.style, l.size)
            },
        );
        common::say!(
            "| {style} | {size} | {} | {} | {} | +{} / −{} | {:.3} | {} |",
            r.episodes,
            show(&r.success, 100.0),
            show(&r.collision, 100.0),
            r.success_gained,
            r.success_lost,
            r.sign_test_p_below(),
            if r.falls() { "yes" } else { "no" }
        );
    }
    common::say!("\npoints, mean over seed indices ± standard error (test episodes only)");
    if let Some(t) = paired_total(&a_refs, &b_refs)? {
        common::say!(
            "\nover the {} presets ({} episodes, {} seed indices):\n\
             - successes: A {:.1}, B {:.1}; A − B per seed index {}\n\
             - collisions: A {:.1}, B {:.1}; A − B per seed index {}",
            t.presets,
            t.episodes,
            t.seeds,
            t.successes_a,
            t.successes_b,
            show(&t.success, 1.0),
            t.collisions_a,
            t.collisions_b,
            show(&t.collision, 1.0)
        );
    }
    Ok(())
}
