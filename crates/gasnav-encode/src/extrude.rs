//! [`LowObstacleExtrusion`]: an organised scan in which every obstacle lower than a set height
//! returns as if it were that tall (not in the paper).
//!
//! A policy trained among the paper's 0.3 m boxes has only ever seen obstacles whose faces
//! reach from the floor past the LiDAR's lower rings. A box lower than the LiDAR looks
//! different in E: a few downward rings end short of the floor on its face or its top and the
//! rings above pass over it, a pattern no training box made, and a trained policy drives into
//! it. This transform rewrites the scan so such a box looks like a training box: in each
//! azimuth column of a level, upright-mounted LiDAR it finds the nearest return that is
//! neither floor nor above `height_m` (its horizontal distance `d`), and every ring of the
//! column whose line meets the vertical at `d` between the floor and `height_m` returns from
//! there, at `d / cos(e)`, where that is nearer than what it saw.
//!
//! What a face from the floor to `height_m` at `d` returns is exactly that, so obstacles at
//! least `height_m` tall (walls, the paper's boxes at `height_m` = 0.3 m, taller boxes, oil
//! drums) change nothing: their rings already return from `d` or from something nearer. A
//! ring's return is only replaced when the new one is nearer by more than
//! [`SAME_SURFACE_TOLERANCE_M`], so such scans come out bit for bit as they went in (tested),
//! rounding included. The nearest such return in a column decides alone: the rings that meet
//! the vertical at `d` inside the band are a superset of those meeting it at any farther `d'`
//! (downward rings leave the band at the floor, upward ones at `height_m`, both further out),
//! each nearer, so farther returns add nothing; for the same reason the transform is
//! idempotent.

use crate::error::{EncodeError, Result, invalid};
use crate::organized::OrganizedScanGeometry;

/// A replacement must be nearer than the delivered range by more than this, m: the same face
/// seen by both paths differs only by rounding (about 1e-7 m at these ranges).
pub const SAME_SURFACE_TOLERANCE_M: f32 = 1e-3;

/// Rewrites organised scans so that every obstacle lower than `height_m` returns as if it
/// reached `height_m` (module docs).
#[derive(Debug, Clone)]
pub struct LowObstacleExtrusion {
    geometry: OrganizedScanGeometry,
    sensor_height_m: f32,
    floor_margin_m: f32,
    height_m: f32,
    /// `sin`, `cos` and `tan` of each channel's elevation.
    sin: Vec<f32>,
    cos: Vec<f32>,
    tan: Vec<f32>,
    /// Scratch: the horizontal distance of each column's nearest low return, m.
    nearest: Vec<f32>,
}

impl LowObstacleExtrusion {
    /// For scans of `geometry` from a LiDAR `sensor_height_m` above the floor, level: returns
    /// at heights in `(floor_margin_m, height_m)` above the floor count as low obstacles, and
    /// they return as if they reached `height_m`.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] for an invalid `geometry`, a sensor height that is not
    /// finite and positive, a floor margin that is not finite and non-negative, or a height
    /// that is not finite and above the floor margin.
    pub fn new(
        geometry: &OrganizedScanGeometry,
        sensor_height_m: f64,
        floor_margin_m: f64,
        height_m: f64,
    ) -> Result<Self> {
        geometry.validate()?;
        if !(sensor_height_m.is_finite() && sensor_height_m > 0.0) {
            return Err(invalid(
                "sensor_height_m",
                sensor_height_m,
                "must be finite and > 0",
            ));
        }
        if !(floor_margin_m.is_finite() && floor_margin_m >= 0.0) {
            return Err(invalid(
                "floor_margin_m",
                floor_margin_m,
                "must be finite and >= 0",
            ));
        }
        if !(height_m.is_finite() && height_m > floor_margin_m) {
            return Err(invalid(
                "height_m",
                height_m,
                "must be finite and above floor_margin_m",
            ));
        }
        let elevations: Vec<f64> = (0..geometry.channels)
            .map(|k| geometry.elevation_rad(k))
            .collect();
        Ok(Self {
            geometry: *geometry,
            sensor_height_m: sensor_height_m as f32,
            floor_margin_m: floor_margin_m as f32,
            height_m: height_m as f32,
            sin: elevations.iter().map(|e| e.sin() as f32).collect(),
            cos: elevations.iter().map(|e| e.cos() as f32).collect(),
            tan: elevations.iter().map(|e| e.tan() as f32).collect(),
            nearest: Vec::with_capacity(geometry.columns),
        })
    }

    /// The scan layout this transform reads.
    #[must_use]
    pub const fn geometry(&self) -> &OrganizedScanGeometry {
        &self.geometry
    }

    /// Writes `ranges_m` (one range per beam, `[channel][column]`, NaN or infinite for no
    /// return) into `out` with every low obstacle extruded to the height given to
    /// [`new`](Self::new).
    /// Returns how many beams it replaced.
    ///
    /// # Errors
    /// [`EncodeError::BufferLength`] if `ranges_m` or `out` does not hold one value per beam.
    pub fn apply(&mut self, ranges_m: &[f32], out: &mut [f32]) -> Result<usize> {
        let beams = self.geometry.beams();
        for (what, len) in [
            ("organised scan ranges", ranges_m.len()),
            ("extruded ranges", out.len()),
        ] {
            if len != beams {
                return Err(EncodeError::BufferLength {
                    what,
                    expected: beams,
                    actual: len,
                });
            }
        }
        out.copy_from_slice(ranges_m);
        let columns = self.geometry.columns;
        // The horizontal distance of each column's nearest low return. Both passes are
        // branch-free (`&` on bools, selects) so they vectorise.
        self.nearest.clear();
        self.nearest.resize(columns, f32::INFINITY);
        for ((row, &sin), &cos) in ranges_m.chunks_exact(columns).zip(&self.sin).zip(&self.cos) {
            for (nearest, &r) in self.nearest.iter_mut().zip(row) {
                // NaN and infinite ranges fail the finiteness test: no return.
                let z = self.sensor_height_m + r * sin;
                let low =
                    r.is_finite() & (r > 0.0) & (z > self.floor_margin_m) & (z < self.height_m);
                let d = if low { r * cos } else { f32::INFINITY };
                *nearest = if d < *nearest { d } else { *nearest };
            }
        }
        let mut replaced = 0;
        for ((row, &tan), &cos) in out.chunks_exact_mut(columns).zip(&self.tan).zip(&self.cos) {
            for (beam, &nearest) in row.iter_mut().zip(&self.nearest) {
                // Columns without a low return have `nearest` = inf and fail the band test.
                let z = self.sensor_height_m + nearest * tan;
                let face = nearest / cos;
                // A missing return (NaN or infinite) is replaced too.
                let replace = (z >= 0.0)
                    & (z <= self.height_m)
                    & (beam.is_nan() | (*beam - face > SAME_SURFACE_TOLERANCE_M));
                *beam = if replace { face } else { *beam };
                replaced += usize::from(replace);
            }
        }
        Ok(replaced)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const SENSOR_M: f64 = 0.18;
    const COLUMNS: usize = 8;

    fn geometry() -> OrganizedScanGeometry {
        OrganizedScanGeometry::vlp16(COLUMNS)
    }

    fn extrusion() -> LowObstacleExtrusion {
        LowObstacleExtrusion::new(&geometry(), SENSOR_M, 0.05, 0.3).unwrap()
    }

    /// The ranges a level LiDAR `SENSOR_M` up sees in a room with a floor and, in column 0, a
    /// face `top_m` tall at horizontal distance `d_m` whose top runs back to `back_m`; every
    /// other column sees the floor or, above the horizon, nothing.
    fn scan(d_m: f64, top_m: f64, back_m: f64) -> Vec<f32> {
        let g = geometry();
        let mut ranges = vec![f32::NAN; g.beams()];
        for k in 0..g.channels {
            let e = g.elevation_rad(k);
            let floor = (e < 0.0).then(|| SENSOR_M / (-e).sin());
            for j in 0..g.columns {
                let mut r = floor;
                if j == 0 {
                    let z_face = SENSOR_M + d_m * e.tan();
                    if (0.0..=top_m).contains(&z_face) {
                        r = Some(d_m / e.cos());
                    } else if e < 0.0 && z_face > top_m {
                        // Above the face: the ring may come down on the top.
                        let d_top = (SENSOR_M - top_m) / (-e).tan();
                        if d_top <= back_m {
                            r = Some(d_top / e.cos());
                        }
                    }
                }
                ranges[k * g.columns + j] = r.map_or(f32::NAN, |r| r as f32);
            }
        }
        ranges
    }

    fn bits(v: &[f32]) -> Vec<u32> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    #[test]
    fn an_obstacle_at_least_as_tall_changes_nothing_bit_for_bit() {
        let mut x = extrusion();
        for (d, top) in [(0.5, 0.3), (1.0, 0.3), (2.5, 0.3), (0.7, 0.6), (1.3, 2.5)] {
            let ranges = scan(d, top, d + 0.2);
            let mut out = vec![0.0; ranges.len()];
            assert_eq!(x.apply(&ranges, &mut out).unwrap(), 0, "d {d} top {top}");
            assert_eq!(bits(&out), bits(&ranges), "d {d} top {top}");
        }
    }

    #[test]
    fn a_low_box_returns_as_the_tall_box_would() {
        let mut x = extrusion();
        for (d, top) in [(0.5, 0.1), (0.8, 0.12), (1.2, 0.15), (2.0, 0.25)] {
            let low = scan(d, top, d + 0.2);
            let tall = scan(d, 0.3, d + 0.2);
            let mut out = vec![0.0; low.len()];
            let replaced = x.apply(&low, &mut out).unwrap();
            assert!(replaced > 0, "d {d} top {top}");
            for (i, (&o, &t)) in out.iter().zip(&tall).enumerate() {
                if t.is_nan() {
                    assert!(o.is_nan(), "beam {i}: {o}");
                } else {
                    approx::assert_relative_eq!(o, t, max_relative = 1e-5);
                }
            }
        }
    }

    #[test]
    fn only_the_box_column_changes_and_only_nearer() {
        let mut x = extrusion();
        let low = scan(0.9, 0.1, 1.1);
        let mut out = vec![0.0; low.len()];
        x.apply(&low, &mut out).unwrap();
        for (i, (&o, &r)) in out.iter().zip(&low).enumerate() {
            if i % COLUMNS != 0 {
                assert_eq!(o.to_bits(), r.to_bits(), "beam {i}");
            } else if !r.is_nan() {
                assert!(o <= r, "beam {i}: {o} > {r}");
            }
        }
    }

    #[test]
    fn bad_settings_and_buffers_are_typed_errors() {
        let g = geometry();
        for (sensor, margin, height, field) in [
            (0.0, 0.05, 0.3, "sensor_height_m"),
            (f64::NAN, 0.05, 0.3, "sensor_height_m"),
            (0.18, -0.01, 0.3, "floor_margin_m"),
            (0.18, 0.05, 0.05, "height_m"),
            (0.18, 0.05, f64::INFINITY, "height_m"),
        ] {
            match LowObstacleExtrusion::new(&g, sensor, margin, height) {
                Err(EncodeError::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        let mut x = extrusion();
        let mut out = vec![0.0; g.beams()];
        assert!(matches!(
            x.apply(&[1.0; 3], &mut out),
            Err(EncodeError::BufferLength { .. })
        ));
        assert!(matches!(
            x.apply(&vec![1.0; g.beams()], &mut [0.0; 3]),
            Err(EncodeError::BufferLength { .. })
        ));
    }

    proptest! {
        /// Never farther, and extruding twice is extruding once, for any scan (NaN, infinite,
        /// negative and zero ranges included).
        #[test]
        fn nearer_only_and_idempotent(
            ranges in proptest::collection::vec(
                prop_oneof![
                    4 => 0.05_f32..4.0,
                    1 => Just(f32::NAN),
                    1 => Just(f32::INFINITY),
                    1 => -1.0_f32..=0.0,
                ],
                16 * COLUMNS,
            ),
        ) {
            let mut x = extrusion();
            let mut once = vec![0.0; ranges.len()];
            x.apply(&ranges, &mut once).unwrap();
            for (&o, &r) in once.iter().zip(&ranges) {
                prop_assert!(o.to_bits() == r.to_bits() || r.is_nan() || o < r);
            }
            let mut twice = vec![0.0; ranges.len()];
            prop_assert_eq!(x.apply(&once, &mut twice).unwrap(), 0);
            prop_assert_eq!(bits(&twice), bits(&once));
        }
    }
}
