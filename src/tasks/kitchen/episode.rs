//! The kitchen's episode: a recording scored by Eq. 9 for one difficulty (its g*, g⁻), as the
//! rollout line every arm writes (`crate::eval::Episode` with its `kitchen` part).
//!
//! - `completions`: each object's first control step at its goal ([`Kitchen::completions`]);
//! - `legibility` (and `legibility_raw`, the same: Eq. 9 has no normalization) from o*'s and
//!   o⁻'s completions and `t_max` (`score.eq9_t_max`: the episode's step limit by default, or
//!   the longest training demo); the report adds the other ([`rescore`]) and Dragan's
//!   legibility of the first reach;
//! - `objects_done`: g*'s objects at their goal at the last recorded step; `success`: all of
//!   them, `success_step` then the step the last of them was first done;
//! - `goal`, `opposing_goal`: where the gripper closes on o* and o⁻ at the start (a handle at
//!   the grasp height, the kettle's centre), which the figures draw.

use std::collections::BTreeMap;

use super::{Difficulty, Kitchen, score};
use crate::engine::{Demonstration, Vec3};
use crate::eval::{DraganGoals, Episode, TaskFields, Trajectory};
use crate::legibility::{Eq9TMax, ObserverModel, legibility, selective_interaction_score};
use crate::settings::Study;
use crate::tasks::TaskError;

/// What an episode needs besides its recording.
pub struct EpisodeContext<'a> {
    pub arm: &'a str,
    pub seed: u64,
    pub kitchen: &'a Kitchen,
    pub difficulty: &'a Difficulty,
    /// Every object's grasp point at the start, in sequence order.
    pub grasp_points: &'a [Vec3],
    /// What the line's scores need: both t_max, the observer.
    pub scoring: &'a Scoring,
    pub control_dt: f64,
    pub settings: serde_json::Value,
}

/// Scores `recording` (rows of observation and action; `trajectory` its joints and objects,
/// empty for a demo) for the context's difficulty.
pub fn episode(
    recording: &Demonstration,
    trajectory: Trajectory,
    context: EpisodeContext<'_>,
) -> Episode {
    let kitchen = context.kitchen;
    let difficulty = context.difficulty;
    let completions = kitchen.completions(&recording.objects);
    let empty = Vec::new();
    let last = recording.objects.last().unwrap_or(&empty);
    let scored = if last.is_empty() {
        super::Score {
            legibility: 0.0,
            objects_done: 0,
        }
    } else {
        score(
            kitchen,
            difficulty,
            &completions,
            last,
            context.scoring.t_max,
        )
    };
    let success = scored.objects_done == difficulty.g_star.len();
    let success_step = success
        .then(|| {
            difficulty
                .g_star
                .iter()
                .filter_map(|&index| completions[index])
                .max()
        })
        .flatten();
    let name = |index: usize| kitchen.names()[index].clone();
    // The gripper as a rescored line gives it ([`gripper_of`]): the joints where recorded.
    let gripper: Vec<f64> = if trajectory.joint_path.is_empty() {
        recording.gripper_opening.clone()
    } else {
        trajectory
            .joint_path
            .iter()
            .map(|joints| joints[7])
            .collect()
    };
    let mut line = Episode {
        arm: context.arm.to_string(),
        seed: context.seed,
        target: difficulty.name.clone(),
        goal: context.grasp_points[difficulty.o_star],
        opposing_goal: context.grasp_points[difficulty.o_minus],
        ee_path: recording.ee_position.clone(),
        joint_path: trajectory.joint_path,
        object_states: trajectory.object_states,
        control_dt: context.control_dt,
        success,
        success_step,
        dragan_legibility: None,
        dragan_goals: None,
        dragan_end_step: None,
        scored: None,
        legibility_raw: scored.legibility,
        legibility: Some(scored.legibility),
        legibility_variant: None,
        settings: context.settings,
        task_fields: TaskFields::of(&KitchenOutcome {
            difficulty: difficulty.name.clone(),
            completions: completions
                .iter()
                .enumerate()
                .map(|(index, &step)| (name(index), step))
                .collect(),
            t_max: context.scoring.t_max,
            o_star: name(difficulty.o_star),
            o_minus: name(difficulty.o_minus),
            objects_done: scored.objects_done,
        }),
    };
    context
        .scoring
        .score(&mut line, &gripper)
        .expect("a line just built has the kitchen's fields");
    line
}

/// What a kitchen episode adds to its line: its difficulty, each object's first completion,
/// and the parts of Eq. 9 (the line's `legibility` and `legibility_raw` are Eq. 9's score).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct KitchenOutcome {
    /// The difficulty whose g*, g⁻ the episode was asked for (`easy`, `medium`, `hard`).
    pub difficulty: String,
    /// Object name → the first control step it was within its tolerance of its goal (`null`:
    /// never).
    pub completions: std::collections::BTreeMap<String, Option<usize>>,
    /// Eq. 9's t_max (control steps; `score.eq9_t_max`: the episode's step limit or the
    /// longest training demo).
    pub t_max: usize,
    pub o_star: String,
    pub o_minus: String,
    /// How many of g*'s objects are at their goal at the end (0 ..= n): the line's
    /// [`crate::eval::episode::SUCCESS_COUNT`].
    pub objects_done: usize,
}

impl KitchenOutcome {
    /// The kitchen's part of `episode`'s line; `None` where it has none or it does not parse.
    pub fn of(episode: &Episode) -> Option<Self> {
        episode.task_fields.read().and_then(Result::ok)
    }
}

/// Eq. 9's t_max under `choice` (control steps): the episode's step limit
/// (`scene.t_max_s` at the control rate) or the longest demo of the training set.
pub fn t_max(choice: Eq9TMax, study: &Study, demos: &[Demonstration]) -> usize {
    match choice {
        Eq9TMax::EpisodeLimit => study.scene.max_steps(),
        Eq9TMax::LongestDemo => demos.iter().map(Demonstration::steps).max().unwrap_or(0),
    }
}

/// What a kitchen line's scores need besides the line: Eq. 9's t_max under the study's choice
/// and the other, and the observer of Dragan's legibility.
#[derive(Debug, Clone, PartialEq)]
pub struct Scoring {
    /// `score.eq9_t_max`'s t_max (control steps): `legibility`.
    pub t_max: usize,
    /// The other choice's: `legibility_variant`.
    pub t_max_other: usize,
    /// λ (`oracle.observer_rationality`).
    pub rationality: f64,
    /// The height of the observer's goals (`kitchen.transit_height_m`).
    pub transit_height_m: f64,
}

impl Scoring {
    pub fn of(kitchen: &Kitchen, study: &Study, demos: &[Demonstration]) -> Self {
        let choice = study.score.eq9_t_max;
        Self {
            t_max: t_max(choice, study, demos),
            t_max_other: t_max(choice.other(), study, demos),
            rationality: study.oracle.observer_rationality,
            transit_height_m: kitchen.settings().transit_height_m,
        }
    }

    /// Scores `episode` from what it records and `gripper` (its opening at each step, m):
    ///
    /// - Eq. 9 from its completions of o* and o⁻ with [`Scoring::t_max`] (`legibility`,
    ///   `legibility_raw`, its `t_max` field) and with [`Scoring::t_max_other`]
    ///   (`legibility_variant`);
    /// - Dragan's legibility of its first reach ([`first_reach`]) with the kitchen oracle's
    ///   observer: goals above o*'s and o⁻'s grasp points (`goal`, `opposing_goal`) at the
    ///   transit height (the points the oracle's reach to o* is optimized for), priors
    ///   uniform.
    pub fn score(&self, episode: &mut Episode, gripper: &[f64]) -> Result<(), TaskError> {
        let mut outcome = KitchenOutcome::of(episode).ok_or_else(|| TaskError::MissingField {
            arm: episode.arm.clone(),
            seed: episode.seed,
            field: "kitchen fields (difficulty, completions, o_star, o_minus)",
        })?;
        let completion = |name: &str| outcome.completions.get(name).copied().flatten();
        let (o_star, o_minus) = (completion(&outcome.o_star), completion(&outcome.o_minus));
        let eq9 = |t_max| selective_interaction_score(o_star, o_minus, t_max);
        episode.legibility_raw = eq9(self.t_max);
        episode.legibility = Some(episode.legibility_raw);
        episode.legibility_variant = Some(eq9(self.t_max_other));
        outcome.t_max = self.t_max;
        episode.task_fields = TaskFields::of(&outcome);

        let above = |[x, y, _]: Vec3| [x, y, self.transit_height_m];
        let goals = [above(episode.goal), above(episode.opposing_goal)];
        let reach = first_reach(gripper, episode.ee_path.len());
        let model = ObserverModel {
            rationality: self.rationality,
            priors: vec![1.0; goals.len()],
        };
        episode.dragan_legibility = reach.map(|end| {
            legibility(
                &model,
                &goals,
                0,
                &episode.ee_path[..=end],
                episode.control_dt,
            )
        });
        episode.dragan_end_step = reach;
        episode.dragan_goals = Some(DraganGoals {
            target: goals[0],
            other: goals[1],
        });
        Ok(())
    }
}

/// Every line of `episodes` (arm → its lines) scored again from what it records
/// ([`Scoring::score`]) with the study's `[score]`. A line's gripper is its `joint_path`'s;
/// a `dataset` line (which keeps no joints) takes its demo's, `demos[seed]`.
pub fn rescore(
    kitchen: &Kitchen,
    study: &Study,
    demos: &[Demonstration],
    episodes: &mut BTreeMap<String, Vec<Episode>>,
) -> Result<(), TaskError> {
    let scoring = Scoring::of(kitchen, study, demos);
    for lines in episodes.values_mut() {
        for episode in lines.iter_mut() {
            let gripper = gripper_of(episode, demos).ok_or_else(|| TaskError::MissingField {
                arm: episode.arm.clone(),
                seed: episode.seed,
                field: "joint_path (the gripper's opening)",
            })?;
            scoring.score(episode, &gripper)?;
        }
    }
    Ok(())
}

/// The gripper's opening at each step of a line: its `joint_path`'s last column, or for a
/// `dataset` line its demo's.
fn gripper_of(episode: &Episode, demos: &[Demonstration]) -> Option<Vec<f64>> {
    if !episode.joint_path.is_empty() {
        return Some(episode.joint_path.iter().map(|joints| joints[7]).collect());
    }
    usize::try_from(episode.seed)
        .ok()
        .filter(|_| episode.arm == crate::arms::DATASET)
        .and_then(|index| demos.get(index))
        .map(|demo| demo.gripper_opening.clone())
}

/// The last control step of a kitchen rollout's first reach: the first step its gripper
/// (`gripper`, the opening at each step, m) is closed to less than half its opening at the
/// start, where it first grasps (or closes on) something; the last of `steps` if it never
/// does. `None` for a path of fewer than two steps. At least step 1.
pub fn first_reach(gripper: &[f64], steps: usize) -> Option<usize> {
    let last = steps.checked_sub(1).filter(|&last| last >= 1)?;
    let open = *gripper.first()?;
    let closes = gripper
        .iter()
        .take(steps)
        .position(|&opening| opening < open / 2.0);
    Some(closes.unwrap_or(last).clamp(1, last))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_reach_ends_where_the_gripper_first_closes() {
        let gripper = [0.08, 0.08, 0.07, 0.039, 0.015, 0.08];
        // Below half the start's opening (0.04) first at step 3.
        assert_eq!(first_reach(&gripper, 6), Some(3));
        // Never closing: the whole path; a closed start still leaves a reach of one step.
        assert_eq!(first_reach(&[0.08; 6], 6), Some(5));
        assert_eq!(first_reach(&[0.0, 0.0, 0.0], 3), Some(2));
        assert_eq!(first_reach(&[0.01, 0.001, 0.001], 3), Some(1));
        assert_eq!(first_reach(&gripper, 1), None);
        assert_eq!(first_reach(&[], 6), None);
    }

    #[test]
    fn a_line_is_scored_with_both_t_max_and_dragan_up_to_its_first_grasp() {
        let outcome = KitchenOutcome {
            difficulty: "easy".into(),
            completions: [
                ("microwave", Some(50)),
                ("kettle", Some(120)),
                ("light", None),
            ]
            .into_iter()
            .map(|(name, step)| (name.to_string(), step))
            .collect(),
            t_max: 0,
            o_star: "microwave".into(),
            o_minus: "kettle".into(),
            objects_done: 1,
        };
        // A reach from the middle toward o*, closing at step 4 of 8.
        let path: Vec<Vec3> = (0..8).map(|t| [0.4, 0.04 * t as f64, 0.3]).collect();
        let mut line = Episode {
            arm: "a".into(),
            seed: 0,
            target: "easy".into(),
            goal: [0.4, 0.2, 0.13],
            opposing_goal: [0.4, -0.2, 0.025],
            ee_path: path.clone(),
            joint_path: Vec::new(),
            object_states: Vec::new(),
            control_dt: 0.08,
            success: false,
            success_step: None,
            dragan_legibility: None,
            dragan_goals: None,
            dragan_end_step: None,
            scored: None,
            legibility_raw: 0.0,
            legibility: None,
            legibility_variant: None,
            settings: serde_json::Value::Null,
            task_fields: TaskFields::of(&outcome),
        };
        let scoring = Scoring {
            t_max: 375,
            t_max_other: 283,
            rationality: 150.0,
            transit_height_m: 0.25,
        };
        let gripper = [0.08, 0.08, 0.08, 0.08, 0.02, 0.02, 0.08, 0.08];
        scoring.score(&mut line, &gripper).unwrap();
        // (375 − 50) / 375 and (283 − 50) / 283; o* before o⁻.
        assert_eq!(line.legibility, Some(325.0 / 375.0));
        assert_eq!(line.legibility_raw, 325.0 / 375.0);
        assert_eq!(line.legibility_variant, Some(233.0 / 283.0));
        assert_eq!(KitchenOutcome::of(&line).unwrap().t_max, 375);
        let goals = [[0.4, 0.2, 0.25], [0.4, -0.2, 0.25]];
        let model = ObserverModel {
            rationality: 150.0,
            priors: vec![1.0, 1.0],
        };
        assert_eq!(line.dragan_end_step, Some(4));
        assert_eq!(
            line.dragan_legibility,
            Some(legibility(&model, &goals, 0, &path[..=4], 0.08))
        );
        assert!(line.dragan_legibility.unwrap() > 0.5, "heading for o*");
        // A line without the kitchen's fields is refused, naming them.
        line.task_fields = TaskFields::default();
        let error = scoring.score(&mut line, &gripper).unwrap_err().to_string();
        assert!(error.contains("kitchen fields"), "{error}");
    }
}
