//! A legible reach planned end to end: goals from the task (block reach: above its blocks), the predictable motion as the
//! first iterate, the optimizer, and the plan file `legible plan` writes (DESIGN.md).

use std::collections::BTreeMap;
use std::sync::Arc;

use serde::Serialize;

use super::initial_guess::predictable_trajectory;
use super::optimizer::optimize;
use super::outcome::{PlanOutcome, PlanStatus};
use super::problem::LegibleReach;
use crate::engine::{DrakeArm, EngineError, Vec3};
use crate::legibility::{ObserverModel, legibility, predictability_cost};
use crate::settings::OracleSettings;

/// The pre-grasp pose above a block centre: the goal the observer reasons about.
pub fn pregrasp(block: Vec3, height_m: f64) -> Vec3 {
    [block[0], block[1], block[2] + height_m]
}

/// A planned reach, with the predictable motion it started from.
#[derive(Debug, Clone)]
pub struct Plan {
    pub target: usize,
    pub goals: Vec<Vec3>,
    pub settings: OracleSettings,
    pub predictable_legibility: f64,
    pub predictable_cost: f64,
    pub predictable_ee_path: Vec<Vec3>,
    pub outcome: PlanOutcome,
}

/// Why no plan could be made (an infeasible or unreachable plan is a [`PlanStatus`], not this).
#[derive(Debug, thiserror::Error)]
pub enum OracleError {
    #[error(transparent)]
    Engine(#[from] EngineError),
    /// Settings `validate` refuses, each `oracle.<key>: <why>`.
    #[error("invalid oracle settings: {}", .0.join("; "))]
    Settings(Vec<String>),
}

/// Plans the most legible reach to `goals[target]` among `goals` (any number; block reach's
/// are its blocks' pre-grasp poses, see [`pregrasp`]), the observer's priors uniform.
pub fn plan_reach(
    arm: &Arc<DrakeArm>,
    goals: &[Vec3],
    target: usize,
    settings: &OracleSettings,
) -> Result<Plan, OracleError> {
    let mut problems = Vec::new();
    settings.validate(&mut crate::settings::Problems::new(&mut problems));
    if !problems.is_empty() {
        return Err(OracleError::Settings(
            problems
                .iter()
                .map(|p| format!("oracle.{}: {}", p.key, p.message))
                .collect(),
        ));
    }
    let home = arm.home()?;
    let (lower, upper) = arm.joint_limits()?;
    let goals = goals.to_vec();
    let observer = ObserverModel {
        rationality: settings.observer_rationality,
        priors: vec![1.0; goals.len()],
    };
    let dt_secs = settings.dt_secs();
    let predictable = predictable_trajectory(
        arm,
        home,
        goals[target],
        settings.waypoints,
        (&lower, &upper),
    )?;
    let Some(predictable) = predictable else {
        return Ok(unplanned(target, goals, settings, PlanStatus::Unreachable));
    };
    let problem_evaluation_path: Vec<Vec3> = arm
        .fk_jacobian(&predictable)?
        .iter()
        .map(|k| k.position)
        .collect();
    let predictable_cost = predictability_cost(&problem_evaluation_path, dt_secs);
    let predictable_legibility =
        legibility(&observer, &goals, target, &problem_evaluation_path, dt_secs);
    let budget = settings.budget * predictable_cost;
    let problem = LegibleReach {
        arm: Arc::clone(arm),
        goals: goals.clone(),
        target,
        observer,
        dt_secs,
        budget,
        lower,
        upper,
        collision_margin_m: settings.collision_margin_m,
    };
    let outcome = if settings.budget < 1.0 {
        // The straight constant-speed path minimizes C between fixed endpoints: nothing fits.
        let evaluation = problem.evaluate(&predictable)?;
        PlanOutcome {
            status: PlanStatus::Infeasible,
            legibility: evaluation.legibility,
            predictability_cost: evaluation.cost,
            budget,
            violations: problem.violations(&predictable, &evaluation),
            ee_path: evaluation.ee_path,
            joint_path: predictable,
            iterations: Vec::new(),
            seconds: 0.0,
        }
    } else {
        optimize(&problem, settings, &home, predictable)?
    };
    Ok(Plan {
        target,
        goals,
        settings: settings.clone(),
        predictable_legibility,
        predictable_cost,
        predictable_ee_path: problem_evaluation_path,
        outcome,
    })
}

fn unplanned(
    target: usize,
    goals: Vec<Vec3>,
    settings: &OracleSettings,
    status: PlanStatus,
) -> Plan {
    Plan {
        target,
        goals,
        settings: settings.clone(),
        predictable_legibility: f64::NAN,
        predictable_cost: f64::NAN,
        predictable_ee_path: Vec::new(),
        outcome: PlanOutcome {
            status,
            legibility: f64::NAN,
            predictability_cost: f64::NAN,
            budget: f64::NAN,
            violations: Default::default(),
            joint_path: Vec::new(),
            ee_path: Vec::new(),
            iterations: Vec::new(),
            seconds: 0.0,
        },
    }
}

/// `plan.json`: DESIGN.md's plan fields (metres, seconds, radians, world frame).
#[derive(Debug, Clone, Serialize)]
pub struct PlanFile<'a> {
    pub target: &'a str,
    pub goals: BTreeMap<&'a str, Vec3>,
    pub joint_path: &'a [crate::engine::Joints],
    pub ee_path: &'a [Vec3],
    pub duration: f64,
    pub observer_rationality: f64,
    pub legibility: f64,
    pub predictable_legibility: f64,
    pub predictability_cost: f64,
    pub budget: f64,
    pub status: PlanStatus,
    pub iterations: usize,
    pub seconds: f64,
    pub max_violation: f64,
    pub violations: &'a super::problem::Violations,
    pub settings: &'a OracleSettings,
    pub iteration_log: &'a [super::outcome::IterationRecord],
}

impl Plan {
    /// The plan file, `goal_names` naming the goals in order.
    pub fn file<'a>(&'a self, goal_names: &'a [String]) -> PlanFile<'a> {
        PlanFile {
            target: &goal_names[self.target],
            goals: goal_names
                .iter()
                .map(String::as_str)
                .zip(self.goals.iter().copied())
                .collect(),
            joint_path: &self.outcome.joint_path,
            ee_path: &self.outcome.ee_path,
            duration: self.settings.duration_secs,
            observer_rationality: self.settings.observer_rationality,
            legibility: self.outcome.legibility,
            predictable_legibility: self.predictable_legibility,
            predictability_cost: self.outcome.predictability_cost,
            budget: self.outcome.budget,
            status: self.outcome.status,
            iterations: self.outcome.iterations.len(),
            seconds: self.outcome.seconds,
            max_violation: self.outcome.violations.worst(),
            violations: &self.outcome.violations,
            settings: &self.settings,
            iteration_log: &self.outcome.iterations,
        }
    }
}
