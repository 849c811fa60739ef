//! Writes a synthetic 200-step episode with full 16 x 1800 clouds to an MCAP file, reads it
//! back, and draws its trajectory plot (PNG and SVG) and learning curves from a generated
//! metrics CSV. Prints sizes and timings.
//!
//! `cargo run --release -p gasnav-record --example record_demo -- [OUT_DIR]` (default `out/gasnav-record`)

use std::io::Write as _;
use std::time::Instant;

use gasnav_record::{
    ConcentrationGrid, Episode, EpisodeMeta, Event, EventKind, GasReadings, LearningCurvesStyle,
    MetricsTable, Obstacle, Pose2, RecordConfig, RecordWriter, Recording, RingSample, StepRecord,
    TrajectoryPlotStyle, plot_learning_curves, plot_trajectory,
};
use nalgebra::{Point2, Point3, Vector3};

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

fn synthetic_episode() -> anyhow::Result<Episode> {
    let source = Point3::new(3.3, 3.2, 0.1);
    let meta = EpisodeMeta::new(0, 42, "S_r 4x4, 30 boxes (synthetic)", 0.5, source);
    let obstacles: Vec<Obstacle> = (0..30)
        .map(|i| {
            let a = f64::from(i) * 2.39996;
            let r = 0.6 + 1.4 * (f64::from(i) / 30.0).sqrt();
            let c = Point2::new(2.0 + r * a.cos(), 2.0 + r * a.sin());
            if i % 5 == 0 {
                Obstacle::floor_cylinder(c, 0.1, 0.4)
            } else {
                Obstacle::floor_box(c, Vector3::new(0.2, 0.2, 0.3), a)
            }
        })
        .collect();
    let grid = ConcentrationGrid::sample(Point2::origin(), 0.05, 80, 80, |p| {
        let d = p - Point2::new(source.x, source.y);
        (-(d.x * d.x + d.y * d.y) / 1.5).exp()
    })?;
    let mut goal = Point2::new(1.0, 1.0);
    let steps = (0..200u32)
        .map(|k| {
            let t = f64::from(k) * 0.5;
            let s = f64::from(k) / 199.0;
            let pose = Pose2::new(
                0.4 + 2.9 * s + 0.25 * (9.0 * s).sin(),
                0.4 + 2.8 * s * s + 0.2 * (7.0 * s).cos() - 0.2,
                (9.0 * s).cos().atan2(1.0),
            );
            let mut cloud = Vec::with_capacity(16 * 1800);
            for ch in 0..16u16 {
                let elev = (-15.0 + 2.0 * f32::from(ch)).to_radians();
                for col in 0..1800u16 {
                    let az = f32::from(col) * 0.2_f32.to_radians();
                    let r = 1.2 + 0.9 * (3.0 * az + 0.02 * k as f32).sin().abs();
                    cloud.push(Point3::new(
                        r * elev.cos() * az.cos(),
                        r * elev.cos() * az.sin(),
                        r * elev.sin(),
                    ));
                }
            }
            let mut step = StepRecord::new(k, t, pose);
            step.cloud_velodyne = cloud;
            step.obstacles.clone_from(&obstacles);
            if k % 25 == 0 {
                goal = Point2::new(pose.x_m + 0.4, pose.y_m + 0.35);
                step.events.push(Event::new(
                    EventKind::GoalChange,
                    format!("goal ({:.2}, {:.2})", goal.x, goal.y),
                ));
            }
            step.local_goal_m = Some(goal);
            let c = |p: Point2<f64>| {
                (-((p.x - source.x).powi(2) + (p.y - source.y).powi(2)) / 1.5).exp()
            };
            step.gas = GasReadings {
                at_robot: c(pose.position()),
                ring: (0..8)
                    .map(|i| {
                        let a = f64::from(i) * std::f64::consts::TAU / 8.0;
                        let p = Point2::new(pose.x_m + 0.1 * a.cos(), pose.y_m + 0.1 * a.sin());
                        RingSample {
                            position_m: p,
                            concentration: c(p),
                        }
                    })
                    .collect(),
                wind_m_s: None,
            };
            step.reward
                .insert("total".to_owned(), 0.01 * (9.0 * s).sin());
            if k == 0 {
                step.concentration = Some(grid.clone());
            }
            if k == 199 {
                step.events
                    .push(Event::new(EventKind::Success, "source reached"));
            }
            step
        })
        .collect();
    Ok(Episode { meta, steps })
}

fn main() -> anyhow::Result<()> {
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "out/gasnav-record".to_owned()),
    );
    std::fs::create_dir_all(&out)?;
    let episode = synthetic_episode()?;
    for (name, config) in [
        ("full", RecordConfig::default()),
        (
            "keep_every_4",
            RecordConfig {
                cloud_keep_every: 4,
                ..RecordConfig::default()
            },
        ),
    ] {
        let path = out.join(format!("episode_{name}.mcap"));
        let start = Instant::now();
        let mut w = RecordWriter::create(&path, config)?;
        w.write_episode(&episode)?;
        w.finish()?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let mb = std::fs::metadata(&path)?.len() as f64 / 1e6;
        let start = Instant::now();
        let rec = Recording::read(&path)?;
        let read_ms = start.elapsed().as_secs_f64() * 1e3;
        say!(
            "{name}: {mb:.2} MB, write {ms:.0} ms, read {read_ms:.0} ms ({} steps) -> {}",
            rec.episodes[0].steps.len(),
            path.display()
        );
    }
    let style = TrajectoryPlotStyle {
        title: "synthetic episode 0".to_owned(),
        ..TrajectoryPlotStyle::default()
    };
    for ext in ["png", "svg"] {
        let path = out.join(format!("trajectory.{ext}"));
        plot_trajectory(&episode, &path, &style)?;
        say!("wrote {}", path.display());
    }
    let mut csv = String::from(
        "episode,step,return,success,collision,loss_actor,loss_critic,alpha,entropy\n",
    );
    for i in 0..300u32 {
        let x = f64::from(i);
        let success = u8::from((x * 0.618).fract() < x / 400.0);
        csv.push_str(&format!(
            "{i},{},{},{success},{},{},{},{},{}\n",
            200 * i,
            -8.0 + 0.03 * x + (x * 0.9).sin(),
            u8::from((x * 0.414).fract() < 0.3 - x / 1500.0),
            0.5 / (1.0 + 0.02 * x),
            2.0 / (1.0 + 0.05 * x),
            0.2 * (-0.005 * x).exp(),
            1.38 - 0.002 * x
        ));
    }
    let csv_path = out.join("metrics.csv");
    std::fs::write(&csv_path, csv)?;
    let table = MetricsTable::read(&csv_path)?;
    for ext in ["png", "svg"] {
        let path = out.join(format!("learning_curves.{ext}"));
        plot_learning_curves(&table, &path, &LearningCurvesStyle::default())?;
        say!("wrote {}", path.display());
    }
    Ok(())
}
