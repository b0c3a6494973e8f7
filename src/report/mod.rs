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
//! - [`combined`]: Tables I and II over several tasks, one run of each, from each task's
//!   [`RunReport`] columns.
//! - [`RunReport`]: what a task's report stage found, as the generic layers use it.
//!
//! Arms are keyed by name (the `arm` of `rollouts/<arm>.jsonl`), as the registry
//! (`crate::arms`) names them. The dataset's own scores enter as the arm [`DATASET`]: one episode per
//! demonstration, scored by the same Eq. 8 code (`tasks::block_reach::episode`).

pub mod combined;
pub mod distance;
pub mod publish;
pub mod results;
pub mod tables;

pub use distance::{densify, discrete_frechet};
pub use results::{ArmResult, Results, TTestRow, compute_results, write_results};

pub use crate::arms::{
    C_BET, DATASET, DATASET_BEST, DIFFUSION_POLICY, IBC, LEGIBILITY_DIFFUSER, ORACLE, display_order,
};

/// Whether `arm` was learned from the demonstrations (what `learned_vs_optimized` compares
/// with the oracle): as the registry says, and any arm it does not know (a sweep's, say).
pub fn is_learned(arm: &str) -> bool {
    crate::arms::arm(arm).is_none_or(|known| known.is_learned())
}

/// What a task's report stage found (`tasks::TaskKind::report`), as the generic layers use
/// it: `legible report` prints it, publishes it and puts its columns in the combined tables.
pub trait RunReport: std::fmt::Debug {
    /// The task's registry name.
    fn task(&self) -> &'static str;
    /// Its `results.json`, as JSON.
    fn json(&self) -> serde_json::Value;
    /// What `legible report` prints: every arm's results, pretty JSON.
    fn summary(&self) -> String;
    /// `--publish`: the run's figures, tables and page copied into `repository`; returns the
    /// paths written.
    fn publish(
        &self,
        run_dir: &std::path::Path,
        repository: &std::path::Path,
        study: &crate::settings::Study,
    ) -> Result<Vec<std::path::PathBuf>, publish::PublishError>;
    /// The repository's folder where `--publish` also writes the 3-D replay of each arm's
    /// first seed (`replay::page::publish`); `None`: no replay is published.
    fn replay_folder(&self) -> Option<&'static str> {
        None
    }
    /// Its part of the combined table of `measure`.
    fn combined(&self, measure: combined::Measure) -> combined::Part<'_>;
}
