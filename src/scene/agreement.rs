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
