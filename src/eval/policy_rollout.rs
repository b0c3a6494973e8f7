//! Any [`Policy`] in MuJoCo: every episode's environment stepped together, one policy call per
//! chunk for the whole batch and one bridge call per control step, for `scene.t_max_s`.

use indicatif::ProgressBar;

use super::schedule::EpisodeSpec;
use crate::demos::task::Target;
use crate::diffusion::data::observation;
use crate::engine::{Demonstration, EngineError, MujocoSim, Observation, Vec3};
use crate::policy::{Goals, OBSERVATION_DIM, Policy};
use crate::settings::Study;

/// g* for an episode that reaches for `target` with blocks `blocks` at the start: the final
/// observation of a demo that lifted it — the end effector at the lift pose, the gripper closed
/// on the block (`closed_opening_m`, the demos' mean), that block lifted, the other at rest.
pub fn goal_observation(
    blocks: &[Vec3; 2],
    target: Target,
    study: &Study,
    closed_opening_m: f64,
) -> [f64; OBSERVATION_DIM] {
    let lifted = study.demos.grasp_height_m + study.demos.lift_height_m;
    let mut moved = *blocks;
    moved[target.index()][2] += study.demos.lift_height_m;
    let block = blocks[target.index()];
    observation(
        [block[0], block[1], block[2] + lifted],
        closed_opening_m,
        &moved,
    )
}

/// Runs `policy` in one environment per episode of `specs` (`sim` has exactly that many) and
/// returns one recording per episode, rows of (observation, action) as the demos are recorded.
pub fn rollout_policy(
    sim: &MujocoSim,
    policy: &mut dyn Policy,
    specs: &[EpisodeSpec],
    study: &Study,
    closed_opening_m: f64,
    progress: &ProgressBar,
) -> Result<Vec<Demonstration>, EngineError> {
    let n = specs.len();
    let seeds: Vec<u64> = specs.iter().map(|spec| spec.seed).collect();
    let mut observation = sim.reset(&seeds)?;
    let targets: Vec<_> = (0..n)
        .map(|env| {
            goal_observation(
                &observation.blocks[env],
                specs[env].target,
                study,
                closed_opening_m,
            )
        })
        .collect();
    let opposing: Vec<_> = (0..n)
        .map(|env| {
            goal_observation(
                &observation.blocks[env],
                specs[env].target.other(),
                study,
                closed_opening_m,
            )
        })
        .collect();
    let mut recordings: Vec<Demonstration> = specs
        .iter()
        .map(|spec| Demonstration::empty(spec.target.name(), None))
        .collect();
    let mut history: Vec<Vec<[f64; OBSERVATION_DIM]>> = vec![Vec::new(); n];
    let steps = study.scene.max_steps();
    progress.set_length(steps as u64);
    let mut step = 0;
    while step < steps {
        for (env, past) in history.iter_mut().enumerate() {
            past.push(observed(&observation, env));
        }
        let windows: Vec<Vec<[f64; OBSERVATION_DIM]>> = history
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
            let actions: Vec<[f64; 4]> = chunk.iter().map(|actions| actions[offset]).collect();
            for (env, recording) in recordings.iter_mut().enumerate() {
                crate::demos::record::push_row(recording, &observation, env, actions[env]);
            }
            let positions: Vec<Vec3> = actions.iter().map(|a| [a[0], a[1], a[2]]).collect();
            let grippers: Vec<f64> = actions.iter().map(|a| a[3]).collect();
            observation = sim.step(&positions, &grippers)?;
            step += 1;
            progress.set_position(step as u64);
        }
    }
    Ok(recordings)
}

fn observed(observation: &Observation, env: usize) -> [f64; OBSERVATION_DIM] {
    crate::diffusion::data::observation(
        observation.ee_position[env],
        observation.gripper_opening[env],
        &observation.blocks[env],
    )
}

/// The last `steps` observations, oldest first, the first repeated before the start (as
/// Diffusion Policy pads its windows).
fn window(past: &[[f64; OBSERVATION_DIM]], steps: usize) -> Vec<[f64; OBSERVATION_DIM]> {
    (0..steps)
        .map(|i| {
            let back = steps - 1 - i;
            past[past.len().saturating_sub(1 + back)]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::window;

    #[test]
    fn windows_pad_with_the_first_observation() {
        let past = [[1.0; 10], [2.0; 10], [3.0; 10]];
        assert_eq!(window(&past[..1], 2), vec![[1.0; 10], [1.0; 10]]);
        assert_eq!(window(&past, 2), vec![[2.0; 10], [3.0; 10]]);
    }
}
