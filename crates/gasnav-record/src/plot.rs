//! [`plot_trajectory`]: one episode drawn from above, over its concentration map.

use std::path::Path;

use nalgebra::Point2;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::episode::Episode;
use crate::error::{RecordError, Result};

/// Trajectory colour of the plots (magenta), exact in PNG output.
pub const TRAJECTORY_RGB: (u8, u8, u8) = (230, 20, 230);
/// Source colour of the plots (red).
pub const SOURCE_RGB: (u8, u8, u8) = (220, 20, 20);
/// Local-goal colour of the plots (cyan).
pub const GOAL_RGB: (u8, u8, u8) = (0, 190, 255);
/// Obstacle colour of the plots (grey).
pub const OBSTACLE_RGB: (u8, u8, u8) = (110, 110, 110);

/// Output format of a plot file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// PNG bitmap, no text (see the module docs).
    Png,
    /// SVG, with a title and axis captions.
    Svg,
}

impl ImageFormat {
    /// The format named by a path's extension (`png` or `svg`, any case).
    ///
    /// # Errors
    /// [`RecordError::Plot`] for any other extension.
    pub fn from_path(path: &Path) -> Result<Self> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Self::Png),
            Some("svg") => Ok(Self::Svg),
            _ => Err(RecordError::Plot(format!(
                "{} has neither a .png nor a .svg extension",
                path.display()
            ))),
        }
    }
}

/// Size and content of a trajectory plot.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryPlotStyle {
    /// Image width, px.
    pub width_px: u32,
    /// Image height, px.
    pub height_px: u32,
    /// Margin added around the scene's extent, m.
    pub margin_m: f64,
    /// Title (SVG only).
    pub title: String,
}

impl Default for TrajectoryPlotStyle {
    fn default() -> Self {
        Self {
            width_px: 800,
            height_px: 800,
            margin_m: 0.2,
            title: String::new(),
        }
    }
}

pub(crate) fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

pub(crate) fn plot_err(e: impl std::fmt::Display) -> RecordError {
    RecordError::Plot(e.to_string())
}

/// Checks that `path` can be created before plotters writes to it, so an unwritable path is a
/// typed I/O error rather than a backend message.
pub(crate) fn check_writable(path: &Path) -> Result<()> {
    std::fs::File::create(path)
        .map(drop)
        .map_err(|e| RecordError::io(path, e))
}

/// Draws `episode` from above to `path` (`.png` or `.svg`): concentration map (the episode's
/// last grid), obstacles (of the last step), trajectory, start, source and local goals.
///
/// Without a TrueType feature plotters cannot rasterise text (its fallback font *panics* when
/// asked to draw into a bitmap), and this workspace must not depend on system font libraries.
/// So PNG plots carry no text at all and are read by colour, while SVG plots add a title and
/// axis captions (SVG text is drawn by the viewer). The legend, for both formats:
///
/// | element                | colour (RGB)                          | mark               |
/// |------------------------|---------------------------------------|--------------------|
/// | concentration          | white (low) -> orange -> brown (high) | filled cells       |
/// | obstacles              | grey (110, 110, 110)                  | filled footprints  |
/// | trajectory             | [`TRAJECTORY_RGB`] magenta            | 2 px line          |
/// | start                  | black ring, white fill                | circle             |
/// | source                 | [`SOURCE_RGB`] red                    | filled circle      |
/// | local goals            | [`GOAL_RGB`] cyan                     | crosses            |
/// | grid lines             | light grey, every 1 m                 | thin lines         |
///
/// # Errors
/// [`RecordError::InvalidData`] for an episode without steps or a zero image size;
/// [`RecordError::Io`] if `path` cannot be written; [`RecordError::Plot`] for a bad extension
/// or a drawing failure.
pub fn plot_trajectory(
    episode: &Episode,
    path: impl AsRef<Path>,
    style: &TrajectoryPlotStyle,
) -> Result<()> {
    let path = path.as_ref();
    let format = ImageFormat::from_path(path)?;
    check_size(style.width_px, style.height_px)?;
    check_writable(path)?;
    let size = (style.width_px, style.height_px);
    match format {
        ImageFormat::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw_trajectory(&root, episode, style, false)?;
            root.present().map_err(plot_err)
        }
        ImageFormat::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw_trajectory(&root, episode, style, true)?;
            root.present().map_err(plot_err)
        }
    }
}

/// Renders the PNG version of [`plot_trajectory`] into an RGB buffer (`width * height * 3`
/// bytes, row-major, top row first), e.g. to inspect or test a plot without decoding a file.
///
/// # Errors
/// As [`plot_trajectory`], without the file errors.
pub fn render_trajectory_rgb(episode: &Episode, style: &TrajectoryPlotStyle) -> Result<Vec<u8>> {
    check_size(style.width_px, style.height_px)?;
    let mut buffer = vec![0u8; style.width_px as usize * style.height_px as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (style.width_px, style.height_px))
            .into_drawing_area();
        draw_trajectory(&root, episode, style, false)?;
        root.present().map_err(plot_err)?;
    }
    Ok(buffer)
}

pub(crate) fn check_size(width_px: u32, height_px: u32) -> Result<()> {
    if width_px < 32 || height_px < 32 || width_px > 16_384 || height_px > 16_384 {
        return Err(RecordError::invalid(
            "plot size",
            format!("{width_px}x{height_px} px; each side must be 32..=16384"),
        ));
    }
    Ok(())
}

/// Scene extent: grid, obstacles, trajectory, goals and source, plus the margin, widened so a
/// metre has the same length in x and y on the given pixel area.
fn extent(episode: &Episode, margin_m: f64, aspect: f64) -> Option<(f64, f64, f64, f64)> {
    let mut pts: Vec<Point2<f64>> = episode.trajectory_m();
    pts.extend(episode.local_goals_m());
    pts.push(Point2::new(
        episode.meta.source_m.x,
        episode.meta.source_m.y,
    ));
    if let Some(last) = episode.steps.last() {
        pts.extend(last.obstacles.iter().flat_map(|o| o.footprint_m()));
    }
    if let Some(g) = episode.last_concentration() {
        pts.push(g.origin_m);
        pts.push(Point2::new(
            g.origin_m.x + f64::from(g.width) * g.resolution_m,
            g.origin_m.y + f64::from(g.height) * g.resolution_m,
        ));
    }
    let (mut x0, mut x1, mut y0, mut y1) = pts
        .iter()
        .filter(|p| p.x.is_finite() && p.y.is_finite())
        .fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), p| (a.min(p.x), b.max(p.x), c.min(p.y), d.max(p.y)),
        );
    if !(x0.is_finite() && y0.is_finite()) {
        return None;
    }
    let m = margin_m.max(0.0);
    (x0, x1, y0, y1) = (x0 - m, x1 + m, y0 - m, y1 + m);
    let (w, h) = ((x1 - x0).max(1e-3), (y1 - y0).max(1e-3));
    if w / h < aspect {
        let extra = 0.5 * (h * aspect - w);
        (x0, x1) = (x0 - extra, x1 + extra);
    } else {
        let extra = 0.5 * (w / aspect - h);
        (y0, y1) = (y0 - extra, y1 + extra);
    }
    Some((x0, x1, y0, y1))
}

/// White -> orange -> brown for t in [0, 1].
fn heat(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let lerp = |a: f64, b: f64, s: f64| (a + (b - a) * s).round().clamp(0.0, 255.0) as u8;
    let (a, b, s) = if t < 0.5 {
        ((255.0, 255.0, 255.0), (255.0, 150.0, 30.0), 2.0 * t)
    } else {
        ((255.0, 150.0, 30.0), (130.0, 45.0, 0.0), 2.0 * t - 1.0)
    };
    RGBColor(lerp(a.0, b.0, s), lerp(a.1, b.1, s), lerp(a.2, b.2, s))
}

fn draw_trajectory<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    episode: &Episode,
    style: &TrajectoryPlotStyle,
    text: bool,
) -> Result<()> {
    if episode.steps.is_empty() {
        return Err(RecordError::invalid("episode", "has no steps to plot"));
    }
    root.fill(&WHITE).map_err(plot_err)?;
    let mut builder = ChartBuilder::on(root);
    builder.margin(10);
    if text {
        builder
            .caption(&style.title, ("sans-serif", 20))
            .x_label_area_size(35)
            .y_label_area_size(45);
    }
    let (w_px, h_px) = root.dim_in_pixel();
    let label_px = if text {
        (45.0, 35.0 + 30.0)
    } else {
        (0.0, 0.0)
    };
    let aspect = (f64::from(w_px) - 20.0 - label_px.0) / (f64::from(h_px) - 20.0 - label_px.1);
    let Some((x0, x1, y0, y1)) = extent(episode, style.margin_m, aspect.max(1e-3)) else {
        return Err(RecordError::invalid(
            "episode",
            "has no finite positions to plot",
        ));
    };
    let mut chart = builder
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    if text {
        chart
            .configure_mesh()
            .x_desc("x [m]")
            .y_desc("y [m]")
            .draw()
            .map_err(plot_err)?;
    }
    if let Some(g) = episode.last_concentration()
        && let Some((lo, hi)) = g.finite_range()
    {
        let span = f64::from(hi - lo).max(f64::MIN_POSITIVE);
        let r = g.resolution_m;
        chart
            .draw_series((0..g.height).flat_map(|j| {
                (0..g.width).filter_map(move |i| {
                    let v = g.get(i, j)?;
                    let x = g.origin_m.x + f64::from(i) * r;
                    let y = g.origin_m.y + f64::from(j) * r;
                    Some(Rectangle::new(
                        [(x, y), (x + r, y + r)],
                        heat(f64::from(v - lo) / span).filled(),
                    ))
                })
            }))
            .map_err(plot_err)?;
    }
    if !text {
        // Light 1 m grid in place of the labelled mesh.
        let grey = RGBColor(215, 215, 215);
        let lines = (x0.ceil() as i64..=x1.floor() as i64)
            .map(|x| vec![(x as f64, y0), (x as f64, y1)])
            .chain(
                (y0.ceil() as i64..=y1.floor() as i64)
                    .map(|y| vec![(x0, y as f64), (x1, y as f64)]),
            );
        chart
            .draw_series(lines.map(|l| PathElement::new(l, grey)))
            .map_err(plot_err)?;
    }
    if let Some(last) = episode.steps.last() {
        chart
            .draw_series(last.obstacles.iter().map(|o| {
                let pts: Vec<(f64, f64)> = o.footprint_m().iter().map(|p| (p.x, p.y)).collect();
                Polygon::new(pts, rgb(OBSTACLE_RGB).filled())
            }))
            .map_err(plot_err)?;
    }
    let traj: Vec<(f64, f64)> = episode.trajectory_m().iter().map(|p| (p.x, p.y)).collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            traj.clone(),
            rgb(TRAJECTORY_RGB).stroke_width(2),
        )))
        .map_err(plot_err)?;
    chart
        .draw_series(
            episode
                .local_goals_m()
                .iter()
                .map(|g| Cross::new((g.x, g.y), 5, rgb(GOAL_RGB).stroke_width(2))),
        )
        .map_err(plot_err)?;
    if let Some(&start) = traj.first() {
        chart
            .draw_series([
                Circle::new(start, 6, WHITE.filled()),
                Circle::new(start, 6, BLACK.stroke_width(2)),
            ])
            .map_err(plot_err)?;
    }
    let s = (episode.meta.source_m.x, episode.meta.source_m.y);
    chart
        .draw_series([
            Circle::new(s, 7, rgb(SOURCE_RGB).filled()),
            Circle::new(s, 7, BLACK.stroke_width(1)),
        ])
        .map_err(plot_err)?;
    if !text {
        // Frame around the plot area.
        let frame = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)];
        chart
            .draw_series(std::iter::once(PathElement::new(frame, BLACK)))
            .map_err(plot_err)?;
    }
    Ok(())
}
