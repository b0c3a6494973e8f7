//! Do Drake and MuJoCo see the same arm? End-effector position and translational Jacobian
//! compared at seeded random configurations within the joint limits.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::engine::{ARM_JOINTS, DrakeArm, EngineError, Joints, MujocoSim};

/// Largest deviations between the two engines over `configurations` random configurations.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EngineAgreement {
    pub configurations: usize,
    /// max ‖p_Drake − p_MuJoCo‖_∞ (m).
    pub max_position_error: f64,
    /// max |J_Drake − J_MuJoCo| over all entries (m/rad).
    pub max_jacobian_error: f64,
}

impl EngineAgreement {
    /// The larger of the two deviations.
    pub fn worst(&self) -> f64 {
        self.max_position_error.max(self.max_jacobian_error)
    }
}

/// `count` configurations drawn uniformly within `[lower, upper]`.
pub fn random_configurations(
    lower: &Joints,
    upper: &Joints,
    count: usize,
    rng: &mut impl Rng,
) -> Vec<Joints> {
    (0..count)
        .map(|_| std::array::from_fn(|joint| rng.random_range(lower[joint]..=upper[joint])))
        .collect()
}

/// Compares FK and Jacobians of the two engines at `count` configurations drawn with `seed`.
pub fn compare_engines(
    drake: &DrakeArm,
    mujoco: &MujocoSim,
    count: usize,
    seed: u64,
) -> Result<EngineAgreement, EngineError> {
    let (lower, upper) = drake.joint_limits()?;
    let configurations =
        random_configurations(&lower, &upper, count, &mut ChaCha8Rng::seed_from_u64(seed));
    let from_drake = drake.fk_jacobian(&configurations)?;
    let from_mujoco = mujoco.fk_jacobian(&configurations)?;
    let mut agreement = EngineAgreement {
        configurations: count,
        max_position_error: 0.0,
        max_jacobian_error: 0.0,
    };
    for (d, m) in from_drake.iter().zip(&from_mujoco) {
        for axis in 0..3 {
            let position = (d.position[axis] - m.position[axis]).abs();
            agreement.max_position_error = agreement.max_position_error.max(position);
            for joint in 0..ARM_JOINTS {
                let entry = (d.jacobian[axis][joint] - m.jacobian[axis][joint]).abs();
                agreement.max_jacobian_error = agreement.max_jacobian_error.max(entry);
            }
        }
    }
    Ok(agreement)
}

/// The largest deviation (m) between the engines' positions of every geom of every object
/// body of `scene` (a named body with a hinge, slide or free joint, the robot's own joints
/// aside), each hinge or slide at 5 positions across its range (±0.5 without one): the
/// objects' handle frames, as `legible scene check` compares them. 0 without objects.
pub fn compare_handles(
    scene: &std::path::Path,
    drake: &DrakeArm,
    mujoco: &MujocoSim,
) -> Result<f64, EngineError> {
    use crate::engine::mjcf::{JointKind, ROBOT_PARTS, jointed_bodies};
    let robot_joint = |joint: &Option<String>| {
        joint
            .as_deref()
            .is_some_and(|name| ROBOT_PARTS.contains(&("joint", name)))
    };
    let mut worst: f64 = 0.0;
    for body in jointed_bodies(scene)? {
        if robot_joint(&body.joint) || body.kind == JointKind::Other {
            continue;
        }
        let positions: Vec<f64> = match (body.kind, body.range) {
            (JointKind::Free, _) => vec![0.0],
            (_, range) => {
                let [low, high] = range.unwrap_or([-0.5, 0.5]);
                (0..5)
                    .map(|i| low + (high - low) * i as f64 / 4.0)
                    .collect()
            }
        };
        for geom in &body.geoms {
            let from_drake = drake.handle_path(&body.name, geom, &positions)?;
            let from_mujoco = mujoco.handle_path(&body.name, geom, &positions)?;
            for (d, m) in from_drake.iter().zip(&from_mujoco) {
                for axis in 0..3 {
                    worst = worst.max((d[axis] - m[axis]).abs());
                }
            }
        }
    }
    Ok(worst)
}
