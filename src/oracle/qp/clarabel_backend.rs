//! Clarabel: `min ½ zᵀ P z + qᵀ z  s.t.  A z + s = b,  s ∈ K`.
//!
//! Rows of the stacked A, with K's cone per block:
//!
//! ```text
//! rows                       b          cone
//! A_eq                       b_eq       {0}^m_eq
//! A_ineq (finite b_ineq)     b_ineq     ℝ₊^k
//! e_jᵀ  (lower_j = upper_j)  upper_j    {0}^fixed
//! e_jᵀ  (upper_j finite)     upper_j    ⎫ ℝ₊^bounds, variable by variable
//! −e_jᵀ (lower_j finite)     −lower_j   ⎭
//! ```
//!
//! A variable with equal bounds becomes an equality: two opposite inequalities would leave the
//! interior-point method no interior.

use std::mem;

use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

use crate::oracle::qp::stack::{Buffers, number_inequalities, stack_constraints};
use crate::oracle::qp::{QpError, QpProblem, QpSettings, QpStatus};

/// Runs Clarabel on a validated problem; returns the status, the iterate and the iterations.
pub(crate) fn solve(
    problem: &QpProblem,
    settings: &QpSettings,
    buf: &mut Buffers,
) -> Result<(QpStatus, Vec<f64>, u32), QpError> {
    let m_eq = problem.a_eq.m;
    let kept = number_inequalities(&problem.b_ineq, m_eq, &mut buf.ineq_row);
    let (mut fixed, mut bounds) = (0, 0);
    for (&l, &u) in problem.lower.iter().zip(&problem.upper) {
        if l == u {
            fixed += 1;
        } else {
            bounds += usize::from(l.is_finite()) + usize::from(u.is_finite());
        }
    }
    let first_fixed = m_eq + kept;
    let first_bound = first_fixed + fixed;
    let m = first_bound + bounds;

    let b = &mut buf.hi;
    b.clear();
    b.extend_from_slice(&problem.b_eq);
    b.extend(problem.b_ineq.iter().filter(|b| b.is_finite()));
    b.resize(m, 0.0);
    let (mut next_fixed, mut next_bound) = (first_fixed, first_bound);
    stack_constraints(&mut buf.a, problem, &buf.ineq_row, m, |j, rows, vals| {
        let (l, u) = (problem.lower[j], problem.upper[j]);
        if l == u {
            rows.push(next_fixed);
            vals.push(1.0);
            b[next_fixed] = u;
            next_fixed += 1;
            return;
        }
        if u.is_finite() {
            rows.push(next_bound);
            vals.push(1.0);
            b[next_bound] = u;
            next_bound += 1;
        }
        if l.is_finite() {
            rows.push(next_bound);
            vals.push(-1.0);
            b[next_bound] = -l;
            next_bound += 1;
        }
    });

    let cones = &mut buf.cones;
    cones.clear();
    for (len, cone) in [
        (m_eq, SupportedConeT::ZeroConeT(m_eq)),
        (kept, SupportedConeT::NonnegativeConeT(kept)),
        (fixed, SupportedConeT::ZeroConeT(fixed)),
        (bounds, SupportedConeT::NonnegativeConeT(bounds)),
    ] {
        if len > 0 {
            cones.push(cone);
        }
    }

    let c = &settings.clarabel;
    let native = DefaultSettings {
        max_iter: c.max_iter,
        tol_feas: c.tol_feas,
        tol_gap_abs: c.tol_gap_abs,
        tol_gap_rel: c.tol_gap_rel,
        time_limit: settings.time_limit.unwrap_or(f64::INFINITY),
        verbose: settings.verbose,
        ..DefaultSettings::default()
    };
    let mut solver = DefaultSolver::new(
        &problem.p, &problem.q, &buf.a, &buf.hi, &buf.cones, native,
    )
    .map_err(|e| QpError::Backend {
        backend: "clarabel",
        what: "problem or settings",
        reason: e.to_string(),
    })?;
    solver.solve();

    let status = match solver.solution.status {
        SolverStatus::Solved => QpStatus::Solved,
        SolverStatus::AlmostSolved => QpStatus::SolvedInaccurate,
        SolverStatus::PrimalInfeasible => QpStatus::PrimalInfeasible,
        SolverStatus::AlmostPrimalInfeasible => QpStatus::PrimalInfeasibleInaccurate,
        SolverStatus::DualInfeasible => QpStatus::DualInfeasible,
        SolverStatus::AlmostDualInfeasible => QpStatus::DualInfeasibleInaccurate,
        SolverStatus::MaxIterations => QpStatus::MaxIterations,
        SolverStatus::MaxTime => QpStatus::TimeLimit,
        SolverStatus::InsufficientProgress => QpStatus::InsufficientProgress,
        SolverStatus::NumericalError
        | SolverStatus::Unsolved
        | SolverStatus::CallbackTerminated => QpStatus::NumericalError,
    };
    // After an infeasibility verdict x is a certificate, not an iterate.
    let z = if status.is_infeasible() {
        Vec::new()
    } else {
        mem::take(&mut solver.solution.x)
    };
    Ok((status, z, solver.solution.iterations))
}
