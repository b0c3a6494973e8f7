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
//!
//! Arms are keyed by name (the `arm` of `rollouts/<arm>.jsonl`); the names this stage knows are
//! the constants below. The dataset's own scores enter as the arm [`DATASET`]: one episode per
//! demonstration, scored by the same Eq. 8 code (`Episode::from_recording`).

pub mod distance;
pub mod figures;
pub mod paper;
pub mod publish;
pub mod results;
pub mod tables;

pub use distance::{densify, discrete_frechet};
pub use figures::{FigureInputs, write_figures};
pub use results::{ArmResult, Results, TTestRow, compute_results, write_results};
pub use tables::write_tables;

/// The legibility optimizer (no counterpart in the paper).
pub const ORACLE: &str = "oracle";
/// The guided diffusion policy (the paper's method).
pub const LEGIBILITY_DIFFUSER: &str = "legibility-diffuser";
/// The same network without guidance (w = 0).
pub const DIFFUSION_POLICY: &str = "diffusion-policy";
/// A replay of the most legible demo (the paper's "Classical Legibility (Oracle)").
pub const DATASET_BEST: &str = "dataset-best";
/// The demonstrations themselves, scored as episodes (the paper's "Dataset" row).
pub const DATASET: &str = "dataset";
/// Later arms behind the same `Policy` trait (the paper's other baselines).
pub const IBC: &str = "ibc";
pub const C_BET: &str = "c-bet";

/// Whether `arm` was learned from the demonstrations (what `learned_vs_optimized` compares
/// with the oracle): every arm but the oracle, the demo replay and the dataset itself.
pub fn is_learned(arm: &str) -> bool {
    ![ORACLE, DATASET_BEST, DATASET].contains(&arm)
}

/// `arms` in reading order: the paper's rows first (IBC, c-BeT, Diffusion Policy, Legibility
/// Diffuser, the demo replay, the dataset), then the optimizer, then any other arm by name.
pub fn display_order<'a>(arms: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    const ORDER: [&str; 7] = [
        IBC,
        C_BET,
        DIFFUSION_POLICY,
        LEGIBILITY_DIFFUSER,
        DATASET_BEST,
        DATASET,
        ORACLE,
    ];
    let rank = |arm: &str| {
        ORDER
            .iter()
            .position(|known| *known == arm)
            .unwrap_or(ORDER.len())
    };
    let mut arms: Vec<&str> = arms.into_iter().collect();
    arms.sort_by(|a, b| rank(a).cmp(&rank(b)).then(a.cmp(b)));
    arms.dedup();
    arms
}
