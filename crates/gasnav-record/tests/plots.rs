//! Plots have the requested pixel size and show the trajectory.

#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "test helpers abort on failure"
)]

mod common;

use gasnav_record::{
    LearningCurvesStyle, MetricsTable, RecordError, TRAJECTORY_RGB, TrajectoryPlotStyle,
    plot_learning_curves, plot_trajectory, render_trajectory_rgb,
};

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

fn count_rgb(buffer: &[u8], rgb: (u8, u8, u8)) -> usize {
    buffer
        .chunks_exact(3)
        .filter(|p| (p[0], p[1], p[2]) == rgb)
        .count()
}

#[test]
fn trajectory_png_has_the_size_and_the_trajectory_colour() {
    let dir = tempfile::tempdir().unwrap();
    let episode = common::rich_episode(0, 40);
    let style = TrajectoryPlotStyle {
        width_px: 640,
        height_px: 480,
        ..TrajectoryPlotStyle::default()
    };
    let path = dir.path().join("trajectory.png");
    plot_trajectory(&episode, &path, &style).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(png_size(&bytes), (640, 480));

    let rgb = render_trajectory_rgb(&episode, &style).unwrap();
    assert_eq!(rgb.len(), 640 * 480 * 3);
    // The fixture moves about 4.5 m; at a few tens of px per metre the 2 px line covers
    // hundreds of pixels.
    let on_path = count_rgb(&rgb, TRAJECTORY_RGB);
    assert!(on_path > 200, "{on_path} trajectory pixels");
    // Not blank: many distinct colours (map, obstacles, markers).
    let mut colours: Vec<(u8, u8, u8)> = rgb.chunks_exact(3).map(|p| (p[0], p[1], p[2])).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 20, "{} colours", colours.len());
}

#[test]
fn a_one_step_episode_has_no_trajectory_line_but_still_plots() {
    let episode = common::rich_episode(0, 1);
    let rgb = render_trajectory_rgb(&episode, &TrajectoryPlotStyle::default()).unwrap();
    assert_eq!(count_rgb(&rgb, TRAJECTORY_RGB), 0);
}

#[test]
fn trajectory_svg_is_written_with_text() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trajectory.svg");
    let style = TrajectoryPlotStyle {
        title: "episode 0".into(),
        ..TrajectoryPlotStyle::default()
    };
    plot_trajectory(&common::rich_episode(0, 10), &path, &style).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.contains("width=\"800\"") && svg.contains("height=\"800\""));
    assert!(svg.contains("episode 0") && svg.contains("x [m]"));
    assert!(svg.contains("#E614E6"), "trajectory colour missing");
}

#[test]
fn plot_errors_are_typed() {
    let dir = tempfile::tempdir().unwrap();
    let episode = common::rich_episode(0, 3);
    let style = TrajectoryPlotStyle::default();
    let err = plot_trajectory(&episode, dir.path().join("missing/x.png"), &style).unwrap_err();
    assert!(matches!(err, RecordError::Io { .. }), "{err}");
    let err = plot_trajectory(&episode, dir.path().join("x.jpg"), &style).unwrap_err();
    assert!(matches!(err, RecordError::Plot(_)), "{err}");
    let tiny = TrajectoryPlotStyle {
        width_px: 0,
        ..TrajectoryPlotStyle::default()
    };
    assert!(matches!(
        render_trajectory_rgb(&episode, &tiny).unwrap_err(),
        RecordError::InvalidData { .. }
    ));
    let mut empty = episode.clone();
    empty.steps.clear();
    assert!(matches!(
        render_trajectory_rgb(&empty, &style).unwrap_err(),
        RecordError::InvalidData { .. }
    ));
}

fn metrics_csv(rows: usize, with_losses: bool) -> String {
    let mut s = String::from(if with_losses {
        "episode,step,return,success,collision,loss_actor,loss_critic,alpha,entropy\n"
    } else {
        "return,success\n"
    });
    for i in 0..rows {
        let x = i as f64;
        let ret = -5.0 + 0.1 * x + (x * 0.7).sin();
        let success = u8::from(i % 3 == 0 && i > rows / 3);
        if with_losses {
            let loss = if i % 10 == 7 {
                String::new()
            } else {
                format!("{}", 1.0 / (1.0 + x))
            };
            s.push_str(&format!(
                "{i},{},{ret},{success},{},{loss},{},{},{}\n",
                200 * i,
                u8::from(i % 5 == 0),
                2.0 / (1.0 + x),
                0.2 * (-0.01 * x).exp(),
                1.2 - 0.005 * x
            ));
        } else {
            s.push_str(&format!("{ret},{success}\n"));
        }
    }
    s
}

#[test]
fn learning_curves_png_has_the_size_and_the_return_colour() {
    let dir = tempfile::tempdir().unwrap();
    let table = MetricsTable::parse(&metrics_csv(120, true)).unwrap();
    let style = LearningCurvesStyle {
        width_px: 900,
        height_px: 600,
        window: 10,
    };
    let path = dir.path().join("curves.png");
    plot_learning_curves(&table, &path, &style).unwrap();
    assert_eq!(png_size(&std::fs::read(&path).unwrap()), (900, 600));
    let svg = dir.path().join("curves.svg");
    plot_learning_curves(&table, &svg, &style).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    for colour in ["#143CAA", "#1EA028", "#8228AA", "#009696"] {
        assert!(text.contains(colour), "missing {colour}");
    }
}

#[test]
fn learning_curves_leave_out_panels_without_data() {
    let dir = tempfile::tempdir().unwrap();
    // What `train` writes to eval.csv: no losses, no temperature.
    let table = MetricsTable::parse(&metrics_csv(30, false)).unwrap();
    let svg = dir.path().join("eval.svg");
    plot_learning_curves(&table, &svg, &LearningCurvesStyle::default()).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("episode return") && text.contains("success / collision rate"));
    assert!(!text.contains("losses") && !text.contains("alpha / entropy"));
    let full = dir.path().join("full.svg");
    let table = MetricsTable::parse(&metrics_csv(30, true)).unwrap();
    plot_learning_curves(&table, &full, &LearningCurvesStyle::default()).unwrap();
    let text = std::fs::read_to_string(&full).unwrap();
    for title in [
        "episode return",
        "success / collision rate",
        "losses",
        "alpha / entropy",
    ] {
        assert!(text.contains(title), "missing {title}");
    }
}

#[test]
fn learning_curves_tolerate_missing_columns_but_not_empty_tables() {
    let dir = tempfile::tempdir().unwrap();
    let table = MetricsTable::parse(&metrics_csv(30, false)).unwrap();
    plot_learning_curves(
        &table,
        dir.path().join("few.png"),
        &LearningCurvesStyle::default(),
    )
    .unwrap();
    let empty = MetricsTable::parse("episode,return\n").unwrap();
    let err = plot_learning_curves(
        &empty,
        dir.path().join("e.png"),
        &LearningCurvesStyle::default(),
    )
    .unwrap_err();
    assert!(matches!(err, RecordError::InvalidData { .. }));
}
