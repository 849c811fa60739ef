//! Small environments for the public-API tests.
#![allow(dead_code, reason = "each test binary uses a subset")]
#![allow(unreachable_pub, reason = "shared test module")]

use gasnav_sac::{Environment, ObservationSpec, StepOutcome};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct EnvError(pub String);

/// A corridor of `n` cells: start at 0, actions 0 = left, 1 = right; the last
/// cell pays +1 and terminates; each step costs 0.01; truncated after `limit`
/// steps. Observation: one-hot position (1x1xn). A uniform random policy
/// rarely reaches the end, so the agent must explore and then exploit.
/// Best return: 1 - 0.01 * (n - 2).
pub struct Chain {
    pub n: usize,
    pub limit: u32,
    pos: usize,
    t: u32,
    frame: Vec<f32>,
    done: bool,
    pub history: usize,
}

impl Chain {
    pub fn new(n: usize, limit: u32, history: usize) -> Self {
        Self {
            n,
            limit,
            pos: 0,
            t: 0,
            frame: vec![0.0; n],
            done: true,
            history,
        }
    }
    fn draw(&mut self) {
        self.frame.fill(0.0);
        self.frame[self.pos] = 1.0;
    }
}

impl Environment for Chain {
    type Error = EnvError;
    fn spec(&self) -> ObservationSpec {
        ObservationSpec {
            channels: 1,
            height: 1,
            width: self.n,
            history: self.history,
        }
    }
    fn num_actions(&self) -> usize {
        2
    }
    fn reset(&mut self, _seed: u64) -> Result<(), EnvError> {
        self.pos = 0;
        self.t = 0;
        self.done = false;
        self.draw();
        Ok(())
    }
    fn step(&mut self, action: usize) -> Result<StepOutcome, EnvError> {
        if self.done {
            return Err(EnvError("step after done".into()));
        }
        match action {
            0 => self.pos = self.pos.saturating_sub(1),
            1 => self.pos += 1,
            a => return Err(EnvError(format!("bad action {a}"))),
        }
        self.t += 1;
        let terminated = self.pos + 1 == self.n;
        let truncated = !terminated && self.t >= self.limit;
        self.done = terminated || truncated;
        self.draw();
        Ok(StepOutcome {
            reward: if terminated { 1.0 } else { -0.01 },
            terminated,
            truncated,
        })
    }
    fn frame(&self) -> &[f32] {
        &self.frame
    }
}

/// A 1 x 4 x 6 image with a bright 2x2 blob in one of three column bands;
/// action k pays 1 if the blob is in band k, else 0; one step per episode.
/// Background noise in [0, 0.3) is drawn from the episode seed.
pub struct Blob {
    frame: Vec<f32>,
    band: usize,
    done: bool,
    pub history: usize,
}

impl Blob {
    pub fn new(history: usize) -> Self {
        Self {
            frame: vec![0.0; 24],
            band: 0,
            done: true,
            history,
        }
    }
}

impl Environment for Blob {
    type Error = EnvError;
    fn spec(&self) -> ObservationSpec {
        ObservationSpec {
            channels: 1,
            height: 4,
            width: 6,
            history: self.history,
        }
    }
    fn num_actions(&self) -> usize {
        3
    }
    fn reset(&mut self, seed: u64) -> Result<(), EnvError> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        self.band = rng.random_range(0..3);
        let row = rng.random_range(0..3);
        for v in &mut self.frame {
            *v = rng.random_range(0.0..0.3);
        }
        for r in row..row + 2 {
            for c in 2 * self.band..2 * self.band + 2 {
                self.frame[r * 6 + c] = 1.0;
            }
        }
        self.done = false;
        Ok(())
    }
    fn step(&mut self, action: usize) -> Result<StepOutcome, EnvError> {
        if self.done || action >= 3 {
            return Err(EnvError("bad step".into()));
        }
        self.done = true;
        Ok(StepOutcome {
            reward: if action == self.band { 1.0 } else { 0.0 },
            terminated: true,
            truncated: false,
        })
    }
    fn frame(&self) -> &[f32] {
        &self.frame
    }
}
