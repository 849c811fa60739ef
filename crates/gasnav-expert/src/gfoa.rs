//! GFOA (Eq. 1–2) with reverse and Cauchy learning: the expert.

use nalgebra::{Point2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::Result;
use crate::expert::Expert;
use crate::geometry::{bound_length, rotate, standard_cauchy, uniform_angle, unit};
use crate::gfoa_config::{CauchyStep, GfoaConfig};
use crate::observation::GasObservation;

/// Why the last goal was proposed (for logs, tests and ablations).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum GfoaMove {
    /// Eq. 1–2 step toward (or, with [`CauchyStep::Signed`], possibly away from) the best neighbour.
    Eq1 {
        /// Index of the ring sample chosen by Eq. 2.
        neighbour: usize,
    },
    /// Reverse-learning escape jump.
    Reverse,
    /// Cauchy random-learning escape jump.
    CauchyJump,
}

/// GFOA, the guided fruit-fly optimisation expert of the paper (Sec. IV-A, Eq. 1–2), with
/// reverse (opposition-based) learning and Cauchy random learning against local optima.
///
/// # Eq. 1–2
/// With p = p(t) the robot position, C = C(t) its reading and (p_ei, C_ei) the ring samples:
///
/// ```text
/// i     = argmax_i (C_ei - C)                       (Eq. 2; exact ties broken uniformly at random)
/// omega = C(t) / (C(t) + C(t-1))                    (0.5 when C(t) + C(t-1) = 0 or at t = 0)
/// g     = p + e^omega * cauchy(0, 1) * (p_ei - p)   (Eq. 1)
/// ```
///
/// Because concentrations are >= 0, omega lies in [0, 1] and e^omega in [1, e]: a rising reading
/// lengthens the step, a falling one shortens it. omega = 0.5 for C(t) + C(t-1) = 0 is the value
/// omega takes for any two equal readings, i.e. the continuous extension along "no change"; at the
/// first proposal C(t-1) := C(t) for the same reason.
///
/// The literal `cauchy(0, 1)` is symmetric, so half of all Eq. 1 goals point *away* from the best
/// neighbour and the goal has no drift toward the source (the crate's tests measure this). The
/// default [`CauchyStep::HalfCauchy`] uses `|cauchy(0, 1)|`, which keeps the heavy-tailed length
/// and the Eq. 2 direction; [`CauchyStep::Signed`] restores the literal form. The step length is
/// bounded to `[min_step_m, max_step_m]` (direction kept) and the goal clamped into the
/// observation's search area.
///
/// # Reverse learning and Cauchy random learning (designed here; the paper only names them)
/// Both act on the *trajectory*, not on single samples: with a full ring, the opposite of the
/// best ring sample is already another ring sample, so opposition at the sample level adds
/// nothing that Eq. 2 has not compared. What a ring cannot see is a stronger source beyond a
/// local optimum. GFOA remembers the best reading C_best at p_best (the fruit-fly swarm's
/// elite, as in FOA), and counts proposals without progress (C(t) > (1 + improvement_ratio)
/// C_best). After `stall_proposals` of them the search counts as trapped at p_best and the
/// proposal is an *escape jump* from p_best instead of Eq. 1:
///
/// - **Reverse (opposition-based) learning** (Tizhoosh 2005, "Opposition-based learning: a new
///   scheme for machine intelligence", CIMCA; quasi-opposition: Rahnamayan et al. 2007, IEEE
///   CEC). The opposite of a point x about a centre c is 2c - x. Here c = p_best and x = the
///   *anchor*, where the climb to p_best began (the first position after `reset`, or the first
///   position after the escape jump that led to the climb): the jump goes as far beyond the
///   optimum as the climb came to it, into the half-plane the climb never saw. The k-th reverse
///   jump from the same trap (k = 0, 1, ...) is (k + 1) times as long and turned by a uniform
///   angle in `[-s, s]`, `s = min(pi, (k + 1) * reverse_spread_rad)` (the quasi-opposite idea:
///   a random point near the exact opposite), so repeated jumps fan out and reach further.
/// - **Cauchy random learning** (Cauchy mutation: Yao, Liu & Lin 1999, "Evolutionary programming
///   made faster", IEEE TEVC 3(2)). A jump from p_best in a uniform direction whose length is
///   `cauchy_jump_scale_m * |cauchy(0, 1)|`: mostly short, occasionally long, exploring every
///   direction including those reverse learning cannot reach.
///
/// Every escape length is bounded to `[min_jump_m, max_jump_m]` and the goal clamped into the
/// search area. With both enabled the escapes from one trap alternate reverse, Cauchy, reverse,
/// ... (reverse first: it is directed and cheap to test). A jump whose reverse direction is
/// undefined (anchor on p_best) falls back to a Cauchy jump. When a higher reading is found the
/// trap is forgotten and a new climb begins. Elitism means an unsuccessful escape costs only the
/// walk back: Eq. 1 climbs to p_best again and the next escape tries another direction.
///
/// # Degenerate readings
/// - All ring readings equal (including all zero): Eq. 2 ties everywhere, the neighbour is drawn
///   uniformly, omega = 0.5, so the goal is a bounded Cauchy random walk step, finite, never NaN.
/// - NaN / infinite / negative readings: a typed [`ExpertError`](crate::ExpertError), memory
///   untouched.
#[derive(Debug, Clone)]
pub struct Gfoa {
    config: GfoaConfig,
    rng: ChaCha8Rng,
    memory: Option<Memory>,
    last_move: Option<GfoaMove>,
    last_omega: Option<f64>,
}

#[derive(Debug, Clone, Copy)]
struct Memory {
    /// C(t-1).
    previous_c: f64,
    best_c: f64,
    best_position: Point2<f64>,
    /// Where the climb to the current best began.
    anchor: Point2<f64>,
    /// The next proposal is the first after an escape jump.
    awaiting_arrival: bool,
    /// Where the robot was at the first proposal after the last escape jump; becomes the anchor
    /// when that climb finds a new best.
    arrival: Option<Point2<f64>>,
    stalled_proposals: u32,
    escapes_from_trap: u32,
}

impl Gfoa {
    /// A GFOA expert with `config`, seeded with `seed`.
    ///
    /// # Errors
    /// [`ExpertError::InvalidConfig`](crate::ExpertError::InvalidConfig) from [`GfoaConfig::validate`].
    pub fn new(config: GfoaConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            memory: None,
            last_move: None,
            last_omega: None,
        })
    }

    /// The configuration.
    #[must_use]
    pub const fn config(&self) -> &GfoaConfig {
        &self.config
    }

    /// Why the last successful proposal was made; `None` before the first.
    #[must_use]
    pub const fn last_move(&self) -> Option<GfoaMove> {
        self.last_move
    }

    /// omega of the last Eq. 1 step; `None` before the first.
    #[must_use]
    pub const fn last_omega(&self) -> Option<f64> {
        self.last_omega
    }

    /// Best reading so far and where it was taken; `None` before the first proposal.
    #[must_use]
    pub fn best(&self) -> Option<(f64, Point2<f64>)> {
        self.memory.map(|m| (m.best_c, m.best_position))
    }

    /// Eq. 2 with uniform tie-breaking (reservoir sampling over exact ties).
    fn argmax_neighbour(&mut self, obs: &GasObservation<'_>) -> usize {
        let mut best = 0;
        let mut best_gain = f64::NEG_INFINITY;
        let mut ties = 0u32;
        for (i, s) in obs.ring.iter().enumerate() {
            let gain = s.concentration - obs.concentration;
            if gain > best_gain {
                best = i;
                best_gain = gain;
                ties = 1;
            } else if gain == best_gain {
                ties += 1;
                if self.rng.random_range(0..ties) == 0 {
                    best = i;
                }
            }
        }
        best
    }

    fn eq1_goal(&mut self, obs: &GasObservation<'_>, omega: f64) -> (Point2<f64>, usize) {
        let i = self.argmax_neighbour(obs);
        let toward = obs
            .ring
            .get(i)
            .map_or_else(Vector2::zeros, |s| s.position - obs.position);
        let c = standard_cauchy(&mut self.rng);
        let factor = match self.config.cauchy_step {
            CauchyStep::HalfCauchy => c.abs(),
            CauchyStep::Signed => c,
        };
        let mut step = toward * (omega.exp() * factor);
        if step.norm() < self.config.min_step_m {
            // A vanishing step keeps the Eq. 2 direction (and the Cauchy sign).
            let dir = if factor < 0.0 { -toward } else { toward };
            step = dir.normalize() * self.config.min_step_m;
        }
        (
            obs.position + bound_length(step, self.config.min_step_m, self.config.max_step_m),
            i,
        )
    }

    fn escape_goal(&mut self, memory: &Memory) -> (Point2<f64>, GfoaMove) {
        let cfg = self.config;
        let reverse_turn = cfg.reverse_learning
            && (!cfg.cauchy_learning || memory.escapes_from_trap.is_multiple_of(2));
        let climb = memory.best_position - memory.anchor;
        if reverse_turn && climb.norm() > 0.0 {
            // The k-th reverse jump from one trap is turned by up to (k + 1) * spread (capped at pi)
            // and (k + 1) times as long, so repeated jumps fan out and reach further.
            let k_reverse = if cfg.cauchy_learning {
                memory.escapes_from_trap / 2
            } else {
                memory.escapes_from_trap
            };
            let k1 = f64::from(k_reverse + 1);
            let spread = (cfg.reverse_spread_rad * k1).min(std::f64::consts::PI);
            let turn = if spread > 0.0 {
                self.rng.random_range(-spread..=spread)
            } else {
                0.0
            };
            let step = bound_length(rotate(climb * k1, turn), cfg.min_jump_m, cfg.max_jump_m);
            return (memory.best_position + step, GfoaMove::Reverse);
        }
        let length = cfg.cauchy_jump_scale_m * standard_cauchy(&mut self.rng).abs();
        let direction = unit(uniform_angle(&mut self.rng));
        let step = bound_length(
            direction * length.max(f64::MIN_POSITIVE),
            cfg.min_jump_m,
            cfg.max_jump_m,
        );
        (memory.best_position + step, GfoaMove::CauchyJump)
    }
}

impl Expert for Gfoa {
    fn name(&self) -> &'static str {
        match (self.config.reverse_learning, self.config.cauchy_learning) {
            (true, true) => "gfoa",
            (true, false) => "gfoa+reverse",
            (false, true) => "gfoa+cauchy",
            (false, false) => "gfoa-plain",
        }
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.memory = None;
        self.last_move = None;
        self.last_omega = None;
    }

    fn propose(&mut self, obs: &GasObservation<'_>) -> Result<Point2<f64>> {
        obs.validate_with_ring(1)?;
        let c = obs.concentration;
        let mut m = self.memory.unwrap_or(Memory {
            previous_c: c,
            best_c: c,
            best_position: obs.position,
            anchor: obs.position,
            awaiting_arrival: false,
            arrival: None,
            stalled_proposals: 0,
            escapes_from_trap: 0,
        });
        let sum = c + m.previous_c;
        let omega = if sum > 0.0 { c / sum } else { 0.5 };
        m.previous_c = c;
        if m.awaiting_arrival {
            m.arrival = Some(obs.position);
            m.awaiting_arrival = false;
        }
        if c > m.best_c * (1.0 + self.config.improvement_ratio) {
            if let Some(arrival) = m.arrival.take() {
                m.anchor = arrival;
            }
            m.best_c = c;
            m.best_position = obs.position;
            m.stalled_proposals = 0;
            m.escapes_from_trap = 0;
        } else if self.memory.is_some() {
            m.stalled_proposals += 1;
        }
        let learning = self.config.reverse_learning || self.config.cauchy_learning;
        let (goal, mv) = if learning && m.stalled_proposals >= self.config.stall_proposals {
            let (goal, mv) = self.escape_goal(&m);
            m.stalled_proposals = 0;
            m.escapes_from_trap += 1;
            m.awaiting_arrival = true;
            tracing::debug!(?mv, best_c = m.best_c, "gfoa escape jump");
            (goal, mv)
        } else {
            let (goal, neighbour) = self.eq1_goal(obs, omega);
            self.last_omega = Some(omega);
            (goal, GfoaMove::Eq1 { neighbour })
        };
        self.memory = Some(m);
        self.last_move = Some(mv);
        Ok(obs.clamp_goal(goal))
    }

    fn max_steps_per_goal(&self) -> Option<u32> {
        Some(self.config.max_steps_per_goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::RingSample;
    use approx::assert_relative_eq;

    fn ring_around(p: Point2<f64>, values: &[f64]) -> Vec<RingSample> {
        let n = values.len();
        values
            .iter()
            .enumerate()
            .map(|(k, &c)| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                RingSample::new(p + unit(a) * 0.1, c)
            })
            .collect()
    }

    #[test]
    fn omega_follows_definition_and_handles_zero_sum() {
        let mut g = Gfoa::new(GfoaConfig::plain(), 1).unwrap();
        let p = Point2::origin();
        let r = ring_around(p, &[0.0; 8]);
        g.propose(&GasObservation::new(p, 0.0, 0.0, &r)).unwrap();
        assert_eq!(g.last_omega(), Some(0.5));
        g.propose(&GasObservation::new(p, 0.0, 0.0, &r)).unwrap();
        assert_eq!(g.last_omega(), Some(0.5));
        g.propose(&GasObservation::new(p, 0.0, 3.0, &r)).unwrap();
        assert_relative_eq!(g.last_omega().unwrap(), 1.0);
        g.propose(&GasObservation::new(p, 0.0, 1.0, &r)).unwrap();
        assert_relative_eq!(g.last_omega().unwrap(), 0.25);
    }

    #[test]
    fn half_cauchy_goal_lies_along_best_neighbour() {
        let mut g = Gfoa::new(GfoaConfig::plain(), 3).unwrap();
        let p = Point2::new(1.0, -2.0);
        let r = ring_around(p, &[0.1, 0.2, 0.9, 0.3]);
        for _ in 0..50 {
            let goal = g.propose(&GasObservation::new(p, 0.0, 0.5, &r)).unwrap();
            assert_eq!(g.last_move(), Some(GfoaMove::Eq1 { neighbour: 2 }));
            let d = goal - p;
            // Neighbour 2 lies at angle pi: the goal must be on the -x side, on the axis.
            assert!(d.x < 0.0 && d.y.abs() < 1e-9 * d.x.abs().max(1.0), "{d:?}");
            assert!(d.norm() <= 1.0 + 1e-12);
        }
    }

    #[test]
    fn stall_triggers_reverse_then_cauchy() {
        let cfg = GfoaConfig {
            stall_proposals: 2,
            ..GfoaConfig::default()
        };
        let mut g = Gfoa::new(cfg, 5).unwrap();
        let r0 = ring_around(Point2::new(0.0, 0.0), &[0.1; 4]);
        g.propose(&GasObservation::new(Point2::new(0.0, 0.0), 0.0, 0.1, &r0))
            .unwrap();
        let peak = Point2::new(1.0, 0.0);
        let r = ring_around(peak, &[0.5; 4]);
        g.propose(&GasObservation::new(peak, 0.0, 1.0, &r)).unwrap();
        g.propose(&GasObservation::new(peak, 0.0, 1.0, &r)).unwrap();
        let goal = g.propose(&GasObservation::new(peak, 0.0, 1.0, &r)).unwrap();
        assert_eq!(g.last_move(), Some(GfoaMove::Reverse));
        // Opposite of the anchor (origin) about the peak: +x, turned at most pi/4, length 1 m.
        let d = goal - peak;
        assert_relative_eq!(d.norm(), 1.0, epsilon = 1e-12);
        assert!(d.y.atan2(d.x).abs() <= std::f64::consts::FRAC_PI_4 + 1e-12);
        g.propose(&GasObservation::new(peak, 0.0, 1.0, &r)).unwrap();
        assert!(matches!(g.last_move(), Some(GfoaMove::Eq1 { .. })));
        let goal = g.propose(&GasObservation::new(peak, 0.0, 1.0, &r)).unwrap();
        assert_eq!(g.last_move(), Some(GfoaMove::CauchyJump));
        let len = (goal - peak).norm();
        assert!((0.5 - 1e-12..=3.0 + 1e-12).contains(&len), "{len}");
    }

    #[test]
    fn failed_call_leaves_memory_untouched() {
        let mut g = Gfoa::new(GfoaConfig::default(), 9).unwrap();
        let p = Point2::origin();
        let r = ring_around(p, &[0.2, 0.4]);
        g.propose(&GasObservation::new(p, 0.0, 0.3, &r)).unwrap();
        let before = g.best();
        let bad = ring_around(p, &[f64::NAN, 0.4]);
        assert!(g.propose(&GasObservation::new(p, 0.0, 9.0, &bad)).is_err());
        assert_eq!(g.best(), before);
    }
}
