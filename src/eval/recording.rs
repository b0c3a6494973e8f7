//! A simulated rollout as it is recorded: the rows a demo has (observation, action), and the
//! robot's and objects' full state at the same control steps, which the rollout line keeps so
//! that the motion can be replayed (`legible replay`) or sent to an arm (`legible export`).

use crate::engine::{Action, Demonstration, Observation};

/// The arm's seven joint positions (rad, `engine::ARM_JOINTS` order) and the gripper opening
/// (m, between the fingers) at one control step.
pub type JointState = [f64; 8];

/// Per control step, aligned with the rows' `ee_position`: the joint state, and every object's
/// pose in the task's order (`(T, objects, 7 or 1)`, as [`Observation::object_poses`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trajectory {
    pub joint_path: Vec<JointState>,
    pub object_states: Vec<Vec<Vec<f64>>>,
}

impl Trajectory {
    /// Appends what environment `env` of a batch shows.
    pub fn push(&mut self, observation: &Observation, env: usize) {
        let [a, b, c, d, e, f, g] = observation.arm_joints[env];
        let gripper = observation.gripper_opening[env];
        self.joint_path.push([a, b, c, d, e, f, g, gripper]);
        self.object_states
            .push(observation.object_poses[env].clone());
    }
}

/// One environment's rollout: rows of (observation, action) and its trajectory, one entry of
/// each per control step.
#[derive(Debug, Clone)]
pub struct Recording {
    pub rows: Demonstration,
    pub trajectory: Trajectory,
}

impl Recording {
    /// A rollout of no steps yet, reaching for `target`.
    pub fn empty(target: &str) -> Self {
        Self {
            rows: Demonstration::empty(target, None),
            trajectory: Trajectory::default(),
        }
    }

    /// Appends what environment `env` observes and the action it is about to take.
    pub fn push(&mut self, observation: &Observation, env: usize, action: Action) {
        self.rows.push(observation, env, action);
        self.trajectory.push(observation, env);
    }
}
