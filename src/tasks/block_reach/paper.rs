//! The paper's published block-reach numbers (Bronars, Cheng, Xu, *Legibility Diffuser*; the
//! text in `reference/legibility-diffuser-paper.txt`) and the arm of ours each row corresponds
//! to.
//!
//! Block reach compares with the "Block Reach / Sim" column ([`paper_row`]) (the kitchen's
//! columns are in `tasks::kitchen::paper`); the real-robot column is
//! no task of ours.

use crate::report::{C_BET, DATASET, DATASET_BEST, DIFFUSION_POLICY, IBC, LEGIBILITY_DIFFUSER};

/// A row of the paper's Tables I and II.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// The row's name as the paper prints it.
    pub method: &'static str,
    /// Table I, block reach (sim): normalized Eq. 8 legibility, (mean, std) over 50 seeds.
    pub legibility: Option<(f64, f64)>,
    /// Table II, block reach (sim): success rate over 50 seeds, as a fraction; `None` where the
    /// table has no such row.
    pub success_rate: Option<f64>,
}

// Transcribed from the paper, Table I ("Legibility scores ... averaged over 50 seeds") and
// Table II ("Success rate ..."), column Block Reach / Sim:
//
//     Table I                        Table II
//     IBC [8]                 .58 ± .13      .92
//     c-BeT [9]               .60 ± .21      .98
//     Diffusion Policy [10]   .77 ± .29      1
//     Legibility Diffuser    1.14 ± .15      1
//     Oracle                  1.0 ± 0.0      (no row)
//     Dataset                 .45 ± .23      (no row)
//
// The paper's "Oracle" is Classical Legibility: for block reach, "an agent that imitates the
// most legible trajectory in the training dataset", our `dataset-best`. Our `oracle` (the
// optimizer) has no counterpart.
const ROWS: [(&str, PaperRow); 6] = [
    (
        IBC,
        PaperRow {
            method: "IBC",
            legibility: Some((0.58, 0.13)),
            success_rate: Some(0.92),
        },
    ),
    (
        C_BET,
        PaperRow {
            method: "c-BeT",
            legibility: Some((0.60, 0.21)),
            success_rate: Some(0.98),
        },
    ),
    (
        DIFFUSION_POLICY,
        PaperRow {
            method: "Diffusion Policy",
            legibility: Some((0.77, 0.29)),
            success_rate: Some(1.0),
        },
    ),
    (
        LEGIBILITY_DIFFUSER,
        PaperRow {
            method: "Legibility Diffuser",
            legibility: Some((1.14, 0.15)),
            success_rate: Some(1.0),
        },
    ),
    (
        DATASET_BEST,
        PaperRow {
            method: "Classical Legibility (Oracle)",
            legibility: Some((1.0, 0.0)),
            success_rate: None,
        },
    ),
    (
        DATASET,
        PaperRow {
            method: "Dataset",
            legibility: Some((0.45, 0.23)),
            success_rate: None,
        },
    ),
];

/// The paper's row for our arm `arm`; `None` for arms the paper does not have (the oracle).
pub fn paper_row(arm: &str) -> Option<PaperRow> {
    ROWS.iter()
        .find(|(name, _)| *name == arm)
        .map(|(_, row)| *row)
}
