//! The oracle's plan executed in MuJoCo: the joint trajectory tracked by the position servos
//! (one waypoint per control step), then the same descend–close–lift as every demo, recorded
//! as an [`Episode`] like any policy rollout.

use crate::demos::record::push_row;
use crate::demos::script::{GRIPPER_OPEN, grasp_and_lift};
use crate::demos::task::Target;
use crate::engine::{Demonstration, EngineError, Joints, MujocoSim};
use crate::settings::Study;

use super::Episode;
use super::episode::EpisodeContext;

/// Runs `joint_path` (T + 1 waypoints, the first the home pose the environments reset to) in
/// every environment of `sim`, one seed each (block jitter), then grasps and lifts `target`
/// where it actually lies. Returns one recording per environment.
pub fn execute_plan(
    sim: &MujocoSim,
    joint_path: &[Joints],
    target: Target,
    seeds: &[u64],
    study: &Study,
) -> Result<Vec<Demonstration>, EngineError> {
    let n = sim.environments();
    let mut observation = sim.reset(seeds)?;
    let mut recordings: Vec<Demonstration> = (0..n)
        .map(|_| Demonstration {
            target: target.name().to_string(),
            mode: None,
            ee_position: Vec::new(),
            gripper_opening: Vec::new(),
            blocks: Vec::new(),
            actions: Vec::new(),
        })
        .collect();
    // Reach: joint targets; the recorded action is where the end effector is asked to be next,
    // read off after the step.
    for q in &joint_path[1..] {
        let before = observation.clone();
        observation = sim.step_joints(&vec![*q; n], &vec![GRIPPER_OPEN; n])?;
        for (env, recording) in recordings.iter_mut().enumerate() {
            let [x, y, z] = observation.ee_position[env];
            push_row(recording, &before, env, [x, y, z, GRIPPER_OPEN]);
        }
    }
    // Grasp and lift the block where this environment's reset put it.
    let scripts: Vec<Vec<[f64; 4]>> = (0..n)
        .map(|env| {
            grasp_and_lift(
                observation.blocks[env][target.index()],
                &study.demos,
                study.scene.control_dt(),
            )
        })
        .collect();
    for step in 0..scripts[0].len() {
        let actions: Vec<[f64; 4]> = scripts.iter().map(|script| script[step]).collect();
        for (env, recording) in recordings.iter_mut().enumerate() {
            push_row(recording, &observation, env, actions[env]);
        }
        let targets: Vec<[f64; 3]> = actions.iter().map(|a| [a[0], a[1], a[2]]).collect();
        let grippers: Vec<f64> = actions.iter().map(|a| a[3]).collect();
        observation = sim.step(&targets, &grippers)?;
    }
    Ok(recordings)
}

/// [`execute_plan`] judged and scored as `oracle` episodes.
pub fn oracle_episodes(
    sim: &MujocoSim,
    joint_path: &[Joints],
    target: Target,
    seeds: &[u64],
    study: &Study,
    normalization: Option<&crate::legibility::ScoreNormalization>,
) -> Result<Vec<Episode>, EngineError> {
    let criteria = crate::demos::outcome::Criteria::of(study);
    let settings = serde_json::to_value(&study.oracle).unwrap_or_default();
    let recordings = execute_plan(sim, joint_path, target, seeds, study)?;
    Ok(recordings
        .iter()
        .zip(seeds)
        .map(|(recording, &seed)| {
            Episode::from_recording(
                recording,
                target,
                EpisodeContext {
                    arm: "oracle",
                    seed,
                    control_dt: study.scene.control_dt(),
                    criteria: &criteria,
                    action_steps: study.score.action_steps,
                    normalization,
                    settings: settings.clone(),
                },
            )
        })
        .collect())
}
