//! `[score]`: how paths are scored (the paper's Eq. 8, and Dragan's legibility of the executed
//! reach), for demos and rollouts alike.

use super::Problems;

/// Settings of the automatic legibility score.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScoreSettings {
    /// τ_a: Eq. 8 samples the end-effector path every this many control steps, where a
    /// policy executing chunks of τ_a actions replans (Diffusion Policy's default, 8).
    pub action_steps: usize,
    /// An executed reach has arrived when the end effector is this close to the target's
    /// pre-grasp point (m): Dragan's legibility of every rollout is computed up to there with
    /// the oracle's observer (`tasks::block_reach::episode::DraganObserver`).
    pub reach_tolerance_m: f64,
}

impl Default for ScoreSettings {
    fn default() -> Self {
        Self {
            action_steps: 8,
            reach_tolerance_m: 0.02,
        }
    }
}

impl ScoreSettings {
    pub fn validate(&self, problems: &mut Problems) {
        if self.action_steps == 0 {
            problems.invalid("action_steps", "must be at least 1 control step");
        }
        problems.positive("reach_tolerance_m", self.reach_tolerance_m);
    }
}
