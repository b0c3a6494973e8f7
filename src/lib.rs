//! # legible
//!
//! A planning-versus-learning study of *legible* robot motion: motion that lets an observer
//! tell the robot's goal early (Dragan & Srinivasa 2013). Three arms act in the same MuJoCo
//! scenes and are scored by the same code:
//!
//! - an **oracle** that maximizes Dragan's legibility functional
//!   `legibility[ξ] = Σ_t P(G* | ξ_{0→t}) f(t) / Σ_t f(t)` over a joint trajectory ξ, subject to a
//!   predictability budget, joint limits and a collision margin (Drake kinematics and signed
//!   distances, one Clarabel QP per iteration);
//! - **Legibility Diffuser** (Bronars, Cheng, Xu), a goal-conditioned diffusion policy guided
//!   "toward g*, away from g⁻";
//! - **Diffusion Policy**, the same network without guidance.
//!
//! The crate's folders are the stages of the data flow (see `DESIGN.md` and `ARCHITECTURE.md`):
//! [`engine`] (the bridge to Drake, MuJoCo and libtorch), [`legibility`] (pure maths: the
//! observer model, the functional and the paper's scores), [`stats`] and [`settings`] (the
//! study file) at the bottom; [`scene`] and the dataset format ([`engine::dataset`]) on the
//! engine; [`demos`] (scripted demonstrations recorded in MuJoCo) on those; [`plot`] for
//! figures; [`cli`] on top.

pub mod bench;
pub mod cli;
pub mod demos;
pub mod diffusion;
pub mod engine;
pub mod eval;
pub mod files;
pub mod legibility;
pub mod oracle;
pub mod plot;
pub mod policy;
pub mod report;
pub mod scene;
pub mod settings;
pub mod stats;
pub mod study;
pub mod sweep;
