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
    /// The same score under the task's comparison setting, which Table I shows beside it
    /// (block reach: Eq. 8 in the other norm, normalized by the demos scored in that norm;
    /// the kitchen: Eq. 9 with the other t_max). Filled in when the report scores the line
    /// (`TaskKind::rescore`); not written while `None`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub legibility_variant: Option<f64>,
    /// The arm's settings (w, α, γ, scheduler steps, or the oracle's), as given.
    pub settings: serde_json::Value,
    /// What the task adds to the line, after the fields above, in the task's order (none for
    /// a task that adds nothing, and then not written).
    #[serde(flatten)]
    pub task_fields: TaskFields,
}

/// The rollout line's field of a task whose success is also a count
/// (`tasks::SuccessCount`): that count at the end of the episode.
pub const SUCCESS_COUNT: &str = "objects_done";

impl Episode {
    /// The task's count of what it achieved ([`SUCCESS_COUNT`]), where the line has one.
    pub fn success_count(&self) -> Option<f64> {
        self.task_fields.get(SUCCESS_COUNT)?.as_f64()
    }
}

/// A task's fields of a rollout line, in the order it wrote them (read back in the file's
/// order), so that a line is written again byte for byte.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TaskFields(Vec<(String, serde_json::Value)>);

impl TaskFields {
    /// The fields of `part` (a struct of the task's), in its declaration order.
    pub fn of(part: &impl Serialize) -> Self {
        let text = serde_json::to_string(part).expect("a task's fields serialize to JSON");
        serde_json::from_str(&text).expect("a struct serializes to a JSON object")
    }

    /// The fields read as the task's struct `T`; `None` where the line has none.
    pub fn read<T: serde::de::DeserializeOwned>(&self) -> Option<Result<T, serde_json::Error>> {
        if self.0.is_empty() {
            return None;
        }
        let object: serde_json::Map<String, serde_json::Value> = self.0.iter().cloned().collect();
        Some(serde_json::from_value(serde_json::Value::Object(object)))
    }

    /// The field `key`.
    pub fn get(&self, key: &str) -> Option<&serde_json::Value> {
        self.0
            .iter()
            .find(|(name, _)| name == key)
            .map(|(_, value)| value)
    }
}

impl Serialize for TaskFields {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (key, value) in &self.0 {
            map.serialize_entry(key, value)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for TaskFields {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Fields;
        impl<'de> serde::de::Visitor<'de> for Fields {
            type Value = TaskFields;
            fn expecting(&self, formatter: &mut std::fmt::Formatter) -> std::fmt::Result {
                formatter.write_str("a task's fields")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<TaskFields, A::Error> {
                let mut fields = Vec::new();
                while let Some((key, value)) = map.next_entry::<String, serde_json::Value>()? {
                    fields.push((key, value));
                }
                Ok(TaskFields(fields))
            }
        }
        deserializer.deserialize_map(Fields)
    }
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
