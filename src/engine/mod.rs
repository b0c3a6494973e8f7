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
pub use mujoco::{MujocoSim, Observation, SceneGeometry};

/// Joint angles of the arm's 7 revolute joints (radians), `joint1..joint7`.
/// The arm's joint count (the Franka Panda's chain).
pub const ARM_JOINTS: usize = 7;
pub type Joints = [f64; ARM_JOINTS];
/// D_a of the controller's action: the end-effector position target (m) and the gripper
/// command (−1 open, +1 closed).
pub const ACTION_DIM: usize = 4;
pub type Action = [f64; ACTION_DIM];
/// A point or vector in the world frame (metres).
pub type Vec3 = [f64; 3];
/// A 3×7 translational Jacobian, row-major: `jacobian[row][joint]`.
pub type Jacobian = [[f64; ARM_JOINTS]; 3];
