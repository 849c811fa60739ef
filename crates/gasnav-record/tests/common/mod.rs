//! Fixtures shared by the integration tests.

#![allow(dead_code, reason = "each test file uses a subset")]
#![allow(clippy::unwrap_used, reason = "test fixtures abort on failure")]

use gasnav_record::{
    ConcentrationGrid, Episode, EpisodeMeta, Event, EventKind, EventLevel, GasReadings, Obstacle,
    Pose2, RingSample, StepRecord,
};
use nalgebra::{Isometry3, Point2, Point3, Vector2, Vector3};

/// An episode exercising every field: moving obstacles of both shapes whose count changes,
/// a goal that appears and disappears, wind on some steps, events of every kind, two grids.
pub(crate) fn rich_episode(index: u32, steps: u32) -> Episode {
    let mut meta = EpisodeMeta::new(
        index,
        u64::MAX - u64::from(index),
        format!("scene {index}"),
        0.5,
        Point3::new(3.25, -1.5, 0.1),
    );
    meta.base_link_from_velodyne = Isometry3::new(
        Vector3::new(-0.032, 0.01, 0.172),
        Vector3::new(0.0, 0.0, 0.3),
    );
    meta.attributes.insert("expert".into(), "gfoa".into());
    let steps = (0..steps)
        .map(|k| {
            let t = 0.5 * f64::from(k) + 0.123_456_789;
            let kf = f64::from(k);
            let mut s = StepRecord::new(
                k,
                t,
                Pose2::new(0.1 * kf, -0.05 * kf, ((0.7 * kf) % 6.0) - 3.0),
            );
            s.cloud_velodyne = (0..(50 + k))
                .map(|i| {
                    let i = i as f32;
                    Point3::new(0.1 * i + 1e-7, -0.3 * i, 0.01 * i - 0.2)
                })
                .collect();
            s.obstacles = (0..(3 + k % 3))
                .map(|i| {
                    let c = Point2::new(1.0 + f64::from(i) + 0.01 * kf, 2.0 - 0.02 * kf);
                    if i % 2 == 0 {
                        Obstacle::floor_box(
                            c,
                            Vector3::new(0.2, 0.3, 0.3),
                            0.1 * f64::from(i) - 0.2,
                        )
                    } else {
                        Obstacle::floor_cylinder(c, 0.15, 0.9)
                    }
                })
                .collect();
            s.local_goal_m = (k % 4 != 3).then(|| Point2::new(2.0 + 0.25 * f64::from(k / 4), 1.0));
            s.gas = GasReadings {
                at_robot: 0.001 * kf + 1e-9,
                ring: (0..6)
                    .map(|i| RingSample {
                        position_m: Point2::new(0.1 * kf + 0.1 * f64::from(i), 0.2),
                        concentration: f64::from(i) * 0.37 + kf,
                    })
                    .collect(),
                wind_m_s: (k % 2 == 0).then(|| Vector2::new(0.5, -0.1 * kf)),
            };
            s.reward = [
                ("yaw", 0.01 * kf),
                ("obstacle", -0.3),
                ("guide", 1.0 / 3.0),
                ("total", kf * 0.1 - 0.29),
            ]
            .into_iter()
            .map(|(n, v)| (n.to_owned(), v))
            .collect();
            let kind = EventKind::ALL[k as usize % EventKind::ALL.len()];
            s.events
                .push(Event::new(kind, format!("event at step {k}")));
            if k % 5 == 0 {
                s.events.push(Event {
                    kind: EventKind::Note,
                    level: EventLevel::Debug,
                    message: String::new(),
                });
            }
            if k == 0 || k == steps / 2 {
                s.concentration = Some(
                    ConcentrationGrid::sample(Point2::new(-0.5, -2.0), 0.25, 12, 9, |p| {
                        (p.x - 3.25).abs() + kf + p.y
                    })
                    .unwrap(),
                );
            }
            s
        })
        .collect();
    Episode { meta, steps }
}
