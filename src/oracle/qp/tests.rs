use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::oracle::qp::{
    CscMatrix, FiniteDifference, QpBackend, QpError, QpProblem, QpSettings, QpSolver, QpStatus,
    chomp_metric, solve,
};

const BACKENDS: [QpBackend; 2] = [QpBackend::Clarabel, QpBackend::Osqp];
const INF: f64 = f64::INFINITY;

/// y = A z.
fn mul(a: &CscMatrix, z: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.m];
    for (col, zc) in z.iter().enumerate() {
        for k in a.colptr[col]..a.colptr[col + 1] {
            y[a.rowval[k]] += a.nzval[k] * zc;
        }
    }
    y
}

/// Largest violation of any equality, inequality or bound at z.
fn max_violation(p: &QpProblem, z: &[f64]) -> f64 {
    let eq = mul(&p.a_eq, z)
        .into_iter()
        .zip(&p.b_eq)
        .map(|(a, b)| (a - b).abs());
    let ineq = mul(&p.a_ineq, z)
        .into_iter()
        .zip(&p.b_ineq)
        .map(|(a, b)| a - b);
    let lower = p.lower.iter().zip(z).map(|(l, z)| l - z);
    let upper = p.upper.iter().zip(z).map(|(u, z)| z - u);
    eq.chain(ineq).chain(lower).chain(upper).fold(0.0, f64::max)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// P = ⎡4 1⎤, q = ⎡1⎤, z₁ + z₂ = 1, z₂ ≤ 0.7, z ≥ 0.
///     ⎣1 2⎦      ⎣1⎦
///
/// On z₂ = 1 − z₁ the objective is 2z₁² − z₁ + 2, minimal at z₁ = ¼, z₂ = ¾ > 0.7, so z₂ ≤ 0.7
/// is active: z = (0.3, 0.7). KKT, P z + q + A_eqᵀ y + A_ineqᵀ μ = 0 with P z + q = (2.9, 2.7):
/// y = −2.9, μ = 0.2 ≥ 0; z ≥ 0 inactive. Objective ½ zᵀ P z + qᵀ z = ½(0.57 + 1.19) + 1 = 1.88.
/// Unconstrained: z = −P⁻¹ q = −⅐ ⎡ 2 −1⎤ q = (−1/7, −3/7), objective ½ qᵀ z = −2/7.
///                                ⎣−1  4⎦
#[test]
fn hand_solved_two_variable_qp() {
    let p = CscMatrix::from(&[[4.0, 1.0], [0.0, 2.0]]);
    let free = QpProblem::new(p, vec![1.0, 1.0]);
    let constrained = free
        .clone()
        .with_equalities(CscMatrix::from(&[[1.0, 1.0]]), vec![1.0])
        .with_inequalities(CscMatrix::from(&[[0.0, 1.0]]), vec![0.7])
        .with_bounds(vec![0.0, 0.0], vec![INF, INF]);

    for backend in BACKENDS {
        let s = solve(&constrained, backend, &QpSettings::default()).unwrap();
        assert_eq!(s.status, QpStatus::Solved, "{backend}");
        assert!(max_diff(&s.z, &[0.3, 0.7]) < 1e-7, "{backend}: {:?}", s.z);
        assert!(
            (s.objective - 1.88).abs() < 1e-7,
            "{backend}: {}",
            s.objective
        );
        assert!(s.iterations > 0);

        let s = solve(&free, backend, &QpSettings::default()).unwrap();
        assert_eq!(s.status, QpStatus::Solved, "{backend}");
        assert!(
            max_diff(&s.z, &[-1.0 / 7.0, -3.0 / 7.0]) < 1e-7,
            "{backend}: {:?}",
            s.z
        );
        assert!((s.objective + 2.0 / 7.0).abs() < 1e-7, "{backend}");
    }
}

/// The seeded QP of `testdata/box_equality_50.json` and Clarabel's solution when it was written.
#[derive(Serialize, Deserialize)]
struct Reference {
    problem: QpProblem,
    clarabel_z: Vec<f64>,
}

const REFERENCE_PATH: &str = "src/oracle/qp/testdata/box_equality_50.json";

/// 64-bit linear congruential generator (Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    /// Uniform in [lo, hi).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn index(&mut self, n: usize) -> usize {
        (self.uniform(0.0, n as f64) as usize).min(n - 1)
    }

    /// `rows` × `cols` rows with `per_row` random entries each in [−1, 1), as triplets.
    fn sparse(&mut self, rows: usize, cols: usize, per_row: usize) -> CscMatrix {
        let (mut i, mut j, mut v) = (Vec::new(), Vec::new(), Vec::new());
        for r in 0..rows {
            for _ in 0..per_row {
                i.push(r);
                j.push(self.index(cols));
                v.push(self.uniform(-1.0, 1.0));
            }
        }
        CscMatrix::new_from_triplets(rows, cols, i, j, v)
    }
}

/// n = 50 with seed 7: P = MᵀM + 0.1 I (M 60 × 50, 3 entries a row), q ∈ [−3, 3)ⁿ; a point
/// z₀ ∈ [−0.5, 0.5)ⁿ makes 8 equalities A_eq z = A_eq z₀ and 8 inequalities
/// A_ineq z ≤ A_ineq z₀ + [0, 0.3) feasible (row 3 has b = +∞); bounds [−1, 1], with
/// lower = −∞ for j ≡ 3, upper = +∞ for j ≡ 6 (mod 10) and z₇ fixed at z₀[7] = 0.25.
fn seeded_problem() -> QpProblem {
    let n = 50;
    let mut rng = Lcg(7);
    let m = rng.sparse(60, n, 3);
    let mut dense = vec![vec![0.0; n]; n];
    for (a, row) in dense.iter_mut().enumerate() {
        row[a] = 0.1;
    }
    for r in &csc_rows(&m) {
        for &(a, va) in r {
            for &(b, vb) in r {
                dense[a][b] += va * vb;
            }
        }
    }
    let (mut i, mut j, mut v) = (Vec::new(), Vec::new(), Vec::new());
    for (a, row) in dense.iter().enumerate() {
        for (b, &x) in row.iter().enumerate().skip(a) {
            if x != 0.0 {
                i.push(a);
                j.push(b);
                v.push(x);
            }
        }
    }
    let p = CscMatrix::new_from_triplets(n, n, i, j, v);
    let q = (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect();
    let mut z0: Vec<f64> = (0..n).map(|_| rng.uniform(-0.5, 0.5)).collect();
    z0[7] = 0.25;
    let a_eq = rng.sparse(8, n, 5);
    let b_eq = mul(&a_eq, &z0);
    let a_ineq = rng.sparse(8, n, 5);
    let mut b_ineq: Vec<f64> = mul(&a_ineq, &z0)
        .iter()
        .map(|b| b + rng.uniform(0.0, 0.3))
        .collect();
    b_ineq[3] = INF;
    let mut lower: Vec<f64> = (0..n)
        .map(|j| if j % 10 == 3 { -INF } else { -1.0 })
        .collect();
    let mut upper: Vec<f64> = (0..n)
        .map(|j| if j % 10 == 6 { INF } else { 1.0 })
        .collect();
    lower[7] = 0.25;
    upper[7] = 0.25;
    QpProblem::new(p, q)
        .with_equalities(a_eq, b_eq)
        .with_inequalities(a_ineq, b_ineq)
        .with_bounds(lower, upper)
}

/// The rows of a CSC matrix as (column, value) lists.
fn csc_rows(a: &CscMatrix) -> Vec<Vec<(usize, f64)>> {
    let mut rows = vec![Vec::new(); a.m];
    for col in 0..a.n {
        for k in a.colptr[col]..a.colptr[col + 1] {
            rows[a.rowval[k]].push((col, a.nzval[k]));
        }
    }
    rows
}

/// Rewrites the JSON file: `cargo test regenerate_reference -- --ignored`.
#[test]
#[ignore]
fn regenerate_reference() {
    let problem = seeded_problem();
    let s = solve(&problem, QpBackend::Clarabel, &QpSettings::default()).unwrap();
    assert_eq!(s.status, QpStatus::Solved);
    let json = serde_json::to_string(&Reference {
        problem,
        clarabel_z: s.z,
    })
    .unwrap();
    std::fs::write(
        format!("{}/{REFERENCE_PATH}", env!("CARGO_MANIFEST_DIR")),
        json + "\n",
    )
    .unwrap();
}

#[test]
fn seeded_box_equality_qp_backends_agree() {
    let reference: Reference =
        serde_json::from_str(include_str!("testdata/box_equality_50.json")).unwrap();
    let problem = &reference.problem;
    assert_eq!(
        problem,
        &seeded_problem(),
        "the JSON file is the seeded problem"
    );
    assert_eq!(problem.b_ineq[3], INF, "null reads back as +inf");

    let mut z = Vec::new();
    for backend in BACKENDS {
        let s = solve(problem, backend, &QpSettings::default()).unwrap();
        assert_eq!(s.status, QpStatus::Solved, "{backend}");
        assert!(max_violation(problem, &s.z) < 1e-6, "{backend}");
        assert!(max_diff(&s.z, &reference.clarabel_z) < 1e-5, "{backend}");
        z.push(s.z);
    }
    assert!(max_diff(&z[0], &z[1]) < 1e-5);
    let at_bound = (0..50)
        .filter(|&j| (z[0][j].abs() - 1.0).abs() < 1e-6)
        .count();
    assert!(at_bound >= 3, "the box binds ({at_bound} variables at ±1)");
}

/// z₁ + z₂ = 3 with 0 ≤ z ≤ 1 has no solution; so has any crossed bound.
#[test]
fn infeasible_qp_is_a_status() {
    let p = CscMatrix::identity(2);
    let problem = QpProblem::new(p, vec![0.0, 0.0])
        .with_equalities(CscMatrix::from(&[[1.0, 1.0]]), vec![3.0])
        .with_bounds(vec![0.0, 0.0], vec![1.0, 1.0]);
    let crossed = problem.clone().with_bounds(vec![0.0, 2.0], vec![1.0, 1.0]);
    for backend in BACKENDS {
        let s = solve(&problem, backend, &QpSettings::default()).unwrap();
        assert_eq!(s.status, QpStatus::PrimalInfeasible, "{backend}");
        assert!(s.z.is_empty() && s.objective.is_nan());

        let s = solve(&crossed, backend, &QpSettings::default()).unwrap();
        assert_eq!(s.status, QpStatus::PrimalInfeasible, "{backend}");
        assert_eq!(s.iterations, 0);
    }
}

/// min −z₁ + 0·z₂² over z₁ ≥ 0 is unbounded below.
#[test]
fn unbounded_qp_is_dual_infeasible() {
    let p = CscMatrix::new(2, 2, vec![0, 0, 1], vec![1], vec![1.0]);
    let problem = QpProblem::new(p, vec![-1.0, 0.0]).with_bounds(vec![0.0, -INF], vec![INF, INF]);
    for backend in BACKENDS {
        let s = solve(&problem, backend, &QpSettings::default()).unwrap();
        assert_eq!(s.status, QpStatus::DualInfeasible, "{backend}");
    }
}

#[test]
fn chomp_metric_matches_hand_matrices() {
    // Upper triangles of the T = 3 matrices written in `chomp_metric`'s documentation.
    let velocity = CscMatrix::from(&[[2.0, -1.0, 0.0], [0.0, 2.0, -1.0], [0.0, 0.0, 1.0]]);
    let acceleration = CscMatrix::from(&[[6.0, -4.0, 1.0], [0.0, 5.0, -2.0], [0.0, 0.0, 1.0]]);
    assert_eq!(chomp_metric(3, 1, FiniteDifference::Velocity), velocity);
    assert_eq!(
        chomp_metric(3, 1, FiniteDifference::Acceleration),
        acceleration
    );

    // D = 2 interleaves the dimensions: A ⊗ I₂ with z = (ξ₁ˣ, ξ₁ʸ, ξ₂ˣ, ξ₂ʸ).
    let kron = CscMatrix::from(&[
        [2.0, 0.0, -1.0, 0.0],
        [0.0, 2.0, 0.0, -1.0],
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    assert_eq!(chomp_metric(2, 2, FiniteDifference::Velocity), kron);
}

#[test]
fn malformed_input_is_an_error() {
    let good = QpProblem::new(CscMatrix::identity(3), vec![0.0; 3]);
    let settings = QpSettings::default();
    let err = |p: &QpProblem| solve(p, QpBackend::Clarabel, &settings).unwrap_err();

    let p = good
        .clone()
        .with_equalities(CscMatrix::identity(2), vec![0.0; 2]);
    let e = err(&p);
    assert_eq!(e.to_string(), "A_eq is 2×2, expected 2×3");

    let p = QpProblem {
        q: vec![0.0; 2],
        ..good.clone()
    };
    assert_eq!(err(&p).to_string(), "q has 2 entries, expected 3");

    let mut p = good.clone();
    p.p.nzval[1] = f64::NAN;
    assert!(matches!(
        err(&p),
        QpError::MatrixValue {
            name: "P",
            row: 1,
            col: 1,
            ..
        }
    ));
    assert_eq!(
        err(&p).to_string(),
        "P (3×3) has entry (1, 1) = NaN; entries must be finite"
    );

    let p = QpProblem {
        p: CscMatrix::from(&[[1.0, 0.0], [1.0, 1.0]]),
        q: vec![0.0; 2],
        ..QpProblem::new(CscMatrix::identity(2), vec![0.0; 2])
    };
    assert_eq!(
        err(&p).to_string(),
        "P (2×2) has an entry at (1, 0) below the diagonal; store the upper triangle only"
    );

    let p = good
        .clone()
        .with_bounds(vec![0.0, f64::NAN, 0.0], vec![1.0; 3]);
    assert_eq!(
        err(&p).to_string(),
        "lower (3 entries) has lower[1] = NaN; expected a number or ±inf"
    );

    let mut p = good.clone();
    p.p.rowval[2] = 7;
    assert!(
        err(&p)
            .to_string()
            .starts_with("P (3×3) is not valid CSC: row index 7")
    );
}

#[test]
fn bad_settings_are_an_error() {
    let problem = QpProblem::new(CscMatrix::identity(1), vec![1.0]);
    let mut settings = QpSettings {
        time_limit: Some(-1.0),
        ..QpSettings::default()
    };
    let e = solve(&problem, QpBackend::Osqp, &settings).unwrap_err();
    assert_eq!(
        e.to_string(),
        "QP setting time_limit = -1: must be positive"
    );
    settings.time_limit = Some(10.0);
    settings.osqp.eps_abs = f64::NAN;
    assert!(matches!(
        solve(&problem, QpBackend::Osqp, &settings),
        Err(QpError::Setting {
            name: "osqp.eps_abs",
            ..
        })
    ));
}

#[test]
fn settings_read_from_partial_tables() {
    let s: QpSettings = serde_json::from_str(r#"{"osqp": {"polish": false}}"#).unwrap();
    assert!(!s.osqp.polish);
    assert_eq!(s.osqp.eps_abs, 1e-8);
    assert_eq!(s.clarabel, QpSettings::default().clarabel);
    assert!(serde_json::from_str::<QpSettings>(r#"{"tolerance": 1}"#).is_err());
    let b: Vec<QpBackend> = serde_json::from_str(r#"["clarabel", "osqp"]"#).unwrap();
    assert_eq!(b, BACKENDS);
    assert_eq!(
        serde_json::to_string(&QpStatus::PrimalInfeasible).unwrap(),
        r#""primal_infeasible""#
    );
}

/// An oracle-sized step: T = 50 waypoints × 7 joints (n = 350), P = 10 · A_velocity,
/// q ∈ [−5, 5)ⁿ; 3 endpoint equalities on the last waypoint, 50 collision rows (7 entries
/// each, margin slack [0.01, 0.1)), one dense budget row, trust region |Δ| ≤ 0.05.
fn oracle_sized_problem() -> QpProblem {
    let (t, d) = (50, 7);
    let n = t * d;
    let mut rng = Lcg(11);
    let mut p = chomp_metric(t, d, FiniteDifference::Velocity);
    p.nzval.iter_mut().for_each(|v| *v *= 10.0);
    let q = (0..n).map(|_| rng.uniform(-5.0, 5.0)).collect();

    let (mut i, mut j, mut v) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..3 {
        for k in 0..d {
            i.push(r);
            j.push(n - d + k);
            v.push(rng.uniform(-1.0, 1.0));
        }
    }
    let a_eq = CscMatrix::new_from_triplets(3, n, i, j, v);

    let (mut i, mut j, mut v) = (Vec::new(), Vec::new(), Vec::new());
    for w in 0..t {
        for k in 0..d {
            i.push(w);
            j.push(w * d + k);
            v.push(rng.uniform(-1.0, 1.0));
        }
    }
    for col in 0..n {
        i.push(t);
        j.push(col);
        v.push(rng.uniform(0.0, 1.0));
    }
    let a_ineq = CscMatrix::new_from_triplets(t + 1, n, i, j, v);
    let mut b_ineq: Vec<f64> = (0..t).map(|_| rng.uniform(0.01, 0.1)).collect();
    b_ineq.push(0.5);

    QpProblem::new(p, q)
        .with_equalities(a_eq, vec![0.0; 3])
        .with_inequalities(a_ineq, b_ineq)
        .with_bounds(vec![-0.05; n], vec![0.05; n])
}

/// Timing of an oracle-sized solve: `cargo test --release oracle_sized -- --ignored --nocapture`.
#[test]
#[ignore]
fn oracle_sized_solve_times() {
    let problem = oracle_sized_problem();
    let mut z = Vec::new();
    for backend in BACKENDS {
        let mut solver = QpSolver::new(backend, QpSettings::default());
        let mut micros: Vec<f64> = (0..25)
            .map(|_| {
                let s = solver.solve(&problem).unwrap();
                assert_eq!(s.status, QpStatus::Solved, "{backend}");
                s.seconds * 1e6
            })
            .collect();
        micros.sort_by(f64::total_cmp);
        let start = Instant::now();
        let s = solve(&problem, backend, &QpSettings::default()).unwrap();
        println!(
            "{backend}: median {:.0} µs (min {:.0}) over 25 kept-solver solves, fresh solve() {:.0} µs, \
             {} iterations, max violation {:.1e}, objective {:.9}",
            micros[12],
            micros[0],
            start.elapsed().as_secs_f64() * 1e6,
            s.iterations,
            max_violation(&problem, &s.z),
            s.objective
        );
        assert!(max_violation(&problem, &s.z) < 1e-6);
        z.push(s.z);
    }
    println!("max |z_clarabel − z_osqp| = {:.1e}", max_diff(&z[0], &z[1]));
    assert!(max_diff(&z[0], &z[1]) < 1e-5);
}
