//! The QP data, its validation and its JSON form.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use thiserror::Error;

use crate::oracle::qp::CscMatrix;

/// A convex QP over z ∈ ℝⁿ:
///
/// ```text
/// minimize    ½ zᵀ P z + qᵀ z
/// subject to  A_eq z   = b_eq        A_eq:   m_eq × n,   b_eq:   m_eq   (finite)
///             A_ineq z ≤ b_ineq      A_ineq: m_ineq × n, b_ineq: m_ineq (+∞ drops the row)
///             lower ≤ z ≤ upper      lower, upper: n    (−∞ / +∞ allowed)
/// ```
///
/// `p` is n × n, symmetric positive semidefinite, stored as its upper triangle (entries with
/// row ≤ column only). All matrices are CSC with strictly increasing row indices per column.
/// In JSON an infinite bound is written `null`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct QpProblem {
    pub p: CscMatrix,
    pub q: Vec<f64>,
    pub a_eq: CscMatrix,
    pub b_eq: Vec<f64>,
    pub a_ineq: CscMatrix,
    #[serde(serialize_with = "ser_pos_inf", deserialize_with = "de_pos_inf")]
    pub b_ineq: Vec<f64>,
    #[serde(serialize_with = "ser_neg_inf", deserialize_with = "de_neg_inf")]
    pub lower: Vec<f64>,
    #[serde(serialize_with = "ser_pos_inf", deserialize_with = "de_pos_inf")]
    pub upper: Vec<f64>,
}

/// Malformed input: a wrong shape, a broken CSC structure, a value that cannot stand there or
/// a setting out of range. Each message names the matrix or vector and its size.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum QpError {
    #[error("P is {rows}×{cols}; a QP needs a square P with at least one variable")]
    NoVariables { rows: usize, cols: usize },
    #[error("{name} is {rows}×{cols}, expected {expected_rows}×{expected_cols}")]
    Shape {
        name: &'static str,
        rows: usize,
        cols: usize,
        expected_rows: usize,
        expected_cols: usize,
    },
    #[error("{name} has {len} entries, expected {expected}")]
    Length {
        name: &'static str,
        len: usize,
        expected: usize,
    },
    #[error("{name} ({rows}×{cols}) is not valid CSC: {reason}")]
    Csc {
        name: &'static str,
        rows: usize,
        cols: usize,
        reason: String,
    },
    #[error(
        "P ({n}×{n}) has an entry at ({row}, {col}) below the diagonal; store the upper triangle only"
    )]
    NotUpperTriangular { n: usize, row: usize, col: usize },
    #[error("{name} ({rows}×{cols}) has entry ({row}, {col}) = {value}; entries must be finite")]
    MatrixValue {
        name: &'static str,
        rows: usize,
        cols: usize,
        row: usize,
        col: usize,
        value: f64,
    },
    #[error("{name} ({len} entries) has {name}[{index}] = {value}; expected {allowed}")]
    VectorValue {
        name: &'static str,
        len: usize,
        index: usize,
        value: f64,
        allowed: &'static str,
    },
    #[error("QP setting {name} = {value}: must be positive")]
    Setting { name: &'static str, value: f64 },
    #[error("{backend} rejected the {what}: {reason}")]
    Backend {
        backend: &'static str,
        what: &'static str,
        reason: String,
    },
}

impl QpProblem {
    /// The unconstrained QP `min ½ zᵀ P z + qᵀ z` (no rows, free bounds); n = `q.len()`.
    pub fn new(p: CscMatrix, q: Vec<f64>) -> Self {
        let n = q.len();
        Self {
            p,
            q,
            a_eq: CscMatrix::zeros((0, n)),
            b_eq: Vec::new(),
            a_ineq: CscMatrix::zeros((0, n)),
            b_ineq: Vec::new(),
            lower: vec![f64::NEG_INFINITY; n],
            upper: vec![f64::INFINITY; n],
        }
    }

    /// Sets `A_eq z = b_eq`.
    pub fn with_equalities(mut self, a_eq: CscMatrix, b_eq: Vec<f64>) -> Self {
        self.a_eq = a_eq;
        self.b_eq = b_eq;
        self
    }

    /// Sets `A_ineq z ≤ b_ineq`.
    pub fn with_inequalities(mut self, a_ineq: CscMatrix, b_ineq: Vec<f64>) -> Self {
        self.a_ineq = a_ineq;
        self.b_ineq = b_ineq;
        self
    }

    /// Sets `lower ≤ z ≤ upper`.
    pub fn with_bounds(mut self, lower: Vec<f64>, upper: Vec<f64>) -> Self {
        self.lower = lower;
        self.upper = upper;
        self
    }

    /// Number of variables n.
    pub fn num_variables(&self) -> usize {
        self.q.len()
    }

    /// ½ zᵀ P z + qᵀ z, reading P's upper triangle as the symmetric matrix; z has n entries.
    pub fn objective(&self, z: &[f64]) -> f64 {
        let p = &self.p;
        let mut quad = 0.0;
        for col in 0..p.n {
            for k in p.colptr[col]..p.colptr[col + 1] {
                let row = p.rowval[k];
                let w = if row == col { 0.5 } else { 1.0 };
                quad += w * p.nzval[k] * z[row] * z[col];
            }
        }
        quad + self.q.iter().zip(z).map(|(q, z)| q * z).sum::<f64>()
    }

    /// Checks shapes, CSC structure and values; `Ok` means both backends can take the data.
    pub fn validate(&self) -> Result<(), QpError> {
        let n = self.p.n;
        if n == 0 || self.p.m != n {
            return Err(QpError::NoVariables {
                rows: self.p.m,
                cols: n,
            });
        }
        check_matrix("P", &self.p, n, n)?;
        check_upper_triangular(&self.p)?;
        check_length("q", &self.q, n)?;
        check_vector("q", &self.q, |v| v.is_finite(), "a finite number")?;

        check_matrix("A_eq", &self.a_eq, self.a_eq.m, n)?;
        check_length("b_eq", &self.b_eq, self.a_eq.m)?;
        check_vector("b_eq", &self.b_eq, |v| v.is_finite(), "a finite number")?;

        check_matrix("A_ineq", &self.a_ineq, self.a_ineq.m, n)?;
        check_length("b_ineq", &self.b_ineq, self.a_ineq.m)?;
        check_vector("b_ineq", &self.b_ineq, |v| !v.is_nan(), "a number or ±inf")?;

        check_length("lower", &self.lower, n)?;
        check_vector("lower", &self.lower, |v| !v.is_nan(), "a number or ±inf")?;
        check_length("upper", &self.upper, n)?;
        check_vector("upper", &self.upper, |v| !v.is_nan(), "a number or ±inf")
    }

    /// True when a single row or bound cannot hold (`b_ineq = −∞`, `lower > upper`,
    /// `lower = +∞`, `upper = −∞`): the QP is primal infeasible without asking a solver.
    pub(crate) fn has_empty_bounds(&self) -> bool {
        self.b_ineq.contains(&f64::NEG_INFINITY)
            || self
                .lower
                .iter()
                .zip(&self.upper)
                .any(|(&l, &u)| l > u || l == f64::INFINITY || u == f64::NEG_INFINITY)
    }
}

fn check_length(name: &'static str, v: &[f64], expected: usize) -> Result<(), QpError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(QpError::Length {
            name,
            len: v.len(),
            expected,
        })
    }
}

fn check_vector(
    name: &'static str,
    v: &[f64],
    ok: impl Fn(f64) -> bool,
    allowed: &'static str,
) -> Result<(), QpError> {
    match v.iter().position(|&x| !ok(x)) {
        None => Ok(()),
        Some(index) => Err(QpError::VectorValue {
            name,
            len: v.len(),
            index,
            value: v[index],
            allowed,
        }),
    }
}

/// Shape `rows × cols`, CSC invariants, finite entries.
fn check_matrix(
    name: &'static str,
    a: &CscMatrix,
    rows: usize,
    cols: usize,
) -> Result<(), QpError> {
    if a.m != rows || a.n != cols {
        return Err(QpError::Shape {
            name,
            rows: a.m,
            cols: a.n,
            expected_rows: rows,
            expected_cols: cols,
        });
    }
    let csc = |reason: String| QpError::Csc {
        name,
        rows,
        cols,
        reason,
    };
    if a.colptr.len() != cols + 1 {
        return Err(csc(format!(
            "colptr has {} entries, expected {}",
            a.colptr.len(),
            cols + 1
        )));
    }
    let nnz = a.colptr[cols];
    if a.colptr[0] != 0 || a.rowval.len() != nnz || a.nzval.len() != nnz {
        return Err(csc(format!(
            "colptr runs {}..{} but rowval has {} and nzval {} entries",
            a.colptr[0],
            nnz,
            a.rowval.len(),
            a.nzval.len()
        )));
    }
    for col in 0..cols {
        let (start, end) = (a.colptr[col], a.colptr[col + 1]);
        if start > end {
            return Err(csc(format!("colptr decreases at column {col}")));
        }
        let rows_here = &a.rowval[start..end];
        if let Some(&row) = rows_here.iter().find(|&&r| r >= rows) {
            return Err(csc(format!(
                "row index {row} in column {col} is out of range"
            )));
        }
        if rows_here.windows(2).any(|w| w[0] >= w[1]) {
            return Err(csc(format!(
                "row indices of column {col} are not strictly increasing"
            )));
        }
        if let Some(k) = (start..end).find(|&k| !a.nzval[k].is_finite()) {
            return Err(QpError::MatrixValue {
                name,
                rows,
                cols,
                row: a.rowval[k],
                col,
                value: a.nzval[k],
            });
        }
    }
    Ok(())
}

fn check_upper_triangular(p: &CscMatrix) -> Result<(), QpError> {
    for col in 0..p.n {
        if let Some(&row) = p.rowval[p.colptr[col]..p.colptr[col + 1]]
            .iter()
            .find(|&&r| r > col)
        {
            return Err(QpError::NotUpperTriangular { n: p.n, row, col });
        }
    }
    Ok(())
}

// JSON has no infinities: `null` stands for the vector's own infinite bound.

fn ser_inf_as_null<S: Serializer>(v: &[f64], inf: f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(v.iter().map(|&x| (x != inf).then_some(x)))
}

fn de_null_as_inf<'de, D: Deserializer<'de>>(inf: f64, d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(inf)).collect())
}

fn ser_pos_inf<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
    ser_inf_as_null(v, f64::INFINITY, s)
}

fn ser_neg_inf<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
    ser_inf_as_null(v, f64::NEG_INFINITY, s)
}

fn de_pos_inf<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    de_null_as_inf(f64::INFINITY, d)
}

fn de_neg_inf<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    de_null_as_inf(f64::NEG_INFINITY, d)
}
