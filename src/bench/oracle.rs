//! `legible bench oracle`: one legible-reach problem (same T, observer, constraints and
//! initial guess) solved by Drake's NLP solvers (SNOPT and IPOPT, those this pydrake has), by
//! the oracle with OSQP inside and by the oracle with Clarabel inside. Each Drake solve is
//! capped in wall time; a capped one reports "> cap" and the best feasible legibility it had
//! reached, so the table exists at the study's own size (T = 40), where SNOPT has not finished
//! in 13 minutes.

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
    /// Median wall time over the repeats (s); the cap where `capped`.
    pub median_secs: f64,
    /// Whether the solver was stopped at the time cap (its legibility is the best feasible one
    /// it had reached; its time a lower bound).
    pub capped: bool,
    /// median_secs of the first row / this row's (a bound where either is capped).
    pub speedup_vs_first: f64,
}

/// Runs the methods `repeats` times each on the reach to block `target`, each Drake solve
/// capped at `cap_secs`.
pub fn bench_oracle(
    arm: Arc<DrakeArm>,
    settings: &OracleSettings,
    pregrasp_height_m: f64,
    target: usize,
    repeats: usize,
    cap_secs: f64,
) -> Result<Vec<BenchRow>, EngineError> {
    let home = arm.home()?;
    let (lower, upper) = arm.joint_limits()?;
    let objects = arm.object_positions()?;
    let goals: Vec<_> = objects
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
            priors: vec![1.0; objects.len()],
        },
        dt_secs: settings.dt_secs(),
        budget: settings.budget
            * crate::legibility::predictability_cost(&predictable_ee, settings.dt_secs()),
        lower,
        upper,
        collision_margin_m: settings.collision_margin_m,
    };
    let solvers = available_nlp_solvers()?;
    let nlp_solvers: Vec<&str> = ["snopt", "ipopt"]
        .into_iter()
        .filter(|name| solvers.iter().any(|s| s == name))
        .collect();
    if nlp_solvers.is_empty() {
        return Err(EngineError::Input {
            call: "bench oracle".into(),
            message: "Drake offers neither SNOPT nor IPOPT".into(),
        });
    }

    let mut table = Vec::new();
    for nlp_solver in nlp_solvers {
        let mut rows = Vec::new();
        let mut times = Vec::new();
        for _ in 0..repeats {
            let (result, legibility, trajectory) =
                solve_with_drake(&problem, &initial, nlp_solver, 1e-6, Some(cap_secs))?;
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
        let mut entry = row(&rows, &times);
        if entry.status == "time_limit" {
            entry.capped = true;
            entry.median_secs = cap_secs;
        }
        table.push(entry);
    }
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
        capped: false,
        speedup_vs_first: 1.0,
    }
}

/// The table as text.
pub fn format_table(rows: &[BenchRow]) -> String {
    let mut text = format!(
        "{:<36} {:>10} {:>13} {:>10} {:>16} {:>11} {:>9}\n",
        "method", "legibility", "max violation", "iterations", "status", "median (s)", "speed-up"
    );
    let first_capped = rows.first().is_some_and(|row| row.capped);
    for row in rows {
        let time = match row.capped {
            true => format!("> {:.0}", row.median_secs),
            false => format!("{:.3}", row.median_secs),
        };
        let bound = match (first_capped, row.capped) {
            (true, false) => ">",
            (false, true) => "<",
            (true, true) => "~",
            (false, false) => "",
        };
        text += &format!(
            "{:<36} {:>10.5} {:>13.2e} {:>10} {:>16} {:>11} {:>8}\n",
            row.method,
            row.legibility,
            row.max_violation,
            row.iterations,
            row.status,
            time,
            format!("{bound}{:.1}×", row.speedup_vs_first)
        );
    }
    text + "(a capped Drake solve: \"> cap\" and the best feasible legibility it had reached)\n"
}
