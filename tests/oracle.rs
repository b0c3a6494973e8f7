//! The oracle on the block-reach scene: gradients against finite differences, the optimized
//! plan against the predictable one with each constraint asserted, the two QP backends on a
//! QP saved from a real iteration, and an infeasible budget.

use std::path::Path;
use std::sync::Arc;

use legible::engine::{DrakeArm, Joints};
use legible::legibility::ObserverModel;
use legible::oracle::initial_guess::predictable_trajectory;
use legible::oracle::optimizer::step_problem;
use legible::oracle::problem::LegibleReach;
use legible::oracle::qp::{QpBackend, QpProblem, QpSettings, chomp_metric, solve};
use legible::oracle::{OracleSettings, PlanStatus, plan_reach, pregrasp};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod common;
use common::{block_reach_objects, block_reach_scene};

/// The scene's blocks at rest (studies/scenes/block_reach.xml).
const BLOCKS: [[f64; 3]; 2] = [[0.55, 0.10, 0.025], [0.55, -0.10, 0.025]];
const PREGRASP_HEIGHT_M: f64 = 0.10;

fn goals(blocks: [[f64; 3]; 2]) -> Vec<[f64; 3]> {
    blocks.map(|b| pregrasp(b, PREGRASP_HEIGHT_M)).to_vec()
}

/// The left-block problem and its predictable trajectory.
fn left_problem(arm: &Arc<DrakeArm>, settings: &OracleSettings) -> (LegibleReach, Vec<Joints>) {
    let (lower, upper) = arm.joint_limits().unwrap();
    let goals: Vec<[f64; 3]> = BLOCKS
        .iter()
        .map(|b| pregrasp(*b, PREGRASP_HEIGHT_M))
        .collect();
    let initial = predictable_trajectory(
        arm,
        arm.home().unwrap(),
        goals[0],
        settings.waypoints,
        (&lower, &upper),
    )
    .unwrap()
    .expect("the left pre-grasp pose is reachable");
    let problem = LegibleReach {
        arm: Arc::clone(arm),
        goals,
        target: 0,
        observer: ObserverModel {
            rationality: settings.observer_rationality,
            priors: vec![1.0, 1.0],
        },
        dt_secs: settings.dt_secs(),
        budget: 0.08,
        lower,
        upper,
        collision_margin_m: settings.collision_margin_m,
    };
    (problem, initial)
}

#[test]
fn every_gradient_matches_central_differences() {
    let arm = Arc::new(DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap());
    let settings = OracleSettings {
        waypoints: 12,
        ..OracleSettings::default()
    };
    let (problem, initial) = left_problem(&arm, &settings);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // A random trajectory near the predictable one (away from contact).
    let trajectory: Vec<Joints> = initial
        .iter()
        .enumerate()
        .map(|(t, q)| {
            if t == 0 {
                *q
            } else {
                q.map(|angle| angle + rng.random_range(-0.05..0.05))
            }
        })
        .collect();
    let at = problem.evaluate(&trajectory).unwrap();
    let pairs = at.distances.pairs;
    let h = 1e-6;
    let mut checked_pairs = 0;
    for _ in 0..12 {
        let t = rng.random_range(1..trajectory.len());
        let j = rng.random_range(0..7);
        let shifted = |sign: f64| {
            let mut moved = trajectory.clone();
            moved[t][j] += sign * h;
            problem.evaluate(&moved).unwrap()
        };
        let (plus, minus) = (shifted(1.0), shifted(-1.0));
        // Central differences at h = 1e-6: ε|f|/h ≈ 2e-10 |f| of rounding, h²|f‴|/6 of
        // truncation; 1e-6 of the value (at least 1e-2) is three orders above both.
        let close = |analytic: f64, numeric: f64, what: &str| {
            let error = (analytic - numeric).abs();
            assert!(
                error <= 1e-6 * numeric.abs().max(1e-2),
                "{what} at q[{t}][{j}]: {analytic} vs {numeric}"
            );
        };
        close(
            at.legibility_gradient[t][j],
            (plus.legibility - minus.legibility) / (2.0 * h),
            "∂legibility",
        );
        close(
            at.cost_gradient[t][j],
            (plus.cost - minus.cost) / (2.0 * h),
            "∂C",
        );
        if t == trajectory.len() - 1 {
            for axis in 0..3 {
                let numeric = (plus.endpoint_error[axis] - minus.endpoint_error[axis]) / (2.0 * h);
                close(at.endpoint_jacobian[axis][j], numeric, "∂endpoint");
            }
        }
        for pair in 0..pairs {
            let k = t * pairs + pair;
            if at.distances.distance[k] < 1e-3 {
                continue;
            }
            let numeric = (plus.distances.distance[k] - minus.distances.distance[k]) / (2.0 * h);
            close(at.distances.gradient[k][j], numeric, "∂φ");
            checked_pairs += 1;
        }
    }
    assert!(checked_pairs > 12);
}

#[test]
fn the_optimized_plan_is_more_legible_and_keeps_every_constraint() {
    let arm = Arc::new(DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap());
    let settings = OracleSettings::default();
    let plan = plan_reach(&arm, &goals(BLOCKS), 0, &settings).unwrap();
    let outcome = &plan.outcome;
    eprintln!(
        "EXP status {:?} L {:.5} pred {:.5} iters {} secs {:.2}",
        outcome.status,
        outcome.legibility,
        plan.predictable_legibility,
        outcome.iterations.len(),
        outcome.seconds
    );
    assert_eq!(outcome.status, PlanStatus::Converged);
    assert!(
        outcome.legibility > plan.predictable_legibility + 0.1,
        "{} vs {}",
        outcome.legibility,
        plan.predictable_legibility
    );
    assert!((outcome.budget - settings.budget * plan.predictable_cost).abs() < 1e-12);
    assert!(outcome.predictability_cost <= outcome.budget + 1e-9);
    assert!(outcome.violations.endpoint_m <= 1e-9);
    let (lower, upper) = arm.joint_limits().unwrap();
    for q in &outcome.joint_path {
        for j in 0..7 {
            assert!(q[j] >= lower[j] - 1e-12 && q[j] <= upper[j] + 1e-12);
        }
    }
    let distances = arm.signed_distances(&outcome.joint_path).unwrap();
    let closest = distances
        .distance
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    assert!(
        closest >= settings.collision_margin_m - 1e-9,
        "clearance {closest}"
    );
    assert_eq!(outcome.joint_path[0], arm.home().unwrap());
    // The legible reach swings away from the other (right, y < 0) block: mid-way it is further
    // left than the straight line.
    let mid = outcome.ee_path.len() / 2;
    assert!(outcome.ee_path[mid][1] > plan.predictable_ee_path[mid][1] + 0.02);
}

#[test]
fn a_budget_below_the_straight_path_is_infeasible() {
    let arm = Arc::new(DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap());
    let settings = OracleSettings {
        budget: 0.9,
        ..OracleSettings::default()
    };
    let plan = plan_reach(&arm, &goals(BLOCKS), 1, &settings).unwrap();
    assert_eq!(plan.outcome.status, PlanStatus::Infeasible);
    assert!(plan.outcome.violations.budget > 0.0);
}

#[test]
fn an_unreachable_target_is_a_status() {
    let arm = Arc::new(DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap());
    let far = [[3.0, 0.1, 0.025], [3.0, -0.1, 0.025]];
    let plan = plan_reach(&arm, &goals(far), 0, &OracleSettings::default()).unwrap();
    assert_eq!(plan.outcome.status, PlanStatus::Unreachable);
}

/// The saved first QP of the left-block plan (regenerate with
/// `cargo test --release --test oracle -- --ignored save_first_qp`).
const SAVED_QP: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/oracle_first_qp.json"
);

fn first_qp() -> QpProblem {
    let arm = Arc::new(DrakeArm::load(&block_reach_scene(), &block_reach_objects()).unwrap());
    let settings = OracleSettings::default();
    let (problem, initial) = left_problem(&arm, &settings);
    let evaluation = problem.evaluate(&initial).unwrap();
    let metric = chomp_metric(settings.waypoints, 7, settings.metric);
    step_problem(
        &problem,
        &settings,
        &initial[0],
        &initial,
        &evaluation,
        &metric,
        10.0,
    )
}

#[test]
#[ignore = "writes tests/data/oracle_first_qp.json"]
fn save_first_qp() {
    std::fs::create_dir_all(Path::new(SAVED_QP).parent().unwrap()).unwrap();
    std::fs::write(SAVED_QP, serde_json::to_string(&first_qp()).unwrap()).unwrap();
}

#[test]
fn clarabel_and_osqp_agree_on_a_saved_oracle_step() {
    let problem: QpProblem =
        serde_json::from_str(&std::fs::read_to_string(SAVED_QP).unwrap()).unwrap();
    assert_eq!(problem.num_variables(), 40 * 7);
    let settings = QpSettings::default();
    let clarabel = solve(&problem, QpBackend::Clarabel, &settings).unwrap();
    let osqp = solve(&problem, QpBackend::Osqp, &settings).unwrap();
    assert!(clarabel.status.is_solved() && osqp.status.is_solved());
    let gap = clarabel
        .z
        .iter()
        .zip(&osqp.z)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap <= 1e-5, "solutions differ by {gap}");
    assert!((clarabel.objective - osqp.objective).abs() <= 1e-7);
}
