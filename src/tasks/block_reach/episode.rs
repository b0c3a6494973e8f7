//! Block reach's episode: a recording judged by the demos' success rule (the target lifted in
//! time and held, the others left alone) and scored by Eq. 8 until the lift, as the rollout
//! line every arm writes (`crate::eval::Episode`).

use super::{Blocks, Criteria, Target, judge, opposing, positions};
use crate::engine::Demonstration;
use crate::eval::{Episode, Trajectory};
use crate::legibility::{ScoreNormalization, block_reach_score};

/// What an episode needs besides its recording.
pub struct EpisodeContext<'a> {
    pub arm: &'a str,
    pub seed: u64,
    /// The scene's blocks, for the target's name.
    pub blocks: &'a Blocks,
    pub control_dt: f64,
    pub criteria: &'a Criteria,
    /// τ_a of Eq. 8.
    pub action_steps: usize,
    pub normalization: Option<&'a ScoreNormalization>,
    pub settings: serde_json::Value,
}

/// Judges and scores a recorded rollout: success by the same rule as the demos (the target
/// lifted in time and held, the others left alone), Eq. 8 until the lift; `trajectory` (the
/// joints and objects at each of its steps, empty for a dataset's demo) is kept with it.
pub fn episode(
    recording: &Demonstration,
    trajectory: Trajectory,
    target: Target,
    context: EpisodeContext<'_>,
) -> Episode {
    let start = positions(&recording.objects[0]);
    let success_step = judge(recording, target, context.criteria).ok();
    let opposing_goal = start[opposing(target, &start).index()];
    let legibility_raw = block_reach_score(
        &recording.ee_position,
        opposing_goal,
        success_step,
        context.action_steps,
    );
    Episode {
        arm: context.arm.to_string(),
        seed: context.seed,
        target: context.blocks.name(target).to_string(),
        goal: start[target.index()],
        opposing_goal,
        ee_path: recording.ee_position.clone(),
        joint_path: trajectory.joint_path,
        object_states: trajectory.object_states,
        control_dt: context.control_dt,
        success: success_step.is_some(),
        success_step,
        legibility_raw,
        legibility: context.normalization.map(|n| n.normalize(legibility_raw)),
        settings: context.settings,
    }
}
