//! Renders each model's concentration map (log colour scale, viridis) to PNG.
//!
//! ```text
//! cargo run -p gasnav-plume --example plume_maps -- [OUT_DIR] [PIXELS_PER_M]
//! ```
//!
//! Writes `OUT_DIR/plume_maps.png` (five panels, left to right: isotropic Gaussian, Gaussian
//! plume in wind, filament snapshot after 40 s, obstacle-aware grid solution with potential
//! flow, the grid solution exported to JSON and re-imported), one PNG per panel, and the
//! exported `grid_field.json`. Default `OUT_DIR`: `target/plume_maps`. Obstacles are grey,
//! the source is a white dot; colours span four decades below each panel's maximum.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use gasnav_plume::{
    Bounds2, ConcentrationField, FieldFile, FilamentConfig, FilamentModel, GaussianPlume,
    GaussianSourceConfig, Grid2, GridPlumeConfig, GridSolver, ImportedField, IsotropicGaussian,
    ObstacleMask, OutsidePolicy, WindPlumeConfig,
};
use nalgebra::{Point2, Point3, Vector2};
use plotters::prelude::*;

const WIDTH_M: f64 = 8.0;
const HEIGHT_M: f64 = 6.0;
const SOURCE: Point3<f64> = Point3::new(1.5, 3.0, 0.2);
const SENSOR_Z_M: f64 = 0.2;
const DECADES: f64 = 4.0;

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

fn is_obstacle(p: Point2<f64>) -> bool {
    let box_a = (p.x - 3.5).abs() < 0.3 && (p.y - 3.4).abs() < 0.8;
    let box_b = (p.x - 5.5).abs() < 0.4 && (p.y - 1.8).abs() < 0.4;
    box_a || box_b
}

struct Panel {
    name: &'static str,
    field: Box<dyn ConcentrationField>,
    show_obstacles: bool,
}

fn render(
    area: &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    panel: &Panel,
    px_per_m: f64,
) -> Result<()> {
    let (w, h) = area.dim_in_pixel();
    let at = |px: u32, py: u32| {
        Point3::new(
            (f64::from(px) + 0.5) / px_per_m,
            HEIGHT_M - (f64::from(py) + 0.5) / px_per_m,
            SENSOR_Z_M,
        )
    };
    let mut max = 0.0f64;
    for py in 0..h {
        for px in 0..w {
            max = max.max(panel.field.concentration(&at(px, py)));
        }
    }
    let floor = max * 10f64.powf(-DECADES);
    for py in 0..h {
        for px in 0..w {
            let p = at(px, py);
            let colour = if panel.show_obstacles && is_obstacle(Point2::new(p.x, p.y)) {
                RGBColor(150, 150, 150)
            } else {
                let c = panel.field.concentration(&p);
                if c <= floor || max <= 0.0 {
                    RGBColor(20, 0, 30)
                } else {
                    ViridisRGB::get_color(((c / max).log10() / DECADES + 1.0).clamp(0.0, 1.0))
                }
            };
            area.draw_pixel((px as i32, py as i32), &colour)?;
        }
    }
    let s = panel.field.source_position();
    let sx = (s.x * px_per_m) as i32;
    let sy = ((HEIGHT_M - s.y) * px_per_m) as i32;
    area.draw(&Circle::new((sx, sy), 4, WHITE.filled()))?;
    Ok(())
}

fn build_panels(out_dir: &Path) -> Result<Vec<Panel>> {
    let bounds = Bounds2::new(Point2::new(0.0, 0.0), Point2::new(WIDTH_M, HEIGHT_M))?;
    let wind = Vector2::new(0.5, 0.0);

    let gaussian = IsotropicGaussian::new(GaussianSourceConfig::default(), SOURCE)?;
    let plume = GaussianPlume::new(
        WindPlumeConfig {
            wind_mps: wind,
            ..Default::default()
        },
        SOURCE,
    )?;
    let mut filaments = FilamentModel::new(
        FilamentConfig {
            wind_mps: wind,
            ..Default::default()
        },
        SOURCE,
        bounds,
        7,
    )?;
    filaments.advance(40.0)?;

    let grid = Grid2::covering(&bounds, 0.05)?;
    let mask = ObstacleMask::from_fn(grid, is_obstacle);
    let solver = GridSolver::new(grid)?;
    let grid_plume = solver.solve(
        &GridPlumeConfig {
            wind_mps: Vector2::new(0.2, 0.0),
            decay_rate_hz: 0.01,
            ..Default::default()
        },
        &mask,
        SOURCE,
    )?;

    // Export the grid solution as a CFD-style JSON file (nodes at cell centres) and re-import it.
    let file = FieldFile {
        origin_m: vec![
            grid.origin_m().x + 0.5 * grid.cell_size_m(),
            grid.origin_m().y + 0.5 * grid.cell_size_m(),
        ],
        resolution_m: vec![grid.cell_size_m(), grid.cell_size_m()],
        shape: vec![grid.nx(), grid.ny()],
        values: grid_plume.cell_values().to_vec(),
        wind_mps: None,
        source_m: Some(vec![SOURCE.x, SOURCE.y, SOURCE.z]),
        outside: OutsidePolicy::Clamp,
    };
    let json_path = out_dir.join("grid_field.json");
    std::fs::write(&json_path, serde_json::to_string(&file)?)
        .with_context(|| format!("writing {}", json_path.display()))?;
    let imported = ImportedField::from_path(&json_path)?;

    Ok(vec![
        Panel {
            name: "gaussian",
            field: Box::new(gaussian),
            show_obstacles: false,
        },
        Panel {
            name: "wind_plume",
            field: Box::new(plume),
            show_obstacles: false,
        },
        Panel {
            name: "filament",
            field: Box::new(filaments),
            show_obstacles: false,
        },
        Panel {
            name: "grid",
            field: Box::new(grid_plume),
            show_obstacles: true,
        },
        Panel {
            name: "imported",
            field: Box::new(imported),
            show_obstacles: true,
        },
    ])
}

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let out_dir = PathBuf::from(args.next().unwrap_or_else(|| "target/plume_maps".into()));
    let px_per_m: f64 = match args.next() {
        Some(s) => s.parse().context("PIXELS_PER_M must be a number")?,
        None => 40.0,
    };
    anyhow::ensure!(
        (1.0..=400.0).contains(&px_per_m),
        "PIXELS_PER_M must be in 1..=400"
    );
    std::fs::create_dir_all(&out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    let panels = build_panels(&out_dir)?;
    let (pw, ph) = ((WIDTH_M * px_per_m) as u32, (HEIGHT_M * px_per_m) as u32);
    let gap = 4;
    let combined = out_dir.join("plume_maps.png");
    {
        let n = panels.len() as u32;
        let root = BitMapBackend::new(&combined, (n * pw + (n - 1) * gap, ph)).into_drawing_area();
        root.fill(&WHITE)?;
        for (k, panel) in panels.iter().enumerate() {
            let x0 = k as u32 * (pw + gap);
            let area = root.clone().shrink((x0, 0), (pw, ph));
            render(&area, panel, px_per_m)?;
        }
        root.present()?;
    }
    say!("wrote {}", combined.display());
    for panel in &panels {
        let path = out_dir.join(format!("{}.png", panel.name));
        let root = BitMapBackend::new(&path, (pw, ph)).into_drawing_area();
        render(&root, panel, px_per_m)?;
        root.present()?;
        say!("wrote {}", path.display());
    }
    Ok(())
}
