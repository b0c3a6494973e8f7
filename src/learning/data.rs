//! From demonstrations to what the network sees: observation vectors, the goal, the global
//! condition and Diffusion Policy's padded training windows.
//!
//! Observation (D_o = 4 + D_obj, the task's layout, `crate::tasks`): end-effector position
//! (3, m), gripper opening (1, m), then the task's objects' states (block reach: each block's
//! centre, 3 m each; D_o = 10 for two blocks). Action (D_a = 4, the dataset's): end-effector
//! position target (m), gripper command, and a wrist angle (rad, D_a = 5) where the scene has
//! one (`crate::engine::Action`).
//! Goal: a demo's final observation. The condition of a chunk (the paper, Sec. IV-B):
//! `[s_{t−τ_s+1}, …, s_t, g, …, g]`, τ_s observations then τ_s repetitions of the goal, all
//! normalized; the null token ∅ is the goal part set to zeros.
//!
//! A window of τ_p steps starting at i holds observations i..i+τ_s and actions i..i+τ_p; the
//! action at the current time t is row τ_s − 1, so a policy executes rows τ_s − 1 .. τ_s − 1 + τ_a.
//! Windows start from −(τ_s − 1) to T − τ_p + τ_a − 1, rows outside the demo repeating its first
//! or last sample (`SequenceSampler`'s pad_before, pad_after).

use tch::{Device, Kind, Tensor};

use super::normalizer::{MinMax, Normalizer};
use crate::engine::{ACTION_DIM, Action, Demonstration, Vec3};

/// One observation vector `(D_o)`, in the network's layout.
pub fn observation(ee_position: Vec3, gripper_opening: f64, objects: &[f64]) -> Vec<f64> {
    let mut row = Vec::with_capacity(4 + objects.len());
    row.extend(ee_position);
    row.push(gripper_opening);
    row.extend_from_slice(objects);
    row
}

/// D_o of a demo's observations.
pub fn observation_dim(demo: &Demonstration) -> usize {
    4 + demo.objects.first().map_or(0, Vec::len)
}

/// D_a of a demo's actions (4, or 5 with the wrist angle); [`ACTION_DIM`] for a demo of no
/// steps.
pub fn action_dim(demo: &Demonstration) -> usize {
    demo.actions.first().map_or(ACTION_DIM, Vec::len)
}

/// (T, D_o) observations of a demo.
pub fn observations(demo: &Demonstration) -> Vec<Vec<f64>> {
    (0..demo.steps())
        .map(|t| {
            observation(
                demo.ee_position[t],
                demo.gripper_opening[t],
                &demo.objects[t],
            )
        })
        .collect()
}

/// The goal of a demo: the one its task built ([`Demonstration::goal`]), else its final
/// observation.
pub fn goal(demo: &Demonstration) -> Vec<f64> {
    match &demo.goal {
        Some(goal) => goal.clone(),
        None => observations(demo)
            .pop()
            .expect("a demo has at least one step"),
    }
}

/// Fits observation, goal and action ranges on `demos` (of one D_o and one D_a).
pub fn fit_normalizer(demos: &[&Demonstration]) -> Option<Normalizer> {
    let dim = observation_dim(demos.first()?);
    let action_dim = action_dim(demos.first()?);
    let observations: Vec<Vec<f64>> = demos.iter().flat_map(|demo| observations(demo)).collect();
    let goals: Vec<Vec<f64>> = demos.iter().map(|demo| goal(demo)).collect();
    let actions: Vec<&Action> = demos.iter().flat_map(|demo| &demo.actions).collect();
    Some(Normalizer {
        observation: MinMax::fit(observations.iter().map(|r| r.as_slice()), dim)?,
        goal: MinMax::fit(goals.iter().map(|r| r.as_slice()), dim)?,
        action: MinMax::fit(actions.iter().map(|r| r.as_slice()), action_dim)?,
    })
}

/// (B, τ_s, D_o) normalized observations and (B, D_o) normalized goals → (B, 2 τ_s D_o).
/// `goals = None` gives the null token.
pub fn global_condition(observations: &Tensor, goals: Option<&Tensor>) -> Tensor {
    let size = observations.size();
    let (batch, steps) = (size[0], size[1]);
    let flat = observations.reshape([batch, -1]);
    let goal_part = match goals {
        Some(goals) => goals.repeat([1, steps]),
        None => flat.zeros_like(),
    };
    Tensor::cat(&[flat, goal_part], 1)
}

/// Width of the global condition for τ_s observations of D_o.
pub fn global_condition_dim(observation_steps: usize, observation_dim: usize) -> usize {
    2 * observation_steps * observation_dim
}

/// τ_p, τ_s, τ_a of the windows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WindowShape {
    pub horizon: usize,
    pub observation_steps: usize,
    pub action_steps: usize,
}

impl WindowShape {
    /// The first rows of each window, relative to the demo's start (negative: padded).
    pub fn starts(&self, steps: usize) -> std::ops::RangeInclusive<isize> {
        let pad_before = self.observation_steps as isize - 1;
        let pad_after = self.action_steps as isize - 1;
        -pad_before..=(steps as isize - self.horizon as isize + pad_after)
    }
}

/// Every training window of some demos, normalized: observations (N, τ_s, D_o), actions
/// (N, τ_p, D_a), goals (N, D_o).
#[derive(Debug)]
pub struct Windows {
    pub observations: Tensor,
    pub actions: Tensor,
    pub goals: Tensor,
}

impl Windows {
    pub fn build(
        demos: &[&Demonstration],
        shape: WindowShape,
        normalizer: &Normalizer,
        kind: Kind,
        device: Device,
    ) -> Self {
        let (mut observation_rows, mut action_rows, mut goal_rows) =
            (Vec::new(), Vec::new(), Vec::new());
        for demo in demos {
            let demo_observations = observations(demo);
            let last = demo.steps() as isize - 1;
            let row = |i: isize| i.clamp(0, last) as usize;
            for start in shape.starts(demo.steps()) {
                for offset in 0..shape.observation_steps as isize {
                    observation_rows.extend_from_slice(&demo_observations[row(start + offset)]);
                }
                for offset in 0..shape.horizon as isize {
                    action_rows.extend_from_slice(&demo.actions[row(start + offset)]);
                }
                goal_rows.extend(goal(demo));
            }
        }
        // D_o as fitted (an empty set of demos still gives (0, τ_s, D_o) windows).
        let dim = normalizer.observation.min.len();
        let count = (goal_rows.len() / dim.max(1)) as i64;
        let tensor = |values: &[f64], shape: &[i64], normalizer: &MinMax| {
            normalizer
                .normalize(&Tensor::from_slice(values).reshape(shape))
                .to_kind(kind)
                .to_device(device)
        };
        let (steps, horizon) = (shape.observation_steps as i64, shape.horizon as i64);
        Self {
            observations: tensor(
                &observation_rows,
                &[count, steps, dim as i64],
                &normalizer.observation,
            ),
            actions: tensor(
                &action_rows,
                &[count, horizon, normalizer.action.dim() as i64],
                &normalizer.action,
            ),
            goals: tensor(&goal_rows, &[count, dim as i64], &normalizer.goal),
        }
    }

    /// N, the number of windows.
    pub fn len(&self) -> usize {
        self.goals.size()[0] as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_pad_before_and_after_as_diffusion_policy() {
        let shape = WindowShape {
            horizon: 4,
            observation_steps: 2,
            action_steps: 2,
        };
        // T = 5: starts −1 ..= 5 − 4 + 1 = 2.
        assert_eq!(shape.starts(5), -1..=2);
        let demo = Demonstration {
            target: "cube".into(),
            mode: None,
            ee_position: (0..5).map(|t| [t as f64, 0.0, 0.0]).collect(),
            gripper_opening: vec![0.04; 5],
            objects: vec![vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]; 5],
            actions: (0..5).map(|t| vec![t as f64, 0.0, 0.0, -1.0]).collect(),
            goal: None,
        };
        let normalizer = fit_normalizer(&[&demo]).unwrap();
        let windows = Windows::build(&[&demo], shape, &normalizer, Kind::Double, Device::Cpu);
        assert_eq!(windows.len(), 4);
        // Action x of each window, back in metres: first rows repeat step 0, last rows step 4.
        let actions = normalizer.action.unnormalize(&windows.actions).select(2, 0);
        let rows: Vec<Vec<f64>> = (0..4)
            .map(|i| Vec::try_from(actions.get(i)).unwrap())
            .collect();
        assert_eq!(
            rows,
            [
                [0.0, 0.0, 1.0, 2.0],
                [0.0, 1.0, 2.0, 3.0],
                [1.0, 2.0, 3.0, 4.0],
                [2.0, 3.0, 4.0, 4.0]
            ]
        );
    }

    #[test]
    fn the_null_token_the_sampler_feeds_is_the_zeroed_goal_training_saw() {
        let observations = Tensor::from_slice(&[0.1, -0.2, 0.3, 0.4, 0.5, -0.6]).reshape([1, 2, 3]);
        let zeros = Tensor::zeros([1, 3], (Kind::Double, Device::Cpu));
        let null = global_condition(&observations, None);
        assert_eq!(null.size(), [1, 12]);
        assert!(null.equal(&global_condition(&observations, Some(&zeros))));
    }
}
