//! Convex QPs for the oracle's covariant steps.
//!
//! Each oracle iteration solves `min_Δ ½ η Δᵀ A Δ − ∇legibilityᵀ Δ` under linearized
//! constraints, an instance of
//!
//! ```text
//! minimize    ½ zᵀ P z + qᵀ z                 z ∈ ℝⁿ, P ⪰ 0 (n × n, upper triangle, CSC)
//! subject to  A_eq z   = b_eq                 A_eq:   m_eq × n
//!             A_ineq z ≤ b_ineq               A_ineq: m_ineq × n
//!             lower ≤ z ≤ upper               bounds may be ±∞
//! ```
//!
//! [`QpProblem`] is the one representation; each backend gets its own form from it (Clarabel:
//! `A z + s = b, s ∈ {0} × ℝ₊` with the box as rows; OSQP: `l ≤ A z ≤ u`). [`chomp_metric`]
//! builds CHOMP's A = KᵀK for P. An infeasible or unfinished QP is a [`QpStatus`]; a
//! [`QpError`] means malformed input.
//!
//! ```no_run
//! use legible::oracle::qp::{chomp_metric, FiniteDifference, QpBackend, QpProblem, QpSettings, QpSolver};
//!
//! let p = chomp_metric(30, 7, FiniteDifference::Velocity);
//! let problem = QpProblem::new(p, vec![0.1; 210]).with_bounds(vec![-0.05; 210], vec![0.05; 210]);
//! let mut solver = QpSolver::new(QpBackend::Clarabel, QpSettings::default());
//! let solution = solver.solve(&problem)?;
//! assert!(solution.status.is_solved());
//! # Ok::<(), legible::oracle::qp::QpError>(())
//! ```

mod clarabel_backend;
mod metric;
mod osqp_backend;
mod problem;
mod solver;
mod stack;
#[cfg(test)]
mod tests;

/// Sparse matrix in compressed sparse column form: column j holds rows
/// `rowval[colptr[j]..colptr[j + 1]]` (strictly increasing) with values `nzval[…]`.
pub use clarabel::algebra::CscMatrix;
pub use metric::{FiniteDifference, chomp_metric};
pub use problem::{QpError, QpProblem};
pub use solver::{
    ClarabelSettings, OsqpSettings, QpBackend, QpSettings, QpSolution, QpSolver, QpStatus, solve,
};
