//! Block reach's episode: a recording judged by the demos' success rule (the target lifted in
//! time and held, the others left alone) and scored by Eq. 8 until the lift, or, for a failure,
//! until the authors' cut (`legibility::failure_cut`), as the rollout line every arm writes
//! (`crate::eval::Episode`).

use std::collections::BTreeMap;

use super::{Blocks, Criteria, Target, judge, opposing, positions};
use crate::engine::Demonstration;
use crate::engine::Vec3;
use crate::eval::{DraganGoals, Episode, ScoredPath, Trajectory};
use crate::legibility::observer::squared_distance;
use crate::legibility::{ObserverModel, ScoreNormalization, eq8_score, failure_cut, legibility};
use crate::oracle::pregrasp;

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
    /// The oracle's observer, which scores every reach by Dragan's legibility.
    pub observer: DraganObserver,
    /// Eq. 8's normalization per target name; `None` before it is fitted (the demos).
    pub normalization: Option<&'a BTreeMap<String, ScoreNormalization>>,
    pub settings: serde_json::Value,
}

/// The oracle's observer as a rollout's Dragan legibility needs it.
#[derive(Debug, Clone, Copy)]
pub struct DraganObserver {
    /// λ (`oracle.observer_rationality`).
    pub rationality: f64,
    /// The goals' height above the block centres (`demos.pregrasp_height_m`).
    pub pregrasp_height_m: f64,
    /// `score.reach_tolerance_m`.
    pub tolerance_m: f64,
}

impl DraganObserver {
    pub fn of(study: &crate::settings::Study) -> Self {
        Self {
            rationality: study.oracle.observer_rationality,
            pregrasp_height_m: study.demos.pregrasp_height_m,
            tolerance_m: study.score.reach_tolerance_m,
        }
    }

    /// Dragan's legibility of the reach in `ee_path` to the block `target` of `start` (the
    /// blocks' centres at the episode's start), the observer's goals the pre-grasp points
    /// above every block, priors uniform, as the oracle's: from step 0 to the first step within
    /// the tolerance of the target's pre-grasp point (the last step if never), at `dt_secs`
    /// a step. Returns (legibility, the end step); `None` for a path shorter than two steps.
    pub fn score(
        &self,
        ee_path: &[Vec3],
        start: &[Vec3],
        target: Target,
        dt_secs: f64,
    ) -> Option<(f64, usize)> {
        let goals: Vec<Vec3> = start
            .iter()
            .map(|&block| pregrasp(block, self.pregrasp_height_m))
            .collect();
        let goal = goals[target.index()];
        let arrived =
            |position: &&Vec3| squared_distance(**position, goal).sqrt() <= self.tolerance_m;
        let last = ee_path.len().checked_sub(1).filter(|&last| last >= 1)?;
        let end = ee_path
            .iter()
            .position(|p| arrived(&p))
            .unwrap_or(last)
            .max(1);
        let model = ObserverModel {
            rationality: self.rationality,
            priors: vec![1.0; goals.len()],
        };
        let score = legibility(&model, &goals, target.index(), &ee_path[..=end], dt_secs);
        Some((score, end))
    }
}

/// Judges and scores a recorded rollout: success by the same rule as the demos (the target
/// lifted in time and held, the others left alone); Eq. 8 until the lift, against g⁻, for a
/// success. A failure is scored as the authors' evaluation scores it: cut before its closest
/// approach (xy) to a block in the second half of its samples, and scored as a reach for that
/// block, against the block opposing it, normalized by that block's demos, so that hovering
/// near a block until the time runs out earns no more than reaching it. `trajectory` (the
/// joints and objects at each of its steps, empty for a dataset's demo) is kept with it.
pub fn episode(
    recording: &Demonstration,
    trajectory: Trajectory,
    target: Target,
    context: EpisodeContext<'_>,
) -> Episode {
    let start = positions(&recording.objects[0]);
    let success_step = judge(recording, target, context.criteria).ok();
    let other = opposing(target, &start);
    let opposing_goal = start[other.index()];
    let last_recorded = recording.ee_position.len().saturating_sub(1);
    let (approached, last_step) = match success_step {
        Some(step) => (target, step.min(last_recorded)),
        None => match failure_cut(&recording.ee_position, &start, context.action_steps) {
            Some(cut) => (Target(cut.block), cut.last_step),
            None => (target, last_recorded),
        },
    };
    let scored_against = start[opposing(approached, &start).index()];
    let legibility_raw = eq8_score(
        &recording.ee_position,
        scored_against,
        Some(last_step),
        context.action_steps,
    );
    let approached = context.blocks.name(approached).to_string();
    let dragan = context
        .observer
        .score(&recording.ee_position, &start, target, context.control_dt);
    let height = context.observer.pregrasp_height_m;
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
        legibility: context
            .normalization
            .and_then(|by_target| by_target.get(&approached))
            .map(|n| n.normalize(legibility_raw)),
        dragan_legibility: dragan.map(|(score, _)| score),
        dragan_goals: Some(DraganGoals {
            target: pregrasp(start[target.index()], height),
            other: pregrasp(start[other.index()], height),
        }),
        dragan_end_step: dragan.map(|(_, end)| end),
        scored: Some(ScoredPath {
            approached,
            last_step,
        }),
        settings: context.settings,
        task_fields: Default::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OBSERVER: DraganObserver = DraganObserver {
        rationality: 150.0,
        pregrasp_height_m: 0.1,
        tolerance_m: 0.02,
    };

    /// Blocks 20 cm apart; a path from above the middle straight to above block 0, arriving
    /// (within 2 cm) at step 8 of 12, then resting there.
    fn reach() -> (Vec<Vec3>, Vec<Vec3>) {
        let start = vec![[0.6, 0.1, 0.02], [0.6, -0.1, 0.02]];
        let from = [0.3, 0.0, 0.4];
        let to = pregrasp(start[0], OBSERVER.pregrasp_height_m);
        let path = (0..=12)
            .map(|t| {
                let s = (t as f64 / 9.0).min(1.0);
                std::array::from_fn(|axis| from[axis] + s * (to[axis] - from[axis]))
            })
            .collect();
        (path, start)
    }

    #[test]
    fn dragan_scores_the_reach_until_it_arrives_above_the_target() {
        let (path, start) = reach();
        let (score, end) = OBSERVER.score(&path, &start, Target(0), 0.05).unwrap();
        // Step 8 is 1/9 of the 0.42 m reach short of the goal (4.7 cm): outside; step 9 on it.
        assert_eq!(end, 9);
        let goals: Vec<Vec3> = start.iter().map(|&b| pregrasp(b, 0.1)).collect();
        let model = ObserverModel {
            rationality: 150.0,
            priors: vec![1.0, 1.0],
        };
        assert_eq!(score, legibility(&model, &goals, 0, &path[..=9], 0.05));
        // The straight reach is legible for its own target, not for the other block.
        let (other, other_end) = OBSERVER.score(&path, &start, Target(1), 0.05).unwrap();
        assert_eq!(
            other_end, 12,
            "never within the tolerance of block 1: the whole path"
        );
        assert!(score > 0.5 && other < 0.5, "{score} {other}");
        // A path of one step has no reach to score.
        assert_eq!(OBSERVER.score(&path[..1], &start, Target(0), 0.05), None);
    }
}
