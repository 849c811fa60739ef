//! A trained gasnav-sac actor, or an ensemble of them, as a [`Policy`].
//!
//! An actor reads the newest frame each decision; [`gasnav_sac::Policy`] caches the per-frame
//! CNN features of the last `history` frames (the first frame of an episode fills the whole
//! history, as the replay buffer does) and recomputes the short LSTM over them. An ensemble
//! ([`SacPolicy::ensemble`]) runs every member on the same frame and acts on the mean of their
//! action probabilities.

use crate::error::{Result, TaskError};
use crate::policy::{Policy, PolicyInput, first_then_index_order};
use gasnav_sac::{ActionSelection, Network, NetworkConfig, ObservationSpec, select_action};
use gasnav_sim::Action;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::Path;

/// A gasnav-sac actor network, or an ensemble of actors, driving the robot.
#[derive(Debug, Clone)]
pub struct SacPolicy {
    name: String,
    /// One actor, or the members of an ensemble, in the order given.
    members: Vec<gasnav_sac::Policy>,
    /// The members' mean action probabilities at the latest decision.
    mean: Vec<f32>,
    /// Scratch for the mean's `f64` sums (no allocation per decision).
    sums: Vec<f64>,
    selection: ActionSelection,
    rng: ChaCha8Rng,
}

impl SacPolicy {
    /// Wraps an actor network; `selection` picks the argmax (evaluation) or samples.
    #[must_use]
    pub fn new(name: &str, actor: Network, selection: ActionSelection) -> Self {
        let outputs = actor.outputs();
        Self::from_members(name, vec![actor], outputs, selection)
    }

    /// The policy of `actors`, already checked to choose among `outputs` actions each.
    fn from_members(
        name: &str,
        actors: Vec<Network>,
        outputs: usize,
        selection: ActionSelection,
    ) -> Self {
        Self {
            name: name.to_owned(),
            mean: vec![0.0; outputs],
            sums: vec![0.0; outputs],
            members: actors.into_iter().map(gasnav_sac::Policy::new).collect(),
            selection,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// An ensemble: every member reads the same frame and the policy acts on the element-wise
    /// mean of their action probabilities (summed in `f64` in the order given, so the result
    /// does not depend on anything but the members and their order). `selection` picks the
    /// argmax of the mean or draws from it; [`Policy::rank`] orders the rest by it. An ensemble
    /// of one actor acts exactly as [`SacPolicy::new`] does.
    ///
    /// # Errors
    /// [`TaskError::InvalidConfig`] (`ensemble.members`) for no actors, or for actors that read
    /// different frame shapes or choose among different numbers of actions.
    pub fn ensemble(name: &str, actors: Vec<Network>, selection: ActionSelection) -> Result<Self> {
        let invalid = |reason: String| TaskError::InvalidConfig {
            field: "ensemble.members",
            reason,
        };
        let first = actors
            .first()
            .ok_or_else(|| invalid("an ensemble needs at least one actor".into()))?;
        let (spec, outputs) = (first.spec(), first.outputs());
        for (i, actor) in actors.iter().enumerate().skip(1) {
            if actor.spec() != spec || actor.outputs() != outputs {
                return Err(invalid(format!(
                    "member {i} reads {:?} and has {} actions; member 0 reads {spec:?} and has \
                     {outputs}",
                    actor.spec(),
                    actor.outputs()
                )));
            }
        }
        Ok(Self::from_members(name, actors, outputs, selection))
    }

    /// Loads the actor of a gasnav-sac checkpoint (`config` = the architecture it was trained
    /// with, `spec` = the task's frame shape).
    ///
    /// # Errors
    /// [`TaskError::Sac`] naming the missing or mismatched tensor.
    pub fn load(
        name: &str,
        path: &Path,
        config: &NetworkConfig,
        spec: ObservationSpec,
        selection: ActionSelection,
    ) -> Result<Self> {
        let actor = gasnav_sac::load_actor(path, config, spec, Action::COUNT)?;
        Ok(Self::new(name, actor, selection))
    }

    /// How many actors vote (1 for a single actor).
    #[must_use]
    pub fn members(&self) -> usize {
        self.members.len()
    }

    /// Feeds the frame to every member and stores the mean of their probabilities.
    fn update_mean(&mut self, frame: &[f32], first: bool) -> Result<()> {
        self.sums.fill(0.0);
        for member in &mut self.members {
            let probs = if first {
                member.reset(frame)?
            } else {
                member.observe(frame)?
            };
            for (s, &p) in self.sums.iter_mut().zip(probs) {
                *s += f64::from(p);
            }
        }
        let n = self.members.len() as f64;
        for (m, &s) in self.mean.iter_mut().zip(&self.sums) {
            *m = (s / n) as f32;
        }
        Ok(())
    }
}

/// `first`, then the other actions by falling `probs` (lower index first on ties; the sort is
/// stable and total, so NaN cannot panic it, and it sorts in place: no allocation per decision).
fn by_probability_after(first: Action, probs: &[f32]) -> [Action; Action::COUNT] {
    let p = |a: Action| probs.get(a.index()).copied().unwrap_or(f32::NEG_INFINITY);
    let mut ranked = first_then_index_order(first);
    if let Some(rest) = ranked.get_mut(1..) {
        rest.sort_by(|&a, &b| p(b).total_cmp(&p(a)));
    }
    ranked
}

impl Policy for SacPolicy {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    fn act(&mut self, input: &PolicyInput<'_>) -> Result<Action> {
        Ok(self.rank(input)?[0])
    }

    /// The chosen action (argmax or draw, as [`Policy::act`]), then the others by falling
    /// probability (lower index first on ties); for an ensemble, the mean probability.
    fn rank(&mut self, input: &PolicyInput<'_>) -> Result<[Action; Action::COUNT]> {
        self.update_mean(input.frame, input.info.step == 0)?;
        let i = select_action(&self.mean, self.selection, &mut self.rng);
        let first = Action::from_index(i).ok_or_else(|| TaskError::Policy {
            policy: self.name.clone(),
            reason: format!("actor has {} outputs, chose {i}", self.mean.len()),
        })?;
        Ok(by_probability_after(first, &self.mean))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn ranking_follows_the_probabilities_after_the_choice() {
        use Action::{Forward, Stop, TurnLeft, TurnRight};
        let probs = [0.1, 0.4, 0.4, 0.1];
        assert_eq!(
            by_probability_after(TurnLeft, &probs),
            [TurnLeft, TurnRight, Forward, Stop]
        );
        // A sampled action that is not the likeliest comes first all the same.
        assert_eq!(
            by_probability_after(Stop, &probs),
            [Stop, TurnLeft, TurnRight, Forward]
        );
        assert_eq!(
            by_probability_after(Forward, &[0.0, f32::NAN, 0.2, 0.3]),
            [Forward, TurnLeft, Stop, TurnRight]
        );
    }

    /// A small actor reading `width`-wide one-channel frames with a history of 3.
    fn actor(width: usize, outputs: usize, seed: u64) -> Network {
        let spec = ObservationSpec {
            channels: 1,
            height: 1,
            width,
            history: 3,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        Network::new(
            &NetworkConfig::flat(6, vec![8]),
            spec,
            outputs,
            "actor",
            &mut rng,
        )
        .unwrap()
    }

    fn frames(width: usize) -> Vec<Vec<f32>> {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        (0..6)
            .map(|_| (0..width).map(|_| rng.random::<f32>()).collect())
            .collect()
    }

    #[test]
    fn ensemble_acts_on_the_mean_of_its_members() {
        let (a, b) = (actor(5, 4, 1), actor(5, 4, 2));
        let mut pair =
            SacPolicy::ensemble("pair", vec![a.clone(), b.clone()], ActionSelection::Greedy)
                .unwrap();
        assert_eq!(pair.members(), 2);
        let mut one = SacPolicy::ensemble("one", vec![a.clone()], ActionSelection::Greedy).unwrap();
        let (mut pa, mut pb) = (gasnav_sac::Policy::new(a), gasnav_sac::Policy::new(b));
        let mut differs = false;
        for (k, f) in frames(5).iter().enumerate() {
            let first = k == 0;
            pair.update_mean(f, first).unwrap();
            one.update_mean(f, first).unwrap();
            let want_a = if first { pa.reset(f) } else { pa.observe(f) }
                .unwrap()
                .to_vec();
            let want_b = if first { pb.reset(f) } else { pb.observe(f) }
                .unwrap()
                .to_vec();
            // An ensemble of one is its actor, bit for bit.
            assert_eq!(one.mean, want_a, "step {k}");
            for ((m, x), y) in pair.mean.iter().zip(&want_a).zip(&want_b) {
                let want = ((f64::from(*x) + f64::from(*y)) / 2.0) as f32;
                assert_eq!(m.to_bits(), want.to_bits(), "step {k}");
            }
            differs |= want_a != want_b;
        }
        assert!(
            differs,
            "the two members never disagreed: the test proves nothing"
        );
    }

    #[test]
    fn ensemble_refuses_no_members_and_mismatched_ones() {
        let err = SacPolicy::ensemble("none", Vec::new(), ActionSelection::Greedy).unwrap_err();
        assert!(
            matches!(
                err,
                TaskError::InvalidConfig {
                    field: "ensemble.members",
                    ..
                }
            ),
            "{err}"
        );
        for other in [actor(6, 4, 2), actor(5, 3, 2)] {
            let err = SacPolicy::ensemble(
                "mixed",
                vec![actor(5, 4, 1), other],
                ActionSelection::Greedy,
            )
            .unwrap_err();
            assert!(err.to_string().contains("member 1"), "{err}");
        }
    }
}
