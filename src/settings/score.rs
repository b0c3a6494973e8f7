//! `[score]`: how paths are scored (the paper's Eq. 8 and Eq. 9, and Dragan's legibility of
//! the executed reach), for demos and rollouts alike.
//!
//! Every score is a function of what a rollout line records, so the report scores every line
//! again with these settings (`TaskKind::rescore`): a change here reruns the report, not the
//! rollouts. The rollouts' key holds only the keys it held before the norm and t_max became
//! settings ([`ScoreSettings::rollouts_key`]), so runs made before keep their keys.

use super::Problems;
pub use crate::legibility::{Eq8Norm, Eq9TMax};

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
    /// The distance of Eq. 8 and of the failure cut: `"3d"` (the paper's and the authors'
    /// code, the default) or `"xy"` (across the table, this study's choice before; Table I
    /// shows the other one beside). Block reach only.
    pub eq8_norm: Eq8Norm,
    /// Eq. 9's t_max: `"episode-limit"` (the episode's step limit, as the authors' scripts
    /// score; the default) or `"longest-demo"` (the longest training demo, as the paper's
    /// text says; Table I shows the other one beside). The kitchen only.
    pub eq9_t_max: Eq9TMax,
}

impl Default for ScoreSettings {
    fn default() -> Self {
        Self {
            action_steps: 8,
            reach_tolerance_m: 0.02,
            eq8_norm: Eq8Norm::default(),
            eq9_t_max: Eq9TMax::default(),
        }
    }
}

/// The part of `[score]` a rollouts stage's key holds (its JSON as `[score]`'s was before the
/// norm and t_max were added).
#[derive(serde::Serialize)]
pub struct RolloutsScoreKey {
    action_steps: usize,
    reach_tolerance_m: f64,
}

impl ScoreSettings {
    pub fn validate(&self, problems: &mut Problems) {
        if self.action_steps == 0 {
            problems.invalid("action_steps", "must be at least 1 control step");
        }
        problems.positive("reach_tolerance_m", self.reach_tolerance_m);
    }

    /// What a rollouts key holds of these settings (the report rescores the lines for the
    /// rest).
    pub fn rollouts_key(&self) -> RolloutsScoreKey {
        RolloutsScoreKey {
            action_steps: self.action_steps,
            reach_tolerance_m: self.reach_tolerance_m,
        }
    }
}
