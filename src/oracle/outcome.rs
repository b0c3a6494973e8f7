//! What a plan returns: a status and the numbers, never an `Err` for an infeasible or
//! non-converged run (those are results).

use std::time::Instant;

use serde::Serialize;

use super::problem::Violations;
use super::qp::QpStatus;
use crate::engine::{Joints, Vec3};

/// How the optimization ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// An accepted step improved the merit by less than the tolerance, all constraints met.
    Converged,
    /// Stopped at `max_iterations`.
    IterationLimit,
    /// The constraints cannot be met: the budget is below the straight path's cost, or a QP
    /// is infeasible.
    Infeasible,
    /// IK found no configuration reaching the target's pre-grasp pose.
    Unreachable,
    /// The QP solver failed numerically.
    SolverFailure,
}

/// One iteration's record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IterationRecord {
    pub iteration: usize,
    /// η of this iteration's QP.
    pub step_cost: f64,
    pub qp_status: QpStatus,
    pub qp_iterations: u32,
    pub accepted: bool,
    /// Legibility and worst violation of the candidate.
    pub legibility: f64,
    pub max_violation: f64,
    pub seconds: f64,
    pub message: Option<String>,
}

impl IterationRecord {
    /// A QP that did not solve: nothing evaluated.
    pub fn rejected(
        iteration: usize,
        step_cost: f64,
        qp_status: QpStatus,
        started: Instant,
    ) -> Self {
        Self {
            iteration,
            step_cost,
            qp_status,
            qp_iterations: 0,
            accepted: false,
            legibility: f64::NAN,
            max_violation: f64::NAN,
            seconds: started.elapsed().as_secs_f64(),
            message: None,
        }
    }

    /// A QP the solver refused (malformed data).
    pub fn failed(iteration: usize, step_cost: f64, message: String, started: Instant) -> Self {
        Self {
            message: Some(message),
            ..Self::rejected(iteration, step_cost, QpStatus::NumericalError, started)
        }
    }
}

/// The optimized trajectory and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanOutcome {
    pub status: PlanStatus,
    pub legibility: f64,
    /// C[ξ] (m²/s) and β.
    pub predictability_cost: f64,
    pub budget: f64,
    pub violations: Violations,
    /// (T + 1) × 7 and (T + 1) × 3.
    pub joint_path: Vec<Joints>,
    pub ee_path: Vec<Vec3>,
    pub iterations: Vec<IterationRecord>,
    pub seconds: f64,
}
