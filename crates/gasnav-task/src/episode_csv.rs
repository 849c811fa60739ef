//! Per-episode CSV files of evaluation runs.
//!
//! One header line, then one line per [`EpisodeSummary`], columns in this order:
//! `preset,method,seed_index,episode,episode_seed,outcome,steps,return,path_length_m,`
//! `initial_distance_m,final_distance_m,min_clearance_m,goals_proposed`.
//! Floats are written with Rust's shortest round-trip formatting, so reading a file back gives
//! the same values bit for bit. Names must not contain commas, quotes or line breaks.

use crate::error::{Result, TaskError};
use crate::metrics::{EpisodeOutcome, EpisodeSummary};
use std::fmt::Write as _;
use std::path::Path;

/// The CSV header line (without the line break).
pub const EPISODE_CSV_HEADER: &str = "preset,method,seed_index,episode,episode_seed,outcome,steps,return,path_length_m,initial_distance_m,final_distance_m,min_clearance_m,goals_proposed";

/// Renders `episodes` as CSV text with the header.
///
/// # Errors
/// [`TaskError::InvalidConfig`] when a preset or method name contains `,`, `"` or a line break.
pub fn episodes_to_csv(episodes: &[EpisodeSummary]) -> Result<String> {
    let mut out = String::with_capacity(64 + 120 * episodes.len());
    out.push_str(EPISODE_CSV_HEADER);
    out.push('\n');
    for e in episodes {
        for name in [&e.preset, &e.method] {
            if name.contains([',', '"', '\n', '\r']) {
                return Err(TaskError::InvalidConfig {
                    field: "episode name",
                    reason: format!("`{name}` contains a CSV delimiter"),
                });
            }
        }
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            e.preset,
            e.method,
            e.seed_index,
            e.episode,
            e.episode_seed,
            e.outcome.as_str(),
            e.steps,
            e.episode_return,
            e.path_length_m,
            e.initial_distance_m,
            e.final_distance_m,
            e.min_clearance_m,
            e.goals_proposed
        );
    }
    Ok(out)
}

/// Writes `episodes` as CSV to `path` (created or truncated).
///
/// # Errors
/// [`TaskError::Io`] when the file cannot be written; see [`episodes_to_csv`].
pub fn write_episodes_csv(path: &Path, episodes: &[EpisodeSummary]) -> Result<()> {
    let text = episodes_to_csv(episodes)?;
    std::fs::write(path, text).map_err(|source| TaskError::Io {
        path: path.to_owned(),
        source,
    })
}

fn parse_field<T: std::str::FromStr>(line: usize, column: &'static str, s: &str) -> Result<T> {
    s.trim().parse().map_err(|_| TaskError::InvalidConfig {
        field: "episode csv",
        reason: format!("line {line}: cannot parse column `{column}` from `{s}`"),
    })
}

/// Parses CSV text written by [`episodes_to_csv`].
///
/// # Errors
/// [`TaskError::InvalidConfig`] naming the line and column that does not parse, or a wrong
/// header.
pub fn episodes_from_csv(text: &str) -> Result<Vec<EpisodeSummary>> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h.trim() == EPISODE_CSV_HEADER => {}
        _ => {
            return Err(TaskError::InvalidConfig {
                field: "episode csv",
                reason: format!("first line must be the header `{EPISODE_CSV_HEADER}`"),
            });
        }
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let [
            preset,
            method,
            seed_index,
            episode,
            seed,
            outcome,
            steps,
            ret,
            path,
            d0,
            d1,
            clr,
            goals,
        ] = f.as_slice()
        else {
            return Err(TaskError::InvalidConfig {
                field: "episode csv",
                reason: format!("line {n}: expected 13 columns, found {}", f.len()),
            });
        };
        let outcome = match outcome.trim() {
            "success" => EpisodeOutcome::Success,
            "collision" => EpisodeOutcome::Collision,
            "timeout" => EpisodeOutcome::Timeout,
            other => {
                return Err(TaskError::InvalidConfig {
                    field: "episode csv",
                    reason: format!("line {n}: unknown outcome `{other}`"),
                });
            }
        };
        out.push(EpisodeSummary {
            preset: (*preset).to_owned(),
            method: (*method).to_owned(),
            seed_index: parse_field(n, "seed_index", seed_index)?,
            episode: parse_field(n, "episode", episode)?,
            episode_seed: parse_field(n, "episode_seed", seed)?,
            outcome,
            steps: parse_field(n, "steps", steps)?,
            episode_return: parse_field(n, "return", ret)?,
            path_length_m: parse_field(n, "path_length_m", path)?,
            initial_distance_m: parse_field(n, "initial_distance_m", d0)?,
            final_distance_m: parse_field(n, "final_distance_m", d1)?,
            min_clearance_m: parse_field(n, "min_clearance_m", clr)?,
            goals_proposed: parse_field(n, "goals_proposed", goals)?,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<EpisodeSummary> {
        vec![
            EpisodeSummary {
                preset: "sr-4x4-10".into(),
                method: "tradition".into(),
                seed_index: 3,
                episode: 17,
                episode_seed: u64::MAX - 5,
                outcome: EpisodeOutcome::Collision,
                steps: 42,
                episode_return: -4.123_456_789_012_345,
                path_length_m: 2.5,
                initial_distance_m: 3.1,
                final_distance_m: 0.1 + 0.2,
                min_clearance_m: 0.0,
                goals_proposed: 5,
            },
            EpisodeSummary {
                outcome: EpisodeOutcome::Success,
                ..sample_one()
            },
        ]
    }

    fn sample_one() -> EpisodeSummary {
        EpisodeSummary {
            preset: "sm-4x4-30".into(),
            method: "random".into(),
            seed_index: 0,
            episode: 0,
            episode_seed: 1,
            outcome: EpisodeOutcome::Timeout,
            steps: 200,
            episode_return: 1.0 / 3.0,
            path_length_m: 0.0,
            initial_distance_m: 1.0,
            final_distance_m: 1.0,
            min_clearance_m: f64::INFINITY,
            goals_proposed: 1,
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let eps = sample();
        let text = episodes_to_csv(&eps).unwrap();
        assert_eq!(text.lines().count(), 3);
        assert_eq!(episodes_from_csv(&text).unwrap(), eps);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(episodes_from_csv("nope\n").is_err());
        let text = format!("{EPISODE_CSV_HEADER}\na,b,1\n");
        let err = episodes_from_csv(&text).unwrap_err().to_string();
        assert!(err.contains("line 2"), "{err}");
        let mut e = sample_one();
        e.method = "a,b".into();
        assert!(episodes_to_csv(&[e]).is_err());
    }
}
