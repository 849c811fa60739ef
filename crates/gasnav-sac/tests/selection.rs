//! `select_action`: the one place where probabilities become an action.

use gasnav_sac::{ActionSelection, select_action};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn greedy_picks_the_first_maximum() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    assert_eq!(
        select_action(&[0.1, 0.4, 0.4, 0.1], ActionSelection::Greedy, &mut rng),
        1
    );
}

#[test]
fn greedy_never_picks_nan() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let probs = [f32::NAN, 0.2, 0.5, 0.3];
    assert_eq!(select_action(&probs, ActionSelection::Greedy, &mut rng), 2);
    assert_eq!(
        select_action(&[f32::NAN; 4], ActionSelection::Greedy, &mut rng),
        0
    );
}

#[test]
fn sampling_follows_the_distribution() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let probs = [0.7, 0.1, 0.2, 0.0];
    let mut counts = [0usize; 4];
    for _ in 0..10_000 {
        counts[select_action(&probs, ActionSelection::Sample, &mut rng)] += 1;
    }
    assert_eq!(counts[3], 0);
    for (count, p) in counts.iter().zip(probs) {
        let share = *count as f64 / 10_000.0;
        assert!((share - f64::from(p)).abs() < 0.02, "{counts:?}");
    }
}

#[test]
fn sampling_is_the_same_for_the_same_seed() {
    let probs = [0.25, 0.25, 0.3, 0.2];
    let draws = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..64)
            .map(|_| select_action(&probs, ActionSelection::Sample, &mut rng))
            .collect::<Vec<_>>()
    };
    assert_eq!(draws(7), draws(7));
    assert_ne!(draws(7), draws(8));
}

proptest! {
    #[test]
    fn any_probabilities_give_an_index_in_range(
        probs in prop::collection::vec(prop::num::f32::ANY, 1..8),
        seed in any::<u64>(),
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for mode in [ActionSelection::Greedy, ActionSelection::Sample] {
            prop_assert!(select_action(&probs, mode, &mut rng) < probs.len());
        }
    }
}
