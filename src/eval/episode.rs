//! One episode, as a line of `rollouts/<arm>.jsonl` (DESIGN.md "Files a run writes"; field
//! names are the interface: metres, seconds, world frame).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::files::write_atomic;

use crate::engine::Vec3;

/// The version of the rollout line: part of every key of rollouts (a study's and a sweep's),
/// so that files written before a field was added are rerun rather than reused. 2: with
/// `joint_path` and `object_states`; 3: failures scored to the authors' cut, with `scored`,
/// and Dragan's legibility of every reach (a kitchen line's fields came with 3: no older
/// kitchen lines exist).
pub const ROLLOUT_FORMAT: u32 = 3;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    pub arm: String,
    pub seed: u64,
    /// Name of the target object (a body of the scene).
    pub target: String,
    /// Centres of the g* and g⁻ blocks at the start (g⁻ the block nearest the target).
    pub goal: Vec3,
    pub opposing_goal: Vec3,
    /// One end-effector position per control step, from the first.
    pub ee_path: Vec<Vec3>,
    /// One row per control step, aligned with `ee_path`: the arm's seven joint positions (rad,
    /// `engine::ARM_JOINTS` order) and the gripper opening (m). Empty for the `dataset` arm
    /// (a dataset keeps no joints) and in rollout files written before it was recorded.
    #[serde(default)]
    pub joint_path: Vec<super::JointState>,
    /// One row per control step, aligned with `ee_path`: every object's state in the task's
    /// order, a free body's pose `[x, y, z, qw, qx, qy, qz]` (m, unit quaternion), a hinge's or
    /// slide's position `[q]` (rad or m). Empty where `joint_path` is.
    #[serde(default)]
    pub object_states: Vec<Vec<Vec<f64>>>,
    pub control_dt: f64,
    pub success: bool,
    /// Control step of the lift, if any.
    pub success_step: Option<usize>,
    /// Dragan's legibility (the oracle's functional, Eq. 1, with its observer) of the executed
    /// reach, from the first control step to `dragan_end_step`; `None` where the task has no
    /// reach to score or the path has fewer than two steps.
    #[serde(default)]
    pub dragan_legibility: Option<f64>,
    /// The observer's goals it is scored with: the pre-grasp points above the target and the
    /// block opposing it, at this episode's start.
    #[serde(default)]
    pub dragan_goals: Option<DraganGoals>,
    /// The first control step within `score.reach_tolerance_m` of the target's pre-grasp
    /// point (the last step if never); the reach's duration is this many control steps.
    #[serde(default)]
    pub dragan_end_step: Option<usize>,
    /// What Eq. 8 scored; `None` in rollout files written before failures were cut.
    #[serde(default)]
    pub scored: Option<ScoredPath>,
    /// Eq. 8 before normalization.
    pub legibility_raw: f64,
    /// Eq. 8 normalized by the dataset's successful demos of the same target; `None` without a
    /// dataset to normalize by.
    pub legibility: Option<f64>,
    /// The arm's settings (w, α, γ, scheduler steps, or the oracle's), as given.
    pub settings: serde_json::Value,
    /// The kitchen's selective interaction (`None` for block reach, and not written).
    #[serde(default, flatten, skip_serializing_if = "Option::is_none")]
    pub kitchen: Option<KitchenOutcome>,
}

/// What a kitchen episode adds to its line: its difficulty, each object's first completion,
/// and the parts of Eq. 9 (the line's `legibility` and `legibility_raw` are Eq. 9's score).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// How many of g*'s objects are at their goal at the end (0 ..= n).
    pub objects_done: usize,
}

/// The observer's goals of an episode's Dragan legibility (xyz, m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DraganGoals {
    pub target: Vec3,
    pub other: Vec3,
}

/// The part of a block-reach path Eq. 8 scores, and the goal it is scored as approaching.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScoredPath {
    /// The block the scored path goes for: the target of a success; for a failure the block
    /// it came nearest in the second half of its recording (the authors' rule,
    /// `legibility::failure_cut`). Its opposing block is the score's g⁻ and its demos
    /// normalize it.
    pub approached: String,
    /// The last control step Eq. 8 samples: the lift of a success, the sample before the
    /// closest approach of a failure.
    pub last_step: usize,
}

/// A rollouts file that cannot be written or read back.
#[derive(Debug, thiserror::Error)]
pub enum EpisodeFileError {
    #[error(transparent)]
    Write(#[from] crate::files::WriteError),
    #[error("{path}: {message}")]
    Corrupt {
        path: std::path::PathBuf,
        message: String,
    },
}

/// `rollouts/<arm>.jsonl`: one episode a line, written atomically.
pub fn write_episodes(path: &Path, episodes: &[Episode]) -> Result<(), EpisodeFileError> {
    let mut text = String::new();
    for episode in episodes {
        text += &serde_json::to_string(episode).map_err(|error| EpisodeFileError::Corrupt {
            path: path.to_path_buf(),
            message: error.to_string(),
        })?;
        text.push('\n');
    }
    Ok(write_atomic(path, text.as_bytes())?)
}

/// Reads `rollouts/<arm>.jsonl` back.
pub fn read_episodes(path: &Path) -> Result<Vec<Episode>, EpisodeFileError> {
    let corrupt = |message: String| EpisodeFileError::Corrupt {
        path: path.to_path_buf(),
        message,
    };
    let text = std::fs::read_to_string(path).map_err(|error| corrupt(error.to_string()))?;
    text.lines()
        .enumerate()
        .map(|(line, json)| {
            serde_json::from_str(json)
                .map_err(|error| corrupt(format!("line {}: {error}", line + 1)))
        })
        .collect()
}
