//! Which episodes every arm runs: episode i resets MuJoCo with seed `first_seed + i` and
//! reaches for the target the task draws from that seed (block reach:
//! `Blocks::episode_target`), so all arms face the same targets and the same jitter.

use crate::settings::EvaluationSettings;

/// One of the targets a task's episodes draw, by index in the task's list (block reach: a
/// block of the scene).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Target(pub usize);

impl Target {
    /// Its index in the task's list.
    pub fn index(self) -> usize {
        self.0
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpisodeSpec {
    pub seed: u64,
    pub target: Target,
}

/// The study's episodes, in seed order, each target drawn by `draw` from its seed.
pub fn episode_specs(
    settings: &EvaluationSettings,
    draw: impl Fn(u64) -> Target,
) -> Vec<EpisodeSpec> {
    (0..settings.seeds as u64)
        .map(|i| {
            let seed = settings.first_seed + i;
            EpisodeSpec {
                seed,
                target: draw(seed),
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

/// One generator per episode, ChaCha8 seeded with its seed: the same for every arm, so learned
/// arms differ only by their settings, and an episode's draws not by its batch mates.
pub fn episode_rngs(specs: &[EpisodeSpec]) -> Vec<rand_chacha::ChaCha8Rng> {
    use rand::SeedableRng;
    specs
        .iter()
        .map(|spec| rand_chacha::ChaCha8Rng::seed_from_u64(spec.seed))
        .collect()
}
