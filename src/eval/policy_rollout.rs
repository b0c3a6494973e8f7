//! Any [`Policy`] in MuJoCo: every episode's environment stepped together, one policy call per
//! chunk for the whole batch and one bridge call per control step, for `scene.t_max_s`.

use indicatif::ProgressBar;

use super::Recording;
use super::schedule::{EpisodeSpec, Target};
use crate::engine::{Action, EngineError, MujocoSim, Observation};
use crate::policy::{Goals, Policy};
use crate::settings::Study;

/// A rollout that broke off: the simulator or the policy failed.
#[derive(Debug, thiserror::Error)]
pub enum RolloutError {
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Policy(#[from] crate::policy::PolicyError),
}

/// The goal observations `[g*, g⁻]` (D_o each) of an episode reaching for a target, from the
/// observation of its environment `env` at reset.
pub type GoalsAtReset<'a> = dyn Fn(&Observation, usize, Target) -> [Vec<f64>; 2] + 'a;

/// What the task gives a rollout: an episode's target name, and its goals.
pub struct RolloutGoals<'a> {
    pub target_name: &'a dyn Fn(Target) -> String,
    pub goals: &'a GoalsAtReset<'a>,
}

/// [`rollout_policy`] in a batch of the study's scene loaded for `specs` (one environment per
/// episode, observing `objects`); returns the simulator too, for the task's scoring.
pub fn rollout_in_scene(
    study: &Study,
    objects: &[crate::engine::SceneObject],
    policy: &mut dyn Policy,
    task: &RolloutGoals<'_>,
    specs: &[EpisodeSpec],
    progress: &ProgressBar,
) -> Result<(MujocoSim, Vec<Recording>), RolloutError> {
    let sim = MujocoSim::load(
        &study.scene.mjcf,
        objects,
        specs.len(),
        study.scene.control_hz,
        study.scene.jitter_m,
    )?;
    let recordings = rollout_policy(&sim, policy, task, specs, study, progress)?;
    Ok((sim, recordings))
}

/// Runs `policy` in one environment per episode of `specs` (`sim` has exactly that many) and
/// returns one recording per episode: rows of (observation, action) as the demos are recorded, and
/// the joints and objects at each step.
pub fn rollout_policy(
    sim: &MujocoSim,
    policy: &mut dyn Policy,
    task: &RolloutGoals<'_>,
    specs: &[EpisodeSpec],
    study: &Study,
    progress: &ProgressBar,
) -> Result<Vec<Recording>, RolloutError> {
    let n = specs.len();
    let seeds: Vec<u64> = specs.iter().map(|spec| spec.seed).collect();
    let mut observation = sim.reset(&seeds)?;
    let (targets, opposing): (Vec<Vec<f64>>, Vec<Vec<f64>>) = (0..n)
        .map(|env| {
            let [target, opposing] = (task.goals)(&observation, env, specs[env].target);
            (target, opposing)
        })
        .unzip();
    let mut recordings: Vec<Recording> = specs
        .iter()
        .map(|spec| Recording::empty(&(task.target_name)(spec.target)))
        .collect();
    let mut history: Vec<Vec<Vec<f64>>> = vec![Vec::new(); n];
    let steps = study.scene.max_steps();
    progress.set_length(steps as u64);
    let mut step = 0;
    while step < steps {
        for (env, past) in history.iter_mut().enumerate() {
            past.push(observed(&observation, env));
        }
        let windows: Vec<Vec<Vec<f64>>> = history
            .iter()
            .map(|past| window(past, policy.observation_steps()))
            .collect();
        let chunk = policy.act(
            &windows,
            &Goals {
                target: &targets,
                opposing: &opposing,
            },
        )?;
        for offset in 0..chunk[0].len() {
            if step >= steps {
                break;
            }
            if offset > 0 {
                for (env, past) in history.iter_mut().enumerate() {
                    past.push(observed(&observation, env));
                }
            }
            let actions: Vec<Action> = chunk
                .iter()
                .map(|actions| actions[offset].clone())
                .collect();
            for (env, recording) in recordings.iter_mut().enumerate() {
                recording.push(&observation, env, actions[env].clone());
            }
            observation = sim.step(&actions)?;
            step += 1;
            progress.set_position(step as u64);
        }
    }
    Ok(recordings)
}

fn observed(observation: &Observation, env: usize) -> Vec<f64> {
    crate::learning::data::observation(
        observation.ee_position[env],
        observation.gripper_opening[env],
        &observation.objects[env],
    )
}

/// The last `steps` observations, oldest first, the first repeated before the start (as
/// Diffusion Policy pads its windows).
fn window(past: &[Vec<f64>], steps: usize) -> Vec<Vec<f64>> {
    (0..steps)
        .map(|i| {
            let back = steps - 1 - i;
            past[past.len().saturating_sub(1 + back)].clone()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::window;

    #[test]
    fn windows_pad_with_the_first_observation() {
        let past = [vec![1.0; 10], vec![2.0; 10], vec![3.0; 10]];
        assert_eq!(window(&past[..1], 2), vec![vec![1.0; 10], vec![1.0; 10]]);
        assert_eq!(window(&past, 2), vec![vec![2.0; 10], vec![3.0; 10]]);
    }
}
