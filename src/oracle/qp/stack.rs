//! Stacking the QP's constraint rows into one matrix for a backend, in reused buffers.

use clarabel::solver::SupportedConeT;

use crate::oracle::qp::{CscMatrix, QpProblem};

/// Conversion buffers kept by a [`QpSolver`](crate::oracle::qp::QpSolver) between solves.
#[derive(Debug)]
pub(crate) struct Buffers {
    /// Stacked constraint matrix, m × n.
    pub a: CscMatrix,
    /// Row lower bounds (OSQP's l).
    pub lo: Vec<f64>,
    /// Row upper bounds (OSQP's u, Clarabel's b).
    pub hi: Vec<f64>,
    /// Stacked row of each `A_ineq` row, or [`DROPPED`].
    pub ineq_row: Vec<usize>,
    /// Clarabel's cones over the stacked rows.
    pub cones: Vec<SupportedConeT<f64>>,
}

impl Default for Buffers {
    fn default() -> Self {
        Self {
            a: CscMatrix::zeros((0, 0)),
            lo: Vec::new(),
            hi: Vec::new(),
            ineq_row: Vec::new(),
            cones: Vec::new(),
        }
    }
}

/// Marks an `A_ineq` row with `b_ineq = +∞`, which is left out of the stacked matrix.
pub(crate) const DROPPED: usize = usize::MAX;

/// Writes into `ineq_row[r]` the stacked row of `A_ineq`'s row r, numbering the kept rows
/// (finite `b_ineq`) from `first`; returns how many were kept.
pub(crate) fn number_inequalities(
    b_ineq: &[f64],
    first: usize,
    ineq_row: &mut Vec<usize>,
) -> usize {
    ineq_row.clear();
    let mut next = first;
    for &b in b_ineq {
        if b == f64::INFINITY {
            ineq_row.push(DROPPED);
        } else {
            ineq_row.push(next);
            next += 1;
        }
    }
    next - first
}

/// Overwrites `out` (keeping its capacity) with the m × n matrix whose column j is
///
/// ```text
/// [ A_eq[:, j]                      rows 0 .. m_eq
///   A_ineq[r, j] at row ineq_row[r]  kept rows only
///   box entries of variable j ]      pushed by `box_rows(j, rowval, nzval)`
/// ```
///
/// `box_rows` must push rows in increasing order, each numbered after every inequality row.
pub(crate) fn stack_constraints(
    out: &mut CscMatrix,
    problem: &QpProblem,
    ineq_row: &[usize],
    m: usize,
    mut box_rows: impl FnMut(usize, &mut Vec<usize>, &mut Vec<f64>),
) {
    let (a_eq, a_ineq) = (&problem.a_eq, &problem.a_ineq);
    let n = problem.num_variables();
    out.m = m;
    out.n = n;
    out.colptr.clear();
    out.rowval.clear();
    out.nzval.clear();
    out.colptr.push(0);
    for col in 0..n {
        let eq = a_eq.colptr[col]..a_eq.colptr[col + 1];
        out.rowval.extend_from_slice(&a_eq.rowval[eq.clone()]);
        out.nzval.extend_from_slice(&a_eq.nzval[eq]);
        for k in a_ineq.colptr[col]..a_ineq.colptr[col + 1] {
            let row = ineq_row[a_ineq.rowval[k]];
            if row != DROPPED {
                out.rowval.push(row);
                out.nzval.push(a_ineq.nzval[k]);
            }
        }
        box_rows(col, &mut out.rowval, &mut out.nzval);
        out.colptr.push(out.rowval.len());
    }
    debug_assert!(out.check_format().is_ok());
}
