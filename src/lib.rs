//! # legible
//!
//! A planning-versus-learning study of *legible* robot motion: motion that lets an observer
//! tell the robot's goal early (Dragan & Srinivasa 2013). Its arms (`arms::ARMS`) act in the
//! same MuJoCo scenes and are scored by the same code; the three it is built around:
//!
//! - an **oracle** that maximizes Dragan's legibility functional
//!   `legibility[ξ] = Σ_t P(G* | ξ_{0→t}) f(t) / Σ_t f(t)` over a joint trajectory ξ, subject to a
//!   predictability budget, joint limits and a collision margin (Drake kinematics and signed
//!   distances, one Clarabel QP per iteration);
//! - **Legibility Diffuser** (Bronars, Cheng, Xu), a goal-conditioned diffusion policy guided
//!   "toward g*, away from g⁻";
//! - **Diffusion Policy**, the same network without guidance.
//!
//! The crate's folders are the stages of the data flow (`DESIGN.md`; one line per module in
//! `ARCHITECTURE.md`), from the ground up — no lower layer imports a higher one:
//!
//! - [`engine`] (the bridge to Drake, MuJoCo and libtorch), [`legibility`] (pure maths: the
//!   observer model, the functional and the paper's scores), [`stats`], [`settings`] (the study
//!   file), [`defaults`] (the study a command runs when given none), [`files`] (atomic writes), [`run_dir`] (the run layout), [`arms`] (the registry of
//!   arms, as data), [`progress`] (bars on a terminal, plain lines in a log);
//! - [`scene`] (both engines on one scene) and the dataset format ([`engine::dataset`]);
//! - the machinery every task shares: [`demos`] (what scripted demonstrators are made of),
//!   [`oracle`] (the optimizer), [`learning`] (what every learned method shares: parameters,
//!   AdamW, normalizer, seeded streams, windows, checkpoints, the one resume path),
//!   [`diffusion`] (the network, its training and guided sampling), [`baselines`] (IBC and
//!   C-BeT), [`policy`] (the arms behind one `Policy` trait, the learned methods behind one
//!   `LearnedMethod` trait and their `METHODS` registry), [`eval`] (any policy in any scene; the
//!   rollout line);
//! - [`tasks`]: each task on the machinery, a `TaskKind` in a folder of its own found by name
//!   in `tasks::registry`: its objects, targets, goals, success rule, scores, demonstrator,
//!   oracle problem, settings section, report and sweep naming;
//! - [`study`] (the stages in order, keyed), [`sweep`] (the ablation grid), [`report`]
//!   (the statistics, tables and pages every task's report is made of), [`plot`], [`replay`] (a run's motion as a 3-D page and as
//!   joint trajectories), [`bench`];
//! - [`cli`] on top.

pub mod arms;
pub mod baselines;
pub mod bench;
pub mod cli;
pub mod defaults;
pub mod demos;
pub mod diffusion;
pub mod engine;
pub mod eval;
pub mod files;
pub mod learning;
pub mod legibility;
pub mod oracle;
pub mod plot;
pub mod policy;
pub mod progress;
pub mod replay;
pub mod report;
pub mod run_dir;
pub mod scene;
pub mod settings;
pub mod stats;
pub mod study;
pub mod sweep;
pub mod tasks;
