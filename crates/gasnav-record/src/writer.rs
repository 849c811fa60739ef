//! [`RecordWriter`]: episodes into an MCAP file with zstd chunks and JSON-schema messages.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use nalgebra::Point2;
use serde::Serialize;

use crate::config::{ChunkCompression, RecordConfig};
use crate::encode;
use crate::episode::{Episode, EpisodeMeta, StepRecord};
use crate::error::{RecordError, Result};
use crate::foxglove::Time;
use crate::schemas::topics;

/// What a finished recording holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecordSummary {
    /// Episodes begun.
    pub episodes: u32,
    /// Steps written.
    pub steps: u64,
    /// MCAP messages written.
    pub messages: u64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Open,
    Failed,
    Finished,
}

struct EpisodeState {
    meta: EpisodeMeta,
    base_ns: u64,
    last_ns: Option<u64>,
    trajectory: Vec<Point2<f64>>,
    obstacles: usize,
}

/// Writes gas-source-search episodes to MCAP.
///
/// Every step writes, all at the step's recording time: two `foxglove.FrameTransform`s on
/// `/tf` (`map -> base_link`, `base_link -> velodyne`), a `foxglove.PointCloud` on
/// `/velodyne_points` (unless disabled), a `foxglove.SceneUpdate` on `/scene`, a
/// `foxglove.Grid` on `/concentration` (when the step has a map), `gasnav.GasReadings` on
/// `/gas`, `gasnav.RewardTerms` on `/reward` and one `foxglove.Log` per event on `/events`.
/// An episode starts with one `gasnav.EpisodeMeta` on `/gasnav/episode`.
///
/// Durability: chunks are built in memory and written whole, so an I/O error loses at most the
/// chunk being built; the error is returned and the writer refuses further writes. A file left
/// without its summary (crash, error, kill) is read back with
/// [`Recording::recover`](crate::Recording::recover). With
/// [`RecordConfig::flush_each_episode`] every ended episode is on disk in whole chunks.
/// [`RecordWriter::finish`] is the explicit end; dropping an unfinished writer logs a `tracing`
/// warning and finishes best-effort (errors are logged, not returned).
///
/// ```
/// # fn main() -> gasnav_record::Result<()> {
/// use gasnav_record::{EpisodeMeta, Pose2, RecordConfig, RecordWriter, StepRecord};
/// use nalgebra::Point3;
/// let dir = tempfile::tempdir().unwrap();
/// let mut w = RecordWriter::create(dir.path().join("run.mcap"), RecordConfig::default())?;
/// w.begin_episode(&EpisodeMeta::new(0, 7, "S_r 4x4", 0.5, Point3::new(3.0, 3.0, 0.1)))?;
/// w.write_step(&StepRecord::new(0, 0.0, Pose2::new(0.5, 0.5, 0.0)))?;
/// let summary = w.finish()?;
/// assert_eq!(summary.steps, 1);
/// # Ok(())
/// # }
/// ```
pub struct RecordWriter<W: Write + Seek> {
    inner: Option<mcap::Writer<W>>,
    channel_ids: [u16; topics::ALL.len()],
    config: RecordConfig,
    path: Option<PathBuf>,
    state: State,
    episode: Option<EpisodeState>,
    next_base_ns: u64,
    sequence: u32,
    summary: RecordSummary,
    json: Vec<u8>,
    bytes: Vec<u8>,
    text: String,
}

impl<W: Write + Seek> std::fmt::Debug for RecordWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordWriter")
            .field("path", &self.path)
            .field("state", &self.state)
            .field("summary", &self.summary)
            .finish_non_exhaustive()
    }
}

impl RecordWriter<BufWriter<File>> {
    /// Creates (truncates) the file at `path` and writes the MCAP header, schemas and channels.
    ///
    /// # Errors
    /// [`RecordError::Io`] if the file cannot be created; [`RecordError::InvalidConfig`] for a
    /// bad config; [`RecordError::Mcap`] if the header cannot be written.
    pub fn create(path: impl AsRef<Path>, config: RecordConfig) -> Result<Self> {
        let path = path.as_ref();
        config.validate()?;
        let file = File::create(path).map_err(|e| RecordError::io(path, e))?;
        let mut w = Self::new(BufWriter::new(file), config)?;
        w.path = Some(path.to_owned());
        Ok(w)
    }
}

impl<W: Write + Seek> RecordWriter<W> {
    /// Starts a recording on any seekable sink (a file, a `Cursor<Vec<u8>>`).
    ///
    /// # Errors
    /// [`RecordError::InvalidConfig`] for a bad config; [`RecordError::Mcap`] if the header
    /// cannot be written.
    pub fn new(sink: W, config: RecordConfig) -> Result<Self> {
        config.validate()?;
        let compression = match config.compression {
            ChunkCompression::Zstd => Some(mcap::Compression::Zstd),
            ChunkCompression::None => None,
        };
        let options = mcap::WriteOptions::new()
            .compression(compression)
            .compression_level(config.zstd_level)
            .compression_threads(config.zstd_threads)
            .chunk_size(Some(config.chunk_size_bytes))
            .disable_seeking(true)
            .profile("")
            .library(concat!("gasnav-record ", env!("CARGO_PKG_VERSION")));
        let mut inner = options.create(sink)?;
        let mut channel_ids = [0u16; topics::ALL.len()];
        for (id, (topic, schema)) in channel_ids.iter_mut().zip(topics::ALL) {
            let schema_id = inner.add_schema(schema.name, "jsonschema", schema.json.as_bytes())?;
            *id = inner.add_channel(schema_id, topic, "json", &BTreeMap::new())?;
        }
        Ok(Self {
            inner: Some(inner),
            channel_ids,
            config,
            path: None,
            state: State::Open,
            episode: None,
            next_base_ns: 0,
            sequence: 0,
            summary: RecordSummary::default(),
            json: Vec::new(),
            bytes: Vec::new(),
            text: String::new(),
        })
    }

    /// The config this writer was made with.
    #[must_use]
    pub fn config(&self) -> &RecordConfig {
        &self.config
    }

    /// Counts so far.
    #[must_use]
    pub fn summary(&self) -> RecordSummary {
        self.summary
    }

    /// Marks the writer failed and lets go of the sink without writing anything more, so the
    /// file ends after its last complete chunk.
    fn fail(&mut self) {
        self.state = State::Failed;
        if let Some(inner) = self.inner.take() {
            drop(inner.into_inner());
        }
    }

    fn check_open(&self) -> Result<()> {
        match self.state {
            State::Open => Ok(()),
            State::Failed => Err(RecordError::WriterClosed("an earlier write failed")),
            State::Finished => Err(RecordError::WriterClosed("finish was called")),
        }
    }

    /// Serialises `msg` and writes it on `topic` at `log_ns`; a failure poisons the writer.
    fn emit<T: Serialize>(&mut self, topic_index: usize, log_ns: u64, msg: &T) -> Result<()> {
        let (topic, _) = topics::ALL[topic_index];
        self.json.clear();
        serde_json::to_writer(&mut self.json, msg).map_err(|e| RecordError::json(topic, e))?;
        let header = mcap::records::MessageHeader {
            channel_id: self.channel_ids[topic_index],
            sequence: self.sequence,
            log_time: log_ns,
            publish_time: log_ns,
        };
        let Some(inner) = self.inner.as_mut() else {
            return Err(RecordError::WriterClosed("finish was called"));
        };
        if let Err(e) = inner.write_to_known_channel(&header, &self.json) {
            self.fail();
            return Err(e.into());
        }
        self.sequence = self.sequence.wrapping_add(1);
        self.summary.messages += 1;
        Ok(())
    }

    fn close_episode(&mut self) -> Result<()> {
        if let Some(ep) = self.episode.take() {
            let end_ns = ep.last_ns.unwrap_or(ep.base_ns);
            self.next_base_ns = end_ns.saturating_add(seconds_to_ns(self.config.episode_gap_s)?);
            if self.config.flush_each_episode
                && let Some(inner) = self.inner.as_mut()
                && let Err(e) = inner.flush()
            {
                self.fail();
                return Err(e.into());
            }
        }
        Ok(())
    }

    /// Ends the current episode (if any) and starts a new one, writing its metadata.
    ///
    /// # Errors
    /// [`RecordError::InvalidData`] for non-finite or non-positive metadata;
    /// [`RecordError::WriterClosed`] after a failure or `finish`; [`RecordError::Mcap`] on a
    /// write error.
    pub fn begin_episode(&mut self, meta: &EpisodeMeta) -> Result<()> {
        self.check_open()?;
        meta.validate()?;
        self.close_episode()?;
        let base_ns = self.next_base_ns;
        let msg = encode::meta_msg(Time::from_ns(base_ns), meta);
        self.emit(0, base_ns, &msg)?;
        self.episode = Some(EpisodeState {
            meta: meta.clone(),
            base_ns,
            last_ns: None,
            trajectory: Vec::new(),
            obstacles: 0,
        });
        self.summary.episodes += 1;
        Ok(())
    }

    /// Writes one step of the current episode.
    ///
    /// # Errors
    /// [`RecordError::NoEpisode`] before [`RecordWriter::begin_episode`];
    /// [`RecordError::InvalidData`] for non-finite values or a time not after the previous
    /// step's; [`RecordError::WriterClosed`] after a failure or `finish`;
    /// [`RecordError::Mcap`] on a write error (the writer is then closed).
    pub fn write_step(&mut self, step: &StepRecord) -> Result<()> {
        self.check_open()?;
        step.validate()?;
        let Some(ep) = self.episode.as_mut() else {
            return Err(RecordError::NoEpisode);
        };
        let log_ns = ep.base_ns.saturating_add(seconds_to_ns(step.time_s)?);
        if let Some(last) = ep.last_ns
            && log_ns <= last
        {
            return Err(RecordError::invalid(
                format!("step {} time", step.step),
                format!(
                    "time_s {} is not after the previous step's (1 ns resolution)",
                    step.time_s
                ),
            ));
        }
        ep.last_ns = Some(log_ns);
        ep.trajectory.push(step.pose.position());
        let t = Time::from_ns(log_ns);
        let episode = ep.meta.episode;
        let [tf_base, tf_velodyne] = encode::transforms(t, &ep.meta, step);
        let scene = encode::scene_update(t, &ep.meta, step, ep.obstacles, &ep.trajectory);
        ep.obstacles = step.obstacles.len();

        self.emit(1, log_ns, &tf_base)?;
        self.emit(1, log_ns, &tf_velodyne)?;
        if self.config.write_clouds {
            let keep = usize::try_from(self.config.cloud_keep_every).unwrap_or(usize::MAX);
            let mut cloud = encode::point_cloud(
                t,
                &step.cloud_velodyne,
                keep,
                &mut self.bytes,
                &mut self.text,
            );
            let result = self.emit(2, log_ns, &cloud);
            // Hand the base64 buffer back for the next scan.
            self.text = std::mem::take(&mut cloud.data);
            result?;
        }
        self.emit(3, log_ns, &scene)?;
        if let Some(g) = &step.concentration {
            let grid = encode::grid(t, g, &mut self.bytes);
            self.emit(4, log_ns, &grid)?;
        }
        self.emit(5, log_ns, &encode::gas_msg(t, episode, step))?;
        self.emit(6, log_ns, &encode::reward_msg(t, episode, step))?;
        for event in &step.events {
            self.emit(7, log_ns, &encode::log_msg(t, episode, step.step, event))?;
        }
        self.summary.steps += 1;
        Ok(())
    }

    /// Ends the current episode: with [`RecordConfig::flush_each_episode`] its last chunk is
    /// written out, so the episode survives a later crash. Also done by the next
    /// [`begin_episode`](Self::begin_episode) and by [`finish`](Self::finish).
    ///
    /// # Errors
    /// [`RecordError::WriterClosed`] after a failure or `finish`; [`RecordError::Mcap`] on a
    /// write error (the writer is then closed).
    pub fn end_episode(&mut self) -> Result<()> {
        self.check_open()?;
        self.close_episode()
    }

    /// Writes a whole episode: [`begin_episode`](Self::begin_episode), every step, then
    /// [`end_episode`](Self::end_episode).
    ///
    /// # Errors
    /// As those methods.
    pub fn write_episode(&mut self, episode: &Episode) -> Result<()> {
        self.begin_episode(&episode.meta)?;
        episode.steps.iter().try_for_each(|s| self.write_step(s))?;
        self.end_episode()
    }

    fn finish_inner(&mut self) -> Result<Option<W>> {
        self.check_open()?;
        self.close_episode()?;
        self.state = State::Finished;
        let Some(mut inner) = self.inner.take() else {
            return Ok(None);
        };
        inner.finish()?;
        let mut sink = inner.into_inner();
        sink.flush().map_err(|e| match &self.path {
            Some(p) => RecordError::io(p, e),
            None => RecordError::Mcap(mcap::McapError::Io(e)),
        })?;
        Ok(Some(sink))
    }

    /// Writes the summary and footer and flushes the sink.
    ///
    /// # Errors
    /// [`RecordError::WriterClosed`] after an earlier failure (the file then ends at its last
    /// complete chunk: read it with [`Recording::recover`](crate::Recording::recover));
    /// [`RecordError::Mcap`] / [`RecordError::Io`] if the summary cannot be written.
    pub fn finish(mut self) -> Result<RecordSummary> {
        self.finish_inner()?;
        Ok(self.summary)
    }

    /// As [`finish`](Self::finish), and hands back the sink (e.g. the `Cursor` of an in-memory
    /// recording).
    ///
    /// # Errors
    /// As [`finish`](Self::finish).
    pub fn finish_into_inner(mut self) -> Result<(W, RecordSummary)> {
        match self.finish_inner()? {
            Some(sink) => Ok((sink, self.summary)),
            None => Err(RecordError::WriterClosed("finish was called")),
        }
    }
}

impl<W: Write + Seek> Drop for RecordWriter<W> {
    fn drop(&mut self) {
        if self.state == State::Open {
            tracing::warn!(
                path = ?self.path,
                "RecordWriter dropped without finish(); finishing the recording best-effort"
            );
            if let Err(e) = self.finish_inner() {
                tracing::error!(path = ?self.path, error = %e, "finishing a dropped RecordWriter failed");
            }
        }
    }
}

fn seconds_to_ns(s: f64) -> Result<u64> {
    let ns = (s * 1e9).round();
    if !(ns.is_finite() && (0.0..1.8e19).contains(&ns)) {
        return Err(RecordError::invalid(
            "time",
            format!("{s} s is outside the recordable range"),
        ));
    }
    Ok(ns as u64)
}
