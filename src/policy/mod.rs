//! The arms behind one trait: observation windows and goals in, action chunks out, for a
//! batch of environments (Diffusion Policy's fixed interface `obs (B, τ_s, D_o) → action
//! (B, τ_a, D_a)`). A new arm implements [`Policy`]; `eval::policy_rollout` runs any of them.

pub mod baselines;
pub mod diffusion;
pub mod method;
pub mod methods;

use crate::engine::Action;

/// An arm that could not act.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    #[error(transparent)]
    Diffusion(#[from] crate::learning::LearningError),
}

pub use diffusion::{GuidanceSchedule, GuidedDiffusion, LearnedArm, sampler_of};
pub use method::{LearnedMethod, MethodError, TrainedMethod};
pub use methods::{METHODS, method_named, method_names, method_of};

/// The goals of a batch: g* and g⁻ per environment, each a final observation (D_o, the task's
/// `crate::tasks::Task::observation_dim`).
pub struct Goals<'a> {
    pub target: &'a [Vec<f64>],
    pub opposing: &'a [Vec<f64>],
}

/// An arm that acts in chunks.
pub trait Policy {
    /// The arm's name, `rollouts/<name>.jsonl`.
    fn name(&self) -> &str;
    /// τ_s: how many recent observations each call sees.
    fn observation_steps(&self) -> usize;
    /// The next actions `(B, τ_a, D_a)` for observation windows `(B, τ_s, D_o)`, oldest first
    /// (D_o and D_a the task's).
    fn act(
        &mut self,
        observations: &[Vec<Vec<f64>>],
        goals: &Goals<'_>,
    ) -> Result<Vec<Vec<Action>>, PolicyError>;
    /// Its settings, as written to each episode.
    fn settings(&self) -> serde_json::Value;
}
