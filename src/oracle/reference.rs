//! The same legible-reach problem handed to a general NLP solver (Drake's SNOPT or IPOPT):
//! the reference the optimizer is benchmarked against (`legible bench oracle`).
//!
//! Variables z = (q_1, …, q_T) waypoint-major (q_0 fixed), the optimizer's own objective
//! f = −legibility + ½ κ Σ ‖q_t − q_home‖², and every constraint without linearization or
//! window:
//!
//! ```text
//! g = [ C − β ≤ 0 ;  x(q_T) − G* = 0 (3 rows) ;  φ_k(q_t) − margin ≥ 0 for t = 1..T, every pair k ]
//! ```

use std::sync::Arc;

use super::optimizer::{POSTURE_WEIGHT, posture_term};
use super::problem::LegibleReach;
use crate::engine::drake_nlp::{NlpEvaluation, NlpProblem, NlpResult, solve_nlp};
use crate::engine::{ARM_JOINTS, EngineError, Joints};

/// The trajectory from z, with `start` as waypoint 0.
fn trajectory_of(start: &Joints, z: &[f64]) -> Vec<Joints> {
    std::iter::once(*start)
        .chain(
            z.chunks_exact(ARM_JOINTS)
                .map(|q| std::array::from_fn(|j| q[j])),
        )
        .collect()
}

/// f, g and their derivatives at z (see the module doc).
fn evaluate(
    problem: &LegibleReach,
    home: &Joints,
    z: &[f64],
) -> Result<NlpEvaluation, EngineError> {
    let trajectory = trajectory_of(home, z);
    let steps = trajectory.len() - 1;
    let n = steps * ARM_JOINTS;
    let evaluation = problem.evaluate(&trajectory)?;
    let pairs = evaluation.distances.pairs;
    let m = 1 + 3 + steps * pairs;
    let mut gradient = vec![0.0; n];
    for t in 1..=steps {
        for j in 0..ARM_JOINTS {
            gradient[(t - 1) * ARM_JOINTS + j] = -evaluation.legibility_gradient[t][j]
                + POSTURE_WEIGHT * (trajectory[t][j] - home[j]);
        }
    }
    let mut g = Vec::with_capacity(m);
    let mut jacobian = vec![0.0; m * n];
    g.push(evaluation.cost - problem.budget);
    for t in 1..=steps {
        for j in 0..ARM_JOINTS {
            jacobian[(t - 1) * ARM_JOINTS + j] = evaluation.cost_gradient[t][j];
        }
    }
    for axis in 0..3 {
        g.push(evaluation.endpoint_error[axis]);
        let row = 1 + axis;
        for j in 0..ARM_JOINTS {
            jacobian[row * n + (steps - 1) * ARM_JOINTS + j] =
                evaluation.endpoint_jacobian[axis][j];
        }
    }
    for t in 1..=steps {
        for pair in 0..pairs {
            let k = t * pairs + pair;
            let row = g.len();
            g.push(evaluation.distances.distance[k] - problem.collision_margin_m);
            for j in 0..ARM_JOINTS {
                jacobian[row * n + (t - 1) * ARM_JOINTS + j] = evaluation.distances.gradient[k][j];
            }
        }
    }
    Ok(NlpEvaluation {
        f: -evaluation.legibility + posture_term(home, &trajectory),
        gradient,
        g,
        jacobian,
    })
}

/// Solves the problem from `initial` (T + 1 waypoints) with Drake's `solver`; returns the
/// solver's result and the legibility of its trajectory.
pub fn solve_with_drake(
    problem: &LegibleReach,
    initial: &[Joints],
    solver: &str,
    tolerance: f64,
    time_limit_s: Option<f64>,
) -> Result<(NlpResult, f64, Vec<Joints>), EngineError> {
    let home = initial[0];
    let steps = initial.len() - 1;
    let pairs = problem.arm.pair_names().len();
    let inf = f64::INFINITY;
    let z0: Vec<f64> = initial[1..].iter().flatten().copied().collect();
    let nlp = NlpProblem {
        z_lower: (0..steps).flat_map(|_| problem.lower).collect(),
        z_upper: (0..steps).flat_map(|_| problem.upper).collect(),
        g_lower: [vec![-inf], vec![0.0; 3], vec![0.0; steps * pairs]].concat(),
        g_upper: [vec![0.0], vec![0.0; 3], vec![inf; steps * pairs]].concat(),
        z0,
    };
    let shared = Arc::new(problem.clone());
    let callback = Arc::clone(&shared);
    let result = solve_nlp(&nlp, solver, tolerance, 3000, time_limit_s, move |z| {
        evaluate(&callback, &home, z).map_err(|error| error.to_string())
    })?;
    let trajectory = trajectory_of(&home, &result.z);
    let legibility = shared.evaluate(&trajectory)?.legibility;
    Ok((result, legibility, trajectory))
}
