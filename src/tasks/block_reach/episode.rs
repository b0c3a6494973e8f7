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
use crate::legibility::{
    Eq8Norm, ObserverModel, ScoreNormalization, eq8_score, failure_cut, legibility,
};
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
    /// The distance of Eq. 8 and of the failure cut (`score.eq8_norm`).
    pub norm: Eq8Norm,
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

/// What Eq. 8 scored of one path: its raw score, the block the scored part goes for and the
/// last control step it samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eq8Scored {
    pub raw: f64,
    pub approached: Target,
    pub last_step: usize,
}

/// Eq. 8 of `ee_path` (blocks at `start`, reaching for `target`) in `norm`: until the lift
/// `success_step` for a success; for a failure as the authors' evaluation scores it, cut
/// before its closest approach (in the same norm) to a block in the second half of its
/// samples and scored as a reach for that block, against the block opposing it, so that
/// hovering near a block until the time runs out earns no more than reaching it.
pub fn eq8_of(
    ee_path: &[Vec3],
    start: &[Vec3],
    target: Target,
    success_step: Option<usize>,
    action_steps: usize,
    norm: Eq8Norm,
) -> Eq8Scored {
    let last_recorded = ee_path.len().saturating_sub(1);
    let (approached, last_step) = match success_step {
        Some(step) => (target, step.min(last_recorded)),
        None => match failure_cut(ee_path, start, action_steps, norm) {
            Some(cut) => (Target(cut.block), cut.last_step),
            None => (target, last_recorded),
        },
    };
    let scored_against = start[opposing(approached, start).index()];
    Eq8Scored {
        raw: eq8_score(ee_path, scored_against, Some(last_step), action_steps, norm),
        approached,
        last_step,
    }
}

/// Judges and scores a recorded rollout: success by the same rule as the demos (the target
/// lifted in time and held, the others left alone); Eq. 8 by [`eq8_of`], normalized by the
/// demos of the block it approached. `trajectory` (the joints and objects at each of its
/// steps, empty for a dataset's demo) is kept with it.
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
    let eq8 = eq8_of(
        &recording.ee_position,
        &start,
        target,
        success_step,
        context.action_steps,
        context.norm,
    );
    let approached = context.blocks.name(eq8.approached).to_string();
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
        legibility_raw: eq8.raw,
        legibility: context
            .normalization
            .and_then(|by_target| by_target.get(&approached))
            .map(|n| n.normalize(eq8.raw)),
        legibility_variant: None,
        dragan_legibility: dragan.map(|(score, _)| score),
        dragan_goals: Some(DraganGoals {
            target: pregrasp(start[target.index()], height),
            other: pregrasp(start[other.index()], height),
        }),
        dragan_end_step: dragan.map(|(_, end)| end),
        scored: Some(ScoredPath {
            approached,
            last_step: eq8.last_step,
        }),
        settings: context.settings,
        task_fields: Default::default(),
    }
}

/// Every line of `episodes` (arm → its lines) scored again by Eq. 8 from what it records, in
/// the study's norm (`legibility_raw`, `legibility`, `scored`) and in the other
/// (`legibility_variant`), each normalized by the successful demos of `demos` (the `dataset`
/// arm's lines) scored in its own norm: the report's scores, whatever binary wrote the lines.
/// A line's blocks at the start are its `object_states`' first row (a `dataset` line's: its
/// demo's first observation).
pub fn rescore(
    blocks: &Blocks,
    study: &crate::settings::Study,
    demos: &[Demonstration],
    dataset_path: &std::path::Path,
    episodes: &mut BTreeMap<String, Vec<Episode>>,
) -> Result<(), crate::tasks::TaskError> {
    let norms = [study.score.eq8_norm, study.score.eq8_norm.other()];
    let scored = |episode: &Episode, norm: Eq8Norm| -> Result<Eq8Scored, crate::tasks::TaskError> {
        let start =
            start_of(episode, demos).ok_or_else(|| crate::tasks::TaskError::MissingField {
                arm: episode.arm.clone(),
                seed: episode.seed,
                field: "object_states (the blocks at the start)",
            })?;
        let target = blocks.target_named(&episode.target).ok_or_else(|| {
            crate::tasks::TaskError::MissingField {
                arm: episode.arm.clone(),
                seed: episode.seed,
                field: "target (a block of the scene)",
            }
        })?;
        Ok(eq8_of(
            &episode.ee_path,
            &start,
            target,
            episode.success_step,
            study.score.action_steps,
            norm,
        ))
    };
    // Each norm's normalization, from the successful demos' raw scores per target.
    let dataset = episodes
        .get(crate::arms::DATASET)
        .map_or(&[][..], Vec::as_slice);
    let mut normalizations = Vec::new();
    for norm in norms {
        let raw: Vec<(String, bool, f64)> = dataset
            .iter()
            .map(|e| Ok((e.target.clone(), e.success, scored(e, norm)?.raw)))
            .collect::<Result<_, crate::tasks::TaskError>>()?;
        normalizations.push(fit_normalization(blocks, &raw, norm, dataset_path)?);
    }
    for lines in episodes.values_mut() {
        for episode in lines.iter_mut() {
            let [primary, variant] = [0, 1].map(|i| scored(episode, norms[i]));
            let (primary, variant) = (primary?, variant?);
            let normalized = |i: usize, eq8: &Eq8Scored| {
                normalizations[i]
                    .get(blocks.name(eq8.approached))
                    .map(|n| n.normalize(eq8.raw))
            };
            episode.legibility_raw = primary.raw;
            episode.legibility = normalized(0, &primary);
            episode.legibility_variant = normalized(1, &variant);
            episode.scored = Some(ScoredPath {
                approached: blocks.name(primary.approached).to_string(),
                last_step: primary.last_step,
            });
        }
    }
    Ok(())
}

/// Eq. 8's normalization per target in `norm`, fitted on the raw scores of the successful
/// demos (`(target, success, raw)` each, from the dataset at `dataset_path`, named in the
/// error): the min and max over the training data (the paper).
pub fn fit_normalization(
    blocks: &Blocks,
    demos: &[(String, bool, f64)],
    norm: Eq8Norm,
    dataset_path: &std::path::Path,
) -> Result<BTreeMap<String, ScoreNormalization>, crate::tasks::TaskError> {
    let mut normalization = BTreeMap::new();
    for target in blocks.targets() {
        let name = blocks.name(target);
        let raw: Vec<f64> = demos
            .iter()
            .filter(|(target, success, _)| *success && target == name)
            .map(|&(_, _, raw)| raw)
            .collect();
        let fitted =
            ScoreNormalization::fit(&raw).ok_or_else(|| crate::tasks::TaskError::Corrupt {
                path: dataset_path.to_path_buf(),
                message: format!(
                    "no spread of Eq. 8 scores among the successful demos of {name} to \
                     normalize by (in {})",
                    norm.name()
                ),
            })?;
        normalization.insert(name.to_string(), fitted);
    }
    Ok(normalization)
}

/// The blocks' centres at the start of `episode`: its `object_states`' first row, or, for a
/// `dataset` line (which keeps none), the first observation of demo `seed`.
fn start_of(episode: &Episode, demos: &[Demonstration]) -> Option<Vec<Vec3>> {
    match episode.object_states.first() {
        Some(poses) => Some(
            poses
                .iter()
                .map(|pose| [pose[0], pose[1], pose[2]])
                .collect(),
        ),
        None if episode.arm == crate::arms::DATASET => usize::try_from(episode.seed)
            .ok()
            .and_then(|index| demos.get(index))
            .and_then(|demo| demo.objects.first())
            .map(|objects| positions(objects)),
        None => None,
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
