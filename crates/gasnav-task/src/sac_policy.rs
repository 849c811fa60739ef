//! A trained gasnav-sac actor, or an ensemble of them, as a [`Policy`].
//!
//! An actor reads the newest frame each decision; [`gasnav_sac::Policy`] caches the per-frame
//! CNN features of the last `history` frames (the first frame of an episode fills the whole
//! history, as the replay buffer does) and recomputes the short LSTM over them. An ensemble
//! ([`SacPolicy::ensemble`]) runs every member on the same frame and acts on their votes combined
//! by an [`EnsembleVote`]: the mean of their action probabilities (the default), or their
//! product (renormalised), where any member that rules an action out holds it back.

use crate::error::{Result, TaskError};
use crate::policy::{Policy, PolicyInput, first_then_index_order};
use gasnav_sac::{ActionSelection, Network, NetworkConfig, ObservationSpec, select_action};
use gasnav_sim::Action;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

/// How an ensemble's members' action probabilities combine into the one it acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EnsembleVote {
    /// The element-wise mean of the members' probabilities (a mixture of experts): an action
    /// most members like wins even when one member gives it almost nothing.
    #[default]
    Mean,
    /// The product of the members' probabilities, renormalised (a product of experts: the
    /// softmax of the mean log-probability). An action that one member gives almost nothing
    /// is held back whatever the others give it. Each probability is floored at
    /// [`f32::MIN_POSITIVE`] first, so an underflowed softmax is a very strong vote against,
    /// not an undefined one.
    Product,
}

impl EnsembleVote {
    /// Every rule, as [`FromStr`] accepts them by [`EnsembleVote::name`].
    pub const ALL: [Self; 2] = [Self::Mean, Self::Product];

    /// The rule's name on the command line and in files.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Mean => "mean",
            Self::Product => "product",
        }
    }

    /// Adds one member's `probs` to the running `sums` (in `f64`, in member order).
    fn add(self, sums: &mut [f64], probs: &[f32]) {
        for (s, &p) in sums.iter_mut().zip(probs) {
            *s += match self {
                Self::Mean => f64::from(p),
                // `f32::max` returns the floor for a NaN probability too.
                Self::Product => f64::from(p.max(f32::MIN_POSITIVE)).ln(),
            };
        }
    }

    /// Turns the `sums` of `members` members into the combined probabilities (`sums` is
    /// scratch afterwards).
    fn finish(self, sums: &mut [f64], members: usize, combined: &mut [f32]) {
        let n = members as f64;
        match self {
            Self::Mean => {
                for (c, &s) in combined.iter_mut().zip(sums.iter()) {
                    *c = (s / n) as f32;
                }
            }
            Self::Product => {
                // softmax(mean log p), shifted by the largest sum so that the largest term is
                // exp(0) = 1: nothing overflows and the total is at least 1.
                let top = sums.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                for s in sums.iter_mut() {
                    *s = ((*s - top) / n).exp();
                }
                let total: f64 = sums.iter().sum();
                for (c, &s) in combined.iter_mut().zip(sums.iter()) {
                    *c = (s / total) as f32;
                }
            }
        }
    }
}

impl fmt::Display for EnsembleVote {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for EnsembleVote {
    type Err = TaskError;

    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|v| v.name() == s)
            .ok_or_else(|| TaskError::InvalidConfig {
                field: "ensemble.vote",
                reason: format!(
                    "unknown vote `{s}` ({})",
                    Self::ALL.map(Self::name).join(", ")
                ),
            })
    }
}

/// A gasnav-sac actor network, or an ensemble of actors, driving the robot.
#[derive(Debug, Clone)]
pub struct SacPolicy {
    name: String,
    /// One actor, or the members of an ensemble, in the order given.
    members: Vec<gasnav_sac::Policy>,
    /// The members' combined action probabilities at the latest decision.
    combined: Vec<f32>,
    /// Scratch for the combination's `f64` sums (no allocation per decision).
    sums: Vec<f64>,
    /// How the members' probabilities combine.
    vote: EnsembleVote,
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
            combined: vec![0.0; outputs],
            sums: vec![0.0; outputs],
            members: actors.into_iter().map(gasnav_sac::Policy::new).collect(),
            vote: EnsembleVote::Mean,
            selection,
            rng: ChaCha8Rng::seed_from_u64(0),
        }
    }

    /// An ensemble: every member reads the same frame and the policy acts on the element-wise
    /// mean of their action probabilities (summed in `f64` in the order given, so the result
    /// does not depend on anything but the members and their order; [`SacPolicy::with_vote`]
    /// picks another rule). `selection` picks the argmax of the combination or draws from it;
    /// [`Policy::rank`] orders the rest by it. An ensemble of one actor acts exactly as
    /// [`SacPolicy::new`] does.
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

    /// The policy with its members' votes combined by `vote` (an ensemble of one acts on its
    /// actor's probabilities whatever the rule, up to rounding).
    #[must_use]
    pub const fn with_vote(mut self, vote: EnsembleVote) -> Self {
        self.vote = vote;
        self
    }

    /// How the members' votes combine.
    #[must_use]
    pub const fn vote(&self) -> EnsembleVote {
        self.vote
    }

    /// How many actors vote (1 for a single actor).
    #[must_use]
    pub fn members(&self) -> usize {
        self.members.len()
    }

    /// Feeds the frame to every member and stores their probabilities combined by the vote.
    fn update_combined(&mut self, frame: &[f32], first: bool) -> Result<()> {
        self.sums.fill(0.0);
        for member in &mut self.members {
            let probs = if first {
                member.reset(frame)?
            } else {
                member.observe(frame)?
            };
            self.vote.add(&mut self.sums, probs);
        }
        self.vote
            .finish(&mut self.sums, self.members.len(), &mut self.combined);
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
    /// probability (lower index first on ties); for an ensemble, the combined probability.
    fn rank(&mut self, input: &PolicyInput<'_>) -> Result<[Action; Action::COUNT]> {
        self.update_combined(input.frame, input.info.step == 0)?;
        let i = select_action(&self.combined, self.selection, &mut self.rng);
        let first = Action::from_index(i).ok_or_else(|| TaskError::Policy {
            policy: self.name.clone(),
            reason: format!("actor has {} outputs, chose {i}", self.combined.len()),
        })?;
        Ok(by_probability_after(first, &self.combined))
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
            pair.update_combined(f, first).unwrap();
            one.update_combined(f, first).unwrap();
            let want_a = if first { pa.reset(f) } else { pa.observe(f) }
                .unwrap()
                .to_vec();
            let want_b = if first { pb.reset(f) } else { pb.observe(f) }
                .unwrap()
                .to_vec();
            // An ensemble of one is its actor, bit for bit.
            assert_eq!(one.combined, want_a, "step {k}");
            for ((m, x), y) in pair.combined.iter().zip(&want_a).zip(&want_b) {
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

    /// `members`' probabilities combined by `vote`.
    fn combine(vote: EnsembleVote, members: &[[f32; 4]]) -> Vec<f32> {
        let mut sums = vec![0.0; 4];
        for probs in members {
            vote.add(&mut sums, probs);
        }
        let mut combined = vec![0.0; 4];
        vote.finish(&mut sums, members.len(), &mut combined);
        combined
    }

    fn argmax(probs: &[f32]) -> usize {
        select_action(
            probs,
            ActionSelection::Greedy,
            &mut ChaCha8Rng::seed_from_u64(0),
        )
    }

    #[test]
    fn a_product_vote_holds_back_what_one_member_rules_out() {
        // Two members like action 0; the third all but rules it out.
        let members = [
            [0.60, 0.30, 0.05, 0.05],
            [0.60, 0.30, 0.05, 0.05],
            [0.001, 0.30, 0.349, 0.35],
        ];
        let mean = combine(EnsembleVote::Mean, &members);
        let product = combine(EnsembleVote::Product, &members);
        assert_eq!(argmax(&mean), 0, "{mean:?}");
        assert_eq!(argmax(&product), 1, "{product:?}");
        // The product is the renormalised geometric mean, computed here independently.
        let geometric: Vec<f64> = (0..4)
            .map(|a| {
                members
                    .iter()
                    .map(|m| f64::from(m[a]))
                    .product::<f64>()
                    .cbrt()
            })
            .collect();
        let total: f64 = geometric.iter().sum();
        for (p, g) in product.iter().zip(&geometric) {
            approx::assert_relative_eq!(f64::from(*p), g / total, max_relative = 1e-6);
        }
        approx::assert_relative_eq!(product.iter().sum::<f32>(), 1.0, max_relative = 1e-6);
    }

    #[test]
    fn a_product_vote_survives_zero_and_nan_probabilities() {
        // A softmax that underflowed to 0 (or went NaN) is the strongest vote against.
        let members = [[0.0, 0.5, 0.5, 0.0], [0.9, f32::NAN, 0.1, 0.0]];
        let product = combine(EnsembleVote::Product, &members);
        assert!(product.iter().all(|p| p.is_finite()), "{product:?}");
        assert_eq!(argmax(&product), 2, "{product:?}");
        // Every member ruling every action out leaves them all equal, not undefined.
        let none = combine(EnsembleVote::Product, &[[0.0; 4], [0.0; 4]]);
        assert_eq!(none, vec![0.25; 4]);
    }

    #[test]
    fn an_ensemble_of_one_acts_on_its_actor_under_either_vote() {
        let a = actor(5, 4, 1);
        let mut pa = gasnav_sac::Policy::new(a.clone());
        let mut one = SacPolicy::ensemble("one", vec![a], ActionSelection::Greedy)
            .unwrap()
            .with_vote(EnsembleVote::Product);
        assert_eq!(one.vote(), EnsembleVote::Product);
        for (k, f) in frames(5).iter().enumerate() {
            let first = k == 0;
            one.update_combined(f, first).unwrap();
            let want = if first { pa.reset(f) } else { pa.observe(f) }.unwrap();
            for (c, w) in one.combined.iter().zip(want) {
                approx::assert_relative_eq!(*c, *w, max_relative = 1e-5);
            }
        }
    }

    #[test]
    fn votes_parse_by_name_and_refuse_others() {
        for vote in EnsembleVote::ALL {
            assert_eq!(vote.to_string().parse::<EnsembleVote>().unwrap(), vote);
        }
        let err = "median".parse::<EnsembleVote>().unwrap_err();
        assert!(
            matches!(
                err,
                TaskError::InvalidConfig {
                    field: "ensemble.vote",
                    ..
                }
            ),
            "{err}"
        );
        assert_eq!(EnsembleVote::default(), EnsembleVote::Mean);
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
