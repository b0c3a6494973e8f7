//! Open-loop arms: a fixed reach — the oracle's joint trajectory, or a demonstration's recorded
//! end-effector targets (`dataset-best`, the paper's oracle) — executed in MuJoCo, followed by
//! the same descend–close–lift as every demo at the block's actual position, each recorded and
//! scored as an [`Episode`] like any policy rollout.

use std::collections::BTreeMap;

use super::script::{GRIPPER_OPEN, grasp_and_lift};
use super::{Blocks, Criteria, Target, positions};
use crate::engine::{Action, EngineError, Joints, MujocoSim, action};
use crate::eval::Recording;
use crate::legibility::ScoreNormalization;
use crate::settings::Study;

use super::episode::{DraganObserver, EpisodeContext, episode};
use crate::eval::Episode;

/// The reach before the grasp.
#[derive(Debug, Clone, Copy)]
pub enum Reach<'a> {
    /// A joint path one control step per waypoint, from the start (the oracle's plan, whose
    /// first waypoint is the home pose the environments reset to): control step s aims at
    /// waypoint s + 1 and its velocity.
    Joints(&'a [Joints]),
    /// End-effector targets and gripper commands, one per control step (a demo's transit).
    Actions(&'a [Action]),
}

/// Executes `reach` in every environment of `sim`, one reset seed each (block jitter), then
/// grasps and lifts `target` where it lies. Returns one recording per environment: rows of
/// (observation, action), as the demos are recorded, and the joints and objects at each step.
pub fn execute_reach(
    sim: &MujocoSim,
    reach: Reach<'_>,
    blocks: &Blocks,
    target: Target,
    seeds: &[u64],
    study: &Study,
) -> Result<Vec<Recording>, EngineError> {
    let n = sim.environments();
    let mut observation = sim.reset(seeds)?;
    let mut recordings: Vec<Recording> = (0..n)
        .map(|_| Recording::empty(blocks.name(target)))
        .collect();
    let dt = study.scene.control_dt();
    let steps = match reach {
        Reach::Joints(path) => path.len().saturating_sub(1),
        Reach::Actions(actions) => actions.len(),
    };
    for step in 0..steps {
        let before = observation.clone();
        let actions: Vec<Action> = match reach {
            Reach::Joints(path) => {
                let (target, velocity) = waypoint(path, step + 1, dt);
                observation =
                    sim.step_joints(&vec![target; n], &vec![velocity; n], &vec![GRIPPER_OPEN; n])?;
                // The recorded action: where the end effector was sent, read off after the step.
                observation
                    .ee_position
                    .iter()
                    .map(|&position| action(position, GRIPPER_OPEN, None))
                    .collect()
            }
            Reach::Actions(script) => {
                let actions = vec![script[step].clone(); n];
                observation = sim.step(&actions)?;
                actions
            }
        };
        for (env, recording) in recordings.iter_mut().enumerate() {
            recording.push(&before, env, actions[env].clone());
        }
    }
    let scripts: Vec<Vec<Action>> = (0..n)
        .map(|env| {
            let block = positions(&observation.objects[env])[target.index()];
            grasp_and_lift(block, &study.demos, dt)
        })
        .collect();
    for step in 0..scripts[0].len() {
        let actions: Vec<Action> = scripts.iter().map(|script| script[step].clone()).collect();
        for (env, recording) in recordings.iter_mut().enumerate() {
            recording.push(&observation, env, actions[env].clone());
        }
        observation = sim.step(&actions)?;
    }
    Ok(recordings)
}

/// Waypoint `index` of a joint path one control step `dt` apart, and the path's velocity there:
/// the central difference, zero at the last waypoint (the reach ends at rest).
fn waypoint(path: &[Joints], index: usize, dt: f64) -> (Joints, Joints) {
    let velocity = match path.get(index + 1) {
        Some(next) => {
            let previous = path[index - 1];
            std::array::from_fn(|joint| (next[joint] - previous[joint]) / (2.0 * dt))
        }
        None => [0.0; 7],
    };
    (path[index], velocity)
}

/// Recordings judged and scored as episodes of `arm`, one per seed.
#[allow(clippy::too_many_arguments)]
pub fn episodes(
    arm: &str,
    recordings: Vec<Recording>,
    blocks: &Blocks,
    target: Target,
    seeds: &[u64],
    study: &Study,
    normalization: Option<&BTreeMap<String, ScoreNormalization>>,
    settings: &serde_json::Value,
) -> Vec<Episode> {
    let criteria = Criteria::of(study);
    recordings
        .into_iter()
        .zip(seeds)
        .map(|(recording, &seed)| {
            episode(
                &recording.rows,
                recording.trajectory,
                target,
                EpisodeContext {
                    arm,
                    seed,
                    blocks,
                    control_dt: study.scene.control_dt(),
                    criteria: &criteria,
                    action_steps: study.score.action_steps,
                    norm: study.score.eq8_norm,
                    observer: DraganObserver::of(study),
                    normalization,
                    settings: settings.clone(),
                },
            )
        })
        .collect()
}
