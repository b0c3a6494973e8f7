//! OSQP: `min ½ zᵀ P z + qᵀ z  s.t.  l ≤ A z ≤ u`.
//!
//! Rows of the stacked A:
//!
//! ```text
//! A_eq                           l = b_eq,     u = b_eq
//! A_ineq (finite b_ineq)         l = −∞,       u = b_ineq
//! e_jᵀ (some bound of j finite)  l = lower_j,  u = upper_j
//! ```
//!
//! with ±∞ passed as ±`OSQP_INFTY` (1e30). P and A are lent to OSQP without copying.

use std::borrow::Cow;
use std::time::Duration;

use osqp::{CscMatrix as OsqpCsc, Problem, Settings, SetupError, Status};

use crate::oracle::qp::stack::{Buffers, number_inequalities, stack_constraints};
use crate::oracle::qp::{CscMatrix, QpError, QpProblem, QpSettings, QpStatus};

/// OSQP's infinity; bounds beyond it are treated as absent.
const OSQP_INFTY: f64 = 1e30;

/// Runs OSQP on a validated problem; returns the status, the iterate and the iterations.
pub(crate) fn solve(
    problem: &QpProblem,
    settings: &QpSettings,
    buf: &mut Buffers,
) -> Result<(QpStatus, Vec<f64>, u32), QpError> {
    let m_eq = problem.a_eq.m;
    let kept = number_inequalities(&problem.b_ineq, m_eq, &mut buf.ineq_row);
    let boxed = problem
        .lower
        .iter()
        .zip(&problem.upper)
        .filter(|(l, u)| l.is_finite() || u.is_finite())
        .count();
    let m = m_eq + kept + boxed;

    let (lo, hi) = (&mut buf.lo, &mut buf.hi);
    lo.clear();
    hi.clear();
    lo.extend_from_slice(&problem.b_eq);
    hi.extend_from_slice(&problem.b_eq);
    for &b in problem.b_ineq.iter().filter(|b| b.is_finite()) {
        lo.push(-OSQP_INFTY);
        hi.push(b);
    }
    let mut next = m_eq + kept;
    stack_constraints(&mut buf.a, problem, &buf.ineq_row, m, |j, rows, vals| {
        let (l, u) = (problem.lower[j], problem.upper[j]);
        if l.is_finite() || u.is_finite() {
            rows.push(next);
            vals.push(1.0);
            lo.push(l.max(-OSQP_INFTY));
            hi.push(u.min(OSQP_INFTY));
            next += 1;
        }
    });

    let c = &settings.osqp;
    let native = Settings::default()
        .verbose(settings.verbose)
        .max_iter(c.max_iter)
        .eps_abs(c.eps_abs)
        .eps_rel(c.eps_rel)
        .polish(c.polish)
        .time_limit(
            settings
                .time_limit
                .and_then(|t| Duration::try_from_secs_f64(t).ok()),
        );

    let setup = Problem::new(
        borrow(&problem.p),
        &problem.q,
        borrow(&buf.a),
        &buf.lo,
        &buf.hi,
        &native,
    );
    let mut solver = match setup {
        Ok(solver) => solver,
        Err(SetupError::NonConvex) => return Ok((QpStatus::NonConvex, Vec::new(), 0)),
        Err(SetupError::LinsysSolverInitFailed) => {
            return Ok((QpStatus::NumericalError, Vec::new(), 0));
        }
        Err(e) => {
            return Err(QpError::Backend {
                backend: "osqp",
                what: "problem or settings",
                reason: e.to_string(),
            });
        }
    };

    let result = solver.solve();
    let iterations = result.iter();
    let (status, x) = match &result {
        Status::Solved(s) => (QpStatus::Solved, s.x()),
        Status::SolvedInaccurate(s) => (QpStatus::SolvedInaccurate, s.x()),
        Status::MaxIterationsReached(s) => (QpStatus::MaxIterations, s.x()),
        Status::TimeLimitReached(s) => (QpStatus::TimeLimit, s.x()),
        Status::PrimalInfeasible(_) => (QpStatus::PrimalInfeasible, &[][..]),
        Status::PrimalInfeasibleInaccurate(_) => (QpStatus::PrimalInfeasibleInaccurate, &[][..]),
        Status::DualInfeasible(_) => (QpStatus::DualInfeasible, &[][..]),
        Status::DualInfeasibleInaccurate(_) => (QpStatus::DualInfeasibleInaccurate, &[][..]),
        Status::NonConvex(_) => (QpStatus::NonConvex, &[][..]),
        _ => (QpStatus::NumericalError, &[][..]),
    };
    Ok((status, x.to_vec(), iterations))
}

/// Views a Clarabel CSC matrix as OSQP's, without copying.
fn borrow(a: &CscMatrix) -> OsqpCsc<'_> {
    OsqpCsc {
        nrows: a.m,
        ncols: a.n,
        indptr: Cow::Borrowed(&a.colptr),
        indices: Cow::Borrowed(&a.rowval),
        data: Cow::Borrowed(&a.nzval),
    }
}
