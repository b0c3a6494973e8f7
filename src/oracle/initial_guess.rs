//! The predictable motion, the optimizer's first iterate: the end effector on a straight line
//! at constant speed from its home position to G*, turned into joints by damped least squares
//! (each waypoint warm-started from the previous one, with a pull toward the home posture in
//! the null space so the hand keeps its home orientation).

use crate::engine::{ARM_JOINTS, DrakeArm, EngineError, Jacobian, Joints, Vec3};
use crate::legibility::straight_line_path;

/// Damping λ² of the least-squares step (m²): small, so the posture pull leaves no residual
/// (the residual of one step is about λ² (J Jᵀ)⁻¹ J p).
const DAMPING: f64 = 1e-10;
/// Gain of the null-space pull toward home.
const POSTURE_GAIN: f64 = 0.1;
const MAX_ITERATIONS: usize = 200;
/// IK succeeds when the end effector is this close to its waypoint (m).
pub const IK_TOLERANCE_M: f64 = 1e-9;

/// Solves IK for every point of `ee_path` from `start`; `None` if some point is unreachable
/// (IK does not reach [`IK_TOLERANCE_M`] within the joint limits).
pub fn inverse_kinematics(
    arm: &DrakeArm,
    start: Joints,
    ee_path: &[Vec3],
    (lower, upper): (&Joints, &Joints),
) -> Result<Option<Vec<Joints>>, EngineError> {
    let mut trajectory = Vec::with_capacity(ee_path.len());
    let mut q = start;
    for target in ee_path {
        let mut reached = false;
        for _ in 0..MAX_ITERATIONS {
            let kinematics = arm.fk_jacobian(&[q])?[0];
            let error: Vec3 = std::array::from_fn(|a| target[a] - kinematics.position[a]);
            if error.iter().all(|e| e.abs() <= IK_TOLERANCE_M) {
                reached = true;
                break;
            }
            let step = damped_least_squares(&kinematics.jacobian, &error, &start, &q);
            for joint in 0..ARM_JOINTS {
                q[joint] = (q[joint] + step[joint]).clamp(lower[joint], upper[joint]);
            }
        }
        if !reached {
            return Ok(None);
        }
        trajectory.push(q);
    }
    Ok(Some(trajectory))
}

/// The predictable trajectory: T + 1 waypoints from `home` to the IK of `goal`.
pub fn predictable_trajectory(
    arm: &DrakeArm,
    home: Joints,
    goal: Vec3,
    steps: usize,
    limits: (&Joints, &Joints),
) -> Result<Option<Vec<Joints>>, EngineError> {
    let start = arm.fk_jacobian(&[home])?[0].position;
    inverse_kinematics(arm, home, &straight_line_path(start, goal, steps), limits)
}

/// Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e + (I − J⁺J) k (q_home − q), with J⁺ the damped pseudo-inverse.
fn damped_least_squares(jacobian: &Jacobian, error: &Vec3, home: &Joints, q: &Joints) -> Joints {
    let mut jjt = [[0.0; 3]; 3];
    for (r, row) in jjt.iter_mut().enumerate() {
        for (c, entry) in row.iter_mut().enumerate() {
            *entry = (0..ARM_JOINTS)
                .map(|j| jacobian[r][j] * jacobian[c][j])
                .sum::<f64>()
                + if r == c { DAMPING } else { 0.0 };
        }
    }
    let inverse = invert3(&jjt);
    // y = (J Jᵀ + λ²I)⁻¹ (e − J p) and Δq = p + Jᵀ y with p the posture pull: the same as the
    // formula above, computed without forming J⁺J.
    let pull: Joints = std::array::from_fn(|j| POSTURE_GAIN * (home[j] - q[j]));
    let residual: Vec3 = std::array::from_fn(|r| {
        error[r]
            - (0..ARM_JOINTS)
                .map(|j| jacobian[r][j] * pull[j])
                .sum::<f64>()
    });
    let y: Vec3 = std::array::from_fn(|r| (0..3).map(|c| inverse[r][c] * residual[c]).sum());
    std::array::from_fn(|j| pull[j] + (0..3).map(|r| jacobian[r][j] * y[r]).sum::<f64>())
}

/// The inverse of a symmetric positive-definite 3 × 3 matrix (adjugate / determinant).
fn invert3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let cofactor =
        |r0: usize, r1: usize, c0: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adjugate = [
        [
            cofactor(1, 2, 1, 2),
            -cofactor(0, 2, 1, 2),
            cofactor(0, 1, 1, 2),
        ],
        [
            -cofactor(1, 2, 0, 2),
            cofactor(0, 2, 0, 2),
            -cofactor(0, 1, 0, 2),
        ],
        [
            cofactor(1, 2, 0, 1),
            -cofactor(0, 2, 0, 1),
            cofactor(0, 1, 0, 1),
        ],
    ];
    let determinant =
        m[0][0] * adjugate[0][0] + m[0][1] * adjugate[1][0] + m[0][2] * adjugate[2][0];
    adjugate.map(|row| row.map(|entry| entry / determinant))
}

#[cfg(test)]
mod tests {
    use super::invert3;

    #[test]
    fn invert3_gives_the_inverse() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let inverse = invert3(&m);
        for r in 0..3 {
            for c in 0..3 {
                let product: f64 = (0..3).map(|k| m[r][k] * inverse[k][c]).sum();
                assert!((product - if r == c { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
    }
}
