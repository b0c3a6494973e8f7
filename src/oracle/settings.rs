//! The oracle's settings: one struct, a default for every field, a `validate` step.

use serde::{Deserialize, Serialize};

use super::qp::{FiniteDifference, QpBackend};
use crate::legibility::DEFAULT_RATIONALITY;

/// How the legible plan is posed and solved. Units in the names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OracleSettings {
    /// T, the number of steps of the joint trajectory (T + 1 waypoints, the first fixed).
    pub waypoints: usize,
    /// Duration of the reach (s); a waypoint every `duration_secs / waypoints`.
    pub duration_secs: f64,
    /// β / C[predictable]: how much longer than the straight path the plan may be (≥ 1).
    pub budget: f64,
    /// λ of the observer model (s/m²).
    pub observer_rationality: f64,
    /// Height of the pre-grasp pose above a block's centre (m): the goals G* and G⁻.
    pub pregrasp_height_m: f64,
    /// Clearance every collision pair must keep (m).
    pub collision_margin_m: f64,
    /// Pairs farther than this are left out of an iteration's QP (m).
    pub collision_window_m: f64,
    /// CHOMP's metric A = KᵀK on velocity or acceleration differences.
    pub metric: FiniteDifference,
    /// Inner QP solver.
    pub qp_solver: QpBackend,
    /// η at the first iteration; it shrinks after an accepted step and grows after a rejected one.
    pub initial_step_cost: f64,
    /// Largest change of one joint in one iteration (rad): keeps the linearization honest.
    pub max_joint_step_rad: f64,
    pub max_iterations: usize,
    /// Stop when the merit improved by less than this, relatively, over the last
    /// `optimizer::CONVERGENCE_WINDOW` accepted steps.
    pub relative_tolerance: f64,
    /// Weight of constraint violations in the merit −legibility + μ·violation.
    pub penalty: f64,
}

impl Default for OracleSettings {
    fn default() -> Self {
        Self {
            waypoints: 40,
            duration_secs: 2.0,
            budget: 1.5,
            observer_rationality: DEFAULT_RATIONALITY,
            pregrasp_height_m: 0.10,
            collision_margin_m: 0.01,
            collision_window_m: 0.10,
            metric: FiniteDifference::Acceleration,
            qp_solver: QpBackend::Clarabel,
            initial_step_cost: 100.0,
            max_joint_step_rad: 0.2,
            max_iterations: 200,
            relative_tolerance: 1e-5,
            penalty: 100.0,
        }
    }
}

/// A setting out of its range, named.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("oracle setting {key} = {value}: {requirement}")]
pub struct SettingError {
    pub key: &'static str,
    pub value: String,
    pub requirement: &'static str,
}

impl OracleSettings {
    pub fn validate(&self) -> Result<(), SettingError> {
        let positive = [
            ("duration_secs", self.duration_secs),
            ("observer_rationality", self.observer_rationality),
            ("collision_window_m", self.collision_window_m),
            ("initial_step_cost", self.initial_step_cost),
            ("max_joint_step_rad", self.max_joint_step_rad),
            ("relative_tolerance", self.relative_tolerance),
            ("penalty", self.penalty),
            ("budget", self.budget),
        ];
        for (key, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return Err(SettingError {
                    key,
                    value: value.to_string(),
                    requirement: "must be positive",
                });
            }
        }
        let counts = [
            ("waypoints", self.waypoints, 2),
            ("max_iterations", self.max_iterations, 1),
        ];
        for (key, value, least) in counts {
            if value < least {
                return Err(SettingError {
                    key,
                    value: value.to_string(),
                    requirement: "too small (waypoints ≥ 2, max_iterations ≥ 1)",
                });
            }
        }
        if !(self.collision_margin_m >= 0.0 && self.collision_margin_m < self.collision_window_m) {
            return Err(SettingError {
                key: "collision_margin_m",
                value: self.collision_margin_m.to_string(),
                requirement: "must be ≥ 0 and below collision_window_m",
            });
        }
        Ok(())
    }

    /// Time between waypoints (s).
    pub fn dt_secs(&self) -> f64 {
        self.duration_secs / self.waypoints as f64
    }
}
