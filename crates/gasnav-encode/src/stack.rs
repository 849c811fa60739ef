//! A fixed-length history of frames in one contiguous buffer.
//!
//! Layout: `[frame][channel][row][column]`, `f32`, frame 0 the oldest and
//! frame `history - 1` the newest, i.e. exactly `history` consecutive frames
//! of gasnav-sac's `ObservationSpec` (`channels = 2`, `height = L`,
//! `width = M`, `history = 3` in the paper: the current step, the previous
//! one and the one before). Reset semantics: [`FrameStack::reset`] fills every
//! slot with the episode's first frame, so the first observation of an
//! episode is that frame repeated (the same convention the sac replay
//! buffer uses); each [`FrameStack::push`] drops the oldest frame. Nothing is
//! allocated after construction.

use crate::error::{EncodeError, Result, invalid};

/// Rolling window of the last `history` frames.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameStack {
    frame_len: usize,
    history: usize,
    buffer: Vec<f32>,
    ready: bool,
}

impl FrameStack {
    /// A stack of `history` frames of `channels x height x width` values.
    ///
    /// # Errors
    /// [`EncodeError::InvalidConfig`] if a dimension is zero or the size overflows.
    pub fn new(channels: usize, height: usize, width: usize, history: usize) -> Result<Self> {
        for (field, value) in [
            ("channels", channels),
            ("height", height),
            ("width", width),
            ("history", history),
        ] {
            if value == 0 {
                return Err(invalid(field, value, "must be at least 1"));
            }
        }
        let frame_len = channels
            .checked_mul(height)
            .and_then(|n| n.checked_mul(width))
            .ok_or_else(|| invalid("width", width, "channels * height * width overflows"))?;
        let total = frame_len
            .checked_mul(history)
            .ok_or_else(|| invalid("history", history, "frame length * history overflows"))?;
        Ok(Self {
            frame_len,
            history,
            buffer: vec![0.0; total],
            ready: false,
        })
    }

    /// Values in one frame.
    #[must_use]
    pub fn frame_len(&self) -> usize {
        self.frame_len
    }

    /// Frames kept.
    #[must_use]
    pub fn history(&self) -> usize {
        self.history
    }

    /// `true` once [`reset`](Self::reset) has been called.
    #[must_use]
    pub fn is_ready(&self) -> bool {
        self.ready
    }

    fn check(&self, frame: &[f32]) -> Result<()> {
        if frame.len() == self.frame_len {
            Ok(())
        } else {
            Err(EncodeError::BufferLength {
                what: "frame",
                expected: self.frame_len,
                actual: frame.len(),
            })
        }
    }

    /// Starts an episode: every slot becomes a copy of `first_frame`.
    ///
    /// # Errors
    /// [`EncodeError::BufferLength`] if `first_frame` is not one frame long.
    pub fn reset(&mut self, first_frame: &[f32]) -> Result<()> {
        self.check(first_frame)?;
        for slot in self.buffer.chunks_exact_mut(self.frame_len) {
            slot.copy_from_slice(first_frame);
        }
        self.ready = true;
        Ok(())
    }

    /// Appends the newest frame and drops the oldest.
    ///
    /// # Errors
    /// [`EncodeError::StackNotReset`] before the first `reset`,
    /// [`EncodeError::BufferLength`] if `frame` is not one frame long.
    pub fn push(&mut self, frame: &[f32]) -> Result<()> {
        if !self.ready {
            return Err(EncodeError::StackNotReset);
        }
        self.check(frame)?;
        self.buffer.copy_within(self.frame_len.., 0);
        let newest = self.buffer.len() - self.frame_len;
        if let Some(slot) = self.buffer.get_mut(newest..) {
            slot.copy_from_slice(frame);
        }
        Ok(())
    }

    /// The whole observation, `history * frame_len` values, oldest frame first.
    #[must_use]
    pub fn as_slice(&self) -> &[f32] {
        &self.buffer
    }

    /// Frame `index` (0 = oldest), or `None` past the end.
    #[must_use]
    pub fn frame(&self, index: usize) -> Option<&[f32]> {
        self.buffer.chunks_exact(self.frame_len).nth(index)
    }

    /// The newest frame.
    #[must_use]
    pub fn newest(&self) -> &[f32] {
        let start = self.buffer.len() - self.frame_len;
        self.buffer.get(start..).unwrap_or(&[])
    }
}
