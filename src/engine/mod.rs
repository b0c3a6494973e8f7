//! The engines, reached only through this module: Drake (kinematics, signed distances) and
//! MuJoCo (simulation) through an embedded Python interpreter (pyo3, numpy arrays at the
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
pub mod mjcf;
pub mod mujoco;
pub mod python_env;
pub mod torch;

pub use dataset::{Dataset, Demonstration};
pub use drake::{DrakeArm, EndEffectorKinematics, SignedDistances};
pub use error::EngineError;
pub use mjcf::MjcfError;
pub use mujoco::{MujocoSim, Observation, SceneGeometry};

/// Joint angles of the arm's 7 revolute joints (radians), `joint1..joint7`.
pub type Joints = [f64; 7];
/// A point or vector in the world frame (metres).
pub type Vec3 = [f64; 3];
/// A 3×7 translational Jacobian, row-major: `jacobian[row][joint]`.
pub type Jacobian = [[f64; 7]; 3];
