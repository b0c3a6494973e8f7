//! Demonstrations: a scripted, multi-modal demonstrator for block reach, recorded in MuJoCo
//! through the controller every rollout uses, written as a robomimic-layout dataset.
//!
//! No public copy of the paper's teleoperated data exists, so the demos imitate a human's:
//! for a target block, an end-effector path from the start to a pre-grasp pose above it,
//! drawn from a mixture of modes (direct, wide away from the other block, toward it, high
//! arc; weights in `[demos.modes]`) with a random via-point, duration, minimum-jerk timing
//! and correlated noise; then descend, grasp and lift. Failed demos are dropped and counted.
//!
//! - [`task`]: targets and modes; [`timing`], [`noise`]; [`script`]: one demo's actions.
//! - [`record`]: batches of demos in parallel environments; [`outcome`]: kept or why not.
//! - [`summary`]: counts, lengths, Eq. 8 spread, mid-way deviation, of any dataset.
//! - [`run`]: the `legible demos` stage: record, write, draw, summarize.

pub mod noise;
pub mod outcome;
pub mod record;
pub mod run;
pub mod script;
pub mod summary;
pub mod task;
pub mod timing;

use std::collections::BTreeMap;

pub use outcome::{Criteria, Failure, judge};
pub use record::{Recorded, record};
pub use run::{DemosReport, run};
pub use summary::{DatasetSummary, Spread, midway_lateral_deviation, summarize};
pub use task::{Mode, Target};

use crate::engine::EngineError;
use crate::plot::PlotError;

/// Why the demonstrations stage could not finish.
#[derive(Debug, thiserror::Error)]
pub enum DemosError {
    #[error(transparent)]
    Engine(#[from] EngineError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// The demonstrator fails too often to fill a target's share within
    /// [`record::MAX_ATTEMPTS_PER_DEMO`] attempts per demo.
    #[error(
        "only {kept} of the {wanted} demos for {target} succeeded in {attempts} attempts \
         (failures of both targets: {failures:?}): the scripted motions do not work in this \
         scene; check [demos] and [scene] in the study file"
    )]
    TooManyFailures {
        target: &'static str,
        kept: usize,
        wanted: usize,
        attempts: usize,
        failures: BTreeMap<&'static str, usize>,
    },
    /// A dataset names a target that is not one of the scene's blocks.
    #[error("a demo's target is {0:?}, not one of the scene's blocks (block_left, block_right)")]
    UnknownTarget(String),
}
