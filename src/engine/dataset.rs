//! Demonstration datasets in robomimic's HDF5 layout (`python/dataset_hdf5.py`, h5py), with
//! numpy arrays at the boundary:
//!
//! ```text
//! data/                 attrs: total, env_args (JSON)
//!   demo_N/             attrs: num_samples (T), target, mode
//!     obs/robot0_eef_pos       (T, 3)  end-effector position (m)
//!     obs/robot0_gripper_qpos  (T, 1)  gripper opening (m)
//!     obs/object               (T, D)  the task's scene objects' states, in its order
//!     actions                  (T, D_a) end-effector position target (m), gripper command,
//!                                       and the wrist angle (rad) where the scene has one
//! mask/<target>         names of the demos with that target
//! ```
//!
//! Row t of `obs` is what the controller saw before action t. Files are written under a
//! temporary name and renamed when complete. Files recorded elsewhere are read through a
//! [`DatasetKeys`] mapping; every problem with a file is an [`EngineError`] naming the file,
//! the demo and the key.

use std::collections::BTreeMap;
use std::path::Path;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use super::arrays::{self, Array};
use super::interpreter::{import, with_python};
use super::{EngineError, Vec3};
use crate::files;
use crate::settings::DatasetKeys;

/// One demonstration, T control steps.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstration {
    /// Name of the target object (a scene body).
    pub target: String,
    /// The path mode of a scripted demo (`direct`, `wide`, ...); `None` for recorded ones.
    pub mode: Option<String>,
    /// (T, 3) end-effector positions (m).
    pub ee_position: Vec<Vec3>,
    /// (T,) gripper openings (m).
    pub gripper_opening: Vec<f64>,
    /// (T, D_obj) the scene objects' states ([`super::Observation::objects`]).
    pub objects: Vec<Vec<f64>>,
    /// (T, D_a) actions ([`super::Action`]): end-effector position target (m), gripper command
    /// (−1 open, +1 closed), and the wrist angle (rad) where the scene has one.
    pub actions: Vec<super::Action>,
    /// The goal observation the learned methods are conditioned on in training (D_o), where
    /// the task builds it (the kitchen: the authors' masked goal); `None`: the demo's final
    /// observation (`crate::learning::data::goal`). Not stored in the dataset: the task fills
    /// it in when it reads one.
    pub goal: Option<Vec<f64>>,
}

impl Demonstration {
    /// A recording of no steps yet, reaching for `target` (with the scripted `mode`, if any).
    pub fn empty(target: &str, mode: Option<&str>) -> Self {
        Self {
            target: target.to_string(),
            mode: mode.map(str::to_string),
            ee_position: Vec::new(),
            gripper_opening: Vec::new(),
            objects: Vec::new(),
            actions: Vec::new(),
            goal: None,
        }
    }

    /// T, the number of control steps.
    pub fn steps(&self) -> usize {
        self.actions.len()
    }

    /// Appends what environment `env` of a batch observes and the action it is about to take.
    pub fn push(&mut self, observation: &super::Observation, env: usize, action: super::Action) {
        self.ee_position.push(observation.ee_position[env]);
        self.gripper_opening.push(observation.gripper_opening[env]);
        self.objects.push(observation.objects[env].clone());
        self.actions.push(action);
    }
}

/// A whole file: demos in order (`demo_0`, `demo_1`, ...) and the environment's description.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub demos: Vec<Demonstration>,
    /// `data.attrs["env_args"]`: scene and controller settings; `Null` if the file has none.
    pub env_args: serde_json::Value,
}

/// Writes `dataset` to `path` (robomimic's key names, [`DatasetKeys::default`]), through a
/// temporary file renamed into place; refuses non-finite values, naming demo and key.
pub fn write(path: &Path, dataset: &Dataset) -> Result<(), EngineError> {
    let keys = DatasetKeys::default();
    let mut masks: BTreeMap<&str, Vec<usize>> = BTreeMap::new();
    for (index, demo) in dataset.demos.iter().enumerate() {
        masks.entry(&demo.target).or_default().push(index);
    }
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        files::create_dir_all(parent).map_err(|source| EngineError::Io {
            path: parent.to_path_buf(),
            source,
        })?;
    }
    let temporary = files::temporary_path(path);
    let env_args = dataset.env_args.to_string();
    with_python("dataset_hdf5.write_dataset", |py| {
        let demos = PyList::empty(py);
        for demo in &dataset.demos {
            let obs = PyDict::new(py);
            obs.set_item(&keys.ee_position, arrays::matrix(py, &demo.ee_position)?)?;
            let opening: Vec<[f64; 1]> = demo.gripper_opening.iter().map(|&g| [g]).collect();
            obs.set_item(&keys.gripper_opening, arrays::matrix(py, &opening)?)?;
            obs.set_item(&keys.objects, object_matrix(py, &demo.objects)?)?;
            let attrs = PyDict::new(py);
            attrs.set_item(&keys.target_attribute, &demo.target)?;
            if let Some(mode) = &demo.mode {
                attrs.set_item("mode", mode)?;
            }
            let entry = PyDict::new(py);
            entry.set_item("obs", obs)?;
            entry.set_item("actions", object_matrix(py, &demo.actions)?)?;
            entry.set_item("attrs", attrs)?;
            demos.append(entry)?;
        }
        import(py, "dataset_hdf5")?.call_method1(
            "write_dataset",
            (
                path.to_string_lossy().as_ref(),
                demos,
                env_args,
                masks,
                temporary.to_string_lossy().as_ref(),
            ),
        )?;
        Ok(())
    })
}

/// Reads every demo of a robomimic-layout file, finding each quantity where `keys` says.
pub fn read(path: &Path, keys: &DatasetKeys) -> Result<Dataset, EngineError> {
    let call = "dataset_hdf5.read_dataset";
    let (raw, env_args) = with_python(call, |py| {
        let obs_keys = PyDict::new(py);
        obs_keys.set_item("ee_position", (&keys.ee_position, 3))?;
        obs_keys.set_item("gripper_opening", (&keys.gripper_opening, 1))?;
        obs_keys.set_item("objects", (&keys.objects, None::<usize>))?;
        let result = import(py, "dataset_hdf5")?.call_method1(
            "read_dataset",
            (
                path.to_string_lossy().as_ref(),
                obs_keys,
                (&keys.actions, None::<usize>),
                &keys.target_attribute,
                keys.target_masks.clone(),
            ),
        )?;
        let mut demos = Vec::new();
        for item in result.get_item(0)?.try_iter()? {
            let item = item?;
            let obs = item.get_item("obs")?;
            demos.push(RawDemo {
                target: item.get_item("target")?.extract()?,
                mode: item.get_item("mode")?.extract()?,
                ee_position: Array::extract(&obs.get_item("ee_position")?)?,
                gripper_opening: Array::extract(&obs.get_item("gripper_opening")?)?,
                objects: Array::extract(&obs.get_item("objects")?)?,
                actions: Array::extract(&item.get_item("actions")?)?,
            });
        }
        let env_args: Option<String> = result.get_item(1)?.extract()?;
        Ok((demos, env_args))
    })?;
    let env_args = match env_args {
        None => serde_json::Value::Null,
        Some(text) => serde_json::from_str(&text).map_err(|error| EngineError::Input {
            call: call.to_string(),
            message: format!(
                "{}: data.attrs[\"env_args\"] is not JSON: {error}",
                path.display()
            ),
        })?,
    };
    let demos = raw
        .into_iter()
        .map(|demo| demo.convert(call))
        .collect::<Result<_, _>>()?;
    Ok(Dataset { demos, env_args })
}

/// A demo as numpy handed it over, before the shape checks.
struct RawDemo {
    target: String,
    mode: Option<String>,
    ee_position: Array,
    gripper_opening: Array,
    objects: Array,
    actions: Array,
}

impl RawDemo {
    fn convert(self, call: &str) -> Result<Demonstration, EngineError> {
        let steps = self.actions.shape.first().copied().unwrap_or(0);
        let width = self.objects.shape.get(1).copied().unwrap_or(0);
        let objects = self.objects.expect(call, &[steps, width])?;
        let action_dim = self.actions.shape.get(1).copied().unwrap_or(0);
        if ![super::ACTION_DIM, super::ACTION_DIM + 1].contains(&action_dim) {
            return Err(EngineError::Input {
                call: call.to_string(),
                message: format!(
                    "demo for {:?}: actions have {action_dim} columns; an action is the \
                     end-effector position, the gripper command and possibly a wrist angle \
                     (4 or 5)",
                    self.target
                ),
            });
        }
        let actions = self.actions.expect(call, &[steps, action_dim])?;
        Ok(Demonstration {
            target: self.target,
            mode: self.mode,
            ee_position: self.ee_position.expect_rows(call, steps)?,
            gripper_opening: self.gripper_opening.expect(call, &[steps, 1])?,
            objects: match width {
                0 => vec![Vec::new(); steps],
                _ => objects.chunks(width).map(<[f64]>::to_vec).collect(),
            },
            actions: actions.chunks(action_dim).map(<[f64]>::to_vec).collect(),
            goal: None,
        })
    }
}

/// `(T, D)` rows as a float64 numpy matrix (`(T, 0)` when there are no objects or actions).
fn object_matrix<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let width = rows.first().map_or(0, Vec::len);
    let flat: Vec<f64> = rows.iter().flatten().copied().collect();
    arrays::reshaped(py, &flat, &[rows.len(), width])
}

/// The constants of `mujoco_sim.SceneSim`'s task-space controller, for a dataset's
/// `env_args`.
pub fn controller_settings() -> Result<serde_json::Value, EngineError> {
    with_python("mujoco_sim.SceneSim (controller constants)", |py| {
        let class = import(py, "mujoco_sim")?.getattr("SceneSim")?;
        let mut settings = serde_json::Map::new();
        settings.insert(
            "kind".into(),
            "end-effector position, damped least squares, gripper held down".into(),
        );
        for (key, attribute) in [
            ("max_step_m", "MAX_STEP"),
            ("rotation_weight", "ROT_WEIGHT"),
            ("damping", "DAMPING"),
            ("null_space_gain", "NULL_GAIN"),
            ("joint_limit_margin_rad", "LIMIT_MARGIN"),
        ] {
            let value: f64 = class.getattr(attribute)?.extract()?;
            settings.insert(key.into(), value.into());
        }
        Ok(serde_json::Value::Object(settings))
    })
}
