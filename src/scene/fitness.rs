//! Whether a scene can hold its study's task, checked before any stage runs and by `legible
//! scene check --study`: what the task asks of each object, against what MuJoCo compiles from
//! the scene (`SceneSim.task_facts`), everything at the home keyframe.
//!
//! | rule | what it refuses |
//! |---|---|
//! | a hinge's or slide's range is enforced | MuJoCo does not limit the joint (`range="0 0"` is its "none"; `limited`, or the compiler's `autolimits` with a range) |
//! | the object starts within its range | its keyframe state outside `[lo, hi]` by more than [`RANGE_SLACK`] |
//! | the goal lies within its range | a goal state the joint cannot reach (the same slack) |
//! | the arm reaches it | the controller's IK (holding home's orientation) ends more than `scene.reach_tolerance_m` (default 1 cm) from the object's point (its handle, or its origin), at home or at its goal |
//! | nothing overlaps | a contact deeper than 1 mm at home between an object and anything not part of it (another object, the arm, the support) |
//! | free objects rest on a support | one that moves more than [`SETTLE_LIMIT`] in its first [`SETTLE_S`] of physics (floating, or pushed out of an overlap) |

use std::path::PathBuf;

use crate::engine::{EngineError, MujocoSim};
use crate::settings::Study;

/// How far a state may lie past its joint's range and still count as within it (rad or m):
/// MuJoCo's limits are soft, and Franka Kitchen's own keyframe starts its knobs and light
/// switch 1e-5 to 8e-5 rad past theirs.
pub const RANGE_SLACK: f64 = 1e-4;
/// How far a free object may move while the scene settles (m).
pub const SETTLE_LIMIT: f64 = 0.01;
/// How long the scene settles (s).
pub const SETTLE_S: f64 = 0.5;

/// An object as the task uses it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TaskObject {
    /// Its body in the scene.
    pub name: String,
    /// The geom the robot goes for (a handle); `None`: the body's origin.
    pub point: Option<String>,
    /// Its goal state in the task's units (a hinge's angle, a slide's position, a free body's
    /// position); `None`: the task sets it no goal.
    pub goal: Option<Vec<f64>>,
}

#[derive(Debug, serde::Deserialize)]
struct Facts {
    objects: Vec<ObjectFacts>,
    penetrations: Vec<Penetration>,
    settled: Vec<Settled>,
}

#[derive(Debug, serde::Deserialize)]
struct ObjectFacts {
    name: String,
    joint: String,
    limited: bool,
    range: [f64; 2],
    initial: Vec<f64>,
    point: [f64; 3],
    goal_point: Option<[f64; 3]>,
    reach_error: f64,
    goal_reach_error: Option<f64>,
}

#[derive(Debug, serde::Deserialize)]
struct Penetration {
    a: String,
    b: String,
    geoms: [String; 2],
    depth: f64,
}

#[derive(Debug, serde::Deserialize)]
struct Settled {
    name: String,
    moved: f64,
}

/// A scene the task cannot use: every problem found, each naming the object and what of it.
#[derive(Debug, thiserror::Error)]
#[error("{scene}: the {task} task cannot use this scene:\n  {}", problems.join("\n  "))]
pub struct Unfit {
    pub scene: PathBuf,
    pub task: String,
    pub problems: Vec<String>,
}

/// Why the check did not pass.
#[derive(Debug, thiserror::Error)]
pub enum FitnessError {
    #[error(transparent)]
    Unfit(#[from] Unfit),
    #[error(transparent)]
    Engine(#[from] EngineError),
}

/// Checks the scene of `study` against `objects` (the task's, [`crate::tasks::TaskKind::scene_objects`]).
pub fn check(study: &Study, task: &str, objects: &[TaskObject]) -> Result<(), FitnessError> {
    let scene = &study.scene.mjcf;
    let names: Vec<String> = objects.iter().map(|o| o.name.clone()).collect();
    let observed = crate::engine::SceneObject::bodies(&names);
    let sim = MujocoSim::load(scene, &observed, 1, study.scene.control_hz, 0.0)?;
    let json = serde_json::to_string(objects).expect("objects serialize");
    let text = sim.task_facts(&json)?;
    let facts: Facts = serde_json::from_str(&text).map_err(|error| EngineError::Input {
        call: "mujoco_sim.SceneSim.task_facts".into(),
        message: format!("its answer does not parse: {error}"),
    })?;
    let problems = problems(objects, &facts, study.scene.reach_tolerance_m);
    if problems.is_empty() {
        Ok(())
    } else {
        Err(Unfit {
            scene: scene.clone(),
            task: task.to_string(),
            problems,
        }
        .into())
    }
}

fn problems(objects: &[TaskObject], facts: &Facts, reach_tolerance: f64) -> Vec<String> {
    let mut found = Vec::new();
    for (object, fact) in objects.iter().zip(&facts.objects) {
        let name = &fact.name;
        let [low, high] = fact.range;
        let within = |value: f64| (low - RANGE_SLACK..=high + RANGE_SLACK).contains(&value);
        if matches!(fact.joint.as_str(), "hinge" | "slide") {
            if !fact.limited {
                found.push(format!(
                    "object {name}: its {} joint has no range MuJoCo enforces (range {low} \
                     {high}; \"0 0\" is MuJoCo's none): give it a range with \
                     limited=\"true\", or the compiler's autolimits",
                    fact.joint
                ));
            } else {
                if let Some(&start) = fact.initial.first().filter(|&&v| !within(v)) {
                    found.push(format!(
                        "object {name}: its state at home, {start}, lies outside its {} \
                         joint's range [{low}, {high}]",
                        fact.joint
                    ));
                }
                if let Some(goal) = object.goal.as_ref().and_then(|g| g.first())
                    && !within(*goal)
                {
                    found.push(format!(
                        "object {name}: its goal {goal} lies outside its {} joint's range \
                         [{low}, {high}]: the task can never be done",
                        fact.joint
                    ));
                }
            }
        }
        let point = object
            .point
            .as_ref()
            .map_or("its origin".to_string(), |geom| format!("geom {geom}"));
        if fact.reach_error > reach_tolerance {
            found.push(format!(
                "object {name}: {point} at {} is out of the arm's reach (the gripper, held as \
                 at home, stays {:.3} m from it)",
                position(fact.point),
                fact.reach_error
            ));
        }
        if let (Some(goal_point), Some(error)) = (fact.goal_point, fact.goal_reach_error)
            && error > reach_tolerance
        {
            found.push(format!(
                "object {name}: at its goal, {point} at {} is out of the arm's reach (the \
                 gripper, held as at home, stays {error:.3} m from it)",
                position(goal_point)
            ));
        }
    }
    for p in &facts.penetrations {
        // The object first; the other side is another object, the arm, a body or the world.
        let is_object = |name: &str| objects.iter().any(|o| o.name == name);
        let (object, other, [object_geom, other_geom]) = if is_object(&p.a) {
            (&p.a, &p.b, [&p.geoms[0], &p.geoms[1]])
        } else {
            (&p.b, &p.a, [&p.geoms[1], &p.geoms[0]])
        };
        let other = match is_object(other) {
            true => format!("object {other}"),
            false => other.clone(),
        };
        found.push(format!(
            "object {object}: overlaps {other} by {:.1} mm at home (its geom {object_geom} \
             inside {other_geom})",
            p.depth * 1e3
        ));
    }
    for s in facts.settled.iter().filter(|s| s.moved > SETTLE_LIMIT) {
        found.push(format!(
            "object {}: moves {:.3} m in its first {SETTLE_S} s of physics: it does not rest \
             on a support (it floats, or is pushed out of something it overlaps)",
            s.name, s.moved
        ));
    }
    found
}

fn position([x, y, z]: [f64; 3]) -> String {
    format!("({x:.3}, {y:.3}, {z:.3})")
}
