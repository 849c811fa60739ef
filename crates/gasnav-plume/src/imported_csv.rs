//! CSV reader for [`ImportedField`](crate::ImportedField): infers the lattice from the
//! distinct coordinates of the rows (format in the `imported` module docs).

use crate::error::{PlumeError, Result};
use crate::imported::{FieldFile, OutsidePolicy};

fn bad(msg: String) -> PlumeError {
    PlumeError::InvalidConfig(format!("CSV field: {msg}"))
}

/// Distinct sorted coordinates of one axis, checked to be evenly spaced.
fn lattice_axis(coords: &[f64], name: &str) -> Result<(f64, f64, Vec<f64>)> {
    let mut u: Vec<f64> = coords.to_vec();
    u.sort_by(f64::total_cmp);
    u.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * (1.0 + b.abs()));
    let Some(&first) = u.first() else {
        return Err(bad(format!("no {name} coordinates")));
    };
    if u.len() == 1 {
        return Ok((first, 1.0, u));
    }
    let step = (u[u.len() - 1] - first) / (u.len() - 1) as f64;
    for (k, &v) in u.iter().enumerate() {
        let expect = first + k as f64 * step;
        if (v - expect).abs() > 1e-6 * step.abs().max(1e-12) {
            return Err(bad(format!(
                "{name} coordinates are not evenly spaced ({v} where {expect} was expected)"
            )));
        }
    }
    Ok((first, step, u))
}

fn index_of(origin: f64, step: f64, n: usize, v: f64) -> Option<usize> {
    let f = ((v - origin) / step).round();
    (f >= 0.0 && (f as usize) < n).then_some(f as usize)
}

/// Parses CSV text into the same document the JSON reader produces.
pub(crate) fn parse(text: &str) -> Result<FieldFile> {
    let mut lines = text
        .lines()
        .map(str::trim)
        .enumerate()
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((_, header)) = lines.next() else {
        return Err(bad("empty file".into()));
    };
    let cols: Vec<String> = header.split(',').map(|c| c.trim().to_lowercase()).collect();
    let col = |name: &str| cols.iter().position(|c| c == name);
    let (Some(ix), Some(iy)) = (col("x"), col("y")) else {
        return Err(bad(format!("header {header:?} needs columns x and y")));
    };
    let iz = col("z");
    let Some(ic) = col("c").or_else(|| col("concentration")) else {
        return Err(bad(format!(
            "header {header:?} needs a c or concentration column"
        )));
    };
    let wind_cols: Option<Vec<usize>> = match (col("u"), col("v"), col("w"), iz) {
        (Some(u), Some(v), Some(w), Some(_)) => Some(vec![u, v, w]),
        (Some(u), Some(v), _, _) => Some(vec![u, v]),
        (None, None, _, _) => None,
        _ => return Err(bad("wind needs both u and v columns".into())),
    };
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (line_no, line) in lines {
        let fields: Vec<f64> = line
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| bad(format!("line {}: {e}", line_no + 1)))?;
        if fields.len() != cols.len() {
            return Err(bad(format!(
                "line {}: {} fields, header has {}",
                line_no + 1,
                fields.len(),
                cols.len()
            )));
        }
        rows.push(fields);
    }
    let get = |r: &Vec<f64>, c: usize| r.get(c).copied().unwrap_or(f64::NAN);
    let xs: Vec<f64> = rows.iter().map(|r| get(r, ix)).collect();
    let ys: Vec<f64> = rows.iter().map(|r| get(r, iy)).collect();
    if let Some(v) = xs.iter().chain(ys.iter()).find(|v| !v.is_finite()) {
        return Err(bad(format!("non-finite coordinate {v}")));
    }
    let (x0, dx, ux) = lattice_axis(&xs, "x")?;
    let (y0, dy, uy) = lattice_axis(&ys, "y")?;
    let (z0, dz, nz) = match iz {
        Some(iz) => {
            let zs: Vec<f64> = rows.iter().map(|r| get(r, iz)).collect();
            if let Some(v) = zs.iter().find(|v| !v.is_finite()) {
                return Err(bad(format!("non-finite coordinate {v}")));
            }
            let (z0, dz, uz) = lattice_axis(&zs, "z")?;
            (z0, dz, uz.len())
        }
        None => (0.0, 1.0, 1),
    };
    let (nx, ny) = (ux.len(), uy.len());
    let n = nx * ny * nz;
    if rows.len() != n {
        return Err(PlumeError::GridSize {
            what: "CSV rows (one per lattice node)",
            expected: n,
            actual: rows.len(),
        });
    }
    let mut values = vec![f64::NAN; n];
    let mut wind = wind_cols.as_ref().map(|w| vec![vec![0.0; w.len()]; n]);
    let mut seen = vec![false; n];
    for r in &rows {
        let i = index_of(x0, dx, nx, get(r, ix));
        let j = index_of(y0, dy, ny, get(r, iy));
        let k = match iz {
            Some(iz) => index_of(z0, dz, nz, get(r, iz)),
            None => Some(0),
        };
        let (Some(i), Some(j), Some(k)) = (i, j, k) else {
            return Err(bad("a row lies off the inferred lattice".into()));
        };
        let idx = i + nx * (j + ny * k);
        if seen[idx] {
            return Err(bad(format!("duplicate node ({i}, {j}, {k})")));
        }
        seen[idx] = true;
        values[idx] = get(r, ic);
        if let (Some(w), Some(cols)) = (wind.as_mut(), wind_cols.as_ref())
            && let Some(slot) = w.get_mut(idx)
        {
            for (s, &c) in slot.iter_mut().zip(cols) {
                *s = get(r, c);
            }
        }
    }
    let three = iz.is_some();
    Ok(FieldFile {
        origin_m: if three {
            vec![x0, y0, z0]
        } else {
            vec![x0, y0]
        },
        resolution_m: if three {
            vec![dx, dy, dz]
        } else {
            vec![dx, dy]
        },
        shape: if three {
            vec![nx, ny, nz]
        } else {
            vec![nx, ny]
        },
        values,
        wind_mps: wind,
        source_m: None,
        outside: OutsidePolicy::Zero,
    })
}

#[cfg(test)]
mod tests {
    use crate::{ConcentrationField, ImportedField, PlumeError};
    use approx::assert_relative_eq;
    use nalgebra::Point3;

    #[test]
    fn csv_2d_any_row_order_with_wind() {
        let csv = "# exported from a CFD run\nx,y,c,u,v\n0.5,0,1,1,0\n0,0,0,1,0\n0,1,2,0,1\n0.5,1,3,0,1\n";
        let f = ImportedField::from_csv_str(csv).unwrap();
        assert_eq!(f.shape(), [2, 2, 1]);
        assert_relative_eq!(
            f.concentration(&Point3::new(0.25, 0.5, 0.0)),
            1.5,
            epsilon = 1e-12
        );
        assert_eq!(f.source_position(), Point3::new(0.5, 1.0, 0.0));
        let w = f.wind_at(&Point3::new(0.0, 0.5, 0.0)).unwrap();
        assert_relative_eq!(w.x, 0.5, epsilon = 1e-12);
    }

    #[test]
    fn csv_errors() {
        assert!(ImportedField::from_csv_str("").is_err());
        assert!(ImportedField::from_csv_str("a,b\n1,2\n").is_err());
        // Missing node: 3 rows for a 2 x 2 lattice.
        assert!(matches!(
            ImportedField::from_csv_str("x,y,c\n0,0,1\n1,0,1\n0,1,1\n"),
            Err(PlumeError::GridSize { .. })
        ));
        // Uneven spacing.
        assert!(ImportedField::from_csv_str("x,y,c\n0,0,1\n1,0,1\n3,0,1\n").is_err());
        // NaN value.
        assert!(matches!(
            ImportedField::from_csv_str("x,y,c\n0,0,1\n1,0,NaN\n"),
            Err(PlumeError::GridValueNotFinite { .. })
        ));
        assert!(ImportedField::from_csv_str("x,y,c\n0,0,1\n1,0\n").is_err());
    }
}
