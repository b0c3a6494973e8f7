//! `[evaluation]`: the rollouts every arm is scored on.

use super::Problems;

/// Which episodes every arm runs: the same seeds, targets and block jitter for all.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvaluationSettings {
    /// Episodes per arm (the paper: 50 seeds).
    pub seeds: usize,
    /// Seed of the generator that draws each episode's target; episode i resets MuJoCo with
    /// seed `first_seed + i` (block jitter).
    pub first_seed: u64,
    /// Bootstrap resamples of the 95% intervals.
    pub bootstrap_resamples: usize,
}

impl Default for EvaluationSettings {
    fn default() -> Self {
        Self {
            seeds: 50,
            first_seed: 0,
            bootstrap_resamples: 10_000,
        }
    }
}

impl EvaluationSettings {
    pub fn validate(&self, problems: &mut Problems) {
        if self.seeds == 0 {
            problems.invalid("seeds", "must be at least 1 episode");
        }
        if self.bootstrap_resamples == 0 {
            problems.invalid("bootstrap_resamples", "must be at least 1");
        }
    }
}
