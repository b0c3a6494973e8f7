//! MuJoCo's side of the bridge (`python/mujoco_sim.py`): N environments of one scene stepped
//! together, one call per control step for the whole batch.
//!
//! The controller lives on the Python side next to the physics: each control step (20 Hz by
//! default) turns an end-effector position target into joint targets by damped least squares
//! and runs the physics steps (500 Hz) in between. Gripper commands follow robomimic: −1 open,
//! +1 closed.

use std::path::Path;

use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::arrays::{self, Array};
use super::drake::{EndEffectorKinematics, call_handle_path, read_kinematics};
use super::interpreter::{import, with_python};
use super::{ACTION_DIM, Action, EngineError, GRIPPER, Joints, Vec3, WRIST, mjcf};

/// The Python class behind [`MujocoSim`], as calls are named in errors.
pub const SIM: &str = "mujoco_sim.SceneSim";

/// A batch of N MuJoCo environments.
pub struct MujocoSim {
    sim: Py<PyAny>,
    environments: usize,
    /// Width of each scene object's state, in the order the objects were named.
    object_widths: Vec<usize>,
    /// Width of each scene object's pose ([`Observation::object_poses`]).
    object_pose_widths: Vec<usize>,
    /// D_a ([`Self::action_dim`]).
    action_dim: usize,
}

/// What every environment shows after a reset or a step; each field has N entries.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// End-effector (`ee` body) position (m).
    pub ee_position: Vec<Vec3>,
    /// Distance between the fingers (m).
    pub gripper_opening: Vec<f64>,
    /// The task's scene objects' states, concatenated in the order they were named
    /// (`(N, D_obj)`): a free body's centre (3, m), a hinge's or slide's position (1, rad or m).
    pub objects: Vec<Vec<f64>>,
    /// The same objects' full poses, per environment one row per object (`(N, objects, 7 or
    /// 1)`): a free body's centre (m) and orientation as a unit quaternion (w, x, y, z), a
    /// hinge's or slide's position; what a replay needs, not what a policy observes.
    pub object_poses: Vec<Vec<Vec<f64>>>,
    /// Arm joint angles (rad).
    pub arm_joints: Vec<Joints>,
    /// Simulation time (s).
    pub time: Vec<f64>,
}

/// One geom of the scene in the world frame, for drawing it to scale.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneGeometry {
    pub name: String,
    /// MuJoCo's geom type: `box`, `capsule`, `sphere`, `cylinder`, `plane`, ...
    pub kind: String,
    /// MuJoCo's `size`: half-extents for a box, (radius, half-length) for a capsule.
    pub size: Vec3,
    /// Centre (m).
    pub position: Vec3,
    /// world_from_geom rotation, row-major.
    pub rotation: [[f64; 3]; 3],
    /// Whether it collides (contype or conaffinity non-zero).
    pub collides: bool,
}

/// One object the simulator observes: a body of the scene and the joints whose positions
/// are its state (D4RL's `OBS_ELEMENT_INDICES`); none: the body's own state (its position if
/// its first joint is free, else that joint's position). `SceneSim`'s objects.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneObject {
    pub body: String,
    pub joints: Vec<String>,
}

impl SceneObject {
    /// Bodies observed by their own state.
    pub fn bodies(names: &[String]) -> Vec<Self> {
        names
            .iter()
            .map(|name| Self {
                body: name.clone(),
                joints: Vec::new(),
            })
            .collect()
    }
}

impl MujocoSim {
    /// Validates the MJCF and loads `environments` copies of it, controlled at `control_hz`,
    /// observing `objects` (a task's scene objects, in its order), the free ones jittered by
    /// up to ±`jitter_m` in x and y at each reset.
    pub fn load(
        scene: &Path,
        objects: &[SceneObject],
        environments: usize,
        control_hz: f64,
        jitter_m: f64,
    ) -> Result<Self, EngineError> {
        mjcf::validate(scene)?;
        let path = scene.to_string_lossy().into_owned();
        let objects: Vec<(String, Vec<String>)> = objects
            .iter()
            .map(|object| (object.body.clone(), object.joints.clone()))
            .collect();
        with_python(SIM, |py| {
            let sim = import(py, "mujoco_sim")?.call_method1(
                "SceneSim",
                (path, environments, control_hz, objects, jitter_m),
            )?;
            let object_widths = sim.call_method0("object_widths")?.extract()?;
            let object_pose_widths = sim.call_method0("object_pose_widths")?.extract()?;
            let action_dim = sim.call_method0("action_dim")?.extract()?;
            Ok(Self {
                sim: sim.unbind(),
                environments,
                object_widths,
                object_pose_widths,
                action_dim,
            })
        })
    }

    /// The width of each object's state, in the order the objects were named.
    pub fn object_widths(&self) -> &[usize] {
        &self.object_widths
    }

    /// N, the number of environments.
    pub fn environments(&self) -> usize {
        self.environments
    }

    /// Resets every environment to the home keyframe, free objects jittered by each one's seed.
    pub fn reset(&self, seeds: &[u64]) -> Result<Observation, EngineError> {
        self.check_batch("reset", seeds.len())?;
        self.call_observing("reset", |py| {
            Ok((seeds.to_vec(),).into_pyobject(py)?.into_any())
        })
    }

    /// D_a of the scene's actions: 4 (end-effector position, gripper), 5 where the scene's
    /// controller has the `wrist` mode (`SceneSim.action_dim`).
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// One control step: each environment's action (`N` actions of [`Self::action_dim`]
    /// numbers: end-effector target, gripper command, and the wrist angle where the scene has
    /// one).
    pub fn step(&self, actions: &[Action]) -> Result<Observation, EngineError> {
        self.check_batch("step", actions.len())?;
        if let Some(action) = actions.iter().find(|a| a.len() != self.action_dim) {
            return Err(EngineError::Input {
                call: format!("{SIM}.step"),
                message: format!(
                    "an action of {} numbers, where this scene's have {} (end-effector \
                     position, gripper{})",
                    action.len(),
                    self.action_dim,
                    if self.action_dim > ACTION_DIM {
                        ", wrist"
                    } else {
                        ""
                    }
                ),
            });
        }
        let targets: Vec<Vec3> = actions.iter().map(|a| [a[0], a[1], a[2]]).collect();
        let grippers: Vec<f64> = actions.iter().map(|a| a[GRIPPER]).collect();
        let wrists: Option<Vec<f64>> =
            (self.action_dim > ACTION_DIM).then(|| actions.iter().map(|a| a[WRIST]).collect());
        self.call_observing("step", |py| {
            let targets = arrays::matrix(py, &targets)?;
            let grippers = arrays::vector(py, &grippers);
            Ok(match &wrists {
                Some(wrists) => (targets, grippers, arrays::vector(py, wrists))
                    .into_pyobject(py)?
                    .into_any(),
                None => (targets, grippers).into_pyobject(py)?.into_any(),
            })
        })
    }

    /// One control step toward joint targets `(N, 7)` (a planned trajectory) moving at
    /// `qd_targets` `(N, 7)` rad/s (the servos follow position and velocity; see
    /// `SceneSim.step_joints`), with gripper commands `(N,)`.
    pub fn step_joints(
        &self,
        q_targets: &[Joints],
        qd_targets: &[Joints],
        gripper: &[f64],
    ) -> Result<Observation, EngineError> {
        self.check_batch("step_joints", q_targets.len())?;
        self.check_batch("step_joints", qd_targets.len())?;
        self.check_batch("step_joints", gripper.len())?;
        self.call_observing("step_joints", |py| {
            Ok((
                arrays::matrix(py, q_targets)?,
                arrays::vector(py, gripper),
                arrays::matrix(py, qd_targets)?,
            )
                .into_pyobject(py)?
                .into_any())
        })
    }

    /// The current observation, without stepping.
    pub fn observe(&self) -> Result<Observation, EngineError> {
        self.call_observing("observe", |py| {
            Ok(pyo3::types::PyTuple::empty(py).into_any())
        })
    }

    /// MuJoCo's FK and Jacobian of the `ee` body at each configuration of `q` `(N, 7)` (on a
    /// scratch state: the environments are untouched). The counterpart of
    /// [`super::DrakeArm::fk_jacobian`].
    pub fn fk_jacobian(&self, q: &[Joints]) -> Result<Vec<EndEffectorKinematics>, EngineError> {
        let call = &format!("{SIM}.fk_jacobian");
        let [position, jacobian] = with_python(call, |py| {
            let sim = self.sim.bind(py);
            Array::unpack(&sim.call_method1("fk_jacobian", (arrays::matrix(py, q)?,))?)
        })?;
        read_kinematics(call, position, jacobian, q.len())
    }

    /// Every geom at configuration `q` (the objects at their keyframe poses), world frame.
    pub fn scene_geometry(&self, q: &Joints) -> Result<Vec<SceneGeometry>, EngineError> {
        let call = &format!("{SIM}.scene_geometry");
        let rows = with_python(call, |py| {
            let list = self
                .sim
                .bind(py)
                .call_method1("scene_geometry", (arrays::vector(py, q),))?;
            let mut rows = Vec::new();
            for item in list.try_iter()? {
                let item = item?;
                let field = |key: &str| item.get_item(key);
                rows.push((
                    field("name")?.extract::<String>()?,
                    field("type")?.extract::<String>()?,
                    Array::extract(&field("size")?)?,
                    Array::extract(&field("pos")?)?,
                    Array::extract(&field("mat")?)?,
                    field("collides")?.extract::<bool>()?,
                ));
            }
            Ok(rows)
        })?;
        rows.into_iter()
            .map(|(name, kind, size, position, rotation, collides)| {
                let rotation: [f64; 9] = rotation.expect_vector(call)?;
                Ok(SceneGeometry {
                    name,
                    kind,
                    size: size.expect_vector(call)?,
                    position: position.expect_vector(call)?,
                    rotation: std::array::from_fn(|row| {
                        std::array::from_fn(|col| rotation[row * 3 + col])
                    }),
                    collides,
                })
            })
            .collect()
    }

    /// Where geom `handle` of object `object` lies with the object's joint at each of
    /// `positions` (rad or m), the rest of the scene at the home keyframe: world centres (m).
    pub fn handle_path(
        &self,
        object: &str,
        handle: &str,
        positions: &[f64],
    ) -> Result<Vec<Vec3>, EngineError> {
        let call = format!("{SIM}.handle_path");
        call_handle_path(&self.sim, &call, object, handle, positions)
    }

    /// Where the geom `handle` sits from the origin of the free body `object` at home, in
    /// world axes (m; `SceneSim.handle_offset`).
    pub fn handle_offset(&self, object: &str, handle: &str) -> Result<Vec3, EngineError> {
        let call = format!("{SIM}.handle_offset");
        let offset = with_python(&call, |py| {
            let offset = self
                .sim
                .bind(py)
                .call_method1("handle_offset", (object, handle))?;
            Array::extract(&offset)
        })?
        .expect(&call, &[3])?;
        Ok([offset[0], offset[1], offset[2]])
    }

    /// MuJoCo's distance (m, negative when penetrating, at most 10) of each geom pair "a|b"
    /// (as [`super::DrakeArm::pair_names`] names them) at each configuration, the rest of the
    /// scene at the home keyframe: row-major (N, P).
    pub fn pair_distances(&self, q: &[Joints], pairs: &[String]) -> Result<Vec<f64>, EngineError> {
        let call = format!("{SIM}.pair_distances");
        let distances = with_python(&call, |py| {
            Array::extract(
                &self
                    .sim
                    .bind(py)
                    .call_method1("pair_distances", (arrays::matrix(py, q)?, pairs.to_vec()))?,
            )
        })?;
        distances.expect(&call, &[q.len(), pairs.len()])
    }

    /// MuJoCo's facts about the task's objects, `objects_json` naming them (the JSON in and
    /// out is `SceneSim.task_facts`'s, read by [`crate::scene::fitness`]).
    pub fn task_facts(&self, objects_json: &str) -> Result<String, EngineError> {
        let call = format!("{SIM}.task_facts");
        with_python(&call, |py| {
            self.sim
                .bind(py)
                .call_method1("task_facts", (objects_json,))?
                .extract::<String>()
        })
    }

    fn check_batch(&self, call: &str, length: usize) -> Result<(), EngineError> {
        if length == self.environments {
            Ok(())
        } else {
            Err(EngineError::Input {
                call: format!("{SIM}.{call}"),
                message: format!("{length} entries for {} environments", self.environments),
            })
        }
    }

    /// Calls `method` with the arguments `arguments` builds and reads the observation dict it
    /// returns.
    fn call_observing(
        &self,
        method: &str,
        arguments: impl for<'py> FnOnce(Python<'py>) -> PyResult<Bound<'py, PyAny>>,
    ) -> Result<Observation, EngineError> {
        let call = format!("{SIM}.{method}");
        let fields = with_python(&call, |py| {
            let arguments = arguments(py)?;
            let arguments = arguments.cast_into::<pyo3::types::PyTuple>()?;
            let observation = self.sim.bind(py).call_method1(method, arguments)?;
            let observation = observation.cast_into::<PyDict>()?;
            let field = |key: &str| -> PyResult<Array> {
                let value = observation.get_item(key)?.ok_or_else(|| {
                    pyo3::exceptions::PyKeyError::new_err(format!("observation has no {key:?}"))
                })?;
                Array::extract(&value)
            };
            Ok([
                field("ee_pos")?,
                field("gripper_opening")?,
                field("objects")?,
                field("object_poses")?,
                field("qpos_arm")?,
                field("time")?,
            ])
        })?;
        let n = self.environments;
        let [ee, gripper, objects, poses, joints, time] = fields;
        let width: usize = self.object_widths.iter().sum();
        let objects = objects.expect(&call, &[n, width])?;
        let pose_width: usize = self.object_pose_widths.iter().sum();
        let poses = poses.expect(&call, &[n, pose_width])?;
        let object_poses = (0..n)
            .map(|env| {
                let mut at = env * pose_width;
                self.object_pose_widths
                    .iter()
                    .map(|&width| {
                        at += width;
                        poses[at - width..at].to_vec()
                    })
                    .collect()
            })
            .collect();
        Ok(Observation {
            ee_position: ee.expect_rows(&call, n)?,
            gripper_opening: gripper.expect(&call, &[n])?,
            objects: match width {
                0 => vec![Vec::new(); n],
                _ => objects.chunks(width).map(<[f64]>::to_vec).collect(),
            },
            object_poses,
            arm_joints: joints.expect_rows(&call, n)?,
            time: time.expect(&call, &[n])?,
        })
    }
}
