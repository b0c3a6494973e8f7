//! The paper's other learned baselines on libtorch, trained on the same demos as the diffusion
//! network and run through the same `crate::policy::Policy` interface, one action per control
//! step (as the peers' low-dimensional configurations execute them):
//!
//! - [`ibc`]: Implicit BC, an energy MLP with InfoNCE training and derivative-free sampling;
//! - [`cbet`]: C-BeT, a minGPT over goal and observation tokens with k-means action bins
//!   ([`kmeans`]) and per-bin offsets ([`gpt`] is the transformer).
//!
//! [`train`] trains either behind one [`train::Baseline`] trait, into its own checkpoint.

pub mod cbet;
pub mod gpt;
pub mod ibc;
pub mod kmeans;
pub mod train;

pub use cbet::BehaviorTransformer;
pub use ibc::EnergyMlp;
pub use train::{Baseline, Trained};
