//! CHOMP's finite-difference metric A = KᵀK, the quadratic term of every covariant step.

use crate::oracle::qp::CscMatrix;
pub use crate::settings::FiniteDifference;

/// Stencil c with K[r][r − i] = c[i]: row r of K acts on free waypoints r, r−1, ….
fn stencil(difference: FiniteDifference) -> &'static [f64] {
    match difference {
        FiniteDifference::Velocity => &[1.0, -1.0],
        FiniteDifference::Acceleration => &[1.0, -2.0, 1.0],
    }
}

/// The metric A = (KᵀK) ⊗ I_D over the free waypoints ξ_1 … ξ_T of a trajectory whose start
/// ξ_0 is fixed, as the upper triangle of an n × n CSC matrix, n = T·D.
///
/// The variable order is waypoint-major, `z[(t−1)·D + k] = ξ_t[k]`, matching a T × D row-major
/// trajectory. Row r = 0 … T−1 of K is the difference ending at ξ_{r+1}; terms in ξ_0 drop out
/// since the start does not move (they change the smoothness gradient, not the metric), and
/// the end is free (an endpoint constraint holds it instead). For T = 3, D = 1:
///
/// ```text
/// velocity:      K = ⎡ 1  0  0⎤   ξ_1 − ξ_0      A = KᵀK = ⎡ 2 −1  0⎤
///                    ⎢−1  1  0⎥   ξ_2 − ξ_1                ⎢−1  2 −1⎥
///                    ⎣ 0 −1  1⎦   ξ_3 − ξ_2                ⎣ 0 −1  1⎦
///
/// acceleration:  K = ⎡ 1  0  0⎤   ξ_1 − 2ξ_0 + ξ_0          A = ⎡ 6 −4  1⎤
///                    ⎢−2  1  0⎥   ξ_2 − 2ξ_1 + ξ_0              ⎢−4  5 −2⎥
///                    ⎣ 1 −2  1⎦   ξ_3 − 2ξ_2 + ξ_1              ⎣ 1 −2  1⎦
/// ```
///
/// K is unit lower triangular, so A is positive definite. Divide by Δt² (velocity) or Δt⁴
/// (acceleration) for physical units; the step size η of `½ η Δᵀ A Δ` scales it anyway.
pub fn chomp_metric(waypoints: usize, dims: usize, difference: FiniteDifference) -> CscMatrix {
    let c = stencil(difference);
    let band = c.len() - 1;
    // A[a][b], a ≤ b, d = b − a: Σ_k c[k] c[k + d] over the rows r = b + k < T that K has.
    let entry = |a: usize, b: usize| -> f64 {
        let d = b - a;
        let last = (c.len() - 1 - d).min(waypoints - 1 - b);
        (0..=last).map(|k| c[k] * c[k + d]).sum()
    };

    let n = waypoints * dims;
    let nnz_per_column = band + 1;
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::with_capacity(n * nnz_per_column);
    let mut nzval = Vec::with_capacity(n * nnz_per_column);
    colptr.push(0);
    for b in 0..waypoints {
        for k in 0..dims {
            for a in b.saturating_sub(band)..=b {
                rowval.push(a * dims + k);
                nzval.push(entry(a, b));
            }
            colptr.push(rowval.len());
        }
    }
    CscMatrix::new(n, n, colptr, rowval, nzval)
}
