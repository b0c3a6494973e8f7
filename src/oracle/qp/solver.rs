//! Backend choice, settings, status and the solve entry points.

use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::oracle::qp::stack::Buffers;
use crate::oracle::qp::{QpError, QpProblem, clarabel_backend, osqp_backend};
pub use crate::settings::QpBackend;

/// Solver settings; every field has a default, so a TOML table may name only some.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct QpSettings {
    /// Print the backend's iteration log.
    pub verbose: bool,
    /// Time limit per solve in seconds; `None` for none.
    pub time_limit: Option<f64>,
    pub clarabel: ClarabelSettings,
    pub osqp: OsqpSettings,
}

/// Clarabel's termination settings (its own defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClarabelSettings {
    pub max_iter: u32,
    /// Primal and dual feasibility tolerance.
    pub tol_feas: f64,
    pub tol_gap_abs: f64,
    pub tol_gap_rel: f64,
}

/// OSQP's settings, tightened from its defaults (eps 1e-3, no polishing) so that constraints
/// hold to 1e-6.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OsqpSettings {
    pub max_iter: u32,
    pub eps_abs: f64,
    pub eps_rel: f64,
    /// Re-solve the KKT system on the guessed active set after ADMM.
    pub polish: bool,
}

impl QpSettings {
    /// Tolerances and the time limit must be positive, iteration limits at least 1.
    pub fn validate(&self) -> Result<(), QpError> {
        let (c, o) = (&self.clarabel, &self.osqp);
        let positive = [
            ("time_limit", self.time_limit.unwrap_or(f64::INFINITY)),
            ("clarabel.tol_feas", c.tol_feas),
            ("clarabel.tol_gap_abs", c.tol_gap_abs),
            ("clarabel.tol_gap_rel", c.tol_gap_rel),
            ("osqp.eps_abs", o.eps_abs),
            ("osqp.eps_rel", o.eps_rel),
            ("clarabel.max_iter", f64::from(c.max_iter)),
            ("osqp.max_iter", f64::from(o.max_iter)),
        ];
        match positive.into_iter().find(|&(_, v)| v.is_nan() || v <= 0.0) {
            None => Ok(()),
            Some((name, value)) => Err(QpError::Setting { name, value }),
        }
    }
}

impl Default for ClarabelSettings {
    fn default() -> Self {
        Self {
            max_iter: 200,
            tol_feas: 1e-8,
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
        }
    }
}

impl Default for OsqpSettings {
    fn default() -> Self {
        Self {
            max_iter: 20_000,
            eps_abs: 1e-8,
            eps_rel: 1e-8,
            polish: true,
        }
    }
}

/// How a solve ended. Infeasibility and unfinished solves are outcomes, not errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum QpStatus {
    Solved,
    /// Converged to the backend's reduced tolerances only.
    SolvedInaccurate,
    PrimalInfeasible,
    PrimalInfeasibleInaccurate,
    /// The objective is unbounded below on the feasible set.
    DualInfeasible,
    DualInfeasibleInaccurate,
    MaxIterations,
    TimeLimit,
    /// Clarabel stopped making progress.
    InsufficientProgress,
    NumericalError,
    /// OSQP found P not positive semidefinite (Clarabel does not check and ends otherwise).
    NonConvex,
}

impl QpStatus {
    /// Converged to full accuracy.
    pub fn is_solved(self) -> bool {
        self == Self::Solved
    }

    /// A verdict of primal or dual infeasibility, accurate or not.
    pub fn is_infeasible(self) -> bool {
        matches!(
            self,
            Self::PrimalInfeasible
                | Self::PrimalInfeasibleInaccurate
                | Self::DualInfeasible
                | Self::DualInfeasibleInaccurate
        )
    }
}

/// The outcome of one solve.
#[derive(Clone, Debug, PartialEq)]
pub struct QpSolution {
    /// The backend's final iterate (n entries); empty when it gives none (infeasibility,
    /// non-convexity).
    pub z: Vec<f64>,
    pub status: QpStatus,
    pub iterations: u32,
    /// Wall time of the whole call: validation, conversion, backend setup and solve.
    pub seconds: f64,
    /// ½ zᵀ P z + qᵀ z at `z`; NaN when `z` is empty.
    pub objective: f64,
}

/// A backend with its settings and conversion buffers, reused across solves so that the
/// stacked constraint matrix is rebuilt in place.
#[derive(Debug)]
pub struct QpSolver {
    backend: QpBackend,
    settings: QpSettings,
    buffers: Buffers,
}

impl QpSolver {
    pub fn new(backend: QpBackend, settings: QpSettings) -> Self {
        Self {
            backend,
            settings,
            buffers: Buffers::default(),
        }
    }

    /// Solves `problem`; `Err` only for malformed data or settings. Bounds that contradict
    /// each other on their own (`lower > upper`, `b_ineq = −∞`) give `PrimalInfeasible` with
    /// 0 iterations, without running the backend.
    pub fn solve(&mut self, problem: &QpProblem) -> Result<QpSolution, QpError> {
        let start = Instant::now();
        self.settings.validate()?;
        problem.validate()?;
        let (status, z, iterations) = if problem.has_empty_bounds() {
            (QpStatus::PrimalInfeasible, Vec::new(), 0)
        } else {
            match self.backend {
                QpBackend::Clarabel => {
                    clarabel_backend::solve(problem, &self.settings, &mut self.buffers)?
                }
                QpBackend::Osqp => osqp_backend::solve(problem, &self.settings, &mut self.buffers)?,
            }
        };
        let objective = if z.is_empty() {
            f64::NAN
        } else {
            problem.objective(&z)
        };
        Ok(QpSolution {
            z,
            status,
            iterations,
            seconds: start.elapsed().as_secs_f64(),
            objective,
        })
    }
}

/// Solves one QP with a fresh [`QpSolver`]; prefer a kept `QpSolver` in a loop.
pub fn solve(
    problem: &QpProblem,
    backend: QpBackend,
    settings: &QpSettings,
) -> Result<QpSolution, QpError> {
    QpSolver::new(backend, settings.clone()).solve(problem)
}
