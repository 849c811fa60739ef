//! Renders a LiDAR scan of a random scene to a PNG (top view: walls, obstacles, robot, points).
//!
//! `cargo run -p gasnav-sim --example scan_png -- [OUT.png] [SEED] [random|dynamic|complex|mixed]`

use anyhow::Result;
use gasnav_sim::{
    FastCaster, LidarConfig, LidarScan, ObstacleShape, RobotModel, Scene, SceneConfig, World,
    WorldConfig,
};
use plotters::prelude::*;
use rand::SeedableRng;

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "scan.png".into());
    let seed: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(7);
    let cfg = match args.next().as_deref() {
        Some("dynamic") => SceneConfig::dynamic(),
        Some("complex") => SceneConfig::complex(),
        Some("mixed") | None => SceneConfig::mixed(),
        Some(_) => SceneConfig::random(4.0, 30),
    };
    let scene = Scene::generate(&cfg, seed)?;
    let world = World::new(RobotModel::burger()?, scene, WorldConfig::default())?;
    let mut scan = LidarScan::new(&LidarConfig::default())?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let tf = world.map_from_velodyne();
    let points: Vec<(f64, f64, f64)> = world
        .scan(&mut FastCaster::new(), &mut scan, &mut rng)?
        .iter()
        .map(|p| {
            let q = tf * nalgebra::Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z));
            (q.x, q.y, q.z)
        })
        .collect();

    let room = *world.room();
    let (hx, hy) = (0.5 * room.size_x_m + 0.1, 0.5 * room.size_y_m + 0.1);
    let root = BitMapBackend::new(&out, (800, 800)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .margin(10)
        .build_cartesian_2d(-hx..hx, -hy..hy)?;
    let (wx, wy) = (0.5 * room.size_x_m, 0.5 * room.size_y_m);
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(-wx, -wy), (wx, -wy), (wx, wy), (-wx, wy), (-wx, -wy)],
        BLACK.stroke_width(3),
    )))?;
    for o in world.obstacles() {
        let color = RGBColor(150, 110, 60).mix(0.6);
        match o.shape {
            ObstacleShape::Box { half_x_m, half_y_m } => {
                let c: Vec<(f64, f64)> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .map(|(sx, sy)| {
                        let p = o
                            .pose
                            .transform_point(&nalgebra::Point2::new(sx * half_x_m, sy * half_y_m));
                        (p.x, p.y)
                    })
                    .collect();
                chart.draw_series(std::iter::once(Polygon::new(c, color.filled())))?;
            }
            ObstacleShape::Cylinder { radius_m } => {
                let c: Vec<(f64, f64)> = (0..32)
                    .map(|k| {
                        let a = std::f64::consts::TAU * f64::from(k) / 32.0;
                        (
                            o.pose.x_m + radius_m * a.cos(),
                            o.pose.y_m + radius_m * a.sin(),
                        )
                    })
                    .collect();
                chart.draw_series(std::iter::once(Polygon::new(
                    c,
                    RGBColor(90, 90, 110).mix(0.7).filled(),
                )))?;
            }
        }
    }
    // Points coloured by height: floor hits grey, obstacle/wall hits blue to red.
    chart.draw_series(points.iter().map(|&(x, y, z)| {
        let color = if z < 0.01 {
            RGBColor(190, 190, 190).to_rgba()
        } else {
            HSLColor(
                (0.66 - 0.66 * (z / room.height_m).min(1.0)).max(0.0),
                0.9,
                0.45,
            )
            .to_rgba()
        };
        Circle::new((x, y), 1, color.filled())
    }))?;
    let pose = world.pose();
    let fp = world.robot().footprint;
    let c: Vec<(f64, f64)> = fp
        .corners_m()
        .iter()
        .map(|p| {
            let q = pose.transform_point(p);
            (q.x, q.y)
        })
        .collect();
    chart.draw_series(std::iter::once(Polygon::new(c, GREEN.filled())))?;
    let s = world.source();
    chart.draw_series(std::iter::once(Circle::new((s.x, s.y), 6, RED.filled())))?;
    root.present()?;
    tracing::info!(points = points.len(), out = %out, "wrote scan");
    Ok(())
}
