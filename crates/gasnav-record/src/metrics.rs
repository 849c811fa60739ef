//! [`MetricsTable`]: a training-metrics CSV file, columns by name.

use std::path::Path;

use crate::error::{RecordError, Result};

/// A parsed metrics CSV: named columns of `f64` (`NaN` = missing).
///
/// The format is plain comma-separated values with one header row; no quoting (a field
/// containing `"` is rejected). Columns are found by name, in any order, and any may be
/// missing; an empty cell, `nan` or `NaN` is a missing value. The columns gasnav's trainers
/// write, and that [`plot_learning_curves`](crate::plot_learning_curves) draws, are:
///
/// | column        | meaning                                             |
/// |---------------|-----------------------------------------------------|
/// | `episode`     | episode index (the x axis; row number if missing)   |
/// | `step`        | environment steps so far                            |
/// | `return`      | undiscounted episode return                         |
/// | `success`     | 1 if the source was found, else 0                   |
/// | `collision`   | 1 if the episode ended in a collision, else 0       |
/// | `loss_actor`  | mean actor (policy) loss over the episode's updates |
/// | `loss_critic` | mean critic (Q) loss                                |
/// | `alpha`       | entropy temperature                                 |
/// | `entropy`     | mean policy entropy, nats                           |
///
/// Other columns are kept and can be read with [`MetricsTable::column`]. `true`/`false`
/// cells read as 1/0.
#[derive(Debug, Clone, PartialEq)]
pub struct MetricsTable {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    rows: usize,
}

impl MetricsTable {
    /// Reads and parses a CSV file.
    ///
    /// # Errors
    /// [`RecordError::Io`] if it cannot be read; [`RecordError::Csv`] as for
    /// [`MetricsTable::parse`].
    pub fn read(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| RecordError::io(path, e))?;
        Self::parse(&text)
    }

    /// Parses CSV text.
    ///
    /// # Errors
    /// [`RecordError::Csv`] on an empty file, duplicate or empty column names, quoted fields, a
    /// row with more cells than the header, or a cell that is not a number.
    pub fn parse(text: &str) -> Result<Self> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
            .filter(|(_, l)| !l.trim().is_empty());
        let Some((header_line, header)) = lines.next() else {
            return Err(RecordError::Csv {
                line: 1,
                reason: "the file has no header row".to_owned(),
            });
        };
        let names: Vec<String> = header.split(',').map(|s| s.trim().to_owned()).collect();
        for (i, name) in names.iter().enumerate() {
            if name.is_empty() || name.contains('"') {
                return Err(RecordError::Csv {
                    line: header_line,
                    reason: format!("column {} has an empty or quoted name", i + 1),
                });
            }
            if names[..i].contains(name) {
                return Err(RecordError::Csv {
                    line: header_line,
                    reason: format!("duplicate column `{name}`"),
                });
            }
        }
        let mut columns = vec![Vec::new(); names.len()];
        let mut rows = 0;
        for (line, row) in lines {
            let cells: Vec<&str> = row.split(',').collect();
            if cells.len() > names.len() {
                return Err(RecordError::Csv {
                    line,
                    reason: format!("{} cells for {} columns", cells.len(), names.len()),
                });
            }
            for (c, column) in columns.iter_mut().enumerate() {
                let cell = cells.get(c).map_or("", |s| s.trim());
                column.push(parse_cell(cell).ok_or_else(|| RecordError::Csv {
                    line,
                    reason: format!("cell `{cell}` of column `{}` is not a number", names[c]),
                })?);
            }
            rows += 1;
        }
        Ok(Self {
            names,
            columns,
            rows,
        })
    }

    /// Number of data rows.
    #[must_use]
    pub fn len(&self) -> usize {
        self.rows
    }

    /// `true` when there are no data rows.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Column names in file order.
    #[must_use]
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The column called `name` (`NaN` where a cell is missing), `None` if absent.
    #[must_use]
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        self.columns.get(i).map(Vec::as_slice)
    }

    /// The x axis of the learning curves: the `episode` column, or the row index.
    #[must_use]
    pub fn episode_axis(&self) -> Vec<f64> {
        match self.column("episode") {
            Some(c) if c.iter().all(|v| v.is_finite()) => c.to_vec(),
            _ => (0..self.rows).map(|i| i as f64).collect(),
        }
    }
}

fn parse_cell(cell: &str) -> Option<f64> {
    if cell.is_empty() || cell.eq_ignore_ascii_case("nan") {
        return Some(f64::NAN);
    }
    match cell {
        "true" | "True" => Some(1.0),
        "false" | "False" => Some(0.0),
        _ if cell.contains('"') => None,
        _ => cell.parse().ok(),
    }
}

/// Trailing moving average over `window` rows, skipping `NaN`s (`NaN` when a window has none).
pub(crate) fn moving_average(values: &[f64], window: usize) -> Vec<f64> {
    let window = window.max(1);
    let mut out = Vec::with_capacity(values.len());
    let (mut sum, mut count) = (0.0, 0usize);
    for (i, &v) in values.iter().enumerate() {
        if v.is_finite() {
            sum += v;
            count += 1;
        }
        if i >= window
            && let Some(&old) = values.get(i - window)
            && old.is_finite()
        {
            sum -= old;
            count -= 1;
        }
        out.push(if count == 0 {
            f64::NAN
        } else {
            sum / count as f64
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_named_columns_in_any_order_with_gaps() {
        let t =
            MetricsTable::parse("return,episode,success,foo\n1.5,0,1,\n-2,1,0,3\n\n0.5,2,true\n")
                .unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(t.column("return").unwrap(), &[1.5, -2.0, 0.5]);
        assert_eq!(t.episode_axis(), vec![0.0, 1.0, 2.0]);
        assert_eq!(t.column("success").unwrap(), &[1.0, 0.0, 1.0]);
        let foo = t.column("foo").unwrap();
        assert!(foo[0].is_nan() && foo[1] == 3.0 && foo[2].is_nan());
        assert!(t.column("loss_actor").is_none());
    }

    #[test]
    fn missing_episode_column_uses_row_index() {
        let t = MetricsTable::parse("return\n3\n4\n").unwrap();
        assert_eq!(t.episode_axis(), vec![0.0, 1.0]);
    }

    #[test]
    fn rejects_bad_input_with_line_numbers() {
        let e = MetricsTable::parse("a,b\n1,2\n1,x\n").unwrap_err();
        assert!(matches!(e, RecordError::Csv { line: 3, .. }), "{e}");
        let e = MetricsTable::parse("a,a\n").unwrap_err();
        assert!(matches!(e, RecordError::Csv { line: 1, .. }));
        let e = MetricsTable::parse("a\n1,2\n").unwrap_err();
        assert!(matches!(e, RecordError::Csv { line: 2, .. }));
        assert!(MetricsTable::parse("").is_err());
        assert!(MetricsTable::parse("a\n\"1\"\n").is_err());
    }

    #[test]
    fn moving_average_matches_hand_values() {
        let m = moving_average(&[1.0, 3.0, f64::NAN, 5.0], 2);
        assert_eq!(m[0], 1.0);
        assert_eq!(m[1], 2.0);
        assert_eq!(m[2], 3.0);
        assert_eq!(m[3], 5.0);
    }
}
