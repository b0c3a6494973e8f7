//! The legible-motion maths, as pure functions on end-effector paths.
//!
//! A path is `&[[f64; 3]]`: T + 1 end-effector positions x_0..x_T in metres (world frame),
//! waypoint t at time t·dt, so the motion lasts T·dt seconds.
//!
//! - [`observer`]: Dragan & Srinivasa's (2013) observer, P(G | ξ_{0→t}).
//! - [`functional`]: the legibility functional, the predictability cost C\[ξ\], their gradients
//!   w.r.t. every waypoint, and the chain rule to joint space (for the oracle).
//! - [`scores`]: the paper's automatic scores, Eq. 8 (block reach) and Eq. 9 (selective
//!   interaction), for demos and rollouts alike.

pub mod functional;
pub mod observer;
pub mod scores;

pub use functional::{
    TranslationalJacobian, chain_through_jacobians, legibility, legibility_gradient,
    predictability_cost, predictability_cost_gradient, straight_line_path,
};
pub use observer::{
    DEFAULT_RATIONALITY, ObserverError, ObserverModel, cost_to_go, goal_probabilities,
    goal_probability_series,
};
pub use scores::{
    Eq8Norm, Eq9TMax, FailureCut, ScoreNormalization, eq8_score, failure_cut,
    selective_interaction_score,
};
