//! Which episodes every arm runs: episode i resets MuJoCo with seed `first_seed + i` and
//! reaches for a target drawn from a generator seeded with that seed, so all arms face the same
//! targets and the same block jitter.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::demos::task::Target;
use crate::settings::EvaluationSettings;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeSpec {
    pub seed: u64,
    pub target: Target,
}

/// The study's episodes, in seed order.
pub fn episode_specs(settings: &EvaluationSettings) -> Vec<EpisodeSpec> {
    (0..settings.seeds as u64)
        .map(|i| {
            let seed = settings.first_seed + i;
            let left = ChaCha8Rng::seed_from_u64(seed).random_bool(0.5);
            EpisodeSpec {
                seed,
                target: if left { Target::Left } else { Target::Right },
            }
        })
        .collect()
}

/// The seeds of the episodes that reach for `target`.
pub fn seeds_for(specs: &[EpisodeSpec], target: Target) -> Vec<u64> {
    specs
        .iter()
        .filter(|spec| spec.target == target)
        .map(|spec| spec.seed)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifty_seeds_reach_for_both_blocks_repeatably() {
        let settings = EvaluationSettings::default();
        let specs = episode_specs(&settings);
        assert_eq!(specs, episode_specs(&settings));
        assert_eq!(specs.len(), 50);
        let left = seeds_for(&specs, Target::Left).len();
        assert!((15..=35).contains(&left), "{left} of 50 reach left");
        assert_eq!(specs[3].seed, 3);
    }
}
