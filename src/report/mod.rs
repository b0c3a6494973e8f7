//! The reporting stage: from the episodes of every arm to `results.json`, the figures and the
//! paper's Tables I and II beside ours (DESIGN.md, "Files a run writes").
//!
//! - [`results`]: per-arm statistics of the normalized Eq. 8 score and of success, Welch's
//!   t-tests, the normalization and the time per stage: the `results.json` record.
//! - [`distance`]: the discrete Fréchet distance between end-effector paths (how far a learned
//!   rollout lies from the oracle's plan).
//! - [`figures`]: `rollouts` (the paper's Fig. 4), `legibility_success`, `observer`,
//!   `learned_vs_optimized`, each as PNG and SVG.
//! - [`paper`]: the paper's published block-reach numbers and which of our arms each row
//!   corresponds to.
//! - [`tables`]: `tables/table1_legibility.{md,tex}` and `tables/table2_success.{md,tex}`.
//! - [`combined`]: Tables I and II over both tasks, from a block-reach and a kitchen run.
//! - [`kitchen`]: the kitchen's `results.json` by difficulty, its Tables I and II columns and
//!   its timeline figures.
//!
//! Arms are keyed by name (the `arm` of `rollouts/<arm>.jsonl`), as the registry
//! (`crate::arms`) names them. The dataset's own scores enter as the arm [`DATASET`]: one episode per
//! demonstration, scored by the same Eq. 8 code (`tasks::block_reach::episode`).

pub mod combined;
pub mod distance;
pub mod figures;
pub mod kitchen;
pub mod paper;
pub mod publish;
pub mod results;
pub mod tables;

pub use distance::{densify, discrete_frechet};
pub use figures::{FigureInputs, write_figures};
pub use results::{ArmResult, Results, TTestRow, compute_results, write_results};
pub use tables::write_tables;

pub use crate::arms::{
    C_BET, DATASET, DATASET_BEST, DIFFUSION_POLICY, IBC, LEGIBILITY_DIFFUSER, ORACLE, display_order,
};

/// Whether `arm` was learned from the demonstrations (what `learned_vs_optimized` compares
/// with the oracle): as the registry says, and any arm it does not know (a sweep's, say).
pub fn is_learned(arm: &str) -> bool {
    crate::arms::arm(arm).is_none_or(|known| known.is_learned())
}
