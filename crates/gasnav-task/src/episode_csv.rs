//! Per-episode CSV files of evaluation runs.
//!
//! One header line, then one line per [`EpisodeSummary`], columns in this order:
//! `preset,method,seed_index,episode,episode_seed,outcome,steps,return,path_length_m,`
//! `initial_distance_m,final_distance_m,min_clearance_m,goals_proposed,contact`.
//! Floats are written with Rust's shortest round-trip formatting, so reading a file back gives
//! the same values bit for bit. Names must not contain commas, quotes or line breaks.
//! `contact` is empty unless the episode ended in a collision; then it is what the robot touched
//! and who moved, as gasnav-sim's `Contact` writes it (`wall`, `obstacle:3`, `into_mover:0`,
//! `struck_by_mover:1`). Files written before that column existed
//! ([`EPISODE_CSV_HEADER_WITHOUT_CONTACT`]) still read, with no contacts.

use crate::error::{Result, TaskError};
use crate::metrics::{EpisodeOutcome, EpisodeSummary};
use gasnav_sim::Contact;
use std::fmt::Write as _;
use std::path::Path;

/// The CSV header line (without the line break).
pub const EPISODE_CSV_HEADER: &str = "preset,method,seed_index,episode,episode_seed,outcome,steps,return,path_length_m,initial_distance_m,final_distance_m,min_clearance_m,goals_proposed,contact";

/// The header of files written before the `contact` column (sessions up to 28); still read.
pub const EPISODE_CSV_HEADER_WITHOUT_CONTACT: &str = "preset,method,seed_index,episode,episode_seed,outcome,steps,return,path_length_m,initial_distance_m,final_distance_m,min_clearance_m,goals_proposed";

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
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
            e.goals_proposed,
            e.contact.map(|c| c.to_string()).unwrap_or_default()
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

/// Parses CSV text written by [`episodes_to_csv`] (or with the older header without `contact`).
///
/// # Errors
/// [`TaskError::InvalidConfig`] naming the line and column that does not parse, or a wrong
/// header.
pub fn episodes_from_csv(text: &str) -> Result<Vec<EpisodeSummary>> {
    let mut lines = text.lines().enumerate();
    let with_contact = match lines.next() {
        Some((_, h)) if h.trim() == EPISODE_CSV_HEADER => true,
        Some((_, h)) if h.trim() == EPISODE_CSV_HEADER_WITHOUT_CONTACT => false,
        _ => {
            return Err(TaskError::InvalidConfig {
                field: "episode csv",
                reason: format!("first line must be the header `{EPISODE_CSV_HEADER}`"),
            });
        }
    };
    let columns = if with_contact { 14 } else { 13 };
    let mut out = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let mut f: Vec<&str> = line.split(',').collect();
        if f.len() != columns {
            return Err(TaskError::InvalidConfig {
                field: "episode csv",
                reason: format!("line {n}: expected {columns} columns, found {}", f.len()),
            });
        }
        let contact = if with_contact {
            match f.pop().map(str::trim) {
                None | Some("") => None,
                Some(text) => {
                    Some(
                        Contact::parse(text).ok_or_else(|| TaskError::InvalidConfig {
                            field: "episode csv",
                            reason: format!(
                                "line {n}: cannot parse column `contact` from `{text}`"
                            ),
                        })?,
                    )
                }
            }
        } else {
            None
        };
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
            contact,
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
                contact: Some(Contact::StruckByMover { index: 2 }),
            },
            EpisodeSummary {
                outcome: EpisodeOutcome::Success,
                ..sample_one()
            },
            EpisodeSummary {
                outcome: EpisodeOutcome::Collision,
                contact: Some(Contact::Wall),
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
            contact: None,
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let eps = sample();
        let text = episodes_to_csv(&eps).unwrap();
        assert_eq!(text.lines().count(), 4);
        assert!(text.contains(",struck_by_mover:2\n"), "{text}");
        assert_eq!(episodes_from_csv(&text).unwrap(), eps);
    }

    #[test]
    fn files_without_the_contact_column_still_read() {
        let eps = sample();
        let text = episodes_to_csv(&eps).unwrap();
        let old: String = text
            .lines()
            .map(|l| format!("{}\n", &l[..l.rfind(',').unwrap()]))
            .collect();
        assert!(old.starts_with(&format!("{EPISODE_CSV_HEADER_WITHOUT_CONTACT}\n")));
        let read = episodes_from_csv(&old).unwrap();
        let without: Vec<_> = eps
            .into_iter()
            .map(|e| EpisodeSummary { contact: None, ..e })
            .collect();
        assert_eq!(read, without);
        // Old files have 13 columns, new ones 14; a row must match its header.
        let mixed = format!(
            "{EPISODE_CSV_HEADER_WITHOUT_CONTACT}\n{}",
            text.lines().nth(1).unwrap()
        );
        assert!(
            episodes_from_csv(&mixed)
                .unwrap_err()
                .to_string()
                .contains("expected 13")
        );
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(episodes_from_csv("nope\n").is_err());
        let text = format!("{EPISODE_CSV_HEADER}\na,b,1\n");
        let err = episodes_from_csv(&text).unwrap_err().to_string();
        assert!(err.contains("line 2"), "{err}");
        let mut bad = episodes_to_csv(&sample()).unwrap();
        bad = bad.replace("struck_by_mover:2", "struck:2");
        let err = episodes_from_csv(&bad).unwrap_err().to_string();
        assert!(err.contains("contact") && err.contains("line 2"), "{err}");
        let mut e = sample_one();
        e.method = "a,b".into();
        assert!(episodes_to_csv(&[e]).is_err());
    }
}
