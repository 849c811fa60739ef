//! Sequence replay buffer that stores each frame once.
//!
//! Slots form a ring in write order. An episode occupies consecutive slots:
//! its first frame (flagged *start*), then one slot per step holding the frame
//! observed after that step. Slot `j` carries the transition taken *from* its
//! frame (action, reward, terminated, truncated), so the final frame of an
//! episode carries none. The observation of slot `j` is the `history` frames
//! ending at `j`, oldest first, repeating the episode's first frame where the
//! history reaches before it; the next observation is the one of slot `j+1`.
//! A transition is sampleable while every frame it needs is still stored.

use crate::environment::ObservationSpec;
use crate::error::{Result, SacError, check_len, invalid};
use rand::Rng;

const START: u8 = 1;
const HAS_TRANSITION: u8 = 2;
const TERMINATED: u8 = 4;
const TRUNCATED: u8 = 8;

/// A sampled mini-batch, `[batch, history, c, h, w]` observations.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// Observations `s`.
    pub obs: Vec<f32>,
    /// Next observations `s'`.
    pub next_obs: Vec<f32>,
    /// Actions taken in `s`.
    pub actions: Vec<usize>,
    /// Rewards.
    pub rewards: Vec<f32>,
    /// `s'` is terminal (no bootstrap).
    pub terminated: Vec<bool>,
}

impl Batch {
    /// Number of transitions.
    #[must_use]
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// `true` when empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

/// Ring buffer of frames with per-slot transition data.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBuffer {
    pub(crate) spec: ObservationSpec,
    pub(crate) capacity: usize,
    pub(crate) frames: Vec<f32>,
    pub(crate) actions: Vec<u32>,
    pub(crate) rewards: Vec<f32>,
    pub(crate) flags: Vec<u8>,
    /// Slots ever written.
    pub(crate) written: u64,
    /// An episode is open (its latest frame awaits an action).
    pub(crate) open: bool,
}

impl ReplayBuffer {
    /// A buffer of `capacity` frame slots (about one per transition; the paper: 3,000).
    ///
    /// # Errors
    /// [`SacError::InvalidConfig`] if `capacity < history + 1` or the frame is empty.
    pub fn new(spec: ObservationSpec, capacity: usize) -> Result<Self> {
        if spec.frame_len() == 0 || spec.history == 0 {
            return Err(invalid("spec", "frame and history must be non-empty"));
        }
        if capacity < spec.history + 1 {
            return Err(invalid(
                "replay.capacity",
                format!("{capacity} < history + 1 = {}", spec.history + 1),
            ));
        }
        Ok(Self {
            spec,
            capacity,
            frames: vec![0.0; capacity * spec.frame_len()],
            actions: vec![0; capacity],
            rewards: vec![0.0; capacity],
            flags: vec![0; capacity],
            written: 0,
            open: false,
        })
    }

    /// Frame slots.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Slots currently holding a frame.
    #[must_use]
    pub fn len(&self) -> usize {
        self.written.min(self.capacity as u64) as usize
    }

    /// `true` before the first frame.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.written == 0
    }

    fn oldest(&self) -> u64 {
        self.written - self.len() as u64
    }

    fn slot(&self, abs: u64) -> usize {
        (abs % self.capacity as u64) as usize
    }

    fn write_frame(&mut self, frame: &[f32], flags: u8) {
        let s = self.slot(self.written);
        let fl = self.spec.frame_len();
        self.frames[s * fl..(s + 1) * fl].copy_from_slice(frame);
        self.flags[s] = flags;
        self.actions[s] = 0;
        self.rewards[s] = 0.0;
        self.written += 1;
    }

    /// Begins an episode with its first frame (closing any open one without a transition).
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] for a frame of the wrong size.
    pub fn start_episode(&mut self, frame: &[f32]) -> Result<()> {
        check_len("replay frame", self.spec.frame_len(), frame.len())?;
        self.write_frame(frame, START);
        self.open = true;
        Ok(())
    }

    /// Records the step taken from the latest frame and the frame it led to.
    ///
    /// # Errors
    /// [`SacError::Replay`] without an open episode; [`SacError::LengthMismatch`]
    /// for a wrong-sized frame; [`SacError::NonFinite`] for a NaN/inf reward.
    pub fn push(
        &mut self,
        action: usize,
        reward: f32,
        terminated: bool,
        truncated: bool,
        next_frame: &[f32],
    ) -> Result<()> {
        check_len("replay frame", self.spec.frame_len(), next_frame.len())?;
        if !self.open {
            return Err(SacError::Replay(
                "push without an open episode (call start_episode first)".into(),
            ));
        }
        if !reward.is_finite() {
            return Err(SacError::NonFinite("reward"));
        }
        let action = u32::try_from(action)
            .map_err(|_| SacError::Replay(format!("action {action} does not fit u32")))?;
        let s = self.slot(self.written - 1);
        let mut f = self.flags[s] | HAS_TRANSITION;
        if terminated {
            f |= TERMINATED;
        }
        if truncated {
            f |= TRUNCATED;
        }
        self.flags[s] = f;
        self.actions[s] = action;
        self.rewards[s] = reward;
        self.write_frame(next_frame, 0);
        self.open = !(terminated || truncated);
        Ok(())
    }

    /// Absolute slots of the observation ending at `abs`, oldest first, or
    /// `None` if a needed frame was overwritten.
    fn history_slots(&self, abs: u64, out: &mut [u64]) -> bool {
        let h = out.len();
        let oldest = self.oldest();
        let mut cur = abs;
        out[h - 1] = cur;
        for k in (0..h - 1).rev() {
            if self.flags[self.slot(cur)] & START == 0 {
                if cur <= oldest {
                    return false;
                }
                cur -= 1;
            }
            out[k] = cur;
        }
        true
    }

    fn sampleable(&self, abs: u64, scratch: &mut [u64]) -> bool {
        abs + 1 < self.written
            && self.flags[self.slot(abs)] & HAS_TRANSITION != 0
            && self.history_slots(abs, scratch)
    }

    /// Number of transitions that can be sampled now.
    #[must_use]
    pub fn sampleable_len(&self) -> usize {
        let mut scratch = vec![0; self.spec.history];
        (self.oldest()..self.written)
            .filter(|&j| self.sampleable(j, &mut scratch))
            .count()
    }

    fn copy_obs(&self, abs: u64, scratch: &mut [u64], out: &mut [f32]) {
        let fl = self.spec.frame_len();
        self.history_slots(abs, scratch);
        for (k, &a) in scratch.iter().enumerate() {
            let s = self.slot(a);
            out[k * fl..(k + 1) * fl].copy_from_slice(&self.frames[s * fl..(s + 1) * fl]);
        }
    }

    /// Fills `batch` with `size` transitions drawn uniformly with replacement
    /// from the sampleable ones.
    ///
    /// # Errors
    /// [`SacError::NotEnoughData`] when no transition is sampleable.
    pub fn sample_into(&self, size: usize, rng: &mut impl Rng, batch: &mut Batch) -> Result<()> {
        let h = self.spec.history;
        let mut scratch = [0u64; 16];
        let mut heap;
        let scratch: &mut [u64] = if h <= 16 {
            &mut scratch[..h]
        } else {
            heap = vec![0u64; h];
            &mut heap[..]
        };
        let transitions = (self.oldest()..self.written)
            .filter(|&j| self.flags[self.slot(j)] & HAS_TRANSITION != 0)
            .count();
        if transitions == 0 && size > 0 {
            return Err(SacError::NotEnoughData {
                available: 0,
                required: 1,
            });
        }
        let olen = self.spec.observation_len();
        batch.obs.resize(size * olen, 0.0);
        batch.next_obs.resize(size * olen, 0.0);
        batch.actions.clear();
        batch.rewards.clear();
        batch.terminated.clear();
        let (lo, hi) = (self.oldest(), self.written - 1);
        let mut tries = 0usize;
        let mut i = 0;
        while i < size {
            let j = rng.random_range(lo..hi);
            if !self.sampleable(j, scratch) {
                tries += 1;
                if tries > 64 * size + 1024 {
                    return Err(SacError::NotEnoughData {
                        available: self.sampleable_len(),
                        required: size,
                    });
                }
                continue;
            }
            self.copy_obs(j, scratch, &mut batch.obs[i * olen..(i + 1) * olen]);
            self.copy_obs(
                j + 1,
                scratch,
                &mut batch.next_obs[i * olen..(i + 1) * olen],
            );
            let s = self.slot(j);
            batch.actions.push(self.actions[s] as usize);
            batch.rewards.push(self.rewards[s]);
            batch.terminated.push(self.flags[s] & TERMINATED != 0);
            i += 1;
        }
        Ok(())
    }
}

/// The latest `history` frames of one episode as one contiguous observation.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameStack {
    spec: ObservationSpec,
    data: Vec<f32>,
}

impl FrameStack {
    /// An all-zero stack; call [`FrameStack::reset`] with the first frame.
    #[must_use]
    pub fn new(spec: ObservationSpec) -> Self {
        Self {
            spec,
            data: vec![0.0; spec.observation_len()],
        }
    }

    /// Fills every slot with the episode's first frame.
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] for a wrong-sized frame.
    pub fn reset(&mut self, frame: &[f32]) -> Result<()> {
        check_len("frame", self.spec.frame_len(), frame.len())?;
        for chunk in self.data.chunks_exact_mut(self.spec.frame_len()) {
            chunk.copy_from_slice(frame);
        }
        Ok(())
    }

    /// Drops the oldest frame and appends `frame`.
    ///
    /// # Errors
    /// [`SacError::LengthMismatch`] for a wrong-sized frame.
    pub fn push(&mut self, frame: &[f32]) -> Result<()> {
        let fl = self.spec.frame_len();
        check_len("frame", fl, frame.len())?;
        self.data.copy_within(fl.., 0);
        let n = self.data.len();
        self.data[n - fl..].copy_from_slice(frame);
        Ok(())
    }

    /// `[history, c, h, w]`, oldest first.
    #[must_use]
    pub fn as_slice(&self) -> &[f32] {
        &self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn spec() -> ObservationSpec {
        ObservationSpec {
            channels: 1,
            height: 1,
            width: 1,
            history: 3,
        }
    }

    /// Frames carry `100 * episode + step` so observations are readable.
    fn fill(buf: &mut ReplayBuffer, episodes: &[usize]) {
        for (e, &len) in episodes.iter().enumerate() {
            let f = |t: usize| [(100 * e + t) as f32];
            buf.start_episode(&f(0)).unwrap();
            for t in 0..len {
                let term = t + 1 == len && e % 2 == 0;
                let trunc = t + 1 == len && e % 2 == 1;
                buf.push(t % 3, t as f32, term, trunc, &f(t + 1)).unwrap();
            }
        }
    }

    #[test]
    fn sequences_respect_episode_boundaries() {
        let mut buf = ReplayBuffer::new(spec(), 100).unwrap();
        fill(&mut buf, &[4, 3]);
        assert_eq!(buf.sampleable_len(), 7);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut b = Batch::default();
        buf.sample_into(200, &mut rng, &mut b).unwrap();
        for i in 0..200 {
            let o = &b.obs[i * 3..i * 3 + 3];
            let n = &b.next_obs[i * 3..i * 3 + 3];
            let ep = (o[2] / 100.0).floor();
            let t = o[2] - 100.0 * ep;
            // Oldest-first, same episode, repeating the first frame.
            let want = |k: f32| 100.0 * ep + (t - k).max(0.0);
            assert_eq!(o, [want(2.0), want(1.0), want(0.0)]);
            assert_eq!(n[2], o[2] + 1.0);
            assert_eq!(n[1], o[2]);
            assert_eq!(b.rewards[i], t);
            assert_eq!(b.actions[i], t as usize % 3);
            let last = if ep == 0.0 { 3.0 } else { 2.0 };
            assert_eq!(b.terminated[i], ep == 0.0 && t == last);
        }
    }

    #[test]
    fn overwritten_history_is_never_sampled() {
        let mut buf = ReplayBuffer::new(spec(), 6).unwrap();
        fill(&mut buf, &[5, 5]);
        // Slots hold episode 1 frames 0..=5: transitions 0..5 all have their history.
        assert_eq!(buf.sampleable_len(), 5);
        let mut buf = ReplayBuffer::new(spec(), 6).unwrap();
        fill(&mut buf, &[8]);
        // Frames 3..=8 are kept; transitions from frames 5, 6, 7 have a full history.
        assert_eq!(buf.sampleable_len(), 3);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut b = Batch::default();
        buf.sample_into(50, &mut rng, &mut b).unwrap();
        assert!(b.obs.iter().all(|&f| f >= 3.0));
    }

    #[test]
    fn misuse_is_an_error() {
        let mut buf = ReplayBuffer::new(spec(), 10).unwrap();
        assert!(matches!(
            buf.push(0, 0.0, false, false, &[0.0]),
            Err(SacError::Replay(_))
        ));
        assert!(buf.start_episode(&[0.0, 1.0]).is_err());
        buf.start_episode(&[0.0]).unwrap();
        assert!(buf.push(0, f32::NAN, false, false, &[0.0]).is_err());
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        assert!(matches!(
            buf.sample_into(1, &mut rng, &mut Batch::default()),
            Err(SacError::NotEnoughData { .. })
        ));
        assert!(ReplayBuffer::new(spec(), 3).is_err());
    }

    #[test]
    fn frame_stack_shifts_oldest_first() {
        let mut s = FrameStack::new(spec());
        s.reset(&[1.0]).unwrap();
        assert_eq!(s.as_slice(), [1.0, 1.0, 1.0]);
        s.push(&[2.0]).unwrap();
        s.push(&[3.0]).unwrap();
        s.push(&[4.0]).unwrap();
        assert_eq!(s.as_slice(), [2.0, 3.0, 4.0]);
    }
}
