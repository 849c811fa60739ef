//! Write N steps on every channel, read them back, compare field by field.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test helpers abort on failure"
)]

mod common;

use std::io::Cursor;

use approx::assert_relative_eq;
use gasnav_record::{Episode, Obstacle, RecordConfig, RecordError, RecordWriter, Recording};

fn write_to_vec(episodes: &[Episode], config: RecordConfig) -> Vec<u8> {
    let mut w = RecordWriter::new(Cursor::new(Vec::new()), config).unwrap();
    for e in episodes {
        w.write_episode(e).unwrap();
    }
    let (sink, summary) = w.finish_into_inner().unwrap();
    assert_eq!(summary.episodes as usize, episodes.len());
    assert_eq!(
        summary.steps as usize,
        episodes.iter().map(|e| e.steps.len()).sum::<usize>()
    );
    sink.into_inner()
}

fn assert_obstacle_eq(a: &Obstacle, b: &Obstacle) {
    match (a, b) {
        (
            Obstacle::Box {
                centre_m: c1,
                size_m: s1,
                yaw_rad: y1,
            },
            Obstacle::Box {
                centre_m: c2,
                size_m: s2,
                yaw_rad: y2,
            },
        ) => {
            assert_eq!(c1, c2);
            assert_eq!(s1, s2);
            assert_relative_eq!(y1, y2, epsilon = 1e-12);
        }
        (
            Obstacle::Cylinder {
                centre_m: c1,
                radius_m: r1,
                height_m: h1,
            },
            Obstacle::Cylinder {
                centre_m: c2,
                radius_m: r2,
                height_m: h2,
            },
        ) => {
            assert_eq!(c1, c2);
            assert_relative_eq!(r1, r2, epsilon = 1e-15);
            assert_eq!(h1, h2);
        }
        _ => panic!("obstacle kinds differ: {a:?} vs {b:?}"),
    }
}

/// Field-by-field comparison. JSON numbers written by serde_json (shortest round-trip form)
/// come back bit-exact for f64, except quantities rebuilt from quaternions (yaw, mount).
fn assert_episode_eq(read: &Episode, written: &Episode) {
    let (m1, m2) = (&read.meta, &written.meta);
    assert_eq!(m1.episode, m2.episode);
    assert_eq!(m1.seed, m2.seed);
    assert_eq!(m1.scene, m2.scene);
    assert_eq!(m1.dt_s, m2.dt_s);
    assert_eq!(m1.source_m, m2.source_m);
    assert_eq!(m1.robot_radius_m, m2.robot_radius_m);
    assert_eq!(m1.attributes, m2.attributes);
    assert_eq!(
        m1.base_link_from_velodyne.translation,
        m2.base_link_from_velodyne.translation
    );
    assert_relative_eq!(
        m1.base_link_from_velodyne
            .rotation
            .angle_to(&m2.base_link_from_velodyne.rotation),
        0.0,
        epsilon = 1e-12
    );
    assert_eq!(read.steps.len(), written.steps.len());
    for (a, b) in read.steps.iter().zip(&written.steps) {
        assert_eq!(a.step, b.step);
        assert_eq!(a.time_s, b.time_s);
        assert_eq!(a.pose, b.pose);
        assert_eq!(
            a.cloud_velodyne, b.cloud_velodyne,
            "cloud of step {}",
            a.step
        );
        assert_eq!(
            a.obstacles.len(),
            b.obstacles.len(),
            "obstacles of step {}",
            a.step
        );
        for (oa, ob) in a.obstacles.iter().zip(&b.obstacles) {
            assert_obstacle_eq(oa, ob);
        }
        assert_eq!(a.local_goal_m, b.local_goal_m, "goal of step {}", a.step);
        assert_eq!(a.gas, b.gas);
        assert_eq!(a.reward, b.reward);
        assert_eq!(a.events, b.events);
        assert_eq!(a.concentration, b.concentration);
    }
}

#[test]
fn every_channel_round_trips_field_by_field() {
    let episodes = [common::rich_episode(0, 13), common::rich_episode(1, 7)];
    let bytes = write_to_vec(&episodes, RecordConfig::default());
    let rec = Recording::from_bytes(&bytes).unwrap();
    assert!(rec.truncated.is_none());
    assert_eq!(rec.episodes.len(), 2);
    for (r, w) in rec.episodes.iter().zip(&episodes) {
        assert_episode_eq(r, w);
    }
}

#[test]
fn uncompressed_small_chunks_round_trip_through_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let episode = common::rich_episode(3, 9);
    let config = RecordConfig {
        compression: gasnav_record::ChunkCompression::None,
        chunk_size_bytes: 2048,
        ..RecordConfig::default()
    };
    let mut w = RecordWriter::create(&path, config).unwrap();
    w.write_episode(&episode).unwrap();
    w.finish().unwrap();
    let rec = Recording::read(&path).unwrap();
    assert_episode_eq(&rec.episodes[0], &episode);
}

#[test]
fn downsampling_keeps_every_nth_point() {
    let episode = common::rich_episode(0, 3);
    let bytes = write_to_vec(
        std::slice::from_ref(&episode),
        RecordConfig {
            cloud_keep_every: 4,
            ..RecordConfig::default()
        },
    );
    let rec = Recording::from_bytes(&bytes).unwrap();
    for (r, w) in rec.episodes[0].steps.iter().zip(&episode.steps) {
        let expected: Vec<_> = w.cloud_velodyne.iter().step_by(4).copied().collect();
        assert_eq!(r.cloud_velodyne, expected);
    }
    let bytes = write_to_vec(
        std::slice::from_ref(&episode),
        RecordConfig {
            write_clouds: false,
            ..RecordConfig::default()
        },
    );
    let rec = Recording::from_bytes(&bytes).unwrap();
    assert!(rec.steps().all(|s| s.cloud_velodyne.is_empty()));
}

#[test]
fn a_truncated_file_is_recovered_up_to_its_last_complete_chunk() {
    let episodes = [common::rich_episode(0, 10), common::rich_episode(1, 10)];
    let bytes = write_to_vec(
        &episodes,
        RecordConfig {
            chunk_size_bytes: 4096,
            ..RecordConfig::default()
        },
    );
    // Cut the file in the middle of the second episode's data.
    let footer = mcap::read::footer(&bytes).unwrap();
    let data_end = usize::try_from(footer.summary_start).unwrap();
    let cut = &bytes[..data_end * 3 / 4];
    assert!(Recording::from_bytes(cut).is_err());
    let rec = Recording::recover_bytes(cut).unwrap();
    assert!(rec.truncated.is_some());
    assert_episode_eq(&rec.episodes[0], &episodes[0]);
    let partial = &rec.episodes[1];
    assert!(
        partial.steps.len() < episodes[1].steps.len(),
        "{:?} {}",
        rec.truncated,
        bytes.len()
    );
    // Every recovered step is complete and equal to what was written.
    let prefix = Episode {
        meta: episodes[1].meta.clone(),
        steps: episodes[1].steps[..partial.steps.len()].to_vec(),
    };
    assert_episode_eq(partial, &prefix);
}

#[test]
fn dropping_without_finish_still_leaves_a_complete_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dropped.mcap");
    let episode = common::rich_episode(0, 4);
    {
        let mut w = RecordWriter::create(&path, RecordConfig::default()).unwrap();
        w.write_episode(&episode).unwrap();
    }
    let rec = Recording::read(&path).unwrap();
    assert_episode_eq(&rec.episodes[0], &episode);
}

/// A sink that accepts `limit` bytes and then fails every write; the bytes stay shared with
/// the test so it can read what survived.
struct FailingSink {
    inner: std::rc::Rc<std::cell::RefCell<Cursor<Vec<u8>>>>,
    limit: usize,
}

impl std::io::Write for FailingSink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let mut inner = self.inner.borrow_mut();
        if inner.get_ref().len() + buf.len() > self.limit {
            return Err(std::io::Error::other("disk full"));
        }
        inner.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl std::io::Seek for FailingSink {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.inner.borrow_mut().seek(pos)
    }
}

#[test]
fn a_write_error_is_returned_and_earlier_chunks_stay_readable() {
    let config = RecordConfig {
        compression: gasnav_record::ChunkCompression::None,
        ..RecordConfig::default()
    };
    let episodes: Vec<Episode> = (0..12).map(|i| common::rich_episode(i, 6)).collect();
    let full = write_to_vec(&episodes, config.clone());
    let shared = std::rc::Rc::new(std::cell::RefCell::new(Cursor::new(Vec::new())));
    let sink = FailingSink {
        inner: shared.clone(),
        limit: full.len() / 2,
    };
    let mut w = RecordWriter::new(sink, config).unwrap();
    let mut failed = None;
    for (i, e) in episodes.iter().enumerate() {
        if let Err(err) = w.write_episode(e) {
            failed = Some((i, err));
            break;
        }
    }
    let (failed_at, err) = failed.expect("the sink must fail before the end");
    assert!(matches!(err, RecordError::Mcap(_)), "{err}");
    // The writer refuses further use with a typed error.
    let again = w.write_episode(&episodes[0]).unwrap_err();
    assert!(matches!(again, RecordError::WriterClosed(_)), "{again}");
    assert!(matches!(
        w.finish().unwrap_err(),
        RecordError::WriterClosed(_)
    ));
    // Every episode before the failing one was flushed as whole chunks and reads back intact.
    let bytes = shared.borrow().get_ref().clone();
    let rec = Recording::recover_bytes(&bytes).unwrap();
    assert!(
        failed_at >= 2,
        "the test should fail late enough to keep episodes"
    );
    assert!(
        rec.episodes.len() >= failed_at,
        "{} episodes recovered, failed at {failed_at}, {:?}, {} of {} bytes",
        rec.episodes.len(),
        rec.truncated,
        bytes.len(),
        full.len()
    );
    for (r, e) in rec.episodes.iter().zip(&episodes).take(failed_at) {
        assert_episode_eq(r, e);
    }
}

#[test]
fn unwritable_path_is_a_typed_io_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no_such_dir").join("run.mcap");
    let err = RecordWriter::create(&path, RecordConfig::default()).unwrap_err();
    match err {
        RecordError::Io { path: p, .. } => assert_eq!(p, path),
        other => panic!("expected Io, got {other}"),
    }
}

#[test]
fn bad_steps_are_rejected_before_anything_is_written() {
    let mut w = RecordWriter::new(Cursor::new(Vec::new()), RecordConfig::default()).unwrap();
    let episode = common::rich_episode(0, 3);
    assert!(matches!(
        w.write_step(&episode.steps[0]).unwrap_err(),
        RecordError::NoEpisode
    ));
    w.begin_episode(&episode.meta).unwrap();
    w.write_step(&episode.steps[1]).unwrap();
    // Not after the previous step.
    let err = w.write_step(&episode.steps[0]).unwrap_err();
    assert!(matches!(err, RecordError::InvalidData { .. }), "{err}");
    let mut bad = episode.steps[2].clone();
    bad.pose.x_m = f64::NAN;
    assert!(matches!(
        w.write_step(&bad).unwrap_err(),
        RecordError::InvalidData { .. }
    ));
    let mut bad = episode.steps[2].clone();
    bad.reward.insert("total".into(), f64::INFINITY);
    assert!(matches!(
        w.write_step(&bad).unwrap_err(),
        RecordError::InvalidData { .. }
    ));
    let mut bad = episode.steps[2].clone();
    if let Some(g) = bad
        .concentration
        .as_mut()
        .or(Some(&mut episode.steps[0].concentration.clone().unwrap()))
    {
        g.values.pop();
        bad.concentration = Some(g.clone());
    }
    assert!(matches!(
        w.write_step(&bad).unwrap_err(),
        RecordError::InvalidData { .. }
    ));
    // The writer is still usable after rejected input.
    w.write_step(&episode.steps[2]).unwrap();
    let (sink, summary) = w.finish_into_inner().unwrap();
    assert_eq!(summary.steps, 2);
    let rec = Recording::from_bytes(sink.get_ref()).unwrap();
    assert_eq!(rec.episodes[0].steps.len(), 2);
}

#[test]
fn same_input_gives_bit_identical_files() {
    let episodes = [common::rich_episode(0, 5)];
    assert_eq!(
        write_to_vec(&episodes, RecordConfig::default()),
        write_to_vec(&episodes, RecordConfig::default())
    );
}

#[test]
fn recovering_any_prefix_never_panics_and_yields_written_steps() {
    let episodes = [common::rich_episode(0, 6), common::rich_episode(1, 6)];
    let bytes = write_to_vec(
        &episodes,
        RecordConfig {
            chunk_size_bytes: 2048,
            ..RecordConfig::default()
        },
    );
    let mut previous_steps = 0;
    for cut in (0..bytes.len()).step_by(331) {
        let Ok(rec) = Recording::recover_bytes(&bytes[..cut]) else {
            // Only a prefix too short to hold the MCAP magic and header may be refused.
            assert!(cut < 64, "prefix of {cut} bytes refused");
            continue;
        };
        let steps = rec.steps().count();
        assert!(
            steps >= previous_steps,
            "a longer prefix recovered fewer steps"
        );
        previous_steps = steps;
        for (r, w) in rec.episodes.iter().zip(&episodes) {
            let prefix = Episode {
                meta: w.meta.clone(),
                steps: w.steps[..r.steps.len()].to_vec(),
            };
            assert_episode_eq(r, &prefix);
        }
    }
    assert_eq!(previous_steps, 12);
}
