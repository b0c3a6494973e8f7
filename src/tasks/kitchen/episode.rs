//! The kitchen's episode: a recording scored by Eq. 9 for one difficulty (its g*, g⁻), as the
//! rollout line every arm writes (`crate::eval::Episode` with its `kitchen` part).
//!
//! - `completions`: each object's first control step at its goal ([`Kitchen::completions`]);
//! - `legibility` (and `legibility_raw`, the same: Eq. 9 has no normalization) from o*'s and
//!   o⁻'s completions and `t_max`, the longest training demo;
//! - `objects_done`: g*'s objects at their goal at the last recorded step; `success`: all of
//!   them, `success_step` then the step the last of them was first done;
//! - `goal`, `opposing_goal`: where the gripper closes on o* and o⁻ at the start (a handle at
//!   the grasp height, the kettle's centre), which the figures draw.

use super::{Difficulty, Kitchen, score};
use crate::engine::{Demonstration, Vec3};
use crate::eval::{Episode, TaskFields, Trajectory};

/// What an episode needs besides its recording.
pub struct EpisodeContext<'a> {
    pub arm: &'a str,
    pub seed: u64,
    pub kitchen: &'a Kitchen,
    pub difficulty: &'a Difficulty,
    /// Every object's grasp point at the start, in sequence order.
    pub grasp_points: &'a [Vec3],
    /// Eq. 9's t_max (control steps).
    pub t_max: usize,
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
        score(kitchen, difficulty, &completions, last, context.t_max)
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
    Episode {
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
        settings: context.settings,
        task_fields: TaskFields::of(&KitchenOutcome {
            difficulty: difficulty.name.clone(),
            completions: completions
                .iter()
                .enumerate()
                .map(|(index, &step)| (name(index), step))
                .collect(),
            t_max: context.t_max,
            o_star: name(difficulty.o_star),
            o_minus: name(difficulty.o_minus),
            objects_done: scored.objects_done,
        }),
    }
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
    /// Eq. 9's t_max: the longest training demo (control steps).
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

/// Eq. 9's t_max: the longest demo of the training set (control steps).
pub fn t_max(demos: &[Demonstration]) -> usize {
    demos.iter().map(Demonstration::steps).max().unwrap_or(0)
}
