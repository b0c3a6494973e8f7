//! One episode, as a line of `rollouts/<arm>.jsonl` (DESIGN.md "Files a run writes"; field
//! names are the interface: metres, seconds, world frame).

use serde::{Deserialize, Serialize};

use crate::demos::outcome::{Criteria, judge};
use crate::demos::task::Target;
use crate::engine::{Demonstration, Vec3};
use crate::legibility::{ScoreNormalization, block_reach_score};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    pub arm: String,
    pub seed: u64,
    /// Name of the target block (`block_left`, `block_right`).
    pub target: String,
    /// Centres of the g* and g⁻ blocks at the start.
    pub goal: Vec3,
    pub opposing_goal: Vec3,
    /// One end-effector position per control step, from the first.
    pub ee_path: Vec<Vec3>,
    pub control_dt: f64,
    pub success: bool,
    /// Control step of the lift, if any.
    pub success_step: Option<usize>,
    /// Eq. 8 before normalization.
    pub legibility_raw: f64,
    /// Eq. 8 normalized by the dataset's successful demos of the same target; `None` without a
    /// dataset to normalize by.
    pub legibility: Option<f64>,
    /// The arm's settings (w, α, γ, scheduler steps, or the oracle's), as given.
    pub settings: serde_json::Value,
}

/// What an episode needs besides its recording.
pub struct EpisodeContext<'a> {
    pub arm: &'a str,
    pub seed: u64,
    pub control_dt: f64,
    pub criteria: &'a Criteria,
    /// τ_a of Eq. 8.
    pub action_steps: usize,
    pub normalization: Option<&'a ScoreNormalization>,
    pub settings: serde_json::Value,
}

impl Episode {
    /// Judges and scores a recorded rollout: success by the same rule as the demos (the target
    /// lifted in time and held, the other block left alone), Eq. 8 until the lift.
    pub fn from_recording(
        recording: &Demonstration,
        target: Target,
        context: EpisodeContext<'_>,
    ) -> Self {
        let start = recording.blocks.first().copied().unwrap_or_default();
        let success_step = judge(recording, target, context.criteria).ok();
        let opposing_goal = start[target.other().index()];
        let legibility_raw = block_reach_score(
            &recording.ee_position,
            opposing_goal,
            success_step,
            context.action_steps,
        );
        Self {
            arm: context.arm.to_string(),
            seed: context.seed,
            target: target.name().to_string(),
            goal: start[target.index()],
            opposing_goal,
            ee_path: recording.ee_position.clone(),
            control_dt: context.control_dt,
            success: success_step.is_some(),
            success_step,
            legibility_raw,
            legibility: context.normalization.map(|n| n.normalize(legibility_raw)),
            settings: context.settings,
        }
    }
}
