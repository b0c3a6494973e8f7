//! The legible-reach problem over a joint trajectory ξ = (q_0, …, q_T), q_0 fixed at home,
//! evaluated with Drake's kinematics and signed distances:
//!
//! ```text
//! maximize   legibility[x(ξ)]                       (Dragan & Srinivasa 2013, Eq. 1)
//! subject to C[x(ξ)] ≤ β                            predictability budget
//!            x(q_T) = G*                            end effector at the target's pre-grasp pose
//!            lower ≤ q_t ≤ upper                    joint limits
//!            φ_k(q_t) ≥ margin                      every collision pair k, every waypoint t
//! ```
//!
//! with x(q) the end-effector position. [`Evaluation`] holds every value and gradient one
//! iteration needs, from one batched FK call and one batched signed-distance call.

use std::sync::Arc;

use crate::engine::{ARM_JOINTS, DrakeArm, EngineError, Jacobian, Joints, SignedDistances, Vec3};
use crate::legibility::{
    ObserverModel, chain_through_jacobians, legibility, legibility_gradient, predictability_cost,
    predictability_cost_gradient,
};

/// The problem's data: the arm, the goals, the observer and the budget.
#[derive(Clone)]
pub struct LegibleReach {
    pub arm: Arc<DrakeArm>,
    /// Goals in end-effector space (pre-grasp poses), `goals[target]` is G*.
    pub goals: Vec<Vec3>,
    pub target: usize,
    pub observer: ObserverModel,
    /// Time between waypoints (s).
    pub dt_secs: f64,
    /// β (m²/s).
    pub budget: f64,
    pub lower: Joints,
    pub upper: Joints,
    pub collision_margin_m: f64,
}

/// Values and gradients at one trajectory; gradients are with respect to every waypoint,
/// (T + 1) × 7 (row 0 is then ignored: q_0 is fixed).
pub struct Evaluation {
    pub ee_path: Vec<Vec3>,
    pub legibility: f64,
    pub legibility_gradient: Vec<Joints>,
    /// C[ξ] (m²/s) and ∂C/∂q.
    pub cost: f64,
    pub cost_gradient: Vec<Joints>,
    /// x(q_T) − G* (m) and ∂x(q_T)/∂q_T (3 × 7).
    pub endpoint_error: Vec3,
    pub endpoint_jacobian: Jacobian,
    /// φ, n and ∂φ/∂q of every pair at every waypoint, `(T + 1, P)`.
    pub distances: SignedDistances,
}

/// Worst violation of each constraint kind; all zero means feasible.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Violations {
    /// max(0, C − β) (m²/s).
    pub budget: f64,
    /// ‖x(q_T) − G*‖_∞ (m).
    pub endpoint_m: f64,
    /// max over waypoints and joints of the distance outside the limits (rad).
    pub joint_limits_rad: f64,
    /// max(0, margin − φ) over pairs and waypoints (m).
    pub collision_m: f64,
}

impl Violations {
    pub fn worst(&self) -> f64 {
        self.budget
            .max(self.endpoint_m)
            .max(self.joint_limits_rad)
            .max(self.collision_m)
    }

    /// The ℓ1-style sum used in the merit function.
    pub fn total(&self) -> f64 {
        self.budget + self.endpoint_m + self.joint_limits_rad + self.collision_m
    }
}

impl LegibleReach {
    /// Evaluates `trajectory` (T + 1 waypoints): two batched Drake calls.
    pub fn evaluate(&self, trajectory: &[Joints]) -> Result<Evaluation, EngineError> {
        let kinematics = self.arm.fk_jacobian(trajectory)?;
        let distances = self.arm.signed_distances(trajectory)?;
        let ee_path: Vec<Vec3> = kinematics.iter().map(|k| k.position).collect();
        let jacobians: Vec<Jacobian> = kinematics.iter().map(|k| k.jacobian).collect();
        let legibility_ee = legibility_gradient(
            &self.observer,
            &self.goals,
            self.target,
            &ee_path,
            self.dt_secs,
        );
        let cost_ee = predictability_cost_gradient(&ee_path, self.dt_secs);
        let last = *kinematics.last().expect("a trajectory has waypoints");
        let goal = self.goals[self.target];
        Ok(Evaluation {
            legibility: legibility(
                &self.observer,
                &self.goals,
                self.target,
                &ee_path,
                self.dt_secs,
            ),
            legibility_gradient: chain_through_jacobians(&legibility_ee, &jacobians),
            cost: predictability_cost(&ee_path, self.dt_secs),
            cost_gradient: chain_through_jacobians(&cost_ee, &jacobians),
            endpoint_error: std::array::from_fn(|axis| last.position[axis] - goal[axis]),
            endpoint_jacobian: last.jacobian,
            ee_path,
            distances,
        })
    }

    /// The constraint violations of an evaluated trajectory.
    pub fn violations(&self, trajectory: &[Joints], evaluation: &Evaluation) -> Violations {
        let joint_limits_rad = trajectory
            .iter()
            .flat_map(|q| {
                (0..ARM_JOINTS).map(move |j| (self.lower[j] - q[j]).max(q[j] - self.upper[j]))
            })
            .fold(0.0, f64::max);
        let collision_m = evaluation
            .distances
            .distance
            .iter()
            .map(|phi| self.collision_margin_m - phi)
            .fold(0.0, f64::max);
        Violations {
            budget: (evaluation.cost - self.budget).max(0.0),
            endpoint_m: evaluation
                .endpoint_error
                .iter()
                .map(|e| e.abs())
                .fold(0.0, f64::max),
            joint_limits_rad,
            collision_m,
        }
    }
}
