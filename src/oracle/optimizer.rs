//! The covariant (CHOMP-style) ascent on legibility, one QP per iteration (DESIGN.md):
//!
//! ```text
//! min_Δ  ½ η Δᵀ A Δ + ½ κ ‖q + Δ − q_home‖² − ∇legibilityᵀ Δ
//! s.t.   J_T Δ_T = G* − x(q_T)                          endpoint, linearized
//!        ∇Cᵀ Δ ≤ β − C                                  budget, linearized
//!        −∇φ_kᵀ Δ_t ≤ φ_k − margin                      pairs with φ_k < window
//!        max(lower − q, −s) ≤ Δ ≤ min(upper − q, s)     limits and the largest joint step s
//! ```
//!
//! over the free waypoints Δ = (Δ_1, …, Δ_T) (q_0 is fixed), A = KᵀK CHOMP's metric, κ a small
//! pull toward the home posture (it fixes the redundant joints the objective leaves free; the
//! reported legibility does not include it). A step is accepted when it lowers the merit
//! m(ξ) = −legibility + κ-term + μ · (violations); then η shrinks, otherwise it grows and the
//! step is retried (η × 0.7 after an accepted step, × 2 after a rejected one). The run stops
//! when m improved by less than the relative tolerance over the last
//! [`CONVERGENCE_WINDOW`] accepted steps (converged), at the iteration limit, or when the QP is
//! infeasible.
//!
//! The linearized constraints leave a second-order violation after each step, which an exact
//! penalty merit would punish (the Maratos effect: steps along a curved constraint such as the
//! budget get rejected). So every candidate gets a second-order correction before the merit is
//! compared: the same QP without the legibility term, min ½ Δᵀ (A + κI) Δ under the constraints
//! linearized at the candidate (a Gauss–Newton projection onto the constraint set). The final
//! plan is projected the same way until it is feasible to [`FEASIBILITY_TOLERANCE`].

use std::time::Instant;

use super::outcome::{IterationRecord, PlanOutcome, PlanStatus};
use super::problem::{Evaluation, LegibleReach};
use super::qp::{CscMatrix, QpProblem, QpSettings, QpSolver, QpStatus, chomp_metric};
use crate::engine::{ARM_JOINTS, EngineError, Joints};
use crate::settings::OracleSettings;

/// Weight κ of the home-posture pull (1/rad²).
pub const POSTURE_WEIGHT: f64 = 1e-3;
/// η is never raised beyond this: the step would be numerically zero.
const MAX_STEP_COST: f64 = 1e8;
/// η after an accepted step, and after a rejected one (a factor).
const STEP_COST_DECREASE: f64 = 0.7;
const STEP_COST_INCREASE: f64 = 2.0;
/// Converged when the merit improved by less than the relative tolerance over this many
/// accepted steps.
pub const CONVERGENCE_WINDOW: usize = 10;
/// The plan's constraints hold to this after the final projection (m, rad, m²/s).
pub const FEASIBILITY_TOLERANCE: f64 = 1e-9;
const MAX_PROJECTIONS: usize = 20;

/// Maximizes legibility from `initial` (T + 1 waypoints, `initial[0]` the fixed start).
pub fn optimize(
    problem: &LegibleReach,
    settings: &OracleSettings,
    home: &Joints,
    initial: Vec<Joints>,
) -> Result<PlanOutcome, EngineError> {
    let started = Instant::now();
    let steps = initial.len() - 1;
    let metric = chomp_metric(steps, ARM_JOINTS, settings.metric);
    let mut solver = QpSolver::new(settings.qp_solver, QpSettings::default());
    let mut trajectory = initial;
    let mut evaluation = problem.evaluate(&trajectory)?;
    let mut merit = merit_of(problem, settings, home, &trajectory, &evaluation);
    let mut step_cost = settings.initial_step_cost;
    let mut records = Vec::new();
    let mut status = PlanStatus::IterationLimit;
    let mut merit_history = Vec::new();
    for iteration in 0..settings.max_iterations {
        let iteration_started = Instant::now();
        let qp = step_problem(
            problem,
            settings,
            home,
            &trajectory,
            &evaluation,
            &metric,
            step_cost,
        );
        let solution = match solver.solve(&qp) {
            Ok(solution) => solution,
            Err(error) => {
                records.push(IterationRecord::failed(
                    iteration,
                    step_cost,
                    error.to_string(),
                    iteration_started,
                ));
                status = PlanStatus::SolverFailure;
                break;
            }
        };
        if !solution.status.is_solved() {
            let infeasible = solution.status.is_infeasible();
            records.push(IterationRecord::rejected(
                iteration,
                step_cost,
                solution.status,
                iteration_started,
            ));
            if infeasible {
                status = PlanStatus::Infeasible;
                break;
            }
            step_cost *= STEP_COST_INCREASE;
            if step_cost > MAX_STEP_COST {
                status = PlanStatus::SolverFailure;
                break;
            }
            continue;
        }
        let mut candidate = apply_step(&trajectory, &solution.z);
        let mut candidate_evaluation = problem.evaluate(&candidate)?;
        // Second-order correction: take back the violation the linearization left.
        if problem
            .violations(&candidate, &candidate_evaluation)
            .worst()
            > FEASIBILITY_TOLERANCE
            && let Correction::Corrected {
                trajectory,
                evaluation,
                ..
            } = correct(
                problem,
                settings,
                home,
                &candidate,
                &candidate_evaluation,
                &metric,
                &mut solver,
            )?
        {
            (candidate, candidate_evaluation) = (trajectory, evaluation);
        }
        let candidate_merit = merit_of(problem, settings, home, &candidate, &candidate_evaluation);
        let improvement = merit - candidate_merit;
        let accepted = improvement > 0.0;
        records.push(IterationRecord {
            iteration,
            step_cost,
            qp_status: solution.status,
            qp_iterations: solution.iterations,
            accepted,
            legibility: candidate_evaluation.legibility,
            max_violation: problem
                .violations(&candidate, &candidate_evaluation)
                .worst(),
            seconds: iteration_started.elapsed().as_secs_f64(),
            message: None,
        });
        if accepted {
            trajectory = candidate;
            evaluation = candidate_evaluation;
            merit = candidate_merit;
            step_cost = (step_cost * STEP_COST_DECREASE).max(1e-6);
            merit_history.push(merit);
            if let Some(&earlier) = merit_history.iter().rev().nth(CONVERGENCE_WINDOW)
                && earlier - merit <= settings.relative_tolerance * merit.abs().max(1e-3)
            {
                status = PlanStatus::Converged;
                break;
            }
        } else {
            step_cost *= STEP_COST_INCREASE;
            if step_cost > MAX_STEP_COST {
                // No step lowers the merit: a local optimum up to the linearization.
                status = PlanStatus::Converged;
                break;
            }
        }
    }
    if matches!(status, PlanStatus::Converged | PlanStatus::IterationLimit) {
        let projected = project(
            problem,
            settings,
            home,
            trajectory,
            evaluation,
            &metric,
            &mut solver,
            &mut records,
        )?;
        (trajectory, evaluation) = projected;
        if problem.violations(&trajectory, &evaluation).worst() > FEASIBILITY_TOLERANCE {
            status = PlanStatus::Infeasible;
        }
    }
    let violations = problem.violations(&trajectory, &evaluation);
    Ok(PlanOutcome {
        status,
        legibility: evaluation.legibility,
        predictability_cost: evaluation.cost,
        budget: problem.budget,
        violations,
        ee_path: evaluation.ee_path,
        joint_path: trajectory,
        iterations: records,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// Repeats [`correct`] until the worst violation is at most [`FEASIBILITY_TOLERANCE`]; each
/// correction is recorded as an iteration.
#[allow(clippy::too_many_arguments)]
fn project(
    problem: &LegibleReach,
    settings: &OracleSettings,
    home: &Joints,
    mut trajectory: Vec<Joints>,
    mut evaluation: Evaluation,
    metric: &CscMatrix,
    solver: &mut QpSolver,
    records: &mut Vec<IterationRecord>,
) -> Result<(Vec<Joints>, Evaluation), EngineError> {
    for _ in 0..MAX_PROJECTIONS {
        if problem.violations(&trajectory, &evaluation).worst() <= FEASIBILITY_TOLERANCE {
            break;
        }
        let started = Instant::now();
        let iteration = records.len();
        match correct(
            problem,
            settings,
            home,
            &trajectory,
            &evaluation,
            metric,
            solver,
        )? {
            Correction::Corrected {
                trajectory: corrected,
                evaluation: corrected_evaluation,
                status,
                qp_iterations,
            } => {
                trajectory = corrected;
                evaluation = corrected_evaluation;
                records.push(IterationRecord {
                    iteration,
                    step_cost: 1.0,
                    qp_status: status,
                    qp_iterations,
                    accepted: true,
                    legibility: evaluation.legibility,
                    max_violation: problem.violations(&trajectory, &evaluation).worst(),
                    seconds: started.elapsed().as_secs_f64(),
                    message: Some("projection".into()),
                });
            }
            Correction::Failed(status) => {
                records.push(IterationRecord::rejected(iteration, 1.0, status, started));
                break;
            }
        }
    }
    Ok((trajectory, evaluation))
}

/// The result of one constraint-only QP.
enum Correction {
    Corrected {
        trajectory: Vec<Joints>,
        evaluation: Evaluation,
        status: QpStatus,
        qp_iterations: u32,
    },
    Failed(QpStatus),
}

/// One Gauss–Newton projection: min ½ Δᵀ (A + κI) Δ (+ the posture gradient) under the
/// constraints linearized at `trajectory`; the second-order correction of a step.
fn correct(
    problem: &LegibleReach,
    settings: &OracleSettings,
    home: &Joints,
    trajectory: &[Joints],
    evaluation: &Evaluation,
    metric: &CscMatrix,
    solver: &mut QpSolver,
) -> Result<Correction, EngineError> {
    let mut qp = step_problem(problem, settings, home, trajectory, evaluation, metric, 1.0);
    qp.q.iter_mut().for_each(|entry| *entry = 0.0);
    let solution = match solver.solve(&qp) {
        Ok(solution) if solution.status.is_solved() => solution,
        Ok(solution) => return Ok(Correction::Failed(solution.status)),
        Err(_) => return Ok(Correction::Failed(QpStatus::NumericalError)),
    };
    let corrected = apply_step(trajectory, &solution.z);
    let corrected_evaluation = problem.evaluate(&corrected)?;
    Ok(Correction::Corrected {
        trajectory: corrected,
        evaluation: corrected_evaluation,
        status: solution.status,
        qp_iterations: solution.iterations,
    })
}

/// ξ + Δ over the free waypoints (q_0 stays).
fn apply_step(trajectory: &[Joints], step: &[f64]) -> Vec<Joints> {
    trajectory
        .iter()
        .enumerate()
        .map(|(t, q)| {
            if t == 0 {
                *q
            } else {
                std::array::from_fn(|j| q[j] + step[(t - 1) * ARM_JOINTS + j])
            }
        })
        .collect()
}

/// m(ξ) = −legibility + ½ κ Σ_t ‖q_t − q_home‖² + μ · Σ violations.
fn merit_of(
    problem: &LegibleReach,
    settings: &OracleSettings,
    home: &Joints,
    trajectory: &[Joints],
    evaluation: &Evaluation,
) -> f64 {
    -evaluation.legibility
        + posture_term(home, trajectory)
        + settings.penalty * problem.violations(trajectory, evaluation).total()
}

/// ½ κ Σ_{t ≥ 1} ‖q_t − q_home‖².
pub fn posture_term(home: &Joints, trajectory: &[Joints]) -> f64 {
    0.5 * POSTURE_WEIGHT
        * trajectory[1..]
            .iter()
            .flat_map(|q| (0..ARM_JOINTS).map(move |j| (q[j] - home[j]).powi(2)))
            .sum::<f64>()
}

/// The QP of one iteration at `trajectory` with step cost η = `step_cost` (see the module doc);
/// variables are the steps of waypoints 1..T, waypoint-major.
pub fn step_problem(
    problem: &LegibleReach,
    settings: &OracleSettings,
    home: &Joints,
    trajectory: &[Joints],
    evaluation: &Evaluation,
    metric: &CscMatrix,
    step_cost: f64,
) -> QpProblem {
    let steps = trajectory.len() - 1;
    let n = steps * ARM_JOINTS;
    let index = |t: usize, j: usize| (t - 1) * ARM_JOINTS + j;

    // P = η A + κ I (upper triangle).
    let (mut rows, mut cols, mut values) = (Vec::new(), Vec::new(), Vec::new());
    for col in 0..n {
        for k in metric.colptr[col]..metric.colptr[col + 1] {
            rows.push(metric.rowval[k]);
            cols.push(col);
            values.push(step_cost * metric.nzval[k]);
        }
        rows.push(col);
        cols.push(col);
        values.push(POSTURE_WEIGHT);
    }
    let p = CscMatrix::new_from_triplets(n, n, rows, cols, values);

    let mut q = vec![0.0; n];
    for t in 1..=steps {
        for j in 0..ARM_JOINTS {
            q[index(t, j)] = -evaluation.legibility_gradient[t][j]
                + POSTURE_WEIGHT * (trajectory[t][j] - home[j]);
        }
    }

    // Endpoint: J_T Δ_T = −(x(q_T) − G*).
    let (mut rows, mut cols, mut values) = (Vec::new(), Vec::new(), Vec::new());
    for axis in 0..3 {
        for j in 0..ARM_JOINTS {
            rows.push(axis);
            cols.push(index(steps, j));
            values.push(evaluation.endpoint_jacobian[axis][j]);
        }
    }
    let a_eq = CscMatrix::new_from_triplets(3, n, rows, cols, values);
    let b_eq = evaluation.endpoint_error.map(|e| -e).to_vec();

    // Budget row, then one row per nearby collision pair.
    let (mut rows, mut cols, mut values) = (Vec::new(), Vec::new(), Vec::new());
    let mut b_ineq = vec![problem.budget - evaluation.cost];
    for t in 1..=steps {
        for j in 0..ARM_JOINTS {
            rows.push(0);
            cols.push(index(t, j));
            values.push(evaluation.cost_gradient[t][j]);
        }
    }
    let distances = &evaluation.distances;
    for t in 1..=steps {
        for pair in 0..distances.pairs {
            let k = t * distances.pairs + pair;
            if distances.distance[k] >= settings.collision_window_m {
                continue;
            }
            let row = b_ineq.len();
            for j in 0..ARM_JOINTS {
                rows.push(row);
                cols.push(index(t, j));
                values.push(-distances.gradient[k][j]);
            }
            b_ineq.push(distances.distance[k] - problem.collision_margin_m);
        }
    }
    let a_ineq = CscMatrix::new_from_triplets(b_ineq.len(), n, rows, cols, values);

    let s = settings.max_joint_step_rad;
    let mut lower = vec![0.0; n];
    let mut upper = vec![0.0; n];
    for t in 1..=steps {
        for j in 0..ARM_JOINTS {
            let q = trajectory[t][j];
            lower[index(t, j)] = (problem.lower[j] - q).max(-s).min(0.0);
            upper[index(t, j)] = (problem.upper[j] - q).min(s).max(0.0);
        }
    }
    QpProblem::new(p, q)
        .with_equalities(a_eq, b_eq)
        .with_inequalities(a_ineq, b_ineq)
        .with_bounds(lower, upper)
}
