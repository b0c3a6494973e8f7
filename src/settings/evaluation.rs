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
    /// How a learned arm's goal observations g*, g⁻ are built for an episode.
    pub goals: GoalSource,
}

/// Where g* and g⁻ come from (`goals = "synthesized" | "nearest-demo" | "first-demo"`).
/// In training a sample's goal is its own demo's final observation
/// (`crate::learning::data::goal`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GoalSource {
    /// Built from the episode's own start: what a demo that lifted the goal block from there
    /// would end on (the task's `goal_observation`).
    #[default]
    Synthesized,
    /// The final observation of the demo to that block whose blocks started nearest the
    /// episode's (least summed squared distance).
    NearestDemo,
    /// The final observation of the first demo to that block, the same for every episode: the
    /// authors' runner loads one fixed goal per block (`robomimic_replay_lowdim_dataset.
    /// get_goal_list`, branch RAL).
    FirstDemo,
}

impl Default for EvaluationSettings {
    fn default() -> Self {
        Self {
            seeds: 50,
            first_seed: 0,
            bootstrap_resamples: 10_000,
            goals: GoalSource::Synthesized,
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
