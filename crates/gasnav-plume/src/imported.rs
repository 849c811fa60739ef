//! A concentration field (and optional wind) sampled on a regular 2D or 3D lattice, loaded
//! from a CFD export in JSON or CSV.
//!
//! # JSON format
//! ```json
//! {
//!   "origin_m": [0.0, 0.0, 0.0],
//!   "resolution_m": [0.1, 0.1, 0.1],
//!   "shape": [nx, ny, nz],
//!   "values": [ ... nx * ny * nz concentrations, x fastest: index = i + nx * (j + ny * k) ... ],
//!   "wind_mps": [[u, v, w], ...],
//!   "source_m": [x, y, z],
//!   "outside": "zero"
//! }
//! ```
//! - `origin_m`, `resolution_m`, `shape` have 2 entries for a 2D (xy) field or 3 for 3D. The
//!   samples sit on the lattice nodes `origin + (i dx, j dy, k dz)` (m, map frame).
//! - `values` (>= 0, finite) is required; `wind_mps` (one `[u, v]` or `[u, v, w]` per node,
//!   m/s) is optional; `source_m` is optional and defaults to the node of the largest value.
//! - `outside`: `"zero"` (default) returns 0 beyond the lattice, `"clamp"` the nearest
//!   boundary value. A 2D field ignores `z`.
//!
//! Queries are bilinear (2D) or trilinear (3D).
//!
//! # CSV format
//! A header naming columns `x`, `y`, optionally `z`, then `c` (or `concentration`), and
//! optionally `u`, `v` (and `w` when `z` is present); then one row per lattice node, in any
//! order. The lattice (origin, spacing, shape) is inferred from the distinct coordinates,
//! which must be evenly spaced and complete. `#` starts a comment line.

use std::path::Path;

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{PlumeError, Result, check_finite, check_positive};
use crate::field::{ConcentrationField, check_dt};

/// What an [`ImportedField`] returns beyond its lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OutsidePolicy {
    /// Zero concentration (and no wind) outside.
    #[default]
    Zero,
    /// The nearest boundary value.
    Clamp,
}

/// The JSON document of an imported field (see the module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FieldFile {
    /// Position of node `(0, 0[, 0])` (m, map frame): 2 or 3 entries.
    pub origin_m: Vec<f64>,
    /// Node spacing per axis (m): 2 or 3 entries, each > 0.
    pub resolution_m: Vec<f64>,
    /// Nodes per axis: 2 or 3 entries, each >= 1.
    pub shape: Vec<usize>,
    /// Concentrations at the nodes, x fastest.
    pub values: Vec<f64>,
    /// Optional wind per node (m/s): `[u, v]` or `[u, v, w]`.
    #[serde(default)]
    pub wind_mps: Option<Vec<Vec<f64>>>,
    /// Optional source position (m); default: the node of the largest value.
    #[serde(default)]
    pub source_m: Option<Vec<f64>>,
    /// Beyond-the-lattice policy; default zero.
    #[serde(default)]
    pub outside: OutsidePolicy,
}

/// A steady field interpolated from lattice samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportedField {
    shape: [usize; 3],
    origin_m: [f64; 3],
    resolution_m: [f64; 3],
    planar: bool,
    values: Vec<f64>,
    wind_mps: Option<Vec<Vector3<f64>>>,
    source_m: Point3<f64>,
    outside: OutsidePolicy,
    peak: f64,
    time_s: f64,
}

fn axis3<T: Copy>(v: &[T], what: &'static str, fill: T) -> Result<[T; 3]> {
    match *v {
        [a, b] => Ok([a, b, fill]),
        [a, b, c] => Ok([a, b, c]),
        _ => Err(PlumeError::GridSize {
            what,
            expected: 3,
            actual: v.len(),
        }),
    }
}

impl ImportedField {
    /// Validates a parsed [`FieldFile`] and builds the field.
    ///
    /// # Errors
    /// [`PlumeError::GridSize`] when the axes disagree or `values` / `wind_mps` have the
    /// wrong length; [`PlumeError::GridValueNotFinite`] / [`PlumeError::NegativeConcentration`]
    /// for bad values; [`PlumeError::NotPositive`] for a non-positive resolution.
    pub fn from_file_data(file: FieldFile) -> Result<Self> {
        let dims = file.shape.len();
        if file.origin_m.len() != dims || file.resolution_m.len() != dims {
            return Err(PlumeError::GridSize {
                what: "origin_m / resolution_m entries (must match shape)",
                expected: dims,
                actual: if file.origin_m.len() == dims {
                    file.resolution_m.len()
                } else {
                    file.origin_m.len()
                },
            });
        }
        let shape = axis3(&file.shape, "shape", 1)?;
        let origin_m = axis3(&file.origin_m, "origin_m", 0.0)?;
        let resolution_m = axis3(&file.resolution_m, "resolution_m", 1.0)?;
        for &o in &origin_m {
            check_finite("origin_m", o)?;
        }
        for &r in &resolution_m {
            check_positive("resolution_m", r)?;
        }
        let n = shape
            .iter()
            .try_fold(
                1usize,
                |acc, &s| {
                    if s == 0 { None } else { acc.checked_mul(s) }
                },
            )
            .ok_or_else(|| PlumeError::InvalidConfig(format!("bad shape {shape:?}")))?;
        if file.values.len() != n {
            return Err(PlumeError::GridSize {
                what: "values",
                expected: n,
                actual: file.values.len(),
            });
        }
        for (index, &value) in file.values.iter().enumerate() {
            if !value.is_finite() {
                return Err(PlumeError::GridValueNotFinite {
                    what: "values",
                    index,
                    value,
                });
            }
            if value < 0.0 {
                return Err(PlumeError::NegativeConcentration {
                    what: "values",
                    index,
                    value,
                });
            }
        }
        let wind_mps = match file.wind_mps {
            None => None,
            Some(w) => {
                if w.len() != n {
                    return Err(PlumeError::GridSize {
                        what: "wind_mps",
                        expected: n,
                        actual: w.len(),
                    });
                }
                let mut out = Vec::with_capacity(n);
                for (index, uvw) in w.iter().enumerate() {
                    let v = match uvw.as_slice() {
                        [u, v] => Vector3::new(*u, *v, 0.0),
                        [u, v, z] => Vector3::new(*u, *v, *z),
                        _ => {
                            return Err(PlumeError::GridSize {
                                what: "wind_mps entry components",
                                expected: dims,
                                actual: uvw.len(),
                            });
                        }
                    };
                    if let Some(&value) = v.iter().find(|c| !c.is_finite()) {
                        return Err(PlumeError::GridValueNotFinite {
                            what: "wind_mps",
                            index,
                            value,
                        });
                    }
                    out.push(v);
                }
                Some(out)
            }
        };
        let (argmax, peak) =
            file.values
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |a, (i, v)| if v > a.1 { (i, v) } else { a },
                );
        let node = |idx: usize| {
            let i = idx % shape[0];
            let j = (idx / shape[0]) % shape[1];
            let k = idx / (shape[0] * shape[1]);
            Point3::new(
                origin_m[0] + i as f64 * resolution_m[0],
                origin_m[1] + j as f64 * resolution_m[1],
                if dims == 3 {
                    origin_m[2] + k as f64 * resolution_m[2]
                } else {
                    0.0
                },
            )
        };
        let source_m = match file.source_m {
            Some(s) => {
                let s3 = axis3(&s, "source_m", 0.0)?;
                for &v in &s3 {
                    check_finite("source_m", v)?;
                }
                Point3::new(s3[0], s3[1], s3[2])
            }
            None => node(argmax),
        };
        Ok(Self {
            shape,
            origin_m,
            resolution_m,
            planar: dims == 2,
            values: file.values,
            wind_mps,
            source_m,
            outside: file.outside,
            peak,
            time_s: 0.0,
        })
    }

    /// Parses the JSON format of the module docs.
    ///
    /// # Errors
    /// [`PlumeError::Json`] for malformed JSON, then as [`from_file_data`](Self::from_file_data).
    pub fn from_json_str(json: &str) -> Result<Self> {
        Self::from_file_data(serde_json::from_str(json)?)
    }

    /// Parses the CSV format of the module docs.
    ///
    /// # Errors
    /// [`PlumeError::InvalidConfig`] for a bad header, row or lattice, then as
    /// [`from_file_data`](Self::from_file_data).
    pub fn from_csv_str(csv: &str) -> Result<Self> {
        crate::imported_csv::parse(csv).and_then(Self::from_file_data)
    }

    /// Loads a `.json` or `.csv` file (by extension; anything else is read as JSON).
    ///
    /// # Errors
    /// [`PlumeError::Io`] when the file cannot be read, then as the parsers.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path)?;
        let is_csv = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        if is_csv {
            Self::from_csv_str(&text)
        } else {
            Self::from_json_str(&text)
        }
    }

    /// Nodes per axis `[nx, ny, nz]` (`nz = 1` for 2D).
    #[must_use]
    pub fn shape(&self) -> [usize; 3] {
        self.shape
    }

    /// `true` for a 2D (xy) field, which ignores z.
    #[must_use]
    pub fn is_planar(&self) -> bool {
        self.planar
    }

    /// Interpolation weights: per axis the lower node and fraction; `None` outside with Zero.
    fn locate(&self, p: &Point3<f64>) -> Option<[(usize, f64); 3]> {
        let coords = [p.x, p.y, if self.planar { self.origin_m[2] } else { p.z }];
        let mut out = [(0usize, 0.0f64); 3];
        for a in 0..3 {
            let n = self.shape[a];
            let f = (coords[a] - self.origin_m[a]) / self.resolution_m[a];
            if !f.is_finite() {
                return None;
            }
            let max = (n - 1) as f64;
            if (f < -1e-9 || f > max + 1e-9) && self.outside == OutsidePolicy::Zero {
                return None;
            }
            let f = f.clamp(0.0, max);
            let i0 = (f as usize).min(n.saturating_sub(2));
            out[a] = (i0, if n > 1 { f - i0 as f64 } else { 0.0 });
        }
        Some(out)
    }

    fn blend<T>(&self, p: &Point3<f64>, zero: T, get: impl Fn(usize) -> Option<T>) -> Option<T>
    where
        T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f64, Output = T>,
    {
        let [(i0, tx), (j0, ty), (k0, tz)] = self.locate(p)?;
        let [nx, ny, nz] = self.shape;
        let mut acc = zero;
        for dk in 0..(if nz > 1 { 2 } else { 1 }) {
            for dj in 0..(if ny > 1 { 2 } else { 1 }) {
                for di in 0..(if nx > 1 { 2 } else { 1 }) {
                    let w = (if di == 1 { tx } else { 1.0 - tx })
                        * (if dj == 1 { ty } else { 1.0 - ty })
                        * (if dk == 1 { tz } else { 1.0 - tz });
                    if w == 0.0 {
                        continue;
                    }
                    let idx = (i0 + di) + nx * ((j0 + dj) + ny * (k0 + dk));
                    acc = acc + get(idx)? * w;
                }
            }
        }
        Some(acc)
    }
}

impl ConcentrationField for ImportedField {
    fn concentration(&self, point_m: &Point3<f64>) -> f64 {
        self.blend(point_m, 0.0, |i| self.values.get(i).copied())
            .unwrap_or(0.0)
            .max(0.0)
    }

    fn advance(&mut self, dt_s: f64) -> Result<()> {
        check_dt(dt_s)?;
        self.time_s += dt_s;
        Ok(())
    }

    fn time_s(&self) -> f64 {
        self.time_s
    }

    fn source_position(&self) -> Point3<f64> {
        self.source_m
    }

    fn peak_concentration(&self) -> Option<f64> {
        Some(self.peak)
    }

    fn wind_at(&self, point_m: &Point3<f64>) -> Option<Vector3<f64>> {
        let w = self.wind_mps.as_ref()?;
        self.blend(point_m, Vector3::zeros(), |i| w.get(i).copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const JSON_2D: &str = r#"{
        "origin_m": [1.0, 2.0],
        "resolution_m": [0.5, 1.0],
        "shape": [3, 2],
        "values": [0.0, 1.0, 2.0,
                   3.0, 4.0, 5.0],
        "wind_mps": [[1,0],[1,0],[1,0],[0,1],[0,1],[0,1]]
    }"#;

    #[test]
    fn bilinear_2d_and_source_default() {
        let f = ImportedField::from_json_str(JSON_2D).unwrap();
        assert!(f.is_planar());
        // Value = i + 3 j at node (i, j); linear, so bilinear is exact.
        let at = |x: f64, y: f64| f.concentration(&Point3::new(x, y, 7.0));
        assert_relative_eq!(at(1.25, 2.5), 0.5 + 0.5 * 3.0, epsilon = 1e-12);
        assert_relative_eq!(at(2.0, 3.0), 5.0, epsilon = 1e-12);
        assert_eq!(at(0.9, 2.0), 0.0);
        assert_eq!(f.source_position(), Point3::new(2.0, 3.0, 0.0));
        assert_eq!(f.peak_concentration(), Some(5.0));
        let w = f.wind_at(&Point3::new(1.0, 2.5, 0.0)).unwrap();
        assert_relative_eq!(w, Vector3::new(0.5, 0.5, 0.0), epsilon = 1e-12);
    }

    #[test]
    fn trilinear_3d_clamp() {
        let mut values = Vec::new();
        for k in 0..3 {
            for j in 0..2 {
                for i in 0..2 {
                    values.push((i + 2 * j + 4 * k) as f64);
                }
            }
        }
        let file = FieldFile {
            origin_m: vec![0.0, 0.0, 0.0],
            resolution_m: vec![1.0, 1.0, 0.5],
            shape: vec![2, 2, 3],
            values,
            wind_mps: None,
            source_m: Some(vec![0.5, 0.5, 0.1]),
            outside: OutsidePolicy::Clamp,
        };
        let f = ImportedField::from_file_data(file).unwrap();
        let c = f.concentration(&Point3::new(0.5, 0.25, 0.75));
        assert_relative_eq!(c, 0.5 + 2.0 * 0.25 + 4.0 * 1.5, epsilon = 1e-12);
        // Clamped beyond the top (z > 1.0) and to the left (x < 0).
        assert_relative_eq!(
            f.concentration(&Point3::new(-3.0, 0.0, 9.0)),
            8.0,
            epsilon = 1e-12
        );
        assert_eq!(f.source_position(), Point3::new(0.5, 0.5, 0.1));
        assert!(f.wind_at(&Point3::origin()).is_none());
    }

    #[test]
    fn rejects_wrong_sizes_nans_and_negatives() {
        let bad_len = JSON_2D.replace("5.0]", "5.0, 6.0]");
        assert!(matches!(
            ImportedField::from_json_str(&bad_len),
            Err(PlumeError::GridSize {
                what: "values",
                expected: 6,
                actual: 7
            })
        ));
        let neg = JSON_2D.replace("4.0", "-4.0");
        assert!(matches!(
            ImportedField::from_json_str(&neg),
            Err(PlumeError::NegativeConcentration { index: 4, .. })
        ));
        let bad_axes = JSON_2D.replace("[1.0, 2.0]", "[1.0, 2.0, 3.0]");
        assert!(matches!(
            ImportedField::from_json_str(&bad_axes),
            Err(PlumeError::GridSize { .. })
        ));
        let bad_wind = JSON_2D.replace("[0,1]]", "[0]]");
        assert!(ImportedField::from_json_str(&bad_wind).is_err());
        let zero_res = JSON_2D.replace("[0.5, 1.0]", "[0.0, 1.0]");
        assert!(matches!(
            ImportedField::from_json_str(&zero_res),
            Err(PlumeError::NotPositive { .. })
        ));
        assert!(matches!(
            ImportedField::from_json_str("{ not json"),
            Err(PlumeError::Json(_))
        ));
        // JSON has no NaN literal; NaN reaches us through from_file_data.
        let mut file: FieldFile = serde_json::from_str(JSON_2D).unwrap();
        file.values[2] = f64::NAN;
        assert!(matches!(
            ImportedField::from_file_data(file),
            Err(PlumeError::GridValueNotFinite { index: 2, .. })
        ));
    }
}
