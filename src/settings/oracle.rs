//! `[oracle]`: how the legible plan is posed and solved (`src/oracle/`).

use std::fmt;

use serde::{Deserialize, Serialize};

use super::Problems;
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

impl OracleSettings {
    pub fn validate(&self, problems: &mut Problems) {
        for (key, value) in [
            ("duration_secs", self.duration_secs),
            ("budget", self.budget),
            ("observer_rationality", self.observer_rationality),
            ("collision_window_m", self.collision_window_m),
            ("initial_step_cost", self.initial_step_cost),
            ("max_joint_step_rad", self.max_joint_step_rad),
            ("relative_tolerance", self.relative_tolerance),
            ("penalty", self.penalty),
        ] {
            problems.positive(key, value);
        }
        problems.non_negative("collision_margin_m", self.collision_margin_m);
        if self.waypoints < 2 {
            problems.invalid("waypoints", "must be at least 2");
        }
        if self.max_iterations == 0 {
            problems.invalid("max_iterations", "must be at least 1");
        }
        if self.collision_margin_m >= self.collision_window_m {
            problems.invalid("collision_margin_m", "must be below collision_window_m");
        }
    }

    /// Time between waypoints (s).
    pub fn dt_secs(&self) -> f64 {
        self.duration_secs / self.waypoints as f64
    }
}

/// Which finite difference K takes of the trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FiniteDifference {
    /// ξ_{t+1} − ξ_t
    #[default]
    Velocity,
    /// ξ_{t+1} − 2ξ_t + ξ_{t−1}, starting at rest (ξ_{−1} = ξ_0)
    Acceleration,
}

/// Which solver runs the QP. In TOML: `"clarabel"` (interior point, the default) or `"osqp"`
/// (ADMM).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum QpBackend {
    #[default]
    Clarabel,
    Osqp,
}

impl fmt::Display for QpBackend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Clarabel => "clarabel",
            Self::Osqp => "osqp",
        })
    }
}
