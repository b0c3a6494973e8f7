//! `[score]`: how paths are scored (the paper's Eq. 8), for demos and rollouts alike.

use super::Problems;

/// Settings of the automatic legibility score.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScoreSettings {
    /// τ_a: Eq. 8 samples the end-effector path every this many control steps, where a
    /// policy executing chunks of τ_a actions replans (Diffusion Policy's default, 8).
    pub action_steps: usize,
}

impl Default for ScoreSettings {
    fn default() -> Self {
        Self { action_steps: 8 }
    }
}

impl ScoreSettings {
    pub fn validate(&self, problems: &mut Problems) {
        if self.action_steps == 0 {
            problems.invalid("action_steps", "must be at least 1 control step");
        }
    }
}
