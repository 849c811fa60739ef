//! Evidence table for docs/experts.md: every expert drives an idealised point robot (no
//! obstacles) to the source of (a) the paper's Gaussian field and (b) a noisy, intermittent
//! Gaussian plume with wind, plus the GFOA ablation on a two-Gaussian field with a local optimum.
//!
//! `cargo run --release -p gasnav-expert --example expert_table -- 500`
//! (the argument is the number of seeds per row; default 500).

#[path = "../tests/common/mod.rs"]
mod common;

use common::{
    EpisodeOutcome, PointRobotConfig, gaussian_scenario, plume_scenario, two_gaussian_scenario,
};
use gasnav_expert::{ExpertConfig, GfoaConfig};
use std::io::Write as _;

/// `println!` minus its panic: a reader that has gone away (`| head`) ends the report, never
/// the run; other write errors are returned.
macro_rules! say {
    ($($arg:tt)*) => {
        if let Err(e) = writeln!(std::io::stdout().lock(), $($arg)*)
            && e.kind() != std::io::ErrorKind::BrokenPipe
        {
            return Err(e.into());
        }
    };
}

fn experts() -> Vec<(&'static str, ExpertConfig)> {
    use gasnav_expert::{BraitenbergConfig, GradientConfig, RunAndTumbleConfig, SurgeCastConfig};
    vec![
        ("oracle", ExpertConfig::Oracle),
        (
            "GFOA (+reverse +Cauchy)",
            ExpertConfig::Gfoa(GfoaConfig::default()),
        ),
        (
            "GFOA plain (Eq. 1-2, half-Cauchy)",
            ExpertConfig::Gfoa(GfoaConfig::plain()),
        ),
        (
            "GFOA plain, literal signed Cauchy",
            ExpertConfig::Gfoa(GfoaConfig {
                cauchy_step: gasnav_expert::CauchyStep::Signed,
                ..GfoaConfig::plain()
            }),
        ),
        (
            "run-and-tumble",
            ExpertConfig::RunAndTumble(RunAndTumbleConfig::default()),
        ),
        (
            "Braitenberg 2b",
            ExpertConfig::Braitenberg(BraitenbergConfig::default()),
        ),
        (
            "surge-cast",
            ExpertConfig::SurgeCast(SurgeCastConfig::default()),
        ),
        (
            "surge-cast, threshold only (loss_ratio 0, downwind 0.1 m)",
            ExpertConfig::SurgeCast(SurgeCastConfig {
                loss_ratio: 0.0,
                cast_downwind_m: 0.1,
                ..SurgeCastConfig::default()
            }),
        ),
        (
            "gradient ascent",
            ExpertConfig::Gradient(GradientConfig::default()),
        ),
        (
            "gradient ascent pooled over 8 proposals (1 per step, goal 1 m ahead)",
            ExpertConfig::Gradient(GradientConfig::pooled()),
        ),
        (
            "gradient ascent pooled over 8 proposals, goal at the fitted peak when nearer",
            ExpertConfig::Gradient(GradientConfig::pooled_peak()),
        ),
    ]
}

fn summarise(outcomes: &[EpisodeOutcome]) -> (f64, f64, f64) {
    let n = outcomes.len() as f64;
    let ok: Vec<_> = outcomes.iter().filter(|o| o.success).collect();
    let rate = ok.len() as f64 / n;
    let mean_steps = if ok.is_empty() {
        f64::NAN
    } else {
        ok.iter().map(|o| f64::from(o.steps)).sum::<f64>() / ok.len() as f64
    };
    let mean_final = outcomes.iter().map(|o| o.final_distance_m).sum::<f64>() / n;
    (rate, mean_steps, mean_final)
}

/// Mean steps of the successes, or "n/a" without any.
fn steps(mean: f64) -> String {
    if mean.is_nan() {
        "n/a".to_owned()
    } else {
        format!("{mean:.1}")
    }
}

fn main() -> anyhow::Result<()> {
    let seeds: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(500);
    let cfg = PointRobotConfig::default();
    say!(
        "seeds per row: {seeds}; budget {} steps of {} m; success within {} m",
        cfg.max_steps,
        cfg.step_m,
        cfg.success_radius_m
    );
    say!();
    say!(
        "| expert | Gaussian SR | steps | mean plume SR | steps | intermittent plume SR | steps |"
    );
    say!("|---|---|---|---|---|---|---|");
    for (label, ec) in experts() {
        let mut expert = ec.build(0)?;
        let mut gauss = Vec::new();
        let mut plume = Vec::new();
        let mut mean_plume = Vec::new();
        for seed in 0..seeds {
            let mut f = gaussian_scenario(seed);
            gauss.push(f.run(expert.as_mut(), &cfg, seed, |_, _| {}));
            let mut f = plume_scenario(seed);
            plume.push(f.clone().run(expert.as_mut(), &cfg, seed, |_, _| {}));
            f.field.intermittency = 0.0;
            f.field.noise_sigma = 0.0;
            mean_plume.push(f.run(expert.as_mut(), &cfg, seed, |_, _| {}));
        }
        let (gr, gs, _) = summarise(&gauss);
        let (mr, ms, _) = summarise(&mean_plume);
        let (pr, ps, _) = summarise(&plume);
        say!(
            "| {label} | {:.1}% | {} | {:.1}% | {} | {:.1}% | {} |",
            100.0 * gr,
            steps(gs),
            100.0 * mr,
            steps(ms),
            100.0 * pr,
            steps(ps)
        );
    }
    say!();
    let ablation_cfg = PointRobotConfig {
        max_steps: 400,
        ..cfg
    };
    say!(
        "GFOA ablation, two Gaussians (weak 0.5 @ 1 m, strong 1.0 @ 3 m), budget {} steps:",
        ablation_cfg.max_steps
    );
    say!();
    say!("| strong-source bearing spread | plain | +reverse | +Cauchy | +reverse +Cauchy |");
    say!("|---|---|---|---|---|");
    for half_deg in [30.0f64, 90.0, 180.0] {
        let mut row = format!("| +-{half_deg:.0} deg |");
        for (rev, cau) in [(false, false), (true, false), (false, true), (true, true)] {
            let mut expert = ExpertConfig::Gfoa(GfoaConfig {
                reverse_learning: rev,
                cauchy_learning: cau,
                ..GfoaConfig::default()
            })
            .build(0)?;
            let mut outs = Vec::new();
            for seed in 0..seeds {
                let mut f = two_gaussian_scenario(seed, half_deg.to_radians());
                outs.push(f.run(expert.as_mut(), &ablation_cfg, seed, |_, _| {}));
            }
            let (r, s, _) = summarise(&outs);
            row.push_str(&format!(" {:.1}% ({s:.0}) |", 100.0 * r));
        }
        say!("{row}");
    }
    Ok(())
}
