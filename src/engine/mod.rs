//! The engines, reached only through this module: Drake (kinematics, signed distances) and
//! MuJoCo (simulation) and Meshcat (replays) through an embedded Python interpreter (pyo3, numpy arrays at the
//! boundary), libtorch through `tch`.
//!
//! Every Python failure becomes one [`EngineError`] in one place ([`interpreter::with_python`]);
//! values are converted to Rust types at the boundary ([`arrays`]), so nothing above this module
//! sees a Python object. Calls are batched: one call handles N configurations or N environments.

pub mod arrays;
pub mod dataset;
pub mod doctor;
pub mod drake;
pub mod drake_nlp;
pub mod error;
pub mod interpreter;
pub mod meshcat;
pub mod mjcf;
pub mod mujoco;
pub mod python_env;
pub mod scene_assets;
pub mod torch;

pub use dataset::{Dataset, Demonstration};
pub use drake::{DrakeArm, EndEffectorKinematics, SignedDistances};
pub use error::EngineError;
pub use mjcf::MjcfError;
pub use mujoco::{MujocoSim, Observation, SceneGeometry, SceneObject};

/// Joint angles of the arm's 7 revolute joints (radians), `joint1..joint7`.
/// The arm's joint count (the Franka Panda's chain).
pub const ARM_JOINTS: usize = 7;
pub type Joints = [f64; ARM_JOINTS];
/// One action of the controller, D_a numbers: the end-effector position target (m), the
/// gripper command (−1 open, +1 closed), and where the scene's controller has the `wrist`
/// mode ([`MujocoSim::action_dim`]) a wrist angle (rad, home's orientation turned about the
/// approach axis). Every action of a dataset, a network and a rollout has the scene's D_a.
pub type Action = Vec<f64>;
/// D_a of a scene without the wrist: position and gripper.
pub const ACTION_DIM: usize = 4;
/// Index of the gripper command in an [`Action`], and of the wrist angle where there is one.
pub const GRIPPER: usize = 3;
pub const WRIST: usize = 4;

/// The action of `position` and `gripper`, and `wrist` where the scene has one.
pub fn action(position: Vec3, gripper: f64, wrist: Option<f64>) -> Action {
    let mut action = vec![position[0], position[1], position[2], gripper];
    action.extend(wrist);
    action
}
/// A point or vector in the world frame (metres).
pub type Vec3 = [f64; 3];
/// A 3×7 translational Jacobian, row-major: `jacobian[row][joint]`.
pub type Jacobian = [[f64; ARM_JOINTS]; 3];
