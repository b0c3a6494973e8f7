//! One episode, as a line of `rollouts/<arm>.jsonl` (DESIGN.md "Files a run writes"; field
//! names are the interface: metres, seconds, world frame).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::files::write_atomic;

use crate::engine::Vec3;

/// The version of the rollout line: part of every key of rollouts (a study's and a sweep's),
/// so that files written before a field was added are rerun rather than reused. 2: with
/// `joint_path` and `object_states`.
pub const ROLLOUT_FORMAT: u32 = 2;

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
    /// Eq. 8 before normalization.
    pub legibility_raw: f64,
    /// Eq. 8 normalized by the dataset's successful demos of the same target; `None` without a
    /// dataset to normalize by.
    pub legibility: Option<f64>,
    /// The arm's settings (w, α, γ, scheduler steps, or the oracle's), as given.
    pub settings: serde_json::Value,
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
