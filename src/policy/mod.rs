//! The arms behind one trait: observation windows and goals in, action chunks out, for a
//! batch of environments (Diffusion Policy's fixed interface `obs (B, τ_s, D_o) → action
//! (B, τ_a, D_a)`). A new arm implements [`Policy`]; `eval::policy_rollout` runs any of them.

pub mod diffusion;

use crate::engine::EngineError;

pub use diffusion::{GuidanceSchedule, GuidedDiffusion};

/// D_o and D_a of the block-reach task (see `diffusion::data`).
pub use crate::diffusion::data::{ACTION_DIM, OBSERVATION_DIM};

/// The goals of a batch: g* and g⁻ per environment, each a final observation (D_o).
pub struct Goals<'a> {
    pub target: &'a [[f64; OBSERVATION_DIM]],
    pub opposing: &'a [[f64; OBSERVATION_DIM]],
}

/// An arm that acts in chunks.
pub trait Policy {
    /// The arm's name, `rollouts/<name>.jsonl`.
    fn name(&self) -> &str;
    /// τ_s: how many recent observations each call sees.
    fn observation_steps(&self) -> usize;
    /// The next actions `(B, τ_a, D_a)` for observation windows `(B, τ_s, D_o)`, oldest first.
    fn act(
        &mut self,
        observations: &[Vec<[f64; OBSERVATION_DIM]>],
        goals: &Goals<'_>,
    ) -> Result<Vec<Vec<[f64; ACTION_DIM]>>, EngineError>;
    /// Its settings, as written to each episode.
    fn settings(&self) -> serde_json::Value;
}
