//! [`RecordConfig`]: how a recording is written.

use serde::{Deserialize, Serialize};

use crate::error::{RecordError, Result};

/// Chunk compression of a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ChunkCompression {
    /// zstd, as the Foxglove tools expect (default).
    #[default]
    Zstd,
    /// No compression (larger files, fastest to write).
    None,
}

/// Settings of a [`RecordWriter`](crate::RecordWriter); TOML-loadable, `Default` is sensible
/// for Foxglove viewing (the paper records nothing, so there is no paper value).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordConfig {
    /// Chunk compression.
    pub compression: ChunkCompression,
    /// zstd level (0 = zstd's default, 3; 1..=19 faster .. smaller). Ignored without zstd.
    pub zstd_level: u32,
    /// zstd worker threads (0 = compress on the calling thread, deterministic and cheapest on
    /// a shared machine).
    pub zstd_threads: u32,
    /// Target uncompressed chunk size, bytes. A chunk is the unit that survives a crash: a
    /// failed write loses at most the chunk being built. Default 1 MiB.
    pub chunk_size_bytes: u64,
    /// Write the LiDAR cloud at all.
    pub write_clouds: bool,
    /// Cloud downsampling: keep every n-th point of the scan (1 = every point). For an
    /// organised VLP-16 scan this thins columns uniformly.
    pub cloud_keep_every: u32,
    /// Close the chunk after each episode (so a crash never loses a finished episode).
    pub flush_each_episode: bool,
    /// Recording-time gap inserted between consecutive episodes, s.
    pub episode_gap_s: f64,
}

impl Default for RecordConfig {
    fn default() -> Self {
        Self {
            compression: ChunkCompression::Zstd,
            zstd_level: 0,
            zstd_threads: 0,
            chunk_size_bytes: 1024 * 1024,
            write_clouds: true,
            cloud_keep_every: 1,
            flush_each_episode: true,
            episode_gap_s: 1.0,
        }
    }
}

impl RecordConfig {
    /// Checks every field.
    ///
    /// # Errors
    /// [`RecordError::InvalidConfig`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, reason: String| Err(RecordError::InvalidConfig { field, reason });
        if self.zstd_level > 19 {
            return bad(
                "zstd_level",
                format!("must be 0..=19, got {}", self.zstd_level),
            );
        }
        if self.chunk_size_bytes < 1024 {
            return bad(
                "chunk_size_bytes",
                format!("must be >= 1024, got {}", self.chunk_size_bytes),
            );
        }
        if self.cloud_keep_every == 0 {
            return bad("cloud_keep_every", "must be >= 1".to_owned());
        }
        if !(self.episode_gap_s.is_finite() && self.episode_gap_s >= 0.0) {
            return bad(
                "episode_gap_s",
                format!("must be finite and >= 0, got {}", self.episode_gap_s),
            );
        }
        Ok(())
    }

    /// Parses and validates a TOML document (every field optional).
    ///
    /// # Errors
    /// [`RecordError::InvalidConfig`] on a TOML error or a bad value.
    pub fn from_toml_str(text: &str) -> Result<Self> {
        let config: Self = toml::from_str(text).map_err(|e| RecordError::InvalidConfig {
            field: "toml",
            reason: e.to_string(),
        })?;
        config.validate()?;
        Ok(config)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_toml_round_trips() {
        let c = RecordConfig::default();
        c.validate().unwrap();
        let text = toml::to_string(&c).unwrap();
        assert_eq!(RecordConfig::from_toml_str(&text).unwrap(), c);
        let c =
            RecordConfig::from_toml_str("cloud_keep_every = 4\ncompression = \"none\"").unwrap();
        assert_eq!(c.cloud_keep_every, 4);
        assert_eq!(c.compression, ChunkCompression::None);
    }

    #[test]
    fn rejects_bad_fields() {
        let e = RecordConfig::from_toml_str("cloud_keep_every = 0").unwrap_err();
        assert!(matches!(
            e,
            RecordError::InvalidConfig {
                field: "cloud_keep_every",
                ..
            }
        ));
        let e = RecordConfig::from_toml_str("chunk_size_bytes = 10").unwrap_err();
        assert!(matches!(
            e,
            RecordError::InvalidConfig {
                field: "chunk_size_bytes",
                ..
            }
        ));
        let e = RecordConfig::from_toml_str("episode_gap_s = -1.0").unwrap_err();
        assert!(matches!(
            e,
            RecordError::InvalidConfig {
                field: "episode_gap_s",
                ..
            }
        ));
        let e = RecordConfig::from_toml_str("no_such = 1").unwrap_err();
        assert!(matches!(
            e,
            RecordError::InvalidConfig { field: "toml", .. }
        ));
    }
}
