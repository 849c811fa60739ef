//! Writing a 200-step episode with full 16 x 1800 VLP-16 clouds, with and without cloud
//! downsampling. The file size of each variant is printed once before timing.
//!
//! `cargo bench -p gasnav-record --bench write_episode -- --warm-up-time 1 --measurement-time 3`

#![allow(missing_docs, reason = "criterion macros generate undocumented items")]
#![allow(clippy::unwrap_used, reason = "a benchmark aborts on failure")]

use std::hint::black_box;
use std::io::Cursor;

use criterion::{Criterion, criterion_group, criterion_main};
use gasnav_record::{
    ConcentrationGrid, Episode, EpisodeMeta, Event, EventKind, GasReadings, Obstacle, Pose2,
    RecordConfig, RecordWriter, RingSample, StepRecord,
};
use nalgebra::{Point2, Point3, Vector3};

/// A synthetic but realistic episode: the robot drives a spiral in a 4 x 4 m room with 30 boxes;
/// each scan hits walls at a range that varies with azimuth, so the cloud does not compress to
/// nothing.
fn episode(steps: u32) -> Episode {
    let meta = EpisodeMeta::new(0, 42, "S_r 4x4, 30 boxes", 0.5, Point3::new(3.2, 3.1, 0.1));
    let obstacles: Vec<Obstacle> = (0..30)
        .map(|i| {
            let a = f64::from(i) * 0.7;
            Obstacle::floor_box(
                Point2::new(2.0 + 1.5 * a.cos(), 2.0 + 1.5 * a.sin()),
                Vector3::new(0.2, 0.2, 0.3),
                a,
            )
        })
        .collect();
    let grid = ConcentrationGrid::sample(Point2::origin(), 0.05, 80, 80, |p| {
        (-((p.x - 3.2).powi(2) + (p.y - 3.1).powi(2)) / 0.8).exp()
    })
    .unwrap();
    let steps = (0..steps)
        .map(|k| {
            let t = f64::from(k) * 0.5;
            let pose = Pose2::new(
                2.0 + 0.01 * t * (0.3 * t).cos(),
                2.0 + 0.01 * t * (0.3 * t).sin(),
                0.3 * t,
            );
            let mut cloud = Vec::with_capacity(16 * 1800);
            for ch in 0..16u16 {
                let elev = (-15.0 + 2.0 * f32::from(ch)).to_radians();
                for col in 0..1800u16 {
                    let az = f32::from(col) * 0.2_f32.to_radians();
                    let r = 1.5 + 0.8 * (3.0 * az + 0.01 * k as f32).sin().abs();
                    cloud.push(Point3::new(
                        r * elev.cos() * az.cos(),
                        r * elev.cos() * az.sin(),
                        r * elev.sin(),
                    ));
                }
            }
            let mut s = StepRecord::new(k, t, pose);
            s.cloud_velodyne = cloud;
            s.obstacles.clone_from(&obstacles);
            s.local_goal_m = Some(Point2::new(2.5, 2.5));
            s.gas = GasReadings {
                at_robot: 0.1,
                ring: (0..8)
                    .map(|i| RingSample {
                        position_m: Point2::new(pose.x_m + 0.1 * f64::from(i).cos(), pose.y_m),
                        concentration: 0.01 * f64::from(i),
                    })
                    .collect(),
                wind_m_s: None,
            };
            s.reward = [
                ("yaw", 0.1),
                ("obstacle", -0.2),
                ("guide", 0.3),
                ("step", -0.01),
                ("total", 0.19),
            ]
            .into_iter()
            .map(|(n, v)| (n.to_owned(), v))
            .collect();
            if k % 20 == 0 {
                s.events
                    .push(Event::new(EventKind::GoalChange, "new local goal"));
            }
            if k == 0 {
                s.concentration = Some(grid.clone());
            }
            s
        })
        .collect();
    Episode { meta, steps }
}

fn write(ep: &Episode, config: &RecordConfig) -> usize {
    let mut w = RecordWriter::new(Cursor::new(Vec::new()), config.clone()).unwrap();
    w.write_episode(ep).unwrap();
    let (sink, _) = w.finish_into_inner().unwrap();
    sink.into_inner().len()
}

fn bench(c: &mut Criterion) {
    let ep = episode(200);
    let variants = [
        ("full_cloud", RecordConfig::default()),
        (
            "keep_every_4",
            RecordConfig {
                cloud_keep_every: 4,
                ..RecordConfig::default()
            },
        ),
        (
            "keep_every_16",
            RecordConfig {
                cloud_keep_every: 16,
                ..RecordConfig::default()
            },
        ),
        (
            "no_cloud",
            RecordConfig {
                write_clouds: false,
                ..RecordConfig::default()
            },
        ),
    ];
    let mut group = c.benchmark_group("write_200_step_episode");
    group.sample_size(10);
    for (name, config) in &variants {
        let bytes = write(&ep, config);
        #[allow(clippy::print_stdout, reason = "the bench reports file sizes")]
        {
            println!("{name}: {:.2} MB", bytes as f64 / 1e6);
        }
        group.bench_function(*name, |b| b.iter(|| black_box(write(&ep, config))));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
