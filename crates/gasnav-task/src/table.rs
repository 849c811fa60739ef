//! Markdown layouts of the paper's Tables II and III.
//!
//! Table II ("generalisability to various unfamiliar scenes") lists one method's SNR, CR and NT
//! per scene; Table III ("active searching for gas sources") puts several methods side by side.
//! Rates are printed in percent with one decimal, NT in steps with one decimal, each as
//! `mean ± std` over the evaluation seeds; a cell without data prints `–`.

use crate::metrics::{MeanStd, Metrics};
use std::fmt::Write as _;

/// One row label of Tables II/III: the scene style and its size/obstacle column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RowLabel {
    /// Scene style as in the paper (`S_r`, `S_d`, `S_c`, `S_m`).
    pub style: String,
    /// Size and obstacle count as in the paper (`4x4/10`, `4x4/10(D)`).
    pub size: String,
}

fn percent(value: &MeanStd) -> String {
    format!("{:.1} ± {:.1}%", 100.0 * value.mean, 100.0 * value.std)
}

fn steps(value: Option<&MeanStd>) -> String {
    value.map_or_else(
        || "–".to_owned(),
        |v| format!("{:.1} ± {:.1}", v.mean, v.std),
    )
}

fn cells(metrics: Option<&Metrics>) -> [String; 3] {
    metrics.map_or_else(
        || ["–".to_owned(), "–".to_owned(), "–".to_owned()],
        |m| [percent(&m.snr), percent(&m.cr), steps(m.nt.as_ref())],
    )
}

/// Table II: one method's SNR, CR, NT per scene row.
#[must_use]
pub fn table_ii(rows: &[(RowLabel, Option<&Metrics>)]) -> String {
    let mut out = String::from("| Environment | Style | SNR | CR | NT |\n|---|---|---|---|---|\n");
    for (label, metrics) in rows {
        let [snr, cr, nt] = cells(*metrics);
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "| {} | {} | {snr} | {cr} | {nt} |",
            label.style, label.size
        );
    }
    out
}

/// Table III: methods side by side; `grid[row][method]` is the cell of that row and method.
///
/// Rows of `grid` shorter than `methods` leave the missing cells empty (`–`).
#[must_use]
pub fn table_iii(methods: &[&str], rows: &[(RowLabel, Vec<Option<&Metrics>>)]) -> String {
    let mut out = String::from("| Environment | Style |");
    for method in methods {
        let _ = write!(out, " {method} SNR | {method} CR | {method} NT |");
    }
    out.push_str("\n|---|---|");
    for _ in methods {
        out.push_str("---|---|---|");
    }
    out.push('\n');
    for (label, row) in rows {
        let _ = write!(out, "| {} | {} |", label.style, label.size);
        for i in 0..methods.len() {
            let [snr, cr, nt] = cells(row.get(i).copied().flatten());
            let _ = write!(out, " {snr} | {cr} | {nt} |");
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{EpisodeOutcome, EpisodeSummary, test_episode};

    fn metrics(outcomes: &[(u32, EpisodeOutcome, u32)]) -> Metrics {
        let eps: Vec<EpisodeSummary> = outcomes
            .iter()
            .map(|&(seed_index, outcome, steps)| test_episode(seed_index, outcome, steps))
            .collect();
        Metrics::from_episodes(&eps).unwrap()
    }

    #[test]
    fn table_ii_formats_percent_and_steps() {
        use EpisodeOutcome::{Collision, Success};
        let m = metrics(&[
            (0, Success, 40),
            (0, Collision, 3),
            (1, Success, 50),
            (1, Success, 60),
        ]);
        let label = RowLabel {
            style: "S_r".into(),
            size: "4x4/10".into(),
        };
        let t = table_ii(&[(label, Some(&m))]);
        // SNR per seed {0.5, 1.0}: mean 75.0 %, std 35.4 %; CR {0.5, 0}: 25.0 ± 35.4 %;
        // NT per seed {40, 55}: 47.5 ± 10.6.
        assert!(
            t.contains("| S_r | 4x4/10 | 75.0 ± 35.4% | 25.0 ± 35.4% | 47.5 ± 10.6 |"),
            "{t}"
        );
    }

    #[test]
    fn table_iii_has_a_column_group_per_method() {
        use EpisodeOutcome::Timeout;
        let m = metrics(&[(0, Timeout, 200)]);
        let label = RowLabel {
            style: "S_d".into(),
            size: "4x4/10(D)".into(),
        };
        let t = table_iii(&["Tradition", "Random"], &[(label, vec![Some(&m), None])]);
        let lines: Vec<&str> = t.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[1].matches("---").count(), 8);
        assert!(
            lines[2].contains("0.0 ± 0.0% | 0.0 ± 0.0% | – | – | – | – |"),
            "{t}"
        );
    }
}
