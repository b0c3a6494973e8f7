//! `legible bench oracle`: one legible-reach problem (same T, observer, constraints and
//! initial guess) solved by Drake's NLP solver (SNOPT, or IPOPT where SNOPT is absent), by the
//! oracle with OSQP inside and by the oracle with Clarabel inside.

use std::sync::Arc;

use serde::Serialize;

use crate::engine::drake_nlp::available_nlp_solvers;
use crate::engine::{DrakeArm, EngineError};
use crate::legibility::ObserverModel;
use crate::oracle::initial_guess::predictable_trajectory;
use crate::oracle::optimizer::optimize;
use crate::oracle::problem::LegibleReach;
use crate::oracle::qp::QpBackend;
use crate::oracle::reference::solve_with_drake;
use crate::oracle::{OracleSettings, pregrasp};

/// One row of the table.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    pub method: String,
    pub legibility: f64,
    /// Worst violation of the plan's constraints (budget, endpoint, limits, clearance).
    pub max_violation: f64,
    /// QP iterations for the oracle, distinct evaluations for the NLP.
    pub iterations: usize,
    pub status: String,
    /// Median wall time over the repeats (s).
    pub median_secs: f64,
    /// median_secs of the first row / this row's.
    pub speedup_vs_first: f64,
}

/// Runs the three methods `repeats` times each on the reach to block `target`.
pub fn bench_oracle(
    arm: Arc<DrakeArm>,
    settings: &OracleSettings,
    pregrasp_height_m: f64,
    target: usize,
    repeats: usize,
) -> Result<Vec<BenchRow>, EngineError> {
    let home = arm.home()?;
    let (lower, upper) = arm.joint_limits()?;
    let blocks = arm.object_positions()?;
    let goals: Vec<_> = blocks
        .iter()
        .map(|b| pregrasp(*b, pregrasp_height_m))
        .collect();
    let initial = predictable_trajectory(
        &arm,
        home,
        goals[target],
        settings.waypoints,
        (&lower, &upper),
    )?
    .ok_or_else(|| EngineError::Input {
        call: "bench oracle".into(),
        message: "the target is unreachable".into(),
    })?;
    let predictable_ee: Vec<_> = arm
        .fk_jacobian(&initial)?
        .iter()
        .map(|k| k.position)
        .collect();
    let problem = LegibleReach {
        arm: Arc::clone(&arm),
        goals,
        target,
        observer: ObserverModel {
            rationality: settings.observer_rationality,
            priors: vec![1.0; blocks.len()],
        },
        dt_secs: settings.dt_secs(),
        budget: settings.budget
            * crate::legibility::predictability_cost(&predictable_ee, settings.dt_secs()),
        lower,
        upper,
        collision_margin_m: settings.collision_margin_m,
    };
    let solvers = available_nlp_solvers()?;
    let nlp_solver = ["snopt", "ipopt"]
        .into_iter()
        .find(|name| solvers.iter().any(|s| s == name))
        .ok_or_else(|| EngineError::Input {
            call: "bench oracle".into(),
            message: "Drake offers neither SNOPT nor IPOPT".into(),
        })?;

    let mut rows = Vec::new();
    let mut times = Vec::new();
    for _ in 0..repeats {
        let (result, legibility, trajectory) =
            solve_with_drake(&problem, &initial, nlp_solver, 1e-6)?;
        let violations = problem.violations(&trajectory, &problem.evaluate(&trajectory)?);
        times.push(result.seconds);
        rows.push((
            format!("Drake MathematicalProgram + {}", nlp_solver.to_uppercase()),
            legibility,
            violations.worst(),
            result.evaluations,
            result.status,
        ));
    }
    let mut table = vec![row(&rows, &times)];
    for (backend, name) in [
        (QpBackend::Osqp, "oracle + OSQP"),
        (QpBackend::Clarabel, "oracle + Clarabel"),
    ] {
        let settings = OracleSettings {
            qp_solver: backend,
            ..settings.clone()
        };
        let mut rows = Vec::new();
        let mut times = Vec::new();
        for _ in 0..repeats {
            let outcome = optimize(&problem, &settings, &home, initial.clone())?;
            times.push(outcome.seconds);
            rows.push((
                name.to_string(),
                outcome.legibility,
                outcome.violations.worst(),
                outcome.iterations.len(),
                format!("{:?}", outcome.status),
            ));
        }
        table.push(row(&rows, &times));
    }
    let first = table[0].median_secs;
    for entry in &mut table {
        entry.speedup_vs_first = first / entry.median_secs;
    }
    Ok(table)
}

/// The repeats of one method as one row: the last run's numbers (every run is deterministic)
/// and the median time.
fn row(runs: &[(String, f64, f64, usize, String)], times: &[f64]) -> BenchRow {
    let (method, legibility, max_violation, iterations, status) =
        runs.last().expect("at least one repeat").clone();
    BenchRow {
        method,
        legibility,
        max_violation,
        iterations,
        status,
        median_secs: crate::stats::median(times).expect("at least one repeat"),
        speedup_vs_first: 1.0,
    }
}

/// The table as text.
pub fn format_table(rows: &[BenchRow]) -> String {
    let mut text = format!(
        "{:<36} {:>10} {:>13} {:>10} {:>16} {:>11} {:>9}\n",
        "method", "legibility", "max violation", "iterations", "status", "median (s)", "speed-up"
    );
    for row in rows {
        text += &format!(
            "{:<36} {:>10.5} {:>13.2e} {:>10} {:>16} {:>11.3} {:>8.1}×\n",
            row.method,
            row.legibility,
            row.max_violation,
            row.iterations,
            row.status,
            row.median_secs,
            row.speedup_vs_first
        );
    }
    text
}
