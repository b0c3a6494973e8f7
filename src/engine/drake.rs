//! Drake's side of the bridge (`python/drake_kinematics.py`): forward kinematics of the
//! end-effector frame `ee`, its translational Jacobian, and signed distances between the arm's
//! collision geometry and the world, each for a batch of configurations per call.

use std::path::Path;

use pyo3::prelude::*;

use super::arrays::{self, Array, into_rows};
use super::interpreter::{import, with_python};
use super::{ARM_JOINTS, EngineError, Jacobian, Joints, Vec3, mjcf};

/// A scene loaded into a Drake `MultibodyPlant` with its `SceneGraph`.
pub struct DrakeArm {
    arm: Py<PyAny>,
    pair_names: Vec<String>,
}

/// End-effector position and translational Jacobian at one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndEffectorKinematics {
    /// `ee` frame origin in the world frame (m).
    pub position: Vec3,
    /// ∂position/∂q, 3×7.
    pub jacobian: Jacobian,
}

/// Signed distances of every collision pair at each of N configurations; row-major `(N, P)`.
#[derive(Debug, Clone, PartialEq)]
pub struct SignedDistances {
    /// P, the number of pairs (the order of [`DrakeArm::pair_names`]).
    pub pairs: usize,
    /// φ (m), negative when penetrating; `(N·P)`.
    pub distance: Vec<f64>,
    /// Unit witness normal from the world geometry to the arm geometry; `(N·P)`.
    pub normal: Vec<Vec3>,
    /// ∂φ/∂q = nᵀ J_witness(q); `(N·P)`.
    pub gradient: Vec<Joints>,
}

impl SignedDistances {
    /// The smallest φ at configuration `index`, with its pair.
    pub fn closest(&self, index: usize) -> (usize, f64) {
        let row = &self.distance[index * self.pairs..(index + 1) * self.pairs];
        row.iter()
            .copied()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, f64::INFINITY))
    }
}

impl DrakeArm {
    /// Validates the MJCF (Drake would abort on some errors) and loads it into Drake; the
    /// bodies `objects` (a task's scene objects) join the world side of the collision pairs.
    pub fn load(scene: &Path, objects: &[String]) -> Result<Self, EngineError> {
        mjcf::validate(scene)?;
        let path = scene.to_string_lossy().into_owned();
        with_python("drake_kinematics.DrakeArm", |py| {
            let arguments = pyo3::types::PyDict::new(py);
            arguments.set_item("objects", objects.to_vec())?;
            let arm = import(py, "drake_kinematics")?
                .getattr("DrakeArm")?
                .call((path,), Some(&arguments))?;
            let pair_names: Vec<String> = arm.call_method0("collision_pairs")?.extract()?;
            Ok(Self {
                arm: arm.unbind(),
                pair_names,
            })
        })
    }

    /// Names `"arm_geometry|world_geometry"` of the collision pairs, in the order of
    /// [`SignedDistances`].
    pub fn pair_names(&self) -> &[String] {
        &self.pair_names
    }

    /// FK and Jacobian of the `ee` frame at each configuration of `q` `(N, 7)`.
    pub fn fk_jacobian(&self, q: &[Joints]) -> Result<Vec<EndEffectorKinematics>, EngineError> {
        let call = "drake_kinematics.DrakeArm.fk_jacobian";
        let [position, jacobian] = with_python(call, |py| {
            let arm = self.arm.bind(py);
            Array::unpack(&arm.call_method1("fk_jacobian", (arrays::matrix(py, q)?,))?)
        })?;
        read_kinematics(call, position, jacobian, q.len())
    }

    /// Signed distance, witness normal and gradient of every pair at each configuration of
    /// `q` `(N, 7)`.
    pub fn signed_distances(&self, q: &[Joints]) -> Result<SignedDistances, EngineError> {
        let call = "drake_kinematics.DrakeArm.signed_distances";
        let [distance, normal, gradient] = with_python(call, |py| {
            let arm = self.arm.bind(py);
            Array::unpack(&arm.call_method1("signed_distances", (arrays::matrix(py, q)?,))?)
        })?;
        let (n, pairs) = (q.len(), self.pair_names.len());
        Ok(SignedDistances {
            pairs,
            distance: distance.expect(call, &[n, pairs])?,
            normal: into_rows(normal.expect(call, &[n, pairs, 3])?),
            gradient: into_rows(gradient.expect(call, &[n, pairs, ARM_JOINTS])?),
        })
    }

    /// The scene's home configuration (its `home` keyframe).
    pub fn home(&self) -> Result<Joints, EngineError> {
        let call = "drake_kinematics.DrakeArm.home_q";
        with_python(call, |py| {
            Array::extract(&self.arm.bind(py).call_method0("home_q")?)
        })?
        .expect_vector(call)
    }

    /// The free objects' centres as the scene places them (m), in the order they were named.
    pub fn object_positions(&self) -> Result<Vec<Vec3>, EngineError> {
        let call = "drake_kinematics.DrakeArm.object_positions";
        let array = with_python(call, |py| {
            Array::extract(&self.arm.bind(py).call_method0("object_positions")?)
        })?;
        let rows = array.shape.first().copied().unwrap_or(0);
        array.expect_rows::<3>(call, rows)
    }

    /// Where geom `handle` of body `object` lies with the body's joint at each of
    /// `positions` (rad or m), the rest as loaded: world positions (m), the counterpart of
    /// `MujocoSim::handle_path`.
    pub fn handle_path(
        &self,
        object: &str,
        handle: &str,
        positions: &[f64],
    ) -> Result<Vec<Vec3>, EngineError> {
        call_handle_path(
            &self.arm,
            "drake_kinematics.DrakeArm.handle_path",
            object,
            handle,
            positions,
        )
    }

    /// Lower and upper joint limits (rad).
    pub fn joint_limits(&self) -> Result<(Joints, Joints), EngineError> {
        let call = "drake_kinematics.DrakeArm.joint_limits";
        let [lower, upper] = with_python(call, |py| {
            Array::unpack(&self.arm.bind(py).call_method0("joint_limits")?)
        })?;
        Ok((lower.expect_vector(call)?, upper.expect_vector(call)?))
    }
}

/// `engine.handle_path(object, handle, positions)` (both engines' Python classes have it, with
/// the same arguments) as `(K, 3)` world positions; `call` names it in errors.
pub(super) fn call_handle_path(
    engine: &Py<PyAny>,
    call: &str,
    object: &str,
    handle: &str,
    positions: &[f64],
) -> Result<Vec<Vec3>, EngineError> {
    let path = with_python(call, |py| {
        Array::extract(&engine.bind(py).call_method1(
            "handle_path",
            (object, handle, arrays::vector(py, positions)),
        )?)
    })?;
    path.expect_rows(call, positions.len())
}

/// `(N, 3)` positions and `(N, 3, 7)` Jacobians, as both engines return them.
pub(super) fn read_kinematics(
    call: &str,
    position: Array,
    jacobian: Array,
    n: usize,
) -> Result<Vec<EndEffectorKinematics>, EngineError> {
    let position: Vec<Vec3> = position.expect_rows(call, n)?;
    let jacobian: Vec<Joints> = into_rows(jacobian.expect(call, &[n, 3, ARM_JOINTS])?);
    Ok(position
        .into_iter()
        .zip(jacobian.chunks_exact(3))
        .map(|(position, rows)| EndEffectorKinematics {
            position,
            jacobian: [rows[0], rows[1], rows[2]],
        })
        .collect())
}
