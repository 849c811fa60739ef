//! [`plot_learning_curves`]: four panels from a [`MetricsTable`].

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{RecordError, Result};
use crate::metrics::{MetricsTable, moving_average};
use crate::plot::{ImageFormat, check_size, check_writable, plot_err};

/// Size and smoothing of a learning-curve plot.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LearningCurvesStyle {
    /// Image width, px.
    pub width_px: u32,
    /// Image height, px.
    pub height_px: u32,
    /// Moving-average window, episodes (>= 1).
    pub window: usize,
}

impl Default for LearningCurvesStyle {
    fn default() -> Self {
        Self {
            width_px: 1200,
            height_px: 800,
            window: 20,
        }
    }
}

/// Colour of the raw return line.
pub const RETURN_RGB: (u8, u8, u8) = (150, 190, 240);
/// Colour of the moving-average return line.
pub const RETURN_MEAN_RGB: (u8, u8, u8) = (20, 60, 170);
/// Colour of the success-rate line.
pub const SUCCESS_RGB: (u8, u8, u8) = (30, 160, 40);
/// Colour of the collision-rate line.
pub const COLLISION_RGB: (u8, u8, u8) = (210, 30, 30);
/// Colour of the actor-loss line.
pub const LOSS_ACTOR_RGB: (u8, u8, u8) = (130, 40, 170);
/// Colour of the critic-loss line.
pub const LOSS_CRITIC_RGB: (u8, u8, u8) = (240, 140, 0);
/// Colour of the temperature line.
pub const ALPHA_RGB: (u8, u8, u8) = (130, 80, 30);
/// Colour of the entropy line.
pub const ENTROPY_RGB: (u8, u8, u8) = (0, 150, 150);

/// One panel: title, series and an optional fixed y range.
type PanelSpec<'a> = (&'a str, &'a [Series], Option<(f64, f64)>);

struct Series {
    values: Vec<f64>,
    color: (u8, u8, u8),
}

/// Draws the learning curves of `table` to `path` (`.png` or `.svg`).
///
/// Panels (in this order: top left, top right, bottom left, bottom right; one row when only
/// two or fewer have data) and line colours, the legend of the text-free PNG output (SVG adds
/// panel titles and axes):
///
/// | panel        | series (colour)                                                          |
/// |--------------|---------------------------------------------------------------------------|
/// | return       | `return` per episode (light blue), its moving average (dark blue)       |
/// | success      | moving averages of `success` (green) and `collision` (red), in [0, 1]   |
/// | losses       | `loss_actor` (purple), `loss_critic` (orange)                           |
/// | temperature  | `alpha` (brown), `entropy` (teal)                                       |
///
/// A missing column leaves its series out, and a panel none of whose columns is there is left
/// out (a table of evaluations, with `return`, `success` and `collision` only, gives the top two
/// side by side); a table with none of the columns gives the return panel's empty frame.
///
/// # Errors
/// [`RecordError::InvalidData`] for a table without rows, a zero window or a bad image size;
/// [`RecordError::Io`] if `path` cannot be written; [`RecordError::Plot`] for a bad extension
/// or a drawing failure.
pub fn plot_learning_curves(
    table: &MetricsTable,
    path: impl AsRef<Path>,
    style: &LearningCurvesStyle,
) -> Result<()> {
    let path = path.as_ref();
    let format = ImageFormat::from_path(path)?;
    check_size(style.width_px, style.height_px)?;
    if table.is_empty() {
        return Err(RecordError::invalid("metrics table", "has no rows to plot"));
    }
    if style.window == 0 {
        return Err(RecordError::invalid(
            "learning-curve window",
            "must be >= 1",
        ));
    }
    check_writable(path)?;
    let size = (style.width_px, style.height_px);
    match format {
        ImageFormat::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            draw_curves(&root, table, style.window, false)?;
            root.present().map_err(plot_err)
        }
        ImageFormat::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            draw_curves(&root, table, style.window, true)?;
            root.present().map_err(plot_err)
        }
    }
}

fn draw_curves<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    table: &MetricsTable,
    window: usize,
    text: bool,
) -> Result<()> {
    root.fill(&WHITE).map_err(plot_err)?;
    let x = table.episode_axis();
    let col = |name: &str| table.column(name).map(<[f64]>::to_vec);
    let mut ret = Vec::new();
    if let Some(r) = col("return") {
        let mean = moving_average(&r, window);
        ret.push(Series {
            values: r,
            color: RETURN_RGB,
        });
        ret.push(Series {
            values: mean,
            color: RETURN_MEAN_RGB,
        });
    }
    let rate = |name: &str, color| {
        col(name).map(|v| Series {
            values: moving_average(&v, window),
            color,
        })
    };
    let rates: Vec<Series> = [
        rate("success", SUCCESS_RGB),
        rate("collision", COLLISION_RGB),
    ]
    .into_iter()
    .flatten()
    .collect();
    let plain = |name: &str, color| col(name).map(|values| Series { values, color });
    let losses: Vec<Series> = [
        plain("loss_actor", LOSS_ACTOR_RGB),
        plain("loss_critic", LOSS_CRITIC_RGB),
    ]
    .into_iter()
    .flatten()
    .collect();
    let temps: Vec<Series> = [plain("alpha", ALPHA_RGB), plain("entropy", ENTROPY_RGB)]
        .into_iter()
        .flatten()
        .collect();
    let all: [PanelSpec<'_>; 4] = [
        ("episode return", &ret, None),
        ("success / collision rate", &rates, Some((0.0, 1.0))),
        ("losses", &losses, None),
        ("alpha / entropy", &temps, None),
    ];
    // Panels with data only (the return panel's frame when none has any), in this order; two
    // or fewer share one row.
    let mut specs: Vec<PanelSpec<'_>> = all.into_iter().filter(|p| !p.1.is_empty()).collect();
    if specs.is_empty() {
        specs.push(all[0]);
    }
    let layout = if specs.len() <= 2 {
        (1, specs.len())
    } else {
        (2, 2)
    };
    let panels = root.split_evenly(layout);
    for (area, (title, series, fixed)) in panels.iter().zip(specs) {
        draw_panel(
            area,
            &x,
            series,
            fixed,
            if text { Some(title) } else { None },
        )?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: &[f64],
    series: &[Series],
    fixed_y: Option<(f64, f64)>,
    title: Option<&str>,
) -> Result<()> {
    let finite = |v: &&f64| v.is_finite();
    let (x0, x1) = x
        .iter()
        .filter(finite)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let (x0, x1) = if x0.is_finite() && x1 > x0 {
        (x0, x1)
    } else {
        (0.0, 1.0)
    };
    let (y0, y1) = fixed_y.unwrap_or_else(|| {
        let (lo, hi) = series
            .iter()
            .flat_map(|s| s.values.iter())
            .filter(finite)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            (0.0, 1.0)
        } else if hi - lo < 1e-12 {
            (lo - 0.5, hi + 0.5)
        } else {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    });
    let mut builder = ChartBuilder::on(area);
    builder.margin(12);
    if let Some(t) = title {
        builder
            .caption(t, ("sans-serif", 18))
            .x_label_area_size(30)
            .y_label_area_size(50);
    }
    let mut chart = builder
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(plot_err)?;
    if title.is_some() {
        chart
            .configure_mesh()
            .x_desc("episode")
            .draw()
            .map_err(plot_err)?;
    } else {
        let frame = vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)];
        chart
            .draw_series(std::iter::once(PathElement::new(frame, BLACK)))
            .map_err(plot_err)?;
    }
    for s in series {
        // Split the line at missing values instead of bridging them.
        let mut segment: Vec<(f64, f64)> = Vec::new();
        let mut segments = Vec::new();
        for (&xi, &yi) in x.iter().zip(&s.values) {
            if xi.is_finite() && yi.is_finite() {
                segment.push((xi, yi));
            } else if !segment.is_empty() {
                segments.push(std::mem::take(&mut segment));
            }
        }
        if !segment.is_empty() {
            segments.push(segment);
        }
        let color = RGBColor(s.color.0, s.color.1, s.color.2);
        chart
            .draw_series(
                segments
                    .into_iter()
                    .map(|seg| PathElement::new(seg, color.stroke_width(2))),
            )
            .map_err(plot_err)?;
    }
    Ok(())
}
