//! Do Drake and MuJoCo see the same arm and scene? End-effector position and translational
//! Jacobian, and the signed distances between the arm and the scene's static geometry, compared
//! at seeded random configurations within the joint limits; the objects' geoms along their
//! joints.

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

/// `count` configurations within Drake's joint limits, drawn with `seed`: the same for every
/// comparison of one check.
fn seeded_configurations(
    drake: &DrakeArm,
    count: usize,
    seed: u64,
) -> Result<Vec<Joints>, EngineError> {
    let (lower, upper) = drake.joint_limits()?;
    Ok(random_configurations(
        &lower,
        &upper,
        count,
        &mut ChaCha8Rng::seed_from_u64(seed),
    ))
}

/// Signed distances (Drake's, as the oracle uses them) against MuJoCo's `mj_geomDistance`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DistanceAgreement {
    /// Arm–scene pairs (pairs × configurations) compared: those MuJoCo finds apart by less
    /// than [`NEAR_PAIRS`], where the oracle's constraints act.
    pub compared: usize,
    /// max |φ_Drake − φ_MuJoCo| over them (m).
    pub max_distance_error: f64,
}

/// Pairs farther apart than this (m) are not compared: SceneGraph answers curved pairs by GJK,
/// whose error grows with the distance (2 mm at 1.15 m measured on Franka Kitchen), and no
/// constraint reads them. Penetrating pairs are not compared either: MuJoCo does not return the
/// least separating translation of a capsule deep in a box (python/test_drake_kinematics.py
/// checks those by the separating axis theorem).
pub const NEAR_PAIRS: f64 = 0.1;

/// Compares the signed distances of `drake` (loaded without objects: the arm against the world
/// and the bodies welded to it) with MuJoCo's at `count` configurations drawn with `seed`.
pub fn compare_distances(
    drake: &DrakeArm,
    mujoco: &MujocoSim,
    count: usize,
    seed: u64,
) -> Result<DistanceAgreement, EngineError> {
    let configurations = seeded_configurations(drake, count, seed)?;
    let from_drake = drake.signed_distances(&configurations)?;
    let from_mujoco = mujoco.pair_distances(&configurations, drake.pair_names())?;
    let mut agreement = DistanceAgreement {
        compared: 0,
        max_distance_error: 0.0,
    };
    for (d, m) in from_drake.distance.iter().zip(&from_mujoco) {
        if *m > 0.0 && *m < NEAR_PAIRS {
            agreement.compared += 1;
            agreement.max_distance_error = agreement.max_distance_error.max((d - m).abs());
        }
    }
    Ok(agreement)
}

/// Compares FK and Jacobians of the two engines at `count` configurations drawn with `seed`.
pub fn compare_engines(
    drake: &DrakeArm,
    mujoco: &MujocoSim,
    count: usize,
    seed: u64,
) -> Result<EngineAgreement, EngineError> {
    let configurations = seeded_configurations(drake, count, seed)?;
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
