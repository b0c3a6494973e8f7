//! `[dataset]`: where a robomimic-layout HDF5 file keeps each quantity, so that recordings made
//! elsewhere can be read (see `crate::engine::dataset`). The defaults are robomimic's own names,
//! which `legible demos` writes.

use super::Problems;

/// Keys inside `data/demo_N/` and the attribute or masks naming each demo's target.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DatasetKeys {
    /// `obs/<key>`: end-effector position, (T, 3) (m).
    pub ee_position: String,
    /// `obs/<key>`: gripper opening, (T, 1) (m).
    pub gripper_opening: String,
    /// `obs/<key>`: the task's scene objects' states in its order, (T, D_obj) (block reach:
    /// each block's centre, m). Also read as `blocks`, its name before tasks.
    #[serde(alias = "blocks")]
    pub objects: String,
    /// `<key>`: actions, end-effector position target, gripper command and the wrist angle where
    /// the scene has one, (T, 4) or (T, 5).
    pub actions: String,
    /// The attribute of `data/demo_N` naming its target block.
    pub target_attribute: String,
    /// For demos without that attribute: `mask/<name>` groups listing the demos of each target
    /// (the name is the target); empty: the task's objects.
    pub target_masks: Vec<String>,
}

impl Default for DatasetKeys {
    fn default() -> Self {
        Self {
            ee_position: "robot0_eef_pos".into(),
            gripper_opening: "robot0_gripper_qpos".into(),
            objects: "object".into(),
            actions: "actions".into(),
            target_attribute: "target".into(),
            target_masks: Vec::new(),
        }
    }
}

impl DatasetKeys {
    /// These keys, the masks defaulting to the names `objects` (the task's).
    pub fn with_masks_of(&self, objects: &[String]) -> Self {
        let mut keys = self.clone();
        if keys.target_masks.is_empty() {
            keys.target_masks = objects.to_vec();
        }
        keys
    }

    pub fn validate(&self, problems: &mut Problems) {
        for (key, value) in [
            ("ee_position", &self.ee_position),
            ("gripper_opening", &self.gripper_opening),
            ("objects", &self.objects),
            ("actions", &self.actions),
            ("target_attribute", &self.target_attribute),
        ] {
            if value.is_empty() || value.contains('/') {
                problems.invalid(
                    key,
                    format!("must be one HDF5 name without '/', got {value:?}"),
                );
            }
        }
    }
}
